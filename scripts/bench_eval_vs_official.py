#!/usr/bin/env python3
"""Side-by-side timing of `gsr eval` and the official evaluator on the same files.

Usage: bench_eval_vs_official.py GSR_BINARY CASE_DIR [--repeats N]

Times, in one run on this machine: the `gsr eval` process; the official evaluator as a process
(Python start-up, imports and evaluation: what a user waits for); and the official evaluation
alone inside an already started interpreter. Reports medians over the repeats and the ratios.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import xcheck_official  # noqa: E402


def wall(cmd):
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("gsr")
    ap.add_argument("case")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    case = pathlib.Path(args.case)
    cfg = json.loads((case / "case.json").read_text())
    gsr_cmd = [args.gsr, "eval", "--gt", str(case / "gt"), "--pred", str(case / "pred"),
               "--split", cfg["split"], "--tracker", cfg["tracker"]]
    official_cmd = [sys.executable, str(HERE / "xcheck_official.py"), "--official-only", str(case)]
    gsr_t, off_t, off_in = [], [], []
    for _ in range(args.repeats):  # interleaved, so both see the same machine load
        gsr_t.append(wall(gsr_cmd))
        off_t.append(wall(official_cmd))
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            xcheck_official.official(case, cfg, pathlib.Path(tmp))
            off_in.append(time.perf_counter() - t)
    g, o, oi = (statistics.median(x) for x in (gsr_t, off_t, off_in))
    gt_files = sorted((case / "gt").rglob("Labels-GameState.json"))
    size_mb = sum(f.stat().st_size for f in gt_files) / 1e6
    print(f"case: {len(cfg['sequences'])} sequence(s), {size_mb:.1f} MB of ground truth; "
          f"medians of {args.repeats} interleaved runs")
    print(f"  gsr eval (process)                   {1000 * g:9.1f} ms")
    print(f"  official (process: start-up + eval)  {1000 * o:9.1f} ms   ratio {o / g:6.1f}x")
    print(f"  official (evaluation alone)          {1000 * oi:9.1f} ms   ratio {oi / g:6.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
