//! Render speed of `gsr synth` at 1920x1080: a 4-frame broadcast clip per iteration (scene,
//! camera, per-pixel stadium, figures, post-processing, JPEG encoding and ground truth).

use criterion::{criterion_group, criterion_main, Criterion};

use gsr::synth::clip::{synth_clip, SynthParams};

fn bench_synth(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let p = SynthParams {
        frames: 4,
        ..SynthParams::default()
    };
    let mut g = c.benchmark_group("synth_1920x1080");
    g.sample_size(10);
    g.bench_function("clip_of_4_frames", |b| {
        b.iter(|| synth_clip(dir.path(), &p, &|_| {}).expect("render"))
    });
    g.finish();
}

criterion_group!(benches, bench_synth);
criterion_main!(benches);
