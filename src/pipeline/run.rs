//! The whole pipeline over one clip: calibration, detection (with the identification evidence
//! of every detection, from the same decoded frame), tracking, identification; any stage
//! replaceable by its ground-truth oracle ([`super::oracle`]).

use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;

use super::calibration::{calibrate_clip_files, fit_clip_backdrop, FrameOptions};
use super::detection::{detect_files_with, track_frames_sourced, DetectedFrame};
use super::identification::{identify_tracks, DetectionEvidence, Observer, SourcedTrack};
use super::oracle::{apply_attribute_oracles, track_attributes, GroundTruth, Oracles};
use crate::calib::{CalibParams, FrameStatus};
use crate::dataset::{read_frame, DatasetError};
use crate::detect::{AthleteDetection, DetectParams};
use crate::geom::{Camera, ImageBox, PitchBox, PitchPoint};
use crate::identify::IdentifyParams;
use crate::state::{Attributes, Role, Track, TrackPoint};
use crate::track::TrackParams;

/// Settings of every stage, and which stages are oracles.
#[derive(Debug, Clone)]
pub struct RunParams {
    pub calib: CalibParams,
    pub detect: DetectParams,
    pub track: TrackParams,
    pub identify: IdentifyParams,
    pub frames: FrameOptions,
    pub oracles: Oracles,
}

impl RunParams {
    /// Defaults for clips at `fps` frames per second.
    pub fn at_fps(fps: f64) -> RunParams {
        RunParams {
            calib: CalibParams::default(),
            detect: DetectParams::default(),
            track: TrackParams::at_fps(fps),
            identify: IdentifyParams::default(),
            frames: FrameOptions::default(),
            oracles: Oracles::default(),
        }
    }
}

/// Why a clip could not be run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    #[error("oracle stages {oracles} need the clip's ground truth (Labels-GameState.json)")]
    NeedsGroundTruth { oracles: String },
}

/// Wall time of each stage, seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    pub calibration_s: f64,
    /// Detection and the per-detection identification evidence (one decode of each frame).
    pub detection_s: f64,
    pub tracking_s: f64,
    pub identification_s: f64,
    /// Thread time of the identification evidence (kit colours and number reads of every
    /// detection), summed over frames: part of `detection_s`'s work, spread over its threads.
    pub evidence_thread_s: f64,
}

/// The result of one clip.
#[derive(Debug, Clone)]
pub struct ClipRun {
    pub tracks: Vec<Track>,
    pub frames: usize,
    /// Frames with a camera.
    pub calibrated: usize,
    /// The frames without a camera (1-based frame number) and why (empty under the calibration
    /// oracle).
    pub uncalibrated: Vec<(u32, String)>,
    pub detections: usize,
    pub times: StageTimes,
}

/// Per frame: the annotated track id and pitch box of each ground-truth detection.
type GtIds = Vec<Vec<(u64, Option<PitchBox>)>>;

/// The ground-truth boxes of each frame as detections (score 1), placed on the pitch by the
/// annotation when calibration is an oracle, else through the frame's camera.
fn gt_detections(
    gt: &GroundTruth,
    cameras: &[Option<Camera>],
    gt_pitch: bool,
) -> Vec<Vec<(u64, AthleteDetection, Option<PitchBox>)>> {
    gt.frames
        .iter()
        .zip(cameras)
        .map(|(f, cam)| {
            f.persons
                .iter()
                .filter_map(|p| {
                    let b = p.image_box?;
                    let projected = |u: f64, v: f64| {
                        cam.as_ref()
                            .and_then(|c| c.pixel_to_ground(u, v))
                            .map(|(x, y)| PitchPoint::new(x, y))
                    };
                    let pitch = if gt_pitch {
                        p.pitch
                    } else {
                        let bottom = b.y_px + b.h_px;
                        projected(b.x_px + 0.5 * b.w_px, bottom).map(|m| PitchBox {
                            bottom_left: projected(b.x_px, bottom).unwrap_or(m),
                            bottom_middle: m,
                            bottom_right: projected(b.x_px + b.w_px, bottom).unwrap_or(m),
                        })
                    };
                    Some((
                        p.track_id,
                        AthleteDetection {
                            image_box: b,
                            score: 1.0,
                            pitch: pitch.map(|q| q.bottom_middle),
                            appearance: None,
                            expected_height_px: None,
                        },
                        pitch,
                    ))
                })
                .collect()
        })
        .collect()
}

/// Runs the pipeline over the frames of one clip (frame `i` of `frames` is frame `i + 1`).
/// `gt` is needed when any oracle is on. `progress(n)` counts to twice the frames (the
/// calibration pass, then the detection pass).
pub fn run_clip(
    frames: &[PathBuf],
    gt: Option<&GroundTruth>,
    p: &RunParams,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ClipRun, RunError> {
    let o = p.oracles;
    if let Some(g) = gt.filter(|g| g.frames.len() != frames.len()) {
        return Err(RunError::Dataset(DatasetError::Invalid {
            file: frames.first().cloned().unwrap_or_default(),
            path: "frames".into(),
            reason: format!(
                "{} frames but ground truth for {}: the labels are of another clip",
                frames.len(),
                g.frames.len()
            ),
        }));
    }
    let gt = match gt {
        Some(g) => Some(g),
        None if o.any() => {
            return Err(RunError::NeedsGroundTruth {
                oracles: o.to_string(),
            })
        }
        None => None,
    };
    let n = frames.len() as u64;
    // 1. Calibration (and the clip's grass model).
    let t0 = Instant::now();
    let (cameras, aspects, (grass, overlay), uncalibrated, unusable) =
        match gt.filter(|_| o.calibration) {
            Some(g) => {
                progress(n);
                // Frames without an annotated camera still get the display aspect asked for.
                let aspects = match p
                    .frames
                    .display_aspect
                    .filter(|a| a.is_finite() && *a > 0.0)
                {
                    Some(a) if !frames.is_empty() => {
                        let (w, h) = super::calibration::clip_frame_size(frames)?;
                        let pa = super::calibration::pixel_aspect_of(Some(a), w, h);
                        Some(vec![pa; frames.len()])
                    }
                    _ => None,
                };
                (
                    g.cameras(),
                    aspects,
                    fit_clip_backdrop(frames, p.frames.display_aspect)?,
                    Vec::new(),
                    std::collections::BTreeSet::new(),
                )
            }
            None => {
                let clip = calibrate_clip_files(frames, &p.calib, p.frames, progress)?;
                let cams = clip.frames.iter().map(|f| f.camera()).collect();
                let aspects: Vec<f64> = clip.frames.iter().map(|f| f.pixel_aspect()).collect();
                let why = clip
                    .frames
                    .iter()
                    .enumerate()
                    .filter_map(|(i, f)| match &f.calib.status {
                        FrameStatus::Rejected { reason } => Some((i as u32 + 1, reason.clone())),
                        _ => None,
                    })
                    .collect();
                let unusable = clip
                    .frames
                    .iter()
                    .enumerate()
                    .filter(|(_, f)| f.unusable.is_some())
                    .map(|(i, _)| i as u32 + 1)
                    .collect();
                (
                    cams,
                    Some(aspects),
                    (clip.grass, clip.overlay),
                    why,
                    unusable,
                )
            }
        };
    let t1 = Instant::now();
    // 2. Detection with the identification evidence.
    let observer = Observer::new(grass.as_ref(), &p.identify).with_overlay(overlay.as_ref());
    let done = std::sync::atomic::AtomicU64::new(0);
    let step = || progress(n + done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
    let (detected, gt_ids): (Vec<DetectedFrame>, Option<GtIds>) = match gt.filter(|_| o.gt_boxes())
    {
        Some(g) => {
            let per_frame = gt_detections(g, &cameras, o.calibration);
            let detected: Vec<DetectedFrame> = frames
                .par_iter()
                .zip(per_frame.par_iter())
                .zip(cameras.par_iter())
                .map(|((f, dets), cam)| {
                    let img = read_frame(f)?;
                    let boxes: Vec<ImageBox> = dets.iter().map(|d| d.1.image_box).collect();
                    let t = Instant::now();
                    let evidence = observer.observe(&img, &boxes);
                    let evidence_s = t.elapsed().as_secs_f64();
                    step();
                    Ok(DetectedFrame {
                        width: img.width(),
                        height: img.height(),
                        camera: cam.clone(),
                        detections: dets.iter().map(|d| d.1.clone()).collect(),
                        evidence,
                        evidence_s,
                    })
                })
                .collect::<Result<_, DatasetError>>()?;
            let ids = per_frame
                .iter()
                .map(|f| f.iter().map(|d| (d.0, d.2)).collect())
                .collect();
            (detected, Some(ids))
        }
        None => (
            detect_files_with(
                frames,
                &cameras,
                aspects.as_deref(),
                grass.as_ref(),
                &p.detect,
                Some(&observer),
                &|_| step(),
            )?,
            None,
        ),
    };
    let t2 = Instant::now();
    // 3. Tracking.
    let mut tracks: Vec<SourcedTrack> = match (&gt_ids, o.tracking) {
        (Some(ids), true) => tracks_from_ids(&detected, ids),
        _ => {
            let mut tp = p.track.clone();
            if let Some(f) = detected.first() {
                tp.frame_size_px = [f.width as f64, f.height as f64];
            }
            track_frames_sourced(&detected, &tp)
        }
    };
    // Frames that are no frames of this clip (another size, no pitch) keep no athlete, not
    // even one interpolated across them.
    if !unusable.is_empty() {
        for t in &mut tracks {
            let keep: Vec<bool> = t
                .track
                .points
                .iter()
                .map(|q| !unusable.contains(&q.frame))
                .collect();
            let mut k = keep.iter();
            t.track.points.retain(|_| *k.next().unwrap_or(&true));
            let mut k = keep.iter();
            t.sources.retain(|_| *k.next().unwrap_or(&true));
        }
        tracks.retain(|t| !t.track.points.is_empty());
    }
    let t3 = Instant::now();
    // 4. Identification.
    let evidence: Vec<Vec<DetectionEvidence>> =
        detected.iter().map(|d| d.evidence.clone()).collect();
    // Under the role oracle the team and jersey steps work with the true roles.
    let given_roles: Option<Vec<Role>> = gt.filter(|_| o.role).map(|g| {
        tracks
            .iter()
            .map(|t| {
                track_attributes(&t.track, g, o.tracking)
                    .map(|a| a.role)
                    .unwrap_or(Role::Player)
            })
            .collect()
    });
    identify_tracks(&mut tracks, &evidence, given_roles.as_deref(), &p.identify);
    let mut tracks: Vec<Track> = tracks.into_iter().map(|t| t.track).collect();
    if let Some(g) = gt {
        apply_attribute_oracles(&mut tracks, g, &o);
    }
    let t4 = Instant::now();
    Ok(ClipRun {
        frames: frames.len(),
        calibrated: cameras.iter().filter(|c| c.is_some()).count(),
        uncalibrated,
        detections: detected.iter().map(|d| d.detections.len()).sum(),
        tracks,
        times: StageTimes {
            calibration_s: (t1 - t0).as_secs_f64(),
            detection_s: (t2 - t1).as_secs_f64(),
            tracking_s: (t3 - t2).as_secs_f64(),
            identification_s: (t4 - t3).as_secs_f64(),
            evidence_thread_s: detected.iter().map(|d| d.evidence_s).sum(),
        },
    })
}

/// Tracks made of the annotated track ids (the tracking oracle).
fn tracks_from_ids(
    detected: &[DetectedFrame],
    ids: &[Vec<(u64, Option<PitchBox>)>],
) -> Vec<SourcedTrack> {
    let mut by_id: std::collections::BTreeMap<u64, SourcedTrack> = Default::default();
    for (i, (frame, frame_ids)) in detected.iter().zip(ids).enumerate() {
        for (k, (det, (id, pitch))) in frame.detections.iter().zip(frame_ids).enumerate() {
            let t = by_id.entry(*id).or_insert_with(|| SourcedTrack {
                track: Track {
                    track_id: *id,
                    attributes: Attributes::new(Role::Player, None, None),
                    points: Vec::new(),
                },
                sources: Vec::new(),
            });
            t.track.points.push(TrackPoint {
                frame: i as u32 + 1,
                image_box: Some(det.image_box),
                pitch: *pitch,
                confidence: Some(det.score),
            });
            t.sources.push(Some(k));
        }
    }
    by_id.into_values().collect()
}
