//! The `gsr` commands, one file each.

mod ablation;
mod bench;
mod calib;
mod demo;
mod detect;
mod eval;
mod eval_calib;
mod eval_det;
mod eval_id;
mod gen_eval_cases;
mod real_report;
mod realism;
mod render;
mod run;
mod synth;
mod track;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Game State Reconstruction for broadcast football video, classical computer vision only.
#[derive(Parser, Debug)]
#[command(name = "gsr", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render the default synthetic clip, run the whole pipeline, score it and draw the
    /// minimap (no data needed).
    Demo(demo::DemoArgs),
    /// Clip-level benchmark: end-to-end frames/s, stage times, ratio to JPEG decoding, peak
    /// memory.
    Bench(bench::BenchArgs),
    /// Calibrate the camera of images, frame folders or SoccerNet sequences.
    Calib(calib::CalibArgs),
    /// Detect the athletes of images, frame folders or SoccerNet sequences.
    Detect(detect::DetectArgs),
    /// Calibrate, detect and track clips; write SoccerNet-GSR predictions.
    Track(track::TrackArgs),
    /// The whole pipeline (calibration, detection, tracking, identification) over clips, any
    /// stage replaceable by ground truth; writes SoccerNet-GSR predictions.
    Run(run::RunArgs),
    /// The module ablation: GS-HOTA of the full pipeline and of each module alone (the
    /// others from the ground truth) on a dataset split.
    Ablation(ablation::AblationArgs),
    /// Score predictions against SoccerNet-GSR ground truth with GS-HOTA (official semantics).
    Eval(eval::EvalArgs),
    /// SoccerNet calibration accuracy of cameras fitted to line annotations or frames.
    EvalCalib(eval_calib::EvalCalibArgs),
    /// Detection precision, recall and F1 of per-image detection files against SoccerNet-GSR
    /// or YOLO ground truth.
    EvalDet(eval_det::EvalDetArgs),
    /// Identification figures: team side and role accuracy of matched detections, jersey
    /// precision and recall per tracklet.
    EvalId(eval_id::EvalIdArgs),
    /// Write random ground-truth / prediction cases for cross-checking evaluators.
    GenEvalCases(gen_eval_cases::GenArgs),
    /// Render a synthetic broadcast clip with complete ground truth.
    Synth(synth::SynthArgs),
    /// Measure the same realism figures on rendered clips and on real frames.
    Realism(realism::RealismArgs),
    /// Every calibration figure on the real material of ../shared/realdata (text and JSON),
    /// optionally checked against floors.
    RealReport(real_report::RealReportArgs),
}

/// A failure, with the exit code it maps to.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (missing or malformed files, bad arguments): exit code 2.
    Input(anyhow::Error),
    /// Anything else: exit code 1.
    Internal(anyhow::Error),
}

pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match cli.command {
        Command::Demo(a) => demo::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Calib(a) => calib::run(a),
        Command::Detect(a) => detect::run(a),
        Command::Track(a) => track::run(a),
        Command::Run(a) => run::run(a),
        Command::Ablation(a) => ablation::run(a),
        Command::Eval(a) => eval::run(a),
        Command::EvalCalib(a) => eval_calib::run(a),
        Command::EvalDet(a) => eval_det::run(a),
        Command::EvalId(a) => eval_id::run(a),
        Command::GenEvalCases(a) => gen_eval_cases::run(a),
        Command::Synth(a) => synth::run(a),
        Command::Realism(a) => realism::run(a),
        Command::RealReport(a) => real_report::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("gsr: error: {}", one_line(&e));
            ExitCode::from(2)
        }
        Err(Failure::Internal(e)) => {
            eprintln!("gsr: error: {}", one_line(&e));
            ExitCode::from(1)
        }
    }
}

/// The error and its causes on one line.
fn one_line(e: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in e.chain() {
        let s = cause.to_string();
        if !parts.iter().any(|p| p.contains(&s)) {
            parts.push(s);
        }
    }
    parts.join(": ").replace('\n', " ")
}
