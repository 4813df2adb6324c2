#!/usr/bin/env python3
"""Cross-check `gsr eval` against the official evaluator (sn-trackeval 0.4.0) on generated cases.

Usage: xcheck_official.py GSR_BINARY CASES_DIR [--tolerance 1e-6]
       xcheck_official.py --official-only CASE_DIR
       xcheck_official.py --record CASE_DIR OUT_JSON

For every CASES_DIR/case-*/ (written by `gsr gen-eval-cases`), runs the official SoccerNetGS
dataset with the HOTA, CLEAR and Identity metrics in this process and `gsr eval --json` as a
subprocess with the same settings, and compares every figure (GS-HOTA, DetA, AssA, LocA, DetRe,
DetPr, AssRe, AssPr in percent; TP, FN, FP per alpha) per sequence and combined, every field of
the official CLEAR and Identity metrics (threshold 0.5: MOTA, MOTP, IDSW, MT/PT/ML, Frag, IDF1,
IDP, IDR, ...), and the percent headline figures `gsr eval` derives from them. Exits 1 on any
difference above the tolerance, or when a case whose predictions copy the ground truth does not
score 100 (GS-HOTA, MOTA and IDF1).
"""
import argparse
import contextlib
import io
import json
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import trackeval

CLEAR_FIELDS = ["MOTA", "MOTP", "MODA", "CLR_Re", "CLR_Pr", "MTR", "PTR", "MLR", "sMOTA", "CLR_F1",
                "FP_per_frame", "MOTAL", "MOTP_sum", "CLR_TP", "CLR_FN", "CLR_FP", "IDSW", "MT",
                "PT", "ML", "Frag", "CLR_Frames"]
IDENTITY_FIELDS = ["IDF1", "IDR", "IDP", "IDTP", "IDFN", "IDFP"]
# Headline figures of `gsr eval` (percent for ratios) and where they come from.
HEADLINE = [("MOTA", "CLEAR", "MOTA", 100.0), ("MOTP", "CLEAR", "MOTP", 100.0),
            ("IDF1", "Identity", "IDF1", 100.0), ("IDP", "Identity", "IDP", 100.0),
            ("IDR", "Identity", "IDR", 100.0), ("IDSW", "CLEAR", "IDSW", 1.0),
            ("MT", "CLEAR", "MT", 1.0), ("ML", "CLEAR", "ML", 1.0)]
THRESHOLD = 0.5

FIELDS = [("GS-HOTA", "HOTA"), ("DetA", "DetA"), ("AssA", "AssA"), ("LocA", "LocA"),
          ("DetRe", "DetRe"), ("DetPr", "DetPr"), ("AssRe", "AssRe"), ("AssPr", "AssPr")]


def official(case_dir, cfg, out_dir):
    eval_cfg = trackeval.Evaluator.get_default_eval_config()
    eval_cfg.update({
        "USE_PARALLEL": False, "BREAK_ON_ERROR": True, "RETURN_ON_ERROR": False,
        "PRINT_RESULTS": False, "PRINT_ONLY_COMBINED": False, "PRINT_CONFIG": False,
        "TIME_PROGRESS": False, "DISPLAY_LESS_PROGRESS": True, "OUTPUT_SUMMARY": False,
        "OUTPUT_EMPTY_CLASSES": True, "OUTPUT_DETAILED": False, "PLOT_CURVES": False,
    })
    image = cfg["space"] == "image"
    ds_cfg = trackeval.datasets.SoccerNetGS.get_default_dataset_config()
    ds_cfg.update({
        "GT_FOLDER": str(case_dir / "gt"),
        "TRACKERS_FOLDER": str(case_dir / "pred"),
        "OUTPUT_FOLDER": str(out_dir),
        "TRACKERS_TO_EVAL": [cfg["tracker"]],
        "SPLIT_TO_EVAL": cfg["split"],
        "TRACKER_SUB_FOLDER": "",
        "SEQ_INFO": {s: None for s in cfg["sequences"]},
        "EVAL_SPACE": cfg["space"],
        "EVAL_DIST_TOL": cfg["tau"],
        # `gsr eval --space image` is plain HOTA: no identity check.
        "USE_ROLES": cfg["use_roles"] and not image,
        "USE_TEAMS": cfg["use_teams"] and not image,
        "USE_JERSEY_NUMBERS": cfg["use_jerseys"] and not image,
        "PRINT_CONFIG": False,
    })
    with contextlib.redirect_stdout(io.StringIO()):
        evaluator = trackeval.Evaluator(eval_cfg)
        dataset = trackeval.datasets.SoccerNetGS(ds_cfg)
        metric_cfg = {"THRESHOLD": THRESHOLD, "PRINT_CONFIG": False}
        metrics = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR(metric_cfg),
                   trackeval.metrics.Identity(metric_cfg)]
        res, msg = evaluator.evaluate([dataset], metrics)
    r = res["SoccerNetGS"][cfg["tracker"]]
    if r is None:
        raise RuntimeError(f"official evaluator failed: {msg}")

    def pick(x):
        # HOTA figures at the top level (as before), CLEAR and Identity under their names.
        d = dict(x["HOTA"])
        d["CLEAR"] = x["CLEAR"]
        d["Identity"] = x["Identity"]
        return d

    out = {"sequences": {}, "combined": None}
    for seq in cfg["sequences"]:
        out["sequences"][seq] = pick(r[seq]["person"])
    out["combined"] = pick(r["COMBINED_SEQ"]["person"])
    return out


def run_gsr(binary, case_dir, cfg, out_json):
    cmd = [binary, "eval", "--gt", str(case_dir / "gt"), "--pred", str(case_dir / "pred"),
           "--split", cfg["split"], "--tracker", cfg["tracker"], "--seqs", ",".join(cfg["sequences"]),
           "--tau", repr(cfg["tau"]), "--space", cfg["space"], "--json", str(out_json)]
    if not cfg["use_roles"]:
        cmd.append("--no-roles")
    if not cfg["use_teams"]:
        cmd.append("--no-teams")
    if not cfg["use_jerseys"]:
        cmd.append("--no-jerseys")
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"gsr eval failed ({p.returncode}): {p.stderr.strip()}")
    return json.loads(pathlib.Path(out_json).read_text())


def compare(label, ours, theirs, tol, problems):
    worst = 0.0
    for key, official_key in FIELDS:
        o = float(ours[key])
        t = 100.0 * float(np.mean(theirs[official_key]))
        d = abs(o - t)
        worst = max(worst, d)
        if not d <= tol:
            problems.append(f"{label} {key}: gsr {o!r} official {t!r} (diff {d:.3g})")
    for a, row in enumerate(ours["per_alpha"]):
        for key, official_key in (("TP", "HOTA_TP"), ("FN", "HOTA_FN"), ("FP", "HOTA_FP")):
            t = float(theirs[official_key][a])
            if row[key] != t:
                problems.append(f"{label} alpha {row['alpha']:.2f} {key}: gsr {row[key]} official {t}")
    for group, keys in (("CLEAR", CLEAR_FIELDS), ("Identity", IDENTITY_FIELDS)):
        for key in keys:
            o = float(ours[group][key])
            t = float(theirs[group][key])
            d = abs(o - t)
            worst = max(worst, d)
            if not d <= tol:
                problems.append(f"{label} {group} {key}: gsr {o!r} official {t!r} (diff {d:.3g})")
    for key, group, official_key, scale in HEADLINE:
        o = float(ours[key])
        t = scale * float(theirs[group][official_key])
        d = abs(o - t)
        worst = max(worst, d)
        if not d <= tol:
            problems.append(f"{label} {key}: gsr {o!r} official {t!r} (diff {d:.3g})")
    return worst


FIGURES_PER_RESULT = len(FIELDS) + 3 * 19 + len(CLEAR_FIELDS) + len(IDENTITY_FIELDS) + len(HEADLINE)


def official_only(case_dir):
    """Evaluate one case with the official evaluator alone (used for timing)."""
    case_dir = pathlib.Path(case_dir)
    cfg = json.loads((case_dir / "case.json").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        res = official(case_dir, cfg, pathlib.Path(tmp))
    print(f"official GS-HOTA {100.0 * float(np.mean(res['combined']['HOTA'])):.4f}")
    return 0


def record(case_dir, out_file):
    """Write the official figures of one case (percent, and TP/FN/FP per alpha) to a JSON file."""
    case_dir = pathlib.Path(case_dir)
    cfg = json.loads((case_dir / "case.json").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        res = official(case_dir, cfg, pathlib.Path(tmp))

    def figures(r):
        # HOTA figures only: the recorded reference files stay as they were.
        out = {key: 100.0 * float(np.mean(r[official_key])) for key, official_key in FIELDS}
        for key, official_key in (("TP", "HOTA_TP"), ("FN", "HOTA_FN"), ("FP", "HOTA_FP")):
            out[key] = [int(v) for v in r[official_key]]
        return out

    doc = {
        "evaluator": "sn-trackeval 0.4.0 (SoccerNetGS dataset, HOTA metric, settings of case.json)",
        "sequences": {s: figures(res["sequences"][s]) for s in cfg["sequences"]},
        "combined": figures(res["combined"]),
    }
    pathlib.Path(out_file).write_text(json.dumps(doc, indent=1) + "\n")
    return 0


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--official-only":
        return official_only(sys.argv[2])
    if len(sys.argv) == 4 and sys.argv[1] == "--record":
        return record(sys.argv[2], sys.argv[3])
    ap = argparse.ArgumentParser()
    ap.add_argument("gsr")
    ap.add_argument("cases")
    ap.add_argument("--tolerance", type=float, default=1e-6)
    args = ap.parse_args()
    cases = sorted(p for p in pathlib.Path(args.cases).iterdir() if (p / "case.json").is_file())
    if not cases:
        print(f"no cases under {args.cases}", file=sys.stderr)
        return 1
    problems = []
    worst = 0.0
    figures = 0
    kinds = {"pitch": 0, "image": 0, "exact_copy": 0, "identity_off": 0}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for case_dir in cases:
            cfg = json.loads((case_dir / "case.json").read_text())
            kinds[cfg["space"]] += 1
            kinds["exact_copy"] += cfg["exact_copy"]
            kinds["identity_off"] += not (cfg["use_roles"] and cfg["use_teams"] and cfg["use_jerseys"])
            try:
                theirs = official(case_dir, cfg, tmp / case_dir.name)
                ours = run_gsr(args.gsr, case_dir, cfg, tmp / f"{case_dir.name}.json")
            except Exception as e:  # report and go on, so one run shows every failure
                problems.append(f"{case_dir.name}: {e}")
                continue
            for seq in cfg["sequences"]:
                worst = max(worst, compare(f"{case_dir.name} {seq}", ours["sequences"][seq],
                                           theirs["sequences"][seq], args.tolerance, problems))
                figures += FIGURES_PER_RESULT
            worst = max(worst, compare(f"{case_dir.name} COMBINED", ours["combined"],
                                       theirs["combined"], args.tolerance, problems))
            figures += FIGURES_PER_RESULT
            if cfg["exact_copy"]:
                for name, res in [("COMBINED", ours["combined"])] + list(ours["sequences"].items()):
                    gt_has_people = res["per_alpha"][0]["TP"] + res["per_alpha"][0]["FN"] > 0
                    for key in ("GS-HOTA", "MOTA", "IDF1"):
                        if gt_has_people and abs(res[key] - 100.0) > 1e-9:
                            problems.append(f"{case_dir.name} {name}: GT as predictions scores "
                                            f"{key} {res[key]!r}, not 100")
    print(f"cross-check: {len(cases)} cases ({kinds['pitch']} pitch, {kinds['image']} image, "
          f"{kinds['exact_copy']} exact copies, {kinds['identity_off']} with identity parts off), "
          f"{figures} figures compared, largest difference {worst:.3g} points")
    for p in problems[:50]:
        print("MISMATCH", p)
    if problems:
        print(f"{len(problems)} problems", file=sys.stderr)
        return 1
    print(f"cross-check passed: every figure (HOTA, CLEAR, Identity) within {args.tolerance:g} "
          f"of sn-trackeval 0.4.0")
    return 0


if __name__ == "__main__":
    sys.exit(main())
