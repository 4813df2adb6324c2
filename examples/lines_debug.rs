//! Per-file figures of the line solver for a look at its failures:
//! `cargo run --release --example lines_debug -- LINES_DIR [--unlabelled]` fits each SoccerNet
//! line-annotation JSON as `gsr eval-calib --lines` does ([`FitParams::annotated_lines`], the
//! labelling and its mirror) and prints its accuracy at 5 px (the better of the labelling and
//! its mirror), the classes counted, the fit's rms, and each class that is not a true
//! positive: the worst distance of its annotated points to the projection (px at 960x540),
//! `fn` when the camera does not project it, `unann@D` when it is projected and not annotated
//! (D: how far its projection reaches inside the image, px).

use std::path::PathBuf;

use gsr::calib::{fit_camera_best_labelling, named_observations, FitParams, Model};
use gsr::dataset::read_line_annotations;
use gsr::eval::calibration::{
    class_outcomes, distance_to_polyline, mirror_labels, projected_polylines, scale_points,
    ClassOutcome, Polylines, EVAL_HEIGHT, EVAL_WIDTH,
};
use rayon::prelude::*;

/// Accuracy at 5 px of a projection against one labelling (the metric's own per-class
/// outcomes), the classes counted, and what each class that is not a true positive missed by.
fn score(proj: &Polylines, ann: &Polylines) -> (f64, usize, Vec<String>) {
    let (w, h) = (EVAL_WIDTH as f64, EVAL_HEIGHT as f64);
    let outcomes = class_outcomes(proj, ann, 5.0);
    let tp = outcomes
        .iter()
        .filter(|(_, o)| *o == ClassOutcome::Tp)
        .count();
    let bad = outcomes
        .iter()
        .filter(|(_, o)| *o != ClassOutcome::Tp)
        .map(|(k, o)| match (o, ann.get(k), proj.get(k)) {
            (ClassOutcome::Fn, ..) => format!("{k}:fn"),
            (_, Some(pts), Some(pl)) => {
                let worst = pts
                    .iter()
                    .map(|p| distance_to_polyline(*p, pl))
                    .fold(0.0, f64::max);
                format!("{k}:{worst:.1}")
            }
            (_, _, pl) => {
                let depth = pl
                    .into_iter()
                    .flatten()
                    .map(|q| q[0].min(q[1]).min(w - 1.0 - q[0]).min(h - 1.0 - q[1]))
                    .fold(0.0, f64::max);
                format!("{k}:unann@{depth:.1}")
            }
        })
        .collect();
    let n = outcomes.len();
    let acc = if n == 0 { 0.0 } else { tp as f64 / n as f64 };
    (acc, n, bad)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first().map(PathBuf::from) else {
        eprintln!("usage: lines_debug LINES_DIR [--unlabelled]");
        std::process::exit(2);
    };
    let unlabelled = args.iter().any(|a| a == "--unlabelled");
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect(),
        Err(e) => {
            eprintln!("{}: {e}", dir.display());
            std::process::exit(1);
        }
    };
    files.sort();
    let model = Model::new();
    let params = FitParams::annotated_lines();
    let rows: Vec<(String, Option<f64>, String)> = files
        .par_iter()
        .map(|f| {
            let name = f
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .to_string();
            let lines = match read_line_annotations(f) {
                Ok(l) => l,
                Err(e) => return (name, None, format!("unreadable: {e}")),
            };
            let px = scale_points(&lines, EVAL_WIDTH, EVAL_HEIGHT);
            let mirrored = mirror_labels(&px);
            let labellings = if unlabelled {
                vec![named_observations(&px, false)]
            } else {
                vec![
                    named_observations(&px, true),
                    named_observations(&mirrored, true),
                ]
            };
            let Some(fit) =
                fit_camera_best_labelling(&model, &labellings, EVAL_WIDTH, EVAL_HEIGHT, &params)
            else {
                return (name, None, "no camera".into());
            };
            let proj = projected_polylines(&fit.params.to_camera(), EVAL_WIDTH, EVAL_HEIGHT, 0.9);
            let (a, b) = (score(&proj, &px), score(&proj, &mirrored));
            // As the metric: the mirror unless the labelling is strictly better.
            let (acc, n, bad) = if a.0 > b.0 { a } else { b };
            let text = format!("n={n} rms={:.2} {}", fit.rms_px, bad.join(" "));
            (name, Some(acc), text)
        })
        .collect();
    let (mut sum, mut n) = (0.0, 0usize);
    for (name, acc, text) in &rows {
        match acc {
            Some(a) => {
                println!("{name} {a:.3} {text}");
                sum += a;
                n += 1;
            }
            None => println!("{name} - {text}"),
        }
    }
    eprintln!(
        "mean acc@5 over {n} cameras of {} files: {:.4}",
        rows.len(),
        sum / n.max(1) as f64
    );
}
