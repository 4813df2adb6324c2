#!/usr/bin/env bash
# Cross-check `gsr eval` against the official evaluator (sn-trackeval 0.4.0, from PyPI) on
# randomly generated cases and on a rendered clip whose ground truth is used as predictions;
# compares HOTA, CLEAR and Identity figures; fails if any differs by more than 1e-6 or the
# ground truth does not score 100.
# XCHECK_CASES (default 200) and XCHECK_SEED (default 1) choose the cases.
set -euo pipefail
cd "$(dirname "$0")/.."
py=$(scripts/official_venv.sh)
cargo build --quiet --bin gsr
gsr="${CARGO_TARGET_DIR:-target}/debug/gsr"
cases=$(mktemp -d)
trap 'rm -rf "$cases"' EXIT
"$gsr" gen-eval-cases --out "$cases" --cases "${XCHECK_CASES:-200}" --seed "${XCHECK_SEED:-1}"
"$py" scripts/xcheck_official.py "$gsr" "$cases"

# A rendered clip's ground truth used as predictions must score 100 with both evaluators.
synth=$(mktemp -d)
trap 'rm -rf "$cases" "$synth"' EXIT
"$gsr" synth --out "$synth/root" --frames 20 --size 960x540 --seed 5 --quiet
"$py" scripts/synth_gt_case.py "$synth/root" valid "$synth/cases/case-synth"
"$py" scripts/xcheck_official.py "$gsr" "$synth/cases"
