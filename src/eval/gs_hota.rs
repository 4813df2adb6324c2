//! GS-HOTA as sn-trackeval 0.4.0 computes it (DESIGN.md section 5): HOTA whose similarity is a
//! Gaussian of the pitch distance between bottom-middle points (0.05 at `tau`), set to zero
//! where role, team and jersey do not all agree (null equals null), after the evaluator's
//! attribute normalisation. `EvalSpace::Image` is plain HOTA with box IoU on `bbox_image`.
//! The same similarity matrices also give the CLEAR MOT ([`super::clear`]) and Identity
//! ([`super::identity`]) metrics, as TrackEval computes them on whatever similarity the dataset
//! provides.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::clear::{self, ClearResult};
use super::hota::{self, HotaFrame, HotaResult, HotaSequence};
use super::identity::{self, IdentityResult};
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
    /// Similarity a CLEAR or Identity match needs (TrackEval's `THRESHOLD`, default 0.5).
    pub match_threshold: f64,
}

impl Default for EvalParams {
    fn default() -> Self {
        EvalParams {
            tau_m: 5.0,
            use_roles: true,
            use_teams: true,
            use_jerseys: true,
            space: EvalSpace::Pitch,
            match_threshold: clear::DEFAULT_THRESHOLD,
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
    let frame = dataset::legacy_frame_index(image_id)?;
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
                let Some(id) = legacy_image_id(&rec.image_id, split, seq) else {
                    return Err(DatasetError::invalid(
                        file,
                        format!("{path}.image_id"),
                        format!(
                            "{:?} is neither a 10-character image id nor a frame index",
                            rec.image_id
                        ),
                    ));
                };
                match timeline.index_of.get(&id) {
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
    #[error("tau must be a number of metres of at least 0.001, got {0}")]
    BadTau(f64),
    #[error("the match threshold must be a similarity in [0, 1], got {0}")]
    BadThreshold(f64),
    #[error("{file}: MOT ground truth has image boxes only; evaluate it with --space image")]
    MotNeedsImageSpace { file: PathBuf },
    #[error("{gameinfo}: an identity file is for MOT ground truth, but the sequence has {labels}")]
    GameinfoWithLabels { gameinfo: PathBuf, labels: PathBuf },
}

/// The score of one sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceScore {
    pub name: String,
    pub counts: SequenceCounts,
    /// HOTA (GS-HOTA in pitch space).
    pub result: HotaResult,
    /// CLEAR MOT at `EvalParams::match_threshold`.
    pub clear: ClearResult,
    /// IDF1 / IDP / IDR at `EvalParams::match_threshold`.
    pub identity: IdentityResult,
}

/// Scores of every evaluated sequence and of their combination.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalReport {
    pub tracker: String,
    pub sequences: Vec<SequenceScore>,
    /// HOTA of all sequences combined.
    pub combined: HotaResult,
    /// CLEAR of all sequences combined (counts summed).
    pub combined_clear: ClearResult,
    /// Identity of all sequences combined (counts summed).
    pub combined_identity: IdentityResult,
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

/// The sequences of a ground-truth split, or the named ones (each once, in the order named; an
/// unknown name is an error).
pub fn select_sequences(
    gt_root: &Path,
    split: Split,
    seqs: Option<&[String]>,
) -> Result<Vec<crate::dataset::SequenceDir>, EvalError> {
    let dirs = sequence_dirs(gt_root, split)?;
    let Some(wanted) = seqs else {
        return Ok(dirs);
    };
    let split_dir = gt_root.join(split.as_str());
    let mut chosen: Vec<crate::dataset::SequenceDir> = Vec::new();
    for name in wanted {
        if chosen.iter().any(|d| &d.name == name) {
            continue; // named twice: evaluated once, as the official evaluator does
        }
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
    Ok(chosen)
}

/// The prediction file of a sequence: `<tracker>/<seq>.json`, or `<tracker>/data/<seq>.json`
/// (the official evaluator's default TRACKER_SUB_FOLDER).
pub fn find_predictions(
    pred_root: &Path,
    split: Split,
    tracker: &str,
    seq: &str,
) -> Result<std::path::PathBuf, EvalError> {
    let pred_file = prediction_path(pred_root, split, tracker, seq);
    if pred_file.is_file() {
        return Ok(pred_file);
    }
    match pred_file
        .parent()
        .map(|p| p.join("data").join(format!("{seq}.json")))
    {
        Some(f) if f.is_file() => Ok(f),
        _ => Err(EvalError::MissingPredictions { file: pred_file }),
    }
}

/// Scores one sequence: HOTA, CLEAR and Identity over the same similarity matrices.
pub fn score_sequence(
    name: &str,
    labels: &Labels,
    preds: &Predictions,
    params: &EvalParams,
    split: Split,
    gt_file: &Path,
    pred_file: &Path,
) -> Result<SequenceScore, DatasetError> {
    let (seq, counts) = build_sequence(labels, preds, params, split, name, gt_file, pred_file)?;
    let thr = params.match_threshold;
    let (result, (clear, identity)) = rayon::join(
        || hota::eval_sequence(&seq),
        || {
            rayon::join(
                || clear::eval_sequence(&seq, thr),
                || identity::eval_sequence(&seq, thr),
            )
        },
    );
    Ok(SequenceScore {
        name: name.to_string(),
        counts,
        result,
        clear,
        identity,
    })
}

/// The report of scored sequences: each one, and their combination as TrackEval combines them.
pub fn combine_scores(tracker: &str, sequences: Vec<SequenceScore>) -> EvalReport {
    let combined = hota::combine(&sequences.iter().map(|s| &s.result).collect::<Vec<_>>());
    let combined_clear = clear::combine(&sequences.iter().map(|s| &s.clear).collect::<Vec<_>>());
    let combined_identity =
        identity::combine(&sequences.iter().map(|s| &s.identity).collect::<Vec<_>>());
    EvalReport {
        tracker: tracker.to_string(),
        sequences,
        combined,
        combined_clear,
        combined_identity,
    }
}

fn check_params(params: &EvalParams) -> Result<(), EvalError> {
    if !(params.tau_m.is_finite() && params.tau_m >= 1e-3) {
        return Err(EvalError::BadTau(params.tau_m));
    }
    if !(0.0..=1.0).contains(&params.match_threshold) {
        return Err(EvalError::BadThreshold(params.match_threshold));
    }
    Ok(())
}

/// The prediction file of a sequence in MOT-format ground truth: `<tracker>/<seq>.txt` or
/// `<tracker>/data/<seq>.txt` (TrackEval's layout), else the JSON of [`find_predictions`].
pub fn find_mot_predictions(
    pred_root: &Path,
    split: Split,
    tracker: &str,
    seq: &str,
) -> Result<PathBuf, EvalError> {
    let json = prediction_path(pred_root, split, tracker, seq);
    let txt = json.with_extension("txt");
    if txt.is_file() {
        return Ok(txt);
    }
    if let Some(f) = json
        .parent()
        .map(|p| p.join("data").join(format!("{seq}.txt")))
        .filter(|f| f.is_file())
    {
        return Ok(f);
    }
    find_predictions(pred_root, split, tracker, seq)
}

fn is_mot_file(file: &Path) -> bool {
    file.extension().and_then(|e| e.to_str()) == Some("txt")
}

/// Ground truth of a sequence folder: its `Labels-GameState.json`, or its MOT ground truth
/// (`gt/gt.txt` with the identities of `gameinfo`, default `<dir>/gameinfo.ini`), with the file
/// to name in errors. MOT ground truth has image boxes only: it needs `EvalSpace::Image`.
pub fn load_ground_truth(
    dir: &Path,
    gameinfo: Option<&Path>,
    params: &EvalParams,
    split: Split,
) -> Result<(Labels, PathBuf, bool), EvalError> {
    let labels_file = dir.join(dataset::LABELS_FILE);
    if labels_file.is_file() {
        if let Some(g) = gameinfo {
            return Err(EvalError::GameinfoWithLabels {
                gameinfo: g.to_path_buf(),
                labels: labels_file,
            });
        }
        return Ok((dataset::read_labels(&labels_file)?, labels_file, false));
    }
    let gt_file = dir.join(dataset::MOT_GT_FILE);
    if !gt_file.is_file() {
        return Err(DatasetError::Layout {
            dir: dir.to_path_buf(),
            reason: format!(
                "no {} and no MOT {}",
                dataset::LABELS_FILE,
                dataset::MOT_GT_FILE
            ),
        }
        .into());
    }
    if params.space != EvalSpace::Image {
        return Err(EvalError::MotNeedsImageSpace { file: gt_file });
    }
    let mot = dataset::read_mot_sequence(dir, gameinfo, split)?;
    Ok((mot.labels, gt_file, true))
}

/// Reads predictions for a ground truth: a JSON prediction file, or MOT rows (`.txt`) keyed by
/// frame number; against MOT ground truth, JSON image ids are re-keyed by their frame number.
pub fn load_predictions(
    pred_file: &Path,
    labels: &Labels,
    mot_gt: bool,
    split: Split,
) -> Result<Predictions, DatasetError> {
    if is_mot_file(pred_file) {
        let rows = dataset::read_mot_rows(pred_file)?;
        let mut preds = dataset::mot_predictions(&rows, split);
        if !mot_gt {
            // Key the frames like the ground truth's image ids.
            let seq = labels
                .images
                .iter()
                .find_map(|i| dataset::ImageId::parse(&i.image_id))
                .map(|id| id.sequence)
                .unwrap_or(dataset::MOT_SEQUENCE_NUMBER);
            for (r, row) in preds.records.iter_mut().zip(&rows) {
                r.image_id = dataset::ImageId::new(split, seq, row.frame).to_string();
            }
        }
        return Ok(preds);
    }
    let mut preds = dataset::read_predictions(pred_file)?;
    if mot_gt {
        dataset::rekey_to_mot_frames(&mut preds, split);
    }
    Ok(preds)
}

/// Evaluates one sequence folder (SoccerNet-GSR or MOT-format ground truth) against one
/// prediction file (JSON or MOT rows); `tracker` names the predictions in the report.
pub fn evaluate_sequence_files(
    gt_dir: &Path,
    pred_file: &Path,
    gameinfo: Option<&Path>,
    params: &EvalParams,
    split: Split,
    tracker: &str,
) -> Result<EvalReport, EvalError> {
    check_params(params)?;
    if !pred_file.is_file() {
        return Err(EvalError::MissingPredictions {
            file: pred_file.to_path_buf(),
        });
    }
    let (labels, gt_file, mot) = load_ground_truth(gt_dir, gameinfo, params, split)?;
    let preds = load_predictions(pred_file, &labels, mot, split)?;
    let name = gt_dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let score = score_sequence(&name, &labels, &preds, params, split, &gt_file, pred_file)?;
    Ok(combine_scores(tracker, vec![score]))
}

/// Evaluates the predictions of one tracker against a ground-truth split, sequences in
/// parallel. `seqs` restricts the evaluation to the named sequences (default: all of the split).
/// MOT-format sequences (`gt/gt.txt`, SoccerNet-Tracking) are scored in image space against
/// `<tracker>/<seq>.txt` (or the JSON predictions, keyed by frame number).
pub fn evaluate_dataset(
    gt_root: &Path,
    pred_root: &Path,
    split: Split,
    tracker: Option<&str>,
    seqs: Option<&[String]>,
    params: &EvalParams,
) -> Result<EvalReport, EvalError> {
    check_params(params)?;
    let tracker = resolve_tracker(pred_root, split, tracker)?;
    let dirs = select_sequences(gt_root, split, seqs)?;
    let sequences: Vec<SequenceScore> = dirs
        .par_iter()
        .map(|d| -> Result<SequenceScore, EvalError> {
            let mot = d.is_mot();
            let pred_file = if mot {
                find_mot_predictions(pred_root, split, &tracker, &d.name)?
            } else {
                find_predictions(pred_root, split, &tracker, &d.name)?
            };
            let (labels, preds, gt_file) = if mot {
                let (labels, gt_file, _) = load_ground_truth(&d.path, None, params, split)?;
                let preds = load_predictions(&pred_file, &labels, true, split)?;
                (labels, preds, gt_file)
            } else {
                let gt_file = d.labels_path();
                let (labels, preds) = rayon::join(
                    || dataset::read_labels(&gt_file),
                    || dataset::read_predictions(&pred_file),
                );
                (labels?, preds?, gt_file)
            };
            Ok(score_sequence(
                &d.name, &labels, &preds, params, split, &gt_file, &pred_file,
            )?)
        })
        .collect::<Result<_, _>>()?;
    Ok(combine_scores(&tracker, sequences))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{BboxPitch, ImageInfo, JsonScalar, RecordAttributes, SequenceInfo};

    fn image(id: &str, scored: bool) -> ImageInfo {
        ImageInfo {
            image_id: id.into(),
            file_name: "x.jpg".into(),
            width: 1920,
            height: 1080,
            is_labeled: true,
            has_labeled_person: true,
            has_labeled_pitch: scored,
            has_labeled_camera: true,
            ignore_regions_x: vec![],
            ignore_regions_y: vec![],
        }
    }

    fn rec(
        image_id: &str,
        track_id: u64,
        role: Role,
        team: Option<Team>,
        jersey: Option<u16>,
        x: f64,
    ) -> PersonRecord {
        PersonRecord {
            id: Some(JsonScalar::from(format!("{image_id}-{track_id}"))),
            image_id: image_id.into(),
            track_id,
            supercategory: "object".into(),
            category_id: JsonScalar::from(1u32),
            attributes: RecordAttributes {
                role,
                team,
                jersey: jersey.map(|j| JerseyNumber::new(j).unwrap()),
            },
            bbox_image: Some(crate::dataset::BboxImage::from_box(&ImageBox::new(
                10.0 * x,
                0.0,
                10.0,
                20.0,
            ))),
            bbox_pitch: Some(BboxPitch {
                x_bottom_left: x,
                y_bottom_left: 0.0,
                x_bottom_right: x,
                y_bottom_right: 0.0,
                x_bottom_middle: x,
                y_bottom_middle: 0.0,
            }),
            confidence: None,
        }
    }

    fn labels(images: Vec<ImageInfo>, persons: Vec<PersonRecord>) -> Labels {
        Labels {
            info: SequenceInfo {
                name: "SNGS-021".into(),
                im_dir: "img1".into(),
                frame_rate: 25.0,
                seq_length: images.len() as u32,
                im_ext: ".jpg".into(),
                version: None,
            },
            images,
            categories: vec![],
            persons,
            pitches: vec![],
            cameras: vec![],
        }
    }

    fn sims(gt: PersonRecord, pred: PersonRecord, params: &EvalParams) -> Vec<f64> {
        let l = labels(vec![image("2021000001", true)], vec![gt]);
        let p = Predictions {
            records: vec![pred],
            skipped_non_object: 0,
        };
        let (seq, _) = build_sequence(
            &l,
            &p,
            params,
            Split::Valid,
            "SNGS-021",
            Path::new("g"),
            Path::new("p"),
        )
        .unwrap();
        seq.frames[0].similarity.clone()
    }

    const ID: &str = "2021000001";

    #[test]
    fn similarity_is_gaussian_with_005_at_tau() {
        let p = EvalParams::default();
        assert!((p.sigma_m() - 2.042694913268175).abs() < 1e-12);
        let s = sims(
            rec(ID, 1, Role::Player, Some(Team::Left), Some(7), 0.0),
            rec(ID, 9, Role::Player, Some(Team::Left), Some(7), 5.0),
            &p,
        );
        assert!((s[0] - 0.05).abs() < 1e-12, "{s:?}");
    }

    #[test]
    fn identity_rules_follow_the_official_normalisation() {
        let p = EvalParams::default();
        let player = |team, jersey| rec(ID, 1, Role::Player, team, jersey, 0.0);
        // Null equals null, a number against null does not match.
        assert!(
            sims(
                player(Some(Team::Left), None),
                player(Some(Team::Left), None),
                &p
            )[0] > 0.99
        );
        assert_eq!(
            sims(
                player(Some(Team::Left), None),
                player(Some(Team::Left), Some(7)),
                &p
            )[0],
            0.0
        );
        assert_eq!(
            sims(
                player(Some(Team::Left), Some(7)),
                player(Some(Team::Left), None),
                &p
            )[0],
            0.0
        );
        assert_eq!(
            sims(
                player(Some(Team::Left), Some(7)),
                player(Some(Team::Right), Some(7)),
                &p
            )[0],
            0.0
        );
        // Goalkeeper jerseys are ignored, their teams are not.
        let gk = |team, jersey| rec(ID, 1, Role::Goalkeeper, team, jersey, 0.0);
        assert!(
            sims(
                gk(Some(Team::Left), Some(1)),
                gk(Some(Team::Left), None),
                &p
            )[0] > 0.99
        );
        assert_eq!(
            sims(
                gk(Some(Team::Left), Some(1)),
                gk(Some(Team::Right), Some(1)),
                &p
            )[0],
            0.0
        );
        // Referees: team and jersey ignored; the role still counts.
        let referee = rec(ID, 1, Role::Referee, Some(Team::Left), Some(3), 0.0);
        let referee_pred = rec(ID, 1, Role::Referee, None, None, 0.0);
        assert!(sims(referee.clone(), referee_pred.clone(), &p)[0] > 0.99);
        assert_eq!(sims(referee.clone(), player(None, None), &p)[0], 0.0);
        // Without roles, team and jersey are compared for everybody.
        let no_roles = EvalParams {
            use_roles: false,
            ..EvalParams::default()
        };
        assert_eq!(
            sims(referee.clone(), referee_pred.clone(), &no_roles)[0],
            0.0
        );
        assert!(
            sims(
                referee,
                rec(ID, 1, Role::Player, Some(Team::Left), Some(3), 0.0),
                &no_roles
            )[0] > 0.99
        );
        // Switching an attribute off makes it match whatever it is.
        let no_jerseys = EvalParams {
            use_jerseys: false,
            ..EvalParams::default()
        };
        assert!(
            sims(
                player(Some(Team::Left), Some(7)),
                player(Some(Team::Left), Some(8)),
                &no_jerseys
            )[0] > 0.99
        );
        // Image space ignores identity entirely.
        let image = EvalParams {
            space: EvalSpace::Image,
            ..EvalParams::default()
        };
        assert_eq!(
            sims(
                player(Some(Team::Left), Some(7)),
                player(None, Some(9)),
                &image
            )[0],
            1.0
        );
    }

    #[test]
    fn frames_balls_and_legacy_ids_are_selected_as_the_evaluator_does() {
        let images = vec![
            image("2021000002", true),
            image("2021000001", true),
            image("2021000003", false),
        ];
        let p = |id: &str, t| rec(id, t, Role::Player, Some(Team::Left), None, 0.0);
        let gt = vec![
            p("2021000001", 1),
            p("2021000002", 1),
            p("2021000003", 1), // unscored
            rec("2021000001", 50, Role::Ball, None, None, 3.0),
        ];
        let preds = Predictions {
            records: vec![
                p("2021000001", 4),
                p("2021000003", 4), // unscored frame: dropped
                p("2021000099", 4), // not in the ground truth: dropped
                p("1", 5),          // legacy 0-based index 1 -> frame 2
                p("x0000", 6),      // legacy index 0 -> frame 1
                rec("2021000002", 7, Role::Ball, None, None, 0.0), // balls are not scored
            ],
            skipped_non_object: 0,
        };
        let l = labels(images, gt);
        let (seq, counts) = build_sequence(
            &l,
            &preds,
            &EvalParams::default(),
            Split::Valid,
            "SNGS-021",
            Path::new("g"),
            Path::new("p"),
        )
        .unwrap();
        assert_eq!(counts.scored_frames, 2);
        // Frames in image-id order: 000001 then 000002.
        assert_eq!(seq.frames[0].gt_ids.len(), 1);
        assert_eq!(seq.frames[0].pred_ids.len(), 2); // track 4 and legacy track 6
        assert_eq!(seq.frames[1].pred_ids.len(), 1); // legacy track 5
        assert_eq!(counts.gt_dets, 2);
        assert_eq!(counts.pred_dets, 3);
        assert_eq!(counts.pred_ids, 3);
    }

    #[test]
    fn duplicate_track_ids_in_a_frame_are_errors() {
        let l = labels(
            vec![image(ID, true)],
            vec![rec(ID, 1, Role::Player, None, None, 0.0)],
        );
        let preds = Predictions {
            records: vec![
                rec(ID, 2, Role::Player, None, None, 0.0),
                rec(ID, 2, Role::Player, None, None, 1.0),
            ],
            skipped_non_object: 0,
        };
        let e = build_sequence(
            &l,
            &preds,
            &EvalParams::default(),
            Split::Valid,
            "SNGS-021",
            Path::new("g"),
            Path::new("p.json"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("p.json") && e.contains("predictions[1].track_id"),
            "{e}"
        );
    }
}
