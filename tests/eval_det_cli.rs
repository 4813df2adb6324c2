//! `gsr eval-det` through the real binary on hand-made fixtures: exact counts against a
//! SoccerNet-GSR sequence (one and several) and a YOLO folder, and bad input (exit code 2 with
//! the file or image named).

mod common;

use std::path::{Path, PathBuf};

use common::gsr;
use gsr::dataset::{
    write_detection_file, write_labels, BboxImage, BboxPitch, DetectionFile, DetectionRecord,
    ImageInfo, JsonScalar, Labels, PersonRecord, RecordAttributes, SequenceInfo, LABELS_FILE,
};
use gsr::geom::{ImageBox, PitchPoint};
use gsr::state::{Role, Team};
use serde_json::Value;

fn image(n: u32, person: bool) -> ImageInfo {
    ImageInfo {
        image_id: format!("1001{n:06}"),
        file_name: format!("{n:06}.jpg"),
        width: 1920,
        height: 1080,
        is_labeled: true,
        has_labeled_person: person,
        has_labeled_pitch: true,
        has_labeled_camera: true,
        ignore_regions_x: vec![],
        ignore_regions_y: vec![],
    }
}

fn person(n: u32, track: u64, role: Role, b: [f64; 4], pitch: (f64, f64)) -> PersonRecord {
    PersonRecord {
        id: Some(JsonScalar::from(format!("{n}-{track}"))),
        image_id: format!("1001{n:06}"),
        track_id: track,
        supercategory: "object".into(),
        category_id: JsonScalar::from(1u32),
        attributes: RecordAttributes {
            role,
            team: (role == Role::Player).then_some(Team::Left),
            jersey: None,
        },
        bbox_image: Some(BboxImage::from_box(&ImageBox::new(b[0], b[1], b[2], b[3]))),
        bbox_pitch: Some(BboxPitch {
            x_bottom_left: pitch.0 - 0.3,
            y_bottom_left: pitch.1,
            x_bottom_right: pitch.0 + 0.3,
            y_bottom_right: pitch.1,
            x_bottom_middle: pitch.0,
            y_bottom_middle: pitch.1,
        }),
        confidence: None,
    }
}

/// Writes sequence `name` (three images: two with persons labelled, one without).
fn write_sequence(dir: &Path, name: &str) -> PathBuf {
    let seq = dir.join(name);
    let labels = Labels {
        info: SequenceInfo {
            name: name.into(),
            im_dir: "img1".into(),
            frame_rate: 25.0,
            seq_length: 3,
            im_ext: ".jpg".into(),
            version: None,
        },
        images: vec![image(1, true), image(2, true), image(3, false)],
        categories: Labels::standard_categories(),
        persons: vec![
            person(1, 1, Role::Player, [100.0, 100.0, 50.0, 100.0], (0.0, 0.0)),
            person(
                1,
                2,
                Role::Referee,
                [300.0, 100.0, 50.0, 100.0],
                (10.0, 5.0),
            ),
            person(1, 3, Role::Ball, [500.0, 500.0, 10.0, 10.0], (20.0, 0.0)),
            person(2, 1, Role::Player, [100.0, 100.0, 40.0, 80.0], (-5.0, 2.0)),
            // Image 3 has no labelled persons: ignored.
            person(3, 1, Role::Player, [100.0, 100.0, 40.0, 80.0], (-5.0, 2.0)),
        ],
        pitches: vec![],
        cameras: vec![],
    };
    write_labels(&seq.join(LABELS_FILE), &labels).unwrap();
    seq
}

fn det(b: [f64; 4], pitch: Option<(f64, f64)>) -> DetectionRecord {
    DetectionRecord::new(
        &ImageBox::new(b[0], b[1], b[2], b[3]),
        0.8,
        pitch.map(|(x, y)| PitchPoint::new(x, y)),
    )
}

fn write_pred(dir: &Path, stem: &str, size: (u32, u32), dets: Vec<DetectionRecord>) {
    write_detection_file(
        &dir.join(format!("{stem}.json")),
        &DetectionFile {
            image: format!("{stem}.jpg"),
            width: size.0,
            height: size.1,
            detections: dets,
        },
    )
    .unwrap();
}

/// Predictions for `write_sequence`: image 1 has an exact match (pitch error 1 m), a shifted
/// match (IoU 2/3, pitch error 3 m), a far false positive and a box on the ball (false positive:
/// balls are not ground truth); image 2 one false positive and its person missed; image 3 (no
/// labelled persons) and image 9 (unknown) are skipped.
fn write_predictions(dir: &Path) {
    let hd = (1920, 1080);
    write_pred(
        dir,
        "000001",
        hd,
        vec![
            det([100.0, 100.0, 50.0, 100.0], Some((1.0, 0.0))),
            det([310.0, 100.0, 50.0, 100.0], Some((10.0, 8.0))),
            det([1500.0, 100.0, 50.0, 100.0], None),
            det([500.0, 500.0, 10.0, 10.0], None),
        ],
    );
    write_pred(
        dir,
        "000002",
        hd,
        vec![det([600.0, 100.0, 40.0, 80.0], None)],
    );
    write_pred(dir, "000003", hd, vec![]);
    write_pred(dir, "000009", hd, vec![]);
}

/// A YOLO label folder `dir/labels` with one `<stem>.txt` per (stem, text).
fn write_yolo_labels(dir: &Path, files: &[(&str, &str)]) -> PathBuf {
    let labels = dir.join("labels");
    std::fs::create_dir_all(&labels).unwrap();
    for (stem, text) in files {
        std::fs::write(labels.join(format!("{stem}.txt")), text).unwrap();
    }
    labels
}

fn run_json(args: &[&str], out: &Path) -> Value {
    let out_s = out.display().to_string();
    let mut all: Vec<&str> = vec!["eval-det"];
    all.extend_from_slice(args);
    all.extend(["--json", out_s.as_str()]);
    let r = gsr(&all);
    assert_eq!(r.code, 0, "stdout {} stderr {}", r.stdout, r.stderr);
    serde_json::from_slice(&std::fs::read(out).unwrap()).unwrap()
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn soccernet_ground_truth_gives_exact_counts() {
    let dir = tempfile::tempdir().unwrap();
    let seq = write_sequence(dir.path(), "SNGS-001");
    let pred = dir.path().join("pred");
    write_predictions(&pred);
    let j = run_json(
        &["--pred", &s(&pred), "--gt", &s(&seq)],
        &dir.path().join("r.json"),
    );
    assert_eq!(j["images"], 2);
    assert_eq!(j["skipped_prediction_files"], 2);
    assert_eq!(j["gt_boxes"], 3);
    assert_eq!(j["pred_boxes"], 5);
    assert_eq!(
        (j["tp"].clone(), j["fp"].clone(), j["fn"].clone()),
        (2.into(), 3.into(), 1.into())
    );
    let f = |k: &str| j[k].as_f64().unwrap();
    assert!((f("precision") - 0.4).abs() < 1e-12);
    assert!((f("recall") - 2.0 / 3.0).abs() < 1e-12);
    assert!((f("f1") - 0.5).abs() < 1e-12);
    assert!((f("mean_iou") - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-12);
    assert_eq!(j["pitch_pairs"], 2);
    assert!((f("pitch_error_median_m") - 2.0).abs() < 1e-12);
    assert!((f("pitch_error_p95_m") - 2.9).abs() < 1e-12);
    let per_image = j["per_image"].as_array().unwrap();
    assert_eq!(per_image.len(), 2);
    assert_eq!(per_image[0]["image"], "SNGS-001/000001");
    assert_eq!(per_image[1]["fn"], 1);

    // The table, with --per-image.
    let r = gsr(&[
        "eval-det",
        "--pred",
        &s(&pred),
        "--gt",
        &s(&seq),
        "--per-image",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("SNGS-001/000002"), "{}", r.stdout);
    assert!(
        r.stdout.contains("precision              0.4000"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("pitch error median     2.000 m"),
        "{}",
        r.stdout
    );

    // A stricter IoU loses the shifted match.
    let j = run_json(
        &["--pred", &s(&pred), "--gt", &s(&seq), "--iou", "0.7"],
        &dir.path().join("r2.json"),
    );
    assert_eq!(j["tp"], 1);
    assert_eq!(j["pitch_pairs"], 1);
}

#[test]
fn several_sequences_read_per_sequence_subfolders() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_sequence(dir.path(), "SNGS-001");
    let b = write_sequence(dir.path(), "SNGS-002");
    let pred = dir.path().join("pred");
    write_predictions(&pred.join("SNGS-001"));
    write_predictions(&pred.join("SNGS-002"));
    let j = run_json(
        &["--pred", &s(&pred), "--gt", &s(&a), &s(&b)],
        &dir.path().join("r.json"),
    );
    assert_eq!(j["images"], 4);
    assert_eq!(j["tp"], 4);
    assert_eq!(j["fp"], 6);
    assert_eq!(j["skipped_prediction_files"], 4);
    // Without the sub-folders, several sequences are an error naming the folder expected.
    let flat = dir.path().join("flat");
    write_predictions(&flat);
    let r = gsr(&["eval-det", "--pred", &s(&flat), "--gt", &s(&a), &s(&b)]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("SNGS-001"), "{}", r.stderr);
}

#[test]
fn yolo_ground_truth_is_denormalised_with_the_prediction_size() {
    let dir = tempfile::tempdir().unwrap();
    // 1000x500: a player at (450, 200, 100, 100) and a ball at (95, 47.5, 10, 5); a goalkeeper
    // at (200, 100, 100, 50) in image 2.
    let labels = write_yolo_labels(
        dir.path(),
        &[
            ("000001", "2 0.5 0.5 0.1 0.2\n0 0.1 0.1 0.01 0.01\n"),
            ("000002", "1 0.25 0.25 0.1 0.1\n"),
        ],
    );
    let pred = dir.path().join("pred");
    let size = (1000, 500);
    write_pred(
        &pred,
        "000001",
        size,
        vec![
            det([450.0, 200.0, 100.0, 100.0], None),
            det([95.0, 47.5, 10.0, 5.0], None),
        ],
    );
    write_pred(&pred, "000002", size, vec![]);
    write_pred(&pred, "000007", size, vec![]);
    let j = run_json(
        &["--pred", &s(&pred), "--yolo", &s(&labels)],
        &dir.path().join("r.json"),
    );
    assert_eq!(
        (j["images"].clone(), j["gt_boxes"].clone()),
        (2.into(), 2.into())
    );
    assert_eq!(
        (j["tp"].clone(), j["fp"].clone(), j["fn"].clone()),
        (1.into(), 1.into(), 1.into())
    );
    assert_eq!(j["skipped_prediction_files"], 1);
    assert!((j["mean_iou"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!(j["pitch_error_median_m"].is_null());
    // Keeping the ball class makes the ball box a match.
    let j = run_json(
        &[
            "--pred",
            &s(&pred),
            "--yolo",
            &s(&labels),
            "--yolo-classes",
            "0,1,2,3",
        ],
        &dir.path().join("r2.json"),
    );
    assert_eq!(
        (j["tp"].clone(), j["fp"].clone(), j["fn"].clone()),
        (2.into(), 0.into(), 1.into())
    );
}

#[test]
fn roles_of_matched_boxes_are_scored_against_yolo_classes() {
    let dir = tempfile::tempdir().unwrap();
    // 1000x500: a player, a goalkeeper, a referee and an unmatched player.
    let labels = write_yolo_labels(
        dir.path(),
        &[(
            "000001",
            "2 0.1 0.2 0.04 0.2\n1 0.3 0.2 0.04 0.2\n3 0.5 0.2 0.04 0.2\n2 0.9 0.8 0.04 0.2\n",
        )],
    );
    let with_role = |b: [f64; 4], role: Option<Role>, team: Option<Team>| DetectionRecord {
        role: role.map(|r| r.as_str().to_string()),
        team: team.map(|t| t.as_str().to_string()),
        ..det(b, None)
    };
    let pred = dir.path().join("pred");
    write_pred(
        &pred,
        "000001",
        (1000, 500),
        vec![
            with_role(
                [80.0, 50.0, 40.0, 100.0],
                Some(Role::Player),
                Some(Team::Left),
            ),
            // The keeper called a player; the referee given no role.
            with_role([280.0, 50.0, 40.0, 100.0], Some(Role::Player), None),
            with_role([480.0, 50.0, 40.0, 100.0], None, None),
            // An unmatched prediction does not count in the role table.
            with_role([700.0, 300.0, 40.0, 100.0], Some(Role::Referee), None),
        ],
    );
    let j = run_json(
        &["--pred", &s(&pred), "--yolo", &s(&labels), "--roles"],
        &dir.path().join("r.json"),
    );
    let r = &j["roles"];
    assert_eq!(
        (r["matched"].clone(), r["correct"].clone()),
        (3.into(), 1.into())
    );
    assert!((r["accuracy"].as_f64().unwrap() - 1.0 / 3.0).abs() < 1e-12);
    assert_eq!(r["recall"]["player"], 1.0);
    assert_eq!(r["recall"]["goalkeeper"], 0.0);
    assert_eq!(r["recall"]["referee"], 0.0);
    assert_eq!(r["precision"]["player"], 0.5);
    assert_eq!(r["confusion"]["goalkeeper"]["player"], 1);
    assert_eq!(r["confusion"]["referee"]["none"], 1);
    // The text table.
    let out = gsr(&[
        "eval-det",
        "--pred",
        &s(&pred),
        "--yolo",
        &s(&labels),
        "--roles",
    ]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(
        out.stdout
            .contains("role accuracy          0.333 (1 of 3 matched boxes)"),
        "{}",
        out.stdout
    );
    assert!(
        out.stdout.contains("recall goalkeeper      0.000 (0 of 1)"),
        "{}",
        out.stdout
    );
    // Without --roles there is no role table.
    let j = run_json(
        &["--pred", &s(&pred), "--yolo", &s(&labels)],
        &dir.path().join("r2.json"),
    );
    assert!(j.get("roles").is_none());
    // A detection file with a team that is no side is refused, naming the field.
    std::fs::write(
        pred.join("000001.json"),
        r#"{"image":"000001.jpg","width":1000,"height":500,"detections":[{"x":1,"y":1,"w":2,"h":4,"score":0.5,"team":"north"}]}"#,
    )
    .unwrap();
    let out = gsr(&[
        "eval-det",
        "--pred",
        &s(&pred),
        "--yolo",
        &s(&labels),
        "--roles",
    ]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("detections[0].team"), "{}", out.stderr);
    // So is a number that is not a canonical decimal.
    std::fs::write(
        pred.join("000001.json"),
        r#"{"image":"000001.jpg","width":1000,"height":500,"detections":[{"x":1,"y":1,"w":2,"h":4,"score":0.5,"jersey":"07"}]}"#,
    )
    .unwrap();
    let out = gsr(&["eval-det", "--pred", &s(&pred), "--yolo", &s(&labels)]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("detections[0].jersey"),
        "{}",
        out.stderr
    );
}

#[test]
fn bad_input_exits_2_naming_the_file_or_image() {
    let dir = tempfile::tempdir().unwrap();
    let seq = write_sequence(dir.path(), "SNGS-001");
    let pred = dir.path().join("pred");
    write_predictions(&pred);
    let check = |args: &[&str], expect: &[&str]| {
        let mut all = vec!["eval-det"];
        all.extend_from_slice(args);
        let r = gsr(&all);
        assert_eq!(r.code, 2, "stdout {} stderr {}", r.stdout, r.stderr);
        assert_eq!(r.stderr.trim().lines().count(), 1, "{}", r.stderr);
        for e in expect {
            assert!(r.stderr.contains(e), "{e:?} missing from {}", r.stderr);
        }
    };
    let (p, g) = (s(&pred), s(&seq));

    // Malformed JSON names the file and the field.
    let bad = pred.join("000002.json");
    std::fs::write(
        &bad,
        r#"{"image": "000002.jpg", "width": 1920, "height": 1080, "detections": [{"x": 1}]}"#,
    )
    .unwrap();
    check(&["--pred", &p, "--gt", &g], &[&s(&bad), "detections[0]"]);
    std::fs::write(&bad, "{not json").unwrap();
    check(&["--pred", &p, "--gt", &g], &[&s(&bad)]);

    // A missing prediction file names the image.
    std::fs::remove_file(&bad).unwrap();
    check(
        &["--pred", &p, "--gt", &g],
        &["SNGS-001/000002", "000002.json", "not found"],
    );

    // A prediction of another size than the ground truth.
    write_pred(&pred, "000002", (960, 540), vec![]);
    check(&["--pred", &p, "--gt", &g], &["000002.json", "960x540"]);
    write_pred(&pred, "000002", (1920, 1080), vec![]);

    // A malformed YOLO line names the file and the line.
    let labels = write_yolo_labels(dir.path(), &[("000001", "2 0.5 0.5 0.1 0.2\n2 0.5 0.5\n")]);
    check(
        &["--pred", &p, "--yolo", &s(&labels)],
        &["000001.txt", "line 2"],
    );

    // Bad arguments.
    check(&["--pred", &p, "--gt", &g, "--iou", "0"], &["--iou"]);
    check(
        &["--pred", &p, "--gt", &s(&dir.path().join("none"))],
        &["none"],
    );
    // Argument errors come from clap (several lines of usage), still with exit code 2.
    for args in [
        vec!["eval-det", "--pred", p.as_str()],
        vec![
            "eval-det",
            "--pred",
            p.as_str(),
            "--gt",
            g.as_str(),
            "--yolo",
            "x",
        ],
    ] {
        let r = gsr(&args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains("--yolo"), "{}", r.stderr);
    }
}
