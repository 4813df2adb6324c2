//! Criterion benchmark of `track::track_clip` on a synthetic 750-frame clip (30 s at 25 fps)
//! with about 20 detections per frame: athletes on seeded random walks on the pitch, seen by a
//! panning camera (a moving homography), with jitter, misses and false positives.

use criterion::{criterion_group, criterion_main, Criterion};
use gsr::geom::{Homography, ImageBox, PitchPoint};
use gsr::rng::Rng;
use gsr::track::{track_clip, FrameDetections, TrackDetection, TrackParams};

fn clip(seed: u64, frames: u32, athletes: usize) -> Vec<FrameDetections> {
    let mut r = Rng::new(seed);
    let mut pos: Vec<[f64; 2]> = (0..athletes)
        .map(|_| [r.range(-20.0, 20.0), r.range(-25.0, 25.0)])
        .collect();
    let mut vel = vec![[0.0f64; 2]; athletes];
    let kits: Vec<usize> = (0..athletes).map(|i| i % 3).collect();
    (1..=frames)
        .map(|f| {
            // Pan back and forth across the pitch: 30 px per metre, up to ~600 px/s.
            let t = f as f64 / 25.0;
            let pan_m = 10.0 * (0.5 * t).sin();
            let h = Homography::from_row_major([
                [30.0, 0.0, 960.0 - 30.0 * pan_m],
                [0.0, 12.0, 540.0],
                [0.0, 0.0, 1.0],
            ])
            .unwrap();
            let mut dets = Vec::new();
            for i in 0..athletes {
                for c in 0..2 {
                    vel[i][c] = (0.95 * vel[i][c] + 0.6 * r.normal()).clamp(-7.0, 7.0);
                    pos[i][c] += vel[i][c] / 25.0;
                }
                if r.chance(0.1) {
                    continue;
                }
                let b = h
                    .pitch_to_image(PitchPoint::new(pos[i][0], pos[i][1]))
                    .unwrap();
                let (w, hh) = (24.0, 60.0);
                let image_box = ImageBox::new(
                    b.x_px - w / 2.0 + r.normal(),
                    b.y_px - hh + r.normal(),
                    w,
                    hh,
                );
                let mut hist = vec![0.05f32; 8];
                hist[kits[i]] = 0.65;
                dets.push(TrackDetection {
                    image_box,
                    score: r.range(0.3, 0.95),
                    pitch_m: Some([pos[i][0] + 0.2 * r.normal(), pos[i][1] + 0.2 * r.normal()]),
                    appearance: Some(hist),
                });
            }
            if r.chance(0.5) {
                dets.push(TrackDetection {
                    image_box: ImageBox::new(
                        r.range(0.0, 1900.0),
                        r.range(0.0, 1000.0),
                        24.0,
                        60.0,
                    ),
                    score: r.range(0.3, 0.7),
                    pitch_m: Some([r.range(-50.0, 50.0), r.range(-30.0, 30.0)]),
                    appearance: Some(vec![0.125; 8]),
                });
            }
            FrameDetections {
                frame: f,
                detections: dets,
                pitch_to_image: Some(h.to_row_major()),
            }
        })
        .collect()
}

fn bench_track(c: &mut Criterion) {
    let frames = clip(7, 750, 22);
    let params = TrackParams::default();
    let mut g = c.benchmark_group("track");
    g.sample_size(10);
    g.bench_function("track_clip_750_frames_22_athletes", |b| {
        b.iter(|| track_clip(std::hint::black_box(&frames), &params))
    });
    g.finish();
}

criterion_group!(benches, bench_track);
criterion_main!(benches);
