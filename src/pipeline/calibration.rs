//! Calibration of a clip given as frame files: frames decoded and analysed in parallel (each
//! image dropped once its marking evidence is taken), the grass model fitted on nine frames
//! spread over the clip, then the per-clip calibration.

use std::path::PathBuf;

use rayon::prelude::*;

use crate::calib::{calibrate_clip, CalibParams, FrameCalib, FrameEvidence};
use crate::dataset::{read_frame, DatasetError};
use crate::field::{
    analyse_frame, FieldParams, GrassModel, GrassParams, OverlayMask, OverlayParams,
};
use crate::geom::Camera;

/// The stored size of each frame (header reads only), naming a frame that cannot be read.
fn frame_sizes(frames: &[PathBuf]) -> Result<Vec<(u32, u32)>, DatasetError> {
    frames
        .par_iter()
        .map(|f| {
            image::image_dimensions(f).map_err(|e| DatasetError::Invalid {
                file: f.clone(),
                path: "image".into(),
                reason: e.to_string(),
            })
        })
        .collect()
}

/// The frame size of a clip: the most common size among its frames (header reads only; ties go
/// to the size met first), so that one odd frame, even the first, does not set it.
pub fn clip_frame_size(frames: &[PathBuf]) -> Result<(u32, u32), DatasetError> {
    let sizes = frame_sizes(frames)?;
    let mut counts: Vec<((u32, u32), usize)> = Vec::new();
    for s in &sizes {
        match counts.iter_mut().find(|c| c.0 == *s) {
            Some(c) => c.1 += 1,
            None => counts.push((*s, 1)),
        }
    }
    // max_by_key keeps the last of equal maxima: searched from the end, that is the first met.
    counts
        .iter()
        .rev()
        .max_by_key(|c| c.1)
        .map(|c| c.0)
        .ok_or_else(|| DatasetError::Invalid {
            file: PathBuf::new(),
            path: "frames".into(),
            reason: "no frames".into(),
        })
}

/// Why a frame of a clip cannot have a camera at all, whatever its neighbours have: another
/// size than the clip's ([`clip_frame_size`]), or no field in it (the field analysis finds
/// none under `FieldParams::min_field_share` of the image, 3% by default: an all-black or
/// blank frame, a graphic, a replay wipe): there is no pitch to put athletes on.
fn unusable_frame(
    size: (u32, u32),
    clip_size: (u32, u32),
    field_fraction: f32,
    min_field_share: f32,
) -> Option<String> {
    if size != clip_size {
        return Some(format!(
            "frame size {}x{} differs from the clip's {}x{} (the size of most of its frames)",
            size.0, size.1, clip_size.0, clip_size.1
        ));
    }
    (field_fraction <= 0.0).then(|| {
        format!(
            "no pitch in the frame (no field mask: under {:.0}% of the image has the grass colour)",
            100.0 * min_field_share
        )
    })
}

/// How the frames are read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameOptions {
    /// The frames are resampled to this display aspect (width / height) before calibration,
    /// for frames stored squashed (e.g. 16:9 broadcast stretched to 512x512); the cameras are
    /// converted back to the stored pixels (then with unequal focal lengths). None: detected
    /// for frames whose stored aspect is no standard one ([`crate::calib::aspect`]), as stored
    /// otherwise.
    pub display_aspect: Option<f64>,
    /// The frames are unrelated images, not a clip: each gets its own grass model and camera
    /// search, with no tracking, clip position or smoothing.
    pub independent: bool,
}

/// One calibrated frame with the size of the stored image.
#[derive(Debug, Clone)]
pub struct CalibratedFrame {
    /// Calibration of the (possibly resampled) frame that was analysed.
    pub calib: FrameCalib,
    pub source_width: u32,
    pub source_height: u32,
    /// Why this frame of a clip can have no camera and no athletes at all (another size than
    /// the clip's, no pitch in it); None for a frame of the clip.
    pub unusable: Option<String>,
    /// The display aspect the frame was resampled to (given or detected); None: as stored.
    pub display_aspect: Option<f64>,
}

impl CalibratedFrame {
    /// The SoccerNet camera for the stored image's pixels (None when rejected).
    pub fn camera(&self) -> Option<Camera> {
        self.calib.camera.map(|c| self.to_source(c.to_camera()))
    }

    /// The refused camera of a rejected frame, for overlays.
    pub fn refused_camera(&self) -> Option<Camera> {
        self.calib.refused.map(|c| self.to_source(c.to_camera()))
    }

    /// How much wider than tall a stored pixel is on the display: the display aspect over
    /// the stored one (16/9 for a 16:9 frame stored at 1280x1280), 1 when not resampled.
    pub fn pixel_aspect(&self) -> f64 {
        pixel_aspect_of(self.display_aspect, self.source_width, self.source_height)
    }

    fn to_source(&self, cam: Camera) -> Camera {
        cam.rescaled(
            self.source_width as f64 / self.calib.width as f64,
            self.source_height as f64 / self.calib.height as f64,
        )
    }
}

/// How much wider than tall a pixel of a `width` x `height` image is when it is shown at
/// `display_aspect` (width over height): display over stored aspect; 1 without one or for a
/// degenerate size.
pub fn pixel_aspect_of(display_aspect: Option<f64>, width: u32, height: u32) -> f64 {
    match display_aspect {
        Some(a) if width > 0 && height > 0 => {
            let pa = a * height as f64 / width as f64;
            if pa.is_finite() && pa > 0.0 {
                pa
            } else {
                1.0
            }
        }
        _ => 1.0,
    }
}

/// Resamples to the display aspect, enlarging the short side (shrinking the long one loses
/// the thin markings). A width above `work_width_px` that is not a multiple of it is enlarged
/// to the next multiple: the field stage works on an integer box-downscale of at most that
/// width, and 1138 px would otherwise be worked at 569.
fn to_display_aspect(
    img: image::RgbImage,
    aspect: Option<f64>,
    work_width_px: u32,
) -> image::RgbImage {
    let Some(a) = aspect.filter(|a| a.is_finite() && *a > 0.0) else {
        return img;
    };
    let (w, h) = (img.width() as f64, img.height() as f64);
    let (mut nw, mut nh) = if w / h < a {
        ((h * a).round(), h)
    } else {
        (w, (w / a).round())
    };
    let ww = f64::from(work_width_px.max(1));
    if nw > ww && (nw / ww).fract() != 0.0 {
        let k = (nw / ww).ceil() * ww / nw;
        nw = (nw * k).round();
        nh = (nh * k).round();
    }
    if (nw as u32, nh as u32) == (img.width(), img.height()) {
        return img;
    }
    image::imageops::resize(
        &img,
        nw as u32,
        nh as u32,
        image::imageops::FilterType::Triangle,
    )
}

/// The display aspect of frames stored in a non-standard aspect, from the marking evidence of
/// `samples` (stored pixels, each with its own grass model); None for standard frames or when
/// the stored pixels explain the markings best ([`crate::calib::aspect`]).
pub fn detect_aspect(samples: &[image::RgbImage], p: &CalibParams) -> Option<f64> {
    use crate::calib::aspect::{aspect_costs, choose_aspect, needs_aspect_test};
    let first = samples.first()?;
    if !needs_aspect_test(first.width(), first.height(), &p.aspect) {
        return None;
    }
    let costs: Vec<Vec<f64>> = samples
        .par_iter()
        .filter_map(|img| {
            let grass = GrassModel::fit(&[img], &GrassParams::default()).ok()?;
            Some(aspect_costs(&FrameEvidence::of_image(img, &grass, p), p))
        })
        .collect();
    let n = 1 + p.aspect.candidates.len();
    let total: Vec<f64> = (0..n)
        .map(|k| costs.iter().map(|c| c[k]).sum::<f64>())
        .collect();
    if costs.is_empty() {
        // No grass in any sample: nothing to measure; the common broadcast aspect.
        return p.aspect.candidates.first().copied();
    }
    choose_aspect(&total, &p.aspect)
}

/// The display aspect of independent frames, per stored size: the flag's when given, else
/// detected once per size on up to nine frames of that size spread over the list (frames of
/// one folder stored alike were squashed alike; one frame alone decides poorly).
fn independent_aspects(
    frames: &[PathBuf],
    given: Option<f64>,
    p: &CalibParams,
) -> Result<std::collections::HashMap<(u32, u32), Option<f64>>, DatasetError> {
    let sizes = frame_sizes(frames)?;
    let mut out = std::collections::HashMap::new();
    for (i, size) in sizes.iter().enumerate() {
        if out.contains_key(size) {
            continue;
        }
        let aspect = match given {
            Some(a) => Some(a),
            None if !crate::calib::aspect::needs_aspect_test(size.0, size.1, &p.aspect) => None,
            None => {
                let same: Vec<usize> = (i..frames.len()).filter(|&k| sizes[k] == *size).collect();
                let mut picks: Vec<usize> =
                    (0..9).map(|j| same[j * (same.len() - 1) / 8]).collect();
                picks.dedup();
                let samples: Vec<image::RgbImage> = picks
                    .par_iter()
                    .map(|&k| read_frame(&frames[k]))
                    .collect::<Result<_, _>>()?;
                detect_aspect(&samples, p)
            }
        };
        out.insert(*size, aspect);
    }
    Ok(out)
}

/// Nine frames spread over the clip (fewer for short clips), decoded for the grass model.
fn grass_samples(
    frames: &[PathBuf],
    display_aspect: Option<f64>,
    work_width_px: u32,
) -> Result<Vec<image::RgbImage>, DatasetError> {
    let n = frames.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut picks: Vec<usize> = (0..9).map(|i| i * (n - 1) / 8).collect();
    picks.dedup();
    picks
        .par_iter()
        .map(|&i| {
            read_frame(&frames[i]).map(|f| to_display_aspect(f, display_aspect, work_width_px))
        })
        .collect()
}

/// The grass model of a clip from nine frames spread over it, as [`calibrate_clip_files`]
/// fits it, and the clip's broadcast graphics ([`OverlayMask`]) from the same frames (None:
/// no grass in them, or no frames; no graphics found).
pub fn fit_clip_backdrop(
    frames: &[PathBuf],
    display_aspect: Option<f64>,
) -> Result<(Option<GrassModel>, Option<OverlayMask>), DatasetError> {
    let samples = grass_samples(frames, display_aspect, FieldParams::default().work_width_px)?;
    if samples.is_empty() {
        return Ok((None, None));
    }
    let refs: Vec<&image::RgbImage> = samples.iter().collect();
    let grass = GrassModel::fit(&refs, &GrassParams::default()).ok();
    let overlay = grass
        .as_ref()
        .and_then(|g| OverlayMask::fit(&refs, g, &OverlayParams::default()));
    Ok((grass, overlay))
}

/// A calibrated clip: its frames and the grass model fitted on it (None for independent
/// frames, which each have their own, or a clip without grass).
#[derive(Debug, Clone)]
pub struct CalibratedClip {
    pub frames: Vec<CalibratedFrame>,
    pub grass: Option<GrassModel>,
    /// The clip's broadcast graphics, from the grass model's sample frames (None: none found,
    /// or the picture did not move enough to tell).
    pub overlay: Option<OverlayMask>,
}

/// Calibrates the frames of one clip (in order). `progress(n)` is called with the number of
/// frames analysed so far. A frame that cannot be decoded is an error naming it; a clip without
/// grass gives every frame a rejection.
pub fn calibrate_files(
    frames: &[PathBuf],
    p: &CalibParams,
    options: FrameOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<CalibratedFrame>, DatasetError> {
    calibrate_clip_files(frames, p, options, progress).map(|c| c.frames)
}

/// [`calibrate_files`], also returning the clip's grass model.
pub fn calibrate_clip_files(
    frames: &[PathBuf],
    p: &CalibParams,
    options: FrameOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<CalibratedClip, DatasetError> {
    let clip = |frames: Vec<CalibratedFrame>, grass: Option<GrassModel>| CalibratedClip {
        frames,
        grass,
        overlay: None,
    };
    if frames.is_empty() {
        return Ok(clip(Vec::new(), None));
    }
    if options.independent {
        let aspects = independent_aspects(frames, options.display_aspect, p)?;
        let done = std::sync::atomic::AtomicU64::new(0);
        return frames
            .par_iter()
            .map(|f| {
                let stored = read_frame(f)?;
                let (sw, sh) = (stored.width(), stored.height());
                let aspect = aspects.get(&(sw, sh)).copied().flatten();
                let img = to_display_aspect(stored, aspect, p.field.work_width_px);
                let calib = crate::calib::calibrate_image(&img, p);
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                Ok(CalibratedFrame {
                    calib,
                    source_width: sw,
                    source_height: sh,
                    unusable: None,
                    display_aspect: aspect,
                })
            })
            .collect::<Result<_, _>>()
            .map(|f| clip(f, None));
    }
    let (samples, aspect) = match options.display_aspect {
        Some(a) => (
            grass_samples(frames, Some(a), p.field.work_width_px)?,
            Some(a),
        ),
        None => {
            let stored = grass_samples(frames, None, p.field.work_width_px)?;
            match detect_aspect(&stored, p) {
                Some(a) => (
                    stored
                        .into_iter()
                        .map(|f| to_display_aspect(f, Some(a), p.field.work_width_px))
                        .collect(),
                    Some(a),
                ),
                None => (stored, None),
            }
        }
    };
    let refs: Vec<&image::RgbImage> = samples.iter().collect();
    let grass = match GrassModel::fit(&refs, &GrassParams::default()) {
        Ok(g) => g,
        Err(e) => {
            let reason = format!("no pitch: {e}");
            return frames
                .par_iter()
                .map(|f| {
                    let (sw, sh) =
                        image::image_dimensions(f).map_err(|e| DatasetError::Invalid {
                            file: f.clone(),
                            path: "image".into(),
                            reason: e.to_string(),
                        })?;
                    let (w, h) = samples
                        .first()
                        .map(|s| (s.width(), s.height()))
                        .unwrap_or((sw, sh));
                    Ok(CalibratedFrame {
                        calib: FrameCalib::rejected(w, h, reason.clone()),
                        source_width: sw,
                        source_height: sh,
                        unusable: None,
                        display_aspect: aspect,
                    })
                })
                .collect::<Result<_, _>>()
                .map(|f| clip(f, None));
        }
    };
    let overlay = OverlayMask::fit(&refs, &grass, &OverlayParams::default());
    drop(refs);
    drop(samples);
    let done = std::sync::atomic::AtomicU64::new(0);
    let clip_size = clip_frame_size(frames)?;
    type Analysed = (FrameEvidence, (u32, u32), Option<String>);
    let evidence: Vec<Analysed> = frames
        .par_iter()
        .map(|f| {
            let stored = read_frame(f)?;
            let size = (stored.width(), stored.height());
            let img = to_display_aspect(stored, aspect, p.field.work_width_px);
            let markings = analyse_frame(&img, &grass, &p.field);
            let unusable = unusable_frame(
                size,
                clip_size,
                markings.field_fraction,
                p.field.min_field_share,
            );
            let ev = if unusable.is_some() {
                // Evidence that can carry no camera, so that the clip's tracking, smoothing
                // and filling never lean on this frame.
                FrameEvidence {
                    width: img.width(),
                    height: img.height(),
                    groups: Vec::new(),
                    points: Vec::new(),
                    field: Vec::new(),
                }
            } else {
                FrameEvidence::from_markings(&markings, &p.clip)
            };
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            Ok((ev, size, unusable))
        })
        .collect::<Result<_, DatasetError>>()?;
    let mut ev_list = Vec::with_capacity(evidence.len());
    let mut rest = Vec::with_capacity(evidence.len());
    for (ev, size, unusable) in evidence {
        ev_list.push(ev);
        rest.push((size, unusable));
    }
    let frames = calibrate_clip(&ev_list, p)
        .into_iter()
        .zip(rest)
        .map(|(calib, ((w, h), unusable))| CalibratedFrame {
            calib: match &unusable {
                // Not even a camera interpolated from the neighbours.
                Some(reason) => FrameCalib::rejected(calib.width, calib.height, reason.clone()),
                None => calib,
            },
            source_width: w,
            source_height: h,
            unusable,
            display_aspect: aspect,
        })
        .collect();
    Ok(CalibratedClip {
        overlay,
        ..clip(frames, Some(grass))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clip_size_is_the_most_common_one_and_ties_go_to_the_first() {
        let d = std::env::temp_dir().join(format!("gsr-clipsize-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let write = |name: &str, w: u32, h: u32| {
            let f = d.join(name);
            image::RgbImage::new(w, h).save(&f).unwrap();
            f
        };
        let odd = write("a.png", 32, 18);
        let b1 = write("b.png", 64, 36);
        let b2 = write("c.png", 64, 36);
        assert_eq!(
            clip_frame_size(&[odd.clone(), b1.clone(), b2]).unwrap(),
            (64, 36)
        );
        assert_eq!(
            clip_frame_size(&[odd.clone(), b1.clone()]).unwrap(),
            (32, 18)
        );
        assert_eq!(clip_frame_size(&[b1, odd]).unwrap(), (64, 36));
        assert!(clip_frame_size(&[d.join("missing.png")]).is_err());
        let _ = std::fs::remove_dir_all(&d);
    }
}
