//! Synthetic data with known ground truth. For now: random evaluation cases
//! ([`eval_cases`]) that exercise every rule of the official GS-HOTA evaluator.

pub mod eval_cases;
