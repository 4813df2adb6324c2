//! Rectangular linear assignment by shortest augmenting paths (Jonker-Volgenant 1987, in the
//! form Crouse 2016 describes for rectangular problems), with the same scan order and
//! tie-breaking as `scipy.optimize.linear_sum_assignment`: the problem is transposed when it
//! has more rows than columns; rows are augmented in order; each search scans the remaining
//! columns from the last one backwards, and on equal reduced cost prefers a column that is not
//! yet assigned. With exact ties (two predictions at the same position with the same
//! identity), any other choice can change HOTA, so the official evaluator's choice is kept.

/// Pairs (row, column) maximising the total score, one per row when rows <= columns, else one
/// per column; sorted by row. `score` is row-major, `rows x cols`, finite values.
pub fn max_weight_assignment(score: &[f64], rows: usize, cols: usize) -> Vec<(usize, usize)> {
    assert_eq!(score.len(), rows * cols, "score matrix size mismatch");
    if rows == 0 || cols == 0 {
        return Vec::new();
    }
    // Minimise cost = -score over the orientation with nr <= nc.
    let transposed = rows > cols;
    let (nr, nc) = if transposed {
        (cols, rows)
    } else {
        (rows, cols)
    };
    let cost: Vec<f64> = if transposed {
        (0..nr)
            .flat_map(|i| (0..nc).map(move |j| -score[j * cols + i]))
            .collect()
    } else {
        score.iter().map(|s| -s).collect()
    };
    const NONE: usize = usize::MAX;
    let mut u = vec![0.0f64; nr];
    let mut v = vec![0.0f64; nc];
    let mut path = vec![NONE; nc];
    let mut col4row = vec![NONE; nr];
    let mut row4col = vec![NONE; nc];
    let mut shortest = vec![f64::INFINITY; nc];
    let mut sr = vec![false; nr];
    let mut sc = vec![false; nc];
    let mut remaining = vec![0usize; nc];
    for cur_row in 0..nr {
        // Dijkstra-like search for the shortest augmenting path from cur_row.
        let mut min_val = 0.0f64;
        let mut i = cur_row;
        for (it, r) in remaining.iter_mut().enumerate() {
            *r = nc - it - 1;
        }
        let mut num_remaining = nc;
        sr.iter_mut().for_each(|x| *x = false);
        sc.iter_mut().for_each(|x| *x = false);
        shortest.iter_mut().for_each(|x| *x = f64::INFINITY);
        let sink = loop {
            sr[i] = true;
            let mut index = NONE;
            let mut lowest = f64::INFINITY;
            let row = &cost[i * nc..(i + 1) * nc];
            for (it, &j) in remaining[..num_remaining].iter().enumerate() {
                let r = min_val + row[j] - u[i] - v[j];
                if r < shortest[j] {
                    path[j] = i;
                    shortest[j] = r;
                }
                if shortest[j] < lowest || (shortest[j] == lowest && row4col[j] == NONE) {
                    lowest = shortest[j];
                    index = it;
                }
            }
            min_val = lowest;
            if index == NONE {
                // Only with infinite costs, which finite scores exclude.
                unreachable!("assignment infeasible with finite scores");
            }
            let j = remaining[index];
            sc[j] = true;
            num_remaining -= 1;
            remaining[index] = remaining[num_remaining];
            if row4col[j] == NONE {
                break j;
            }
            i = row4col[j];
        };
        // Dual update.
        u[cur_row] += min_val;
        for r in 0..nr {
            if sr[r] && r != cur_row {
                u[r] += min_val - shortest[col4row[r]];
            }
        }
        for c in 0..nc {
            if sc[c] {
                v[c] -= min_val - shortest[c];
            }
        }
        // Augment along the path.
        let mut j = sink;
        loop {
            let r = path[j];
            row4col[j] = r;
            std::mem::swap(&mut col4row[r], &mut j);
            if r == cur_row {
                break;
            }
        }
    }
    let mut pairs: Vec<(usize, usize)> = (0..nr)
        .map(|r| {
            if transposed {
                (col4row[r], r)
            } else {
                (r, col4row[r])
            }
        })
        .collect();
    pairs.sort_unstable();
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn total(score: &[f64], cols: usize, pairs: &[(usize, usize)]) -> f64 {
        pairs.iter().map(|&(i, j)| score[i * cols + j]).sum()
    }

    /// Best total by trying every injective map (small sizes only).
    fn brute_force(score: &[f64], rows: usize, cols: usize) -> f64 {
        fn rec(score: &[f64], rows: usize, cols: usize, i: usize, used: &mut Vec<bool>) -> f64 {
            if i == rows {
                return 0.0;
            }
            let mut best = f64::NEG_INFINITY;
            let mut any = false;
            for j in 0..cols {
                if !used[j] {
                    any = true;
                    used[j] = true;
                    best = best.max(score[i * cols + j] + rec(score, rows, cols, i + 1, used));
                    used[j] = false;
                }
            }
            if !any {
                // More rows than columns: this row stays unassigned.
                return rec(score, rows, cols, i + 1, used);
            }
            // A row may also stay unassigned when rows > cols.
            if rows > cols {
                best = best.max(rec(score, rows, cols, i + 1, used));
            }
            best
        }
        rec(score, rows, cols, 0, &mut vec![false; cols])
    }

    #[test]
    fn known_square_case() {
        let s = [1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 3.0, 6.0, 9.0];
        let p = max_weight_assignment(&s, 3, 3);
        assert_eq!(total(&s, 3, &p), 1.0 + 4.0 + 9.0);
        assert_eq!(p.len(), 3);
    }

    proptest! {
        #[test]
        fn matches_brute_force(rows in 1usize..6, cols in 1usize..6, seed in 0u64..10_000) {
            let mut r = crate::rng::Rng::new(seed);
            let s: Vec<f64> = (0..rows * cols).map(|_| if r.chance(0.3) { 0.0 } else { r.uniform() }).collect();
            let p = max_weight_assignment(&s, rows, cols);
            prop_assert_eq!(p.len(), rows.min(cols));
            let mut rs: Vec<usize> = p.iter().map(|x| x.0).collect();
            let mut cs: Vec<usize> = p.iter().map(|x| x.1).collect();
            rs.dedup(); cs.sort(); cs.dedup();
            prop_assert_eq!(rs.len(), p.len());
            prop_assert_eq!(cs.len(), p.len());
            let best = brute_force(&s, rows, cols);
            prop_assert!((total(&s, cols, &p) - best).abs() < 1e-9);
        }
    }
}
