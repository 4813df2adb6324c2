#!/usr/bin/env bash
# The realism gap: the same pipeline figures on the synthetic `real` preset and on real frames,
# side by side, with the realism figures of `gsr realism` (not run by CI: about 6 minutes on 2 cores).
#
#   scripts/realism_gap.sh                  # preset real, seeds 1-10, 20 frames each
#   PRESET=broadcast scripts/realism_gap.sh # the same for another preset
#
# Stills: every frame of the rendered clips (`gsr synth --preset $PRESET --seed S`, 1920x1080)
# is detected alone (`gsr detect --independent`) and scored with `gsr eval-det --roles` against
# its ground truth; the real side is the 224 `dfl/boxes` frames under the same command as
# `scripts/real_report.sh` (`--display-aspect 16:9`, people beyond the lines left out). Figures:
# detection F1 at IoU 0.5, the share of frames with a camera (a frame counts when one of its
# detections has a pitch position), and the role accuracy of matched boxes (the synthetic ground
# truth labels the staff beyond the lines as role other and is scored with them; the DFL labels
# have no staff, so `--skip-other` leaves them out there). The issue's
# tolerance is 0.05 on each. Then one clip (seed $CLIP_SEED, $CLIP_FRAMES frames) through `gsr run`
# scored in image space (`gsr eval --space image`) against snmot060 under `gsr real-report
# --only tracking`: HOTA, IDF1, MOTA and detection F1. The realism table follows (`gsr
# realism` on the stills' clips).
#
# Clips are cached in $OUT/clips (rendered again when missing; remove the folder after a renderer
# change). Needs ../shared/realdata (or $GSR_REALDATA) and python3.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${GSR_REALDATA:-../shared/realdata}"
PRESET=${PRESET:-real}
SEEDS=${SEEDS:-"1 2 3 4 5 6 7 8 9 10"}
FRAMES=${FRAMES:-20}
CLIP_SEED=${CLIP_SEED:-11}
CLIP_FRAMES=${CLIP_FRAMES:-150}
OUT=${OUT:-target/realism-gap}
if [ ! -f "$data/README.md" ]; then
    echo "realism_gap.sh: no real material at $data (set GSR_REALDATA)" >&2
    exit 2
fi
cargo build --release --quiet
GSR=$(realpath target/release/gsr)
commit="$(git rev-parse --short HEAD 2> /dev/null || echo unknown)"
if [ -n "$(git status --porcelain --untracked-files=no 2> /dev/null)" ]; then
    commit="$commit (with uncommitted changes)"
fi
# render_clip ROOT SEED FRAMES: renders the clip of SEED under ROOT unless it is there with
# FRAMES frames, and prints its sequence folder.
render_clip() {
    local root=$1 seed=$2 frames=$3 seq n=0
    seq=$(printf '%s/valid/SNGS-%03d' "$root" "$seed")
    if [ -d "$seq/img1" ]; then n=$(find "$seq/img1" -name '*.jpg' | wc -l); fi
    if [ "$n" -ne "$frames" ]; then
        rm -rf "$seq"
        "$GSR" synth --out "$root" --frames "$frames" --preset "$PRESET" --seed "$seed" \
            --seq "$seed" --quiet > /dev/null || return 1
    fi
    echo "$seq"
}
clips="$OUT/clips/$PRESET"
seqs=()
for s in $SEEDS; do
    seq=$(render_clip "$clips" "$s" "$FRAMES")
    seqs+=("$seq")
done
rm -rf "$OUT/pred"
mkdir -p "$OUT/pred/synth"
for seq in "${seqs[@]}"; do
    name=$(basename "$seq")
    "$GSR" detect "$seq" --independent --out "$OUT/pred/synth/$name" --quiet > /dev/null
done
"$GSR" eval-det --gt "${seqs[@]}" --pred "$OUT/pred/synth" --roles --json "$OUT/synth.json" > /dev/null
"$GSR" detect "$data/dfl/boxes/images" --independent --display-aspect 16:9 --out "$OUT/pred/real" --quiet > /dev/null
"$GSR" eval-det --yolo "$data/dfl/boxes/labels" --pred "$OUT/pred/real" --skip-other --roles --json "$OUT/real.json" > /dev/null
# A clip: `gsr run` defaults, scored in image space, against snmot060 under the real report's
# own command.
clip_root="$OUT/clip/$PRESET"
clip_seq=$(render_clip "$clip_root" "$CLIP_SEED" "$CLIP_FRAMES")
"$GSR" run "$clip_seq" --out "$OUT/pred/clip" --force --quiet > /dev/null
"$GSR" eval --gt "$clip_root" --pred "$OUT/pred/clip" --space image --no-roles --no-teams --no-jerseys --json "$OUT/clip.json" > /dev/null
"$GSR" real-report --data "$data" --only tracking --json "$OUT/snmot060.json" > /dev/null
echo "realism gap, commit $commit, $(date -u +%Y-%m-%d): synthetic preset $PRESET (seeds $SEEDS, $FRAMES frames each, every frame a still) against dfl/boxes; a $CLIP_FRAMES-frame clip (seed $CLIP_SEED) against sequences/snmot060"
python3 - "$OUT" <<'PY'
import glob, json, os, sys
out = sys.argv[1]
def calibrated(folder):
    files = glob.glob(os.path.join(folder, "**", "*.json"), recursive=True)
    with_camera = 0
    for f in files:
        d = json.load(open(f))
        with_camera += any("pitch" in q for q in d.get("detections", []))
    return with_camera / max(len(files), 1), len(files)
rows = []
synth, real = (json.load(open(os.path.join(out, k + ".json"))) for k in ("synth", "real"))
cs, ns = calibrated(os.path.join(out, "pred", "synth"))
cr, nr = calibrated(os.path.join(out, "pred", "real"))
rows.append(("detection F1 (IoU 0.5)", synth["f1"], real["f1"]))
rows.append(("detection precision", synth["precision"], real["precision"]))
rows.append(("detection recall", synth["recall"], real["recall"]))
rows.append(("frames with a camera", cs, cr))
rows.append(("role accuracy of matched boxes", synth["roles"]["accuracy"], real["roles"]["accuracy"]))
for role in ("goalkeeper", "referee"):
    rows.append((role + " recall", synth["roles"]["recall"].get(role), real["roles"]["recall"].get(role)))
print(f"{'figure':34} {'synthetic':>10} {'real':>8} {'gap':>8}  within 0.05")
for name, s, r in rows:
    if s is None or r is None:
        print(f"{name:34} {'n/a':>10} {'n/a':>8}")
        continue
    gap = s - r
    mark = "yes" if abs(gap) <= 0.05 else "no"
    # Only the F1, camera and role rows carry the issue's tolerance.
    if not name.startswith(("detection F1", "frames with", "role accuracy")):
        mark = ""
    print(f"{name:34} {s:10.3f} {r:8.3f} {gap:+8.3f}  {mark}")
print(f"({ns} synthetic frames, {nr} real frames)")
clip = json.load(open(os.path.join(out, "clip.json")))["combined"]
def pct(x):
    return None if x is None else x / 100
figures = json.load(open(os.path.join(out, "snmot060.json")))["figures"]
snmot = {k.split(".")[-1]: v for k, v in figures.items() if k.startswith("tracking.snmot060.")}
print()
print(f"{'clip, image space':34} {'synthetic':>10} {'snmot060':>8} {'gap':>8}")
for name, s, r in (
    ("HOTA", pct(clip.get("GS-HOTA")), snmot.get("hota")),
    ("IDF1", pct(clip.get("IDF1")), snmot.get("idf1")),
    ("MOTA", pct(clip.get("MOTA")), snmot.get("mota")),
    ("detection F1 (CLEAR, IoU 0.5)", clip.get("CLEAR", {}).get("CLR_F1"), snmot.get("det_f1")),
):
    if s is None or r is None:
        print(f"{name:34} {'n/a':>10} {'n/a':>8}")
        continue
    print(f"{name:34} {s:10.3f} {r:8.3f} {s - r:+8.3f}")
PY
echo
"$GSR" realism --synth "${seqs[@]}" --real "$data" --frames-per-seq "$FRAMES"
