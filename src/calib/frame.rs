//! Calibration of single frames and of clips (DESIGN.md section 1, steps 3 and 5).
//!
//! Per frame: marking groups from [`crate::field::analyse_frame`] are classified and a camera
//! fitted ([`fit_camera`], or [`refine_camera`] from the previous frame's camera), then refined
//! over the marking points themselves (each point snaps to its nearest class), then checked: a
//! frame with too few classes, too few points on the model, an implausible camera, or a camera
//! from the full search that explains too few marking groups is rejected rather than guessed.
//!
//! Per clip: the camera position is fixed once (median over the well-calibrated frames), every
//! frame is re-fitted with only pan, tilt, roll, focal length and k1 free, the parameters are
//! smoothed over time (local linear fit over a short window), and rejected frames between good
//! neighbours get an interpolated camera. A frame that still has none says why.

use image::RgbImage;

use super::fit::{
    field_samples, fit_camera_supported, refine_camera, FieldSample, Fit, FitParams, FreeParams,
    Model, Observation,
};
use super::view::{CameraParams, View};
use crate::field::{analyse_frame, FieldParams, FrameMarkings, GrassModel, MarkingKind};

/// When a frame's calibration is accepted.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidityParams {
    /// Fewest distinct classes explained, an arc counting twice. Default 3.
    pub min_classes: usize,
    /// Fewest marking groups given a class when the camera comes from the full search (no
    /// nearby camera to start from, or tracking from it was refused). Default 4.
    pub min_search_groups: usize,
    /// Fewest marking points within twice the fit's Huber threshold (6 px at 960 wide) of their
    /// class. Default 40.
    pub min_inliers: usize,
    /// Smallest share of marking points on the model. Default 0.55.
    pub min_inlier_fraction: f64,
    /// Largest RMS of the inliers, px at 960 wide. Default 1.6.
    pub max_rms_px: f64,
    /// Looser RMS limits for frames with more evidence: blurred or upscaled real lines fit
    /// less tightly. Default: 2.0 px with 6 classes and 75% of the points explained, 2.5 px
    /// with 8 classes and 80% (on the DFL tuning matches the frames that passed these were all
    /// within 1.5 m, while the wrong cameras refused for their RMS explain at most 5 classes or
    /// 60% of the points; `broadcast/ucl_2009.png` and `messi_sample.png`, upscaled with
    /// doubled lines, fit at 2.0-2.3 px with 10 classes and are right by eye).
    pub relaxed_rms: Vec<RmsTier>,
    /// Camera height range above the ground (m), default 4 to 80, and largest distance of the
    /// camera from the centre spot (m), default 160.
    pub height_range_m: (f64, f64),
    pub max_distance_m: f64,
    /// Horizontal field of view range, degrees. Default 3 to 120.
    pub fov_range_deg: (f64, f64),
    /// Largest |k1| (second-order radial distortion): broadcast lenses stay well below it, a
    /// fit that needs more bends the model to fit the wrong markings. Default 0.35.
    pub max_abs_k1: f64,
}

impl Default for ValidityParams {
    fn default() -> Self {
        ValidityParams {
            min_classes: 3,
            min_search_groups: 4,
            min_inliers: 40,
            min_inlier_fraction: 0.55,
            max_rms_px: 1.6,
            relaxed_rms: vec![
                RmsTier {
                    max_rms_px: 2.0,
                    min_classes: 6,
                    min_inlier_fraction: 0.75,
                },
                RmsTier {
                    max_rms_px: 2.5,
                    min_classes: 8,
                    min_inlier_fraction: 0.8,
                },
            ],
            height_range_m: (4.0, 80.0),
            max_distance_m: 160.0,
            fov_range_deg: (3.0, 120.0),
            max_abs_k1: 0.35,
        }
    }
}

/// A looser RMS limit for a frame whose fit explains at least this many classes and this share
/// of the marking points.
#[derive(Debug, Clone, PartialEq)]
pub struct RmsTier {
    /// px at 960 wide.
    pub max_rms_px: f64,
    pub min_classes: usize,
    pub min_inlier_fraction: f64,
}

/// Every setting of the calibration stage.
#[derive(Debug, Clone)]
pub struct CalibParams {
    pub field: FieldParams,
    /// Default: [`FitParams::default`] with a coarser search grid (`angle_step_fov` 0.15):
    /// inside a clip most frames are tracked, and the search runs only to start or recover;
    /// k1 bounded by [`ValidityParams::max_abs_k1`]; and no penalty for classes in view
    /// without an observation (`unobserved_penalty` 0; `gsr eval-calib --dfl-keypoints`, 277
    /// real DFL frames: 0.35 gave 186 of 188 tuning frames and 78 of the 89 of the other
    /// matches within 1.5 m, 0 with [`ValidityParams::min_search_groups`] 4 gives 187 and 81,
    /// with no more wrong cameras accepted).
    pub fit: FitParams,
    pub validity: ValidityParams,
    pub clip: ClipParams,
    /// Residual truncation of the last refinement over single marking points, px at 960 wide:
    /// a board edge or a line of the surround next to a touchline stops pulling the camera
    /// beyond it. Default 12.
    pub point_cap_px: f64,
    /// The display-aspect test of frames stored squashed.
    pub aspect: super::aspect::AspectParams,
}

impl Default for CalibParams {
    fn default() -> Self {
        CalibParams {
            field: FieldParams::default(),
            fit: FitParams {
                angle_step_fov: 0.15,
                // A frame's lens is a broadcast lens: a fit that needs more distortion bends
                // the model onto wrong markings (the same bound refuses such frames).
                max_abs_k1: ValidityParams::default().max_abs_k1,
                // Detected markings miss classes that annotations would have (faint, thin,
                // worn lines): a class in view without an observation says little, and the
                // field-mask term keeps telephoto cameras out instead.
                unobserved_penalty: 0.0,
                ..FitParams::default()
            },
            validity: ValidityParams::default(),
            clip: ClipParams::default(),
            point_cap_px: 12.0,
            aspect: super::aspect::AspectParams::default(),
        }
    }
}

/// Per-clip settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipParams {
    /// Half window of the temporal smoothing, frames. Default 4 (9 frames).
    pub smooth_half_window: usize,
    /// Longest run of rejected frames filled by interpolation between good neighbours (or held
    /// from the nearest good frame at a clip's start or end). Default 50 (2 s at 25 fps: the
    /// position is the clip's, only pan, tilt and zoom move).
    pub max_fill_gap: usize,
    /// Marking points used by the per-frame refinement. Default 400.
    pub refine_points: usize,
    /// Points per marking group used by the class fit. Default 12.
    pub group_points: usize,
    /// Columns and rows of the field-mask samples of the full search
    /// ([`FitParams::field_weight`]). Default 32 x 18.
    pub field_grid: (usize, usize),
    /// While no frame can be tracked from, failed camera searches back off exponentially, to
    /// at most one every this many frames (the frames between are recovered by tracking
    /// backwards from the next calibrated frame). Default 10.
    pub search_interval: usize,
    /// Camera positions tried for the clip, taken from well-calibrated frames spread over it.
    /// Default 12.
    pub position_candidates: usize,
    /// Well-calibrated frames each candidate position is judged on. Default 12.
    pub position_judges: usize,
    /// A frame that fits only with a position of its own keeps it when it is within this of
    /// the clip's (m). Default 1.
    pub max_position_offset_m: f64,
}

impl Default for ClipParams {
    fn default() -> Self {
        ClipParams {
            smooth_half_window: 4,
            max_fill_gap: 50,
            refine_points: 400,
            group_points: 12,
            field_grid: (32, 18),
            search_interval: 10,
            position_candidates: 12,
            position_judges: 12,
            max_position_offset_m: 1.0,
        }
    }
}

/// The outcome for one frame.
#[derive(Debug, Clone, PartialEq)]
pub enum FrameStatus {
    /// Calibrated from its own markings.
    Ok,
    /// No own calibration; camera interpolated from neighbours.
    Interpolated,
    Rejected {
        reason: String,
    },
}

/// One frame's calibration.
#[derive(Debug, Clone)]
pub struct FrameCalib {
    pub width: u32,
    pub height: u32,
    pub status: FrameStatus,
    /// The camera for this frame's pixels (None when rejected).
    pub camera: Option<CameraParams>,
    /// For a rejected frame, the best camera that was found and refused (for overlays and
    /// diagnosis only; never used downstream).
    pub refused: Option<CameraParams>,
    /// Fit statistics of the last fit tried (None when nothing was fitted).
    pub rms_px: Option<f64>,
    pub n_classes: usize,
    pub inliers: usize,
    /// Share of the marking points within twice the Huber threshold of their class (0 when
    /// nothing was fitted).
    pub inlier_fraction: f64,
}

impl FrameCalib {
    /// A rejected frame with its reason.
    pub fn rejected(width: u32, height: u32, reason: impl Into<String>) -> Self {
        FrameCalib {
            width,
            height,
            status: FrameStatus::Rejected {
                reason: reason.into(),
            },
            camera: None,
            refused: None,
            rms_px: None,
            n_classes: 0,
            inliers: 0,
            inlier_fraction: 0.0,
        }
    }
}

/// The marking evidence of a frame in solver form.
#[derive(Debug, Clone, Default)]
pub struct FrameEvidence {
    pub width: u32,
    pub height: u32,
    /// One observation per marking group (class unknown), subsampled.
    pub groups: Vec<Observation>,
    /// Marking points, one observation each, subsampled.
    pub points: Vec<Observation>,
    /// The field mask on a regular grid (empty when unknown: the full search then judges
    /// cameras by the markings alone).
    pub field: Vec<FieldSample>,
}

fn every_nth<T: Clone>(v: &[T], n: usize) -> Vec<T> {
    if v.len() <= n || n == 0 {
        return v.to_vec();
    }
    (0..n).map(|i| v[i * v.len() / n].clone()).collect()
}

impl FrameEvidence {
    pub fn from_markings(m: &FrameMarkings, p: &ClipParams) -> Self {
        let groups = m
            .groups
            .iter()
            .map(|g| {
                let pts: Vec<[f64; 2]> = g.points.iter().map(|q| [q.x_px, q.y_px]).collect();
                // Keep both ends of straight groups.
                let mut s = every_nth(&pts, p.group_points);
                if let (MarkingKind::Straight { .. }, Some(last)) = (&g.kind, pts.last()) {
                    if s.last() != Some(last) {
                        s.push(*last);
                    }
                }
                Observation {
                    points: s,
                    class: None,
                }
            })
            .collect();
        let points = every_nth(&m.marking_points, p.refine_points)
            .into_iter()
            .map(|q| Observation {
                points: vec![[q.x_px, q.y_px]],
                class: None,
            })
            .collect();
        let polygon: Vec<[f64; 2]> = m.field_polygon.iter().map(|q| [q.x_px, q.y_px]).collect();
        FrameEvidence {
            width: m.width,
            height: m.height,
            groups,
            points,
            field: field_samples(&polygon, m.width, m.height, p.field_grid.0, p.field_grid.1),
        }
    }

    pub fn of_image(img: &RgbImage, grass: &GrassModel, p: &CalibParams) -> Self {
        Self::from_markings(&analyse_frame(img, grass, &p.field), &p.clip)
    }
}

/// Checks a fit; `Err(reason)` when the frame must be rejected.
fn check(fit: &Fit, width: u32, v: &ValidityParams, searched: bool) -> Result<(), String> {
    let scale = width as f64 / 960.0;
    let c = &fit.params;
    let height_m = -c.position_m[2];
    let dist = (c.position_m[0].powi(2) + c.position_m[1].powi(2)).sqrt();
    if !c.is_finite() {
        return Err("camera is not finite".into());
    }
    if height_m < v.height_range_m.0 || height_m > v.height_range_m.1 || dist > v.max_distance_m {
        return Err(format!(
            "implausible camera position ({:.1}, {:.1}, {:.1}) m",
            c.position_m[0], c.position_m[1], c.position_m[2]
        ));
    }
    let fov_deg = 2.0 * (width as f64 / 2.0 / c.focal_px).atan().to_degrees();
    if !(v.fov_range_deg.0..=v.fov_range_deg.1).contains(&fov_deg) {
        return Err(format!("implausible field of view ({fov_deg:.2} degrees)"));
    }
    if c.k1.abs() > v.max_abs_k1 {
        return Err(format!("implausible lens distortion (k1 {:.2})", c.k1));
    }
    // A visible arc constrains the camera like two lines.
    let arcs = fit
        .classes
        .iter()
        .flatten()
        .filter(|c| c.is_arc())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    if fit.n_classes + arcs < v.min_classes {
        return Err(format!("only {} pitch classes identified", fit.n_classes));
    }
    let groups = fit.classes.iter().flatten().count();
    if searched && groups < v.min_search_groups {
        return Err(format!(
            "only {groups} marking groups on the pitch model (a camera found from nothing needs {})",
            v.min_search_groups
        ));
    }
    let relaxed = v.relaxed_rms.iter().any(|t| {
        fit.rms_px <= t.max_rms_px * scale
            && fit.n_classes >= t.min_classes
            && fit.inlier_fraction >= t.min_inlier_fraction
    });
    if fit.rms_px > v.max_rms_px * scale && !relaxed {
        return Err(format!(
            "markings do not fit the pitch model (rms {:.2} px)",
            fit.rms_px / scale
        ));
    }
    Ok(())
}

/// Refines a group-level fit over the marking points and checks it.
fn finish_frame(
    model: &Model,
    ev: &FrameEvidence,
    fit: Fit,
    free: FreeParams,
    searched: bool,
    p: &CalibParams,
) -> FrameCalib {
    let mut fp = p.fit.clone();
    fp.distinct_classes = false;
    // Single marking points say nothing about unobserved classes.
    fp.unobserved_penalty = 0.0;
    fp.refine_cap_px = p.point_cap_px;
    // A camera the search found from nothing is refined to the solver's own stopping rule
    // (stopping early refused one more of the 224 `dfl/boxes` frames); a tracked or re-aimed
    // one (the per-clip refits) is near its optimum from the start.
    if searched {
        fp.track_rel_tol = super::lm::LmParams::default().rel_tol;
    }
    let refined = if ev.points.len() >= 8 {
        refine_camera(
            model, &ev.points, ev.width, ev.height, fit.params, free, &fp,
        )
    } else {
        None
    };
    let (params, rms, inl_frac, n_pts) = match &refined {
        Some(r) => (r.params, r.rms_px, r.inlier_fraction, ev.points.len()),
        None => (fit.params, fit.rms_px, fit.inlier_fraction, 0),
    };
    let inliers = (inl_frac * n_pts as f64).round() as usize;
    let mut calib = FrameCalib {
        width: ev.width,
        height: ev.height,
        status: FrameStatus::Ok,
        camera: Some(params),
        refused: None,
        rms_px: Some(rms),
        n_classes: fit.n_classes,
        inliers,
        inlier_fraction: inl_frac,
    };
    let checked = Fit {
        params,
        rms_px: rms,
        inlier_fraction: inl_frac,
        ..fit
    };
    let mut verdict = check(&checked, ev.width, &p.validity, searched);
    if verdict.is_ok()
        && (inliers < p.validity.min_inliers || inl_frac < p.validity.min_inlier_fraction)
    {
        verdict = Err(format!(
            "too few marking points on the model ({inliers}, {:.0}%)",
            100.0 * inl_frac
        ));
    }
    if let Err(reason) = verdict {
        calib.status = FrameStatus::Rejected { reason };
        calib.refused = calib.camera.take();
    }
    calib
}

/// Calibrates one frame from its evidence: from `start` (a nearby camera) when given and it
/// fits, else (when `search`) by the full search.
pub fn calibrate_evidence(
    model: &Model,
    ev: &FrameEvidence,
    start: Option<CameraParams>,
    free: FreeParams,
    search: bool,
    p: &CalibParams,
) -> FrameCalib {
    if ev.groups.is_empty() {
        return FrameCalib::rejected(ev.width, ev.height, "no pitch markings found");
    }
    let mut tracked = None;
    if let Some(s) = start {
        if let Some(fit) = refine_camera(model, &ev.groups, ev.width, ev.height, s, free, &p.fit) {
            let c = finish_frame(model, ev, fit, free, false, p);
            if c.status == FrameStatus::Ok {
                return c;
            }
            tracked = Some(c);
        }
    }
    if !search {
        return tracked.unwrap_or_else(|| {
            FrameCalib::rejected(ev.width, ev.height, "no camera to track from")
        });
    }
    let support: Vec<[f64; 2]> = ev
        .points
        .iter()
        .flat_map(|o| o.points.iter().copied())
        .collect();
    match fit_camera_supported(
        model, &ev.groups, &support, &ev.field, ev.width, ev.height, &p.fit,
    ) {
        Some(fit) => finish_frame(
            model,
            ev,
            fit,
            FreeParams {
                position: free.position,
                k1: free.k1,
            },
            true,
            p,
        ),
        None => FrameCalib::rejected(ev.width, ev.height, "no camera fits the markings"),
    }
}

/// Calibrates a single image (grass model fitted on it).
pub fn calibrate_image(img: &RgbImage, p: &CalibParams) -> FrameCalib {
    let grass = match GrassModel::fit(&[img], &Default::default()) {
        Ok(g) => g,
        Err(e) => return FrameCalib::rejected(img.width(), img.height(), e.to_string()),
    };
    let ev = FrameEvidence::of_image(img, &grass, p);
    calibrate_evidence(
        &Model::new(),
        &ev,
        None,
        FreeParams {
            position: true,
            k1: true,
        },
        true,
        p,
    )
}

/// Median of a slice (NaN-free input).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Per-clip calibration from every frame's evidence (in frame order). Frames are tracked in
/// two halves in parallel (each half starts with a full search and follows the previous frame).
pub fn calibrate_clip(evidence: &[FrameEvidence], p: &CalibParams) -> Vec<FrameCalib> {
    let model = Model::new();
    let free_all = FreeParams {
        position: true,
        k1: true,
    };
    // Pass 1: free position, tracked forwards (a full search when there is nothing to track
    // from, at most every `search_interval` frames), then backwards into the frames before
    // each recovery.
    let track = |frames: &[FrameEvidence]| -> Vec<FrameCalib> {
        let mut out: Vec<FrameCalib> = Vec::with_capacity(frames.len());
        let mut prev: Option<CameraParams> = None;
        // Back-off: after k failed searches in a row, the next one waits 2^(k-1) - 1 frames
        // (at most `search_interval`), so an isolated failure is retried at once and a long
        // stretch without markings costs few searches.
        let mut failed_in_row = 0u32;
        let mut next_search = 0usize;
        for (i, ev) in frames.iter().enumerate() {
            let search = i >= next_search;
            let mut c = calibrate_evidence(&model, ev, prev, free_all, search, p);
            if search {
                if c.status == FrameStatus::Ok {
                    failed_in_row = 0;
                } else {
                    failed_in_row += 1;
                    let wait =
                        ((1usize << (failed_in_row - 1).min(16)) - 1).min(p.clip.search_interval);
                    next_search = i + 1 + wait;
                }
            } else if c.camera.is_none() {
                c = FrameCalib::rejected(
                    ev.width,
                    ev.height,
                    format!("not tracked and not searched: the camera search failed on {failed_in_row} frames in a row before it (frames of one clip are assumed continuous; use --independent for unrelated images)"),
                );
            }
            prev = c.camera;
            out.push(c);
        }
        for i in (0..frames.len().saturating_sub(1)).rev() {
            if out[i].camera.is_none() {
                if let Some(next) = out[i + 1].camera {
                    let c = calibrate_evidence(&model, &frames[i], Some(next), free_all, false, p);
                    if c.camera.is_some() {
                        out[i] = c;
                    }
                }
            }
        }
        out
    };
    let mid = evidence.len() / 2;
    let (a, b) = rayon::join(|| track(&evidence[..mid]), || track(&evidence[mid..]));
    let mut first: Vec<FrameCalib> = a.into_iter().chain(b).collect();
    let good: Vec<[f64; 3]> = first
        .iter()
        .filter(|c| c.status == FrameStatus::Ok && c.n_classes > p.validity.min_classes)
        .filter_map(|c| c.camera.map(|k| k.position_m))
        .collect();
    if good.len() < 3 {
        // Too little evidence for a clip position: keep the per-frame cameras.
        fill_and_smooth(&mut first, p);
        return first;
    }
    let fixed = FreeParams {
        position: false,
        k1: true,
    };
    let position = clip_position(&model, evidence, &first, fixed, p)
        .unwrap_or_else(|| [0, 1, 2].map(|i| median(good.iter().map(|g| g[i]).collect())));
    // Pass 2: position fixed, every frame re-fitted from its own (or its neighbour's) camera.
    let refit = |range: std::ops::Range<usize>| -> Vec<FrameCalib> {
        let mut out = Vec::with_capacity(range.len());
        let mut prev: Option<CameraParams> = None;
        for i in range {
            let start = first[i].camera.or(prev).map(|c| re_aimed(&c, position));
            let mut c = match start {
                Some(s) => calibrate_evidence(&model, &evidence[i], Some(s), fixed, false, p),
                None => first[i].clone(),
            };
            // A frame that only the free-position pass could fit keeps that camera when it is
            // near the clip's position (it is then smoothed and interpolated apart from the
            // clip's); one far from it is a depth-zoom confusion, refused and filled.
            if c.camera.is_none() {
                if let Some(own) = first[i].camera {
                    let off = (0..3)
                        .map(|k| (own.position_m[k] - position[k]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    if off <= p.clip.max_position_offset_m {
                        c = first[i].clone();
                    }
                }
            }
            if c.camera.is_some() {
                prev = c.camera;
            }
            out.push(c);
        }
        out
    };
    let n = evidence.len();
    let (a, b) = rayon::join(|| refit(0..mid), || refit(mid..n));
    let mut second: Vec<FrameCalib> = a.into_iter().chain(b).collect();
    fill_and_smooth(&mut second, p);
    second
}

/// The same view seen from `position`: aimed at the ground point at the image centre, the
/// focal length scaled by the distance ratio (equal to first order about that point).
fn re_aimed(c: &CameraParams, position: [f64; 3]) -> CameraParams {
    let moved = CameraParams {
        position_m: position,
        ..*c
    };
    let Some(g) = View::new(*c).pixel_to_ground(c.principal_point) else {
        return moved;
    };
    let dist = |q: [f64; 3]| ((q[0] - g[0]).powi(2) + (q[1] - g[1]).powi(2) + q[2].powi(2)).sqrt();
    let (d_old, d_new) = (dist(c.position_m), dist(position));
    if d_old <= 0.0 || d_new <= 0.0 {
        return moved;
    }
    let (pan_deg, tilt_deg) = crate::geom::look_at_angles(position, g);
    CameraParams {
        pan_deg,
        tilt_deg,
        focal_px: c.focal_px * d_new / d_old,
        ..moved
    }
}

/// The clip's camera position: of the positions of well-calibrated frames (and their median),
/// the one under which most of a spread sample of those frames fit with only pan, tilt, roll,
/// focal length and k1 free. A tight view leaves depth and focal length nearly
/// interchangeable, so single frames scatter along the viewing ray; frames with other views
/// tell them apart. `None` with fewer than three well-calibrated frames.
fn clip_position(
    model: &Model,
    evidence: &[FrameEvidence],
    first: &[FrameCalib],
    fixed: FreeParams,
    p: &CalibParams,
) -> Option<[f64; 3]> {
    use rayon::prelude::*;
    let good: Vec<usize> = (0..first.len())
        .filter(|&i| {
            first[i].status == FrameStatus::Ok
                && first[i].n_classes > p.validity.min_classes
                && first[i].camera.is_some()
        })
        .collect();
    if good.len() < 3 {
        return None;
    }
    // At least one, spread over the clip, both ends included.
    let spread = |k: usize| super::fit::subsample(&good, k.max(1));
    let cam = |i: usize| first[i].camera.expect("good frames have cameras");
    let mut cands: Vec<[f64; 3]> = spread(p.clip.position_candidates)
        .into_iter()
        .map(|i| cam(i).position_m)
        .collect();
    cands.push([0, 1, 2].map(|k| median(good.iter().map(|&i| cam(i).position_m[k]).collect())));
    let judges = spread(p.clip.position_judges);
    let costs: Vec<f64> = cands
        .par_iter()
        .map(|pos| {
            judges
                .iter()
                .map(|&i| {
                    let start = re_aimed(&cam(i), *pos);
                    let c = calibrate_evidence(model, &evidence[i], Some(start), fixed, false, p);
                    if c.status == FrameStatus::Ok {
                        1.0 - c.inlier_fraction
                    } else {
                        1.0
                    }
                })
                .sum()
        })
        .collect();
    let best = (0..cands.len()).min_by(|&a, &b| costs[a].total_cmp(&costs[b]))?;
    Some(cands[best])
}

fn param_vec(c: &CameraParams) -> [f64; 5] {
    [c.pan_deg, c.tilt_deg, c.roll_deg, c.focal_px.ln(), c.k1]
}

fn with_vec(c: &CameraParams, v: [f64; 5]) -> CameraParams {
    CameraParams {
        pan_deg: v[0],
        tilt_deg: v[1],
        roll_deg: v[2],
        focal_px: v[3].exp(),
        k1: v[4],
        ..*c
    }
}

/// Temporal smoothing (local linear fit over the good frames of a short window) and
/// interpolation of short runs of rejected frames between good ones.
fn fill_and_smooth(frames: &mut [FrameCalib], p: &CalibParams) {
    let n = frames.len();
    let good: Vec<usize> = (0..n)
        .filter(|&i| frames[i].status == FrameStatus::Ok)
        .collect();
    let cams: Vec<Option<CameraParams>> = frames.iter().map(|f| f.camera).collect();
    let h = p.clip.smooth_half_window;
    if h > 0 {
        for &i in &good {
            let lo = i.saturating_sub(h);
            let hi = (i + h).min(n - 1);
            // Only frames with the same camera position share a trajectory.
            let here = cams[i].expect("good frames have cameras").position_m;
            let pts: Vec<(f64, [f64; 5])> = (lo..=hi)
                .filter(|&j| frames[j].status == FrameStatus::Ok)
                .filter_map(|j| {
                    cams[j]
                        .filter(|c| c.position_m == here)
                        .map(|c| (j as f64 - i as f64, param_vec(&c)))
                })
                .collect();
            if pts.len() < 3 {
                continue;
            }
            // Least-squares line through (t, v) per parameter, evaluated at t = 0.
            let m = pts.len() as f64;
            let st: f64 = pts.iter().map(|p| p.0).sum();
            let stt: f64 = pts.iter().map(|p| p.0 * p.0).sum();
            let det = m * stt - st * st;
            if det.abs() < 1e-9 {
                continue;
            }
            let base = cams[i].expect("good frames have cameras");
            let mut v = [0.0; 5];
            for (k, vk) in v.iter_mut().enumerate() {
                let sv: f64 = pts.iter().map(|p| p.1[k]).sum();
                let stv: f64 = pts.iter().map(|p| p.0 * p.1[k]).sum();
                *vk = (stt * sv - st * stv) / det;
            }
            frames[i].camera = Some(with_vec(&base, v));
        }
    }
    // The runs before the first and after the last good frame hold their camera (a camera
    // that stops being calibrated at a clip's edge is most likely still there).
    if let (Some(&a), Some(&b)) = (good.first(), good.last()) {
        let edges = (0..a)
            .filter(|_| a <= p.clip.max_fill_gap)
            .map(|i| (i, a))
            .chain(
                (b + 1..n)
                    .filter(|_| n - 1 - b <= p.clip.max_fill_gap)
                    .map(|i| (i, b)),
            )
            .collect::<Vec<_>>();
        for (i, src) in edges {
            frames[i].camera = frames[src].camera;
            frames[i].status = FrameStatus::Interpolated;
            frames[i].rms_px = None;
            frames[i].refused = None;
        }
    }
    // Interpolation across gaps.
    for w in good.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b - a <= 1 || b - a - 1 > p.clip.max_fill_gap {
            continue;
        }
        let (ca, cb) = (
            frames[a].camera.expect("good"),
            frames[b].camera.expect("good"),
        );
        // Ends at one position, or at two within twice `ClipParams::max_position_offset_m`
        // (a frame that kept its own camera near the clip's position; or, in a clip with too
        // few good frames for a clip position, two per-frame fits): the position is
        // interpolated too.
        let apart_m = (0..3)
            .map(|k| (ca.position_m[k] - cb.position_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if ca.position_m != cb.position_m && apart_m > 2.0 * p.clip.max_position_offset_m.max(0.0) {
            continue;
        }
        let (va, vb) = (param_vec(&ca), param_vec(&cb));
        for (i, f) in frames.iter_mut().enumerate().take(b).skip(a + 1) {
            let t = (i - a) as f64 / (b - a) as f64;
            let v: [f64; 5] = std::array::from_fn(|k| va[k] + t * (vb[k] - va[k]));
            let position_m: [f64; 3] = std::array::from_fn(|k| {
                ca.position_m[k] + t * (cb.position_m[k] - ca.position_m[k])
            });
            f.camera = Some(with_vec(&CameraParams { position_m, ..ca }, v));
            f.status = FrameStatus::Interpolated;
            // The fit figures were those of the refused camera.
            f.rms_px = None;
            f.refused = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn good(camera: CameraParams) -> FrameCalib {
        FrameCalib {
            width: 960,
            height: 540,
            status: FrameStatus::Ok,
            camera: Some(camera),
            refused: None,
            rms_px: Some(0.5),
            n_classes: 5,
            inliers: 300,
            inlier_fraction: 0.9,
        }
    }

    /// Two calibrated frames with three refused between them, the second camera `offset_m`
    /// metres beside the first and panned 4 degrees further.
    fn gap(offset_m: f64) -> Vec<FrameCalib> {
        let a = CameraParams::looking_at([0.0, 57.0, -17.0], [10.0, 0.0], 1000.0, [480.0, 270.0]);
        let b = CameraParams {
            pan_deg: a.pan_deg + 4.0,
            position_m: [offset_m, 57.0, -17.0],
            ..a
        };
        let mut frames = vec![good(a)];
        frames.extend((0..3).map(|_| FrameCalib::rejected(960, 540, "no pitch markings found")));
        frames.push(good(b));
        frames
    }

    /// The evidence a camera sees of `classes` in a 960 x 540 frame: one group per class.
    fn evidence_of(c: &CameraParams, classes: &[crate::pitch::PitchClass]) -> FrameEvidence {
        let view = View::new(*c);
        let mut ev = FrameEvidence {
            width: 960,
            height: 540,
            ..Default::default()
        };
        for class in classes {
            let pts: Vec<[f64; 2]> = class
                .sample(0.5)
                .into_iter()
                .filter_map(|q| view.project_ground([q.x_m, q.y_m]))
                .filter(|q| q[0] >= 0.0 && q[1] >= 0.0 && q[0] < 960.0 && q[1] < 540.0)
                .collect();
            assert!(pts.len() >= 10, "{class:?} in view");
            ev.points.extend(pts.iter().map(|q| Observation {
                points: vec![*q],
                class: None,
            }));
            ev.groups.push(Observation {
                points: pts,
                class: None,
            });
        }
        ev
    }

    #[test]
    fn a_camera_found_from_nothing_needs_enough_marking_groups() {
        use crate::pitch::PitchClass::*;
        let truth =
            CameraParams::looking_at([0.0, 57.0, -17.0], [-8.0, 6.0], 700.0, [480.0, 270.0]);
        let p = CalibParams::default();
        let free = FreeParams {
            position: true,
            k1: false,
        };
        let model = Model::new();
        // The halfway line and the centre circle: three classes (an arc counts twice) from two
        // groups. Tracked from a nearby camera that is enough; searched from nothing it is not.
        let few = evidence_of(&truth, &[MiddleLine, CircleCentral]);
        let near = CameraParams {
            pan_deg: truth.pan_deg + 0.3,
            ..truth
        };
        let tracked = calibrate_evidence(&model, &few, Some(near), free, false, &p);
        assert_eq!(tracked.status, FrameStatus::Ok, "{tracked:?}");
        let searched = calibrate_evidence(&model, &few, None, free, true, &p);
        match &searched.status {
            FrameStatus::Rejected { reason } => {
                assert!(reason.contains("marking groups"), "{reason}")
            }
            s => panic!("a search on two groups was accepted: {s:?}"),
        }
        assert!(searched.camera.is_none() && searched.refused.is_some());
        // Four groups: the search is trusted.
        let three = evidence_of(&truth, &[MiddleLine, CircleCentral, SideLineTop]);
        let searched = calibrate_evidence(&model, &three, None, free, true, &p);
        match &searched.status {
            FrameStatus::Rejected { reason } => {
                assert!(reason.contains("marking groups"), "{reason}")
            }
            s => panic!("a search on three groups was accepted: {s:?}"),
        }
        let more = evidence_of(
            &truth,
            &[MiddleLine, CircleCentral, SideLineTop, SideLineBottom],
        );
        let found = calibrate_evidence(&model, &more, None, free, true, &p);
        assert_eq!(found.status, FrameStatus::Ok, "{found:?}");
    }

    #[test]
    fn gaps_are_filled_between_cameras_at_nearby_positions() {
        let p = CalibParams::default();
        for offset in [0.0, 1.5] {
            let mut frames = gap(offset);
            fill_and_smooth(&mut frames, &p);
            let mid = frames[2].camera.expect("the middle of the gap is filled");
            assert_eq!(frames[2].status, FrameStatus::Interpolated);
            assert!((mid.pan_deg - (frames[0].camera.unwrap().pan_deg + 2.0)).abs() < 1e-9);
            assert!((mid.position_m[0] - offset / 2.0).abs() < 1e-9, "{mid:?}");
        }
        // Cameras far apart are two positions: nothing is made up between them.
        let mut frames = gap(2.5 * p.clip.max_position_offset_m);
        fill_and_smooth(&mut frames, &p);
        assert!(frames[1..4].iter().all(|f| f.camera.is_none()));
    }
}
