#!/usr/bin/env bash
# Cross-check `gsr eval` against the official evaluator (sn-trackeval 0.4.0, from PyPI) on
# randomly generated cases; fails if any figure differs by more than 1e-6 points.
# XCHECK_CASES (default 200) and XCHECK_SEED (default 1) choose the cases.
set -euo pipefail
cd "$(dirname "$0")/.."
py=$(scripts/official_venv.sh)
cargo build --quiet --bin gsr
cases=$(mktemp -d)
trap 'rm -rf "$cases"' EXIT
target/debug/gsr gen-eval-cases --out "$cases" --cases "${XCHECK_CASES:-200}" --seed "${XCHECK_SEED:-1}"
"$py" scripts/xcheck_official.py target/debug/gsr "$cases"
