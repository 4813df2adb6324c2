//! Synthetic data with known ground truth: rendered broadcast clips ([`clip`]) and random
//! evaluation cases for the evaluator cross-check ([`eval_cases`]).

pub mod camera_path;
pub mod clip;
pub mod eval_cases;
pub mod figure;
pub mod raster;
pub mod scene;
pub mod stadium;
