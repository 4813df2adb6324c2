#!/usr/bin/env bash
# Clip-level detection + tracking benchmark (issue 5): the 750-frame 1920x1080 `broadcast`
# clip of scripts/bench_calib.sh (seed 1, target/bench-calib, rendered when missing), then
# `gsr track` on it three times. `gsr track` times its stages; detection includes decoding
# every JPEG frame again (calibration decodes them once more before it). Prints per run the
# stage times and peak memory, then the median detection + tracking time and frames/s.
set -euo pipefail
cd "$(dirname "$0")/.."
seq=$(scripts/bench_clip.sh)
bin=target/release/gsr
dt=()
for run in 1 2 3; do
  out=$(mktemp -d)
  /usr/bin/time -f "%e %M" -o "$out/time" "$bin" track "$seq" --out "$out/pred" --quiet > "$out/log"
  read -r secs kb < "$out/time"
  line=$(grep "time:" "$out/log")
  det=$(echo "$line" | sed -E 's/.*detection ([0-9.]+) s.*/\1/')
  trk=$(echo "$line" | sed -E 's/.*tracking ([0-9.]+) s.*/\1/')
  echo "run $run:$line; whole run ${secs} s, peak ${kb} kB"
  dt+=("$(echo "$det + $trk" | bc -l)")
  rm -rf "$out"
done
median=$(printf '%s\n' "${dt[@]}" | sort -n | sed -n 2p)
echo "median detection + tracking $(printf '%.2f' "$median") s for 750 frames: $(echo "750 / $median" | bc -l | xargs printf '%.1f') frames/s ($(nproc) cores)"
