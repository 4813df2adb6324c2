//! Grass colour model: the dominant green hue of a clip, fitted from a hue histogram.
//!
//! Method: HSV conversion of a subsample of pixels, a 2-degree hue histogram of the saturated,
//! not-too-dark pixels inside the green hue range, smoothed; the peak is the grass hue and the
//! width of its mode (where the smoothed histogram falls below a share of the peak) gives the
//! hue tolerance. Mowing stripes and shadows change value and saturation much more than hue,
//! so the model is wide in value (down to a share of the darkest common grass value) and narrow
//! in hue. Saturation and value bounds are percentiles of the pixels of the mode. This is the
//! classical dominant-colour detection of Ekin, Tekalp and Mehrotra, "Automatic soccer video
//! analysis and summarization" (IEEE TIP 2003), in HSV.

use super::FieldError;

/// How [`GrassModel::fit`] reads the frames.
#[derive(Debug, Clone, PartialEq)]
pub struct GrassParams {
    /// Pixels sampled per frame at most (a regular grid); default 60 000.
    pub max_samples_per_frame: usize,
    /// Hue range where grass may lie, degrees; default 35..170 (yellow-green to cyan-green).
    pub hue_search_deg: (f32, f32),
    /// Pixels less saturated than this are not counted in the hue histogram; default 0.12.
    pub histogram_sat_min: f32,
    /// Pixels darker than this (HSV value in [0, 1]) are not counted; default 0.08.
    pub histogram_val_min: f32,
    /// The mode ends where the smoothed histogram falls below this share of the peak;
    /// default 0.12.
    pub mode_edge_share: f32,
    /// Bounds of the fitted hue tolerance, degrees; default 8..28.
    pub hue_tol_range_deg: (f32, f32),
    /// The fitted saturation minimum is this share of the 2nd percentile of the mode's
    /// saturation; default 0.6 (never below 0.1).
    pub sat_min_share: f32,
    /// The fitted value minimum is this share of the 2nd percentile of the mode's value
    /// (shadows); default 0.5 (never below 0.04).
    pub val_min_share: f32,
    /// The fitted value maximum is this multiple of the 99.5th percentile of the mode's value;
    /// default 1.2 (at most 1).
    pub val_max_factor: f32,
    /// Share of all sampled pixels that must fall in the grass mode; default 0.12. Below it
    /// [`GrassModel::fit`] fails with [`FieldError::NoGrass`].
    pub min_grass_share: f32,
}

impl Default for GrassParams {
    fn default() -> Self {
        GrassParams {
            max_samples_per_frame: 60_000,
            hue_search_deg: (35.0, 170.0),
            histogram_sat_min: 0.12,
            histogram_val_min: 0.08,
            mode_edge_share: 0.12,
            hue_tol_range_deg: (8.0, 28.0),
            sat_min_share: 0.6,
            val_min_share: 0.5,
            val_max_factor: 1.2,
            min_grass_share: 0.12,
        }
    }
}

/// The grass colour of one clip, as an HSV box around the dominant hue.
#[derive(Debug, Clone, PartialEq)]
pub struct GrassModel {
    /// Grass hue, degrees in [0, 360).
    pub hue_deg: f32,
    /// Largest hue difference still grass, degrees.
    pub hue_tol_deg: f32,
    /// Smallest HSV saturation (in [0, 1]) of grass.
    pub sat_min: f32,
    /// Smallest HSV value (in [0, 1]) of grass (shadowed grass included).
    pub val_min: f32,
    /// Largest HSV value (in [0, 1]) of grass.
    pub val_max: f32,
    /// Share of the sampled pixels that were grass when the model was fitted.
    pub grass_share: f32,
}

/// HSV of an RGB8 pixel: hue in degrees [0, 360), saturation and value in [0, 1].
pub fn rgb_to_hsv(rgb: [u8; 3]) -> (f32, f32, f32) {
    let [r, g, b] = rgb.map(|c| c as f32);
    let mx = r.max(g).max(b);
    let mn = r.min(g).min(b);
    let v = mx / 255.0;
    if mx <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let d = mx - mn;
    let s = d / mx;
    if d <= 0.0 {
        return (0.0, s, v);
    }
    let h = if mx == r {
        60.0 * ((g - b) / d)
    } else if mx == g {
        60.0 * ((b - r) / d) + 120.0
    } else {
        60.0 * ((r - g) / d) + 240.0
    };
    let h = if h < 0.0 { h + 360.0 } else { h };
    (h, s, v)
}

fn hue_distance_deg(a: f32, b: f32) -> f32 {
    let d = (a - b).abs() % 360.0;
    d.min(360.0 - d)
}

fn percentile(values: &mut [f32], q: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f32::total_cmp);
    let i = ((values.len() - 1) as f32 * q).round() as usize;
    values[i.min(values.len() - 1)]
}

impl GrassModel {
    /// A model from explicit bounds (`grass_share` set to 1).
    pub fn new(hue_deg: f32, hue_tol_deg: f32, sat_min: f32, val_min: f32, val_max: f32) -> Self {
        GrassModel {
            hue_deg,
            hue_tol_deg,
            sat_min,
            val_min,
            val_max,
            grass_share: 1.0,
        }
    }

    /// Fits the model from one or more frames of a clip.
    ///
    /// Fails with [`FieldError::NoFrames`] when no frame has pixels and with
    /// [`FieldError::NoGrass`] when too few pixels share a green dominant hue.
    pub fn fit(frames: &[&image::RgbImage], p: &GrassParams) -> Result<GrassModel, FieldError> {
        let mut samples: Vec<(f32, f32, f32)> = Vec::new();
        for img in frames {
            let (w, h) = (img.width() as usize, img.height() as usize);
            if w == 0 || h == 0 {
                continue;
            }
            let n = w * h;
            let step = ((n as f64 / p.max_samples_per_frame.max(1) as f64)
                .sqrt()
                .ceil() as usize)
                .max(1);
            let raw = img.as_raw();
            for y in (step / 2..h).step_by(step) {
                for x in (step / 2..w).step_by(step) {
                    let i = 3 * (y * w + x);
                    samples.push(rgb_to_hsv([raw[i], raw[i + 1], raw[i + 2]]));
                }
            }
        }
        if samples.is_empty() {
            return Err(FieldError::NoFrames);
        }
        // Hue histogram in 2-degree bins.
        const BINS: usize = 180;
        let mut hist = [0f32; BINS];
        for &(h, s, v) in &samples {
            if s >= p.histogram_sat_min && v >= p.histogram_val_min {
                hist[((h / 2.0) as usize).min(BINS - 1)] += 1.0;
            }
        }
        let kernel = [1.0f32, 2.0, 3.0, 2.0, 1.0];
        let smooth: Vec<f32> = (0..BINS)
            .map(|i| {
                kernel
                    .iter()
                    .enumerate()
                    .map(|(k, w)| w * hist[(i + BINS + k - 2) % BINS])
                    .sum::<f32>()
                    / 9.0
            })
            .collect();
        let lo_bin = (p.hue_search_deg.0 / 2.0).max(0.0) as usize;
        let hi_bin = ((p.hue_search_deg.1 / 2.0) as usize).min(BINS - 1);
        let Some(peak) = (lo_bin..=hi_bin).max_by(|&a, &b| smooth[a].total_cmp(&smooth[b])) else {
            return Err(FieldError::NoGrass { grass_share: 0.0 });
        };
        if smooth[peak] <= 0.0 {
            return Err(FieldError::NoGrass { grass_share: 0.0 });
        }
        let edge = smooth[peak] * p.mode_edge_share;
        let mut left = 0usize;
        while left < BINS / 4 && smooth[(peak + BINS - left - 1) % BINS] >= edge {
            left += 1;
        }
        let mut right = 0usize;
        while right < BINS / 4 && smooth[(peak + right + 1) % BINS] >= edge {
            right += 1;
        }
        let hue_deg = peak as f32 * 2.0 + 1.0;
        let hue_tol_deg = ((left.max(right) as f32 + 1.0) * 2.0)
            .clamp(p.hue_tol_range_deg.0, p.hue_tol_range_deg.1);
        let (mut sats, mut vals): (Vec<f32>, Vec<f32>) = samples
            .iter()
            .filter(|&&(h, s, v)| {
                hue_distance_deg(h, hue_deg) <= hue_tol_deg
                    && s >= p.histogram_sat_min
                    && v >= p.histogram_val_min
            })
            .map(|&(_, s, v)| (s, v))
            .unzip();
        let sat_min = (percentile(&mut sats, 0.02) * p.sat_min_share).max(0.1);
        let val_min = (percentile(&mut vals, 0.02) * p.val_min_share).max(0.04);
        let val_max = (percentile(&mut vals, 0.995) * p.val_max_factor).min(1.0);
        let mut model = GrassModel {
            hue_deg,
            hue_tol_deg,
            sat_min,
            val_min,
            val_max,
            grass_share: 0.0,
        };
        let grass = samples
            .iter()
            .filter(|&&(h, s, v)| model.is_grass_hsv(h, s, v))
            .count();
        model.grass_share = grass as f32 / samples.len() as f32;
        if model.grass_share < p.min_grass_share {
            return Err(FieldError::NoGrass {
                grass_share: model.grass_share,
            });
        }
        Ok(model)
    }

    fn is_grass_hsv(&self, h: f32, s: f32, v: f32) -> bool {
        s >= self.sat_min
            && v >= self.val_min
            && v <= self.val_max
            && hue_distance_deg(h, self.hue_deg) <= self.hue_tol_deg
    }

    /// True when the pixel has the grass colour.
    pub fn is_grass(&self, rgb: [u8; 3]) -> bool {
        let (h, s, v) = rgb_to_hsv(rgb);
        self.is_grass_hsv(h, s, v)
    }

    /// A 32 x 32 x 32 lookup table of [`GrassModel::is_grass`] over 5-bit RGB (index
    /// `(r >> 3) << 10 | (g >> 3) << 5 | (b >> 3)`), evaluated at the bin centres.
    pub fn lookup_table(&self) -> Vec<bool> {
        let mut lut = vec![false; 1 << 15];
        for (i, v) in lut.iter_mut().enumerate() {
            let c = |k: usize| (((i >> k) & 31) as u8) << 3 | 4;
            *v = self.is_grass([c(10), c(5), c(0)]);
        }
        lut
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{Rgb, RgbImage};

    #[test]
    fn hsv_of_primaries() {
        assert_eq!(rgb_to_hsv([255, 0, 0]), (0.0, 1.0, 1.0));
        assert_eq!(rgb_to_hsv([0, 255, 0]), (120.0, 1.0, 1.0));
        assert_eq!(rgb_to_hsv([0, 0, 0]), (0.0, 0.0, 0.0));
        let (_, s, v) = rgb_to_hsv([200, 200, 200]);
        assert_eq!(s, 0.0);
        assert!((v - 200.0 / 255.0).abs() < 1e-6);
    }

    #[test]
    fn fits_striped_grass_and_rejects_white_and_crowd() {
        // Top third: grey-red crowd; below: grass in two mowing shades.
        let img = RgbImage::from_fn(120, 90, |x, y| {
            if y < 30 {
                if (x + y) % 3 == 0 {
                    Rgb([150, 60, 70])
                } else {
                    Rgb([90, 90, 100])
                }
            } else if (x / 10) % 2 == 0 {
                Rgb([60, 140, 50])
            } else {
                Rgb([45, 110, 38])
            }
        });
        let m = GrassModel::fit(&[&img], &GrassParams::default()).unwrap();
        assert!((m.hue_deg - 110.0).abs() < 15.0, "{m:?}");
        assert!(m.is_grass([60, 140, 50]) && m.is_grass([45, 110, 38]));
        assert!(m.is_grass([25, 60, 20]), "shadowed grass: {m:?}");
        assert!(!m.is_grass([230, 230, 230]));
        assert!(!m.is_grass([150, 60, 70]));
        assert!(!m.is_grass([90, 90, 100]));
        assert!((m.grass_share - 2.0 / 3.0).abs() < 0.05);
        let lut = m.lookup_table();
        assert!(lut[(60 >> 3) << 10 | (140 >> 3) << 5 | (50 >> 3)]);
        assert!(!lut[(230 >> 3) << 10 | (230 >> 3) << 5 | (230 >> 3)]);
    }

    #[test]
    fn no_grass_is_an_error_not_a_panic() {
        let black = RgbImage::new(50, 40);
        assert!(matches!(
            GrassModel::fit(&[&black], &GrassParams::default()),
            Err(FieldError::NoGrass { .. })
        ));
        let red = RgbImage::from_pixel(50, 40, Rgb([200, 20, 20]));
        assert!(GrassModel::fit(&[&red], &GrassParams::default()).is_err());
        let empty = RgbImage::new(0, 0);
        assert!(matches!(
            GrassModel::fit(&[&empty], &GrassParams::default()),
            Err(FieldError::NoFrames)
        ));
        assert!(matches!(
            GrassModel::fit(&[], &GrassParams::default()),
            Err(FieldError::NoFrames)
        ));
    }
}
