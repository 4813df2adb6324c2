//! The display aspect of frames stored squashed (a 16:9 broadcast frame resized to 640x640 or
//! 512x512): the same marking evidence is stretched to each candidate display aspect, and the
//! stretch under which the viewpoint-free camera hypotheses explain the markings best wins
//! (a pinhole camera with square pixels fits only the right one, unless the camera is level:
//! see [`choose_aspect`]). Frames stored in a standard display aspect are taken as
//! square-pixel without a test.

use super::fit::{hypothesis_support, Model, Observation};
use super::frame::{CalibParams, FrameEvidence};

/// Settings of the display-aspect test.
#[derive(Debug, Clone, PartialEq)]
pub struct AspectParams {
    /// Display aspects (width / height) tried, the most common first. Default 16:9 and 4:3.
    pub candidates: Vec<f64>,
    /// A frame whose stored aspect is within this relative distance of a candidate is taken
    /// as stored in that display aspect (square pixels, no test). Default 0.03.
    pub standard_tolerance: f64,
    /// The first candidate gives way to the stored aspect or another candidate only when its
    /// support cost is below this share of the first's. Default 0.6 (on the DFL frames, all
    /// 16:9 squashed to 640x640, the costs of the three stretches are within 15%).
    pub min_improvement: f64,
    /// Hypotheses given a quick refinement per candidate. Default 6.
    pub refined: usize,
    /// Cost given to a frame where nothing fits (so one frame without markings does not
    /// decide a clip). Default 1.
    pub no_fit_cost: f64,
}

impl Default for AspectParams {
    fn default() -> Self {
        AspectParams {
            candidates: vec![16.0 / 9.0, 4.0 / 3.0],
            standard_tolerance: 0.03,
            min_improvement: 0.6,
            refined: 6,
            no_fit_cost: 1.0,
        }
    }
}

/// Whether frames of `width` x `height` need the test (their aspect is no standard one).
pub fn needs_aspect_test(width: u32, height: u32, p: &AspectParams) -> bool {
    if width == 0 || height == 0 {
        return false;
    }
    let a = width as f64 / height as f64;
    !p.candidates
        .iter()
        .any(|c| (a / c - 1.0).abs() <= p.standard_tolerance)
}

/// Support costs of one frame's evidence (stored pixels): first as stored, then for each
/// candidate of [`AspectParams::candidates`]. Lower is better.
pub fn aspect_costs(ev: &FrameEvidence, p: &CalibParams) -> Vec<f64> {
    let model = Model::new();
    // The marking pixels' fit alone (no penalty for classes in view without an observation:
    // a stretch changes what is in view, not how well the markings fit). The frames' coarse
    // score has none either (`CalibParams`), so the hypotheses are ranked without it too
    // (since 3579699; the real report's detected aspects were the same before and after).
    let fit = super::fit::FitParams {
        support_unobserved_weight: 0.0,
        ..p.fit.clone()
    };
    let (w, h) = (ev.width as f64, ev.height as f64);
    let stored = w / h;
    let cost = |sx: f64, sy: f64| {
        let scale = |o: &Observation| Observation {
            points: o.points.iter().map(|q| [q[0] * sx, q[1] * sy]).collect(),
            class: o.class,
        };
        let groups: Vec<Observation> = ev.groups.iter().map(scale).collect();
        let support: Vec<[f64; 2]> = ev
            .points
            .iter()
            .flat_map(|o| o.points.iter().map(|q| [q[0] * sx, q[1] * sy]))
            .collect();
        let c = hypothesis_support(
            &model,
            &groups,
            &support,
            w * sx,
            h * sy,
            &fit,
            p.aspect.refined,
        );
        if c.is_finite() {
            c
        } else {
            p.aspect.no_fit_cost
        }
    };
    let mut out = vec![cost(1.0, 1.0)];
    for &c in &p.aspect.candidates {
        // Enlarge the short side, as the frames are resampled for calibration.
        let (sx, sy) = if c > stored {
            (c / stored, 1.0)
        } else {
            (1.0, stored / c)
        };
        out.push(cost(sx, sy));
    }
    out
}

/// The display aspect to resample to, from the summed [`aspect_costs`] of one or more frames
/// (`None`: keep the stored pixels). The first candidate (the common broadcast aspect 16:9) is
/// taken unless the stored pixels or another candidate explain the markings clearly better
/// (cost below [`AspectParams::min_improvement`] of its). A level camera (no roll) sees the
/// pitch plane alike under every horizontal stretch (the stretch trades against tilt, focal
/// length and height, and the ground homography hardly changes), so on most broadcast frames
/// the costs differ by noise only: frames in a non-standard stored aspect are squashed far
/// more often than they are square-pixel crops, and a rolled camera, which shows the stretch,
/// decides otherwise.
pub fn choose_aspect(costs: &[f64], p: &AspectParams) -> Option<f64> {
    let preferred = *costs.get(1)?;
    let (best, cost) = costs
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != 1)
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    if *cost < p.min_improvement * preferred {
        return if best == 0 {
            None
        } else {
            p.candidates.get(best - 1).copied()
        };
    }
    p.candidates.first().copied()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::view::{CameraParams, View};
    use crate::pitch::PitchClass;

    #[test]
    fn standard_frames_are_not_tested() {
        let p = AspectParams::default();
        assert!(!needs_aspect_test(1920, 1080, &p));
        assert!(!needs_aspect_test(1280, 720, &p));
        assert!(!needs_aspect_test(640, 480, &p));
        assert!(needs_aspect_test(640, 640, &p));
        assert!(needs_aspect_test(512, 512, &p));
        assert!(needs_aspect_test(720, 576, &p));
    }

    /// The markings a camera sees in a `w0` x 1080 frame, scaled by (sx, sy) into a w x h one.
    fn evidence(view: &View, w0: f64, sx: f64, sy: f64, w: u32, h: u32) -> FrameEvidence {
        let mut groups = Vec::new();
        let mut points = Vec::new();
        for class in PitchClass::ALL.iter().filter(|c| !c.is_goal()) {
            let pts: Vec<[f64; 2]> = class
                .sample(1.0)
                .into_iter()
                .filter_map(|q| view.project_ground([q.x_m, q.y_m]))
                .filter(|p| p[0] >= 0.0 && p[1] >= 0.0 && p[0] < w0 && p[1] < 1080.0)
                .map(|p| [p[0] * sx, p[1] * sy])
                .collect();
            if pts.len() >= 3 {
                points.extend(pts.iter().map(|q| Observation {
                    points: vec![*q],
                    class: None,
                }));
                groups.push(Observation {
                    points: pts,
                    class: None,
                });
            }
        }
        FrameEvidence {
            width: w,
            height: h,
            groups,
            points,
            field: Vec::new(),
        }
    }

    /// A level 16:9 camera squashed into a square frame: every stretch explains it, 16:9 (the
    /// first candidate) is taken. A rolled camera shows the stretch: 4:3 content squashed into
    /// a square is found to be 4:3.
    #[test]
    fn squashed_frames_are_given_their_display_aspect() {
        let p = CalibParams::default();
        let c = CameraParams::looking_at([2.0, 60.0, -18.0], [-30.0, 2.0], 1500.0, [960.0, 540.0]);
        let squashed = evidence(
            &View::new(c),
            1920.0,
            640.0 / 1920.0,
            640.0 / 1080.0,
            640,
            640,
        );
        let costs = aspect_costs(&squashed, &p);
        assert_eq!(
            choose_aspect(&costs, &p.aspect),
            Some(16.0 / 9.0),
            "{costs:?}"
        );
        let mut c43 =
            CameraParams::looking_at([2.0, 60.0, -18.0], [-30.0, 2.0], 1200.0, [720.0, 540.0]);
        c43.roll_deg = 6.0;
        let squashed = evidence(
            &View::new(c43),
            1440.0,
            640.0 / 1440.0,
            640.0 / 1080.0,
            640,
            640,
        );
        let costs = aspect_costs(&squashed, &p);
        assert_eq!(
            choose_aspect(&costs, &p.aspect),
            Some(4.0 / 3.0),
            "{costs:?}"
        );
    }
}
