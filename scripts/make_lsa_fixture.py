#!/usr/bin/env python3
"""Write tests/data/lsa_scipy_ties.json: tie-heavy score matrices and the assignment
scipy.optimize.linear_sum_assignment (as the official evaluator calls it, on -score) picks for
each. tests/assignment_vs_scipy.rs checks that gsr picks the same pairs.

Usage: $(scripts/official_venv.sh) scripts/make_lsa_fixture.py
"""
import json
import pathlib
import random

import numpy as np
from scipy.optimize import linear_sum_assignment

random.seed(7)
cases = []
for k in range(1500):
    r, c = random.randint(1, 6), random.randint(1, 6)
    values = random.choice([[0, 0, 1, 2], [0, 1], [0, 0.25, 0.5], [0, 0.3, 0.3, 0.7, 1.0]])
    m = np.array([[random.choice(values) for _ in range(c)] for _ in range(r)], dtype=float)
    if k % 5 == 0:
        # Duplicate columns: two predictions at the same place with the same identity.
        j = random.randrange(c)
        m = np.concatenate([m, m[:, j:j + 1]], axis=1)
    rows, cols = linear_sum_assignment(-m)
    cases.append({"rows": int(m.shape[0]), "cols": int(m.shape[1]),
                  "score": m.flatten().tolist(),
                  "pairs": sorted([int(a), int(b)] for a, b in zip(rows, cols))})
out = pathlib.Path(__file__).resolve().parent.parent / "tests" / "data" / "lsa_scipy_ties.json"
out.write_text(json.dumps({"scipy": __import__("scipy").__version__, "cases": cases}, separators=(",", ":")))
print(f"wrote {len(cases)} cases to {out}")
