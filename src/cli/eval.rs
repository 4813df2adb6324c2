//! `gsr eval`: GS-HOTA (or image-space HOTA), CLEAR MOT and Identity metrics of predictions in
//! the official layout.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::Failure;
use gsr::dataset::{write_atomic, Split};
use gsr::eval::gs_hota::{find_mot_predictions, find_predictions, resolve_tracker};
use gsr::eval::{
    evaluate_dataset, evaluate_sequence_files, report, EvalError, EvalParams, EvalSpace,
};

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SpaceArg {
    /// GS-HOTA: pitch distance with the identity check.
    Pitch,
    /// Plain HOTA with box IoU on bbox_image, identity ignored.
    Image,
}

/// Which ground truth and predictions a scoring command reads (`gsr eval`, `gsr eval-id`).
#[derive(Args, Debug)]
pub struct EvalInputs {
    /// Ground-truth root holding <split>/SNGS-XXX/Labels-GameState.json (or MOT-format
    /// sequences <split>/<name>/gt/gt.txt, SoccerNet-Tracking); `gsr eval` also takes one
    /// sequence folder.
    #[arg(long)]
    pub gt: PathBuf,
    /// Prediction root holding SoccerNetGS-<split>/<tracker>/SNGS-XXX.json (or <name>.txt, MOT
    /// rows); `gsr eval` of one sequence folder also takes the prediction file itself.
    #[arg(long)]
    pub pred: PathBuf,
    /// Split: train, valid, test or challenge.
    #[arg(long, default_value = "valid")]
    pub split: String,
    /// Tracker folder name (default: the only one there).
    #[arg(long)]
    pub tracker: Option<String>,
    /// Comma-separated sequence names (default: every sequence of the split).
    #[arg(long, value_delimiter = ',')]
    pub seqs: Option<Vec<String>>,
}

#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    inputs: EvalInputs,
    /// Distance tolerance in metres: the similarity is 0.05 at this distance.
    #[arg(long, default_value_t = 5.0)]
    tau: f64,
    /// Do not compare roles.
    #[arg(long)]
    no_roles: bool,
    /// Do not compare teams.
    #[arg(long)]
    no_teams: bool,
    /// Do not compare jersey numbers.
    #[arg(long)]
    no_jerseys: bool,
    /// Similarity space.
    #[arg(long, value_enum, default_value = "pitch")]
    space: SpaceArg,
    /// Similarity a CLEAR (MOTA) or Identity (IDF1) match needs.
    #[arg(long, default_value_t = 0.5)]
    match_threshold: f64,
    /// Identities of a MOT-format sequence (`trackletID_N= player team left;10` lines) when
    /// the sequence folder has no gameinfo.ini of its own; only with one sequence folder as
    /// --gt.
    #[arg(long)]
    gameinfo: Option<PathBuf>,
    /// Also write every figure at full precision to this JSON file.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Whether `dir` is one sequence folder rather than a dataset root.
fn is_sequence_folder(dir: &std::path::Path) -> bool {
    dir.join(gsr::dataset::LABELS_FILE).is_file() || gsr::dataset::is_mot_sequence(dir)
}

pub fn run(a: EvalArgs) -> Result<(), Failure> {
    let i = &a.inputs;
    let split: Split = i
        .split
        .parse()
        .map_err(|e: String| Failure::Input(anyhow::anyhow!(e)))?;
    let params = EvalParams {
        tau_m: a.tau,
        use_roles: !a.no_roles,
        use_teams: !a.no_teams,
        use_jerseys: !a.no_jerseys,
        space: match a.space {
            SpaceArg::Pitch => EvalSpace::Pitch,
            SpaceArg::Image => EvalSpace::Image,
        },
        match_threshold: a.match_threshold,
    };
    let input = |e: EvalError| Failure::Input(e.into());
    let rep = if is_sequence_folder(&i.gt) {
        if i.seqs.is_some() {
            return Err(Failure::Input(anyhow::anyhow!(
                "--seqs chooses sequences of a dataset root, but {} is one sequence folder",
                i.gt.display()
            )));
        }
        let (pred_file, tracker) = if i.pred.is_dir() {
            let name =
                i.gt.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
            let tracker = resolve_tracker(&i.pred, split, i.tracker.as_deref()).map_err(input)?;
            // MOT rows for MOT ground truth; the JSON for a SoccerNet-GSR sequence (as a
            // dataset root is scored), even when `--format both` wrote rows beside it.
            let file = if i.gt.join(gsr::dataset::LABELS_FILE).is_file() {
                find_predictions(&i.pred, split, &tracker, &name).map_err(input)?
            } else {
                find_mot_predictions(&i.pred, split, &tracker, &name).map_err(input)?
            };
            (file, tracker)
        } else {
            let stem = i
                .pred
                .file_stem()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            (i.pred.clone(), i.tracker.clone().unwrap_or(stem))
        };
        evaluate_sequence_files(
            &i.gt,
            &pred_file,
            a.gameinfo.as_deref(),
            &params,
            split,
            &tracker,
        )
        .map_err(input)?
    } else {
        if let Some(g) = &a.gameinfo {
            return Err(Failure::Input(anyhow::anyhow!(
                "--gameinfo {}: only with one sequence folder as --gt ({} is a dataset root; put a gameinfo.ini in each MOT sequence folder)",
                g.display(),
                i.gt.display()
            )));
        }
        evaluate_dataset(
            &i.gt,
            &i.pred,
            split,
            i.tracker.as_deref(),
            i.seqs.as_deref(),
            &params,
        )
        .map_err(input)?
    };
    print!("{}", report::table(&rep));
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&report::report_json(&rep))
            .map_err(|e| Failure::Internal(e.into()))?;
        write_atomic(path, text.as_bytes()).map_err(|e| Failure::Internal(e.into()))?;
    }
    Ok(())
}
