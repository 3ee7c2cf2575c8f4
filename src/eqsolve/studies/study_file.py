"""Read a study file (docs/studies.md) into a Study: the problem, the method, the heels, the cases.

load_study(path) -> Study validates every key and raises only
InputError(study file, field, message), FIELD being a dotted path into the file:
`method`, `axes.pressure[2]`, `axes.pressure.rear_port`, `case[1].failed[0]`,
`overlay.cases[3]`. Nothing is written and nothing is solved here: a study that loads
is a study whose every case can be handed to a worker.

The values of [axes], [[case]] and [overlay] are read by eqsolve.studies.axes; what a
case is, its id and what its parameters do to the problem are eqsolve.studies.cases
(re-exported here, where the study engines import them from).
"""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path
from typing import Optional

from eqsolve import readers
from eqsolve.errors import InputError
from eqsolve.heels import parse_heels
from eqsolve.model import bounds as B
from eqsolve.studies import axes as study_axes
from eqsolve.studies.axes import (  # noqa: F401 - re-exported
    CASE_KEYS, MAX_CASES, MAX_OVERLAY_DEFAULT, OVERLAY_KEYS, OVERLAY_QUANTITIES,
)  # fmt: skip
from eqsolve.studies.cases import (  # noqa: F401 - re-exported
    AXES, MAX_ID_LENGTH, Case, Study, apply_parameters, case_id, make_cases, ordered_axes,
    value_text, wave_text,
)  # fmt: skip
from eqsolve.studies.strings import check_keys, string
from eqsolve.tables import as_number as _number
from eqsolve.tables import describe as _describe

DEFAULT_METHOD = "nlp"
DEFAULT_HEELS = "0:5:90"
DEFAULT_PROBLEM = "ac313_1to5.toml"  # in the package data, eqsolve/problems/

TOP_KEYS = ("name", "description", "problem", "method", "heel", "settings", "criteria",
            "axes", "case", "overlay")  # fmt: skip
MAX_STUDY_BYTES = 1 << 20  # 1 MiB, as a problem file
CMDLINE = "command line"


def load_study(path, max_cases=None) -> Study:
    """The validated study in the TOML file at `path` (docs/studies.md). InputError only.

    The file gets the problem file's guards (eqsolve.readers: a regular file, the size
    cap, UTF-8, bounded nesting and integers); max_cases: the cap on the number of
    cases (None: MAX_CASES; the command line's --max-cases), checked on the axes'
    lengths before a single case is made."""
    path = readers.resolved(path, "study file")
    data, _ = readers.read_toml(path, "study file", MAX_STUDY_BYTES)
    return study_from_dict(data, path, max_cases=max_cases)


def study_from_dict(data: dict, source: Path, max_cases=None) -> Study:
    """The study of a parsed study file; `source` is the file (paths are relative to it);
    max_cases as load_study."""
    src = str(source)
    if not isinstance(data, dict):
        raise InputError(src, "<toml>", "must be the tables of a study file")
    check_keys(src, "", data, TOP_KEYS)
    name = string(src, "name", data.get("name", source.stem if isinstance(source, Path)
                                             else "study"))  # fmt: skip
    description = string(src, "description", data.get("description", ""), nonempty=False)

    if "problem" in data:
        rel = string(src, "problem", data["problem"])
        try:
            problem_path = (Path(source).parent / rel).resolve()
            there = problem_path.exists()
        except (OSError, RuntimeError, ValueError) as err:  # a loop, a NUL in the name
            raise InputError(src, "problem", f"cannot read the problem file {rel!r}: "
                             f"{getattr(err, 'strerror', None) or err}") from None
        if not there:
            raise InputError(src, "problem", f"problem file {rel!r} not found (looked for "
                             f"{problem_path})")  # fmt: skip
    else:
        problem_path = None
    problem, problem_bytes, extra = load_base_problem(problem_path, src)

    method, settings = resolve_method(src, data.get("method", DEFAULT_METHOD),
                                      data.get("settings", {}))  # fmt: skip
    heel_spec, heels = parse_heel_value(src, "heel", data.get("heel", DEFAULT_HEELS))

    bag_names = [b.name for b in problem.bags]
    cap = check_max_cases(max_cases)
    item_names = [it.name for it in problem.body.items]
    listed = study_axes.listed_cases(src, data.get("case"), bag_names, item_names)
    grid_axes, grid = study_axes.grid(src, data.get("axes"), bag_names, item_names, cap,
                            1 if listed is None else len(listed))
    if listed is not None:
        clash = sorted({k for c in listed for k in c} & set(grid_axes) - {"case"})
        if clash:
            raise InputError(src, f"axes.{clash[0]}", "given both in [axes] and in [[case]] "
                             "entries; a parameter is an axis or a per-case value, not both")
    if listed is None:
        combos = grid
    else:
        combos = [{**c, **g} for c in listed for g in grid]  # every listed case x the grid
    for params in combos:
        if "cg" in params and "cg_z" in params:
            raise InputError(src, "cg_z", "cg and cg_z both given for one case: give the "
                             "whole point in cg or only its height in cg_z")  # fmt: skip
    cases = make_cases(src, combos)
    axes = ordered_axes({k for c in combos for k in c})
    overlay, quantity = study_axes.overlay(src, data.get("overlay"), cases)
    criteria = None
    sets = {}
    if "criteria" in data:
        criteria = string(src, "criteria", data["criteria"])
        sets[criteria] = study_axes.study_criteria(src, "criteria", criteria)
    for params in combos:  # each read (and checked) once already, by its axis value
        text = params.get("criteria")
        if text is not None and text not in sets:
            sets[text] = study_axes.study_criteria(src, "criteria", text)
    return Study(
        source=src, name=name, description=description, problem=problem,
        problem_bytes=problem_bytes, extra_files=extra, method=method, settings=settings,
        heels_deg=tuple(heels), heel_spec=heel_spec, axes=tuple(axes), cases=tuple(cases),
        overlay=tuple(overlay), overlay_quantity=quantity, kind="grid",
        criteria=criteria, criteria_sets=sets,
    )  # fmt: skip


def load_base_problem(problem_path: Optional[Path], source: str):
    """(Problem, its file's bytes, {relative path: bytes} of the files it names).

    problem_path None: the bundled model. The physics checks are left to each case.
    """
    from eqsolve.geometry.hulls.mesh_file import MAX_MESH_FILE_BYTES
    from eqsolve.model.loader import load_problem

    if problem_path is None:
        ref = importlib.resources.files("eqsolve").joinpath("problems", DEFAULT_PROBLEM)
        if not ref.is_file():
            raise InputError(source, "problem", "the bundled model is missing from this "
                             "installation; name a problem file")  # fmt: skip
        with importlib.resources.as_file(ref) as real:
            problem = load_problem(real, check=False)
            problem_bytes = readers.read_regular(real, "problem file", B.MAX_PROBLEM_BYTES)
    else:
        problem = load_problem(problem_path, check=False)
        problem_bytes = readers.read_regular(problem_path, "problem file",
                                             B.MAX_PROBLEM_BYTES)  # fmt: skip
    extra = {}
    # a mesh hull's and mesh bags' files travel with the problem file to the workers
    named = [getattr(problem.body.hull, "file", None)]
    named += [getattr(b, "file", None) for b in problem.bags]
    for path in named:
        if path is not None and problem.file is not None:
            rel = os.path.relpath(path, Path(problem.file).parent)
            extra[rel] = readers.read_regular(path, "mesh file", MAX_MESH_FILE_BYTES)
    return problem, problem_bytes, extra


def resolve_method(source, name, settings):
    """(method name, resolved settings) through the method registry."""
    from eqsolve.methods.registry import method as find_method

    name = string(source, "method", name)
    m = find_method(name, source)
    if not isinstance(settings, dict):
        raise InputError(source, "settings", f"must be a table [settings], got "
                         f"{_describe(settings)}")  # fmt: skip
    try:
        resolved = m.resolve(settings, source)
    except InputError as err:
        raise InputError(source, f"settings.{err.field}", err.message) from None
    return name, resolved


def parse_heel_value(source, field_name, value):
    """(spec text, heels) from a SPEC string (START:STEP:STOP or a comma list) or an array."""
    if isinstance(value, list):
        for i, v in enumerate(value):
            _number(source, f"{field_name}[{i}]", v)
        spec = ",".join(repr(float(v)) for v in value)
    elif isinstance(value, str):
        spec = value
    else:
        raise InputError(source, field_name, f"must be a SPEC string such as \"0:5:90\" or an "
                         f"array of heels in degrees, got {_describe(value)}")  # fmt: skip
    heels = parse_heels(spec, source, field_name)
    return (value if isinstance(value, str) else spec), heels




def check_max_cases(max_cases, source=CMDLINE, field="--max-cases") -> int:
    """The cap on the cases of one study: MAX_CASES, or max_cases (a whole number >= 1)."""
    if max_cases is None:
        return MAX_CASES
    if isinstance(max_cases, bool) or not isinstance(max_cases, int) or max_cases < 1:
        raise InputError(source, field, f"must be a whole number >= 1, got {max_cases!r}")
    return max_cases
