//! A pinhole camera with one radial distortion term, in the parameters the solver moves:
//! pan, tilt, roll (degrees, SoccerNet convention), focal length (pixels, square pixels),
//! position (metres) and k1. The principal point is fixed (the image centre unless known).

use nalgebra::{Matrix3, Vector3};

use crate::geom::{look_at_angles, rotation_from_angles, Camera};

/// The solver's camera parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraParams {
    pub pan_deg: f64,
    pub tilt_deg: f64,
    pub roll_deg: f64,
    pub focal_px: f64,
    pub position_m: [f64; 3],
    /// Second-order radial distortion: the radial factor is 1 + k1 r^2 + O(r^4). Pincushion
    /// (k1 >= 0) is written as SoccerNet `radial_distortion[0]`; barrel (k1 < 0) as the
    /// rational factor (1 + a r^2) / (1 + b r^2) with a = |k1| / 2, b = 3 |k1| / 2
    /// (`radial_distortion[0]` and `[3]`), which equals 1 + k1 r^2 to second order and, unlike
    /// the polynomial, never folds far-off-axis points back into the image (see
    /// [`radial_factor`]).
    pub k1: f64,
    /// Principal point, pixels.
    pub principal_point: [f64; 2],
}

impl CameraParams {
    /// Pan and tilt that point the optical axis from `position_m` at the ground point `target`.
    pub fn looking_at(
        position_m: [f64; 3],
        target: [f64; 2],
        focal_px: f64,
        principal_point: [f64; 2],
    ) -> Self {
        let (pan_deg, tilt_deg) = look_at_angles(position_m, target);
        CameraParams {
            pan_deg,
            tilt_deg,
            roll_deg: 0.0,
            focal_px,
            position_m,
            k1: 0.0,
            principal_point,
        }
    }

    /// The SoccerNet camera (rotation matrix in agreement with the angles).
    pub fn to_camera(&self) -> Camera {
        let mut cam = Camera::with_angles(
            self.pan_deg,
            self.tilt_deg,
            self.roll_deg,
            self.focal_px,
            self.principal_point,
            self.position_m,
        );
        let (a, b) = rational_coefficients(self.k1);
        cam.radial_distortion[0] = a;
        cam.radial_distortion[3] = b;
        cam
    }

    /// The solver parameters of a SoccerNet camera (its mean focal length; the second-order
    /// radial term k1 - k4 is kept, higher orders are dropped).
    pub fn from_camera(cam: &Camera) -> Self {
        CameraParams {
            pan_deg: cam.pan_degrees,
            tilt_deg: cam.tilt_degrees,
            roll_deg: cam.roll_degrees,
            focal_px: 0.5 * (cam.x_focal_length + cam.y_focal_length),
            position_m: cam.position_meters,
            k1: cam.radial_distortion[0] - cam.radial_distortion[3],
            principal_point: cam.principal_point,
        }
    }

    /// The same camera for an image scaled by `s` (e.g. 960 / 1920).
    pub fn scaled(&self, s: f64) -> Self {
        CameraParams {
            focal_px: self.focal_px * s,
            principal_point: [self.principal_point[0] * s, self.principal_point[1] * s],
            ..*self
        }
    }

    pub fn is_finite(&self) -> bool {
        [
            self.pan_deg,
            self.tilt_deg,
            self.roll_deg,
            self.focal_px,
            self.k1,
            self.position_m[0],
            self.position_m[1],
            self.position_m[2],
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// SoccerNet radial coefficients (k1, k4) of the solver's second-order term.
pub fn rational_coefficients(k1: f64) -> (f64, f64) {
    if k1 >= 0.0 {
        (k1, 0.0)
    } else {
        (0.5 * -k1, 1.5 * -k1)
    }
}

/// The radial factor at squared normalised radius `r2`. With a = |k1| / 2 and b = 3 |k1| / 2,
/// d/dr [r (1 + a r^2) / (1 + b r^2)] = (1 + (3a - b) r^2 + a b r^4) / (1 + b r^2)^2 > 0 for all
/// r: the barrel model is monotonic out to infinity.
#[inline]
pub fn radial_factor(k1: f64, r2: f64) -> f64 {
    if k1 >= 0.0 {
        1.0 + k1 * r2
    } else {
        let (a, b) = rational_coefficients(k1);
        (1.0 + a * r2) / (1.0 + b * r2)
    }
}

/// A 2x2 Jacobian, rows image x and y, columns ground x and y (pixels per metre).
pub type Jacobian2 = [[f64; 2]; 2];

/// Precomputed projection for one parameter set.
#[derive(Debug, Clone)]
pub struct View {
    pub params: CameraParams,
    r: Matrix3<f64>,
    rt: Matrix3<f64>,
    c: Vector3<f64>,
}

impl View {
    pub fn new(params: CameraParams) -> Self {
        let r = rotation_from_angles(params.pan_deg, params.tilt_deg, params.roll_deg);
        View {
            params,
            r,
            rt: r.transpose(),
            c: Vector3::from(params.position_m),
        }
    }

    /// Normalised camera coordinates of a world point; `None` at depth <= 1e-3.
    #[inline]
    fn normalised(&self, x: &Vector3<f64>) -> Option<[f64; 2]> {
        let p = self.r * (x - self.c);
        if p.z <= 1e-3 {
            return None;
        }
        Some([p.x / p.z, p.y / p.z])
    }

    #[inline]
    fn to_pixels(&self, n: [f64; 2]) -> [f64; 2] {
        let f = self.params.focal_px;
        [
            f * n[0] + self.params.principal_point[0],
            f * n[1] + self.params.principal_point[1],
        ]
    }

    /// Pixel of a world point, with distortion.
    #[inline]
    pub fn project(&self, x: &Vector3<f64>) -> Option<[f64; 2]> {
        let n = self.normalised(x)?;
        let k = radial_factor(self.params.k1, n[0] * n[0] + n[1] * n[1]);
        Some(self.to_pixels([n[0] * k, n[1] * k]))
    }

    /// Pixel of a world point without distortion.
    #[inline]
    pub fn project_undistorted(&self, x: &Vector3<f64>) -> Option<[f64; 2]> {
        Some(self.to_pixels(self.normalised(x)?))
    }

    /// Pixel of a ground point, with distortion.
    #[inline]
    pub fn project_ground(&self, q: [f64; 2]) -> Option<[f64; 2]> {
        self.project(&Vector3::new(q[0], q[1], 0.0))
    }

    /// Undistorted normalised coordinates of a pixel (fixed-point inversion of k1).
    #[inline]
    pub fn undistort_normalised(&self, p: [f64; 2]) -> [f64; 2] {
        let f = self.params.focal_px;
        let d = [
            (p[0] - self.params.principal_point[0]) / f,
            (p[1] - self.params.principal_point[1]) / f,
        ];
        let k1 = self.params.k1;
        if k1 == 0.0 {
            return d;
        }
        let mut u = d;
        for _ in 0..8 {
            let k = radial_factor(k1, u[0] * u[0] + u[1] * u[1]);
            if k <= 0.1 {
                break;
            }
            let next = [d[0] / k, d[1] / k];
            let change = (next[0] - u[0]).abs() + (next[1] - u[1]).abs();
            u = next;
            if change < 1e-10 {
                break;
            }
        }
        u
    }

    /// The ground point seen at a pixel; `None` when the ray does not hit the ground in front
    /// of the camera (at or above the horizon).
    #[inline]
    pub fn pixel_to_ground(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        self.ground_of_normalised(self.undistort_normalised(p))
    }

    /// [`View::pixel_to_ground`] from the pixel's undistorted normalised coordinates (which
    /// depend on the focal length, k1 and principal point only, so a caller moving the
    /// rotation or the position can keep them).
    #[inline]
    pub fn ground_of_normalised(&self, u: [f64; 2]) -> Option<[f64; 2]> {
        self.ray_to_ground(u).map(|(_, g)| g)
    }

    /// Where the ray of undistorted normalised coordinates `u` meets the ground: its scale t
    /// (the point is t (u, 1) in camera coordinates) and the ground point.
    #[inline]
    fn ray_to_ground(&self, u: [f64; 2]) -> Option<(f64, [f64; 2])> {
        let d = self.rt * Vector3::new(u[0], u[1], 1.0);
        // Ground is z = 0; the camera is at c.z < 0 (above), so the ray must go down (+z).
        if d.z <= 1e-9 {
            return None;
        }
        let t = -self.c.z / d.z;
        if t <= 0.0 {
            return None;
        }
        Some((t, [self.c.x + t * d.x, self.c.y + t * d.y]))
    }

    /// The ground point seen at pixel `p` and the local Jacobian of the ground-to-image map
    /// there, as forward differences over 0.5 m along x and y, times 2 (pixels per metre).
    /// `None` when the pixel sees no ground; the Jacobian `None` when the point or a stepped
    /// point is at or behind the camera (depth <= 1e-3). Without lens distortion the camera
    /// coordinates of the ground point come from the pixel's ray and the stepped points from
    /// one rotation column each: the values of [`View::project_ground`] differences up to
    /// rounding, without their three world-to-camera products.
    #[inline]
    pub fn ground_and_jacobian(&self, p: [f64; 2]) -> Option<([f64; 2], Option<Jacobian2>)> {
        // Twice the differences of the stepped points' pixels from the point's.
        let jacobian = |m0: [f64; 2], mx: [f64; 2], my: [f64; 2]| -> Jacobian2 {
            [
                [(mx[0] - m0[0]) * 2.0, (my[0] - m0[0]) * 2.0],
                [(mx[1] - m0[1]) * 2.0, (my[1] - m0[1]) * 2.0],
            ]
        };
        if self.params.k1 != 0.0 {
            let g = self.pixel_to_ground(p)?;
            let jac = (|| {
                Some(jacobian(
                    self.project_ground(g)?,
                    self.project_ground([g[0] + 0.5, g[1]])?,
                    self.project_ground([g[0], g[1] + 0.5])?,
                ))
            })();
            return Some((g, jac));
        }
        let u = self.undistort_normalised(p);
        let (t, g) = self.ray_to_ground(u)?;
        // Camera coordinates of the ground point: t (u, 1) (the ray scaled to the ground).
        let pc = Vector3::new(t * u[0], t * u[1], t);
        let f = self.params.focal_px;
        let pp = self.params.principal_point;
        let at = |q: Vector3<f64>| -> Option<[f64; 2]> {
            if q.z <= 1e-3 {
                return None;
            }
            Some([f * q.x / q.z + pp[0], f * q.y / q.z + pp[1]])
        };
        let jac = (|| {
            Some(jacobian(
                at(pc)?,
                at(pc + 0.5 * self.r.column(0))?,
                at(pc + 0.5 * self.r.column(1))?,
            ))
        })();
        Some((g, jac))
    }

    /// Homogeneous image of the point at infinity in world direction `d` (no distortion).
    pub fn vanishing_point(&self, d: &Vector3<f64>) -> [f64; 3] {
        let c = self.r * d;
        let f = self.params.focal_px;
        let pp = self.params.principal_point;
        [f * c.x + pp[0] * c.z, f * c.y + pp[1] * c.z, c.z]
    }

    /// Camera centre.
    pub fn position(&self) -> Vector3<f64> {
        self.c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::WorldPoint;

    fn params() -> CameraParams {
        let mut p =
            CameraParams::looking_at([2.0, 57.0, -16.0], [20.0, 0.0], 1400.0, [960.0, 540.0]);
        p.roll_deg = 0.4;
        p.k1 = -0.05;
        p
    }

    #[test]
    fn projection_matches_the_soccernet_camera() {
        let p = params();
        let cam = p.to_camera();
        let v = View::new(p);
        for (x, y, z) in [(20.0, 0.0, 0.0), (40.0, -20.0, 0.0), (52.5, 3.66, -2.44)] {
            let a = cam.project(WorldPoint::new(x, y, z)).unwrap();
            let b = v.project(&Vector3::new(x, y, z)).unwrap();
            assert!((a.x_px - b[0]).abs() < 1e-9 && (a.y_px - b[1]).abs() < 1e-9);
        }
        let centre = v.project_ground([20.0, 0.0]).unwrap();
        assert!((centre[0] - 960.0).abs() < 1e-6 && (centre[1] - 540.0).abs() < 1e-6);
        let back = CameraParams::from_camera(&cam);
        assert!((back.pan_deg - p.pan_deg).abs() < 1e-12 && (back.k1 - p.k1).abs() < 1e-15);
        // Far off the axis the barrel model keeps growing: nothing folds back.
        let f = |r: f64| r * radial_factor(p.k1, r * r);
        assert!((1..400).all(|i| f(i as f64 * 0.05) > f((i - 1) as f64 * 0.05)));
    }

    #[test]
    fn pixel_to_ground_inverts_projection_with_distortion() {
        let v = View::new(params());
        for q in [[20.0, 0.0], [35.0, -25.0], [0.0, 10.0]] {
            let px = v.project_ground(q).unwrap();
            let back = v.pixel_to_ground(px).unwrap();
            assert!(
                (back[0] - q[0]).abs() < 1e-6 && (back[1] - q[1]).abs() < 1e-6,
                "{q:?} {back:?}"
            );
        }
        // Straight up in the image (far above the horizon) hits no ground.
        assert!(v.pixel_to_ground([960.0, -5000.0]).is_none());
    }

    #[test]
    fn the_ground_jacobian_is_the_projection_differences() {
        for k1 in [0.0, -0.05] {
            let v = View::new(CameraParams { k1, ..params() });
            for px in [
                [960.0, 540.0],
                [100.0, 1000.0],
                [1800.0, 300.0],
                [960.0, -5000.0],
            ] {
                let Some(g) = v.pixel_to_ground(px) else {
                    assert!(v.ground_and_jacobian(px).is_none());
                    continue;
                };
                let (g2, jac) = v.ground_and_jacobian(px).unwrap();
                assert!((g[0] - g2[0]).abs() < 1e-9 && (g[1] - g2[1]).abs() < 1e-9);
                let m0 = v.project_ground(g).unwrap();
                let mx = v.project_ground([g[0] + 0.5, g[1]]).unwrap();
                let my = v.project_ground([g[0], g[1] + 0.5]).unwrap();
                let j = jac.unwrap();
                let want = [
                    [(mx[0] - m0[0]) * 2.0, (my[0] - m0[0]) * 2.0],
                    [(mx[1] - m0[1]) * 2.0, (my[1] - m0[1]) * 2.0],
                ];
                if k1 != 0.0 {
                    // With a lens the differences are those of project_ground themselves.
                    assert_eq!(j, want);
                }
                for (a, b) in j.iter().flatten().zip(want.iter().flatten()) {
                    assert!(
                        (a - b).abs() < 1e-6 * (1.0 + b.abs()),
                        "{j:?} against {want:?}"
                    );
                }
            }
        }
    }
}
