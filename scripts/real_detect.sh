#!/usr/bin/env bash
# Detection and tracking on the real frames of ../shared/realdata (issue 5), written under
# docs/real/ (git-ignored: the frames belong to their broadcasters and are not committed):
# - dfl/: `gsr detect --independent --display-aspect 16:9` on the DFL box frames, overlays
#   with the YOLO ground truth in magenta, then `gsr eval-det --yolo` (players, goalkeepers,
#   referees; ball excluded; people beyond the lines, role other, left out) per image and in total;
# - sequences/: `gsr track` on lei_liv_512 (squashed 16:9) and ind_tha (every 10th frame,
#   2.5 frames/s) with the track overlays, for checking tracks by eye.
set -euo pipefail
cd "$(dirname "$0")/.."
real=${REALDATA:-../shared/realdata}
[ -d "$real/dfl/boxes" ] || { echo "no $real/dfl/boxes (set REALDATA)" >&2; exit 2; }
cargo build --release --quiet
bin=target/release/gsr
out=docs/real
rm -rf "$out"
mkdir -p "$out"
"$bin" detect "$real/dfl/boxes/images" --out "$out/dfl" --independent --display-aspect 16:9 \
  --overlay --draw-yolo "$real/dfl/boxes/labels" --quiet
"$bin" eval-det --pred "$out/dfl" --yolo "$real/dfl/boxes/labels" --skip-other --per-image \
  --json "$out/dfl-eval.json"
"$bin" track "$real/sequences/lei_liv_512" --out "$out/sequences/pred-lei_liv" \
  --display-aspect 16:9 --overlay "$out/sequences" --quiet
"$bin" track "$real/sequences/ind_tha" --out "$out/sequences/pred-ind_tha" --fps 2.5 \
  --overlay "$out/sequences" --quiet
echo "overlays in $out/dfl/*.png and $out/sequences/*/"
