//! `--render` of `gsr run` and `gsr demo`: the minimap animation (frame with boxes, track ids,
//! team colours and numbers beside the top view of the pitch; ground-truth positions faint
//! where the clip has them) as an animated GIF, plus PNGs of chosen frames.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::calib::{stem_of, write_jpg, write_png};
use super::Failure;
use gsr::dataset::read_frame;
use gsr::pipeline::oracle::GroundTruth;
use gsr::render::minimap::{
    athlete_style, draw_minimap, side_by_side, FrameBox, GifWriter, MinimapDot, MinimapParams,
};
use gsr::render::overlay::draw_labelled_box;
use gsr::state::Track;

/// What to render.
#[derive(Debug, Clone)]
pub struct RenderOptions {
    /// Every `step`-th frame goes into the animation.
    pub step: usize,
    /// Frames (1-based) also written as PNG; empty: the first, middle and last.
    pub pngs: Vec<u32>,
    /// Frame rate of the clip (the animation plays at fps / step).
    pub fps: f64,
    /// Height of the animation, pixels.
    pub height_px: u32,
}

/// The boxes of the tracks at `frame` (1-based), in their team colours with their labels.
pub fn frame_boxes(tracks: &[Track], frame: u32) -> Vec<FrameBox> {
    tracks
        .iter()
        .filter_map(|t| {
            let b = t.points.iter().find(|p| p.frame == frame)?.image_box?;
            let (colour, label) = athlete_style(t.track_id, &t.attributes);
            Some(FrameBox {
                image_box: b,
                colour,
                label,
            })
        })
        .collect()
}

/// Writes every frame (frame `i + 1` is `frames[i]`) with the boxes `boxes_of(frame)` drawn on
/// it as `DIR/<stem>.jpg` (`--overlay` of `gsr run` and `gsr track`).
pub fn write_overlays(
    frames: &[PathBuf],
    dir: &Path,
    boxes_of: &(dyn Fn(u32) -> Vec<FrameBox> + Sync),
) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::Input(anyhow::anyhow!("cannot create {}: {e}", dir.display())))?;
    frames
        .par_iter()
        .enumerate()
        .map(|(i, f)| {
            let mut img = read_frame(f).map_err(|e| Failure::Input(e.into()))?;
            for b in boxes_of(i as u32 + 1) {
                draw_labelled_box(&mut img, &b.image_box, &b.label, b.colour);
            }
            write_jpg(&dir.join(format!("{}.jpg", stem_of(f))), &img)
        })
        .collect::<Result<Vec<()>, Failure>>()
        .map(|_| ())
}

/// The side-by-side image of frame `frame` (1-based).
fn compose(
    frame_file: &Path,
    frame: u32,
    tracks: &[Track],
    gt: Option<&GroundTruth>,
    map: &MinimapParams,
) -> Result<image::RgbImage, Failure> {
    let img = read_frame(frame_file).map_err(|e| Failure::Input(e.into()))?;
    let mut boxes = Vec::new();
    let mut dots = Vec::new();
    for t in tracks {
        let Some(pt) = t.points.iter().find(|p| p.frame == frame) else {
            continue;
        };
        let (colour, label) = athlete_style(t.track_id, &t.attributes);
        if let Some(b) = pt.image_box {
            boxes.push(FrameBox {
                image_box: b,
                colour,
                label,
            });
        }
        if let Some(p) = pt.pitch {
            dots.push(MinimapDot {
                x_m: p.bottom_middle.x_m,
                y_m: p.bottom_middle.y_m,
                colour,
                label: t.attributes.jersey.map(|j| j.value().to_string()),
                faint: false,
            });
        }
    }
    if let Some(f) = gt.and_then(|g| g.frames.get((frame as usize).checked_sub(1)?)) {
        for p in &f.persons {
            if let Some(q) = p.pitch {
                let (colour, _) = athlete_style(p.track_id, &p.attributes);
                dots.push(MinimapDot {
                    x_m: q.bottom_middle.x_m,
                    y_m: q.bottom_middle.y_m,
                    colour,
                    label: None,
                    faint: true,
                });
            }
        }
    }
    Ok(side_by_side(&img, &boxes, &draw_minimap(&dots, map)))
}

/// Writes `DIR/<name>.gif` and the PNGs `DIR/<name>_<frame, 6 digits>.png`; returns their paths.
pub fn render_clip(
    frames: &[PathBuf],
    tracks: &[Track],
    gt: Option<&GroundTruth>,
    dir: &Path,
    name: &str,
    o: &RenderOptions,
) -> Result<Vec<PathBuf>, Failure> {
    let n = frames.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::Input(anyhow::anyhow!("cannot create {}: {e}", dir.display())))?;
    let map = MinimapParams {
        height_px: o.height_px,
        ..MinimapParams::default()
    };
    let step = o.step.max(1);
    let picks: Vec<usize> = (0..n).step_by(step).collect();
    let gif = dir.join(format!("{name}.gif"));
    let gif_err = |e: std::io::Error| {
        Failure::Internal(anyhow::anyhow!("cannot write {}: {e}", gif.display()))
    };
    let mut writer = GifWriter::create(&gif, o.fps / step as f64).map_err(gif_err)?;
    // Composed in parallel a chunk at a time, encoded in order: memory stays bounded.
    for chunk in picks.chunks(2 * rayon::current_num_threads().max(1)) {
        let images: Vec<image::RgbImage> = chunk
            .par_iter()
            .map(|&i| compose(&frames[i], i as u32 + 1, tracks, gt, &map))
            .collect::<Result<_, _>>()?;
        for img in &images {
            writer.add(img).map_err(gif_err)?;
        }
    }
    writer.finish().map_err(gif_err)?;
    let mut written = vec![gif];
    let pngs: Vec<u32> = if o.pngs.is_empty() {
        let mut v = vec![1, (n as u32).div_ceil(2), n as u32];
        v.dedup();
        v
    } else {
        o.pngs.clone()
    };
    let big = MinimapParams {
        height_px: 720,
        ..MinimapParams::default()
    };
    for f in pngs {
        if f == 0 || f as usize > n {
            return Err(Failure::Input(anyhow::anyhow!(
                "--render-frames: frame {f} is not in the clip (1..={n})"
            )));
        }
        let img = compose(&frames[f as usize - 1], f, tracks, gt, &big)?;
        let path = dir.join(format!("{name}_{f:06}.png"));
        write_png(&path, &img)?;
        written.push(path);
    }
    Ok(written)
}
