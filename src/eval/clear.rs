//! CLEAR MOT metrics (Bernardin and Stiefelhagen, EURASIP JIVP 2008) over the per-frame
//! similarity matrices of a [`HotaSequence`], with the exact rules of TrackEval's `CLEAR` metric
//! as shipped in sn-trackeval 0.4.0 (`trackeval/metrics/clear.py`):
//!
//! - per frame, one Hungarian assignment maximising `1000 * continues + similarity`, where
//!   `continues` is 1 when the prediction is the one matched to that ground-truth id in the
//!   *previous frame* that had both sides non-empty; pairs with similarity
//!   `< threshold - f64::EPSILON` score 0, and only pairs scoring `> f64::EPSILON` are matches;
//! - an identity switch (IDSW) is a match whose prediction differs from the last prediction
//!   matched to that ground-truth id *at any earlier time*;
//! - a frame with no ground truth adds its predictions to FP, a frame with no predictions adds
//!   its ground truth to FN, and neither changes the "previous frame" state;
//! - MT / PT / ML: a ground-truth id is mostly tracked when matched in more than 80% of the
//!   frames it appears in, partly tracked at 20% or more, else mostly lost;
//! - Frag: per ground-truth id, the number of times a tracked run starts, minus one;
//! - MOTA = (TP - FP - IDSW) / max(1, TP + FN), MOTP = mean similarity of the matches;
//! - a sequence with no predictions (or no ground truth) returns TrackEval's early result:
//!   only FN and ML (or FP) set, MLR = 1, every other figure 0, no frames counted;
//! - sequences combine by summing the counts (and the similarity sum) and recomputing the
//!   ratios ([`combine`]).

use super::assignment::max_weight_assignment;
use super::hota::HotaSequence;

/// TrackEval's default similarity threshold for a CLEAR (and Identity) match.
pub const DEFAULT_THRESHOLD: f64 = 0.5;

/// Bonus given to continuing the previous frame's match (TrackEval's 1000).
const CONTINUATION_BONUS: f64 = 1000.0;

/// The summed quantities of CLEAR: what [`combine`] adds across sequences.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClearCounts {
    /// Matches (CLR_TP).
    pub tp: u64,
    /// Unmatched ground truth (CLR_FN).
    pub fn_: u64,
    /// Unmatched predictions (CLR_FP).
    pub fp: u64,
    /// Identity switches.
    pub idsw: u64,
    /// Mostly tracked ground-truth ids (matched in > 80% of their frames).
    pub mt: u64,
    /// Partly tracked ground-truth ids (20% to 80%).
    pub pt: u64,
    /// Mostly lost ground-truth ids (< 20%).
    pub ml: u64,
    /// Fragmentations.
    pub frag: u64,
    /// Frames evaluated (CLR_Frames; 0 for an early-returned sequence, as in TrackEval).
    pub frames: u64,
    /// Sum of the similarities of the matches (MOTP_sum).
    pub motp_sum: f64,
    /// Not TrackEval: ground-truth ids matched at least once.
    pub gt_ids_matched: u64,
    /// Not TrackEval: distinct prediction ids matched to each ground-truth id, summed over ids.
    pub pred_ids_per_gt_sum: u64,
}

impl ClearCounts {
    /// Adds `other` into `self` (TrackEval `_combine_sum` over the summed fields).
    pub fn merge(&mut self, other: &ClearCounts) {
        self.tp += other.tp;
        self.fn_ += other.fn_;
        self.fp += other.fp;
        self.idsw += other.idsw;
        self.mt += other.mt;
        self.pt += other.pt;
        self.ml += other.ml;
        self.frag += other.frag;
        self.frames += other.frames;
        self.motp_sum += other.motp_sum;
        self.gt_ids_matched += other.gt_ids_matched;
        self.pred_ids_per_gt_sum += other.pred_ids_per_gt_sum;
    }
}

/// CLEAR figures: the counts and every ratio TrackEval reports, as fractions (not percent).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClearResult {
    pub counts: ClearCounts,
    pub mota: f64,
    pub motp: f64,
    pub moda: f64,
    /// CLR_Re = TP / (TP + FN).
    pub recall: f64,
    /// CLR_Pr = TP / (TP + FP).
    pub precision: f64,
    /// MT, PT, ML over the number of ground-truth ids.
    pub mtr: f64,
    pub ptr: f64,
    pub mlr: f64,
    /// (MOTP_sum - FP - IDSW) / (TP + FN).
    pub smota: f64,
    /// CLR_F1 = TP / (TP + FN/2 + FP/2).
    pub f1: f64,
    pub fp_per_frame: f64,
    /// MOTA with log10 of the identity switches.
    pub motal: f64,
    /// Not TrackEval: track fragmentation, the number of distinct prediction ids matched to a
    /// ground-truth id, averaged over the ground-truth ids matched at least once (1 is one
    /// track per athlete; a missed athlete is left out so that misses do not lower it).
    pub tracks_per_gt: f64,
}

impl ClearResult {
    /// Every ratio from the counts (TrackEval `_compute_final_fields`).
    pub fn from_counts(counts: ClearCounts) -> Self {
        let c = &counts;
        let (tp, fn_, fp, idsw) = (c.tp as f64, c.fn_ as f64, c.fp as f64, c.idsw as f64);
        let num_gt_ids = (c.mt + c.pt + c.ml) as f64;
        let gt = (tp + fn_).max(1.0);
        let log_idsw = if c.idsw > 0 { idsw.log10() } else { idsw };
        ClearResult {
            counts,
            mota: (tp - fp - idsw) / gt,
            motp: c.motp_sum / tp.max(1.0),
            moda: (tp - fp) / gt,
            recall: tp / gt,
            precision: tp / (tp + fp).max(1.0),
            mtr: c.mt as f64 / num_gt_ids.max(1.0),
            ptr: c.pt as f64 / num_gt_ids.max(1.0),
            mlr: c.ml as f64 / num_gt_ids.max(1.0),
            smota: (c.motp_sum - fp - idsw) / gt,
            f1: tp / (tp + 0.5 * fn_ + 0.5 * fp).max(1.0),
            fp_per_frame: fp / (c.frames as f64).max(1.0),
            motal: (tp - fp - log_idsw) / gt,
            tracks_per_gt: c.pred_ids_per_gt_sum as f64 / (c.gt_ids_matched as f64).max(1.0),
        }
    }

    /// TrackEval's early result for a sequence with an empty side: counts only, MLR = 1.
    fn early(counts: ClearCounts) -> Self {
        ClearResult {
            counts,
            mlr: 1.0,
            ..ClearResult::default()
        }
    }
}

/// CLEAR of one sequence; a match needs similarity >= `threshold` (TrackEval default 0.5,
/// [`DEFAULT_THRESHOLD`]).
pub fn eval_sequence(seq: &HotaSequence, threshold: f64) -> ClearResult {
    let eps = f64::EPSILON;
    let num_gt_dets: u64 = seq.frames.iter().map(|f| f.gt_ids.len() as u64).sum();
    let num_pred_dets: u64 = seq.frames.iter().map(|f| f.pred_ids.len() as u64).sum();
    if num_pred_dets == 0 {
        return ClearResult::early(ClearCounts {
            fn_: num_gt_dets,
            ml: seq.num_gt_ids as u64,
            ..ClearCounts::default()
        });
    }
    if num_gt_dets == 0 {
        return ClearResult::early(ClearCounts {
            fp: num_pred_dets,
            ..ClearCounts::default()
        });
    }
    let ng = seq.num_gt_ids;
    let mut c = ClearCounts {
        frames: seq.frames.len() as u64,
        ..ClearCounts::default()
    };
    let mut gt_count = vec![0u64; ng];
    let mut gt_matched = vec![0u64; ng];
    let mut gt_frag = vec![0u64; ng];
    let mut gt_preds: Vec<std::collections::BTreeSet<usize>> = vec![Default::default(); ng];
    // Last prediction ever matched to each gt id (for IDSW), and the one matched in the
    // previous frame with both sides present (for the continuation bonus and Frag).
    let mut last_pred: Vec<Option<usize>> = vec![None; ng];
    let mut prev_frame_pred: Vec<Option<usize>> = vec![None; ng];
    let mut score = Vec::new();
    for f in &seq.frames {
        let (rows, cols) = (f.gt_ids.len(), f.pred_ids.len());
        if rows == 0 {
            c.fp += cols as u64;
            continue;
        }
        if cols == 0 {
            c.fn_ += rows as u64;
            for &g in &f.gt_ids {
                gt_count[g] += 1;
            }
            continue;
        }
        score.clear();
        for (i, &g) in f.gt_ids.iter().enumerate() {
            for (j, &p) in f.pred_ids.iter().enumerate() {
                let s = f.similarity[i * cols + j];
                let v = if s < threshold - eps {
                    0.0
                } else if prev_frame_pred[g] == Some(p) {
                    CONTINUATION_BONUS + s
                } else {
                    s
                };
                score.push(v);
            }
        }
        let matches: Vec<(usize, usize)> = max_weight_assignment(&score, rows, cols)
            .into_iter()
            .filter(|&(i, j)| score[i * cols + j] > eps)
            .collect();
        for &g in &f.gt_ids {
            gt_count[g] += 1;
        }
        let was_tracked: Vec<bool> = prev_frame_pred.iter().map(Option::is_some).collect();
        prev_frame_pred.iter_mut().for_each(|x| *x = None);
        let mut sim_sum = 0.0;
        for &(i, j) in &matches {
            let (g, p) = (f.gt_ids[i], f.pred_ids[j]);
            if matches!(last_pred[g], Some(q) if q != p) {
                c.idsw += 1;
            }
            last_pred[g] = Some(p);
            prev_frame_pred[g] = Some(p);
            gt_matched[g] += 1;
            gt_preds[g].insert(p);
            if !was_tracked[g] {
                gt_frag[g] += 1;
            }
            sim_sum += f.similarity[i * cols + j];
        }
        let m = matches.len() as u64;
        c.tp += m;
        c.fn_ += rows as u64 - m;
        c.fp += cols as u64 - m;
        if m > 0 {
            c.motp_sum += sim_sum;
        }
    }
    for g in 0..ng {
        if gt_count[g] == 0 {
            continue;
        }
        let ratio = gt_matched[g] as f64 / gt_count[g] as f64;
        if ratio > 0.8 {
            c.mt += 1;
        } else if ratio >= 0.2 {
            c.pt += 1;
        }
    }
    c.ml = ng as u64 - c.mt - c.pt;
    c.frag = gt_frag.iter().map(|&n| n.saturating_sub(1)).sum();
    c.gt_ids_matched = gt_preds.iter().filter(|s| !s.is_empty()).count() as u64;
    c.pred_ids_per_gt_sum = gt_preds.iter().map(|s| s.len() as u64).sum();
    ClearResult::from_counts(c)
}

/// Combines sequences as TrackEval does: counts and the similarity sum added in order, then
/// every ratio recomputed (never a mean of per-sequence ratios).
pub fn combine(results: &[&ClearResult]) -> ClearResult {
    let mut c = ClearCounts::default();
    for r in results {
        c.merge(&r.counts);
    }
    ClearResult::from_counts(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::hota::HotaFrame;

    fn frame(gt: &[usize], pred: &[usize], sim: &[f64]) -> HotaFrame {
        HotaFrame::new(gt, pred, sim)
    }

    fn seq(frames: Vec<HotaFrame>, ng: usize, np: usize) -> HotaSequence {
        HotaSequence {
            frames,
            num_gt_ids: ng,
            num_pred_ids: np,
        }
    }

    #[test]
    fn perfect_tracking() {
        let s = seq(
            (0..5)
                .map(|_| frame(&[0, 1], &[1, 0], &[0.0, 0.9, 0.8, 0.0]))
                .collect(),
            2,
            2,
        );
        let r = eval_sequence(&s, DEFAULT_THRESHOLD);
        assert_eq!(r.counts.tp, 10);
        assert_eq!((r.counts.fp, r.counts.fn_, r.counts.idsw), (0, 0, 0));
        assert_eq!((r.counts.mt, r.counts.pt, r.counts.ml), (2, 0, 0));
        assert_eq!(r.counts.frag, 0);
        assert_eq!(r.mota, 1.0);
        assert!((r.motp - 0.85).abs() < 1e-12);
        assert_eq!(r.counts.frames, 5);
        assert_eq!(r.tracks_per_gt, 1.0);
    }

    #[test]
    fn a_switch_counts_once_and_the_previous_match_is_preferred() {
        // gt 0 followed by pred 0, then pred 1 appears slightly closer: the bonus keeps pred 0.
        let s = seq(
            vec![
                frame(&[0], &[0], &[0.9]),
                frame(&[0], &[0, 1], &[0.6, 0.95]),
                // pred 0 gone: switch to pred 1.
                frame(&[0], &[1], &[0.9]),
                // back to pred 0 after a gap: another switch.
                frame(&[0], &[0], &[0.9]),
            ],
            1,
            2,
        );
        let r = eval_sequence(&s, DEFAULT_THRESHOLD);
        assert_eq!(r.counts.tp, 4);
        assert_eq!(r.counts.fp, 1);
        assert_eq!(r.counts.idsw, 2);
        assert_eq!(r.counts.frag, 0);
        assert!((r.mota - (4.0 - 1.0 - 2.0) / 4.0).abs() < 1e-12);
        // Two switches, but only two distinct predictions followed the one athlete.
        assert_eq!(
            (r.counts.gt_ids_matched, r.counts.pred_ids_per_gt_sum),
            (1, 2)
        );
        assert_eq!(r.tracks_per_gt, 2.0);
    }

    #[test]
    fn threshold_fragments_and_track_ratios() {
        // gt 0: matched, missed (sim below threshold), matched: 2 of 3 -> PT, one Frag.
        // gt 1: present 5 times, matched once -> PT (0.2); gt 2 never matched -> ML.
        let s = seq(
            vec![
                frame(&[0, 1, 2], &[0, 1], &[0.7, 0.0, 0.0, 0.6, 0.0, 0.0]),
                frame(&[0, 1], &[0], &[0.4, 0.0]),
                frame(&[0, 1], &[0], &[0.5, 0.0]),
                frame(&[1], &[], &[]),
                frame(&[1], &[], &[]),
            ],
            3,
            2,
        );
        let r = eval_sequence(&s, DEFAULT_THRESHOLD);
        assert_eq!(r.counts.tp, 3);
        assert_eq!(r.counts.fn_, 9 - 3);
        assert_eq!(r.counts.fp, 4 - 3);
        assert_eq!((r.counts.mt, r.counts.pt, r.counts.ml), (0, 2, 1));
        assert_eq!(r.counts.frag, 1);
        assert_eq!(r.counts.idsw, 0);
    }

    #[test]
    fn frames_with_an_empty_side_keep_the_previous_match() {
        // The middle frame has no predictions: the continuation bonus and Frag carry over it.
        let s = seq(
            vec![
                frame(&[0], &[0], &[0.9]),
                frame(&[0], &[], &[]),
                frame(&[0], &[0, 1], &[0.6, 0.95]),
            ],
            1,
            2,
        );
        let r = eval_sequence(&s, DEFAULT_THRESHOLD);
        assert_eq!(r.counts.idsw, 0);
        assert_eq!(r.counts.frag, 0);
        assert!((r.counts.motp_sum - 1.5).abs() < 1e-12);
    }

    #[test]
    fn empty_sides_return_trackeval_early_results() {
        let no_pred = seq(vec![frame(&[0, 1], &[], &[])], 2, 0);
        let r = eval_sequence(&no_pred, DEFAULT_THRESHOLD);
        assert_eq!((r.counts.fn_, r.counts.ml, r.counts.frames), (2, 2, 0));
        assert_eq!((r.mota, r.mlr), (0.0, 1.0));
        let no_gt = seq(vec![frame(&[], &[0], &[])], 0, 1);
        let r = eval_sequence(&no_gt, DEFAULT_THRESHOLD);
        assert_eq!(r.counts.fp, 1);
        // TrackEval does not compute MOTA here: 0, not -1.
        assert_eq!((r.mota, r.mlr), (0.0, 1.0));
        // Combined, the ratios are recomputed from the counts.
        let c = combine(&[&eval_sequence(&no_pred, 0.5), &r]);
        assert_eq!(c.mota, -0.5);
        assert_eq!(c.mlr, 1.0);
    }

    #[test]
    fn combine_adds_counts() {
        let s = seq(
            vec![frame(&[0], &[0], &[0.9]), frame(&[0], &[1], &[0.8])],
            1,
            2,
        );
        let r = eval_sequence(&s, DEFAULT_THRESHOLD);
        let c = combine(&[&r, &r]);
        assert_eq!(c.counts.tp, 4);
        assert_eq!(c.counts.idsw, 2);
        assert_eq!(c.counts.mt, 2);
        assert!((c.mota - r.mota).abs() < 1e-12);
        assert!((c.motal - (4.0 - 2f64.log10()) / 4.0).abs() < 1e-12);
    }
}
