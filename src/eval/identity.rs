//! Identity metrics (Ristani et al., ECCV 2016 workshops: IDF1, IDP, IDR) over the per-frame
//! similarity matrices of a [`HotaSequence`], with the exact rules of TrackEval's `Identity`
//! metric as shipped in sn-trackeval 0.4.0 (`trackeval/metrics/identity.py`):
//!
//! - a (gt id, pred id) pair *potentially matches* in a frame when their similarity is
//!   `>= threshold` (no epsilon here, unlike CLEAR);
//! - the ids are matched one-to-one over the whole sequence by a minimum-cost assignment;
//!   TrackEval builds a `(num_gt_ids + num_pred_ids)` square matrix whose cost of pairing gt `g`
//!   with pred `p` is `IDFN + IDFP = gt_count[g] + pred_count[p] - 2 * potential[g][p]`, and of
//!   leaving an id unmatched its count;
//! - IDFN = gt detections - matched potential, IDFP = pred detections - matched potential,
//!   IDTP = gt detections - IDFN;
//! - IDR = IDTP / (IDTP + IDFN), IDP = IDTP / (IDTP + IDFP), IDF1 = IDTP / (IDTP + IDFN/2 +
//!   IDFP/2), each denominator at least 1; sequences combine by summing the three counts.
//!
//! Every complete assignment of that square matrix costs
//! `gt detections + pred detections - 2 * (sum of potential over the matched real pairs)`, so its
//! minimum is reached exactly when the matched potential `M` is maximal, and IDFN and IDFP depend
//! on `M` alone (no tie can change them). Here `M` is found by [`max_weight_assignment`] on the
//! rectangular matrix of potential counts, restricted to the ids with at least one potential
//! match (the others can only contribute 0): the same figures for a fraction of the work.

use std::collections::{BTreeSet, HashMap};

use super::assignment::max_weight_assignment;
use super::hota::HotaSequence;

/// The summed quantities of the Identity metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IdentityCounts {
    pub idtp: u64,
    pub idfn: u64,
    pub idfp: u64,
}

impl IdentityCounts {
    /// Adds `other` into `self`.
    pub fn merge(&mut self, other: &IdentityCounts) {
        self.idtp += other.idtp;
        self.idfn += other.idfn;
        self.idfp += other.idfp;
    }
}

/// Identity figures as fractions (not percent).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IdentityResult {
    pub counts: IdentityCounts,
    pub idf1: f64,
    pub idr: f64,
    pub idp: f64,
}

impl IdentityResult {
    /// The ratios from the counts (TrackEval `_compute_final_fields`).
    pub fn from_counts(counts: IdentityCounts) -> Self {
        let (tp, fn_, fp) = (counts.idtp as f64, counts.idfn as f64, counts.idfp as f64);
        IdentityResult {
            counts,
            idr: tp / (tp + fn_).max(1.0),
            idp: tp / (tp + fp).max(1.0),
            idf1: tp / (tp + 0.5 * fp + 0.5 * fn_).max(1.0),
        }
    }
}

/// Identity metrics of one sequence; a potential match needs similarity >= `threshold`
/// (TrackEval default 0.5, [`super::clear::DEFAULT_THRESHOLD`]).
pub fn eval_sequence(seq: &HotaSequence, threshold: f64) -> IdentityResult {
    let gt_dets: u64 = seq.frames.iter().map(|f| f.gt_ids.len() as u64).sum();
    let pred_dets: u64 = seq.frames.iter().map(|f| f.pred_ids.len() as u64).sum();
    let mut potential: HashMap<(usize, usize), u64> = HashMap::new();
    for f in &seq.frames {
        let cols = f.pred_ids.len();
        for (i, &g) in f.gt_ids.iter().enumerate() {
            for (j, &p) in f.pred_ids.iter().enumerate() {
                if f.similarity[i * cols + j] >= threshold {
                    *potential.entry((g, p)).or_insert(0) += 1;
                }
            }
        }
    }
    let matched = max_matched_potential(&potential);
    IdentityResult::from_counts(IdentityCounts {
        idtp: matched,
        idfn: gt_dets - matched,
        idfp: pred_dets - matched,
    })
}

/// The largest total potential of a one-to-one matching of gt ids with pred ids.
fn max_matched_potential(potential: &HashMap<(usize, usize), u64>) -> u64 {
    if potential.is_empty() {
        return 0;
    }
    let gts: Vec<usize> = potential
        .keys()
        .map(|k| k.0)
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let preds: Vec<usize> = potential
        .keys()
        .map(|k| k.1)
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let row: HashMap<usize, usize> = gts.iter().enumerate().map(|(i, &g)| (g, i)).collect();
    let col: HashMap<usize, usize> = preds.iter().enumerate().map(|(j, &p)| (p, j)).collect();
    let (rows, cols) = (gts.len(), preds.len());
    let mut score = vec![0.0f64; rows * cols];
    for (&(g, p), &n) in potential {
        score[row[&g] * cols + col[&p]] = n as f64;
    }
    max_weight_assignment(&score, rows, cols)
        .into_iter()
        .map(|(i, j)| score[i * cols + j] as u64)
        .sum()
}

/// Combines sequences as TrackEval does: the counts summed, the ratios recomputed.
pub fn combine(results: &[&IdentityResult]) -> IdentityResult {
    let mut c = IdentityCounts::default();
    for r in results {
        c.merge(&r.counts);
    }
    IdentityResult::from_counts(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::hota::HotaFrame;
    use proptest::prelude::*;

    fn frame(gt: &[usize], pred: &[usize], sim: &[f64]) -> HotaFrame {
        HotaFrame::new(gt, pred, sim)
    }

    #[test]
    fn an_id_switch_costs_half_the_frames() {
        // One gt id followed by pred 0 for three frames, then by pred 1 for one.
        let s = HotaSequence {
            frames: vec![
                frame(&[0], &[0], &[0.9]),
                frame(&[0], &[0], &[0.9]),
                frame(&[0], &[0], &[0.5]),
                frame(&[0], &[1], &[0.9]),
            ],
            num_gt_ids: 1,
            num_pred_ids: 2,
        };
        let r = eval_sequence(&s, 0.5);
        assert_eq!(
            r.counts,
            IdentityCounts {
                idtp: 3,
                idfn: 1,
                idfp: 1
            }
        );
        assert!((r.idf1 - 0.75).abs() < 1e-12);
        // No epsilon: a similarity just below the threshold is not a potential match.
        let r = eval_sequence(&s, 0.5 + 1e-12);
        assert_eq!(r.counts.idtp, 2);
    }

    #[test]
    fn empty_sides() {
        let s = HotaSequence {
            frames: vec![frame(&[0, 1], &[], &[]), frame(&[], &[0], &[])],
            num_gt_ids: 2,
            num_pred_ids: 1,
        };
        let r = eval_sequence(&s, 0.5);
        assert_eq!((r.counts.idtp, r.counts.idfn, r.counts.idfp), (0, 2, 1));
        assert_eq!(r.idf1, 0.0);
        let c = combine(&[&r, &r]);
        assert_eq!(c.counts.idfn, 4);
    }

    /// TrackEval's square formulation solved directly, for comparison.
    fn square_idfn_idfp(s: &HotaSequence, threshold: f64) -> (u64, u64) {
        let (ng, np) = (s.num_gt_ids, s.num_pred_ids);
        let mut pot = vec![0.0; ng * np];
        let mut gc = vec![0.0; ng];
        let mut pc = vec![0.0; np];
        for f in &s.frames {
            let cols = f.pred_ids.len();
            for (i, &g) in f.gt_ids.iter().enumerate() {
                for (j, &p) in f.pred_ids.iter().enumerate() {
                    if f.similarity[i * cols + j] >= threshold {
                        pot[g * np + p] += 1.0;
                    }
                }
                gc[g] += 1.0;
            }
            for &p in &f.pred_ids {
                pc[p] += 1.0;
            }
        }
        let n = ng + np;
        let mut fnm = vec![0.0; n * n];
        let mut fpm = vec![0.0; n * n];
        for r in ng..n {
            for c in 0..np {
                fpm[r * n + c] = 1e10;
            }
        }
        for r in 0..ng {
            for c in np..n {
                fnm[r * n + c] = 1e10;
            }
            for c in 0..np {
                fnm[r * n + c] = gc[r] - pot[r * np + c];
                fpm[r * n + c] = pc[c] - pot[r * np + c];
            }
            fnm[r * n + np + r] = gc[r];
        }
        for c in 0..np {
            fpm[(ng + c) * n + c] = pc[c];
        }
        let neg: Vec<f64> = (0..n * n).map(|k| -(fnm[k] + fpm[k])).collect();
        let pairs = max_weight_assignment(&neg, n, n);
        let idfn: f64 = pairs.iter().map(|&(r, c)| fnm[r * n + c]).sum();
        let idfp: f64 = pairs.iter().map(|&(r, c)| fpm[r * n + c]).sum();
        (idfn as u64, idfp as u64)
    }

    proptest! {
        #[test]
        fn rectangular_matches_trackeval_square_formulation(
            ng in 1usize..5, np in 1usize..6, frames in 1usize..8, seed in 0u64..100_000
        ) {
            let mut rng = crate::rng::Rng::new(seed);
            let mut fs = Vec::new();
            for _ in 0..frames {
                let gt: Vec<usize> = (0..ng).filter(|_| rng.chance(0.7)).collect();
                let pr: Vec<usize> = (0..np).filter(|_| rng.chance(0.6)).collect();
                let sim: Vec<f64> = (0..gt.len() * pr.len())
                    .map(|_| if rng.chance(0.4) { 0.0 } else { rng.uniform() })
                    .collect();
                fs.push(frame(&gt, &pr, &sim));
            }
            let s = HotaSequence { frames: fs, num_gt_ids: ng, num_pred_ids: np };
            let r = eval_sequence(&s, 0.5);
            let (idfn, idfp) = square_idfn_idfp(&s, 0.5);
            prop_assert_eq!(r.counts.idfn, idfn);
            prop_assert_eq!(r.counts.idfp, idfp);
            prop_assert!(r.idf1 >= 0.0 && r.idf1 <= 1.0);
        }
    }
}
