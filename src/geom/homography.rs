//! Plane-to-plane homographies, here pitch ground plane (metres) -> image (pixels).

use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

use super::{ImagePoint, PitchPoint};

/// Why a matrix is not a usable homography.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum HomographyError {
    #[error("homography has a non-finite entry")]
    NonFinite,
    #[error("homography is singular (|det| / scale^3 = {relative_det:e})")]
    Singular { relative_det: f64 },
}

/// An invertible homography mapping pitch metres to image pixels, stored with its inverse.
///
/// Construction checks that the matrix is finite and well conditioned enough to invert, so
/// every `Homography` value has a valid inverse, and fixes the matrix sign so that the centre
/// spot has a positive homogeneous scale (true of any camera that sees the pitch in front of
/// it). Mapping a pitch point behind the camera, or an image point on or above the horizon,
/// returns `None`, never NaN or a point on the wrong side.
#[derive(Debug, Clone, PartialEq)]
pub struct Homography {
    pitch_to_image: Matrix3<f64>,
    image_to_pitch: Matrix3<f64>,
}

/// Points whose homogeneous scale is below this (relative to the matrix scale) are at the
/// horizon and have no image.
const MIN_W: f64 = 1e-12;

impl Homography {
    /// Builds a homography from its pitch->image matrix.
    pub fn from_pitch_to_image(m: Matrix3<f64>) -> Result<Self, HomographyError> {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(HomographyError::NonFinite);
        }
        let scale = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if scale == 0.0 {
            return Err(HomographyError::Singular { relative_det: 0.0 });
        }
        let n = m / scale;
        let relative_det = n.determinant();
        if relative_det.abs() < 1e-14 {
            return Err(HomographyError::Singular { relative_det });
        }
        // Fix the overall sign so that the centre spot has a positive homogeneous scale: for a
        // camera looking at the pitch that scale is the centre spot's depth, so points with a
        // positive scale are in front of the camera and the others are not imaged.
        let (m, n) = if m[(2, 2)] < 0.0 { (-m, -n) } else { (m, n) };
        let inv = n
            .try_inverse()
            .ok_or(HomographyError::Singular { relative_det })?;
        if inv.iter().any(|v| !v.is_finite()) {
            return Err(HomographyError::NonFinite);
        }
        Ok(Homography {
            pitch_to_image: m,
            image_to_pitch: inv,
        })
    }

    /// Builds a homography from a row-major 3x3 pitch->image matrix.
    pub fn from_row_major(rows: [[f64; 3]; 3]) -> Result<Self, HomographyError> {
        Self::from_pitch_to_image(Matrix3::from_fn(|r, c| rows[r][c]))
    }

    pub fn pitch_to_image_matrix(&self) -> &Matrix3<f64> {
        &self.pitch_to_image
    }

    pub fn image_to_pitch_matrix(&self) -> &Matrix3<f64> {
        &self.image_to_pitch
    }

    /// The row-major pitch->image matrix.
    pub fn to_row_major(&self) -> [[f64; 3]; 3] {
        let m = &self.pitch_to_image;
        [
            [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
            [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
            [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
        ]
    }

    /// The inverse mapping (image -> pitch) as a homography of its own.
    pub fn inverse(&self) -> Homography {
        Homography {
            pitch_to_image: self.image_to_pitch,
            image_to_pitch: self.pitch_to_image,
        }
    }

    /// Image position of a pitch point; `None` at or behind the horizon.
    pub fn pitch_to_image(&self, p: PitchPoint) -> Option<ImagePoint> {
        apply(&self.pitch_to_image, p.x_m, p.y_m).map(|(x, y)| ImagePoint::new(x, y))
    }

    /// Pitch position of an image point; `None` for points on or above the horizon.
    pub fn image_to_pitch(&self, p: ImagePoint) -> Option<PitchPoint> {
        apply(&self.image_to_pitch, p.x_px, p.y_px).map(|(x, y)| PitchPoint::new(x, y))
    }
}

/// Maps (x, y); `None` unless the homogeneous scale is positive (in front of the camera for
/// pitch -> image; below the horizon for image -> pitch, whose inverse shares the sign).
fn apply(m: &Matrix3<f64>, x: f64, y: f64) -> Option<(f64, f64)> {
    let v = m * Vector3::new(x, y, 1.0);
    let scale = m.iter().fold(0.0f64, |a, e| a.max(e.abs()));
    if v.z <= MIN_W * scale {
        return None;
    }
    let (px, py) = (v.x / v.z, v.y / v.z);
    (px.is_finite() && py.is_finite()).then_some((px, py))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn broadcast_like() -> Homography {
        // A plausible main-camera homography (pitch metres -> 1920x1080 pixels).
        Homography::from_row_major([
            [17.0, -3.0, 960.0],
            [0.5, 6.0, 560.0],
            [0.0005, -0.004, 1.0],
        ])
        .unwrap()
    }

    #[test]
    fn rejects_singular_and_non_finite() {
        assert!(matches!(
            Homography::from_row_major([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]),
            Err(HomographyError::Singular { .. })
        ));
        assert_eq!(
            Homography::from_row_major([[f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
            Err(HomographyError::NonFinite)
        );
        assert!(Homography::from_row_major([[0.0; 3]; 3]).is_err());
    }

    #[test]
    fn points_behind_the_camera_and_above_the_horizon_are_not_mapped() {
        use crate::geom::Camera;
        let cam = Camera::with_angles(0.0, 75.0, 0.0, 1500.0, [960.0, 540.0], [0.0, 58.0, -16.0]);
        let h = cam.ground_homography().unwrap();
        let flipped = Homography::from_pitch_to_image(-h.pitch_to_image_matrix()).unwrap();
        for h in [h, flipped] {
            // Behind the camera (y = 100 m; the camera is at y = 58 m looking towards -y).
            assert!(h.pitch_to_image(PitchPoint::new(0.0, 100.0)).is_none());
            // In front: agrees with the camera projection.
            let p = h.pitch_to_image(PitchPoint::new(10.0, -5.0)).unwrap();
            let q = cam
                .project(crate::geom::WorldPoint::new(10.0, -5.0, 0.0))
                .unwrap();
            assert!((p.x_px - q.x_px).abs() < 1e-6 && (p.y_px - q.y_px).abs() < 1e-6);
            // The sky above the horizon has no ground point; the image centre does.
            assert!(h.image_to_pitch(ImagePoint::new(960.0, 100.0)).is_none());
            assert!(h.image_to_pitch(ImagePoint::new(960.0, 540.0)).is_some());
        }
    }

    #[test]
    fn horizon_points_map_to_none() {
        // w = 0.0005 x - 0.004 y + 1 = 0 at y = 250 for x = 0.
        let h = broadcast_like();
        assert!(h.pitch_to_image(PitchPoint::new(0.0, 250.0)).is_none());
    }

    proptest! {
        #[test]
        fn inverse_round_trips_pitch_points(x in -60.0..60.0f64, y in -40.0..40.0f64) {
            let h = broadcast_like();
            let img = h.pitch_to_image(PitchPoint::new(x, y)).unwrap();
            let back = h.image_to_pitch(img).unwrap();
            prop_assert!((back.x_m - x).abs() < 1e-6 && (back.y_m - y).abs() < 1e-6);
            let inv = h.inverse();
            let again = inv.pitch_to_image(PitchPoint::new(img.x_px, img.y_px)).unwrap();
            prop_assert!((again.x_px - x).abs() < 1e-6 && (again.y_px - y).abs() < 1e-6);
        }
    }
}
