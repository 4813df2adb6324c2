//! Constant-velocity Kalman filter maths, stateless (SORT, Bewley et al. 2016; ByteTrack,
//! Zhang et al. 2022).
//!
//! A state of `N = 2 D` numbers holds `D` positions followed by their `D` velocities. The
//! motion model is constant velocity with white-noise acceleration: over `dt` seconds the
//! positions move by `dt` times the velocities and each position `i` picks up the process noise
//! of an acceleration with standard deviation `accel_std[i]` (the discrete white-noise
//! acceleration model). Measurements observe the first `M` positions directly.
//!
//! Two models use it: the athlete on the pitch ([`PitchKalman`]: x, y, vx, vy in metres and
//! m/s) and the box in the image ([`ImageKalman`]: centre x, bottom y, height, aspect and their
//! rates, in pixels and pixels per second, as SORT / ByteTrack).

use nalgebra::{SMatrix, SVector};

/// A Gaussian state estimate: mean and covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanState<const N: usize> {
    pub mean: SVector<f64, N>,
    pub cov: SMatrix<f64, N, N>,
}

/// A direct measurement of the first `M` state entries with its noise covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<const M: usize> {
    pub value: SVector<f64, M>,
    pub cov: SMatrix<f64, M, M>,
}

/// Pitch state: [x_m, y_m, vx_mps, vy_mps].
pub type PitchKalman = KalmanState<4>;
/// Image state: [cx_px, bottom_px, h_px, aspect, and their rates per second].
pub type ImageKalman = KalmanState<8>;

impl<const N: usize> KalmanState<N> {
    /// A state at `positions` (the first `N / 2` entries; the rest zero velocity) with
    /// independent standard deviations per entry.
    pub fn new(positions: &[f64], std: &[f64]) -> Self {
        let mut mean = SVector::<f64, N>::zeros();
        for (m, p) in mean.iter_mut().zip(positions) {
            *m = *p;
        }
        let mut cov = SMatrix::<f64, N, N>::zeros();
        for (i, s) in std.iter().enumerate().take(N) {
            cov[(i, i)] = s * s;
        }
        KalmanState { mean, cov }
    }

    /// Position entry `i` (`i < N / 2`).
    pub fn position(&self, i: usize) -> f64 {
        self.mean[i]
    }

    /// Velocity of position entry `i` (`i < N / 2`).
    pub fn velocity(&self, i: usize) -> f64 {
        self.mean[N / 2 + i]
    }
}

/// The state `dt_s` seconds later under constant velocity; `accel_std[i]` is the standard
/// deviation of the (white) acceleration of position `i`, in its unit per second squared.
pub fn predict<const N: usize>(
    state: &KalmanState<N>,
    dt_s: f64,
    accel_std: &[f64],
) -> KalmanState<N> {
    let d = N / 2;
    let mut f = SMatrix::<f64, N, N>::identity();
    for i in 0..d {
        f[(i, d + i)] = dt_s;
    }
    let mut q = SMatrix::<f64, N, N>::zeros();
    for (i, s) in accel_std.iter().enumerate().take(d) {
        let s2 = s * s;
        q[(i, i)] = s2 * dt_s.powi(4) / 4.0;
        q[(i, d + i)] = s2 * dt_s.powi(3) / 2.0;
        q[(d + i, i)] = s2 * dt_s.powi(3) / 2.0;
        q[(d + i, d + i)] = s2 * dt_s * dt_s;
    }
    KalmanState {
        mean: f * state.mean,
        cov: f * state.cov * f.transpose() + q,
    }
}

/// The state after observing `z` (a direct measurement of the first `M` entries). A singular
/// innovation covariance (not possible with a positive measurement noise) leaves the state as
/// it was.
pub fn update<const N: usize, const M: usize>(
    state: &KalmanState<N>,
    z: &Measurement<M>,
) -> KalmanState<N> {
    let mut h = SMatrix::<f64, M, N>::zeros();
    for i in 0..M {
        h[(i, i)] = 1.0;
    }
    let s = h * state.cov * h.transpose() + z.cov;
    let Some(s_inv) = s.try_inverse() else {
        return *state;
    };
    let k = state.cov * h.transpose() * s_inv;
    let innovation = z.value - h * state.mean;
    let i_kh = SMatrix::<f64, N, N>::identity() - k * h;
    // Joseph form: stays symmetric positive semi-definite.
    let cov = i_kh * state.cov * i_kh.transpose() + k * z.cov * k.transpose();
    KalmanState {
        mean: state.mean + k * innovation,
        cov: (cov + cov.transpose()) * 0.5,
    }
}

/// Squared Mahalanobis distance of a measurement of the first `M` entries from the state.
pub fn mahalanobis2<const N: usize, const M: usize>(
    state: &KalmanState<N>,
    z: &Measurement<M>,
) -> Option<f64> {
    let mut h = SMatrix::<f64, M, N>::zeros();
    for i in 0..M {
        h[(i, i)] = 1.0;
    }
    let s = h * state.cov * h.transpose() + z.cov;
    let s_inv = s.try_inverse()?;
    let r = z.value - h * state.mean;
    Some((r.transpose() * s_inv * r)[(0, 0)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn predict_moves_by_velocity_and_grows_covariance() {
        let mut s = PitchKalman::new(&[1.0, 2.0], &[0.5, 0.5, 1.0, 1.0]);
        s.mean[2] = 3.0;
        s.mean[3] = -1.0;
        let p = predict(&s, 0.5, &[2.0, 2.0]);
        assert!((p.mean[0] - 2.5).abs() < 1e-12);
        assert!((p.mean[1] - 1.5).abs() < 1e-12);
        assert_eq!(p.mean[2], 3.0);
        // var x = 0.25 + dt^2 * 1 + 4 * dt^4 / 4 = 0.25 + 0.25 + 0.0625
        assert!((p.cov[(0, 0)] - 0.5625).abs() < 1e-12);
        // cov(x, vx) = dt * 1 + 4 * dt^3 / 2 = 0.5 + 0.25
        assert!((p.cov[(0, 2)] - 0.75).abs() < 1e-12);
        // var vx = 1 + 4 * dt^2 = 2
        assert!((p.cov[(2, 2)] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn update_is_the_precision_weighted_mean() {
        // Prior variance 1, measurement variance 1: the posterior sits halfway, variance 1/2.
        let s = PitchKalman::new(&[0.0, 0.0], &[1.0, 1.0, 1.0, 1.0]);
        let z = Measurement {
            value: Vector2::new(2.0, -4.0),
            cov: Matrix2::identity(),
        };
        let u = update(&s, &z);
        assert!((u.mean[0] - 1.0).abs() < 1e-12);
        assert!((u.mean[1] + 2.0).abs() < 1e-12);
        assert!((u.cov[(0, 0)] - 0.5).abs() < 1e-12);
        // Uncorrelated velocity is untouched.
        assert_eq!(u.mean[2], 0.0);
        assert!((u.cov[(2, 2)] - 1.0).abs() < 1e-12);
        assert!((mahalanobis2(&s, &z).unwrap() - 10.0).abs() < 1e-12);
    }

    #[test]
    fn repeated_updates_recover_a_constant_velocity() {
        let mut s = PitchKalman::new(&[0.0, 0.0], &[1.0, 1.0, 5.0, 5.0]);
        let dt = 0.04;
        for k in 1..=100 {
            s = predict(&s, dt, &[1.0, 1.0]);
            let t = k as f64 * dt;
            let z = Measurement {
                value: Vector2::new(3.0 * t, -2.0 * t),
                cov: Matrix2::identity() * 0.01,
            };
            s = update(&s, &z);
        }
        assert!((s.velocity(0) - 3.0).abs() < 0.05, "{}", s.velocity(0));
        assert!((s.velocity(1) + 2.0).abs() < 0.05, "{}", s.velocity(1));
    }
}
