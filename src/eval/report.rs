//! Presenting evaluation results: the on-screen table and the JSON report.
//!
//! Each result object of the JSON report holds the HOTA summary (percent) and `per_alpha`
//! figures, the CLEAR / Identity headline figures (`MOTA`, `MOTP`, `IDF1`, `IDP`, `IDR` in
//! percent; `IDSW`, `MT`, `ML` counts), and every CLEAR and Identity field under TrackEval's own
//! names and units (fractions and counts) in the `CLEAR` and `Identity` objects.

use serde_json::{json, Map, Value};

use super::clear::ClearResult;
use super::gs_hota::EvalReport;
use super::hota::{alphas, mean, HotaResult, NUM_ALPHAS};
use super::identity::IdentityResult;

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

/// The tracking figures shown next to HOTA, in display order: ratios in percent, counts as
/// numbers; `TRK/GT` (not a TrackEval figure, `tracks_per_gt` in JSON) is the number of
/// predicted tracks matched to a true track, averaged over the true tracks matched at all.
pub fn tracking_summary(c: &ClearResult, i: &IdentityResult) -> [(&'static str, f64); 9] {
    [
        ("MOTA", 100.0 * c.mota),
        ("MOTP", 100.0 * c.motp),
        ("IDF1", 100.0 * i.idf1),
        ("IDP", 100.0 * i.idp),
        ("IDR", 100.0 * i.idr),
        ("IDSW", c.counts.idsw as f64),
        ("MT", c.counts.mt as f64),
        ("ML", c.counts.ml as f64),
        ("TRK/GT", c.tracks_per_gt),
    ]
}

/// Every CLEAR field under TrackEval's name, as TrackEval stores it (fractions and counts).
pub fn clear_json(c: &ClearResult) -> Value {
    let n = &c.counts;
    json!({
        "MOTA": c.mota, "MOTP": c.motp, "MODA": c.moda, "CLR_Re": c.recall,
        "CLR_Pr": c.precision, "MTR": c.mtr, "PTR": c.ptr, "MLR": c.mlr, "sMOTA": c.smota,
        "CLR_F1": c.f1, "FP_per_frame": c.fp_per_frame, "MOTAL": c.motal,
        "MOTP_sum": n.motp_sum, "CLR_TP": n.tp, "CLR_FN": n.fn_, "CLR_FP": n.fp,
        "IDSW": n.idsw, "MT": n.mt, "PT": n.pt, "ML": n.ml, "Frag": n.frag,
        "CLR_Frames": n.frames,
    })
}

/// Every Identity field under TrackEval's name (fractions and counts).
pub fn identity_json(i: &IdentityResult) -> Value {
    json!({
        "IDF1": i.idf1, "IDR": i.idr, "IDP": i.idp,
        "IDTP": i.counts.idtp, "IDFN": i.counts.idfn, "IDFP": i.counts.idfp,
    })
}

/// A result object: [`result_json`] plus the tracking figures and the `CLEAR` and `Identity`
/// objects.
fn full_result_json(h: &HotaResult, c: &ClearResult, i: &IdentityResult) -> Value {
    let mut v = result_json(h);
    if let Value::Object(o) = &mut v {
        for (k, x) in tracking_summary(c, i) {
            let value = if matches!(k, "IDSW" | "MT" | "ML") {
                json!(x as u64)
            } else {
                json!(x)
            };
            let key = if k == "TRK/GT" { "tracks_per_gt" } else { k };
            o.insert(key.to_string(), value);
        }
        o.insert("CLEAR".into(), clear_json(c));
        o.insert("Identity".into(), identity_json(i));
    }
    v
}

/// The whole report: `{"tracker", "sequences": {name: {...}}, "combined": {...}}`.
pub fn report_json(report: &EvalReport) -> Value {
    let mut seqs = Map::new();
    for s in &report.sequences {
        let mut v = full_result_json(&s.result, &s.clear, &s.identity);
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
        "combined": full_result_json(
            &report.combined,
            &report.combined_clear,
            &report.combined_identity,
        ),
    })
}

/// The tables printed by `gsr eval`: one row per sequence and COMBINED, percent with 2
/// decimals; first the HOTA figures, then the CLEAR / Identity ones (counts as integers).
pub fn table(report: &EvalReport) -> String {
    let mut out = hota_table(report);
    out.push('\n');
    out.push_str(&tracking_table(report));
    out
}

fn name_width(report: &EvalReport) -> usize {
    report
        .sequences
        .iter()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(0)
        .max("COMBINED".len())
}

fn tracking_table(report: &EvalReport) -> String {
    let name_w = name_width(report);
    let mut out = format!("{:<name_w$}", "sequence");
    for (h, _) in tracking_summary(&report.combined_clear, &report.combined_identity) {
        out.push_str(&format!(" {h:>8}"));
    }
    out.push('\n');
    let mut row = |name: &str, c: &ClearResult, i: &IdentityResult| {
        out.push_str(&format!("{name:<name_w$}"));
        for (k, v) in tracking_summary(c, i) {
            if matches!(k, "IDSW" | "MT" | "ML") {
                out.push_str(&format!(" {:>8}", v as u64));
            } else {
                out.push_str(&format!(" {v:>8.2}"));
            }
        }
        out.push('\n');
    };
    for s in &report.sequences {
        row(&s.name, &s.clear, &s.identity);
    }
    row(
        "COMBINED",
        &report.combined_clear,
        &report.combined_identity,
    );
    out
}

fn hota_table(report: &EvalReport) -> String {
    let headers = summary(&report.combined).map(|(k, _)| k);
    let name_w = name_width(report);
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
