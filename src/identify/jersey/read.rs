//! Locating and reading the back number inside one athlete box.
//!
//! The torso window of the box is compared with the shirt colour (the mode of its central
//! part): the colour distance from the shirt is a contrast map that holds the number whatever
//! its polarity or hue. An Otsu threshold (never below `min_contrast_rgb`) splits it into shirt and
//! foreground, 8-connected components of the foreground of plausible digit height and place are
//! grouped into one-digit and two-digit hypotheses (two components side by side, or one wide
//! component split at its thinnest column when two digits touch), and each digit is classified
//! by normalised cross-correlation against the templates resampled to its ink box. A hypothesis
//! must sit inside the shirt (its surrounding ring is mostly shirt colour), a lone digit must
//! have no tall neighbour (else it may be half of a two-digit number), and the reading is
//! dropped when two hypotheses with different numbers are about as good.

use image::RgbImage;

use super::templates::{to_grid, DigitTemplates, PixBox, Raster, GRID_N};
use super::{JerseyParams, JerseyRead};
use crate::geom::ImageBox;
use crate::identify::colour::Channels;
use crate::state::JerseyNumber;

/// Label of foreground not yet labelled.
const UNLABELLED: u32 = u32::MAX;
/// Label of pixels outside the shirt.
const OUTSIDE: u32 = u32::MAX - 1;

/// Where a read was given up, in pipeline order (a later stage got further); for measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    TooSmall,
    NoWindow,
    NoShirt,
    FewStrong,
    LowContrast,
    CompHeight,
    CompCentre,
    CompBorder,
    CompFill,
    Ring,
    Neighbour,
    Flank,
    PairHeight,
    Polarity,
    Aspect,
    Stroke,
    Ncc,
    Topology,
    Margin,
    Crossings,
    Zero,
    LoneOne,
    Rival,
}

/// The ink of one digit of an accepted read, in image pixels (a measurement aid).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DigitInk {
    /// Top-left pixel of the digit's ink box in the image.
    pub x0_px: usize,
    pub y0_px: usize,
    pub w_px: usize,
    pub h_px: usize,
    /// Row-major ink mask of the box.
    pub ink: Vec<bool>,
    /// Rows and columns of the grid on which the digit crosses another number of strokes than
    /// the closest template of the digit read ([`DigitTemplates::crossing_mismatch`]).
    pub crossing_mismatch: usize,
}

impl DigitInk {
    /// Radius of the widest disc inside the ink (pixels, chamfer 3-4 distance to the nearest
    /// non-ink pixel, outside the box counting as non-ink): half the thickest stroke. A digit is
    /// drawn with strokes, so this stays a small share of its height in every typeface, while
    /// a blob (a sleeve, a shoulder panel, a patch of skin) is as thick as it is tall.
    pub fn inscribed_radius_px(&self) -> f64 {
        inscribed_radius_px(self.w_px, self.h_px, |x, y| self.ink[y * self.w_px + x])
    }
}

/// See [`DigitInk::inscribed_radius_px`]: the largest chamfer 3-4 distance (in pixels) from an
/// ink pixel of the `w x h` box to the nearest pixel that is not ink.
fn inscribed_radius_px(w: usize, h: usize, ink: impl Fn(usize, usize) -> bool) -> f64 {
    if w == 0 || h == 0 {
        return 0.0;
    }
    // Distances in thirds of a pixel, with a frame of non-ink around the box.
    let (pw, ph) = (w + 2, h + 2);
    let mut d = vec![0u32; pw * ph];
    for y in 0..h {
        for x in 0..w {
            if ink(x, y) {
                d[(y + 1) * pw + x + 1] = u32::MAX / 2;
            }
        }
    }
    for y in 1..ph - 1 {
        for x in 1..pw - 1 {
            let i = y * pw + x;
            if d[i] == 0 {
                continue;
            }
            let v = (d[i - 1] + 3)
                .min(d[i - pw] + 3)
                .min(d[i - pw - 1] + 4)
                .min(d[i - pw + 1] + 4);
            d[i] = d[i].min(v);
        }
    }
    let mut best = 0;
    for y in (1..ph - 1).rev() {
        for x in (1..pw - 1).rev() {
            let i = y * pw + x;
            if d[i] == 0 {
                continue;
            }
            let v = (d[i + 1] + 3)
                .min(d[i + pw] + 3)
                .min(d[i + pw + 1] + 4)
                .min(d[i + pw - 1] + 4);
            d[i] = d[i].min(v);
            best = best.max(d[i]);
        }
    }
    best as f64 / 3.0
}

/// A connected component of the foreground mask.
#[derive(Debug, Clone, Copy)]
struct Comp {
    label: u32,
    bbox: PixBox,
    count: usize,
    touches_border: bool,
}

/// The torso window of one box: pixels, contrast map, mask and labels.
struct Torso {
    w: usize,
    h: usize,
    /// Row of the window's top in box-height fractions.
    top_of_box: f64,
    box_h_px: f64,
    /// The window's top-left pixel in the image.
    origin_px: (usize, usize),
    contrast: Raster,
    /// Component label per pixel (0 = shirt).
    labels: Vec<u32>,
    /// Luma minus shirt luma per pixel.
    luma_diff: Vec<f32>,
}

impl Torso {
    fn is_fg(&self, x: usize, y: usize) -> bool {
        self.labels[y * self.w + x] != 0
    }
}

fn luma(p: [f32; 3]) -> f32 {
    0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    let (d0, d1, d2) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    (d0 * d0 + d1 * d1 + d2 * d2).sqrt()
}

/// Dominant colour of `px`: the fullest 4-bit-per-channel bin, refined by two mean-shift steps
/// of radius `radius`; with the share of pixels within the radius. `px` holds whole channel
/// values in 0..=255 (as taken from the image), as [`Channels`] needs.
fn dominant_colour(px: &[[f32; 3]], radius: f32) -> Option<([f32; 3], f64)> {
    if px.is_empty() {
        return None;
    }
    let mut bins = [0u16; 4096];
    let key = |p: &[f32; 3]| {
        let q = |v: f32| (v.clamp(0.0, 255.0) as usize) >> 4;
        (q(p[0]) << 8) | (q(p[1]) << 4) | q(p[2])
    };
    for p in px {
        let k = key(p);
        bins[k] = bins[k].saturating_add(1);
    }
    let channels = Channels::new(px.iter().copied());
    // The fullest bins seed a mean shift each (a colour split over bin borders is still
    // found whole); the seed gathering the most pixels wins.
    let mut order: Vec<usize> = (0..bins.len()).filter(|&i| bins[i] > 0).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(bins[i]), i));
    let mut best: Option<([f32; 3], f64)> = None;
    for &mode in order.iter().take(4) {
        let mut c = [
            ((mode >> 8) * 16 + 8) as f32,
            (((mode >> 4) & 15) * 16 + 8) as f32,
            ((mode & 15) * 16 + 8) as f32,
        ];
        let mut share = 0.0;
        for _ in 0..2 {
            let (sum, n) = channels.sums_within(c, |d2| d2.sqrt() <= radius);
            if n == 0 {
                break;
            }
            c = sum.map(|v| v / n as f32);
            share = n as f64 / px.len() as f64;
        }
        if best.is_none_or(|b| share > b.1) {
            best = Some((c, share));
        }
    }
    best
}

/// Otsu threshold of values in [0, 442) over 64 bins.
fn otsu(values: &[f32]) -> f32 {
    const BINS: usize = 64;
    const TOP: f32 = 442.0;
    let mut hist = [0usize; BINS];
    for &v in values {
        hist[((v / TOP * BINS as f32) as usize).min(BINS - 1)] += 1;
    }
    let total = values.len() as f64;
    let sum_all: f64 = hist
        .iter()
        .enumerate()
        .map(|(i, &c)| i as f64 * c as f64)
        .sum();
    let (mut w0, mut sum0, mut best, mut best_t) = (0.0, 0.0, -1.0, 0usize);
    for (t, &c) in hist.iter().enumerate() {
        w0 += c as f64;
        sum0 += t as f64 * c as f64;
        let w1 = total - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let (m0, m1) = (sum0 / w0, (sum_all - sum0) / w1);
        let between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if between > best {
            best = between;
            best_t = t;
        }
    }
    (best_t + 1) as f32 * TOP / BINS as f32
}

/// Cuts the torso window out of `img` and segments it; None when the window is off the image,
/// too small, or has no dominant shirt colour.
fn torso(img: &RgbImage, b: &ImageBox, digit_px: f64, p: &JerseyParams) -> Result<Torso, Stage> {
    let (iw, ih) = (img.width() as f64, img.height() as f64);
    let x0 = (b.x_px + p.torso_side_margin_of_box * b.w_px)
        .floor()
        .max(0.0);
    let x1 = (b.x_px + (1.0 - p.torso_side_margin_of_box) * b.w_px)
        .ceil()
        .min(iw);
    let y0 = (b.y_px + p.torso_top_of_box * b.h_px).floor().max(0.0);
    let y1 = (b.y_px + p.torso_bottom_of_box * b.h_px).ceil().min(ih);
    if x1 - x0 < 0.5 * digit_px || y1 - y0 < 1.5 * digit_px {
        return Err(Stage::NoWindow);
    }
    let (ox, oy) = (x0 as u32, y0 as u32);
    let (w, h) = ((x1 - x0) as usize, (y1 - y0) as usize);
    let mut px = Vec::with_capacity(w * h);
    let (raw, stride) = (img.as_raw(), 3 * img.width() as usize);
    for y in 0..h {
        let start = (oy as usize + y) * stride + 3 * ox as usize;
        px.extend(
            raw[start..start + 3 * w]
                .chunks_exact(3)
                .map(|q| [q[0] as f32, q[1] as f32, q[2] as f32]),
        );
    }
    // Shirt colour from the central part of the window.
    let bx0 = (b.x_px - x0).max(0.0);
    let cx = (
        ((bx0 + 0.25 * b.w_px) as usize).min(w - 1),
        ((bx0 + 0.75 * b.w_px).ceil() as usize).clamp(1, w),
    );
    let cy = (h / 8, (6 * h) / 8);
    let central_at: Vec<usize> = (cy.0..cy.1)
        .flat_map(|y| (cx.0..cx.1).map(move |x| y * w + x))
        .collect();
    let central: Vec<[f32; 3]> = central_at.iter().map(|&i| px[i]).collect();
    let (shirt, share) = dominant_colour(&central, p.shirt_radius_rgb).ok_or(Stage::NoShirt)?;
    if share < p.min_shirt_share {
        return Err(Stage::NoShirt);
    }
    // Number colour: the dominant colour of the central pixels that are not shirt.
    let d_shirt: Vec<f32> = px.iter().map(|q| dist(*q, shirt)).collect();
    let threshold = otsu(&d_shirt).max(p.min_contrast_rgb);
    let strong: Vec<[f32; 3]> = central_at
        .iter()
        .filter(|&&i| d_shirt[i] >= threshold)
        .map(|&i| px[i])
        .collect();
    if strong.len() < p.min_number_px {
        return Err(Stage::FewStrong);
    }
    let (number, _) = dominant_colour(&strong, p.shirt_radius_rgb).ok_or(Stage::FewStrong)?;
    let axis = [
        number[0] - shirt[0],
        number[1] - shirt[1],
        number[2] - shirt[2],
    ];
    let len2 = axis.iter().map(|v| v * v).sum::<f32>();
    if len2.sqrt() < p.min_contrast_rgb {
        return Err(Stage::LowContrast);
    }
    let perp_max = (p.perp_tolerance * len2.sqrt()).max(p.min_perp_tolerance_rgb);
    // Each pixel on the shirt -> number axis: its position t (0 shirt, 1 number) and its
    // distance from the axis; pixels far from it (grass, skin, shorts) are outside.
    let mut contrast = Raster::new(w, h);
    let mut labels = vec![0u32; w * h];
    let mut luma_diff = vec![0.0f32; w * h];
    let shirt_luma = luma(shirt);
    for (i, q) in px.iter().enumerate() {
        let dq = [q[0] - shirt[0], q[1] - shirt[1], q[2] - shirt[2]];
        let along = (dq[0] * axis[0] + dq[1] * axis[1] + dq[2] * axis[2]) / len2;
        let d2 = dq.iter().map(|v| v * v).sum::<f32>();
        let perp = (d2 - along * along * len2).max(0.0).sqrt();
        luma_diff[i] = luma(*q) - shirt_luma;
        if perp > perp_max {
            labels[i] = OUTSIDE;
        } else {
            contrast.v[i] = along.clamp(0.0, 1.0);
            if along >= 0.5 {
                labels[i] = UNLABELLED;
            }
        }
    }
    let t = Torso {
        w,
        h,
        top_of_box: (y0 - b.y_px) / b.h_px,
        box_h_px: b.h_px,
        origin_px: (ox as usize, oy as usize),
        contrast,
        labels,
        luma_diff,
    };
    Ok(t)
}

/// Labels the 8-connected foreground components of `t` (1, 2, ...), numbered in the raster
/// order of their first pixel. Runs of foreground pixels row by row, joined (union-find) to the
/// runs of the row above that touch them diagonally or directly.
fn components(t: &mut Torso) -> Vec<Comp> {
    let (w, h) = (t.w, t.h);
    // (row, first column, last column) of every run, in raster order.
    let mut runs: Vec<(usize, usize, usize)> = Vec::new();
    let mut row_start: Vec<usize> = Vec::with_capacity(h + 1);
    for y in 0..h {
        row_start.push(runs.len());
        let row = &t.labels[y * w..(y + 1) * w];
        let mut x = 0;
        while x < w {
            if row[x] == UNLABELLED {
                let first = x;
                while x < w && row[x] == UNLABELLED {
                    x += 1;
                }
                runs.push((y, first, x - 1));
            } else {
                x += 1;
            }
        }
    }
    row_start.push(runs.len());
    let mut parent: Vec<usize> = (0..runs.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for y in 1..h {
        let (above, here) = (
            row_start[y - 1]..row_start[y],
            row_start[y]..row_start[y + 1],
        );
        let mut j = above.start;
        for i in here {
            let (_, a0, a1) = runs[i];
            // Runs above ending left of a0 - 1 touch no later run of this row either.
            while j < above.end && runs[j].2 + 1 < a0 {
                j += 1;
            }
            let mut k = j;
            while k < above.end && runs[k].1 <= a1 + 1 {
                let (ri, rk) = (find(&mut parent, i), find(&mut parent, k));
                if ri != rk {
                    parent[ri.max(rk)] = ri.min(rk);
                }
                k += 1;
            }
        }
    }
    let mut label_of_root = vec![0u32; runs.len()];
    let mut comps: Vec<Comp> = Vec::new();
    for (i, &(y, x0, x1)) in runs.iter().enumerate() {
        let root = find(&mut parent, i);
        if label_of_root[root] == 0 {
            comps.push(Comp {
                label: comps.len() as u32 + 1,
                bbox: PixBox {
                    x0,
                    y0: y,
                    x1,
                    y1: y,
                },
                count: 0,
                touches_border: false,
            });
            label_of_root[root] = comps.len() as u32;
        }
        let label = label_of_root[root];
        let c = &mut comps[label as usize - 1];
        c.count += x1 - x0 + 1;
        c.bbox.x0 = c.bbox.x0.min(x0);
        c.bbox.x1 = c.bbox.x1.max(x1);
        c.bbox.y1 = c.bbox.y1.max(y);
        c.touches_border |= y == 0 || y == h - 1 || x0 == 0 || x1 == w - 1;
        t.labels[y * w + x0..=y * w + x1].fill(label);
    }
    comps
}

/// One digit of a hypothesis: its ink box and component label.
#[derive(Debug, Clone, Copy)]
struct DigitBox {
    label: u32,
    bbox: PixBox,
}

/// Tightens `b` vertically to the rows holding pixels of `label`.
fn tighten(t: &Torso, label: u32, b: PixBox) -> Option<PixBox> {
    let rows: Vec<usize> = (b.y0..=b.y1)
        .filter(|&y| (b.x0..=b.x1).any(|x| t.labels[y * t.w + x] == label))
        .collect();
    Some(PixBox {
        y0: *rows.first()?,
        y1: *rows.last()?,
        ..b
    })
}

/// Splits a wide component at its thinnest column in the middle half.
fn split(t: &Torso, c: &Comp) -> Option<[DigitBox; 2]> {
    let b = c.bbox;
    let w = b.w();
    if w < 4 {
        return None;
    }
    let col = |x: usize| {
        (b.y0..=b.y1)
            .filter(|&y| t.labels[y * t.w + x] == c.label)
            .count()
    };
    let mid = b.x0 + w / 2;
    let xs = (b.x0 + w / 4..=b.x0 + (3 * w) / 4).min_by_key(|&x| (col(x), x.abs_diff(mid)))?;
    if xs <= b.x0 || xs >= b.x1 {
        return None;
    }
    let left = tighten(t, c.label, PixBox { x1: xs - 1, ..b })?;
    let right = tighten(t, c.label, PixBox { x0: xs + 1, ..b })?;
    Some([
        DigitBox {
            label: c.label,
            bbox: left,
        },
        DigitBox {
            label: c.label,
            bbox: right,
        },
    ])
}

/// Share of the ring of width `m` around `b` that is shirt (outside the window counts as not).
fn ring_shirt_share(t: &Torso, b: &PixBox, m: usize) -> f64 {
    let (mut shirt, mut n) = (0usize, 0usize);
    let (x0, y0) = (b.x0 as i64 - m as i64, b.y0 as i64 - m as i64);
    let (x1, y1) = (b.x1 as i64 + m as i64, b.y1 as i64 + m as i64);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let inside =
                x >= b.x0 as i64 && x <= b.x1 as i64 && y >= b.y0 as i64 && y <= b.y1 as i64;
            if inside {
                continue;
            }
            n += 1;
            if x >= 0
                && y >= 0
                && (x as usize) < t.w
                && (y as usize) < t.h
                && !t.is_fg(x as usize, y as usize)
            {
                shirt += 1;
            }
        }
    }
    if n == 0 {
        0.0
    } else {
        shirt as f64 / n as f64
    }
}

/// Whether both sides of a lone digit are plain shirt (else it may be half of a number whose
/// other digit is broken, cut by the shirt's edge or out of the window).
fn flanks_are_shirt(t: &Torso, b: &PixBox, p: &JerseyParams) -> bool {
    let fw = ((p.flank_width_ratio * b.h() as f64).round() as i64).max(2);
    // Judged at the lowest foreground level: a stroke too faint for the current level still
    // shows that the digit has a neighbour.
    let low = p.fg_levels.iter().copied().fold(f64::INFINITY, f64::min) as f32;
    let side = |from: i64, to: i64| {
        let (mut shirt, mut n) = (0usize, 0usize);
        for y in b.y0..=b.y1 {
            for x in from..=to {
                n += 1;
                if x < 0 || x as usize >= t.w {
                    continue;
                }
                let i = y * t.w + x as usize;
                if t.labels[i] != OUTSIDE && t.contrast.v[i] < low {
                    shirt += 1;
                }
            }
        }
        shirt as f64 >= p.min_flank_shirt_share * n as f64
    };
    side(b.x0 as i64 - fw, b.x0 as i64 - 1) && side(b.x1 as i64 + 1, b.x1 as i64 + fw)
}

/// Mean luma difference from the shirt of the pixels of `d` (its polarity and strength).
fn polarity(t: &Torso, d: &DigitBox) -> f32 {
    let (mut s, mut n) = (0.0, 0usize);
    for y in d.bbox.y0..=d.bbox.y1 {
        for x in d.bbox.x0..=d.bbox.x1 {
            if t.labels[y * t.w + x] == d.label {
                s += t.luma_diff[y * t.w + x];
                n += 1;
            }
        }
    }
    if n == 0 {
        0.0
    } else {
        s / n as f32
    }
}

/// Holes of the digit `d`: 4-connected regions of its box that are not its pixels, do not touch
/// the box border, and cover at least `min_hole_share` of the box (and 2 pixels).
fn holes(t: &Torso, d: &DigitBox, p: &JerseyParams) -> usize {
    let b = d.bbox;
    let (w, h) = (b.w(), b.h());
    if w < 3 || h < 3 {
        return 0;
    }
    let ink = |x: usize, y: usize| t.labels[(b.y0 + y) * t.w + b.x0 + x] == d.label;
    let min_px = ((p.min_hole_share * (w * h) as f64).ceil() as usize).max(2);
    let mut seen = vec![false; w * h];
    let mut stack = Vec::new();
    let mut n = 0;
    for start in 0..w * h {
        let (sx, sy) = (start % w, start / w);
        if seen[start] || ink(sx, sy) {
            continue;
        }
        seen[start] = true;
        stack.push((sx, sy));
        let (mut area, mut border) = (0usize, false);
        while let Some((x, y)) = stack.pop() {
            area += 1;
            border |= x == 0 || y == 0 || x == w - 1 || y == h - 1;
            let mut visit = |nx: usize, ny: usize| {
                let i = ny * w + nx;
                if !seen[i] && !ink(nx, ny) {
                    seen[i] = true;
                    stack.push((nx, ny));
                }
            };
            if x > 0 {
                visit(x - 1, y);
            }
            if x + 1 < w {
                visit(x + 1, y);
            }
            if y > 0 {
                visit(x, y - 1);
            }
            if y + 1 < h {
                visit(x, y + 1);
            }
        }
        if !border && area >= min_px {
            n += 1;
        }
    }
    n
}

/// Classifies one digit: (digit, confidence), None when no digit matches well and clearly.
fn classify(
    t: &Torso,
    d: &DigitBox,
    templates: &DigitTemplates,
    p: &JerseyParams,
    lone: bool,
) -> Result<(u8, f64), Stage> {
    let b = d.bbox;
    let grid = digit_grid(t, d).ok_or(Stage::Ncc)?;
    let mut s = templates.scores(&grid, b.aspect(), p.squeeze_range);
    // A 3 and a 5 share their lower bowl and top stroke; between the two a 5 comes down its
    // left side and a 3 does not, in every typeface (flat-topped 3s included, which the
    // templates of round-topped ones can score as 5s). The one the ink contradicts is no
    // candidate: the best of the others is read, held to the same margin.
    for d in [3u8, 5] {
        if !templates.upper_band_agrees(d, &grid) {
            s[d as usize] = -1.0;
        }
    }
    let mut order: [usize; 10] = std::array::from_fn(|i| i);
    order.sort_by(|&a, &b| s[b].total_cmp(&s[a]).then(a.cmp(&b)));
    let (s1, s2) = (s[order[0]] as f64, s[order[1]] as f64);
    if s1 < p.min_ncc {
        return Err(Stage::Ncc);
    }
    // Topology, which no typeface changes: a digit with a clear hole is not 1, 2, 3, 5 or 7,
    // one with two is 8. The best match breaking it is no read (a hole blur has closed says
    // nothing, so only seen holes count).
    let allowed = match holes(t, d, p) {
        0 => true,
        1 => !matches!(order[0], 1 | 2 | 3 | 5 | 7),
        _ => order[0] == 8,
    };
    if !allowed {
        return Err(Stage::Topology);
    }
    if s1 - s2 < p.min_margin {
        return Err(Stage::Margin);
    }
    let a = ((s1 - p.min_ncc) / (1.0 - p.min_ncc)).clamp(0.0, 1.0);
    let m = ((s1 - s2) / p.full_margin).clamp(0.0, 1.0);
    // Crossings: how many strokes each row and column of the grid cuts, which typefaces
    // share; a lone digit's closest template of its digit must agree on most of them (a lone
    // digit has no partner to vouch for it, and limbs, collars and sleeve edges match 4 and 7).
    if lone && templates.crossing_mismatch(order[0] as u8, &grid) > p.max_crossing_mismatch {
        return Err(Stage::Crossings);
    }
    Ok((order[0] as u8, 0.5 * (a + m)))
}

/// The contrast of digit `d`'s ink box on the template grid (foreground of other components
/// left out); None when the box is flat.
fn digit_grid(t: &Torso, d: &DigitBox) -> Option<[f32; GRID_N]> {
    let b = d.bbox;
    let mut r = Raster::new(b.w(), b.h());
    for y in 0..b.h() {
        for x in 0..b.w() {
            let i = (b.y0 + y) * t.w + b.x0 + x;
            let l = t.labels[i];
            // Foreground of another component is not part of this digit.
            r.v[y * r.w + x] = if l != 0 && l != d.label {
                0.0
            } else {
                t.contrast.v[i]
            };
        }
    }
    let full = PixBox {
        x0: 0,
        y0: 0,
        x1: b.w() - 1,
        y1: b.h() - 1,
    };
    to_grid(&r, &full)
}

/// Whether some component other than `own` stands beside `b` (vertically overlapping it by
/// half, at least `min_height_ratio` of its height, within `gap_ratio` heights horizontally).
fn has_tall_neighbour(comps: &[Comp], own: &[u32], b: &PixBox, p: &JerseyParams) -> bool {
    let hh = b.h() as f64;
    comps.iter().any(|c| {
        if own.contains(&c.label) || (c.bbox.h() as f64) < p.neighbour_height_ratio * hh {
            return false;
        }
        // Around a two-digit number, a component whose box encloses the number's on all four
        // sides is the outline of the shirt (its blurred edge against grass or skin), not a
        // third digit (around a lone digit it may hold the other digit, merged into it).
        if own.len() == 2
            && c.bbox.x0 < b.x0
            && c.bbox.x1 > b.x1
            && c.bbox.y0 < b.y0
            && c.bbox.y1 > b.y1
        {
            return false;
        }
        let ov = (c.bbox.y1.min(b.y1) as i64 - c.bbox.y0.max(b.y0) as i64 + 1) as f64;
        if ov < 0.5 * hh.min(c.bbox.h() as f64) {
            return false;
        }
        let gap = if c.bbox.x0 > b.x1 {
            (c.bbox.x0 - b.x1) as f64
        } else if b.x0 > c.bbox.x1 {
            (b.x0 - c.bbox.x1) as f64
        } else {
            0.0
        };
        gap < p.neighbour_gap_ratio * hh
    })
}

/// Scores one hypothesis (one or two digit boxes, left to right).
fn read_hypothesis(
    t: &Torso,
    comps: &[Comp],
    digits: &[DigitBox],
    templates: &DigitTemplates,
    p: &JerseyParams,
    trace: bool,
) -> Result<(JerseyRead, Vec<DigitInk>), Stage> {
    let u = digits
        .iter()
        .skip(1)
        .fold(digits[0].bbox, |u, d| u.union(&d.bbox));
    let hh = u.h();
    let m = ((p.ring_width_ratio * hh as f64).round() as usize).max(1);
    if ring_shirt_share(t, &u, m) < p.min_ring_shirt_share {
        return Err(Stage::Ring);
    }
    let own: Vec<u32> = digits.iter().map(|d| d.label).collect();
    if has_tall_neighbour(comps, &own, &u, p) {
        return Err(Stage::Neighbour);
    }
    if digits.len() == 1 && !flanks_are_shirt(t, &u, p) {
        return Err(Stage::Flank);
    }
    if digits.len() == 2 {
        let (a, b) = (digits[0].bbox, digits[1].bbox);
        let ratio = a.h().min(b.h()) as f64 / a.h().max(b.h()) as f64;
        if ratio < p.pair_height_ratio {
            return Err(Stage::PairHeight);
        }
        let (pa, pb) = (polarity(t, &digits[0]), polarity(t, &digits[1]));
        if pa * pb <= 0.0 {
            return Err(Stage::Polarity);
        }
    }
    let mut value = 0u16;
    let mut conf = 1.0f64;
    let lone = digits.len() == 1;
    for d in digits {
        if d.bbox.aspect() > p.max_digit_aspect {
            return Err(Stage::Aspect);
        }
        let b = d.bbox;
        if lone
            && inscribed_radius_px(b.w(), b.h(), |x, y| {
                t.labels[(b.y0 + y) * t.w + b.x0 + x] == d.label
            }) > p.max_stroke_radius_of_height * b.h() as f64
        {
            return Err(Stage::Stroke);
        }
        let (digit, c) = classify(t, d, templates, p, lone)?;
        value = value * 10 + digit as u16;
        conf = conf.min(c);
    }
    // "0" alone and leading zeros ("07") are not jersey numbers.
    if digits.len() == 2 && value < 10 || value == 0 {
        return Err(Stage::Zero);
    }
    // A lone "1" is a plain bar, which stripes, sleeves, side panels and arms give everywhere.
    if value == 1 && !p.read_lone_one {
        return Err(Stage::LoneOne);
    }
    let read = JerseyRead {
        number: JerseyNumber::new(value).map_err(|_| Stage::Zero)?,
        confidence: conf,
    };
    let inks = if trace {
        digit_inks(t, digits, value, templates)
    } else {
        Vec::new()
    };
    Ok((read, inks))
}

/// The ink of each of `digits` (read as `value`) in image pixels, with its crossing mismatch.
fn digit_inks(
    t: &Torso,
    digits: &[DigitBox],
    value: u16,
    templates: &DigitTemplates,
) -> Vec<DigitInk> {
    let values = [value / 10, value % 10];
    digits
        .iter()
        .zip(&values[2 - digits.len()..])
        .map(|(d, &digit)| {
            let b = d.bbox;
            DigitInk {
                x0_px: t.origin_px.0 + b.x0,
                y0_px: t.origin_px.1 + b.y0,
                w_px: b.w(),
                h_px: b.h(),
                ink: (b.y0..=b.y1)
                    .flat_map(|y| (b.x0..=b.x1).map(move |x| (x, y)))
                    .map(|(x, y)| t.labels[y * t.w + x] == d.label)
                    .collect(),
                crossing_mismatch: digit_grid(t, d)
                    .map_or(usize::MAX, |g| templates.crossing_mismatch(digit as u8, &g)),
            }
        })
        .collect()
}

/// See [`super::read_number`]; with `trace`, also the ink of the read's digits (else empty).
pub fn read(
    img: &RgbImage,
    b: &ImageBox,
    templates: &DigitTemplates,
    p: &JerseyParams,
    trace: bool,
) -> Result<(JerseyRead, Vec<DigitInk>), Stage> {
    if !(b.h_px.is_finite() && b.w_px.is_finite() && b.x_px.is_finite() && b.y_px.is_finite()) {
        return Err(Stage::TooSmall);
    }
    let digit_px = p.digit_height_of_box * b.h_px;
    if digit_px < p.min_digit_height_px || b.w_px < 2.0 {
        return Err(Stage::TooSmall);
    }
    let mut t = torso(img, b, digit_px, p)?;
    let mut furthest = Stage::CompHeight;
    let mut reads: Vec<(JerseyRead, Vec<DigitInk>)> = Vec::new();
    for &level in &p.fg_levels {
        for (l, &c) in t.labels.iter_mut().zip(&t.contrast.v) {
            // Branch-free (the compiler selects): outside stays outside.
            let fg = if c as f64 >= level { UNLABELLED } else { 0 };
            *l = if *l == OUTSIDE { OUTSIDE } else { fg };
        }
        read_level(
            &mut t,
            digit_px,
            templates,
            p,
            trace,
            &mut reads,
            &mut furthest,
        );
    }
    let best = (0..reads.len())
        .max_by(|&a, &b| reads[a].0.confidence.total_cmp(&reads[b].0.confidence))
        .ok_or(furthest)?;
    let top = reads[best].0;
    let rival = reads
        .iter()
        .filter(|r| r.0.number != top.number)
        .map(|r| r.0.confidence)
        .fold(0.0, f64::max);
    if rival >= p.rival_ratio * top.confidence {
        return Err(Stage::Rival);
    }
    Ok(reads.swap_remove(best))
}

/// Finds and reads the hypotheses of one foreground level of `t` into `reads`; `furthest` is
/// the furthest stage a failed hypothesis reached.
fn read_level(
    t: &mut Torso,
    digit_px: f64,
    templates: &DigitTemplates,
    p: &JerseyParams,
    trace: bool,
    reads: &mut Vec<(JerseyRead, Vec<DigitInk>)>,
    furthest: &mut Stage,
) {
    let comps = components(t);
    let t = &*t;
    let digit_like: Vec<&Comp> = comps
        .iter()
        .filter(|c| {
            let h = c.bbox.h() as f64;
            let cy = t.top_of_box + (c.bbox.y0 + c.bbox.y1) as f64 / 2.0 / t.box_h_px;
            let fill = c.count as f64 / (c.bbox.w() * c.bbox.h()) as f64;
            let stage =
                if h < p.digit_height_range.0 * digit_px || h > p.digit_height_range.1 * digit_px {
                    Stage::CompHeight
                } else if cy < p.centre_range_of_box.0 || cy > p.centre_range_of_box.1 {
                    Stage::CompCentre
                } else if c.touches_border {
                    Stage::CompBorder
                } else if fill < p.fill_range.0 || fill > p.fill_range.1 {
                    Stage::CompFill
                } else {
                    return true;
                };
            *furthest = (*furthest).max(stage);
            false
        })
        .collect();
    if !digit_like.is_empty() {
        *furthest = (*furthest).max(Stage::Ring);
    }
    let mut hyps: Vec<Vec<DigitBox>> = Vec::new();
    for c in &digit_like {
        let d = DigitBox {
            label: c.label,
            bbox: c.bbox,
        };
        if c.bbox.aspect() <= p.max_digit_aspect {
            hyps.push(vec![d]);
        }
        if c.bbox.aspect() >= p.min_merged_aspect {
            if let Some(pair) = split(t, c) {
                hyps.push(pair.to_vec());
            }
        }
    }
    for a in &digit_like {
        for b in &digit_like {
            if a.label == b.label || a.bbox.x0 >= b.bbox.x0 {
                continue;
            }
            let hh = a.bbox.h().max(b.bbox.h()) as f64;
            let gap = b.bbox.x0 as f64 - a.bbox.x1 as f64 - 1.0;
            let (ca, cb) = (
                (a.bbox.y0 + a.bbox.y1) as f64 / 2.0,
                (b.bbox.y0 + b.bbox.y1) as f64 / 2.0,
            );
            if gap < -0.05 * hh || gap > p.pair_gap_ratio * hh || (ca - cb).abs() > 0.2 * hh {
                continue;
            }
            hyps.push(vec![
                DigitBox {
                    label: a.label,
                    bbox: a.bbox,
                },
                DigitBox {
                    label: b.label,
                    bbox: b.bbox,
                },
            ]);
        }
    }
    for h in &hyps {
        match read_hypothesis(t, &comps, h, templates, p, trace) {
            Ok(r) => reads.push(r),
            Err(s) => *furthest = (*furthest).max(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::jersey::templates::{ink_box, render_digit};

    /// The holes of each digit of a template font rendered `height_px` tall, as a one-label
    /// torso of its own.
    fn holes_of(font: &ab_glyph::FontRef, digit: u8, height_px: f32) -> usize {
        let r = render_digit(font, digit, height_px, 0.3).unwrap();
        let labels: Vec<u32> = r.v.iter().map(|&c| u32::from(c >= 0.5)).collect();
        let t = Torso {
            w: r.w,
            h: r.h,
            top_of_box: 0.0,
            box_h_px: r.h as f64,
            origin_px: (0, 0),
            contrast: r.clone(),
            labels,
            luma_diff: vec![0.0; r.w * r.h],
        };
        let d = DigitBox {
            label: 1,
            bbox: ink_box(&r, 0.5).unwrap(),
        };
        holes(&t, &d, &JerseyParams::default())
    }

    #[test]
    fn holes_follow_digit_topology_across_typefaces() {
        for f in crate::fonts::number_fonts() {
            let font = f.font().unwrap();
            for digit in 0..10u8 {
                let n = holes_of(&font, digit, 40.0);
                let expected: &[usize] = match digit {
                    // Dosis dots its zero, which leaves one hole all the same.
                    0 | 6 | 9 => &[1],
                    8 => &[2],
                    // An open or a closed 4.
                    4 => &[0, 1],
                    _ => &[0],
                };
                assert!(expected.contains(&n), "{} digit {digit}: {n} holes", f.name);
            }
        }
    }

    /// The labelling by a plain 8-connected flood fill from each unlabelled pixel in raster
    /// order: what the run labelling must reproduce exactly.
    fn flood_fill(labels: &mut [u32], w: usize, h: usize) -> Vec<(u32, PixBox, usize, bool)> {
        let mut out = Vec::new();
        for start in 0..w * h {
            if labels[start] != UNLABELLED {
                continue;
            }
            let label = out.len() as u32 + 1;
            labels[start] = label;
            let mut stack = vec![start];
            let (mut b, mut n, mut border) = (
                PixBox {
                    x0: start % w,
                    y0: start / w,
                    x1: start % w,
                    y1: start / w,
                },
                0,
                false,
            );
            while let Some(i) = stack.pop() {
                let (x, y) = (i % w, i / w);
                n += 1;
                b = b.union(&PixBox {
                    x0: x,
                    y0: y,
                    x1: x,
                    y1: y,
                });
                border |= x == 0 || y == 0 || x == w - 1 || y == h - 1;
                for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                    for nx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                        if labels[ny * w + nx] == UNLABELLED {
                            labels[ny * w + nx] = label;
                            stack.push(ny * w + nx);
                        }
                    }
                }
            }
            out.push((label, b, n, border));
        }
        out
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Run labelling gives the flood fill's labels, numbering, boxes, counts and border
        /// flags on random masks (foreground, background and outside pixels).
        #[test]
        fn run_labelling_is_the_flood_fill(
            w in 1usize..24,
            h in 1usize..24,
            cells in proptest::collection::vec(0u8..5, 24 * 24),
        ) {
            let labels: Vec<u32> = cells[..w * h]
                .iter()
                .map(|&c| match c {
                    0 | 1 => UNLABELLED,
                    2 => OUTSIDE,
                    _ => 0,
                })
                .collect();
            let mut expected = labels.clone();
            let want = flood_fill(&mut expected, w, h);
            let mut t = Torso {
                w,
                h,
                top_of_box: 0.0,
                box_h_px: h as f64,
                origin_px: (0, 0),
                contrast: Raster::new(w, h),
                labels,
                luma_diff: vec![0.0; w * h],
            };
            let got: Vec<(u32, PixBox, usize, bool)> = components(&mut t)
                .iter()
                .map(|c| (c.label, c.bbox, c.count, c.touches_border))
                .collect();
            proptest::prop_assert_eq!(got, want);
            proptest::prop_assert_eq!(t.labels, expected);
        }

        /// The dominant colour of a shirt with a number and noise: near the shirt colour, with
        /// the shirt's share of the pixels.
        #[test]
        fn dominant_colour_finds_the_shirt(seed in 0u64..1000) {
            let mut r = crate::rng::Rng::new(seed);
            let shirt = [r.range(30.0, 220.0), r.range(30.0, 220.0), r.range(30.0, 220.0)];
            let px: Vec<[f32; 3]> = (0..600)
                .map(|i| {
                    if i % 4 == 0 {
                        [250.0, 250.0, 250.0].map(|v: f64| (v - r.range(0.0, 5.0)).round() as f32)
                    } else {
                        shirt.map(|v| (v + r.range(-8.0, 8.0)).round() as f32)
                    }
                })
                .collect();
            let (c, share) = dominant_colour(&px, 40.0).unwrap();
            let far = (0..3).map(|k| (c[k] as f64 - shirt[k]).abs()).fold(0.0, f64::max);
            proptest::prop_assert!(far < 3.0, "{c:?} vs {shirt:?}");
            proptest::prop_assert!((0.74..=1.0).contains(&share), "share {share}");
        }
    }
}
