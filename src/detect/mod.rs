//! Athlete detection, classical: non-grass blobs inside the field, sized by the camera.
//!
//! Per frame: the working image (box-downscaled to about 960 px wide) and the field mask of the
//! field stage; foreground = not grass, inside the field, white markings removed
//! ([`blobs`]); 8-connected components; pieces of one person stacked in a column joined;
//! blobs wider than one person split at the valleys of their column profile, blobs taller than
//! one person split into a near and a far person, blobs of several people (with a camera)
//! explained as people standing on the ground instead ([`crowd`]); each part refined to a
//! tight box on the full image; parts scored by how well their height agrees with the expected
//! person height at their feet ([`prior`]), their fill, and HOG-style shape evidence
//! ([`shape`]), and the ones that are too small (the ball, line pieces), too flat (logos, worn
//! patches) or too big rejected.
//! Without a camera the expected height is regressed from the blobs themselves. Last, the
//! shape check ([`hog`]): Dalal-Triggs gradient histograms of every detection against the
//! template of the frame's own confident athletes; pieces of line, letters of a watermark,
//! boards and goal frames are far from it and dropped.

mod blobs;
pub mod crowd;
pub mod edge;
pub mod hog;
pub mod prior;
pub mod shape;

use image::RgbImage;

use crate::field::mask::{field_mask, lut_index, WorkImage};
use crate::field::{FieldParams, GrassModel};
use crate::geom::{Camera, ImageBox, PitchPoint};

pub use prior::HeightPrior;
pub use shape::APPEARANCE_BINS;

/// Growth of a box above the field's far edge. The grass test sees an athlete only where
/// grass is behind him: a goalkeeper on his line, a player at the near post, has his legs
/// against the grass behind the goal line and his body against the net and the boards, and
/// his box ends at the field's edge. A box whose top reaches the edge and that is shorter
/// than the person the camera expects at its feet grows up, row by row, through rows where
/// enough of its columns differ in colour from the background on both sides of the box at
/// the same row (boards, banners and nets run on sideways; a body does not), up to the
/// detector's `grow_height_ratio` of the expected height. Needs the expected height (a
/// camera or the blob regression).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AboveFieldParams {
    /// The box top is at the edge when it lies at most this many working rows below the
    /// field's top at the box's middle column; default 2.
    pub edge_tol_rows: u32,
    /// Only boxes shorter than this share of the expected height grow; default 0.9.
    pub max_height_ratio: f64,
    /// Two pixels differ when the sum of their absolute RGB differences exceeds this;
    /// default 60 (as the search in front of the boards, [`edge::EdgeParams::colour_diff`]).
    pub colour_diff: u32,
    /// The background compared sits this share of the expected height beside the box's
    /// edge on each side (display units); default 0.15.
    pub side_ratio: f64,
    /// A row belongs to the athlete when at least this share of the box's columns differ
    /// from both sides; default 0.3 ...
    pub min_column_share: f64,
    /// ... with gaps of up to this share of the expected height; default 0.05.
    pub gap_ratio: f64,
}

impl Default for AboveFieldParams {
    fn default() -> Self {
        AboveFieldParams {
            edge_tol_rows: 2,
            max_height_ratio: 0.9,
            colour_diff: 60,
            side_ratio: 0.15,
            min_column_share: 0.3,
            gap_ratio: 0.05,
        }
    }
}

/// The margin of labelled boxes: people drawing a box round an athlete leave some room above
/// his head and beside his body, the detector's boxes sit on his pixels. Measured as the
/// median gap, over athletes matched at IoU 0.5, between the labels and the boxes of
/// `gsr detect` without a margin (commit 1471ed4), in shares of the label's height: DFL
/// `dfl/boxes` top 0.044 (0.037-0.059 on each of the 8 matches), left 0.012, right 0.007,
/// bottom 0.019 inside the label; SNMOT-060 top 0.014, left 0.024, right 0.000, bottom 0.000.
/// The synthetic renderer labels its athletes with the same margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelMargin {
    /// Added above the box, a share of its height; default 0.03
    /// ([`crate::dataset::LABEL_TOP_MARGIN_RATIO`], the margin people leave; on the tuning
    /// matches and SNMOT-060, with the sides' 0.01: dfl/boxes F1 0.875 -> 0.882, held-out
    /// matches 0.869 -> 0.875, SNMOT-060 detection F1 0.858 -> 0.868 and HOTA 64.4 -> 65.1;
    /// 0.02 or 0.04 alone gain less).
    pub top_ratio: f64,
    /// Added on each side, a share of the height (display units); default 0.01
    /// ([`crate::dataset::LABEL_SIDE_MARGIN_RATIO`]).
    pub side_ratio: f64,
}

impl Default for LabelMargin {
    fn default() -> Self {
        LabelMargin {
            top_ratio: crate::dataset::LABEL_TOP_MARGIN_RATIO,
            side_ratio: crate::dataset::LABEL_SIDE_MARGIN_RATIO,
        }
    }
}

/// Detector settings, tuned on synthetic broadcast clips and on the real DFL frames of the
/// tuning matches (see the README).
#[derive(Debug, Clone, PartialEq)]
pub struct DetectParams {
    /// Height of a standing athlete's box, metres; default 1.85 (the box spans head to feet,
    /// plus raised arms and the running stride).
    pub person_height_m: f64,
    /// Width of a pitch line, metres; default 0.12.
    pub line_width_m: f64,
    /// Half-width added to a projected marking's half-width for the band where whitish pixels
    /// are markings, working pixels; default 3 (calibration errors of a few pixels).
    pub marking_tolerance_px: f64,
    /// Whitish pixels in that band are markings when their narrower run (display working
    /// pixels, horizontal or vertical) is at most this many line widths ...; default 1.5
    /// (a white kit standing on a line is wider and stays).
    pub marking_run_ratio: f64,
    /// ... plus this, working pixels; default 2.5 (blur and the line's slant).
    pub marking_run_extra_px: f64,
    /// Field mask rows added above the grass edge, working pixels; default 0 (more lets the
    /// heads of far players in front of the boards in, but glues the boards to them).
    pub field_top_margin_px: u32,
    /// Pieces of one person (a head cut at the neck) are joined across gaps up to this share
    /// of the expected height; default 0.08.
    pub join_gap_ratio: f64,
    /// Components smaller than this are dropped, working pixels; default 4.
    pub min_blob_pixels: usize,
    /// Parts lower than this share of the expected height are rejected (the ball, line bits);
    /// default 0.4.
    pub min_height_ratio: f64,
    /// ... times this for parts cut by the image border; default 0.6 (0.24 of the height).
    pub cut_height_share: f64,
    /// Parts taller than this multiple of the expected height are rejected; default 2.4.
    pub max_height_ratio: f64,
    /// A blob wider than this share of the expected height (display widths, as every width
    /// ratio here) is split at a clear valley of its column profile (a labelled athlete's box
    /// is 0.34-0.63 of its height, 10th to 90th percentile on `dfl/boxes`); default 0.5
    /// (0.65: the same F1 on `dfl/boxes` and synthetic clips, 0.004 lower on SNMOT-060).
    pub split_width_ratio: f64,
    /// ... and wider than this share is split at its lowest column even without a valley;
    /// default 0.9 (0.7 cut striding athletes and carpet adverts into false people on real
    /// DFL frames: F1 0.787 -> 0.803 on the 224 `dfl/boxes` frames, measured on stored widths;
    /// in display widths 1.2 gives 0.001 less on `dfl/boxes` and synthetic clips).
    pub split_force_ratio: f64,
    /// A blob wider than this multiple of the expected height is not athletes (boards, logos,
    /// worn patches); default 3 (a free-kick wall of five is about 1.4).
    pub max_blob_width_ratio: f64,
    /// ... but a blob wider than this multiple without any valley is dropped (boards seen
    /// obliquely); default 1.5.
    pub max_force_width_ratio: f64,
    /// A blob taller than this multiple of the expected height is split in two (one athlete's box is
    /// at most about 1.1 of it); default 1.15.
    pub split_height_ratio: f64,
    /// The athlete detector's grass is the clip's grass model widened: hue tolerance plus this,
    /// degrees; default 14 (the marking model is kept narrow for line contrast, but grass
    /// pixels left as foreground stick to athletes as false limbs).
    pub grass_extra_hue_deg: f32,
    /// ... saturation minimum times this; default 0.7.
    pub grass_sat_share: f32,
    /// ... value minimum times this (cast shadows); default 0.6.
    pub grass_val_share: f32,
    /// ... and per frame, saturation at least this share of the frame's median grass
    /// saturation; default 0.5.
    pub grass_frame_sat_share: f32,
    /// ... and value at most this multiple of the 90th percentile of the frame's grass values
    /// (the sunny side when a shadow covers part of the pitch); default 1.25.
    pub grass_frame_val_factor: f32,
    /// A pixel darker than this share of the local grass brightness is not grass (dark kits
    /// in the grass hue); default 0.6.
    pub dark_ratio: f32,
    /// A box shorter than this multiple of the expected height grows through weak evidence
    /// up to it; default 0.95.
    pub grow_height_ratio: f64,
    /// Growing down, rows are searched this share of the expected height (display width)
    /// beyond the box's columns on each side (the legs of a stride); default 0.2 (0 lost
    /// the spread legs of striding players: F1 0.835 / 0.817 against 0.840 / 0.833 on
    /// `dfl/boxes` / SNMOT-060).
    pub grow_leg_reach: f64,
    /// A box narrower than this share of its height (display widths, as every width ratio
    /// here: see [`ClipDetector::detect_with_aspect`]) grows sideways through weak evidence
    /// up to it; default 0.44 (labelled athletes are 0.34-0.63 of their height on
    /// `dfl/boxes` and 0.36-0.68 on SNMOT-060, 10th to 90th percentile; 0.32 left out the
    /// striding legs of green-shorted players, 0.56 grew into neighbours).
    pub grow_width_ratio: f64,
    /// A column joins a box sideways with weak evidence in this share of its rows; default
    /// 0.09 (a leg at 30 degrees crosses a column in about a tenth of the height; 0.125
    /// stopped at it).
    pub grow_col_need: f64,
    /// Weak evidence: saturation below this share of the frame's median grass saturation ...;
    /// default 0.75.
    pub weak_sat_share: f32,
    /// ... or brightness below this share (or above its inverse) of the local grass;
    /// default 0.8.
    pub weak_dark_ratio: f32,
    /// Side columns of a box whose evidence lies only in this bottom share of its height are
    /// trimmed (cast shadows beside the feet); default 0.12.
    pub shadow_band_ratio: f64,
    /// Share of grass the ground around the feet needs; default 0.35.
    pub min_ground_grass: f64,
    /// With a camera, feet further than this outside the pitch lines are rejected, metres;
    /// default 4 (assistants and staff stand within about 3 m of the touchline).
    pub pitch_margin_m: f64,
    /// A blob wider than this share of the expected height is split between two heads: at a
    /// valley of the column profile of its top rows; default 0.42 (set on stored widths of
    /// the squashed DFL frames; in display widths 0.42 and 0.55 measure the same).
    pub head_split_ratio: f64,
    /// ... the band of top rows, share of the expected height; default 0.35.
    pub head_band_ratio: f64,
    /// ... at least this share of the expected height on each side of the cut; default 0.12.
    pub head_margin_ratio: f64,
    /// ... a valley at most this share of the lower of the two peaks; default 0.45.
    pub head_valley_depth: f64,
    /// ... and on each side a column with at least this share of the band's rows; default 0.6.
    pub head_fill: f64,
    /// A cut is kept only when both sides reach within this share of the expected height of
    /// the blob's top (a head); default 0.3.
    pub cut_head_reach_ratio: f64,
    /// ... and are at least this share of it tall; default 0.6.
    pub cut_min_height_ratio: f64,
    /// Where the expected person height is below this (input pixels), foreground is also
    /// tested at input resolution ([`blobs::FineTest`]); default infinite: everywhere
    /// (0 = never; 60 lost 0.013 of F1 on `dfl/boxes`).
    pub fine_max_height_px: f64,
    /// Blobs wider than this share of the expected height are tested for the straight edges
    /// of a board ([`is_board`]); default 0.6.
    pub board_min_width_ratio: f64,
    /// ... edge tolerance, share of the expected height; default 0.06.
    pub board_edge_tol_ratio: f64,
    /// ... share of the columns within it on both edges; default 0.75.
    pub board_straight_share: f64,
    /// Detections whose feet are further than this beyond the touch or goal lines are
    /// reported with role `other` by `gsr detect`, metres; default 1 (on the 224 real
    /// `dfl/boxes` frames no labelled athlete is found beyond 1 m, while assistants, staff
    /// and the carpet adverts beside the goals are).
    pub other_beyond_m: f64,
    /// Detections below this score are not reported; default 0.25.
    pub min_score: f64,
    /// Layout of the HOG descriptors of the shape check (see [`hog::HogParams`]).
    pub hog: hog::HogParams,
    /// Detections scoring at least this make the frame's person template; default 0.9.
    pub hog_anchor_score: f64,
    /// ... when there are at least this many; default 4 (else no HOG check in that frame).
    pub hog_min_anchors: usize,
    /// A detection whose cosine similarity to the template is more than this many spreads
    /// (median absolute deviations of the anchors' similarities) below the anchors' median is
    /// dropped; default Some(-10) (on the DFL tuning matches F1 0.852 without the check, 0.868
    /// at -10, 0.871 at -8, but -8 costs SNMOT-060 1 point of recall; see the README); `None`
    /// turns the check off.
    pub hog_min_z: Option<f64>,
    /// Pairs: a detection at least this many times as wide (for its height) as the frame's
    /// anchors' median is tried as two athletes, one at each end, each of the anchors' median
    /// shape; default Some(1.4); `None` turns it off. (The 224 real `dfl/boxes` frames:
    /// F1 0.865 -> 0.868, 19 more athletes found and 3 fewer false boxes, held-out matches
    /// 0.854 -> 0.858; synthetic corner scene 0.577 -> 0.587; synthetic broadcast 0.9149 ->
    /// 0.9150, SNMOT-060 0.841 -> 0.840. 1.6 or -2 find fewer, three or more athletes per box
    /// or ends slid inwards nothing more.) Needs the HOG check (`hog_min_z`), whose template
    /// it uses.
    pub hog_pair_aspect: Option<f64>,
    /// ... and is split when both ends are within this many spreads of the anchors' median
    /// similarity (see `hog_min_z`) and each is more person-like than the whole box; default
    /// -4 (without the second condition a single athlete striding is split too: more false
    /// boxes than athletes found).
    pub hog_pair_min_z: f64,
    /// ... or, when an end is not more person-like than the whole box, when the torso colour
    /// histograms of the two ends are more than this Hellinger distance apart (two kits: an
    /// attacker and his marker side by side, whose box looks like one person to the shape
    /// test); default Some(0.4) (the synthetic corner scene 0.7738 -> 0.7829, `dfl/boxes`
    /// unchanged at 0.884 with crowds 59.8% -> 61.4% found, SNMOT-060 0.870 -> 0.869 and its
    /// tracking HOTA 65.1 unchanged, 8 -> 4 identity switches; 0.3 found more on the corner
    /// scene, 0.7855, but cost SNMOT-060's tracking 1.3 HOTA); `None`: the shape test alone.
    pub hog_pair_kit_distance: Option<f64>,
    /// The margin people leave round an athlete when they label his box, added to every box
    /// found (which sits on his pixels); see [`LabelMargin`].
    pub label_margin: LabelMargin,
    /// Without a prior, parts lower than this are rejected, input pixels; default 10.
    pub min_height_px: f64,
    /// Two detections overlapping by more than this IoU: the weaker is dropped; default 0.6.
    pub nms_iou: f64,
    /// Athletes side by side in one blob, told apart at input resolution by their heads
    /// ([`head_cuts`]): a part at least this share of the expected height wide (display
    /// units) is searched for heads; default Some(0.3); `None` turns it off (F1 on the real
    /// `dfl/boxes` frames 0.868 without, 0.876 with; SNMOT-060 0.840, 0.845; synthetic corner
    /// scene 0.587, 0.697).
    pub head_cut_min_width_ratio: Option<f64>,
    /// ... a head is a peak of the part's top contour at least this share of the expected
    /// height wide; default 0.07 (a raised hand is narrower) ...
    pub head_cut_width_ratio: f64,
    /// ... rising at least this share of the expected height above the contour's lowest
    /// point between it and the next head; default 0.08 (a head stands about 0.12 above the
    /// shoulders; 0.06 found a few more pairs on the synthetic corner scene and split
    /// SNMOT-060's tracks more, 0.1 found fewer) ...
    pub head_cut_dip_ratio: f64,
    /// ... at least this share of the expected height from the next head (display units);
    /// default 0.2 (two people shoulder to shoulder) ...
    pub head_cut_gap_ratio: f64,
    /// ... and at least this share of the expected height above the part's bottom row;
    /// default 0.5.
    pub head_cut_rise_ratio: f64,
    /// People in front of the boards, standing on the far edge of the grass with their bodies
    /// above the field mask (see [`edge::EdgeParams`]); `None` turns the search off.
    pub edge: Option<edge::EdgeParams>,
    /// Athletes whose feet are on the grass well in front of its far edge and whose upper
    /// body stands above it (a goalkeeper on his line in front of the net and the boards):
    /// their boxes grow up past the edge (see [`AboveFieldParams`]); `None` stops boxes there.
    pub above_field: Option<AboveFieldParams>,
    /// Blobs of several people explained as people standing on the ground (see
    /// [`crowd::CrowdParams`]); `None` leaves them to the column and row splits.
    pub crowd: Option<crowd::CrowdParams>,
}

impl Default for DetectParams {
    fn default() -> Self {
        DetectParams {
            person_height_m: 1.85,
            line_width_m: 0.12,
            marking_tolerance_px: 3.0,
            marking_run_ratio: 1.5,
            marking_run_extra_px: 2.5,
            field_top_margin_px: 0,
            join_gap_ratio: 0.08,
            min_blob_pixels: 4,
            min_height_ratio: 0.4,
            cut_height_share: 0.6,
            max_height_ratio: 2.4,
            split_width_ratio: 0.5,
            split_force_ratio: 0.9,
            max_blob_width_ratio: 3.0,
            max_force_width_ratio: 1.5,
            split_height_ratio: 1.15,
            grass_extra_hue_deg: 14.0,
            grass_sat_share: 0.7,
            grass_val_share: 0.6,
            grass_frame_sat_share: 0.5,
            grass_frame_val_factor: 1.25,
            dark_ratio: 0.6,
            grow_height_ratio: 0.95,
            grow_leg_reach: 0.2,
            grow_width_ratio: 0.44,
            grow_col_need: 0.09,
            weak_sat_share: 0.75,
            weak_dark_ratio: 0.8,
            shadow_band_ratio: 0.12,
            min_ground_grass: 0.35,
            pitch_margin_m: 4.0,
            head_split_ratio: 0.42,
            head_band_ratio: 0.35,
            head_margin_ratio: 0.12,
            head_valley_depth: 0.45,
            cut_head_reach_ratio: 0.3,
            cut_min_height_ratio: 0.6,
            head_fill: 0.6,
            fine_max_height_px: f64::INFINITY,
            board_min_width_ratio: 0.6,
            board_edge_tol_ratio: 0.06,
            board_straight_share: 0.75,
            other_beyond_m: 1.0,
            min_score: 0.25,
            hog: hog::HogParams::default(),
            hog_anchor_score: 0.9,
            hog_min_anchors: 4,
            hog_min_z: Some(-10.0),
            hog_pair_aspect: Some(1.4),
            hog_pair_min_z: -4.0,
            hog_pair_kit_distance: Some(0.4),
            label_margin: LabelMargin::default(),
            min_height_px: 10.0,
            nms_iou: 0.6,
            head_cut_min_width_ratio: Some(0.3),
            head_cut_width_ratio: 0.07,
            head_cut_dip_ratio: 0.08,
            head_cut_gap_ratio: 0.2,
            head_cut_rise_ratio: 0.5,
            edge: Some(edge::EdgeParams::default()),
            above_field: Some(AboveFieldParams::default()),
            crowd: Some(crowd::CrowdParams::default()),
        }
    }
}

/// One detected athlete.
#[derive(Debug, Clone, PartialEq)]
pub struct AthleteDetection {
    /// Tight box, input-image pixels.
    pub image_box: ImageBox,
    /// Confidence in [0, 1].
    pub score: f64,
    /// Bottom-middle of the box on the pitch, metres (when the frame has a camera).
    pub pitch: Option<PitchPoint>,
    /// Torso colour histogram ([`APPEARANCE_BINS`] bins, L1-normalised), when it has pixels.
    pub appearance: Option<Vec<f32>>,
    /// Expected person height at the feet, pixels (when known).
    pub expected_height_px: Option<f64>,
}

impl AthleteDetection {
    /// How far the feet are beyond the nearest touch or goal line, metres (negative inside the
    /// pitch); `None` without a pitch position.
    pub fn beyond_lines_m(&self) -> Option<f64> {
        self.pitch.map(|q| {
            (q.x_m.abs() - crate::pitch::HALF_LENGTH_M)
                .max(q.y_m.abs() - crate::pitch::HALF_WIDTH_M)
        })
    }

    /// Whether this is someone beyond the lines (role `other` in `gsr detect`'s output) by
    /// more than `p.other_beyond_m`.
    pub fn is_beyond_lines(&self, p: &DetectParams) -> bool {
        self.beyond_lines_m().is_some_and(|b| b > p.other_beyond_m)
    }
}

/// What the detector keeps across the frames of a clip.
pub struct ClipDetector {
    grass: GrassModel,
    lut: Vec<bool>,
    field: FieldParams,
    params: DetectParams,
}

/// A part of a blob: working-pixel box and the blob's label.
#[derive(Debug, Clone, Copy)]
struct Part {
    label: u32,
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
}

/// Why a candidate was dropped ([`ClipDetector::trace`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rejection {
    /// Wider than `max_blob_width_ratio` person heights: a board, a banner or a patch.
    WideBlob,
    /// Straight top and bottom edges: a board or a carpet advert.
    Board,
    /// Too wide for one person and no valley to cut it at.
    NoValley,
    /// No non-grass pixel at full resolution.
    NoPixels,
    /// Its strong evidence is much shorter than a person there.
    TooShort,
    /// Its height is out of the expected range.
    Height,
    /// Too wide or too thin for a person.
    Aspect,
    /// Its score (given) is below `min_score`.
    Score(f64),
    /// The ground at its feet is not grass.
    Ground,
    /// Its feet are beyond the pitch and its margin.
    OffPitch,
    /// Its gradient histograms are this many spreads below the frame's confident athletes'
    /// similarity to their own template ([`hog`]).
    Hog(f64),
}

/// What [`ClipDetector::trace`] saw in one frame.
#[derive(Debug, Clone, Default)]
pub struct DetectTrace {
    /// The detections, as [`ClipDetector::detect_with_aspect`] gives them.
    pub detections: Vec<AthleteDetection>,
    /// Input pixels per working pixel.
    pub work_scale: usize,
    /// Working image width and height, pixels.
    pub work_size: (usize, usize),
    /// Foreground of the working image (1 = candidate pixel), row-major.
    pub foreground: Vec<u8>,
    /// First field row of each working column (the field mask's top edge).
    pub field_top: Vec<u32>,
    /// Dropped candidates, input pixels, and why: blob parts (their working-pixel box
    /// scaled) and, for [`Rejection::Hog`], the detection's box (boxes suppressed by NMS
    /// are not listed).
    pub dropped: Vec<(ImageBox, Rejection)>,
}

impl ClipDetector {
    pub fn new(grass: GrassModel, params: DetectParams) -> Self {
        let wide = GrassModel::new(
            grass.hue_deg,
            grass.hue_tol_deg + params.grass_extra_hue_deg,
            grass.sat_min * params.grass_sat_share,
            grass.val_min * params.grass_val_share,
            grass.val_max,
        );
        let lut = wide.lookup_table();
        ClipDetector {
            grass,
            lut,
            field: FieldParams::default(),
            params,
        }
    }

    /// The athletes of one frame. `camera` (for this image's pixels) gives the size prior and
    /// the pitch positions; without it the prior comes from the blobs. The pixel aspect is
    /// the camera's ([`pixel_aspect`]), square without one.
    pub fn detect(&self, img: &RgbImage, camera: Option<&Camera>) -> Vec<AthleteDetection> {
        self.detect_with_aspect(img, camera, camera.map_or(1.0, pixel_aspect))
    }

    /// [`ClipDetector::detect`] for an image whose pixels are `pixel_aspect` times wider
    /// than tall on the display (a 16:9 broadcast stored squashed at 1280x1280: 16/9). The
    /// width-to-height rules of blobs and boxes (splits, joins, growth, aspect, boards, the
    /// blob prior) compare display widths, so an athlete keeps the same proportions in
    /// squashed and in square frames, and so do the marking runs, the thin-run test and the
    /// HOG check; the marking band's radius and the 4-bin gradient histogram still work on
    /// stored pixels.
    pub fn detect_with_aspect(
        &self,
        img: &RgbImage,
        camera: Option<&Camera>,
        pixel_aspect: f64,
    ) -> Vec<AthleteDetection> {
        self.run(img, camera, pixel_aspect, None)
    }

    /// [`ClipDetector::detect_with_aspect`] that also says what happened to every candidate:
    /// the foreground mask of the working image and each blob part with the reason it was
    /// dropped (a tuning aid: `examples/detect_trace.rs`).
    pub fn trace(&self, img: &RgbImage, camera: Option<&Camera>, pixel_aspect: f64) -> DetectTrace {
        let mut t = DetectTrace::default();
        t.detections = self.run(img, camera, pixel_aspect, Some(&mut t));
        t
    }

    fn run(
        &self,
        img: &RgbImage,
        camera: Option<&Camera>,
        pixel_aspect: f64,
        trace: Option<&mut DetectTrace>,
    ) -> Vec<AthleteDetection> {
        let pa = if pixel_aspect.is_finite() && pixel_aspect > 0.0 {
            pixel_aspect.clamp(0.1, 10.0)
        } else {
            1.0
        };
        let p = &self.params;
        let (width, height) = (img.width(), img.height());
        if width < 8 || height < 8 {
            return Vec::new();
        }
        let (lut, grass_sat) = self.frame_lut(img);
        let wi = WorkImage::new(img, &lut, self.field.work_width_px);
        if wi.width < 4 || wi.height < 4 {
            return Vec::new();
        }
        let fp = &self.field;
        let blocks = (wi.width / fp.block_px.max(1)) * (wi.height / fp.block_px.max(1));
        let min_blocks = (fp.min_field_share * blocks as f32).ceil() as usize;
        let Some(fm) = field_mask(&wi, fp.block_px, fp.block_grass_share, min_blocks) else {
            return Vec::new();
        };
        let s = wi.scale as f64;
        let camera_prior =
            camera.map(|c| HeightPrior::from_camera(c, width, height, p.person_height_m));
        // Markings: whitish pixels near the projected lines (with a camera), else thin runs.
        let line_share = p.line_width_m / p.person_height_m;
        let band = match (camera, &camera_prior) {
            (Some(cam), Some(pr)) => {
                let line_width = |x: f64, y: f64| {
                    pr.height_px(x * s, y * s)
                        .map_or(1.0, |h| (h / s) * line_share)
                        .min(12.0)
                };
                Some(blobs::marking_band(
                    cam,
                    wi.width,
                    wi.height,
                    s,
                    &line_width,
                    p.marking_tolerance_px,
                    p.marking_run_ratio,
                    p.marking_run_extra_px,
                ))
            }
            _ => None,
        };
        let bg = blobs::Background::new(&wi, 16, p.dark_ratio);
        let white_min = grass_brightness(&wi).saturating_add(20);
        // The input-resolution grass test where a person is shorter than fine_max_height_px
        // (everywhere without a camera).
        let fine = (wi.scale > 1 && p.fine_max_height_px > 0.0).then(|| blobs::FineTest {
            img,
            lut: &lut,
            scale: wi.scale,
            white_min,
            white_sat_max: 0.4,
            band: band.as_deref(),
            // A finite limit needs the expected height per pixel; the default (infinite)
            // applies everywhere and builds nothing.
            applies: camera_prior
                .as_ref()
                .filter(|_| p.fine_max_height_px.is_finite())
                .map(|pr| {
                    let mut a = vec![0u8; wi.width * wi.height];
                    for y in 0..wi.height {
                        for x in (0..wi.width).step_by(8) {
                            let e = pr.height_px((x as f64 + 4.0) * s, (y as f64 + 0.5) * s);
                            let on = e.is_some_and(|e| e < p.fine_max_height_px) as u8;
                            let end = (x + 8).min(wi.width);
                            a[y * wi.width + x..y * wi.width + end].fill(on);
                        }
                    }
                    a
                }),
        });
        let fg = blobs::foreground(
            &wi,
            &fm,
            &bg,
            p.field_top_margin_px,
            &blobs::LineTest {
                band: band.as_deref(),
                max_width_px: if band.is_some() { 1.0 } else { 2.0 },
                pixel_aspect: pa as f32,
                white_min,
                white_sat_max: 0.4,
            },
            fine.as_ref(),
        );
        let labels = blobs::components(&fg, wi.width, wi.height, p.min_blob_pixels);
        let has_camera = camera_prior.is_some();
        let prior = match camera_prior {
            Some(pr) => pr,
            None => blob_prior(&labels, s, pa),
        };
        // Expected height in work pixels at a work-pixel foot position.
        let expect = |x: f64, y_bottom: f64| prior.height_px(x * s, y_bottom * s).map(|h| h / s);
        let mut labels = labels;
        let joined = join_pieces(&mut labels, &expect, p.join_gap_ratio, pa);
        let mut parts = Vec::new();
        let mut dropped = Vec::new();
        // Crowds are explained as people standing on the ground ([`crowd`]), when `split`
        // keeps some of the blob: boards, banners and adverts it drops whole stay dropped.
        let mut crowd_parts = Vec::new();
        // ... only with a camera (the explanation stands on the expected height at each foot),
        // and only when the frame's blobs stand as high as the camera expects (a wrong
        // camera's heights would cut each athlete into several people): the median blob over
        // its expected height within `crowd.height_agreement`.
        let crowd_on = has_camera
            && p.crowd.as_ref().is_some_and(|cp| {
                let mut r: Vec<f64> = joined
                    .iter()
                    .filter_map(|g| {
                        let e = expect(0.5 * (g.x0 + g.x1) as f64, g.y1 as f64)?;
                        let r = (g.y1 - g.y0) as f64 / e;
                        let single = (g.x1 - g.x0) as f64 * pa <= 0.6 * e;
                        (single && (0.4..=3.0).contains(&r)).then_some(r)
                    })
                    .collect();
                let (lo, hi) = cp.height_agreement;
                r.len() >= 3 && (lo..=hi).contains(&prior::quantile(&mut r, 0.5))
            });
        for g in &joined {
            let (n_parts, n_dropped) = (parts.len(), dropped.len());
            split(&labels, *g, &expect, p, pa, &mut parts, &mut dropped, 0);
            let Some(cp) = p.crowd.as_ref().filter(|_| crowd_on) else {
                continue;
            };
            let kept = parts.len() > n_parts;
            let b = (g.x0, g.y0, g.x1, g.y1);
            if !kept || !crowd::is_crowd(&labels, g.label, b, &expect, pa, cp) {
                continue;
            }
            let people = crowd::explain(&labels, g.label, b, &expect, pa, cp);
            if people.is_empty() {
                continue;
            }
            parts.truncate(n_parts);
            dropped.truncate(n_dropped);
            crowd_parts.extend(people.iter().filter_map(|r| {
                let (x0, y0, x1, y1, _) = labels.tight(g.label, r.x0, r.x1, r.y0, r.y1)?;
                Some(Part {
                    label: g.label,
                    x0,
                    y0,
                    x1,
                    y1,
                })
            }));
        }
        // Background at full resolution: grass colour and not darker than the local grass.
        let sc = wi.scale;
        let is_grass = |x: usize, y: usize, px: [u8; 3]| {
            lut[lut_index(px)] && px[0].max(px[1]).max(px[2]) >= bg.dark_below(x / sc, y / sc)
        };
        // Weak evidence, for growing boxes whose legs or head the strong test lost: anything
        // not plainly grass-like (paler, darker or greyer than the local grass).
        let weak = |x: usize, y: usize, px: [u8; 3]| {
            if !is_grass(x, y, px) {
                return true;
            }
            let (_, sat, _) = crate::field::rgb_to_hsv(px);
            let v = px[0].max(px[1]).max(px[2]) as f32;
            let m = bg.median(x / sc, y / sc) as f32;
            sat < p.weak_sat_share * grass_sat
                || v < p.weak_dark_ratio * m
                || v > m / p.weak_dark_ratio
        };
        // Shade on the grass: a pixel darker than the local grass with the grass hue and
        // saturation (the weak test takes it for a kit when much darker). A cast shadow beside
        // the feet is such shade; boots and socks are not, nor the grass-green shorts and
        // socks of a kit under floodlights, which are not darker than the grass around them.
        let hue_tol = self.grass.hue_tol_deg + p.grass_extra_hue_deg;
        let shade = |x: usize, y: usize, px: [u8; 3]| {
            let (hue, sat, _) = crate::field::rgb_to_hsv(px);
            let dh = (hue - self.grass.hue_deg).rem_euclid(360.0);
            let v = px[0].max(px[1]).max(px[2]) as f32;
            v < bg.median(x / sc, y / sc) as f32
                && dh.min(360.0 - dh) <= hue_tol
                && sat >= p.weak_sat_share * grass_sat
        };
        // Athletes side by side that the working image could not part: cut between their
        // heads at input resolution, each side finished on its own columns.
        let cuts_of = |part: &Part| {
            let cx = 0.5 * ((part.x0 + part.x1) * sc) as f64;
            prior
                .height_px(cx, (part.y1 * sc) as f64)
                .map(|e| (e, head_cuts(img, &labels, sc, part, e, pa, &is_grass, p)))
        };
        let mut jobs: Vec<(Part, Vec<usize>)> = parts
            .iter()
            .map(|q| (*q, cuts_of(q).map(|c| c.1).unwrap_or_default()))
            .collect();
        // A wide part without valleys is a crowd when heads cut it into pieces no wider than
        // one person (a board's top edge has no heads).
        dropped.retain(|(q, r)| {
            if *r != Rejection::NoValley {
                return true;
            }
            let Some((e, cuts)) = cuts_of(q) else {
                return true;
            };
            let mut edges = vec![q.x0 * sc];
            edges.extend(&cuts);
            edges.push((q.x1 * sc).min(width as usize));
            let narrow = edges
                .windows(2)
                .all(|s| ((s[1] - s[0]) as f64) * pa <= p.split_force_ratio * e);
            if cuts.is_empty() || !narrow {
                return true;
            }
            jobs.push((*q, cuts));
            false
        });
        let mut out = Vec::new();
        for part in &crowd_parts {
            let cols = (part.x0 * sc, (part.x1 * sc).min(width as usize));
            match self.finish(
                img, &labels, &fm, sc, part, cols, &prior, camera, pa, &is_grass, &weak, &shade,
                true,
            ) {
                Ok(d) => out.push(d),
                Err(r) => dropped.push((*part, r)),
            }
        }
        for (part, cuts) in &jobs {
            let mut bounds = vec![0];
            bounds.extend(cuts);
            bounds.push(width as usize);
            for cols in bounds.windows(2) {
                match self.finish(
                    img,
                    &labels,
                    &fm,
                    wi.scale,
                    part,
                    (cols[0], cols[1]),
                    &prior,
                    camera,
                    pa,
                    &is_grass,
                    &weak,
                    &shade,
                    false,
                ) {
                    Ok(d) => out.push(d),
                    Err(r) => dropped.push((*part, r)),
                }
            }
        }
        nms(&mut out, p.nms_iou);
        let (hog_rejected, shape) = self.hog_check(img, pa, &mut out);
        if let (Some(ep), Some((template, _))) = (&p.edge, &shape) {
            self.edge_detections(
                img, &fm, sc, &prior, camera, pa, &is_grass, ep, template, &mut out,
            );
        }
        if let Some((template, aspect)) = shape {
            self.split_pairs(img, pa, camera, &template, aspect, &is_grass, &mut out);
            // A half can repeat an athlete already boxed on his own.
            nms(&mut out, p.nms_iou);
        }
        // Boxes as people label them: a margin round the pixels found, inside the image.
        let m = p.label_margin;
        for d in out.iter_mut() {
            let b = d.image_box;
            let side = m.side_ratio * b.h_px / pa;
            let x0 = (b.x_px - side).max(0.0);
            let y0 = (b.y_px - m.top_ratio * b.h_px).max(0.0);
            let x1 = (b.x_px + b.w_px + side).min(width as f64).max(x0);
            d.image_box = ImageBox::new(x0, y0, x1 - x0, b.y_px + b.h_px - y0);
        }
        if let Some(t) = trace {
            t.work_scale = wi.scale;
            t.work_size = (wi.width, wi.height);
            t.foreground = fg;
            t.field_top = fm.top.clone();
            let to_box = |q: &Part| {
                ImageBox::new(
                    (q.x0 * sc) as f64,
                    (q.y0 * sc) as f64,
                    ((q.x1 - q.x0) * sc) as f64,
                    ((q.y1 - q.y0) * sc) as f64,
                )
            };
            t.dropped = dropped
                .iter()
                .map(|(q, r)| (to_box(q), *r))
                .chain(hog_rejected)
                .collect();
        }
        out
    }

    /// People in front of the boards ([`edge`]) that no detection covers already.
    #[allow(clippy::too_many_arguments)]
    fn edge_detections(
        &self,
        img: &RgbImage,
        fm: &crate::field::mask::FieldMask,
        scale: usize,
        prior: &HeightPrior,
        camera: Option<&Camera>,
        pa: f64,
        is_grass: &dyn Fn(usize, usize, [u8; 3]) -> bool,
        ep: &edge::EdgeParams,
        template: &hog::HogTemplate,
        out: &mut Vec<AthleteDetection>,
    ) {
        let p = &self.params;
        let expect = |u: f64, v: f64| prior.height_px(u, v);
        let on_field: Vec<Vec<f32>> = out
            .iter()
            .filter(|d| d.score >= 0.5)
            .filter_map(|d| d.appearance.clone())
            .collect();
        let found = edge::edge_people(img, &fm.top, &fm.bottom, scale, &expect, pa, is_grass, ep);
        for c in found {
            let b = ImageBox::new(
                c.x0 as f64,
                c.y0 as f64,
                (c.x1 - c.x0) as f64,
                (c.y1 - c.y0) as f64,
            );
            if out
                .iter()
                .any(|d| d.image_box.intersection_px2(&b) > 0.3 * b.area_px2())
            {
                continue;
            }
            let foot = b.bottom_middle();
            let pitch = camera
                .and_then(|cam| cam.pixel_to_ground(foot.x_px, foot.y_px))
                .map(|(x, y)| PitchPoint::new(x, y));
            if pitch.is_some_and(|q| off_pitch(&q, p.pitch_margin_m)) {
                continue;
            }
            let kit = shape::torso_histogram(
                img,
                (c.strip.0 as u32, c.y0 as u32, c.strip.1 as u32, c.y1 as u32),
                is_grass,
            );
            let kit_d = kit.as_ref().and_then(|k| {
                on_field
                    .iter()
                    .filter_map(|a| crate::track::associate::appearance_distance(k, a))
                    .min_by(f64::total_cmp)
            });
            if kit_d.is_none_or(|d| d > ep.kit_max_distance) {
                continue;
            }
            // The gradient histograms last: the dearest test.
            let z = hog::descriptor(img, &b, pa, &p.hog).map(|d| template.z(&d));
            if z.is_none_or(|z| z < ep.hog_min_z) {
                continue;
            }
            let s_height = height_score(b.h_px / c.expected_px);
            let s_fill = ((c.fill - 0.3) / 0.3).clamp(0.0, 1.0);
            let score = s_height * s_fill;
            if score < p.min_score {
                continue;
            }
            let appearance = shape::torso_histogram(
                img,
                (c.x0 as u32, c.y0 as u32, c.x1 as u32, c.y1 as u32),
                is_grass,
            );
            out.push(AthleteDetection {
                image_box: b,
                score,
                pitch,
                appearance,
                expected_height_px: Some(c.expected_px),
            });
        }
    }

    /// The HOG shape check ([`hog`]): with at least `hog_min_anchors` detections scoring
    /// `hog_anchor_score` or more, their mean descriptor is this frame's person template, and
    /// a detection whose similarity to it is more than `hog_min_z` spreads below theirs is
    /// dropped (returned with [`Rejection::Hog`]). A box whose window is clipped by the image
    /// border (part of a person) is neither an anchor nor tested.
    /// Also returns the template and the anchors' median aspect (width in display units over
    /// height) when there were enough anchors.
    #[allow(clippy::type_complexity)]
    fn hog_check(
        &self,
        img: &RgbImage,
        pa: f64,
        dets: &mut Vec<AthleteDetection>,
    ) -> (Vec<(ImageBox, Rejection)>, Option<(hog::HogTemplate, f64)>) {
        let p = &self.params;
        let Some(min_z) = p.hog_min_z else {
            return (Vec::new(), None);
        };
        // Only whole windows: a clipped one describes part of a person.
        let (w, h) = (img.width(), img.height());
        let inside: Vec<bool> = dets
            .iter()
            .map(|d| hog::window_inside(&d.image_box, pa, &p.hog, w, h))
            .collect();
        let n_anchors = dets
            .iter()
            .zip(&inside)
            .filter(|(d, &i)| i && d.score >= p.hog_anchor_score)
            .count();
        if n_anchors < p.hog_min_anchors.max(1) {
            return (Vec::new(), None);
        }
        let descs: Vec<Option<Vec<f32>>> = dets
            .iter()
            .zip(&inside)
            .map(|(d, &i)| {
                i.then(|| hog::descriptor(img, &d.image_box, pa, &p.hog))
                    .flatten()
            })
            .collect();
        let anchors: Vec<&[f32]> = dets
            .iter()
            .zip(&descs)
            .filter(|(d, _)| d.score >= p.hog_anchor_score)
            .filter_map(|(_, x)| x.as_deref())
            .collect();
        let Some(template) = hog::HogTemplate::from_descriptors(&anchors, p.hog_min_anchors) else {
            return (Vec::new(), None);
        };
        let mut aspects: Vec<f64> = dets
            .iter()
            .zip(&descs)
            .filter(|(d, x)| d.score >= p.hog_anchor_score && x.is_some())
            .map(|(d, _)| d.image_box.w_px * pa / d.image_box.h_px.max(1.0))
            .collect();
        let aspect = prior::quantile(&mut aspects, 0.5);
        let mut rejected = Vec::new();
        // No descriptor (a window clipped by the border): not tested.
        let mut zs = descs.iter().map(|x| x.as_deref().map(|x| template.z(x)));
        dets.retain(|d| match zs.next().flatten() {
            Some(z) if z < min_z => {
                rejected.push((d.image_box, Rejection::Hog(z)));
                false
            }
            _ => true,
        });
        (rejected, Some((template, aspect)))
    }

    /// Two athletes side by side boxed as one: a detection `hog_pair_aspect` times as wide as
    /// the anchors' median `aspect` is replaced by two boxes of that aspect and its height,
    /// one at each end, when each end's gradient histograms are within `hog_pair_min_z`
    /// spreads of the anchors' median similarity to the `template` and either more
    /// person-like than the whole box or of another kit colour than the other end
    /// (`hog_pair_kit_distance`). A single athlete striding or reaching wide leaves one end
    /// without a person's shape, and both ends in his kit.
    #[allow(clippy::too_many_arguments)]
    fn split_pairs(
        &self,
        img: &RgbImage,
        pa: f64,
        camera: Option<&Camera>,
        template: &hog::HogTemplate,
        aspect: f64,
        is_grass: &dyn Fn(usize, usize, [u8; 3]) -> bool,
        dets: &mut Vec<AthleteDetection>,
    ) {
        let p = &self.params;
        let Some(ratio) = p.hog_pair_aspect else {
            return;
        };
        if !(aspect.is_finite() && aspect > 0.0) {
            return;
        }
        let (w, h) = (img.width(), img.height());
        let z_of = |b: &ImageBox| {
            hog::window_inside(b, pa, &p.hog, w, h)
                .then(|| hog::descriptor(img, b, pa, &p.hog))
                .flatten()
                .map(|d| template.z(&d))
        };
        let mut added = Vec::new();
        dets.retain(|d| {
            let b = &d.image_box;
            if b.w_px * pa < ratio * aspect * b.h_px {
                return true;
            }
            let we = aspect * b.h_px / pa;
            let ends = [
                ImageBox::new(b.x_px, b.y_px, we, b.h_px),
                ImageBox::new(b.x_px + b.w_px - we, b.y_px, we, b.h_px),
            ];
            let (Some(zw), Some(zl), Some(zr)) = (z_of(b), z_of(&ends[0]), z_of(&ends[1])) else {
                return true;
            };
            let least = zl.min(zr);
            if least < p.hog_pair_min_z {
                return true;
            }
            // The ends' kit colours: for the kit test and as the halves' appearance.
            let kits = ends.each_ref().map(|e| box_histogram(img, e, is_grass));
            let two_kits = p
                .hog_pair_kit_distance
                .is_some_and(|limit| kits_differ(kits[0].as_deref(), kits[1].as_deref(), limit));
            if least <= zw && !two_kits {
                return true;
            }
            let pitch: Vec<Option<PitchPoint>> = ends
                .iter()
                .map(|e| {
                    camera
                        .and_then(|c| c.pixel_to_ground(e.x_px + 0.5 * e.w_px, e.y_px + e.h_px))
                        .map(|(x, y)| PitchPoint::new(x, y))
                })
                .collect();
            // Both halves on the pitch or its surround, as every detection (see `finish`).
            if pitch
                .iter()
                .flatten()
                .any(|q| off_pitch(q, p.pitch_margin_m))
            {
                return true;
            }
            for ((e, pitch), appearance) in ends.into_iter().zip(pitch).zip(kits) {
                added.push(AthleteDetection {
                    image_box: e,
                    score: d.score,
                    pitch,
                    appearance,
                    expected_height_px: d.expected_height_px,
                });
            }
            false
        });
        dets.extend(added);
    }

    /// Refines a part to a tight box on the full image within the input columns
    /// `[cols.0, cols.1)`, scores it, and adds pitch position and appearance; the reason when
    /// it is rejected.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        img: &RgbImage,
        labels: &blobs::Labels,
        fm: &crate::field::mask::FieldMask,
        scale: usize,
        part: &Part,
        cols: (usize, usize),
        prior: &HeightPrior,
        camera: Option<&Camera>,
        pa: f64,
        is_grass: &dyn Fn(usize, usize, [u8; 3]) -> bool,
        weak: &dyn Fn(usize, usize, [u8; 3]) -> bool,
        shade: &dyn Fn(usize, usize, [u8; 3]) -> bool,
        in_crowd: bool,
    ) -> Result<AthleteDetection, Rejection> {
        let p = &self.params;
        let (w, h) = (img.width() as usize, img.height() as usize);
        let (lw, lh) = (labels.width, labels.height);
        // Full-resolution window: the part's cells, one cell wider on every side.
        let wx0 = (part.x0.saturating_sub(1) * scale).max(cols.0);
        let wy0 = part.y0.saturating_sub(1) * scale;
        let wx1 = ((part.x1 + 1).min(lw) * scale).min(w).min(cols.1);
        if wx0 >= wx1 {
            return Err(Rejection::NoPixels);
        }
        let wy1 = ((part.y1 + 1).min(lh) * scale).min(h);
        let raw = img.as_raw();
        // Per window column: topmost strong pixel and count (cast shadows are trimmed below).
        let StrongColumns {
            top: col_top,
            count: col_n,
            bbox: (mut bx0, mut by0, mut bx1, mut by1),
            mut n,
        } = strong_columns(img, labels, scale, part, (wx0, wx1), (wy0, wy1), is_grass);
        if n == 0 {
            return Err(Rejection::NoPixels);
        }
        // Cast shadows: columns at the sides whose evidence lies only in the bottom band of
        // the box (a shadow on the ground beside the feet) are not the athlete.
        {
            let band =
                by1.saturating_sub(((p.shadow_band_ratio * (by1 - by0) as f64) as usize).max(1));
            while bx1 - bx0 > 2 && col_top[bx0 - wx0] >= band {
                n -= col_n[bx0 - wx0];
                bx0 += 1;
            }
            while bx1 - bx0 > 2 && col_top[bx1 - 1 - wx0] >= band {
                n -= col_n[bx1 - 1 - wx0];
                bx1 -= 1;
            }
        }
        let strong_h = (by1 - by0) as f64;
        // Cut by the image border (the working image covers whole cells only, so its edge is
        // the border there): a part of the athlete is out of view, the height test is relaxed.
        let (ew, eh) = ((lw * scale).min(w), (lh * scale).min(h));
        let cut = bx0 == 0 || by0 == 0 || bx1 >= ew || by1 >= eh;
        let min_ratio = if cut {
            p.cut_height_share * p.min_height_ratio
        } else {
            p.min_height_ratio
        };
        // Hysteresis: a box shorter than the expected height grows down (legs), then up
        // (head), through rows with weak evidence in its columns, up to the expected height.
        if let Some(e) = prior.height_px(0.5 * (bx0 + bx1) as f64, by1 as f64) {
            if strong_h < min_ratio * e {
                return Err(Rejection::TooShort);
            }
            let limit = (p.grow_height_ratio * e).ceil() as usize;
            // Only inside the field: above it everything (boards, crowd) is weak evidence.
            // Downwards the legs of a stride reach beyond the torso's columns.
            let reach = ((p.grow_leg_reach * e / pa) as usize).min(w);
            let row_has = |y: usize, reach: usize| {
                let need = ((bx1 - bx0) / 6).max(1);
                (bx0.saturating_sub(reach).max(cols.0)..(bx1 + reach).min(w).min(cols.1))
                    .filter(|&x| {
                        let i = 3 * (y * w + x);
                        let (cx, cy) = ((x / scale).min(lw - 1), (y / scale).min(lh - 1));
                        fm.contains(cx, cy) && weak(x, y, [raw[i], raw[i + 1], raw[i + 2]])
                    })
                    .count()
                    >= need
            };
            if by1 - by0 < limit {
                let mut gap = 0;
                let mut y = by1;
                while y < h && y < by0 + limit && gap <= 1 {
                    if row_has(y, reach) {
                        by1 = y + 1;
                        n += bx1 - bx0;
                        gap = 0;
                    } else {
                        gap += 1;
                    }
                    y += 1;
                }
            }
            if by1 - by0 < limit {
                let mut gap = 0;
                let mut y = by0;
                while y > 0 && by1 - (y - 1) <= limit && gap <= 1 {
                    y -= 1;
                    if row_has(y, 0) {
                        by0 = y;
                        n += bx1 - bx0;
                        gap = 0;
                    } else {
                        gap += 1;
                    }
                }
            }
            if let Some(af) = p.above_field.as_ref() {
                let mid = ((bx0 + bx1) / 2 / scale).min(lw - 1);
                let edge = fm.top[mid] as usize * scale;
                let short = ((by1 - by0) as f64) < af.max_height_ratio * e;
                if by1 - by0 < limit && short && by0 <= edge + af.edge_tol_rows as usize * scale {
                    let d = ((af.side_ratio * e / pa).ceil() as usize).max(1);
                    if bx0 >= d && bx1 + d <= w {
                        let px = |x: usize, y: usize| {
                            let i = 3 * (y * w + x);
                            [raw[i] as u32, raw[i + 1] as u32, raw[i + 2] as u32]
                        };
                        let diff = |a, b| edge::colours_differ(a, b, af.colour_diff);
                        let need =
                            ((af.min_column_share * (bx1 - bx0) as f64).ceil() as usize).max(1);
                        let max_gap = (af.gap_ratio * e).ceil() as usize;
                        let mut gap = 0;
                        let mut y = by0;
                        while y > 0 && by1 - (y - 1) <= limit && gap <= max_gap {
                            y -= 1;
                            let (l, r) = (px(bx0 - d, y), px(bx1 - 1 + d, y));
                            let on = (bx0..bx1)
                                .filter(|&x| {
                                    let c = px(x, y);
                                    diff(c, l) && diff(c, r)
                                })
                                .count();
                            if on >= need {
                                by0 = y;
                                n += on;
                                gap = 0;
                            } else {
                                gap += 1;
                            }
                        }
                    }
                }
            }
        }
        // Sideways (arms, pale limbs, legs in a grass-like colour) through weak evidence, up
        // to `grow_width_ratio` of the height.
        {
            let max_w = ((p.grow_width_ratio * (by1 - by0) as f64 / pa) as usize).max(1);
            // In the bottom band a cast shadow beside the feet is weak evidence too (trimmed
            // from the strong columns above for the same reason): there shade is not.
            let shadow_top =
                by1.saturating_sub(((p.shadow_band_ratio * (by1 - by0) as f64) as usize).max(1));
            let col_has = |x: usize| {
                let need = ((p.grow_col_need * (by1 - by0) as f64) as usize).max(1);
                (by0..by1)
                    .filter(|&y| {
                        let i = 3 * (y * w + x);
                        let px = [raw[i], raw[i + 1], raw[i + 2]];
                        weak(x, y, px) && (y < shadow_top || !shade(x, y, px))
                    })
                    .count()
                    >= need
            };
            // A crowd rectangle is a person's core width: his limbs may reach past it.
            let reach = if in_crowd {
                (p.crowd.as_ref().map_or(0.0, |c| c.limb_reach_ratio) * (by1 - by0) as f64 / pa)
                    as usize
            } else {
                0
            };
            let (g0, g1) = (cols.0.saturating_sub(reach), (cols.1 + reach).min(w));
            while bx1 - bx0 < max_w && bx1 < g1 && col_has(bx1) {
                bx1 += 1;
            }
            while bx1 - bx0 < max_w && bx0 > g0 && col_has(bx0 - 1) {
                bx0 -= 1;
            }
        }
        let (bw, bh) = ((bx1 - bx0) as f64, (by1 - by0) as f64);
        let foot_u = 0.5 * (bx0 + bx1) as f64;
        let foot_v = by1 as f64;
        let expected = prior.height_px(foot_u, foot_v);
        let s_height = match expected {
            Some(e) => {
                let r = bh / e;
                if r < min_ratio || r > p.max_height_ratio {
                    return Err(Rejection::Height);
                }
                height_score(r).max(0.05)
            }
            None => {
                if bh < p.min_height_px {
                    return Err(Rejection::Height);
                }
                0.7
            }
        };
        let aspect = bw * pa / bh;
        if !(0.1..=1.3).contains(&aspect) && !cut {
            return Err(Rejection::Aspect);
        }
        let s_aspect = if aspect > 0.95 {
            ((1.3 - aspect) / 0.35).clamp(0.0, 1.0)
        } else if aspect < 0.18 {
            ((aspect - 0.1) / 0.08).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let fill = n as f64 / (bw * bh);
        let s_fill = ((fill - 0.12) / 0.15).clamp(0.0, 1.0);
        let shares = shape::orientation_shares(img, bx0 as u32, by0 as u32, bx1 as u32, by1 as u32);
        let s_shape = shape::shape_score(&shares);
        // Boxes mostly grown from weak evidence are less sure.
        let s_strong = expected.map_or(1.0, |e| {
            let start = 0.35 * min_ratio / p.min_height_ratio.max(1e-9);
            ((strong_h / e - start) / 0.35).clamp(0.0, 1.0)
        });
        let score = s_height * (0.35 + 0.65 * s_shape) * s_fill * s_aspect * s_strong;
        if score < p.min_score {
            return Err(Rejection::Score(score));
        }
        // Athletes stand on grass: the ground around the feet (three box widths wide, a fifth
        // of the height deep) is mostly grass, unlike benches, boards and the crowd.
        let gy0 = by1.saturating_sub((0.08 * bh) as usize);
        let gy1 = (by1 + (0.12 * bh).ceil() as usize).min(h);
        let gx0 = bx0.saturating_sub(bx1 - bx0);
        let gx1 = (bx1 + (bx1 - bx0)).min(w);
        let (mut grass_n, mut all_n) = (0usize, 0usize);
        for y in (gy0..gy1).step_by(2) {
            for x in (gx0..gx1).step_by(2) {
                let i = 3 * (y * w + x);
                all_n += 1;
                grass_n += is_grass(x, y, [raw[i], raw[i + 1], raw[i + 2]]) as usize;
            }
        }
        if !in_crowd && all_n > 0 && (grass_n as f64) < p.min_ground_grass * all_n as f64 && by1 < h
        {
            return Err(Rejection::Ground);
        }
        let image_box = ImageBox::new(bx0 as f64, by0 as f64, bw, bh);
        let pitch = camera
            .and_then(|c| c.pixel_to_ground(foot_u, foot_v))
            .map(|(x, y)| PitchPoint::new(x, y));
        // On the pitch or its surround (assistants, staff at the touchline), not the stands.
        if let Some(q) = pitch {
            if off_pitch(&q, p.pitch_margin_m) {
                return Err(Rejection::OffPitch);
            }
        }
        let appearance = shape::torso_histogram(
            img,
            (bx0 as u32, by0 as u32, bx1 as u32, by1 as u32),
            is_grass,
        );
        Ok(AthleteDetection {
            image_box,
            score: score.clamp(0.0, 1.0),
            pitch,
            appearance,
            expected_height_px: expected,
        })
    }

    /// This frame's grass lookup table: the widened clip model, with the saturation floor and
    /// the value ceiling tightened around the frame's own grass (median saturation and 90th percentile
    /// value over a sample of the pixels the widened model calls grass). Small white and pale objects (kits, socks) take
    /// on a green cast in real footage and would otherwise pass as pale grass.
    fn frame_lut(&self, img: &RgbImage) -> (Vec<bool>, f32) {
        let p = &self.params;
        let (w, h) = (img.width() as usize, img.height() as usize);
        let step = ((w * h / 12_000) as f64).sqrt().max(1.0) as usize;
        let raw = img.as_raw();
        let (mut sats, mut vals) = (Vec::new(), Vec::new());
        for y in (step / 2..h).step_by(step) {
            for x in (step / 2..w).step_by(step) {
                let i = 3 * (y * w + x);
                let px = [raw[i], raw[i + 1], raw[i + 2]];
                if self.lut[lut_index(px)] {
                    let (_, sv, vv) = crate::field::rgb_to_hsv(px);
                    sats.push(sv as f64);
                    vals.push(vv as f64);
                }
            }
        }
        if sats.len() < 50 {
            return (self.lut.clone(), self.grass.sat_min / 0.6);
        }
        let (ms, mv) = (
            prior::quantile(&mut sats, 0.5) as f32,
            prior::quantile(&mut vals, 0.9) as f32,
        );
        let g = &self.grass;
        let model = GrassModel::new(
            g.hue_deg,
            g.hue_tol_deg + p.grass_extra_hue_deg,
            (g.sat_min * p.grass_sat_share).max(p.grass_frame_sat_share * ms),
            g.val_min * p.grass_val_share,
            g.val_max.min(p.grass_frame_val_factor * mv),
        );
        (model.lookup_table(), ms)
    }
}

/// The torso colour histogram ([`shape::torso_histogram`]) of box `e`, clipped to the image.
fn box_histogram(
    img: &RgbImage,
    e: &ImageBox,
    is_grass: &dyn Fn(usize, usize, [u8; 3]) -> bool,
) -> Option<Vec<f32>> {
    let (x0, y0) = (e.x_px.max(0.0) as u32, e.y_px.max(0.0) as u32);
    let x1 = ((e.x_px + e.w_px).ceil() as u32).min(img.width());
    let y1 = ((e.y_px + e.h_px).ceil() as u32).min(img.height());
    shape::torso_histogram(img, (x0, y0, x1, y1), is_grass)
}

/// Whether two torso colour histograms are more than `limit` apart (Hellinger distance): two
/// kits. False when either is missing.
fn kits_differ(a: Option<&[f32]>, b: Option<&[f32]>, limit: f64) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => {
            crate::track::associate::appearance_distance(a, b).is_some_and(|d| d > limit)
        }
        _ => false,
    }
}

/// Score of a box `r` times the expected height tall: a Gaussian in log r; within about 25%
/// of the expected height scores near 1.
fn height_score(r: f64) -> f64 {
    let l = r.ln();
    (-(l * l) / (2.0 * 0.3 * 0.3)).exp()
}

/// Whether a pitch point lies beyond the touch or goal lines by more than `margin_m` (feet in
/// the stands rather than on the pitch or its surround).
fn off_pitch(q: &PitchPoint, margin_m: f64) -> bool {
    q.x_m.abs() > crate::pitch::HALF_LENGTH_M + margin_m
        || q.y_m.abs() > crate::pitch::HALF_WIDTH_M + margin_m
}

/// Median brightness (max channel) of the grass pixels of a working image (sampled).
fn grass_brightness(wi: &WorkImage) -> u8 {
    let mut hist = [0u32; 256];
    let mut n = 0u32;
    for i in (0..wi.grass.len()).step_by(7) {
        if wi.grass[i] != 0 {
            hist[wi.max_c[i] as usize] += 1;
            n += 1;
        }
    }
    let mut acc = 0;
    for (v, c) in hist.iter().enumerate() {
        acc += c;
        if 2 * acc >= n && n > 0 {
            return v as u8;
        }
    }
    128
}

/// How much wider than tall a pixel of `camera`'s image is on the display: y over x focal
/// length (1 for square pixels; 16/9 for a 16:9 broadcast stored at 1280x1280).
pub fn pixel_aspect(camera: &Camera) -> f64 {
    let a = camera.y_focal_length / camera.x_focal_length;
    if a.is_finite() && a > 0.0 {
        a
    } else {
        1.0
    }
}

/// Height prior from the blobs that look like one upright person.
fn blob_prior(labels: &blobs::Labels, scale: f64, pa: f64) -> HeightPrior {
    let samples: Vec<(f64, f64)> = labels
        .blobs
        .iter()
        .filter(|b| {
            let (w, h) = (b.width() as f64, b.height() as f64);
            h >= 6.0 && (0.12..=0.7).contains(&(w * pa / h)) && b.pixels as f64 >= 0.25 * w * h
        })
        .map(|b| (b.y1 as f64 * scale, b.height() as f64 * scale))
        .collect();
    HeightPrior::from_samples(&samples, 5)
}

/// Joins pieces of one person into one blob (relabelling the image): a blob whose columns
/// overlap another's by half the narrower, one above the other with a gap of at most
/// `max_gap` of the expected height, and together no bigger than one person (a head cut from
/// its body at the neck, legs cut at green shorts). Returns one part per blob left, in
/// reading order.
fn join_pieces(
    labels: &mut blobs::Labels,
    expect: &dyn Fn(f64, f64) -> Option<f64>,
    max_gap: f64,
    pa: f64,
) -> Vec<Part> {
    let mut parts: Vec<Option<Part>> = labels
        .blobs
        .iter()
        .map(|b| {
            Some(Part {
                label: b.label,
                x0: b.x0,
                y0: b.y0,
                x1: b.x1,
                y1: b.y1,
            })
        })
        .collect();
    let n = parts.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(labels.blobs[i].pixels));
    for &i in &order {
        let Some(a) = parts[i] else { continue };
        let cx = 0.5 * (a.x0 + a.x1) as f64;
        let Some(e) = expect(cx, a.y1 as f64) else {
            continue;
        };
        let mut grown = a;
        // Indexed: parts[j] is cleared inside the loop.
        #[allow(clippy::needless_range_loop)]
        for j in 0..n {
            if j == i {
                continue;
            }
            let Some(b) = parts[j] else { continue };
            if labels.blobs[j].pixels > labels.blobs[i].pixels {
                continue;
            }
            let overlap = grown.x1.min(b.x1) as f64 - grown.x0.max(b.x0) as f64;
            let narrower = (grown.x1 - grown.x0).min(b.x1 - b.x0) as f64;
            if overlap < 0.5 * narrower {
                continue;
            }
            let gap = (b.y0 as f64 - grown.y1 as f64).max(grown.y0 as f64 - b.y1 as f64);
            if gap > (max_gap * e).max(1.0) {
                continue;
            }
            let (x0, y0) = (grown.x0.min(b.x0), grown.y0.min(b.y0));
            let (x1, y1) = (grown.x1.max(b.x1), grown.y1.max(b.y1));
            let eh = expect(0.5 * (x0 + x1) as f64, y1 as f64).unwrap_or(e);
            if (y1 - y0) as f64 > 1.2 * eh || (x1 - x0) as f64 * pa > 0.7 * eh {
                continue;
            }
            // Relabel b into a.
            for y in b.y0..b.y1 {
                for l in &mut labels.label[y * labels.width + b.x0..y * labels.width + b.x1] {
                    if *l == b.label {
                        *l = grown.label;
                    }
                }
            }
            grown = Part {
                label: grown.label,
                x0,
                y0,
                x1,
                y1,
            };
            parts[j] = None;
        }
        parts[i] = Some(grown);
    }
    let mut out: Vec<Part> = parts.into_iter().flatten().collect();
    out.sort_by_key(|p| (p.x0, p.y0));
    out
}

/// The strong pixels of a part on the full image: those of the input window `[xs.0, xs.1)` x
/// `[ys.0, ys.1)` whose working cell (clamped into the part's cells) carries the part's label
/// and that are not grass.
struct StrongColumns {
    /// Per window column: the topmost strong row (`usize::MAX` where none) ...
    top: Vec<usize>,
    /// ... and the number of strong pixels.
    count: Vec<usize>,
    /// Their bounding box, input pixels `(x0, y0, x1, y1)` (meaningless when `n` is 0) ...
    bbox: (usize, usize, usize, usize),
    /// ... and their number.
    n: usize,
}

fn strong_columns(
    img: &RgbImage,
    labels: &blobs::Labels,
    scale: usize,
    part: &Part,
    xs: (usize, usize),
    ys: (usize, usize),
    is_grass: &dyn Fn(usize, usize, [u8; 3]) -> bool,
) -> StrongColumns {
    let w = img.width() as usize;
    let lw = labels.width;
    let raw = img.as_raw();
    let width = xs.1.saturating_sub(xs.0);
    let (mut bx0, mut by0, mut bx1, mut by1, mut n) = (usize::MAX, usize::MAX, 0, 0, 0usize);
    let mut top = vec![usize::MAX; width];
    let mut count = vec![0usize; width];
    for y in ys.0..ys.1 {
        let cy = (y / scale).clamp(part.y0, part.y1 - 1);
        for x in xs.0..xs.1 {
            let cx = (x / scale).clamp(part.x0, part.x1 - 1);
            if labels.label[cy * lw + cx] != part.label {
                continue;
            }
            let i = 3 * (y * w + x);
            if is_grass(x, y, [raw[i], raw[i + 1], raw[i + 2]]) {
                continue;
            }
            bx0 = bx0.min(x);
            bx1 = bx1.max(x + 1);
            by0 = by0.min(y);
            by1 = by1.max(y + 1);
            n += 1;
            top[x - xs.0] = top[x - xs.0].min(y);
            count[x - xs.0] += 1;
        }
    }
    StrongColumns {
        top,
        count,
        bbox: (bx0, by0, bx1, by1),
        n,
    }
}

/// Input columns at which to cut `part` (expected height `e` input pixels at its feet)
/// between athletes standing side by side: the peaks of its top contour (the first strong
/// pixel of each input column, opened to peaks at least `head_cut_width_ratio` of `e` wide)
/// that stand `head_cut_rise_ratio` of `e` above the part's bottom are heads; two neighbouring
/// heads `head_cut_gap_ratio` of `e` apart with the contour dipping `head_cut_dip_ratio` of
/// `e` below both between them are two people, cut at the column with the fewest strong
/// pixels in the middle half between the heads. A single athlete has one head: shoulders and
/// arms do not stand above it, and a raised hand is narrower than a head. Sorted, possibly
/// empty.
#[allow(clippy::too_many_arguments)]
fn head_cuts(
    img: &RgbImage,
    labels: &blobs::Labels,
    scale: usize,
    part: &Part,
    e: f64,
    pa: f64,
    is_grass: &dyn Fn(usize, usize, [u8; 3]) -> bool,
    p: &DetectParams,
) -> Vec<usize> {
    let Some(min_width) = p.head_cut_min_width_ratio else {
        return Vec::new();
    };
    let (w, h) = (img.width() as usize, img.height() as usize);
    let x0 = part.x0 * scale;
    let x1 = (part.x1 * scale).min(w);
    let y0 = part.y0 * scale;
    let y1 = (part.y1 * scale).min(h);
    if x1 <= x0 || y1 <= y0 || ((x1 - x0) as f64) * pa < min_width * e {
        return Vec::new();
    }
    let n = x1 - x0;
    let StrongColumns {
        top,
        count,
        bbox: (_, _, _, bottom),
        ..
    } = strong_columns(img, labels, scale, part, (x0, x1), (y0, y1), is_grass);
    // Height of the contour above the bottom row, opened (erosion then dilation over k
    // columns): peaks narrower than a head are flattened.
    let rise: Vec<f64> = top
        .iter()
        .map(|&t| {
            if t == usize::MAX {
                0.0
            } else {
                (bottom - t) as f64
            }
        })
        .collect();
    let k = ((p.head_cut_width_ratio * e / pa).round() as usize).max(2);
    if n < 2 * k {
        return Vec::new();
    }
    let eroded: Vec<f64> = (0..=n - k)
        .map(|i| rise[i..i + k].iter().copied().fold(f64::INFINITY, f64::min))
        .collect();
    let opened: Vec<f64> = (0..n)
        .map(|i| {
            eroded[i.saturating_sub(k - 1)..=i.min(n - k)]
                .iter()
                .copied()
                .fold(0.0, f64::max)
        })
        .collect();
    // Plateau maxima, at their middle column.
    let mut peaks = Vec::new();
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && opened[j + 1] == opened[i] {
            j += 1;
        }
        let left_lower = i == 0 || opened[i - 1] < opened[i];
        let right_lower = j + 1 == n || opened[j + 1] < opened[i];
        if left_lower && right_lower && opened[i] >= p.head_cut_rise_ratio * e {
            peaks.push((i + j) / 2);
        }
        i = j + 1;
    }
    // Neighbouring peaks not separated by a deep enough dip, or too close: the lower goes.
    let dip_min = p.head_cut_dip_ratio * e;
    let gap_min = p.head_cut_gap_ratio * e / pa;
    loop {
        let weak = peaks.windows(2).position(|q| {
            let (a, b) = (q[0], q[1]);
            let dip = opened[a..=b].iter().copied().fold(f64::INFINITY, f64::min);
            ((b - a) as f64) < gap_min || opened[a].min(opened[b]) - dip < dip_min
        });
        let Some(k) = weak else { break };
        let lower = if opened[peaks[k]] < opened[peaks[k + 1]] {
            k
        } else {
            k + 1
        };
        peaks.remove(lower);
    }
    peaks
        .windows(2)
        .map(|q| {
            let (a, b) = (q[0], q[1]);
            let (lo, hi) = (a + (b - a) / 4, b - (b - a) / 4);
            let mid = (a + b) / 2;
            let c = (lo..=hi)
                .min_by_key(|&c| (count[c], c.abs_diff(mid)))
                .unwrap_or(mid);
            x0 + c
        })
        .collect()
}

/// A full-profile cut leaves at least this share of the expected height (about half a
/// person's width) on each side.
const VALLEY_MARGIN_RATIO: f64 = 0.2;
/// ... at a valley at most this share of the lower of the two peaks.
const VALLEY_MAX_DEPTH: f64 = 0.55;

/// Splits a blob part into single people (recursively, at most 4 levels).
#[allow(clippy::too_many_arguments)]
fn split(
    labels: &blobs::Labels,
    part: Part,
    expect: &dyn Fn(f64, f64) -> Option<f64>,
    p: &DetectParams,
    pa: f64,
    out: &mut Vec<Part>,
    dropped: &mut Vec<(Part, Rejection)>,
    depth: usize,
) {
    // Width in display units (times the pixel aspect), compared with the expected height.
    let (w, h) = ((part.x1 - part.x0) as f64 * pa, (part.y1 - part.y0) as f64);
    let cx = 0.5 * (part.x0 + part.x1) as f64;
    let Some(e) = expect(cx, part.y1 as f64) else {
        out.push(part);
        return;
    };
    if depth == 0 && w > p.max_blob_width_ratio * e {
        dropped.push((part, Rejection::WideBlob));
        return; // a board, a banner or a patch, not a row of people
    }
    if depth == 0 && w > p.board_min_width_ratio * e && is_board(labels, &part, e, p) {
        dropped.push((part, Rejection::Board));
        return; // straight top and bottom edges: a board or a carpet advert, not people
    }
    if depth >= 4 || part.x1 - part.x0 < 4 {
        out.push(part);
        return;
    }
    let mut cut = None;
    if w > p.split_width_ratio * e {
        let counts = labels.column_counts(part.label, part.x0, part.x1, part.y0, part.y1);
        let force = w > p.split_force_ratio * e && w <= p.max_force_width_ratio * e;
        cut = best_cut(
            &counts,
            VALLEY_MARGIN_RATIO * e / pa,
            VALLEY_MAX_DEPTH,
            force,
        );
        if cut.is_none() && w > p.max_force_width_ratio * e {
            dropped.push((part, Rejection::NoValley));
            return; // wide and flat, without the valleys people leave: a board or a banner
        }
    }
    if cut.is_none() && w > p.head_split_ratio * e {
        // Two people side by side overlap at the body and legs but rarely at the heads: a
        // valley between two heads in the band of the top rows.
        let band_y1 = (part.y0 + (p.head_band_ratio * e).ceil() as usize).min(part.y1);
        let counts = labels.column_counts(part.label, part.x0, part.x1, part.y0, band_y1);
        // A head fills the band's rows in some column on each side; an arm held out at
        // shoulder height is a thin horizontal piece.
        let full = p.head_fill * (band_y1 - part.y0) as f64;
        cut = best_cut(
            &counts,
            p.head_margin_ratio * e / pa,
            p.head_valley_depth,
            false,
        )
        .filter(|&c| {
            let peak = |s: &[u32]| s.iter().copied().max().unwrap_or(0) as f64;
            peak(&counts[..c]) >= full && peak(&counts[c..]) >= full
        });
    }
    // Both sides of a cut must look like a person: a head near the blob's top and most of a
    // person's height (a cut between the legs of a striding athlete leaves a leg alone).
    let cut = cut.filter(|&c| {
        [(part.x0, part.x0 + c), (part.x0 + c, part.x1)]
            .iter()
            .all(|&(a, b)| {
                labels
                    .tight(part.label, a, b, part.y0, part.y1)
                    .is_some_and(|(_, y0, _, y1, _)| {
                        (y0 - part.y0) as f64 <= p.cut_head_reach_ratio * e
                            && (y1 - y0) as f64 >= p.cut_min_height_ratio * e
                    })
            })
    });
    if cut.is_none() && w > p.max_force_width_ratio * e {
        dropped.push((part, Rejection::NoValley));
        return; // no cut both sides of which look like people: a board or a banner
    }
    if let Some(cut) = cut {
        for (a, b) in [(part.x0, part.x0 + cut), (part.x0 + cut, part.x1)] {
            if let Some((x0, y0, x1, y1, _)) = labels.tight(part.label, a, b, part.y0, part.y1) {
                split(
                    labels,
                    Part {
                        label: part.label,
                        x0,
                        y0,
                        x1,
                        y1,
                    },
                    expect,
                    p,
                    pa,
                    out,
                    dropped,
                    depth + 1,
                );
            }
        }
        return;
    }
    if h > p.split_height_ratio * e {
        // A near person (feet at the bottom) and a far one (head at the top).
        let near_top = part.y1 as f64 - e;
        let mut far_bottom = part.y0 as f64 + e;
        for _ in 0..3 {
            if let Some(ef) = expect(cx, far_bottom) {
                far_bottom = part.y0 as f64 + ef;
            }
        }
        let near_top = (near_top.max(part.y0 as f64) as usize).min(part.y1 - 1);
        let far_bottom = (far_bottom.ceil() as usize).clamp(part.y0 + 1, part.y1);
        let near = labels.tight(part.label, part.x0, part.x1, near_top, part.y1);
        let far = labels.tight(part.label, part.x0, part.x1, part.y0, far_bottom);
        for (x0, y0, x1, y1, _) in near.into_iter().chain(far) {
            out.push(Part {
                label: part.label,
                x0,
                y0,
                x1,
                y1,
            });
        }
        return;
    }
    out.push(part);
}

/// A wide blob whose top and bottom edges are both straight lines (an advertising board, or a
/// carpet advert lying on the grass beside a goal, which the broadcast camera sees upright):
/// at least `board_straight_share` of its columns have their first and their last foreground
/// pixel within `board_edge_tol_ratio` of the expected height of a least-squares line through
/// them. People side by side leave heads, shoulders and gaps on the top edge.
fn is_board(labels: &blobs::Labels, part: &Part, e: f64, p: &DetectParams) -> bool {
    let n = part.x1 - part.x0;
    let mut tops = Vec::with_capacity(n);
    let mut bottoms = Vec::with_capacity(n);
    for x in part.x0..part.x1 {
        let on = |y: &usize| labels.label[y * labels.width + x] == part.label;
        let Some(t) = (part.y0..part.y1).find(on) else {
            continue;
        };
        let b = (part.y0..part.y1).rev().find(on).unwrap_or(t);
        tops.push((x as f64, t as f64));
        bottoms.push((x as f64, b as f64));
    }
    let tol = (p.board_edge_tol_ratio * e).max(1.0);
    let need = p.board_straight_share * n as f64;
    let straight = |pts: &[(f64, f64)]| -> bool {
        let m = pts.len() as f64;
        if m < 3.0 {
            return false;
        }
        let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, q| (a.0 + q.0, a.1 + q.1));
        let (mx, my) = (sx / m, sy / m);
        let (mut sxx, mut sxy) = (0.0, 0.0);
        for q in pts {
            sxx += (q.0 - mx) * (q.0 - mx);
            sxy += (q.0 - mx) * (q.1 - my);
        }
        let k = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        let within = pts
            .iter()
            .filter(|q| (q.1 - (my + k * (q.0 - mx))).abs() <= tol)
            .count();
        within as f64 >= need
    };
    straight(&tops) && straight(&bottoms)
}

/// Column at which to cut a merged blob: the deepest valley of the smoothed column profile
/// with at least `margin_px` columns on each side, if its depth (its count over the lower of
/// the highest counts on either side) is below `max_depth`; `force` takes the lowest column of
/// the middle when no valley is deep enough.
fn best_cut(counts: &[u32], margin_px: f64, max_depth: f64, force: bool) -> Option<usize> {
    let n = counts.len();
    let margin = (margin_px.round() as usize).max(2);
    if n < 2 * margin + 1 {
        return None;
    }
    let sm: Vec<f64> = (0..n)
        .map(|i| {
            let a = i.saturating_sub(1);
            let b = (i + 2).min(n);
            counts[a..b].iter().map(|&c| c as f64).sum::<f64>() / (b - a) as f64
        })
        .collect();
    let mut prefix_max = vec![0f64; n];
    let mut suffix_max = vec![0f64; n];
    for i in 0..n {
        prefix_max[i] = if i == 0 {
            sm[0]
        } else {
            prefix_max[i - 1].max(sm[i])
        };
    }
    for i in (0..n).rev() {
        suffix_max[i] = if i + 1 == n {
            sm[i]
        } else {
            suffix_max[i + 1].max(sm[i])
        };
    }
    let mut best: Option<(f64, usize)> = None;
    for c in margin..n - margin {
        let side = prefix_max[c].min(suffix_max[c]);
        if side <= 0.0 {
            continue;
        }
        let depth = sm[c] / side;
        if best.is_none_or(|(d, _)| depth < d) {
            best = Some((depth, c));
        }
    }
    match best {
        Some((d, c)) if d < max_depth || force => Some(c),
        _ => None,
    }
}

/// Non-maximum suppression by score.
fn nms(dets: &mut Vec<AthleteDetection>, iou: f64) {
    dets.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut kept: Vec<AthleteDetection> = Vec::with_capacity(dets.len());
    for d in dets.drain(..) {
        if kept.iter().all(|k| k.image_box.iou(&d.image_box) <= iou) {
            kept.push(d);
        }
    }
    kept.sort_by(|a, b| {
        a.image_box
            .x_px
            .total_cmp(&b.image_box.x_px)
            .then(a.image_box.y_px.total_cmp(&b.image_box.y_px))
    });
    *dets = kept;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A detection box with no pitch position or appearance.
    fn det(x: f64, y: f64, w: f64, h: f64, score: f64) -> AthleteDetection {
        AthleteDetection {
            image_box: ImageBox::new(x, y, w, h),
            score,
            pitch: None,
            appearance: None,
            expected_height_px: None,
        }
    }

    /// A `width` x 300 frame of grass with a figure of each height of `heights` in a row along
    /// the top (kits of four colours in turn), each boxed as a confident detection (a HOG
    /// anchor).
    fn anchored_frame(width: u32, heights: &[u32]) -> (RgbImage, Vec<AthleteDetection>) {
        use image::Rgb;
        let mut img = RgbImage::from_pixel(width, 300, Rgb([40, 120, 40]));
        let kits = [[240, 240, 240], [20, 20, 90], [250, 220, 20], [200, 30, 30]];
        let mut dets = Vec::new();
        for (i, h) in heights.iter().enumerate() {
            let x = 20 + 100 * i as u32;
            super::hog::tests::figure(&mut img, x, 30, *h, Rgb(kits[i % 4]));
            dets.push(det(x as f64, 30.0, (4 * (h / 10)) as f64, *h as f64, 0.95));
        }
        (img, dets)
    }

    /// The HOG check keeps figures like the frame's confident ones, drops a piece of line and
    /// a board even when they scored well, never tests a box at the image border, and does
    /// nothing without enough anchors or when turned off.
    #[test]
    fn hog_check_drops_lines_and_boards_and_keeps_figures() {
        use image::Rgb;
        let grass = GrassModel::new(100.0, 12.0, 0.3, 0.2, 0.9);
        let (mut img, mut dets) = anchored_frame(900, &[50, 60, 70, 80, 90]);
        // A weaker figure, a bar (a piece of line) and a board.
        super::hog::tests::figure(&mut img, 600, 150, 70, Rgb([230, 230, 255]));
        dets.push(det(600.0, 150.0, 28.0, 70.0, 0.5));
        for y in 150..225 {
            for x in 700..704 {
                img.put_pixel(x, y, Rgb([240, 240, 240]));
            }
        }
        dets.push(det(700.0, 150.0, 4.0, 75.0, 0.6));
        for y in 200..250 {
            for x in 760..840 {
                img.put_pixel(x, y, Rgb([200, 30, 150]));
            }
        }
        dets.push(det(760.0, 200.0, 80.0, 50.0, 0.6));
        // The same bar at the right border.
        for y in 150..225 {
            for x in 896..900 {
                img.put_pixel(x, y, Rgb([240, 240, 240]));
            }
        }
        dets.push(det(896.0, 150.0, 4.0, 75.0, 0.6));
        let d = ClipDetector::new(grass.clone(), DetectParams::default());
        let mut kept = dets.clone();
        let (dropped, _) = d.hog_check(&img, 1.0, &mut kept);
        let xs: Vec<f64> = kept.iter().map(|k| k.image_box.x_px).collect();
        assert_eq!(xs, vec![20.0, 120.0, 220.0, 320.0, 420.0, 600.0, 896.0]);
        assert_eq!(dropped.len(), 2);
        assert!(dropped
            .iter()
            .all(|(_, r)| matches!(r, Rejection::Hog(z) if *z < -10.0)));
        // Off, or with too few anchors: nothing changes.
        let off = ClipDetector::new(
            grass.clone(),
            DetectParams {
                hog_min_z: None,
                ..DetectParams::default()
            },
        );
        let mut all = dets.clone();
        assert!(off.hog_check(&img, 1.0, &mut all).0.is_empty());
        assert_eq!(all.len(), dets.len());
        let few = ClipDetector::new(
            grass,
            DetectParams {
                hog_min_anchors: 6,
                ..DetectParams::default()
            },
        );
        let mut all = dets.clone();
        assert!(few.hog_check(&img, 1.0, &mut all).0.is_empty());
        assert_eq!(all.len(), dets.len());
    }

    /// Two figures side by side in one box are split into two boxes at its ends; one figure
    /// reaching wide (a long arm out to one side) and a figure of ordinary width stay whole.
    #[test]
    fn pairs_are_split_and_single_athletes_are_not() {
        use image::Rgb;
        let grass = GrassModel::new(100.0, 12.0, 0.3, 0.2, 0.9);
        let (mut img, mut dets) = anchored_frame(1000, &[60, 70, 80, 70, 60]);
        // A pair: two 80 px figures (32 px wide) 24 px apart, boxed as one 56 px wide.
        super::hog::tests::figure(&mut img, 560, 150, 80, Rgb([240, 240, 240]));
        super::hog::tests::figure(&mut img, 584, 150, 80, Rgb([200, 30, 30]));
        dets.push(det(560.0, 150.0, 56.0, 80.0, 0.7));
        // One figure with an arm held out to the right: as wide as the pair.
        super::hog::tests::figure(&mut img, 700, 150, 80, Rgb([250, 220, 20]));
        for y in 172..178 {
            for x in 732..752 {
                img.put_pixel(x, y, Rgb([250, 220, 20]));
            }
        }
        dets.push(det(700.0, 150.0, 52.0, 80.0, 0.7));
        // An ordinary figure.
        super::hog::tests::figure(&mut img, 850, 150, 80, Rgb([20, 20, 90]));
        dets.push(det(850.0, 150.0, 32.0, 80.0, 0.7));
        let d = ClipDetector::new(grass.clone(), DetectParams::default());
        // The template of the five anchors (the arm's box is far from it: the shape check would
        // drop it; the pair step is tested on every box here).
        let (_, shape) = d.hog_check(&img, 1.0, &mut dets.clone());
        let (template, aspect) = shape.expect("five anchors");
        assert!((aspect - 0.4).abs() < 0.01, "{aspect}");
        let is_grass = |_: usize, _: usize, px: [u8; 3]| px == [40, 120, 40];
        let mut out = dets.clone();
        d.split_pairs(&img, 1.0, None, &template, aspect, &is_grass, &mut out);
        let mut boxes: Vec<(f64, f64)> = out
            .iter()
            .filter(|a| a.image_box.y_px > 100.0)
            .map(|a| (a.image_box.x_px, a.image_box.w_px))
            .collect();
        boxes.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(
            boxes,
            vec![(560.0, 32.0), (584.0, 32.0), (700.0, 52.0), (850.0, 32.0)]
        );
        assert_eq!(out.len(), dets.len() + 1);
        // Each half gets its own appearance; off, nothing changes.
        assert!(out
            .iter()
            .filter(|a| (560.0..600.0).contains(&a.image_box.x_px))
            .all(|a| a.appearance.is_some()));
        let off = ClipDetector::new(
            grass,
            DetectParams {
                hog_pair_aspect: None,
                ..DetectParams::default()
            },
        );
        let mut same = dets.clone();
        off.split_pairs(&img, 1.0, None, &template, aspect, &is_grass, &mut same);
        assert_eq!(same, dets);
    }

    /// Odd sizes (smaller than a cell, not a multiple of the downscale, very thin) give a
    /// result, not a panic; a dark upright figure on grass is found.
    #[test]
    fn odd_image_sizes_do_not_panic_and_a_figure_is_found() {
        let grass = GrassModel::new(100.0, 12.0, 0.3, 0.2, 0.9);
        let det = ClipDetector::new(grass, DetectParams::default());
        let green = image::Rgb([60, 140, 50]);
        for (w, h) in [(1, 1), (7, 7), (961, 541), (5000, 9), (9, 3000)] {
            let img = RgbImage::from_pixel(w, h, green);
            let _ = det.detect(&img, None);
        }
        let mut img = RgbImage::from_pixel(961, 541, green);
        for (cx, top) in [(200u32, 200u32), (500, 260), (800, 300)] {
            for y in top..top + 60 {
                for x in cx - 8..cx + 8 {
                    img.put_pixel(x, y, image::Rgb([20, 20, 90]));
                }
            }
        }
        let found = det.detect(&img, None);
        assert_eq!(found.len(), 3, "{found:?}");
        for d in &found {
            assert!((d.image_box.h_px - 60.0).abs() <= 3.0, "{d:?}");
        }
    }

    /// The label margin: a figure's box reaches 0.03 of its height above its head and 0.01 of
    /// it beside it, its feet stay; without the margin the box sits on the figure's pixels.
    #[test]
    fn boxes_carry_the_label_margin_and_keep_the_feet() {
        let grass = GrassModel::new(100.0, 12.0, 0.3, 0.2, 0.9);
        let mut img = RgbImage::from_pixel(961, 541, image::Rgb([60, 140, 50]));
        // 100 px tall, 24 wide: rows 200..300, columns 488..512.
        for y in 200..300 {
            for x in 488..512 {
                img.put_pixel(x, y, image::Rgb([20, 20, 90]));
            }
        }
        let boxes = |m: LabelMargin| {
            let det = ClipDetector::new(
                grass.clone(),
                DetectParams {
                    label_margin: m,
                    ..DetectParams::default()
                },
            );
            let found = det.detect(&img, None);
            assert_eq!(found.len(), 1, "{found:?}");
            found[0].image_box
        };
        let tight = boxes(LabelMargin {
            top_ratio: 0.0,
            side_ratio: 0.0,
        });
        assert!((tight.y_px - 200.0).abs() <= 2.0, "{tight:?}");
        assert!((tight.x_px - 488.0).abs() <= 2.0, "{tight:?}");
        let m = LabelMargin::default();
        let b = boxes(m);
        let h = tight.h_px;
        assert!(
            (b.y_px - (tight.y_px - m.top_ratio * h)).abs() < 1e-6,
            "{b:?} {tight:?}"
        );
        assert!(
            (b.x_px - (tight.x_px - m.side_ratio * h)).abs() < 1e-6,
            "{b:?} {tight:?}"
        );
        assert!((b.w_px - (tight.w_px + 2.0 * m.side_ratio * h)).abs() < 1e-6);
        assert!((b.y_px + b.h_px - (tight.y_px + tight.h_px)).abs() < 1e-6);
        assert!(b.y_px < 200.0 - 1.0 && b.x_px < 488.0);
    }

    /// The pair split's kit test: the two ends of a box over an attacker and his marker
    /// differ in kit colour, over two team mates they do not; grass alone has no kit.
    #[test]
    fn the_ends_of_a_pair_differ_in_kit_only_across_teams() {
        use image::Rgb;
        let mut img = RgbImage::from_pixel(400, 200, Rgb([40, 120, 40]));
        super::hog::tests::figure(&mut img, 100, 50, 80, Rgb([240, 240, 240]));
        super::hog::tests::figure(&mut img, 140, 50, 80, Rgb([200, 30, 30]));
        super::hog::tests::figure(&mut img, 180, 50, 80, Rgb([200, 30, 30]));
        let is_grass = |_: usize, _: usize, px: [u8; 3]| px == [40, 120, 40];
        let kit = |x: f64| box_histogram(&img, &ImageBox::new(x, 50.0, 32.0, 80.0), &is_grass);
        let limit = DetectParams::default()
            .hog_pair_kit_distance
            .expect("on by default");
        let differ = |a: f64, b: f64| kits_differ(kit(a).as_deref(), kit(b).as_deref(), limit);
        assert!(differ(100.0, 140.0));
        assert!(!differ(140.0, 180.0));
        assert!(!differ(140.0, 300.0));
    }

    /// A cast shadow beside the feet (the grass darkened, its hue kept) is left out of the
    /// box; a dark object there (boots, black socks) is taken in as before. With no bottom
    /// band (`shadow_band_ratio` 0) the shadow widens the box.
    #[test]
    fn boxes_leave_out_a_cast_shadow_beside_the_feet() {
        let grass = GrassModel::new(100.0, 12.0, 0.3, 0.2, 0.9);
        let frame = |patch: [u8; 3]| {
            let mut img = RgbImage::from_pixel(961, 541, image::Rgb([60, 140, 50]));
            // The figure: rows 200..300, columns 488..512; the patch right of it, 30 px wide,
            // over the bottom 11 rows.
            for y in 200..300 {
                for x in 488..512 {
                    img.put_pixel(x, y, image::Rgb([20, 20, 90]));
                }
            }
            for y in 289..300 {
                for x in 512..542 {
                    img.put_pixel(x, y, image::Rgb(patch));
                }
            }
            img
        };
        let right_edge = |img: &RgbImage, p: DetectParams| {
            let det = ClipDetector::new(grass.clone(), p);
            let found = det.detect(img, None);
            assert_eq!(found.len(), 1, "{found:?}");
            let b = found[0].image_box;
            b.x_px + b.w_px
        };
        let tight = DetectParams {
            label_margin: LabelMargin {
                top_ratio: 0.0,
                side_ratio: 0.0,
            },
            ..DetectParams::default()
        };
        let shadow = frame([36, 84, 30]);
        let r = right_edge(&shadow, tight.clone());
        assert!(r <= 514.0, "the shadow is in the box: right edge {r}");
        let r = right_edge(
            &shadow,
            DetectParams {
                shadow_band_ratio: 0.0,
                ..tight.clone()
            },
        );
        assert!(
            r >= 530.0,
            "without the band the shadow widens the box: {r}"
        );
        let boots = frame([15, 15, 15]);
        let r = right_edge(&boots, tight);
        assert!(r >= 530.0, "a dark object beside the feet is left out: {r}");
    }

    /// A goalkeeper on his line: legs against the grass, body against the boards above the
    /// field's far edge. His box reaches his head with the growth above the field; without it
    /// the box stops at the edge (here too short to be kept at all).
    #[test]
    fn boxes_grow_above_the_far_edge_of_the_field() {
        let grass = GrassModel::new(100.0, 12.0, 0.3, 0.2, 0.9);
        let cam = Camera::with_angles(0.0, 80.0, 0.0, 2800.0, [480.0, 270.0], [0.0, 50.0, -14.0]);
        let p = DetectParams::default();
        let prior = HeightPrior::from_camera(&cam, 961, 541, p.person_height_m);
        let (fx, fy) = (480.0, 400.0);
        let e = prior.height_px(fx, fy).expect("expected height");
        assert!((60.0..200.0).contains(&e), "expected height {e}");
        let edge = (fy - 0.6 * e).round() as u32;
        let mut img = RgbImage::from_pixel(961, 541, image::Rgb([60, 140, 50]));
        for y in 0..edge {
            for x in 0..961 {
                // Boards: a dark band with a pale stripe, running on sideways.
                let c = if (edge - y) % 40 < 12 {
                    [200, 200, 210]
                } else {
                    [25, 25, 35]
                };
                img.put_pixel(x, y, image::Rgb(c));
            }
        }
        let half = (0.13 * e).round() as u32;
        let top = (fy - e).round() as u32;
        for y in top..fy as u32 {
            for x in fx as u32 - half..fx as u32 + half {
                img.put_pixel(x, y, image::Rgb([230, 60, 200]));
            }
        }
        let tops = |af: Option<AboveFieldParams>| {
            let det = ClipDetector::new(
                grass.clone(),
                DetectParams {
                    above_field: af,
                    label_margin: LabelMargin {
                        top_ratio: 0.0,
                        side_ratio: 0.0,
                    },
                    ..DetectParams::default()
                },
            );
            let found = det.detect(&img, Some(&cam));
            let near: Vec<_> = found
                .iter()
                .filter(|d| (d.image_box.bottom_middle().x_px - fx).abs() < 0.3 * e)
                .collect();
            assert!(near.len() <= 1, "{found:?}");
            near.first().map(|d| d.image_box.y_px)
        };
        let grown = tops(Some(AboveFieldParams::default())).expect("the goalkeeper is found");
        assert!(
            grown <= top as f64 + 0.1 * e,
            "box top {grown}, head at {top}, edge at {edge}"
        );
        // Without the growth the box ends at the edge, too short to score as a person.
        if let Some(stopped) = tops(None) {
            assert!(
                stopped >= edge as f64 - 0.1 * e,
                "box top {stopped} without the growth, edge at {edge}"
            );
        }
    }

    /// A foreground mask of `w` x `h` with the given filled rectangles [x0, x1) x [y0, y1).
    fn mask(w: usize, h: usize, rects: &[(usize, usize, usize, usize)]) -> blobs::Labels {
        let mut fg = vec![0u8; w * h];
        for &(x0, y0, x1, y1) in rects {
            for y in y0..y1 {
                fg[y * w + x0..y * w + x1].fill(1);
            }
        }
        blobs::components(&fg, w, h, 1)
    }

    fn whole(l: &blobs::Labels) -> Part {
        let b = l.blobs[0];
        Part {
            label: b.label,
            x0: b.x0,
            y0: b.y0,
            x1: b.x1,
            y1: b.y1,
        }
    }

    /// `split` of a whole mask at depth 0, the dropped parts left out.
    fn split_whole(
        labels: &blobs::Labels,
        expect: &dyn Fn(f64, f64) -> Option<f64>,
        p: &DetectParams,
        pa: f64,
    ) -> Vec<Part> {
        let mut out = Vec::new();
        split(
            labels,
            whole(labels),
            expect,
            p,
            pa,
            &mut out,
            &mut Vec::new(),
            0,
        );
        out
    }

    /// `head_cuts` on figures drawn as rectangles at input resolution (scale 1): red on green.
    fn cuts_of(w: usize, h: usize, rects: &[(usize, usize, usize, usize)], e: f64) -> Vec<usize> {
        let labels = mask(w, h, rects);
        let mut img = RgbImage::from_pixel(w as u32, h as u32, image::Rgb([40, 140, 40]));
        for (i, &l) in labels.label.iter().enumerate() {
            if l != 0 {
                img.put_pixel((i % w) as u32, (i / w) as u32, image::Rgb([200, 30, 30]));
            }
        }
        let is_grass = |_: usize, _: usize, px: [u8; 3]| px[1] > px[0];
        head_cuts(
            &img,
            &labels,
            1,
            &whole(&labels),
            e,
            1.0,
            &is_grass,
            &DetectParams::default(),
        )
    }

    /// A person 60 px tall: an 8 px head over an 18 px wide body, `x` its left edge.
    fn person(x: usize) -> [(usize, usize, usize, usize); 2] {
        [(x + 5, 12, x + 13, 20), (x, 20, x + 18, 72)]
    }

    #[test]
    fn heads_cut_people_side_by_side_and_not_one_person() {
        // Two people shoulder to shoulder: one cut between the heads, in the middle.
        let two: Vec<_> = person(10).into_iter().chain(person(28)).collect();
        let cuts = cuts_of(80, 80, &two, 60.0);
        assert!(cuts.len() == 1 && cuts[0].abs_diff(28) <= 1, "{cuts:?}");
        // Four in a row: three cuts, one between each pair of heads.
        let four: Vec<_> = (0..4).flat_map(|i| person(4 + 18 * i)).collect();
        let cuts = cuts_of(90, 80, &four, 60.0);
        assert_eq!(cuts.len(), 3, "{cuts:?}");
        for (c, want) in cuts.iter().zip([22, 40, 58]) {
            assert!(c.abs_diff(want) <= 4, "{cuts:?}");
        }
        // One person with a hand raised above the head (3 px, narrower than a head), or
        // with both arms held out at the shoulders: no cut.
        let mut raised = person(20).to_vec();
        raised.push((36, 0, 39, 20));
        assert!(cuts_of(80, 80, &raised, 60.0).is_empty());
        let mut arms = person(20).to_vec();
        arms.push((4, 22, 54, 26));
        assert!(cuts_of(80, 80, &arms, 60.0).is_empty());
        // A board: a flat top edge, no heads.
        assert!(cuts_of(120, 80, &[(5, 20, 110, 60)], 60.0).is_empty());
    }

    /// A slanted solid band (a carpet advert seen from the side) is a board; two people side
    /// by side (heads above shoulders) and one person are not.
    #[test]
    fn straight_edged_blobs_are_boards_and_people_are_not() {
        let p = DetectParams::default();
        let e = 40.0;
        let mut fg = vec![0u8; 120 * 80];
        for x in 10..90 {
            let top = 20 + x / 8;
            for y in top..top + 30 {
                fg[y * 120 + x] = 1;
            }
        }
        let carpet = blobs::components(&fg, 120, 80, 1);
        assert!(is_board(&carpet, &whole(&carpet), e, &p));
        // Two people: bodies 10 wide touching, heads 6 wide on top.
        let pair = mask(
            60,
            60,
            &[(10, 14, 30, 54), (14, 6, 20, 14), (22, 8, 28, 14)],
        );
        assert!(!is_board(&pair, &whole(&pair), e, &p));
    }

    /// Two people side by side, too narrow together for the full-profile split, touching at
    /// the hips, are cut between their heads; one person with an arm held out at shoulder
    /// height is not cut.
    #[test]
    fn a_pair_is_cut_between_the_heads_and_a_stride_is_not() {
        let p = DetectParams::default();
        let expect = |_: f64, _: f64| Some(40.0);
        // Two people 8 wide, 46 tall, 4 apart, touching at rows 30..40.
        let pair = mask(
            50,
            60,
            &[(10, 2, 18, 48), (22, 2, 30, 48), (18, 30, 22, 40)],
        );
        let out = split_whole(&pair, &expect, &p, 1.0);
        assert_eq!(out.len(), 2, "{out:?}");
        assert!(out.iter().all(|q| q.x1 - q.x0 <= 12), "{out:?}");
        // One person 8 wide with a head and an arm held out to one side at shoulder height.
        let one = mask(50, 60, &[(15, 8, 23, 48), (16, 2, 22, 8), (23, 9, 33, 11)]);
        let out = split_whole(&one, &expect, &p, 1.0);
        assert_eq!(out.len(), 1, "{out:?}");
    }

    /// The same pair stored squashed to half its width (a 16:9 frame kept at a square size)
    /// is cut like the display one when the pixel aspect is given, and taken for one narrow
    /// person when the squashed pixels are read as square.
    #[test]
    fn a_squashed_pair_is_cut_with_its_pixel_aspect() {
        let p = DetectParams::default();
        let expect = |_: f64, _: f64| Some(40.0);
        let pair = mask(25, 60, &[(5, 2, 9, 48), (11, 2, 15, 48), (9, 30, 11, 40)]);
        let out = split_whole(&pair, &expect, &p, 2.0);
        assert_eq!(out.len(), 2, "{out:?}");
        let out = split_whole(&pair, &expect, &p, 1.0);
        assert_eq!(out.len(), 1, "{out:?}");
    }

    /// Feet beyond the touch or the goal line by more than `other_beyond_m` are "beyond the
    /// lines"; inside, on the line or without a pitch position they are not.
    #[test]
    fn beyond_the_lines_is_measured_from_the_nearest_line() {
        let p = DetectParams::default();
        let at = |pitch: Option<(f64, f64)>| AthleteDetection {
            image_box: ImageBox::new(0.0, 0.0, 10.0, 40.0),
            score: 1.0,
            pitch: pitch.map(|(x, y)| PitchPoint::new(x, y)),
            appearance: None,
            expected_height_px: None,
        };
        let b = at(Some((10.0, -35.5))).beyond_lines_m().unwrap();
        assert!((b - 1.5).abs() < 1e-9, "{b}");
        assert!(at(Some((10.0, -35.5))).is_beyond_lines(&p));
        assert!(at(Some((-54.0, 3.0))).is_beyond_lines(&p));
        assert!(!at(Some((-53.0, 3.0))).is_beyond_lines(&p), "0.5 m beyond");
        assert!(!at(Some((0.0, 34.0))).is_beyond_lines(&p));
        assert!(at(Some((0.0, 0.0))).beyond_lines_m().unwrap() < 0.0);
        assert!(!at(None).is_beyond_lines(&p));
    }

    #[test]
    fn cut_falls_in_the_valley_between_two_people() {
        let mut c = vec![0u32; 30];
        for (i, v) in c.iter_mut().enumerate() {
            *v = if (4..12).contains(&i) || (17..26).contains(&i) {
                20
            } else {
                1
            };
        }
        let cut = best_cut(&c, 4.8, 0.55, false).unwrap();
        assert!((12..=16).contains(&cut), "{cut}");
        // A flat profile has no valley unless forced.
        let flat = vec![10u32; 30];
        assert_eq!(best_cut(&flat, 4.8, 0.55, false), None);
        assert!(best_cut(&flat, 4.8, 0.55, true).is_some());
    }
}
