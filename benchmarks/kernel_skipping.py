"""Dry bag triangles skipped and the costly maps threaded, against neither, side by side.

    python benchmarks/kernel_skipping.py [--per-call-only]

Builds the bundled model's flexible NLP twice in this process:
  before: every bag triangle through the hydrostatic kernels, every map serial
          (nlp_assembly._gated replaced by the identity, nlp_assembly.THREADS = 1);
  after:  the shipped code (a triangle with no vertex below the water skips its
          kernels, whose value and derivatives are exactly zero there; the hydrostatic
          and contact maps on THREADS threads).
Prints the time per call of f, grad f, the Jacobian and the Hessian of the Lagrangian
at three heels (the drainage equilibria of the rigid bags at 0, 30 and 60 deg), and then
the flexible curve 0:5:90 with each (wall time, IPOPT iterations, largest difference of
M between the two). Writes benchmarks/kernel_skipping.json.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

from eqsolve.methods.nlp import api as nlp
from eqsolve.methods.nlp import assembly as nlp_assembly
from eqsolve.methods.drainage import RigidFloat
from eqsolve.model.loader import load_problem
from eqsolve.physics.system import build_system

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"
SHIPPED = (nlp_assembly._gated, nlp_assembly.THREADS)


def variant(name):
    if name == "before":
        nlp_assembly._gated = lambda fn, zero_when: fn
        nlp_assembly.THREADS = 1
    else:
        nlp_assembly._gated, nlp_assembly.THREADS = SHIPPED


def per_call(F, args, n=30):
    F(*args)
    t0 = time.perf_counter()
    for _ in range(n):
        F(*args)
    return (time.perf_counter() - t0) / n * 1e3


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    prob = load_problem(BUNDLED)
    system = build_system(prob)
    rigid = RigidFloat(system)
    up = rigid.equilibrium(0.0, 0.0, 0.0)
    poses = {d: rigid.equilibrium(np.radians(d), up.trim, up.h) for d in (0.0, 30.0, 60.0)}
    out = {"per_call_ms": {}, "curve": {}}
    for name in ("before", "after"):
        variant(name)
        solver = nlp.NLPSolver(system, (up.h, up.trim, 0.0))
        A, m = solver.model.nlp, solver.model
        rows = {}
        for d, st in poses.items():
            x = ca.DM(m.initial_guess((st.h, st.trim, np.radians(d))))
            p = ca.DM(m.parameters())
            lam = ca.DM(np.random.default_rng(0).normal(size=m.n_g))
            f = ca.Function("f", [A.x, A.p], [A.f])
            rows[d] = {"f": per_call(f, [x, p]), "grad_f": per_call(A.grad_f, [x, p]),
                       "jac_g": per_call(A.jac_g, [x, p]),
                       "hess_lag": per_call(A.hess_lag, [x, p, 1.0, lam])}
            print(f"{name:6s} {d:4.0f} deg  " + "  ".join(f"{k} {v:5.1f} ms"
                                                       for k, v in rows[d].items()), flush=True)
        out["per_call_ms"][name] = rows
    if "--per-call-only" not in argv:
        heels = [float(h) for h in np.arange(0.0, 90.1, 5.0)]
        M = {}
        for name in ("before", "after"):
            variant(name)
            t0 = time.perf_counter()
            curve = nlp.solve_curve(prob, heels, {})
            wall = time.perf_counter() - t0
            recs = [s.record for s in curve.states]
            M[name] = np.array([r.get("righting_moment_Nm", np.nan) for r in recs])
            its = [r["iterations"] for r in recs]
            after_first = [r["wall_s"] for r in recs[1:]]
            out["curve"][name] = {
                "total_s": wall, "iterations": int(sum(its)), "iterations_per_state": its,
                "mean_s_per_state_after_first": float(np.mean(after_first)),
                "max_s_per_state": float(np.max(after_first)),
                "converged": int(sum(r["converged"] for r in recs))}
            print(f"curve {name:6s}: {wall:.1f} s, {sum(its)} iterations, mean "
                  f"{np.mean(after_first):.2f} s per state after the first, "
                  f"{out['curve'][name]['converged']}/{len(recs)} converged", flush=True)
        dM = float(np.nanmax(np.abs(M["after"] - M["before"])))
        out["curve"]["max_abs_dM_Nm"] = dM
        print(f"largest |M after - M before|: {dM:.2e} N m")
    variant("after")
    (ROOT / "benchmarks" / "kernel_skipping.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
