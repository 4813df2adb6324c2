//! Speed of `gsr::field::analyse_frame` on one rendered 1920x1080 broadcast frame (the grass
//! model is fitted once, outside the timed loop, as the pipeline fits it once per clip).

use criterion::{criterion_group, criterion_main, Criterion};

mod common;

use gsr::field::{analyse_frame, FieldParams, GrassModel, GrassParams};

fn bench_field(c: &mut Criterion) {
    let (_dir, seq) = common::broadcast_clip(1);
    let img = common::frame(&seq, 1);
    let grass = GrassModel::fit(&[&img], &GrassParams::default()).expect("grass");
    let fp = FieldParams::default();
    let mut g = c.benchmark_group("field_1920x1080");
    g.bench_function("analyse_frame", |b| {
        b.iter(|| analyse_frame(&img, &grass, &fp))
    });
    g.bench_function("grass_fit", |b| {
        b.iter(|| GrassModel::fit(&[&img], &GrassParams::default()))
    });
    g.finish();
}

criterion_group!(benches, bench_field);
criterion_main!(benches);
