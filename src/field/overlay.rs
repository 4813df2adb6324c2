//! Broadcast graphics (score bug, clock, channel logo): the parts of the picture that stay put
//! while the camera moves. Athletes passing under them show the graphic's colours, not their
//! kit's, so identification takes no evidence from a box they cover.
//!
//! Method: frames spread over a clip, at one size, are cut into square blocks; a block is
//! graphics when its mean colour is the same in every frame (within `max_change_rgb` of the
//! per-block median, each channel) and it is never mostly grass. The mask is only trusted when
//! the picture moved: most blocks must change between frames, and the static non-grass blocks
//! must be a small share of the frame (a camera that holds still leaves stands and boards
//! static too). The mask is grown by one block and kept in image fractions, so it applies to
//! frames of any resolution or pixel aspect.

use image::RgbImage;

use super::GrassModel;
use crate::geom::ImageBox;

/// Settings of [`OverlayMask::fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayParams {
    /// Block side, pixels of the frames given to `fit`.
    /// Default: `8`.
    pub block_px: u32,
    /// Largest change of a graphics block's mean colour from its median over the frames, per
    /// channel (sRGB, 0-255).
    /// Default: `6.0`.
    pub max_change_rgb: f32,
    /// A block at least this share grass (by the clip's grass model) in some frame is pitch.
    /// Default: `0.5`.
    pub max_grass_share: f64,
    /// Fewest frames to tell graphics from a picture that did not move.
    /// Default: `4`.
    pub min_frames: usize,
    /// Least share of blocks that must change for the picture to count as moving.
    /// Default: `0.5`.
    pub min_moving_share: f64,
    /// Largest share of the frame graphics may cover; beyond it the mask is not trusted.
    /// Default: `0.12`.
    pub max_share: f64,
}

impl Default for OverlayParams {
    fn default() -> Self {
        OverlayParams {
            block_px: 8,
            max_change_rgb: 6.0,
            max_grass_share: 0.5,
            min_frames: 4,
            min_moving_share: 0.5,
            max_share: 0.12,
        }
    }
}

/// Which blocks of the picture are broadcast graphics.
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayMask {
    cols: usize,
    rows: usize,
    graphics: Vec<bool>,
}

impl OverlayMask {
    /// The graphics of the frames `frames` (one size; frames of another size are ignored);
    /// None when there are too few frames, the picture did not move, or no block is graphics.
    pub fn fit(frames: &[&RgbImage], grass: &GrassModel, p: &OverlayParams) -> Option<Self> {
        let first = frames.first()?;
        let (w, h) = (first.width(), first.height());
        let frames: Vec<&&RgbImage> = frames
            .iter()
            .filter(|f| f.width() == w && f.height() == h)
            .collect();
        let bs = p.block_px.max(1);
        let (cols, rows) = ((w / bs) as usize, (h / bs) as usize);
        if frames.len() < p.min_frames.max(2) || cols == 0 || rows == 0 {
            return None;
        }
        // Per frame and block: mean colour and grass share.
        let stats: Vec<Vec<([f32; 3], f64)>> = frames
            .iter()
            .map(|img| {
                let mut out = Vec::with_capacity(cols * rows);
                for by in 0..rows as u32 {
                    for bx in 0..cols as u32 {
                        let (mut s, mut grass_px) = ([0f32; 3], 0usize);
                        for y in by * bs..(by + 1) * bs {
                            for x in bx * bs..(bx + 1) * bs {
                                let q = img.get_pixel(x, y).0;
                                (0..3).for_each(|k| s[k] += q[k] as f32);
                                grass_px += usize::from(grass.is_grass(q));
                            }
                        }
                        let n = (bs * bs) as f32;
                        out.push((s.map(|v| v / n), grass_px as f64 / n as f64));
                    }
                }
                out
            })
            .collect();
        let mut graphics = vec![false; cols * rows];
        let mut moving = 0usize;
        for (i, g) in graphics.iter_mut().enumerate() {
            let mut change = 0f32;
            for k in 0..3 {
                let mut v: Vec<f32> = stats.iter().map(|f| f[i].0[k]).collect();
                v.sort_by(f32::total_cmp);
                let med = v[v.len() / 2];
                change = v.iter().fold(change, |m, x| m.max((x - med).abs()));
            }
            let pitch = stats.iter().any(|f| f[i].1 >= p.max_grass_share);
            if change > p.max_change_rgb {
                moving += 1;
            } else if !pitch {
                *g = true;
            }
        }
        let n = (cols * rows) as f64;
        let found = graphics.iter().filter(|&&g| g).count();
        if (moving as f64) < p.min_moving_share * n || found == 0 || found as f64 > p.max_share * n
        {
            return None;
        }
        // Grow by one block: the graphic's edge blocks are part static, part picture.
        let mut grown = graphics.clone();
        for r in 0..rows {
            for c in 0..cols {
                if !graphics[r * cols + c] {
                    continue;
                }
                for rr in r.saturating_sub(1)..=(r + 1).min(rows - 1) {
                    for cc in c.saturating_sub(1)..=(c + 1).min(cols - 1) {
                        grown[rr * cols + cc] = true;
                    }
                }
            }
        }
        Some(OverlayMask {
            cols,
            rows,
            graphics: grown,
        })
    }

    /// Share of the picture the graphics cover.
    pub fn share(&self) -> f64 {
        self.graphics.iter().filter(|&&g| g).count() as f64 / self.graphics.len().max(1) as f64
    }

    /// Share of box `b` (pixels of a frame `width_px x height_px`) under graphics.
    pub fn covered_share(&self, b: &ImageBox, width_px: u32, height_px: u32) -> f64 {
        let area = b.w_px * b.h_px;
        if area.is_nan() || area <= 0.0 || width_px == 0 || height_px == 0 {
            return 0.0;
        }
        let (cw, ch) = (
            width_px as f64 / self.cols as f64,
            height_px as f64 / self.rows as f64,
        );
        let c0 = ((b.x_px / cw).floor().max(0.0) as usize).min(self.cols);
        let c1 = (((b.x_px + b.w_px) / cw).ceil().max(0.0) as usize).min(self.cols);
        let r0 = ((b.y_px / ch).floor().max(0.0) as usize).min(self.rows);
        let r1 = (((b.y_px + b.h_px) / ch).ceil().max(0.0) as usize).min(self.rows);
        let mut covered = 0.0;
        for r in r0..r1 {
            for c in c0..c1 {
                if !self.graphics[r * self.cols + c] {
                    continue;
                }
                let w = ((c + 1) as f64 * cw).min(b.x_px + b.w_px) - (c as f64 * cw).max(b.x_px);
                let h = ((r + 1) as f64 * ch).min(b.y_px + b.h_px) - (r as f64 * ch).max(b.y_px);
                covered += w.max(0.0) * h.max(0.0);
            }
        }
        covered / area
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    fn grass() -> GrassModel {
        GrassModel::new(110.0, 20.0, 0.2, 0.1, 0.95)
    }

    /// A 160x90 frame: grass stripes shifted by `pan` pixels (the camera moving), a dark
    /// score bug at (8..56, 6..18) when `bug`, and a red figure at `fig_x`.
    fn frame(pan: u32, bug: bool, fig_x: u32) -> RgbImage {
        let mut img = RgbImage::from_fn(160, 90, |x, y| {
            let stripe = ((x + pan) / 12 + y / 30) % 2 == 0;
            let tex = ((x * 7 + y * 13 + pan * 3) % 11) as u8;
            if stripe {
                Rgb([60 + tex, 130 + tex, 50])
            } else {
                Rgb([45 + tex, 105 + tex, 40])
            }
        });
        for y in 40..70 {
            for x in fig_x..fig_x + 8 {
                img.put_pixel(x, y, Rgb([200, 30, 40]));
            }
        }
        if bug {
            for y in 6..18 {
                for x in 8..56 {
                    img.put_pixel(x, y, Rgb([25, 30, 40]));
                }
            }
        }
        img
    }

    #[test]
    fn a_score_bug_over_a_moving_picture_is_graphics() {
        let frames: Vec<RgbImage> = (0..6).map(|i| frame(i * 9, true, 20 + i * 20)).collect();
        let refs: Vec<&RgbImage> = frames.iter().collect();
        let m = OverlayMask::fit(&refs, &grass(), &OverlayParams::default()).expect("a mask");
        // The bug and its one-block rim, nothing else.
        assert!(m.share() > 0.04 && m.share() < 0.12, "{}", m.share());
        // In image fractions: the same mask on a 4x larger frame.
        let bug = ImageBox::new(40.0, 30.0, 150.0, 40.0);
        assert!(m.covered_share(&bug, 640, 360) > 0.99);
        let pitch = ImageBox::new(200.0, 200.0, 40.0, 100.0);
        assert_eq!(m.covered_share(&pitch, 640, 360), 0.0);
        // Half of it over the grown bug's right edge (x 64 of the 160 px frame).
        let half = ImageBox::new(192.0, 30.0, 128.0, 40.0);
        let s = m.covered_share(&half, 640, 360);
        assert!(s > 0.3 && s < 0.7, "{s}");
    }

    #[test]
    fn no_graphics_without_a_bug_a_moving_picture_or_enough_frames() {
        let p = OverlayParams::default();
        // No bug: the figure moves, the grass moves, nothing is static.
        let frames: Vec<RgbImage> = (0..6).map(|i| frame(i * 9, false, 20 + i * 20)).collect();
        let refs: Vec<&RgbImage> = frames.iter().collect();
        assert_eq!(OverlayMask::fit(&refs, &grass(), &p), None);
        // A camera that holds still: everything is static, so nothing can be told apart.
        let still: Vec<RgbImage> = (0..6).map(|_| frame(0, true, 20)).collect();
        let refs: Vec<&RgbImage> = still.iter().collect();
        assert_eq!(OverlayMask::fit(&refs, &grass(), &p), None);
        // Too few frames.
        let two: Vec<RgbImage> = (0..2).map(|i| frame(i * 9, true, 20)).collect();
        let refs: Vec<&RgbImage> = two.iter().collect();
        assert_eq!(OverlayMask::fit(&refs, &grass(), &p), None);
        assert_eq!(OverlayMask::fit(&[], &grass(), &p), None);
    }
}
