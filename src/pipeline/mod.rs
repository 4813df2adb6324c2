//! Running stages over real inputs: frame files in, typed stage outputs out.

pub mod calibration;
pub mod detection;
pub mod identification;
pub mod oracle;
pub mod run;
