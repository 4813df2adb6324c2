#!/usr/bin/env python3
"""Turn a rendered clip into a cross-check case whose predictions are its ground truth.

Usage: synth_gt_case.py SYNTH_ROOT SPLIT CASE_DIR

Links SYNTH_ROOT as CASE_DIR/gt, writes every object annotation that has a pitch box (balls
included; the evaluators drop them) as CASE_DIR/pred/SoccerNetGS-SPLIT/gt/SNGS-XXX.json, and a
case.json with the official default settings and exact_copy true (so the cross-check also
requires a score of 100 from both evaluators).
"""
import json
import os
import pathlib
import sys


def main():
    root, split, case = pathlib.Path(sys.argv[1]).resolve(), sys.argv[2], pathlib.Path(sys.argv[3])
    seqs = sorted(p.name for p in (root / split).iterdir() if (p / "Labels-GameState.json").is_file())
    (case / "pred" / f"SoccerNetGS-{split}" / "gt").mkdir(parents=True, exist_ok=True)
    os.symlink(root, case / "gt")
    for seq in seqs:
        labels = json.loads((root / split / seq / "Labels-GameState.json").read_text())
        preds = [dict(a, confidence=1.0) for a in labels["annotations"]
                 if a["supercategory"] == "object" and a.get("bbox_pitch") is not None]
        (case / "pred" / f"SoccerNetGS-{split}" / "gt" / f"{seq}.json").write_text(
            json.dumps({"predictions": preds}))
    (case / "case.json").write_text(json.dumps({
        "split": split, "tracker": "gt", "tau": 5.0, "use_roles": True, "use_teams": True,
        "use_jerseys": True, "space": "pitch", "exact_copy": True, "sequences": seqs}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
