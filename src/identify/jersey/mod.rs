//! Jersey numbers: reading the back number of one athlete box with digit templates, and voting
//! the reads of a tracklet into one number.
//!
//! Method (classical, no learned model): the digits 0-9 of the embedded template fonts (five
//! DejaVu faces, Liberation Sans Bold, Bebas Neue Bold and Comfortaa Bold: humanist,
//! neo-grotesque, condensed, rounded, serif and monospaced digits; see [`crate::fonts`]) are
//! rendered at several heights and normalised into templates ([`DigitTemplates`]). In a box,
//! the torso window is segmented against its dominant (shirt) colour, components of back-number
//! height are grouped into one or two digits, and each digit is classified by normalised
//! cross-correlation with the templates resampled to its ink box, which absorbs the horizontal
//! squeeze of an oblique back ([`read_number`]). A read's confidence combines the best score and
//! its margin over the runner-up digit. A tracklet's number is the one whose summed confidence
//! is large and dominates all other reads ([`vote_number`]). Both stages answer None rather than
//! guess: under GS-HOTA a wrong number costs as much as a missing one.

mod read;
mod templates;

use std::collections::BTreeMap;

pub use read::{DigitInk, Stage};
pub use templates::DigitTemplates;

use crate::geom::ImageBox;
use crate::state::JerseyNumber;

/// Parameters of the reader and the vote. Ratios without a unit are relative to the box (for
/// `*_of_box`) or to the digit height.
#[derive(Debug, Clone, PartialEq)]
pub struct JerseyParams {
    /// Back-number digit height as a share of the box height (a back number is about 0.16 of
    /// the athlete's height).
    /// Default: `0.16`.
    pub digit_height_of_box: f64,
    /// Boxes whose expected digit height is below this are not read (pixels).
    /// Default: `9.0`.
    pub min_digit_height_px: f64,
    /// Accepted component heights, as multiples of the expected digit height.
    /// Default: `(0.6, 1.5)`.
    pub digit_height_range: (f64, f64),
    /// Top and bottom of the torso window, shares of the box height from its top.
    /// Default: `0.08`.
    pub torso_top_of_box: f64,
    /// Default: `0.62`.
    pub torso_bottom_of_box: f64,
    /// Margin left out on each side of the box, share of the box width; negative widens the
    /// window beyond the box (a number reaching the box edge is then not cut by the window's
    /// border). The shirt colour is always taken from the middle half of the box.
    /// Default: `-0.1`.
    pub torso_side_margin_of_box: f64,
    /// Accepted vertical range of a digit's centre, shares of the box height from its top.
    /// Default: `(0.18, 0.52)`.
    pub centre_range_of_box: (f64, f64),
    /// Radius of the shirt colour cluster (RGB distance, 0-255 scale).
    /// Default: `40.0`.
    pub shirt_radius_rgb: f32,
    /// Least share of the window centre that must be shirt-coloured.
    /// Default: `0.25`.
    pub min_shirt_share: f64,
    /// Least RGB distance from the shirt colour for a number pixel.
    /// Default: `60.0`.
    pub min_contrast_rgb: f32,
    /// Least number of non-shirt pixels in the window centre to look for a number.
    /// Default: `6`.
    pub min_number_px: usize,
    /// Pixels farther than this share of the shirt-number colour distance (and than
    /// `min_perp_tolerance_rgb`, RGB) from the shirt-number colour axis are neither.
    /// Default: `0.45`.
    pub perp_tolerance: f32,
    /// Default: `30.0`.
    pub min_perp_tolerance_rgb: f32,
    /// Foreground levels on the shirt-number axis (0 shirt, 1 number): the window is segmented
    /// at each in turn and the hypotheses of all levels compete (a higher level parts digits
    /// that blur joins to each other or to the shorts, a lower one keeps faint strokes).
    /// Default: `vec![0.5, 0.85]`.
    pub fg_levels: Vec<f64>,
    /// Accepted ink-box fill of a digit component (pixels over box area).
    /// Default: `(0.15, 0.92)`.
    pub fill_range: (f64, f64),
    /// Widest single digit (ink width over height).
    /// Default: `1.0`.
    pub max_digit_aspect: f64,
    /// Components at least this wide (width over height) are also read as two touching digits.
    /// Default: `0.65`.
    pub min_merged_aspect: f64,
    /// Largest gap between the two digits of a number, in digit heights.
    /// Default: `0.5`.
    pub pair_gap_ratio: f64,
    /// Least height ratio between the two digits of a number.
    /// Default: `0.75`.
    pub pair_height_ratio: f64,
    /// Ring around the number that must be mostly shirt: width in digit heights, least share.
    /// Default: `0.2`.
    pub ring_width_ratio: f64,
    /// Default: `0.6`.
    pub min_ring_shirt_share: f64,
    /// A component at least this tall (in digit heights), overlapping the number's rows and
    /// closer than `neighbour_gap_ratio` digit heights, makes the read ambiguous.
    /// Default: `0.5`.
    pub neighbour_height_ratio: f64,
    /// Default: `0.5`.
    pub neighbour_gap_ratio: f64,
    /// A lone digit needs plain shirt on both sides: flank width in digit heights, least share
    /// of shirt pixels in each flank.
    /// Default: `0.35`.
    pub flank_width_ratio: f64,
    /// Default: `0.85`.
    pub min_flank_shirt_share: f64,
    /// Accepted implied squeeze (candidate aspect over template aspect).
    /// Default: `(0.4, 1.3)`.
    pub squeeze_range: (f64, f64),
    /// Digit heights (pixels) the templates are rendered at.
    /// Default: `vec![9.0, 12.0, 16.0, 24.0]`.
    pub template_heights_px: Vec<f64>,
    /// Largest radius of a disc inside a lone digit's ink, as a share of its height (half the
    /// thickest stroke; [`DigitInk::inscribed_radius_px`]; the digits of a two-digit read have
    /// their pair layout to vouch for them and are not checked). Digits are strokes: 99% of the right
    /// reads of the synthetic broadcast clips in ten typefaces, outlined ones included, are at
    /// most 0.26; the false reads on real side views (a white shoulder panel, a sleeve, skin) are
    /// blobs at 0.25-0.5.
    /// Default: `0.26`.
    pub max_stroke_radius_of_height: f64,
    /// Least normalised cross-correlation of a digit with its best template (0.62 with the
    /// DejaVu templates alone; more template fonts let noise find a closer template, and 0.66
    /// removed every wrong tracklet of the broadcast tuning-font clips at no loss of recall).
    /// Default: `0.66`.
    pub min_ncc: f64,
    /// Least share of a digit's ink box that a hole (an enclosed non-ink region) must cover to
    /// count: a digit with a hole cannot be 1, 2, 3, 5 or 7, one with two holes is 8.
    /// Default: `0.03`.
    pub min_hole_share: f64,
    /// Whether a lone "1" is read. A plain bar matches it, and real kits are full of bars
    /// (stripes, sleeve edges, side panels, an arm across the back): on the real clip
    /// `sequences/snmot060` most reads on side views were lone 1s. The number 1 is mostly a
    /// goalkeeper's, and the role stage names goalkeepers.
    /// Default: `false`.
    pub read_lone_one: bool,
    /// Most rows plus columns of the 10 x 14 grid (24 in all) on which a lone digit may cross a
    /// different number of strokes than the closest template of the digit it is read as (not
    /// checked on two-digit reads).
    /// Default: `4`.
    pub max_crossing_mismatch: usize,
    /// Least margin of the best digit over the runner-up, and the margin of full confidence.
    /// Default: `0.04`.
    pub min_margin: f64,
    /// Default: `0.2`.
    pub full_margin: f64,
    /// A read is dropped when another hypothesis with a different number reaches this share of
    /// its confidence.
    /// Default: `0.8`.
    pub rival_ratio: f64,
    /// Largest share of the torso window another box in front may cover ([`torso_occluded`]).
    /// Default: `0.05`.
    pub max_occluded_share: f64,
    /// Vote: least number of reads, least summed confidence of the winner, least summed
    /// confidence per observation of the tracklet. The defaults ask a tracklet for the evidence
    /// a single still is given its number on (`still_min_confidence`): one read of 0.8 or
    /// several that add up to it, so a tracklet whose reads agree is never held to a stricter
    /// rule than one of its frames alone (reads of other numbers still count against the
    /// winner, `vote_dominance`).
    /// Default: `1`.
    pub min_vote_reads: usize,
    /// Default: `0.8`.
    pub min_vote_total: f64,
    /// Default: `0.0`.
    pub min_vote_per_observation: f64,
    /// Vote: the winner's summed confidence must be at least this multiple of all other
    /// numbers' together.
    /// Default: `3.0`.
    pub vote_dominance: f64,
    /// A single still (no tracklet to vote over) keeps a read of at least this confidence.
    /// Default: `0.8`.
    pub still_min_confidence: f64,
}

impl Default for JerseyParams {
    fn default() -> Self {
        JerseyParams {
            digit_height_of_box: 0.16,
            min_digit_height_px: 9.0,
            digit_height_range: (0.6, 1.5),
            torso_top_of_box: 0.08,
            torso_bottom_of_box: 0.62,
            torso_side_margin_of_box: -0.1,
            centre_range_of_box: (0.18, 0.52),
            shirt_radius_rgb: 40.0,
            min_shirt_share: 0.25,
            min_contrast_rgb: 60.0,
            min_number_px: 6,
            perp_tolerance: 0.45,
            min_perp_tolerance_rgb: 30.0,
            fg_levels: vec![0.5, 0.85],
            fill_range: (0.15, 0.92),
            max_digit_aspect: 1.0,
            min_merged_aspect: 0.65,
            pair_gap_ratio: 0.5,
            pair_height_ratio: 0.75,
            ring_width_ratio: 0.2,
            min_ring_shirt_share: 0.6,
            neighbour_height_ratio: 0.5,
            neighbour_gap_ratio: 0.5,
            flank_width_ratio: 0.35,
            min_flank_shirt_share: 0.85,
            squeeze_range: (0.4, 1.3),
            template_heights_px: vec![9.0, 12.0, 16.0, 24.0],
            max_stroke_radius_of_height: 0.26,
            min_ncc: 0.66,
            min_hole_share: 0.03,
            read_lone_one: false,
            max_crossing_mismatch: 4,
            min_margin: 0.04,
            full_margin: 0.2,
            rival_ratio: 0.8,
            max_occluded_share: 0.05,
            min_vote_reads: 1,
            min_vote_total: 0.8,
            min_vote_per_observation: 0.0,
            vote_dominance: 3.0,
            still_min_confidence: 0.8,
        }
    }
}

/// One read of a back number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerseyRead {
    pub number: JerseyNumber,
    /// In (0, 1]: the weaker digit's blend of template score and margin over the runner-up.
    pub confidence: f64,
}

/// Reads the back number of the athlete whose box is `image_box` in `img`; None when no number
/// is found or it is not legible.
pub fn read_number(
    img: &image::RgbImage,
    image_box: &ImageBox,
    templates: &DigitTemplates,
    params: &JerseyParams,
) -> Option<JerseyRead> {
    read::read(img, image_box, templates, params, false)
        .ok()
        .map(|r| r.0)
}

/// [`read_number`] that also tells, when nothing is read, the stage at which the furthest
/// hypothesis was given up (a measurement aid).
#[doc(hidden)]
pub fn read_number_diag(
    img: &image::RgbImage,
    image_box: &ImageBox,
    templates: &DigitTemplates,
    params: &JerseyParams,
) -> Result<JerseyRead, Stage> {
    read::read(img, image_box, templates, params, false).map(|r| r.0)
}

/// [`read_number_diag`] that also gives the ink of each digit of the read (a looking aid).
#[doc(hidden)]
pub fn read_number_trace(
    img: &image::RgbImage,
    image_box: &ImageBox,
    templates: &DigitTemplates,
    params: &JerseyParams,
) -> Result<(JerseyRead, Vec<DigitInk>), Stage> {
    read::read(img, image_box, templates, params, true)
}

/// Whether the torso window of `image_box` is partly hidden by one of `others` standing in front
/// of it (its bottom edge lower in the image): a read there may be the front athlete's number.
/// Callers skip such boxes; `others` may contain `image_box` itself (it is ignored).
pub fn torso_occluded(image_box: &ImageBox, others: &[ImageBox], params: &JerseyParams) -> bool {
    let b = image_box;
    let (x0, x1) = (b.x_px, b.x_px + b.w_px);
    let (y0, y1) = (
        b.y_px + params.torso_top_of_box * b.h_px,
        b.y_px + params.torso_bottom_of_box * b.h_px,
    );
    let area = (x1 - x0) * (y1 - y0);
    if area <= 0.0 {
        return false;
    }
    others.iter().any(|o| {
        if o == b || o.y_px + o.h_px <= b.y_px + b.h_px {
            return false;
        }
        let w = (x1.min(o.x_px + o.w_px) - x0.max(o.x_px)).max(0.0);
        let h = (y1.min(o.y_px + o.h_px) - y0.max(o.y_px)).max(0.0);
        w * h > params.max_occluded_share * area
    })
}

/// The number of a tracklet from the reads of its detections (`observations` = how many
/// detections the tracklet has, read or not); None unless confident.
pub fn vote_number(
    reads: &[JerseyRead],
    observations: usize,
    params: &JerseyParams,
) -> Option<JerseyNumber> {
    if reads.len() < params.min_vote_reads {
        return None;
    }
    let mut sums: BTreeMap<u16, f64> = BTreeMap::new();
    for r in reads {
        *sums.entry(r.number.value()).or_default() += r.confidence.max(0.0);
    }
    let total: f64 = sums.values().sum();
    let (&best, &score) = sums
        .iter()
        .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(a.0)))?;
    let need = params
        .min_vote_total
        .max(params.min_vote_per_observation * observations as f64);
    if score < need || score < params.vote_dominance * (total - score) {
        return None;
    }
    JerseyNumber::new(best).ok()
}

#[cfg(test)]
mod tests;
