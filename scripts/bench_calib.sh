#!/usr/bin/env bash
# Clip-level calibration benchmark (issue 4): a 750-frame 1920x1080 `broadcast` clip rendered
# once (seed 1, into target/bench-calib), then `gsr calib` on it three times. Prints the
# median wall time, frames/s, calibrated frames and the peak memory of each run.
set -euo pipefail
cd "$(dirname "$0")/.."
seq=$(scripts/bench_clip.sh)
bin=target/release/gsr
times=()
for run in 1 2 3; do
  out=$(mktemp -d)
  /usr/bin/time -f "%e %M" -o "$out/time" "$bin" calib "$seq" --out "$out/calib" --quiet > "$out/log"
  read -r secs kb < "$out/time"
  echo "run $run: $(cat "$out/log"); ${secs} s, peak ${kb} kB"
  times+=("$secs")
  rm -rf "$out"
done
median=$(printf '%s\n' "${times[@]}" | sort -n | sed -n 2p)
echo "median ${median} s for 750 frames: $(echo "750 / $median" | bc -l | xargs printf '%.1f') frames/s ($(nproc) cores)"
