#!/usr/bin/env bash
# Every real-footage figure: runs `gsr real-report` on ../shared/realdata (or $GSR_REALDATA) and
# writes its text and JSON output, stamped with the commit they were made on.
#
#   scripts/real_report.sh                 # writes docs/real-report.txt and docs/real-report.json
#   scripts/real_report.sh --check         # also holds the floors of scripts/real_floors.json
#   scripts/real_report.sh --out DIR ...   # writes DIR/real-report.{txt,json} instead
#
# Without the real material it prints a message and exits 0, unless CI=true (then it fails).
# Video sources need ffmpeg; it is installed with apt-get when missing. About 12 minutes on
# 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${GSR_REALDATA:-../shared/realdata}"
out=docs
floors=()
while [ $# -gt 0 ]; do
  case "$1" in
    --check) floors=(--floors scripts/real_floors.json); shift ;;
    --out) out="$2"; shift 2 ;;
    *) echo "real_report.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
if [ ! -f "$data/README.md" ]; then
  if [ "${CI:-}" = "true" ]; then
    echo "real_report.sh: the real material is missing ($data) and CI=true" >&2
    exit 1
  fi
  echo "real_report.sh: no real material at $data; skipped (set GSR_REALDATA to its folder)"
  exit 0
fi
if ! command -v ffmpeg > /dev/null; then
  echo "real_report.sh: installing ffmpeg (video sources)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -qq ffmpeg > /dev/null 2>&1 || { apt-get update -qq > /dev/null && apt-get install -y -qq ffmpeg > /dev/null; }
fi
cargo build --release --quiet
commit="$(git rev-parse HEAD 2> /dev/null || echo unknown)"
if [ -n "$(git status --porcelain --untracked-files=no 2> /dev/null)" ]; then
  commit="$commit (with uncommitted changes)"
fi
mkdir -p "$out"
tmp_txt="$out/.real-report.txt.tmp"
set +e
{
  echo "gsr real-report on $data, commit $commit, $(date -u +%Y-%m-%d), $(nproc) cores"
  ./target/release/gsr real-report --data "$data" --json "$out/real-report.json" --commit "$commit" "${floors[@]}"
} 2>&1 | tee "$tmp_txt"
status=${PIPESTATUS[0]}
set -e
mv "$tmp_txt" "$out/real-report.txt"
exit "$status"
