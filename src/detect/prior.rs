//! The expected height of a standing person, in pixels, at each image position.
//!
//! With a calibrated camera the height is measured, not guessed: the ground point under a
//! pixel is lifted by the person height and projected back; the result is tabulated on a
//! coarse grid and read bilinearly. Without a camera, the height is regressed on the bottom row
//! of the blobs that look like single upright people (Theil-Sen slope, upper-quartile
//! intercept): in a
//! wide broadcast shot person height in pixels grows about linearly with the image row.

use crate::geom::{Camera, WorldPoint};

/// Grid spacing of the camera table, pixels.
const GRID_PX: f64 = 24.0;

/// Expected person height in pixels over the image.
#[derive(Debug, Clone, PartialEq)]
pub enum HeightPrior {
    /// From the camera: a table of heights on a `GRID_PX` grid (NaN above the horizon).
    Camera {
        cols: usize,
        rows: usize,
        heights_px: Vec<f64>,
    },
    /// From blob statistics: height = intercept + slope * bottom row.
    Linear { intercept_px: f64, slope: f64 },
    /// Nothing known: any height in the detector's absolute bounds.
    Unknown,
}

impl HeightPrior {
    /// Tabulates the projected height of a `person_height_m` person standing on the ground
    /// point under each grid node.
    pub fn from_camera(cam: &Camera, width: u32, height: u32, person_height_m: f64) -> Self {
        let cols = (width as f64 / GRID_PX).ceil() as usize + 1;
        let rows = (height as f64 / GRID_PX).ceil() as usize + 1;
        let mut heights_px = Vec::with_capacity(cols * rows);
        for j in 0..rows {
            for i in 0..cols {
                let (u, v) = (i as f64 * GRID_PX, j as f64 * GRID_PX);
                let h = cam
                    .pixel_to_ground(u, v)
                    .and_then(|(x, y)| cam.project(WorldPoint::new(x, y, -person_height_m)))
                    .map(|head| v - head.y_px)
                    .filter(|h| h.is_finite() && *h > 0.5)
                    .unwrap_or(f64::NAN);
                heights_px.push(h);
            }
        }
        HeightPrior::Camera {
            cols,
            rows,
            heights_px,
        }
    }

    /// Fits height against bottom row on (bottom_y, height) samples of single-person blobs.
    /// The line passes through the upper quartile of the heights about the slope, not their
    /// median: blobs that are pieces of a person (a torso whose legs were lost) are shorter,
    /// never taller. Fewer than `min_samples` samples give [`HeightPrior::Unknown`]; a fit
    /// whose slope is negative (people nearer the top bigger: not a broadcast view) is flat.
    pub fn from_samples(samples: &[(f64, f64)], min_samples: usize) -> Self {
        if samples.len() < min_samples.max(2) {
            return HeightPrior::Unknown;
        }
        let mut slopes = Vec::new();
        // Pairs of a bounded subset: Theil-Sen is quadratic.
        let step = (samples.len() / 60).max(1);
        let sub: Vec<(f64, f64)> = samples.iter().step_by(step).copied().collect();
        for (i, a) in sub.iter().enumerate() {
            for b in &sub[i + 1..] {
                let dy = b.0 - a.0;
                if dy.abs() >= 8.0 {
                    slopes.push((b.1 - a.1) / dy);
                }
            }
        }
        let mut heights: Vec<f64> = samples.iter().map(|s| s.1).collect();
        let upper_h = quantile(&mut heights, 0.75);
        let slope = if slopes.len() >= 3 {
            median(&mut slopes).clamp(0.0, 0.5)
        } else {
            0.0
        };
        let mut intercepts: Vec<f64> = samples.iter().map(|s| s.1 - slope * s.0).collect();
        let intercept = if slope > 0.0 {
            quantile(&mut intercepts, 0.75)
        } else {
            upper_h
        };
        HeightPrior::Linear {
            intercept_px: intercept,
            slope,
        }
    }

    /// Expected height at pixel (u, v) (v = the feet's row); `None` where unknown (above the
    /// horizon, or no prior).
    pub fn height_px(&self, u: f64, v: f64) -> Option<f64> {
        match self {
            HeightPrior::Camera {
                cols,
                rows,
                heights_px,
            } => {
                let gx = (u / GRID_PX).clamp(0.0, (*cols - 1) as f64);
                let gy = (v / GRID_PX).clamp(0.0, (*rows - 1) as f64);
                let (i0, j0) = (gx.floor() as usize, gy.floor() as usize);
                let (i1, j1) = ((i0 + 1).min(cols - 1), (j0 + 1).min(rows - 1));
                let (fx, fy) = (gx - i0 as f64, gy - j0 as f64);
                let at = |i: usize, j: usize| heights_px[j * cols + i];
                let h = (1.0 - fy) * ((1.0 - fx) * at(i0, j0) + fx * at(i1, j0))
                    + fy * ((1.0 - fx) * at(i0, j1) + fx * at(i1, j1));
                h.is_finite().then_some(h)
            }
            HeightPrior::Linear {
                intercept_px,
                slope,
            } => {
                let h = intercept_px + slope * v;
                (h > 1.0).then_some(h)
            }
            HeightPrior::Unknown => None,
        }
    }
}

/// The value at rank round((n - 1) q) (NaN for no values); reorders `v`.
pub(crate) fn quantile(v: &mut [f64], q: f64) -> f64 {
    match v.len() {
        0 => f64::NAN,
        n => {
            let k = (((n - 1) as f64) * q.clamp(0.0, 1.0)).round() as usize;
            *v.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
        }
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_fit_recovers_a_line_despite_outliers() {
        let mut s: Vec<(f64, f64)> = (0..40)
            .map(|i| {
                let y = 200.0 + 20.0 * i as f64;
                (y, 10.0 + 0.1 * y)
            })
            .collect();
        s.push((500.0, 300.0));
        s.push((900.0, 5.0));
        let p = HeightPrior::from_samples(&s, 5);
        let h = p.height_px(0.0, 600.0).unwrap();
        assert!((h - 70.0).abs() < 1.0, "{h}");
        // Pieces (half heights) below the line do not pull it down.
        let mut with_pieces = s.clone();
        with_pieces.extend((0..10).map(|i| {
            let y = 210.0 + 40.0 * i as f64;
            (y, 0.5 * (10.0 + 0.1 * y))
        }));
        let q = HeightPrior::from_samples(&with_pieces, 5);
        let hq = q.height_px(0.0, 600.0).unwrap();
        assert!((hq - 70.0).abs() < 2.0, "{hq}");
    }

    #[test]
    fn too_few_samples_give_unknown() {
        assert_eq!(
            HeightPrior::from_samples(&[(1.0, 2.0)], 5),
            HeightPrior::Unknown
        );
        assert_eq!(HeightPrior::Unknown.height_px(1.0, 1.0), None);
    }

    #[test]
    fn camera_prior_grows_towards_the_camera() {
        let pos = [0.0, 55.0, -20.0];
        let (pan, tilt) = crate::geom::look_at_angles(pos, [0.0, 0.0]);
        let cam = Camera::with_angles(pan, tilt, 0.0, 2000.0, [960.0, 540.0], pos);
        let p = HeightPrior::from_camera(&cam, 1920, 1080, 1.8);
        let far = p.height_px(960.0, 300.0).unwrap();
        let near = p.height_px(960.0, 900.0).unwrap();
        assert!(near > far && far > 5.0, "{far} {near}");
        // Against a direct projection at a grid node.
        let (x, y) = cam.pixel_to_ground(960.0, 480.0).unwrap();
        let head = cam.project(WorldPoint::new(x, y, -1.8)).unwrap();
        let direct = 480.0 - head.y_px;
        assert!((p.height_px(960.0, 480.0).unwrap() - direct).abs() < 1e-6);
    }
}
