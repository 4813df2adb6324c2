//! A small dense Levenberg-Marquardt solver with iteratively reweighted (Huber) residuals and a
//! forward-difference Jacobian, for the handful of camera parameters the calibration moves.
//! (Moré, "The Levenberg-Marquardt algorithm: implementation and theory", 1978; Huber weights
//! as in Zhang, "Parameter estimation techniques", 1997.)

use nalgebra::{DMatrix, DVector};

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub struct LmParams {
    /// Maximum accepted-or-rejected steps.
    pub max_iterations: usize,
    /// Huber threshold on a residual component, in the residuals' unit; `f64::INFINITY` for
    /// plain least squares.
    pub huber: f64,
    /// Stop when the relative cost decrease of an accepted step is below this.
    pub rel_tol: f64,
}

impl Default for LmParams {
    fn default() -> Self {
        LmParams {
            max_iterations: 40,
            huber: 4.0,
            rel_tol: 1e-7,
        }
    }
}

/// Robust cost of a residual vector: sum of Huber losses.
pub fn huber_cost(r: &[f64], delta: f64) -> f64 {
    r.iter()
        .map(|&v| {
            let a = v.abs();
            if a <= delta {
                0.5 * v * v
            } else {
                delta * (a - 0.5 * delta)
            }
        })
        .sum()
}

/// Minimises the Huber cost of `residuals(x)` over `x` starting from `x0`. `steps[i]` is the
/// finite-difference step of parameter i. Returns the best parameters and their cost.
pub fn minimise<F>(x0: &[f64], steps: &[f64], p: &LmParams, mut residuals: F) -> (Vec<f64>, f64)
where
    F: FnMut(&[f64], &mut Vec<f64>),
{
    let n = x0.len();
    let mut x = x0.to_vec();
    let mut r = Vec::new();
    residuals(&x, &mut r);
    let m = r.len();
    let mut cost = huber_cost(&r, p.huber);
    if m == 0 || !cost.is_finite() {
        return (x, cost);
    }
    let mut lambda = 1e-3;
    let mut rp = Vec::with_capacity(m);
    let mut jac = DMatrix::<f64>::zeros(m, n);
    let mut xt = x.clone();
    for _ in 0..p.max_iterations {
        // Jacobian by forward differences.
        for j in 0..n {
            xt.copy_from_slice(&x);
            xt[j] += steps[j];
            residuals(&xt, &mut rp);
            if rp.len() != m {
                return (x, cost);
            }
            for i in 0..m {
                jac[(i, j)] = (rp[i] - r[i]) / steps[j];
            }
        }
        // Huber weights (IRLS).
        let w: Vec<f64> = r
            .iter()
            .map(|&v| {
                let a = v.abs();
                if a <= p.huber {
                    1.0
                } else {
                    p.huber / a
                }
            })
            .collect();
        let mut jtj = DMatrix::<f64>::zeros(n, n);
        let mut jtr = DVector::<f64>::zeros(n);
        for i in 0..m {
            for a in 0..n {
                let ja = jac[(i, a)] * w[i];
                if ja == 0.0 {
                    continue;
                }
                jtr[a] += ja * r[i];
                for b in a..n {
                    jtj[(a, b)] += ja * jac[(i, b)];
                }
            }
        }
        for a in 0..n {
            for b in 0..a {
                jtj[(a, b)] = jtj[(b, a)];
            }
        }
        let mut improved = false;
        for _ in 0..8 {
            let mut a = jtj.clone();
            for d in 0..n {
                a[(d, d)] += lambda * (jtj[(d, d)].max(1e-12));
            }
            let Some(chol) = a.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let delta = chol.solve(&(-&jtr));
            for j in 0..n {
                xt[j] = x[j] + delta[j];
            }
            residuals(&xt, &mut rp);
            let new_cost = if rp.len() == m {
                huber_cost(&rp, p.huber)
            } else {
                f64::INFINITY
            };
            if new_cost.is_finite() && new_cost < cost {
                let rel = (cost - new_cost) / cost.max(1e-300);
                x.copy_from_slice(&xt);
                std::mem::swap(&mut r, &mut rp);
                cost = new_cost;
                lambda = (lambda * 0.3).max(1e-9);
                improved = rel > p.rel_tol;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (x, cost)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential_and_resists_an_outlier() {
        let xs: Vec<f64> = (0..30).map(|i| i as f64 * 0.1).collect();
        let mut ys: Vec<f64> = xs.iter().map(|x| 2.0 * (-1.3 * x).exp() + 0.5).collect();
        ys[7] += 5.0;
        let fit = |huber: f64| {
            let p = LmParams {
                huber,
                ..LmParams::default()
            };
            minimise(&[1.0, -0.5, 0.0], &[1e-6; 3], &p, |q, out| {
                out.clear();
                out.extend(
                    xs.iter()
                        .zip(&ys)
                        .map(|(x, y)| q[0] * (q[1] * x).exp() + q[2] - y),
                );
            })
            .0
        };
        // With the Huber loss the outlier pulls with a bounded force: the fit stays within
        // 2% of the truth; plain least squares is pulled much further.
        let robust = fit(0.05);
        let err = |b: &[f64]| (b[0] - 2.0).abs() + (b[1] + 1.3).abs() + (b[2] - 0.5).abs();
        assert!(err(&robust) < 0.03, "{robust:?}");
        let plain = fit(f64::INFINITY);
        assert!(err(&plain) > 5.0 * err(&robust), "{plain:?} vs {robust:?}");
    }
}
