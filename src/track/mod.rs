//! Multi-object tracking of athletes: an online tracker of the SORT / ByteTrack family followed
//! by offline re-linking, gap filling, smoothing and filtering (the task is offline).
//!
//! 1. Online ([`tracker`]): one constant-velocity Kalman filter per track ([`kalman`]; SORT,
//!    Bewley et al. 2016). In calibrated frames the filter follows the athlete on the pitch
//!    (metres), where the camera's pan and zoom do not move them, and the predicted image box
//!    is the predicted pitch point projected with the frame's homography, sized by the change of
//!    the homography's local scale; uncalibrated frames fall back to an image-space filter (box
//!    centre x, bottom y, height, aspect). Association in ByteTrack order (Zhang et al. 2022):
//!    confirmed and lost tracks vs high-score detections (IoU, pitch distance and colour),
//!    then the remaining tracked tracks vs low-score detections (IoU and pitch only), then
//!    tentative tracks vs the leftover high-score detections, each an optimal assignment
//!    ([`assign`]) with a cost limit. A [`TrackState`] life cycle confirms, loses and removes
//!    tracks.
//! 2. Offline ([`offline`]): tracklets broken by occlusions or by leaving the view are joined
//!    by a global assignment of tracklet ends to later tracklet starts (gap, plausible pitch
//!    speed, colour); the gaps inside a track are filled by interpolation (pitch linearly, the
//!    box placed by projecting the pitch point where the frame is calibrated); pitch positions
//!    are smoothed by a local linear fit with a speed limit and the boxes follow them; short
//!    or low-score tracklets are dropped.
//!
//! Ids are numbered 1, 2, 3, ... by the first frame of each output tracklet; no global state.
//! The same input and parameters give the same output.

pub mod assign;
pub mod associate;
pub mod kalman;
pub mod offline;
pub mod tracker;

use crate::geom::ImageBox;

/// One detection handed to the tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackDetection {
    /// Pixels, top-left origin.
    pub image_box: ImageBox,
    /// Detector confidence in [0, 1].
    pub score: f64,
    /// Bottom-middle of the box on the pitch, metres (SoccerNet: x right, y towards the
    /// camera); `None` where the frame has no calibration.
    pub pitch_m: Option<[f64; 2]>,
    /// L1-normalised colour histogram of the torso (same length for all detections of a
    /// clip); `None` when not computed.
    pub appearance: Option<Vec<f32>>,
}

/// The detections of one frame, in clip order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameDetections {
    /// 1-based frame number (consecutive frames differ by 1; gaps possible).
    pub frame: u32,
    pub detections: Vec<TrackDetection>,
    /// Homography, pitch metres (x, y, 1) -> image pixels, of this frame's camera; `None` if
    /// uncalibrated. A matrix that is not a usable homography counts as uncalibrated.
    pub pitch_to_image: Option<[[f64; 3]; 3]>,
}

/// One frame of a tracklet.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackletPoint {
    pub frame: u32,
    pub image_box: ImageBox,
    /// Pitch position of the box's bottom-middle, metres; `None` where unknown.
    pub pitch_m: Option<[f64; 2]>,
    /// The detection's score; for interpolated points the interpolated score of the ends.
    pub score: f64,
    /// Index into that frame's detections; `None` for interpolated points.
    pub detection: Option<usize>,
}

/// One athlete followed over time.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracklet {
    pub id: u64,
    /// Points in increasing frame order, one per frame at most.
    pub points: Vec<TrackletPoint>,
}

/// Life cycle of a track (ByteTrack's `TrackState`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackState {
    /// Started by an unmatched detection, not yet seen `confirm_hits` times.
    Tentative,
    /// Matched in the latest frame (or recovered).
    Confirmed,
    /// Confirmed once, unmatched since some frames; still predicted and matched.
    Lost,
    /// Finished: a tentative track that missed, or lost for more than `max_lost_frames`.
    Removed,
}

/// Online tracker settings (association, filters, life cycle).
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineParams {
    /// Detections with a score >= this are "high" (pass 1, new tracks). Default 0.5.
    pub high_score: f64,
    /// Detections with a score in [low, high) are "low" (pass 2 only); below are ignored.
    /// Default 0.1 (ByteTrack).
    pub low_score: f64,
    /// An unmatched high detection starts a track only with a score >= this. Default 0.6
    /// (ByteTrack: high + 0.1).
    pub new_track_score: f64,
    /// Matches needed to confirm a tentative track. Default 2 (ByteTrack confirms on the
    /// second frame). Tracks born in the first frame of the clip are confirmed at once.
    pub confirm_hits: u32,
    /// A lost track is removed after this many frames without a match. Default 30 (1.2 s).
    pub max_lost_frames: u32,
    /// Pass 1 (confirmed + lost vs high) assignment cost limit. Default 0.8.
    pub match_cost_max: f64,
    /// Pass 2 (tracked vs low, IoU / pitch only) cost limit. Default 0.5 (ByteTrack).
    pub low_match_cost_max: f64,
    /// Pass 3 (tentative vs leftover high) cost limit. Default 0.7 (ByteTrack).
    pub tentative_match_cost_max: f64,
    /// Weight of 1 - IoU in the cost. Default 0.5.
    pub weight_iou: f64,
    /// Weight of pitch distance / gate in the cost. Default 0.5.
    pub weight_pitch: f64,
    /// Weight of the appearance (Bhattacharyya) distance in the cost (passes 1 and 3 only).
    /// Default 4.0: the cost is then mostly the kit-colour distance, with IoU and pitch
    /// distance as gates and tie-breaks. Measured (`gsr run`, image-space HOTA / IDF1) on
    /// SNMOT-060: 56.2 / 70.9 at 0.3, 59.6 / 77.3 at 2, 60.4 / 78.6 at 4 (a plateau to 8); on
    /// synthetic broadcast seeds 1-5: 76.7 at 0.3, 77.2 at 4 (GS-HOTA 83.4, 86.2).
    pub weight_appearance: f64,
    /// Pitch gate in metres for a track updated in the previous frame: pairs further apart
    /// are not matched. Default 2.0.
    pub pitch_gate_m: f64,
    /// Growth of the pitch gate per second since the last match, m/s. Default 5.0.
    pub pitch_gate_growth_mps: f64,
    /// Largest pitch gate, metres. Default 8.0.
    pub pitch_gate_max_m: f64,
    /// Pairs without pitch positions need at least this IoU. Default 0.1.
    pub min_iou: f64,
    /// Exponential moving average momentum of a track's appearance (DeepSORT / BoT-SORT
    /// style). Default 0.9.
    pub appearance_momentum: f64,
    /// Pitch filter: white-noise acceleration standard deviation, m/s^2. Default 8.0.
    pub pitch_accel_std_mps2: f64,
    /// Pitch measurement standard deviation, metres, before the box-size term. Default 0.2.
    pub pitch_meas_std_m: f64,
    /// Pitch measurement standard deviation added per pixel of box height, as a fraction of
    /// the height turned to metres with the homography's local scale. Default 0.05.
    pub pitch_meas_std_box_frac: f64,
    /// Image filter: acceleration standard deviation of the box centre / bottom, in box
    /// heights per s^2 (large: it has to absorb camera pans). Default 10.0.
    pub image_accel_std_rel: f64,
    /// Image filter: measurement standard deviation of centre, bottom and height, in box
    /// heights (ByteTrack's 1/20). Default 0.05.
    pub image_meas_std_rel: f64,
}

impl Default for OnlineParams {
    fn default() -> Self {
        OnlineParams {
            high_score: 0.5,
            low_score: 0.1,
            new_track_score: 0.6,
            confirm_hits: 2,
            max_lost_frames: 30,
            match_cost_max: 0.8,
            low_match_cost_max: 0.5,
            tentative_match_cost_max: 0.7,
            weight_iou: 0.5,
            weight_pitch: 0.5,
            weight_appearance: 4.0,
            pitch_gate_m: 2.0,
            pitch_gate_growth_mps: 5.0,
            pitch_gate_max_m: 8.0,
            min_iou: 0.1,
            appearance_momentum: 0.9,
            pitch_accel_std_mps2: 8.0,
            pitch_meas_std_m: 0.2,
            pitch_meas_std_box_frac: 0.05,
            image_accel_std_rel: 10.0,
            image_meas_std_rel: 0.05,
        }
    }
}

/// Offline post-processing settings.
#[derive(Debug, Clone, PartialEq)]
pub struct OfflineParams {
    /// Re-linking: largest gap between the end of one tracklet and the start of the next, in
    /// seconds. Default 2.5.
    pub link_max_gap_s: f64,
    /// Re-linking: largest plausible athlete speed, m/s. Default 10.
    pub link_max_speed_mps: f64,
    /// Re-linking: distance allowed on top of speed x gap, metres (calibration noise, the
    /// athlete's spread). Default 2.0.
    pub link_tolerance_m: f64,
    /// Re-linking without pitch positions: largest gap in frames (the camera moves). Default 10.
    pub link_image_max_gap_frames: u32,
    /// Re-linking without pitch positions: largest bottom-middle distance in box heights.
    /// Default 1.0.
    pub link_image_max_dist_rel: f64,
    /// Re-linking: largest Bhattacharyya distance of the mean appearances. Default 0.5.
    pub link_max_appearance: f64,
    /// Re-linking assignment cost limit (cost = distance / gate + appearance + gap / max gap,
    /// each in [0, 1]). Default 1.5.
    pub link_cost_max: f64,
    /// Gaps of at most this many frames inside a track are filled by interpolation. Default
    /// 50 (2 s).
    pub interp_max_gap_frames: u32,
    /// Interpolated points whose box bottom-middle falls further than this outside the frame
    /// (in box heights) are dropped (the athlete left the view). Default 0.0.
    pub interp_outside_margin_rel: f64,
    /// Pitch smoothing: half width of the local linear fit window, in frames (0 = off).
    /// Default 2 (wider windows lose the body's own wobble, which annotated boxes follow: on
    /// the synthetic test clip 8 frames cost 3 HOTA points).
    pub smooth_half_window: u32,
    /// Pitch smoothing: largest speed between consecutive frames after smoothing, m/s.
    /// Default 12.
    pub smooth_max_speed_mps: f64,
    /// Move each box (keeping its size) by the image displacement of its pitch smoothing
    /// correction, where the frame is calibrated. Default true.
    pub snap_boxes_to_pitch: bool,
    /// Box size smoothing: each box's width and height become the medians over this many
    /// frames either side (the bottom-middle stays), 0 = off. Default 1: a detector's box
    /// loses an arm or a leg for a frame, an athlete's size does not change. Measured on
    /// SNMOT-060 (image-space HOTA 55.8 at 0, 56.2 at 1, 56.5 at 2, 56.6 at 3) and synthetic
    /// broadcast seeds 1-5 (76.66, 76.69, 75.88, 75.67: rendered boxes follow the pose exactly).
    pub size_half_window: u32,
    /// Tracklets with fewer detected (not interpolated) points are dropped. Default 8.
    pub min_detections: usize,
    /// Tracklets whose mean detection score is below this are dropped. Default 0.4.
    pub min_mean_score: f64,
}

impl Default for OfflineParams {
    fn default() -> Self {
        OfflineParams {
            link_max_gap_s: 2.5,
            link_max_speed_mps: 10.0,
            link_tolerance_m: 2.0,
            link_image_max_gap_frames: 10,
            link_image_max_dist_rel: 1.0,
            link_max_appearance: 0.5,
            link_cost_max: 1.5,
            interp_max_gap_frames: 50,
            interp_outside_margin_rel: 0.0,
            smooth_half_window: 2,
            smooth_max_speed_mps: 12.0,
            snap_boxes_to_pitch: true,
            size_half_window: 1,
            min_detections: 8,
            min_mean_score: 0.4,
        }
    }
}

/// Tracker settings; `Default` gives the values documented on each field.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackParams {
    /// Frame rate of the clip, frames per second. Default 25.
    pub fps: f64,
    /// Frame size in pixels [width, height], for dropping interpolated points outside the
    /// view. Default [1920, 1080] (SoccerNet).
    pub frame_size_px: [f64; 2],
    pub online: OnlineParams,
    pub offline: OfflineParams,
    /// Run the offline stage (re-link, interpolate, smooth, filter). Default true; false
    /// returns the online tracker's confirmed tracklets as they are.
    pub offline_enabled: bool,
}

impl Default for TrackParams {
    fn default() -> Self {
        TrackParams {
            fps: 25.0,
            frame_size_px: [1920.0, 1080.0],
            online: OnlineParams::default(),
            offline: OfflineParams::default(),
            offline_enabled: true,
        }
    }
}

impl TrackParams {
    /// The defaults for a clip at `fps` frames per second: the settings counted in frames
    /// (tuned at 25 frames/s) are scaled to keep their duration, with floors (a track still
    /// needs 3 detected frames, a lost track 2 frames of grace).
    pub fn at_fps(fps: f64) -> Self {
        let d = TrackParams::default();
        let k = fps / d.fps;
        let scale = |n: u32, floor: u32| ((n as f64 * k).round() as u32).max(floor);
        let mut p = d.clone();
        p.fps = fps;
        p.online.max_lost_frames = scale(d.online.max_lost_frames, 2);
        p.offline.link_image_max_gap_frames = scale(d.offline.link_image_max_gap_frames, 1);
        p.offline.interp_max_gap_frames = scale(d.offline.interp_max_gap_frames, 1);
        p.offline.smooth_half_window = scale(d.offline.smooth_half_window, 0);
        p.offline.size_half_window = scale(d.offline.size_half_window, 0);
        p.offline.min_detections = scale(d.offline.min_detections as u32, 3) as usize;
        p
    }
}

/// Tracks the athletes of one clip: the online tracker over the frames in order, then the
/// offline stage (see the module documentation). Frames must be in increasing frame order.
pub fn track_clip(frames: &[FrameDetections], params: &TrackParams) -> Vec<Tracklet> {
    let cams = associate::FrameCameras::new(frames);
    let mut online = tracker::Tracker::new(params);
    for (i, f) in frames.iter().enumerate() {
        online.step(f, cams.get(i));
    }
    let tracklets = online.finish();
    let tracklets = if params.offline_enabled {
        offline::post_process(tracklets, frames, &cams, params)
    } else {
        tracklets
    };
    relabel(tracklets)
}

/// Numbers tracklets 1, 2, ... by (first frame, first detection index).
fn relabel(mut tracklets: Vec<Tracklet>) -> Vec<Tracklet> {
    tracklets.retain(|t| !t.points.is_empty());
    tracklets.sort_by_key(|t| {
        let p = &t.points[0];
        (p.frame, p.detection.unwrap_or(usize::MAX), t.id)
    });
    for (i, t) in tracklets.iter_mut().enumerate() {
        t.id = i as u64 + 1;
    }
    tracklets
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn params_at_a_frame_rate_keep_durations() {
        assert_eq!(TrackParams::at_fps(25.0), TrackParams::default());
        let slow = TrackParams::at_fps(2.5);
        assert_eq!(slow.fps, 2.5);
        assert_eq!(slow.offline.min_detections, 3);
        assert_eq!(slow.online.max_lost_frames, 3);
        assert_eq!(slow.offline.interp_max_gap_frames, 5);
        let fast = TrackParams::at_fps(50.0);
        assert_eq!(fast.offline.min_detections, 16);
        assert_eq!(fast.online.max_lost_frames, 60);
    }

    fn arb_clip() -> impl Strategy<Value = Vec<FrameDetections>> {
        let det = (
            0.0..400.0f64,
            0.0..300.0f64,
            5.0..40.0f64,
            0.0..1.0f64,
            proptest::option::of((-10.0..10.0f64, -10.0..10.0f64)),
        )
            .prop_map(|(x, y, h, score, pitch)| TrackDetection {
                image_box: ImageBox::new(x, y, 0.4 * h, h),
                score,
                pitch_m: pitch.map(|(a, b)| [a, b]),
                appearance: None,
            });
        let frame = (
            proptest::collection::vec(det, 0..6),
            proptest::bool::ANY,
            1u32..3,
        );
        proptest::collection::vec(frame, 1..40).prop_map(|fs| {
            let mut n = 0;
            fs.into_iter()
                .map(|(detections, calibrated, step)| {
                    n += step;
                    FrameDetections {
                        frame: n,
                        detections,
                        pitch_to_image: calibrated.then_some([
                            [20.0, 0.0, 200.0],
                            [0.0, 15.0, 150.0],
                            [0.0, 0.0, 1.0],
                        ]),
                    }
                })
                .collect()
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn tracklets_are_well_formed(frames in arb_clip(), offline in proptest::bool::ANY) {
            let params = TrackParams {
                offline_enabled: offline,
                offline: OfflineParams { min_detections: 2, ..OfflineParams::default() },
                ..TrackParams::default()
            };
            let out = track_clip(&frames, &params);
            let mut used = std::collections::HashSet::new();
            for (k, t) in out.iter().enumerate() {
                prop_assert_eq!(t.id, k as u64 + 1);
                prop_assert!(!t.points.is_empty());
                prop_assert!(t.points.windows(2).all(|w| w[0].frame < w[1].frame));
                for p in &t.points {
                    prop_assert!(frames.iter().any(|f| f.frame == p.frame));
                    if let Some(d) = p.detection {
                        let f = frames.iter().find(|f| f.frame == p.frame).unwrap();
                        prop_assert!(d < f.detections.len());
                        prop_assert!(used.insert((p.frame, d)), "detection used twice");
                    }
                    let b = p.image_box;
                    prop_assert!(b.x_px.is_finite() && b.y_px.is_finite());
                    prop_assert!(b.w_px.is_finite() && b.h_px.is_finite());
                }
            }
            prop_assert_eq!(track_clip(&frames, &params), out);
        }
    }
}
