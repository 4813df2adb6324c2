//! `gsr ablation`: the module ablation of the SoccerNet-GSR paper (its Table 3) on a dataset
//! split: GS-HOTA of the full classical pipeline, of each module alone (that module classical,
//! every other stage from the ground truth) and of the ground truth through the pipeline (every
//! stage an oracle: the ceiling of the writer and evaluator).

use std::path::PathBuf;

use clap::Args;

use super::run::{run_args, RunArgs};
use super::Failure;
use gsr::dataset::{write_atomic, Split};
use gsr::eval::{evaluate_dataset, EvalParams};

#[derive(Args, Debug)]
pub struct AblationArgs {
    /// Dataset root holding <split>/SNGS-XXX/{img1/, Labels-GameState.json}.
    #[arg(long)]
    gt: PathBuf,
    /// Split: train, valid, test or challenge.
    #[arg(long, default_value = "valid")]
    split: String,
    /// Work folder: one prediction root per row (ROOT/<row>/...), and ablation.json.
    #[arg(long, default_value = "gsr-ablation")]
    out: PathBuf,
    /// Frame rate of the clips.
    #[arg(long, default_value_t = 25.0)]
    fps: f64,
    /// Run rows again even when their predictions exist.
    #[arg(long)]
    force: bool,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
}

/// The rows: name, what is classical, oracle list.
const ROWS: [(&str, &str, &str); 8] = [
    (
        "oracles",
        "nothing (all ground truth)",
        "calibration,tracking,team,role,jersey",
    ),
    ("calibration", "calibration", "tracking,team,role,jersey"),
    (
        "detection",
        "detection + tracking",
        "calibration,team,role,jersey",
    ),
    (
        "tracking",
        "tracking (GT boxes)",
        "calibration,detection,team,role,jersey",
    ),
    ("team", "team", "calibration,tracking,role,jersey"),
    ("role", "role", "calibration,tracking,team,jersey"),
    ("jersey", "jersey", "calibration,tracking,team,role"),
    ("full", "everything", "none"),
];

pub fn run(a: AblationArgs) -> Result<(), Failure> {
    let split: Split = a
        .split
        .parse()
        .map_err(|e: String| Failure::Input(anyhow::anyhow!(e)))?;
    let split_dir = a.gt.join(split.as_str());
    if !split_dir.is_dir() {
        return Err(Failure::Input(anyhow::anyhow!(
            "no split folder {}",
            split_dir.display()
        )));
    }
    let mut rows = Vec::new();
    for (row, classical, oracle) in ROWS {
        let pred = a.out.join(row);
        let args = RunArgs {
            split: a.split.clone(),
            fps: a.fps,
            oracle: oracle.into(),
            force: a.force,
            quiet: true,
            silent: true,
            ..RunArgs::with_defaults(std::slice::from_ref(&split_dir), &pred)
        };
        if !a.quiet {
            eprintln!("ablation: {row} (classical: {classical})");
        }
        run_args(&args)?;
        let rep = evaluate_dataset(
            &a.gt,
            &pred,
            split,
            Some("gsr"),
            None,
            &EvalParams::default(),
        )
        .map_err(|e| Failure::Input(e.into()))?;
        rows.push((row, classical, oracle, rep.combined.clone()));
    }
    let mut table = format!(
        "{:<12} {:<28} {:>8} {:>8} {:>8} {:>8}\n",
        "row", "classical", "GS-HOTA", "DetA", "AssA", "LocA"
    );
    let mut json = Vec::new();
    for (row, classical, oracle, r) in &rows {
        let s = gsr::eval::report::summary(r);
        let get = |k: &str| {
            s.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| *v)
                .unwrap_or(f64::NAN)
        };
        table.push_str(&format!(
            "{row:<12} {classical:<28} {:>8.2} {:>8.2} {:>8.2} {:>8.2}\n",
            get("GS-HOTA"),
            get("DetA"),
            get("AssA"),
            get("LocA")
        ));
        json.push(serde_json::json!({
            "row": row,
            "classical": classical,
            "oracles": oracle,
            "GS-HOTA": get("GS-HOTA"),
            "DetA": get("DetA"),
            "AssA": get("AssA"),
            "LocA": get("LocA"),
        }));
    }
    print!("{table}");
    let text = serde_json::to_string_pretty(&json).map_err(|e| Failure::Internal(e.into()))?;
    write_atomic(&a.out.join("ablation.json"), text.as_bytes())
        .map_err(|e| Failure::Input(e.into()))?;
    Ok(())
}
