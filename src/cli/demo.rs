//! `gsr demo`: renders the default synthetic clip, runs the full classical pipeline on it,
//! scores it with GS-HOTA (official semantics) and the identification figures, and writes the
//! minimap animation. Needs no data.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::run::{run_args, RunArgs};
use super::Failure;
use gsr::dataset::{prediction_path, read_labels, read_predictions, Split, LABELS_FILE};
use gsr::eval::attributes::attribute_counts;
use gsr::eval::{evaluate_dataset, report, EvalParams};
use gsr::synth::clip::{synth_clip, SynthParams};
use gsr::synth::scene::Preset;

#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Output folder: gt/ (the rendered clip), pred/ (predictions), render/ (minimap).
    #[arg(long, default_value = "gsr-demo")]
    out: PathBuf,
    /// Frames of the clip (25 frames/s, 1920x1080).
    #[arg(long, default_value_t = 150)]
    frames: u32,
    /// Seed of the clip.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Difficulty: easy, broadcast, hard or real (built to measure like real broadcast).
    #[arg(long, default_value = "broadcast")]
    preset: String,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
}

pub fn run(a: DemoArgs) -> Result<(), Failure> {
    let bad = |m: String| Failure::Input(anyhow::anyhow!(m));
    let preset: Preset = a.preset.parse().map_err(bad)?;
    if a.frames == 0 {
        return Err(bad("--frames must be at least 1".into()));
    }
    let t0 = Instant::now();
    let gt = a.out.join("gt");
    let params = SynthParams {
        split: Split::Valid,
        sequence: 1,
        frames: a.frames,
        fps: 25.0,
        width: 1920,
        height: 1080,
        seed: a.seed,
        preset,
        scene: Default::default(),
        ..Default::default()
    };
    let bar = super::calib::frame_bar(a.quiet, a.frames as u64, "render");
    synth_clip(&gt, &params, &|n| bar.set_position(n)).map_err(|e| Failure::Input(e.into()))?;
    bar.finish_and_clear();
    let seq = gt.join("valid/SNGS-001");
    println!(
        "rendered {} frames of a synthetic {} clip (seed {}) in {:.1} s -> {}",
        a.frames,
        a.preset,
        a.seed,
        t0.elapsed().as_secs_f64(),
        seq.display()
    );
    let t1 = Instant::now();
    let pred = a.out.join("pred");
    let render = a.out.join("render");
    let run = RunArgs {
        force: true,
        render: Some(render.clone()),
        quiet: a.quiet,
        ..RunArgs::with_defaults(std::slice::from_ref(&seq), &pred)
    };
    run_args(&run)?;
    println!(
        "pipeline and rendering: {:.1} s",
        t1.elapsed().as_secs_f64()
    );
    let rep = evaluate_dataset(
        &gt,
        &pred,
        Split::Valid,
        Some("gsr"),
        None,
        &EvalParams::default(),
    )
    .map_err(|e| Failure::Input(e.into()))?;
    println!("\nGS-HOTA (official sn-trackeval 0.4.0 semantics):");
    print!("{}", report::table(&rep));
    let labels = read_labels(&seq.join(LABELS_FILE)).map_err(|e| Failure::Input(e.into()))?;
    let preds = read_predictions(&prediction_path(&pred, Split::Valid, "gsr", "SNGS-001"))
        .map_err(|e| Failure::Input(e.into()))?;
    let c = attribute_counts(&labels.persons, &preds.records);
    let pct = |x: f64| {
        if x.is_nan() {
            "-".to_string()
        } else {
            format!("{:.1}%", 100.0 * x)
        }
    };
    println!(
        "\nidentification on matched detections: team {}, role {}; jersey: {} of {} tracks given a number right, {} of {} numbered athletes found",
        pct(c.team_accuracy()),
        pct(c.role_accuracy()),
        c.tracks_given_right,
        c.tracks_given,
        c.tracks_found,
        c.tracks_numbered
    );
    println!(
        "minimap: {} (and PNGs beside it); total {:.1} s",
        render.join("SNGS-001.gif").display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
