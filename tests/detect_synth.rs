//! Detection and tracking against a rendered clip with known boxes and tracks, through the
//! real binary: `gsr detect` + `gsr eval-det`, `gsr track` + `gsr eval --space image`. One
//! small broadcast clip (40 frames, 960x540) is rendered once per test binary.

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::{gsr, render_clip};
use gsr::dataset::{list_frames, read_detection_file, read_labels, LABELS_FILE};
use gsr::detect::{ClipDetector, DetectParams};
use gsr::field::{GrassModel, GrassParams};
use gsr::synth::scene::Preset;

struct Clip {
    dir: tempfile::TempDir,
    seq: PathBuf,
}

fn clip() -> &'static Clip {
    static CLIP: OnceLock<Clip> = OnceLock::new();
    CLIP.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let seq = render_clip(&dir.path().join("gt"), 7, 40, 7, Preset::Broadcast);
        Clip { dir, seq }
    })
}

fn figure(json: &serde_json::Value, key: &str) -> f64 {
    json[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {json}"))
}

/// Detection on the small clip with the classical calibration. Measured on this clip (as
/// `gsr synth --frames 40 --size 960x540 --seed 7 --seq 7` renders it): F1 0.926 (precision
/// 0.966, recall 0.888), pitch error median 0.217 m; asserted with margin: F1 >= 0.80,
/// precision and recall >= 0.75, pitch error median <= 0.5 m.
#[test]
fn detect_command_finds_the_athletes_of_a_rendered_clip() {
    let c = clip();
    let out = c.dir.path().join("det");
    let r = gsr(&[
        "detect",
        c.seq.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--overlay",
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // One JSON (and overlay) per frame, in the documented format.
    let frames = list_frames(&c.seq).unwrap();
    for f in &frames {
        let stem = f.file_stem().unwrap().to_string_lossy().to_string();
        let d = read_detection_file(&out.join(format!("{stem}.json"))).unwrap();
        assert_eq!((d.width, d.height), (960, 540));
        assert_eq!(d.image, f.file_name().unwrap().to_string_lossy());
        assert!(out.join(format!("{stem}.png")).is_file());
        assert!(d.detections.iter().all(|x| x.role().is_some()), "{stem}");
        for det in &d.detections {
            assert!(det.w > 0.0 && det.h > 0.0 && (0.0..=1.0).contains(&det.score));
            assert!(det.x >= 0.0 && det.y >= 0.0 && det.x + det.w <= 960.0 + 1e-9);
            assert!(det.y + det.h <= 540.0 + 1e-9);
        }
    }
    let json = c.dir.path().join("det.json");
    let r = gsr(&[
        "eval-det",
        "--pred",
        out.to_str().unwrap(),
        "--gt",
        c.seq.to_str().unwrap(),
        "--roles",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let f1 = figure(&v, "f1");
    assert!(f1 >= 0.80, "F1 {f1}: {}", r.stdout);
    assert!(
        figure(&v, "precision") >= 0.75 && figure(&v, "recall") >= 0.75,
        "{}",
        r.stdout
    );
    let med = figure(&v, "pitch_error_median_m");
    assert!(med <= 0.5, "pitch error median {med} m");
    // Roles of the matched boxes, each frame read alone (one keeper per side, one main
    // referee, assistants). Measured on this clip: role accuracy 0.970 of 760 matched boxes,
    // players 0.989, referees 0.711 (32 of 45); asserted with margin.
    let roles = &v["roles"];
    let acc = figure(roles, "accuracy");
    assert!(acc >= 0.93, "role accuracy {acc}: {}", r.stdout);
    assert!(figure(&roles["recall"], "player") >= 0.95, "{}", r.stdout);
    assert!(figure(&roles["recall"], "referee") >= 0.5, "{}", r.stdout);
}

/// Tracking: image-space HOTA of `gsr track`'s predictions. Measured on this clip: HOTA 76.6,
/// MOTA 88.6, IDF1 94.2; asserted with margin: HOTA >= 65, IDF1 >= 80.
#[test]
fn track_command_writes_predictions_that_score_in_image_space() {
    let c = clip();
    let pred = c.dir.path().join("pred");
    let r = gsr(&[
        "track",
        c.seq.to_str().unwrap(),
        "--out",
        pred.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("SNGS-007"), "{}", r.stdout);
    let file = pred.join("SoccerNetGS-valid/gsr/SNGS-007.json");
    let preds = gsr::dataset::read_predictions(&file).unwrap();
    assert!(!preds.records.is_empty());
    // Every record has an image box, a pitch box and a player role without team or number.
    for rec in &preds.records {
        assert!(rec.bbox_image.is_some() && rec.bbox_pitch.is_some());
        assert_eq!(rec.attributes.role, gsr::state::Role::Player);
    }
    let json = c.dir.path().join("track.json");
    let r = gsr(&[
        "eval",
        "--gt",
        c.dir.path().join("gt").to_str().unwrap(),
        "--pred",
        pred.to_str().unwrap(),
        "--space",
        "image",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    // The report names the HOTA field "GS-HOTA" in both spaces; in image space it is plain
    // HOTA with box IoU.
    let hota = figure(&v["combined"], "GS-HOTA");
    let idf1 = figure(&v["combined"], "IDF1");
    assert!(hota >= 65.0, "HOTA {hota}: {}", r.stdout);
    assert!(idf1 >= 80.0, "IDF1 {idf1}: {}", r.stdout);
}

/// The library detector with the ground-truth cameras finds nearly every athlete of a frame
/// (measured 0.94 F1 at 1920x1080): at least 80% of the boxes of the clip's frames matched at
/// IoU 0.5, and at most 10% of the detections unmatched.
#[test]
fn detector_with_true_cameras_matches_the_ground_truth_boxes() {
    let c = clip();
    let labels = read_labels(&c.seq.join(LABELS_FILE)).unwrap();
    let frames = list_frames(&c.seq).unwrap();
    let imgs: Vec<image::RgbImage> = frames
        .iter()
        .step_by(4)
        .map(|f| gsr::dataset::read_frame(f).unwrap())
        .collect();
    let refs: Vec<&image::RgbImage> = imgs.iter().collect();
    let det = ClipDetector::new(
        GrassModel::fit(&refs, &GrassParams::default()).unwrap(),
        DetectParams::default(),
    );
    let (mut gt_n, mut tp, mut pred_n) = (0usize, 0usize, 0usize);
    for (k, img) in imgs.iter().enumerate() {
        let info = &labels.images[k * 4];
        let cam = labels
            .cameras
            .iter()
            .find(|c| c.image_id == info.image_id)
            .map(|c| c.parameters.clone())
            .unwrap();
        let dets = det.detect(img, Some(&cam));
        let gt: Vec<gsr::geom::ImageBox> = labels
            .persons
            .iter()
            .filter(|p| p.image_id == info.image_id && p.attributes.role != gsr::state::Role::Ball)
            .filter_map(|p| p.bbox_image.as_ref().map(|b| b.to_box()))
            .collect();
        gt_n += gt.len();
        pred_n += dets.len();
        let mut used = vec![false; dets.len()];
        for g in &gt {
            if let Some(j) = (0..dets.len())
                .filter(|&j| !used[j] && dets[j].image_box.iou(g) >= 0.5)
                .max_by(|&a, &b| {
                    dets[a]
                        .image_box
                        .iou(g)
                        .total_cmp(&dets[b].image_box.iou(g))
                })
            {
                used[j] = true;
                tp += 1;
            }
        }
        // Pitch positions come with the camera.
        assert!(dets.iter().all(|d| d.pitch.is_some()));
    }
    let recall = tp as f64 / gt_n as f64;
    let precision = tp as f64 / pred_n.max(1) as f64;
    assert!(recall >= 0.80, "recall {recall} ({tp} of {gt_n})");
    assert!(
        precision >= 0.90,
        "precision {precision} ({tp} of {pred_n})"
    );
}

/// Bad input: a corrupt frame is an error naming it (exit 2), and an image without a pitch
/// gets a detection file with no detections, not garbage.
#[test]
fn detect_rejects_corrupt_frames_and_finds_nothing_without_a_pitch() {
    let dir = tempfile::tempdir().unwrap();
    let frames = common::grey_frame_folder(dir.path());
    let out = dir.path().join("out");
    let run = |out: &Path| {
        gsr(&[
            "detect",
            frames.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
    };
    let r = run(&out);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let d = read_detection_file(&out.join("grey.json")).unwrap();
    assert!(d.detections.is_empty());
    std::fs::write(frames.join("broken.jpg"), b"\xff\xd8 not really").unwrap();
    let r = run(&out);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("broken.jpg"), "{}", r.stderr);
    let r = gsr(&[
        "detect",
        frames.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--min-score",
        "1.5",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--min-score"), "{}", r.stderr);
    // gsr track: the corrupt frame, a bad split and a bad frame rate are input errors.
    let pred = dir.path().join("pred");
    let track = |extra: &[&str]| {
        let mut args = vec![
            "track",
            frames.to_str().unwrap(),
            "--out",
            pred.to_str().unwrap(),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        gsr(&args)
    };
    let r = track(&[]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("broken.jpg"), "{}", r.stderr);
    std::fs::remove_file(frames.join("broken.jpg")).unwrap();
    let r = track(&["--split", "holiday"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    let r = track(&["--fps", "0"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("--fps"), "{}", r.stderr);
    // Without a pitch: a valid, empty prediction file.
    let r = track(&[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let preds =
        gsr::dataset::read_predictions(&pred.join("SoccerNetGS-valid/gsr/SNGS-001.json")).unwrap();
    assert!(preds.records.is_empty());
}
