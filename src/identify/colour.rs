//! Kit colours of one athlete detection: the dominant colour of the shirt (torso rows of the
//! box, central columns) and of the shorts, with grass, skin and minority pixels (numbers,
//! lines, arms) left out, and the brightness of the grass beside the athlete so that shadows
//! can be divided out per clip.
//!
//! Method: pixels of the torso window that the clip's grass model does not call grass, nor any of their four neighbours, (and,
//! unless the shirt itself is skin-coloured, that are not skin) vote in a coarse 8 x 8 x 8 sRGB
//! histogram; the densest 3 x 3 x 3 neighbourhood is the shirt's mode, refined as the mean of
//! the pixels near it (a mean-shift step). The shadow gain is the ratio of the clip's median
//! grass luminance to the grass luminance beside this athlete, applied in linear RGB before the
//! conversion to CIELAB (D65), where distances approximate perceived colour differences.

use image::RgbImage;

use crate::geom::ImageBox;

/// Where and how the kit colours are sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct KitParams {
    /// Torso rows as shares of the box height from its top; default 0.17..0.47 (below the
    /// head, above the hips).
    pub shirt_rows: (f64, f64),
    /// Shirt columns left out on each side, share of the box width; default 0.22 (arms).
    pub shirt_side_share: f64,
    /// Shorts rows as shares of the box height; default 0.52..0.64.
    pub shorts_rows: (f64, f64),
    /// Shorts columns left out on each side, share of the box width; default 0.25.
    pub shorts_side_share: f64,
    /// Boxes lower than this give no sample, pixels; default 14.
    pub min_height_px: f64,
    /// A mode needs at least this many pixels; default 12 ...
    pub min_mode_pixels: usize,
    /// ... or this share of the window's grid points when that is fewer (small boxes), but
    /// never fewer than 4 pixels; default 0.25.
    pub min_mode_share: f64,
    /// A pixel the grass model accepts is grass here only within this distance (8-bit sRGB)
    /// of either side's mean grass beside the box (left and right strips apart), when the box
    /// has grass beside it; default 60. A dark green shirt the clip's grass model takes for
    /// shadowed grass stays kit when the grass around the athlete is lighter (infinite: every
    /// pixel of the grass model is grass).
    pub local_grass_radius_srgb: f32,
    /// Pixels are read on a grid with about this many per window side at most; default 40
    /// (large boxes are subsampled).
    pub max_samples_per_side: usize,
    /// Mean-shift radius around the mode in 8-bit sRGB units; default 24.
    pub mode_radius_srgb: f32,
    /// Width of the grass strips beside the box, share of the box width; default 0.5.
    pub grass_strip_share: f64,
    /// Fewer grass pixels than this beside the box: no shadow reference; default 8.
    pub min_grass_pixels: usize,
}

impl Default for KitParams {
    fn default() -> Self {
        KitParams {
            shirt_rows: (0.17, 0.47),
            shirt_side_share: 0.22,
            shorts_rows: (0.52, 0.64),
            shorts_side_share: 0.25,
            min_height_px: 14.0,
            min_mode_pixels: 12,
            min_mode_share: 0.25,
            local_grass_radius_srgb: 60.0,
            max_samples_per_side: 40,
            mode_radius_srgb: 24.0,
            grass_strip_share: 0.5,
            min_grass_pixels: 8,
        }
    }
}

/// The kit colours of one detection, in linear RGB (components in [0, 1]) before the shadow
/// gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KitSample {
    pub shirt_linear: [f32; 3],
    pub shorts_linear: Option<[f32; 3]>,
    /// Linear luminance of the grass beside the athlete (None: too little grass there).
    pub grass_luminance: Option<f32>,
    /// Pixels in the shirt mode.
    pub shirt_pixels: usize,
}

/// sRGB component (0..=255) to linear light.
pub fn srgb_to_linear(c: u8) -> f32 {
    let v = c as f32 / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// A table of [`srgb_to_linear`] for the 256 values.
fn linear_table() -> [f32; 256] {
    let mut t = [0.0; 256];
    for (i, v) in t.iter_mut().enumerate() {
        *v = srgb_to_linear(i as u8);
    }
    t
}

/// Relative luminance (Y) of linear RGB.
pub fn luminance(rgb: [f32; 3]) -> f32 {
    0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]
}

/// CIELAB (D65 white) of linear RGB: L in [0, 100], a and b roughly in [-110, 110].
pub fn linear_to_lab(rgb: [f32; 3]) -> [f32; 3] {
    let [r, g, b] = rgb.map(|c| c.clamp(0.0, 1.0));
    let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.950_47;
    let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.088_83;
    let f = |t: f32| {
        if t > 216.0 / 24389.0 {
            t.cbrt()
        } else {
            (24389.0 / 27.0 * t + 16.0) / 116.0
        }
    };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// Euclidean distance in CIELAB (CIE76 delta E).
pub fn delta_e(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Skin: warm hue, moderate saturation, not dark (HSV on 8-bit RGB).
fn is_skin(rgb: [u8; 3]) -> bool {
    let [r, g, b] = rgb.map(|c| c as i32);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    if max < 60 || r != max || r - min < 25 {
        return false;
    }
    let sat = (max - min) as f32 / max as f32;
    // Hue between red and yellow: g above b, and g not far below r.
    let hue_ok = g >= b && (g - b) * 4 >= (r - min);
    hue_ok && (0.18..=0.68).contains(&sat)
}

/// The clip-level helper that samples kit colours: the grass lookup table and the linear-light
/// table, built once.
pub struct KitSampler {
    grass_lut: Vec<bool>,
    linear: [f32; 256],
    params: KitParams,
}

/// Mean sRGB of the grass beside a box, left and right (None: too little grass on that side).
type LocalGrass = [Option<[f32; 3]>; 2];

/// Pixels of whole channel values (0..=255) as three channel arrays padded to whole lanes, for
/// mean-shift steps. The sums of a step are whole numbers, exact in f32 in any order while they
/// stay below 2^24, that is for fewer than 65 793 pixels (kit windows hold at most 41 x 41
/// samples; a number reader's torso window reaches that only for boxes of about 400 x 1000 px,
/// where sums in any order round); they are taken branch-free in eight lanes, which the
/// compiler vectorises.
pub(crate) struct Channels {
    c: [Vec<f32>; 3],
}

const LANES: usize = 8;

impl Channels {
    pub(crate) fn new(pixels: impl ExactSizeIterator<Item = [f32; 3]>) -> Channels {
        let n = pixels.len();
        let padded = n.div_ceil(LANES) * LANES;
        let mut c = [(); 3].map(|_| Vec::with_capacity(padded));
        for p in pixels {
            for k in 0..3 {
                c[k].push(p[k]);
            }
        }
        // Padding pixels lie far outside any radius.
        c.iter_mut().for_each(|v| v.resize(padded, -1.0e6));
        Channels { c }
    }

    /// Channel sums and count of the pixels whose squared distance `d2` from `centre` passes
    /// `inside(d2)` (the caller's exact rule: `d2 <= r * r`, or `d2.sqrt() <= r`, which differ
    /// at rounding boundaries).
    pub(crate) fn sums_within(
        &self,
        centre: [f32; 3],
        inside: impl Fn(f32) -> bool,
    ) -> ([f32; 3], usize) {
        let mut acc = [[0.0f32; LANES]; 4];
        let [r, g, b] = &self.c;
        for ((rs, gs), bs) in r
            .chunks_exact(LANES)
            .zip(g.chunks_exact(LANES))
            .zip(b.chunks_exact(LANES))
        {
            for k in 0..LANES {
                let (d0, d1, d2) = (rs[k] - centre[0], gs[k] - centre[1], bs[k] - centre[2]);
                let w = if inside(d0 * d0 + d1 * d1 + d2 * d2) {
                    1.0
                } else {
                    0.0
                };
                acc[0][k] += w * rs[k];
                acc[1][k] += w * gs[k];
                acc[2][k] += w * bs[k];
                acc[3][k] += w;
            }
        }
        let total = |i: usize| acc[i].iter().sum::<f32>();
        ([total(0), total(1), total(2)], total(3) as usize)
    }
}

fn lut_index(p: [u8; 3]) -> usize {
    ((p[0] as usize >> 3) << 10) | ((p[1] as usize >> 3) << 5) | (p[2] as usize >> 3)
}

impl KitSampler {
    pub fn new(grass: &crate::field::GrassModel, params: KitParams) -> Self {
        KitSampler {
            grass_lut: grass.lookup_table(),
            linear: linear_table(),
            params,
        }
    }

    fn is_grass(&self, p: [u8; 3]) -> bool {
        self.grass_lut[lut_index(p)]
    }

    /// Grass at this athlete: the grass model's, and near the grass beside the box on either
    /// side when it has some there (`local`: mean sRGB of the left and right strips; each side
    /// apart, as mowing stripes may meet at the athlete).
    fn is_grass_here(&self, p: [u8; 3], local: LocalGrass) -> bool {
        if !self.is_grass(p) {
            return false;
        }
        let r2 = self.params.local_grass_radius_srgb.powi(2);
        let near = |g: &[f32; 3]| (0..3).map(|k| (p[k] as f32 - g[k]).powi(2)).sum::<f32>() <= r2;
        match local {
            [None, None] => true,
            [a, b] => a.as_ref().is_some_and(near) || b.as_ref().is_some_and(near),
        }
    }

    /// Pixels of a window (shares of the box), on a grid of at most `max_samples_per_side`
    /// per side, clipped to the image, and the number of grid points.
    fn window(
        &self,
        img: &RgbImage,
        b: &ImageBox,
        rows: (f64, f64),
        side_share: f64,
        local: LocalGrass,
    ) -> (Vec<[u8; 3]>, usize) {
        let (w, h) = (img.width() as f64, img.height() as f64);
        let x0 = (b.x_px + side_share * b.w_px).max(0.0);
        let x1 = (b.x_px + (1.0 - side_share) * b.w_px).min(w);
        let y0 = (b.y_px + rows.0 * b.h_px).max(0.0);
        let y1 = (b.y_px + rows.1 * b.h_px).min(h);
        if x1 - x0 < 1.0 || y1 - y0 < 1.0 {
            return (Vec::new(), 0);
        }
        let n = self.params.max_samples_per_side.max(2) as f64;
        let sx = ((x1 - x0) / n).max(1.0);
        let sy = ((y1 - y0) / n).max(1.0);
        // Pixels next to grass (blends of kit and grass at the body's edge, smeared by motion
        // blur) are left out: a pixel counts when its neighbours `d` pixels away on the four
        // sides are not grass either.
        let d = ((b.h_px / 60.0).round() as i64).max(1);
        let (wi, hi) = (img.width() as i64, img.height() as i64);
        let near_grass = |x: i64, y: i64| {
            [(x - d, y), (x + d, y), (x, y - d), (x, y + d)]
                .into_iter()
                .any(|(u, v)| {
                    u >= 0
                        && v >= 0
                        && u < wi
                        && v < hi
                        && self.is_grass_here(img.get_pixel(u as u32, v as u32).0, local)
                })
        };
        let mut out = Vec::new();
        let mut grid = 0usize;
        let mut y = y0;
        while y < y1 {
            let mut x = x0;
            while x < x1 {
                let p = img.get_pixel(x as u32, y as u32).0;
                grid += 1;
                if !self.is_grass_here(p, local) && !near_grass(x as i64, y as i64) {
                    out.push(p);
                }
                x += sx;
            }
            y += sy;
        }
        (out, grid)
    }

    /// Pixels a mode needs in a window of `grid` points ([`KitParams::min_mode_share`]).
    fn min_mode_pixels(&self, grid: usize) -> usize {
        let p = &self.params;
        let share = (p.min_mode_share * grid as f64).ceil() as usize;
        p.min_mode_pixels.min(share).max(4)
    }

    /// The dominant colour of `pixels` (grass left out; skin left out unless most pixels are
    /// skin), as mean linear RGB and the number of pixels in the mode, which needs `need`
    /// pixels at least.
    fn mode(&self, pixels: &[[u8; 3]], need: usize) -> Option<([f32; 3], usize)> {
        let not_grass = pixels;
        let no_skin: Vec<[u8; 3]> = not_grass.iter().copied().filter(|p| !is_skin(*p)).collect();
        let used = if no_skin.len() * 2 >= not_grass.len() {
            no_skin
        } else {
            not_grass.to_vec()
        };
        if used.len() < need {
            return None;
        }
        const LEVELS: usize = 8;
        let bin = |c: u8| (c as usize * LEVELS) / 256;
        let mut hist = [0u32; LEVELS * LEVELS * LEVELS];
        // Per bin also the channel sums of its pixels, for the seed's centroid below.
        let mut bin_sums = [[0u32; 3]; LEVELS * LEVELS * LEVELS];
        for p in &used {
            let k = (bin(p[0]) * LEVELS + bin(p[1])) * LEVELS + bin(p[2]);
            hist[k] += 1;
            for c in 0..3 {
                bin_sums[k][c] += p[c] as u32;
            }
        }
        // The 3x3x3 neighbourhood sum of every bin, as three separable passes (one per axis)
        // over the histogram.
        let idx = |r: usize, g: usize, b: usize| (r * LEVELS + g) * LEVELS + b;
        let pass = |src: &[u32; LEVELS * LEVELS * LEVELS], axis: usize| {
            let mut dst = [0u32; LEVELS * LEVELS * LEVELS];
            for r in 0..LEVELS {
                for g in 0..LEVELS {
                    for b in 0..LEVELS {
                        let c = [r, g, b];
                        let lo = c[axis].saturating_sub(1);
                        let hi = (c[axis] + 1).min(LEVELS - 1);
                        let mut s = 0;
                        for v in lo..=hi {
                            let mut q = c;
                            q[axis] = v;
                            s += src[idx(q[0], q[1], q[2])];
                        }
                        dst[idx(r, g, b)] = s;
                    }
                }
            }
            dst
        };
        let hood = pass(&pass(&pass(&hist, 2), 1), 0);
        let mut best = (0u32, 0usize, 0usize, 0usize);
        for r in 0..LEVELS {
            for g in 0..LEVELS {
                for b in 0..LEVELS {
                    // The bin itself breaks ties between neighbourhoods.
                    let s = 4 * hood[idx(r, g, b)] + hist[idx(r, g, b)];
                    if s > best.0 {
                        best = (s, r, g, b);
                    }
                }
            }
        }
        // The mean shift starts at the centroid of the pixels of the densest neighbourhood, not
        // at its middle bin's centre: a shirt whose colours straddle bin borders (a blurred
        // yellow or black one) can lie further than the radius from that centre, and a shift
        // starting there would gather too few pixels and give no sample at all. (Two tones 48-96
        // apart in one neighbourhood can put the centroid between them, away from both: a
        // fallback from the fullest bin's centroid, tried, found 2 more referees and 3 more
        // keepers on dfl/boxes but cost the held-out matches 6 boxes, so it is not used.)
        // Its pixel count is the neighbourhood sum already taken; its channel sums over the same
        // 3x3x3 bins (the bounds of `pass`).
        let seed_n = hood[idx(best.1, best.2, best.3)];
        let mut seed_sum = [0u32; 3];
        for r in best.1.saturating_sub(1)..=(best.1 + 1).min(LEVELS - 1) {
            for g in best.2.saturating_sub(1)..=(best.2 + 1).min(LEVELS - 1) {
                for b in best.3.saturating_sub(1)..=(best.3 + 1).min(LEVELS - 1) {
                    let k = idx(r, g, b);
                    for c in 0..3 {
                        seed_sum[c] += bin_sums[k][c];
                    }
                }
            }
        }
        if seed_n == 0 {
            return None;
        }
        let mut centre = seed_sum.map(|v| v as f32 / seed_n as f32);
        let radius2 = self.params.mode_radius_srgb * self.params.mode_radius_srgb;
        let mut members = 0;
        let channels = Channels::new(used.iter().map(|p| p.map(f32::from)));
        for _ in 0..3 {
            let sum;
            (sum, members) = channels.sums_within(centre, |d2| d2 <= radius2);
            if members == 0 {
                return None;
            }
            centre = sum.map(|s| s / members as f32);
        }
        if members < need {
            return None;
        }
        // Mean in linear light of the members around the final centre.
        let mut sum = [0f32; 3];
        let mut count = 0usize;
        for p in &used {
            let d2: f32 = (0..3).map(|k| (p[k] as f32 - centre[k]).powi(2)).sum();
            if d2 <= radius2 {
                for k in 0..3 {
                    sum[k] += self.linear[p[k] as usize];
                }
                count += 1;
            }
        }
        if count < need {
            return None;
        }
        Some((sum.map(|s| s / count as f32), count))
    }

    /// The grass pixels in strips left and right of the lower half of the box: their mean
    /// linear luminance (None: fewer than `min_grass_pixels`), and the mean sRGB of each
    /// strip's (None for a strip with fewer than `min_grass_pixels / 2`).
    fn grass_beside(&self, img: &RgbImage, b: &ImageBox) -> (Option<f32>, LocalGrass) {
        let strip = self.params.grass_strip_share * b.w_px.max(4.0);
        let (w, h) = (img.width() as f64, img.height() as f64);
        let y0 = (b.y_px + 0.5 * b.h_px).max(0.0);
        let y1 = (b.y_px + b.h_px).min(h);
        let mut sum = 0.0f32;
        let mut n = 0usize;
        let mut local: LocalGrass = [None, None];
        for (side, (x0, x1)) in [
            (b.x_px - strip, b.x_px),
            (b.x_px + b.w_px, b.x_px + b.w_px + strip),
        ]
        .into_iter()
        .enumerate()
        {
            let (x0, x1) = (x0.max(0.0), x1.min(w));
            if x1 - x0 < 1.0 || y1 - y0 < 1.0 {
                continue;
            }
            let sx = ((x1 - x0) / 8.0).max(1.0);
            let sy = ((y1 - y0) / 16.0).max(1.0);
            let mut srgb = [0f32; 3];
            let mut m = 0usize;
            let mut y = y0;
            while y < y1 {
                let mut x = x0;
                while x < x1 {
                    let p = img.get_pixel(x as u32, y as u32).0;
                    if self.is_grass(p) {
                        sum += luminance(p.map(|c| self.linear[c as usize]));
                        for k in 0..3 {
                            srgb[k] += p[k] as f32;
                        }
                        m += 1;
                    }
                    x += sx;
                }
                y += sy;
            }
            n += m;
            if m > 0 && 2 * m >= self.params.min_grass_pixels {
                local[side] = Some(srgb.map(|c| c / m as f32));
            }
        }
        (
            (n >= self.params.min_grass_pixels).then(|| sum / n as f32),
            local,
        )
    }

    /// The kit colours of the athlete in box `b` (None: box too small, or no clear shirt
    /// colour).
    pub fn sample(&self, img: &RgbImage, b: &ImageBox) -> Option<KitSample> {
        let p = &self.params;
        if !(b.h_px >= p.min_height_px && b.w_px >= 2.0) {
            return None;
        }
        let (grass_luminance, local) = self.grass_beside(img, b);
        let (shirt, grid) = self.window(img, b, p.shirt_rows, p.shirt_side_share, local);
        let (shirt_linear, shirt_pixels) = self.mode(&shirt, self.min_mode_pixels(grid))?;
        let (shorts, grid) = self.window(img, b, p.shorts_rows, p.shorts_side_share, local);
        let shorts_linear = self.mode(&shorts, self.min_mode_pixels(grid)).map(|m| m.0);
        Some(KitSample {
            shirt_linear,
            shorts_linear,
            grass_luminance,
            shirt_pixels,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::GrassModel;
    use image::Rgb;

    fn grass() -> GrassModel {
        GrassModel::new(110.0, 20.0, 0.2, 0.1, 0.95)
    }

    /// A grass image with a figure: shirt rows in `shirt`, a number block in `number`, shorts
    /// below, skin head and legs.
    fn figure(shirt: [u8; 3], number: [u8; 3], shade: f32) -> (RgbImage, ImageBox) {
        // Shade in linear light, as a shadow scales radiance.
        let to_srgb = |v: f32| {
            let v = v.clamp(0.0, 1.0);
            let e = if v <= 0.003_130_8 {
                12.92 * v
            } else {
                1.055 * v.powf(1.0 / 2.4) - 0.055
            };
            (e * 255.0).round() as u8
        };
        let s = |c: [u8; 3]| Rgb(c.map(|v| to_srgb(srgb_to_linear(v) * shade)));
        let mut img = RgbImage::from_pixel(120, 160, s([50, 130, 45]));
        let b = ImageBox::new(40.0, 20.0, 40.0, 120.0);
        for y in 20..140 {
            for x in 45..75 {
                let t = (y - 20) as f64 / 120.0;
                let c = if t < 0.14 {
                    [205, 160, 130]
                } else if t < 0.5 {
                    if (55..65).contains(&x) && (0.25..0.4).contains(&t) {
                        number
                    } else {
                        shirt
                    }
                } else if t < 0.66 {
                    [20, 20, 24]
                } else {
                    [205, 160, 130]
                };
                img.put_pixel(x, y, s(c));
            }
        }
        (img, b)
    }

    #[test]
    fn lab_of_white_black_and_red() {
        let w = linear_to_lab([1.0, 1.0, 1.0]);
        assert!((w[0] - 100.0).abs() < 0.1 && w[1].abs() < 0.1 && w[2].abs() < 0.1);
        let k = linear_to_lab([0.0, 0.0, 0.0]);
        assert!(k[0].abs() < 1e-3);
        let r = linear_to_lab([1.0, 0.0, 0.0]);
        // sRGB red is L 53.2, a 80.1, b 67.2.
        assert!(
            (r[0] - 53.2).abs() < 0.3 && (r[1] - 80.1).abs() < 0.5 && (r[2] - 67.2).abs() < 0.5
        );
    }

    #[test]
    fn shirt_mode_ignores_the_number_and_the_shadow_is_divided_out() {
        let sampler = KitSampler::new(&grass(), KitParams::default());
        let (lit, b) = figure([200, 20, 30], [245, 245, 245], 1.0);
        let a = sampler.sample(&lit, &b).expect("sample");
        let lab = linear_to_lab(a.shirt_linear);
        let want = linear_to_lab([200, 20, 30].map(srgb_to_linear));
        assert!(delta_e(&lab, &want) < 3.0, "{lab:?} vs {want:?}");
        let shorts = linear_to_lab(a.shorts_linear.expect("shorts"));
        assert!(shorts[0] < 12.0, "{shorts:?}");
        // The same figure in a shadow: after the gain the shirt matches the lit one.
        let (dark, b) = figure([200, 20, 30], [245, 245, 245], 0.4);
        let d = sampler.sample(&dark, &b).expect("sample");
        let gain = a.grass_luminance.unwrap() / d.grass_luminance.unwrap();
        let raw = delta_e(&linear_to_lab(d.shirt_linear), &lab);
        let fixed = delta_e(&linear_to_lab(d.shirt_linear.map(|c| c * gain)), &lab);
        assert!(raw > 10.0 && fixed < 3.0, "raw {raw} fixed {fixed}");
    }

    /// A shirt whose pixels straddle the corner of eight histogram bins (every colour of
    /// 190-194 in each channel: bins 32 wide, whose centres lie 27.7 from the corner at 192,
    /// beyond the mode radius of 24) is found whole: the shift starts from the pixels'
    /// centroid, not from a bin's centre (which would gather none of them and give no sample).
    #[test]
    fn a_shirt_on_a_bin_corner_is_found() {
        let sampler = KitSampler::new(&grass(), KitParams::default());
        let pixels: Vec<[u8; 3]> = (190..195u8)
            .flat_map(|r| (190..195u8).flat_map(move |g| (190..195u8).map(move |b| [r, g, b])))
            .collect();
        let (linear, n) = sampler.mode(&pixels, 12).expect("a mode");
        assert_eq!(n, 125);
        let want = linear_to_lab([192, 192, 192].map(srgb_to_linear));
        let lab = linear_to_lab(linear);
        assert!(delta_e(&lab, &want) < 1.5, "{lab:?} vs {want:?}");
        // The same with a second, smaller colour: the larger one is the mode.
        let mut two = pixels.clone();
        two.extend((0..20).map(|i| [30 + i % 3, 40, 200]));
        assert_eq!(sampler.mode(&two, 12).map(|m| m.1), Some(125));
    }

    #[test]
    fn skin_coloured_shirts_are_kept() {
        let sampler = KitSampler::new(&grass(), KitParams::default());
        let (img, b) = figure([210, 150, 110], [25, 25, 30], 1.0);
        let s = sampler.sample(&img, &b).expect("sample");
        let want = linear_to_lab([210, 150, 110].map(srgb_to_linear));
        assert!(delta_e(&linear_to_lab(s.shirt_linear), &want) < 4.0);
    }

    #[test]
    fn tiny_or_grass_only_boxes_give_nothing() {
        let sampler = KitSampler::new(&grass(), KitParams::default());
        let img = RgbImage::from_pixel(100, 100, Rgb([50, 130, 45]));
        assert!(sampler
            .sample(&img, &ImageBox::new(10.0, 10.0, 20.0, 60.0))
            .is_none());
        let (fig, _) = figure([20, 40, 140], [245, 245, 245], 1.0);
        assert!(sampler
            .sample(&fig, &ImageBox::new(40.0, 20.0, 4.0, 10.0))
            .is_none());
        // Outside the image.
        assert!(sampler
            .sample(&fig, &ImageBox::new(500.0, 500.0, 40.0, 120.0))
            .is_none());
    }

    #[test]
    fn lane_sums_are_the_plain_sums() {
        let mut r = crate::rng::Rng::new(11);
        for n in [0usize, 1, 7, 8, 9, 100, 1001] {
            let px: Vec<[f32; 3]> = (0..n)
                .map(|_| [0; 3].map(|_| r.range(0.0, 255.0).round() as f32))
                .collect();
            let ch = Channels::new(px.iter().copied());
            for _ in 0..5 {
                let c = [0; 3].map(|_| r.range(0.0, 255.0) as f32);
                let r2 = r.range(100.0, 20000.0) as f32;
                let (mut s, mut m) = ([0f32; 3], 0usize);
                for p in &px {
                    let d: f32 = (0..3).map(|k| (p[k] - c[k]).powi(2)).sum();
                    if d <= r2 {
                        (0..3).for_each(|k| s[k] += p[k]);
                        m += 1;
                    }
                }
                assert_eq!(ch.sums_within(c, |d| d <= r2), (s, m), "{n} pixels");
                // The root rule, as the number reader's shirt colour uses it.
                let r = r2.sqrt();
                let (mut s, mut m) = ([0f32; 3], 0usize);
                for p in &px {
                    let (d0, d1, d2) = (p[0] - c[0], p[1] - c[1], p[2] - c[2]);
                    if (d0 * d0 + d1 * d1 + d2 * d2).sqrt() <= r {
                        (0..3).for_each(|k| s[k] += p[k]);
                        m += 1;
                    }
                }
                assert_eq!(ch.sums_within(c, |d| d.sqrt() <= r), (s, m), "{n} pixels");
            }
        }
    }
}
