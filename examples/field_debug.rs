//! Draws the field stage's output over frames for a look by eye:
//! `cargo run --release --example field_debug -- OUT_DIR IMAGE...` writes `OUT_DIR/<name>.png`
//! with the field polygon (yellow), every ridge pixel before grouping (green), the marking points (red), each straight group in its own
//! colour with its two ends (white squares) and each curved group in magenta-ish tones. Square
//! 1280x1280 frames (the DFL set, stretched) are resized to 1280x720 first. The grass model is
//! fitted on each frame alone.

use std::path::Path;

use gsr::field::{analyse_frame, FieldParams, GrassModel, GrassParams, MarkingKind};
use image::{Rgb, RgbImage};

fn dot(img: &mut RgbImage, x: f64, y: f64, r: i64, c: Rgb<u8>) {
    let (xi, yi) = (x.round() as i64, y.round() as i64);
    for dy in -r..=r {
        for dx in -r..=r {
            let (u, v) = (xi + dx, yi + dy);
            if u >= 0 && v >= 0 && (u as u32) < img.width() && (v as u32) < img.height() {
                img.put_pixel(u as u32, v as u32, c);
            }
        }
    }
}

fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), c: Rgb<u8>) {
    let n = ((a.0 - b.0).abs().max((a.1 - b.1).abs()).ceil() as usize).max(1);
    for i in 0..=n {
        let t = i as f64 / n as f64;
        dot(img, a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1), 0, c);
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((out_dir, files)) = args.split_first() else {
        eprintln!("usage: field_debug OUT_DIR IMAGE...");
        std::process::exit(2);
    };
    std::fs::create_dir_all(out_dir)?;
    let palette = [
        Rgb([0, 160, 255]),
        Rgb([255, 140, 0]),
        Rgb([0, 255, 200]),
        Rgb([160, 80, 255]),
        Rgb([255, 255, 255]),
        Rgb([0, 90, 255]),
        Rgb([255, 60, 160]),
        Rgb([120, 255, 0]),
    ];
    for f in files {
        let mut img = image::open(f)?.to_rgb8();
        if img.width() == 1280 && img.height() == 1280 {
            img = image::imageops::resize(&img, 1280, 720, image::imageops::FilterType::Triangle);
        }
        let t = std::time::Instant::now();
        let grass = match GrassModel::fit(&[&img], &GrassParams::default()) {
            Ok(g) => g,
            Err(e) => {
                eprintln!("{f}: {e}");
                continue;
            }
        };
        let m = analyse_frame(&img, &grass, &FieldParams::default());
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let n_straight = m
            .groups
            .iter()
            .filter(|g| matches!(g.kind, MarkingKind::Straight { .. }))
            .count();
        eprintln!(
            "{f}: {}x{} hue {:.0}+-{:.0} sat>={:.2} val {:.2}..{:.2} field {:.2}, {} points, {} straight, {} curved, {ms:.1} ms",
            m.width,
            m.height,
            grass.hue_deg,
            grass.hue_tol_deg,
            grass.sat_min,
            grass.val_min,
            grass.val_max,
            m.field_fraction,
            m.marking_points.len(),
            n_straight,
            m.groups.len() - n_straight
        );
        let ridge = gsr::field::ridge_pixels(&img, &grass, &FieldParams::default());
        // Dim the image so the overlay stands out.
        for p in img.pixels_mut() {
            p.0 = p.0.map(|c| c / 2);
        }
        let poly = &m.field_polygon;
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            line(
                &mut img,
                (a.x_px, a.y_px),
                (b.x_px, b.y_px),
                Rgb([255, 255, 0]),
            );
        }
        for q in ridge {
            dot(&mut img, q.x_px, q.y_px, 0, Rgb([0, 255, 0]));
        }
        for q in &m.marking_points {
            dot(&mut img, q.x_px, q.y_px, 0, Rgb([255, 0, 0]));
        }
        for (i, g) in m.groups.iter().enumerate() {
            let c = match g.kind {
                MarkingKind::Straight { .. } => palette[i % palette.len()],
                MarkingKind::Curved => Rgb([255, 0, 255 - (i * 40 % 200) as u8]),
            };
            for q in &g.points {
                dot(&mut img, q.x_px, q.y_px, 1, c);
            }
            if let MarkingKind::Straight { from, to } = g.kind {
                dot(&mut img, from.x_px, from.y_px, 3, Rgb([255, 255, 255]));
                dot(&mut img, to.x_px, to.y_px, 3, Rgb([255, 255, 255]));
            }
        }
        let name = Path::new(f)
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let parent = Path::new(f)
            .ancestors()
            .nth(if f.contains("/img1/") { 2 } else { 1 })
            .and_then(|p| p.file_name())
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        // FIELD_DBG_CROP=x,y,w,h saves only that part (to look at details).
        if let Ok(c) = std::env::var("FIELD_DBG_CROP") {
            let v: Vec<u32> = c.split(',').filter_map(|t| t.parse().ok()).collect();
            if let [x, y, w, h] = v[..] {
                img = image::imageops::crop_imm(&img, x, y, w, h).to_image();
            }
        }
        img.save(Path::new(out_dir).join(format!("{parent}_{name}.png")))?;
    }
    Ok(())
}
