//! HOG-style shape evidence and torso colour of a candidate box.
//!
//! Shape: gradient energy of the box's luminance in four unsigned orientation bins (edges
//! upright, rising, flat, falling), as in Dalal and Triggs' histograms of oriented gradients but
//! with hand-set expectations instead of a trained classifier: an upright person shows mostly
//! upright edges (legs, torso sides) and a spread of the others, while a piece of pitch line
//! has one dominant orientation and a board or logo mostly flat edges.
//!
//! Colour: a histogram of the torso's non-grass pixels (rows 15-50% of the box, the middle 70%
//! of its width) over 8 hues x 2 saturations x 2 values plus 4 grey levels, L1-normalised.

use image::RgbImage;

/// Length of [`torso_histogram`]'s output.
pub const APPEARANCE_BINS: usize = 36;

/// Orientation energy shares of a box: [upright, rising, flat, falling], summing to 1 (all 0
/// for a flat box).
pub fn orientation_shares(img: &RgbImage, x0: u32, y0: u32, x1: u32, y1: u32) -> [f64; 4] {
    let (w, h) = (img.width(), img.height());
    let mut e = [0f64; 4];
    if w < 3 || h < 3 {
        return e;
    }
    let (x0, y0) = (x0.max(1), y0.max(1));
    let (x1, y1) = (x1.min(w - 1), y1.min(h - 1));
    if x1 <= x0 || y1 <= y0 {
        return e;
    }
    let raw = img.as_raw();
    let lum = |x: u32, y: u32| {
        let i = 3 * (y as usize * w as usize + x as usize);
        raw[i] as i32 + 2 * raw[i + 1] as i32 + raw[i + 2] as i32
    };
    // tan(22.5 deg) and tan(67.5 deg) in 1/1024 units.
    const T1: i64 = 424;
    const T2: i64 = 2472;
    for y in y0..y1 {
        for x in x0..x1 {
            let gx = (lum(x + 1, y) - lum(x - 1, y)) as i64;
            let gy = (lum(x, y + 1) - lum(x, y - 1)) as i64;
            let m = ((gx * gx + gy * gy) as f64).sqrt();
            if m < 40.0 {
                continue;
            }
            let (ax, ay) = (gx.abs() * 1024, gy.abs() * 1024);
            // Gradient mostly horizontal = upright edge.
            let bin = if ay <= T1 * gx.abs() {
                0
            } else if ax <= T1 * gy.abs() {
                2
            } else if (gx > 0) == (gy > 0) {
                if ay <= T2 * gx.abs() {
                    3
                } else {
                    2
                }
            } else if ay <= T2 * gx.abs() {
                1
            } else {
                2
            };
            e[bin] += m;
        }
    }
    let total: f64 = e.iter().sum();
    if total > 0.0 {
        e.iter_mut().for_each(|v| *v /= total);
    }
    e
}

/// Shape score in [0, 1] from [`orientation_shares`]: high for upright people.
pub fn shape_score(shares: &[f64; 4]) -> f64 {
    let total: f64 = shares.iter().sum();
    if total <= 0.0 {
        return 0.0;
    }
    let upright = shares[0];
    let flat = shares[2];
    let dominant = shares.iter().cloned().fold(0.0, f64::max);
    // Upright share: people 0.3-0.6; lines and boards below 0.2.
    let s_up = ((upright - 0.12) / 0.2).clamp(0.0, 1.0);
    // One orientation holding nearly everything: a straight edge, not a body.
    let s_dom = ((0.92 - dominant) / 0.25).clamp(0.0, 1.0);
    let s_flat = ((0.75 - flat) / 0.3).clamp(0.0, 1.0);
    (s_up * s_dom * s_flat).sqrt()
}

/// L1-normalised torso colour histogram of the box [x0, x1) x [y0, y1); `is_grass(x, y, rgb)`
/// tells which pixels to leave out. `None` when the torso has no usable pixel.
pub fn torso_histogram(
    img: &RgbImage,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    is_grass: &dyn Fn(usize, usize, [u8; 3]) -> bool,
) -> Option<Vec<f32>> {
    let (w, h) = (x1.saturating_sub(x0), y1.saturating_sub(y0));
    if w == 0 || h == 0 {
        return None;
    }
    let ty0 = y0 + (0.15 * h as f64) as u32;
    let ty1 = (y0 + (0.5 * h as f64).ceil() as u32).max(ty0 + 1).min(y1);
    let tx0 = x0 + (0.15 * w as f64) as u32;
    let tx1 = (x1 - (0.15 * w as f64) as u32).max(tx0 + 1).min(x1);
    let mut hist = vec![0f32; APPEARANCE_BINS];
    let mut n = 0f32;
    for y in ty0..ty1.min(img.height()) {
        for x in tx0..tx1.min(img.width()) {
            let p = img.get_pixel(x, y).0;
            if is_grass(x as usize, y as usize, p) {
                continue;
            }
            hist[colour_bin(p)] += 1.0;
            n += 1.0;
        }
    }
    if n == 0.0 {
        return None;
    }
    hist.iter_mut().for_each(|v| *v /= n);
    Some(hist)
}

/// Bin of a colour: chromatic pixels by hue (8) x saturation (2) x value (2), the rest by
/// grey level (4).
fn colour_bin(p: [u8; 3]) -> usize {
    let (hue, s, v) = crate::field::rgb_to_hsv(p);
    if s < 0.25 || v < 0.12 {
        return 32 + ((v * 4.0) as usize).min(3);
    }
    let hb = ((hue / 45.0) as usize).min(7);
    let sb = (s >= 0.6) as usize;
    let vb = (v >= 0.55) as usize;
    hb * 4 + sb * 2 + vb
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    #[test]
    fn upright_bar_is_upright_and_flat_bar_is_flat() {
        let mut img = RgbImage::from_pixel(40, 40, Rgb([40, 120, 40]));
        for y in 5..35 {
            for x in 18..22 {
                img.put_pixel(x, y, Rgb([230, 230, 230]));
            }
        }
        let s = orientation_shares(&img, 10, 8, 30, 32);
        assert!(s[0] > 0.9, "{s:?}");
        let mut flat = RgbImage::from_pixel(40, 40, Rgb([40, 120, 40]));
        for y in 18..22 {
            for x in 0..40 {
                flat.put_pixel(x, y, Rgb([230, 230, 230]));
            }
        }
        let f = orientation_shares(&flat, 5, 10, 35, 30);
        assert!(f[2] > 0.9, "{f:?}");
        assert!(shape_score(&f) < 0.05);
    }

    #[test]
    fn torso_histogram_skips_grass_and_sums_to_one() {
        let mut img = RgbImage::from_pixel(20, 40, Rgb([40, 120, 40]));
        for y in 0..40 {
            for x in 5..15 {
                img.put_pixel(x, y, Rgb([200, 20, 20]));
            }
        }
        let grass = |_: usize, _: usize, p: [u8; 3]| p == [40, 120, 40];
        let h = torso_histogram(&img, (0, 0, 20, 40), &grass).unwrap();
        assert!((h.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        let red = colour_bin([200, 20, 20]);
        assert!((h[red] - 1.0).abs() < 1e-6);
        assert!(torso_histogram(
            &RgbImage::from_pixel(20, 40, Rgb([40, 120, 40])),
            (0, 0, 20, 40),
            &grass
        )
        .is_none());
    }
}
