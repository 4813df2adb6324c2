#!/usr/bin/env bash
# Clip-level end-to-end benchmark (issue 7): the 750-frame 1920x1080 `broadcast` clip of
# scripts/bench_clip.sh (seed 1, target/bench-calib, rendered when missing), then `gsr bench`
# on it: decode-only and whole-pipeline runs alternated, medians of 3, stage times, ratio to
# the decode time and peak memory. Figures also go to target/bench-run.json.
set -euo pipefail
cd "$(dirname "$0")/.."
seq=$(scripts/bench_clip.sh)
target/release/gsr bench "$seq" --runs "${RUNS:-3}" --json target/bench-run.json
