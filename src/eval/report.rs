//! Presenting evaluation results: the on-screen table and the JSON report.

use serde_json::{json, Map, Value};

use super::gs_hota::EvalReport;
use super::hota::{alphas, mean, HotaResult, NUM_ALPHAS};

/// The summary figures, in percent (mean over the 19 alphas x 100), in display order.
pub fn summary(r: &HotaResult) -> [(&'static str, f64); 8] {
    [
        ("GS-HOTA", 100.0 * mean(&r.hota)),
        ("DetA", 100.0 * mean(&r.det_a)),
        ("AssA", 100.0 * mean(&r.ass_a)),
        ("LocA", 100.0 * mean(&r.loc_a)),
        ("DetRe", 100.0 * mean(&r.det_re)),
        ("DetPr", 100.0 * mean(&r.det_pr)),
        ("AssRe", 100.0 * mean(&r.ass_re)),
        ("AssPr", 100.0 * mean(&r.ass_pr)),
    ]
}

/// One result as a JSON object: every summary figure at full precision, and per alpha the
/// counts and the figures at that alpha (fractions).
pub fn result_json(r: &HotaResult) -> Value {
    let mut obj = Map::new();
    for (k, v) in summary(r) {
        obj.insert(k.to_string(), json!(v));
    }
    let a = alphas();
    let per_alpha: Vec<Value> = (0..NUM_ALPHAS)
        .map(|i| {
            json!({
                "alpha": a[i],
                "TP": r.tp[i] as u64,
                "FN": r.fn_[i] as u64,
                "FP": r.fp[i] as u64,
                "HOTA": r.hota[i],
                "DetA": r.det_a[i],
                "AssA": r.ass_a[i],
                "LocA": r.loc_a[i],
            })
        })
        .collect();
    obj.insert("per_alpha".into(), Value::Array(per_alpha));
    Value::Object(obj)
}

/// The whole report: `{"tracker", "sequences": {name: {...}}, "combined": {...}}`.
pub fn report_json(report: &EvalReport) -> Value {
    let mut seqs = Map::new();
    for s in &report.sequences {
        let mut v = result_json(&s.result);
        if let Value::Object(o) = &mut v {
            o.insert(
                "counts".into(),
                json!({
                    "scored_frames": s.counts.scored_frames,
                    "gt_dets": s.counts.gt_dets,
                    "pred_dets": s.counts.pred_dets,
                    "gt_ids": s.counts.gt_ids,
                    "pred_ids": s.counts.pred_ids,
                }),
            );
        }
        seqs.insert(s.name.clone(), v);
    }
    json!({
        "tracker": report.tracker,
        "sequences": Value::Object(seqs),
        "combined": result_json(&report.combined),
    })
}

/// The table printed by `gsr eval`: one row per sequence and COMBINED, percent, 2 decimals.
pub fn table(report: &EvalReport) -> String {
    let headers = summary(&report.combined).map(|(k, _)| k);
    let name_w = report
        .sequences
        .iter()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(0)
        .max("COMBINED".len());
    let mut out = format!("{:<name_w$}", "sequence");
    for h in headers {
        out.push_str(&format!(" {h:>8}"));
    }
    out.push('\n');
    let mut row = |name: &str, r: &HotaResult| {
        out.push_str(&format!("{name:<name_w$}"));
        for (_, v) in summary(r) {
            out.push_str(&format!(" {v:>8.2}"));
        }
        out.push('\n');
    };
    for s in &report.sequences {
        row(&s.name, &s.result);
    }
    row("COMBINED", &report.combined);
    out
}
