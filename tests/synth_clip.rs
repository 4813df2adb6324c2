//! Rendered clips against their own ground truth: pitch boxes project back onto the image
//! boxes, annotated line points lie on rendered line pixels, the labels leave the labellers'
//! margin above the head, the ground truth as predictions scores 100, and the same arguments
//! give the same bytes. One small clip per preset is
//! rendered once for the whole test binary.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use gsr::dataset::{prediction_path, read_labels, write_predictions, Labels, Split, LABELS_FILE};
use gsr::eval::{evaluate_dataset, report, EvalParams};
use gsr::geom::WorldPoint;
use gsr::synth::clip::{synth_clip, SynthParams};
use gsr::synth::eval_cases::labels_as_predictions;
use gsr::synth::scene::Preset;

struct Rendered {
    _dir: tempfile::TempDir,
    preset: Preset,
    root: PathBuf,
    labels: Labels,
}

fn render(preset: Preset, seed: u64) -> Rendered {
    let dir = tempfile::tempdir().unwrap();
    let p = SynthParams {
        split: Split::Valid,
        sequence: 7,
        frames: 10,
        fps: 25.0,
        width: 960,
        height: 540,
        seed,
        preset,
        scene: Default::default(),
        ..Default::default()
    };
    synth_clip(dir.path(), &p, &|_| {}).unwrap();
    let root = dir.path().to_path_buf();
    let labels = read_labels(&root.join("valid/SNGS-007").join(LABELS_FILE)).unwrap();
    Rendered {
        _dir: dir,
        preset,
        root,
        labels,
    }
}

fn clips() -> &'static [Rendered] {
    static CLIPS: OnceLock<Vec<Rendered>> = OnceLock::new();
    CLIPS.get_or_init(|| {
        vec![
            render(Preset::Easy, 3),
            render(Preset::Broadcast, 5),
            render(Preset::Hard, 8),
            render(Preset::Real, 6),
        ]
    })
}

#[test]
fn every_frame_has_ground_truth_of_every_kind() {
    for c in clips() {
        let l = &c.labels;
        assert_eq!(l.images.len(), 10);
        assert!(l.images.iter().all(|i| i.is_scored()));
        assert_eq!(l.cameras.len(), 10);
        assert_eq!(l.pitches.len(), 10);
        let per_frame = l.persons.len() as f64 / 10.0;
        assert!(per_frame >= 4.0, "{per_frame} persons per frame");
        for img in &l.images {
            assert!(c
                .root
                .join("valid/SNGS-007/img1")
                .join(&img.file_name)
                .is_file());
        }
        // A track keeps its identity in every frame.
        let mut ids = std::collections::HashMap::new();
        for p in &l.persons {
            let prev = ids.insert(p.track_id, p.attributes);
            assert!(
                prev.is_none_or(|a| a == p.attributes),
                "track {} changes identity",
                p.track_id
            );
        }
    }
}

#[test]
fn pitch_boxes_project_back_onto_the_image_boxes_within_one_pixel() {
    let mut checked = 0;
    for c in clips() {
        let cams: std::collections::HashMap<&str, &gsr::geom::Camera> = c
            .labels
            .cameras
            .iter()
            .map(|a| (a.image_id.as_str(), &a.parameters))
            .collect();
        for p in &c.labels.persons {
            let cam = cams[p.image_id.as_str()];
            let b = p.bbox_image.unwrap();
            let bp = p.bbox_pitch.unwrap();
            for (px, py, u) in [
                (bp.x_bottom_middle, bp.y_bottom_middle, b.x + b.w / 2.0),
                (bp.x_bottom_left, bp.y_bottom_left, b.x),
                (bp.x_bottom_right, bp.y_bottom_right, b.x + b.w),
            ] {
                let q = cam.project(WorldPoint::new(px, py, 0.0)).unwrap();
                let err = ((q.x_px - u).powi(2) + (q.y_px - (b.y + b.h)).powi(2)).sqrt();
                assert!(err <= 1.0, "{}: reprojection error {err} px", p.image_id);
                checked += 1;
            }
        }
    }
    assert!(checked > 300, "only {checked} points checked");
}

/// Luma of an RGB8 pixel in [0, 1].
fn luma(img: &image::RgbImage, x: u32, y: u32) -> f64 {
    let p = img.get_pixel(x, y).0;
    (0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64) / 255.0
}

#[test]
fn annotated_line_points_lie_on_rendered_line_pixels() {
    // A point is on a line when the brightest pixel within 1 px is clearly brighter than the
    // median of its 15 x 15 neighbourhood. Players standing on lines and the goal frames against
    // the boards hide some; at least 90% of the ground-line points must pass.
    let (mut on, mut total) = (0usize, 0usize);
    for c in clips() {
        for ann in &c.labels.pitches {
            let img_info = c
                .labels
                .images
                .iter()
                .find(|i| i.image_id == ann.image_id)
                .unwrap();
            let img = image::open(c.root.join("valid/SNGS-007/img1").join(&img_info.file_name))
                .unwrap()
                .to_rgb8();
            let (w, h) = (img.width() as f64, img.height() as f64);
            for (class, pts) in &ann.lines {
                if class.is_goal() {
                    continue;
                }
                for p in pts {
                    let (x, y) = (p.x * w, p.y * h);
                    let (xi, yi) = (x.floor() as i64, y.floor() as i64);
                    if xi < 8 || yi < 8 || xi >= w as i64 - 8 || yi >= h as i64 - 8 {
                        continue;
                    }
                    let mut peak: f64 = 0.0;
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            peak = peak.max(luma(&img, (xi + dx) as u32, (yi + dy) as u32));
                        }
                    }
                    let mut around: Vec<f64> = Vec::new();
                    for dy in -7..=7 {
                        for dx in -7..=7 {
                            around.push(luma(&img, (xi + dx) as u32, (yi + dy) as u32));
                        }
                    }
                    around.sort_by(f64::total_cmp);
                    total += 1;
                    if peak - around[around.len() / 2] > 0.05 {
                        on += 1;
                    }
                }
            }
        }
    }
    assert!(total > 500, "only {total} points");
    let frac = on as f64 / total as f64;
    eprintln!("{on} of {total} line points on bright pixels ({frac:.3})");
    assert!(
        frac >= 0.9,
        "{on} of {total} line points on bright pixels ({frac:.3})"
    );
}

#[test]
fn ground_truth_as_predictions_scores_100() {
    for c in clips() {
        let pred_root = c.root.join("pred");
        let preds = labels_as_predictions(&c.labels);
        write_predictions(
            &prediction_path(&pred_root, Split::Valid, "gt", "SNGS-007"),
            &preds,
        )
        .unwrap();
        let rep = evaluate_dataset(
            &c.root,
            &pred_root,
            Split::Valid,
            Some("gt"),
            None,
            &EvalParams::default(),
        )
        .unwrap();
        let hota = report::summary(&rep.combined)[0].1;
        assert!((hota - 100.0).abs() < 1e-9, "GS-HOTA {hota}");
    }
}

fn file_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for sub in ["", "img1"] {
        let d = dir.join(sub);
        let mut names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.path().is_file())
            .collect();
        names.sort_by_key(|e| e.file_name());
        for e in names {
            out.push((
                format!("{sub}/{}", e.file_name().to_string_lossy()),
                std::fs::read(e.path()).unwrap(),
            ));
        }
    }
    out
}

#[test]
fn same_arguments_give_the_same_bytes() {
    let p = SynthParams {
        frames: 3,
        width: 480,
        height: 270,
        seed: 42,
        ..SynthParams::default()
    };
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    synth_clip(a.path(), &p, &|_| {}).unwrap();
    synth_clip(b.path(), &p, &|_| {}).unwrap();
    let fa = file_bytes(&a.path().join("valid/SNGS-001"));
    let fb = file_bytes(&b.path().join("valid/SNGS-001"));
    assert_eq!(fa.len(), 4); // the labels and 3 frames
    assert!(fa == fb, "outputs differ");
    let other = SynthParams { seed: 43, ..p };
    let c = tempfile::tempdir().unwrap();
    synth_clip(c.path(), &other, &|_| {}).unwrap();
    assert!(file_bytes(&c.path().join("valid/SNGS-001")) != fa);
}

/// The labels carry the labellers' margin, as real labels do: over the athletes standing
/// alone well inside the frame, the first row of a label with figure pixels (not grass) lies
/// a median 0.015-0.05 of the label's height below its top, and its bottom row still has them
/// (the feet keep the body box's bottom).
#[test]
fn labels_leave_a_margin_above_the_head_and_keep_the_feet() {
    use gsr::state::Role;
    let mut gaps = Vec::new();
    let mut feet = 0usize;
    // The real preset's soft focus spreads every figure's edge over its label's margin, so the
    // margin is checked on the sharper presets (the labels are drawn the same way in all).
    for c in clips().iter().filter(|c| c.preset != Preset::Real) {
        for info in &c.labels.images {
            let img = image::open(c.root.join("valid/SNGS-007/img1").join(&info.file_name))
                .unwrap()
                .to_rgb8();
            let grass = gsr::field::GrassModel::fit(&[&img], &Default::default()).unwrap();
            let boxes: Vec<_> = c
                .labels
                .persons
                .iter()
                .filter(|p| p.image_id == info.image_id && p.attributes.role != Role::Ball)
                .filter_map(|p| p.bbox_image)
                .collect();
            for (i, b) in boxes.iter().enumerate() {
                let alone = boxes.iter().enumerate().all(|(j, o)| {
                    j == i
                        || o.x >= b.x + b.w + 4.0
                        || o.x + o.w + 4.0 <= b.x
                        || o.y >= b.y + b.h + 4.0
                        || o.y + o.h + 4.0 <= b.y
                });
                let inside = b.x > 2.0
                    && b.y > 2.0
                    && b.x + b.w < img.width() as f64 - 2.0
                    && b.y + b.h < img.height() as f64 - 2.0;
                if !alone || !inside || b.h < 40.0 {
                    continue;
                }
                let (x0, x1) = (b.x.ceil() as u32, (b.x + b.w).floor() as u32);
                let (y0, y1) = (b.y.ceil() as u32, (b.y + b.h).floor() as u32);
                // A row of the label holds some of the figure (a pixel off the grass).
                let figure_row = |y: u32| (x0..x1).any(|x| !grass.is_grass(img.get_pixel(x, y).0));
                // Only athletes on the grass, not in front of the boards: most of the ring
                // round the label is grass (pitch lines and shadows cross it).
                let ring: Vec<bool> = (y0..y1)
                    .flat_map(|y| [(x0.saturating_sub(2), y), (x1 + 1, y)])
                    .chain((x0..x1).map(|x| (x, y0.saturating_sub(2))))
                    .map(|(x, y)| grass.is_grass(img.get_pixel(x, y).0))
                    .collect();
                if ring.iter().filter(|g| **g).count() * 10 < ring.len() * 9 {
                    continue;
                }
                if let Some(first) = (y0..y1).find(|&y| figure_row(y)) {
                    gaps.push((first - y0) as f64 / b.h);
                }
                feet += usize::from(figure_row(y1 - 1) || figure_row(y1.saturating_sub(2)));
            }
        }
    }
    assert!(
        gaps.len() >= 20,
        "only {} athletes alone on grass",
        gaps.len()
    );
    gaps.sort_by(f64::total_cmp);
    let median = gaps[gaps.len() / 2];
    assert!(
        (0.015..=0.05).contains(&median),
        "median gap above the head {median}"
    );
    assert!(
        feet * 10 >= gaps.len() * 9,
        "feet at the bottom in {feet} of {}",
        gaps.len()
    );
}
