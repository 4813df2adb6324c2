//! Working image and field mask.
//!
//! The input is box-downscaled by an integer factor to the working width; each working pixel
//! keeps its min and max RGB channel (whiteness and brightness) and whether it is grass. The
//! field is the convex hull of the largest 4-connected region of coarse blocks that are mostly
//! grass: the projected pitch with its grass margin is a convex quadrilateral clipped by the
//! image, so the hull fills the holes left by lines and players and leaves out the stands,
//! green boards above the boards' dark edge and crowd blobs that are not connected to the pitch.

/// Index of a colour in a 32 x 32 x 32 lookup table over 5-bit RGB
/// (see [`super::GrassModel::lookup_table`]).
#[inline]
pub(crate) fn lut_index(p: [u8; 3]) -> usize {
    ((p[0] >> 3) as usize) << 10 | ((p[1] >> 3) as usize) << 5 | (p[2] >> 3) as usize
}

/// The downscaled frame the marking detector works on.
pub(crate) struct WorkImage {
    pub width: usize,
    pub height: usize,
    /// Integer downscale factor: working pixel (i, j) covers input pixels
    /// [i s, i s + s) x [j s, j s + s).
    pub scale: usize,
    /// min(R, G, B) per pixel.
    pub min_c: Vec<u8>,
    /// max(R, G, B) per pixel.
    pub max_c: Vec<u8>,
    /// 1 where the pixel has the grass colour.
    pub grass: Vec<u8>,
}

impl WorkImage {
    /// Box-downscales `img` by `ceil(width / work_width_px)`.
    pub fn new(img: &image::RgbImage, lut: &[bool], work_width_px: u32) -> WorkImage {
        let (w, h) = (img.width() as usize, img.height() as usize);
        let scale = (w.div_ceil(work_width_px.max(1) as usize)).max(1);
        let (ww, wh) = (w / scale, h / scale);
        let n = ww * wh;
        let mut min_c = vec![0u8; n];
        let mut max_c = vec![0u8; n];
        let mut grass = vec![0u8; n];
        let raw = img.as_raw();
        let mut sums = vec![0u32; 3 * ww];
        let area = (scale * scale) as u32;
        for j in 0..wh {
            if scale == 2 {
                // The common 1080p case: both rows of each 2x2 block read in one pass, the
                // averages written straight out (no intermediate sums).
                let r0 = &raw[3 * w * (2 * j)..][..6 * ww];
                let r1 = &raw[3 * w * (2 * j + 1)..][..6 * ww];
                let base = j * ww;
                let outs = min_c[base..base + ww]
                    .iter_mut()
                    .zip(&mut max_c[base..base + ww])
                    .zip(&mut grass[base..base + ww]);
                for (((mn, mx), gr), (a, b)) in outs.zip(r0.chunks_exact(6).zip(r1.chunks_exact(6)))
                {
                    let r = ((a[0] as u16 + a[3] as u16 + b[0] as u16 + b[3] as u16) >> 2) as u8;
                    let g = ((a[1] as u16 + a[4] as u16 + b[1] as u16 + b[4] as u16) >> 2) as u8;
                    let bl = ((a[2] as u16 + a[5] as u16 + b[2] as u16 + b[5] as u16) >> 2) as u8;
                    *mn = r.min(g).min(bl);
                    *mx = r.max(g).max(bl);
                    *gr = lut[lut_index([r, g, bl])] as u8;
                }
                continue;
            }
            sums.iter_mut().for_each(|s| *s = 0);
            for dy in 0..scale {
                let row = &raw[3 * w * (j * scale + dy)..][..3 * ww * scale];
                if scale == 1 {
                    for (s, &v) in sums.iter_mut().zip(row) {
                        *s += v as u32;
                    }
                } else if scale == 2 {
                    // The common 1080p case, in a form the compiler vectorises.
                    for (s, px) in sums.chunks_exact_mut(3).zip(row.chunks_exact(6)) {
                        s[0] += px[0] as u32 + px[3] as u32;
                        s[1] += px[1] as u32 + px[4] as u32;
                        s[2] += px[2] as u32 + px[5] as u32;
                    }
                } else {
                    for (i, chunk) in row.chunks_exact(3 * scale).enumerate() {
                        let (mut r, mut g, mut b) = (0u32, 0u32, 0u32);
                        for px in chunk.chunks_exact(3) {
                            r += px[0] as u32;
                            g += px[1] as u32;
                            b += px[2] as u32;
                        }
                        sums[3 * i] += r;
                        sums[3 * i + 1] += g;
                        sums[3 * i + 2] += b;
                    }
                }
            }
            let base = j * ww;
            // Integer division per channel dominated this loop: shift when the block area is a
            // power of two (scale 1, 2, 4: the usual case), divide otherwise.
            let shift = area.is_power_of_two().then(|| area.trailing_zeros());
            let avg = |v: u32| match shift {
                Some(s) => (v >> s) as u8,
                None => (v / area) as u8,
            };
            for i in 0..ww {
                let r = avg(sums[3 * i]);
                let g = avg(sums[3 * i + 1]);
                let b = avg(sums[3 * i + 2]);
                min_c[base + i] = r.min(g).min(b);
                max_c[base + i] = r.max(g).max(b);
                grass[base + i] = lut[lut_index([r, g, b])] as u8;
            }
        }
        WorkImage {
            width: ww,
            height: wh,
            scale,
            min_c,
            max_c,
            grass,
        }
    }
}

/// The field region: per working column, the rows [top, bottom) inside the field.
pub(crate) struct FieldMask {
    pub top: Vec<u32>,
    pub bottom: Vec<u32>,
    /// Hull polygon in working pixels (vertices in order around it).
    pub hull: Vec<(f64, f64)>,
}

impl FieldMask {
    pub fn contains(&self, x: usize, y: usize) -> bool {
        let y = y as u32;
        y >= self.top[x] && y < self.bottom[x]
    }

    pub fn area(&self) -> u64 {
        self.top
            .iter()
            .zip(&self.bottom)
            .map(|(&t, &b)| b.saturating_sub(t) as u64)
            .sum()
    }
}

fn cross(o: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

/// Andrew's monotone chain; the hull's vertices in order around it.
fn convex_hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The field mask of a working image, or `None` when there is too little grass.
///
/// `block_px`: side of the coarse blocks; `block_grass_share`: share of grass pixels that makes
/// a block grass; `min_blocks`: smallest grass region accepted.
pub(crate) fn field_mask(
    wi: &WorkImage,
    block_px: usize,
    block_grass_share: f32,
    min_blocks: usize,
) -> Option<FieldMask> {
    let b = block_px.max(1);
    let (bw, bh) = (wi.width / b, wi.height / b);
    if bw == 0 || bh == 0 {
        return None;
    }
    let need = (block_grass_share * (b * b) as f32).ceil() as u32;
    let mut counts = vec![0u32; bw * bh];
    for y in 0..bh * b {
        let row = &wi.grass[y * wi.width..][..bw * b];
        let crow = &mut counts[(y / b) * bw..][..bw];
        for (i, chunk) in row.chunks_exact(b).enumerate() {
            crow[i] += chunk.iter().map(|&g| g as u32).sum::<u32>();
        }
    }
    let is_grass: Vec<bool> = counts.iter().map(|&c| c >= need.max(1)).collect();
    // Largest 4-connected component.
    let mut label = vec![0u32; bw * bh];
    let mut best = (0usize, 0u32);
    let mut next = 1u32;
    let mut stack = Vec::new();
    for start in 0..bw * bh {
        if !is_grass[start] || label[start] != 0 {
            continue;
        }
        let mut size = 0usize;
        label[start] = next;
        stack.push(start);
        while let Some(k) = stack.pop() {
            size += 1;
            let (x, y) = (k % bw, k / bw);
            let mut visit = |n: usize| {
                if is_grass[n] && label[n] == 0 {
                    label[n] = next;
                    stack.push(n);
                }
            };
            if x > 0 {
                visit(k - 1);
            }
            if x + 1 < bw {
                visit(k + 1);
            }
            if y > 0 {
                visit(k - bw);
            }
            if y + 1 < bh {
                visit(k + bw);
            }
        }
        if size > best.0 {
            best = (size, next);
        }
        next += 1;
    }
    if best.0 < min_blocks.max(1) {
        return None;
    }
    let mut pts = Vec::new();
    for bx in 0..bw {
        let rows: Vec<usize> = (0..bh)
            .filter(|&by| label[by * bw + bx] == best.1)
            .collect();
        if let (Some(&t), Some(&bot)) = (rows.first(), rows.last()) {
            let (x0, x1) = ((bx * b) as f64, ((bx + 1) * b) as f64);
            let (y0, y1) = ((t * b) as f64, ((bot + 1) * b) as f64);
            // The last block row and column reach the image border.
            let x1 = if bx + 1 == bw { wi.width as f64 } else { x1 };
            let x0 = if bx == 0 { 0.0 } else { x0 };
            let y1 = if bot + 1 == bh { wi.height as f64 } else { y1 };
            pts.extend([(x0, y0), (x1, y0), (x0, y1), (x1, y1)]);
        }
    }
    let hull = convex_hull(pts);
    if hull.len() < 3 {
        return None;
    }
    // Per column, the rows inside the hull (sampled at the pixel centre).
    let mut top = vec![u32::MAX; wi.width];
    let mut bottom = vec![0u32; wi.width];
    for x in 0..wi.width {
        let xc = x as f64 + 0.5;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..hull.len() {
            let (a, c) = (hull[k], hull[(k + 1) % hull.len()]);
            let (xmin, xmax) = (a.0.min(c.0), a.0.max(c.0));
            if xc < xmin || xc > xmax {
                continue;
            }
            let ys = if (c.0 - a.0).abs() < 1e-9 {
                [a.1, c.1]
            } else {
                let y = a.1 + (xc - a.0) / (c.0 - a.0) * (c.1 - a.1);
                [y, y]
            };
            for y in ys {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
        if lo.is_finite() && hi > lo {
            top[x] = (lo - 0.5).ceil().max(0.0) as u32;
            bottom[x] = ((hi - 0.5).floor() + 1.0).clamp(0.0, wi.height as f64) as u32;
        } else {
            top[x] = 0;
            bottom[x] = 0;
        }
    }
    // The hull's top edge is block-coarse: per column, move it down to the first two grass
    // pixels within two blocks, then take the median over a window of columns so that
    // players and lines at the edge do not punch holes.
    let mut refined = top.clone();
    for x in 0..wi.width {
        let t0 = top[x] as usize;
        let end = (t0 + 2 * b).min(bottom[x] as usize);
        if let Some(y) = (t0..end.saturating_sub(1))
            .find(|&y| wi.grass[y * wi.width + x] == 1 && wi.grass[(y + 1) * wi.width + x] == 1)
        {
            refined[x] = y as u32;
        }
    }
    let half = 2 * b;
    let mut window = Vec::with_capacity(2 * half + 1);
    for x in 0..wi.width {
        window.clear();
        window.extend_from_slice(&refined[x.saturating_sub(half)..(x + half + 1).min(wi.width)]);
        window.sort_unstable();
        let med = window[window.len() / 2];
        top[x] = med.max(top[x]).min(bottom[x]);
    }
    Some(FieldMask { top, bottom, hull })
}
