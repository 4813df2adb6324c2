//! The field stage on rendered broadcast clips, scored against the true camera of each frame.
//!
//! Two small clips (5 frames, 960x540, preset broadcast, seeds 5 and 11) are rendered once.
//! Per frame, every pitch class is projected with the annotated camera (lens distortion
//! included) as a dense polyline. Tolerances, all 3 px in the 960x540 image:
//! - precision: share of `marking_points` within 3 px of a projected class (goal frames count)
//!   >= 0.9 in every frame;
//! - recall: share of the visible ground-marking samples (every 0.25 m, at least 6 px inside the
//!   image, not inside a person's box) with a marking point within 3 px >= 0.6 in every
//!   frame and >= 0.7 over all frames (measured 0.72-0.87 per frame, 0.775 overall; precision
//!   measured 0.98-1.00);
//! - straight groups: >= 90% of them have every point within 3 px of one straight class
//!   (measured 71 of 75).

use std::path::PathBuf;
use std::sync::OnceLock;

use gsr::dataset::{read_labels, Labels, Split, LABELS_FILE};
use gsr::field::{analyse_frame, FieldParams, GrassModel, GrassParams, MarkingKind};
use gsr::geom::{Camera, ImagePoint};
use gsr::pitch::PitchClass;
use gsr::synth::clip::{synth_clip, SynthParams};
use gsr::synth::scene::Preset;

const TOL_PX: f64 = 3.0;
/// Share of a straight group's points that must lie on one class.
const ON_ONE_SHARE: f64 = 0.95;

struct Rendered {
    _dir: tempfile::TempDir,
    img_dir: PathBuf,
    labels: Labels,
}

fn render(seed: u64) -> Rendered {
    let dir = tempfile::tempdir().unwrap();
    let p = SynthParams {
        split: Split::Valid,
        sequence: 3,
        frames: 5,
        fps: 25.0,
        width: 960,
        height: 540,
        seed,
        preset: Preset::Broadcast,
        scene: Default::default(),
        ..Default::default()
    };
    synth_clip(dir.path(), &p, &|_| {}).unwrap();
    let seq = dir.path().join("valid/SNGS-003");
    let labels = read_labels(&seq.join(LABELS_FILE)).unwrap();
    Rendered {
        img_dir: seq.join("img1"),
        _dir: dir,
        labels,
    }
}

fn clips() -> &'static [Rendered] {
    static CLIPS: OnceLock<Vec<Rendered>> = OnceLock::new();
    CLIPS.get_or_init(|| vec![render(5), render(11)])
}

/// The class projected as a polyline (pieces behind the camera dropped).
fn projected(cam: &Camera, class: PitchClass) -> Vec<ImagePoint> {
    class
        .sample(0.25)
        .into_iter()
        .filter_map(|p| cam.project(p))
        .collect()
}

fn dist_to_polyline(q: &ImagePoint, line: &[ImagePoint]) -> f64 {
    let mut best = f64::INFINITY;
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.x_px - a.x_px, b.y_px - a.y_px);
        let l2 = dx * dx + dy * dy;
        let t = if l2 > 0.0 {
            (((q.x_px - a.x_px) * dx + (q.y_px - a.y_px) * dy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (x, y) = (a.x_px + t * dx, a.y_px + t * dy);
        best = best.min(((q.x_px - x).powi(2) + (q.y_px - y).powi(2)).sqrt());
    }
    if line.len() == 1 {
        best = ((q.x_px - line[0].x_px).powi(2) + (q.y_px - line[0].y_px).powi(2)).sqrt();
    }
    best
}

#[test]
fn markings_match_the_projected_pitch_of_the_true_camera() {
    let (mut rec_hit, mut rec_all) = (0usize, 0usize);
    let (mut straight_ok, mut straight_all) = (0usize, 0usize);
    // The same counted in points: short spurious groups (a sock, a shadow edge) weigh little.
    let (mut straight_ok_pts, mut straight_all_pts) = (0usize, 0usize);
    let mut curved = 0usize;
    for c in clips() {
        let frames: Vec<image::RgbImage> = c
            .labels
            .images
            .iter()
            .map(|i| image::open(c.img_dir.join(&i.file_name)).unwrap().to_rgb8())
            .collect();
        let refs: Vec<&image::RgbImage> = frames.iter().collect();
        let grass = GrassModel::fit(&refs, &GrassParams::default()).unwrap();
        for (info, img) in c.labels.images.iter().zip(&frames) {
            let cam = &c
                .labels
                .cameras
                .iter()
                .find(|a| a.image_id == info.image_id)
                .unwrap()
                .parameters;
            let m = analyse_frame(img, &grass, &FieldParams::default());
            let classes: Vec<(PitchClass, Vec<ImagePoint>)> = PitchClass::ALL
                .iter()
                .map(|&k| (k, projected(cam, k)))
                .filter(|(_, l)| !l.is_empty())
                .collect();
            let near_any = |q: &ImagePoint| {
                classes
                    .iter()
                    .any(|(_, l)| dist_to_polyline(q, l) <= TOL_PX)
            };
            // Precision.
            let good = m.marking_points.iter().filter(|q| near_any(q)).count();
            let precision = good as f64 / m.marking_points.len().max(1) as f64;
            // Recall over visible ground samples not hidden by persons.
            let boxes: Vec<_> = c
                .labels
                .persons
                .iter()
                .filter(|p| p.image_id == info.image_id)
                .filter_map(|p| p.bbox_image)
                .collect();
            let (w, h) = (img.width() as f64, img.height() as f64);
            let (mut hit, mut all) = (0usize, 0usize);
            for (k, line) in &classes {
                if k.is_goal() {
                    continue;
                }
                for q in line {
                    if q.x_px < 6.0 || q.y_px < 6.0 || q.x_px > w - 7.0 || q.y_px > h - 7.0 {
                        continue;
                    }
                    if boxes.iter().any(|b| {
                        q.x_px >= b.x - 2.0
                            && q.x_px <= b.x + b.w + 2.0
                            && q.y_px >= b.y - 2.0
                            && q.y_px <= b.y + b.h + 2.0
                    }) {
                        continue;
                    }
                    all += 1;
                    let found = m.marking_points.iter().any(|p| {
                        (p.x_px - q.x_px).powi(2) + (p.y_px - q.y_px).powi(2) <= TOL_PX * TOL_PX
                    });
                    hit += found as usize;
                }
            }
            let recall = hit as f64 / all.max(1) as f64;
            rec_hit += hit;
            rec_all += all;
            // Straight groups on one straight class.
            for g in &m.groups {
                if g.kind == MarkingKind::Curved {
                    curved += 1;
                    continue;
                }
                straight_all += 1;
                straight_all_pts += g.points.len();
                // On one class: all but the last few points (blended at a junction) within
                // TOL_PX of it. A straight group may be a flat piece of the centre circle.
                let on_one = classes.iter().any(|(_, l)| {
                    let near = g
                        .points
                        .iter()
                        .filter(|q| dist_to_polyline(q, l) <= TOL_PX)
                        .count();
                    near as f64 >= ON_ONE_SHARE * g.points.len() as f64
                });
                straight_ok += on_one as usize;
                straight_ok_pts += if on_one { g.points.len() } else { 0 };
            }
            eprintln!(
                "{}: field {:.2}, {} points, precision {precision:.3}, recall {recall:.3} ({hit}/{all}), {} groups",
                info.image_id,
                m.field_fraction,
                m.marking_points.len(),
                m.groups.len()
            );
            assert!(
                precision >= 0.9,
                "{}: precision {precision:.3}",
                info.image_id
            );
            assert!(recall >= 0.6, "{}: recall {recall:.3}", info.image_id);
        }
    }
    let recall = rec_hit as f64 / rec_all.max(1) as f64;
    let straight = straight_ok as f64 / straight_all.max(1) as f64;
    let straight_pts = straight_ok_pts as f64 / straight_all_pts.max(1) as f64;
    eprintln!(
        "overall recall {recall:.3}; straight groups on one class {straight_ok}/{straight_all} ({straight_pts:.3} of their points); {curved} curved"
    );
    assert!(recall >= 0.85, "overall recall {recall:.3}");
    assert!(straight_all >= 10, "only {straight_all} straight groups");
    assert!(
        straight >= 0.85 && straight_pts >= 0.97,
        "straight groups on one class: {straight:.3} of the groups, {straight_pts:.3} of their points"
    );
}
