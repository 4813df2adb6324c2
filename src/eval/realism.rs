//! Realism figures measured the same way on rendered and on real frames: grass colour, line
//! width, athlete height and markings visible per frame (issue: synthetic clips).
//!
//! Grass pixels: hue 60-170 degrees, saturation > 0.2, value > 0.12. Line pixels: brighter than
//! the image's median grass value by 0.2 or more, saturation < 0.35. The line width at a line
//! pixel is the shorter of its horizontal and vertical white runs that are bounded by grass on
//! both ends within 40 px (an unbounded direction does not count); widths are scaled to a
//! 1080-row frame so that frames of any size compare.
//!
//! Blur ([`ImageStats::edge_spread_px_1080`]): across every grass-bounded line run (rows and
//! columns), the distance between the points where the brightness has risen 10% and 90% of the
//! way from the grass beside the line to the line's peak, on each side of the run; the median,
//! scaled to 1080 rows (a sharp drawn edge gives about 0.8 px, the real broadcast frames 2-3).
//! JPEG blockiness ([`blockiness`]): on pairs of neighbouring grass pixels, the mean absolute
//! luma step across the 8 x 8 block borders of the stored image divided by the mean step
//! inside the blocks (1 for an image without block artefacts). Crowding ([`crowded_share`]): the
//! share of athlete boxes that overlap another athlete's box.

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
    /// Median 10-90% rise of the line edges in pixels of a 1080-row frame (blur); `None`
    /// without measurable lines.
    pub edge_spread_px_1080: Option<f64>,
    /// Median rise of the line edges: line peak value minus the grass value beside it (HSV
    /// value, 0-1); `None` without measurable lines.
    pub line_contrast: Option<f64>,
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

/// Grass in HSV (degrees, 0-1, 0-1): hue 60-170, saturation > 0.2, value > 0.12.
fn is_grass((h, s, v): (f64, f64, f64)) -> bool {
    (60.0..=170.0).contains(&h) && s > 0.2 && v > 0.12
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
    let grass: Vec<bool> = hsvs.iter().map(|&hsv| is_grass(hsv)).collect();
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
    let value: Vec<f64> = hsvs.iter().map(|h| h.2).collect();
    let mut edges: Vec<(f64, f64)> = Vec::new();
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
                let row = &value[y * w..(y + 1) * w];
                edges.extend(run_edge_spreads(row, &grass[y * w..(y + 1) * w], start, x));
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
            if bounded && len <= MAX_RUN {
                let lo = start.saturating_sub(EDGE_REACH);
                let hi = (y + EDGE_REACH).min(h);
                let col: Vec<f64> = (lo..hi).map(|yy| value[yy * w + x]).collect();
                let col_grass: Vec<bool> = (lo..hi).map(|yy| grass[yy * w + x]).collect();
                edges.extend(run_edge_spreads(&col, &col_grass, start - lo, y - lo));
            }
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
    let mut spreads: Vec<f64> = edges.iter().map(|e| e.0).collect();
    let mut rises: Vec<f64> = edges.iter().map(|e| e.1).collect();
    spreads.sort_by(f64::total_cmp);
    rises.sort_by(f64::total_cmp);
    let scale = 1080.0 / h as f64;
    Some(ImageStats {
        grass_fraction: gv.len() as f64 / (w * h) as f64,
        grass_hue_deg: quantile(&gh, 0.5),
        grass_saturation: quantile(&gs, 0.5),
        grass_value: v_med,
        grass_value_iqr: quantile(&gv, 0.75) - quantile(&gv, 0.25),
        line_width_px_1080: (widths.len() >= 50).then(|| quantile(&widths, 0.5) * scale),
        edge_spread_px_1080: (spreads.len() >= 50).then(|| quantile(&spreads, 0.5) * scale),
        line_contrast: (rises.len() >= 50).then(|| quantile(&rises, 0.5)),
    })
}

/// How far beyond a line run its edges are followed, pixels.
const EDGE_REACH: usize = 8;

/// The 10-90% rise and the height of the rise (peak minus grass) of the two edges of the line
/// run `start..end` of a brightness profile
/// (`grass` marks its grass pixels): from the median of the grass pixels within `EDGE_REACH`
/// beyond the edge (at least three of them) up to the run's peak, linearly interpolated; an edge
/// whose rise is under 0.15 is not measured.
fn run_edge_spreads(profile: &[f64], grass: &[bool], start: usize, end: usize) -> Vec<(f64, f64)> {
    let peak = profile[start..end].iter().copied().fold(f64::MIN, f64::max);
    let mut out = Vec::new();
    for side in [-1i64, 1] {
        // Pixels walking outwards from the run's edge into the grass.
        let outward: Vec<usize> = (0..EDGE_REACH as i64)
            .map(|k| {
                if side < 0 {
                    start as i64 - 1 - k
                } else {
                    end as i64 + k
                }
            })
            .take_while(|&i| i >= 0 && (i as usize) < profile.len())
            .map(|i| i as usize)
            .collect();
        let mut base: Vec<f64> = outward
            .iter()
            .filter(|&&i| grass[i])
            .map(|&i| profile[i])
            .collect();
        if base.len() < 3 {
            continue;
        }
        base.sort_by(f64::total_cmp);
        let g = base[base.len() / 2];
        if peak - g < 0.15 {
            continue;
        }
        // The profile from deep in the grass across the edge to the run's middle.
        let mid = (start + end) / 2;
        let mut walk: Vec<f64> = outward.iter().rev().map(|&i| profile[i]).collect();
        if side < 0 {
            walk.extend((start..=mid).map(|i| profile[i]));
        } else {
            walk.extend((mid..end).rev().map(|i| profile[i]));
        }
        // Walking back from this side's peak: the last point below each level, interpolated to
        // the next one (grass texture far out that happens to reach the low level does not
        // count).
        let top = walk
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .map_or(0, |m| m.0);
        let crossing = |level: f64| -> Option<f64> {
            let t = g + level * (peak - g);
            // (None when this side never reaches the level before the run's middle.)
            let k = walk[..top].iter().rposition(|&v| v < t)?;
            if walk[top] < t {
                return None;
            }
            let next = walk[k + 1];
            Some(k as f64 + (t - walk[k]) / (next - walk[k]).max(1e-9))
        };
        if let (Some(a), Some(b)) = (crossing(0.1), crossing(0.9)) {
            if b >= a {
                out.push((b - a, peak - g));
            }
        }
    }
    out
}

/// JPEG blockiness of a stored image (before any resizing): the mean absolute luma step
/// between horizontally or vertically neighbouring grass pixels across 8 x 8 block borders,
/// over the mean step inside the blocks; `None` with fewer than 1000 pairs of either kind.
pub fn blockiness(img: &RgbImage) -> Option<f64> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let mut luma = Vec::with_capacity(w * h);
    let mut grass = Vec::with_capacity(w * h);
    for p in img.pixels() {
        grass.push(is_grass(hsv(p.0)));
        let [r, g, b] = p.0.map(f64::from);
        luma.push(0.299 * r + 0.587 * g + 0.114 * b);
    }
    let mut border = (0.0f64, 0usize);
    let mut inner = (0.0f64, 0usize);
    let mut add = |a: usize, b: usize, across: bool| {
        if grass[a] && grass[b] {
            let d = (luma[a] - luma[b]).abs();
            let acc = if across { &mut border } else { &mut inner };
            acc.0 += d;
            acc.1 += 1;
        }
    };
    for y in 0..h {
        for x in 0..w.saturating_sub(1) {
            add(y * w + x, y * w + x + 1, x % 8 == 7);
        }
    }
    for y in 0..h.saturating_sub(1) {
        for x in 0..w {
            add(y * w + x, (y + 1) * w + x, y % 8 == 7);
        }
    }
    (border.1 >= 1000 && inner.1 >= 1000 && inner.0 > 0.0)
        .then(|| (border.0 / border.1 as f64) / (inner.0 / inner.1 as f64))
}

/// Share of the boxes (x, y, w, h, in pixels or normalised) that overlap another box of the
/// same frame with a positive area (boxes that only touch do not); `None` for no boxes.
pub fn crowded_share(frames: &[Vec<[f64; 4]>]) -> Option<f64> {
    let mut n = 0usize;
    let mut crowded = 0usize;
    for boxes in frames {
        for (i, a) in boxes.iter().enumerate() {
            n += 1;
            let overlaps = boxes.iter().enumerate().any(|(j, b)| {
                j != i
                    && (a[0] + a[2]).min(b[0] + b[2]) - a[0].max(b[0]) > 0.0
                    && (a[1] + a[3]).min(b[1] + b[3]) - a[1].max(b[1]) > 0.0
            });
            crowded += usize::from(overlaps);
        }
    }
    (n > 0).then(|| crowded as f64 / n as f64)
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
        // Hard-edged lines: the 10-90% rise lies within one pixel.
        let spread = s.edge_spread_px_1080.unwrap();
        assert!(spread <= 1.0, "{spread}");
    }

    #[test]
    fn a_blurred_line_spreads_its_edges() {
        // A 6 px line whose edges ramp over 4 px on each side (a box blur of the sharp one).
        let mut img = RgbImage::from_pixel(400, 1080, image::Rgb([50, 120, 45]));
        for y in 0..1080 {
            for (k, x) in (96..110).enumerate() {
                let t = match k {
                    0..=3 => (k as f32 + 1.0) / 5.0,
                    10..=13 => (14 - k) as f32 / 5.0,
                    _ => 1.0,
                };
                let mix = |g: f32, l: f32| (g + t * (l - g)).round() as u8;
                img.put_pixel(
                    x,
                    y,
                    image::Rgb([mix(50.0, 235.0), mix(120.0, 235.0), mix(45.0, 235.0)]),
                );
            }
        }
        let s = image_stats(&img).unwrap();
        let spread = s.edge_spread_px_1080.unwrap();
        // Levels 0.1 and 0.9 of a linear ramp over 5 steps lie 4 px apart (0.8 of 5).
        assert!((3.5..=4.5).contains(&spread), "{spread}");
    }

    #[test]
    fn a_line_whose_peak_is_on_one_side_is_measured_on_that_side_only() {
        // Grass, a run at 0.6 with its peak 0.95 at the right end, grass: the left side never
        // reaches 90% of the rise before the run's middle (it once indexed past the walk).
        let mut profile = vec![0.3; 8];
        profile.extend([0.6, 0.6, 0.6, 0.95]);
        profile.extend(vec![0.3; 8]);
        let grass: Vec<bool> = profile.iter().map(|&v| v < 0.5).collect();
        let edges = run_edge_spreads(&profile, &grass, 8, 12);
        assert_eq!(edges.len(), 1, "{edges:?}");
        assert!(
            edges[0].0 <= 1.0 && (edges[0].1 - 0.65).abs() < 1e-9,
            "{edges:?}"
        );
    }

    #[test]
    fn blockiness_is_one_without_blocks_and_grows_with_them() {
        // Grass with a smooth gradient: no block borders.
        let smooth = RgbImage::from_fn(256, 256, |x, y| {
            image::Rgb([40 + (x / 16) as u8, 110 + ((x + y) % 7) as u8, 40])
        });
        let b = blockiness(&smooth).unwrap();
        assert!((0.8..1.25).contains(&b), "{b}");
        // Flat 8 x 8 blocks of different shades: every step falls on a border.
        let blocky = RgbImage::from_fn(256, 256, |x, y| {
            image::Rgb([
                40,
                110 + ((x / 8 + y / 8) % 3) as u8 * 4 + ((x + y) % 2) as u8,
                40,
            ])
        });
        let b = blockiness(&blocky).unwrap();
        assert!(b > 3.0, "{b}");
    }

    #[test]
    fn crowded_boxes_are_the_overlapping_ones() {
        let frames = vec![
            vec![
                [0.0, 0.0, 10.0, 30.0],
                [5.0, 2.0, 10.0, 30.0],
                [100.0, 0.0, 10.0, 30.0],
            ],
            vec![[0.0, 0.0, 10.0, 30.0], [10.0, 0.0, 10.0, 30.0]],
        ];
        // Two of the first frame overlap; boxes that only touch do not.
        assert_eq!(crowded_share(&frames), Some(0.4));
        assert_eq!(crowded_share(&[]), None);
    }
}
