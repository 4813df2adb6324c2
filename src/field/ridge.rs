//! White marking pixels: the line-width-aware ridge test of Farin, Krabbe, de With and
//! Effelsberg, "Robust camera calibration for sport videos using court models" (SPIE 2004):
//! a pixel is on a line when it is brighter by a margin than both pixels one line width away,
//! horizontally or vertically, here on the min(R, G, B) channel (white is bright in all three
//! channels, grass, yellow and coloured kits are not) and with grass required at both sides,
//! which rejects board edges, white kit details and text (and, a known loss, lines across
//! worn, non-grass patches). A ridge pixel must be white (low HSV saturation) or, for a line
//! one or two pixels wide averaged with saturated grass, clearly less saturated than the grass
//! beside it (a blend of white and grass always is; a brighter green or yellow is not).
//! A non-maximum suppression across the line keeps
//! its centre, refined to sub-pixel precision by the centroid of the cross profile.

use super::mask::{FieldMask, WorkImage};

/// A centre-line pixel in working-image coordinates (pixel centres at integers).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RidgePoint {
    pub x: f32,
    pub y: f32,
    pub gx: u32,
    pub gy: u32,
}

pub(crate) struct RidgeParams {
    /// Distance from the centre to the side samples, working px.
    pub side_px: usize,
    /// Smallest min-channel margin over both sides.
    pub contrast_min: u8,
    /// Largest HSV saturation of a marking pixel ...
    pub sat_max: f32,
    /// ... unless its saturation is at most `1 - sat_drop` times that of the less saturated
    /// side sample and at most `sat_faint_max`: a thin or faint line box-averaged with
    /// saturated grass (night frames) is whiter than the grass beside it but not white.
    pub sat_drop: f32,
    /// Largest saturation of a pixel let in by `sat_drop` (goal nets and pale kits stay out).
    pub sat_faint_max: f32,
}

/// Centroid offset of the profile `v[-r..=r]` above `base`, in [-r, r].
fn centroid(profile: impl Fn(isize) -> u8, r: isize, base: u8) -> f32 {
    let (mut sw, mut swx) = (0f32, 0f32);
    for k in -r..=r {
        let w = profile(k).saturating_sub(base) as f32;
        sw += w;
        swx += w * k as f32;
    }
    if sw > 0.0 {
        swx / sw
    } else {
        0.0
    }
}

/// All centre-line marking pixels inside the field.
pub(crate) fn ridge_points(wi: &WorkImage, mask: &FieldMask, p: &RidgeParams) -> Vec<RidgePoint> {
    let (w, h) = (wi.width, wi.height);
    let t = p.side_px.max(1);
    let mut out = Vec::new();
    if w <= 2 * t || h <= 2 * t {
        return out;
    }
    let m = &wi.min_c;
    let g = &wi.grass;
    let c_min = p.contrast_min as i16;
    let sat_num = (p.sat_max * 256.0) as u32;
    let faint_num = (p.sat_faint_max.clamp(0.0, 1.0) * 256.0) as u32;
    let drop_keep = ((1.0 - p.sat_drop.clamp(0.0, 1.0)) * 256.0) as u32;
    let r = (t as isize - 1).max(1);
    let y0 = mask.top.iter().copied().min().unwrap_or(0) as usize;
    for y in t..h - t {
        let row = y * w;
        if y < y0 {
            continue;
        }
        for x in t..w - t {
            if !mask.contains(x, y) {
                continue;
            }
            let k = row + x;
            let c = m[k] as i16;
            // Horizontal cross-section.
            let (l, rr) = (m[k - t] as i16, m[k + t] as i16);
            let dh = (c - l).min(c - rr);
            let pass_h =
                dh >= c_min && (g[k - t] | g[k + t]) == 1 && m[k] > m[k - 1] && m[k] >= m[k + 1];
            let (u, d) = (m[k - t * w] as i16, m[k + t * w] as i16);
            let dv = (c - u).min(c - d);
            let pass_v = dv >= c_min
                && (g[k - t * w] & g[k + t * w]) == 1
                && m[k] > m[k - w]
                && m[k] >= m[k + w];
            if !pass_h && !pass_v {
                continue;
            }
            let horizontal = pass_h && (!pass_v || dh >= dv);
            let mx = wi.max_c[k] as u32;
            if ((mx - m[k] as u32) << 8) > sat_num * mx {
                // Saturation as a fraction of 256, of this pixel and of its sides.
                let sat = |i: usize| {
                    let (lo, hi) = (m[i] as u32, wi.max_c[i] as u32);
                    ((hi - lo) << 8).checked_div(hi).unwrap_or(0)
                };
                let step = if horizontal { t } else { t * w };
                let side = sat(k - step).min(sat(k + step));
                if sat(k) > faint_num || sat(k) > (side * drop_keep) >> 8 {
                    continue;
                }
            }
            let (fx, fy) = if horizontal {
                let base = l.max(rr) as u8;
                let off = centroid(|o| m[(k as isize + o) as usize], r, base);
                (x as f32 + off, y as f32)
            } else {
                let base = u.max(d) as u8;
                let off = centroid(|o| m[(k as isize + o * w as isize) as usize], r, base);
                (x as f32, y as f32 + off)
            };
            out.push(RidgePoint {
                x: fx,
                y: fy,
                gx: x as u32,
                gy: y as u32,
            });
        }
    }
    out
}
