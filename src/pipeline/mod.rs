//! Running stages over real inputs: frame files in, typed stage outputs out.

pub mod calibration;
pub mod detection;
