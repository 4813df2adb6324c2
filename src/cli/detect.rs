//! `gsr detect`: athlete detection on images, frame folders or SoccerNet sequences, one JSON
//! per image (and an overlay PNG with `--overlay`). Each clip is calibrated first: the camera
//! gives the expected athlete size and the pitch positions.

use std::path::PathBuf;

use clap::Args;
use rayon::prelude::*;

use super::calib::{frame_bar, gather_clips, parse_aspect, stem_of, write_png};
use super::Failure;
use gsr::calib::CalibParams;
use gsr::dataset::{
    read_frame, read_yolo_labels, write_detection_file, DetectionFile, DetectionRecord,
};
use gsr::detect::DetectParams;
use gsr::identify::IdentifyParams;
use gsr::pipeline::calibration::{calibrate_clip_files, FrameOptions};
use gsr::pipeline::detection::{detect_and_observe_files, DetectedFrame};
use gsr::pipeline::identification::identify_frame;
use gsr::render::overlay::{draw_border, draw_box, draw_labelled_box};

#[derive(Args, Debug)]
pub struct DetectArgs {
    /// Images, frame folders or SoccerNet sequence folders; each folder is one clip.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output folder: one <image stem>.json per image.
    #[arg(long)]
    out: PathBuf,
    /// Also write <image stem>.png with the boxes and scores over the image (border green
    /// when the frame is calibrated, orange when it is not: the size prior then comes from
    /// the blobs, or from nothing when too few look like people).
    #[arg(long)]
    overlay: bool,
    /// With --overlay, also draw the YOLO ground-truth boxes of DIR/<image stem>.txt (classes
    /// other than 0, the ball) in magenta, for comparison.
    #[arg(long, value_name = "DIR", requires = "overlay")]
    draw_yolo: Option<PathBuf>,
    /// Display aspect of the frames (e.g. 16:9) when they are stored squashed; boxes are
    /// written in the stored pixels.
    #[arg(long, value_parser = parse_aspect)]
    display_aspect: Option<f64>,
    /// Treat the frames of each folder as unrelated images (no clip calibration).
    #[arg(long)]
    independent: bool,
    /// Report only detections scoring at least this (default: the detector's own threshold).
    #[arg(long)]
    min_score: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// The detection file of one frame: every box with its role, team and number as the frame
/// alone shows them ([`identify_frame`]: role `other` for people beyond the lines).
pub fn detection_file(
    image: &std::path::Path,
    f: &DetectedFrame,
    params: &DetectParams,
    identify: &IdentifyParams,
) -> DetectionFile {
    let attrs = identify_frame(&f.detections, &f.evidence, params, identify);
    DetectionFile {
        image: image
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default(),
        width: f.width,
        height: f.height,
        detections: f
            .detections
            .iter()
            .zip(&attrs)
            .map(|(d, a)| DetectionRecord::new(&d.image_box, d.score, d.pitch).with_attributes(a))
            .collect(),
    }
}

pub fn run(a: DetectArgs) -> Result<(), Failure> {
    let clips = gather_clips(&a.inputs)?;
    let total: usize = clips.iter().map(|c| c.len()).sum();
    let mut params = DetectParams::default();
    if let Some(s) = a.min_score {
        if !(0.0..=1.0).contains(&s) {
            return Err(Failure::Input(anyhow::anyhow!(
                "--min-score must be in [0, 1], got {s}"
            )));
        }
        params.min_score = s;
    }
    let identify = IdentifyParams::default();
    let bar = frame_bar(a.quiet, 2 * total as u64, "calibrating and detecting");
    let (mut n_frames, mut n_calibrated, mut n_dets) = (0usize, 0usize, 0usize);
    let mut base = 0u64;
    for frames in &clips {
        let options = FrameOptions {
            display_aspect: a.display_aspect,
            independent: a.independent,
        };
        let clip = calibrate_clip_files(frames, &CalibParams::default(), options, &|n| {
            bar.set_position(base + n)
        })
        .map_err(|e| Failure::Input(e.into()))?;
        base += frames.len() as u64;
        let detected = detect_and_observe_files(frames, &clip, &params, &identify, &|n| {
            bar.set_position(base + n)
        })
        .map_err(|e| Failure::Input(e.into()))?;
        base += frames.len() as u64;
        n_frames += frames.len();
        n_calibrated += detected.iter().filter(|d| d.camera.is_some()).count();
        n_dets += detected.iter().map(|d| d.detections.len()).sum::<usize>();
        frames
            .par_iter()
            .zip(detected.par_iter())
            .map(|(f, d)| {
                let stem = stem_of(f);
                write_detection_file(
                    &a.out.join(format!("{stem}.json")),
                    &detection_file(f, d, &params, &identify),
                )
                .map_err(|e| Failure::Input(e.into()))?;
                if a.overlay {
                    let mut img = read_frame(f).map_err(|e| Failure::Input(e.into()))?;
                    let line = (img.width() as f64 / 960.0).clamp(1.0, 3.0);
                    if let Some(dir) = &a.draw_yolo {
                        let labels = dir.join(format!("{stem}.txt"));
                        if labels.is_file() {
                            let gt = read_yolo_labels(&labels, img.width(), img.height())
                                .map_err(|e| Failure::Input(e.into()))?;
                            for b in gt.iter().filter(|b| b.class != 0) {
                                draw_box(&mut img, &b.image_box, line, image::Rgb([255, 0, 255]));
                            }
                        }
                    }
                    for det in &d.detections {
                        let label = format!("{:.2}", det.score);
                        draw_labelled_box(
                            &mut img,
                            &det.image_box,
                            &label,
                            score_colour(det.score),
                        );
                    }
                    let border = if d.camera.is_some() {
                        image::Rgb([0, 200, 0])
                    } else {
                        image::Rgb([240, 150, 0])
                    };
                    draw_border(&mut img, border);
                    write_png(&a.out.join(format!("{stem}.png")), &img)?;
                }
                Ok(())
            })
            .collect::<Result<Vec<()>, Failure>>()?;
    }
    bar.finish_and_clear();
    println!(
        "detected {n_dets} athletes in {n_frames} images ({n_calibrated} calibrated); output in {}",
        a.out.display()
    );
    Ok(())
}

/// Red (weak) to yellow to cyan (strong).
fn score_colour(s: f64) -> image::Rgb<u8> {
    let s = s.clamp(0.0, 1.0);
    if s < 0.5 {
        image::Rgb([255, (510.0 * s) as u8, 0])
    } else {
        image::Rgb([
            (255.0 * (2.0 - 2.0 * s)) as u8,
            255,
            (510.0 * (s - 0.5)) as u8,
        ])
    }
}
