//! Speed of athlete detection on one rendered 1920x1080 broadcast frame, with the frame's
//! ground-truth camera (the size prior and the marking band) and without one (the prior then
//! comes from the blobs), and with the camera but the HOG shape check off, or the search for
//! people in front of the boards off (their costs are the differences), and two frames at once
//! on two threads (the clip throughput). Decoding is outside the timed loop.

use criterion::{criterion_group, criterion_main, Criterion};

mod common;

use gsr::dataset::{read_labels, LABELS_FILE};
use gsr::detect::{ClipDetector, DetectParams};
use gsr::field::{GrassModel, GrassParams};

fn bench_detect(c: &mut Criterion) {
    let (_dir, seq) = common::broadcast_clip(2);
    let (img, img2) = (common::frame(&seq, 1), common::frame(&seq, 2));
    let labels = read_labels(&seq.join(LABELS_FILE)).expect("labels");
    let cam = labels.cameras[0].parameters.clone();
    let cam2 = labels.cameras[1].parameters.clone();
    let det = ClipDetector::new(
        GrassModel::fit(&[&img], &GrassParams::default()).expect("grass"),
        DetectParams::default(),
    );
    let no_hog = ClipDetector::new(
        GrassModel::fit(&[&img], &GrassParams::default()).expect("grass"),
        DetectParams {
            hog_min_z: None,
            ..DetectParams::default()
        },
    );
    let no_edge = ClipDetector::new(
        GrassModel::fit(&[&img], &GrassParams::default()).expect("grass"),
        DetectParams {
            edge: None,
            ..DetectParams::default()
        },
    );
    let mut g = c.benchmark_group("detect_1920x1080");
    g.sample_size(20);
    g.bench_function("with_camera", |b| b.iter(|| det.detect(&img, Some(&cam))));
    g.bench_function("without_camera", |b| b.iter(|| det.detect(&img, None)));
    g.bench_function("with_camera_no_hog", |b| {
        b.iter(|| no_hog.detect(&img, Some(&cam)))
    });
    g.bench_function("with_camera_no_edge", |b| {
        b.iter(|| no_edge.detect(&img, Some(&cam)))
    });
    // Throughput: two frames at once on the two cores, as `gsr detect` and `gsr run` spread
    // the frames of a clip over threads (the time per frame is half of this).
    g.bench_function("two_frames_two_threads", |b| {
        b.iter(|| {
            rayon::join(
                || det.detect(&img, Some(&cam)),
                || det.detect(&img2, Some(&cam2)),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench_detect);
criterion_main!(benches);
