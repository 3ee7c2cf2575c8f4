"""dM/dp of the bundled model at full meshes: KKT sensitivity against a central difference.

    python benchmarks/bundled_sensitivity_fd.py P0 DP HEEL [strict]

Continuation 0, 5, ... HEEL deg at design pressure P0 (Pa, every bag), the dual
sensitivity dM/dp of the last state, then the state re-solved warm at P0 +- DP; prints
both derivatives and their ratio. `strict` switches IPOPT's acceptable exit off for
the re-solves (docs/sensitivity.md, section 3). Measured: 10000 500 10 -> KKT
6.2872e-5, FD 6.2863e-5 N m/Pa, ratio 0.99985.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from eqsolve.methods.nlp import api as nlp
from eqsolve.methods.drainage import RigidFloat
from eqsolve.model.loader import load_problem
from eqsolve.methods.nlp.sensitivity import state_sensitivities
from eqsolve.physics.system import build_system

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    p0, dp, heel = float(args[0]), float(args[1]), float(args[2])
    strict = len(args) > 3 and args[3] == "strict"
    prob = load_problem(ROOT / "problems" / "ac313_1to5.toml")
    prob = dataclasses.replace(
        prob, bags=tuple(dataclasses.replace(b, pressure=p0) for b in prob.bags))
    system = build_system(prob)
    rigid = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
    solver = nlp.NLPSolver(system, (rigid.h, rigid.trim, 0.0),
                           options={"ipopt.acceptable_iter": 0} if strict else None)
    model = solver.model
    x0 = model.initial_guess((rigid.h, rigid.trim, 0.0))
    base = None
    for h in np.arange(0.0, heel + 0.1, 5.0):
        base = solver.solve(np.radians(h), base, x0=None if base else x0)
        print(f"{h:5.1f} deg {base.status} {base.iterations} iterations", flush=True)
    kkt = state_sensitivities(solver, base)["d_righting_moment_d_pressure_Nm_per_Pa"]
    print(f"M {-model.W * base.lam_g[0]:.6f} N m, KKT dM/dp {kkt:.6e} N m/Pa")
    moments = []
    for sign in (+1, -1):
        solver.p = solver.p.copy()
        solver.p[: model.n_bags] = p0 + sign * dp  # every bag's design pressure
        sol = solver.solve(np.radians(heel), base)
        moments.append(-model.W * sol.lam_g[0])
        print(f"p {p0 + sign * dp:.1f} Pa: {sol.status} {sol.iterations} iterations, "
              f"M {moments[-1]:.6f} N m", flush=True)
    fd = (moments[0] - moments[1]) / (2 * dp)
    print(f"central difference {fd:.6e} N m/Pa, ratio to KKT {fd / kkt:.5f}")


if __name__ == "__main__":
    main()
