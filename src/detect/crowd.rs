//! Crowds: a blob holding the foreground of several people (the goalmouth at a corner, a
//! wall, a pack chasing the ball) explained as a set of people standing on the ground.
//!
//! A person whose feet are at working pixel `(u, v)` fills a rectangle of the expected height
//! `e(u, v)` there and `width_ratio` of it wide, bottom-centred on his feet. People further
//! away stand higher in the image and are partly hidden by nearer ones, so a blob of several
//! people is their union, and the explanation is chosen greedily: the rectangle (over every
//! foot position in the blob) that covers the most foreground not yet explained, less
//! `background_cost` per background pixel it covers, is taken, the foreground of its core
//! (`core_ratio` wide: a neighbour overlapping its sides keeps his pixels) marked explained,
//! and so on. A rectangle is a person when
//! - its new foreground is enough: `min_new_area_share` of its area, and (less the background
//!   cost) `min_new_share` of the part nearer people do not hide;
//! - it has a head: new foreground in the middle of its top band, little beside it on at least
//!   one side (a rectangle straddling two people has a body or two heads there);
//! - its feet stand on grass or on a nearer person explained already, not on someone's legs
//!   (so people are taken nearest first);
//! - it is a shoulder width away from the people found at its depth.
//!
//! A rectangle whose feet sit too low covers grass under them, too high grass over the head:
//! the best one sits on the person. Integral images make each rectangle a few lookups.

use super::blobs::Labels;

/// Crowd explanation settings; lengths are shares of the expected person height.
#[derive(Debug, Clone, PartialEq)]
pub struct CrowdParams {
    /// A blob is explained as a crowd when its foreground pixels amount to at least this many
    /// people (one person: `person_fill` of his rectangle); default 3.5 (smaller groups are
    /// left to the column and row splits: from 1.8 the synthetic corner scenes gain 0.02 F1
    /// more, the real DFL frames lose, mostly thin athletes cut into two people).
    pub min_people: f64,
    /// Width of a person's rectangle over his expected height (display widths); default 0.38.
    pub width_ratio: f64,
    /// Share of a person's rectangle his silhouette fills, for counting a blob's people;
    /// default 0.5.
    pub person_fill: f64,
    /// Each background pixel inside a rectangle costs this many new foreground pixels;
    /// default 0.6.
    pub background_cost: f64,
    /// A rectangle is taken while its new foreground (less the background cost) is at least
    /// this share of its visible area (not hidden by foreground explained already) ...;
    /// default 0.1.
    pub min_new_share: f64,
    /// ... and its new foreground at least this share of its whole area (a head and
    /// shoulders over a nearer person); default 0.1.
    pub min_new_area_share: f64,
    /// ... and a head in its top band (`head_band_ratio` of its height): new foreground in at
    /// least this share of the band's middle 40% ...; default 0.5.
    pub min_head_share: f64,
    /// ... and foreground in at most this share of the band's outer 30% on one side at least
    /// (beside a head, a nearer person's shoulder may fill the other); default 0.5.
    pub max_beside_head_share: f64,
    /// Height of the head band over the rectangle's height; default 0.12.
    pub head_band_ratio: f64,
    /// Under the rectangle, a band of this share of its height ...; default 0.08.
    pub feet_band_ratio: f64,
    /// ... has foreground not explained yet in at most this share; default 0.2.
    pub max_below_feet_share: f64,
    /// Width of the core of a taken rectangle whose foreground counts as explained, over the
    /// height (display widths); default 0.26 (a neighbour overlapping the sides keeps his
    /// pixels).
    pub core_ratio: f64,
    /// A rectangle whose feet are within `min_depth_ratio` heights of a taken one's, above or
    /// below, must be at least `min_gap_ratio` heights beside it (display widths): two people
    /// at one depth stand a shoulder width apart; defaults 0.2 and 0.25.
    pub min_gap_ratio: f64,
    pub min_depth_ratio: f64,
    /// The box of a person found here may grow sideways (limbs, through weak evidence) this
    /// share of its height past his rectangle; default 0.1.
    pub limb_reach_ratio: f64,
    /// Crowds are explained only in frames whose median blob height over the expected height
    /// is within this range; default (0.75, 1.3).
    pub height_agreement: (f64, f64),
    /// At most this many people per blob; default 16.
    pub max_people: usize,
}

impl Default for CrowdParams {
    fn default() -> Self {
        CrowdParams {
            min_people: 3.5,
            width_ratio: 0.38,
            person_fill: 0.5,
            background_cost: 0.6,
            min_new_share: 0.1,
            min_new_area_share: 0.1,
            min_head_share: 0.5,
            max_beside_head_share: 0.5,
            head_band_ratio: 0.12,
            feet_band_ratio: 0.08,
            max_below_feet_share: 0.2,
            core_ratio: 0.26,
            min_gap_ratio: 0.2,
            min_depth_ratio: 0.25,
            limb_reach_ratio: 0.1,
            height_agreement: (0.75, 1.3),
            max_people: 16,
        }
    }
}

/// A person's rectangle, working pixels, [x0, x1) x [y0, y1), clipped to the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Person {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
}

/// Summed-area table of a window's mask: `at(x, y)` is the count over [0, x) x [0, y).
struct Integral {
    w: usize,
    s: Vec<u32>,
}

impl Integral {
    fn new(mask: &[bool], w: usize, h: usize) -> Integral {
        let mut s = vec![0u32; (w + 1) * (h + 1)];
        for y in 0..h {
            let mut row = 0u32;
            for x in 0..w {
                row += mask[y * w + x] as u32;
                s[(y + 1) * (w + 1) + x + 1] = s[y * (w + 1) + x + 1] + row;
            }
        }
        Integral { w, s }
    }

    fn sum(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> u32 {
        let k = self.w + 1;
        self.s[y1 * k + x1] + self.s[y0 * k + x0] - self.s[y0 * k + x1] - self.s[y1 * k + x0]
    }
}

/// Whether blob `label` in its box [x0, x1) x [y0, y1) is a crowd: at least `min_people`
/// people's worth of foreground, one person sized at the box's bottom centre.
pub(crate) fn is_crowd(
    labels: &Labels,
    label: u32,
    (x0, y0, x1, y1): (usize, usize, usize, usize),
    expect: &dyn Fn(f64, f64) -> Option<f64>,
    pa: f64,
    p: &CrowdParams,
) -> bool {
    let Some(e) = expect(0.5 * (x0 + x1) as f64, y1 as f64) else {
        return false;
    };
    let one = p.person_fill * p.width_ratio * e * e / pa;
    let pixels = labels.tight(label, x0, x1, y0, y1).map_or(0, |t| t.4);
    one > 0.0 && pixels as f64 >= p.min_people * one
}

/// The people of blob `label` in its box [x0, x1) x [y0, y1) (working pixels), nearest
/// first as found; empty when no rectangle explains enough.
pub(crate) fn explain(
    labels: &Labels,
    label: u32,
    (x0, y0, x1, y1): (usize, usize, usize, usize),
    expect: &dyn Fn(f64, f64) -> Option<f64>,
    pa: f64,
    p: &CrowdParams,
) -> Vec<Person> {
    let (iw, ih) = (labels.width, labels.height);
    if x1 <= x0 || y1 <= y0 || x1 > iw || y1 > ih {
        return Vec::new();
    }
    let cx = 0.5 * (x0 + x1) as f64;
    let Some(e_bottom) = expect(cx, y1 as f64) else {
        return Vec::new();
    };
    // The window: the blob's box, half a person wider on each side and one person higher
    // (rectangles reach past the blob, where they cover background).
    let pad_x = (0.5 * p.width_ratio * e_bottom / pa).ceil() as usize + 1;
    let wx0 = x0.saturating_sub(pad_x);
    let wx1 = (x1 + pad_x).min(iw);
    let wy0 = y0.saturating_sub(e_bottom.ceil() as usize);
    let wy1 = y1;
    let (w, h) = (wx1 - wx0, wy1 - wy0);
    let fg: Vec<bool> = (wy0..wy1)
        .flat_map(|y| {
            labels.label[y * iw + wx0..y * iw + wx1]
                .iter()
                .map(move |&l| l == label)
        })
        .collect();
    let all = Integral::new(&fg, w, h);
    let mut open = fg.clone();
    // Per foot row (the rectangle's exclusive bottom, window rows 1..=h): height, half-width.
    let sizes: Vec<Option<(usize, usize)>> = (0..=h)
        .map(|v| {
            let e = expect(cx, (wy0 + v) as f64)?;
            let hh = e.round() as usize;
            let half = (0.5 * p.width_ratio * e / pa).round() as usize;
            (hh >= 4 && half >= 1).then_some((hh, half))
        })
        .collect();
    // The people found, window coordinates.
    let mut taken: Vec<Person> = Vec::new();
    while taken.len() < p.max_people {
        let new = Integral::new(&open, w, h);
        let mut best: Option<(f64, Person)> = None;
        // Feet inside the blob's box, below its top row.
        let first = y0 - wy0 + 1;
        for (v, size) in sizes.iter().enumerate().skip(first) {
            let Some((hh, half)) = *size else {
                continue;
            };
            let top = v.saturating_sub(hh);
            let area_h = v - top;
            for u in (x0 - wx0)..(x1 - wx0) {
                let (a, b) = (u.saturating_sub(half), (u + half + 1).min(w));
                let area = ((b - a) * area_h) as f64;
                // Two people at one depth stand at least a shoulder width apart.
                let hh_f = area_h as f64;
                if taken.iter().any(|t: &Person| {
                    (0.5 * (t.x0 + t.x1) as f64 - u as f64).abs() * pa < p.min_gap_ratio * hh_f
                        && (t.y1 as f64 - v as f64).abs() < p.min_depth_ratio * hh_f
                }) {
                    continue;
                }
                let n_new = new.sum(a, top, b, v) as f64;
                if n_new < p.min_new_area_share * area {
                    continue;
                }
                let n_all = all.sum(a, top, b, v) as f64;
                let bg = area - n_all;
                // What nearer people hide of him neither counts for nor against him.
                let visible = area - (n_all - n_new);
                let gain = n_new - p.background_cost * bg;
                if gain < p.min_new_share * visible || best.is_some_and(|(g, _)| gain <= g) {
                    continue;
                }
                // A head: foreground in the middle of the top band, little beside it (a
                // rectangle between two people has their bodies or two heads there).
                let hb = top + ((p.head_band_ratio * area_h as f64).round() as usize).max(1);
                let third = ((b - a) as f64 * 0.3).round() as usize;
                let (m0, m1) = (a + third, b - third);
                if m1 <= m0 {
                    continue;
                }
                let mid = new.sum(m0, top, m1, hb) as f64 / ((m1 - m0) * (hb - top)) as f64;
                let side = |x0: usize, x1: usize| {
                    all.sum(x0, top, x1, hb) as f64 / ((x1 - x0) * (hb - top)).max(1) as f64
                };
                let sides = side(a, m0).min(side(m1, b));
                if mid < p.min_head_share || sides > p.max_beside_head_share {
                    continue;
                }
                // Feet: under them grass, or a nearer person explained already (people are
                // taken nearest first this way); a rectangle ending in someone's body has his
                // legs under it.
                let fb = (v + ((p.feet_band_ratio * area_h as f64).round() as usize).max(1)).min(h);
                if fb > v {
                    let below = new.sum(a, v, b, fb) as f64 / ((b - a) * (fb - v)) as f64;
                    if below > p.max_below_feet_share {
                        continue;
                    }
                }
                best = Some((
                    gain,
                    Person {
                        x0: a,
                        y0: top,
                        x1: b,
                        y1: v,
                    },
                ));
            }
        }
        let Some((_, r)) = best else {
            break;
        };
        // Only the body's core is explained: a neighbour overlapping the rectangle's sides
        // keeps his pixels.
        let cu = 0.5 * (r.x0 + r.x1) as f64;
        let core = 0.5 * p.core_ratio * (r.y1 - r.y0) as f64 / pa;
        let c0 = ((cu - core).round().max(0.0) as usize).min(w);
        let c1 = ((cu + core).round().max(0.0) as usize).clamp(c0, w);
        for y in r.y0..r.y1 {
            open[y * w + c0..y * w + c1].fill(false);
        }
        taken.push(r);
    }
    taken
        .iter()
        .map(|r| Person {
            x0: r.x0 + wx0,
            y0: r.y0 + wy0,
            x1: r.x1 + wx0,
            y1: r.y1 + wy0,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detect::blobs::Blob;

    /// A `w` x `h` label image with blob 1 made of the given rectangles.
    fn labels(w: usize, h: usize, rects: &[(usize, usize, usize, usize)]) -> Labels {
        let mut label = vec![0u32; w * h];
        for &(x0, y0, x1, y1) in rects {
            for y in y0..y1 {
                label[y * w + x0..y * w + x1].fill(1);
            }
        }
        Labels {
            width: w,
            height: h,
            label,
            blobs: vec![Blob {
                label: 1,
                x0: 0,
                y0: 0,
                x1: w,
                y1: h,
                pixels: 0,
            }],
        }
    }

    /// A person of height `e` standing at (u, v): head, torso and legs.
    fn person(u: usize, v: usize, e: usize) -> Vec<(usize, usize, usize, usize)> {
        let t = v - e;
        let hw = e / 12;
        let bw = e / 6;
        vec![
            (u - hw, t, u + hw, t + e / 6),
            (u - bw, t + e / 6, u + bw, t + e * 11 / 20),
            (u - bw, t + e * 11 / 20, u - 1, v),
            (u + 1, t + e * 11 / 20, u + bw, v),
        ]
    }

    #[test]
    fn a_pack_of_people_is_explained_one_by_one() {
        // Three people at one depth (40 px tall, 0.4 heights apart) and two behind the outer
        // two (35 px), half hidden by them: one blob.
        let e_at = |v: f64| 40.0 - (100.0 - v) * 0.4;
        let mut rects = Vec::new();
        let near = [(34, 100), (50, 100), (66, 100)];
        let far = [(30, 88), (70, 88)];
        for &(u, v) in near.iter().chain(&far) {
            rects.extend(person(u, v, e_at(v as f64).round() as usize));
        }
        let l = labels(120, 120, &rects);
        let expect = |_: f64, v: f64| Some(e_at(v));
        let p = CrowdParams::default();
        let b = l.tight_all();
        assert!(is_crowd(&l, 1, b, &expect, 1.0, &p));
        let people = explain(&l, 1, b, &expect, 1.0, &p);
        assert_eq!(people.len(), 5, "{people:?}");
        // Within 3 px (0.075 heights) sideways; the feet of the nearest within 1 row, of the
        // half-hidden ones within 4 (their feet are hidden: any row behind the near people
        // explains them alike).
        for &(u, v) in near.iter().chain(&far) {
            let tol = if v == 100 { 1 } else { 4 };
            let found = people.iter().any(|r| {
                (0.5 * (r.x0 + r.x1) as f64 - u as f64).abs() <= 3.0 && r.y1.abs_diff(v) <= tol
            });
            assert!(found, "person at ({u}, {v}) not in {people:?}");
        }
    }

    #[test]
    fn one_person_is_not_a_crowd_and_is_one_rectangle() {
        let l = labels(80, 80, &person(40, 70, 40));
        let expect = |_: f64, _: f64| Some(40.0);
        let p = CrowdParams::default();
        let b = l.tight_all();
        assert!(!is_crowd(&l, 1, b, &expect, 1.0, &p));
        let people = explain(&l, 1, b, &expect, 1.0, &p);
        assert_eq!(people.len(), 1, "{people:?}");
        assert!(people[0].y1.abs_diff(70) <= 1 && people[0].y0.abs_diff(30) <= 1);
    }

    #[test]
    fn a_flat_patch_has_no_people() {
        // A patch as wide as four people and a fifth of a person high: no heads over grass.
        let l = labels(120, 80, &[(20, 60, 100, 68)]);
        let expect = |_: f64, _: f64| Some(40.0);
        let people = explain(&l, 1, l.tight_all(), &expect, 1.0, &CrowdParams::default());
        assert!(people.is_empty(), "{people:?}");
    }

    impl Labels {
        fn tight_all(&self) -> (usize, usize, usize, usize) {
            let (x0, y0, x1, y1, _) = self.tight(1, 0, self.width, 0, self.height).unwrap();
            (x0, y0, x1, y1)
        }
    }
}
