//! Speed of the calibration of one rendered 1920x1080 broadcast frame: the full camera search
//! (a frame with nothing to track from) and the tracked refinement from the previous frame's
//! camera (the common case inside a clip). The marking evidence is extracted once, outside the
//! timed loops (its cost is in `benches/field.rs`). With `../shared/realdata` beside the
//! checkout, the same two on real 1080p frames: frames 1 and 2 of `sequences/snmot060`.

use criterion::{criterion_group, criterion_main, Criterion};

mod common;

use gsr::calib::{calibrate_evidence, CalibParams, CameraParams, FrameEvidence, FreeParams, Model};
use gsr::field::{GrassModel, GrassParams};

/// Two consecutive frames' evidence and the first frame's camera.
struct Pair<'a> {
    model: &'a Model,
    first: &'a FrameEvidence,
    second: &'a FrameEvidence,
    start: CameraParams,
    free: FreeParams,
    params: &'a CalibParams,
}

impl Pair<'_> {
    /// The full search on the first frame and the refinement of the second from its camera.
    fn bench(&self, c: &mut Criterion, group: &str) {
        let mut g = c.benchmark_group(group);
        g.sample_size(10);
        g.bench_function("full_search", |bch| {
            bch.iter(|| {
                calibrate_evidence(self.model, self.first, None, self.free, true, self.params)
            })
        });
        g.bench_function("tracked", |bch| {
            bch.iter(|| {
                calibrate_evidence(
                    self.model,
                    self.second,
                    Some(self.start),
                    self.free,
                    false,
                    self.params,
                )
            })
        });
        g.finish();
    }
}

fn bench_calib(c: &mut Criterion) {
    let (_dir, seq) = common::broadcast_clip(2);
    let (a, b) = (common::frame(&seq, 1), common::frame(&seq, 2));
    let grass = GrassModel::fit(&[&a], &GrassParams::default()).expect("grass");
    let params = CalibParams::default();
    let (ev_a, ev_b) = (
        FrameEvidence::of_image(&a, &grass, &params),
        FrameEvidence::of_image(&b, &grass, &params),
    );
    let model = Model::new();
    let free = FreeParams {
        position: true,
        k1: true,
    };
    let first = calibrate_evidence(&model, &ev_a, None, free, true, &params);
    let start = first.camera.expect("the first frame calibrates");
    let pair = Pair {
        model: &model,
        first: &ev_a,
        second: &ev_b,
        start,
        free,
        params: &params,
    };
    pair.bench(c, "calib_1920x1080");
    // Real frames, when the material is there.
    let real = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/realdata/sequences/snmot060/img1");
    let (Ok(ra), Ok(rb)) = (
        image::open(real.join("000001.jpg")),
        image::open(real.join("000002.jpg")),
    ) else {
        return;
    };
    let (ra, rb) = (ra.to_rgb8(), rb.to_rgb8());
    let grass = GrassModel::fit(&[&ra], &GrassParams::default()).expect("grass");
    let (ev_a, ev_b) = (
        FrameEvidence::of_image(&ra, &grass, &params),
        FrameEvidence::of_image(&rb, &grass, &params),
    );
    let Some(start) = calibrate_evidence(&model, &ev_a, None, free, true, &params).camera else {
        return;
    };
    let pair = Pair {
        model: &model,
        first: &ev_a,
        second: &ev_b,
        start,
        free,
        params: &params,
    };
    pair.bench(c, "calib_real_snmot060_1920x1080");
}

criterion_group!(benches, bench_calib);
criterion_main!(benches);
