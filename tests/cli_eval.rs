//! `gsr eval` through the real binary: scores, options, the JSON report, and every kind of bad
//! input (exit code 2, a one-line message naming the file and the JSON path).

mod common;

use common::{edit_json, gsr, run_eval, Fixture};
use serde_json::{json, Value};

fn report(f: &Fixture, extra: &[&str]) -> Value {
    let out = f.dir.path().join("report.json");
    let mut args: Vec<&str> = extra.to_vec();
    let out_s = out.display().to_string();
    args.extend(["--json", out_s.as_str()]);
    let r = run_eval(&f.gt(), &f.pred(), &args);
    assert_eq!(r.code, 0, "stderr: {}", r.stderr);
    serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap()
}

#[test]
fn ground_truth_as_predictions_scores_100_everywhere() {
    let f = Fixture::new(12, 8, 2, false);
    let r = run_eval(&f.gt(), &f.pred(), &[]);
    assert_eq!(r.code, 0, "stderr: {}", r.stderr);
    assert!(r.stdout.contains("COMBINED"), "{}", r.stdout);
    assert!(r.stdout.contains("100.00"), "{}", r.stdout);
    let rep = report(&f, &[]);
    for key in [
        "GS-HOTA", "DetA", "AssA", "LocA", "DetRe", "DetPr", "AssRe", "AssPr",
    ] {
        assert_eq!(rep["combined"][key].as_f64().unwrap(), 100.0, "{key}");
        for s in &f.case.sequences {
            assert_eq!(
                rep["sequences"][&s.name][key].as_f64().unwrap(),
                100.0,
                "{} {key}",
                s.name
            );
        }
    }
    let per_alpha = rep["combined"]["per_alpha"].as_array().unwrap();
    assert_eq!(per_alpha.len(), 19);
    // 12 frames x 8 athletes x 2 sequences, all matched at every alpha.
    for row in per_alpha {
        assert_eq!(row["TP"], json!(192));
        assert_eq!(row["FN"], json!(0));
        assert_eq!(row["FP"], json!(0));
    }
}

#[test]
fn noisy_predictions_score_below_100_and_identity_switches_matter() {
    let f = Fixture::new(40, 10, 1, true);
    let full = report(&f, &[]);
    let full_hota = full["combined"]["GS-HOTA"].as_f64().unwrap();
    assert!(full_hota > 5.0 && full_hota < 95.0, "GS-HOTA {full_hota}");
    // Ignoring identity can only help: every similarity is at least as large.
    let loose = report(&f, &["--no-roles", "--no-teams", "--no-jerseys"]);
    let loose_det = loose["combined"]["DetA"].as_f64().unwrap();
    assert!(loose_det >= full["combined"]["DetA"].as_f64().unwrap());
    // A wider tolerance accepts more matches.
    let wide = report(&f, &["--tau", "20"]);
    assert!(
        wide["combined"]["DetRe"].as_f64().unwrap() >= full["combined"]["DetRe"].as_f64().unwrap()
    );
    // Image space runs on the boxes.
    let image = report(&f, &["--space", "image"]);
    assert!(image["combined"]["GS-HOTA"].as_f64().unwrap() > 0.0);
}

#[test]
fn sequences_can_be_chosen_and_combined_counts_add_up() {
    let f = Fixture::new(10, 5, 3, true);
    let names: Vec<&str> = f.case.sequences.iter().map(|s| s.name.as_str()).collect();
    let all = report(&f, &[]);
    let seqs = all["sequences"].as_object().unwrap();
    assert_eq!(seqs.len(), 3);
    for a in 0..19 {
        let sum: u64 = seqs
            .values()
            .map(|s| s["per_alpha"][a]["TP"].as_u64().unwrap())
            .sum();
        assert_eq!(all["combined"]["per_alpha"][a]["TP"].as_u64().unwrap(), sum);
    }
    let only = names[1].to_string();
    let one = report(&f, &["--seqs", only.as_str()]);
    assert_eq!(one["sequences"].as_object().unwrap().len(), 1);
    assert_eq!(one["sequences"][&only], all["sequences"][&only]);
    let r = run_eval(&f.gt(), &f.pred(), &["--seqs", "SNGS-999"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("SNGS-999"), "{}", r.stderr);
}

/// Applies `edit` to a fresh fixture's file (`gt` or `pred` of the first sequence) and checks
/// that `gsr eval` exits 2 with one line naming the file and containing every `expect` text.
fn expect_bad_input(which: &str, edit: impl FnOnce(&mut Value), expect: &[&str]) {
    let f = Fixture::new(6, 4, 1, true);
    let seq = f.case.sequences[0].name.clone();
    let file = if which == "gt" {
        f.labels_file(&seq)
    } else {
        f.pred_file(&seq)
    };
    edit_json(&file, edit);
    let r = run_eval(&f.gt(), &f.pred(), &[]);
    assert_eq!(r.code, 2, "stdout {} stderr {}", r.stdout, r.stderr);
    assert_eq!(r.stderr.trim().lines().count(), 1, "one line: {}", r.stderr);
    assert!(
        r.stderr.contains(&file.display().to_string()),
        "file not named: {}",
        r.stderr
    );
    for e in expect {
        assert!(r.stderr.contains(e), "{e:?} missing from: {}", r.stderr);
    }
}

#[test]
fn malformed_json_names_file_and_position() {
    let f = Fixture::new(4, 3, 1, true);
    let file = f.labels_file(&f.case.sequences[0].name);
    let text = std::fs::read(&file).unwrap();
    std::fs::write(&file, &text[..text.len() / 2]).unwrap();
    let r = run_eval(&f.gt(), &f.pred(), &[]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains(&file.display().to_string()),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("line"), "{}", r.stderr);
}

#[test]
fn missing_image_flag_is_named() {
    expect_bad_input(
        "gt",
        |v| {
            v["images"][3]
                .as_object_mut()
                .unwrap()
                .remove("has_labeled_pitch");
        },
        &["images[3]", "has_labeled_pitch"],
    );
}

#[test]
fn wrong_type_is_named() {
    expect_bad_input(
        "gt",
        |v| v["annotations"][5]["track_id"] = json!("seven"),
        &["annotations[5].track_id"],
    );
}

#[test]
fn unknown_role_is_named() {
    expect_bad_input(
        "gt",
        |v| v["annotations"][2]["attributes"]["role"] = json!("striker"),
        &["annotations[2].attributes.role", "striker"],
    );
}

#[test]
fn unknown_team_is_named() {
    expect_bad_input(
        "pred",
        |v| v["predictions"][1]["attributes"]["team"] = json!("home"),
        &["predictions[1].attributes.team", "home"],
    );
}

#[test]
fn jersey_that_is_not_a_number_is_named() {
    expect_bad_input(
        "gt",
        |v| v["annotations"][1]["attributes"]["jersey"] = json!("7a"),
        &["annotations[1].attributes.jersey", "7a"],
    );
    expect_bad_input(
        "pred",
        |v| v["predictions"][0]["attributes"]["jersey"] = json!(7),
        &["predictions[0].attributes.jersey", "decimal string"],
    );
    expect_bad_input(
        "pred",
        |v| v["predictions"][0]["attributes"]["jersey"] = json!("07"),
        &["predictions[0].attributes.jersey", "leading zeros"],
    );
}

#[test]
fn null_pitch_box_on_a_scored_frame_is_named() {
    expect_bad_input(
        "gt",
        |v| v["annotations"][4]["bbox_pitch"] = Value::Null,
        &["annotations[4].bbox_pitch", "scored"],
    );
    expect_bad_input(
        "pred",
        |v| v["predictions"][2]["bbox_pitch"] = Value::Null,
        &["predictions[2].bbox_pitch"],
    );
}

#[test]
fn missing_attribute_keys_are_named() {
    expect_bad_input(
        "pred",
        |v| {
            v["predictions"][3]["attributes"]
                .as_object_mut()
                .unwrap()
                .remove("team");
        },
        &["predictions[3].attributes", "team"],
    );
    expect_bad_input(
        "pred",
        |v| {
            v["predictions"][0]
                .as_object_mut()
                .unwrap()
                .remove("category_id");
        },
        &["predictions[0]", "category_id"],
    );
}

#[test]
fn bad_ids_are_named() {
    expect_bad_input(
        "pred",
        |v| v["predictions"][0]["track_id"] = json!(-3),
        &["predictions[0].track_id"],
    );
    expect_bad_input(
        "pred",
        |v| v["predictions"][0]["image_id"] = json!(2_001_000_001u64),
        &["predictions[0].image_id"],
    );
    expect_bad_input(
        "pred",
        |v| {
            let first = v["predictions"][0].clone();
            v["predictions"].as_array_mut().unwrap().push(first);
        },
        &["track_id", "more than once"],
    );
    expect_bad_input(
        "gt",
        |v| {
            let id = v["images"][0]["image_id"].clone();
            v["images"][1]["image_id"] = id;
        },
        &["images[1].image_id", "duplicate"],
    );
}

#[test]
fn predictions_in_a_data_subfolder_are_found() {
    let f = Fixture::new(5, 3, 1, false);
    let file = f.pred_file(&f.case.sequences[0].name);
    let moved = file
        .parent()
        .unwrap()
        .join("data")
        .join(file.file_name().unwrap());
    std::fs::create_dir_all(moved.parent().unwrap()).unwrap();
    std::fs::rename(&file, &moved).unwrap();
    let r = run_eval(&f.gt(), &f.pred(), &[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("100.00"), "{}", r.stdout);
}

#[test]
fn missing_files_and_bad_arguments_exit_2() {
    let f = Fixture::new(4, 3, 1, true);
    std::fs::remove_file(f.pred_file(&f.case.sequences[0].name)).unwrap();
    let r = run_eval(&f.gt(), &f.pred(), &["--tracker", "t"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("prediction file not found"),
        "{}",
        r.stderr
    );

    let f = Fixture::new(4, 3, 1, true);
    let r = run_eval(&f.dir.path().join("nowhere"), &f.pred(), &[]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("nowhere"), "{}", r.stderr);

    let r = gsr(&["eval", "--gt", "a", "--pred", "b", "--split", "val"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("unknown split"), "{}", r.stderr);

    let r = run_eval(&f.gt(), &f.pred(), &["--tau", "0"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("tau"), "{}", r.stderr);

    let r = gsr(&["eval", "--bogus"]);
    assert_eq!(r.code, 2);
}

#[test]
fn fields_the_official_evaluator_does_not_need_are_optional() {
    // sn-calibration's extra line classes, a camera without rotation_matrix, a person without
    // an annotation id, a null category_id: all accepted, the score unchanged.
    let f = Fixture::new(5, 3, 1, false);
    let seq = f.case.sequences[0].name.clone();
    edit_json(&f.labels_file(&seq), |v| {
        let image_id = v["images"][0]["image_id"].clone();
        let anns = v["annotations"].as_array_mut().unwrap();
        anns[0].as_object_mut().unwrap().remove("id");
        anns[1]["category_id"] = Value::Null;
        anns.push(json!({
            "id": "p1", "image_id": image_id, "supercategory": "pitch", "category_id": 5,
            "lines": {"Line unknown": [{"x": 0.2, "y": 0.3}], "Side line top": [{"x": 0.1, "y": 0.2}]}
        }));
        anns.push(json!({
            "id": "c1", "image_id": image_id, "supercategory": "camera", "category_id": 6,
            "parameters": {"pan_degrees": 1.0, "tilt_degrees": 70.0, "roll_degrees": 0.0,
                "x_focal_length": 1500.0, "y_focal_length": 1500.0, "principal_point": [960.0, 540.0],
                "position_meters": [0.0, 58.0, -16.0]}
        }));
    });
    let r = run_eval(&f.gt(), &f.pred(), &[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("100.00"), "{}", r.stdout);
    let labels = gsr::dataset::read_labels(&f.labels_file(&seq)).unwrap();
    let cam = &labels.cameras[0].parameters;
    let r = cam.rotation();
    assert_eq!(
        cam.rotation_matrix[1][2],
        r[(1, 2)],
        "rotation rebuilt from the angles"
    );
    assert_eq!(labels.pitches[0].other_lines.len(), 1);
}

#[test]
fn what_the_official_evaluator_rejects_is_rejected() {
    expect_bad_input(
        "pred",
        |v| {
            v["predictions"][0]
                .as_object_mut()
                .unwrap()
                .remove("supercategory");
        },
        &["predictions[0]", "supercategory"],
    );
    expect_bad_input(
        "pred",
        |v| v["predictions"][0]["image_id"] = json!("frame_x"),
        &["predictions[0].image_id", "frame_x"],
    );
    // A sequence folder without ground truth.
    let f = Fixture::new(4, 3, 1, true);
    std::fs::create_dir_all(f.gt().join("valid/SNGS-099")).unwrap();
    let r = run_eval(&f.gt(), &f.pred(), &[]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("SNGS-099"), "{}", r.stderr);
}

#[test]
fn a_sequence_named_twice_counts_once() {
    let f = Fixture::new(5, 3, 1, true);
    let name = f.case.sequences[0].name.clone();
    let once = report(&f, &["--seqs", name.as_str()]);
    let twice_arg = format!("{name},{name}");
    let twice = report(&f, &["--seqs", twice_arg.as_str()]);
    assert_eq!(once["combined"], twice["combined"]);
}

#[test]
fn clear_and_identity_figures_are_reported_and_combine_by_summing_counts() {
    // Ground truth as predictions: perfect in both spaces.
    let f = Fixture::new(12, 8, 2, false);
    for space in ["pitch", "image"] {
        let rep = report(&f, &["--space", space]);
        let c = &rep["combined"];
        for key in ["MOTA", "MOTP", "IDF1", "IDP", "IDR"] {
            assert_eq!(c[key].as_f64().unwrap(), 100.0, "{space} {key}");
        }
        assert_eq!(c["IDSW"], json!(0));
        assert_eq!(c["ML"], json!(0));
        assert_eq!(c["CLEAR"]["CLR_TP"], json!(192), "{space}");
        assert_eq!(c["Identity"]["IDTP"], json!(192), "{space}");
        assert_eq!(c["CLEAR"]["MT"], c["MT"]);
        assert!(c["MT"].as_u64().unwrap() >= 8, "{space}: {}", c["MT"]);
    }
    let r = run_eval(&f.gt(), &f.pred(), &["--space", "image"]);
    assert!(
        r.stdout.contains("MOTA") && r.stdout.contains("IDF1"),
        "{}",
        r.stdout
    );

    // Noisy predictions: counts add up over sequences, ratios are recomputed from them.
    let f = Fixture::new(20, 6, 3, true);
    let rep = report(&f, &[]);
    let seqs = rep["sequences"].as_object().unwrap();
    let sum = |group: &str, key: &str| -> u64 {
        seqs.values().map(|s| s[group][key].as_u64().unwrap()).sum()
    };
    let c = &rep["combined"];
    for key in ["CLR_TP", "CLR_FN", "CLR_FP", "IDSW", "MT", "ML", "Frag"] {
        assert_eq!(
            c["CLEAR"][key].as_u64().unwrap(),
            sum("CLEAR", key),
            "{key}"
        );
    }
    for key in ["IDTP", "IDFN", "IDFP"] {
        assert_eq!(
            c["Identity"][key].as_u64().unwrap(),
            sum("Identity", key),
            "{key}"
        );
    }
    let (tp, fn_, fp, idsw) = (
        sum("CLEAR", "CLR_TP") as f64,
        sum("CLEAR", "CLR_FN") as f64,
        sum("CLEAR", "CLR_FP") as f64,
        sum("CLEAR", "IDSW") as f64,
    );
    let mota = 100.0 * (tp - fp - idsw) / (tp + fn_);
    assert!((c["MOTA"].as_f64().unwrap() - mota).abs() < 1e-9);
    assert!(c["IDF1"].as_f64().unwrap() < 100.0);
    // A stricter match threshold cannot add matches.
    let strict = report(&f, &["--match-threshold", "0.9"]);
    assert!(
        strict["combined"]["CLEAR"]["CLR_TP"].as_u64().unwrap()
            <= c["CLEAR"]["CLR_TP"].as_u64().unwrap()
    );
    let r = run_eval(&f.gt(), &f.pred(), &["--match-threshold", "1.5"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
}
