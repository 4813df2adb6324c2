//! SoccerNet-Tracking (MOT-format) sequences on the real binary: a rendered clip is rewritten
//! as `img1/` + `gt/gt.txt` + `gameinfo.ini` (as SoccerNet-Tracking ships it), then
//! `gsr eval --space image` scores MOT rows against it exactly as it scores them against the
//! clip's own `Labels-GameState.json`, and `gsr run --format mot` writes every athlete.
//! One broadcast clip (10 frames, 960x540) is rendered once per test binary.

mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::{gsr, render_clip};
use gsr::dataset::{read_labels, ImageId, LABELS_FILE};
use gsr::state::Role;
use gsr::synth::scene::Preset;

struct Root {
    dir: tempfile::TempDir,
}

impl Root {
    /// The rendered clip with its Labels-GameState.json.
    fn gsr_seq(&self) -> PathBuf {
        self.dir.path().join("gt/valid/SNGS-001")
    }
    /// The same clip as a MOT sequence (a split root `mot/train/SNMOT-001`).
    fn mot_seq(&self) -> PathBuf {
        self.dir.path().join("mot/train/SNMOT-001")
    }
    /// The ground truth as MOT prediction rows (ball left out).
    fn perfect(&self) -> PathBuf {
        self.dir.path().join("perfect.txt")
    }
}

/// Rows `frame,id,x,y,w,h,1,-1,-1,-1` and the gameinfo.ini of a clip's labels.
fn mot_of_labels(labels_file: &Path, with_ball: bool) -> (String, String) {
    let labels = read_labels(labels_file).unwrap();
    let mut rows = String::new();
    let mut info = String::from("[Sequence]\nname=SNMOT-001\n");
    let mut ids = std::collections::BTreeMap::new();
    for p in &labels.persons {
        let Some(b) = &p.bbox_image else { continue };
        if p.attributes.role == Role::Ball && !with_ball {
            continue;
        }
        let frame = ImageId::parse(&p.image_id).unwrap().frame;
        writeln!(
            rows,
            "{frame},{},{:.3},{:.3},{:.3},{:.3},1,-1,-1,-1",
            p.track_id, b.x, b.y, b.w, b.h
        )
        .unwrap();
        ids.insert(p.track_id, p.attributes);
    }
    for (id, a) in &ids {
        let team = a
            .team
            .map(|t| format!(" team {}", t.as_str()))
            .unwrap_or_default();
        let class = match a.role {
            Role::Player => format!(
                "player{team};{}",
                a.jersey.map_or("X".into(), |j| j.to_string())
            ),
            Role::Goalkeeper => format!("goalkeepers{team};1"),
            Role::Referee => "referee;main".into(),
            Role::Ball => "ball;1".into(),
            Role::Other => "other;staff".into(),
        };
        writeln!(info, "trackletID_{id}= {class}").unwrap();
    }
    (rows, info)
}

fn root() -> &'static Root {
    static ROOT: OnceLock<Root> = OnceLock::new();
    ROOT.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let seq = render_clip(&dir.path().join("gt"), 1, 10, 31, Preset::Broadcast);
        let root = Root { dir };
        let mot = root.mot_seq();
        std::fs::create_dir_all(mot.join("gt")).unwrap();
        std::fs::create_dir_all(mot.join("img1")).unwrap();
        for f in std::fs::read_dir(seq.join("img1")).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, mot.join("img1").join(f.file_name().unwrap())).unwrap();
        }
        let (rows, info) = mot_of_labels(&seq.join(LABELS_FILE), true);
        // Ground truth beyond the frames present (the 750-row gt.txt for 300 frames).
        let extra = "11,1,10,10,20,60,1,-1,-1,-1\n12,1,10,10,20,60,1,-1,-1,-1\n";
        std::fs::write(mot.join("gt/gt.txt"), format!("{rows}{extra}")).unwrap();
        std::fs::write(mot.join("gameinfo.ini"), info).unwrap();
        std::fs::write(
            mot.join("seqinfo.ini"),
            "[Sequence]\nname=SNMOT-001\nimDir=img1\nframeRate=25\nseqLength=12\nimWidth=960\nimHeight=540\nimExt=.jpg\n",
        )
        .unwrap();
        let (perfect, _) = mot_of_labels(&seq.join(LABELS_FILE), false);
        std::fs::write(root.perfect(), perfect).unwrap();
        root
    })
}

/// `gsr run SEQ --format both` into a new folder; the run must succeed.
fn run_both(seq: &Path) -> (tempfile::TempDir, common::Run) {
    let out = tempfile::tempdir().unwrap();
    let run = gsr(&[
        "run",
        seq.to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
        "--format",
        "both",
        "--quiet",
    ]);
    assert_eq!(run.code, 0, "{}\n{}", run.stdout, run.stderr);
    (out, run)
}

fn eval_json(gt: &Path, pred: &Path, extra: &[&str]) -> serde_json::Value {
    let out = tempfile::tempdir().unwrap();
    let json = out.path().join("e.json");
    let mut args = vec![
        "eval".to_string(),
        "--gt".into(),
        gt.display().to_string(),
        "--pred".into(),
        pred.display().to_string(),
        "--space".into(),
        "image".into(),
        "--json".into(),
        json.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = gsr(&refs);
    assert_eq!(r.code, 0, "{}\n{}", r.stdout, r.stderr);
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

#[test]
fn perfect_mot_rows_score_100_and_the_ball_and_frames_beyond_the_clip_are_left_out() {
    let r = root();
    let v = eval_json(&r.mot_seq(), &r.perfect(), &[]);
    let c = &v["combined"];
    assert!((c["GS-HOTA"].as_f64().unwrap() - 100.0).abs() < 1e-9, "{c}");
    assert!((c["IDF1"].as_f64().unwrap() - 100.0).abs() < 1e-9);
    assert_eq!(c["tracks_per_gt"].as_f64().unwrap(), 1.0);
    let counts = &v["sequences"]["SNMOT-001"]["counts"];
    assert_eq!(
        counts["scored_frames"], 10,
        "frames 11-12 of gt.txt are not in img1"
    );
    assert_eq!(
        counts["gt_dets"], counts["pred_dets"],
        "the ball is not scored"
    );
}

#[test]
fn a_run_written_as_mot_rows_scores_alike_against_mot_and_gsr_ground_truth() {
    let r = root();
    let (out, run) = run_both(&r.mot_seq());
    let txt = out.path().join("SoccerNetGS-valid/gsr/SNMOT-001.txt");
    let json = out.path().join("SoccerNetGS-valid/gsr/SNGS-001.json");
    assert!(txt.is_file() && json.is_file(), "{}", run.stdout);
    let rows = std::fs::read_to_string(&txt).unwrap();
    let preds: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let n_json = preds["predictions"].as_array().unwrap().len();
    assert!(
        rows.lines().count() >= n_json && n_json > 0,
        "MOT keeps every athlete: {} rows, {n_json} JSON records",
        rows.lines().count()
    );
    // The same rows against the MOT sequence and against the clip's Labels-GameState.json.
    let a = eval_json(&r.mot_seq(), &txt, &[]);
    let b = eval_json(&r.gsr_seq(), &txt, &[]);
    for k in ["GS-HOTA", "DetA", "AssA", "MOTA", "IDF1"] {
        let (x, y) = (
            a["combined"][k].as_f64().unwrap(),
            b["combined"][k].as_f64().unwrap(),
        );
        assert!(
            (x - y).abs() < 1e-9,
            "{k}: {x} against MOT, {y} against GSR"
        );
    }
    // Broadcast detection F1 is 0.9 on these clips: image-space HOTA well above chance.
    assert!(
        a["combined"]["GS-HOTA"].as_f64().unwrap() > 50.0,
        "{}",
        a["combined"]
    );
    // The JSON of the same run, re-keyed by frame number, is scored on the same frames but
    // holds only the athletes with a pitch position: never more than the rows.
    let j = eval_json(&r.mot_seq(), &json, &[]);
    let (jc, ac) = (
        &j["sequences"]["SNMOT-001"]["counts"],
        &a["sequences"]["SNMOT-001"]["counts"],
    );
    assert_eq!(jc["scored_frames"], ac["scored_frames"]);
    assert!(jc["pred_dets"].as_u64().unwrap() <= ac["pred_dets"].as_u64().unwrap());
    assert!(jc["pred_dets"].as_u64().unwrap() > 0);
    // A split root holding the MOT sequence, predictions found as <tracker>/<seq>.txt.
    let pred_root = tempfile::tempdir().unwrap();
    let dst = pred_root.path().join("SoccerNetGS-train/gsr/SNMOT-001.txt");
    std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
    std::fs::copy(&txt, &dst).unwrap();
    let root_eval = eval_json(
        &r.dir.path().join("mot"),
        pred_root.path(),
        &["--split", "train"],
    );
    assert_eq!(root_eval["combined"]["GS-HOTA"], a["combined"]["GS-HOTA"]);
}

#[test]
fn one_soccernet_gsr_folder_is_scored_on_its_json_even_with_mot_rows_beside_it() {
    let r = root();
    let (out, _) = run_both(&r.gsr_seq());
    let dir = out.path().join("SoccerNetGS-valid/gsr");
    assert!(dir.join("SNGS-001.json").is_file() && dir.join("SNGS-001.txt").is_file());
    let by_root = eval_json(&r.gsr_seq(), out.path(), &[]);
    let by_file = eval_json(&r.gsr_seq(), &dir.join("SNGS-001.json"), &[]);
    assert_eq!(
        by_root["combined"]["GS-HOTA"],
        by_file["combined"]["GS-HOTA"]
    );
    assert_eq!(
        by_root["sequences"]["SNGS-001"]["counts"],
        by_file["sequences"]["SNGS-001"]["counts"]
    );
    assert_eq!(by_root["tracker"], "gsr");
}

#[test]
fn mot_input_errors_name_the_file_and_the_field() {
    let r = root();
    let mot = r.mot_seq().display().to_string();
    let perfect = r.perfect().display().to_string();
    // Pitch space needs pitch positions, which MOT ground truth does not have.
    let e = gsr(&["eval", "--gt", &mot, "--pred", &perfect]);
    assert_eq!(e.code, 2);
    assert!(
        e.stderr.contains("gt.txt") && e.stderr.contains("--space image"),
        "{}",
        e.stderr
    );
    // A malformed identity file given with --gameinfo.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("gameinfo.ini");
    std::fs::write(&bad, "[Sequence]\ntrackletID_3= goalie team left;1\n").unwrap();
    let b = bad.display().to_string();
    let e = gsr(&[
        "eval",
        "--gt",
        &mot,
        "--pred",
        &perfect,
        "--space",
        "image",
        "--gameinfo",
        &b,
    ]);
    assert_eq!(e.code, 2);
    assert!(
        e.stderr.contains("gameinfo.ini") && e.stderr.contains("trackletID_3"),
        "{}",
        e.stderr
    );
    // A malformed prediction row names the file, the line and the column.
    let p = dir.path().join("p.txt");
    std::fs::write(
        &p,
        "1,4,10,10,20,60,1,-1,-1,-1\n2,4,10,ten,20,60,1,-1,-1,-1\n",
    )
    .unwrap();
    let ps = p.display().to_string();
    let e = gsr(&["eval", "--gt", &mot, "--pred", &ps, "--space", "image"]);
    assert_eq!(e.code, 2);
    assert!(
        e.stderr.contains("p.txt") && e.stderr.contains("line 2 (y)"),
        "{}",
        e.stderr
    );
    // --gameinfo is for one sequence folder.
    let root_dir = r.dir.path().join("mot").display().to_string();
    let e = gsr(&[
        "eval",
        "--gt",
        &root_dir,
        "--pred",
        &perfect,
        "--space",
        "image",
        "--gameinfo",
        &b,
    ]);
    assert_eq!(e.code, 2);
    assert!(e.stderr.contains("--gameinfo"), "{}", e.stderr);
}
