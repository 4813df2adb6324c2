//! Viewpoint-free camera hypotheses from straight markings (DESIGN.md section 1, step 3).
//!
//! Every pitch line is parallel to one of the two pitch axes, so four image lines, two of
//! each family, are the images of two lines `y = y1, y2` and two lines `x = x1, x2` of the
//! model: their four intersections correspond to the corners of the model rectangle
//! `[x1, x2] x [y1, y2]` and give a homography (four-point DLT; here the square-to-quad
//! construction of Heckbert, "Fundamentals of texture mapping and image warping", 1989, so one
//! quad serves every model rectangle). Hypotheses are pruned before any scoring:
//! - two lines of one family meet at their vanishing point, beyond the horizon, so never
//!   inside the hull of the visible markings;
//! - a camera above the pitch preserves orientation (no mirror labelling);
//! - every observed segment must map inside its model segment (a 30 m image line is not a
//!   5.5 m goal-area side);
//! - the homography must be that of a pinhole camera with square pixels and the principal
//!   point at the image centre (Zhang, "A flexible new technique for camera calibration",
//!   2000: the two constraints of `K^-T K^-1` on the first two columns give the focal length,
//!   and their agreement is the test), above the ground.
//!
//! The survivors are decomposed into a camera (pan, tilt, roll, focal length, position) for
//! the caller to score against every marking point and refine. Unlike the main-stand search
//! this knows no prior camera position: views from behind a goal, low near a corner or from
//! the far side come out of the same construction.

use nalgebra::{Matrix3, Vector3};

use super::fit::Observation;
use super::view::CameraParams;
use crate::pitch::{ClassGeometry, PitchClass};

/// Settings of the hypothesis generator. Pixel figures are at 960 px wide and scale with the
/// image.
#[derive(Debug, Clone, PartialEq)]
pub struct HypothesisParams {
    /// At most this many straight observations are combined, the longest. Default 9.
    pub max_lines: usize,
    /// Shortest straight observation used, px at 960 wide. Default 25.
    pub min_line_len_px: f64,
    /// Largest distance of a point from its observation's line for the observation to count as
    /// straight: this share of its length plus 1.5 px at 960 wide. Default 0.012.
    pub straight_tol: f64,
    /// Two lines of different families must cross at least at this angle, degrees. Default 4.
    pub min_cross_angle_deg: f64,
    /// An observed segment may reach this far beyond its model segment, metres. Default 3.
    pub extent_slack_m: f64,
    /// Largest violation of the pinhole constraints at the chosen focal length (relative
    /// difference of the column norms of `K^-1 H`, cosine between them). Default 0.5: real
    /// lines are imprecise and the refinement settles the camera.
    pub max_metric_error: f64,
    /// Horizontal field of view range of a hypothesis, degrees. Default 2 to 110.
    pub fov_range_deg: (f64, f64),
    /// Camera height range above the ground, metres. Default 3 to 120.
    pub height_range_m: (f64, f64),
    /// At most this many hypotheses are returned (the caller scores them). Default 4000.
    pub max_hypotheses: usize,
    /// Curved observations tried as pieces of the centre circle, the largest. Default 8.
    pub max_curves: usize,
    /// Ellipses tried, the most supported. Default 3.
    pub max_ellipses: usize,
    /// Largest distance of a point from its ellipse, px at 960 wide. Default 2.
    pub ellipse_tol_px: f64,
    /// Smallest semi-axis of an ellipse, px at 960 wide. Default 8.
    pub min_ellipse_axis_px: f64,
    /// Samples of the one-dimensional search of the centre's image along a diameter. Default 48.
    pub circle_steps: usize,
}

impl Default for HypothesisParams {
    fn default() -> Self {
        HypothesisParams {
            max_lines: 12,
            min_line_len_px: 25.0,
            straight_tol: 0.012,
            min_cross_angle_deg: 4.0,
            extent_slack_m: 3.0,
            max_metric_error: 0.5,
            fov_range_deg: (2.0, 110.0),
            height_range_m: (3.0, 120.0),
            max_hypotheses: 40000,
            max_curves: 8,
            max_ellipses: 3,
            ellipse_tol_px: 2.0,
            min_ellipse_axis_px: 8.0,
            circle_steps: 48,
        }
    }
}

/// A straight observation as an image line.
#[derive(Debug, Clone, Copy)]
struct ImageLine {
    /// Index of the observation it was fitted to.
    obs: usize,
    /// Homogeneous line (a, b, c) with a^2 + b^2 = 1.
    l: Vector3<f64>,
    /// End points (extreme projections of the points on the line).
    ends: [[f64; 2]; 2],
}

/// A model line parallel to an axis: `value` is the constant coordinate, `extent` the range of
/// the other one.
#[derive(Debug, Clone, Copy)]
struct ModelLine {
    value: f64,
    extent: (f64, f64),
    class: PitchClass,
}

/// A camera hypothesis and the observations it was made from, with the class it gives each.
#[derive(Debug, Clone, PartialEq)]
pub struct Hypothesis {
    pub camera: CameraParams,
    /// (index into the observations, class).
    pub labels: Vec<(usize, PitchClass)>,
}

/// The axis-parallel ground lines of the model, one per class: (lines y = const, lines
/// x = const).
fn model_lines() -> (Vec<ModelLine>, Vec<ModelLine>) {
    let (mut ys, mut xs): (Vec<ModelLine>, Vec<ModelLine>) = (Vec::new(), Vec::new());
    for class in PitchClass::ALL {
        if let ClassGeometry::Segment { from, to } = class.geometry() {
            if from.z_m != 0.0 || to.z_m != 0.0 {
                continue;
            }
            if (from.y_m - to.y_m).abs() < 1e-9 {
                ys.push(ModelLine {
                    value: from.y_m,
                    extent: (from.x_m.min(to.x_m), from.x_m.max(to.x_m)),
                    class,
                });
            } else if (from.x_m - to.x_m).abs() < 1e-9 {
                xs.push(ModelLine {
                    value: from.x_m,
                    extent: (from.y_m.min(to.y_m), from.y_m.max(to.y_m)),
                    class,
                });
            }
        }
    }
    (ys, xs)
}

/// The line through a straight observation, or `None` when it is short or bent.
fn fit_line(
    obs: usize,
    points: &[[f64; 2]],
    min_len: f64,
    tol: f64,
    tol_px: f64,
) -> Option<ImageLine> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let my = points.iter().map(|p| p[1]).sum::<f64>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let d = [theta.cos(), theta.sin()];
    let (mut lo, mut hi, mut off) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for p in points {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        let t = dx * d[0] + dy * d[1];
        lo = lo.min(t);
        hi = hi.max(t);
        off = off.max((-dx * d[1] + dy * d[0]).abs());
    }
    let len = hi - lo;
    if len < min_len || off > tol * len + tol_px {
        return None;
    }
    let nrm = [-d[1], d[0]];
    Some(ImageLine {
        obs,
        l: Vector3::new(nrm[0], nrm[1], -(nrm[0] * mx + nrm[1] * my)),
        ends: [
            [mx + lo * d[0], my + lo * d[1]],
            [mx + hi * d[0], my + hi * d[1]],
        ],
    })
}

/// The homography mapping the unit square's corners (0,0), (1,0), (0,1), (1,1) to `q[0..4]`
/// (Heckbert 1989); `None` for a degenerate quad.
fn square_to_quad(q: [[f64; 2]; 4]) -> Option<Matrix3<f64>> {
    // Corners in the order (0,0), (1,0), (1,1), (0,1) for the classic formula.
    let (p0, p1, p2, p3) = (q[0], q[1], q[3], q[2]);
    let sx = p0[0] - p1[0] + p2[0] - p3[0];
    let sy = p0[1] - p1[1] + p2[1] - p3[1];
    let (dx1, dx2) = (p1[0] - p2[0], p3[0] - p2[0]);
    let (dy1, dy2) = (p1[1] - p2[1], p3[1] - p2[1]);
    let den = dx1 * dy2 - dx2 * dy1;
    if den.abs() < 1e-12 {
        return None;
    }
    let g = (sx * dy2 - dx2 * sy) / den;
    let h = (dx1 * sy - sx * dy1) / den;
    let m = Matrix3::new(
        p1[0] - p0[0] + g * p1[0],
        p3[0] - p0[0] + h * p3[0],
        p0[0],
        p1[1] - p0[1] + g * p1[1],
        p3[1] - p0[1] + h * p3[1],
        p0[1],
        g,
        h,
        1.0,
    );
    m.iter().all(|v| v.is_finite()).then_some(m)
}

fn meet(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<[f64; 2]> {
    let x = a.cross(b);
    (x.z.abs() > 1e-12).then(|| [x.x / x.z, x.y / x.z])
}

fn map(h: &Matrix3<f64>, p: [f64; 2]) -> Option<[f64; 2]> {
    let v = h * Vector3::new(p[0], p[1], 1.0);
    (v.z.abs() > 1e-12).then(|| [v.x / v.z, v.y / v.z])
}

/// Whether `p` lies strictly inside the convex polygon `hull` (counter-clockwise or
/// clockwise).
fn inside_convex(hull: &[[f64; 2]], p: [f64; 2]) -> bool {
    if hull.len() < 3 {
        return false;
    }
    let mut sign = 0.0f64;
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let c = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if c == 0.0 {
            return false;
        }
        if sign == 0.0 {
            sign = c.signum();
        } else if c.signum() != sign {
            return false;
        }
    }
    true
}

/// Convex hull (Andrew's monotone chain), counter-clockwise.
fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// How far a homography is from that of a square-pixel pinhole camera with its principal
/// point at `pp`: the focal length that best satisfies the two constraints on the first two
/// columns of `K^-1 H` (orthogonal, equal norms) and the larger of their violations (relative
/// norm difference, cosine). `None` when no positive focal length fits.
struct Metric {
    /// The homography with the principal point moved to the origin, scaled to unit max entry.
    hn: Matrix3<f64>,
    focal_px: f64,
    error: f64,
}

fn metric(h: &Matrix3<f64>, pp: [f64; 2]) -> Option<Metric> {
    let t = Matrix3::new(1.0, 0.0, -pp[0], 0.0, 1.0, -pp[1], 0.0, 0.0, 1.0);
    let mut hn = t * h;
    let scale = hn.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return None;
    }
    hn /= scale;
    let (h1, h2) = (hn.column(0).into_owned(), hn.column(1).into_owned());
    // w = 1 / f^2 from g1 . g2 = 0 and |g1| = |g2| with g = diag(1/f, 1/f, 1) h, in the
    // least-squares sense (a1 w + b1 = 0, a2 w + b2 = 0; a constraint that degenerates, a
    // vanishing point at infinity, has a small a and weighs little).
    let a1 = h1.x * h2.x + h1.y * h2.y;
    let b1 = h1.z * h2.z;
    let a2 = h1.x * h1.x + h1.y * h1.y - h2.x * h2.x - h2.y * h2.y;
    let b2 = h1.z * h1.z - h2.z * h2.z;
    let den = a1 * a1 + a2 * a2;
    if den <= 0.0 {
        return None;
    }
    let w = -(a1 * b1 + a2 * b2) / den;
    if w <= 0.0 || !w.is_finite() {
        return None;
    }
    let f = 1.0 / w.sqrt();
    let g1 = Vector3::new(h1.x / f, h1.y / f, h1.z);
    let g2 = Vector3::new(h2.x / f, h2.y / f, h2.z);
    let (n1, n2) = (g1.norm(), g2.norm());
    if n1 <= 0.0 || n2 <= 0.0 {
        return None;
    }
    let cos = g1.dot(&g2) / (n1 * n2);
    Some(Metric {
        hn,
        focal_px: f,
        error: (n1 / n2 - 1.0).abs().max(cos.abs()),
    })
}

/// The camera of a pitch-to-image homography for square pixels and the principal point `pp`,
/// or `None` when the homography is not that of such a camera above the pitch.
/// `on_pitch_px` is an image point known to show the ground (it fixes the sign: the ground
/// there is in front of the camera).
pub fn camera_from_homography(
    h: &Matrix3<f64>,
    pp: [f64; 2],
    on_pitch_px: [f64; 2],
    max_metric_error: f64,
) -> Option<CameraParams> {
    let m = metric(h, pp)?;
    if m.error > max_metric_error {
        return None;
    }
    let (hn, f) = (m.hn, m.focal_px);
    let kinv = Matrix3::new(1.0 / f, 0.0, 0.0, 0.0, 1.0 / f, 0.0, 0.0, 0.0, 1.0);
    let g = kinv * hn;
    let (g1, g2, g3) = (
        g.column(0).into_owned(),
        g.column(1).into_owned(),
        g.column(2).into_owned(),
    );
    let (n1, n2) = (g1.norm(), g2.norm());
    let lambda = 0.5 * (n1 + n2);
    let mut r1 = g1 / lambda;
    let mut r2 = g2 / lambda;
    let mut tv = g3 / lambda;
    // The pitch in front of the camera: the ground point seen at `on_pitch_px` has a
    // positive depth r1.z x + r2.z y + t.z for the right overall sign.
    let depth = |r1: &Vector3<f64>, r2: &Vector3<f64>, t: &Vector3<f64>, x: f64, y: f64| {
        r1.z * x + r2.z * y + t.z
    };
    let hinv = hn.try_inverse()?;
    let c = hinv * Vector3::new(on_pitch_px[0] - pp[0], on_pitch_px[1] - pp[1], 1.0);
    if c.z.abs() < 1e-15 {
        return None;
    }
    let (cx, cy) = (c.x / c.z, c.y / c.z);
    if depth(&r1, &r2, &tv, cx, cy) < 0.0 {
        r1 = -r1;
        r2 = -r2;
        tv = -tv;
    }
    let r3 = r1.cross(&r2);
    let m = Matrix3::from_columns(&[r1, r2, r3]);
    // Nearest rotation (polar decomposition by SVD).
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let mut r = u * vt;
    if r.determinant() < 0.0 {
        return None;
    }
    if !r.iter().all(|v| v.is_finite()) {
        return None;
    }
    // Re-orthogonalised columns; the camera centre C = -R^T t.
    r = r.map(|v| if v.abs() < 1e-300 { 0.0 } else { v });
    let centre = -(r.transpose() * tv);
    if centre.z >= 0.0 {
        // Below the ground: the mirror image of a real camera.
        return None;
    }
    // Angles: R^T = Rz(pan) Rx(tilt) Rz(roll).
    let mt = r.transpose();
    let tilt = mt[(2, 2)].clamp(-1.0, 1.0).acos();
    if tilt.sin() < 1e-6 {
        return None;
    }
    let roll = mt[(2, 0)].atan2(mt[(2, 1)]);
    let pan = mt[(0, 2)].atan2(-mt[(1, 2)]);
    let params = main_side(CameraParams {
        pan_deg: pan.to_degrees(),
        tilt_deg: tilt.to_degrees(),
        roll_deg: roll.to_degrees(),
        focal_px: f,
        position_m: [centre.x, centre.y, centre.z],
        k1: 0.0,
        principal_point: pp,
    });
    params.is_finite().then_some(params)
}

/// The camera or its half-turn twin (position (-x, -y, z), pan + 180 degrees), whichever is on
/// the main-camera side (y >= 0). The markings are symmetric under the half-turn, so both
/// see the same image of them; the SoccerNet convention puts the main camera at y > 0.
pub fn main_side(c: CameraParams) -> CameraParams {
    if c.position_m[1] >= 0.0 {
        return c;
    }
    let pan = c.pan_deg + 180.0;
    CameraParams {
        pan_deg: if pan > 180.0 { pan - 360.0 } else { pan },
        position_m: [-c.position_m[0], -c.position_m[1], c.position_m[2]],
        ..c
    }
}

/// Camera hypotheses from the straight observations of one image of `width` x `height`
/// pixels (principal point at the centre), in no particular order.
pub fn line_hypotheses(
    obs: &[Observation],
    width: f64,
    height: f64,
    p: &HypothesisParams,
) -> Vec<Hypothesis> {
    let scale = width / 960.0;
    let mut lines: Vec<ImageLine> = obs
        .iter()
        .enumerate()
        .filter_map(|(i, o)| {
            fit_line(
                i,
                &o.points,
                p.min_line_len_px * scale,
                p.straight_tol,
                1.5 * scale,
            )
        })
        .collect();
    let len = |l: &ImageLine| (l.ends[0][0] - l.ends[1][0]).hypot(l.ends[0][1] - l.ends[1][1]);
    lines.sort_by(|a, b| len(b).total_cmp(&len(a)));
    lines.truncate(p.max_lines);
    let n = lines.len();
    if n < 4 {
        return Vec::new();
    }
    // Hull of every marking point: a vanishing point is never inside it.
    let hull = convex_hull(obs.iter().flat_map(|o| o.points.iter().copied()).collect());
    let mut same_family = vec![vec![false; n]; n];
    let mut crossing = vec![vec![false; n]; n];
    let sin_min = p.min_cross_angle_deg.to_radians().sin();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&lines[i].l, &lines[j].l);
            let sin = (a.x * b.y - a.y * b.x).abs();
            let x = meet(a, b);
            let fam = x.is_none_or(|x| !inside_convex(&hull, x));
            same_family[i][j] = fam;
            same_family[j][i] = fam;
            let cross = sin >= sin_min;
            crossing[i][j] = cross;
            crossing[j][i] = cross;
        }
    }
    let (ys, xs) = model_lines();
    let pp = [width / 2.0, height / 2.0];
    let f_lo = width / 2.0 / (p.fov_range_deg.1.to_radians() / 2.0).tan();
    let f_hi = width / 2.0 / (p.fov_range_deg.0.to_radians() / 2.0).tan();
    let slack = p.extent_slack_m;
    let mut out = Vec::new();
    // a1, a2: the lines y = const; b1, b2: the lines x = const.
    for a1 in 0..n {
        for a2 in a1 + 1..n {
            if !same_family[a1][a2] {
                continue;
            }
            for b1 in 0..n {
                if b1 == a1 || b1 == a2 || !crossing[a1][b1] || !crossing[a2][b1] {
                    continue;
                }
                for b2 in b1 + 1..n {
                    if b2 == a1 || b2 == a2 || !same_family[b1][b2] {
                        continue;
                    }
                    if !crossing[a1][b2] || !crossing[a2][b2] {
                        continue;
                    }
                    let corners = [
                        meet(&lines[a1].l, &lines[b1].l),
                        meet(&lines[a1].l, &lines[b2].l),
                        meet(&lines[a2].l, &lines[b1].l),
                        meet(&lines[a2].l, &lines[b2].l),
                    ];
                    let [Some(c00), Some(c10), Some(c01), Some(c11)] = corners else {
                        continue;
                    };
                    // Unit square (u along the b lines' order, v along the a lines').
                    let centre = [
                        0.25 * (c00[0] + c10[0] + c01[0] + c11[0]),
                        0.25 * (c00[1] + c10[1] + c01[1] + c11[1]),
                    ];
                    let Some(q) = square_to_quad([c00, c10, c01, c11]) else {
                        continue;
                    };
                    let Some(qinv) = q.try_inverse() else {
                        continue;
                    };
                    // The observed segments in square coordinates: a-lines give u ranges,
                    // b-lines v ranges.
                    let range = |line: &ImageLine, coord: usize| -> Option<(f64, f64)> {
                        let u0 = map(&qinv, line.ends[0])?[coord];
                        let u1 = map(&qinv, line.ends[1])?[coord];
                        Some((u0.min(u1), u0.max(u1)))
                    };
                    let (Some(ra1), Some(ra2), Some(rb1), Some(rb2)) = (
                        range(&lines[a1], 0),
                        range(&lines[a2], 0),
                        range(&lines[b1], 1),
                        range(&lines[b2], 1),
                    ) else {
                        continue;
                    };
                    // The whole visible part must be on one side of the horizon: every end
                    // point in front (positive homogeneous scale of Q^-1, up to Q's sign).
                    let w_sign = |pt: [f64; 2]| (qinv * Vector3::new(pt[0], pt[1], 1.0)).z;
                    let s0 = w_sign(lines[a1].ends[0]).signum();
                    let all_front = [a1, a2, b1, b2]
                        .iter()
                        .flat_map(|&k| lines[k].ends)
                        .all(|e| w_sign(e).signum() == s0);
                    if !all_front {
                        continue;
                    }
                    // Orientation of the square in the image (its Jacobian sign at the centre).
                    let jac_sign = {
                        let c = map(&q, [0.5, 0.5]);
                        let du = map(&q, [0.51, 0.5]);
                        let dv = map(&q, [0.5, 0.51]);
                        match (c, du, dv) {
                            (Some(c), Some(du), Some(dv)) => ((du[0] - c[0]) * (dv[1] - c[1])
                                - (du[1] - c[1]) * (dv[0] - c[0]))
                                .signum(),
                            _ => continue,
                        }
                    };
                    for (iy1, y1) in ys.iter().enumerate() {
                        for (iy2, y2) in ys.iter().enumerate() {
                            if iy1 == iy2 || (y1.value - y2.value).abs() < 1e-9 {
                                continue;
                            }
                            for (ix1, x1) in xs.iter().enumerate() {
                                for (ix2, x2) in xs.iter().enumerate() {
                                    if ix1 == ix2 || (x1.value - x2.value).abs() < 1e-9 {
                                        continue;
                                    }
                                    let (dx, dy) = (x2.value - x1.value, y2.value - y1.value);
                                    // Orientation preserving: a camera above the pitch.
                                    if (dx * dy).signum() != jac_sign {
                                        continue;
                                    }
                                    let ok_a = |r: (f64, f64), m: &ModelLine| {
                                        let (lo, hi) = (
                                            x1.value + dx * r.0.min(r.1),
                                            x1.value + dx * r.0.max(r.1),
                                        );
                                        let (lo, hi) = (lo.min(hi), lo.max(hi));
                                        lo >= m.extent.0 - slack && hi <= m.extent.1 + slack
                                    };
                                    let ok_b = |r: (f64, f64), m: &ModelLine| {
                                        let (lo, hi) = (
                                            y1.value + dy * r.0.min(r.1),
                                            y1.value + dy * r.0.max(r.1),
                                        );
                                        let (lo, hi) = (lo.min(hi), lo.max(hi));
                                        lo >= m.extent.0 - slack && hi <= m.extent.1 + slack
                                    };
                                    if !(ok_a(ra1, y1)
                                        && ok_a(ra2, y2)
                                        && ok_b(rb1, x1)
                                        && ok_b(rb2, x2))
                                    {
                                        continue;
                                    }
                                    // Model (x, y) -> square (u, v) -> image.
                                    let m_inv = Matrix3::new(
                                        1.0 / dx,
                                        0.0,
                                        -x1.value / dx,
                                        0.0,
                                        1.0 / dy,
                                        -y1.value / dy,
                                        0.0,
                                        0.0,
                                        1.0,
                                    );
                                    let h = q * m_inv;
                                    let Some(cam) =
                                        camera_from_homography(&h, pp, centre, p.max_metric_error)
                                    else {
                                        continue;
                                    };
                                    let height_m = -cam.position_m[2];
                                    if cam.focal_px < f_lo
                                        || cam.focal_px > f_hi
                                        || height_m < p.height_range_m.0
                                        || height_m > p.height_range_m.1
                                    {
                                        continue;
                                    }
                                    out.push(Hypothesis {
                                        camera: cam,
                                        labels: vec![
                                            (lines[a1].obs, y1.class),
                                            (lines[a2].obs, y2.class),
                                            (lines[b1].obs, x1.class),
                                            (lines[b2].obs, x2.class),
                                        ],
                                    });
                                    if out.len() >= p.max_hypotheses {
                                        return out;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

/// A conic `p^T E p = 0` fitted to image points: the direct least-squares ellipse fit of
/// Fitzgibbon, Pilu and Fisher (PAMI 1999) in the numerically stable form of Halir and Flusser
/// (WSCG 1998), on centred and scaled coordinates. `None` when the points give no ellipse.
pub fn fit_ellipse(points: &[[f64; 2]]) -> Option<Matrix3<f64>> {
    if points.len() < 6 {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let my = points.iter().map(|p| p[1]).sum::<f64>() / n;
    let sc = points
        .iter()
        .map(|p| (p[0] - mx).hypot(p[1] - my))
        .sum::<f64>()
        / n;
    if sc <= 1e-9 {
        return None;
    }
    let (mut s1, mut s2, mut s3) = (Matrix3::zeros(), Matrix3::zeros(), Matrix3::zeros());
    for p in points {
        let (x, y) = ((p[0] - mx) / sc, (p[1] - my) / sc);
        let d1 = Vector3::new(x * x, x * y, y * y);
        let d2 = Vector3::new(x, y, 1.0);
        s1 += d1 * d1.transpose();
        s2 += d1 * d2.transpose();
        s3 += d2 * d2.transpose();
    }
    let t = -(s3.try_inverse()? * s2.transpose());
    let m = s1 + s2 * t;
    // C1^-1 M with C1 = [[0, 0, 2], [0, -1, 0], [2, 0, 0]].
    let mp = Matrix3::new(
        m[(2, 0)] / 2.0,
        m[(2, 1)] / 2.0,
        m[(2, 2)] / 2.0,
        -m[(1, 0)],
        -m[(1, 1)],
        -m[(1, 2)],
        m[(0, 0)] / 2.0,
        m[(0, 1)] / 2.0,
        m[(0, 2)] / 2.0,
    );
    let mut best: Option<Vector3<f64>> = None;
    for lambda in mp.complex_eigenvalues().iter() {
        if lambda.im.abs() > 1e-9 * (1.0 + lambda.re.abs()) {
            continue;
        }
        let a = mp - Matrix3::identity() * lambda.re;
        // The null vector of a rank-2 3x3 matrix: the largest cross product of two rows.
        let rows = [
            a.row(0).transpose(),
            a.row(1).transpose(),
            a.row(2).transpose(),
        ];
        let v = [
            rows[0].cross(&rows[1]),
            rows[0].cross(&rows[2]),
            rows[1].cross(&rows[2]),
        ]
        .into_iter()
        .max_by(|p, q| p.norm_squared().total_cmp(&q.norm_squared()))?;
        if v.norm_squared() <= 0.0 {
            continue;
        }
        if 4.0 * v.x * v.z - v.y * v.y > 0.0 {
            best = Some(v);
        }
    }
    let a1 = best?;
    let a2 = t * a1;
    let e = Matrix3::new(
        a1.x,
        a1.y / 2.0,
        a2.x / 2.0,
        a1.y / 2.0,
        a1.z,
        a2.y / 2.0,
        a2.x / 2.0,
        a2.y / 2.0,
        a2.z,
    );
    let nrm = Matrix3::new(
        1.0 / sc,
        0.0,
        -mx / sc,
        0.0,
        1.0 / sc,
        -my / sc,
        0.0,
        0.0,
        1.0,
    );
    let e = nrm.transpose() * e * nrm;
    let k = e.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    (k > 0.0 && k.is_finite()).then(|| e / k)
}

/// Approximate distance of a pixel from a conic (Sampson: |Q(p)| / |grad Q(p)|).
fn conic_distance(e: &Matrix3<f64>, p: [f64; 2]) -> f64 {
    let v = Vector3::new(p[0], p[1], 1.0);
    let ev = e * v;
    let q = v.dot(&ev);
    let g = 2.0 * ev.x.hypot(ev.y);
    if g <= 0.0 {
        f64::INFINITY
    } else {
        q.abs() / g
    }
}

/// The two points where the line `l` meets the conic `e` (`None` when it misses it).
fn line_conic(e: &Matrix3<f64>, l: &Vector3<f64>) -> Option<[[f64; 2]; 2]> {
    // A point of the line and its direction.
    let n2 = l.x * l.x + l.y * l.y;
    if n2 <= 0.0 {
        return None;
    }
    let p0 = Vector3::new(-l.x * l.z / n2, -l.y * l.z / n2, 1.0);
    let d = Vector3::new(-l.y, l.x, 0.0);
    let (a, b, c) = (d.dot(&(e * d)), 2.0 * p0.dot(&(e * d)), p0.dot(&(e * p0)));
    let disc = b * b - 4.0 * a * c;
    if a.abs() < 1e-300 || disc <= 0.0 {
        return None;
    }
    let r = disc.sqrt();
    let (t1, t2) = ((-b - r) / (2.0 * a), (-b + r) / (2.0 * a));
    Some([
        [p0.x + t1 * d.x, p0.y + t1 * d.y],
        [p0.x + t2 * d.x, p0.y + t2 * d.y],
    ])
}

/// The homography taking the four points `from` to the four points `to` (no three collinear).
fn four_point(from: [[f64; 2]; 4], to: [[f64; 2]; 4]) -> Option<Matrix3<f64>> {
    let a = square_to_quad(from)?;
    let b = square_to_quad(to)?;
    Some(b * a.try_inverse()?)
}

/// Ellipses among the curved observations: each curved observation and each pair fitted, the
/// observations within `tol_px` of a fit joined to it, refitted; distinct results with their
/// point count, most supported first.
fn ellipses(
    curved: &[&[[f64; 2]]],
    tol_px: f64,
    min_axis_px: f64,
) -> Vec<(Matrix3<f64>, Vec<usize>)> {
    let mut seeds: Vec<Vec<usize>> = (0..curved.len()).map(|i| vec![i]).collect();
    for i in 0..curved.len() {
        for j in i + 1..curved.len() {
            seeds.push(vec![i, j]);
        }
    }
    let mut found: Vec<(Vec<usize>, Matrix3<f64>, usize)> = Vec::new();
    for seed in seeds {
        let pts: Vec<[f64; 2]> = seed
            .iter()
            .flat_map(|&i| curved[i].iter().copied())
            .collect();
        let Some(e) = fit_ellipse(&pts) else { continue };
        let members: Vec<usize> = (0..curved.len())
            .filter(|&i| {
                let near = curved[i]
                    .iter()
                    .filter(|p| conic_distance(&e, **p) <= tol_px)
                    .count();
                near * 5 >= curved[i].len() * 4
            })
            .collect();
        if !seed.iter().all(|i| members.contains(i)) {
            continue;
        }
        if found.iter().any(|f| f.0 == members) {
            continue;
        }
        let pts: Vec<[f64; 2]> = members
            .iter()
            .flat_map(|&i| curved[i].iter().copied())
            .collect();
        let Some(e) = fit_ellipse(&pts) else { continue };
        // A real, large enough ellipse: its centre and semi-axes from the conic.
        let a = nalgebra::Matrix2::new(e[(0, 0)], e[(0, 1)], e[(1, 0)], e[(1, 1)]);
        let Some(ai) = a.try_inverse() else { continue };
        let c = -(ai * nalgebra::Vector2::new(e[(0, 2)], e[(1, 2)]));
        let k = -(Vector3::new(c.x, c.y, 1.0).dot(&(e * Vector3::new(c.x, c.y, 1.0))));
        let eig = a.symmetric_eigen().eigenvalues;
        if eig.iter().any(|l| *l * k <= 0.0) {
            continue;
        }
        let min_axis = eig
            .iter()
            .map(|l| (k / l).sqrt())
            .fold(f64::INFINITY, f64::min);
        if min_axis < min_axis_px {
            continue;
        }
        let n = pts.len();
        found.push((members, e, n));
    }
    found.sort_by_key(|f| std::cmp::Reverse(f.2));
    found.into_iter().map(|f| (f.1, f.0)).collect()
}

/// Camera hypotheses from the centre circle seen as an ellipse and a line through it taken
/// as the halfway line (a diameter). The pole of the line is the vanishing point of the pitch
/// x axis; the image of the centre spot lies on the line, at an unknown place: for each place
/// the line through it and the pole meets the ellipse at the images of (+-9.15, 0), which with
/// the line's own two crossings (0, +-9.15) give a homography; the place is chosen where that
/// homography is a square-pixel pinhole camera (a one-dimensional search).
pub fn circle_hypotheses(
    obs: &[Observation],
    width: f64,
    height: f64,
    p: &HypothesisParams,
) -> Vec<Hypothesis> {
    let scale = width / 960.0;
    let mut lines: Vec<ImageLine> = Vec::new();
    let mut curved: Vec<(usize, &[[f64; 2]])> = Vec::new();
    for (i, o) in obs.iter().enumerate() {
        match fit_line(
            i,
            &o.points,
            p.min_line_len_px * scale,
            p.straight_tol,
            1.5 * scale,
        ) {
            Some(l) => lines.push(l),
            None if o.points.len() >= 6 => curved.push((i, &o.points)),
            None => {}
        }
    }
    let len = |l: &ImageLine| (l.ends[0][0] - l.ends[1][0]).hypot(l.ends[0][1] - l.ends[1][1]);
    lines.sort_by(|a, b| len(b).total_cmp(&len(a)));
    lines.truncate(p.max_lines);
    curved.sort_by_key(|c| std::cmp::Reverse(c.1.len()));
    curved.truncate(p.max_curves);
    let pieces: Vec<&[[f64; 2]]> = curved.iter().map(|c| c.1).collect();
    let pp = [width / 2.0, height / 2.0];
    let r = crate::pitch::CIRCLE_RADIUS_M;
    let world = [[0.0, r], [r, 0.0], [0.0, -r], [-r, 0.0]];
    let mut out = Vec::new();
    for (e, members) in ellipses(
        &pieces,
        p.ellipse_tol_px * scale,
        p.min_ellipse_axis_px * scale,
    )
    .into_iter()
    .take(p.max_ellipses)
    {
        let Some(einv) = e.try_inverse() else {
            continue;
        };
        for line in &lines {
            let Some([p1, p2]) = line_conic(&e, &line.l) else {
                continue;
            };
            if (p1[0] - p2[0]).hypot(p1[1] - p2[1]) < p.min_line_len_px * scale {
                continue;
            }
            let pole = einv * line.l;
            // Homography with the centre's image at p1 + t (p2 - p1), for either order of the
            // crossings; its pinhole error.
            let at = |t: f64, flip: bool| -> Option<(f64, Matrix3<f64>, [f64; 2])> {
                let o = [p1[0] + t * (p2[0] - p1[0]), p1[1] + t * (p2[1] - p1[1])];
                let axis = Vector3::new(o[0], o[1], 1.0).cross(&pole);
                let [q1, q2] = line_conic(&e, &axis)?;
                let img = if flip {
                    [p1, q1, p2, q2]
                } else {
                    [p1, q2, p2, q1]
                };
                let h = four_point(world, img)?;
                Some((metric(&h, pp)?.error, h, o))
            };
            let steps = p.circle_steps.max(4);
            for flip in [false, true] {
                let errs: Vec<Option<f64>> = (0..=steps)
                    .map(|i| {
                        let t = 0.02 + 0.96 * i as f64 / steps as f64;
                        at(t, flip).map(|x| x.0)
                    })
                    .collect();
                for i in 1..steps {
                    let (Some(a), Some(b), Some(c)) = (errs[i - 1], errs[i], errs[i + 1]) else {
                        continue;
                    };
                    if !(b <= a && b <= c) {
                        continue;
                    }
                    // Golden-section search in the bracket.
                    let t_of = |k: usize| 0.02 + 0.96 * k as f64 / steps as f64;
                    let (mut lo, mut hi) = (t_of(i - 1), t_of(i + 1));
                    let g = 0.5 * (5f64.sqrt() - 1.0);
                    for _ in 0..30 {
                        let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                        let e1 = at(m1, flip).map_or(f64::INFINITY, |x| x.0);
                        let e2 = at(m2, flip).map_or(f64::INFINITY, |x| x.0);
                        if e1 < e2 {
                            hi = m2;
                        } else {
                            lo = m1;
                        }
                    }
                    let Some((err, h, o)) = at(0.5 * (lo + hi), flip) else {
                        continue;
                    };
                    if err > p.max_metric_error {
                        continue;
                    }
                    if let Some(cam) = camera_from_homography(&h, pp, o, p.max_metric_error) {
                        let mut labels: Vec<(usize, PitchClass)> = members
                            .iter()
                            .map(|&m| (curved[m].0, PitchClass::CircleCentral))
                            .collect();
                        labels.push((line.obs, PitchClass::MiddleLine));
                        out.push(Hypothesis {
                            camera: cam,
                            labels,
                        });
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::view::View;

    fn observe(c: &CameraParams, w: f64, h: f64) -> Vec<Observation> {
        let view = View::new(*c);
        let inside = |p: [f64; 2]| p[0] >= 0.0 && p[1] >= 0.0 && p[0] < w && p[1] < h;
        PitchClass::ALL
            .iter()
            .filter(|c| !c.is_goal())
            .filter_map(|class| {
                let pts: Vec<[f64; 2]> = class
                    .sample(1.0)
                    .into_iter()
                    .filter_map(|q| view.project_ground([q.x_m, q.y_m]))
                    .filter(|p| inside(*p))
                    .collect();
                (pts.len() >= 3).then_some(Observation {
                    points: pts,
                    class: None,
                })
            })
            .collect()
    }

    fn close(a: &CameraParams, b: &CameraParams) -> bool {
        let (va, vb) = (View::new(*a), View::new(*b));
        [[-40.0, 0.0], [-30.0, 10.0], [-45.0, -15.0], [0.0, 0.0]]
            .iter()
            .all(|q| match (va.project_ground(*q), vb.project_ground(*q)) {
                (Some(p), Some(r)) => (p[0] - r[0]).hypot(p[1] - r[1]) < 2.0,
                _ => false,
            })
    }

    #[test]
    fn a_homography_of_a_camera_decomposes_into_that_camera() {
        let c = CameraParams {
            pan_deg: 25.0,
            tilt_deg: 72.0,
            roll_deg: 1.5,
            focal_px: 1500.0,
            position_m: [-10.0, 60.0, -18.0],
            k1: 0.0,
            principal_point: [960.0, 540.0],
        };
        let h = c.to_camera().ground_homography().unwrap();
        let back = camera_from_homography(
            h.pitch_to_image_matrix(),
            [960.0, 540.0],
            [960.0, 700.0],
            0.01,
        )
        .expect("decomposes");
        // Its half-turn twin is the same camera of the markings; the main side is kept.
        let twin = main_side(CameraParams {
            pan_deg: c.pan_deg - 180.0,
            position_m: [10.0, -60.0, -18.0],
            ..c
        });
        let (a, b) = (View::new(twin), View::new(c));
        for q in [[3.0, 4.0], [-20.0, 10.0]] {
            let (pa, pb) = (a.project_ground(q).unwrap(), b.project_ground(q).unwrap());
            assert!((pa[0] - pb[0]).abs() < 1e-6 && (pa[1] - pb[1]).abs() < 1e-6);
        }
        assert!((back.pan_deg - c.pan_deg).abs() < 1e-6, "{back:?}");
        assert!((back.tilt_deg - c.tilt_deg).abs() < 1e-6);
        assert!((back.roll_deg - c.roll_deg).abs() < 1e-6);
        assert!((back.focal_px - c.focal_px).abs() < 1e-6);
        for k in 0..3 {
            assert!((back.position_m[k] - c.position_m[k]).abs() < 1e-6);
        }
        // The mirror image (y -> -y on the pitch) is no camera above the pitch.
        let mirror =
            h.pitch_to_image_matrix() * Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(camera_from_homography(&mirror, [960.0, 540.0], [960.0, 700.0], 0.01).is_none());
    }

    #[test]
    fn an_ellipse_fit_recovers_a_projected_circle_and_the_circle_gives_the_camera() {
        let pp = [960.0, 540.0];
        for c in [
            CameraParams::looking_at([3.0, 60.0, -18.0], [0.0, 0.0], 1800.0, pp),
            CameraParams::looking_at([-40.0, 55.0, -12.0], [5.0, 2.0], 1400.0, pp),
        ] {
            let view = View::new(c);
            let circle: Vec<[f64; 2]> = PitchClass::CircleCentral
                .sample(0.5)
                .into_iter()
                .filter_map(|q| view.project_ground([q.x_m, q.y_m]))
                .collect();
            let e = fit_ellipse(&circle).expect("an ellipse");
            assert!(circle.iter().all(|q| conic_distance(&e, *q) < 0.05));
            // The circle in two pieces (the halfway line cuts it), and the halfway line.
            let (a, b) = circle.split_at(circle.len() / 2);
            let halfway: Vec<[f64; 2]> = (-30..=30)
                .filter_map(|y| view.project_ground([0.0, y as f64]))
                .collect();
            let obs = vec![
                Observation {
                    points: a.to_vec(),
                    class: None,
                },
                Observation {
                    points: b.to_vec(),
                    class: None,
                },
                Observation {
                    points: halfway,
                    class: None,
                },
            ];
            let hyps = circle_hypotheses(&obs, 1920.0, 1080.0, &HypothesisParams::default());
            let want = main_side(c);
            let near = |h: &CameraParams| {
                let (va, vb) = (View::new(*h), View::new(want));
                [[0.0, 0.0], [9.15, 0.0], [-9.15, 5.0], [20.0, 20.0]]
                    .iter()
                    .all(|q| match (va.project_ground(*q), vb.project_ground(*q)) {
                        (Some(p), Some(r)) => (p[0] - r[0]).hypot(p[1] - r[1]) < 2.0,
                        _ => false,
                    })
            };
            assert!(hyps.iter().any(|h| near(&h.camera)), "{c:?}: {hyps:?}");
        }
    }

    /// Cameras the main-stand search does not know: behind the left goal, low near a corner,
    /// and on the far side; the true camera is among the hypotheses.
    #[test]
    fn hypotheses_include_cameras_from_any_side() {
        let pp = [960.0, 540.0];
        let cams = [
            // Behind the left goal, high, looking along +x.
            CameraParams::looking_at([-75.0, 0.0, -20.0], [-38.0, 0.0], 1300.0, pp),
            // Low near the bottom-left corner flag.
            CameraParams::looking_at([-60.0, 42.0, -6.0], [-40.0, 8.0], 1100.0, pp),
            // Far side, looking at the left penalty area.
            CameraParams::looking_at([5.0, -60.0, -15.0], [-40.0, 0.0], 1600.0, pp),
        ];
        for c in cams {
            let obs = observe(&c, 1920.0, 1080.0);
            let hyps = line_hypotheses(&obs, 1920.0, 1080.0, &HypothesisParams::default());
            let want = main_side(c);
            assert!(
                hyps.iter().any(|h| close(&h.camera, &want)),
                "{c:?}: {} hypotheses",
                hyps.len()
            );
        }
    }
}
