"""One entry point for every method: the command line calls only this.

solve_curve(problem, heels_deg, method, settings, progress) -> CurveOutcome
  problem   : eqsolve.model.Problem (rigid / pressure overrides already applied)
  heels_deg : list of float, ascending
  method    : "nlp" | "relax" | "drainage"
  settings  : dict of method options (e.g. {"sensitivity": True, "damping": "critical"})
  progress  : callable(done: int, total: int, heel_deg: float) or None
"""

from __future__ import annotations

from eqsolve.methods.records import CurveOutcome

METHODS = ("nlp", "relax", "drainage")


def solve_curve(problem, heels_deg, method, settings=None, progress=None) -> CurveOutcome:
    settings = dict(settings or {})
    if method == "drainage":
        from eqsolve.methods.drainage import solve_curve as run
    elif method == "nlp":
        from eqsolve.methods.nlp.solver import solve_curve as run
    elif method == "relax":
        from eqsolve.methods.relax.solver import solve_curve as run
    else:
        raise ValueError(f"unknown method {method!r}")
    return run(problem, list(heels_deg), settings, progress)
