//! Shared helpers for the integration tests: small generated datasets on disk and running the
//! real `gsr` binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use gsr::dataset::{prediction_path, write_labels, write_predictions, Split, LABELS_FILE};
use gsr::synth::eval_cases::{benchmark_case, labels_as_predictions, EvalCase};

/// Renders a small `preset` clip (valid split, 25 frames/s, 960x540) under `root` and returns
/// its sequence folder `root/valid/SNGS-<sequence>`.
pub fn render_clip(
    root: &Path,
    sequence: u32,
    frames: u32,
    seed: u64,
    preset: gsr::synth::scene::Preset,
) -> PathBuf {
    render_clip_sized(root, sequence, frames, seed, preset, (960, 540))
}

/// [`render_clip`] at a given frame size (width, height).
pub fn render_clip_sized(
    root: &Path,
    sequence: u32,
    frames: u32,
    seed: u64,
    preset: gsr::synth::scene::Preset,
    size: (u32, u32),
) -> PathBuf {
    let p = gsr::synth::clip::SynthParams {
        split: Split::Valid,
        sequence,
        frames,
        fps: 25.0,
        width: size.0,
        height: size.1,
        seed,
        preset,
        scene: Default::default(),
        ..Default::default()
    };
    gsr::synth::clip::synth_clip(root, &p, &|_| {}).expect("render the clip");
    root.join(format!("valid/SNGS-{sequence:03}"))
}

/// `dir/frames/` holding one flat grey 320x180 image without a pitch (`grey.png`).
pub fn grey_frame_folder(dir: &Path) -> PathBuf {
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).expect("frames folder");
    image::RgbImage::from_pixel(320, 180, image::Rgb([90, 90, 90]))
        .save(frames.join("grey.png"))
        .expect("grey frame");
    frames
}

/// A dataset root with ground truth and predictions written from a generated case.
pub struct Fixture {
    pub dir: tempfile::TempDir,
    pub case: EvalCase,
}

impl Fixture {
    /// `sequences` sequences of `frames` frames with `athletes` athletes; predictions are the
    /// generator's noisy ones when `noisy`, else the ground truth itself.
    pub fn new(frames: u32, athletes: usize, sequences: usize, noisy: bool) -> Fixture {
        let dir = tempfile::tempdir().expect("temp dir");
        let case = benchmark_case(11, frames, athletes, sequences);
        for s in &case.sequences {
            write_labels(
                &dir.path().join("gt/valid").join(&s.name).join(LABELS_FILE),
                &s.labels,
            )
            .expect("write labels");
            let preds = if noisy {
                s.predictions.clone()
            } else {
                labels_as_predictions(&s.labels)
            };
            write_predictions(
                &prediction_path(&dir.path().join("pred"), Split::Valid, "t", &s.name),
                &preds,
            )
            .expect("write predictions");
        }
        Fixture { dir, case }
    }

    pub fn gt(&self) -> PathBuf {
        self.dir.path().join("gt")
    }

    pub fn pred(&self) -> PathBuf {
        self.dir.path().join("pred")
    }

    pub fn labels_file(&self, seq: &str) -> PathBuf {
        self.gt().join("valid").join(seq).join(LABELS_FILE)
    }

    pub fn pred_file(&self, seq: &str) -> PathBuf {
        prediction_path(&self.pred(), Split::Valid, "t", seq)
    }
}

/// Output of one run of the binary.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

pub fn gsr(args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_gsr"))
        .args(args)
        .output()
        .expect("run gsr");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

pub fn eval_args<'a>(gt: &'a Path, pred: &'a Path) -> Vec<String> {
    vec![
        "eval".into(),
        "--gt".into(),
        gt.display().to_string(),
        "--pred".into(),
        pred.display().to_string(),
        "--split".into(),
        "valid".into(),
    ]
}

pub fn run_eval(gt: &Path, pred: &Path, extra: &[&str]) -> Run {
    let mut args = eval_args(gt, pred);
    args.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    gsr(&refs)
}

/// Reads a JSON file, applies `edit`, writes it back.
pub fn edit_json(file: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(file).expect("read")).expect("parse");
    edit(&mut v);
    std::fs::write(file, serde_json::to_vec(&v).expect("serialise")).expect("write");
}
