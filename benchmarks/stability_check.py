"""The cost of the second-order check (stable, min_curvature) per nlp state.

    python benchmarks/stability_check.py [--bundled]

For every state of the test barge (0:10:40) and, with --bundled, of the bundled model
(0:10:40): the state's solve time, the time of the check (methods.nlp.stability:
active set, inertia by sparse LDL', Lanczos on the shift-inverted KKT), their ratio,
and the verdict; per model the median, smallest and largest ratio. The two are timed
one after the other on the same state in one process, so the ratio holds under load
as far as the load is steady; the 1-minute load average before and after each model
is recorded beside it. Writes benchmarks/stability_check.json.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from eqsolve.methods.nlp.solver import NLP
from eqsolve.methods.nlp.stability import state_stability
from eqsolve.model.loader import load_problem

ROOT = Path(__file__).resolve().parents[1]
CASES = {"barge": ROOT / "tests" / "data" / "barge_two_spheres.toml",
         "bundled": ROOT / "problems" / "ac313_1to5.toml"}


def measure(path, heels):
    load_before = os.getloadavg()[0]
    m = NLP(load_problem(path), {"sensitivity": False})
    start, rows = m.upright(), []
    for heel in heels:
        t0 = time.perf_counter()
        a = m.solve_state(np.radians(heel), start)
        solve_s = time.perf_counter() - t0
        if not a.converged:
            rows.append({"heel_deg": heel, "converged": False})
            continue
        start = a.result
        t0 = time.perf_counter()
        out = state_stability(m.solver, a.result)
        check_s = time.perf_counter() - t0
        rows.append({"heel_deg": heel, "converged": True, "solve_s": solve_s,
                     "check_s": check_s, "ratio": check_s / solve_s, **out})
    ratios = [r["ratio"] for r in rows if r["converged"]]
    summary = ({"median_ratio": float(np.median(ratios)), "min_ratio": float(min(ratios)),
                "max_ratio": float(max(ratios))} if ratios else None)
    return {"n_unknowns": m.solver.model.n_x, "states": rows, "summary": summary,
            "load_average_1min": [load_before, os.getloadavg()[0]]}


def main(argv):
    heels = [0.0, 10.0, 20.0, 30.0, 40.0]
    names = ["barge"] + (["bundled"] if "--bundled" in argv else [])
    result = {name: measure(CASES[name], heels) for name in names}
    for name, res in result.items():
        print(f"{name}: {res['n_unknowns']} unknowns")
        for r in res["states"]:
            if r["converged"]:
                print(f"  {r['heel_deg']:5.1f} deg  solve {r['solve_s']:7.3f} s  check "
                      f"{r['check_s']:6.3f} s  ratio {r['ratio']:.3f}  stable {r['stable']}  "
                      f"min_curvature {r['min_curvature']}")
            else:
                print(f"  {r['heel_deg']:5.1f} deg  not converged")
        if res["summary"]:
            print(f"  ratio median {res['summary']['median_ratio']:.3f} (min "
                  f"{res['summary']['min_ratio']:.3f}, max {res['summary']['max_ratio']:.3f})")
    (ROOT / "benchmarks" / "stability_check.json").write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main(sys.argv[1:])
