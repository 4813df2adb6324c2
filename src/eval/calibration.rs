//! The SoccerNet camera-calibration metric (DESIGN.md section 6), as sn-calibration's
//! `evaluate_camera.py` computes it: the pitch model sampled (lines every 0.9 m, circles every
//! 0.2 m, goal posts and crossbars included) and projected with the predicted camera, each
//! polyline clipped to the image; per class a true positive when every annotated point lies
//! within t px of the projected polyline of the same class; accuracy = TP / (TP + FP + FN),
//! the better of the labelling and its mirror (half-turn of the class names).

use std::collections::BTreeMap;
use std::f64::consts::PI;

use crate::geom::{Camera, WorldPoint};
use crate::pitch::{
    PitchClass, CIRCLE_RADIUS_M, GOAL_AREA_DEPTH_M, GOAL_AREA_WIDTH_M, GOAL_HEIGHT_M, GOAL_WIDTH_M,
    HALF_LENGTH_M, HALF_WIDTH_M, PENALTY_AREA_DEPTH_M, PENALTY_AREA_WIDTH_M,
    PENALTY_MARK_DISTANCE_M,
};

/// Annotated or projected points per class name, in pixels of the evaluation resolution.
pub type Polylines = BTreeMap<String, Vec<[f64; 2]>>;

/// The evaluation resolution of sn-calibration.
pub const EVAL_WIDTH: u32 = 960;
pub const EVAL_HEIGHT: u32 = 540;
/// The thresholds reported, pixels.
pub const THRESHOLDS_PX: [f64; 3] = [5.0, 10.0, 20.0];

/// Normalised annotation points -> pixels: x (W - 1), y (H - 1); classes left empty are dropped.
pub fn scale_points(lines: &BTreeMap<String, Vec<[f64; 2]>>, width: u32, height: u32) -> Polylines {
    let (sx, sy) = (width as f64 - 1.0, height as f64 - 1.0);
    lines
        .iter()
        .filter(|(_, v)| !v.is_empty())
        .map(|(k, v)| {
            (
                k.clone(),
                v.iter().map(|p| [p[0] * sx, p[1] * sy]).collect(),
            )
        })
        .collect()
}

/// The mirrored class name exactly as sn-calibration's `SoccerPitch.symetric_classes` gives it.
/// It is the half-turn (left top <-> right bottom, ...) except for the goal posts, whose names
/// only swap sides: `Goal left post left ` <-> `Goal right post right` and `Goal left post
/// right` <-> `Goal right post left` (the geometric half-turn, [`PitchClass::mirror`], pairs
/// them the other way). Names outside the 26 classes map to themselves.
pub fn sn_mirror_name(name: &str) -> String {
    use PitchClass::*;
    match name.parse::<PitchClass>() {
        Ok(GoalLeftPostLeft) => GoalRightPostRight.name().to_string(),
        Ok(GoalRightPostRight) => GoalLeftPostLeft.name().to_string(),
        Ok(GoalLeftPostRight) => GoalRightPostLeft.name().to_string(),
        Ok(GoalRightPostLeft) => GoalLeftPostRight.name().to_string(),
        Ok(c) => c.mirror().name().to_string(),
        Err(_) => name.to_string(),
    }
}

/// The annotations with every class name mirrored by [`sn_mirror_name`].
pub fn mirror_labels(lines: &Polylines) -> Polylines {
    lines
        .iter()
        .map(|(k, v)| (sn_mirror_name(k), v.clone()))
        .collect()
}

/// The pitch model sampled exactly as sn-calibration's `SoccerPitch.sample_field_points(dist,
/// dist_circles)` does (point order and counts included).
pub fn sample_field_points(dist_m: f64, dist_circles_m: f64) -> Vec<(PitchClass, Vec<WorldPoint>)> {
    let mut out = Vec::with_capacity(26);
    let r = CIRCLE_RADIUS_M;
    // Centre circle: nb = int(2 pi r / d) points from angle 0, not closed.
    let nb = (r * 2.0 * PI / dist_circles_m) as usize;
    let dangle = dist_circles_m / r;
    let mut central = vec![WorldPoint::new(r, 0.0, 0.0)];
    for i in 1..nb {
        let a = i as f64 * dangle;
        central.push(WorldPoint::new(a.cos() * r, a.sin() * r, 0.0));
    }
    out.push((PitchClass::CircleCentral, central));
    let hl = HALF_LENGTH_M;
    let dx = PENALTY_AREA_DEPTH_M - PENALTY_MARK_DISTANCE_M;
    let arc_y = (r * r - dx * dx).sqrt();
    for class in PitchClass::ALL {
        if class == PitchClass::CircleCentral {
            continue;
        }
        if class.is_arc() {
            let (cx, from, to) = if class == PitchClass::CircleLeft {
                let c = -hl + PENALTY_MARK_DISTANCE_M;
                let top = (-arc_y).atan2(-hl + PENALTY_AREA_DEPTH_M - c) + 2.0 * PI;
                let bottom = arc_y.atan2(-hl + PENALTY_AREA_DEPTH_M - c) + 2.0 * PI;
                (c, top, bottom)
            } else {
                let c = hl - PENALTY_MARK_DISTANCE_M;
                let top = (-arc_y).atan2(hl - PENALTY_AREA_DEPTH_M - c) + 2.0 * PI;
                let bottom = arc_y.atan2(hl - PENALTY_AREA_DEPTH_M - c) + 2.0 * PI;
                (c, bottom, top)
            };
            let to = if to < from { to + 2.0 * PI } else { to };
            let mut pts = vec![WorldPoint::new(cx + from.cos() * r, from.sin() * r, 0.0)];
            let nb = (r * (to - from) / dist_circles_m) as usize;
            let dangle = dist_circles_m / r;
            for i in 1..=nb {
                let a = from + i as f64 * dangle;
                pts.push(WorldPoint::new(cx + a.cos() * r, a.sin() * r, 0.0));
            }
            pts.push(WorldPoint::new(cx + to.cos() * r, to.sin() * r, 0.0));
            out.push((class, pts));
        } else {
            let (a, b) = sn_extremities(class);
            let len = ((b.x_m - a.x_m).powi(2) + (b.y_m - a.y_m).powi(2) + (b.z_m - a.z_m).powi(2))
                .sqrt();
            let nb = (len / dist_m - 1.0) as i64;
            let v = [
                (b.x_m - a.x_m) / len,
                (b.y_m - a.y_m) / len,
                (b.z_m - a.z_m) / len,
            ];
            let mut pts = vec![a];
            let mut prev = a;
            for _ in 0..nb.max(0) {
                prev = WorldPoint::new(
                    prev.x_m + dist_m * v[0],
                    prev.y_m + dist_m * v[1],
                    prev.z_m + dist_m * v[2],
                );
                pts.push(prev);
            }
            pts.push(b);
            out.push((class, pts));
        }
    }
    out
}

/// Segment extremities in sn-calibration's order (it fixes the sampling direction).
fn sn_extremities(class: PitchClass) -> (WorldPoint, WorldPoint) {
    use PitchClass::*;
    let (hl, hw) = (HALF_LENGTH_M, HALF_WIDTH_M);
    let (bx, by) = (hl - PENALTY_AREA_DEPTH_M, PENALTY_AREA_WIDTH_M / 2.0);
    let (sx, sy) = (hl - GOAL_AREA_DEPTH_M, GOAL_AREA_WIDTH_M / 2.0);
    let (py, pz) = (GOAL_WIDTH_M / 2.0, -GOAL_HEIGHT_M);
    let g = |x: f64, y: f64| WorldPoint::new(x, y, 0.0);
    let w = WorldPoint::new;
    match class {
        BigRectLeftBottom => (g(-hl, by), g(-bx, by)),
        BigRectLeftTop => (g(-hl, -by), g(-bx, -by)),
        BigRectLeftMain => (g(-bx, -by), g(-bx, by)),
        BigRectRightBottom => (g(bx, by), g(hl, by)),
        BigRectRightTop => (g(bx, -by), g(hl, -by)),
        BigRectRightMain => (g(bx, -by), g(bx, by)),
        SmallRectLeftBottom => (g(-hl, sy), g(-sx, sy)),
        SmallRectLeftTop => (g(-hl, -sy), g(-sx, -sy)),
        SmallRectLeftMain => (g(-sx, -sy), g(-sx, sy)),
        SmallRectRightBottom => (g(sx, sy), g(hl, sy)),
        SmallRectRightTop => (g(sx, -sy), g(hl, -sy)),
        SmallRectRightMain => (g(sx, -sy), g(sx, sy)),
        SideLineTop => (g(-hl, -hw), g(hl, -hw)),
        SideLineBottom => (g(-hl, hw), g(hl, hw)),
        SideLineLeft => (g(-hl, -hw), g(-hl, hw)),
        SideLineRight => (g(hl, -hw), g(hl, hw)),
        MiddleLine => (g(0.0, -hw), g(0.0, hw)),
        GoalLeftCrossbar => (w(-hl, -py, pz), w(-hl, py, pz)),
        GoalLeftPostLeft => (w(-hl, py, pz), g(-hl, py)),
        GoalLeftPostRight => (w(-hl, -py, pz), g(-hl, -py)),
        GoalRightCrossbar => (w(hl, -py, pz), w(hl, py, pz)),
        GoalRightPostLeft => (w(hl, -py, pz), g(hl, -py)),
        GoalRightPostRight => (w(hl, py, pz), g(hl, py)),
        CircleCentral | CircleLeft | CircleRight => unreachable!("arcs are sampled separately"),
    }
}

/// Homogeneous cross product.
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The projected model polylines clipped to a `width` x `height` image, exactly as
/// sn-calibration's `get_polylines` (a class is present when any of its points is in the image).
pub fn projected_polylines(cam: &Camera, width: u32, height: u32, dist_m: f64) -> Polylines {
    let (w, h) = (width as f64, height as f64);
    let sides = [
        [1.0, 0.0, 0.0],
        [1.0, 0.0, -w + 1.0],
        [0.0, 1.0, 0.0],
        [0.0, 1.0, -h + 1.0],
    ];
    let inside = |p: [f64; 3]| 0.0 <= p[0] && p[0] < w && 0.0 <= p[1] && p[1] < h;
    // The border point on the line through a and b nearest to `near`, as sn-calibration picks it.
    let border = |a: [f64; 3], b: [f64; 3], near: [f64; 3]| -> Option<[f64; 2]> {
        let line = cross(a, b);
        let mut best: Option<([f64; 2], f64)> = None;
        for s in sides {
            let i = cross(line, s);
            let i = [i[0] / i[2], i[1] / i[2], 1.0];
            if inside(i) {
                let d = ((i[0] - near[0]).powi(2) + (i[1] - near[1]).powi(2)).sqrt();
                if best.is_none_or(|b| d < b.1) {
                    best = Some(([i[0], i[1]], d));
                }
            }
        }
        best.map(|b| b.0)
    };
    let mut out = Polylines::new();
    for (class, points) in sample_field_points(dist_m, 0.2) {
        let mut poly: Vec<[f64; 2]> = Vec::new();
        let mut in_img = false;
        let mut prev = [0.0; 3];
        for (i, p) in points.iter().enumerate() {
            let Some(e) = cam.project(*p) else { continue };
            let ext = [e.x_px, e.y_px, 1.0];
            if inside(ext) {
                if !in_img && i > 0 {
                    if let Some(b) = border(ext, prev, ext) {
                        poly.push(b);
                    }
                }
                poly.push([ext[0], ext[1]]);
                in_img = true;
            } else if in_img {
                if let Some(b) = border(ext, prev, ext) {
                    poly.push(b);
                }
                in_img = false;
            }
            prev = ext;
        }
        if !poly.is_empty() {
            out.insert(class.name().to_string(), poly);
        }
    }
    out
}

/// Distance from a point to a polyline, as sn-calibration's `distance_to_polyline`.
pub fn distance_to_polyline(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    if poly.len() == 1 {
        return dist(p, poly[0]);
    }
    let mut best = f64::INFINITY;
    for s in poly.windows(2) {
        let (a, b) = (s[0], s[1]);
        let (vx, vy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = vx * vx + vy * vy;
        let k = ((p[0] - a[0]) * vx + (p[1] - a[1]) * vy) / len2;
        let d = if k > 0.0 && k < 1.0 {
            let (fx, fy) = (a[0] + k * vx, a[1] + k * vy);
            dist(p, [fx, fy])
        } else {
            dist(p, a).min(dist(p, b))
        };
        if d < best {
            best = d;
        }
    }
    best
}

/// Per-image class counts: true positives, false positives, false negatives.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ClassCounts {
    pub tp: usize,
    pub fp: usize,
    pub fn_: usize,
}

impl ClassCounts {
    /// TP / (TP + FP + FN), 0 when all are zero.
    pub fn accuracy(&self) -> f64 {
        let n = self.tp + self.fp + self.fn_;
        if n == 0 {
            0.0
        } else {
            self.tp as f64 / n as f64
        }
    }
}

/// The outcome of one class in one image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClassOutcome {
    /// Projected and annotated, every annotated point within the threshold.
    Tp,
    /// Projected but not annotated, or annotated with a point beyond the threshold.
    Fp,
    /// Annotated but not projected.
    Fn,
}

/// Per-class outcomes of a projection against annotations at `threshold_px`, as
/// sn-calibration's `evaluate_camera_prediction` counts them.
pub fn class_outcomes(
    projected: &Polylines,
    annotated: &Polylines,
    threshold_px: f64,
) -> Vec<(String, ClassOutcome)> {
    let mut out = Vec::new();
    for (k, proj) in projected {
        let ok = annotated.get(k).is_some_and(|pts| {
            pts.iter()
                .all(|p| distance_to_polyline(*p, proj) < threshold_px)
        });
        out.push((
            k.clone(),
            if ok {
                ClassOutcome::Tp
            } else {
                ClassOutcome::Fp
            },
        ));
    }
    for k in annotated.keys().filter(|k| !projected.contains_key(*k)) {
        out.push((k.clone(), ClassOutcome::Fn));
    }
    out
}

fn tally(outcomes: &[(String, ClassOutcome)]) -> ClassCounts {
    let mut c = ClassCounts::default();
    for (_, o) in outcomes {
        match o {
            ClassOutcome::Tp => c.tp += 1,
            ClassOutcome::Fp => c.fp += 1,
            ClassOutcome::Fn => c.fn_ += 1,
        }
    }
    c
}

/// Class counts of a projection against annotations at `threshold_px`.
pub fn class_counts(
    projected: &Polylines,
    annotated: &Polylines,
    threshold_px: f64,
) -> ClassCounts {
    tally(&class_outcomes(projected, annotated, threshold_px))
}

/// Accuracy of one image at `threshold_px`: the better of the labelling and its mirror.
pub fn image_accuracy(projected: &Polylines, annotated: &Polylines, threshold_px: f64) -> f64 {
    let a = class_counts(projected, annotated, threshold_px).accuracy();
    let b = class_counts(projected, &mirror_labels(annotated), threshold_px).accuracy();
    a.max(b)
}

/// Accumulated calibration figures over images.
#[derive(Debug, Clone, Default)]
pub struct CalibScores {
    pub images: usize,
    pub predicted: usize,
    /// Sum of per-image accuracies at 5, 10, 20 px over predicted images.
    acc_sum: [f64; 3],
    pub ground_errors_m: Vec<f64>,
    /// Per class name: [tp, fp, fn] (indexed by [`ClassOutcome`]) at 5 px, in the labelling
    /// (or mirror) chosen per image.
    pub per_class: BTreeMap<String, [usize; 3]>,
}

impl CalibScores {
    /// Adds one image: its annotations (pixels at 960x540) and the predicted camera for a
    /// 960x540 image, if any.
    pub fn add(&mut self, annotated: &Polylines, camera: Option<&Camera>) {
        self.images += 1;
        if let Some(cam) = camera {
            self.predicted += 1;
            let proj = projected_polylines(cam, EVAL_WIDTH, EVAL_HEIGHT, 0.9);
            let mirrored = mirror_labels(annotated);
            for (i, t) in THRESHOLDS_PX.iter().enumerate() {
                let direct = class_outcomes(&proj, annotated, *t);
                let mirror = class_outcomes(&proj, &mirrored, *t);
                let (a, b) = (tally(&direct).accuracy(), tally(&mirror).accuracy());
                // As sn-calibration: the mirror is taken unless the labelling is strictly better.
                let (accuracy, chosen) = if a > b { (a, direct) } else { (b, mirror) };
                self.acc_sum[i] += accuracy;
                if i == 0 {
                    for (k, o) in chosen {
                        self.per_class.entry(k).or_default()[o as usize] += 1;
                    }
                }
            }
        }
    }

    /// Mean accuracy over predicted images at 5, 10, 20 px.
    pub fn accuracy(&self) -> [f64; 3] {
        let n = self.predicted.max(1) as f64;
        self.acc_sum
            .map(|s| if self.predicted == 0 { 0.0 } else { s / n })
    }

    pub fn completeness(&self) -> f64 {
        if self.images == 0 {
            0.0
        } else {
            self.predicted as f64 / self.images as f64
        }
    }

    /// Completeness x accuracy@5.
    pub fn final_score(&self) -> f64 {
        self.completeness() * self.accuracy()[0]
    }

    pub fn merge(&mut self, other: &CalibScores) {
        self.images += other.images;
        self.predicted += other.predicted;
        for i in 0..3 {
            self.acc_sum[i] += other.acc_sum[i];
        }
        self.ground_errors_m
            .extend_from_slice(&other.ground_errors_m);
        for (k, v) in &other.per_class {
            let e = self.per_class.entry(k.clone()).or_default();
            for i in 0..3 {
                e[i] += v[i];
            }
        }
    }
}

/// Mean and median of a list (None when empty).
pub fn mean_median(v: &[f64]) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    let n = s.len();
    let median = if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    Some((mean, median))
}

/// Value at quantile q (0..1) by linear interpolation, as numpy's default.
pub fn quantile(v: &[f64], q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let pos = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    let j = (i + 1).min(s.len() - 1);
    Some(s[i] + frac * (s[j] - s[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::with_angles(20.0, 76.0, 0.2, 800.0, [480.0, 270.0], [0.0, 57.0, -17.0])
    }

    #[test]
    fn sampling_counts_follow_sn_calibration() {
        let s = sample_field_points(0.9, 0.2);
        assert_eq!(s.len(), 26);
        let get = |c: PitchClass| &s.iter().find(|(k, _)| *k == c).unwrap().1;
        // Centre circle: int(2 pi 9.15 / 0.2) = 287 points, not closed.
        assert_eq!(get(PitchClass::CircleCentral).len(), 287);
        // Side line: start, int(105 / 0.9 - 1) = 115 steps, end.
        assert_eq!(get(PitchClass::SideLineTop).len(), 117);
        // A post (2.44 m): int(2.44 / 0.9 - 1) = 1 step.
        assert_eq!(get(PitchClass::GoalLeftPostLeft).len(), 3);
        let arc = get(PitchClass::CircleRight);
        assert!(
            arc.iter().all(|p| p.x_m <= 36.0 + 1e-9),
            "right arc outside the box"
        );
    }

    #[test]
    fn the_projected_model_scores_its_own_annotation_perfectly() {
        let cam = camera();
        let proj = projected_polylines(&cam, 960, 540, 0.9);
        assert!(proj.len() >= 6, "{:?}", proj.keys());
        // Annotations: every 5th projected point of each class.
        let ann: Polylines = proj
            .iter()
            .map(|(k, v)| (k.clone(), v.iter().step_by(5).copied().collect()))
            .collect();
        for t in THRESHOLDS_PX {
            assert_eq!(image_accuracy(&proj, &ann, t), 1.0);
        }
        // Shift the annotations by 7 px: fine at 10 px, wrong at 5 px.
        let shifted: Polylines = ann
            .iter()
            .map(|(k, v)| (k.clone(), v.iter().map(|p| [p[0], p[1] + 7.0]).collect()))
            .collect();
        assert_eq!(image_accuracy(&proj, &shifted, 10.0), 1.0);
        assert!(image_accuracy(&proj, &shifted, 5.0) < 0.5);
        // A missing class is a false negative, an extra one a false positive.
        let mut extra = ann.clone();
        extra.insert("Circle left".into(), vec![[10.0, 10.0]]);
        let c = class_counts(&proj, &extra, 5.0);
        assert_eq!(c.fn_, usize::from(!proj.contains_key("Circle left")));
        let mut missing = ann.clone();
        let dropped = missing.keys().next().cloned().unwrap();
        missing.remove(&dropped);
        let c = class_counts(&proj, &missing, 5.0);
        assert_eq!((c.tp, c.fp, c.fn_), (proj.len() - 1, 1, 0));
        // The mirror: the same annotation with half-turned names scores the same.
        assert_eq!(image_accuracy(&proj, &mirror_labels(&ann), 5.0), 1.0);
    }

    #[test]
    fn mirror_names_follow_sn_calibration() {
        // sn-calibration's symetric_classes, all 26 and the two unknown names.
        let table = [
            ("Side line top", "Side line bottom"),
            ("Side line left", "Side line right"),
            ("Middle line", "Middle line"),
            ("Big rect. left top", "Big rect. right bottom"),
            ("Big rect. left bottom", "Big rect. right top"),
            ("Big rect. left main", "Big rect. right main"),
            ("Small rect. left top", "Small rect. right bottom"),
            ("Small rect. left bottom", "Small rect. right top"),
            ("Small rect. left main", "Small rect. right main"),
            ("Circle left", "Circle right"),
            ("Circle central", "Circle central"),
            ("Goal left crossbar", "Goal right crossbar"),
            ("Goal left post left ", "Goal right post right"),
            ("Goal left post right", "Goal right post left"),
            ("Goal unknown", "Goal unknown"),
            ("Line unknown", "Line unknown"),
        ];
        let mut seen = std::collections::BTreeSet::new();
        for (a, b) in table {
            assert_eq!(sn_mirror_name(a), b, "{a}");
            assert_eq!(sn_mirror_name(b), a, "{b}");
            seen.insert(a);
            seen.insert(b);
        }
        assert!(PitchClass::ALL.iter().all(|c| seen.contains(c.name())));
    }

    #[test]
    fn clipping_adds_border_points() {
        let cam = camera();
        let proj = projected_polylines(&cam, 960, 540, 0.9);
        let on_border = proj
            .values()
            .flatten()
            .filter(|p| {
                p[0] == 0.0
                    || p[1] == 0.0
                    || (p[0] - 959.0).abs() < 1e-9
                    || (p[1] - 539.0).abs() < 1e-9
            })
            .count();
        assert!(on_border >= 2);
        assert!(proj
            .values()
            .flatten()
            .all(|p| p[0] >= 0.0 && p[0] < 960.0 && p[1] >= 0.0 && p[1] < 540.0));
    }

    #[test]
    fn polyline_distance() {
        let poly = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]];
        assert_eq!(distance_to_polyline([5.0, 3.0], &poly), 3.0);
        assert_eq!(distance_to_polyline([13.0, 5.0], &poly), 3.0);
        assert_eq!(distance_to_polyline([-3.0, -4.0], &poly), 5.0);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.5), Some(2.5));
        assert_eq!(mean_median(&[3.0, 1.0, 2.0]), Some((2.0, 2.0)));
    }
}
