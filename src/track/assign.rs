//! Minimum-cost assignment with a cost limit (the Hungarian method, Kuhn 1955, in the
//! shortest-augmenting-path form with potentials, O(n^3)).
//!
//! As `lap.lapjv(..., extend_cost=True, cost_limit=L)` used by ByteTrack: every row and every
//! column may also stay unassigned at cost `L / 2`, so a pair is only assigned when its cost is
//! below `L`, and the total cost of assigned pairs plus `L / 2` per unassigned row and column
//! is minimal. Entries that are `None` (gated out) are never assigned.

/// Cost used for forbidden pairs inside the padded square problem.
const FORBIDDEN: f64 = 1e18;

/// The optimal pairs `(row, col)`, in increasing row order, of a `rows x cols` row-major cost
/// matrix whose `None` entries are forbidden, keeping only pairs whose cost is `< limit`.
pub fn assign(costs: &[Option<f64>], rows: usize, cols: usize, limit: f64) -> Vec<(usize, usize)> {
    assert_eq!(costs.len(), rows * cols, "cost matrix size");
    if rows == 0 || cols == 0 {
        return Vec::new();
    }
    let n = rows + cols;
    let half = limit / 2.0;
    // Padded square matrix: [C | diag(L/2)] over [diag(L/2) | 0].
    let cost = |i: usize, j: usize| -> f64 {
        match (i < rows, j < cols) {
            (true, true) => match costs[i * cols + j] {
                Some(c) if c.is_finite() && c < limit => c,
                _ => FORBIDDEN,
            },
            (true, false) => {
                if j - cols == i {
                    half
                } else {
                    FORBIDDEN
                }
            }
            (false, true) => {
                if i - rows == j {
                    half
                } else {
                    FORBIDDEN
                }
            }
            (false, false) => 0.0,
        }
    };
    let matched = hungarian_square(n, cost);
    let mut out: Vec<(usize, usize)> = matched
        .into_iter()
        .enumerate()
        .filter(|&(i, j)| i < rows && j < cols && cost(i, j) < FORBIDDEN)
        .collect();
    out.sort_unstable();
    out
}

/// Column of each row in a minimum-cost perfect matching of an `n x n` matrix.
fn hungarian_square(n: usize, cost: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    // 1-based arrays as in the classic formulation; index 0 is the virtual start column.
    let mut u = vec![0.0f64; n + 1];
    let mut v = vec![0.0f64; n + 1];
    let mut p = vec![0usize; n + 1]; // p[j]: row matched to column j
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0usize;
        let mut minv = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0usize;
            for j in 1..=n {
                if !used[j] {
                    let cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut row_to_col = vec![0usize; n];
    for j in 1..=n {
        if p[j] > 0 {
            row_to_col[p[j] - 1] = j - 1;
        }
    }
    row_to_col
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn picks_the_cheapest_matching() {
        // Greedy would take (0, 0) = 1 and then (1, 1) = 10; optimal is 2 + 2.
        let c = [Some(1.0), Some(2.0), Some(2.0), Some(10.0)];
        assert_eq!(assign(&c, 2, 2, 100.0), vec![(0, 1), (1, 0)]);
    }

    #[test]
    fn respects_the_limit_and_forbidden_pairs() {
        let c = [Some(0.9), None, Some(0.1), Some(0.2)];
        // (0, 0) costs more than the limit, so row 0 stays unassigned.
        assert_eq!(assign(&c, 2, 2, 0.5), vec![(1, 0)]);
        assert_eq!(assign(&c, 2, 2, 2.0), vec![(0, 0), (1, 1)]);
        assert!(assign(&[None; 6], 2, 3, 1.0).is_empty());
        assert!(assign(&[], 0, 3, 1.0).is_empty());
    }

    fn brute_force(c: &[Option<f64>], rows: usize, cols: usize, limit: f64) -> f64 {
        // Cheapest total over all partial matchings (with L/2 per unassigned row and column).
        fn rec(
            r: usize,
            used: &mut Vec<bool>,
            c: &[Option<f64>],
            rows: usize,
            cols: usize,
            limit: f64,
        ) -> f64 {
            if r == rows {
                let free = used.iter().filter(|u| !**u).count();
                return free as f64 * limit / 2.0;
            }
            let mut best = limit / 2.0 + rec(r + 1, used, c, rows, cols, limit);
            for j in 0..cols {
                if let Some(v) = c[r * cols + j] {
                    if !used[j] && v < limit {
                        used[j] = true;
                        best = best.min(v + rec(r + 1, used, c, rows, cols, limit));
                        used[j] = false;
                    }
                }
            }
            best
        }
        rec(0, &mut vec![false; cols], c, rows, cols, limit)
    }

    proptest! {
        #[test]
        fn matches_brute_force(
            rows in 0usize..5,
            cols in 0usize..5,
            vals in proptest::collection::vec(proptest::option::weighted(0.8, 0.0..1.0f64), 25),
        ) {
            let c: Vec<Option<f64>> = vals[..rows * cols].to_vec();
            let limit = 0.7;
            let pairs = assign(&c, rows, cols, limit);
            let mut seen_c = vec![false; cols];
            let mut total = 0.0;
            for &(i, j) in &pairs {
                prop_assert!(!seen_c[j]);
                seen_c[j] = true;
                total += c[i * cols + j].unwrap();
            }
            total += (rows + cols - 2 * pairs.len()) as f64 * limit / 2.0;
            prop_assert!((total - brute_force(&c, rows, cols, limit)).abs() < 1e-9);
        }
    }
}
