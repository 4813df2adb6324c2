//! The end-to-end commands on the real binary: `gsr run` over a split root (summaries,
//! skipping finished sequences, `--render`), video input errors, `gsr ablation`, `gsr bench`
//! and `gsr demo`. Two small broadcast sequences (8 frames, 960x540) are rendered once per test
//! binary.

mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

use common::{gsr, render_clip};
use gsr::synth::scene::Preset;

struct Root {
    dir: tempfile::TempDir,
}

impl Root {
    fn gt(&self) -> PathBuf {
        self.dir.path().join("gt")
    }
}

fn root() -> &'static Root {
    static ROOT: OnceLock<Root> = OnceLock::new();
    ROOT.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        render_clip(&dir.path().join("gt"), 1, 8, 21, Preset::Broadcast);
        render_clip(&dir.path().join("gt"), 2, 8, 22, Preset::Broadcast);
        Root { dir }
    })
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}")))
        .unwrap()
}

#[test]
fn run_on_a_split_root_writes_predictions_summaries_and_the_minimap() {
    let r = root();
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("pred");
    let render = work.path().join("render");
    let split = r.gt().join("valid");
    let args = [
        "run",
        split.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--render",
        render.to_str().unwrap(),
        "--render-frames",
        "2,8",
        "--quiet",
    ];
    let run = gsr(&args);
    assert_eq!(run.code, 0, "{}", run.stderr);
    for seq in ["SNGS-001", "SNGS-002"] {
        assert!(out
            .join(format!("SoccerNetGS-valid/gsr/{seq}.json"))
            .is_file());
        let s = json(&out.join(format!("summary/valid-gsr/{seq}.json")));
        assert_eq!(s["sequence"], seq);
        assert_eq!(s["frames"], 8);
        assert!(s["time_s"]["total"].as_f64().unwrap() > 0.0, "{s}");
        let gif = std::fs::read(render.join(format!("{seq}.gif"))).unwrap();
        assert_eq!(&gif[..6], b"GIF89a");
        for f in ["000002", "000008"] {
            let png = image::open(render.join(format!("{seq}_{f}.png"))).unwrap();
            // Frame (scaled to 720 rows) beside the 720-row minimap.
            assert_eq!(png.height(), 720);
            assert!(png.width() > 1280 + 1000, "{}", png.width());
        }
    }
    // Finished sequences are skipped; --force runs them again.
    let again = gsr(&args);
    assert_eq!(again.code, 0, "{}", again.stderr);
    assert_eq!(
        again.stdout.matches("done already").count(),
        2,
        "{}",
        again.stdout
    );
    let mut forced: Vec<&str> = args.to_vec();
    forced.push("--force");
    let forced = gsr(&forced);
    assert_eq!(forced.code, 0, "{}", forced.stderr);
    assert!(!forced.stdout.contains("done already"), "{}", forced.stdout);
    assert_eq!(forced.stdout.matches("predictions ->").count(), 2);
    // A frame outside the clip is a clear error.
    let bad = gsr(&[
        "run",
        split.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--render",
        render.to_str().unwrap(),
        "--render-frames",
        "9",
        "--force",
        "--quiet",
    ]);
    assert_eq!(bad.code, 2, "{}", bad.stderr);
    assert!(bad.stderr.contains("frame 9"), "{}", bad.stderr);
}

#[test]
fn frames_of_another_size_or_without_a_pitch_get_no_camera_and_no_athletes() {
    let r = root();
    let src = r.gt().join("valid/SNGS-001/img1");
    let work = tempfile::tempdir().unwrap();
    let clip = work.path().join("clip");
    std::fs::create_dir_all(&clip).unwrap();
    for n in 1..=8 {
        let name = format!("{n:06}.jpg");
        match n {
            // A frame of another size between frames of the clip.
            4 => image::open(src.join(&name))
                .unwrap()
                .resize_exact(480, 270, image::imageops::FilterType::Triangle)
                .to_rgb8()
                .save(clip.join(&name))
                .unwrap(),
            // An all-black frame (a cut to black).
            5 => image::RgbImage::new(960, 540)
                .save(clip.join(&name))
                .unwrap(),
            _ => {
                std::fs::copy(src.join(&name), clip.join(&name)).unwrap();
            }
        }
    }
    let out = work.path().join("pred");
    let run = gsr(&[
        "run",
        clip.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "both",
        // At 10 frames/s a track needs 3 detections (8 at 25), so the 6 good frames keep theirs
        // and gaps of 2 frames would be interpolated.
        "--fps",
        "10",
        "--quiet",
    ]);
    assert_eq!(run.code, 0, "{}\n{}", run.stdout, run.stderr);
    assert!(
        run.stdout.contains("2 frames without a camera"),
        "{}",
        run.stdout
    );
    let summary = json(&out.join("summary/valid-gsr/SNGS-001.json"));
    let why: Vec<(u64, String)> = summary["frames_without_camera"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["frame"].as_u64().unwrap(),
                f["reason"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(why.len(), 2, "{why:?}");
    assert_eq!(why[0].0, 4);
    assert!(
        why[0].1.contains("480x270 differs from the clip's 960x540"),
        "{why:?}"
    );
    assert_eq!(why[1].0, 5);
    assert!(why[1].1.contains("no pitch"), "{why:?}");
    assert_eq!(summary["calibrated_frames"], 6);
    // No athlete on either frame, in either file; the others keep theirs.
    let rows = std::fs::read_to_string(out.join("SoccerNetGS-valid/gsr/clip.txt")).unwrap();
    let frames: std::collections::BTreeSet<u32> = rows
        .lines()
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(!frames.contains(&4) && !frames.contains(&5), "{frames:?}");
    assert!(frames.contains(&3) && frames.contains(&6), "{frames:?}");
    let preds = json(&out.join("SoccerNetGS-valid/gsr/SNGS-001.json"));
    for p in preds["predictions"].as_array().unwrap() {
        let id = p["image_id"].as_str().unwrap();
        assert!(!id.ends_with("000004") && !id.ends_with("000005"), "{id}");
    }
}

#[test]
fn a_video_that_cannot_be_decoded_is_a_clear_error() {
    let work = tempfile::tempdir().unwrap();
    let video = work.path().join("clip.mp4");
    std::fs::write(&video, b"not a video").unwrap();
    let r = gsr(&[
        "run",
        video.to_str().unwrap(),
        "--out",
        work.path().join("pred").to_str().unwrap(),
        "--quiet",
    ]);
    // Without ffmpeg: "needs ffmpeg, which is not installed"; with it: "ffmpeg failed".
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("ffmpeg"), "{}", r.stderr);
    assert!(r.stderr.contains("clip.mp4"), "{}", r.stderr);
}

#[test]
fn ablation_table_has_every_row_and_the_oracle_ceiling() {
    let r = root();
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("abl");
    let a = gsr(&[
        "ablation",
        "--gt",
        r.gt().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(a.code, 0, "{}", a.stderr);
    for row in [
        "oracles",
        "calibration",
        "detection",
        "tracking",
        "team",
        "role",
        "jersey",
        "full",
    ] {
        assert!(
            a.stdout.lines().any(|l| l.starts_with(row)),
            "{row}: {}",
            a.stdout
        );
    }
    let rows = json(&out.join("ablation.json"));
    let hota = |name: &str| {
        rows.as_array()
            .unwrap()
            .iter()
            .find(|r| r["row"] == name)
            .and_then(|r| r["GS-HOTA"].as_f64())
            .unwrap()
    };
    // The ground truth through the pipeline's writer scores 100; any classical stage less.
    assert!(hota("oracles") > 99.99, "{}", a.stdout);
    assert!(hota("full") < hota("oracles"), "{}", a.stdout);
    assert!(hota("full") > 10.0, "{}", a.stdout);
}

#[test]
fn bench_reports_medians_and_the_ratio_to_decoding() {
    let r = root();
    let work = tempfile::tempdir().unwrap();
    let file = work.path().join("bench.json");
    let seq = r.gt().join("valid/SNGS-001");
    let b = gsr(&[
        "bench",
        seq.to_str().unwrap(),
        "--runs",
        "1",
        "--json",
        file.to_str().unwrap(),
    ]);
    assert_eq!(b.code, 0, "{}", b.stderr);
    assert!(b.stdout.contains("x the decode time"), "{}", b.stdout);
    let v = json(&file);
    assert_eq!(v["frames"], 8);
    let ratio = v["ratio_to_decode"].as_f64().unwrap();
    // The pipeline decodes every frame at least once more than decode-only does.
    assert!(ratio > 1.0, "{v}");
    let stages: f64 = ["calibration", "detection", "tracking", "identification"]
        .iter()
        .map(|k| v["stages_s"][k].as_f64().unwrap())
        .sum();
    assert!(stages <= v["pipeline_s"].as_f64().unwrap() + 1e-6, "{v}");
}

#[test]
fn demo_renders_runs_scores_and_draws() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("demo");
    let d = gsr(&[
        "demo",
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "6",
        "--quiet",
    ]);
    assert_eq!(d.code, 0, "{}", d.stderr);
    assert!(d.stdout.contains("GS-HOTA"), "{}", d.stdout);
    assert!(d.stdout.contains("COMBINED"), "{}", d.stdout);
    assert!(out
        .join("gt/valid/SNGS-001/Labels-GameState.json")
        .is_file());
    assert!(out
        .join("pred/SoccerNetGS-valid/gsr/SNGS-001.json")
        .is_file());
    assert!(out.join("render/SNGS-001.gif").is_file());
}
