//! Evaluator benchmarks on a 750-frame, 25-athlete sequence (about 20,000 annotations):
//! reading the ground truth and the predictions, building the similarity matrices, HOTA, and
//! the whole `evaluate_dataset` as `gsr eval` runs it.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};

use gsr::dataset::{read_labels, read_predictions, Split, LABELS_FILE};
use gsr::eval::{build_sequence, evaluate_dataset, hota, EvalParams};
use gsr::synth::eval_cases::{benchmark_case, write_case};

fn bench_eval(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let case = benchmark_case(1, 750, 25, 1);
    write_case(dir.path(), &case).expect("write case");
    let gt_root = dir.path().join("gt");
    let pred_root = dir.path().join("pred");
    let gt_file = gt_root.join("valid").join("SNGS-001").join(LABELS_FILE);
    let pred_file = pred_root
        .join("SoccerNetGS-valid")
        .join("gen")
        .join("SNGS-001.json");
    let labels = read_labels(&gt_file).expect("labels");
    let preds = read_predictions(&pred_file).expect("predictions");
    let params = EvalParams::default();
    let (seq, _) = build_sequence(
        &labels,
        &preds,
        &params,
        Split::Valid,
        "SNGS-001",
        Path::new("gt"),
        Path::new("pred"),
    )
    .expect("sequence");

    let mut g = c.benchmark_group("eval_750x25");
    g.sample_size(20);
    g.bench_function("read_labels", |b| b.iter(|| read_labels(&gt_file).unwrap()));
    g.bench_function("read_predictions", |b| {
        b.iter(|| read_predictions(&pred_file).unwrap())
    });
    g.bench_function("build_similarities", |b| {
        b.iter(|| {
            build_sequence(
                &labels,
                &preds,
                &params,
                Split::Valid,
                "SNGS-001",
                Path::new("gt"),
                Path::new("pred"),
            )
            .unwrap()
        })
    });
    g.bench_function("hota", |b| b.iter(|| hota::eval_sequence(&seq)));
    g.bench_function("evaluate_dataset", |b| {
        b.iter(|| {
            evaluate_dataset(
                &gt_root,
                &pred_root,
                Split::Valid,
                Some("gen"),
                None,
                &params,
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench_eval);
criterion_main!(benches);
