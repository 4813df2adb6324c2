//! `gsr bench`: the clip-level benchmark. Alternates, run after run, decoding the clip's JPEG
//! frames alone and the whole pipeline on the same frames (so both see the same machine
//! noise), then prints medians: end-to-end frames/s, the time of each stage, the ratio to the
//! decode-only time, and the process's peak resident memory.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use rayon::prelude::*;

use super::Failure;
use gsr::dataset::{list_frames, read_frame, write_atomic};
use gsr::pipeline::run::{run_clip, RunParams};

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// The clip: a sequence folder (img1/) or a frame folder. scripts/bench_run.sh renders the
    /// standard 750-frame 1920x1080 one.
    input: PathBuf,
    /// Runs of each (decode-only, pipeline); medians are reported.
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Frame rate of the clip.
    #[arg(long, default_value_t = 25.0)]
    fps: f64,
    /// Also write the figures to this JSON file.
    #[arg(long)]
    json: Option<PathBuf>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Peak resident set size of this process in MiB (Linux /proc; None elsewhere).
fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

pub fn run(a: BenchArgs) -> Result<(), Failure> {
    let bad = |e: anyhow::Error| Failure::Input(e);
    if a.runs == 0 {
        return Err(bad(anyhow::anyhow!("--runs must be at least 1")));
    }
    let frames = list_frames(&a.input).map_err(|e| bad(e.into()))?;
    let n = frames.len();
    let params = RunParams::at_fps(a.fps);
    let mut decode = Vec::new();
    let mut total = Vec::new();
    let mut stages: [Vec<f64>; 4] = Default::default();
    let mut evidence = Vec::new();
    for run in 1..=a.runs {
        let t = Instant::now();
        let pixels: u64 = frames
            .par_iter()
            .map(|f| read_frame(f).map(|img| img.width() as u64 * img.height() as u64))
            .collect::<Result<Vec<u64>, _>>()
            .map_err(|e| bad(e.into()))?
            .iter()
            .sum();
        let d = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let r = run_clip(&frames, None, &params, &|_| {}).map_err(|e| bad(e.into()))?;
        let p = t.elapsed().as_secs_f64();
        let s = r.times;
        evidence.push(s.evidence_thread_s);
        for (k, v) in [
            s.calibration_s,
            s.detection_s,
            s.tracking_s,
            s.identification_s,
        ]
        .into_iter()
        .enumerate()
        {
            stages[k].push(v);
        }
        eprintln!(
            "run {run}: decode {d:.2} s ({:.1} Mpx), pipeline {p:.2} s ({} tracks)",
            pixels as f64 / 1e6,
            r.tracks.len()
        );
        decode.push(d);
        total.push(p);
    }
    let (d, p) = (median(decode), median(total));
    let names = ["calibration", "detection", "tracking", "identification"];
    let stage_medians: Vec<f64> = stages.iter().map(|v| median(v.clone())).collect();
    let threads = rayon::current_num_threads();
    println!("{n} frames, {} runs, {threads} threads (medians):", a.runs);
    println!(
        "  decode only      {d:8.2} s  {:7.1} frames/s",
        n as f64 / d
    );
    println!(
        "  whole pipeline   {p:8.2} s  {:7.1} frames/s  ({:.2} x the decode time)",
        n as f64 / p,
        p / d
    );
    // Kit colours and number reads are taken inside the detection pass (same decoded frame).
    let evidence_ms = 1e3 * median(evidence) / n.max(1) as f64;
    for (name, v) in names.iter().zip(&stage_medians) {
        println!("    {name:<14} {v:8.2} s");
        if *name == "detection" {
            println!(
                "      of which identification evidence {evidence_ms:.2} ms per frame (thread time: kit colours and number reads)"
            );
        }
    }
    let peak = peak_rss_mib();
    match peak {
        Some(m) => println!("  peak memory      {m:8.0} MiB (whole process)"),
        None => println!("  peak memory      unknown (no /proc)"),
    }
    if let Some(path) = &a.json {
        let v = serde_json::json!({
            "frames": n,
            "runs": a.runs,
            "threads": threads,
            "decode_s": d,
            "pipeline_s": p,
            "frames_per_s": n as f64 / p,
            "ratio_to_decode": p / d,
            "stages_s": names.iter().zip(&stage_medians).map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
            "evidence_ms_per_frame": evidence_ms,
            "peak_rss_mib": peak,
        });
        let text = serde_json::to_string_pretty(&v).map_err(|e| Failure::Internal(e.into()))?;
        write_atomic(path, text.as_bytes()).map_err(|e| bad(e.into()))?;
    }
    Ok(())
}
