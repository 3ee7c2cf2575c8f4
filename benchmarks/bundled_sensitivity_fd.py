"""dM/dp of the bundled model at full meshes: KKT sensitivity against a central difference.

    python benchmarks/bundled_sensitivity_fd.py P0 DP HEEL [strict]

Continuation 0, 5, ... HEEL deg at design pressure P0 (Pa, every bag), the dual
sensitivity dM/dp of the last state, then the state re-solved warm at P0 +- DP; prints
both derivatives and their ratio. `strict` switches IPOPT's acceptable exit off for
the re-solves (docs/sensitivity.md, section 3). Measured: 10000 500 10 -> KKT
5.9014e-5, FD 5.9020e-5 N m/Pa, ratio 1.0001.
"""
from pathlib import Path
import sys, time
import numpy as np
from eqsolve.problem_file import load_problem
from eqsolve.system import build_system
from eqsolve.drainage import RigidFloat
from eqsolve import nlp as N
from eqsolve.sensitivity import state_sensitivities
import dataclasses
p0 = float(sys.argv[1]); dp = float(sys.argv[2]); heel = float(sys.argv[3]); tol = sys.argv[4] if len(sys.argv) > 4 else None
prob = load_problem(Path(__file__).resolve().parents[1] / "problems" / "ac313_1to5.toml")
prob = dataclasses.replace(prob, bags=tuple(dataclasses.replace(b, pressure=p0) for b in prob.bags))
system = build_system(prob)
rigid = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
opts = {"ipopt.acceptable_iter": 0} if tol == "strict" else None
solver = N.NLPSolver(system, (rigid.h, rigid.trim, 0.0), options=opts)
m = solver.model
x0 = m.initial_guess((rigid.h, rigid.trim, 0.0)); prev = None
for h in np.arange(0.0, heel + 0.1, 5.0):
    prev = solver.solve(np.radians(h), prev, x0=None if prev else x0)
    print(h, prev.status, prev.iterations, flush=True)
base = prev
M0 = -m.W * base.lam_g[0]
S = state_sensitivities(solver, base)
print("M", M0, "sens dM/dp (N m/Pa)", S["d_righting_moment_d_pressure_Nm_per_Pa"])
Ms = []
for s in (+1, -1):
    solver.p = solver.p.copy(); solver.p[:4] = p0 + s * dp
    sol = solver.solve(np.radians(heel), base)
    Ms.append(-m.W * sol.lam_g[0]); print("p", p0 + s * dp, sol.status, sol.iterations, Ms[-1], flush=True)
print("FD", (Ms[0] - Ms[1]) / (2 * dp), "ratio", (Ms[0] - Ms[1]) / (2 * dp) / S["d_righting_moment_d_pressure_Nm_per_Pa"])
