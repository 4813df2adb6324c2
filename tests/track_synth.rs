//! The tracker on a rendered synthetic broadcast clip: the ground-truth boxes, made noisy
//! (box jitter, ~10% missed detections, some low scores, false positives), with pitch
//! positions through the true camera and colour histograms per kit, go through
//! `track::track_clip`, and the tracklets are scored with image-space HOTA (box IoU). The
//! clip is rendered once for the whole test binary.

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use gsr::dataset::{
    read_labels, BboxImage, BboxPitch, ImageId, JsonScalar, Labels, PersonRecord, Predictions,
    RecordAttributes, Split, LABELS_FILE,
};
use gsr::eval::gs_hota::{build_sequence, EvalParams, EvalSpace};
use gsr::eval::hota::{eval_sequence, mean};
use gsr::geom::ImageBox;
use gsr::rng::Rng;
use gsr::state::{Role, Team};
use gsr::synth::scene::Preset;
use gsr::track::{track_clip, FrameDetections, TrackDetection, TrackParams, Tracklet};

/// The frame size of `common::render_clip`.
const WIDTH: u32 = 960;
const HEIGHT: u32 = 540;
const FRAMES: u32 = 150;

struct Rendered {
    _dir: tempfile::TempDir,
    labels: Labels,
}

fn clip() -> &'static Rendered {
    static CLIP: OnceLock<Rendered> = OnceLock::new();
    CLIP.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let seq = common::render_clip(dir.path(), 7, FRAMES, 11, Preset::Broadcast);
        let labels = read_labels(&seq.join(LABELS_FILE)).unwrap();
        Rendered { _dir: dir, labels }
    })
}

/// A torso histogram of 8 bins for a kit: most mass in the kit's bin, the rest spread, with
/// seeded noise; L1-normalised.
fn histogram(kit: usize, r: &mut Rng) -> Vec<f32> {
    let mut h: Vec<f32> = (0..8)
        .map(|b| if b == kit { 0.6 } else { 0.05 } + 0.08 * r.uniform() as f32)
        .collect();
    let s: f32 = h.iter().sum();
    h.iter_mut().for_each(|v| *v /= s);
    h
}

fn kit_of(role: Role, team: Option<Team>) -> usize {
    match (role, team) {
        (Role::Player, Some(Team::Left)) => 0,
        (Role::Player, Some(Team::Right)) => 1,
        (Role::Goalkeeper, Some(Team::Left)) => 2,
        (Role::Goalkeeper, Some(Team::Right)) => 3,
        (Role::Referee, _) => 4,
        _ => 5,
    }
}

/// Noisy detections from the ground truth, as a detector and calibration would give them.
struct Noise {
    box_std_rel: f64,
    miss: f64,
    low_score: f64,
    false_per_frame: f64,
}

fn detections(labels: &Labels, noise: &Noise, seed: u64) -> Vec<FrameDetections> {
    let mut r = Rng::new(seed);
    let mut cams = std::collections::HashMap::new();
    for c in &labels.cameras {
        cams.insert(c.image_id.clone(), c.parameters.clone());
    }
    let mut frames: Vec<(u32, String)> = labels
        .images
        .iter()
        .map(|i| {
            (
                ImageId::parse(&i.image_id).unwrap().frame,
                i.image_id.clone(),
            )
        })
        .collect();
    frames.sort();
    frames
        .into_iter()
        .map(|(frame, image_id)| {
            let cam = cams.get(&image_id);
            let h = cam.and_then(|c| c.ground_homography().ok());
            let mut dets = Vec::new();
            for p in labels
                .persons
                .iter()
                .filter(|p| p.image_id == image_id && p.attributes.role != Role::Ball)
            {
                if r.chance(noise.miss) {
                    continue;
                }
                let b = p.bbox_image.as_ref().unwrap();
                let s = noise.box_std_rel * b.h;
                let image_box = ImageBox::new(
                    b.x + s * r.normal(),
                    b.y + s * r.normal(),
                    (b.w + s * r.normal()).max(2.0),
                    (b.h + s * r.normal()).max(4.0),
                );
                let bm = image_box.bottom_middle();
                let score = if r.chance(noise.low_score) {
                    r.range(0.2, 0.45)
                } else {
                    r.range(0.55, 0.95)
                };
                let kit = kit_of(p.attributes.role, p.attributes.team);
                dets.push(TrackDetection {
                    image_box,
                    score,
                    pitch_m: cam
                        .and_then(|c| c.pixel_to_ground(bm.x_px, bm.y_px))
                        .map(|(x, y)| [x, y]),
                    appearance: Some(histogram(kit, &mut r)),
                });
            }
            let n_false = (noise.false_per_frame + r.uniform()).floor() as usize;
            for _ in 0..n_false {
                let hpx = r.range(20.0, 60.0);
                let image_box = ImageBox::new(
                    r.range(0.0, WIDTH as f64 - 20.0),
                    r.range(100.0, HEIGHT as f64 - hpx),
                    0.4 * hpx,
                    hpx,
                );
                let bm = image_box.bottom_middle();
                dets.push(TrackDetection {
                    image_box,
                    score: r.range(0.3, 0.7),
                    pitch_m: cam
                        .and_then(|c| c.pixel_to_ground(bm.x_px, bm.y_px))
                        .map(|(x, y)| [x, y]),
                    appearance: Some(histogram(6 + r.below(2), &mut r)),
                });
            }
            // Detector output order carries no identity.
            r.shuffle(&mut dets);
            FrameDetections {
                frame,
                detections: dets,
                pitch_to_image: h.map(|h| h.to_row_major()),
            }
        })
        .collect()
}

fn image_hota(labels: &Labels, tracklets: &[Tracklet]) -> f64 {
    image_scores(labels, tracklets)[0]
}

/// [HOTA, DetA, AssA] in percent.
fn image_scores(labels: &Labels, tracklets: &[Tracklet]) -> [f64; 3] {
    let mut records = Vec::new();
    for t in tracklets {
        for p in &t.points {
            let [x, y] = p.pitch_m.unwrap_or([0.0, 0.0]);
            records.push(PersonRecord {
                id: None,
                image_id: ImageId::new(Split::Valid, 7, p.frame).to_string(),
                track_id: t.id,
                supercategory: "object".into(),
                category_id: JsonScalar::from(1u32),
                attributes: RecordAttributes {
                    role: Role::Player,
                    team: None,
                    jersey: None,
                },
                bbox_image: Some(BboxImage::from_box(&p.image_box)),
                bbox_pitch: Some(BboxPitch {
                    x_bottom_left: x,
                    y_bottom_left: y,
                    x_bottom_right: x,
                    y_bottom_right: y,
                    x_bottom_middle: x,
                    y_bottom_middle: y,
                }),
                confidence: Some(p.score),
            });
        }
    }
    let preds = Predictions {
        records,
        skipped_non_object: 0,
    };
    let params = EvalParams {
        space: EvalSpace::Image,
        ..EvalParams::default()
    };
    let file = PathBuf::from("SNGS-007.json");
    let (seq, _) = build_sequence(
        labels,
        &preds,
        &params,
        Split::Valid,
        "SNGS-007",
        Path::new(LABELS_FILE),
        &file,
    )
    .unwrap();
    let r = eval_sequence(&seq);
    [
        100.0 * mean(&r.hota),
        100.0 * mean(&r.det_a),
        100.0 * mean(&r.ass_a),
    ]
}

fn params() -> TrackParams {
    TrackParams {
        frame_size_px: [WIDTH as f64, HEIGHT as f64],
        ..TrackParams::default()
    }
}

const NOISE: Noise = Noise {
    box_std_rel: 0.03,
    miss: 0.1,
    low_score: 0.1,
    false_per_frame: 0.5,
};

#[test]
fn noisy_ground_truth_detections_track_well() {
    let labels = &clip().labels;
    let frames = detections(labels, &NOISE, 1);
    let tracks = track_clip(&frames, &params());
    let [hota, det_a, ass_a] = image_scores(labels, &tracks);
    let online = track_clip(
        &frames,
        &TrackParams {
            offline_enabled: false,
            ..params()
        },
    );
    let hota_online = image_hota(labels, &online);
    let gt_ids: std::collections::BTreeSet<u64> =
        labels.persons.iter().map(|p| p.track_id).collect();
    eprintln!(
        "image HOTA {hota:.2} (DetA {det_a:.2}, AssA {ass_a:.2}; online only {hota_online:.2}); \
         {} tracklets ({} online) for {} GT ids",
        tracks.len(),
        online.len(),
        gt_ids.len()
    );
    // Measured (150 frames, seed 11, detection noise seed 1): HOTA 82.45 (DetA 83.20, AssA
    // 81.72), online pass alone 71.54, 23 tracklets for 24 ground-truth ids. DetA is bounded by
    // the box jitter and the misses; the association errors left are short swaps when two
    // athletes of one kit cross.
    assert!(hota >= 75.0, "image HOTA {hota:.2}");
    assert!(hota >= hota_online + 5.0, "offline stage gains too little");
    assert!(
        tracks.len() <= gt_ids.len() + 4,
        "{} tracklets",
        tracks.len()
    );
}

#[test]
fn tracking_is_deterministic_and_outputs_are_well_formed() {
    let labels = &clip().labels;
    let frames = detections(labels, &NOISE, 2);
    let a = track_clip(&frames, &params());
    let b = track_clip(&frames, &params());
    assert_eq!(a, b);
    for (k, t) in a.iter().enumerate() {
        assert_eq!(t.id, k as u64 + 1);
        assert!(t.points.windows(2).all(|w| w[0].frame < w[1].frame));
    }
}
