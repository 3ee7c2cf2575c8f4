"""The problem: immutable data objects, the TOML loader and the physical checks.

problem.py  what a problem file describes, after validation (Problem, Body, Hull, Bag, Strap)
loader.py   the TOML problem file -> Problem, every field checked, errors naming the field
checks.py   the physical checks that need geometry (bags inside the hull, straps reachable)
"""

from eqsolve.model.problem import Bag, Body, Environment, Hull, Problem, Strap

__all__ = ["Bag", "Body", "Environment", "Hull", "Problem", "Strap"]
