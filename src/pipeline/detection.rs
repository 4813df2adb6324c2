//! Detection and tracking of a clip given as frame files: frames decoded and searched for
//! athletes in parallel with the clip's cameras, then the tracker over the clip.

use std::path::PathBuf;

use rayon::prelude::*;

use super::calibration::CalibratedClip;
use super::identification::{DetectionEvidence, Observer, SourcedTrack};
use crate::dataset::{read_frame, DatasetError};
use crate::detect::{pixel_aspect, AthleteDetection, ClipDetector, DetectParams};
use crate::field::{GrassModel, GrassParams};
use crate::geom::{Camera, ImageBox, PitchBox, PitchPoint};
use crate::state::{Attributes, Role, Track, TrackPoint};
use crate::track::{track_clip, FrameDetections, TrackDetection, TrackParams};

/// The detections of one frame with the camera they were made with.
#[derive(Debug, Clone)]
pub struct DetectedFrame {
    pub width: u32,
    pub height: u32,
    /// The frame's camera for the stored pixels (None: not calibrated).
    pub camera: Option<Camera>,
    pub detections: Vec<AthleteDetection>,
    /// What each detection shows for identification (same order; empty when not observed).
    pub evidence: Vec<DetectionEvidence>,
    /// Thread time spent taking `evidence` (kit colours, number reads), seconds.
    pub evidence_s: f64,
}

/// Detects the athletes of every frame of a calibrated clip (`clip` must be the calibration of
/// exactly these frames). Frames of a clip share its grass model; independent frames (or a
/// clip without one) fit their own, and a frame without grass has no detections.
/// `progress(n)` gets the number of frames done.
pub fn detect_files(
    frames: &[PathBuf],
    clip: &CalibratedClip,
    params: &DetectParams,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<DetectedFrame>, DatasetError> {
    detect_clip(frames, clip, params, None, progress)
}

/// [`detect_files`] that also takes the identification evidence of every detection (kit
/// colours against the clip's grass model, or a frame's own for independent frames, and a read
/// number) from the same decoded frame.
pub fn detect_and_observe_files(
    frames: &[PathBuf],
    clip: &CalibratedClip,
    params: &DetectParams,
    identify: &crate::identify::IdentifyParams,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<DetectedFrame>, DatasetError> {
    let observer = Observer::new(clip.grass.as_ref(), identify).with_overlay(clip.overlay.as_ref());
    detect_clip(frames, clip, params, Some(&observer), progress)
}

fn detect_clip(
    frames: &[PathBuf],
    clip: &CalibratedClip,
    params: &DetectParams,
    observer: Option<&Observer>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<DetectedFrame>, DatasetError> {
    if frames.len() != clip.frames.len() {
        return Err(DatasetError::Invalid {
            file: frames.first().cloned().unwrap_or_default(),
            path: "frames".into(),
            reason: format!(
                "{} frames but {} calibrations: the calibration is of another clip",
                frames.len(),
                clip.frames.len()
            ),
        });
    }
    let cameras: Vec<Option<Camera>> = clip.frames.iter().map(|f| f.camera()).collect();
    let aspects: Vec<f64> = clip.frames.iter().map(|f| f.pixel_aspect()).collect();
    detect_files_with(
        frames,
        &cameras,
        Some(&aspects),
        clip.grass.as_ref(),
        params,
        observer,
        progress,
    )
}

/// [`detect_files`] with the cameras given per frame (`cameras[i]` for `frames[i]`), the
/// display width over height of a stored pixel per frame (None: the camera's, square without
/// one; see [`ClipDetector::detect_with_aspect`]) and the clip's grass model (None: each frame
/// fits its own), and, with an `observer`, the identification evidence of every detection
/// taken from the same decoded frame.
pub fn detect_files_with(
    frames: &[PathBuf],
    cameras: &[Option<Camera>],
    pixel_aspects: Option<&[f64]>,
    grass: Option<&GrassModel>,
    params: &DetectParams,
    observer: Option<&Observer>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<DetectedFrame>, DatasetError> {
    if frames.len() != cameras.len() {
        return Err(DatasetError::Invalid {
            file: frames.first().cloned().unwrap_or_default(),
            path: "frames".into(),
            reason: format!(
                "{} frames but {} cameras: the cameras are of another clip",
                frames.len(),
                cameras.len()
            ),
        });
    }
    let shared = grass.map(|g| ClipDetector::new(g.clone(), params.clone()));
    let done = std::sync::atomic::AtomicU64::new(0);
    // In a clip, a frame of another size than most is no frame of that clip: no athletes (its
    // calibration says why).
    let clip_size = match (&shared, frames.is_empty()) {
        (Some(_), false) => Some(super::calibration::clip_frame_size(frames)?),
        _ => None,
    };
    frames
        .par_iter()
        .zip(cameras.par_iter())
        .enumerate()
        .map(|(i, (f, camera))| {
            let img = read_frame(f)?;
            let pa = pixel_aspects
                .and_then(|a| a.get(i).copied())
                .or(camera.as_ref().map(pixel_aspect))
                .unwrap_or(1.0);
            let foreign = clip_size.is_some_and(|s| s != (img.width(), img.height()));
            // A frame without a shared grass model fits its own (kept for its kit colours).
            let (detections, own_grass) = match &shared {
                _ if foreign => (Vec::new(), None),
                Some(d) => (d.detect_with_aspect(&img, camera.as_ref(), pa), None),
                None => match GrassModel::fit(&[&img], &GrassParams::default()) {
                    Ok(g) => (
                        ClipDetector::new(g.clone(), params.clone()).detect_with_aspect(
                            &img,
                            camera.as_ref(),
                            pa,
                        ),
                        Some(g),
                    ),
                    Err(_) => (Vec::new(), None),
                },
            };
            let t_evidence = std::time::Instant::now();
            let evidence = observer
                .map(|o| {
                    let boxes: Vec<ImageBox> = detections.iter().map(|d| d.image_box).collect();
                    match &own_grass {
                        Some(g) => o.observe_with_grass(&img, &boxes, g),
                        None => o.observe(&img, &boxes),
                    }
                })
                .unwrap_or_default();
            let evidence_s = t_evidence.elapsed().as_secs_f64();
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            Ok(DetectedFrame {
                width: img.width(),
                height: img.height(),
                camera: camera.clone(),
                detections,
                evidence,
                evidence_s,
            })
        })
        .collect()
}

/// The tracker's input for a clip: frame numbers 1, 2, ... in order.
pub fn tracker_input(frames: &[DetectedFrame]) -> Vec<FrameDetections> {
    frames
        .iter()
        .enumerate()
        .map(|(i, f)| FrameDetections {
            frame: i as u32 + 1,
            detections: f
                .detections
                .iter()
                .map(|d| TrackDetection {
                    image_box: d.image_box,
                    score: d.score,
                    pitch_m: d.pitch.map(|p| [p.x_m, p.y_m]),
                    appearance: d.appearance.clone(),
                })
                .collect(),
            pitch_to_image: f
                .camera
                .as_ref()
                .and_then(|c| c.ground_homography().ok())
                .map(|h| h.to_row_major()),
        })
        .collect()
}

/// Tracks the athletes of a detected clip (frames numbered 1, 2, ... in order; the clip's
/// frames are assumed to share the first frame's size). Every track is a player with no team
/// or number (identification is a later stage); points of frames without a camera have no
/// pitch box.
pub fn track_frames(frames: &[DetectedFrame], params: &TrackParams) -> Vec<Track> {
    track_frames_sourced(frames, params)
        .into_iter()
        .map(|t| t.track)
        .collect()
}

/// [`track_frames`], keeping for every point the index of its detection in its frame.
pub fn track_frames_sourced(frames: &[DetectedFrame], params: &TrackParams) -> Vec<SourcedTrack> {
    let mut p = params.clone();
    if let Some(f) = frames.first() {
        p.frame_size_px = [f.width as f64, f.height as f64];
    }
    let input = tracker_input(frames);
    track_clip(&input, &p)
        .into_iter()
        .map(|t| SourcedTrack {
            sources: t.points.iter().map(|p| p.detection).collect(),
            track: Track {
                track_id: t.id,
                attributes: Attributes::new(Role::Player, None, None),
                points: t
                    .points
                    .iter()
                    .map(|pt| {
                        let cam = (pt.frame as usize)
                            .checked_sub(1)
                            .and_then(|i| frames.get(i))
                            .and_then(|f| f.camera.as_ref());
                        let b = pt.image_box;
                        let ground = |u: f64, v: f64| {
                            cam.and_then(|c| c.pixel_to_ground(u, v))
                                .map(|(x, y)| PitchPoint::new(x, y))
                        };
                        let pitch = cam.and_then(|_| {
                            let middle = pt
                                .pitch_m
                                .map(|p| PitchPoint::new(p[0], p[1]))
                                .or_else(|| ground(b.x_px + 0.5 * b.w_px, b.y_px + b.h_px))?;
                            Some(PitchBox {
                                bottom_left: ground(b.x_px, b.y_px + b.h_px).unwrap_or(middle),
                                bottom_middle: middle,
                                bottom_right: ground(b.x_px + b.w_px, b.y_px + b.h_px)
                                    .unwrap_or(middle),
                            })
                        });
                        TrackPoint {
                            frame: pt.frame,
                            image_box: Some(b),
                            pitch,
                            confidence: Some(pt.score),
                        }
                    })
                    .collect(),
            },
        })
        .collect()
}
