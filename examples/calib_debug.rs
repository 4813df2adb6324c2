//! Calibration of single real frames for a look by eye:
//! `cargo run --release --example calib_debug -- OUT_DIR [--dfl HOMOGRAPHIES_JSON] IMAGE...`
//! writes `OUT_DIR/<name>.png`: the frame dimmed, the marking groups (straight in cyan with
//! white ends, curved in magenta), the camera found (yellow when accepted, red when refused)
//! and, with `--dfl`, the known homography's pitch model in green; and prints the fit figures
//! and the ground error over the visible pitch. Square frames (the stretched DFL sets) are
//! resized to 1920x1080 first, as `gsr eval-calib --dfl-keypoints` does.

use std::path::Path;

use gsr::calib::{calibrate_image, CalibParams, FrameEvidence, View};
use gsr::field::{GrassModel, GrassParams, MarkingKind};
use gsr::pitch::PitchClass;
use gsr::render::overlay::{draw_line, draw_pitch_model};
use image::{Rgb, RgbImage};
use nalgebra::{Matrix3, Vector3};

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

fn read_h(json: &serde_json::Value, key: &str) -> Option<Matrix3<f64>> {
    let rows = json["frames"][key]["H_model_m_to_img1920x1080"].as_array()?;
    let mut m = Matrix3::zeros();
    for (i, r) in rows.iter().enumerate() {
        for (j, v) in r.as_array()?.iter().enumerate() {
            m[(i, j)] = v.as_f64()?;
        }
    }
    // Corner origin, y towards the camera -> SoccerNet metres.
    Some(m * Matrix3::new(1.0, 0.0, 52.5, 0.0, 1.0, 34.0, 0.0, 0.0, 1.0))
}

fn apply(h: &Matrix3<f64>, x: f64, y: f64) -> Option<[f64; 2]> {
    let p = h * Vector3::new(x, y, 1.0);
    (p.z > 1e-9).then(|| [p.x / p.z, p.y / p.z])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut dfl: Option<serde_json::Value> = None;
    if let Some(i) = args.iter().position(|a| a == "--dfl") {
        let path = args.get(i + 1).ok_or("--dfl needs a file")?.clone();
        dfl = Some(serde_json::from_slice(&std::fs::read(path)?)?);
        args.drain(i..i + 2);
    }
    let Some((out_dir, files)) = args.split_first() else {
        eprintln!("usage: calib_debug OUT_DIR [--dfl HOMOGRAPHIES_JSON] IMAGE...");
        std::process::exit(2);
    };
    std::fs::create_dir_all(out_dir)?;
    let mut p = CalibParams::default();
    if let Ok(w) = std::env::var("GSR_WORK_WIDTH") {
        p.field.work_width_px = w.parse()?;
    }
    for f in files {
        let mut img = image::open(f)?.to_rgb8();
        if img.width() == img.height() {
            img = image::imageops::resize(&img, 1920, 1080, image::imageops::FilterType::Triangle);
        }
        let name = Path::new(f)
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let t = std::time::Instant::now();
        let calib = calibrate_image(&img, &p);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let grass = GrassModel::fit(&[&img], &GrassParams::default())?;
        let ev = FrameEvidence::of_image(&img, &grass, &p);
        let m = gsr::field::analyse_frame(&img, &grass, &p.field);
        let truth = dfl.as_ref().and_then(|d| read_h(d, &name));
        let cam = calib.camera.or(calib.refused);
        let mut err = None;
        if let (Some(h), Some(c)) = (truth.as_ref(), cam) {
            let view = View::new(c);
            let mut errs = Vec::new();
            for xi in -52..=52 {
                for yi in -34..=34 {
                    let (x, y) = (xi as f64, yi as f64);
                    let Some(q) = apply(h, x, y) else { continue };
                    if q[0] < 0.0 || q[1] < 0.0 || q[0] >= 1920.0 || q[1] >= 1080.0 {
                        continue;
                    }
                    errs.push(
                        view.pixel_to_ground(q)
                            .map(|g| ((g[0] - x).powi(2) + (g[1] - y).powi(2)).sqrt())
                            .unwrap_or(1e3),
                    );
                }
            }
            if !errs.is_empty() {
                err = Some(errs.iter().sum::<f64>() / errs.len() as f64);
            }
        }
        let disagree =
            cam.map(|c| gsr::calib::fit::field_disagreement(&View::new(c), &ev.field, &p.fit));
        let model = gsr::calib::Model::new();
        let visible = cam.map(|c| {
            let (v, w, h) = (View::new(c), img.width() as f64, img.height() as f64);
            (0..PitchClass::ALL.len())
                .filter(|&k| model.has_visible_samples(&v, k, w, h, 3))
                .count()
        });
        println!(
            "{name}: {:?} rms {:?} classes {} inliers {} ({:.2}) groups {} err {} field disagreement {} ({ms:.0} ms)",
            calib.status,
            calib
                .rms_px
                .map(|r| (r * 960.0 / img.width() as f64 * 100.0).round() / 100.0),
            calib.n_classes,
            calib.inliers,
            calib.inlier_fraction,
            ev.groups.len(),
            err.map(|e| format!("{e:.2} m")).unwrap_or("-".into()),
            disagree.map(|d| format!("{d:.3}")).unwrap_or("-".into()),
        );
        println!("  visible classes {visible:?}");
        let fp = p.fit.clone();
        if let Some(h) = truth.as_ref() {
            match gsr::calib::hypotheses::camera_from_homography(
                h,
                [960.0, 540.0],
                [960.0, 800.0],
                0.5,
            ) {
                Some(t) => {
                    let (s, _) =
                        gsr::calib::fit::score_camera(&model, &ev.groups, 1920, 1080, &t, &fp);
                    let refined = gsr::calib::refine_camera(
                        &model,
                        &ev.groups,
                        1920,
                        1080,
                        t,
                        gsr::calib::FreeParams {
                            position: true,
                            k1: true,
                        },
                        &fp,
                    );
                    let rs = refined.as_ref().map(|r| {
                        gsr::calib::fit::score_camera(
                            &model, &ev.groups, 1920, 1080, &r.params, &fp,
                        )
                        .0
                    });
                    let support: Vec<[f64; 2]> = ev
                        .points
                        .iter()
                        .flat_map(|o| o.points.iter().copied())
                        .collect();
                    let sup = |c: &gsr::calib::CameraParams| {
                        gsr::calib::fit::support_cost(
                            &model,
                            &ev.groups,
                            &support,
                            &ev.field,
                            (1920, 1080),
                            c,
                            &fp,
                        )
                    };
                    println!(
                        "  support: truth {:.4}, refined from it {:?}, found {:?}",
                        sup(&t),
                        refined.as_ref().map(|r| sup(&r.params)),
                        cam.map(|c| sup(&c))
                    );
                    println!(
                        "  truth camera score {s:.3} (refined from it {:?}, rms {:?}); truth pan {:.1} tilt {:.1} f {:.0} pos ({:.1}, {:.1}, {:.1})",
                        rs,
                        refined.map(|r| r.rms_px / 2.0),
                        t.pan_deg, t.tilt_deg, t.focal_px, t.position_m[0], t.position_m[1], t.position_m[2]
                    );
                }
                None => println!("  truth homography is no square-pixel camera"),
            }
        }
        if let Some(c) = cam {
            let (s, _) = gsr::calib::fit::score_camera(&model, &ev.groups, 1920, 1080, &c, &fp);
            println!("  found camera score {s:.3}");
            println!(
                "  camera pan {:.1} tilt {:.1} roll {:.1} f {:.0} pos ({:.1}, {:.1}, {:.1}) k1 {:.3}",
                c.pan_deg,
                c.tilt_deg,
                c.roll_deg,
                c.focal_px,
                c.position_m[0],
                c.position_m[1],
                c.position_m[2],
                c.k1
            );
        }
        for px in img.pixels_mut() {
            px.0 = px.0.map(|c| c / 2);
        }
        if let Some(h) = truth.as_ref() {
            for class in PitchClass::ALL {
                let pts: Vec<Option<[f64; 2]>> = class
                    .sample(0.5)
                    .into_iter()
                    .filter(|q| q.z_m == 0.0)
                    .map(|q| apply(h, q.x_m, q.y_m))
                    .collect();
                for s in pts.windows(2) {
                    if let (Some(a), Some(b)) = (s[0], s[1]) {
                        draw_line(&mut img, a, b, 2.0, Rgb([0, 255, 0]));
                    }
                }
            }
        }
        if let Some(c) = cam {
            let mut model = img.clone();
            draw_pitch_model(&mut model, &c.to_camera());
            // Tint: keep the model drawing, coloured by the verdict.
            let tint = if calib.camera.is_some() {
                Rgb([255, 230, 0])
            } else {
                Rgb([255, 40, 40])
            };
            for (a, b) in model.pixels().zip(img.pixels_mut()) {
                if a != b {
                    *b = tint;
                }
            }
        }
        println!(
            "  field {:.2} of the image, {} marking points",
            m.field_fraction,
            m.marking_points.len()
        );
        let poly = &m.field_polygon;
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            draw_line(
                &mut img,
                [a.x_px, a.y_px],
                [b.x_px, b.y_px],
                2.0,
                Rgb([60, 60, 255]),
            );
        }
        for q in &m.marking_points {
            dot(&mut img, q.x_px, q.y_px, 0, Rgb([255, 128, 0]));
        }
        for g in &m.groups {
            let c = match g.kind {
                MarkingKind::Straight { .. } => Rgb([0, 220, 255]),
                MarkingKind::Curved => Rgb([255, 0, 255]),
            };
            for q in &g.points {
                dot(&mut img, q.x_px, q.y_px, 1, c);
            }
            if let MarkingKind::Straight { from, to } = g.kind {
                dot(&mut img, from.x_px, from.y_px, 3, Rgb([255, 255, 255]));
                dot(&mut img, to.x_px, to.y_px, 3, Rgb([255, 255, 255]));
            }
        }
        let small = image::imageops::resize(
            &img,
            img.width().min(960),
            (img.height() as f64 * img.width().min(960) as f64 / img.width() as f64) as u32,
            image::imageops::FilterType::Triangle,
        );
        small.save(Path::new(out_dir).join(format!("{name}.png")))?;
    }
    Ok(())
}
