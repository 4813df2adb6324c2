//! GS-HOTA as sn-trackeval 0.4.0 computes it (DESIGN.md section 5): HOTA whose similarity is a
//! Gaussian of the pitch distance between bottom-middle points (0.05 at `tau`), set to zero
//! where role, team and jersey do not all agree (null equals null), after the evaluator's
//! attribute normalisation. `EvalSpace::Image` is plain HOTA with box IoU on `bbox_image`.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::hota::{self, HotaFrame, HotaResult, HotaSequence};
use crate::dataset::{
    self, frame_order_key, prediction_path, sequence_dirs, DatasetError, Labels, PersonRecord,
    Predictions, Split,
};
use crate::geom::ImageBox;
use crate::state::{JerseyNumber, Role, Team};

/// Which similarity the evaluation uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalSpace {
    /// Gaussian of the pitch distance, with the identity check (GS-HOTA).
    Pitch,
    /// Box IoU in the image, no identity check (plain HOTA).
    Image,
}

/// Evaluation settings, the official defaults by `Default`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalParams {
    /// Distance in metres at which the similarity falls to 0.05 (default 5).
    pub tau_m: f64,
    /// Compare roles (default true).
    pub use_roles: bool,
    /// Compare teams (default true).
    pub use_teams: bool,
    /// Compare jersey numbers (default true).
    pub use_jerseys: bool,
    /// Similarity space (default pitch).
    pub space: EvalSpace,
}

impl Default for EvalParams {
    fn default() -> Self {
        EvalParams {
            tau_m: 5.0,
            use_roles: true,
            use_teams: true,
            use_jerseys: true,
            space: EvalSpace::Pitch,
        }
    }
}

impl EvalParams {
    /// sigma = sqrt(tau^2 / (-2 ln 0.05)): 2.0427 m for tau = 5 m.
    pub fn sigma_m(&self) -> f64 {
        (self.tau_m * self.tau_m / (-2.0 * 0.05f64.ln())).sqrt()
    }

    /// Whether the identity check is applied at all.
    fn identity_checked(&self) -> bool {
        self.space == EvalSpace::Pitch
    }
}

/// Attributes after the evaluator's normalisation: team only for players and goalkeepers,
/// jersey only for players; a disabled attribute becomes null for everybody.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Identity {
    role: Option<Role>,
    team: Option<Team>,
    jersey: Option<JerseyNumber>,
}

fn normalise(rec: &PersonRecord, p: &EvalParams) -> Identity {
    if !p.identity_checked() {
        return Identity {
            role: None,
            team: None,
            jersey: None,
        };
    }
    let a = &rec.attributes;
    let role = p.use_roles.then_some(a.role);
    let team_kept = p.use_teams
        && (!p.use_roles || matches!(role, Some(Role::Player) | Some(Role::Goalkeeper)));
    let jersey_kept = p.use_jerseys && (!p.use_roles || role == Some(Role::Player));
    Identity {
        role,
        team: if team_kept { a.team } else { None },
        jersey: if jersey_kept { a.jersey } else { None },
    }
}

#[derive(Debug, Clone, Copy)]
enum Geometry {
    Point(f64, f64),
    Box(ImageBox),
}

#[derive(Debug, Clone)]
struct Det {
    track_id: u64,
    identity: Identity,
    geometry: Geometry,
}

/// Detections per scored frame of one side (ground truth or predictions).
struct Side {
    frames: Vec<Vec<Det>>,
}

/// Scored images, in the evaluator's order (by the integer image id).
struct Timeline {
    index_of: HashMap<String, usize>,
}

impl Timeline {
    fn new(labels: &Labels) -> Self {
        let mut scored: Vec<(u64, &str)> = labels
            .images
            .iter()
            .filter(|i| i.is_scored())
            .map(|i| {
                (
                    frame_order_key(&i.image_id).unwrap_or(0),
                    i.image_id.as_str(),
                )
            })
            .collect();
        scored.sort_by_key(|x| x.0);
        Timeline {
            index_of: scored
                .iter()
                .enumerate()
                .map(|(t, (_, id))| (id.to_string(), t))
                .collect(),
        }
    }

    fn len(&self) -> usize {
        self.index_of.len()
    }
}

/// What the evaluator needs from one record, or why the record is unusable.
fn geometry_of(
    rec: &PersonRecord,
    params: &EvalParams,
    file: &Path,
    path: &str,
) -> Result<Geometry, DatasetError> {
    match params.space {
        EvalSpace::Pitch => match &rec.bbox_pitch {
            Some(b) if b.is_finite() => Ok(Geometry::Point(b.x_bottom_middle, b.y_bottom_middle)),
            Some(_) => Err(DatasetError::invalid(
                file,
                format!("{path}.bbox_pitch"),
                "not finite",
            )),
            None => Err(DatasetError::invalid(
                file,
                format!("{path}.bbox_pitch"),
                format!("missing or null on scored image {}", rec.image_id),
            )),
        },
        EvalSpace::Image => match &rec.bbox_image {
            Some(b) if [b.x, b.y, b.w, b.h].iter().all(|v| v.is_finite()) => {
                Ok(Geometry::Box(b.to_box()))
            }
            Some(_) => Err(DatasetError::invalid(
                file,
                format!("{path}.bbox_image"),
                "not finite",
            )),
            None => Err(DatasetError::invalid(
                file,
                format!("{path}.bbox_image"),
                format!("missing or null on scored image {}", rec.image_id),
            )),
        },
    }
}

/// The official evaluator's fallback for prediction image ids that are not 10 characters long:
/// the last 4 characters are a 0-based frame index.
fn legacy_image_id(image_id: &str, split: Split, seq_name: &str) -> Option<String> {
    let chars: Vec<char> = image_id.chars().collect();
    let tail: String = chars[chars.len().saturating_sub(4)..].iter().collect();
    let frame: u64 = tail.trim().parse().ok()?;
    let seq_id = seq_name.rsplit('-').next()?;
    Some(format!("{}{}{:06}", split.index(), seq_id, frame + 1))
}

fn collect_side(
    records: &[PersonRecord],
    timeline: &Timeline,
    params: &EvalParams,
    file: &Path,
    key: &str,
    legacy: Option<(Split, &str)>,
) -> Result<Side, DatasetError> {
    let mut frames: Vec<Vec<Det>> = vec![Vec::new(); timeline.len()];
    let mut seen: HashSet<(usize, u64)> = HashSet::new();
    for (i, rec) in records.iter().enumerate() {
        let path = format!("{key}[{i}]");
        let t = match timeline.index_of.get(&rec.image_id) {
            Some(&t) => t,
            None => {
                // Ground truth on unscored frames, and predictions with a 10-character id that
                // is not scored, are dropped; other prediction ids get the legacy mapping.
                let Some((split, seq)) = legacy else { continue };
                if rec.image_id.chars().count() == 10 {
                    continue;
                }
                match legacy_image_id(&rec.image_id, split, seq)
                    .and_then(|id| timeline.index_of.get(&id))
                {
                    Some(&t) => t,
                    None => continue,
                }
            }
        };
        if rec.attributes.role == Role::Ball {
            continue;
        }
        let geometry = geometry_of(rec, params, file, &path)?;
        if !seen.insert((t, rec.track_id)) {
            return Err(DatasetError::invalid(
                file,
                format!("{path}.track_id"),
                format!(
                    "track id {} appears more than once in image {}",
                    rec.track_id, rec.image_id
                ),
            ));
        }
        frames[t].push(Det {
            track_id: rec.track_id,
            identity: normalise(rec, params),
            geometry,
        });
    }
    Ok(Side { frames })
}

fn contiguous_ids(side: &Side) -> (HashMap<u64, usize>, usize) {
    let ids: BTreeSet<u64> = side.frames.iter().flatten().map(|d| d.track_id).collect();
    let n = ids.len();
    (
        ids.into_iter().enumerate().map(|(i, id)| (id, i)).collect(),
        n,
    )
}

fn similarity(g: &Det, p: &Det, sigma: f64, check_identity: bool) -> f64 {
    if check_identity && g.identity != p.identity {
        return 0.0;
    }
    match (g.geometry, p.geometry) {
        (Geometry::Point(gx, gy), Geometry::Point(px, py)) => {
            let (dx, dy) = (gx - px, gy - py);
            let d = (dx * dx + dy * dy).sqrt();
            let z = d / sigma;
            (-0.5 * (z * z)).exp()
        }
        (Geometry::Box(a), Geometry::Box(b)) => a.iou(&b),
        _ => unreachable!("both sides use the same space"),
    }
}

/// Sizes of one evaluated sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SequenceCounts {
    pub scored_frames: usize,
    pub gt_dets: usize,
    pub pred_dets: usize,
    pub gt_ids: usize,
    pub pred_ids: usize,
}

/// Builds the HOTA input of one sequence from its ground truth and predictions.
///
/// `gt_file` and `pred_file` are only used to name files in errors; `seq_name` and `split`
/// serve the evaluator's legacy image-id mapping.
pub fn build_sequence(
    labels: &Labels,
    preds: &Predictions,
    params: &EvalParams,
    split: Split,
    seq_name: &str,
    gt_file: &Path,
    pred_file: &Path,
) -> Result<(HotaSequence, SequenceCounts), DatasetError> {
    let timeline = Timeline::new(labels);
    let gt = collect_side(
        &labels.persons,
        &timeline,
        params,
        gt_file,
        "annotations",
        None,
    )?;
    let pr = collect_side(
        &preds.records,
        &timeline,
        params,
        pred_file,
        "predictions",
        Some((split, seq_name)),
    )?;
    let (gt_map, num_gt_ids) = contiguous_ids(&gt);
    let (pr_map, num_pred_ids) = contiguous_ids(&pr);
    let sigma = params.sigma_m();
    let check = params.identity_checked();
    let frames: Vec<HotaFrame> = gt
        .frames
        .iter()
        .zip(&pr.frames)
        .map(|(g, p)| {
            let mut sim = Vec::with_capacity(g.len() * p.len());
            for gd in g {
                for pd in p {
                    sim.push(similarity(gd, pd, sigma, check));
                }
            }
            HotaFrame {
                gt_ids: g.iter().map(|d| gt_map[&d.track_id]).collect(),
                pred_ids: p.iter().map(|d| pr_map[&d.track_id]).collect(),
                similarity: sim,
            }
        })
        .collect();
    let counts = SequenceCounts {
        scored_frames: timeline.len(),
        gt_dets: gt.frames.iter().map(Vec::len).sum(),
        pred_dets: pr.frames.iter().map(Vec::len).sum(),
        gt_ids: num_gt_ids,
        pred_ids: num_pred_ids,
    };
    Ok((
        HotaSequence {
            frames,
            num_gt_ids,
            num_pred_ids,
        },
        counts,
    ))
}

/// Why a dataset could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    #[error("{dir}: no tracker folder found")]
    NoTracker { dir: PathBuf },
    #[error("{dir}: several trackers ({names}); choose one with --tracker")]
    AmbiguousTracker { dir: PathBuf, names: String },
    #[error("sequence {name} is not in {dir}")]
    UnknownSequence { name: String, dir: PathBuf },
    #[error("{file}: prediction file not found")]
    MissingPredictions { file: PathBuf },
    #[error("tau must be a positive number of metres, got {0}")]
    BadTau(f64),
}

/// The score of one sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceScore {
    pub name: String,
    pub counts: SequenceCounts,
    pub result: HotaResult,
}

/// Scores of every evaluated sequence and of their combination.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalReport {
    pub tracker: String,
    pub sequences: Vec<SequenceScore>,
    pub combined: HotaResult,
}

/// Picks the tracker folder under `pred_root/SoccerNetGS-<split>`: the named one, or the only
/// one there.
pub fn resolve_tracker(
    pred_root: &Path,
    split: Split,
    tracker: Option<&str>,
) -> Result<String, EvalError> {
    if let Some(t) = tracker {
        return Ok(t.to_string());
    }
    let dir = pred_root.join(format!("SoccerNetGS-{}", split.as_str()));
    let entries = std::fs::read_dir(&dir).map_err(|e| DatasetError::Io {
        file: dir.clone(),
        source: e,
    })?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    match names.len() {
        0 => Err(EvalError::NoTracker { dir }),
        1 => Ok(names.remove(0)),
        _ => Err(EvalError::AmbiguousTracker {
            dir,
            names: names.join(", "),
        }),
    }
}

/// Evaluates the predictions of one tracker against a ground-truth split, sequences in
/// parallel. `seqs` restricts the evaluation to the named sequences (default: all of the split).
pub fn evaluate_dataset(
    gt_root: &Path,
    pred_root: &Path,
    split: Split,
    tracker: Option<&str>,
    seqs: Option<&[String]>,
    params: &EvalParams,
) -> Result<EvalReport, EvalError> {
    if !(params.tau_m.is_finite() && params.tau_m > 0.0) {
        return Err(EvalError::BadTau(params.tau_m));
    }
    let tracker = resolve_tracker(pred_root, split, tracker)?;
    let mut dirs = sequence_dirs(gt_root, split)?;
    if let Some(wanted) = seqs {
        let split_dir = gt_root.join(split.as_str());
        let mut chosen = Vec::new();
        for name in wanted {
            match dirs.iter().find(|d| &d.name == name) {
                Some(d) => chosen.push(d.clone()),
                None => {
                    return Err(EvalError::UnknownSequence {
                        name: name.clone(),
                        dir: split_dir,
                    })
                }
            }
        }
        dirs = chosen;
    }
    let sequences: Vec<SequenceScore> = dirs
        .par_iter()
        .map(|d| -> Result<SequenceScore, EvalError> {
            let gt_file = d.labels_path();
            let pred_file = prediction_path(pred_root, split, &tracker, &d.name);
            if !pred_file.is_file() {
                return Err(EvalError::MissingPredictions { file: pred_file });
            }
            let (labels, preds) = rayon::join(
                || dataset::read_labels(&gt_file),
                || dataset::read_predictions(&pred_file),
            );
            let (labels, preds) = (labels?, preds?);
            let (seq, counts) = build_sequence(
                &labels, &preds, params, split, &d.name, &gt_file, &pred_file,
            )?;
            Ok(SequenceScore {
                name: d.name.clone(),
                counts,
                result: hota::eval_sequence(&seq),
            })
        })
        .collect::<Result<_, _>>()?;
    let combined = hota::combine(&sequences.iter().map(|s| &s.result).collect::<Vec<_>>());
    Ok(EvalReport {
        tracker,
        sequences,
        combined,
    })
}
