//! Geometry shared by every stage: image boxes, pitch points, homographies and the SoccerNet
//! camera model.

mod boxes;
mod camera;
mod homography;
mod points;

pub use boxes::ImageBox;
pub use camera::{look_at_angles, rotation_from_angles, undistort_radial, Camera, CameraError};
pub use homography::{Homography, HomographyError};
pub use points::{ImagePoint, PitchBox, PitchPoint, WorldPoint};
