//! Foreground on the working image and its connected components.
//!
//! Foreground is every working pixel inside the field mask that is not grass (the frame's grass
//! colour model covers the stadium's shadow levels, and athletes' cast shadows keep the grass
//! hue, so they stay background) or is much darker than the local grass ([`Background`]: dark
//! kits that compression tints green). White markings are removed before the components are
//! taken, so players standing on lines do not grow line arms: with a camera, whitish pixels in
//! a band around the projected pitch markings ([`marking_band`]); with or without one, whitish
//! pixels whose horizontal or vertical run of foreground is no wider than a far line (or the
//! strands of a goal net).

use crate::field::mask::{FieldMask, WorkImage};

/// A connected component of the working foreground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Blob {
    pub label: u32,
    /// Working-pixel box, [x0, x1) x [y0, y1).
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
    pub pixels: usize,
}

impl Blob {
    pub fn width(&self) -> usize {
        self.x1 - self.x0
    }
    pub fn height(&self) -> usize {
        self.y1 - self.y0
    }
}

/// The labelled foreground of one frame.
pub(crate) struct Labels {
    pub width: usize,
    pub height: usize,
    /// 0 = background, else the blob label (1-based index into `blobs`).
    pub label: Vec<u32>,
    pub blobs: Vec<Blob>,
}

/// How white markings are told from athletes.
pub(crate) struct LineTest<'a> {
    /// With a camera: on the working pixels near a projected pitch marking, the widest run
    /// (display working pixels, [`marking_band`]) a marking makes there; 0 elsewhere. Whitish
    /// pixels there whose narrower run (horizontal run times `pixel_aspect`, or vertical run)
    /// is no wider are markings; wider whitish regions there are kits on the line.
    pub band: Option<&'a [u8]>,
    /// Display width over height of a stored pixel.
    pub pixel_aspect: f32,
    /// Whitish runs no wider than this (display working pixels: horizontal runs times
    /// `pixel_aspect`) are markings (or goal nets).
    pub max_width_px: f32,
    /// A pixel is whitish when max(R, G, B) >= this ...
    pub white_min: u8,
    /// ... and (max - min) / max <= this.
    pub white_sat_max: f32,
}

/// The local grass brightness: per block of the working image, the brightness (max channel)
/// below which a pixel is too dark to be grass, a share of the block's median grass
/// brightness. Dark kits take on the grass hue in compressed footage (chroma is subsampled), so
/// hue alone calls them grass; brightness against the local grass (stripes, stadium shadows)
/// tells them apart, while athletes' cast shadows (which darken grass less) stay background.
pub(crate) struct Background {
    block: usize,
    cols: usize,
    rows: usize,
    median: Vec<u8>,
    dark_below: Vec<u8>,
}

impl Background {
    pub fn new(wi: &WorkImage, block: usize, dark_ratio: f32) -> Background {
        let b = block.max(1);
        let (cols, rows) = (wi.width.div_ceil(b), wi.height.div_ceil(b));
        let mut hists = vec![[0u16; 64]; cols * rows];
        let mut counts = vec![0u32; cols * rows];
        for y in 0..wi.height {
            for x in 0..wi.width {
                let i = y * wi.width + x;
                if wi.grass[i] != 0 {
                    let k = (y / b) * cols + x / b;
                    let h = &mut hists[k][(wi.max_c[i] >> 2) as usize];
                    *h = h.saturating_add(1);
                    counts[k] += 1;
                }
            }
        }
        let median = |h: &[u16; 64], n: u32| -> u8 {
            let mut acc = 0u32;
            for (v, c) in h.iter().enumerate() {
                acc += *c as u32;
                if 2 * acc >= n {
                    return ((v << 2) + 2) as u8;
                }
            }
            255
        };
        let min_count = (b * b / 8).max(4) as u32;
        let mut med: Vec<Option<u8>> = hists
            .iter()
            .zip(&counts)
            .map(|(h, &n)| (n >= min_count).then(|| median(h, n)))
            .collect();
        // Blocks with too little grass take the nearest block's value along the row, else the
        // overall median.
        let mut all: Vec<u8> = med.iter().flatten().copied().collect();
        all.sort_unstable();
        let fallback = all.get(all.len() / 2).copied().unwrap_or(128);
        for r in 0..rows {
            let row = &mut med[r * cols..(r + 1) * cols];
            let known: Vec<(usize, u8)> = row
                .iter()
                .enumerate()
                .filter_map(|(c, v)| v.map(|v| (c, v)))
                .collect();
            for (c, v) in row.iter_mut().enumerate() {
                if v.is_none() {
                    *v = known
                        .iter()
                        .min_by_key(|(k, _)| k.abs_diff(c))
                        .map(|(_, v)| *v)
                        .or(Some(fallback));
                }
            }
        }
        let median: Vec<u8> = med.into_iter().map(|m| m.unwrap_or(fallback)).collect();
        let dark_below = median
            .iter()
            .map(|&m| (m as f32 * dark_ratio) as u8)
            .collect();
        Background {
            block: b,
            cols,
            rows,
            median,
            dark_below,
        }
    }

    /// Brightness below which the working pixel (x, y) is not grass.
    #[inline]
    pub fn dark_below(&self, x: usize, y: usize) -> u8 {
        self.dark_below[self.index(x, y)]
    }

    /// Median grass brightness around the working pixel (x, y).
    #[inline]
    pub fn median(&self, x: usize, y: usize) -> u8 {
        self.median[self.index(x, y)]
    }

    /// The block column of working column x.
    #[inline]
    pub fn column(&self, x: usize) -> usize {
        (x / self.block).min(self.cols - 1)
    }

    /// [`Background::dark_below`] of the blocks of working row y, by block column.
    #[inline]
    pub fn dark_row(&self, y: usize) -> &[u8] {
        let r = (y / self.block).min(self.rows - 1);
        &self.dark_below[r * self.cols..(r + 1) * self.cols]
    }

    fn index(&self, x: usize, y: usize) -> usize {
        let (c, r) = (
            (x / self.block).min(self.cols - 1),
            (y / self.block).min(self.rows - 1),
        );
        r * self.cols + c
    }
}

/// The grass test at input resolution, for working pixels the box-downscale called grass: a
/// far athlete in a dark kit is 3-5 input pixels wide, and averaged with the grass beside it
/// he takes its colour; any one of the input pixels under a working pixel that is not grass
/// (or is darker than the local grass allows) makes it foreground.
pub(crate) struct FineTest<'a> {
    pub img: &'a image::RgbImage,
    /// The frame's grass lookup table ([`crate::field::mask::lut_index`]).
    pub lut: &'a [bool],
    /// Working-image downscale factor.
    pub scale: usize,
    /// Whitish input pixels (max(R, G, B) >= this, with `white_sat_max`) near a projected
    /// marking (`band`, with a camera) do not count: a thin line averaged into the grass is
    /// not an athlete.
    pub white_min: u8,
    pub white_sat_max: f32,
    pub band: Option<&'a [u8]>,
    /// Per working pixel: 1 where the test applies (where athletes are small enough to vanish
    /// in the downscale), or `None` for everywhere.
    pub applies: Option<Vec<u8>>,
}

impl FineTest<'_> {
    /// Whether an input pixel fails the grass test: not grass, or darker than `dark_below`;
    /// a whitish pixel near a marking (`near_line`) passes.
    #[inline(always)]
    fn fails(&self, px: &[u8], near_line: bool, dark_below: u8) -> bool {
        let px = [px[0], px[1], px[2]];
        let mx = px[0].max(px[1]).max(px[2]);
        if mx < dark_below {
            // Darker than the local grass: only the marking exception can pass it.
            return !near_line || !self.is_white(px, mx);
        }
        if self.lut[crate::field::mask::lut_index(px)] {
            return false;
        }
        !(near_line && self.is_white(px, mx))
    }

    #[inline(always)]
    fn is_white(&self, px: [u8; 3], mx: u8) -> bool {
        let mn = px[0].min(px[1]).min(px[2]);
        mx >= self.white_min && (mx - mn) as f32 <= self.white_sat_max * mx as f32
    }

    /// Whether one of the input pixels under working pixel (x, y) (index `i` in the working
    /// image) is not grass.
    #[inline]
    fn any_fine(&self, x: usize, y: usize, i: usize, dark_below: u8) -> bool {
        if self.applies.as_ref().is_some_and(|a| a[i] == 0) {
            return false;
        }
        let s = self.scale;
        let iw = self.img.width() as usize;
        let raw = self.img.as_raw();
        let near_line = self.band.is_some_and(|b| b[i] != 0);
        if s == 2 {
            // The common 1080p case: the 2 x 2 input pixels read straight.
            let a = &raw[3 * (2 * y * iw + 2 * x)..][..6];
            let b = &raw[3 * ((2 * y + 1) * iw + 2 * x)..][..6];
            return self.fails(&a[..3], near_line, dark_below)
                || self.fails(&a[3..], near_line, dark_below)
                || self.fails(&b[..3], near_line, dark_below)
                || self.fails(&b[3..], near_line, dark_below);
        }
        (0..s).any(|dy| {
            let row = 3 * ((y * s + dy) * iw + x * s);
            raw[row..row + 3 * s]
                .chunks_exact(3)
                .any(|px| self.fails(px, near_line, dark_below))
        })
    }
}

/// Foreground mask (1 = athlete candidate) of the working image.
pub(crate) fn foreground(
    wi: &WorkImage,
    fm: &FieldMask,
    bg: &Background,
    top_margin_px: u32,
    lines: &LineTest,
    fine: Option<&FineTest>,
) -> Vec<u8> {
    let (w, h) = (wi.width, wi.height);
    let mut fg = vec![0u8; w * h];
    let tops: Vec<usize> = fm.top[..w]
        .iter()
        .map(|t| t.saturating_sub(top_margin_px) as usize)
        .collect();
    let bottoms: Vec<usize> = fm.bottom[..w]
        .iter()
        .map(|b| (*b as usize).min(h))
        .collect();
    let block_of: Vec<usize> = (0..w).map(|x| bg.column(x)).collect();
    // Row by row (the input rows the fine test reads stay in cache).
    for y in 0..h {
        let dark_row = bg.dark_row(y);
        for x in 0..w {
            if y < tops[x] || y >= bottoms[x] {
                continue;
            }
            let i = y * w + x;
            let dark = dark_row[block_of[x]];
            let mut on = wi.grass[i] == 0 || wi.max_c[i] < dark;
            if !on {
                if let Some(f) = fine {
                    on = f.any_fine(x, y, i, dark);
                }
            }
            fg[i] = on as u8;
        }
    }
    let sat = lines.white_sat_max.clamp(0.0, 1.0);
    let is_white = |i: usize| {
        let (mn, mx) = (wi.min_c[i], wi.max_c[i]);
        mx >= lines.white_min && (mx - mn) as f32 <= sat * mx as f32
    };
    // Only whitish foreground can be a marking: the runs are needed there alone.
    let white: Vec<u8> = (0..w * h)
        .map(|i| (fg[i] != 0 && is_white(i)) as u8)
        .collect();
    let (hrun, vrun) = runs_at(&fg, &white, w, h);
    // Runs of whitish foreground alone, for the band test: the blurred halo of a line is
    // foreground but not whitish, and must not make the line look as wide as a kit.
    let white_runs = lines.band.map(|_| runs_at(&white, &white, w, h));
    let t = lines.max_width_px;
    for (i, _) in white.iter().enumerate().filter(|(_, v)| **v != 0) {
        let thin = (hrun[i] as f32 * lines.pixel_aspect) <= t || (vrun[i] as f32) <= t;
        let marking = thin
            || match (lines.band, &white_runs) {
                (Some(b), Some((wh, wv))) => {
                    let run = (wh[i] as f32 * lines.pixel_aspect).min(wv[i] as f32);
                    b[i] != 0 && run <= b[i] as f32
                }
                _ => false,
            };
        if marking {
            fg[i] = 0;
        }
    }
    fg
}

/// Run lengths of nonzero pixels of a `w` x `h` mask through the pixels where `sel` is
/// nonzero (a subset of the mask's): horizontal and vertical (0 elsewhere). The vertical run
/// is the count of mask pixels from the run's top down to the pixel plus the count from the
/// pixel down to the run's end, less one, both counted row by row with one counter a column.
/// Runs longer than `u16::MAX` read `u16::MAX`.
fn runs_at(mask: &[u8], sel: &[u8], w: usize, h: usize) -> (Vec<u16>, Vec<u16>) {
    let mut hrun = vec![0u16; w * h];
    for y in 0..h {
        let row = &mask[y * w..][..w];
        let srow = &sel[y * w..][..w];
        let out = &mut hrun[y * w..][..w];
        // From each selected pixel not yet given a run, out to the ends of its mask run.
        let mut x = 0;
        while x < w {
            if x + 8 <= w && srow[x..x + 8].iter().all(|v| *v == 0) {
                x += 8;
                continue;
            }
            if srow[x] == 0 {
                x += 1;
                continue;
            }
            let mut start = x;
            while start > 0 && row[start - 1] != 0 {
                start -= 1;
            }
            let mut end = x + 1;
            while end < w && row[end] != 0 {
                end += 1;
            }
            let len = (end - start).min(u16::MAX as usize) as u16;
            for (o, s) in out[x..end].iter_mut().zip(&srow[x..end]) {
                if *s != 0 {
                    *o = len;
                }
            }
            x = end;
        }
    }
    let mut vrun = vec![0u16; w * h];
    let mut count = vec![0u16; w];
    for y in 0..h {
        let row = &mask[y * w..][..w];
        let srow = &sel[y * w..][..w];
        let out = &mut vrun[y * w..][..w];
        // Branch-free, so that it vectorises.
        for (((c, m), s), o) in count.iter_mut().zip(row).zip(srow).zip(out.iter_mut()) {
            *c = c.saturating_add(1) & ((*m != 0) as u16).wrapping_neg();
            *o = *c & ((*s != 0) as u16).wrapping_neg();
        }
    }
    count.iter_mut().for_each(|c| *c = 0);
    for y in (0..h).rev() {
        let row = &mask[y * w..][..w];
        let srow = &sel[y * w..][..w];
        let out = &mut vrun[y * w..][..w];
        for (((c, m), s), o) in count.iter_mut().zip(row).zip(srow).zip(out.iter_mut()) {
            *c = c.saturating_add(1) & ((*m != 0) as u16).wrapping_neg();
            // sel is inside the mask, so the count is at least 1 where it adds.
            *o = o.saturating_add(c.wrapping_sub(1) & ((*s != 0) as u16).wrapping_neg());
        }
    }
    (hrun, vrun)
}

/// The working pixels within `tolerance_px` (plus half the projected line width) of a pitch
/// marking projected with `cam` (input pixels divided by `scale`), each holding the widest
/// run a marking makes there, `run_ratio` times the line width plus `run_extra_px` (at least
/// 1; the largest where bands of several markings meet), 0 elsewhere.
#[allow(clippy::too_many_arguments)]
pub(crate) fn marking_band(
    cam: &crate::geom::Camera,
    width: usize,
    height: usize,
    scale: f64,
    line_width_px: &dyn Fn(f64, f64) -> f64,
    tolerance_px: f64,
    run_ratio: f64,
    run_extra_px: f64,
) -> Vec<u8> {
    let mut band = vec![0u8; width * height];
    let (w, h) = (width as f64, height as f64);
    for class in crate::pitch::PitchClass::ALL {
        let pts: Vec<Option<(f64, f64)>> = class
            .sample(0.3)
            .into_iter()
            .map(|p| {
                cam.project_in_view(p)
                    .map(|q| (q.x_px / scale, q.y_px / scale))
                    .filter(|q| q.0 > -w && q.1 > -h && q.0 < 2.0 * w && q.1 < 2.0 * h)
            })
            .collect();
        for pair in pts.windows(2) {
            let (Some(a), Some(b)) = (pair[0], pair[1]) else {
                continue;
            };
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let steps = len.ceil().max(1.0) as usize;
            for k in 0..=steps {
                let t = k as f64 / steps as f64;
                let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                if x < -8.0 || y < -8.0 || x > w + 8.0 || y > h + 8.0 {
                    continue;
                }
                let lw = line_width_px(x, y);
                let r = 0.5 * lw + tolerance_px;
                let run = (run_ratio * lw + run_extra_px).ceil().clamp(1.0, 255.0) as u8;
                let (x0, x1) = ((x - r).floor().max(0.0), (x + r).ceil().min(w - 1.0));
                let (y0, y1) = ((y - r).floor().max(0.0), (y + r).ceil().min(h - 1.0));
                if x0 > x1 || y0 > y1 {
                    continue;
                }
                for yy in y0 as usize..=y1 as usize {
                    band[yy * width + x0 as usize..=yy * width + x1 as usize]
                        .iter_mut()
                        .for_each(|v| *v = (*v).max(run));
                }
            }
        }
    }
    band
}

/// 8-connected components of `fg` with at least `min_pixels` pixels (smaller ones are cleared).
pub(crate) fn components(fg: &[u8], width: usize, height: usize, min_pixels: usize) -> Labels {
    let mut label = vec![0u32; width * height];
    let mut blobs = Vec::new();
    let mut stack = Vec::new();
    let mut members = Vec::new();
    for start in 0..width * height {
        if fg[start] == 0 || label[start] != 0 {
            continue;
        }
        let id = blobs.len() as u32 + 1;
        label[start] = id;
        stack.push(start);
        members.clear();
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        while let Some(k) = stack.pop() {
            members.push(k);
            let (x, y) = (k % width, k / width);
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x + 1);
            y1 = y1.max(y + 1);
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx < 0 || ny < 0 || nx >= width as i64 || ny >= height as i64 {
                        continue;
                    }
                    let n = ny as usize * width + nx as usize;
                    if fg[n] != 0 && label[n] == 0 {
                        label[n] = id;
                        stack.push(n);
                    }
                }
            }
        }
        if members.len() < min_pixels {
            for &k in &members {
                label[k] = u32::MAX; // visited, not a blob
            }
            continue;
        }
        blobs.push(Blob {
            label: id,
            x0,
            y0,
            x1,
            y1,
            pixels: members.len(),
        });
    }
    label.iter_mut().for_each(|l| {
        if *l == u32::MAX {
            *l = 0
        }
    });
    Labels {
        width,
        height,
        label,
        blobs,
    }
}

impl Labels {
    /// Pixels of blob `label` per column of [x0, x1) within rows [y0, y1).
    pub fn column_counts(
        &self,
        label: u32,
        x0: usize,
        x1: usize,
        y0: usize,
        y1: usize,
    ) -> Vec<u32> {
        let mut c = vec![0u32; x1.saturating_sub(x0)];
        for y in y0..y1 {
            let row = &self.label[y * self.width..][x0..x1];
            for (k, &l) in row.iter().enumerate() {
                c[k] += (l == label) as u32;
            }
        }
        c
    }

    /// Tight box of blob `label` within [x0, x1) x [y0, y1), or None if it has no pixel there.
    pub fn tight(
        &self,
        label: u32,
        x0: usize,
        x1: usize,
        y0: usize,
        y1: usize,
    ) -> Option<(usize, usize, usize, usize, usize)> {
        let (mut bx0, mut by0, mut bx1, mut by1, mut n) = (usize::MAX, usize::MAX, 0, 0, 0);
        for y in y0..y1 {
            let row = &self.label[y * self.width..][x0..x1];
            for (k, &l) in row.iter().enumerate() {
                if l == label {
                    let x = x0 + k;
                    bx0 = bx0.min(x);
                    bx1 = bx1.max(x + 1);
                    by0 = by0.min(y);
                    by1 = by1.max(y + 1);
                    n += 1;
                }
            }
        }
        (n > 0).then_some((bx0, by0, bx1, by1, n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The run through pixel (x, y) of a mask, counted by walking out from it.
    fn walked_runs(mask: &[u8], w: usize, x: usize, y: usize) -> (u16, u16) {
        let h = mask.len() / w;
        let on = |x: usize, y: usize| mask[y * w + x] != 0;
        let (mut l, mut r) = (x, x);
        while l > 0 && on(l - 1, y) {
            l -= 1;
        }
        while r + 1 < w && on(r + 1, y) {
            r += 1;
        }
        let (mut t, mut b) = (y, y);
        while t > 0 && on(x, t - 1) {
            t -= 1;
        }
        while b + 1 < h && on(x, b + 1) {
            b += 1;
        }
        ((r - l + 1) as u16, (b - t + 1) as u16)
    }

    proptest! {
        /// The runs at the selected pixels are the runs walked out from each of them, and 0
        /// elsewhere, on random masks with a random selection inside them.
        #[test]
        fn runs_at_equal_walked_runs(
            w in 1usize..40,
            h in 1usize..30,
            seed in any::<u64>(),
            density in 0.2f64..0.95,
        ) {
            let mut state = seed | 1;
            let mut next = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            let mask: Vec<u8> = (0..w * h).map(|_| (next() < density) as u8).collect();
            let sel: Vec<u8> = mask.iter().map(|m| (*m != 0 && next() < 0.5) as u8).collect();
            let (hr, vr) = runs_at(&mask, &sel, w, h);
            for y in 0..h {
                for x in 0..w {
                    let i = y * w + x;
                    if sel[i] != 0 {
                        prop_assert_eq!((hr[i], vr[i]), walked_runs(&mask, w, x, y));
                    } else {
                        prop_assert_eq!((hr[i], vr[i]), (0, 0));
                    }
                }
            }
        }
    }

    /// A dark athlete 2 input pixels wide, straddling two working pixels of a 2x downscale
    /// (odd image width), averages into the grass; the input-resolution test makes him
    /// foreground, and without it he is lost.
    #[test]
    fn a_thin_dark_athlete_is_foreground_only_at_input_resolution() {
        let grass = crate::field::GrassModel::new(100.0, 12.0, 0.3, 0.2, 0.9);
        let mut img = image::RgbImage::from_pixel(1281, 721, image::Rgb([60, 140, 50]));
        for y in 300..360 {
            for x in 601..603 {
                img.put_pixel(x, y, image::Rgb([25, 60, 25]));
            }
        }
        // The detector's own grass table for this frame.
        let det = super::super::ClipDetector::new(grass, super::super::DetectParams::default());
        let (lut, _) = det.frame_lut(&img);
        let wi = WorkImage::new(&img, &lut, 960);
        assert_eq!(wi.scale, 2);
        let fm = crate::field::mask::field_mask(&wi, 8, 0.5, 1).unwrap();
        let bg = Background::new(&wi, 16, 0.6);
        let lines = LineTest {
            band: None,
            max_width_px: 1.0,
            pixel_aspect: 1.0,
            white_min: 200,
            white_sat_max: 0.4,
        };
        let count = |fg: &[u8]| {
            (150..180)
                .flat_map(|y| (298..304).map(move |x| (x, y)))
                .filter(|&(x, y)| fg[y * wi.width + x] != 0)
                .count()
        };
        let coarse = foreground(&wi, &fm, &bg, 0, &lines, None);
        assert_eq!(count(&coarse), 0);
        let fine = FineTest {
            img: &img,
            lut: &lut,
            scale: 2,
            white_min: 200,
            white_sat_max: 0.4,
            band: None,
            applies: None,
        };
        let fine = foreground(&wi, &fm, &bg, 0, &lines, Some(&fine));
        assert_eq!(count(&fine), 2 * 30, "both working columns, every row");
        assert_eq!(
            fine.iter().filter(|v| **v != 0).count(),
            2 * 30,
            "nothing else"
        );
    }

    /// In the band of a projected line, the line's own whitish pixels are markings, but a
    /// white kit standing on the line is wider than the line and stays foreground; measured in
    /// display pixels, so a squashed frame keeps the kit.
    #[test]
    fn a_white_kit_on_a_line_stays_while_the_line_goes() {
        let grass = crate::field::GrassModel::new(100.0, 12.0, 0.3, 0.2, 0.9);
        let (w, h) = (400usize, 300usize);
        let mut img = image::RgbImage::from_pixel(w as u32, h as u32, image::Rgb([60, 140, 50]));
        let white = image::Rgb([235, 235, 230]);
        // A vertical line 3 px wide at x 200-202, and a white shirt 8 px wide (x 197-204,
        // rows 100-130) over it.
        for y in 0..h as u32 {
            for x in 200..203 {
                img.put_pixel(x, y, white);
            }
        }
        for y in 100..130 {
            for x in 197..205 {
                img.put_pixel(x, y, white);
            }
        }
        let det = super::super::ClipDetector::new(grass, super::super::DetectParams::default());
        let (lut, _) = det.frame_lut(&img);
        let wi = WorkImage::new(&img, &lut, 960);
        assert_eq!(wi.scale, 1);
        let fm = crate::field::mask::field_mask(&wi, 8, 0.5, 1).unwrap();
        let bg = Background::new(&wi, 16, 0.6);
        // The band: 9 px either side of the line, a marking run of at most 6 px.
        let mut band = vec![0u8; w * h];
        for y in 0..h {
            for x in 192..212 {
                band[y * w + x] = 6;
            }
        }
        let fg_with = |pa: f32| {
            let lines = LineTest {
                band: Some(&band),
                max_width_px: 1.0,
                pixel_aspect: pa,
                white_min: 200,
                white_sat_max: 0.4,
            };
            foreground(&wi, &fm, &bg, 0, &lines, None)
        };
        let fg = fg_with(1.0);
        let on = |x: usize, y: usize| fg[y * w + x] != 0;
        assert!(
            (100..130).all(|y| (197..205).all(|x| on(x, y))),
            "the shirt stays"
        );
        assert!((0..90).chain(140..h).all(|y| !on(201, y)), "the line goes");
        // Squashed 2x: the 8 stored pixels of the shirt are 16 display pixels, still a kit;
        // stored at 1/2 (pixel aspect 0.5) they would be 4 display pixels, a line.
        assert!(fg_with(2.0)[115 * w + 201] != 0);
        assert!(fg_with(0.5)[115 * w + 201] == 0);
    }

    #[test]
    fn components_are_eight_connected_and_small_ones_dropped() {
        let (w, h) = (8, 5);
        let mut fg = vec![0u8; w * h];
        for &(x, y) in &[(1, 1), (2, 2), (3, 3), (6, 0)] {
            fg[y * w + x] = 1;
        }
        let l = components(&fg, w, h, 2);
        assert_eq!(l.blobs.len(), 1);
        let b = l.blobs[0];
        assert_eq!((b.x0, b.y0, b.x1, b.y1, b.pixels), (1, 1, 4, 4, 3));
        assert_eq!(l.label[6], 0, "the single pixel is cleared");
        assert_eq!(l.column_counts(b.label, 0, 4, 0, 5), vec![0, 1, 1, 1]);
        assert_eq!(l.tight(b.label, 2, 4, 0, 5), Some((2, 2, 4, 4, 2)));
    }
}
