//! The online tracker: Kalman prediction, ByteTrack's three association passes and the track
//! life cycle (SORT, Bewley et al. 2016; ByteTrack, Zhang et al. 2022), with pitch-space
//! motion in calibrated frames.

use nalgebra::{Matrix2, Matrix4, SMatrix, SVector, Vector2, Vector4};

use crate::geom::{Homography, ImageBox};

use super::assign::assign;
use super::associate::{
    box_at_bottom, cost_matrix, local_scale_px_per_m, project, DetectionView, TrackView,
};
use super::kalman::{predict, update, ImageKalman, Measurement, PitchKalman};
use super::{FrameDetections, OnlineParams, TrackParams, TrackState, Tracklet, TrackletPoint};

/// One track of the online tracker.
#[derive(Debug, Clone)]
struct Track {
    /// Creation order within this tracker.
    key: u64,
    state: TrackState,
    hits: u32,
    /// Frame of the latest match.
    last_frame: u32,
    /// Frame the filters have been predicted to.
    filter_frame: u32,
    /// Pitch filter, once the track has been matched with a pitch position.
    pitch: Option<PitchKalman>,
    /// Image filter: [cx, bottom, h, aspect] and rates per second.
    image: ImageKalman,
    /// Box width and height divided by the homography's local scale at the athlete (pixels per
    /// pixel-per-metre: the size in "ground metres"), from the latest calibrated match.
    size_per_scale: Option<[f64; 2]>,
    /// Running appearance (exponential moving average).
    appearance: Option<Vec<f32>>,
    /// Matched observations.
    points: Vec<TrackletPoint>,
}

impl Track {
    /// Box and pitch point predicted for the current frame (after [`Track::predict_to`]).
    fn predicted(&self, cam: Option<&Homography>) -> (ImageBox, Option<[f64; 2]>) {
        let pitch = self.pitch.map(|s| [s.mean[0], s.mean[1]]);
        if let (Some(h), Some(p), Some(size)) = (cam, pitch, self.size_per_scale) {
            if let (Some(bottom), Some(scale)) = (project(h, p), local_scale_px_per_m(h, p)) {
                return (
                    box_at_bottom(bottom, size[0] * scale, size[1] * scale),
                    pitch,
                );
            }
        }
        (image_state_box(&self.image), pitch)
    }

    fn predict_to(&mut self, frame: u32, params: &TrackParams) {
        if frame <= self.filter_frame {
            return;
        }
        let dt = (frame - self.filter_frame) as f64 / params.fps;
        let o = &params.online;
        if let Some(p) = &self.pitch {
            let a = o.pitch_accel_std_mps2;
            self.pitch = Some(predict(p, dt, &[a, a]));
        }
        let h = self.image.mean[2].max(1.0);
        let a = o.image_accel_std_rel * h;
        self.image = predict(&self.image, dt, &[a, a, 0.2 * a, 0.5]);
        // Keep the box physical.
        self.image.mean[2] = self.image.mean[2].max(1.0);
        self.image.mean[3] = self.image.mean[3].clamp(0.05, 5.0);
        self.filter_frame = frame;
    }
}

/// Box of an image state [cx, bottom, h, aspect, ...].
fn image_state_box(s: &ImageKalman) -> ImageBox {
    let (cx, bottom, h, a) = (s.mean[0], s.mean[1], s.mean[2].max(1.0), s.mean[3]);
    let w = (a * h).max(1.0);
    ImageBox::new(cx - w / 2.0, bottom - h, w, h)
}

fn image_measurement(b: &ImageBox, o: &OnlineParams) -> Measurement<4> {
    let h = b.h_px.max(1.0);
    let s = o.image_meas_std_rel * h;
    Measurement {
        value: Vector4::new(b.x_px + b.w_px / 2.0, b.y_px + b.h_px, h, b.w_px / h),
        cov: Matrix4::from_diagonal(&Vector4::new(s * s, s * s, s * s, 0.01)),
    }
}

fn new_image_state(b: &ImageBox, o: &OnlineParams) -> ImageKalman {
    let z = image_measurement(b, o);
    let h = b.h_px.max(1.0);
    let s = 2.0 * o.image_meas_std_rel * h;
    // Velocities start at zero with a wide spread (a pan moves boxes by ~10 heights per second).
    let mut cov = SMatrix::<f64, 8, 8>::zeros();
    let std = [s, s, s, 0.1, 10.0 * h, 10.0 * h, 1.0 * h, 0.1];
    for (i, v) in std.iter().enumerate() {
        cov[(i, i)] = v * v;
    }
    let mut mean = SVector::<f64, 8>::zeros();
    mean.fixed_rows_mut::<4>(0).copy_from(&z.value);
    ImageKalman { mean, cov }
}

/// Pitch measurement noise: a base plus a fraction of the box height turned into metres.
fn pitch_measurement(
    p: [f64; 2],
    b: &ImageBox,
    cam: Option<&Homography>,
    o: &OnlineParams,
) -> Measurement<2> {
    let scale = cam.and_then(|h| local_scale_px_per_m(h, p));
    let extra = scale.map_or(0.5, |s| o.pitch_meas_std_box_frac * b.h_px / s);
    let std = o.pitch_meas_std_m + extra;
    Measurement {
        value: Vector2::new(p[0], p[1]),
        cov: Matrix2::identity() * (std * std),
    }
}

/// The online tracker over one clip; feed frames in order with [`Tracker::step`].
#[derive(Debug, Clone)]
pub struct Tracker<'p> {
    params: &'p TrackParams,
    tracks: Vec<Track>,
    /// Removed tracks that were confirmed at some point (their points are output).
    finished: Vec<Track>,
    next_key: u64,
    frames_seen: usize,
}

impl<'p> Tracker<'p> {
    pub fn new(params: &'p TrackParams) -> Self {
        Tracker {
            params,
            tracks: Vec::new(),
            finished: Vec::new(),
            next_key: 1,
            frames_seen: 0,
        }
    }

    /// Number of tracks in each state (for tests and diagnostics): tentative, confirmed, lost.
    pub fn counts(&self) -> [usize; 3] {
        let n = |s| self.tracks.iter().filter(|t| t.state == s).count();
        [
            n(TrackState::Tentative),
            n(TrackState::Confirmed),
            n(TrackState::Lost),
        ]
    }

    /// Processes one frame: predict, associate in three passes, update, manage life cycles.
    pub fn step(&mut self, f: &FrameDetections, cam: Option<&Homography>) {
        let params = self.params;
        let o = &params.online;
        let first_frame = self.frames_seen == 0;
        self.frames_seen += 1;

        // Predict every live track to this frame.
        for t in &mut self.tracks {
            t.predict_to(f.frame, params);
        }
        let predicted: Vec<(ImageBox, Option<[f64; 2]>)> =
            self.tracks.iter().map(|t| t.predicted(cam)).collect();
        let views: Vec<TrackView> = self
            .tracks
            .iter()
            .zip(&predicted)
            .map(|(t, (b, p))| {
                let since_s =
                    f.frame.saturating_sub(t.last_frame).saturating_sub(1) as f64 / params.fps;
                TrackView {
                    predicted_box: *b,
                    predicted_pitch_m: *p,
                    pitch_gate_m: (o.pitch_gate_m + o.pitch_gate_growth_mps * since_s)
                        .min(o.pitch_gate_max_m),
                    appearance: t.appearance.as_deref(),
                }
            })
            .collect();
        let det_views: Vec<DetectionView> = f
            .detections
            .iter()
            .map(|d| DetectionView {
                image_box: d.image_box,
                pitch_m: d.pitch_m,
                appearance: d.appearance.as_deref(),
            })
            .collect();
        let high: Vec<usize> = (0..f.detections.len())
            .filter(|&i| f.detections[i].score >= o.high_score)
            .collect();
        let low: Vec<usize> = (0..f.detections.len())
            .filter(|&i| {
                let s = f.detections[i].score;
                s >= o.low_score && s < o.high_score
            })
            .collect();

        let mut matches: Vec<(usize, usize)> = Vec::new(); // (track index, detection index)
        let run_pass = |tracks: &[usize], dets: &[usize], limit: f64, app: bool| {
            let tv: Vec<TrackView> = tracks.iter().map(|&i| views[i].clone()).collect();
            let dv: Vec<DetectionView> = dets.iter().map(|&j| det_views[j].clone()).collect();
            let c = cost_matrix(&tv, &dv, o, app);
            assign(&c, tv.len(), dv.len(), limit)
                .into_iter()
                .map(|(a, b)| (tracks[a], dets[b]))
                .collect::<Vec<_>>()
        };

        // Pass 1: confirmed and lost tracks vs high-score detections, full cost.
        let pool: Vec<usize> = (0..self.tracks.len())
            .filter(|&i| {
                matches!(
                    self.tracks[i].state,
                    TrackState::Confirmed | TrackState::Lost
                )
            })
            .collect();
        let m1 = run_pass(&pool, &high, o.match_cost_max, true);
        matches.extend(&m1);

        // Pass 2: confirmed (tracked last frame) tracks left vs low-score detections, no
        // appearance.
        let matched_track = |m: &[(usize, usize)], i: usize| m.iter().any(|&(t, _)| t == i);
        let rest: Vec<usize> = pool
            .iter()
            .copied()
            .filter(|&i| self.tracks[i].state == TrackState::Confirmed && !matched_track(&m1, i))
            .collect();
        let m2 = run_pass(&rest, &low, o.low_match_cost_max, false);
        matches.extend(&m2);

        // Pass 3: tentative tracks vs the high-score detections left.
        let tentative: Vec<usize> = (0..self.tracks.len())
            .filter(|&i| self.tracks[i].state == TrackState::Tentative)
            .collect();
        let high_left: Vec<usize> = high
            .iter()
            .copied()
            .filter(|&j| !m1.iter().any(|&(_, d)| d == j))
            .collect();
        let m3 = run_pass(&tentative, &high_left, o.tentative_match_cost_max, true);
        matches.extend(&m3);

        // Update matched tracks.
        let mut track_matched = vec![false; self.tracks.len()];
        let mut det_used = vec![false; f.detections.len()];
        for &(ti, di) in &matches {
            track_matched[ti] = true;
            det_used[di] = true;
            let d = &f.detections[di];
            let t = &mut self.tracks[ti];
            t.image = update(&t.image, &image_measurement(&d.image_box, o));
            if let Some(p) = d.pitch_m {
                let z = pitch_measurement(p, &d.image_box, cam, o);
                t.pitch = Some(match &t.pitch {
                    Some(s) => update(s, &z),
                    None => new_pitch_state(p, &z),
                });
                if let Some(scale) = cam.and_then(|h| local_scale_px_per_m(h, p)) {
                    let now = [d.image_box.w_px / scale, d.image_box.h_px / scale];
                    t.size_per_scale = Some(match t.size_per_scale {
                        Some(s) => [0.5 * s[0] + 0.5 * now[0], 0.5 * s[1] + 0.5 * now[1]],
                        None => now,
                    });
                }
            }
            if d.score >= o.high_score {
                blend_appearance(&mut t.appearance, d.appearance.as_deref(), o);
            }
            t.hits += 1;
            t.last_frame = f.frame;
            t.state = match t.state {
                TrackState::Tentative if t.hits >= o.confirm_hits => TrackState::Confirmed,
                TrackState::Tentative => TrackState::Tentative,
                _ => TrackState::Confirmed,
            };
            t.points.push(TrackletPoint {
                frame: f.frame,
                image_box: d.image_box,
                pitch_m: d.pitch_m,
                score: d.score,
                detection: Some(di),
            });
        }

        // Unmatched tracks: tentative ones are removed, confirmed ones lost, old lost removed.
        for (ti, t) in self.tracks.iter_mut().enumerate() {
            if track_matched[ti] {
                continue;
            }
            t.state = match t.state {
                TrackState::Tentative => TrackState::Removed,
                TrackState::Confirmed => TrackState::Lost,
                TrackState::Lost if f.frame - t.last_frame > o.max_lost_frames => {
                    TrackState::Removed
                }
                s => s,
            };
        }

        // New tracks from unmatched confident detections.
        for &di in &high {
            let d = &f.detections[di];
            if det_used[di] || d.score < o.new_track_score {
                continue;
            }
            let key = self.next_key;
            self.next_key += 1;
            let pitch = d.pitch_m.map(|p| {
                let z = pitch_measurement(p, &d.image_box, cam, o);
                new_pitch_state(p, &z)
            });
            let size_per_scale = d.pitch_m.and_then(|p| {
                let s = cam.and_then(|h| local_scale_px_per_m(h, p))?;
                Some([d.image_box.w_px / s, d.image_box.h_px / s])
            });
            let mut appearance = None;
            blend_appearance(&mut appearance, d.appearance.as_deref(), o);
            self.tracks.push(Track {
                key,
                state: if first_frame || o.confirm_hits <= 1 {
                    TrackState::Confirmed
                } else {
                    TrackState::Tentative
                },
                hits: 1,
                last_frame: f.frame,
                filter_frame: f.frame,
                pitch,
                image: new_image_state(&d.image_box, o),
                size_per_scale,
                appearance,
                points: vec![TrackletPoint {
                    frame: f.frame,
                    image_box: d.image_box,
                    pitch_m: d.pitch_m,
                    score: d.score,
                    detection: Some(di),
                }],
            });
        }

        // Retire removed tracks; keep those that were ever confirmed.
        let (removed, live): (Vec<Track>, Vec<Track>) = std::mem::take(&mut self.tracks)
            .into_iter()
            .partition(|t| t.state == TrackState::Removed);
        self.tracks = live;
        self.finished
            .extend(removed.into_iter().filter(|t| t.hits >= o.confirm_hits));
    }

    /// The tracklets of every track that was ever confirmed, in creation order (ids are the
    /// creation keys; [`super::track_clip`] renumbers them).
    pub fn finish(self) -> Vec<Tracklet> {
        let confirm = self.params.online.confirm_hits;
        let mut all: Vec<Track> = self.finished;
        all.extend(
            self.tracks
                .into_iter()
                .filter(|t| t.state != TrackState::Tentative || t.hits >= confirm),
        );
        all.sort_by_key(|t| t.key);
        all.into_iter()
            .map(|t| Tracklet {
                id: t.key,
                points: t.points,
            })
            .collect()
    }
}

fn new_pitch_state(p: [f64; 2], z: &Measurement<2>) -> PitchKalman {
    let s = z.cov[(0, 0)].sqrt();
    let mut k = PitchKalman::new(&p, &[s, s, 4.0, 4.0]);
    k.cov[(0, 0)] = z.cov[(0, 0)];
    k.cov[(1, 1)] = z.cov[(1, 1)];
    k
}

fn blend_appearance(track: &mut Option<Vec<f32>>, det: Option<&[f32]>, o: &OnlineParams) {
    let Some(d) = det else { return };
    match track {
        Some(a) if a.len() == d.len() => {
            let m = o.appearance_momentum as f32;
            for (x, y) in a.iter_mut().zip(d) {
                *x = m * *x + (1.0 - m) * y;
            }
        }
        _ => *track = Some(d.to_vec()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::{TrackDetection, TrackParams};

    fn det(x: f64, score: f64) -> TrackDetection {
        TrackDetection {
            image_box: ImageBox::new(x, 100.0, 20.0, 50.0),
            score,
            pitch_m: None,
            appearance: None,
        }
    }

    fn frame(frame: u32, dets: Vec<TrackDetection>) -> FrameDetections {
        FrameDetections {
            frame,
            detections: dets,
            pitch_to_image: None,
        }
    }

    #[test]
    fn life_cycle_tentative_confirmed_lost_removed() {
        let mut params = TrackParams::default();
        params.online.max_lost_frames = 3;
        let mut t = Tracker::new(&params);
        t.step(&frame(1, vec![]), None);
        t.step(&frame(2, vec![det(100.0, 0.9)]), None);
        assert_eq!(t.counts(), [1, 0, 0]);
        t.step(&frame(3, vec![det(101.0, 0.9)]), None);
        assert_eq!(t.counts(), [0, 1, 0]);
        for f in 4..=6 {
            t.step(&frame(f, vec![]), None);
            assert_eq!(t.counts(), [0, 0, 1], "frame {f}");
        }
        t.step(&frame(7, vec![]), None);
        assert_eq!(t.counts(), [0, 0, 0]);
        // A tentative track that misses is removed and never output.
        t.step(&frame(8, vec![det(500.0, 0.9)]), None);
        t.step(&frame(9, vec![]), None);
        assert_eq!(t.counts(), [0, 0, 0]);
        let out = t.finish();
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].points.len(), 2);
    }

    #[test]
    fn lost_track_is_recovered_and_low_scores_extend_tracks() {
        let params = TrackParams::default();
        let mut t = Tracker::new(&params);
        for f in 1..=5 {
            t.step(&frame(f, vec![det(100.0 + f as f64, 0.9)]), None);
        }
        // A low-score detection keeps the track (pass 2) but never starts one.
        t.step(&frame(6, vec![det(106.0, 0.3), det(600.0, 0.3)]), None);
        assert_eq!(t.counts(), [0, 1, 0]);
        t.step(&frame(7, vec![]), None);
        assert_eq!(t.counts(), [0, 0, 1]);
        t.step(&frame(8, vec![det(108.0, 0.9)]), None);
        assert_eq!(t.counts(), [0, 1, 0]);
        let out = t.finish();
        assert_eq!(out.len(), 1);
        let frames: Vec<u32> = out[0].points.iter().map(|p| p.frame).collect();
        assert_eq!(frames, vec![1, 2, 3, 4, 5, 6, 8]);
    }

    #[test]
    fn crossing_athletes_keep_identities_on_the_pitch() {
        // Two athletes cross on the pitch at 5 m/s each while the camera pans fast (the image
        // boxes jump by 60 px per frame); the pitch filter follows them through the crossing.
        let params = TrackParams::default();
        let mut t = Tracker::new(&params);
        let mut frames = Vec::new();
        for f in 1..=50u32 {
            let time = f as f64 / 25.0;
            let pan = 60.0 * f as f64;
            let h = [
                [20.0, 0.0, 960.0 - pan],
                [0.0, 20.0, 540.0],
                [0.0, 0.0, 1.0],
            ];
            let pts = [[-5.0 + 5.0 * time, 0.0], [5.0 - 5.0 * time, 1.0]];
            let dets = pts
                .iter()
                .map(|p| {
                    let bx = 960.0 - pan + 20.0 * p[0];
                    let by = 540.0 + 20.0 * p[1];
                    TrackDetection {
                        image_box: ImageBox::new(bx - 10.0, by - 36.0, 20.0, 36.0),
                        score: 0.9,
                        pitch_m: Some(*p),
                        appearance: None,
                    }
                })
                .collect();
            frames.push(FrameDetections {
                frame: f,
                detections: dets,
                pitch_to_image: Some(h),
            });
        }
        let cams = crate::track::associate::FrameCameras::new(&frames);
        for (i, f) in frames.iter().enumerate() {
            t.step(f, cams.get(i));
        }
        let out = t.finish();
        assert_eq!(out.len(), 2);
        for tr in &out {
            assert_eq!(tr.points.len(), 50);
            let d0 = tr.points[0].detection;
            assert!(tr.points.iter().all(|p| p.detection == d0));
        }
    }
}
