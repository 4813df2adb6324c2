//! `gsr synth`: render a synthetic broadcast clip with complete ground truth.

use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::Failure;
use gsr::dataset::Split;
use gsr::synth::clip::{synth_clip, SynthError, SynthParams};
use gsr::synth::scene::{Preset, SceneKind};

#[derive(Args, Debug)]
pub struct SynthArgs {
    /// Dataset root: writes ROOT/<split>/SNGS-XXX/{img1/, Labels-GameState.json}.
    #[arg(long, required_unless_present = "list_number_fonts")]
    out: Option<PathBuf>,
    /// Split name (train, valid, test, challenge).
    #[arg(long, default_value = "valid")]
    split: String,
    /// Sequence number (SNGS-XXX).
    #[arg(long, default_value_t = 1)]
    seq: u32,
    /// Number of frames.
    #[arg(long, default_value_t = 750)]
    frames: u32,
    /// Frame rate.
    #[arg(long, default_value_t = 25.0)]
    fps: f64,
    /// Frame size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1920x1080")]
    size: String,
    /// Seed: the same arguments give the same bytes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Difficulty: easy, broadcast, hard or real (built to measure like real broadcast).
    #[arg(long, default_value = "broadcast")]
    preset: String,
    /// What happens: open (open play) or corner (a corner kick: a crowd of 16-18 athletes in
    /// the penalty area, attackers closely marked, the camera on the goalmouth).
    #[arg(long, default_value = "open")]
    scene: String,
    /// Typeface of the shirt numbers (default dejavu-sans-bold; see --list-number-fonts).
    #[arg(long)]
    number_font: Option<String>,
    /// Print every embedded number font with its purpose (template: the reader's templates are
    /// built from it; tuning: parameters may be tuned on it; report: held out) and exit.
    #[arg(long)]
    list_number_fonts: bool,
    /// Two-colour shirt numbers: each digit outlined in an accent colour.
    #[arg(long)]
    outlined_numbers: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn parse_size(s: &str) -> Option<(u32, u32)> {
    let (w, h) = s.split_once(['x', 'X'])?;
    Some((w.trim().parse().ok()?, h.trim().parse().ok()?))
}

pub fn run(a: SynthArgs) -> Result<(), Failure> {
    let bad = |m: String| Failure::Input(anyhow::anyhow!(m));
    let split: Split = a.split.parse().map_err(bad)?;
    let preset: Preset = a.preset.parse().map_err(bad)?;
    let scene: SceneKind = a.scene.parse().map_err(bad)?;
    if a.list_number_fonts {
        for f in gsr::fonts::number_fonts() {
            println!(
                "{:<28} {:<9} {:<18} {}",
                f.name,
                f.purpose.as_str(),
                f.family,
                f.look
            );
        }
        return Ok(());
    }
    let number_font = match &a.number_font {
        None => None,
        Some(name) => Some(gsr::fonts::number_font(name).ok_or_else(|| {
            bad(format!(
                "--number-font {name:?} is not an embedded font (one of: {})",
                gsr::fonts::number_font_names()
            ))
        })?),
    };
    let Some(out) = a.out else {
        return Err(bad("--out is required".into()));
    };
    let (width, height) = parse_size(&a.size)
        .ok_or_else(|| bad(format!("--size {:?} is not WIDTHxHEIGHT", a.size)))?;
    let params = SynthParams {
        split,
        sequence: a.seq,
        frames: a.frames,
        fps: a.fps,
        width,
        height,
        seed: a.seed,
        preset,
        scene,
        number_font,
        outlined_numbers: a.outlined_numbers,
    };
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(a.frames as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} rendering [{bar:40}] {pos}/{len} frames {per_sec} eta {eta}",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    let t = std::time::Instant::now();
    let summary = synth_clip(&out, &params, &|n| bar.set_position(n)).map_err(|e| match e {
        SynthError::Size { .. } | SynthError::Timing => Failure::Input(e.into()),
        other => Failure::Internal(other.into()),
    })?;
    bar.finish_and_clear();
    let secs = t.elapsed().as_secs_f64();
    if !a.quiet {
        println!(
            "wrote {} frames to {} in {:.1} s ({:.1} frames/s): {} person annotations, {} tracklets with a readable number, {:.1} marking classes visible per frame",
            summary.frames,
            summary.sequence_dir.display(),
            secs,
            summary.frames as f64 / secs,
            summary.person_annotations,
            summary.tracklets_with_jersey,
            summary.mean_classes_per_frame
        );
    }
    Ok(())
}
