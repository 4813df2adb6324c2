//! Calibration of a clip given as frame files: frames decoded and analysed in parallel (each
//! image dropped once its marking evidence is taken), the grass model fitted on the first,
//! middle and last frames, then the per-clip calibration.

use std::path::PathBuf;

use rayon::prelude::*;

use crate::calib::{calibrate_clip, CalibParams, FrameCalib, FrameEvidence};
use crate::dataset::{read_frame, DatasetError};
use crate::field::{GrassModel, GrassParams};

/// Calibrates the frames of one clip (in order). `progress(n)` is called with the number of
/// frames analysed so far. A frame that cannot be decoded is an error naming it; a clip without
/// grass gives every frame a rejection.
pub fn calibrate_files(
    frames: &[PathBuf],
    p: &CalibParams,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<FrameCalib>, DatasetError> {
    if frames.is_empty() {
        return Ok(Vec::new());
    }
    let picks: Vec<usize> = {
        let mut v = vec![0, frames.len() / 2, frames.len() - 1];
        v.dedup();
        v
    };
    let samples: Vec<image::RgbImage> = picks
        .par_iter()
        .map(|&i| read_frame(&frames[i]))
        .collect::<Result<_, _>>()?;
    let refs: Vec<&image::RgbImage> = samples.iter().collect();
    let grass = match GrassModel::fit(&refs, &GrassParams::default()) {
        Ok(g) => g,
        Err(e) => {
            let reason = format!("no pitch: {e}");
            return Ok(samples
                .first()
                .map(|s| (s.width(), s.height()))
                .into_iter()
                .cycle()
                .take(frames.len())
                .map(|(w, h)| FrameCalib {
                    width: w,
                    height: h,
                    status: crate::calib::FrameStatus::Rejected {
                        reason: reason.clone(),
                    },
                    camera: None,
                    refused: None,
                    rms_px: None,
                    n_classes: 0,
                    inliers: 0,
                })
                .collect());
        }
    };
    drop(refs);
    drop(samples);
    let done = std::sync::atomic::AtomicU64::new(0);
    let evidence: Vec<FrameEvidence> = frames
        .par_iter()
        .map(|f| {
            let img = read_frame(f)?;
            let ev = FrameEvidence::of_image(&img, &grass, p);
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            Ok(ev)
        })
        .collect::<Result<_, DatasetError>>()?;
    Ok(calibrate_clip(&evidence, p))
}
