//! Points in the image (pixels) and on the pitch (metres, SoccerNet convention: origin at the
//! centre spot, x towards the right goal, y towards the main camera, z down).

use serde::{Deserialize, Serialize};

/// A point in image pixels (x to the right, y down, origin at the top-left corner).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImagePoint {
    pub x_px: f64,
    pub y_px: f64,
}

impl ImagePoint {
    pub fn new(x_px: f64, y_px: f64) -> Self {
        ImagePoint { x_px, y_px }
    }
}

/// A point on the ground plane of the pitch, in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PitchPoint {
    pub x_m: f64,
    pub y_m: f64,
}

impl PitchPoint {
    pub fn new(x_m: f64, y_m: f64) -> Self {
        PitchPoint { x_m, y_m }
    }

    /// Euclidean distance in metres.
    pub fn distance_m(&self, other: &PitchPoint) -> f64 {
        ((self.x_m - other.x_m).powi(2) + (self.y_m - other.y_m).powi(2)).sqrt()
    }

    /// The half-turn about the centre spot, (x, y) -> (-x, -y).
    pub fn half_turn(&self) -> PitchPoint {
        PitchPoint::new(-self.x_m, -self.y_m)
    }

    /// The same point at ground level in 3-D.
    pub fn on_ground(&self) -> WorldPoint {
        WorldPoint::new(self.x_m, self.y_m, 0.0)
    }
}

/// A point of the stadium in metres; z points down, so z = -2.44 is a crossbar's height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorldPoint {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

impl WorldPoint {
    pub fn new(x_m: f64, y_m: f64, z_m: f64) -> Self {
        WorldPoint { x_m, y_m, z_m }
    }
}

/// The bottom edge of an image box projected onto the pitch (the dataset's `bbox_pitch`).
///
/// The bottom-middle point is the athlete's position; the evaluator reads only that one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchBox {
    pub bottom_left: PitchPoint,
    pub bottom_middle: PitchPoint,
    pub bottom_right: PitchPoint,
}

impl PitchBox {
    /// A box whose three points coincide at `p` (for positions known without a box).
    pub fn at(p: PitchPoint) -> Self {
        PitchBox {
            bottom_left: p,
            bottom_middle: p,
            bottom_right: p,
        }
    }
}
