//! Field mask and pitch-marking evidence of one frame (DESIGN.md section 1, steps 1-2).
//!
//! 1. [`GrassModel::fit`]: the clip's grass colour, the dominant green hue of a hue histogram
//!    (Ekin, Tekalp and Mehrotra, IEEE TIP 2003), wide in value for stripes and shadows.
//! 2. [`analyse_frame`]: the frame is box-downscaled by an integer factor to at most
//!    [`FieldParams::work_width_px`] columns; the field mask is the convex hull of the largest
//!    connected region of mostly-grass blocks; marking pixels pass the line-width-aware ridge
//!    test of Farin et al. (SPIE 2004) on min(R, G, B) with grass at both sides, then a
//!    non-maximum suppression and a sub-pixel centroid across the line; sequential RANSAC with
//!    gap splitting and a curvature test gives straight segments, merged across gaps, and the
//!    rest (centre circle, penalty arcs) gives curved pieces.
//!
//! Every length in [`FieldParams`] except `work_width_px` is in working-image pixels (for a
//! 1920-wide input and the default working width, one working pixel is two input pixels);
//! every output coordinate is in input-image pixels.

mod grass;
pub(crate) mod mask;
mod overlay;
mod ridge;
mod segments;

pub use grass::{rgb_to_hsv, GrassModel, GrassParams};
pub use overlay::{OverlayMask, OverlayParams};

use crate::geom::ImagePoint;

/// Why the field stage cannot work on a clip.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldError {
    #[error("no frame with pixels to fit the grass model from")]
    NoFrames,
    #[error("no grass-like dominant hue: only {grass_share:.3} of the pixels look like grass")]
    NoGrass { grass_share: f32 },
}

/// How [`analyse_frame`] finds markings. Lengths are in working-image pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldParams {
    /// The frame is box-downscaled by `ceil(width / work_width_px)`; default 960.
    pub work_width_px: u32,
    /// Side of the coarse blocks of the field mask; default 8.
    pub block_px: usize,
    /// Share of grass pixels that makes a block grass; default 0.4.
    pub block_grass_share: f32,
    /// Smallest share of the blocks the field must cover, else the frame has no field;
    /// default 0.03.
    pub min_field_share: f32,
    /// Widest marking; the ridge test compares a pixel with the pixels
    /// `ceil(line_width_max_px / 2) + 1` away on both sides; default 5 (10 px at 1080p).
    pub line_width_max_px: f32,
    /// Smallest margin of min(R, G, B) over both sides, 8-bit levels; default 10.
    pub contrast_min: u8,
    /// Largest HSV saturation of a marking pixel; default 0.45 ...
    pub white_sat_max: f32,
    /// ... unless it is at most `1 - white_sat_drop` times the saturation of the less
    /// saturated grass beside it (a thin or faint line box-averaged with saturated grass, as on
    /// night frames); default 0.05 ...
    pub white_sat_drop: f32,
    /// ... and at most this (goal nets and pale kits against pale grass stay out); default 0.6.
    pub white_sat_faint_max: f32,
    /// Marking pixels this close (Chebyshev) are connected; default 2.
    pub link_radius_px: usize,
    /// Smaller components are dropped; default 10 points.
    pub min_component_points: usize,
    /// RANSAC hypotheses per extracted line; default 48.
    pub ransac_iterations: usize,
    /// Largest distance of a RANSAC inlier from the line; default 1.0.
    pub inlier_tol_px: f64,
    /// Larger gaps along a line split it into runs; default 6.
    pub max_gap_px: f64,
    /// Shortest straight segment (and shortest curved piece); default 16.
    pub min_segment_len_px: f64,
    /// Fewest points of a straight segment; default 10.
    pub min_segment_points: usize,
    /// Fewest points per pixel of length of a segment or curve; default 0.4.
    pub min_density_per_px: f64,
    /// Half-width of the band around a run in which its bend is measured; default 2.5.
    pub curve_band_px: f64,
    /// A run bends when its quadratic fit deviates from the chord by at least this much ...;
    /// default 0.8.
    pub curve_min_sagitta_px: f64,
    /// ... with a radius of curvature below this; default 2500 (a lens-bent touchline stays
    /// straight, the flattest part of a projected centre circle does not).
    pub straight_min_radius_px: f64,
    /// Collinear segments merge when their directions differ by at most this; default 2.
    pub merge_angle_deg: f64,
    /// ... both ends of one lie within this of the other's line; default 2.5 ...
    pub merge_offset_px: f64,
    /// ... the gap between them is at most this; default 120 ...
    pub merge_gap_px: f64,
    /// ... and every point lies within this of the merged fit; default 2.0.
    pub merge_tol_px: f64,
    /// Fewest points of a curved piece; default 15.
    pub min_curve_points: usize,
    /// Largest turn between consecutive Douglas-Peucker edges of a curved piece; default 40.
    pub max_turn_deg: f64,
    /// Straight segments shorter than this ...; default 32 ...
    pub min_upright_len_px: f64,
    /// ... within this of vertical are dropped (legs and socks of players); default 25.
    pub upright_within_deg: f64,
    /// A straight segment with an end this close to the end of a curved piece, in the same
    /// direction (within 25 degrees), is a flat stretch of the arc and becomes curved;
    /// default 12.
    pub arc_join_px: f64,
    /// Spacing of the points of a [`MarkingGroup`]; default 2 (4 px at 1080p).
    pub group_spacing_px: f64,
    /// At most this many [`FrameMarkings::marking_points`] (evenly thinned); default 4000.
    pub max_marking_points: usize,
    /// RANSAC seed; default 0.
    pub seed: u64,
}

impl Default for FieldParams {
    fn default() -> Self {
        FieldParams {
            work_width_px: 960,
            block_px: 8,
            block_grass_share: 0.4,
            min_field_share: 0.03,
            line_width_max_px: 5.0,
            contrast_min: 10,
            white_sat_max: 0.45,
            white_sat_drop: 0.05,
            white_sat_faint_max: 0.6,
            link_radius_px: 3,
            min_component_points: 10,
            ransac_iterations: 48,
            inlier_tol_px: 1.0,
            max_gap_px: 8.0,
            min_segment_len_px: 16.0,
            min_segment_points: 10,
            min_density_per_px: 0.3,
            curve_band_px: 2.5,
            curve_min_sagitta_px: 0.8,
            straight_min_radius_px: 2500.0,
            merge_angle_deg: 2.0,
            merge_offset_px: 2.5,
            merge_gap_px: 120.0,
            merge_tol_px: 2.0,
            min_curve_points: 15,
            max_turn_deg: 40.0,
            min_upright_len_px: 32.0,
            upright_within_deg: 25.0,
            arc_join_px: 12.0,
            group_spacing_px: 2.0,
            max_marking_points: 4000,
            seed: 0,
        }
    }
}

/// The shape of a marking group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarkingKind {
    /// A straight piece between its two ends (input-image pixels).
    Straight { from: ImagePoint, to: ImagePoint },
    /// A curved piece (part of the centre circle or a penalty arc).
    Curved,
}

/// One marking: points along its centre line, ordered along it.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkingGroup {
    /// Input-image pixels, about [`FieldParams::group_spacing_px`] working pixels apart.
    pub points: Vec<ImagePoint>,
    pub kind: MarkingKind,
}

/// The pitch-marking evidence of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameMarkings {
    /// Size of the input image.
    pub width: u32,
    pub height: u32,
    /// Share of the image inside the field mask.
    pub field_fraction: f32,
    /// The field mask's convex polygon in input-image pixels (empty when there is no field).
    pub field_polygon: Vec<ImagePoint>,
    /// Centre-line pixels of the white markings of all groups, input-image pixels.
    pub marking_points: Vec<ImagePoint>,
    pub groups: Vec<MarkingGroup>,
}

/// Finds the field and its white markings in one frame. Never panics; a frame without a field
/// gives an empty result.
pub fn analyse_frame(img: &image::RgbImage, grass: &GrassModel, p: &FieldParams) -> FrameMarkings {
    let mut out = FrameMarkings {
        width: img.width(),
        height: img.height(),
        field_fraction: 0.0,
        field_polygon: vec![],
        marking_points: vec![],
        groups: vec![],
    };
    if img.width() == 0 || img.height() == 0 {
        return out;
    }
    let lut = grass.lookup_table();
    let wi = mask::WorkImage::new(img, &lut, p.work_width_px);
    if wi.width == 0 || wi.height == 0 {
        return out;
    }
    let s = wi.scale as f64;
    let to_input = |x: f64, y: f64| ImagePoint::new((x + 0.5) * s - 0.5, (y + 0.5) * s - 0.5);
    let blocks = (wi.width / p.block_px.max(1)) * (wi.height / p.block_px.max(1));
    let min_blocks = (p.min_field_share * blocks as f32).ceil() as usize;
    let Some(fm) = mask::field_mask(&wi, p.block_px, p.block_grass_share, min_blocks) else {
        return out;
    };
    out.field_fraction = fm.area() as f32 / (wi.width * wi.height) as f32;
    out.field_polygon = fm
        .hull
        .iter()
        .map(|&(x, y)| ImagePoint::new(x * s, y * s))
        .collect();
    let pts = ridge::ridge_points(&wi, &fm, &ridge_params(p));
    let groups = segments::group_points(&pts, wi.width, wi.height, p);
    let mut all = Vec::new();
    for g in groups {
        all.extend(g.pts.iter().map(|&(x, y)| to_input(x, y)));
        let mut kept: Vec<(f64, f64)> = Vec::new();
        for (i, &q) in g.pts.iter().enumerate() {
            let far = kept.last().is_none_or(|l| {
                (l.0 - q.0).powi(2) + (l.1 - q.1).powi(2) >= p.group_spacing_px.powi(2)
            });
            if far || i + 1 == g.pts.len() {
                kept.push(q);
            }
        }
        let kind = match g.kind {
            segments::Kind::Straight { from, to } => MarkingKind::Straight {
                from: to_input(from.0, from.1),
                to: to_input(to.0, to.1),
            },
            segments::Kind::Curved => MarkingKind::Curved,
        };
        out.groups.push(MarkingGroup {
            points: kept.into_iter().map(|(x, y)| to_input(x, y)).collect(),
            kind,
        });
    }
    if all.len() > p.max_marking_points.max(1) {
        let step = all.len().div_ceil(p.max_marking_points.max(1));
        all = all.into_iter().step_by(step).collect();
    }
    out.marking_points = all;
    out
}

/// Every centre-line marking pixel before grouping (input-image pixels), for inspection.
pub fn ridge_pixels(img: &image::RgbImage, grass: &GrassModel, p: &FieldParams) -> Vec<ImagePoint> {
    let lut = grass.lookup_table();
    let wi = mask::WorkImage::new(img, &lut, p.work_width_px);
    if wi.width == 0 || wi.height == 0 {
        return vec![];
    }
    let s = wi.scale as f64;
    let blocks = (wi.width / p.block_px.max(1)) * (wi.height / p.block_px.max(1));
    let min_blocks = (p.min_field_share * blocks as f32).ceil() as usize;
    let Some(fm) = mask::field_mask(&wi, p.block_px, p.block_grass_share, min_blocks) else {
        return vec![];
    };
    ridge::ridge_points(&wi, &fm, &ridge_params(p))
        .iter()
        .map(|q| ImagePoint::new((q.x as f64 + 0.5) * s - 0.5, (q.y as f64 + 0.5) * s - 0.5))
        .collect()
}

fn ridge_params(p: &FieldParams) -> ridge::RidgeParams {
    ridge::RidgeParams {
        side_px: (p.line_width_max_px.max(0.0) / 2.0).ceil() as usize + 1,
        contrast_min: p.contrast_min,
        sat_max: p.white_sat_max,
        sat_drop: p.white_sat_drop,
        sat_faint_max: p.white_sat_faint_max,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{Rgb, RgbImage};

    const GRASS: Rgb<u8> = Rgb([50, 120, 45]);
    const WHITE: Rgb<u8> = Rgb([225, 230, 225]);

    fn model() -> GrassModel {
        GrassModel::fit(
            &[&RgbImage::from_pixel(64, 64, GRASS)],
            &GrassParams::default(),
        )
        .unwrap()
    }

    fn straight(g: &MarkingGroup) -> (ImagePoint, ImagePoint) {
        match g.kind {
            MarkingKind::Straight { from, to } => (from, to),
            MarkingKind::Curved => panic!("straight group expected"),
        }
    }

    #[test]
    fn one_white_line_gives_one_straight_group_along_it() {
        // A 3 px wide line from (20, 30) to (280, 150) on grass.
        let img = RgbImage::from_fn(320, 200, |x, y| {
            let (x, y) = (x as f64, y as f64);
            let (dx, dy) = (260.0f64, 120.0f64);
            let l = (dx * dx + dy * dy).sqrt();
            let t = ((x - 20.0) * dx + (y - 30.0) * dy) / l;
            let d = ((x - 20.0) * dy - (y - 30.0) * dx).abs() / l;
            if d <= 1.5 && (0.0..=l).contains(&t) {
                WHITE
            } else {
                GRASS
            }
        });
        let m = analyse_frame(&img, &model(), &FieldParams::default());
        assert!(m.field_fraction > 0.95, "{}", m.field_fraction);
        assert_eq!(m.groups.len(), 1, "{:?}", m.groups);
        let (a, b) = straight(&m.groups[0]);
        let (a, b) = if a.x_px < b.x_px { (a, b) } else { (b, a) };
        assert!(
            (a.x_px - 20.0).abs() < 6.0 && (a.y_px - 30.0).abs() < 4.0,
            "{a:?}"
        );
        assert!(
            (b.x_px - 280.0).abs() < 6.0 && (b.y_px - 150.0).abs() < 4.0,
            "{b:?}"
        );
        for q in &m.marking_points {
            let d = ((q.x_px - 20.0) * 120.0 - (q.y_px - 30.0) * 260.0).abs()
                / (260.0f64.powi(2) + 120.0f64.powi(2)).sqrt();
            assert!(d < 1.0, "{q:?} is {d} px off the line");
        }
        // Points are ordered along the line.
        let pts = &m.groups[0].points;
        let monotone = pts.windows(2).all(|w| w[1].x_px >= w[0].x_px)
            || pts.windows(2).all(|w| w[1].x_px <= w[0].x_px);
        assert!(monotone && pts.len() > 50);
    }

    #[test]
    fn a_line_broken_by_a_player_stays_one_group_and_a_thick_white_blob_gives_nothing() {
        let img = RgbImage::from_fn(400, 200, |x, y| {
            if (140..170).contains(&x) && (60..130).contains(&y) {
                Rgb([200, 30, 40]) // a red player over the line
            } else if ((300..340).contains(&x) && (20..80).contains(&y))
                || ((99..102).contains(&y) && (10..390).contains(&x))
            {
                WHITE // a white shirt (far too thick for a line) or the line
            } else {
                GRASS
            }
        });
        let m = analyse_frame(&img, &model(), &FieldParams::default());
        assert_eq!(m.groups.len(), 1, "{:?}", m.groups);
        let (a, b) = straight(&m.groups[0]);
        assert!((a.x_px - b.x_px).abs() > 350.0);
        assert!(m
            .marking_points
            .iter()
            .all(|q| (q.y_px - 100.0).abs() < 1.0));
    }

    #[test]
    fn a_faint_night_line_is_found_and_a_brighter_green_band_is_not() {
        // Saturated night grass (saturation 0.56) with a line that is 10% white over it
        // (saturation 0.47, above white_sat_max) at y = 60, and a band brighter in min(R, G, B)
        // by as much but greener than the grass (saturation 0.55) at y = 140.
        let grass = Rgb([118, 160, 70]);
        let img = RgbImage::from_fn(400, 200, |_, y| match y {
            59..=61 => Rgb([132, 169, 89]),
            139..=141 => Rgb([130, 196, 89]),
            _ => grass,
        });
        let g = GrassModel::fit(
            &[&RgbImage::from_pixel(64, 64, grass)],
            &GrassParams::default(),
        )
        .unwrap();
        let p = FieldParams::default();
        let m = analyse_frame(&img, &g, &p);
        assert_eq!(m.groups.len(), 1, "{:?}", m.groups);
        assert!(m.marking_points.len() > 100);
        assert!(m.marking_points.iter().all(|q| (q.y_px - 60.0).abs() < 1.0));
        // Without the relative test the faint line is lost: the test can fail.
        let strict = FieldParams {
            white_sat_drop: 1.0,
            ..p
        };
        assert!(analyse_frame(&img, &g, &strict).groups.is_empty());
    }

    #[test]
    fn a_circle_gives_curved_groups_and_the_diameter_a_straight_one() {
        let (cx, cy, r) = (200.0, 150.0, 110.0);
        let img = RgbImage::from_fn(400, 300, |x, y| {
            let (x, y) = (x as f64, y as f64);
            let d = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt();
            if (d - r).abs() <= 1.2 || ((x - cx).abs() <= 1.2 && (y - cy).abs() < 145.0) {
                WHITE
            } else {
                GRASS
            }
        });
        let m = analyse_frame(&img, &model(), &FieldParams::default());
        let curved: Vec<&MarkingGroup> = m
            .groups
            .iter()
            .filter(|g| g.kind == MarkingKind::Curved)
            .collect();
        let straight_groups: Vec<&MarkingGroup> = m
            .groups
            .iter()
            .filter(|g| g.kind != MarkingKind::Curved)
            .collect();
        assert!(!curved.is_empty(), "{:?}", m.groups);
        for g in &curved {
            for q in &g.points {
                let d = ((q.x_px - cx).powi(2) + (q.y_px - cy).powi(2)).sqrt();
                assert!(
                    (d - r).abs() < 1.5,
                    "curve point {q:?} off the circle by {}",
                    d - r
                );
            }
        }
        let on_circle: usize = curved.iter().map(|g| g.points.len()).sum();
        assert!(on_circle as f64 * 2.0 > 0.6 * 2.0 * std::f64::consts::PI * r);
        assert_eq!(straight_groups.len(), 1, "{:?}", straight_groups);
        let (a, b) = straight(straight_groups[0]);
        assert!((a.x_px - cx).abs() < 1.5 && (b.x_px - cx).abs() < 1.5);
    }

    #[test]
    fn downscaled_input_reports_input_coordinates() {
        // 1920 wide: worked at half size, reported at full size.
        let img = RgbImage::from_fn(1920, 400, |x, y| {
            if (600..606).contains(&x) && (50..350).contains(&y) {
                WHITE
            } else {
                GRASS
            }
        });
        let m = analyse_frame(&img, &model(), &FieldParams::default());
        assert_eq!((m.width, m.height), (1920, 400));
        assert_eq!(m.groups.len(), 1);
        for q in &m.marking_points {
            assert!((q.x_px - 602.5).abs() < 1.0, "{q:?}");
        }
    }

    #[test]
    fn degenerate_images_give_empty_results() {
        let g = model();
        let p = FieldParams::default();
        for img in [
            RgbImage::new(0, 0),
            RgbImage::new(1, 1),
            RgbImage::new(3, 500),
            RgbImage::new(200, 100),
            RgbImage::from_pixel(200, 100, GRASS),
            RgbImage::from_pixel(7, 7, WHITE),
        ] {
            let m = analyse_frame(&img, &g, &p);
            assert!(m.groups.is_empty() && m.marking_points.is_empty());
        }
        // A black image has no field at all.
        assert_eq!(
            analyse_frame(&RgbImage::new(200, 100), &g, &p).field_fraction,
            0.0
        );
        let mut odd = p.clone();
        odd.work_width_px = 0;
        odd.block_px = 0;
        odd.line_width_max_px = f32::NAN;
        odd.ransac_iterations = 0;
        let _ = analyse_frame(&RgbImage::from_pixel(50, 50, GRASS), &g, &odd);
    }

    #[test]
    fn results_are_deterministic() {
        let img = RgbImage::from_fn(300, 200, |x, y| {
            if (x + 2 * y) % 97 < 3 || (x * 3 + y) % 151 < 2 {
                WHITE
            } else {
                GRASS
            }
        });
        let (g, p) = (model(), FieldParams::default());
        assert_eq!(analyse_frame(&img, &g, &p), analyse_frame(&img, &g, &p));
    }
}
