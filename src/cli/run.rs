//! `gsr run`: the whole pipeline (calibration, detection, tracking, identification) over clips,
//! written as SoccerNet-GSR predictions, with any stage replaceable by the ground truth of a
//! SoccerNet sequence (`--oracle`). Frame numbers (and so image ids) are the frames' positions
//! in name order, 1-based.

use std::path::PathBuf;

use clap::Args;

use super::calib::{frame_bar, parse_aspect, stem_of, write_jpg};
use super::track::sequence_of;
use super::Failure;
use gsr::dataset::{
    game_state_records, list_frames, prediction_path, read_labels, write_predictions, Split,
    LABELS_FILE,
};
use gsr::pipeline::calibration::FrameOptions;
use gsr::pipeline::oracle::{GroundTruth, Oracles};
use gsr::pipeline::run::{run_clip, RunParams};
use gsr::render::overlay::draw_labelled_box;
use gsr::state::{Attributes, GameState, Role, Team};
use image::Rgb;
use rayon::prelude::*;

#[derive(Args, Debug)]
pub struct RunArgs {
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
    /// Stages replaced by the sequence's ground truth, comma-separated: calibration,
    /// detection, tracking (implies detection), team, role, jersey.
    #[arg(long, default_value = "none")]
    oracle: String,
    /// The inputs' images are unrelated frames, not clips: each image is run as a clip of
    /// one frame (its own grass model, camera search and team split).
    #[arg(long)]
    independent: bool,
    /// Also write every frame with its athletes as DIR/<input folder name>/<stem>.jpg: boxes
    /// coloured by team (left blue, right red; goalkeepers lighter), referees yellow, other
    /// grey, labelled with track id, role/side and jersey number.
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Overlay colour and label of an athlete.
fn look(track_id: u64, a: &Attributes) -> (Rgb<u8>, String) {
    let side = match a.team {
        Some(Team::Left) => "L",
        Some(Team::Right) => "R",
        None => "",
    };
    let (colour, role) = match (a.role, a.team) {
        (Role::Player, Some(Team::Left)) => (Rgb([40, 120, 255]), ""),
        (Role::Player, Some(Team::Right)) => (Rgb([255, 50, 50]), ""),
        (Role::Player, None) => (Rgb([255, 255, 255]), ""),
        (Role::Goalkeeper, Some(Team::Left)) => (Rgb([140, 220, 255]), "GK"),
        (Role::Goalkeeper, _) => (Rgb([255, 160, 200]), "GK"),
        (Role::Referee, _) => (Rgb([255, 230, 0]), "REF"),
        _ => (Rgb([150, 150, 150]), "OTH"),
    };
    let number = a
        .jersey
        .map(|j| format!(" #{}", j.value()))
        .unwrap_or_default();
    (colour, format!("{track_id} {role}{side}{number}"))
}

pub fn run(a: RunArgs) -> Result<(), Failure> {
    let input_err = |e: anyhow::Error| Failure::Input(e);
    let split: Split = a
        .split
        .parse()
        .map_err(|e: String| input_err(anyhow::anyhow!(e)))?;
    if !(a.fps.is_finite() && a.fps > 0.0) {
        return Err(input_err(anyhow::anyhow!(
            "--fps must be positive, got {}",
            a.fps
        )));
    }
    let oracles: Oracles = a
        .oracle
        .parse()
        .map_err(|e: String| input_err(anyhow::anyhow!("--oracle: {e}")))?;
    let mut params = RunParams::at_fps(a.fps);
    params.oracles = oracles;
    params.frames = FrameOptions {
        display_aspect: a.display_aspect,
        independent: false,
    };
    if a.independent {
        if oracles.any() {
            return Err(input_err(anyhow::anyhow!(
                "--independent runs single images, which have no sequence ground truth for --oracle"
            )));
        }
        // One-frame clips: no offline linking or short-track removal.
        params.track.offline_enabled = false;
    }
    let mut names = std::collections::BTreeSet::new();
    let mut overlay_dirs = std::collections::BTreeSet::new();
    // (input, its frames, clip name, sequence number)
    let mut clips = Vec::new();
    for (i, input) in a.inputs.iter().enumerate() {
        let frames = list_frames(input).map_err(|e| input_err(e.into()))?;
        let folder = input
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        if a.overlay.is_some() && !overlay_dirs.insert(folder.clone()) {
            return Err(input_err(anyhow::anyhow!(
                "two inputs are folders named {folder}: their overlays would mix; run them apart"
            )));
        }
        if a.independent {
            for f in frames {
                let k = clips.len() + 1;
                clips.push((
                    input.clone(),
                    folder.clone(),
                    vec![f],
                    format!("SNGS-{k:03}"),
                    k as u32,
                ));
            }
        } else {
            let (name, number) = sequence_of(input, i + 1);
            clips.push((input.clone(), folder, frames, name, number));
        }
    }
    for (input, folder, frames, name, number) in clips {
        let input = &input;
        if !names.insert(name.clone()) {
            return Err(input_err(anyhow::anyhow!(
                "two inputs are sequence {name}; give each clip its own name"
            )));
        }
        let gt = if oracles.any() {
            let file = input.join(LABELS_FILE);
            if !file.is_file() {
                return Err(input_err(anyhow::anyhow!(
                    "--oracle {oracles} needs ground truth, but {} does not exist",
                    file.display()
                )));
            }
            let labels = read_labels(&file).map_err(|e| input_err(e.into()))?;
            Some(GroundTruth::from_labels(&labels, frames.len()))
        } else {
            None
        };
        let bar = frame_bar(a.quiet, 2 * frames.len() as u64, &name);
        let result = run_clip(&frames, gt.as_ref(), &params, &|n| bar.set_position(n))
            .map_err(|e| input_err(e.into()))?;
        bar.finish_and_clear();
        let state = GameState::from_tracks(&result.tracks);
        let records = game_state_records(&state, split, number);
        let out = prediction_path(&a.out, split, &a.tracker, &name);
        write_predictions(&out, &records).map_err(|e| input_err(e.into()))?;
        if let Some(dir) = &a.overlay {
            let dir = dir.join(&folder);
            std::fs::create_dir_all(&dir).map_err(|e| {
                Failure::Input(anyhow::anyhow!("cannot create {}: {e}", dir.display()))
            })?;
            frames
                .par_iter()
                .enumerate()
                .map(|(i, f)| {
                    let mut img = gsr::dataset::read_frame(f).map_err(|e| input_err(e.into()))?;
                    for t in &result.tracks {
                        let Some(pt) = t.points.iter().find(|p| p.frame == i as u32 + 1) else {
                            continue;
                        };
                        if let Some(b) = pt.image_box {
                            let (colour, label) = look(t.track_id, &t.attributes);
                            draw_labelled_box(&mut img, &b, &label, colour);
                        }
                    }
                    write_jpg(&dir.join(format!("{}.jpg", stem_of(f))), &img)
                })
                .collect::<Result<Vec<()>, Failure>>()?;
        }
        let count = |r: Role| {
            result
                .tracks
                .iter()
                .filter(|t| t.attributes.role == r)
                .count()
        };
        let numbered = result
            .tracks
            .iter()
            .filter(|t| t.attributes.jersey.is_some())
            .count();
        println!(
            "{name}: {} frames ({} calibrated), {} detections, {} tracks ({} players, {} goalkeepers, {} referees, {} other; {numbered} with a number), {} predictions -> {}",
            result.frames,
            result.calibrated,
            result.detections,
            result.tracks.len(),
            count(Role::Player),
            count(Role::Goalkeeper),
            count(Role::Referee),
            count(Role::Other),
            records.len(),
            out.display()
        );
        let t = result.times;
        println!(
            "  time: calibration {:.2} s, detection {:.2} s, tracking {:.2} s, identification {:.2} s{}",
            t.calibration_s,
            t.detection_s,
            t.tracking_s,
            t.identification_s,
            if oracles.any() {
                format!(" (oracles: {oracles})")
            } else {
                String::new()
            }
        );
    }
    Ok(())
}
