//! Digit templates rendered from the embedded template fonts ([`FontPurpose::Template`]: five
//! DejaVu faces, Liberation Sans, Bebas Neue and Comfortaa; the tuning and report fonts are
//! never used here), and the fixed grid both templates and candidate digits are resampled onto
//! before normalised cross-correlation.
//!
//! A template is the glyph's coverage inside its ink box (coverage >= 0.5), resampled by area
//! averaging to `GRID_W x GRID_H` cells and normalised to zero mean and unit norm. Stretching
//! the ink box to the grid absorbs the horizontal squeeze of an oblique back; the ink box's
//! aspect ratio is kept beside the template to bound how much squeeze a match may imply.

use ab_glyph::{point, Font, FontRef, PxScale};

use super::JerseyParams;
use crate::fonts::{self, FontPurpose};

/// Grid width in cells.
pub const GRID_W: usize = 10;
/// Grid height in cells.
pub const GRID_H: usize = 14;
/// Cells in the grid.
pub const GRID_N: usize = GRID_W * GRID_H;

/// A grey raster: `w x h` values, row-major.
#[derive(Debug, Clone)]
pub struct Raster {
    pub w: usize,
    pub h: usize,
    pub v: Vec<f32>,
}

impl Raster {
    pub fn new(w: usize, h: usize) -> Self {
        Raster {
            w,
            h,
            v: vec![0.0; w * h],
        }
    }

    #[inline]
    pub fn at(&self, x: usize, y: usize) -> f32 {
        self.v[y * self.w + x]
    }
}

/// An inclusive pixel box `[x0, x1] x [y0, y1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixBox {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
}

impl PixBox {
    pub fn w(&self) -> usize {
        self.x1 + 1 - self.x0
    }
    pub fn h(&self) -> usize {
        self.y1 + 1 - self.y0
    }
    pub fn aspect(&self) -> f64 {
        self.w() as f64 / self.h() as f64
    }
    pub fn union(&self, o: &PixBox) -> PixBox {
        PixBox {
            x0: self.x0.min(o.x0),
            y0: self.y0.min(o.y0),
            x1: self.x1.max(o.x1),
            y1: self.y1.max(o.y1),
        }
    }
}

/// Resamples the box `b` of `r` onto the grid (3 x 3 bilinear sub-samples per cell) and
/// normalises it to zero mean and unit norm; None when the patch is flat.
pub fn to_grid(r: &Raster, b: &PixBox) -> Option<[f32; GRID_N]> {
    const SUB: usize = 3;
    let (bw, bh) = (b.w() as f32, b.h() as f32);
    // The sub-sample positions of each grid column and row, with their bilinear neighbours
    // and weights (the same for every cell of the column or row).
    let taps = |n: usize, origin: usize, len: f32, size: usize| -> Vec<(usize, usize, f32)> {
        (0..n)
            .flat_map(|g| (0..SUB).map(move |s| (g, s)))
            .map(|(g, s)| {
                let f = (g as f32 + (s as f32 + 0.5) / SUB as f32) / n as f32;
                let v = (origin as f32 - 0.5 + f * len).clamp(0.0, (size - 1) as f32);
                let v0 = v.floor() as usize;
                (v0, (v0 + 1).min(size - 1), v - v0 as f32)
            })
            .collect()
    };
    let xs = taps(GRID_W, b.x0, bw, r.w);
    let ys = taps(GRID_H, b.y0, bh, r.h);
    let mut g = [0.0f32; GRID_N];
    for gy in 0..GRID_H {
        for gx in 0..GRID_W {
            let mut acc = 0.0;
            for &(y0, y1, fy) in &ys[gy * SUB..(gy + 1) * SUB] {
                for &(x0, x1, fx) in &xs[gx * SUB..(gx + 1) * SUB] {
                    let top = r.at(x0, y0) * (1.0 - fx) + r.at(x1, y0) * fx;
                    let bot = r.at(x0, y1) * (1.0 - fx) + r.at(x1, y1) * fx;
                    acc += top * (1.0 - fy) + bot * fy;
                }
            }
            g[gy * GRID_W + gx] = acc / (SUB * SUB) as f32;
        }
    }
    normalise(&mut g).then_some(g)
}

fn normalise(g: &mut [f32; GRID_N]) -> bool {
    let mean = g.iter().sum::<f32>() / GRID_N as f32;
    let mut ss = 0.0;
    for v in g.iter_mut() {
        *v -= mean;
        ss += *v * *v;
    }
    if ss < 1e-6 {
        return false;
    }
    let inv = 1.0 / ss.sqrt();
    g.iter_mut().for_each(|v| *v *= inv);
    true
}

/// One rendered digit.
#[derive(Debug, Clone)]
pub struct Template {
    pub digit: u8,
    /// Ink-box width over height of the upright glyph.
    pub aspect: f64,
    pub grid: [f32; GRID_N],
    /// Strokes crossed along each row and column of the grid ([`crossings`]).
    pub crossings: ([u8; GRID_H], [u8; GRID_W]),
}

/// Renders `digit` with digits about `height_px` tall; the coverage raster with a one-pixel
/// margin, or None for a font without the glyph.
pub fn render_digit(font: &FontRef, digit: u8, height_px: f32, x_phase_px: f32) -> Option<Raster> {
    let scale = PxScale::from(height_px / fonts::digit_height_of_scale(font));
    let glyph = font
        .glyph_id(char::from(b'0' + digit))
        .with_scale_and_position(scale, point(x_phase_px, 0.0));
    let outlined = font.outline_glyph(glyph)?;
    let bounds = outlined.px_bounds();
    let (w, h) = (bounds.width() as usize + 2, bounds.height() as usize + 2);
    let mut r = Raster::new(w, h);
    outlined.draw(|x, y, c| {
        let (x, y) = (x as usize + 1, y as usize + 1);
        if x < w && y < h {
            r.v[y * w + x] = c.min(1.0);
        }
    });
    Some(r)
}

/// The box of the values >= `level`, or None when there are none.
pub fn ink_box(r: &Raster, level: f32) -> Option<PixBox> {
    let mut b: Option<PixBox> = None;
    for y in 0..r.h {
        for x in 0..r.w {
            if r.at(x, y) >= level {
                let p = PixBox {
                    x0: x,
                    y0: y,
                    x1: x,
                    y1: y,
                };
                b = Some(b.map_or(p, |b| b.union(&p)));
            }
        }
    }
    b
}

/// Grid rows (of `GRID_H`) between a 3's or a 5's top stroke and its middle, where the two
/// digits differ in every typeface: a 5 comes down its left side there, a 3 (round-topped or
/// flat-topped) its right side or its diagonal. Rows 3-4, 21-36% of the digit's height: on
/// the tuning fonts' clips they part the in-frame reads of 3 and 5 best (row 5 lets a flat
/// 3's diagonal reach the middle; row 2 holds bold top strokes).
const UPPER_BAND_ROWS: std::ops::Range<usize> = 3..5;

/// Where the ink of a normalised grid's upper band lies across the digit: the ink-weighted
/// mean column (cells above the grid's mean, weighted by their excess), 0 at the left edge,
/// 1 at the right; None without ink there.
pub fn upper_band_centre(grid: &[f32; GRID_N]) -> Option<f32> {
    let (mut sum, mut wsum) = (0.0f32, 0.0f32);
    for y in UPPER_BAND_ROWS {
        for x in 0..GRID_W {
            let w = grid[y * GRID_W + x].max(0.0);
            sum += w * (x as f32 + 0.5) / GRID_W as f32;
            wsum += w;
        }
    }
    (wsum > 1e-6).then(|| sum / wsum)
}

/// Digit templates over fonts and render heights, built once per clip.
#[derive(Debug, Clone)]
pub struct DigitTemplates {
    pub(crate) templates: Vec<Template>,
    /// The split of [`upper_band_centre`] between 5s (left of it) and 3s (right of it):
    /// midway between the template 5s' largest and the template 3s' smallest value (None
    /// when the templates do not separate them).
    three_five_split: Option<f32>,
}

impl DigitTemplates {
    /// Renders the digits 0-9 of every template font at each of `params.template_heights_px`.
    pub fn new(params: &JerseyParams) -> Self {
        let mut templates = Vec::new();
        let template_fonts = fonts::number_fonts().filter(|f| f.purpose == FontPurpose::Template);
        for f in template_fonts {
            let Some(font) = f.font() else {
                continue;
            };
            for &h in &params.template_heights_px {
                for digit in 0..10u8 {
                    let Some(r) = render_digit(&font, digit, h as f32, 0.3) else {
                        continue;
                    };
                    let Some(b) = ink_box(&r, 0.5) else {
                        continue;
                    };
                    if let Some(grid) = to_grid(&r, &b) {
                        templates.push(Template {
                            digit,
                            aspect: b.aspect(),
                            crossings: crossings(&grid),
                            grid,
                        });
                    }
                }
            }
        }
        let band = |digit: u8| {
            templates
                .iter()
                .filter(move |t: &&Template| t.digit == digit)
                .filter_map(|t| upper_band_centre(&t.grid))
        };
        let fives = band(5).fold(f32::NEG_INFINITY, f32::max);
        let threes = band(3).fold(f32::INFINITY, f32::min);
        let three_five_split = (fives < threes).then_some(0.5 * (fives + threes));
        DigitTemplates {
            templates,
            three_five_split,
        }
    }

    /// Whether `grid`, read as `digit`, has the upper half of that digit if it is a 3 or a 5
    /// (see [`upper_band_centre`]); true for other digits, and when the templates give no
    /// split.
    pub fn upper_band_agrees(&self, digit: u8, grid: &[f32; GRID_N]) -> bool {
        let (Some(split), Some(c)) = (self.three_five_split, upper_band_centre(grid)) else {
            return true;
        };
        match digit {
            3 => c >= split,
            5 => c <= split,
            _ => true,
        }
    }

    /// The split of [`DigitTemplates::upper_band_agrees`] (a measurement aid).
    pub fn three_five_split(&self) -> Option<f32> {
        self.three_five_split
    }

    /// Number of templates.
    pub fn len(&self) -> usize {
        self.templates.len()
    }

    pub fn is_empty(&self) -> bool {
        self.templates.is_empty()
    }

    /// Best normalised cross-correlation per digit of `grid` (a candidate of ink aspect
    /// `aspect`), over templates whose implied squeeze `aspect / template aspect` lies in
    /// `squeeze_range`; -1 for digits with no admissible template.
    pub fn scores(
        &self,
        grid: &[f32; GRID_N],
        aspect: f64,
        squeeze_range: (f64, f64),
    ) -> [f32; 10] {
        let mut best = [-1.0f32; 10];
        for t in &self.templates {
            let s = aspect / t.aspect;
            if s < squeeze_range.0 || s > squeeze_range.1 {
                continue;
            }
            let ncc: f32 = grid.iter().zip(t.grid.iter()).map(|(a, b)| a * b).sum();
            let d = t.digit as usize;
            if ncc > best[d] {
                best[d] = ncc;
            }
        }
        best
    }

    /// Least number of grid rows plus columns on which `grid` crosses a different number of
    /// strokes than a template of `digit` (strokes crossed along each row and column);
    /// `usize::MAX` without a template.
    pub fn crossing_mismatch(&self, digit: u8, grid: &[f32; GRID_N]) -> usize {
        let (rows, cols) = crossings(grid);
        self.templates
            .iter()
            .filter(|t| t.digit == digit)
            .map(|t| {
                let r = rows.iter().zip(&t.crossings.0).filter(|(a, b)| a != b);
                let c = cols.iter().zip(&t.crossings.1).filter(|(a, b)| a != b);
                r.count() + c.count()
            })
            .min()
            .unwrap_or(usize::MAX)
    }
}

/// Number of ink runs (cells above the grid's mean) along each row and each column of a
/// normalised grid: the strokes a horizontal and a vertical scan line cross, which a typeface
/// changes little (a 0 is crossed twice across its middle, an 8 three times down its centre).
pub fn crossings(grid: &[f32; GRID_N]) -> ([u8; GRID_H], [u8; GRID_W]) {
    let ink = |x: usize, y: usize| grid[y * GRID_W + x] > 0.0;
    let mut rows = [0u8; GRID_H];
    for (y, r) in rows.iter_mut().enumerate() {
        *r = (0..GRID_W)
            .filter(|&x| ink(x, y) && (x == 0 || !ink(x - 1, y)))
            .count() as u8;
    }
    let mut cols = [0u8; GRID_W];
    for (x, c) in cols.iter_mut().enumerate() {
        *c = (0..GRID_H)
            .filter(|&y| ink(x, y) && (y == 0 || !ink(x, y - 1)))
            .count() as u8;
    }
    (rows, cols)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn templates_cover_every_digit_of_every_font_and_height() {
        let p = JerseyParams::default();
        let t = DigitTemplates::new(&p);
        let n_fonts = fonts::number_fonts()
            .filter(|f| f.purpose == FontPurpose::Template)
            .count();
        assert_eq!(n_fonts, 8);
        assert_eq!(t.len(), n_fonts * 10 * p.template_heights_px.len());
        for d in 0..10u8 {
            assert!(t.templates.iter().any(|t| t.digit == d));
        }
        // Bold sans digits are narrower than tall; "1" is the narrowest.
        let bold: Vec<&Template> = t.templates.iter().take(10).collect();
        assert!(bold.iter().all(|t| t.aspect > 0.3 && t.aspect < 0.95));
        assert!(bold[1].aspect < bold[0].aspect);
    }

    /// The grid of `digit` of `font` rendered `height_px` tall.
    fn grid_of(font: &FontRef, digit: u8, height_px: f32) -> [f32; GRID_N] {
        let r = render_digit(font, digit, height_px, 0.3).unwrap();
        to_grid(&r, &ink_box(&r, 0.5).unwrap()).unwrap()
    }

    #[test]
    fn the_upper_band_tells_threes_from_fives_in_every_typeface() {
        let t = DigitTemplates::new(&JerseyParams::default());
        let split = t
            .three_five_split()
            .expect("the templates separate 3 from 5");
        assert!(split > 0.3 && split < 0.6, "{split}");
        // Every embedded typeface, round-topped and flat-topped 3s alike (Comfortaa,
        // Quicksand and Inter draw a flat top and a diagonal), at two sizes.
        for f in fonts::number_fonts() {
            let font = f.font().unwrap();
            for h in [14.0, 30.0] {
                let (three, five) = (grid_of(&font, 3, h), grid_of(&font, 5, h));
                let name = format!("{} at {h} px", f.name);
                assert!(t.upper_band_agrees(3, &three), "3 of {name}");
                assert!(!t.upper_band_agrees(5, &three), "3 of {name} passes as 5");
                assert!(t.upper_band_agrees(5, &five), "5 of {name}");
                assert!(!t.upper_band_agrees(3, &five), "5 of {name} passes as 3");
                for other in [0u8, 1, 2, 4, 6, 7, 8, 9] {
                    assert!(t.upper_band_agrees(other, &three), "{name}: {other}");
                }
            }
        }
        // A flat-topped 3 drawn by hand (top bar, diagonal to the middle, lower bowl): a 3,
        // not a 5; the same with a left stem instead of the diagonal: a 5.
        let draw = |stem_left: bool| {
            let (w, h) = (12usize, 18usize);
            let mut r = Raster::new(w, h);
            let mut ink = |x: usize, y: usize| r.v[y * w + x] = 1.0;
            for x in 1..11 {
                for y in 1..3 {
                    ink(x, y); // top bar
                }
            }
            for y in 3..8 {
                if stem_left {
                    for x in 1..3 {
                        ink(x, y);
                    }
                } else {
                    let x = 10 - (y - 3);
                    ink(x, y);
                    ink(x - 1, y);
                }
            }
            for y in 8..17 {
                let dy = (y as f32 - 12.0) / 4.5;
                for x in 0..w {
                    let dx = (x as f32 - 5.5) / 5.5;
                    let d = dx * dx + dy * dy;
                    // The right half of a ring (a bowl open on the left), its ends at the
                    // left.
                    if (0.45..=1.0).contains(&d) && (x >= 5 || y == 8 || y >= 15) {
                        ink(x, y);
                    }
                }
                for x in 3..6 {
                    ink(x, 8);
                }
            }
            to_grid(&r, &ink_box(&r, 0.5).unwrap()).unwrap()
        };
        let (flat_three, five) = (draw(false), draw(true));
        assert!(t.upper_band_agrees(3, &flat_three) && !t.upper_band_agrees(5, &flat_three));
        assert!(t.upper_band_agrees(5, &five) && !t.upper_band_agrees(3, &five));
        // Without templates there is no split and nothing is ruled out.
        let none = DigitTemplates {
            templates: Vec::new(),
            three_five_split: None,
        };
        assert!(none.upper_band_agrees(5, &flat_three));
        assert_eq!(upper_band_centre(&[0.0; GRID_N]), None);
    }

    #[test]
    fn crossings_agree_across_typefaces_and_not_with_blobs() {
        let p = JerseyParams::default();
        let t = DigitTemplates::new(&p);
        // Every digit of every embedded typeface (the tuning and report fonts are in no
        // template) crosses its strokes like some template of its digit, at two sizes, bar one.
        let mut worst = Vec::new();
        for f in fonts::number_fonts() {
            let font = f.font().unwrap();
            for digit in 0..10u8 {
                for h in [14.0, 30.0] {
                    let m = t.crossing_mismatch(digit, &grid_of(&font, digit, h));
                    if m > p.max_crossing_mismatch {
                        worst.push(format!("{} {digit} at {h} px: {m}", f.name));
                    }
                }
            }
        }
        // Two of the 320 renders stray, both in report fonts (a lone digit of theirs is not
        // read at that size): Dosis ExtraBold's 4 at 14 px (6 rows and columns off) and Jura
        // Bold's 6 at 14 px (5 off: its thin top stroke).
        assert!(worst.len() <= 2, "{worst:#?}");
        // A filled ellipse (a sleeve, a shoulder panel) is crossed once everywhere: no
        // template of 0, 4 or 8 agrees with it (a 7 is crossed once almost everywhere too:
        // blobs read as 7 are the stroke check's).
        let mut blob = Raster::new(12, 18);
        for y in 0..18 {
            for x in 0..12 {
                let (dx, dy) = ((x as f32 - 5.5) / 6.0, (y as f32 - 8.5) / 9.0);
                blob.v[y * 12 + x] = f32::from(dx * dx + dy * dy <= 1.0);
            }
        }
        let g = to_grid(&blob, &ink_box(&blob, 0.5).unwrap()).unwrap();
        for digit in [0u8, 4, 8] {
            let m = t.crossing_mismatch(digit, &g);
            assert!(m > p.max_crossing_mismatch, "ellipse as {digit}: {m}");
        }
        // Without a template of the digit nothing agrees.
        let none = DigitTemplates {
            templates: Vec::new(),
            three_five_split: None,
        };
        assert_eq!(none.crossing_mismatch(3, &g), usize::MAX);
    }

    #[test]
    fn a_template_matches_itself_best() {
        let t = DigitTemplates::new(&JerseyParams::default());
        for tpl in t.templates.iter().take(10) {
            let s = t.scores(&tpl.grid, tpl.aspect, (0.4, 1.3));
            let best = (0..10).max_by(|&a, &b| s[a].total_cmp(&s[b])).unwrap();
            assert_eq!(best as u8, tpl.digit);
            assert!(s[best] > 0.999);
        }
    }
}
