//! `gsr calib`: camera calibration of images, frame folders or SoccerNet sequences, one JSON per
//! image (and an overlay PNG with `--overlay`).

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::json;

use super::Failure;
use gsr::calib::{CalibParams, FrameStatus};
use gsr::dataset::{list_frames, read_frame, write_atomic};
use gsr::pipeline::calibration::{calibrate_files, CalibratedFrame, FrameOptions};
use gsr::render::overlay::{draw_border, draw_pitch_model};

#[derive(Args, Debug)]
pub struct CalibArgs {
    /// Images, frame folders or SoccerNet sequence folders; each folder is one clip.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output folder: one <image stem>.json per image.
    #[arg(long)]
    out: PathBuf,
    /// Also write <image stem>.png with the projected pitch model over the image.
    #[arg(long)]
    overlay: bool,
    /// Display aspect of the frames (e.g. 16:9 or 1.778) when they are stored squashed; the
    /// cameras written are for the stored pixels.
    #[arg(long, value_parser = parse_aspect)]
    display_aspect: Option<f64>,
    /// Treat the frames of each folder as unrelated images (no tracking or clip stage).
    /// Image files given one by one are always calibrated alone.
    #[arg(long)]
    independent: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// "16:9" or a number.
pub fn parse_aspect(s: &str) -> Result<f64, String> {
    let v = match s.split_once(':') {
        Some((a, b)) => a
            .trim()
            .parse::<f64>()
            .ok()
            .zip(b.trim().parse::<f64>().ok())
            .map(|(a, b)| a / b),
        None => s.trim().parse::<f64>().ok(),
    };
    v.filter(|v| v.is_finite() && *v > 0.0)
        .ok_or_else(|| format!("{s:?} is not an aspect ratio (W:H or a positive number)"))
}

/// The JSON written for one image.
pub fn calib_json(image: &Path, f: &CalibratedFrame) -> serde_json::Value {
    let c = &f.calib;
    let mut v = json!({
        "image": image.display().to_string(),
        "width": f.source_width,
        "height": f.source_height,
    });
    match f.camera() {
        None => {
            v["status"] = "rejected".into();
            v["reason"] = reason_of(&c.status).unwrap_or("no camera").into();
        }
        Some(camera) => {
            v["status"] = "ok".into();
            v["method"] = if c.status == FrameStatus::Interpolated {
                "interpolated"
            } else {
                "fitted"
            }
            .into();
            match camera.ground_homography() {
                Ok(h) => v["homography_pitch_to_image"] = json!(h.to_row_major()),
                Err(e) => {
                    v["status"] = "rejected".into();
                    v["reason"] = format!("camera has no ground homography: {e}").into();
                    return v;
                }
            }
            v["camera"] = serde_json::to_value(&camera).expect("camera serialises");
            if let Some(r) = c.rms_px {
                v["fit_rms_px"] = r.into();
            }
        }
    }
    v
}

fn reason_of(s: &FrameStatus) -> Option<&str> {
    match s {
        FrameStatus::Rejected { reason } => Some(reason),
        _ => None,
    }
}

/// The frames of every input, one clip per input; stems must be unique across inputs (the
/// output is one flat folder).
pub fn gather_clips(inputs: &[PathBuf]) -> Result<Vec<Vec<PathBuf>>, Failure> {
    let mut clips: Vec<Vec<PathBuf>> = Vec::new();
    let mut stems: BTreeMap<String, PathBuf> = BTreeMap::new();
    for input in inputs {
        let frames = list_frames(input).map_err(|e| Failure::Input(e.into()))?;
        for f in &frames {
            let stem = stem_of(f);
            if let Some(prev) = stems.insert(stem.clone(), f.clone()) {
                return Err(Failure::Input(anyhow::anyhow!(
                    "{} and {} share the image stem {stem:?}; process them into separate --out folders",
                    prev.display(),
                    f.display()
                )));
            }
        }
        clips.push(frames);
    }
    Ok(clips)
}

/// The file stem of a frame path.
pub fn stem_of(f: &Path) -> String {
    f.file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// A progress bar over `total` frames (hidden with `quiet`).
pub fn frame_bar(quiet: bool, total: u64, what: &str) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} {what} [{{bar:40}}] {{pos}}/{{len}} frames {{per_sec}} eta {{eta}}"
        ))
        .expect("static template")
        .progress_chars("=> "),
    );
    bar
}

/// Encodes an image as PNG and writes it atomically.
pub fn write_png(path: &Path, img: &image::RgbImage) -> Result<(), Failure> {
    let mut png = Vec::new();
    img.write_to(&mut Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| Failure::Internal(e.into()))?;
    write_atomic(path, &png).map_err(|e| Failure::Input(e.into()))
}

/// Encodes an image as JPEG (quality 90) and writes it atomically: overlays of whole clips.
pub fn write_jpg(path: &Path, img: &image::RgbImage) -> Result<(), Failure> {
    let (w, h) = (img.width(), img.height());
    let (Ok(w16), Ok(h16)) = (u16::try_from(w), u16::try_from(h)) else {
        return Err(Failure::Input(anyhow::anyhow!(
            "{}: {w}x{h} is too large for JPEG",
            path.display()
        )));
    };
    let mut buf = Vec::new();
    jpeg_encoder::Encoder::new(&mut buf, 90)
        .encode(img.as_raw(), w16, h16, jpeg_encoder::ColorType::Rgb)
        .map_err(|e| Failure::Internal(anyhow::anyhow!("{}: {e}", path.display())))?;
    write_atomic(path, &buf).map_err(|e| Failure::Input(e.into()))
}

pub fn run(a: CalibArgs) -> Result<(), Failure> {
    let clips = gather_clips(&a.inputs)?;
    let total: usize = clips.iter().map(|c| c.len()).sum();
    let bar = frame_bar(a.quiet, total as u64, "calibrating");
    let p = CalibParams::default();
    let (mut ok, mut rejected) = (0usize, 0usize);
    let mut base = 0u64;
    for frames in &clips {
        let options = FrameOptions {
            display_aspect: a.display_aspect,
            independent: a.independent,
        };
        let calibs = calibrate_files(frames, &p, options, &|n| bar.set_position(base + n))
            .map_err(|e| Failure::Input(e.into()))?;
        base += frames.len() as u64;
        let results: Vec<Result<bool, Failure>> = frames
            .par_iter()
            .zip(calibs.par_iter())
            .map(|(f, c)| {
                let stem = stem_of(f);
                let v = calib_json(f, c);
                let good = v["status"] == "ok";
                let bytes =
                    serde_json::to_vec_pretty(&v).map_err(|e| Failure::Internal(e.into()))?;
                write_atomic(&a.out.join(format!("{stem}.json")), &bytes)
                    .map_err(|e| Failure::Input(e.into()))?;
                if a.overlay {
                    let mut img = read_frame(f).map_err(|e| Failure::Input(e.into()))?;
                    if good {
                        if let Some(cam) = c.camera() {
                            draw_pitch_model(&mut img, &cam);
                        }
                        draw_border(&mut img, image::Rgb([0, 200, 0]));
                    } else {
                        // The refused camera, drawn for diagnosis under a red border.
                        if let Some(cam) = c.refused_camera() {
                            draw_pitch_model(&mut img, &cam);
                        }
                        draw_border(&mut img, image::Rgb([220, 0, 0]));
                    }
                    write_png(&a.out.join(format!("{stem}.png")), &img)?;
                }
                Ok(good)
            })
            .collect();
        for r in results {
            if r? {
                ok += 1;
            } else {
                rejected += 1;
            }
        }
    }
    bar.finish_and_clear();
    println!(
        "calibrated {ok} of {total} images ({rejected} rejected); output in {}",
        a.out.display()
    );
    Ok(())
}
