//! Identification (team, role, jersey) against a rendered clip with known attributes, through
//! the real binary: `gsr run --oracle calibration,tracking` (every stage but identification from
//! the ground truth) + `gsr eval-id` + `gsr eval`. One 30-frame 1920x1080 broadcast clip is
//! rendered once per test binary (numbers need full resolution to be legible).

mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

use common::{gsr, render_clip_sized};
use gsr::dataset::{read_labels, read_predictions, LABELS_FILE};
use gsr::eval::attributes::attribute_counts;
use gsr::synth::scene::Preset;

struct Clip {
    dir: tempfile::TempDir,
    seq: PathBuf,
}

fn clip() -> &'static Clip {
    static CLIP: OnceLock<Clip> = OnceLock::new();
    CLIP.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let seq = render_clip_sized(
            &dir.path().join("gt"),
            1,
            30,
            3,
            Preset::Broadcast,
            (1920, 1080),
        );
        Clip { dir, seq }
    })
}

/// Measured on this clip (seed 3): team 100% and role 100% of 544 matched detections; 6
/// tracklets given a number, all right, of 11 numbered; no number on an unnumbered player.
/// Asserted with margin: team and role >= 95%, no wrong number, at least 4 right tracklets.
#[test]
fn run_with_oracles_identifies_the_athletes_of_a_rendered_clip() {
    let c = clip();
    let out = c.dir.path().join("pred");
    let r = run_with_oracle(&c.seq, &out, "calibration,tracking");
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("oracles: calibration,tracking"),
        "{}",
        r.stdout
    );
    let labels = read_labels(&c.seq.join(LABELS_FILE)).unwrap();
    let preds = read_predictions(&out.join("SoccerNetGS-valid/gsr/SNGS-001.json")).unwrap();
    let counts = attribute_counts(&labels.persons, &preds.records);
    assert_eq!(
        counts.unmatched_gt, 0,
        "the detection oracle gives every box"
    );
    assert!(counts.team_accuracy() >= 0.95, "{counts:?}");
    assert!(counts.role_accuracy() >= 0.95, "{counts:?}");
    assert_eq!(counts.numbered_wrong, 0, "{counts:?}");
    assert_eq!(counts.unnumbered_given, 0, "{counts:?}");
    assert!(counts.tracks_given_right >= 4, "{counts:?}");
    assert_eq!(counts.tracks_given, counts.tracks_given_right, "{counts:?}");

    // The command prints the same figures.
    let e = gsr(&[
        "eval-id",
        "--gt",
        c.dir.path().join("gt").to_str().unwrap(),
        "--pred",
        out.to_str().unwrap(),
    ]);
    assert_eq!(e.code, 0, "{}", e.stderr);
    let combined = e
        .stdout
        .lines()
        .find(|l| l.starts_with("COMBINED"))
        .expect("combined row");
    let given = format!("{}/{}", counts.tracks_given_right, counts.tracks_given);
    assert!(combined.contains(&given), "{combined} vs {given}");

    // GS-HOTA: with our identification above 40 (measured 74.75 on this clip); taking the roles
    // from the ground truth cannot make it worse; taking every attribute from it gives 100.
    let full = gs_hota(&c.dir.path().join("gt"), &out);
    let blind_out = c.dir.path().join("blind");
    let r = run_with_oracle(&c.seq, &blind_out, "calibration,tracking,role");
    assert_eq!(r.code, 0, "{}", r.stderr);
    let with_role_oracle = gs_hota(&c.dir.path().join("gt"), &blind_out);
    assert!(full > 40.0, "GS-HOTA {full}");
    assert!(
        with_role_oracle >= full - 1.0,
        "the role oracle cannot make it worse: {with_role_oracle} vs {full}"
    );
    let all_out = c.dir.path().join("all");
    let r = run_with_oracle(&c.seq, &all_out, "calibration,tracking,team,role,jersey");
    assert_eq!(r.code, 0, "{}", r.stderr);
    let ceiling = gs_hota(&c.dir.path().join("gt"), &all_out);
    assert!(ceiling > 99.99, "all oracles: {ceiling}");
    assert!(full < ceiling, "{full} vs {ceiling}");
}

/// `gsr run INPUT --out OUT --oracle ORACLE --quiet`.
fn run_with_oracle(input: &std::path::Path, out: &std::path::Path, oracle: &str) -> common::Run {
    gsr(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--oracle",
        oracle,
        "--quiet",
    ])
}

fn gs_hota(gt: &std::path::Path, pred: &std::path::Path) -> f64 {
    let json = pred.join("eval.json");
    let e = gsr(&[
        "eval",
        "--gt",
        gt.to_str().unwrap(),
        "--pred",
        pred.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(e.code, 0, "{}", e.stderr);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    v["combined"]["GS-HOTA"]
        .as_f64()
        .unwrap_or_else(|| panic!("no combined GS-HOTA in {v}"))
}

#[test]
fn bad_oracle_lists_and_missing_ground_truth_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let frames = common::grey_frame_folder(dir.path());
    let out = dir.path().join("out");
    let r = run_with_oracle(&frames, &out, "calibration,teams");
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("\"teams\""), "{}", r.stderr);
    let r = run_with_oracle(&frames, &out, "jersey");
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains(LABELS_FILE), "{}", r.stderr);
    // Without oracles a frame without a pitch gives an empty prediction file, not an error.
    let r = gsr(&[
        "run",
        frames.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let p = read_predictions(&out.join("SoccerNetGS-valid/gsr/SNGS-001.json")).unwrap();
    assert!(p.records.is_empty());
}

/// Numbers in a typeface no template is made from and nothing was tuned on (League Spartan
/// Bold, a report font of `gsr::fonts`), rendered through `gsr synth --number-font`: the same
/// scene as [`clip`] (seed 3, 30 frames, 1920x1080) with other shirt numbers' glyphs.
/// Measured: 6 of the 11 numbered tracklets read right, none wrong; one tracklet whose number
/// the ground truth never calls readable given one (30 of 154 such detections). Asserted with
/// margin: no wrong number on a numbered player, at least 4 right tracklets, at most one
/// tracklet given a number it should not have.
#[test]
fn numbers_in_a_held_out_font_are_read_without_wrong_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let gt = dir.path().join("gt");
    let r = gsr(&[
        "synth",
        "--out",
        gt.to_str().unwrap(),
        "--frames",
        "30",
        "--seed",
        "3",
        "--number-font",
        "league-spartan-bold",
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let seq = gt.join("valid/SNGS-001");
    let out = dir.path().join("pred");
    let r = run_with_oracle(&seq, &out, "calibration,tracking");
    assert_eq!(r.code, 0, "{}", r.stderr);
    let labels = read_labels(&seq.join(LABELS_FILE)).unwrap();
    let preds = read_predictions(&out.join("SoccerNetGS-valid/gsr/SNGS-001.json")).unwrap();
    let counts = attribute_counts(&labels.persons, &preds.records);
    assert_eq!(counts.numbered_wrong, 0, "{counts:?}");
    assert!(counts.tracks_given_right >= 4, "{counts:?}");
    assert!(
        counts.tracks_given <= counts.tracks_given_right + 1,
        "{counts:?}"
    );
    // The font is one the renderer knows; an unknown one is a clear error naming the flag.
    let r = gsr(&[
        "synth",
        "--out",
        gt.to_str().unwrap(),
        "--number-font",
        "comic-sans",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("--number-font \"comic-sans\""),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("league-spartan-bold"), "{}", r.stderr);
}
