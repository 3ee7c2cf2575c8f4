"""The problem: immutable data objects, the TOML loader and the physical checks.

problem.py  what a problem file describes, after validation (Problem, Body, Hull, Bag,
            Strap, Opening), and the load-case overrides (with_pressure, with_failed,
            with_rigid_bags; FailedBag)
loader.py   the TOML problem file -> Problem: the file read, its sections put together
schema.py   what each table of a problem file holds: keys, types, ranges, defaults
values.py   ProblemTable, the shared table reader with the problem file's bounds
bounds.py   the documented bounds of every value and the work caps
checks.py   the physical checks that need geometry (bags clear of the hull, straps
            reachable, the system floats, with failed bags too)
buoyancy.py the reserve buoyancy of the bags (CS 27/29.751 (a)), from the model alone
levers.py   heeling levers as data: the [[heeling_lever]] tables of a criteria or problem
            file (LEVER_KINDS: wind, table, constant) and their lever functions
"""

from eqsolve.model.problem import Bag, Body, Environment, FailedBag, Hull, Opening, Problem, Strap

__all__ = ["Bag", "Body", "Environment", "FailedBag", "Hull", "Opening", "Problem", "Strap"]
