#!/usr/bin/env bash
# The clip of the clip-level benchmarks: a 750-frame 1920x1080 `broadcast` clip (seed 1) in
# target/bench-calib, rendered with the release binary when missing or incomplete. Prints the
# sequence folder. Used by scripts/bench_calib.sh and scripts/bench_track.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
seq=target/bench-calib/valid/SNGS-001
if [ ! -f "$seq/Labels-GameState.json" ] || [ "$(ls "$seq/img1" | wc -l)" -ne 750 ]; then
  rm -rf target/bench-calib
  target/release/gsr synth --out target/bench-calib --frames 750 --seed 1 --preset broadcast --quiet
fi
echo "$seq"
