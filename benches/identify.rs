//! Speed of the identification evidence (what `gsr bench` reports as "of which identification
//! evidence"): the kit colours and the number read of every athlete box of one rendered
//! 1920x1080 broadcast frame (ground-truth boxes, so detection is outside the timed loop), the
//! whole frame through `Observer::observe`, and the two parts alone (kit sampling of every box,
//! number reading of every box). When `../shared/realdata/sequences/snmot060` is beside the
//! checkout, the same on its first real 1080p frame (ground-truth boxes), the clip that
//! `gsr bench` times the evidence on.

use criterion::{criterion_group, criterion_main, Criterion};

mod common;
use image::RgbImage;

use gsr::dataset::{read_labels, read_mot_rows, LABELS_FILE};
use gsr::field::{GrassModel, GrassParams};
use gsr::geom::ImageBox;
use gsr::identify::colour::KitSampler;
use gsr::identify::jersey::{read_number, DigitTemplates};
use gsr::identify::IdentifyParams;
use gsr::pipeline::identification::Observer;
use gsr::state::Role;

fn bench_identify(c: &mut Criterion) {
    let (_dir, seq) = common::broadcast_clip(1);
    let img = common::frame(&seq, 1);
    let labels = read_labels(&seq.join(LABELS_FILE)).expect("labels");
    let boxes: Vec<ImageBox> = labels
        .persons
        .iter()
        .filter(|p| p.attributes.role != Role::Ball)
        .filter_map(|p| p.bbox_image.as_ref().map(|b| b.to_box()))
        .collect();
    let params = IdentifyParams::default();
    bench_frame(c, "identify_evidence", &img, &boxes, &params);
    bench_real(c, &params);
}

/// The evidence of the first frame of the real clip snmot060, when it is there.
fn bench_real(c: &mut Criterion, params: &IdentifyParams) {
    let seq = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/realdata/sequences/snmot060");
    let (Ok(rows), Ok(img)) = (
        read_mot_rows(&seq.join("gt/gt.txt")),
        image::open(seq.join("img1/000001.jpg")),
    ) else {
        eprintln!("no snmot060 beside the checkout: real-frame bench skipped");
        return;
    };
    let boxes: Vec<ImageBox> = rows
        .iter()
        .filter(|r| r.frame == 1)
        .map(|r| r.bbox.to_box())
        .collect();
    bench_frame(
        c,
        "identify_evidence_snmot060",
        &img.to_rgb8(),
        &boxes,
        params,
    );
}

/// One group `{name}_{boxes}_boxes`: the whole frame's evidence, then its kit samples and its
/// number reads alone, against the frame's own grass model.
fn bench_frame(
    c: &mut Criterion,
    name: &str,
    img: &RgbImage,
    boxes: &[ImageBox],
    params: &IdentifyParams,
) {
    let grass = GrassModel::fit(&[img], &GrassParams::default()).expect("grass");
    let observer = Observer::new(Some(&grass), params);
    let sampler = KitSampler::new(&grass, params.kit.clone());
    let templates = DigitTemplates::new(&params.jersey);
    let mut g = c.benchmark_group(format!("{name}_{}_boxes", boxes.len()));
    g.sample_size(30);
    g.bench_function("observe_frame", |b| b.iter(|| observer.observe(img, boxes)));
    g.bench_function("kit_samples", |b| {
        b.iter(|| boxes.iter().filter_map(|x| sampler.sample(img, x)).count())
    });
    g.bench_function("number_reads", |b| {
        b.iter(|| {
            boxes
                .iter()
                .filter_map(|x| read_number(img, x, &templates, &params.jersey))
                .count()
        })
    });
    g.finish();
}

criterion_group!(benches, bench_identify);
criterion_main!(benches);
