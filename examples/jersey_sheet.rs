//! Looking aid for the jersey reader on real frames: reads the number of every labelled athlete
//! box (ground-truth boxes, so detection plays no part) and writes a contact sheet of the boxes
//! that were read, each crop with its read and confidence drawn under it, so the reads can be
//! judged by eye; prints the counts of boxes tried, too small (expected digits under the
//! reader's floor) and read.
//!
//!     cargo run --release --example jersey_sheet -- mot SEQ_DIR OUT.png [STEP]
//!     cargo run --release --example jersey_sheet -- yolo IMAGES LABELS OUT.png
//!
//! With `GSR_INK=1` in the environment the ink of each read digit (the pixels the reader took
//! for the number) is painted magenta on its crop.
//!
//! `mot`: a MOT sequence (`img1/`, `gt/gt.txt`), every STEP-th frame (default 5) that is on
//! disk (a ground truth may run past the frames shipped). `yolo`:
//! frames and YOLO label files of the same stem (`class cx cy w h`, normalised), every box.

use std::path::{Path, PathBuf};

use gsr::dataset::{list_frames, read_frame, read_mot_rows, read_yolo_labels};
use gsr::geom::ImageBox;
use gsr::identify::jersey::{
    read_number_trace, DigitInk, DigitTemplates, JerseyParams, JerseyRead,
};
use gsr::render::overlay::draw_label;
use image::{imageops, Rgb, RgbImage};

/// One box read: frame file, box, read, ink of its digits.
type Read = (PathBuf, ImageBox, JerseyRead, Vec<DigitInk>);

const CELL_H: u32 = 160;
const COLUMNS: u32 = 12;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (boxes, out): (Vec<(PathBuf, ImageBox)>, PathBuf) = match args.first().map(String::as_str) {
        Some("mot") if args.len() >= 3 => {
            let step: u32 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(5);
            (
                mot_boxes(Path::new(&args[1]), step),
                PathBuf::from(&args[2]),
            )
        }
        Some("yolo") if args.len() >= 4 => (
            yolo_boxes(Path::new(&args[1]), Path::new(&args[2])),
            PathBuf::from(&args[3]),
        ),
        _ => {
            eprintln!(
                "usage: jersey_sheet mot SEQ_DIR OUT.png [STEP] | yolo IMAGES LABELS OUT.png"
            );
            std::process::exit(2);
        }
    };
    let params = JerseyParams::default();
    let templates = DigitTemplates::new(&params);
    let mut reads: Vec<Read> = Vec::new();
    let (mut tried, mut small) = (0usize, 0usize);
    // Unread boxes by the furthest stage their best hypothesis reached.
    let mut stages: std::collections::BTreeMap<String, usize> = Default::default();
    let mut current: Option<(PathBuf, RgbImage)> = None;
    for (file, b) in &boxes {
        if current.as_ref().is_none_or(|(f, _)| f != file) {
            match read_frame(file) {
                Ok(img) => current = Some((file.clone(), img)),
                Err(e) => {
                    eprintln!("{e}");
                    continue;
                }
            }
        }
        let Some((_, img)) = &current else { continue };
        tried += 1;
        if params.digit_height_of_box * b.h_px < params.min_digit_height_px {
            small += 1;
            continue;
        }
        match read_number_trace(img, b, &templates, &params) {
            Ok((r, ink)) => reads.push((file.clone(), *b, r, ink)),
            Err(s) => *stages.entry(format!("{s:?}")).or_default() += 1,
        }
    }
    println!(
        "{tried} boxes, {small} with expected digits under {} px, {} read",
        params.min_digit_height_px,
        reads.len()
    );
    let unread: Vec<String> = stages.iter().map(|(k, n)| format!("{k} {n}")).collect();
    println!("unread boxes by furthest stage: {}", unread.join(", "));
    for (file, b, r, inks) in &reads {
        let shape: Vec<String> = inks
            .iter()
            .map(|d| {
                format!(
                    "h{} x{} r/h {:.3} fill {:.2} cx {:.2}",
                    d.h_px,
                    d.crossing_mismatch,
                    d.inscribed_radius_px() / d.h_px as f64,
                    d.ink.iter().filter(|&&v| v).count() as f64 / d.ink.len() as f64,
                    ((d.x0_px as f64 + d.w_px as f64 / 2.0) - b.x_px) / b.w_px
                )
            })
            .collect();
        println!(
            "{} {:.0} {:.0} {:.0} {:.0} read {} ({:.2}) {}",
            file.display(),
            b.x_px,
            b.y_px,
            b.w_px,
            b.h_px,
            r.number.value(),
            r.confidence,
            shape.join(" | ")
        );
    }
    if let Err(e) = sheet(&reads).save(&out) {
        eprintln!("{}: {e}", out.display());
        std::process::exit(1);
    }
}

/// Ground-truth boxes of every `step`-th frame of a MOT sequence.
fn mot_boxes(seq: &Path, step: u32) -> Vec<(PathBuf, ImageBox)> {
    let rows = read_mot_rows(&seq.join("gt/gt.txt")).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2);
    });
    let mut out: Vec<(PathBuf, ImageBox)> = rows
        .iter()
        .filter(|r| (r.frame - 1) % step.max(1) == 0)
        .map(|r| {
            (
                seq.join(format!("img1/{:06}.jpg", r.frame)),
                ImageBox::new(r.bbox.x, r.bbox.y, r.bbox.w, r.bbox.h),
            )
        })
        .filter(|(f, _)| f.is_file())
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// Every labelled box of YOLO label files, in pixels of their frames (a frame without a label
/// file is skipped; an unreadable one is reported and skipped).
fn yolo_boxes(images: &Path, labels: &Path) -> Vec<(PathBuf, ImageBox)> {
    let files = list_frames(images).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2);
    });
    let mut out = Vec::new();
    for f in files {
        let Some(stem) = f.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        let label = labels.join(format!("{stem}.txt"));
        if !label.is_file() {
            continue;
        }
        let boxes = image::image_dimensions(&f)
            .map_err(|e| format!("{}: {e}", f.display()))
            .and_then(|(w, h)| read_yolo_labels(&label, w, h).map_err(|e| e.to_string()));
        match boxes {
            Ok(boxes) => out.extend(boxes.into_iter().map(|b| (f.clone(), b.image_box))),
            Err(e) => eprintln!("{e}"),
        }
    }
    out
}

/// The crops of `reads`, CELL_H pixels high with the read drawn under each, COLUMNS a row.
fn sheet(reads: &[Read]) -> RgbImage {
    let cell_w = CELL_H / 2;
    let rows = (reads.len() as u32).div_ceil(COLUMNS).max(1);
    let label_h = 22;
    let mut s = RgbImage::from_pixel(
        COLUMNS * cell_w,
        rows * (CELL_H + label_h),
        Rgb([30, 30, 30]),
    );
    let paint_ink = std::env::var_os("GSR_INK").is_some_and(|v| v == "1");
    let mut current: Option<(PathBuf, RgbImage)> = None;
    for (i, (file, b, r, inks)) in reads.iter().enumerate() {
        if current.as_ref().is_none_or(|(f, _)| f != file) {
            let Ok(img) = read_frame(file) else { continue };
            current = Some((file.clone(), img));
        }
        let Some((_, frame)) = &current else { continue };
        let mut painted;
        let img = if paint_ink {
            painted = frame.clone();
            for d in inks {
                for y in 0..d.h_px {
                    for x in 0..d.w_px {
                        let (px, py) = ((d.x0_px + x) as u32, (d.y0_px + y) as u32);
                        if d.ink[y * d.w_px + x] && px < painted.width() && py < painted.height() {
                            painted.put_pixel(px, py, Rgb([255, 0, 255]));
                        }
                    }
                }
            }
            &painted
        } else {
            frame
        };
        let x0 = b.x_px.max(0.0) as u32;
        let y0 = b.y_px.max(0.0) as u32;
        let w = (b.w_px as u32).clamp(1, img.width().saturating_sub(x0).max(1));
        let h = (b.h_px as u32).clamp(1, img.height().saturating_sub(y0).max(1));
        let crop = imageops::crop_imm(img, x0, y0, w, h).to_image();
        let scale = CELL_H as f64 / h as f64;
        let cw = ((w as f64 * scale) as u32).clamp(1, cell_w);
        let crop = imageops::resize(&crop, cw, CELL_H, imageops::FilterType::Triangle);
        let (col, row) = (i as u32 % COLUMNS, i as u32 / COLUMNS);
        let (ox, oy) = (col * cell_w, row * (CELL_H + label_h));
        imageops::overlay(&mut s, &crop, ox as i64, oy as i64);
        draw_label(
            &mut s,
            &format!("{} {:.2}", r.number.value(), r.confidence),
            ox as f64 + 4.0,
            (oy + CELL_H + 3) as f64,
            14.0,
            Rgb([255, 230, 80]),
        );
    }
    s
}
