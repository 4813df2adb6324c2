//! Realism figures measured the same way on rendered and on real frames: grass colour, line
//! width, athlete height and markings visible per frame (issue: synthetic clips).
//!
//! Grass pixels: hue 60-170 degrees, saturation > 0.2, value > 0.12. Line pixels: brighter than
//! the image's median grass value by 0.2 or more, saturation < 0.35. The line width at a line
//! pixel is the shorter of its horizontal and vertical white runs that are bounded by grass on
//! both ends within 40 px (an unbounded direction does not count); widths are scaled to a
//! 1080-row frame so that frames of any size compare.

use image::RgbImage;

/// Colour and line figures of one image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageStats {
    pub grass_fraction: f64,
    pub grass_hue_deg: f64,
    pub grass_saturation: f64,
    pub grass_value: f64,
    /// Interquartile range of the grass value (stripes, shadows).
    pub grass_value_iqr: f64,
    /// Median line width in pixels of a 1080-row frame; `None` without measurable lines.
    pub line_width_px_1080: Option<f64>,
}

fn hsv(p: [u8; 3]) -> (f64, f64, f64) {
    let (r, g, b) = (
        p[0] as f64 / 255.0,
        p[1] as f64 / 255.0,
        p[2] as f64 / 255.0,
    );
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let h = if d == 0.0 {
        0.0
    } else if max == r {
        60.0 * (((g - b) / d).rem_euclid(6.0))
    } else if max == g {
        60.0 * ((b - r) / d + 2.0)
    } else {
        60.0 * ((r - g) / d + 4.0)
    };
    let s = if max == 0.0 { 0.0 } else { d / max };
    (h, s, max)
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// Measures one image; `None` when it has almost no grass.
pub fn image_stats(img: &RgbImage) -> Option<ImageStats> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let mut hsvs = Vec::with_capacity(w * h);
    for p in img.pixels() {
        hsvs.push(hsv(p.0));
    }
    let grass: Vec<bool> = hsvs
        .iter()
        .map(|&(hh, s, v)| (60.0..=170.0).contains(&hh) && s > 0.2 && v > 0.12)
        .collect();
    let mut gh = Vec::new();
    let mut gs = Vec::new();
    let mut gv = Vec::new();
    for (k, &(hh, s, v)) in hsvs.iter().enumerate() {
        if grass[k] {
            gh.push(hh);
            gs.push(s);
            gv.push(v);
        }
    }
    if gv.len() < w * h / 20 {
        return None;
    }
    for v in [&mut gh, &mut gs, &mut gv] {
        v.sort_by(f64::total_cmp);
    }
    let v_med = quantile(&gv, 0.5);
    let white: Vec<bool> = hsvs
        .iter()
        .map(|&(_, s, v)| v >= v_med + 0.2 && s < 0.35)
        .collect();
    const MAX_RUN: usize = 40;
    // Horizontal and vertical white runs bounded by grass.
    let mut hrun = vec![usize::MAX; w * h];
    for y in 0..h {
        let mut x = 0;
        while x < w {
            if !white[y * w + x] {
                x += 1;
                continue;
            }
            let start = x;
            while x < w && white[y * w + x] {
                x += 1;
            }
            let len = x - start;
            let bounded = start > 0 && x < w && grass[y * w + start - 1] && grass[y * w + x];
            if bounded && len <= MAX_RUN {
                for xx in start..x {
                    hrun[y * w + xx] = len;
                }
            }
        }
    }
    let mut widths = Vec::new();
    for x in 0..w {
        let mut y = 0;
        while y < h {
            if !white[y * w + x] {
                y += 1;
                continue;
            }
            let start = y;
            while y < h && white[y * w + x] {
                y += 1;
            }
            let len = y - start;
            let bounded = start > 0 && y < h && grass[(start - 1) * w + x] && grass[y * w + x];
            for yy in start..y {
                let vr = if bounded && len <= MAX_RUN {
                    len
                } else {
                    usize::MAX
                };
                let m = vr.min(hrun[yy * w + x]);
                if m != usize::MAX {
                    widths.push(m as f64);
                }
            }
        }
    }
    widths.sort_by(f64::total_cmp);
    let scale = 1080.0 / h as f64;
    Some(ImageStats {
        grass_fraction: gv.len() as f64 / (w * h) as f64,
        grass_hue_deg: quantile(&gh, 0.5),
        grass_saturation: quantile(&gs, 0.5),
        grass_value: v_med,
        grass_value_iqr: quantile(&gv, 0.75) - quantile(&gv, 0.25),
        line_width_px_1080: (widths.len() >= 50).then(|| quantile(&widths, 0.5) * scale),
    })
}

/// Median and quartiles of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub n: usize,
    pub median: f64,
    pub q1: f64,
    pub q3: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Option<Spread> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(Spread {
            n: v.len(),
            median: quantile(&v, 0.5),
            q1: quantile(&v, 0.25),
            q3: quantile(&v, 0.75),
        })
    }
}

impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.3} [{:.3}, {:.3}] (n={})",
            self.median, self.q1, self.q3, self.n
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_a_drawn_line_on_grass() {
        // 1080 rows of grass with a vertical white line 5 px wide and a horizontal one 3 px.
        let mut img = RgbImage::from_pixel(400, 1080, image::Rgb([50, 120, 45]));
        for y in 0..1080 {
            for x in 100..105 {
                img.put_pixel(x, y, image::Rgb([235, 235, 235]));
            }
        }
        for y in 500..503 {
            for x in 0..400 {
                img.put_pixel(x, y, image::Rgb([235, 235, 235]));
            }
        }
        let s = image_stats(&img).unwrap();
        assert!((s.grass_hue_deg - 116.0).abs() < 1.0, "{s:?}");
        let lw = s.line_width_px_1080.unwrap();
        assert!((3.0..=5.0).contains(&lw), "{lw}");
        assert!(s.grass_fraction > 0.9);
    }
}
