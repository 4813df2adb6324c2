//! Set-up the benches share: one synthetic broadcast clip rendered into a temporary folder, and
//! its frames decoded by number.

use std::path::{Path, PathBuf};

use gsr::synth::clip::{synth_clip, SynthParams};
use image::RgbImage;

/// Renders `frames` frames of the default (broadcast) preset, seed 5: the temporary folder
/// (dropping it deletes the clip) and the sequence folder inside it.
pub fn broadcast_clip(frames: u32) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let p = SynthParams {
        frames,
        seed: 5,
        ..SynthParams::default()
    };
    synth_clip(dir.path(), &p, &|_| {}).expect("render");
    let seq = dir.path().join("valid/SNGS-001");
    (dir, seq)
}

/// Frame `n` (1-based) of the sequence folder `seq` (`img1/{n:06}.jpg`), decoded.
pub fn frame(seq: &Path, n: u32) -> RgbImage {
    image::open(seq.join(format!("img1/{n:06}.jpg")))
        .expect("frame")
        .to_rgb8()
}
