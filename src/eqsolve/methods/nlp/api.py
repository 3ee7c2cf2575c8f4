"""The nlp method for Python callers that give only some settings (scripts, benchmarks,
tests): solve_curve completes them from the registry's defaults, and the solver's parts
are here under the names solver.py and ipopt.py give them."""

from __future__ import annotations

from eqsolve.methods.nlp.ipopt import MIN_STEP_FRACTION, NLPSolver, Solution, solve_with_retries
from eqsolve.methods.nlp.solver import contact_gradients, state_outcome
from eqsolve.methods.records import CurveOutcome
from eqsolve.methods.registry import method

__all__ = ["MIN_STEP_FRACTION", "NLPSolver", "Solution", "contact_gradients", "solve_curve",
           "solve_with_retries", "state_outcome"]


def solve_curve(problem, heels_deg, settings=None, progress=None, system=None) -> CurveOutcome:
    m = method("nlp")
    return m.solve_curve(problem, list(heels_deg), m.resolve(settings), progress, system)
