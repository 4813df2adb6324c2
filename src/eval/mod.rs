//! Evaluation: generic HOTA over similarity matrices ([`hota`]), CLEAR MOT ([`clear`]) and
//! Identity ([`identity`]) metrics over the same matrices, GS-HOTA with the official SoccerNet
//! semantics on top of them ([`gs_hota`]), per-image detection precision / recall
//! ([`detection`]), and the reports ([`report`]).
//!
//! This module reads the dataset formats and never imports the stages it measures.

pub mod assignment;
pub mod attributes;
pub mod calibration;
pub mod clear;
pub mod detection;
pub mod gs_hota;
pub mod hota;
pub mod identity;
pub mod realism;
pub mod report;

pub use gs_hota::{
    build_sequence, combine_scores, evaluate_dataset, evaluate_sequence_files, score_sequence,
    EvalError, EvalParams, EvalReport, EvalSpace, SequenceScore,
};
pub use hota::{HotaResult, HotaSequence};
