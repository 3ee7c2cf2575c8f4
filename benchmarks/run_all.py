"""Speed figures of eqsolve, measured side by side in one process.

    python benchmarks/run_all.py [--quick]

Prints (and writes benchmarks/results.json):
  1. drainage, bundled model, 0:5:90 (19 states): wall time;
  2. nlp flexible on the strapped barge (tests/data): build time, time per state
     after the first, at three bag mesh sizes, with the fitted exponent of time per
     state against the number of unknowns;
  3. nlp flexible on the bundled model, 0:5:20 (5 states): build, first state,
     time per state after the first, iterations;
  4. rigid nlp / drainage wall-time ratio on the bundled model (same heels).
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from eqsolve.methods import drainage
from eqsolve.methods.nlp import api as nlp
from eqsolve.model.loader import load_problem

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"
BARGE = ROOT / "tests" / "data" / "barge_two_spheres.toml"


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def per_state(curve):
    walls = [s.record["wall_s"] for s in curve.states]
    iters = [s.record["iterations"] for s in curve.states]
    return walls, iters


def main(argv=None):
    quick = "--quick" in (argv or sys.argv[1:])
    out = {}
    heels = list(np.arange(0.0, 90.1, 5.0))
    prob = load_problem(BUNDLED)
    curve, wall = timed(lambda: drainage.solve_curve(prob, heels, {}))
    out["drainage_bundled_19_states_s"] = wall
    print(f"drainage, bundled model, 19 states: {wall:.2f} s")

    rows = []
    barge = load_problem(BARGE)
    for size in ([0.12, 0.08] if quick else [0.12, 0.08, 0.05]):
        p = dataclasses.replace(
            barge, bags=tuple(dataclasses.replace(b, mesh_size=size) for b in barge.bags))
        c, wall = timed(lambda p=p: nlp.solve_curve(p, [0.0, 10.0, 20.0, 30.0], {}))
        walls, iters = per_state(c)
        n_x = c.settings["n_unknowns"]
        after = float(np.mean(walls[1:]))
        rows.append({"bag_mesh_size_m": size, "n_unknowns": n_x,
                     "build_s": c.settings["build_s"], "per_state_after_first_s": after,
                     "iterations": iters, "all_converged": all(s.record["converged"]
                                                               for s in c.states)})
        print(f"nlp barge, bag mesh {size}: {n_x} unknowns, build {c.settings['build_s']:.1f} s,"
              f" {after:.2f} s/state after the first, iterations {iters}")
    n = np.array([r["n_unknowns"] for r in rows], float)
    t = np.array([r["per_state_after_first_s"] for r in rows])
    slope = float(np.polyfit(np.log(n), np.log(t), 1)[0]) if len(rows) > 1 else None
    out["nlp_barge_scaling"] = {"rows": rows, "fitted_exponent": slope}
    print(f"time per state ~ n_unknowns^{slope:.2f}")

    if not quick:
        c, wall = timed(lambda: nlp.solve_curve(prob, [0.0, 5.0, 10.0, 15.0, 20.0], {}))
        walls, iters = per_state(c)
        out["nlp_bundled_0_5_20"] = {
            "total_s": wall, "build_s": c.settings["build_s"], "state_wall_s": walls,
            "iterations": iters, "n_unknowns": c.settings["n_unknowns"],
            "converged": [s.record["converged"] for s in c.states]}
        print(f"nlp bundled flexible 0:5:20: total {wall:.1f} s, build "
              f"{c.settings['build_s']:.1f} s, per state {np.round(walls, 1)} s, "
              f"iterations {iters}")

    rigid = prob.with_rigid_bags()
    hs = [0.0, 10.0, 20.0, 30.0, 40.0]
    _, t_d = timed(lambda: drainage.solve_curve(rigid, hs, {}))
    _, t_n = timed(lambda: nlp.solve_curve(rigid, hs, {}))
    out["rigid_nlp_over_drainage"] = t_n / t_d
    print(f"rigid nlp / drainage wall time, bundled, 5 states: {t_n:.2f} / {t_d:.2f} = "
          f"{t_n / t_d:.2f}")
    (ROOT / "benchmarks" / "results.json").write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
