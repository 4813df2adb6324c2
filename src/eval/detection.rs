//! Per-image detection scores: precision, recall and F1 at an IoU threshold, the mean IoU of the
//! matches, and the pitch-position error of matches whose both sides carry a pitch position.
//!
//! Matching, per image: a one-to-one assignment of predicted to ground-truth boxes that first
//! maximises the number of pairs with IoU >= threshold, then (among those) their total IoU. It is
//! [`max_weight_assignment`] on the score `K + IoU` for pairs at or above the threshold and 0
//! otherwise, with `K = min(#gt, #pred) + 1`, so that one more match always outweighs any IoU
//! gain (a plain IoU sum can prefer one excellent match over two fair ones). Counts are summed
//! over images (micro-averaging, as in the PASCAL VOC / COCO tradition at a fixed threshold):
//! precision = TP / (TP + FP), recall = TP / (TP + FN), F1 = TP / (TP + (FP + FN) / 2), each
//! 0 when its denominator is 0 (TrackEval's `max(1, ...)` convention). Boxes are compared with
//! [`ImageBox::iou`] (TrackEval's IoU arithmetic).

use super::assignment::max_weight_assignment;
use super::calibration::quantile;
use crate::geom::{ImageBox, PitchPoint};
use crate::state::Role;

/// TrackEval's and PASCAL VOC's usual IoU threshold.
pub const DEFAULT_IOU_THRESHOLD: f64 = 0.5;

/// One box, predicted or ground truth, with its optional pitch position (metres, the
/// bottom-middle of the box on the pitch, SoccerNet convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectionBox {
    pub image_box: ImageBox,
    pub pitch: Option<PitchPoint>,
}

impl DetectionBox {
    pub fn new(image_box: ImageBox, pitch: Option<PitchPoint>) -> Self {
        DetectionBox { image_box, pitch }
    }
}

/// A matched pair of one image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectionMatch {
    pub gt_index: usize,
    pub pred_index: usize,
    pub iou: f64,
    /// Distance in metres between the two pitch positions, when both sides have one.
    pub pitch_error_m: Option<f64>,
}

/// The matches of one image: at most one per box, each with IoU >= `iou_threshold`, as many as
/// possible, then the largest IoU sum; sorted by ground-truth index.
pub fn match_image(
    gt: &[DetectionBox],
    pred: &[DetectionBox],
    iou_threshold: f64,
) -> Vec<DetectionMatch> {
    let (rows, cols) = (gt.len(), pred.len());
    if rows == 0 || cols == 0 {
        return Vec::new();
    }
    let bonus = rows.min(cols) as f64 + 1.0;
    let mut iou = Vec::with_capacity(rows * cols);
    for g in gt {
        for p in pred {
            iou.push(g.image_box.iou(&p.image_box));
        }
    }
    let score: Vec<f64> = iou
        .iter()
        .map(|&v| if v >= iou_threshold { bonus + v } else { 0.0 })
        .collect();
    max_weight_assignment(&score, rows, cols)
        .into_iter()
        .filter(|&(i, j)| iou[i * cols + j] >= iou_threshold)
        .map(|(i, j)| DetectionMatch {
            gt_index: i,
            pred_index: j,
            iou: iou[i * cols + j],
            pitch_error_m: match (gt[i].pitch, pred[j].pitch) {
                (Some(a), Some(b)) => Some(a.distance_m(&b)),
                _ => None,
            },
        })
        .collect()
}

/// Counts summed over images.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DetectionCounts {
    pub images: u64,
    pub gt_boxes: u64,
    pub pred_boxes: u64,
    pub tp: u64,
    pub fp: u64,
    pub fn_: u64,
    /// Sum of the IoU of the matches.
    pub iou_sum: f64,
    /// Pitch errors (metres) of the matches with a pitch position on both sides, in match order.
    pub pitch_errors_m: Vec<f64>,
}

impl DetectionCounts {
    /// The counts of one image (`images` = 1).
    pub fn of_image(gt: &[DetectionBox], pred: &[DetectionBox], iou_threshold: f64) -> Self {
        Self::from_matches(gt.len(), pred.len(), &match_image(gt, pred, iou_threshold))
    }

    /// The counts of one image from its matches.
    pub fn from_matches(gt_boxes: usize, pred_boxes: usize, matches: &[DetectionMatch]) -> Self {
        let tp = matches.len() as u64;
        DetectionCounts {
            images: 1,
            gt_boxes: gt_boxes as u64,
            pred_boxes: pred_boxes as u64,
            tp,
            fp: pred_boxes as u64 - tp,
            fn_: gt_boxes as u64 - tp,
            iou_sum: matches.iter().map(|m| m.iou).sum(),
            pitch_errors_m: matches.iter().filter_map(|m| m.pitch_error_m).collect(),
        }
    }

    /// Adds `other` into `self`.
    pub fn merge(&mut self, other: &DetectionCounts) {
        self.images += other.images;
        self.gt_boxes += other.gt_boxes;
        self.pred_boxes += other.pred_boxes;
        self.tp += other.tp;
        self.fp += other.fp;
        self.fn_ += other.fn_;
        self.iou_sum += other.iou_sum;
        self.pitch_errors_m.extend_from_slice(&other.pitch_errors_m);
    }

    /// The scores of these counts.
    pub fn scores(&self) -> DetectionScores {
        let (tp, fp, fn_) = (self.tp as f64, self.fp as f64, self.fn_ as f64);
        let errors = &self.pitch_errors_m;
        DetectionScores {
            precision: tp / (tp + fp).max(1.0),
            recall: tp / (tp + fn_).max(1.0),
            f1: tp / (tp + 0.5 * (fp + fn_)).max(1.0),
            mean_iou: (self.tp > 0).then(|| self.iou_sum / tp),
            pitch_pairs: errors.len() as u64,
            pitch_error_median_m: quantile(errors, 0.5),
            pitch_error_p95_m: quantile(errors, 0.95),
        }
    }
}

/// Roles of matched boxes: a confusion table of the ground-truth role against the predicted
/// one (`None`: the prediction names no role), summed over images. Role accuracy is the share
/// of matched boxes whose predicted role is the true one (a box without a role is wrong); the
/// recall of a role is that share among the matched boxes of that true role.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RoleCounts {
    /// (true role, predicted role) -> matched boxes.
    pub confusion: std::collections::BTreeMap<(Role, Option<Role>), u64>,
}

impl RoleCounts {
    /// The role table of one image's matches (`gt_roles[m.gt_index]`, `pred_roles[m.pred_index]`;
    /// a ground-truth box without a role is not counted).
    pub fn of_matches(
        matches: &[DetectionMatch],
        gt_roles: &[Option<Role>],
        pred_roles: &[Option<Role>],
    ) -> Self {
        let mut c = RoleCounts::default();
        for m in matches {
            if let Some(Some(g)) = gt_roles.get(m.gt_index) {
                let p = pred_roles.get(m.pred_index).copied().flatten();
                *c.confusion.entry((*g, p)).or_default() += 1;
            }
        }
        c
    }

    pub fn merge(&mut self, other: &RoleCounts) {
        for (k, v) in &other.confusion {
            *self.confusion.entry(*k).or_default() += v;
        }
    }

    /// Matched boxes with a true role.
    pub fn matched(&self) -> u64 {
        self.confusion.values().sum()
    }

    /// Matched boxes whose predicted role is the true one.
    pub fn correct(&self) -> u64 {
        self.confusion
            .iter()
            .filter(|((g, p), _)| Some(*g) == *p)
            .map(|(_, v)| v)
            .sum()
    }

    /// `correct / matched`; None without matched boxes.
    pub fn accuracy(&self) -> Option<f64> {
        let n = self.matched();
        (n > 0).then(|| self.correct() as f64 / n as f64)
    }

    /// (found, matched boxes of true role `r`).
    pub fn of_role(&self, r: Role) -> (u64, u64) {
        let n = self.confusion.iter().filter(|((g, _), _)| *g == r);
        let total: u64 = n.clone().map(|(_, v)| v).sum();
        let found = self.confusion.get(&(r, Some(r))).copied().unwrap_or(0);
        (found, total)
    }

    /// Share of the matched boxes of true role `r` predicted as `r`; None without any.
    pub fn recall(&self, r: Role) -> Option<f64> {
        let (found, total) = self.of_role(r);
        (total > 0).then(|| found as f64 / total as f64)
    }

    /// Share of the matched boxes predicted as `r` that are `r`; None without any.
    pub fn precision(&self, r: Role) -> Option<f64> {
        let total: u64 = self
            .confusion
            .iter()
            .filter(|((_, p), _)| *p == Some(r))
            .map(|(_, v)| v)
            .sum();
        let found = self.confusion.get(&(r, Some(r))).copied().unwrap_or(0);
        (total > 0).then(|| found as f64 / total as f64)
    }
}

/// Scores as fractions (not percent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectionScores {
    pub precision: f64,
    pub recall: f64,
    pub f1: f64,
    /// Mean IoU of the matches; `None` without matches.
    pub mean_iou: Option<f64>,
    /// Matches with a pitch position on both sides.
    pub pitch_pairs: u64,
    /// Median and 95th percentile of their pitch errors (linear interpolation, numpy's
    /// default, [`quantile`]); `None` without such matches.
    pub pitch_error_median_m: Option<f64>,
    pub pitch_error_p95_m: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn b(x: f64, y: f64, w: f64, h: f64) -> DetectionBox {
        DetectionBox::new(ImageBox::new(x, y, w, h), None)
    }

    #[test]
    fn counts_of_a_known_image() {
        let gt = [
            b(0.0, 0.0, 10.0, 10.0),
            b(100.0, 0.0, 10.0, 10.0),
            b(300.0, 0.0, 5.0, 5.0),
        ];
        // One exact, one shifted by 2 px (IoU 80/120), one far away.
        let pred = [
            b(102.0, 0.0, 10.0, 10.0),
            b(0.0, 0.0, 10.0, 10.0),
            b(500.0, 0.0, 5.0, 5.0),
        ];
        let c = DetectionCounts::of_image(&gt, &pred, 0.5);
        assert_eq!(
            (c.tp, c.fp, c.fn_, c.gt_boxes, c.pred_boxes),
            (2, 1, 1, 3, 3)
        );
        let s = c.scores();
        assert!((s.precision - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.recall - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.mean_iou.unwrap() - (1.0 + 80.0 / 120.0) / 2.0).abs() < 1e-12);
        assert_eq!(s.pitch_pairs, 0);
        assert_eq!(s.pitch_error_median_m, None);
        // A stricter threshold drops the shifted pair.
        assert_eq!(DetectionCounts::of_image(&gt, &pred, 0.7).tp, 1);
    }

    #[test]
    fn role_counts_of_known_matches() {
        let gt = [
            b(0.0, 0.0, 10.0, 10.0),
            b(100.0, 0.0, 10.0, 10.0),
            b(200.0, 0.0, 10.0, 10.0),
            b(300.0, 0.0, 10.0, 10.0),
        ];
        // gt 0 found as a player, gt 1 (a keeper) as a player, gt 2 (referee) with no role,
        // gt 3 not found.
        let pred = [
            b(101.0, 0.0, 10.0, 10.0),
            b(0.0, 0.0, 10.0, 10.0),
            b(200.0, 0.0, 10.0, 10.0),
        ];
        let m = match_image(&gt, &pred, 0.5);
        assert_eq!(m.len(), 3);
        let g = [
            Some(Role::Player),
            Some(Role::Goalkeeper),
            Some(Role::Referee),
            Some(Role::Player),
        ];
        let p = [Some(Role::Player), Some(Role::Player), None];
        let mut c = RoleCounts::of_matches(&m, &g, &p);
        assert_eq!((c.matched(), c.correct()), (3, 1));
        assert_eq!(c.recall(Role::Goalkeeper), Some(0.0));
        assert_eq!(c.recall(Role::Player), Some(1.0));
        assert_eq!(c.precision(Role::Player), Some(0.5));
        assert_eq!(c.precision(Role::Referee), None);
        c.merge(&c.clone());
        assert_eq!((c.matched(), c.correct()), (6, 2));
        assert!((c.accuracy().unwrap() - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(c.of_role(Role::Referee), (0, 2));
    }

    #[test]
    fn matching_maximises_the_number_of_matches() {
        // Pred 0 fits gt 0 perfectly and gt 1 fairly; pred 1 fits gt 0 fairly only. The IoU
        // sum ties (1.0 against 0.5 + 0.5); two matches are what counts.
        let gt = [b(0.0, 0.0, 10.0, 10.0), b(0.0, 0.0, 10.0, 20.0)];
        let pred = [b(0.0, 0.0, 10.0, 10.0), b(0.0, 0.0, 20.0, 10.0)];
        // gt1 x pred1: inter 100, union 300 -> 1/3, below threshold; gt1 x pred0 = 0.5,
        // gt0 x pred1 = 0.5, gt0 x pred0 = 1.
        let m = match_image(&gt, &pred, 0.5);
        assert_eq!(m.len(), 2, "{m:?}");
        assert_eq!((m[0].pred_index, m[1].pred_index), (1, 0));
    }

    #[test]
    fn pitch_errors_and_quantiles() {
        let p = |x| Some(PitchPoint::new(x, 0.0));
        let gt = [
            DetectionBox::new(ImageBox::new(0.0, 0.0, 10.0, 10.0), p(0.0)),
            DetectionBox::new(ImageBox::new(50.0, 0.0, 10.0, 10.0), p(10.0)),
            DetectionBox::new(ImageBox::new(90.0, 0.0, 10.0, 10.0), p(20.0)),
        ];
        let pred = [
            DetectionBox::new(ImageBox::new(0.0, 0.0, 10.0, 10.0), p(3.0)),
            DetectionBox::new(ImageBox::new(50.0, 0.0, 10.0, 10.0), p(11.0)),
            DetectionBox::new(ImageBox::new(90.0, 0.0, 10.0, 10.0), None),
        ];
        let mut c = DetectionCounts::of_image(&gt, &pred, 0.5);
        assert_eq!(c.pitch_errors_m, vec![3.0, 1.0]);
        c.merge(&DetectionCounts::of_image(&gt[..1], &pred[..1], 0.5));
        assert_eq!(c.images, 2);
        let s = c.scores();
        assert_eq!(s.pitch_pairs, 3);
        assert_eq!(s.pitch_error_median_m, Some(3.0));
        // Sorted [1, 3, 3]: position 0.95 * 2 = 1.9 -> 3.
        assert_eq!(s.pitch_error_p95_m, Some(3.0));
        assert_eq!(quantile(&[1.0, 2.0], 0.5), Some(1.5));
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn empty_images() {
        let s = DetectionCounts::of_image(&[], &[], 0.5).scores();
        assert_eq!(
            (s.precision, s.recall, s.f1, s.mean_iou),
            (0.0, 0.0, 0.0, None)
        );
        let c = DetectionCounts::of_image(&[b(0.0, 0.0, 1.0, 1.0)], &[], 0.5);
        assert_eq!((c.fn_, c.fp), (1, 0));
    }

    fn arb_boxes() -> impl Strategy<Value = Vec<DetectionBox>> {
        prop::collection::vec(
            (0.0..100.0f64, 0.0..100.0f64, 1.0..40.0f64, 1.0..40.0f64)
                .prop_map(|(x, y, w, h)| b(x, y, w, h)),
            0..8,
        )
    }

    proptest! {
        #[test]
        fn scores_are_fractions_and_swapping_exchanges_precision_and_recall(
            gt in arb_boxes(), pred in arb_boxes(), thr in 0.3..0.9f64
        ) {
            let a = DetectionCounts::of_image(&gt, &pred, thr);
            let b = DetectionCounts::of_image(&pred, &gt, thr);
            let (sa, sb) = (a.scores(), b.scores());
            for v in [sa.precision, sa.recall, sa.f1] {
                prop_assert!((0.0..=1.0).contains(&v));
            }
            prop_assert_eq!(a.tp, b.tp);
            prop_assert_eq!(sa.precision, sb.recall);
            prop_assert_eq!(sa.recall, sb.precision);
            prop_assert_eq!(sa.f1, sb.f1);
            prop_assert!(a.tp <= gt.len().min(pred.len()) as u64);
            if let Some(m) = sa.mean_iou {
                prop_assert!(m >= thr && m <= 1.0);
            }
            // The same boxes match themselves completely.
            if !gt.is_empty() {
                let s = DetectionCounts::of_image(&gt, &gt, thr).scores();
                prop_assert_eq!((s.precision, s.recall, s.f1), (1.0, 1.0, 1.0));
            }
        }
    }
}
