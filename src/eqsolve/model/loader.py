"""Read a problem file (docs/file-format.md) into eqsolve.model objects.

load_problem(path) -> Problem validates every field and raises only
InputError(file, field, message), FIELD being a dotted path into the file:
`name`, `environment.gravity`, `body.hull.size`, `bag[2].radius`,
`strap[0].bag`, `opening[1].position`, `body.inertia[1][2]`. Array indices count from 0 (bag[0] is
the first [[bag]] table in the file).

This module reads: the guarded file (eqsolve.readers), its sections in order, the
element cap and the physical checks. What each table holds (its keys, their types,
ranges and defaults) is the schema, eqsolve.model.schema; the values are read by
eqsolve.model.values.ProblemTable. Rules that need geometry (a closed hull, bags clear
of the hull and of each other, a system that floats) live in eqsolve.model.checks,
which load_problem calls last.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from eqsolve import readers
from eqsolve.model import bounds as B
from eqsolve.model import schema
from eqsolve.model.bounds import check_elements
from eqsolve.model.checks import check_physics
from eqsolve.model.problem import Environment, Problem
from eqsolve.model.schema import (  # noqa: F401 - the schema's key lists, read by eqsolve.api
    BAG_KEYS, BODY_KEYS, ENVIRONMENT_KEYS, GAS_LAWS, HULL_KEYS, ITEM_KEYS, MEMBRANES,
    OPENING_KEYS, STRAP_KEYS, TOP_KEYS, WAVE_KEYS,
)  # fmt: skip
from eqsolve.model.values import ProblemTable


def load_problem(path, *, check: bool = True, max_elements=None) -> Problem:
    """The validated problem in the TOML file at `path`.

    path         : str or Path; made absolute. Paths inside the file are relative to
                   the file's directory. It must be a regular file of at most
                   bounds.MAX_PROBLEM_BYTES (not a directory, FIFO or device).
    check        : run eqsolve.model.checks.check_physics on the result (default). The
                   command line passes False when it applies --rigid / --pressure
                   first and checks the overridden problem itself.
    max_elements : the cap on the triangles of all meshes (None: bounds.MAX_ELEMENTS;
                   the command line's --max-elements). The estimate from the sizes is
                   checked even with check=False: it meshes nothing.
    Raises InputError only.
    """
    path = readers.resolved(path, "problem file")
    raw = readers.read_regular(path, "problem file", B.MAX_PROBLEM_BYTES)
    data = readers.parse_toml(raw, path)

    return problem_from_data(data, path, sha256=hashlib.sha256(raw).hexdigest(), check=check,
                             max_elements=max_elements)


def problem_from_data(data, file, *, sha256=None, check: bool = True,
                      max_elements=None) -> Problem:
    """The validated problem of `data`, the tables of a problem file as tomllib gives them
    (also a Problem built in Python, written out as such: eqsolve.api), every error an
    InputError naming `file` (a Path) and the field; check and max_elements as
    load_problem."""
    path = Path(file)
    top = ProblemTable(path, "", data)
    top.check_keys(TOP_KEYS)
    name = schema.printable_name(top, "name")
    description = top.string(
        "description", default="", nonempty=False, max_chars=B.MAX_DESCRIPTION_CHARS
    )
    env_table = top.table("environment", required=False)
    environment = schema.environment(env_table) if env_table is not None else Environment()
    body = schema.body(top.table("body", required=True))
    bags = tuple(schema.bag(t) for t in top.tables("bag"))
    schema.check_bag_names(path, bags)
    straps = tuple(schema.strap(t, bags) for t in top.tables("strap"))
    openings = tuple(schema.opening(t) for t in top.tables("opening"))
    schema.check_opening_names(path, openings)
    levers = schema.heeling_levers(top)

    problem = Problem(
        name=name,
        body=body,
        environment=environment,
        bags=bags,
        straps=straps,
        description=description,
        file=path,
        sha256=sha256,
        openings=openings,
        heeling_levers=levers,
    )
    wave_table = top.table("wave", required=False)
    if wave_table is not None:
        problem = schema.wave(wave_table, problem)
    check_elements(problem, max_elements)
    if check:
        check_physics(problem, max_elements=max_elements)
    return problem
