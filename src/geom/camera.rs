//! The SoccerNet camera model (DESIGN.md section 3): pan, tilt, roll, focal lengths, principal
//! point, position and lens distortion, with projection of world points to pixels.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::{Homography, HomographyError, ImagePoint, WorldPoint};

/// Why camera parameters cannot be used.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CameraError {
    #[error("camera parameter {field} is not finite")]
    NonFinite { field: &'static str },
    #[error("camera focal length must be positive, got {value}")]
    BadFocal { value: f64 },
    #[error("camera ground-plane homography: {0}")]
    Homography(#[from] HomographyError),
}

/// SoccerNet camera parameters, exactly the fields of the dataset's `camera` annotations.
///
/// The rotation is rebuilt from the angles (as the SoccerNet reader does):
/// R = (Rz(pan) Rx(tilt) Rz(roll))^T, world -> camera. `rotation_matrix` is carried as read and
/// [`Camera::with_angles`] keeps it in agreement with the angles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    pub pan_degrees: f64,
    pub tilt_degrees: f64,
    pub roll_degrees: f64,
    pub x_focal_length: f64,
    pub y_focal_length: f64,
    /// Principal point in pixels, [x, y].
    pub principal_point: [f64; 2],
    /// Camera centre in metres, [x, y, z] (z negative above ground).
    pub position_meters: [f64; 3],
    /// World -> camera rotation, row-major. sn-calibration does not always write it; a
    /// missing matrix is rebuilt from the angles (see [`Camera::with_rotation_from_angles_if_missing`]).
    #[serde(default)]
    pub rotation_matrix: [[f64; 3]; 3],
    #[serde(default)]
    pub radial_distortion: [f64; 6],
    #[serde(default)]
    pub tangential_distortion: [f64; 2],
    #[serde(default)]
    pub thin_prism_distortion: [f64; 4],
}

fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

fn rx(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// World -> camera rotation from SoccerNet angles in degrees.
pub fn rotation_from_angles(pan_deg: f64, tilt_deg: f64, roll_deg: f64) -> Matrix3<f64> {
    (rz(pan_deg.to_radians()) * rx(tilt_deg.to_radians()) * rz(roll_deg.to_radians())).transpose()
}

/// Pan and tilt (degrees, SoccerNet convention) that point the optical axis from `position_m`
/// at the ground point `target` (metres).
pub fn look_at_angles(position_m: [f64; 3], target: [f64; 2]) -> (f64, f64) {
    let (dx, dy, dz) = (
        target[0] - position_m[0],
        target[1] - position_m[1],
        -position_m[2],
    );
    let n = (dx * dx + dy * dy + dz * dz).sqrt();
    let (dx, dy, dz) = (dx / n, dy / n, dz / n);
    let tilt = dz.clamp(-1.0, 1.0).acos();
    let pan = dx.atan2(-dy);
    (pan.to_degrees(), tilt.to_degrees())
}

impl Camera {
    /// The same camera for the image resampled by `sx` horizontally and `sy` vertically
    /// (focal lengths and principal point scale; normalised coordinates and distortion do not).
    pub fn rescaled(mut self, sx: f64, sy: f64) -> Self {
        self.x_focal_length *= sx;
        self.y_focal_length *= sy;
        self.principal_point = [self.principal_point[0] * sx, self.principal_point[1] * sy];
        self
    }

    /// A distortion-free camera whose `rotation_matrix` agrees with its angles.
    pub fn with_angles(
        pan_degrees: f64,
        tilt_degrees: f64,
        roll_degrees: f64,
        focal_px: f64,
        principal_point: [f64; 2],
        position_meters: [f64; 3],
    ) -> Self {
        let r = rotation_from_angles(pan_degrees, tilt_degrees, roll_degrees);
        Camera {
            pan_degrees,
            tilt_degrees,
            roll_degrees,
            x_focal_length: focal_px,
            y_focal_length: focal_px,
            principal_point,
            position_meters,
            rotation_matrix: [
                [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
            ],
            radial_distortion: [0.0; 6],
            tangential_distortion: [0.0; 2],
            thin_prism_distortion: [0.0; 4],
        }
    }

    /// The same camera with `rotation_matrix` rebuilt from the angles when it was missing
    /// (read as all zeros).
    pub fn with_rotation_from_angles_if_missing(mut self) -> Self {
        if self.rotation_matrix.iter().flatten().all(|v| *v == 0.0) {
            let r = self.rotation();
            self.rotation_matrix = std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)]));
        }
        self
    }

    /// Checks that every parameter is finite and the focal lengths positive.
    pub fn validate(&self) -> Result<(), CameraError> {
        let scalars = [
            ("pan_degrees", self.pan_degrees),
            ("tilt_degrees", self.tilt_degrees),
            ("roll_degrees", self.roll_degrees),
            ("x_focal_length", self.x_focal_length),
            ("y_focal_length", self.y_focal_length),
        ];
        for (field, v) in scalars {
            if !v.is_finite() {
                return Err(CameraError::NonFinite { field });
            }
        }
        let arrays: [(&'static str, &[f64]); 5] = [
            ("principal_point", &self.principal_point),
            ("position_meters", &self.position_meters),
            ("radial_distortion", &self.radial_distortion),
            ("tangential_distortion", &self.tangential_distortion),
            ("thin_prism_distortion", &self.thin_prism_distortion),
        ];
        for (field, vs) in arrays {
            if vs.iter().any(|v| !v.is_finite()) {
                return Err(CameraError::NonFinite { field });
            }
        }
        for f in [self.x_focal_length, self.y_focal_length] {
            if f <= 0.0 {
                return Err(CameraError::BadFocal { value: f });
            }
        }
        Ok(())
    }

    /// World -> camera rotation rebuilt from the angles.
    pub fn rotation(&self) -> Matrix3<f64> {
        rotation_from_angles(self.pan_degrees, self.tilt_degrees, self.roll_degrees)
    }

    /// Intrinsic matrix K.
    pub fn intrinsics(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.x_focal_length,
            0.0,
            self.principal_point[0],
            0.0,
            self.y_focal_length,
            self.principal_point[1],
            0.0,
            0.0,
            1.0,
        )
    }

    fn has_distortion(&self) -> bool {
        self.radial_distortion.iter().any(|v| *v != 0.0)
            || self.tangential_distortion.iter().any(|v| *v != 0.0)
            || self.thin_prism_distortion.iter().any(|v| *v != 0.0)
    }

    /// Pixel position of a world point, with lens distortion; `None` when the point's camera
    /// depth is <= 1e-3 (behind or at the camera), as in the SoccerNet projection.
    pub fn project(&self, p: WorldPoint) -> Option<ImagePoint> {
        let c = Vector3::from(self.position_meters);
        let cam = self.rotation() * (Vector3::new(p.x_m, p.y_m, p.z_m) - c);
        if cam.z <= 1e-3 {
            return None;
        }
        let (mut x, mut y) = (cam.x / cam.z, cam.y / cam.z);
        if self.has_distortion() {
            let [k1, k2, k3, k4, k5, k6] = self.radial_distortion;
            let [p1, p2] = self.tangential_distortion;
            let [s1, s2, s3, s4] = self.thin_prism_distortion;
            let r2 = x * x + y * y;
            let r4 = r2 * r2;
            let r6 = r4 * r2;
            let radial = (1.0 + k1 * r2 + k2 * r4 + k3 * r6) / (1.0 + k4 * r2 + k5 * r4 + k6 * r6);
            let xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) + s1 * r2 + s2 * r4;
            let yd = y * radial + 2.0 * p2 * x * y + p1 * (r2 + 2.0 * y * y) + s3 * r2 + s4 * r4;
            x = xd;
            y = yd;
        }
        Some(ImagePoint::new(
            self.x_focal_length * x + self.principal_point[0],
            self.y_focal_length * y + self.principal_point[1],
        ))
    }

    /// Like [`Camera::project`], but `None` also for points past the radius where the radial
    /// distortion polynomial stops growing with the distance from the axis: the polynomial
    /// folds such points (far outside the field of view) back into the image, where they are
    /// artefacts of the model, not anything the lens shows.
    pub fn project_in_view(&self, p: WorldPoint) -> Option<ImagePoint> {
        let c = Vector3::from(self.position_meters);
        let cam = self.rotation() * (Vector3::new(p.x_m, p.y_m, p.z_m) - c);
        if cam.z <= 1e-3 {
            return None;
        }
        let r2 = (cam.x * cam.x + cam.y * cam.y) / (cam.z * cam.z);
        if self.radial_distortion.iter().any(|v| *v != 0.0) {
            // d/dr [r g(r^2)] = g + 2 r^2 g' must stay positive, g the radial factor.
            let g = |s: f64| {
                let [k1, k2, k3, k4, k5, k6] = self.radial_distortion;
                (1.0 + k1 * s + k2 * s * s + k3 * s * s * s)
                    / (1.0 + k4 * s + k5 * s * s + k6 * s * s * s)
            };
            let ds = 1e-6 * (1.0 + r2);
            let dg = (g(r2 + ds) - g(r2 - ds.min(r2))) / (ds + ds.min(r2));
            if g(r2) + 2.0 * r2 * dg <= 0.0 || g(r2) <= 0.0 {
                return None;
            }
        }
        self.project(p)
    }

    /// The ground point (z = 0) seen at pixel (u, v), through the lens (radial distortion
    /// undone by [`undistort_radial`]); `None` at or above the horizon, for a ray that meets
    /// the ground behind the camera, and for a degenerate (non-finite) camera.
    pub fn pixel_to_ground(&self, u: f64, v: f64) -> Option<(f64, f64)> {
        let xd = (u - self.principal_point[0]) / self.x_focal_length;
        let yd = (v - self.principal_point[1]) / self.y_focal_length;
        let (xn, yn) = undistort_radial(xd, yd, &self.radial_distortion);
        let d = self.rotation().transpose() * Vector3::new(xn, yn, 1.0);
        if d.z.is_nan() || d.z <= 1e-9 {
            return None;
        }
        let c = self.position_meters;
        let t = -c[2] / d.z;
        let g = (c[0] + t * d.x, c[1] + t * d.y);
        (t > 0.0 && g.0.is_finite() && g.1.is_finite()).then_some(g)
    }

    /// The ground-plane (z = 0) homography pitch -> image, ignoring lens distortion:
    /// H = K R [e1 e2 -C].
    pub fn ground_homography(&self) -> Result<Homography, CameraError> {
        self.validate()?;
        let r = self.rotation();
        let c = Vector3::from(self.position_meters);
        let t = -(r * c);
        let mut rt = Matrix3::zeros();
        rt.set_column(0, &r.column(0));
        rt.set_column(1, &r.column(1));
        rt.set_column(2, &t);
        Ok(Homography::from_pitch_to_image(self.intrinsics() * rt)?)
    }
}

/// Removes radial distortion (k1..k3 over k4..k6) from normalised coordinates by fixed-point
/// iteration (8 steps: converged to well below a pixel for the small distortions of broadcast
/// lenses); past the lens polynomial's fold (radial factor <= 0.1) the last good estimate is
/// kept rather than divided by a vanishing factor.
pub fn undistort_radial(xd: f64, yd: f64, k: &[f64; 6]) -> (f64, f64) {
    if k.iter().all(|v| *v == 0.0) {
        return (xd, yd);
    }
    let (mut x, mut y) = (xd, yd);
    for _ in 0..8 {
        let r2 = x * x + y * y;
        let f = (1.0 + k[0] * r2 + k[1] * r2 * r2 + k[2] * r2 * r2 * r2)
            / (1.0 + k[3] * r2 + k[4] * r2 * r2 + k[5] * r2 * r2 * r2);
        if f.is_nan() || f <= 0.1 {
            break;
        }
        x = xd / f;
        y = yd / f;
    }
    (x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_to_ground_inverts_the_projection_through_the_lens() {
        let pos = [3.0, 55.0, -18.0];
        let (pan, tilt) = look_at_angles(pos, [10.0, 0.0]);
        let mut cam = Camera::with_angles(pan, tilt, 0.4, 1500.0, [960.0, 540.0], pos);
        cam.radial_distortion[0] = -0.03;
        for (x, y) in [(10.0, 0.0), (-20.0, 20.0), (40.0, -25.0), (0.0, 30.0)] {
            let px = cam.project(WorldPoint::new(x, y, 0.0)).unwrap();
            let (gx, gy) = cam.pixel_to_ground(px.x_px, px.y_px).unwrap();
            assert!(
                (gx - x).abs() < 1e-3 && (gy - y).abs() < 1e-3,
                "{gx},{gy} vs {x},{y}"
            );
        }
        // Above the horizon, and a degenerate camera: no ground point.
        assert!(cam.pixel_to_ground(960.0, -5000.0).is_none());
        let mut bad = cam.clone();
        bad.x_focal_length = f64::NAN;
        assert!(bad.pixel_to_ground(960.0, 900.0).is_none());
    }
    use crate::geom::PitchPoint;

    fn main_camera() -> Camera {
        // Looking from the main stand towards the far side and down.
        Camera::with_angles(0.0, 70.0, 0.0, 1500.0, [960.0, 540.0], [0.0, 58.0, -16.0])
    }

    #[test]
    fn rotation_matches_stored_matrix_and_is_orthonormal() {
        let cam = main_camera();
        let r = cam.rotation();
        let should_be_identity = r * r.transpose();
        assert!((should_be_identity - Matrix3::identity()).norm() < 1e-12);
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(r[(i, j)], cam.rotation_matrix[i][j]);
            }
        }
    }

    #[test]
    fn centre_spot_projects_below_principal_point_and_matches_homography() {
        let cam = main_camera();
        let spot = cam.project(WorldPoint::new(0.0, 0.0, 0.0)).unwrap();
        assert!((spot.x_px - 960.0).abs() < 1e-9);
        let h = cam.ground_homography().unwrap();
        for (x, y) in [(0.0, 0.0), (-30.0, 10.0), (40.0, -30.0), (52.5, 34.0)] {
            let a = cam.project(WorldPoint::new(x, y, 0.0)).unwrap();
            let b = h.pitch_to_image(PitchPoint::new(x, y)).unwrap();
            assert!((a.x_px - b.x_px).abs() < 1e-6 && (a.y_px - b.y_px).abs() < 1e-6);
        }
        // A crossbar is above the ground: it projects higher (smaller y) than its goal line.
        let bar = cam.project(WorldPoint::new(52.5, 0.0, -2.44)).unwrap();
        let line = cam.project(WorldPoint::new(52.5, 0.0, 0.0)).unwrap();
        assert!(bar.y_px < line.y_px);
    }

    #[test]
    fn points_past_the_distortion_fold_are_not_in_view() {
        let mut cam = main_camera();
        cam.radial_distortion[0] = -0.05;
        // In front of the camera but about 80 degrees off its axis, where
        // r (1 + k1 r^2) has turned back towards the centre.
        let far_side = WorldPoint::new(-400.0, -30.0, 0.0);
        assert!(cam.project(far_side).is_some());
        assert!(cam.project_in_view(far_side).is_none());
        let spot = WorldPoint::new(0.0, 0.0, 0.0);
        assert_eq!(cam.project_in_view(spot), cam.project(spot));
    }

    #[test]
    fn points_behind_the_camera_are_not_projected() {
        let cam = main_camera();
        assert!(cam.project(WorldPoint::new(0.0, 80.0, 0.0)).is_none());
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        let mut cam = main_camera();
        cam.x_focal_length = -1.0;
        assert!(matches!(cam.validate(), Err(CameraError::BadFocal { .. })));
        let mut cam = main_camera();
        cam.position_meters[2] = f64::NAN;
        assert_eq!(
            cam.validate(),
            Err(CameraError::NonFinite {
                field: "position_meters"
            })
        );
    }
}
