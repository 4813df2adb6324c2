//! gsr: Game State Reconstruction for broadcast football video with classical computer vision.
//!
//! The crate is laid out along the pipeline (see `README.md` and DESIGN.md section 2):
//! [`geom`] and [`pitch`] hold the geometry every stage shares, [`state`] the typed game state
//! that flows between stages, [`dataset`] reads and writes the SoccerNet-GSR formats, [`eval`]
//! scores predictions with GS-HOTA exactly as the official evaluator does, and [`synth`] makes
//! synthetic data with known ground truth.

pub mod calib;
pub mod dataset;
pub mod detect;
pub mod eval;
pub mod field;
pub mod fonts;
pub mod geom;
pub mod identify;
pub mod pipeline;
pub mod pitch;
pub mod render;
pub mod rng;
pub mod state;
pub mod synth;
pub mod track;
