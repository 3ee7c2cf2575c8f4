"""Read a study file (docs/studies.md) into a Study: the problem, the method, the heels, the cases.

load_study(path) -> Study validates every key and raises only
InputError(study file, field, message), FIELD being a dotted path into the file:
`method`, `axes.pressure[2]`, `axes.pressure.rear_port`, `case[1].failed[0]`,
`overlay.cases[3]`. Nothing is written and nothing is solved here: a study that loads
is a study whose every case can be handed to a worker.

A case is a dict of parameters {axis: value}; the axes, their units and what each does to
the problem (apply_parameters) are:

    pressure          Pa gauge   every bag's design pressure (Problem.with_pressure)
    pressure.<bag>    Pa gauge   that bag's design pressure
    body_mass         kg         the rigid body's mass (the file's body.mass)
    item.<name>       kg         that weight item's mass (Problem.with_items)
    cg                m          the rigid body's centre of gravity, body frame [x, y, z]
    cg_z              m          only its z
    rigid             bool       every bag rigid at its design shape (Problem.with_rigid_bags)
    failed            bag names  those bags failed (Problem.with_failed), after the above
    criteria          str        a criteria-set name, carried into the results' settings
    case              str        the name of a [[case]] entry (a label, changes nothing)

Case ids are built from the parameters alone (case_id), so a study that gains an axis
value keeps the ids, and the results, of the cases it already had.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.resources
import itertools
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from eqsolve import __version__, readers
from eqsolve.heels import parse_heels
from eqsolve.model.loader import as_number as _number
from eqsolve.model.loader import describe as _describe
from eqsolve.model.loader import suggest as _suggest
from eqsolve.errors import InputError
from eqsolve.model import bounds as B
from eqsolve.model.loader import WAVE_KEYS
from eqsolve.model.problem import make_wave

DEFAULT_METHOD = "nlp"
DEFAULT_HEELS = "0:5:90"
DEFAULT_PROBLEM = "ac313_1to5.toml"  # in the package data, eqsolve/problems/

TOP_KEYS = ("name", "description", "problem", "method", "heel", "settings", "axes", "case",
            "overlay")  # fmt: skip
# Axis order: the order of the summary columns and of the parts of a case id.
AXES = ("case", "pressure", "item", "body_mass", "cg", "cg_z", "rigid", "failed", "wave",
        "criteria")
CASE_KEYS = ("name",) + AXES[1:]
OVERLAY_KEYS = ("cases", "quantity")
OVERLAY_QUANTITIES = {"gz_m": "GZ (m)", "righting_moment_Nm": "righting moment (N m)"}
MAX_OVERLAY_DEFAULT = 20  # curves drawn when [overlay] cases is not given
MAX_ID_LENGTH = 100  # longer ids are cut and get a hash of the whole (file-name limits)
MAX_STUDY_BYTES = 1 << 20  # 1 MiB, as a problem file
#: The most cases a study may have unless --max-cases raises it (docs/studies.md): at
#: seconds to minutes a case, 10 000 is days of work on a laptop.
MAX_CASES = 10_000
CMDLINE = "command line"


@dataclass(frozen=True)
class Case:
    """One curve of a study.

    case_id    : the directory name below DIR/cases/ and the summary's case_id
    parameters : {axis: value}, JSON-ready, axes in AXES order (pressure.<bag> after
                 pressure); only the axes this case sets
    method     : None (the study's), or this case's own method, with its resolved
    settings     settings: a study built in code may mix methods (the pressure study's
                 rigid reference curve is solved by drainage, its flexible curves by nlp)
    """

    case_id: str
    parameters: dict
    method: Optional[str] = None
    settings: Optional[dict] = None


@dataclass(frozen=True)
class Study:
    """A validated study: everything a worker needs, and what the summary reports.

    source        : the study file (str), or a label such as "failure study" for errors
    problem       : the base Problem (loaded without the physics checks: each case is
                    checked after its parameters are applied)
    problem_bytes : the problem file's bytes, shipped to the workers
    extra_files   : {path relative to the problem file: bytes}, files the problem file
                    names (a mesh hull, mesh bags), shipped beside it
    method        : a method of eqsolve.methods.registry
    settings      : the method's settings, resolved by the registry
    heels_deg     : ascending heels
    heel_spec     : the heels as written in the file
    axes          : the axis names, summary columns, in order
    cases         : the cases, in study order
    overlay       : case ids drawn in DIR/overlay.png
    overlay_quantity : "gz_m" or "righting_moment_Nm"
    kind          : "grid", "failures" or "pressure" (the summary's layout)
    cases_dir     : the directory of the case directories, relative to DIR ("" for DIR)
    """

    source: str
    name: str
    problem: object
    problem_bytes: bytes
    extra_files: dict
    method: str
    settings: dict
    heels_deg: tuple
    heel_spec: str
    axes: tuple
    cases: tuple
    overlay: tuple
    overlay_quantity: str = "gz_m"
    kind: str = "grid"
    description: str = ""
    cases_dir: str = "cases"

    def case_method(self, case: Case) -> tuple:
        """(method, settings) of a case: its own, else the study's."""
        if case.method is None:
            return self.method, self.settings
        return case.method, case.settings

    @property
    def problem_sha256(self) -> str:
        return hashlib.sha256(self.problem_bytes).hexdigest()

    def inputs_sha256(self, case: Case) -> str:
        """The hash a case's stored results are valid for (inputs_record)."""
        text = json.dumps(self.inputs_record(case), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def inputs_record(self, case: Case) -> dict:
        """What a case's results depend on: the problem file's bytes (and those of the
        files it names), the case parameters, the method and its settings, the heels and
        the eqsolve version."""
        return {
            "problem_sha256": self.problem_sha256,
            "extra_files_sha256": {k: hashlib.sha256(v).hexdigest()
                                   for k, v in sorted(self.extra_files.items())},
            "parameters": case.parameters,
            "method": self.case_method(case)[0],
            "settings": self.case_method(case)[1],
            "heels_deg": list(self.heels_deg),
            "eqsolve_version": __version__,
        }  # fmt: skip


# --------------------------------------------------------------------------- loading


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
    _check_keys(src, "", data, TOP_KEYS)
    name = _string(src, "name", data.get("name", source.stem if isinstance(source, Path)
                                             else "study"))  # fmt: skip
    description = _string(src, "description", data.get("description", ""), nonempty=False)

    if "problem" in data:
        rel = _string(src, "problem", data["problem"])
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
    listed = _listed_cases(src, data.get("case"), bag_names, item_names)
    grid_axes, grid = _grid(src, data.get("axes"), bag_names, item_names, cap,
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
    overlay, quantity = _overlay(src, data.get("overlay"), cases)
    return Study(
        source=src, name=name, description=description, problem=problem,
        problem_bytes=problem_bytes, extra_files=extra, method=method, settings=settings,
        heels_deg=tuple(heels), heel_spec=heel_spec, axes=tuple(axes), cases=tuple(cases),
        overlay=tuple(overlay), overlay_quantity=quantity, kind="grid",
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

    name = _string(source, "method", name)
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


# --------------------------------------------------------------------------- axes and cases


def check_max_cases(max_cases, source=CMDLINE, field="--max-cases") -> int:
    """The cap on the cases of one study: MAX_CASES, or max_cases (a whole number >= 1)."""
    if max_cases is None:
        return MAX_CASES
    if isinstance(max_cases, bool) or not isinstance(max_cases, int) or max_cases < 1:
        raise InputError(source, field, f"must be a whole number >= 1, got {max_cases!r}")
    return max_cases


def _grid(src, axes, bags, items=(), max_cases=MAX_CASES, n_listed=1):
    """([axis names], [parameter dicts]) of the full grid; [{}] without [axes]. The
    number of cases (n_listed [[case]] entries times the product of the axes' lengths)
    is checked against max_cases before the grid is made."""
    if axes is None:
        if n_listed > max_cases:
            raise InputError(src, "case", _too_many(n_listed, max_cases))
        return [], [{}]
    if not isinstance(axes, dict):
        raise InputError(src, "axes", f"must be a table [axes], got {_describe(axes)}")
    _check_keys(src, "axes", axes, AXES[1:])
    lists = []  # (axis name, [values])
    for key in AXES[1:]:
        if key not in axes:
            continue
        raw = axes[key]
        fld = f"axes.{key}"
        _check_axis_lengths(src, fld, raw, max_cases)
        if key == "pressure" and isinstance(raw, dict):
            if not raw:
                raise InputError(src, fld, "an empty table: name at least one bag")
            for bag in [b for b in bags if b in raw] + [b for b in raw if b not in bags]:
                _bag_name(src, f"{fld}.{bag}", bag, bags)
                _check_axis_lengths(src, f"{fld}.{bag}", raw[bag], max_cases)
                lists.append((f"pressure.{bag}",
                              _axis_values(src, f"{fld}.{bag}", raw[bag], _pressure_value)))
            continue
        if key == "item":
            for name, values in _item_table(src, fld, raw, items):
                _check_axis_lengths(src, f"{fld}.{name}", values, max_cases)
                lists.append((f"item.{name}", _axis_values(src, f"{fld}.{name}", values,
                                                           _item_mass_value)))
            continue
        if key == "failed":
            def parse(s, f, v):
                return _failed_value(s, f, v, bags)
        else:
            parse = _AXIS_VALUE[key]
        lists.append((key, _axis_values(src, fld, raw, parse)))
    names = [n for n, _ in lists]
    count = n_listed * math.prod(len(v) for _, v in lists)
    if count > max_cases:
        raise InputError(src, "axes", _too_many(count, max_cases))
    combos = [dict(zip(names, values)) for values in itertools.product(*(v for _, v in lists))]
    return names, combos


def _too_many(count, cap) -> str:
    return (f"the study has {count:,} cases, more than the limit of {cap:,} (--max-cases N "
            "raises it)")


def _check_axis_lengths(src, fld, raw, max_cases):
    """An axis longer than the cap is refused before its values are read."""
    if isinstance(raw, list) and len(raw) > max_cases:
        raise InputError(src, fld, _too_many(len(raw), max_cases))


def _axis_values(src, fld, raw, parse):
    if not isinstance(raw, list) or not raw:
        raise InputError(src, fld, f"must be a non-empty array of values, got {_describe(raw)}")
    values = [parse(src, f"{fld}[{i}]", v) for i, v in enumerate(raw)]
    seen = {}
    for i, v in enumerate(values):
        key = json.dumps(v, sort_keys=True)
        if key in seen:
            raise InputError(src, f"{fld}[{i}]", f"repeats {fld}[{seen[key]}]: each value of an "
                             "axis once")  # fmt: skip
        seen[key] = i
    return values


def _listed_cases(src, raw, bags, items=()):
    """The [[case]] entries as parameter dicts, or None without [[case]]."""
    if raw is None:
        return None
    if not isinstance(raw, list) or not raw or not all(isinstance(c, dict) for c in raw):
        raise InputError(src, "case", f"must be an array of tables, written [[case]], got "
                         f"{_describe(raw)}")  # fmt: skip
    out = []
    names = {}
    for i, entry in enumerate(raw):
        base = f"case[{i}]"
        _check_keys(src, base, entry, CASE_KEYS)
        params = {}
        if "name" in entry:
            nm = _string(src, f"{base}.name", entry["name"])
            if nm in names:
                raise InputError(src, f"{base}.name", f"{nm!r} is already the name of "
                                 f"case[{names[nm]}]")  # fmt: skip
            names[nm] = i
            params["case"] = nm
        for key in AXES[1:]:
            if key not in entry:
                continue
            fld = f"{base}.{key}"
            v = entry[key]
            if key == "pressure" and isinstance(v, dict):
                if not v:
                    raise InputError(src, fld, "an empty table: name at least one bag")
                for bag in [b for b in bags if b in v] + [b for b in v if b not in bags]:
                    _bag_name(src, f"{fld}.{bag}", bag, bags)
                    params[f"pressure.{bag}"] = _pressure_value(src, f"{fld}.{bag}", v[bag])
            elif key == "item":
                for name, value in _item_table(src, fld, v, items):
                    params[f"item.{name}"] = _item_mass_value(src, f"{fld}.{name}", value)
            elif key == "failed":
                params[key] = _failed_value(src, fld, v, bags)
            else:
                params[key] = _AXIS_VALUE[key](src, fld, v)
        out.append(params)
    return out


# An axis value is held to the bound of the problem-file field it replaces
# (model.bounds, docs/robustness.md): cg_z = 1e300 is bad input, not a solver error.
def _bounded(src, fld, x, bound, unit):
    if not abs(x) <= bound:
        raise InputError(src, fld, f"must be <= {bound:g} {unit} in size (the documented "
                         f"bound of the problem file), got {x:g}")  # fmt: skip
    return x


def _pressure_value(src, fld, v):
    x = _number(src, fld, v)
    if not x > 0:
        raise InputError(src, fld, f"must be a gauge pressure > 0 Pa, got {x:g}")
    return _bounded(src, fld, x, B.MAX_PRESSURE, "Pa")


def _mass_value(src, fld, v):
    x = _number(src, fld, v)
    if not x > 0:
        raise InputError(src, fld, f"must be a mass > 0 kg, got {x:g}")
    return _bounded(src, fld, x, B.MAX_MASS, "kg")


def _item_mass_value(src, fld, v):
    x = _number(src, fld, v)
    if not x >= 0:
        raise InputError(src, fld, f"must be a weight item's mass >= 0 kg, got {x:g}")
    return x


def _item_table(src, fld, raw, items):
    """[(item name, its value)] of an `item` table ({fuel = ...}), in the problem's
    item order, every name an item of the problem's body."""
    if not isinstance(raw, dict) or not raw:
        raise InputError(src, fld, "must be a table of weight items, written item.NAME = "
                         f"..., got {_describe(raw)}")  # fmt: skip
    for name in raw:
        if name not in items:
            known = ", ".join(items) if items else ("none: its body is one mass, not "
                                                    "[[body.item]] rows")  # fmt: skip
            raise InputError(src, f"{fld}.{name}", f"no weight item named {name!r} in the "
                             f"problem (its items: {known}){_suggest(name, items)}")
    return [(n, raw[n]) for n in items if n in raw]


def _cg_z_value(src, fld, v):
    return _bounded(src, fld, _number(src, fld, v), B.MAX_COORDINATE, "m")


def _cg_value(src, fld, v):
    if not isinstance(v, list) or len(v) != 3:
        raise InputError(src, fld, f"must be a point [x, y, z] in m, got {_describe(v)}")
    return [_cg_z_value(src, f"{fld}[{i}]", c) for i, c in enumerate(v)]


def _rigid_value(src, fld, v):
    if not isinstance(v, bool):
        raise InputError(src, fld, f"must be true or false, got {_describe(v)}")
    return v


def _criteria_value(src, fld, v):
    return _string(src, fld, v)


def _failed_value(src, fld, v, bags):
    if not isinstance(v, list):
        raise InputError(src, fld, f"must be an array of bag names (empty for none), got "
                         f"{_describe(v)}")  # fmt: skip
    names = [_bag_name(src, f"{fld}[{i}]", n, bags) for i, n in enumerate(v)]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise InputError(src, f"{fld}[{i}]", f"bag {n!r} named twice")
    return [b for b in bags if b in names]  # file order: the same set, the same case


def _wave_value(src, fld, v):
    """A regular wave as a table of the problem file's [wave] keys (height and length
    required), checked by make_wave; or "calm" (None): calm water, even when the problem
    file has a [wave]."""
    if v == "calm":
        return None
    if not isinstance(v, dict):
        raise InputError(src, fld, f"must be a table of the [wave] keys or \"calm\", got "
                         f"{_describe(v)}")
    _check_keys(src, fld, v, WAVE_KEYS)
    for key in ("height", "length"):
        if key not in v:
            raise InputError(src, f"{fld}.{key}", "required key is missing")
    w = make_wave(src, {k: f"{fld}.{k}" for k in WAVE_KEYS}, **v)
    return {k: getattr(w, k) for k in WAVE_KEYS}


_AXIS_VALUE = {"pressure": _pressure_value, "body_mass": _mass_value, "cg": _cg_value,
               "cg_z": _cg_z_value, "rigid": _rigid_value, "failed": _failed_value,
               "wave": _wave_value, "criteria": _criteria_value}  # fmt: skip


def _bag_name(src, fld, name, bags):
    if not isinstance(name, str):
        raise InputError(src, fld, f"must be a bag name (a string), got {_describe(name)}")
    if name not in bags:
        known = ", ".join(bags) or "none"
        raise InputError(src, fld, f"no bag named {name!r} in the problem (its bags: "
                         f"{known}){_suggest(name, bags)}")  # fmt: skip
    return name


def ordered_axes(keys) -> list:
    """Axis names in AXES order, pressure.<bag> right after pressure (sorted)."""
    keys = set(keys)
    out = []
    for a in AXES:
        if a in keys:
            out.append(a)
        if a in ("pressure", "item"):
            out += sorted(k for k in keys if k.startswith(f"{a}."))
    return out


def make_cases(src, combos, ids=None) -> list:
    """Cases of parameter dicts (axes ordered), ids from case_id unless given."""
    cases, seen = [], {}
    for i, params in enumerate(combos):
        params = {k: params[k] for k in ordered_axes(params)}
        cid = case_id(params) if ids is None else ids[i]
        if cid in seen:  # only [[case]] entries can repeat: an axis value may not
            raise InputError(src, "case", f"two cases with the same parameters ({cid}): "
                             f"cases {seen[cid]} and {i} in study order")  # fmt: skip
        seen[cid] = i
        cases.append(Case(cid, params))
    return cases


def value_text(key, v) -> str:
    """A parameter value as it appears in a case id and in the summary.csv column."""
    if key == "failed":
        return "+".join(v)
    if key == "wave":
        return wave_text(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return _num(v)
    if isinstance(v, list):
        return ",".join(_num(float(c)) for c in v)
    return str(v)


def wave_text(v) -> str:
    """'calm', or 'H0.2xL3@90deg+0.75m' (height, length, heading, crest; the profile
    when not sine)."""
    if v is None:
        return "calm"
    text = (f"H{_num(v['height'])}xL{_num(v['length'])}@{_num(v['heading_deg'])}deg"
            f"+{_num(v['crest_m'])}m")
    return text if v.get("profile", "sine") == "sine" else f"{text}-{v['profile']}"


def case_id(params) -> str:
    """'pressure=10000_body_mass=110_failed=rear_port' from the parameters; 'base' for none.

    Numbers in their shortest exact form (0.2, 10000, 1e-05), `failed` as names joined by
    '+' ('none' for none), a [[case]] name first and bare. Characters a file name cannot
    hold become '_'; an id longer than MAX_ID_LENGTH is cut and ends in '~' and a hash of
    the whole, so ids stay unique.
    """
    from eqsolve.report.files import safe_name

    parts = []
    for k in ordered_axes(params):
        v = params[k]
        if k == "case":
            parts.append(str(v))
            continue
        text = value_text(k, v) if not (k == "failed" and not v) else "none"
        parts.append(f"{k}={text}")
    cid = safe_name("_".join(parts)) if parts else "base"
    cid = cid.replace(" ", "_")
    if cid.startswith("."):  # hidden names are the engine's temporary directories
        cid = "_" + cid[1:]
    if len(cid) > MAX_ID_LENGTH:
        digest = hashlib.sha256(cid.encode()).hexdigest()[:10]
        cid = f"{cid[:MAX_ID_LENGTH - 11]}~{digest}"
    return cid


def _num(x: float) -> str:
    """Shortest text that reads back as x: 10000.0 -> '10000', 0.2 -> '0.2'."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def _overlay(src, raw, cases):
    ids = [c.case_id for c in cases]
    names = {c.parameters["case"]: c.case_id for c in cases if "case" in c.parameters
             and sum(1 for d in cases if d.parameters.get("case") == c.parameters["case"]) == 1}
    if raw is None:
        return ids[:MAX_OVERLAY_DEFAULT], "gz_m"
    if not isinstance(raw, dict):
        raise InputError(src, "overlay", f"must be a table [overlay], got {_describe(raw)}")
    _check_keys(src, "overlay", raw, OVERLAY_KEYS)
    quantity = _string(src, "overlay.quantity", raw.get("quantity", "gz_m"))
    if quantity not in OVERLAY_QUANTITIES:
        raise InputError(src, "overlay.quantity", f"must be one of "
                         f"{', '.join(OVERLAY_QUANTITIES)}, got {quantity!r}")  # fmt: skip
    chosen = raw.get("cases", "first")
    if isinstance(chosen, str):
        if chosen == "all":
            return ids, quantity
        if chosen == "first":
            return ids[:MAX_OVERLAY_DEFAULT], quantity
        raise InputError(src, "overlay.cases", f"must be \"all\", \"first\" or an array of "
                         f"case ids or [[case]] names, got {chosen!r}")  # fmt: skip
    if not isinstance(chosen, list) or not chosen:
        raise InputError(src, "overlay.cases", f"must be \"all\", \"first\" or a non-empty "
                         f"array of case ids or [[case]] names, got {_describe(chosen)}")
    out = []
    for i, c in enumerate(chosen):
        if not isinstance(c, str):
            raise InputError(src, f"overlay.cases[{i}]", f"must be a case id or a [[case]] "
                             f"name, got {_describe(c)}")  # fmt: skip
        cid = c if c in ids else names.get(c)
        if cid is None:
            raise InputError(src, f"overlay.cases[{i}]", f"no case {c!r} in the study"
                             f"{_suggest(c, ids + list(names))}")  # fmt: skip
        if cid not in out:
            out.append(cid)
    return out, quantity


# --------------------------------------------------------------------------- applying a case


def apply_parameters(problem, params):
    """(the problem of one case, its results' settings) from the base problem.

    The order is pressure, pressure.<bag>, rigid, item.<name>, body_mass, cg / cg_z, then
    failed, so a failed bag's mass joins the body that the case describes; then the wave
    (None: calm water, whatever the problem file says). body_mass, cg and cg_z set the
    body itself: its weight items then no longer describe it and are dropped. Raises
    ValueError (an impossible combination); the caller checks the physics of the result.
    """
    p = problem
    settings = {"rigid": bool(params.get("rigid", False)), "pressure_override_Pa": None,
                "failed_bags": list(params.get("failed", []))}  # fmt: skip
    if "pressure" in params:
        p = p.with_pressure(params["pressure"])
        settings["pressure_override_Pa"] = params["pressure"]
    per_bag = {k.split(".", 1)[1]: v for k, v in params.items() if k.startswith("pressure.")}
    if per_bag:
        bags = tuple(dataclasses.replace(b, pressure=float(per_bag[b.name]))
                     if b.name in per_bag else b for b in p.bags)  # fmt: skip
        p = dataclasses.replace(p, bags=bags)
        settings["pressure_override_Pa"] = {b.name: b.pressure for b in p.bags}
    if params.get("rigid"):
        p = p.with_rigid_bags()
    item_masses = {k.split(".", 1)[1]: float(v) for k, v in params.items()
                   if k.startswith("item.")}  # fmt: skip
    if item_masses:
        try:
            p = p.with_items(item_masses)
        except InputError as err:
            raise ValueError(err.message) from None
        settings["item_masses_kg"] = item_masses
    body = p.body
    if "body_mass" in params:
        body = dataclasses.replace(body, mass=float(params["body_mass"]))
    if "cg" in params:
        body = dataclasses.replace(body, center_of_gravity=tuple(float(c) for c in params["cg"]))
    if "cg_z" in params:
        x, y, _ = body.center_of_gravity
        body = dataclasses.replace(body, center_of_gravity=(x, y, float(params["cg_z"])))
    if body is not p.body:
        p = dataclasses.replace(p, body=dataclasses.replace(body, items=()))
    if params.get("failed"):
        p = p.with_failed(params["failed"])
    if "wave" in params:
        w = params["wave"]
        p = dataclasses.replace(p, wave=None) if w is None else p.with_wave(
            **w, source="study case", fields={k: f"wave.{k}" for k in WAVE_KEYS})
    if "criteria" in params:
        settings["criteria"] = params["criteria"]
    return p, settings


# --------------------------------------------------------------------------- small readers


def _check_keys(src, path, table, allowed):
    for key in table:
        if key not in allowed:
            fld = f"{path}.{key}" if path else key
            raise InputError(src, fld, f"unknown key {key!r}{_suggest(key, allowed)} "
                             f"(keys here: {', '.join(allowed)})")  # fmt: skip


def _string(src, fld, v, nonempty=True):
    if not isinstance(v, str):
        raise InputError(src, fld, f"must be a string, got {_describe(v)}")
    if nonempty and not v.strip():
        raise InputError(src, fld, "must not be empty")
    if fld != "description":
        # names become case ids, summary columns and table rows: one line each
        bad = next((c for c in v if ord(c) < 32 or ord(c) == 127), None)
        if bad is not None:
            raise InputError(src, fld, f"contains the control character {bad!r}")
        if len(v) > B.MAX_NAME_CHARS and fld != "problem":
            raise InputError(src, fld, f"is {len(v)} characters long, more than the limit "
                             f"of {B.MAX_NAME_CHARS}")  # fmt: skip
    elif len(v) > B.MAX_DESCRIPTION_CHARS:
        raise InputError(src, fld, f"is {len(v)} characters long, more than the limit of "
                         f"{B.MAX_DESCRIPTION_CHARS}")  # fmt: skip
    return v
