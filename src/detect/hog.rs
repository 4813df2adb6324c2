//! Histograms of oriented gradients in the Dalal-Triggs layout, and person templates the
//! detector derives from the confident athletes of the frame itself (no trained weights).
//!
//! A box (with a margin of [`HogParams::margin`] of its height around it, as Dalal and Triggs
//! pad their person window) is mapped onto a canonical window of `cells_x` x `cells_y` square
//! cells; the gradient of every input pixel (of every few pixels in a large window, at most 8
//! along a cell side; central differences in the colour channel where it is strongest, the
//! horizontal one divided by the pixel aspect so orientations are those of the display)
//! votes with its
//! magnitude into 9 unsigned orientation bins (0-180 degrees, linear between the two nearest
//! bins) of its cell (linear between the two nearest cells in each direction). Blocks of 2 x 2
//! cells, one cell apart, are L2-normalised, clipped at 0.2 and normalised again (L2-Hys, the
//! clipping twice); the descriptor is the blocks in order. A box whose window runs off the
//! image ([`window_inside`]) is left out of the check.
//!
//! A [`HogTemplate`] is the mean descriptor of the frame's confident detections, with the
//! spread of their own similarities to it; a candidate is scored by its cosine similarity to
//! the mean, in units of that spread.

use image::RgbImage;

use crate::geom::ImageBox;

/// Orientation bins per cell (unsigned, 20 degrees each).
pub const ORIENTATION_BINS: usize = 9;

/// Pixels sampled along each side of a cell, at most (every pixel of smaller cells).
const SAMPLES_PER_CELL: f64 = 8.0;

/// Layout of the descriptor.
#[derive(Debug, Clone, PartialEq)]
pub struct HogParams {
    /// Cells across the window; default 4.
    pub cells_x: usize,
    /// Cells down the window; default 8 (a person is about twice as tall as the window is
    /// wide once the margins are in).
    pub cells_y: usize,
    /// Margin around the box on every side, share of the box height; default 0.1.
    pub margin: f64,
}

impl Default for HogParams {
    fn default() -> Self {
        HogParams {
            cells_x: 4,
            cells_y: 8,
            margin: 0.1,
        }
    }
}

impl HogParams {
    /// Length of a descriptor: (cells_x - 1) x (cells_y - 1) blocks of 4 cells.
    pub fn len(&self) -> usize {
        self.cells_x.saturating_sub(1) * self.cells_y.saturating_sub(1) * 4 * ORIENTATION_BINS
    }

    /// Whether the layout has no block (fewer than 2 cells either way).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The descriptor of `b` (input pixels) in `img`, whose pixels are `pixel_aspect` times wider
/// than tall on the display; `None` when the window has no pixel inside the image or the
/// layout has no block.
pub fn descriptor(
    img: &RgbImage,
    b: &ImageBox,
    pixel_aspect: f64,
    p: &HogParams,
) -> Option<Vec<f32>> {
    if p.is_empty() || !(b.w_px > 0.0 && b.h_px > 0.0) {
        return None;
    }
    let (iw, ih) = (img.width() as i64, img.height() as i64);
    if iw < 3 || ih < 3 {
        return None;
    }
    let pa = if pixel_aspect.is_finite() && pixel_aspect > 0.0 {
        pixel_aspect
    } else {
        1.0
    };
    // The window: the box centre, the box height plus margins, and the display width that
    // keeps the cells square (cells_x / cells_y of the height), in stored pixels.
    let (wx0, wy0, win_w, win_h) = window(b, pa, p);
    let (cell_w, cell_h) = (win_w / p.cells_x as f64, win_h / p.cells_y as f64);
    let x0 = (wx0.floor() as i64).max(1);
    let y0 = (wy0.floor() as i64).max(1);
    let x1 = ((wx0 + win_w).ceil() as i64).min(iw - 1);
    let y1 = ((wy0 + win_h).ceil() as i64).min(ih - 1);
    if x1 <= x0 || y1 <= y0 {
        return None;
    }
    let (ncx, ncy) = (p.cells_x, p.cells_y);
    let mut cells = vec![0f32; ncx * ncy * ORIENTATION_BINS];
    let raw = img.as_raw();
    let w = iw as usize;
    // Per pixel, the gradient of the colour channel where it is strongest (as Dalal and
    // Triggs take it): a red kit on green grass can have the grass's luminance.
    let grad = |x: i64, y: i64| {
        let at = |x: i64, y: i64, c: usize| raw[3 * (y as usize * w + x as usize) + c] as f32;
        let mut best = (0f32, 0f32, 0f32);
        for c in 0..3 {
            let gx = (at(x + 1, y, c) - at(x - 1, y, c)) / pa as f32;
            let gy = at(x, y + 1, c) - at(x, y - 1, c);
            let m = gx * gx + gy * gy;
            if m > best.2 {
                best = (gx, gy, m);
            }
        }
        (best.0, best.1, best.2.sqrt())
    };
    let bin_w = std::f32::consts::PI / ORIENTATION_BINS as f32;
    // Large windows are sampled: at most `SAMPLES_PER_CELL` pixels along each side of a cell
    // (as Dalal and Triggs' fixed 64x128 window sees a large person at a coarser scale).
    let (sx, sy) = (
        ((cell_w / SAMPLES_PER_CELL).ceil() as usize).max(1),
        ((cell_h / SAMPLES_PER_CELL).ceil() as usize).max(1),
    );
    for y in (y0..y1).step_by(sy) {
        // Cell coordinate of the pixel centre, cell centres at integers.
        let fy = ((y as f64 + 0.5 - wy0) / cell_h - 0.5) as f32;
        let cy0 = fy.floor();
        let ty = fy - cy0;
        for x in (x0..x1).step_by(sx) {
            let (gx, gy, m) = grad(x, y);
            if m <= 0.0 {
                continue;
            }
            let a = unsigned_angle(gx, gy);
            let fb = a / bin_w - 0.5;
            let b0 = fb.floor();
            let tb = fb - b0;
            let b0 = (b0 as i64).rem_euclid(ORIENTATION_BINS as i64) as usize;
            let b1 = (b0 + 1) % ORIENTATION_BINS;
            let fx = ((x as f64 + 0.5 - wx0) / cell_w - 0.5) as f32;
            let cx0 = fx.floor();
            let tx = fx - cx0;
            for (dy, wy) in [(0i64, 1.0 - ty), (1, ty)] {
                let c_y = cy0 as i64 + dy;
                if c_y < 0 || c_y >= ncy as i64 || wy <= 0.0 {
                    continue;
                }
                for (dx, wx) in [(0i64, 1.0 - tx), (1, tx)] {
                    let c_x = cx0 as i64 + dx;
                    if c_x < 0 || c_x >= ncx as i64 || wx <= 0.0 {
                        continue;
                    }
                    let base = (c_y as usize * ncx + c_x as usize) * ORIENTATION_BINS;
                    let v = m * wx * wy;
                    cells[base + b0] += v * (1.0 - tb);
                    cells[base + b1] += v * tb;
                }
            }
        }
    }
    let mut out = Vec::with_capacity(p.len());
    for by in 0..ncy - 1 {
        for bx in 0..ncx - 1 {
            let start = out.len();
            for (dy, dx) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let base = ((by + dy) * ncx + bx + dx) * ORIENTATION_BINS;
                out.extend_from_slice(&cells[base..base + ORIENTATION_BINS]);
            }
            l2_hys(&mut out[start..]);
        }
    }
    Some(out)
}

/// The unsigned orientation of (gx, gy) in [0, pi), within 0.005 rad (a polynomial arctangent:
/// the bins are 0.35 rad wide, and libm's atan2 was a fifth of the descriptor's time).
fn unsigned_angle(gx: f32, gy: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    // Fold to gy >= 0 (unsigned orientation).
    let (gx, gy) = if gy < 0.0 { (-gx, -gy) } else { (gx, gy) };
    let (ax, ay) = (gx.abs(), gy);
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    let atan01 = |t: f32| t * (FRAC_PI_4 + 0.273 * (1.0 - t));
    // Angle from the x axis in [0, pi/2].
    let a = if ay <= ax {
        atan01(ay / ax)
    } else {
        FRAC_PI_2 - atan01(ax / ay)
    };
    let a = if gx < 0.0 { PI - a } else { a };
    if a >= PI {
        0.0
    } else {
        a
    }
}

/// L2 normalisation, clipped at 0.2 and normalised again (Dalal and Triggs' L2-Hys), with the
/// clipping done twice (after one pass a dominant bin is still above 0.2 of the norm; a single
/// pass cost SNMOT-060 1.2 points of detection recall and synthetic broadcast 0.002 of F1).
fn l2_hys(v: &mut [f32]) {
    for _ in 0..2 {
        let n = (v.iter().map(|x| x * x).sum::<f32>() + 1e-6).sqrt();
        v.iter_mut().for_each(|x| *x = (*x / n).min(0.2));
    }
    let n = (v.iter().map(|x| x * x).sum::<f32>() + 1e-6).sqrt();
    v.iter_mut().for_each(|x| *x /= n);
}

/// The window [`descriptor`] reads for box `b`: (x, y, width, height) in stored pixels.
pub fn window(b: &ImageBox, pixel_aspect: f64, p: &HogParams) -> (f64, f64, f64, f64) {
    let pa = if pixel_aspect.is_finite() && pixel_aspect > 0.0 {
        pixel_aspect
    } else {
        1.0
    };
    let win_h = b.h_px * (1.0 + 2.0 * p.margin);
    let win_w = win_h * p.cells_x as f64 / p.cells_y.max(1) as f64 / pa;
    let (cx, cy) = (b.x_px + 0.5 * b.w_px, b.y_px + 0.5 * b.h_px);
    (cx - 0.5 * win_w, cy - 0.5 * win_h, win_w, win_h)
}

/// Whether the whole window of `b` lies inside a `width` x `height` image (with the pixel
/// the gradients need at each side): a clipped window describes part of a person only.
pub fn window_inside(
    b: &ImageBox,
    pixel_aspect: f64,
    p: &HogParams,
    width: u32,
    height: u32,
) -> bool {
    let (x, y, w, h) = window(b, pixel_aspect, p);
    x >= 1.0 && y >= 1.0 && x + w <= width as f64 - 1.0 && y + h <= height as f64 - 1.0
}

/// Cosine similarity of two descriptors (0 when either is all zero).
pub fn cosine(a: &[f32], b: &[f32]) -> f64 {
    let (mut ab, mut aa, mut bb) = (0f64, 0f64, 0f64);
    for (x, y) in a.iter().zip(b) {
        ab += (*x as f64) * (*y as f64);
        aa += (*x as f64).powi(2);
        bb += (*y as f64).powi(2);
    }
    if aa <= 0.0 || bb <= 0.0 {
        0.0
    } else {
        ab / (aa * bb).sqrt()
    }
}

/// The person template of one frame: the mean of its confident detections' descriptors.
#[derive(Debug, Clone, PartialEq)]
pub struct HogTemplate {
    pub mean: Vec<f32>,
    /// Median cosine similarity of the confident detections to `mean` ...
    pub median_similarity: f64,
    /// ... and the median absolute deviation of those similarities (at least 0.01).
    pub spread: f64,
}

impl HogTemplate {
    /// From the descriptors of confident detections; `None` with fewer than `min_count`.
    pub fn from_descriptors(descriptors: &[&[f32]], min_count: usize) -> Option<HogTemplate> {
        let n = descriptors.len();
        if n < min_count.max(1) {
            return None;
        }
        let len = descriptors[0].len();
        let mut mean = vec![0f32; len];
        for d in descriptors {
            if d.len() != len {
                return None;
            }
            mean.iter_mut().zip(d.iter()).for_each(|(m, v)| *m += v);
        }
        mean.iter_mut().for_each(|m| *m /= n as f32);
        let mut sims: Vec<f64> = descriptors.iter().map(|d| cosine(d, &mean)).collect();
        let median = super::prior::quantile(&mut sims, 0.5);
        let mut dev: Vec<f64> = sims.iter().map(|s| (s - median).abs()).collect();
        let spread = super::prior::quantile(&mut dev, 0.5).max(0.01);
        Some(HogTemplate {
            mean,
            median_similarity: median,
            spread,
        })
    }

    /// How far `d` is from the template, in spreads below the confident detections' median
    /// similarity (negative when less person-like than they are).
    pub fn z(&self, d: &[f32]) -> f64 {
        (cosine(d, &self.mean) - self.median_similarity) / self.spread
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use image::Rgb;

    /// A crude figure: head, torso, two legs, in `c` on grass.
    pub(crate) fn figure(img: &mut RgbImage, x: u32, y: u32, h: u32, c: Rgb<u8>) {
        let u = (h / 10).max(1);
        for yy in y..y + h {
            for xx in x..x + 4 * u {
                let rel = yy - y;
                let on = if rel < 2 * u {
                    (u..3 * u).contains(&(xx - x))
                } else if rel < 6 * u {
                    true
                } else {
                    (xx - x) < 3 * u / 2 || (xx - x) >= 5 * u / 2
                };
                if on {
                    img.put_pixel(xx, yy, c);
                }
            }
        }
    }

    #[test]
    fn unsigned_angle_is_atan2_folded_within_5_milliradians() {
        for i in 0..3600 {
            let t = i as f32 * std::f32::consts::TAU / 3600.0;
            for r in [0.5f32, 3.0, 200.0] {
                let (gx, gy) = (r * t.cos(), r * t.sin());
                let mut want = gy.atan2(gx);
                if want < 0.0 {
                    want += std::f32::consts::PI;
                }
                let got = unsigned_angle(gx, gy);
                assert!((0.0..std::f32::consts::PI).contains(&got), "{got}");
                // Near 0 and pi the two are the same orientation.
                let d = (got - want).abs();
                let d = d.min(std::f32::consts::PI - d);
                assert!(d < 0.005, "({gx}, {gy}): {got} vs {want}");
            }
        }
        assert_eq!(unsigned_angle(0.0, 0.0), 0.0);
    }

    #[test]
    fn layout_length_and_normalised_blocks() {
        let p = HogParams::default();
        assert_eq!(p.len(), 3 * 7 * 36);
        let mut img = RgbImage::from_pixel(200, 200, Rgb([40, 120, 40]));
        figure(&mut img, 80, 50, 60, Rgb([230, 30, 30]));
        let d = descriptor(&img, &ImageBox::new(80.0, 50.0, 24.0, 60.0), 1.0, &p).unwrap();
        assert_eq!(d.len(), p.len());
        for block in d.chunks(36) {
            let n: f32 = block.iter().map(|x| x * x).sum::<f32>().sqrt();
            assert!((n - 1.0).abs() < 1e-3 || n == 0.0, "block norm {n}");
            assert!(block.iter().all(|x| *x >= 0.0));
        }
        assert!(d.iter().any(|v| *v > 0.0));
        // L2-Hys: one dominant bin is clipped at 0.2 of the norm (twice) before the last
        // normalisation, so it ends about 1.27x the others (0.210 / 0.165), not 10x.
        let mut v = vec![1f32; 36];
        v[0] = 10.0;
        l2_hys(&mut v);
        assert!((v[0] / v[1] - 1.27).abs() < 0.02, "{}", v[0] / v[1]);
        assert!((v.iter().map(|x| x * x).sum::<f32>() - 1.0).abs() < 1e-4);
        // Windows: this box's is inside, one at the border is not.
        let inside =
            |x: f64, y: f64| window_inside(&ImageBox::new(x, y, 24.0, 60.0), 1.0, &p, 200, 200);
        assert!(inside(80.0, 50.0));
        assert!(!inside(2.0, 50.0));
        assert!(!inside(80.0, 3.0));
        // Flat image: blocks of zeros, no NaN.
        let flat = RgbImage::from_pixel(100, 100, Rgb([40, 120, 40]));
        let z = descriptor(&flat, &ImageBox::new(20.0, 20.0, 10.0, 30.0), 1.0, &p).unwrap();
        assert!(z.iter().all(|v| v.is_finite() && *v == 0.0));
        assert!(descriptor(&flat, &ImageBox::new(500.0, 20.0, 10.0, 30.0), 1.0, &p).is_none());
    }

    /// Figures of other sizes and colours are near the template of figures; a straight bar
    /// (a piece of pitch line) and a flat box (a board) are far below it. A figure squashed
    /// 2x horizontally with its pixel aspect given is as close as the unsquashed one.
    #[test]
    fn figures_match_the_template_and_lines_and_boards_do_not() {
        let p = HogParams::default();
        let mut img = RgbImage::from_pixel(800, 300, Rgb([40, 120, 40]));
        let colours = [
            Rgb([230, 30, 30]),
            Rgb([240, 240, 240]),
            Rgb([20, 20, 90]),
            Rgb([250, 220, 20]),
        ];
        let mut descs = Vec::new();
        for (i, h) in [50u32, 60, 70, 80, 90, 100].iter().enumerate() {
            let x = 20 + 110 * i as u32;
            figure(&mut img, x, 20, *h, colours[i % 4]);
            let b = ImageBox::new(x as f64, 20.0, (4 * (h / 10)) as f64, *h as f64);
            descs.push(descriptor(&img, &b, 1.0, &p).unwrap());
        }
        let refs: Vec<&[f32]> = descs.iter().map(|d| d.as_slice()).collect();
        let t = HogTemplate::from_descriptors(&refs, 4).unwrap();
        assert!(HogTemplate::from_descriptors(&refs[..3], 4).is_none());
        // A new figure.
        figure(&mut img, 700, 150, 64, Rgb([200, 200, 255]));
        let d = descriptor(&img, &ImageBox::new(700.0, 150.0, 24.0, 64.0), 1.0, &p).unwrap();
        let z_fig = t.z(&d);
        // A bar 4 px wide, 70 tall.
        for y in 150..220 {
            for x in 100..104 {
                img.put_pixel(x, y, Rgb([240, 240, 240]));
            }
        }
        let bar = descriptor(&img, &ImageBox::new(100.0, 150.0, 4.0, 70.0), 1.0, &p).unwrap();
        // A board 60 x 40.
        for y in 200..240 {
            for x in 300..360 {
                img.put_pixel(x, y, Rgb([200, 30, 150]));
            }
        }
        let board = descriptor(&img, &ImageBox::new(300.0, 200.0, 60.0, 40.0), 1.0, &p).unwrap();
        let (z_bar, z_board) = (t.z(&bar), t.z(&board));
        assert!(z_fig > -3.0, "figure z {z_fig}");
        assert!(z_bar < z_fig - 3.0, "bar z {z_bar} figure {z_fig}");
        assert!(z_board < z_fig - 3.0, "board z {z_board} figure {z_fig}");
        // Squashed 2x.
        let mut sq = RgbImage::from_pixel(400, 300, Rgb([40, 120, 40]));
        let wide = {
            let mut w = RgbImage::from_pixel(800, 300, Rgb([40, 120, 40]));
            figure(&mut w, 400, 100, 80, Rgb([230, 30, 30]));
            w
        };
        for y in 0..300 {
            for x in 0..400 {
                sq.put_pixel(x, y, *wide.get_pixel(2 * x, y));
            }
        }
        let ds = descriptor(&sq, &ImageBox::new(200.0, 100.0, 16.0, 80.0), 2.0, &p).unwrap();
        let dw = descriptor(&wide, &ImageBox::new(400.0, 100.0, 32.0, 80.0), 1.0, &p).unwrap();
        let norm = |d: &[f32]| d.iter().map(|x| x * x).sum::<f32>();
        assert!(
            cosine(&ds, &dw) > 0.9,
            "squashed vs wide {} ({} {})",
            cosine(&ds, &dw),
            norm(&ds),
            norm(&dw)
        );
    }
}
