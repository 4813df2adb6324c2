//! `gsr gen-eval-cases`: random evaluation cases for the cross-check against the official
//! evaluator (see `scripts/xcheck_official.sh`).

use std::path::PathBuf;

use clap::Args;

use super::Failure;
use gsr::synth::eval_cases::{benchmark_case, generate_case, write_case, EvalCaseParams};

#[derive(Args, Debug)]
pub struct GenArgs {
    /// Output folder; case k goes to OUT/case-<k>.
    #[arg(long)]
    out: PathBuf,
    /// Number of cases.
    #[arg(long, default_value_t = 200)]
    cases: u64,
    /// Seed of the case stream.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Most frames per sequence.
    #[arg(long, default_value_t = 60)]
    max_frames: u32,
    /// Most athletes per sequence.
    #[arg(long, default_value_t = 26)]
    max_athletes: usize,
    /// Most sequences per case.
    #[arg(long, default_value_t = 3)]
    max_sequences: usize,
    /// Write one benchmark-sized case instead (OUT/case-0000): SEQUENCES sequences of FRAMES
    /// frames, all scored, ATHLETES athletes throughout, typical tracker errors.
    #[arg(long, num_args = 3, value_names = ["FRAMES", "ATHLETES", "SEQUENCES"])]
    benchmark: Option<Vec<u32>>,
}

pub fn run(a: GenArgs) -> Result<(), Failure> {
    if a.max_frames == 0 || a.max_sequences == 0 {
        return Err(Failure::Input(anyhow::anyhow!(
            "--max-frames and --max-sequences must be at least 1"
        )));
    }
    if let Some(b) = &a.benchmark {
        let case = benchmark_case(a.seed, b[0], b[1] as usize, b[2] as usize);
        write_case(&a.out.join("case-0000"), &case).map_err(|e| Failure::Internal(e.into()))?;
        println!(
            "wrote {} sequence(s) of {} frames with {} athletes to {}",
            b[2],
            b[0],
            b[1],
            a.out.display()
        );
        return Ok(());
    }
    let params = EvalCaseParams {
        max_sequences: a.max_sequences,
        max_frames: a.max_frames,
        max_athletes: a.max_athletes,
    };
    for k in 0..a.cases {
        let case = generate_case(a.seed, k, &params);
        write_case(&a.out.join(format!("case-{k:04}")), &case)
            .map_err(|e| Failure::Internal(e.into()))?;
    }
    println!("wrote {} cases to {}", a.cases, a.out.display());
    Ok(())
}
