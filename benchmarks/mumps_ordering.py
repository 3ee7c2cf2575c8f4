"""MUMPS fill-reducing orderings on the bundled model, side by side in one process.

    python benchmarks/mumps_ordering.py [default,amd,metis,pord,amf]

For each ordering: a fresh NLP solver, the upright state, then warm states 30, 35, 40,
45, 50 deg. Prints the IPOPT iterations and the time spent inside IPOPT and MUMPS
(the solve's wall time minus CasADi's function-evaluation timers), per iteration.
The iteration counts and moments must not depend on the ordering.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from eqsolve.methods.nlp import api as nlp
from eqsolve.methods.drainage import RigidFloat
from eqsolve.model.loader import load_problem
from eqsolve.physics.system import build_system

BUNDLED = Path(__file__).resolve().parents[1] / "problems" / "ac313_1to5.toml"
ORDERINGS = {"default": 7, "amd": 0, "amf": 2, "pord": 4, "metis": 5}


def main(argv=None):
    names = (argv if argv is not None else sys.argv[1:]) or ["default", "amd"]
    names = names[0].split(",") if len(names) == 1 else names
    system = build_system(load_problem(BUNDLED))
    rigid = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
    for name in names:
        solver = nlp.NLPSolver(system, (rigid.h, rigid.trim, 0.0),
                               options={"ipopt.mumps_pivot_order": ORDERINGS[name]})
        sol = solver.solve(0.0, None, x0=solver.model.initial_guess((rigid.h, rigid.trim, 0.0)))
        its, inside = 0, 0.0
        for heel in (30, 35, 40, 45, 50):
            t0 = time.perf_counter()
            sol = solver.solve(np.radians(heel), sol)
            wall = time.perf_counter() - t0
            st = solver.warm.stats()
            inside += wall - sum(v for k, v in st.items() if k.startswith("t_wall_nlp"))
            its += sol.iterations
        M = -sol.lam_g[0] * solver.model.W
        print(f"{name:8s} {its} iterations, IPOPT + MUMPS {inside:.2f} s = "
              f"{inside / its * 1e3:.1f} ms an iteration; M(50 deg) = {M:.5f} N m", flush=True)


if __name__ == "__main__":
    main()
