//! Random ground-truth / prediction pairs in the official layout, for cross-checking `gsr eval`
//! against the official evaluator.
//!
//! Ground truth: sequences of random length with players, goalkeepers, referees and others that
//! walk over the pitch and enter and leave the view, a ball, jerseys and teams that are
//! sometimes null, goalkeepers and referees that carry a team or jersey (which the evaluator
//! must ignore), frames that are not scored (one of the three `has_labeled_*` flags false,
//! with null pitch boxes allowed there) and scored frames without anybody.
//! Predictions: position noise from none to several metres (around the 5 m tolerance), id
//! switches and fragmented tracks, attribute errors, missed and extra detections, detections on
//! frames the ground truth does not score, on images it does not have, and with the legacy short
//! image ids the evaluator maps; sometimes an exact copy of the ground truth (which must score
//! 100) or no predictions at all.

use std::collections::HashMap;
use std::path::Path;

use serde_json::json;

use crate::dataset::{
    self, BboxImage, BboxPitch, DatasetError, ImageId, ImageInfo, JsonScalar, Labels, PersonRecord,
    RecordAttributes, SequenceInfo, Split, LABELS_FILE,
};
use crate::rng::Rng;
use crate::state::{JerseyNumber, Role, Team};

/// The evaluator settings of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseConfig {
    pub split: Split,
    pub tracker: String,
    pub tau_m: f64,
    pub use_roles: bool,
    pub use_teams: bool,
    pub use_jerseys: bool,
    /// "pitch" or "image".
    pub space: &'static str,
    /// True when the predictions are an exact copy of the ground truth (expected score 100).
    pub exact_copy: bool,
}

/// One sequence of a case.
#[derive(Debug, Clone)]
pub struct CaseSequence {
    pub name: String,
    pub labels: Labels,
    pub predictions: Vec<PersonRecord>,
}

/// A whole case: settings and sequences.
#[derive(Debug, Clone)]
pub struct EvalCase {
    pub config: CaseConfig,
    pub sequences: Vec<CaseSequence>,
}

/// Size limits of generated cases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalCaseParams {
    /// Most sequences in one case (default 3).
    pub max_sequences: usize,
    /// Most frames in one sequence (default 60).
    pub max_frames: u32,
    /// Most athletes in one sequence (default 26).
    pub max_athletes: usize,
}

impl Default for EvalCaseParams {
    fn default() -> Self {
        EvalCaseParams {
            max_sequences: 3,
            max_frames: 60,
            max_athletes: 26,
        }
    }
}

#[derive(Debug, Clone)]
struct Athlete {
    track_id: u64,
    attributes: RecordAttributes,
    first: u32,
    last: u32,
    x_m: f64,
    y_m: f64,
    vx: f64,
    vy: f64,
}

fn jersey(r: &mut Rng) -> JerseyNumber {
    JerseyNumber::new(r.below(100) as u16).expect("below 100")
}

fn team(r: &mut Rng) -> Team {
    if r.chance(0.5) {
        Team::Left
    } else {
        Team::Right
    }
}

fn random_attributes(r: &mut Rng) -> RecordAttributes {
    let u = r.uniform();
    let role = if u < 0.72 {
        Role::Player
    } else if u < 0.82 {
        Role::Goalkeeper
    } else if u < 0.93 {
        Role::Referee
    } else {
        Role::Other
    };
    let (team_p, jersey_p) = match role {
        Role::Player => (0.95, 0.7),
        Role::Goalkeeper => (0.9, 0.6),
        _ => (0.25, 0.2),
    };
    RecordAttributes {
        role,
        team: r.chance(team_p).then(|| team(r)),
        jersey: r.chance(jersey_p).then(|| jersey(r)),
    }
}

fn image_box(r: &mut Rng, x_m: f64, y_m: f64) -> BboxImage {
    // A plausible box: nearer athletes (larger y) are lower and bigger.
    let h = 40.0 + (y_m + 34.0) * 1.5 + r.range(-5.0, 5.0);
    let w = h * r.range(0.3, 0.5);
    let bx = 960.0 + x_m * 17.0 - w / 2.0;
    let by = 300.0 + (y_m + 34.0) * 9.0 - h;
    BboxImage {
        x: bx.round(),
        y: by.round(),
        x_center: Some(bx.round() + w.round() / 2.0),
        y_center: Some(by.round() + h.round() / 2.0),
        w: w.round(),
        h: h.round(),
    }
}

fn pitch_box(x_m: f64, y_m: f64, half_w_m: f64) -> BboxPitch {
    BboxPitch {
        x_bottom_left: x_m - half_w_m,
        y_bottom_left: y_m + 0.1,
        x_bottom_right: x_m + half_w_m,
        y_bottom_right: y_m - 0.1,
        x_bottom_middle: x_m,
        y_bottom_middle: y_m,
    }
}

/// Sizes and difficulty of one generated ground-truth sequence.
struct GtShape {
    frames: u32,
    athletes: usize,
    /// Probability that a frame is scored.
    scored_p: f64,
    /// Probability that an athlete is present over the whole clip.
    always_present_p: f64,
    /// Probability that a scored frame has nobody.
    empty_frame_p: f64,
}

fn ground_truth(r: &mut Rng, shape: &GtShape, split: Split, seq_number: u32) -> Labels {
    let name = format!("SNGS-{seq_number:03}");
    let frames = shape.frames;
    let mut images = Vec::new();
    for f in 1..=frames {
        let id = ImageId::new(split, seq_number, f).to_string();
        let scored = r.chance(shape.scored_p);
        let mut flags = [true; 3];
        if !scored {
            flags[r.below(3)] = false;
            if r.chance(0.3) {
                flags[r.below(3)] = false;
            }
        }
        images.push(ImageInfo {
            image_id: id,
            file_name: format!("{f:06}.jpg"),
            width: 1920,
            height: 1080,
            is_labeled: r.chance(0.9),
            has_labeled_person: flags[0],
            has_labeled_pitch: flags[1],
            has_labeled_camera: flags[2],
            ignore_regions_x: vec![],
            ignore_regions_y: vec![],
        });
    }
    let empty_frames: Vec<bool> = (0..frames).map(|_| r.chance(shape.empty_frame_p)).collect();
    let n = shape.athletes;
    let mut used_ids = std::collections::HashSet::new();
    let mut athletes: Vec<Athlete> = Vec::new();
    let id_range = 400.max(4 * n);
    for _ in 0..n {
        let mut id = 1 + r.below(id_range) as u64;
        while !used_ids.insert(id) {
            id = 1 + r.below(id_range) as u64;
        }
        let (first, last) = if r.chance(shape.always_present_p) {
            (1, frames)
        } else {
            let first = 1 + r.below(frames as usize) as u32;
            let last = if r.chance(0.6) {
                frames
            } else {
                first + r.below((frames - first + 1) as usize) as u32
            };
            (first, last)
        };
        athletes.push(Athlete {
            track_id: id,
            attributes: random_attributes(r),
            first,
            last,
            x_m: r.range(-52.5, 52.5),
            y_m: r.range(-34.0, 34.0),
            vx: r.range(-0.3, 0.3),
            vy: r.range(-0.3, 0.3),
        });
    }
    if r.chance(0.7) {
        athletes.push(Athlete {
            track_id: 100_000,
            attributes: RecordAttributes {
                role: Role::Ball,
                team: None,
                jersey: None,
            },
            first: 1,
            last: frames,
            x_m: 0.0,
            y_m: 0.0,
            vx: r.range(-1.0, 1.0),
            vy: r.range(-1.0, 1.0),
        });
    }
    let mut persons = Vec::new();
    for f in 1..=frames {
        let img = &images[(f - 1) as usize];
        for a in athletes.iter_mut() {
            a.vx = (a.vx + r.normal() * 0.05).clamp(-0.38, 0.38);
            a.vy = (a.vy + r.normal() * 0.05).clamp(-0.38, 0.38);
            a.x_m = (a.x_m + a.vx).clamp(-55.0, 55.0);
            a.y_m = (a.y_m + a.vy).clamp(-37.0, 37.0);
            if f < a.first || f > a.last || empty_frames[(f - 1) as usize] {
                continue;
            }
            let scored = img.has_labeled_person && img.has_labeled_pitch && img.has_labeled_camera;
            let null_pitch = !scored && r.chance(0.3);
            persons.push(PersonRecord {
                id: Some(JsonScalar::from(format!(
                    "{}{:04}",
                    img.image_id,
                    persons.len() % 10_000
                ))),
                image_id: img.image_id.clone(),
                track_id: a.track_id,
                supercategory: "object".into(),
                category_id: JsonScalar::from(a.attributes.role.category_id()),
                attributes: a.attributes,
                bbox_image: Some(image_box(r, a.x_m, a.y_m)),
                bbox_pitch: (!null_pitch).then(|| pitch_box(a.x_m, a.y_m, r.range(0.2, 0.5))),
                confidence: None,
            });
        }
    }
    Labels {
        info: SequenceInfo {
            name: name.clone(),
            im_dir: "img1".into(),
            frame_rate: 25.0,
            seq_length: frames,
            im_ext: ".jpg".into(),
            version: Some("1.3".into()),
        },
        images,
        categories: Labels::standard_categories(),
        persons,
        pitches: vec![],
        cameras: vec![],
    }
}

/// How a case perturbs the ground truth into predictions.
struct Noise {
    position_sigma_m: f64,
    big_offset_p: f64,
    miss_p: f64,
    extra_per_frame: f64,
    switch_p: f64,
    team_error_p: f64,
    jersey_error_p: f64,
    role_error_p: f64,
    unscored_p: f64,
    legacy_id_p: f64,
    /// Probability that a track is emitted twice (1 mm apart, same identity, another id):
    /// near-ties for the assignment.
    duplicate_p: f64,
}

fn random_noise(r: &mut Rng) -> Noise {
    Noise {
        position_sigma_m: *r.pick(&[0.0, 0.3, 1.0, 2.0, 4.0]),
        big_offset_p: *r.pick(&[0.0, 0.05, 0.2]),
        miss_p: *r.pick(&[0.0, 0.05, 0.2, 0.5]),
        extra_per_frame: *r.pick(&[0.0, 0.3, 2.0]),
        switch_p: *r.pick(&[0.0, 0.01, 0.05]),
        team_error_p: *r.pick(&[0.0, 0.05, 0.3]),
        jersey_error_p: *r.pick(&[0.0, 0.1, 0.4]),
        role_error_p: *r.pick(&[0.0, 0.05, 0.2]),
        unscored_p: *r.pick(&[0.0, 0.5, 1.0]),
        legacy_id_p: *r.pick(&[0.0, 0.0, 0.1]),
        duplicate_p: *r.pick(&[0.0, 0.0, 0.05, 0.2]),
    }
}

fn perturb_attributes(r: &mut Rng, a: RecordAttributes, n: &Noise) -> RecordAttributes {
    let mut out = a;
    if r.chance(n.role_error_p) {
        out.role = *r.pick(&[Role::Player, Role::Goalkeeper, Role::Referee, Role::Other]);
    }
    if r.chance(n.team_error_p) {
        out.team = match out.team {
            Some(t) if r.chance(0.7) => Some(t.other()),
            Some(_) => None,
            None => Some(team(r)),
        };
    }
    if r.chance(n.jersey_error_p) {
        out.jersey = match out.jersey {
            Some(_) if r.chance(0.5) => None,
            _ => Some(jersey(r)),
        };
    }
    out
}

fn predictions(
    r: &mut Rng,
    labels: &Labels,
    split: Split,
    seq_number: u32,
    n: &Noise,
) -> Vec<PersonRecord> {
    let frame_of: HashMap<&str, u32> = labels
        .images
        .iter()
        .enumerate()
        .map(|(i, img)| (img.image_id.as_str(), i as u32 + 1))
        .collect();
    let scored: HashMap<&str, bool> = labels
        .images
        .iter()
        .map(|i| (i.image_id.as_str(), i.is_scored()))
        .collect();
    // Each gt track maps to a prediction id; a switch moves it to a fresh id from then on.
    let mut id_of: HashMap<u64, u64> = HashMap::new();
    let mut next_id = 5000 + r.below(100) as u64;
    // Per-track constant attribute errors (as a real tracker's per-tracklet vote would make).
    let mut attrs_of: HashMap<u64, RecordAttributes> = HashMap::new();
    let mut doubled_tracks: HashMap<u64, bool> = HashMap::new();
    let mut out = Vec::new();
    let mut by_frame: HashMap<u32, Vec<&PersonRecord>> = HashMap::new();
    for p in &labels.persons {
        by_frame
            .entry(frame_of[p.image_id.as_str()])
            .or_default()
            .push(p);
    }
    let frames = labels.images.len() as u32;
    for f in 1..=frames {
        let img = &labels.images[(f - 1) as usize];
        if !scored[img.image_id.as_str()] && !r.chance(n.unscored_p) {
            continue;
        }
        let mut used_in_frame = std::collections::HashSet::new();
        for gt in by_frame.get(&f).map(|v| v.as_slice()).unwrap_or(&[]) {
            if r.chance(n.miss_p) {
                continue;
            }
            if !id_of.contains_key(&gt.track_id) || r.chance(n.switch_p) {
                id_of.insert(gt.track_id, next_id);
                next_id += 1 + r.below(3) as u64;
            }
            let tid = id_of[&gt.track_id];
            if !used_in_frame.insert(tid) {
                continue;
            }
            let attributes = *attrs_of
                .entry(gt.track_id)
                .or_insert_with(|| perturb_attributes(r, gt.attributes, n));
            let (mut x, mut y) = gt
                .bbox_pitch
                .map(|b| (b.x_bottom_middle, b.y_bottom_middle))
                .unwrap_or((r.range(-50.0, 50.0), r.range(-30.0, 30.0)));
            x += r.normal() * n.position_sigma_m;
            y += r.normal() * n.position_sigma_m;
            if r.chance(n.big_offset_p) {
                let d = r.range(3.0, 7.0);
                let a = r.range(0.0, std::f64::consts::TAU);
                x += d * a.cos();
                y += d * a.sin();
            }
            let bi = gt.bbox_image.map(|b| {
                let s = n.position_sigma_m * 3.0;
                BboxImage {
                    x: b.x + r.normal() * s,
                    y: b.y + r.normal() * s,
                    x_center: None,
                    y_center: None,
                    w: (b.w + r.normal() * s).max(1.0),
                    h: (b.h + r.normal() * s).max(1.0),
                }
            });
            let rec = PersonRecord {
                id: None,
                image_id: gt.image_id.clone(),
                track_id: tid,
                supercategory: "object".into(),
                category_id: JsonScalar::from(*r.pick(&[1u32, 2, 3, 7])),
                attributes,
                bbox_image: bi,
                bbox_pitch: Some(pitch_box(x, y, 0.3)),
                confidence: Some(r.uniform()),
            };
            // Some tracks are emitted twice for their whole life, 1 mm apart, in a random order
            // per frame: near-ties for the assignment. (Exact duplicates are left out: their
            // tie is resolved by last-bit differences elsewhere in the matrix, which numpy's
            // SIMD exp and pairwise sums make differently from libm; see the README.)
            let doubled = *doubled_tracks
                .entry(gt.track_id)
                .or_insert_with(|| r.chance(n.duplicate_p));
            let twin_id = 50_000 + gt.track_id;
            if doubled && used_in_frame.insert(twin_id) {
                let twin = PersonRecord {
                    track_id: twin_id,
                    bbox_pitch: Some(pitch_box(x + 0.001, y, 0.3)),
                    ..rec.clone()
                };
                if r.chance(0.5) {
                    out.push(twin);
                    out.push(rec);
                } else {
                    out.push(rec);
                    out.push(twin);
                }
            } else {
                out.push(rec);
            }
        }
        // False positives, some of them short tracks.
        let extras = (n.extra_per_frame * r.uniform() * 2.0).round() as usize;
        for _ in 0..extras {
            let tid = 9000 + r.below(40) as u64;
            if !used_in_frame.insert(tid) {
                continue;
            }
            let (x, y) = (r.range(-52.5, 52.5), r.range(-34.0, 34.0));
            let mut fp = extra_record(r, img.image_id.clone(), tid, x, y);
            fp.confidence = Some(r.uniform());
            out.push(fp);
        }
    }
    // Images the ground truth does not have, and legacy short ids.
    for k in 0..(r.below(3)) {
        let id = ImageId::new(split, seq_number, frames + 1 + k as u32).to_string();
        let (x, y) = (r.range(-50.0, 50.0), r.range(-30.0, 30.0));
        out.push(extra_record(r, id, 7000 + k as u64, x, y));
    }
    if n.legacy_id_p > 0.0 {
        for f in 1..=frames {
            if r.chance(n.legacy_id_p) {
                // 0-based frame index as a short string: the evaluator maps it to frame f.
                let id = format!("{}", f - 1);
                let (x, y) = (r.range(-50.0, 50.0), r.range(-30.0, 30.0));
                out.push(extra_record(r, id, 8000 + f as u64, x, y));
            }
        }
    }
    // A ball prediction now and then (ignored by the evaluator).
    if let Some(img) = labels.images.first() {
        let mut ball = extra_record(r, img.image_id.clone(), 9999, 0.0, 0.0);
        ball.attributes = RecordAttributes {
            role: Role::Ball,
            team: None,
            jersey: None,
        };
        out.push(ball);
    }
    out
}

fn extra_record(r: &mut Rng, image_id: String, track_id: u64, x: f64, y: f64) -> PersonRecord {
    PersonRecord {
        id: None,
        image_id,
        track_id,
        supercategory: "object".into(),
        category_id: JsonScalar::from(1u32),
        attributes: random_attributes(r),
        bbox_image: Some(image_box(r, x, y)),
        bbox_pitch: Some(pitch_box(x, y, 0.3)),
        confidence: None,
    }
}

/// The ground truth as predictions: every non-ball annotation that has a pitch box.
pub fn labels_as_predictions(labels: &Labels) -> Vec<PersonRecord> {
    labels
        .persons
        .iter()
        .filter(|p| p.bbox_pitch.is_some())
        .map(|p| PersonRecord {
            id: None,
            confidence: Some(1.0),
            ..p.clone()
        })
        .collect()
}

/// Generates case number `index` of the stream `seed`.
pub fn generate_case(seed: u64, index: u64, params: &EvalCaseParams) -> EvalCase {
    let mut r = Rng::new(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let split = *r.pick(&Split::ALL);
    let space = if r.chance(0.15) { "image" } else { "pitch" };
    let exact_copy = r.chance(0.1);
    let config = CaseConfig {
        split,
        tracker: "gen".into(),
        tau_m: if r.chance(0.7) {
            5.0
        } else {
            r.range(1.0, 10.0)
        },
        use_roles: !r.chance(0.15),
        use_teams: !r.chance(0.15),
        use_jerseys: !r.chance(0.15),
        space,
        exact_copy,
    };
    let num_seqs = 1 + r.below(params.max_sequences.max(1));
    let mut numbers: Vec<u32> = (1..=200).collect();
    r.shuffle(&mut numbers);
    let sequences = numbers[..num_seqs]
        .iter()
        .map(|&n| {
            let shape = GtShape {
                frames: 1 + r.below(params.max_frames as usize) as u32,
                athletes: if r.chance(0.05) {
                    0
                } else {
                    r.below(params.max_athletes + 1)
                },
                scored_p: 0.85,
                always_present_p: 0.0,
                empty_frame_p: 0.05,
            };
            let labels = ground_truth(&mut r, &shape, split, n);
            let preds = if exact_copy {
                labels_as_predictions(&labels)
            } else if r.chance(0.05) {
                Vec::new()
            } else {
                let noise = random_noise(&mut r);
                predictions(&mut r, &labels, split, n, &noise)
            };
            CaseSequence {
                name: labels.info.name.clone(),
                labels,
                predictions: preds,
            }
        })
        .collect();
    EvalCase { config, sequences }
}

/// A benchmark-sized case: `sequences` sequences (SNGS-001, ...) of `frames` frames, all
/// scored, with `athletes` athletes present throughout (plus a ball), and predictions with
/// typical tracker errors (1 m noise, 5% misses, some false positives, id switches and
/// attribute errors).
pub fn benchmark_case(seed: u64, frames: u32, athletes: usize, sequences: usize) -> EvalCase {
    let mut r = Rng::new(seed);
    let split = Split::Valid;
    let shape = GtShape {
        frames: frames.max(1),
        athletes,
        scored_p: 1.0,
        always_present_p: 1.0,
        empty_frame_p: 0.0,
    };
    let noise = Noise {
        position_sigma_m: 1.0,
        big_offset_p: 0.02,
        miss_p: 0.05,
        extra_per_frame: 1.0,
        switch_p: 0.002,
        team_error_p: 0.05,
        jersey_error_p: 0.2,
        role_error_p: 0.02,
        unscored_p: 0.0,
        legacy_id_p: 0.0,
        duplicate_p: 0.0,
    };
    let sequences = (1..=sequences.max(1) as u32)
        .map(|n| {
            let labels = ground_truth(&mut r, &shape, split, n);
            let predictions = predictions(&mut r, &labels, split, n, &noise);
            CaseSequence {
                name: labels.info.name.clone(),
                labels,
                predictions,
            }
        })
        .collect();
    EvalCase {
        config: CaseConfig {
            split,
            tracker: "gen".into(),
            tau_m: 5.0,
            use_roles: true,
            use_teams: true,
            use_jerseys: true,
            space: "pitch",
            exact_copy: false,
        },
        sequences,
    }
}

/// Writes a case under `dir`: `gt/<split>/SNGS-XXX/Labels-GameState.json`,
/// `pred/SoccerNetGS-<split>/<tracker>/SNGS-XXX.json` and `case.json` (the settings).
pub fn write_case(dir: &Path, case: &EvalCase) -> Result<(), DatasetError> {
    let c = &case.config;
    for s in &case.sequences {
        let gt = dir
            .join("gt")
            .join(c.split.as_str())
            .join(&s.name)
            .join(LABELS_FILE);
        dataset::write_labels(&gt, &s.labels)?;
        let pred = dataset::prediction_path(&dir.join("pred"), c.split, &c.tracker, &s.name);
        // Written as raw JSON: legacy short image ids are deliberate here, and the checked
        // writer would refuse them.
        let bytes = serde_json::to_vec(&json!({ "predictions": s.predictions }))
            .expect("records serialise");
        dataset::write_atomic(&pred, &bytes)?;
    }
    let config = json!({
        "split": c.split.as_str(),
        "tracker": c.tracker,
        "tau": c.tau_m,
        "use_roles": c.use_roles,
        "use_teams": c.use_teams,
        "use_jerseys": c.use_jerseys,
        "space": c.space,
        "exact_copy": c.exact_copy,
        "sequences": case.sequences.iter().map(|s| s.name.clone()).collect::<Vec<_>>(),
    });
    dataset::write_atomic(
        &dir.join("case.json"),
        serde_json::to_string_pretty(&config)
            .expect("json")
            .as_bytes(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_are_deterministic_and_varied() {
        let p = EvalCaseParams::default();
        let a = generate_case(3, 1, &p);
        let b = generate_case(3, 1, &p);
        assert_eq!(a.config, b.config);
        assert_eq!(a.sequences[0].labels, b.sequences[0].labels);
        assert_eq!(a.sequences[0].predictions, b.sequences[0].predictions);
        let configs: Vec<CaseConfig> = (0..60).map(|i| generate_case(3, i, &p).config).collect();
        assert!(configs.iter().any(|c| c.space == "image"));
        assert!(configs.iter().any(|c| !c.use_roles));
        assert!(configs.iter().any(|c| c.exact_copy));
        assert!(configs.iter().any(|c| c.tau_m != 5.0));
    }
}
