//! Calibration against rendered clips with known cameras, and the `calib` / `eval-calib`
//! commands run as the real binary. One small broadcast clip is rendered once per test binary.

mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

use common::gsr;
use gsr::calib::{CalibParams, FrameStatus, View};
use gsr::dataset::{list_frames, read_labels, Labels, LABELS_FILE};
use gsr::eval::calibration::{
    mean_median, projected_polylines, quantile, scale_points, CalibScores,
};
use gsr::geom::WorldPoint;
use gsr::pipeline::calibration::calibrate_files;
use gsr::state::Role;
use gsr::synth::scene::Preset;

struct Clip {
    _dir: tempfile::TempDir,
    seq: PathBuf,
    labels: Labels,
}

fn clip() -> &'static Clip {
    static CLIP: OnceLock<Clip> = OnceLock::new();
    CLIP.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let seq = common::render_clip(dir.path(), 4, 12, 5, Preset::Broadcast);
        let labels = read_labels(&seq.join(LABELS_FILE)).unwrap();
        Clip {
            _dir: dir,
            seq,
            labels,
        }
    })
}

/// The issue's synthetic targets, checked on this small clip: accuracy@5 >= 90%, completeness
/// >= 95%, athletes' feet within 0.3 m (median) and 1.5 m (95th percentile).
#[test]
fn calibrated_clip_meets_the_accuracy_targets() {
    let c = clip();
    let frames = list_frames(&c.seq).unwrap();
    let calibs: Vec<_> = calibrate_files(
        &frames,
        &CalibParams::default(),
        Default::default(),
        &|_| {},
    )
    .unwrap()
    .into_iter()
    .map(|c| c.calib)
    .collect();
    assert_eq!(calibs.len(), frames.len());
    let mut scores = CalibScores::default();
    let mut feet = Vec::new();
    for (f, cal) in frames.iter().zip(&calibs) {
        let name = f.file_name().unwrap().to_str().unwrap();
        let img = c
            .labels
            .images
            .iter()
            .find(|i| i.file_name == name)
            .unwrap();
        let pitch = c
            .labels
            .pitches
            .iter()
            .find(|p| p.image_id == img.image_id)
            .unwrap();
        let norm = pitch
            .lines
            .iter()
            .map(|(k, v)| (k.name().to_string(), v.iter().map(|p| [p.x, p.y]).collect()))
            .collect();
        let cam = cal
            .camera
            .map(|k| k.scaled(960.0 / img.width as f64).to_camera());
        scores.add(&scale_points(&norm, 960, 540), cam.as_ref());
        let Some(est) = cal.camera else { continue };
        let view = View::new(est);
        for p in c
            .labels
            .persons
            .iter()
            .filter(|p| p.image_id == img.image_id)
        {
            let (Some(b), Some(t)) = (&p.bbox_image, &p.bbox_pitch) else {
                continue;
            };
            if p.attributes.role == Role::Ball {
                continue;
            }
            let g = view
                .pixel_to_ground([b.x + b.w / 2.0, b.y + b.h])
                .expect("feet are on the ground");
            feet.push(
                ((g[0] - t.x_bottom_middle).powi(2) + (g[1] - t.y_bottom_middle).powi(2)).sqrt(),
            );
        }
    }
    assert!(
        scores.completeness() >= 0.95,
        "completeness {}",
        scores.completeness()
    );
    assert!(scores.accuracy()[0] >= 0.9, "acc@5 {:?}", scores.accuracy());
    let (_, median) = mean_median(&feet).unwrap();
    let p95 = quantile(&feet, 0.95).unwrap();
    assert!(feet.len() > 100);
    assert!(
        median <= 0.3 && p95 <= 1.5,
        "feet median {median} p95 {p95}"
    );
}

#[test]
fn calib_command_writes_a_camera_and_homography_per_image() {
    let c = clip();
    let out = tempfile::tempdir().unwrap();
    let r = gsr(&[
        "calib",
        c.seq.to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
        "--overlay",
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let first = &c.labels.images[0];
    let stem = first.file_name.trim_end_matches(".jpg");
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join(format!("{stem}.json"))).unwrap())
            .unwrap();
    assert_eq!(v["status"], "ok", "{v}");
    assert_eq!(v["width"], 960);
    assert!(out.path().join(format!("{stem}.png")).exists());
    // The written homography maps pitch points where the true camera does (within 3 px, away
    // from the lens-distorted edges).
    let truth = &c
        .labels
        .cameras
        .iter()
        .find(|k| k.image_id == first.image_id)
        .unwrap()
        .parameters;
    let h: Vec<Vec<f64>> = serde_json::from_value(v["homography_pitch_to_image"].clone()).unwrap();
    let cam: gsr::geom::Camera = serde_json::from_value(v["camera"].clone()).unwrap();
    let mut checked = 0;
    for x in (-50..=50).step_by(5) {
        for y in (-30..=30).step_by(5) {
            let Some(t) = truth.project(WorldPoint::new(x as f64, y as f64, 0.0)) else {
                continue;
            };
            if (t.x_px - 480.0).abs() > 300.0 || (t.y_px - 270.0).abs() > 200.0 {
                continue;
            }
            let w = h[2][0] * x as f64 + h[2][1] * y as f64 + h[2][2];
            let (u, vv) = (
                (h[0][0] * x as f64 + h[0][1] * y as f64 + h[0][2]) / w,
                (h[1][0] * x as f64 + h[1][1] * y as f64 + h[1][2]) / w,
            );
            let e = cam
                .project(WorldPoint::new(x as f64, y as f64, 0.0))
                .unwrap();
            assert!(
                (e.x_px - t.x_px).abs() < 3.0 && (e.y_px - t.y_px).abs() < 3.0,
                "camera at ({x},{y})"
            );
            // The homography is the undistorted ground mapping: close to the camera near the centre.
            assert!(
                (u - e.x_px).abs() < 6.0 && (vv - e.y_px).abs() < 6.0,
                "homography at ({x},{y})"
            );
            checked += 1;
        }
    }
    assert!(checked >= 5);
}

#[test]
fn eval_calib_scores_a_sequence_and_writes_json() {
    let c = clip();
    let out = tempfile::tempdir().unwrap();
    let json = out.path().join("calib.json");
    let r = gsr(&[
        "eval-calib",
        "--gt",
        c.seq.to_str().unwrap(),
        "--quiet",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    for k in [
        "acc@5",
        "acc@10",
        "acc@20",
        "completeness",
        "final",
        "ground_error_mean_m",
        "ground_error_median_m",
    ] {
        assert!(v[k].is_number(), "{k} missing in {v}");
    }
    assert!(v["acc@5"].as_f64().unwrap() >= 0.9, "{v}");
    assert!(v["completeness"].as_f64().unwrap() >= 0.95, "{v}");
    assert!(v["ground_error_median_m"].as_f64().unwrap() <= 0.3, "{v}");
}

#[test]
fn images_without_a_pitch_are_rejected_and_corrupt_ones_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let frames = common::grey_frame_folder(dir.path());
    let mut state = 7u32;
    let noise = image::RgbImage::from_fn(320, 180, |_, _| {
        state = state.wrapping_mul(1664525).wrapping_add(1013904223);
        image::Rgb([(state >> 24) as u8, (state >> 16) as u8, (state >> 8) as u8])
    });
    noise.save(frames.join("noise.png")).unwrap();
    let out = dir.path().join("out");
    let r = gsr(&[
        "calib",
        frames.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for stem in ["grey", "noise"] {
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join(format!("{stem}.json"))).unwrap())
                .unwrap();
        assert_eq!(v["status"], "rejected", "{stem}: {v}");
        assert!(v["reason"].as_str().is_some_and(|s| !s.is_empty()));
        assert!(v.get("camera").is_none() && v.get("homography_pitch_to_image").is_none());
    }
    std::fs::write(frames.join("broken.jpg"), b"\xff\xd8 not really").unwrap();
    let r = gsr(&[
        "calib",
        frames.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("broken.jpg"), "{}", r.stderr);
}

/// Line annotations made by projecting the model with known cameras: the solver alone scores
/// 100% at 5 px, and with the class names removed at least 90% of the images.
#[test]
fn eval_calib_lines_labelled_and_unlabelled() {
    let dir = tempfile::tempdir().unwrap();
    let lines = dir.path().join("lines");
    std::fs::create_dir_all(&lines).unwrap();
    let mut n = 0;
    for (i, (pan, tilt, fov)) in [
        (-30.0, 74.0, 40.0),
        (25.0, 75.0, 35.0),
        (0.0, 72.0, 55.0),
        (35.0, 77.0, 25.0),
        (-20.0, 76.0, 30.0),
    ]
    .iter()
    .enumerate()
    {
        let f = 480.0 / (f64::to_radians(*fov) / 2.0).tan();
        let cam =
            gsr::geom::Camera::with_angles(*pan, *tilt, 0.0, f, [480.0, 270.0], [1.0, 56.0, -16.0]);
        // The annotation: every third point of each class as the metric itself projects it.
        let mut doc = serde_json::Map::new();
        for (class, pts) in projected_polylines(&cam, 960, 540, 0.9) {
            let pts: Vec<serde_json::Value> = pts
                .iter()
                .step_by(3)
                .map(|q| serde_json::json!({"x": q[0] / 959.0, "y": q[1] / 539.0}))
                .collect();
            doc.insert(class, pts.into());
        }
        std::fs::write(
            lines.join(format!("{i:05}.json")),
            serde_json::to_vec(&doc).unwrap(),
        )
        .unwrap();
        n += 1;
    }
    let json = dir.path().join("l.json");
    let r = gsr(&[
        "eval-calib",
        "--lines",
        lines.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(v["images"], n);
    assert_eq!(v["acc@5"], 1.0, "{v}");
    let r = gsr(&[
        "eval-calib",
        "--lines",
        lines.to_str().unwrap(),
        "--unlabelled",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert!(v["acc@5"].as_f64().unwrap() >= 0.9, "{v}");
    // A malformed file is an input error naming it and the field.
    std::fs::write(
        lines.join("zzz.json"),
        r#"{"Side line top": [{"x": "a", "y": 0.2}]}"#,
    )
    .unwrap();
    let r = gsr(&["eval-calib", "--lines", lines.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("zzz.json") && r.stderr.contains("[0].x"),
        "{}",
        r.stderr
    );
}

#[test]
fn rejected_frames_have_a_reason_in_the_library_too() {
    let img = image::RgbImage::from_pixel(200, 120, image::Rgb([30, 120, 40]));
    let c = gsr::calib::calibrate_image(&img, &CalibParams::default());
    assert!(c.camera.is_none());
    match c.status {
        FrameStatus::Rejected { reason } => assert!(!reason.is_empty()),
        other => panic!("an all-grass image must be rejected, got {other:?}"),
    }
}

/// `gsr real-report` on a folder laid out like `../shared/realdata` with one source, a rendered
/// 1280x720 frame as `wc14/16.jpg` and its true homography in the WorldCup 2014 convention:
/// the figure is measured, written as JSON, and held against floors (a floor it misses fails
/// with exit 1 naming the figure). Without the folder the command says so (exit 2).
#[test]
fn real_report_measures_and_holds_floors() {
    let dir = tempfile::tempdir().unwrap();
    let seq = common::render_clip_sized(dir.path(), 9, 1, 3, Preset::Broadcast, (1280, 720));
    let labels = read_labels(&seq.join(LABELS_FILE)).unwrap();
    let cam = &labels.cameras[0].parameters;
    let h = cam.ground_homography().unwrap();
    let m = h.pitch_to_image_matrix();
    // SoccerNet metres from WorldCup 2014 ones: x_sn = x - 52.5, y_sn = 34 - y.
    let t = nalgebra::Matrix3::new(1.0, 0.0, -52.5, 0.0, -1.0, 34.0, 0.0, 0.0, 1.0);
    let h_wc = m * t;
    let data = dir.path().join("realdata");
    std::fs::create_dir_all(data.join("wc14")).unwrap();
    std::fs::write(data.join("README.md"), "test material\n").unwrap();
    std::fs::copy(
        list_frames(&seq).unwrap()[0].clone(),
        data.join("wc14/16.jpg"),
    )
    .unwrap();
    let rows: Vec<Vec<f64>> = (0..3)
        .map(|r| (0..3).map(|c| h_wc[(r, c)]).collect())
        .collect();
    std::fs::write(
        data.join("wc14/16.gt.json"),
        serde_json::to_vec(&serde_json::json!({ "H_world_m_to_image_1280x720": rows })).unwrap(),
    )
    .unwrap();
    let floors = dir.path().join("floors.json");
    std::fs::write(
        &floors,
        r#"{"wc14_16.calibrated": {"min": 1}, "wc14_16.mean_m": {"max": 0.3}}"#,
    )
    .unwrap();
    let json = dir.path().join("report.json");
    let d = data.to_str().unwrap();
    let run = gsr(&[
        "real-report",
        "--data",
        d,
        "--only",
        "wc14",
        "--json",
        json.to_str().unwrap(),
        "--floors",
        floors.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}{}", run.stdout, run.stderr);
    assert!(
        run.stdout.contains("wc14/16.jpg: mean ground error"),
        "{}",
        run.stdout
    );
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let err = doc["figures"]["wc14_16.mean_m"].as_f64().unwrap();
    assert!(err < 0.3, "{err}");
    // A floor above the figure fails and names it.
    std::fs::write(&floors, r#"{"wc14_16.mean_m": {"max": 0.0001}}"#).unwrap();
    let run = gsr(&[
        "real-report",
        "--data",
        d,
        "--only",
        "wc14",
        "--floors",
        floors.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
    assert!(run.stderr.contains("wc14_16.mean_m"), "{}", run.stderr);
    // No material: a clear error naming the folder.
    let missing = dir.path().join("nothing-here");
    let run = gsr(&["real-report", "--data", missing.to_str().unwrap()]);
    assert_eq!(run.code, 2);
    assert!(run.stderr.contains("nothing-here"), "{}", run.stderr);
}
