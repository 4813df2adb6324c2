#!/usr/bin/env bash
# Jersey reading per shirt-number typeface, on synthetic clips.
#
#   scripts/font_report.sh [FONT ...]        (default: every embedded font)
#
# For each font: broadcast clips of seeds $SEEDS ($FRAMES frames, 1920x1080) drawn with
# `gsr synth --number-font FONT` (and `--outlined-numbers` for the FONT+outlined variant, e.g.
# `lato-black+outlined`), identification alone (`gsr run --oracle calibration,tracking`: the
# cameras and tracks are the ground truth's), scored with `gsr eval-id`. Prints one row per font:
# its purpose (template / tuning / report, see `gsr synth --list-number-fonts`), tracklet-level
# jersey precision (right numbers over numbers given) and recall (right numbers over tracklets
# whose number is annotated), and team and role accuracy of matched boxes.
#
# Clips are cached in $OUT/clips/PRESET/FONT (rendered again only when missing or of another
# length, not when the renderer changed: remove $OUT/clips after a renderer change); each run
# writes the predictions anew. Not run by CI (about 30 s of rendering per clip); the figures in the README
# name the commit they came from.
set -euo pipefail
# GSR=path/to/gsr measures another build (e.g. a baseline) with the same clips.
if [ -n "${GSR:-}" ]; then GSR=$(realpath "$GSR"); fi
cd "$(dirname "$0")/.."
SEEDS=${SEEDS:-"1 2 3 4 5"}
FRAMES=${FRAMES:-150}
PRESET=${PRESET:-broadcast}
OUT=${OUT:-target/font-report}
if [ -z "${GSR:-}" ]; then
    cargo build --release --quiet
    GSR=$(realpath target/release/gsr)
fi
fonts=$("$GSR" synth --list-number-fonts | awk '{print $1}')
if [ -z "$fonts" ]; then
    echo "font_report: $GSR lists no number fonts" >&2
    exit 2
fi
if [ $# -eq 0 ]; then
    # shellcheck disable=SC2086 # one font name a word
    set -- $fonts
fi
mkdir -p "$OUT"
printf '%-32s %-9s %10s %7s %10s %7s %6s %6s\n' font purpose jersey prec% numbered recall% team% role%
for spec in "$@"; do
    font=${spec%+outlined}
    extra=()
    if [ "$font" != "$spec" ]; then extra=(--outlined-numbers); fi
    purpose=$("$GSR" synth --list-number-fonts | awk -v f="$font" '$1 == f {print $2}')
    if [ -z "$purpose" ]; then
        echo "font_report: unknown font $font" >&2
        exit 2
    fi
    clips="$OUT/clips/$PRESET/$spec"
    for s in $SEEDS; do
        seq_dir=$(printf '%s/valid/SNGS-%03d' "$clips" "$s")
        n=0
        if [ -d "$seq_dir/img1" ]; then n=$(find "$seq_dir/img1" -name "*.jpg" | wc -l); fi
        if [ ! -f "$seq_dir/Labels-GameState.json" ] || [ "$n" -ne "$FRAMES" ]; then
            "$GSR" synth --out "$clips" --frames "$FRAMES" --preset "$PRESET" --seed "$s" \
                --seq "$s" --number-font "$font" ${extra[@]+"${extra[@]}"} --quiet
        fi
    done
    pred="$OUT/pred/$PRESET/$spec"
    rm -rf "$pred"
    # Only the seeds asked for: a root of exactly those sequences.
    gt="$OUT/gt/$PRESET/$spec"
    rm -rf "$gt"
    mkdir -p "$gt/valid"
    for s in $SEEDS; do
        ln -s "$(realpath "$(printf '%s/valid/SNGS-%03d' "$clips" "$s")")" "$gt/valid/"
    done
    "$GSR" run "$gt/valid" --out "$pred" --oracle calibration,tracking --quiet >/dev/null
    line=$("$GSR" eval-id --gt "$gt" --pred "$pred" | awk '$1 == "COMBINED"')
    # COMBINED matched missed team% role% right/given prec% right/numbered recall% det-rec%
    read -r _ _ _ team role given prec numbered recall _ <<<"$line"
    printf '%-32s %-9s %10s %7s %10s %7s %6s %6s\n' "$spec" "$purpose" "$given" "$prec" \
        "$numbered" "$recall" "$team" "$role"
done
