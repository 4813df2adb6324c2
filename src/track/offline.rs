//! Offline post-processing of the online tracklets (the task is offline): re-linking across
//! occlusions and exits from the view, gap filling by interpolation, pitch smoothing with a
//! speed limit, and dropping short or low-score tracklets.
//!
//! Re-linking follows the tracklet-association step of offline MOT (e.g. StrongSORT's AFLink
//! with a hand-made cost instead of a learned one): every tracklet end may be joined to one
//! later tracklet start, chosen by a global minimum-cost assignment ([`assign`]) over the
//! feasible pairs (short gap, plausible pitch speed, similar colours, no overlap in time).
//! Gap filling is StrongSORT's GSI idea without the Gaussian process: linear interpolation,
//! on the pitch where the positions are known, the box placed by the frame's homography.

use crate::geom::{Homography, ImageBox};

use super::assign::assign;
use super::associate::{
    appearance_distance, box_at_bottom, local_scale_px_per_m, project, FrameCameras,
};
use super::{FrameDetections, OfflineParams, TrackParams, Tracklet, TrackletPoint};

/// Linking assignments with more rows + columns than this are solved greedily by cost.
const MAX_HUNGARIAN_SIZE: usize = 800;

/// All offline steps in order: link, filter, interpolate, smooth (pitch path, then box sizes).
pub fn post_process(
    tracklets: Vec<Tracklet>,
    frames: &[FrameDetections],
    cams: &FrameCameras,
    params: &TrackParams,
) -> Vec<Tracklet> {
    let linked = link(tracklets, frames, cams, params);
    let kept = filter(linked, &params.offline);
    kept.into_iter()
        .map(|t| {
            let t = interpolate(t, cams, params);
            smooth_sizes(smooth(t, cams, params), &params.offline)
        })
        .collect()
}

/// What the linker needs from one end of a tracklet.
struct End {
    frame: u32,
    pitch_m: Option<[f64; 2]>,
    /// Pitch velocity over the last (or first) second, m/s.
    velocity_mps: Option<[f64; 2]>,
    bottom: (f64, f64),
    h_px: f64,
    appearance: Option<Vec<f32>>,
}

/// Mean appearance of the detections of `points` (at most `n` of them).
fn mean_appearance<'a>(
    points: impl Iterator<Item = &'a TrackletPoint>,
    frames: &[FrameDetections],
    cams: &FrameCameras,
    n: usize,
) -> Option<Vec<f32>> {
    let mut sum: Option<Vec<f32>> = None;
    let mut count = 0usize;
    for p in points {
        let (Some(di), Some(fi)) = (p.detection, cams.index_of(p.frame)) else {
            continue;
        };
        let Some(a) = frames[fi]
            .detections
            .get(di)
            .and_then(|d| d.appearance.as_ref())
        else {
            continue;
        };
        match &mut sum {
            Some(s) if s.len() == a.len() => s.iter_mut().zip(a).for_each(|(x, y)| *x += y),
            Some(_) => continue,
            None => sum = Some(a.clone()),
        }
        count += 1;
        if count >= n {
            break;
        }
    }
    sum.map(|mut s| {
        s.iter_mut().for_each(|x| *x /= count as f32);
        s
    })
}

fn end_of<'a>(
    points: impl Iterator<Item = &'a TrackletPoint> + Clone,
    frames: &[FrameDetections],
    cams: &FrameCameras,
    params: &TrackParams,
) -> End {
    let mut it = points.clone();
    let first = it.next().expect("tracklets are not empty");
    let window = params.fps.round().max(1.0) as u32;
    let pitch_pts: Vec<&TrackletPoint> = points
        .clone()
        .take_while(|p| p.frame.abs_diff(first.frame) <= window)
        .filter(|p| p.pitch_m.is_some())
        .collect();
    let pitch_m = pitch_pts.first().and_then(|p| p.pitch_m);
    let velocity_mps = match (pitch_pts.first(), pitch_pts.last()) {
        (Some(a), Some(b)) if a.frame != b.frame => {
            let (pa, pb) = (a.pitch_m.unwrap(), b.pitch_m.unwrap());
            // Signed so that it points away from the end: (end - inner) / dt.
            let dt = (a.frame as f64 - b.frame as f64) / params.fps;
            Some([(pa[0] - pb[0]) / dt, (pa[1] - pb[1]) / dt])
        }
        _ => None,
    };
    let bm = first.image_box.bottom_middle();
    End {
        frame: first.frame,
        pitch_m,
        velocity_mps,
        bottom: (bm.x_px, bm.y_px),
        h_px: first.image_box.h_px,
        appearance: mean_appearance(points, frames, cams, 25),
    }
}

/// Cost of continuing tracklet end `a` with tracklet start `b`, `None` if implausible.
fn link_cost(a: &End, b: &End, params: &TrackParams) -> Option<f64> {
    let o = &params.offline;
    if b.frame <= a.frame {
        return None;
    }
    let gap = b.frame - a.frame;
    let gap_s = gap as f64 / params.fps;
    if gap_s > o.link_max_gap_s {
        return None;
    }
    let mut cost = gap_s / o.link_max_gap_s;
    match (a.pitch_m, b.pitch_m) {
        (Some(pa), Some(pb)) => {
            let gate = o.link_max_speed_mps * gap_s + o.link_tolerance_m;
            let d = ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2)).sqrt();
            if d > gate {
                return None;
            }
            // Extrapolate the end's motion for at most a second, then measure the distance.
            let horizon = gap_s.min(1.0);
            let ext = match a.velocity_mps {
                Some(v) => [pa[0] + v[0] * horizon, pa[1] + v[1] * horizon],
                None => pa,
            };
            let de = ((ext[0] - pb[0]).powi(2) + (ext[1] - pb[1]).powi(2)).sqrt();
            cost += de.min(d) / gate;
        }
        _ => {
            if gap > o.link_image_max_gap_frames {
                return None;
            }
            let h = a.h_px.max(b.h_px).max(1.0);
            let d =
                ((a.bottom.0 - b.bottom.0).powi(2) + (a.bottom.1 - b.bottom.1).powi(2)).sqrt() / h;
            if d > o.link_image_max_dist_rel {
                return None;
            }
            cost += d / o.link_image_max_dist_rel;
        }
    }
    if let (Some(x), Some(y)) = (&a.appearance, &b.appearance) {
        if let Some(d) = appearance_distance(x, y) {
            if d > o.link_max_appearance {
                return None;
            }
            cost += d / o.link_max_appearance;
        }
    }
    Some(cost)
}

/// Joins tracklets end-to-start by a global assignment; each tracklet gets at most one
/// successor and one predecessor, and chains are concatenated (keeping the first id).
pub fn link(
    tracklets: Vec<Tracklet>,
    frames: &[FrameDetections],
    cams: &FrameCameras,
    params: &TrackParams,
) -> Vec<Tracklet> {
    let tracklets: Vec<Tracklet> = tracklets
        .into_iter()
        .filter(|t| !t.points.is_empty())
        .collect();
    let n = tracklets.len();
    if n < 2 {
        return tracklets;
    }
    let ends: Vec<End> = tracklets
        .iter()
        .map(|t| end_of(t.points.iter().rev(), frames, cams, params))
        .collect();
    let starts: Vec<End> = tracklets
        .iter()
        .map(|t| end_of(t.points.iter(), frames, cams, params))
        .collect();
    let mut costs = vec![None; n * n];
    for (i, e) in ends.iter().enumerate() {
        for (j, s) in starts.iter().enumerate() {
            if i != j {
                costs[i * n + j] = link_cost(e, s, params);
            }
        }
    }
    let limit = params.offline.link_cost_max;
    let pairs = if 2 * n <= MAX_HUNGARIAN_SIZE {
        assign(&costs, n, n, limit)
    } else {
        greedy(&costs, n, limit)
    };
    let mut next = vec![None; n];
    let mut has_prev = vec![false; n];
    for (i, j) in pairs {
        next[i] = Some(j);
        has_prev[j] = true;
    }
    let mut slots: Vec<Option<Tracklet>> = tracklets.into_iter().map(Some).collect();
    let mut out = Vec::new();
    for head in 0..n {
        if has_prev[head] {
            continue;
        }
        let mut t = slots[head].take().expect("each tracklet heads one chain");
        let mut cur = head;
        while let Some(j) = next[cur] {
            let more = slots[j].take().expect("each tracklet is in one chain");
            t.points.extend(more.points);
            cur = j;
        }
        out.push(t);
    }
    out
}

/// Pairs by increasing cost, each row and column once.
fn greedy(costs: &[Option<f64>], n: usize, limit: f64) -> Vec<(usize, usize)> {
    let mut cand: Vec<(f64, usize, usize)> = costs
        .iter()
        .enumerate()
        .filter_map(|(k, c)| c.filter(|c| *c < limit).map(|c| (c, k / n, k % n)))
        .collect();
    cand.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    let (mut row, mut col) = (vec![false; n], vec![false; n]);
    let mut out = Vec::new();
    for (_, i, j) in cand {
        if !row[i] && !col[j] {
            row[i] = true;
            col[j] = true;
            out.push((i, j));
        }
    }
    out.sort_unstable();
    out
}

/// Keeps tracklets with enough detections and a high enough mean detection score.
pub fn filter(tracklets: Vec<Tracklet>, o: &OfflineParams) -> Vec<Tracklet> {
    tracklets
        .into_iter()
        .filter(|t| {
            let scores: Vec<f64> = t
                .points
                .iter()
                .filter(|p| p.detection.is_some())
                .map(|p| p.score)
                .collect();
            !scores.is_empty()
                && scores.len() >= o.min_detections
                && scores.iter().sum::<f64>() / scores.len() as f64 >= o.min_mean_score
        })
        .collect()
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// Box size divided by the local scale at the point, where the frame is calibrated.
fn size_per_scale(p: &TrackletPoint, cam: Option<&Homography>) -> Option<[f64; 2]> {
    let s = local_scale_px_per_m(cam?, p.pitch_m?)?;
    Some([p.image_box.w_px / s, p.image_box.h_px / s])
}

/// Fills the gaps of at most `interp_max_gap_frames` missing frames: pitch linearly; the box
/// linearly in the image, or, where the frame in between is calibrated and the pitch known,
/// with its bottom-middle at the projected pitch point and the size interpolated relative to
/// the local scale. Points whose bottom-middle falls outside the frame are not added.
pub fn interpolate(t: Tracklet, cams: &FrameCameras, params: &TrackParams) -> Tracklet {
    let o = &params.offline;
    let mut out: Vec<TrackletPoint> = Vec::with_capacity(t.points.len());
    for (k, p) in t.points.iter().enumerate() {
        if k > 0 {
            let a = &t.points[k - 1];
            let gap = p.frame - a.frame;
            if gap > 1 && gap - 1 <= o.interp_max_gap_frames {
                let (sa, sb) = (
                    size_per_scale(a, cams.of_frame(a.frame)),
                    size_per_scale(p, cams.of_frame(p.frame)),
                );
                for f in a.frame + 1..p.frame {
                    if !cams.contains(f) {
                        continue;
                    }
                    let u = (f - a.frame) as f64 / gap as f64;
                    let pitch_m = match (a.pitch_m, p.pitch_m) {
                        (Some(x), Some(y)) => Some([lerp(x[0], y[0], u), lerp(x[1], y[1], u)]),
                        _ => None,
                    };
                    let (ba, bb) = (&a.image_box, &p.image_box);
                    let mut image_box = ImageBox::new(
                        lerp(ba.x_px, bb.x_px, u),
                        lerp(ba.y_px, bb.y_px, u),
                        lerp(ba.w_px, bb.w_px, u),
                        lerp(ba.h_px, bb.h_px, u),
                    );
                    if let (Some(h), Some(pm)) = (cams.of_frame(f), pitch_m) {
                        if let Some(bottom) = project(h, pm) {
                            let size = match (sa, sb, local_scale_px_per_m(h, pm)) {
                                (Some(x), Some(y), Some(s)) => {
                                    [lerp(x[0], y[0], u) * s, lerp(x[1], y[1], u) * s]
                                }
                                _ => [image_box.w_px, image_box.h_px],
                            };
                            image_box = box_at_bottom(bottom, size[0], size[1]);
                        }
                    }
                    if !inside_frame(&image_box, params) {
                        continue;
                    }
                    out.push(TrackletPoint {
                        frame: f,
                        image_box,
                        pitch_m,
                        score: lerp(a.score, p.score, u),
                        detection: None,
                    });
                }
            }
        }
        out.push(p.clone());
    }
    Tracklet {
        id: t.id,
        points: out,
    }
}

fn inside_frame(b: &ImageBox, params: &TrackParams) -> bool {
    let m = params.offline.interp_outside_margin_rel * b.h_px;
    let bm = b.bottom_middle();
    let [w, h] = params.frame_size_px;
    bm.x_px >= -m && bm.x_px <= w + m && bm.y_px >= -m && bm.y_px <= h + m
}

/// Smooths the pitch positions with a local linear fit over `smooth_half_window` frames
/// either side (Savitzky-Golay of order 1 on irregular samples), clamps the speed between
/// consecutive points, and, where calibrated and `snap_boxes_to_pitch`, moves each box by the
/// image displacement (through the frame's homography) of its pitch correction, so that the
/// box follows the smoothed point.
pub fn smooth(mut t: Tracklet, cams: &FrameCameras, params: &TrackParams) -> Tracklet {
    let o = &params.offline;
    let w = o.smooth_half_window;
    let idx: Vec<usize> = (0..t.points.len())
        .filter(|&k| t.points[k].pitch_m.is_some())
        .collect();
    if w == 0 || idx.len() < 3 {
        return t;
    }
    let frames: Vec<f64> = idx.iter().map(|&k| t.points[k].frame as f64).collect();
    let raw: Vec<[f64; 2]> = idx.iter().map(|&k| t.points[k].pitch_m.unwrap()).collect();
    let mut smoothed = raw.clone();
    let mut lo = 0usize;
    for i in 0..idx.len() {
        while frames[i] - frames[lo] > w as f64 {
            lo += 1;
        }
        let mut hi = i;
        while hi + 1 < idx.len() && frames[hi + 1] - frames[i] <= w as f64 {
            hi += 1;
        }
        smoothed[i] = local_linear(&frames[lo..=hi], &raw[lo..=hi], frames[i]);
    }
    // Speed limit between consecutive samples.
    for i in 1..smoothed.len() {
        let dt = (frames[i] - frames[i - 1]) / params.fps;
        let max = o.smooth_max_speed_mps * dt;
        let (dx, dy) = (
            smoothed[i][0] - smoothed[i - 1][0],
            smoothed[i][1] - smoothed[i - 1][1],
        );
        let d = (dx * dx + dy * dy).sqrt();
        if d > max && d > 0.0 {
            let s = max / d;
            smoothed[i] = [smoothed[i - 1][0] + dx * s, smoothed[i - 1][1] + dy * s];
        }
    }
    for (n, &k) in idx.iter().enumerate() {
        let p = &mut t.points[k];
        if o.snap_boxes_to_pitch {
            // Shift by the image displacement of the pitch correction, so that a detector
            // whose pitch positions come through a lens model the homography lacks keeps its
            // boxes where they were up to the correction.
            if let Some(h) = cams.of_frame(p.frame) {
                if let (Some(a), Some(b)) = (project(h, raw[n]), project(h, smoothed[n])) {
                    p.image_box.x_px += b.x_px - a.x_px;
                    p.image_box.y_px += b.y_px - a.y_px;
                }
            }
        }
        p.pitch_m = Some(smoothed[n]);
    }
    t
}

/// Replaces each box's width and height by their medians over the points within
/// `size_half_window` frames either side, keeping its bottom-middle (where the feet are, and
/// what the pitch position is of).
pub fn smooth_sizes(mut t: Tracklet, o: &OfflineParams) -> Tracklet {
    let w = o.size_half_window;
    if w == 0 || t.points.len() < 3 {
        return t;
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        }
    };
    let sizes: Vec<(u32, f64, f64)> = t
        .points
        .iter()
        .map(|p| (p.frame, p.image_box.w_px, p.image_box.h_px))
        .collect();
    let (mut ws, mut hs) = (Vec::new(), Vec::new());
    let mut lo = 0usize;
    for p in t.points.iter_mut() {
        while p.frame - sizes[lo].0 > w {
            lo += 1;
        }
        ws.clear();
        hs.clear();
        for &(f, bw, bh) in &sizes[lo..] {
            if f > p.frame + w {
                break;
            }
            ws.push(bw);
            hs.push(bh);
        }
        let (nw, nh) = (median(&mut ws), median(&mut hs));
        let b = &mut p.image_box;
        let (cx, bottom) = (b.x_px + 0.5 * b.w_px, b.y_px + b.h_px);
        *b = ImageBox::new(cx - 0.5 * nw, bottom - nh, nw, nh);
    }
    t
}

/// Value at `x0` of the least-squares line through (x, y) (per coordinate); the mean when the
/// x values do not spread.
fn local_linear(x: &[f64], y: &[[f64; 2]], x0: f64) -> [f64; 2] {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = [
        y.iter().map(|v| v[0]).sum::<f64>() / n,
        y.iter().map(|v| v[1]).sum::<f64>() / n,
    ];
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    if sxx < 1e-12 {
        return my;
    }
    let mut out = my;
    for (c, o) in out.iter_mut().enumerate() {
        let sxy: f64 = x
            .iter()
            .zip(y)
            .map(|(a, b)| (a - mx) * (b[c] - my[c]))
            .sum();
        *o = my[c] + sxy / sxx * (x0 - mx);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::TrackDetection;

    fn pt(frame: u32, x_m: f64, det: usize) -> TrackletPoint {
        TrackletPoint {
            frame,
            image_box: ImageBox::new(960.0 + 20.0 * x_m - 10.0, 500.0, 20.0, 40.0),
            pitch_m: Some([x_m, 2.0]),
            score: 0.9,
            detection: Some(det),
        }
    }

    fn clip(n: u32) -> Vec<FrameDetections> {
        (1..=n)
            .map(|f| FrameDetections {
                frame: f,
                detections: vec![
                    TrackDetection {
                        image_box: ImageBox::new(0.0, 0.0, 1.0, 1.0),
                        score: 0.9,
                        pitch_m: None,
                        appearance: Some(vec![1.0, 0.0]),
                    },
                    TrackDetection {
                        image_box: ImageBox::new(0.0, 0.0, 1.0, 1.0),
                        score: 0.9,
                        pitch_m: None,
                        appearance: Some(vec![0.0, 1.0]),
                    },
                ],
                // 20 px per metre, pitch (0, 0) at (960, 460).
                pitch_to_image: Some([[20.0, 0.0, 960.0], [0.0, 20.0, 500.0], [0.0, 0.0, 1.0]]),
            })
            .collect()
    }

    #[test]
    fn links_a_broken_track_and_not_a_far_or_differently_dressed_one() {
        let frames = clip(100);
        let cams = FrameCameras::new(&frames);
        let params = TrackParams::default();
        let a = Tracklet {
            id: 1,
            points: (1..=20).map(|f| pt(f, 0.1 * f as f64, 0)).collect(),
        };
        // Same athlete after a 1 s occlusion, 2 m further on.
        let b = Tracklet {
            id: 2,
            points: (46..=70).map(|f| pt(f, 0.1 * f as f64, 0)).collect(),
        };
        // Starts near a's end but wears the other colours.
        let c = Tracklet {
            id: 3,
            points: (25..=40).map(|f| pt(f, 0.1 * f as f64, 1)).collect(),
        };
        // Same colours but 30 m away.
        let d = Tracklet {
            id: 4,
            points: (30..=40).map(|f| pt(f, 30.0, 0)).collect(),
        };
        let out = link(vec![a, b, c, d], &frames, &cams, &params);
        assert_eq!(out.len(), 3);
        let first = out.iter().find(|t| t.id == 1).unwrap();
        assert_eq!(first.points.len(), 45);
        assert_eq!(first.points.last().unwrap().frame, 70);
    }

    #[test]
    fn interpolates_on_the_pitch_and_places_boxes_with_the_homography() {
        let frames = clip(20);
        let cams = FrameCameras::new(&frames);
        let params = TrackParams::default();
        let t = Tracklet {
            id: 1,
            points: vec![pt(1, 0.0, 0), pt(5, 4.0, 0)],
        };
        let out = interpolate(t, &cams, &params);
        let frames: Vec<u32> = out.points.iter().map(|p| p.frame).collect();
        assert_eq!(frames, vec![1, 2, 3, 4, 5]);
        let mid = &out.points[2];
        assert_eq!(mid.detection, None);
        assert_eq!(mid.pitch_m, Some([2.0, 2.0]));
        // Bottom-middle at H(2, 2) = (1000, 540); size kept (20 x 40).
        let bm = mid.image_box.bottom_middle();
        assert!((bm.x_px - 1000.0).abs() < 1e-9 && (bm.y_px - 540.0).abs() < 1e-9);
        assert!((mid.image_box.h_px - 40.0).abs() < 1e-9);
        // Gaps longer than the limit stay open.
        let mut p = params.clone();
        p.offline.interp_max_gap_frames = 2;
        let t = Tracklet {
            id: 1,
            points: vec![pt(1, 0.0, 0), pt(5, 4.0, 0)],
        };
        assert_eq!(interpolate(t, &cams, &p).points.len(), 2);
    }

    #[test]
    fn smoothing_keeps_a_straight_line_and_removes_a_spike() {
        let frames = clip(30);
        let cams = FrameCameras::new(&frames);
        let mut params = TrackParams::default();
        params.offline.smooth_half_window = 4;
        let mut pts: Vec<TrackletPoint> = (1..=30).map(|f| pt(f, 0.1 * f as f64, 0)).collect();
        let straight = smooth(
            Tracklet {
                id: 1,
                points: pts.clone(),
            },
            &cams,
            &params,
        );
        for (a, b) in straight.points.iter().zip(&pts) {
            assert!((a.pitch_m.unwrap()[0] - b.pitch_m.unwrap()[0]).abs() < 1e-9);
        }
        pts[15].pitch_m = Some([1.6 + 3.0, 2.0]);
        let s = smooth(Tracklet { id: 1, points: pts }, &cams, &params);
        let x = s.points[15].pitch_m.unwrap()[0];
        assert!((x - 1.6).abs() < 0.5, "{x}");
        // The box (left where it was when the pitch point jumped) moves by the image
        // displacement of the correction.
        let bm = s.points[15].image_box.bottom_middle();
        assert!((bm.x_px - (960.0 + 20.0 * 1.6 + 20.0 * (x - 4.6))).abs() < 1e-9);
    }

    #[test]
    fn size_smoothing_removes_a_one_frame_dip_and_keeps_the_feet() {
        let o = OfflineParams {
            size_half_window: 1,
            ..OfflineParams::default()
        };
        let widths = [40.0, 40.0, 22.0, 40.0, 40.0];
        let t = Tracklet {
            id: 1,
            points: widths
                .iter()
                .enumerate()
                .map(|(i, &w)| TrackletPoint {
                    frame: i as u32 + 1,
                    image_box: ImageBox::new(100.0 + 3.0 * i as f64 - w / 2.0, 50.0, w, 100.0),
                    pitch_m: None,
                    score: 0.9,
                    detection: Some(0),
                })
                .collect(),
        };
        let s = smooth_sizes(t.clone(), &o);
        for (a, b) in t.points.iter().zip(&s.points) {
            assert!(
                (a.image_box.bottom_middle().x_px - b.image_box.bottom_middle().x_px).abs() < 1e-9
            );
            assert!(
                (a.image_box.bottom_middle().y_px - b.image_box.bottom_middle().y_px).abs() < 1e-9
            );
            assert!((b.image_box.w_px - 40.0).abs() < 1e-9, "{:?}", b.image_box);
        }
        // Off: unchanged.
        let off = OfflineParams {
            size_half_window: 0,
            ..o
        };
        assert_eq!(smooth_sizes(t.clone(), &off), t);
    }

    #[test]
    fn drops_short_and_low_score_tracklets() {
        let o = OfflineParams::default();
        let long = Tracklet {
            id: 1,
            points: (1..=20).map(|f| pt(f, 0.0, 0)).collect(),
        };
        let short = Tracklet {
            id: 2,
            points: (1..=3).map(|f| pt(f, 0.0, 0)).collect(),
        };
        let mut weak = long.clone();
        weak.id = 3;
        weak.points.iter_mut().for_each(|p| p.score = 0.2);
        let kept = filter(vec![long, short, weak], &o);
        assert_eq!(kept.iter().map(|t| t.id).collect::<Vec<_>>(), vec![1]);
    }
}
