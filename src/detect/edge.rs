//! Athletes in front of the boards.
//!
//! A person standing at the far edge of the grass (an assistant referee on the far touchline,
//! a player taking a throw-in there) has his feet on the grass and his body above the field
//! mask, in front of the advertising boards: the grass test that finds everyone else sees at
//! most his shoes. Above the grass edge a person is a narrow upright object unlike the board
//! on both sides of him at the same row, rising from the edge itself: per working column, the
//! run of cells that differ in colour from both cells a fixed share of the expected height to
//! the left and to the right, counted upwards from the edge with short gaps allowed. Letters
//! and logos on a board differ from their sides over their own height only, a board seam
//! differs on one side only, the crowd above the boards does not reach down to the grass.
//! Adjacent columns with a run near the expected height, no wider together than a person,
//! make a box from his head (the last row going up where the body columns differ from the
//! board in more cells than as many columns on each side of them do) to his feet (the lowest
//! non-grass row under the edge). Fixed, not settings: runs and heads are searched up to 1.3
//! expected heights above the edge, feet down to 0.35 below it, and columns where a person
//! would be under 6 working pixels tall are skipped.

use image::RgbImage;

/// Settings of the search for people in front of the boards ([`super::DetectParams::edge`]).
/// Set on SNMOT-060 (an assistant referee in front of LED boards in every frame), the DFL
/// tuning matches and synthetic broadcast clips, where far touchline players stand in front
/// of the boards (see the README for the figures).
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeParams {
    /// Two working cells differ when the sum of their absolute RGB differences exceeds this;
    /// default 60.
    pub colour_diff: u32,
    /// The cells compared are this share of the expected height to each side (display
    /// units); default 0.45 (a body with its arms is about 0.35 wide).
    pub side_ratio: f64,
    /// A column belongs to a person when its run (from the edge up to the highest differing
    /// cell reached across the gaps below) is at least this share of the expected height; default 0.45 (the feet stand below the edge: 0.6 missed most
    /// of the assistant referee's frames on SNMOT-060) ...
    pub min_run_ratio: f64,
    /// ... starting at most this share of the expected height above the edge (the board
    /// shows between the legs); default 0.2 ...
    pub start_ratio: f64,
    /// ... with gaps of up to this share of the expected height; default 0.1.
    pub gap_ratio: f64,
    /// Such columns side by side make a person when together at least this share of the
    /// expected height wide (display units); default 0.12 (goal posts and flag poles are
    /// narrower) ...
    pub min_width_ratio: f64,
    /// ... and at most this share; default 0.6.
    pub max_width_ratio: f64,
    /// ... when the non-grass rows under the edge (his feet), with grass beside them on at
    /// least one side, reach this share of the expected height (and one working row) below
    /// it; default 0.04 (a board has grass right under it, or a strip along it that runs on
    /// sideways; without this test 1316 false boxes for 20 athletes on `dfl/boxes`) ...
    pub min_feet_ratio: f64,
    /// ... and the box is this range of the expected height tall; default (0.6, 1.35).
    pub height_range: (f64, f64),
    /// Boxes narrower than this share of their height are widened about their centre (the
    /// columns found are the body without the limbs); default 0.35 (labelled athletes are
    /// 0.34-0.63 of their height, 10th to 90th percentile).
    pub min_box_width_ratio: f64,
    /// A box is kept when its gradient histograms are within this many spreads of the frame's
    /// anchors' median similarity to their template (see `DetectParams::hog_min_z`; no search
    /// in a frame without a template); default -6 (-4 found 2 fewer assistant frames in 10 on
    /// SNMOT-060) ...
    pub hog_min_z: f64,
    /// ... and its torso colours are within this Hellinger distance of an athlete's on the
    /// field (detections scoring 0.5 or more): the people at the edge of the grass are the
    /// match's players and officials; default 0.6 (the body columns still hold some board).
    pub kit_max_distance: f64,
}

impl Default for EdgeParams {
    fn default() -> Self {
        EdgeParams {
            colour_diff: 60,
            side_ratio: 0.45,
            min_run_ratio: 0.45,
            start_ratio: 0.2,
            gap_ratio: 0.1,
            min_width_ratio: 0.12,
            max_width_ratio: 0.6,
            min_feet_ratio: 0.04,
            height_range: (0.6, 1.35),
            min_box_width_ratio: 0.35,
            hog_min_z: -6.0,
            kit_max_distance: 0.6,
        }
    }
}

/// Whether two colours differ: the sum of their absolute RGB differences exceeds `limit`.
pub(crate) fn colours_differ(a: [u32; 3], b: [u32; 3], limit: u32) -> bool {
    a[0].abs_diff(b[0]) + a[1].abs_diff(b[1]) + a[2].abs_diff(b[2]) > limit
}

/// A person found above the grass edge: box in input pixels and the share of its cells whose
/// colour differs from the board on both sides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EdgePerson {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
    pub fill: f64,
    pub expected_px: f64,
    /// The columns whose runs found the person (his body without the widening), input pixels.
    pub strip: (usize, usize),
}

/// The people standing on the grass edge `top` (per working column, working rows) of `img`
/// seen at working `scale`. `expect(u, v)`: expected person height at input pixel (u, v) of
/// the feet; `pa`: pixel aspect; `is_grass`: the detector's grass test at input resolution.
#[allow(clippy::too_many_arguments)]
pub(crate) fn edge_people(
    img: &RgbImage,
    top: &[u32],
    bottom: &[u32],
    scale: usize,
    expect: &dyn Fn(f64, f64) -> Option<f64>,
    pa: f64,
    is_grass: &dyn Fn(usize, usize, [u8; 3]) -> bool,
    s: &EdgeParams,
) -> Vec<EdgePerson> {
    let sc = scale.max(1);
    let (w, h) = (img.width() as usize, img.height() as usize);
    let (ww, wh) = (w / sc, h / sc);
    if ww < 3 || wh < 3 || top.len() < ww || bottom.len() < ww {
        return Vec::new();
    }
    let raw = img.as_raw();
    // Mean colour of working cell (x, y).
    let cell = |x: usize, y: usize| -> [u32; 3] {
        let mut c = [0u32; 3];
        for yy in y * sc..(y + 1) * sc {
            let row = &raw[3 * (yy * w + x * sc)..][..3 * sc];
            for px in row.chunks_exact(3) {
                c[0] += px[0] as u32;
                c[1] += px[1] as u32;
                c[2] += px[2] as u32;
            }
        }
        let n = (sc * sc) as u32;
        [c[0] / n, c[1] / n, c[2] / n]
    };
    let diff = |a: [u32; 3], b: [u32; 3]| colours_differ(a, b, s.colour_diff);
    // Cell (x, y) differs from both cells `d` columns to its left and right.
    let differs = |x: usize, y: usize, d: usize| {
        x >= d && x + d < ww && {
            let c = cell(x, y);
            diff(c, cell(x - d, y)) && diff(c, cell(x + d, y))
        }
    };
    // For an expected height `e` (working px): the side distance of the colour test, the
    // gaps allowed inside a run and before it starts, and how far above the edge to search.
    let steps = |e: f64| {
        let d = ((s.side_ratio * e / pa).round() as usize).max(2);
        let gap_max = ((s.gap_ratio * e).round() as usize).max(1);
        let start_max = ((s.start_ratio * e).round() as usize).max(gap_max);
        (d, gap_max, start_max, (1.3 * e).ceil() as usize)
    };
    // Per column: expected height (working px) and the top row of its run.
    let mut run_top = vec![u32::MAX; ww];
    let mut exp_w = vec![0f64; ww];
    for x in 0..ww {
        let t = top[x] as usize;
        if t < 2 || bottom[x] as usize <= t {
            continue;
        }
        let Some(e) = expect((x * sc) as f64 + 0.5 * sc as f64, (t * sc) as f64) else {
            continue;
        };
        let e = e / sc as f64;
        if e < 6.0 {
            continue;
        }
        exp_w[x] = e;
        let (d, gap_max, start_max, up) = steps(e);
        if x < d || x + d >= ww {
            continue;
        }
        let lowest = t.saturating_sub(up);
        let (mut gap, mut last) = (0usize, None);
        let mut y = t;
        while y > lowest {
            y -= 1;
            if differs(x, y, d) {
                last = Some(y);
                gap = 0;
            } else {
                gap += 1;
                // Between the legs the board shows through: a run may start higher up.
                let allowed = if last.is_none() { start_max } else { gap_max };
                if gap > allowed {
                    break;
                }
            }
        }
        if let Some(y) = last {
            run_top[x] = y as u32;
        }
    }
    let run_len = |x: usize| {
        if run_top[x] == u32::MAX {
            0.0
        } else {
            (top[x] - run_top[x]) as f64
        }
    };
    let is_col = |x: usize| exp_w[x] > 0.0 && run_len(x) >= s.min_run_ratio * exp_w[x];
    let mut out = Vec::new();
    let mut x = 0;
    while x < ww {
        if !is_col(x) {
            x += 1;
            continue;
        }
        let a = x;
        let mut b = x + 1;
        while b < ww && (is_col(b) || (b + 1 < ww && is_col(b + 1))) {
            b += if is_col(b) { 1 } else { 2 };
        }
        x = b;
        let mid = (a + b) / 2;
        let e = exp_w[mid].max(exp_w[a]);
        let strip_w = ((b - a) as f64) * pa;
        if strip_w > s.max_width_ratio * e || strip_w < s.min_width_ratio * e {
            continue;
        }
        // The head: going up from the edge, the last row where the body columns differ from
        // the board in more of them than in as many columns beside them on each side (the crowd and
        // the lettering above a person differ everywhere, he alone is narrow).
        let (d, gap_max, start_max, up) = steps(e);
        let k = b - a;
        let t = (a..b).map(|x| top[x]).max().unwrap_or(0) as usize;
        let lowest = t.saturating_sub(up);
        let (mut y0, mut gap) = (t, 0usize);
        // Differing body cells per row scanned, from the edge up (for the fill below).
        let mut inside_rows = Vec::new();
        let mut y = t;
        while y > lowest {
            y -= 1;
            let inside = (a..b).filter(|&x| differs(x, y, d)).count();
            inside_rows.push(inside);
            let outside = (a.saturating_sub(k)..a)
                .chain(b..(b + k).min(ww))
                .filter(|&x| differs(x, y, d))
                .count();
            if inside > 0 && outside < inside {
                y0 = y;
                gap = 0;
            } else {
                gap += 1;
                let allowed = if y0 == t { start_max } else { gap_max };
                if gap > allowed {
                    break;
                }
            }
        }
        // Feet: the lowest row under the edge, within 0.35 of the height, that still has a
        // non-grass cell in the columns (the grass test on cell means).
        let mut y1 = t;
        let reach = t.saturating_add((0.35 * e).ceil() as usize).min(wh);
        let mut yy = t;
        while yy < reach {
            let grass_at = |x: usize| {
                let c = cell(x, yy);
                is_grass(
                    x * sc + sc / 2,
                    yy * sc + sc / 2,
                    [c[0] as u8, c[1] as u8, c[2] as u8],
                )
            };
            if (a..b).all(grass_at) {
                break;
            }
            // Feet stand apart: the ground on one side of them at least is grass (a board's foot, its shadow
            // or a worn strip along the boards runs on sideways).
            let left = a >= d && grass_at(a - d);
            let right = b - 1 + d < ww && grass_at(b - 1 + d);
            if !left && !right {
                break;
            }
            yy += 1;
            y1 = yy;
        }
        // The feet stand on the grass in front of the boards: a board has grass right under it.
        if ((y1 - t) as f64) < (s.min_feet_ratio * e).max(1.0) {
            continue;
        }
        let hgt = (y1 - y0) as f64;
        let Some(e_feet) = expect((mid * sc) as f64 + 0.5 * sc as f64, (y1 * sc) as f64) else {
            continue;
        };
        let e_feet = e_feet / sc as f64;
        let r = hgt / e_feet;
        if r < s.height_range.0 || r > s.height_range.1 {
            continue;
        }
        let cells = inside_rows[..t - y0].iter().sum::<usize>();
        let fill = cells as f64 / ((b - a) * (t - y0).max(1)) as f64;
        // Widen a torso to a person's width.
        let min_w = s.min_box_width_ratio * hgt / pa;
        let (mut bx0, mut bx1) = (a as f64, b as f64);
        if bx1 - bx0 < min_w {
            let c = 0.5 * (bx0 + bx1);
            bx0 = (c - 0.5 * min_w).max(0.0);
            bx1 = (c + 0.5 * min_w).min(ww as f64);
        }
        out.push(EdgePerson {
            x0: (bx0 * sc as f64).round() as usize,
            y0: y0 * sc,
            x1: ((bx1 * sc as f64).round() as usize).min(w),
            y1: (y1 * sc).min(h),
            fill,
            expected_px: e_feet * sc as f64,
            strip: (a * sc, (b * sc).min(w)),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    const GRASS: [u8; 3] = [60, 140, 60];
    /// Working scale of the tests; the grass edge is at input row 120 (working row 60).
    const SC: usize = 2;
    const EDGE_ROW: u32 = 120;
    const PERSON_PX: f64 = 72.0;

    /// 400 x 200 frame: grass under row 120, a white board with a dark band of lettering
    /// above it, and a crowd of mixed colours above the board.
    fn scene() -> RgbImage {
        let mut img = RgbImage::from_pixel(400, 200, Rgb(GRASS));
        for y in 0..EDGE_ROW {
            for x in 0..400u32 {
                let c = if y < 40 {
                    // Crowd: colour cells of 6 x 6 pixels.
                    let k = (x / 6) * 7 + (y / 6) * 13;
                    [
                        (k * 37 % 200) as u8 + 30,
                        (k * 91 % 200) as u8 + 30,
                        (k * 53 % 200) as u8,
                    ]
                } else {
                    [235, 235, 235]
                };
                img.put_pixel(x, y, Rgb(c));
            }
        }
        // Letters: magenta strokes 10 px wide, 30 px tall, on the board.
        for x0 in (200..380).step_by(24) {
            for y in 80..110 {
                for x in x0..x0 + 10 {
                    img.put_pixel(x, y, Rgb([200, 30, 150]));
                }
            }
        }
        img
    }

    /// A person whose feet stand 12 px below the edge: yellow shirt and socks, black shorts,
    /// a skin-coloured head, `x` the left edge of his 16 px wide body.
    fn person(img: &mut RgbImage, x: u32) {
        let y_top = EDGE_ROW + 12 - PERSON_PX as u32;
        for y in y_top..EDGE_ROW + 12 {
            let rel = y - y_top;
            let (x0, x1, c) = match rel {
                0..=9 => (x + 4, x + 12, [210, 160, 130]),
                10..=39 => (x, x + 16, [240, 230, 20]),
                40..=51 => (x + 1, x + 15, [20, 20, 20]),
                _ => (x + 2, x + 14, [240, 230, 20]),
            };
            for xx in x0..x1 {
                // A gap between the legs.
                if rel >= 52 && (x + 7..x + 9).contains(&xx) {
                    continue;
                }
                img.put_pixel(xx, y, Rgb(c));
            }
        }
    }

    fn find(img: &RgbImage) -> Vec<EdgePerson> {
        find_with(img, &EdgeParams::default())
    }

    fn find_with(img: &RgbImage, p: &EdgeParams) -> Vec<EdgePerson> {
        let ww = img.width() as usize / SC;
        let top = vec![EDGE_ROW / SC as u32; ww];
        let bottom = vec![(img.height() as usize / SC) as u32; ww];
        let is_grass = |_: usize, _: usize, p: [u8; 3]| {
            p.iter()
                .zip(GRASS)
                .map(|(&a, b)| a.abs_diff(b) as u32)
                .sum::<u32>()
                < 40
        };
        let expect = |_: f64, _: f64| Some(PERSON_PX);
        edge_people(img, &top, &bottom, SC, &expect, 1.0, &is_grass, p)
    }

    #[test]
    fn a_person_in_front_of_the_boards_is_found_and_the_boards_are_not() {
        // The boards, the lettering and the crowd alone: nobody.
        let empty = scene();
        assert!(find(&empty).is_empty(), "{:?}", find(&empty));
        // A person in front of the plain board, one in front of the lettering.
        let mut img = scene();
        person(&mut img, 100);
        person(&mut img, 296);
        let found = find(&img);
        assert_eq!(found.len(), 2, "{found:?}");
        for (f, x) in found.iter().zip([100usize, 296]) {
            // Within 4 px of the truth at the feet (the working grid is 2 px) and 8 px at the
            // head (the crowd behind it differs too); centred on the body.
            assert!(f.y1.abs_diff(EDGE_ROW as usize + 12) <= 4, "{f:?}");
            assert!(
                f.y0.abs_diff(EDGE_ROW as usize + 12 - PERSON_PX as usize) <= 8,
                "{f:?}"
            );
            let cx = (f.x0 + f.x1) / 2;
            assert!(cx.abs_diff(x + 8) <= 4, "{f:?}");
            // Widened from the body to a person's width.
            assert!(f.x1 - f.x0 >= 24, "{f:?}");
        }
    }

    #[test]
    fn posts_printed_figures_and_board_feet_are_not_people() {
        let mut img = scene();
        // A post: dark, 4 px wide, from the crowd to below the edge (everything but its
        // width is a person's).
        for y in 30..EDGE_ROW + 12 {
            for x in 60..64 {
                img.put_pixel(x, y, Rgb([40, 40, 40]));
            }
        }
        // A figure printed on the board: no feet on the grass.
        person(&mut img, 150);
        for y in EDGE_ROW..EDGE_ROW + 12 {
            for x in 150..166 {
                img.put_pixel(x, y, Rgb(GRASS));
            }
        }
        // Stripes on a board whose dark foot runs along the whole edge.
        for y in EDGE_ROW..EDGE_ROW + 8 {
            for x in 190..400 {
                img.put_pixel(x, y, Rgb([30, 40, 30]));
            }
        }
        for y in 60..EDGE_ROW {
            for x in 300..316 {
                img.put_pixel(x, y, Rgb([240, 230, 20]));
            }
        }
        assert!(find(&img).is_empty(), "{:?}", find(&img));
        // The post is left out for its width alone (so are the strokes of the lettering
        // over the dark strip).
        let any_width = EdgeParams {
            min_width_ratio: 0.0,
            ..EdgeParams::default()
        };
        let found = find_with(&img, &any_width);
        assert!(found.iter().any(|f| f.strip == (60, 64)), "{found:?}");
    }
}
