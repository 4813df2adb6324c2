//! The committed example (`data/example`) scored by `gsr eval` agrees with the figures the
//! official evaluator (sn-trackeval 0.4.0) produced for the same files, recorded in
//! `data/example/official-result.json` (regenerate with the recipe in `data/README.md`).
//! The full randomised cross-check runs in `.ci/run` (scripts/xcheck_official.sh).

mod common;

use std::path::Path;

use common::run_eval;
use serde_json::Value;

#[test]
fn example_matches_the_recorded_official_figures() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/example");
    let official: Value =
        serde_json::from_slice(&std::fs::read(root.join("official-result.json")).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.json");
    let out_s = out.display().to_string();
    let r = run_eval(
        &root.join("gt"),
        &root.join("pred"),
        &["--json", out_s.as_str()],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let ours: Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    let mut groups = vec![(
        "combined".to_string(),
        &ours["combined"],
        &official["combined"],
    )];
    for (name, theirs) in official["sequences"].as_object().unwrap() {
        groups.push((name.clone(), &ours["sequences"][name], theirs));
    }
    assert_eq!(groups.len(), 3);
    for (name, o, t) in groups {
        for key in [
            "GS-HOTA", "DetA", "AssA", "LocA", "DetRe", "DetPr", "AssRe", "AssPr",
        ] {
            let (a, b) = (o[key].as_f64().unwrap(), t[key].as_f64().unwrap());
            assert!((a - b).abs() <= 1e-6, "{name} {key}: gsr {a} official {b}");
        }
        for (i, row) in o["per_alpha"].as_array().unwrap().iter().enumerate() {
            for key in ["TP", "FN", "FP"] {
                assert_eq!(row[key], t[key][i], "{name} alpha {i} {key}");
            }
        }
    }
}
