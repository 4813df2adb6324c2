//! The assignment picks the same pairs as scipy's `linear_sum_assignment` on matrices full of
//! exact ties (fixture written by scripts/make_lsa_fixture.py with scipy 1.17.1), so that HOTA
//! with duplicate predictions matches the official evaluator.

use gsr::eval::assignment::max_weight_assignment;

#[test]
fn same_pairs_as_scipy_on_tied_matrices() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/lsa_scipy_ties.json"
    ))
    .unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert!(cases.len() >= 1000);
    let mut differ = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let rows = c["rows"].as_u64().unwrap() as usize;
        let cols = c["cols"].as_u64().unwrap() as usize;
        let score: Vec<f64> = c["score"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let want: Vec<(usize, usize)> = c["pairs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                (
                    p[0].as_u64().unwrap() as usize,
                    p[1].as_u64().unwrap() as usize,
                )
            })
            .collect();
        let got = max_weight_assignment(&score, rows, cols);
        if got != want {
            differ.push(k);
        }
    }
    assert!(
        differ.is_empty(),
        "{} of {} differ, e.g. case {:?}",
        differ.len(),
        cases.len(),
        differ.first()
    );
}
