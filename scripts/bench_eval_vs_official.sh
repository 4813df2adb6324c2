#!/usr/bin/env bash
# Side-by-side timing of `gsr eval` (release build) and sn-trackeval 0.4.0 on generated
# 750-frame, 25-athlete sequences: one sequence, and a split of 4 sequences.
set -euo pipefail
cd "$(dirname "$0")/.."
py=$(scripts/official_venv.sh)
cargo build --release --quiet --bin gsr
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for seqs in 1 4; do
  target/release/gsr gen-eval-cases --out "$work/s$seqs" --benchmark 750 25 "$seqs" > /dev/null
  "$py" scripts/bench_eval_vs_official.py target/release/gsr "$work/s$seqs/case-0000" --repeats "${REPEATS:-5}"
done
