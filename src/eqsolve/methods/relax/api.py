"""The relax method for Python callers that give only some settings (scripts,
benchmarks, tests): solve_curve completes them from the registry's defaults."""

from __future__ import annotations

from eqsolve.methods.records import CurveOutcome
from eqsolve.methods.registry import check_capabilities, method

__all__ = ["solve_curve"]


def solve_curve(problem, heels_deg, settings=None, progress=None, system=None) -> CurveOutcome:
    m = method("relax")
    check_capabilities(problem, m)
    return m.solve_curve(problem, list(heels_deg), m.resolve(settings), progress, system)
