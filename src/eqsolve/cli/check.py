"""`eqsolve check [PROBLEM.toml]`: validate a problem file without solving it.

The file is loaded and the physical checks run, exactly as before a run; the answer is
one stdout line that summarises the model (exit 0), or the one `eqsolve: error:` line of
any other command (exit 2).
"""

from __future__ import annotations

from eqsolve.cli.common import add_problem_argument, load, out
from eqsolve.model import checks

SUMMARY = "validate a problem file (load and physical checks), solve nothing"
DESCRIPTION = ("Load a problem file and run its physical checks, as a run does before "
               "solving: one line that summarises the model and exit 0, or the usual "
               "one-line error and exit 2.")  # fmt: skip


def add_arguments(p) -> None:
    add_problem_argument(p)


def execute(args) -> int:
    problem = load(args.problem)
    checks.check_physics(problem)
    out(summary_line(problem) + "\n")
    return 0


def _count(n, word) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def summary_line(problem) -> str:
    """`FILE: valid: "name": hull KIND, N bags (a flexible, b rigid), N straps, ...`"""
    bags = problem.bags
    n_rigid = sum(1 for b in bags if b.rigid)
    kinds = [f"{len(bags) - n_rigid} flexible"] if len(bags) > n_rigid else []
    kinds += [f"{n_rigid} rigid"] if n_rigid else []
    bag_text = _count(len(bags), "bag") + (f" ({', '.join(kinds)})" if bags else "")
    parts = [f"hull {problem.body.hull.kind}", bag_text, _count(len(problem.straps), "strap")]
    if problem.openings:
        parts.append(_count(len(problem.openings), "opening"))
    if problem.body.items:
        parts.append(_count(len(problem.body.items), "weight item"))
    parts.append(f"total mass {problem.total_mass:.6g} kg (weight {problem.weight:.6g} N)")
    return f"{problem.file}: valid: {problem.name!r}: " + ", ".join(parts)
