//! Association costs between predicted tracks and detections (SORT IoU, ByteTrack passes),
//! with the pitch-distance gate and colour distance, and the geometry they share: frame
//! homographies, the local scale of a homography, boxes placed from pitch points.

use std::collections::HashMap;

use crate::geom::{Homography, ImageBox, ImagePoint, PitchPoint};

use super::{FrameDetections, OnlineParams};

/// The usable homography of each frame, by index into the clip and by frame number.
#[derive(Debug, Clone, Default)]
pub struct FrameCameras {
    by_index: Vec<Option<Homography>>,
    index_of_frame: HashMap<u32, usize>,
}

impl FrameCameras {
    /// Checks every frame's matrix ([`Homography::from_row_major`]); unusable ones are `None`.
    pub fn new(frames: &[FrameDetections]) -> Self {
        FrameCameras {
            by_index: frames
                .iter()
                .map(|f| {
                    f.pitch_to_image
                        .and_then(|m| Homography::from_row_major(m).ok())
                })
                .collect(),
            index_of_frame: frames
                .iter()
                .enumerate()
                .map(|(i, f)| (f.frame, i))
                .collect(),
        }
    }

    /// Homography of the frame at clip index `i`.
    pub fn get(&self, i: usize) -> Option<&Homography> {
        self.by_index.get(i).and_then(Option::as_ref)
    }

    /// Whether frame number `frame` is in the clip.
    pub fn contains(&self, frame: u32) -> bool {
        self.index_of_frame.contains_key(&frame)
    }

    /// Clip index of frame number `frame`.
    pub fn index_of(&self, frame: u32) -> Option<usize> {
        self.index_of_frame.get(&frame).copied()
    }

    /// Homography of frame number `frame`, if that frame is in the clip and calibrated.
    pub fn of_frame(&self, frame: u32) -> Option<&Homography> {
        self.index_of_frame.get(&frame).and_then(|&i| self.get(i))
    }
}

/// Local scale of the homography at a pitch point, pixels per metre: the square root of the
/// Jacobian determinant (central differences over 0.5 m). `None` where the point or its
/// neighbours do not project.
pub fn local_scale_px_per_m(h: &Homography, p: [f64; 2]) -> Option<f64> {
    const D: f64 = 0.5;
    let at = |dx: f64, dy: f64| h.pitch_to_image(PitchPoint::new(p[0] + dx, p[1] + dy));
    let (xp, xm, yp, ym) = (at(D, 0.0)?, at(-D, 0.0)?, at(0.0, D)?, at(0.0, -D)?);
    let jx = [
        (xp.x_px - xm.x_px) / (2.0 * D),
        (xp.y_px - xm.y_px) / (2.0 * D),
    ];
    let jy = [
        (yp.x_px - ym.x_px) / (2.0 * D),
        (yp.y_px - ym.y_px) / (2.0 * D),
    ];
    let det = (jx[0] * jy[1] - jx[1] * jy[0]).abs();
    let s = det.sqrt();
    (s.is_finite() && s > 1e-9).then_some(s)
}

/// Image position of a pitch point.
pub fn project(h: &Homography, p: [f64; 2]) -> Option<ImagePoint> {
    h.pitch_to_image(PitchPoint::new(p[0], p[1]))
}

/// The box of size `w_px x h_px` whose bottom-middle is `bottom`.
pub fn box_at_bottom(bottom: ImagePoint, w_px: f64, h_px: f64) -> ImageBox {
    ImageBox::new(bottom.x_px - w_px / 2.0, bottom.y_px - h_px, w_px, h_px)
}

/// Bhattacharyya distance sqrt(1 - sum sqrt(p q)) in [0, 1] of two L1-normalised histograms
/// (as OpenCV's `HISTCMP_BHATTACHARYYA`); `None` when the lengths differ or one is empty.
pub fn appearance_distance(a: &[f32], b: &[f32]) -> Option<f64> {
    if a.len() != b.len() || a.is_empty() {
        return None;
    }
    let (sa, sb): (f64, f64) = (
        a.iter().map(|v| v.max(0.0) as f64).sum(),
        b.iter().map(|v| v.max(0.0) as f64).sum(),
    );
    if sa <= 0.0 || sb <= 0.0 {
        return None;
    }
    let bc: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x.max(0.0) as f64 * y.max(0.0) as f64).sqrt())
        .sum::<f64>()
        / (sa * sb).sqrt();
    Some((1.0 - bc.min(1.0)).max(0.0).sqrt())
}

/// What a track looks like in the current frame, for the costs.
#[derive(Debug, Clone)]
pub struct TrackView<'a> {
    pub predicted_box: ImageBox,
    pub predicted_pitch_m: Option<[f64; 2]>,
    /// Pitch gate for this track, metres (grows with the time since the last match).
    pub pitch_gate_m: f64,
    pub appearance: Option<&'a [f32]>,
}

/// What a detection offers to the costs.
#[derive(Debug, Clone)]
pub struct DetectionView<'a> {
    pub image_box: ImageBox,
    pub pitch_m: Option<[f64; 2]>,
    pub appearance: Option<&'a [f32]>,
}

/// The cost in [0, 1] of pairing a track with a detection, `None` when gated out.
///
/// cost = (w_iou (1 - IoU) + w_pitch d / gate + w_app appearance) / (sum of the weights of
/// the terms present). With pitch positions on both sides, pairs further than the gate are
/// out and IoU may be zero (a lost track predicted on the pitch while the camera moves);
/// without, the pair needs IoU >= `min_iou` (SORT). `use_appearance` is false in ByteTrack's
/// low-score pass, where blurred or occluded boxes make colours unreliable.
pub fn pair_cost(
    t: &TrackView,
    d: &DetectionView,
    p: &OnlineParams,
    use_appearance: bool,
) -> Option<f64> {
    let iou = t.predicted_box.iou(&d.image_box);
    let mut num = p.weight_iou * (1.0 - iou);
    let mut den = p.weight_iou;
    match (t.predicted_pitch_m, d.pitch_m) {
        (Some(a), Some(b)) => {
            let dist = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            if dist > t.pitch_gate_m {
                return None;
            }
            num += p.weight_pitch * dist / t.pitch_gate_m;
            den += p.weight_pitch;
        }
        _ => {
            if iou < p.min_iou {
                return None;
            }
        }
    }
    if use_appearance {
        if let (Some(a), Some(b)) = (t.appearance, d.appearance) {
            if let Some(dist) = appearance_distance(a, b) {
                num += p.weight_appearance * dist;
                den += p.weight_appearance;
            }
        }
    }
    Some(if den > 0.0 { num / den } else { 1.0 - iou })
}

/// Row-major cost matrix of `tracks x detections`.
pub fn cost_matrix(
    tracks: &[TrackView],
    dets: &[DetectionView],
    p: &OnlineParams,
    use_appearance: bool,
) -> Vec<Option<f64>> {
    let mut out = Vec::with_capacity(tracks.len() * dets.len());
    for t in tracks {
        for d in dets {
            out.push(pair_cost(t, d, p, use_appearance));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bhattacharyya_of_known_histograms() {
        assert_eq!(appearance_distance(&[0.5, 0.5], &[0.5, 0.5]), Some(0.0));
        assert!((appearance_distance(&[1.0, 0.0], &[0.0, 1.0]).unwrap() - 1.0).abs() < 1e-12);
        let d = appearance_distance(&[1.0, 0.0], &[0.5, 0.5]).unwrap();
        assert!((d - (1.0 - 0.5f64.sqrt()).sqrt()).abs() < 1e-7);
        assert_eq!(appearance_distance(&[1.0], &[0.5, 0.5]), None);
    }

    #[test]
    fn local_scale_of_a_scaling_homography() {
        let h =
            Homography::from_row_major([[20.0, 0.0, 960.0], [0.0, 10.0, 540.0], [0.0, 0.0, 1.0]])
                .unwrap();
        let s = local_scale_px_per_m(&h, [3.0, -2.0]).unwrap();
        assert!((s - 200f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn pitch_gate_allows_zero_iou_and_rejects_far_pairs() {
        let p = OnlineParams::default();
        let t = TrackView {
            predicted_box: ImageBox::new(0.0, 0.0, 10.0, 30.0),
            predicted_pitch_m: Some([0.0, 0.0]),
            pitch_gate_m: 2.0,
            appearance: None,
        };
        let near = DetectionView {
            image_box: ImageBox::new(100.0, 0.0, 10.0, 30.0),
            pitch_m: Some([1.0, 0.0]),
            appearance: None,
        };
        let c = pair_cost(&t, &near, &p, true).unwrap();
        assert!((c - (0.5 * 1.0 + 0.5 * 0.5) / 1.0).abs() < 1e-12);
        let far = DetectionView {
            pitch_m: Some([3.0, 0.0]),
            ..near.clone()
        };
        assert_eq!(pair_cost(&t, &far, &p, true), None);
        let no_pitch = DetectionView {
            pitch_m: None,
            ..near
        };
        assert_eq!(pair_cost(&t, &no_pitch, &p, true), None);
    }
}
