//! `gsr eval-det`: detection precision, recall and F1 at an IoU threshold, the mean IoU of the
//! matches and the pitch-position error of matched boxes (see `gsr::eval::detection`), for the
//! per-image detection files of `gsr detect` against SoccerNet-GSR ground truth or YOLO labels.
//!
//! Pairing: a prediction file `<stem>.json` belongs to the ground-truth image whose file name
//! has that stem (`000001.jpg` <-> `000001.json`). With `--gt`, the images scored are those with
//! `has_labeled_person`, their boxes the person annotations (`bbox_image`) whose role is not
//! ball, with the pitch position of `bbox_pitch` (bottom middle) when present. Predictions for
//! sequence `SEQ_DIR` are read from `--pred DIR/<SEQ name>/` when that folder exists, else (one
//! sequence only) from `DIR` itself. With `--yolo`, every `<stem>.txt` of the folder is an
//! image, de-normalised with the size written in the prediction file. Every image with ground
//! truth needs a prediction file (possibly with no detections); prediction files without ground
//! truth are skipped and counted.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use clap::{ArgGroup, Args};
use rayon::prelude::*;
use serde_json::{json, Value};

use super::Failure;
use gsr::dataset::{
    read_detection_file, read_labels, read_yolo_labels, write_atomic, DetectionFile, LABELS_FILE,
};
use gsr::eval::detection::{
    match_image, DetectionBox, DetectionCounts, RoleCounts, DEFAULT_IOU_THRESHOLD,
};
use gsr::geom::PitchPoint;
use gsr::state::Role;

#[derive(Args, Debug)]
#[command(group(ArgGroup::new("truth").required(true).args(["gt", "yolo"])))]
pub struct EvalDetArgs {
    /// Folder of `<image stem>.json` detection files (with several --gt: one sub-folder per
    /// sequence, named like the sequence folder).
    #[arg(long)]
    pred: PathBuf,
    /// SoccerNet-GSR sequence folders holding Labels-GameState.json.
    #[arg(long, num_args = 1..)]
    gt: Vec<PathBuf>,
    /// Folder of YOLO label files `<image stem>.txt` (`class cx cy w h`, normalised).
    #[arg(long)]
    yolo: Option<PathBuf>,
    /// YOLO classes kept as ground truth (default goalkeeper, player, referee; 0 = ball).
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    yolo_classes: Vec<u32>,
    /// IoU a match needs.
    #[arg(long, default_value_t = DEFAULT_IOU_THRESHOLD)]
    iou: f64,
    /// Write every figure (and the per-image counts) to this JSON file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Also print one line per image.
    #[arg(long)]
    per_image: bool,
    /// Leave out predictions with role `other` (people `gsr detect` finds beyond the pitch
    /// lines), for ground truth that does not label staff, ball boys and assistants, such as
    /// the DFL boxes.
    #[arg(long)]
    skip_other: bool,
    /// Also score the roles of matched boxes: role accuracy, and recall and precision per role
    /// (the prediction's `role`; none counts as wrong). With --yolo, classes 1, 2 and 3 are
    /// goalkeeper, player and referee (the Roboflow football-players convention of the DFL
    /// boxes); with --gt, the annotated roles.
    #[arg(long)]
    roles: bool,
}

/// The role of a YOLO class in the Roboflow football-players convention (0 ball, 1 goalkeeper,
/// 2 player, 3 referee); None for any other class.
pub fn yolo_role(class: u32) -> Option<Role> {
    match class {
        1 => Some(Role::Goalkeeper),
        2 => Some(Role::Player),
        3 => Some(Role::Referee),
        _ => None,
    }
}

/// One evaluated image.
struct ImageResult {
    /// "SEQ/stem" with --gt, "stem" with --yolo.
    name: String,
    counts: DetectionCounts,
    roles: RoleCounts,
}

/// Ground truth of one image and where its predictions must be.
struct Truth {
    name: String,
    stem: String,
    pred_file: PathBuf,
    /// Boxes, or (YOLO) the file to read once the image size is known.
    boxes: TruthBoxes,
    /// Image size of the ground truth, when it has one.
    size: Option<(u32, u32)>,
}

enum TruthBoxes {
    /// Boxes with their annotated roles.
    Known(Vec<(DetectionBox, Option<Role>)>),
    Yolo(PathBuf),
}

fn input(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Input(e.into())
}

/// The `.json` stems of a prediction folder.
fn prediction_stems(dir: &Path) -> Result<BTreeSet<String>, Failure> {
    let entries = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot read the prediction folder", dir.display()))
        .map_err(input)?;
    let mut stems = BTreeSet::new();
    for e in entries {
        let p = e
            .with_context(|| format!("{}: cannot read the prediction folder", dir.display()))
            .map_err(input)?
            .path();
        if p.is_file() && p.extension().is_some_and(|x| x == "json") {
            if let Some(s) = p.file_stem() {
                stems.insert(s.to_string_lossy().into_owned());
            }
        }
    }
    Ok(stems)
}

fn stem_of(name: &str) -> String {
    Path::new(name)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| name.to_string())
}

/// The ground truth of SoccerNet sequences, and the number of prediction files without one.
fn soccernet_truth(pred: &Path, seqs: &[PathBuf]) -> Result<(Vec<Truth>, usize), Failure> {
    let mut truths = Vec::new();
    let mut skipped = 0;
    for seq in seqs {
        let seq_name = seq
            .canonicalize()
            .ok()
            .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_else(|| seq.display().to_string());
        let pred_dir = if pred.join(&seq_name).is_dir() {
            pred.join(&seq_name)
        } else if seqs.len() == 1 {
            pred.to_path_buf()
        } else {
            return Err(input(anyhow!(
                "{}: no prediction folder for sequence {seq_name} (several --gt sequences need \
                 --pred DIR/<sequence name>/)",
                pred.join(&seq_name).display()
            )));
        };
        let labels_file = seq.join(LABELS_FILE);
        let labels = read_labels(&labels_file).map_err(input)?;
        let mut by_image: HashMap<&str, Vec<usize>> = HashMap::new();
        for (k, p) in labels.persons.iter().enumerate() {
            by_image.entry(p.image_id.as_str()).or_default().push(k);
        }
        let mut stems_with_truth = BTreeSet::new();
        for img in labels.images.iter().filter(|i| i.has_labeled_person) {
            let stem = stem_of(&img.file_name);
            let mut boxes = Vec::new();
            for &k in by_image.get(img.image_id.as_str()).into_iter().flatten() {
                let p = &labels.persons[k];
                if p.attributes.role == Role::Ball {
                    continue;
                }
                let Some(b) = &p.bbox_image else {
                    return Err(input(anyhow!(
                        "{}: at annotations[{k}].bbox_image: missing on labelled image {}",
                        labels_file.display(),
                        img.file_name
                    )));
                };
                let pitch = p
                    .bbox_pitch
                    .filter(|bp| bp.is_finite())
                    .map(|bp| PitchPoint::new(bp.x_bottom_middle, bp.y_bottom_middle));
                boxes.push((
                    DetectionBox::new(b.to_box(), pitch),
                    Some(p.attributes.role),
                ));
            }
            truths.push(Truth {
                name: format!("{seq_name}/{stem}"),
                pred_file: pred_dir.join(format!("{stem}.json")),
                stem: stem.clone(),
                boxes: TruthBoxes::Known(boxes),
                size: Some((img.width, img.height)),
            });
            stems_with_truth.insert(stem);
        }
        skipped += prediction_stems(&pred_dir)?
            .difference(&stems_with_truth)
            .count();
    }
    Ok((truths, skipped))
}

/// The ground truth of a YOLO label folder, and the number of prediction files without one.
fn yolo_truth(pred: &Path, labels: &Path) -> Result<(Vec<Truth>, usize), Failure> {
    let entries = std::fs::read_dir(labels)
        .with_context(|| format!("{}: cannot read the YOLO label folder", labels.display()))
        .map_err(input)?;
    let mut stems = BTreeSet::new();
    for e in entries {
        let p = e
            .with_context(|| format!("{}: cannot read the YOLO label folder", labels.display()))
            .map_err(input)?
            .path();
        if p.is_file() && p.extension().is_some_and(|x| x == "txt") {
            if let Some(s) = p.file_stem() {
                stems.insert(s.to_string_lossy().into_owned());
            }
        }
    }
    if stems.is_empty() {
        return Err(input(anyhow!(
            "{}: no YOLO label file (*.txt)",
            labels.display()
        )));
    }
    let skipped = prediction_stems(pred)?.difference(&stems).count();
    let truths = stems
        .into_iter()
        .map(|stem| Truth {
            name: stem.clone(),
            pred_file: pred.join(format!("{stem}.json")),
            boxes: TruthBoxes::Yolo(labels.join(format!("{stem}.txt"))),
            stem,
            size: None,
        })
        .collect();
    Ok((truths, skipped))
}

/// Reads the predictions of one image and scores them.
fn score_image(
    t: &Truth,
    classes: &[u32],
    iou: f64,
    skip_other: bool,
) -> Result<ImageResult, Failure> {
    if !t.pred_file.is_file() {
        return Err(input(anyhow!(
            "image {}: prediction file {} not found (the detector must write one per image, \
             possibly with no detections)",
            t.name,
            t.pred_file.display()
        )));
    }
    let doc: DetectionFile = read_detection_file(&t.pred_file).map_err(input)?;
    if stem_of(&doc.image) != t.stem {
        return Err(input(anyhow!(
            "{}: at image: {:?} is not image {}",
            t.pred_file.display(),
            doc.image,
            t.stem
        )));
    }
    if let Some((w, h)) = t.size {
        if (w, h) != (doc.width, doc.height) {
            return Err(input(anyhow!(
                "{}: at width/height: {}x{} differs from the ground-truth image size {w}x{h}",
                t.pred_file.display(),
                doc.width,
                doc.height
            )));
        }
    }
    let (gt, gt_roles): (Vec<DetectionBox>, Vec<Option<Role>>) = match &t.boxes {
        TruthBoxes::Known(b) => b.iter().copied().unzip(),
        TruthBoxes::Yolo(file) => read_yolo_labels(file, doc.width, doc.height)
            .map_err(input)?
            .into_iter()
            .filter(|b| classes.contains(&b.class))
            .map(|b| (DetectionBox::new(b.image_box, None), yolo_role(b.class)))
            .unzip(),
    };
    let (pred, pred_roles): (Vec<DetectionBox>, Vec<Option<Role>>) = doc
        .detections
        .iter()
        .filter(|d| !(skip_other && d.role() == Some(Role::Other)))
        .map(|d| (DetectionBox::new(d.image_box(), d.pitch_point()), d.role()))
        .unzip();
    let matches = match_image(&gt, &pred, iou);
    Ok(ImageResult {
        name: t.name.clone(),
        counts: DetectionCounts::from_matches(gt.len(), pred.len(), &matches),
        roles: RoleCounts::of_matches(&matches, &gt_roles, &pred_roles),
    })
}

fn opt(v: Option<f64>) -> Value {
    v.map_or(Value::Null, |x| json!(x))
}

fn counts_json(c: &DetectionCounts) -> Value {
    let s = c.scores();
    json!({
        "images": c.images,
        "gt_boxes": c.gt_boxes,
        "pred_boxes": c.pred_boxes,
        "tp": c.tp,
        "fp": c.fp,
        "fn": c.fn_,
        "precision": s.precision,
        "recall": s.recall,
        "f1": s.f1,
        "mean_iou": opt(s.mean_iou),
        "pitch_pairs": s.pitch_pairs,
        "pitch_error_median_m": opt(s.pitch_error_median_m),
        "pitch_error_p95_m": opt(s.pitch_error_p95_m),
    })
}

/// The roles scored: every true role with matched boxes, and the predicted roles seen.
fn role_names(c: &RoleCounts) -> (Vec<Role>, Vec<Option<Role>>) {
    let truth: BTreeSet<Role> = c.confusion.keys().map(|k| k.0).collect();
    let pred: BTreeSet<Option<Role>> = c.confusion.keys().map(|k| k.1).collect();
    (truth.into_iter().collect(), pred.into_iter().collect())
}

fn pred_name(r: Option<Role>) -> &'static str {
    r.map_or("none", Role::as_str)
}

fn roles_json(c: &RoleCounts) -> Value {
    let (truth, pred) = role_names(c);
    let mut recall = serde_json::Map::new();
    let mut precision = serde_json::Map::new();
    let mut confusion = serde_json::Map::new();
    for &g in &truth {
        recall.insert(g.as_str().into(), opt(c.recall(g)));
        let row: serde_json::Map<String, Value> = pred
            .iter()
            .filter_map(|&p| {
                let n = c.confusion.get(&(g, p)).copied().unwrap_or(0);
                (n > 0).then(|| (pred_name(p).to_string(), json!(n)))
            })
            .collect();
        confusion.insert(g.as_str().into(), Value::Object(row));
    }
    for p in pred.iter().flatten() {
        precision.insert(p.as_str().into(), opt(c.precision(*p)));
    }
    json!({
        "matched": c.matched(),
        "correct": c.correct(),
        "accuracy": opt(c.accuracy()),
        "recall": recall,
        "precision": precision,
        "confusion": confusion,
    })
}

fn print_roles(c: &RoleCounts) {
    let (truth, pred) = role_names(c);
    println!(
        "role accuracy          {} ({} of {} matched boxes)",
        fmt_opt(c.accuracy(), ""),
        c.correct(),
        c.matched()
    );
    for &g in &truth {
        let (found, total) = c.of_role(g);
        println!(
            "recall {:<15} {} ({found} of {total})",
            g.as_str(),
            fmt_opt(c.recall(g), "")
        );
    }
    for p in pred.iter().flatten() {
        println!(
            "precision {:<12} {}",
            p.as_str(),
            fmt_opt(c.precision(*p), "")
        );
    }
    print!("confusion (true \\ predicted) {:>10}", "");
    for &p in &pred {
        print!(" {:>10}", pred_name(p));
    }
    println!();
    for &g in &truth {
        print!("  {:<38}", g.as_str());
        for &p in &pred {
            print!(" {:>10}", c.confusion.get(&(g, p)).copied().unwrap_or(0));
        }
        println!();
    }
}

fn fmt_opt(v: Option<f64>, unit: &str) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.3}{unit}"))
}

pub fn run(a: EvalDetArgs) -> Result<(), Failure> {
    if !(a.iou.is_finite() && a.iou > 0.0 && a.iou <= 1.0) {
        return Err(input(anyhow!("--iou must be in (0, 1], got {}", a.iou)));
    }
    let (truths, skipped) = match &a.yolo {
        Some(dir) => yolo_truth(&a.pred, dir)?,
        None => soccernet_truth(&a.pred, &a.gt)?,
    };
    let images: Vec<ImageResult> = truths
        .par_iter()
        .map(|t| score_image(t, &a.yolo_classes, a.iou, a.skip_other))
        .collect::<Result<_, _>>()?;
    let mut total = DetectionCounts::default();
    let mut roles = RoleCounts::default();
    for r in &images {
        total.merge(&r.counts);
        roles.merge(&r.roles);
    }
    let s = total.scores();
    if a.per_image {
        let w = images
            .iter()
            .map(|r| r.name.len())
            .max()
            .unwrap_or(0)
            .max(5);
        println!(
            "{:<w$} {:>5} {:>5} {:>5} {:>5} {:>5} {:>7} {:>7} {:>7}",
            "image", "gt", "pred", "tp", "fp", "fn", "prec", "recall", "f1"
        );
        for r in &images {
            let c = &r.counts;
            let si = c.scores();
            println!(
                "{:<w$} {:>5} {:>5} {:>5} {:>5} {:>5} {:>7.4} {:>7.4} {:>7.4}",
                r.name, c.gt_boxes, c.pred_boxes, c.tp, c.fp, c.fn_, si.precision, si.recall, si.f1
            );
        }
        println!();
    }
    println!("IoU threshold          {}", a.iou);
    println!("images                 {}", total.images);
    println!("skipped pred files     {skipped}");
    println!("GT boxes               {}", total.gt_boxes);
    println!("predicted boxes        {}", total.pred_boxes);
    println!("TP                     {}", total.tp);
    println!("FP                     {}", total.fp);
    println!("FN                     {}", total.fn_);
    println!("precision              {:.4}", s.precision);
    println!("recall                 {:.4}", s.recall);
    println!("F1                     {:.4}", s.f1);
    println!("mean IoU               {}", fmt_opt(s.mean_iou, ""));
    if s.pitch_pairs > 0 {
        println!("pitch pairs            {}", s.pitch_pairs);
        println!(
            "pitch error median     {}",
            fmt_opt(s.pitch_error_median_m, " m")
        );
        println!(
            "pitch error p95        {}",
            fmt_opt(s.pitch_error_p95_m, " m")
        );
    }
    if a.roles {
        print_roles(&roles);
    }
    if let Some(path) = &a.json {
        let mut doc = counts_json(&total);
        if let Value::Object(o) = &mut doc {
            if a.roles {
                o.insert("roles".into(), roles_json(&roles));
            }
            o.insert("iou_threshold".into(), json!(a.iou));
            o.insert("skipped_prediction_files".into(), json!(skipped));
            let per_image: Vec<Value> = images
                .iter()
                .map(|r| {
                    let mut v = counts_json(&r.counts);
                    if let Value::Object(m) = &mut v {
                        m.remove("images");
                        m.insert("image".into(), json!(r.name));
                    }
                    v
                })
                .collect();
            o.insert("per_image".into(), Value::Array(per_image));
        }
        let text = serde_json::to_string_pretty(&doc).map_err(|e| Failure::Internal(e.into()))?;
        write_atomic(path, text.as_bytes()).map_err(|e| Failure::Internal(e.into()))?;
    }
    Ok(())
}
