//! `gsr eval-id`: identification figures of predictions in the official layout: team side
//! and role accuracy over matched detections, jersey precision and recall per tracklet
//! (see [`gsr::eval::attributes`]).

use clap::Args;
use rayon::prelude::*;

use super::eval::EvalInputs;
use super::Failure;
use gsr::dataset::{read_labels, read_predictions, Split};
use gsr::eval::attributes::{attribute_counts, AttributeCounts};
use gsr::eval::gs_hota::{find_predictions, resolve_tracker, select_sequences};

#[derive(Args, Debug)]
pub struct EvalIdArgs {
    #[command(flatten)]
    inputs: EvalInputs,
}

fn pct(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else {
        format!("{:.1}", 100.0 * x)
    }
}

fn row(name: &str, c: &AttributeCounts) -> String {
    format!(
        "{name:<10} {:>7} {:>7} {:>6} {:>6} {:>9} {:>8} {:>10} {:>9} {:>9}\n",
        c.matched,
        c.unmatched_gt,
        pct(c.team_accuracy()),
        pct(c.role_accuracy()),
        format!("{}/{}", c.tracks_given_right, c.tracks_given),
        pct(c.jersey_precision()),
        format!("{}/{}", c.tracks_found, c.tracks_numbered),
        pct(c.jersey_recall()),
        pct(if c.numbered_pairs == 0 {
            f64::NAN
        } else {
            c.numbered_right as f64 / c.numbered_pairs as f64
        }),
    )
}

pub fn run(a: EvalIdArgs) -> Result<(), Failure> {
    let a = &a.inputs;
    let input = |e: anyhow::Error| Failure::Input(e);
    let split: Split = a
        .split
        .parse()
        .map_err(|e: String| input(anyhow::anyhow!(e)))?;
    let tracker =
        resolve_tracker(&a.pred, split, a.tracker.as_deref()).map_err(|e| input(e.into()))?;
    let dirs = select_sequences(&a.gt, split, a.seqs.as_deref()).map_err(|e| input(e.into()))?;
    let per_seq: Vec<(String, AttributeCounts)> = dirs
        .par_iter()
        .map(|d| {
            if d.is_mot() {
                return Err(input(anyhow::anyhow!(
                    "{}: a MOT sequence (gt/gt.txt) has no annotated identities per detection; gsr eval-id needs a {}, gsr eval --space image scores MOT sequences",
                    d.path.display(),
                    gsr::dataset::LABELS_FILE
                )));
            }
            let labels = read_labels(&d.labels_path()).map_err(|e| input(e.into()))?;
            let file =
                find_predictions(&a.pred, split, &tracker, &d.name).map_err(|e| input(e.into()))?;
            let preds = read_predictions(&file).map_err(|e| input(e.into()))?;
            Ok((
                d.name.clone(),
                attribute_counts(&labels.persons, &preds.records),
            ))
        })
        .collect::<Result<_, Failure>>()?;
    let mut total = AttributeCounts::default();
    let mut out = format!(
        "{:<10} {:>7} {:>7} {:>6} {:>6} {:>9} {:>8} {:>10} {:>9} {:>9}\n",
        "sequence",
        "matched",
        "missed",
        "team%",
        "role%",
        "jersey",
        "prec%",
        "numbered",
        "recall%",
        "det-rec%"
    );
    for (name, c) in &per_seq {
        total.merge(c);
        out.push_str(&row(name, c));
    }
    out.push_str(&row("COMBINED", &total));
    out.push_str(&format!(
        "numbered player detections: {} right, {} wrong, {} null; unnumbered given a number: {} of {}\n",
        total.numbered_right,
        total.numbered_wrong,
        total.numbered_pairs - total.numbered_right - total.numbered_wrong,
        total.unnumbered_given,
        total.unnumbered_pairs
    ));
    print!("{out}");
    Ok(())
}
