"""The cost of the second-order check (stable, min_curvature) per nlp state.

    python benchmarks/stability_check.py [--bundled]

For every state of the test barge (0:10:40) and, with --bundled, of the bundled model
(0:10:40): the state's solve time, the time of the check (methods.nlp.stability:
active set, inertia by sparse LDL', Lanczos on the shift-inverted KKT), their ratio,
and the verdict. Writes benchmarks/stability_check.json.
"""

from __future__ import annotations

import json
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
    return {"n_unknowns": m.solver.model.n_x, "states": rows}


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
                      f"min_curvature {r['min_curvature']:.3e}")
            else:
                print(f"  {r['heel_deg']:5.1f} deg  not converged")
    (ROOT / "benchmarks" / "stability_check.json").write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main(sys.argv[1:])
