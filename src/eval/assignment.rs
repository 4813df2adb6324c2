//! Rectangular linear assignment (the Hungarian method with potentials and shortest augmenting
//! paths, Kuhn 1955 / Munkres 1957 / Jonker-Volgenant 1987), O(n^2 m) for n <= m.

/// Pairs (row, column) maximising the total score, one per row when rows <= columns, else one
/// per column; sorted by row. `score` is row-major, `rows x cols`, finite values.
pub fn max_weight_assignment(score: &[f64], rows: usize, cols: usize) -> Vec<(usize, usize)> {
    assert_eq!(score.len(), rows * cols, "score matrix size mismatch");
    if rows == 0 || cols == 0 {
        return Vec::new();
    }
    // Minimise cost = -score over the orientation with n <= m.
    let transposed = rows > cols;
    let (n, m) = if transposed {
        (cols, rows)
    } else {
        (rows, cols)
    };
    // Cost = -score, laid out n x m.
    let cost: Vec<f64> = if transposed {
        (0..n)
            .flat_map(|i| (0..m).map(move |j| -score[j * cols + i]))
            .collect()
    } else {
        score.iter().map(|s| -s).collect()
    };
    // 1-based arrays; index 0 is the virtual start column.
    let mut u = vec![0.0f64; n + 1];
    let mut v = vec![0.0f64; m + 1];
    let mut row_of_col = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    let mut min_reduced = vec![0.0f64; m + 1];
    let mut used = vec![false; m + 1];
    for i in 1..=n {
        row_of_col[0] = i;
        let mut j0 = 0usize;
        min_reduced.iter_mut().for_each(|x| *x = f64::INFINITY);
        used.iter_mut().for_each(|x| *x = false);
        loop {
            used[j0] = true;
            let i0 = row_of_col[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0usize;
            let cost_row = &cost[(i0 - 1) * m..i0 * m];
            let u_i0 = u[i0];
            for j in 1..=m {
                if used[j] {
                    continue;
                }
                let reduced = cost_row[j - 1] - u_i0 - v[j];
                if reduced < min_reduced[j] {
                    min_reduced[j] = reduced;
                    way[j] = j0;
                }
                if min_reduced[j] < delta {
                    delta = min_reduced[j];
                    j1 = j;
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[row_of_col[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_reduced[j] -= delta;
                }
            }
            j0 = j1;
            if row_of_col[j0] == 0 {
                break;
            }
        }
        // Augment along the path back to the start column.
        loop {
            let j1 = way[j0];
            row_of_col[j0] = row_of_col[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut pairs: Vec<(usize, usize)> = (1..=m)
        .filter(|&j| row_of_col[j] != 0)
        .map(|j| {
            let (i, j) = (row_of_col[j] - 1, j - 1);
            if transposed {
                (j, i)
            } else {
                (i, j)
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
