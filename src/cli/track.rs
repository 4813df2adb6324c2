//! `gsr track`: calibration, detection and tracking of clips, written as SoccerNet-GSR
//! predictions (every athlete a player with no team or number: identification comes later),
//! so `gsr eval --space image` scores the tracking (HOTA, MOTA, IDF1). Frame numbers (and so
//! image ids) are the frames' positions in name order, 1-based: a clip must start at its first
//! frame and have no missing frames for the ids to match a dataset's.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;

use super::calib::{frame_bar, parse_aspect};
use super::render::write_overlays;
use super::Failure;
use gsr::calib::CalibParams;
use gsr::dataset::{
    game_state_records, list_frames, prediction_path, sequence_number, write_predictions, Split,
};
use gsr::detect::DetectParams;
use gsr::pipeline::calibration::{calibrate_clip_files, FrameOptions};
use gsr::pipeline::detection::{detect_files, track_frames};
use gsr::render::minimap::FrameBox;
use gsr::render::overlay::id_colour;
use gsr::state::GameState;
use gsr::track::TrackParams;

#[derive(Args, Debug)]
pub struct TrackArgs {
    /// SoccerNet sequence folders (SNGS-XXX, frames in img1/) or frame folders, one clip each.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Prediction root: writes ROOT/SoccerNetGS-<split>/<tracker>/<sequence>.json.
    #[arg(long)]
    out: PathBuf,
    /// Split the image ids are made for.
    #[arg(long, default_value = "valid")]
    split: String,
    /// Tracker folder name.
    #[arg(long, default_value = "gsr")]
    tracker: String,
    /// Frame rate of the clips (the tracker's frame-counted settings are scaled to it).
    #[arg(long, default_value_t = 25.0)]
    fps: f64,
    /// Display aspect of squashed frames (e.g. 16:9).
    #[arg(long, value_parser = parse_aspect)]
    display_aspect: Option<f64>,
    /// Also write every frame with its tracks (box, id) as DIR/<input folder name>/<stem>.jpg.
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Sequence name and number of an input: SNGS-XXX folders keep theirs; other folders are
/// numbered by their position among the inputs (1-based).
pub(super) fn sequence_of(input: &Path, position: usize) -> (String, u32) {
    let name = input
        .file_name()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    if let Some(n) = name
        .starts_with("SNGS-")
        .then(|| sequence_number(&name))
        .flatten()
        .filter(|n| *n <= 999)
    {
        return (name, n);
    }
    let n = position as u32;
    (format!("SNGS-{n:03}"), n)
}

pub fn run(a: TrackArgs) -> Result<(), Failure> {
    let split: Split = a
        .split
        .parse()
        .map_err(|e: String| Failure::Input(anyhow::anyhow!(e)))?;
    if !(a.fps.is_finite() && a.fps > 0.0) {
        return Err(Failure::Input(anyhow::anyhow!(
            "--fps must be positive, got {}",
            a.fps
        )));
    }
    let mut names = std::collections::BTreeSet::new();
    let mut overlay_dirs = std::collections::BTreeSet::new();
    for (i, input) in a.inputs.iter().enumerate() {
        let frames = list_frames(input).map_err(|e| Failure::Input(e.into()))?;
        let (name, number) = sequence_of(input, i + 1);
        if !names.insert(name.clone()) {
            return Err(Failure::Input(anyhow::anyhow!(
                "two inputs are sequence {name}; give each clip its own name"
            )));
        }
        let folder = input
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| name.clone());
        if a.overlay.is_some() && !overlay_dirs.insert(folder.clone()) {
            return Err(Failure::Input(anyhow::anyhow!(
                "two inputs are folders named {folder}: their overlays would mix; run them apart"
            )));
        }
        let bar = frame_bar(a.quiet, 2 * frames.len() as u64, &name);
        let options = FrameOptions {
            display_aspect: a.display_aspect,
            independent: false,
        };
        let t0 = Instant::now();
        let clip = calibrate_clip_files(&frames, &CalibParams::default(), options, &|n| {
            bar.set_position(n)
        })
        .map_err(|e| Failure::Input(e.into()))?;
        let t1 = Instant::now();
        let n = frames.len() as u64;
        let detected = detect_files(&frames, &clip, &DetectParams::default(), &|k| {
            bar.set_position(n + k)
        })
        .map_err(|e| Failure::Input(e.into()))?;
        let t2 = Instant::now();
        let params = TrackParams::at_fps(a.fps);
        let tracks = track_frames(&detected, &params);
        let t3 = Instant::now();
        bar.finish_and_clear();
        let state = GameState::from_tracks(&tracks);
        let records = game_state_records(&state, split, number);
        let out = prediction_path(&a.out, split, &a.tracker, &name);
        write_predictions(&out, &records).map_err(|e| Failure::Input(e.into()))?;
        if let Some(dir) = &a.overlay {
            write_overlays(&frames, &dir.join(&folder), &|f| {
                let frame = state.frames.iter().find(|s| s.frame == f);
                frame
                    .map(|s| s.athletes.as_slice())
                    .unwrap_or_default()
                    .iter()
                    .filter_map(|athlete| {
                        let id = athlete.track_id;
                        Some(FrameBox {
                            image_box: athlete.image_box?,
                            colour: id_colour(id),
                            label: id.to_string(),
                        })
                    })
                    .collect()
            })?;
        }
        let calibrated = detected.iter().filter(|d| d.camera.is_some()).count();
        let dets: usize = detected.iter().map(|d| d.detections.len()).sum();
        println!(
            "{name}: {} frames ({calibrated} calibrated), {dets} detections, {} tracks, {} predictions -> {}",
            frames.len(),
            tracks.len(),
            records.len(),
            out.display()
        );
        println!(
            "  time: calibration {:.2} s, detection {:.2} s, tracking {:.2} s",
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            (t3 - t2).as_secs_f64()
        );
    }
    Ok(())
}
