//! `gsr eval-calib`: SoccerNet calibration accuracy@5/10/20 px, completeness and final score,
//! for line-annotation folders (the solver alone, or with the classes removed), for synthetic
//! or SoccerNet sequences (the full calibration), and the ground error in metres where a true
//! camera or homography is known.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use rayon::prelude::*;

use super::Failure;
use std::collections::HashMap;

use indicatif::{ProgressBar, ProgressStyle};

use gsr::calib::{
    calibrate_image, fit_camera_best_labelling, named_observations, CalibParams, FitParams,
    FrameStatus, Model, Observation, View,
};
use gsr::dataset::{
    list_frames, read_frame, read_labels, read_line_annotations, write_atomic, ImageInfo,
    LineAnnotations, PersonRecord, PitchAnnotation, LABELS_FILE,
};
use gsr::eval::calibration::{
    mean_median, mirror_labels, quantile, scale_points, CalibScores, EVAL_HEIGHT, EVAL_WIDTH,
};
use gsr::pipeline::calibration::{calibrate_files, FrameOptions};
use gsr::state::Role;
use image::RgbImage;
use nalgebra::{Matrix3, Vector3};

#[derive(Args, Debug)]
pub struct EvalCalibArgs {
    /// A folder of SoccerNet line-annotation JSONs: fit a camera to each from its points.
    #[arg(long)]
    lines: Option<PathBuf>,
    /// With --lines: remove the class names first (classification + solver).
    #[arg(long)]
    unlabelled: bool,
    /// SoccerNet-GSR sequence folders (synthetic or real): calibrate their frames and score
    /// against their pitch annotations, plus the ground error at the athletes' feet.
    #[arg(long, num_args = 1..)]
    gt: Vec<PathBuf>,
    /// WorldCup 2014 ground-truth files (`16.gt.json`: image and exact homography): ground
    /// error of the calibrated image over the visible pitch.
    #[arg(long, num_args = 1..)]
    wc14_gt: Vec<PathBuf>,
    /// A DFL keypoint folder (`homographies_105x68.json` and `images/`): ground error of each
    /// frame (stretched back to 1920x1080) over the visible pitch.
    #[arg(long)]
    dfl_keypoints: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Also print true positives, false positives and false negatives per class at 5 px.
    #[arg(long)]
    per_class: bool,
    /// Evaluate at most this many files (in name order).
    #[arg(long)]
    limit: Option<usize>,
    /// Write the figures to this JSON file (keys acc@5, acc@10, acc@20, completeness, final,
    /// and ground_error_mean_m / ground_error_median_m where known).
    #[arg(long)]
    json: Option<PathBuf>,
}

pub fn run(a: EvalCalibArgs) -> Result<(), Failure> {
    if !a.wc14_gt.is_empty() || a.dfl_keypoints.is_some() {
        let mut cases: Vec<KnownCase> = Vec::new();
        for f in &a.wc14_gt {
            cases.push(wc14_case(f)?);
        }
        if let Some(d) = &a.dfl_keypoints {
            cases.extend(dfl_cases(d)?);
        }
        return eval_known(&cases, a.json.as_deref());
    }
    if !a.gt.is_empty() {
        let mut total = CalibScores::default();
        for seq in &a.gt {
            let s = eval_sequence(seq, a.quiet)?;
            total.merge(&s);
        }
        let what =
            a.gt.iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ");
        return print_and_write(&total, &what, a.json.as_deref(), a.per_class);
    }
    let Some(dir) = &a.lines else {
        return Err(Failure::Input(anyhow::anyhow!(
            "give --lines DIR or --gt SEQ..."
        )));
    };
    let scores = eval_lines(dir, a.unlabelled, a.limit)?;
    print_and_write(
        &scores,
        &format!(
            "{} ({})",
            dir.display(),
            if a.unlabelled {
                "unlabelled"
            } else {
                "labelled"
            }
        ),
        a.json.as_deref(),
        a.per_class,
    )
}

fn json_files(dir: &Path) -> Result<Vec<PathBuf>, Failure> {
    let rd = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot read folder", dir.display()))
        .map_err(Failure::Input)?;
    let mut files: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Failure::Input(anyhow::anyhow!(
            "{}: no .json files",
            dir.display()
        )));
    }
    Ok(files)
}

pub(super) fn eval_lines(
    dir: &Path,
    unlabelled: bool,
    limit: Option<usize>,
) -> Result<CalibScores, Failure> {
    let mut files = json_files(dir)?;
    if let Some(n) = limit {
        files.truncate(n);
    }
    let model = Model::new();
    let params = FitParams::annotated_lines();
    let per: Vec<CalibScores> = files
        .par_iter()
        .map(|f| -> Result<CalibScores, Failure> {
            let lines = read_line_annotations(f).map_err(|e| Failure::Input(e.into()))?;
            // Pixels at 960x540; names outside the 26 classes are not used for fitting.
            let px = scale_points(&lines, EVAL_WIDTH, EVAL_HEIGHT);
            // With class names, also the mirrored names (as sn-calibration's
            // `symetric_classes` gives them, the labelling the metric scores against beside
            // the given one): six wrong frames of sn22_lines, reverse-angle views among
            // them, gained 23-75 points with it, none lost (acc@5 92.59% -> 92.79%,
            // principal point fixed). The geometric
            // half-turn of every class instead (`PitchClass::mirror`, which pairs the goal
            // posts the other way) also won on frames fitted right, as their main-side
            // twin, whose posts the metric then counts wrong (91.93% against 93.90%).
            let labellings: Vec<Vec<Observation>> = if unlabelled {
                vec![named_observations(&px, false)]
            } else {
                vec![
                    named_observations(&px, true),
                    named_observations(&mirror_labels(&px), true),
                ]
            };
            let fit =
                fit_camera_best_labelling(&model, &labellings, EVAL_WIDTH, EVAL_HEIGHT, &params);
            let cam = fit.map(|f| f.params.to_camera());
            let mut s = CalibScores::default();
            s.add(&px, cam.as_ref());
            Ok(s)
        })
        .collect::<Result<_, _>>()?;
    let mut total = CalibScores::default();
    for s in &per {
        total.merge(s);
    }
    Ok(total)
}

/// Calibrates a SoccerNet-GSR sequence and scores it against its annotations.
fn eval_sequence(seq: &Path, quiet: bool) -> Result<CalibScores, Failure> {
    let labels = read_labels(&seq.join(LABELS_FILE)).map_err(|e| Failure::Input(e.into()))?;
    let frames = list_frames(seq).map_err(|e| Failure::Input(e.into()))?;
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(frames.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} calibrating [{bar:40}] {pos}/{len} frames {per_sec} eta {eta}",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    let calibs = calibrate_files(
        &frames,
        &CalibParams::default(),
        FrameOptions::default(),
        &|n| bar.set_position(n),
    )
    .map_err(|e| Failure::Input(e.into()))?;
    bar.finish_and_clear();
    let by_name: HashMap<&str, &ImageInfo> = labels
        .images
        .iter()
        .map(|i| (i.file_name.as_str(), i))
        .collect();
    let pitch: HashMap<&str, &PitchAnnotation> = labels
        .pitches
        .iter()
        .map(|p| (p.image_id.as_str(), p))
        .collect();
    let mut persons: HashMap<&str, Vec<&PersonRecord>> = HashMap::new();
    for p in &labels.persons {
        persons.entry(p.image_id.as_str()).or_default().push(p);
    }
    let mut scores = CalibScores::default();
    for (f, c) in frames.iter().zip(calibs.iter().map(|c| &c.calib)) {
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let Some(info) = by_name.get(name.as_str()) else {
            return Err(Failure::Input(anyhow::anyhow!(
                "{}: frame {name} is not among the images of {}",
                seq.display(),
                LABELS_FILE
            )));
        };
        if let Some(pa) = pitch.get(info.image_id.as_str()) {
            let mut norm: LineAnnotations = pa
                .lines
                .iter()
                .map(|(k, v)| (k.name().to_string(), v.iter().map(|p| [p.x, p.y]).collect()))
                .collect();
            for (k, v) in &pa.other_lines {
                norm.insert(k.clone(), v.iter().map(|p| [p.x, p.y]).collect());
            }
            // Each axis scaled to 960x540 on its own, as the annotations are.
            let cam = c.camera.map(|k| {
                k.to_camera().rescaled(
                    EVAL_WIDTH as f64 / c.width as f64,
                    EVAL_HEIGHT as f64 / c.height as f64,
                )
            });
            scores.add(&scale_points(&norm, EVAL_WIDTH, EVAL_HEIGHT), cam.as_ref());
        }
        if let Some(est) = c.camera {
            let view = View::new(est);
            for p in persons.get(info.image_id.as_str()).into_iter().flatten() {
                let (Some(b), Some(truth)) = (&p.bbox_image, &p.bbox_pitch) else {
                    continue;
                };
                if p.attributes.role == Role::Ball {
                    continue;
                }
                let foot = [b.x + b.w / 2.0, b.y + b.h];
                let err = match view.pixel_to_ground(foot) {
                    Some(g) => ((g[0] - truth.x_bottom_middle).powi(2)
                        + (g[1] - truth.y_bottom_middle).powi(2))
                    .sqrt(),
                    None => f64::INFINITY,
                };
                scores.ground_errors_m.push(err);
            }
        }
    }
    Ok(scores)
}

/// A real image with a known homography (SoccerNet pitch metres -> pixels of `image`).
struct KnownCase {
    name: String,
    image: RgbImage,
    h: Matrix3<f64>,
}

fn read_json(path: &Path) -> Result<serde_json::Value, Failure> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("{}: cannot read", path.display()))
        .map_err(Failure::Input)?;
    serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: invalid JSON", path.display()))
        .map_err(Failure::Input)
}

fn matrix_field(v: &serde_json::Value, file: &Path, field: &str) -> Result<Matrix3<f64>, Failure> {
    let bad = || {
        Failure::Input(anyhow::anyhow!(
            "{}: {field} must be a 3x3 array of numbers",
            file.display()
        ))
    };
    let rows = v.get(field).and_then(|r| r.as_array()).ok_or_else(bad)?;
    if rows.len() != 3 {
        return Err(bad());
    }
    let mut m = Matrix3::zeros();
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array().filter(|r| r.len() == 3).ok_or_else(bad)?;
        for (j, x) in r.iter().enumerate() {
            m[(i, j)] = x.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
        }
    }
    Ok(m)
}

/// `16.gt.json`: `H_world_m_to_image_1280x720` in the WorldCup 2014 convention (x in [0, 105],
/// y in [0, 68] growing away from the camera): x_sn = x - 52.5, y_sn = 34 - y.
fn wc14_case(file: &Path) -> Result<KnownCase, Failure> {
    let v = read_json(file)?;
    let h_wc = matrix_field(&v, file, "H_world_m_to_image_1280x720")?;
    let stem = file
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("")
        .trim_end_matches(".gt.json");
    let dir = file.parent().unwrap_or(Path::new("."));
    let image_path = [format!("{stem}.jpg"), format!("{stem}.png")]
        .iter()
        .map(|n| dir.join(n))
        .find(|p| p.exists())
        .ok_or_else(|| {
            Failure::Input(anyhow::anyhow!(
                "{}: no {stem}.jpg beside it",
                file.display()
            ))
        })?;
    let image = read_frame(&image_path).map_err(|e| Failure::Input(e.into()))?;
    if (image.width(), image.height()) != (1280, 720) {
        return Err(Failure::Input(anyhow::anyhow!(
            "{}: expected a 1280x720 image",
            image_path.display()
        )));
    }
    let t = Matrix3::new(1.0, 0.0, 52.5, 0.0, -1.0, 34.0, 0.0, 0.0, 1.0);
    Ok(KnownCase {
        name: image_path.display().to_string(),
        image,
        h: h_wc * t,
    })
}

/// DFL keypoint frames: `H_model_m_to_img1920x1080` with the origin at a corner of the left goal
/// line and y towards the camera (x_sn = x - 52.5, y_sn = y - 34); the 640x640 images are
/// stretched 1920x1080 frames and are stretched back.
fn dfl_cases(dir: &Path) -> Result<Vec<KnownCase>, Failure> {
    let file = dir.join("homographies_105x68.json");
    let v = read_json(&file)?;
    let frames = v
        .get("frames")
        .and_then(|f| f.as_object())
        .ok_or_else(|| Failure::Input(anyhow::anyhow!("{}: no frames object", file.display())))?;
    let t = Matrix3::new(1.0, 0.0, 52.5, 0.0, 1.0, 34.0, 0.0, 0.0, 1.0);
    let mut out = Vec::new();
    for (key, f) in frames {
        let h = matrix_field(f, &file, "H_model_m_to_img1920x1080")?;
        let path = dir.join("images").join(format!("{key}.jpg"));
        let img = read_frame(&path).map_err(|e| Failure::Input(e.into()))?;
        let image =
            image::imageops::resize(&img, 1920, 1080, image::imageops::FilterType::Triangle);
        out.push(KnownCase {
            name: path.display().to_string(),
            image,
            h: h * t,
        });
    }
    Ok(out)
}

/// Ground error over the visible pitch: pitch points every metre whose true image is inside the
/// frame, mapped back to the pitch with the estimated camera.
fn eval_known(cases: &[KnownCase], json: Option<&Path>) -> Result<(), Failure> {
    let params = CalibParams::default();
    let rows: Vec<serde_json::Value> = cases
        .par_iter()
        .map(|c| {
            let calib = calibrate_image(&c.image, &params);
            let (w, h) = (c.image.width() as f64, c.image.height() as f64);
            let mut row = serde_json::json!({ "image": c.name });
            row["fit_rms_px"] = calib.rms_px.map(|r| r * 960.0 / w).into();
            row["n_classes"] = calib.n_classes.into();
            row["inliers"] = calib.inliers.into();
            row["inlier_fraction"] = calib.inlier_fraction.into();
            if let FrameStatus::Rejected { reason } = &calib.status {
                row["status"] = "rejected".into();
                row["reason"] = reason.clone().into();
            }
            match calib.camera.or(calib.refused) {
                None => {}
                Some(cam) => {
                    let view = View::new(cam);
                    // The homography's overall sign is free: make the visible pitch positive.
                    let hm = if (c.h * Vector3::new(0.0, 0.0, 1.0)).z < 0.0 {
                        -c.h
                    } else {
                        c.h
                    };
                    let mut errs = Vec::new();
                    for xi in -52..=52 {
                        for yi in -34..=34 {
                            let (x, y) = (xi as f64, yi as f64);
                            let p = hm * Vector3::new(x, y, 1.0);
                            if p.z <= 0.0 {
                                continue;
                            }
                            let (u, v) = (p.x / p.z, p.y / p.z);
                            if !(0.0..w).contains(&u) || !(0.0..h).contains(&v) {
                                continue;
                            }
                            let e = view
                                .pixel_to_ground([u, v])
                                .map(|g| ((g[0] - x).powi(2) + (g[1] - y).powi(2)).sqrt())
                                .unwrap_or(f64::INFINITY);
                            errs.push(e);
                        }
                    }
                    let (mean, median) = mean_median(&errs).unwrap_or((f64::NAN, f64::NAN));
                    if calib.camera.is_some() {
                        row["status"] = "ok".into();
                        row["ground_error_mean_m"] = mean.into();
                        row["ground_error_median_m"] = median.into();
                        row["points"] = errs.len().into();
                    } else {
                        // The refused camera's error: how right the refusal was.
                        row["refused_ground_error_mean_m"] = mean.into();
                    }
                }
            }
            row
        })
        .collect();
    println!("ground error over the visible pitch (true homography known)");
    for r in &rows {
        match r["status"].as_str() {
            Some("ok") => println!(
                "  {:<60} mean {:.3} m, median {:.3} m ({} points)",
                r["image"].as_str().unwrap_or(""),
                r["ground_error_mean_m"].as_f64().unwrap_or(f64::NAN),
                r["ground_error_median_m"].as_f64().unwrap_or(f64::NAN),
                r["points"]
            ),
            _ => println!(
                "  {:<60} rejected: {}",
                r["image"].as_str().unwrap_or(""),
                r["reason"].as_str().unwrap_or("")
            ),
        }
    }
    let ok: Vec<&serde_json::Value> = rows.iter().filter(|r| r["status"] == "ok").collect();
    let means: Vec<f64> = ok
        .iter()
        .filter_map(|r| r["ground_error_mean_m"].as_f64())
        .collect();
    let medians: Vec<f64> = ok
        .iter()
        .filter_map(|r| r["ground_error_median_m"].as_f64())
        .collect();
    let mut obj = serde_json::json!({
        "images": rows.len(),
        "completeness": if rows.is_empty() { 0.0 } else { ok.len() as f64 / rows.len() as f64 },
        "per_image": rows,
    });
    if !means.is_empty() {
        obj["ground_error_mean_m"] = (means.iter().sum::<f64>() / means.len() as f64).into();
        obj["ground_error_median_m"] = mean_median(&medians)
            .map(|m| m.1)
            .unwrap_or(f64::NAN)
            .into();
    }
    if let Some(path) = json {
        let bytes = serde_json::to_vec_pretty(&obj).map_err(|e| Failure::Internal(e.into()))?;
        write_atomic(path, &bytes).map_err(|e| Failure::Input(e.into()))?;
    }
    Ok(())
}

fn print_and_write(
    s: &CalibScores,
    what: &str,
    json: Option<&Path>,
    per_class: bool,
) -> Result<(), Failure> {
    let acc = s.accuracy();
    println!("calibration: {what}");
    println!("  images        {}", s.images);
    println!("  completeness  {:.2}%", 100.0 * s.completeness());
    println!("  acc@5         {:.2}%", 100.0 * acc[0]);
    println!("  acc@10        {:.2}%", 100.0 * acc[1]);
    println!("  acc@20        {:.2}%", 100.0 * acc[2]);
    println!("  final         {:.2}%", 100.0 * s.final_score());
    if per_class {
        println!(
            "  {:<26} {:>6} {:>6} {:>6}",
            "class (5 px)", "TP", "FP", "FN"
        );
        for (k, v) in &s.per_class {
            println!("  {:<26} {:>6} {:>6} {:>6}", k, v[0], v[1], v[2]);
        }
    }
    let mut obj = serde_json::json!({
        "images": s.images,
        "acc@5": acc[0],
        "acc@10": acc[1],
        "acc@20": acc[2],
        "completeness": s.completeness(),
        "final": s.final_score(),
    });
    if let Some((mean, median)) = mean_median(&s.ground_errors_m) {
        let p95 = quantile(&s.ground_errors_m, 0.95).unwrap_or(f64::NAN);
        println!(
            "  ground error  mean {mean:.3} m, median {median:.3} m, p95 {p95:.3} m ({} points)",
            s.ground_errors_m.len()
        );
        obj["ground_error_mean_m"] = mean.into();
        obj["ground_error_median_m"] = median.into();
        obj["ground_error_p95_m"] = p95.into();
    }
    if let Some(path) = json {
        let bytes = serde_json::to_vec_pretty(&obj).map_err(|e| Failure::Internal(e.into()))?;
        write_atomic(path, &bytes).map_err(|e| Failure::Input(e.into()))?;
    }
    Ok(())
}
