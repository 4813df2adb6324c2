//! Generic HOTA over per-frame similarity matrices (Luiten et al., IJCV 2021), with the exact
//! arithmetic of TrackEval's `HOTA` metric as shipped in sn-trackeval 0.4.0: 19 alphas
//! 0.05..0.95, a global alignment score from soft per-frame matches, one Hungarian assignment
//! per frame maximising alignment x similarity, then per-alpha TP/FN/FP, AssA, AssRe, AssPr and
//! LocA; sequences combine by summing counts and TP-weighting the association figures.

use std::collections::HashMap;

use rayon::prelude::*;

use super::assignment::max_weight_assignment;

/// Number of localisation thresholds.
pub const NUM_ALPHAS: usize = 19;

/// The thresholds 0.05, 0.10, ..., 0.95, computed as `0.05 + i * 0.05` (bit-identical to
/// `numpy.arange(0.05, 0.99, 0.05)`).
pub fn alphas() -> [f64; NUM_ALPHAS] {
    std::array::from_fn(|i| 0.05 + i as f64 * 0.05)
}

/// One frame: the (contiguous, 0-based) ids present and the similarity of every gt x pred pair.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HotaFrame {
    pub gt_ids: Vec<usize>,
    pub pred_ids: Vec<usize>,
    /// Row-major `gt_ids.len() x pred_ids.len()`, values in [0, 1].
    pub similarity: Vec<f64>,
}

impl HotaFrame {
    /// A frame from its ids and its row-major gt x pred similarity matrix.
    pub fn new(gt_ids: &[usize], pred_ids: &[usize], similarity: &[f64]) -> Self {
        HotaFrame {
            gt_ids: gt_ids.to_vec(),
            pred_ids: pred_ids.to_vec(),
            similarity: similarity.to_vec(),
        }
    }
}

/// One sequence ready for HOTA: ids must be unique within each frame and below the counts.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HotaSequence {
    pub frames: Vec<HotaFrame>,
    pub num_gt_ids: usize,
    pub num_pred_ids: usize,
}

type PerAlpha = [f64; NUM_ALPHAS];

/// HOTA figures per alpha (fractions, not percent).
#[derive(Debug, Clone, PartialEq)]
pub struct HotaResult {
    pub tp: PerAlpha,
    pub fn_: PerAlpha,
    pub fp: PerAlpha,
    pub hota: PerAlpha,
    pub det_a: PerAlpha,
    pub ass_a: PerAlpha,
    pub det_re: PerAlpha,
    pub det_pr: PerAlpha,
    pub ass_re: PerAlpha,
    pub ass_pr: PerAlpha,
    pub loc_a: PerAlpha,
}

/// Mean over the alphas.
pub fn mean(values: &PerAlpha) -> f64 {
    values.iter().sum::<f64>() / NUM_ALPHAS as f64
}

impl HotaResult {
    fn zeros() -> Self {
        HotaResult {
            tp: [0.0; NUM_ALPHAS],
            fn_: [0.0; NUM_ALPHAS],
            fp: [0.0; NUM_ALPHAS],
            hota: [0.0; NUM_ALPHAS],
            det_a: [0.0; NUM_ALPHAS],
            ass_a: [0.0; NUM_ALPHAS],
            det_re: [0.0; NUM_ALPHAS],
            det_pr: [0.0; NUM_ALPHAS],
            ass_re: [0.0; NUM_ALPHAS],
            ass_pr: [0.0; NUM_ALPHAS],
            loc_a: [0.0; NUM_ALPHAS],
        }
    }

    /// DetRe, DetPr, DetA and HOTA from the counts and AssA.
    fn finish(mut self) -> Self {
        for a in 0..NUM_ALPHAS {
            let (tp, fn_, fp) = (self.tp[a], self.fn_[a], self.fp[a]);
            self.det_re[a] = tp / (tp + fn_).max(1.0);
            self.det_pr[a] = tp / (tp + fp).max(1.0);
            self.det_a[a] = tp / (tp + fn_ + fp).max(1.0);
            self.hota[a] = (self.det_a[a] * self.ass_a[a]).sqrt();
        }
        self
    }
}

/// HOTA of one sequence.
pub fn eval_sequence(seq: &HotaSequence) -> HotaResult {
    let eps = f64::EPSILON;
    let alphas = alphas();
    let num_gt_dets: usize = seq.frames.iter().map(|f| f.gt_ids.len()).sum();
    let num_pred_dets: usize = seq.frames.iter().map(|f| f.pred_ids.len()).sum();
    let mut res = HotaResult::zeros();
    // Empty sides: everything is a miss (or a false positive); LocA is 1 by convention.
    if num_pred_dets == 0 {
        res.fn_ = [num_gt_dets as f64; NUM_ALPHAS];
        res.loc_a = [1.0; NUM_ALPHAS];
        return res;
    }
    if num_gt_dets == 0 {
        res.fp = [num_pred_dets as f64; NUM_ALPHAS];
        res.loc_a = [1.0; NUM_ALPHAS];
        return res;
    }

    let (ng, np) = (seq.num_gt_ids, seq.num_pred_ids);
    // Pass 1: soft matches accumulated into a global alignment score per (gt id, pred id).
    let mut potential = PairMap::new(ng, np);
    let mut gt_count = vec![0.0f64; ng];
    let mut pred_count = vec![0.0f64; np];
    // Per-frame soft matches computed in parallel, accumulated in frame order (deterministic).
    let soft: Vec<Vec<(usize, usize, f64)>> = seq.frames.par_iter().map(soft_matches).collect();
    for (f, contributions) in seq.frames.iter().zip(&soft) {
        for &(g, p, v) in contributions {
            *potential.entry(g, p) += v;
        }
        for &g in &f.gt_ids {
            gt_count[g] += 1.0;
        }
        for &p in &f.pred_ids {
            pred_count[p] += 1.0;
        }
    }
    // Global alignment: potential / (gt count + pred count - potential), in place.
    potential.for_each_mut(|g, p, v| *v /= gt_count[g] + pred_count[p] - *v);
    let global = potential;

    // Pass 2: one assignment per frame. A match with similarity s counts as a true positive at
    // every alpha with s >= alpha - eps: the first `k` alphas. Histograms over k are summed
    // into per-alpha figures at the end.
    let accepted = |s: f64| alphas.iter().take_while(|&&a| s >= a - eps).count();
    let mut tp_hist = [0.0f64; NUM_ALPHAS + 1];
    let mut loc_hist = [0.0f64; NUM_ALPHAS + 1];
    let mut match_hist: HashMap<(usize, usize), [f64; NUM_ALPHAS + 1]> = HashMap::new();
    // The per-frame assignments are independent given the global alignment: in parallel.
    let assignments: Vec<Vec<(usize, usize)>> = seq
        .frames
        .par_iter()
        .map(|f| frame_assignment(f, &global))
        .collect();
    for (f, pairs) in seq.frames.iter().zip(&assignments) {
        let (rows, cols) = (f.gt_ids.len(), f.pred_ids.len());
        for &(i, j) in pairs {
            let s = f.similarity[i * cols + j];
            let k = accepted(s);
            tp_hist[k] += 1.0;
            loc_hist[k] += s;
            if k > 0 {
                match_hist
                    .entry((f.gt_ids[i], f.pred_ids[j]))
                    .or_insert([0.0; NUM_ALPHAS + 1])[k] += 1.0;
            }
        }
        res.fn_.iter_mut().for_each(|x| *x += rows as f64);
        res.fp.iter_mut().for_each(|x| *x += cols as f64);
    }
    // Matches accepted at alpha a are those with k > a.
    let above = |hist: &[f64; NUM_ALPHAS + 1]| -> PerAlpha {
        let mut out = [0.0; NUM_ALPHAS];
        let mut acc = 0.0;
        for a in (0..NUM_ALPHAS).rev() {
            acc += hist[a + 1];
            out[a] = acc;
        }
        out
    };
    res.tp = above(&tp_hist);
    let loc_sum = above(&loc_hist);
    for a in 0..NUM_ALPHAS {
        res.fn_[a] -= res.tp[a];
        res.fp[a] -= res.tp[a];
    }

    // Association: per matched id pair, then averaged over true positives.
    let mut ass_a = [0.0f64; NUM_ALPHAS];
    let mut ass_re = [0.0f64; NUM_ALPHAS];
    let mut ass_pr = [0.0f64; NUM_ALPHAS];
    // Summed in (gt id, pred id) order, so results do not depend on hash order.
    let mut matched: Vec<_> = match_hist.into_iter().collect();
    matched.sort_unstable_by_key(|(k, _)| *k);
    for ((g, p), hist) in &matched {
        let (g, p) = (*g, *p);
        let counts = above(hist);
        for a in 0..NUM_ALPHAS {
            let m = counts[a];
            if m == 0.0 {
                break;
            }
            ass_a[a] += m * (m / (gt_count[g] + pred_count[p] - m).max(1.0));
            ass_re[a] += m * (m / gt_count[g].max(1.0));
            ass_pr[a] += m * (m / pred_count[p].max(1.0));
        }
    }
    for a in 0..NUM_ALPHAS {
        let tp = res.tp[a].max(1.0);
        res.ass_a[a] = ass_a[a] / tp;
        res.ass_re[a] = ass_re[a] / tp;
        res.ass_pr[a] = ass_pr[a] / tp;
        res.loc_a[a] = loc_sum[a].max(1e-10) / res.tp[a].max(1e-10);
    }
    res.finish()
}

/// Pass-1 contributions of one frame: S / (row sum + column sum - S) for each non-zero pair.
fn soft_matches(f: &HotaFrame) -> Vec<(usize, usize, f64)> {
    let eps = f64::EPSILON;
    let (rows, cols) = (f.gt_ids.len(), f.pred_ids.len());
    let sim = &f.similarity;
    let row_sum: Vec<f64> = (0..rows)
        .map(|i| sim[i * cols..(i + 1) * cols].iter().sum())
        .collect();
    let mut col_sum = vec![0.0f64; cols];
    for i in 0..rows {
        for (c, s) in col_sum.iter_mut().zip(&sim[i * cols..(i + 1) * cols]) {
            *c += s;
        }
    }
    let mut out = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            let s = sim[i * cols + j];
            let denom = col_sum[j] + row_sum[i] - s;
            if denom > eps && s != 0.0 {
                out.push((f.gt_ids[i], f.pred_ids[j], s / denom));
            }
        }
    }
    out
}

/// Pass-2 assignment of one frame, maximising global alignment x similarity; empty when
/// either side is empty.
fn frame_assignment(f: &HotaFrame, global: &PairMap) -> Vec<(usize, usize)> {
    let (rows, cols) = (f.gt_ids.len(), f.pred_ids.len());
    if rows == 0 || cols == 0 {
        return Vec::new();
    }
    let mut score = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            let s = f.similarity[i * cols + j];
            let g = if s == 0.0 {
                0.0
            } else {
                global.get(f.gt_ids[i], f.pred_ids[j])
            };
            score.push(g * s);
        }
    }
    max_weight_assignment(&score, rows, cols)
}

/// A map over (gt id, pred id) pairs: dense when the id counts allow, else hashed.
enum PairMap {
    Dense { cols: usize, values: Vec<f64> },
    Sparse(HashMap<(usize, usize), f64>),
}

/// Largest dense table (entries): 4M f64 = 32 MiB.
const MAX_DENSE_PAIRS: usize = 1 << 22;

impl PairMap {
    fn new(rows: usize, cols: usize) -> Self {
        match rows.checked_mul(cols) {
            Some(n) if n <= MAX_DENSE_PAIRS => PairMap::Dense {
                cols,
                values: vec![0.0; n],
            },
            _ => PairMap::Sparse(HashMap::new()),
        }
    }

    fn entry(&mut self, g: usize, p: usize) -> &mut f64 {
        match self {
            PairMap::Dense { cols, values } => &mut values[g * *cols + p],
            PairMap::Sparse(m) => m.entry((g, p)).or_insert(0.0),
        }
    }

    fn get(&self, g: usize, p: usize) -> f64 {
        match self {
            PairMap::Dense { cols, values } => values[g * cols + p],
            PairMap::Sparse(m) => m.get(&(g, p)).copied().unwrap_or(0.0),
        }
    }

    /// Applies `f` to every stored pair (in the dense case, every pair).
    fn for_each_mut(&mut self, mut f: impl FnMut(usize, usize, &mut f64)) {
        match self {
            PairMap::Dense { cols, values } => {
                for (k, v) in values.iter_mut().enumerate() {
                    f(k / *cols, k % *cols, v);
                }
            }
            PairMap::Sparse(m) => {
                for (&(g, p), v) in m.iter_mut() {
                    f(g, p, v);
                }
            }
        }
    }
}

/// Combines sequences as TrackEval does: counts summed, AssA/AssRe/AssPr and LocA weighted by
/// each sequence's TP, then the detection figures and HOTA recomputed (not a mean of scores).
pub fn combine(results: &[&HotaResult]) -> HotaResult {
    let mut res = HotaResult::zeros();
    for r in results {
        for a in 0..NUM_ALPHAS {
            res.tp[a] += r.tp[a];
            res.fn_[a] += r.fn_[a];
            res.fp[a] += r.fp[a];
        }
    }
    for a in 0..NUM_ALPHAS {
        let (mut aa, mut ar, mut ap, mut la) = (0.0, 0.0, 0.0, 0.0);
        for r in results {
            aa += r.ass_a[a] * r.tp[a];
            ar += r.ass_re[a] * r.tp[a];
            ap += r.ass_pr[a] * r.tp[a];
            la += r.loc_a[a] * r.tp[a];
        }
        res.ass_a[a] = aa / res.tp[a].max(1.0);
        res.ass_re[a] = ar / res.tp[a].max(1.0);
        res.ass_pr[a] = ap / res.tp[a].max(1.0);
        res.loc_a[a] = la.max(1e-10) / res.tp[a].max(1e-10);
    }
    res.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(gt: &[usize], pred: &[usize], sim: &[f64]) -> HotaFrame {
        HotaFrame::new(gt, pred, sim)
    }

    #[test]
    fn alphas_match_numpy_arange() {
        let a = alphas();
        assert_eq!(a[0], 0.05);
        assert_eq!(a[2], 0.15000000000000002);
        assert_eq!(a[18], 0.9500000000000001);
    }

    #[test]
    fn perfect_tracking_scores_one() {
        let seq = HotaSequence {
            frames: (0..5)
                .map(|_| frame(&[0, 1], &[1, 0], &[0.0, 1.0, 1.0, 0.0]))
                .collect(),
            num_gt_ids: 2,
            num_pred_ids: 2,
        };
        let r = eval_sequence(&seq);
        assert!((mean(&r.hota) - 1.0).abs() < 1e-12);
        assert_eq!(r.tp, [10.0; NUM_ALPHAS]);
    }

    #[test]
    fn an_id_switch_halves_association() {
        // One gt id followed by pred 0 for two frames, then pred 1 for two frames.
        let seq = HotaSequence {
            frames: vec![
                frame(&[0], &[0], &[1.0]),
                frame(&[0], &[0], &[1.0]),
                frame(&[0], &[1], &[1.0]),
                frame(&[0], &[1], &[1.0]),
            ],
            num_gt_ids: 1,
            num_pred_ids: 2,
        };
        let r = eval_sequence(&seq);
        // Each pair: m = 2, gc = 4, pc = 2 -> A = 2 / 4; AssA = (2*0.5 + 2*0.5) / 4 = 0.5.
        assert!((r.ass_a[0] - 0.5).abs() < 1e-12);
        assert!((r.det_a[0] - 1.0).abs() < 1e-12);
        assert!((r.hota[0] - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn thresholds_and_empty_sides() {
        let seq = HotaSequence {
            frames: vec![
                frame(&[0], &[0], &[0.5]),
                frame(&[], &[0], &[]),
                frame(&[0], &[], &[]),
            ],
            num_gt_ids: 1,
            num_pred_ids: 1,
        };
        let r = eval_sequence(&seq);
        // alpha <= 0.5 (indices 0..=9) accept the match.
        assert_eq!(r.tp[9], 1.0);
        assert_eq!(r.tp[10], 0.0);
        assert_eq!(r.fp[0], 1.0);
        assert_eq!(r.fn_[0], 1.0);
        assert_eq!(r.fp[10], 2.0);
        assert!((r.loc_a[0] - 0.5).abs() < 1e-12);

        let empty_pred = HotaSequence {
            frames: vec![frame(&[0], &[], &[])],
            num_gt_ids: 1,
            num_pred_ids: 0,
        };
        let r = eval_sequence(&empty_pred);
        assert_eq!(r.fn_, [1.0; NUM_ALPHAS]);
        assert_eq!(r.loc_a, [1.0; NUM_ALPHAS]);
        assert_eq!(mean(&r.hota), 0.0);
    }

    #[test]
    fn combining_one_sequence_is_identity_and_counts_add() {
        let seq = HotaSequence {
            frames: vec![frame(&[0, 1], &[0], &[0.7, 0.2])],
            num_gt_ids: 2,
            num_pred_ids: 1,
        };
        let r = eval_sequence(&seq);
        let c = combine(&[&r]);
        for a in 0..NUM_ALPHAS {
            assert!((c.hota[a] - r.hota[a]).abs() < 1e-12);
            assert!((c.loc_a[a] - r.loc_a[a]).abs() < 1e-12);
        }
        let c2 = combine(&[&r, &r]);
        assert_eq!(c2.tp[0], 2.0 * r.tp[0]);
        assert!((c2.det_a[0] - r.det_a[0]).abs() < 1e-12);
    }
}
