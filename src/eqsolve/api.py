"""The Python API: load a problem, solve a curve, take the results away.

    import eqsolve
    problem = eqsolve.load_problem("file.toml")      # or eqsolve.bundled_problem()
    curve = eqsolve.solve(problem, heels="0:5:90", method="nlp")
    curve.states, curve.summary, curve.to_dict(), curve.to_dataframe(), curve.plot(),
    curve.write("DIR"), curve.report("report.pdf")

The command line runs through the same `solve`, so a curve from Python and one from
`eqsolve ... --json` are the same document. Bad arguments raise eqsolve.InputError with
the argument named (source "argument"); the command line names its own options instead.
docs/api.md has a worked example.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import io
import importlib.resources
import re
import signal
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Callable, Mapping, Optional

import numpy as np

from eqsolve import interrupts
from eqsolve.errors import InputError
from eqsolve.heels import FREE, as_heel_list, parse_heels
from eqsolve.methods import registry
from eqsolve.methods.records import CurveOutcome
from eqsolve.model import loader
from eqsolve.model.checks import check_physics, check_wave_fits
from eqsolve.notes import note
from eqsolve.model.problem import (MAX_GAUGE_PRESSURE, Bag, Body, Environment, FailedBag, Hull,
                                   Opening, Problem, Strap)
from eqsolve.physics.wave import Wave
from eqsolve.report import files
from eqsolve.report.criteria import (DEFAULT_SET, CriteriaSet, apply_criteria,
                                     check_against_problem, load_criteria)
from eqsolve.report.document import build_document
from eqsolve.report.figures import curve_figure
from eqsolve.report.pdf import report_pdf
from eqsolve.results import CurveResult, Summary, curve_from_document
from eqsolve.studies.comparison import rigid_comparison, rigid_free_comparison

BUNDLED_PROBLEM = "ac313_1to5.toml"  # package data, eqsolve/problems/
API = "argument"
PROBLEM = "problem"  # the source errors in a Problem given to solve() are reported from


def load_problem(path) -> Problem:
    """The problem in the TOML file at `path`, validated (fields and physical checks)."""
    return loader.load_problem(path, check=True)


def bundled_problem() -> Problem:
    """The bundled model: the documented 1:5 AC313 reconstruction (docs/model.md)."""
    ref = importlib.resources.files("eqsolve").joinpath("problems", BUNDLED_PROBLEM)
    if not ref.is_file():
        raise InputError(f"<bundled>/{BUNDLED_PROBLEM}", "file",
                         "the bundled problem is missing from this installation")  # fmt: skip
    with importlib.resources.as_file(ref) as real:
        return loader.load_problem(real, check=True)


def validate_problem(problem, max_elements=None) -> Problem:
    """`problem` (a Problem, perhaps built or changed in Python) validated as a file is.

    It is written out as the tables of a problem file and read back by the file's own
    reader (model.loader.problem_from_data): the same rules, and the same InputError
    naming the field (`body.mass`, `bag[1].radius`, `strap[0].bag`), with "problem" as
    its source. Returns the problem as read back (vectors as tuples, directions
    normalised, defaults filled in), carrying the given one's file, sha256 and failed
    bags; a problem loaded from a file comes back equal to itself. The physical checks
    (model.checks) are left to the load case, which runs them after its overrides.
    """
    if not isinstance(problem, Problem):
        raise InputError(API, "problem", "must be an eqsolve Problem (eqsolve.load_problem)")
    failed = problem.failed
    if not isinstance(failed, (tuple, list)) or not all(isinstance(f, FailedBag)
                                                        for f in failed):
        raise InputError(PROBLEM, "failed", "must be the FailedBag records of "
                         "Problem.with_failed(names); to fail bags by name pass "
                         "solve(..., failed=[names])")  # fmt: skip
    data = _file_tables(problem)
    read = loader.problem_from_data(data, Path(PROBLEM), sha256=problem.sha256, check=False,
                                    max_elements=max_elements)  # fmt: skip
    # the heeling levers are the criteria's data, read once with the file: kept as given
    return dataclasses.replace(read, file=problem.file, failed=tuple(problem.failed),
                               heeling_levers=tuple(problem.heeling_levers))


def _file_tables(problem: Problem) -> dict:
    """The problem as the tables of its file (tomllib's types), for the loader to read.

    Each part's keys are the loader's own (its key lists and the kind registries); a
    None is a key left out, so that the loader applies its default or asks for it. A
    part of the wrong type is refused here, naming it as the loader would.
    """
    env = _part(problem.environment, Environment, "environment")
    body = _part(problem.body, Body, "body")
    hull = _part(body.hull, Hull, "body.hull")
    hull_keys = _kind_keys(loader.HULL_KEYS, hull.kind)
    # a fuselage's parameters are keys of [body.hull] in the file
    sources = (hull.fuselage, hull) if hull.fuselage is not None else (hull,)
    data = {
        "name": problem.name,
        "description": problem.description,
        "environment": _table(env, loader.ENVIRONMENT_KEYS),
        "body": {**_body_mass_tables(body), "hull": _table(hull, hull_keys, sources)},
        "bag": [],
        "strap": [],
        "opening": [],
        "wave": None if problem.wave is None else _table(problem.wave, loader.WAVE_KEYS),
    }  # fmt: skip
    for key, cls in (("bag", Bag), ("strap", Strap), ("opening", Opening)):
        items = getattr(problem, f"{key}s")
        if not isinstance(items, (tuple, list)):
            raise InputError(PROBLEM, key, f"must be a tuple of {cls.__name__}, got "
                             f"{type(items).__name__}")  # fmt: skip
        for i, item in enumerate(items):
            item = _part(item, cls, f"{key}[{i}]")
            data[key].append(_table(item, _keys(item)))
    return {k: v for k, v in data.items() if v is not None}


def _body_mass_tables(body) -> dict:
    """[body]'s mass keys: its [[body.item]] rows while the body is their sum, else one
    mass, center_of_gravity and inertia (a body changed after loading, e.g. by failed
    bags' masses, is written as what it now is)."""
    if body.items and body.is_item_sum:
        return {"item": [_table(it, loader.ITEM_KEYS) for it in body.items]}
    return _table(body, [k for k in loader.BODY_KEYS if k not in ("hull", "item")])


def _keys(item) -> tuple:
    """The loader's keys of a [[bag]] (of its kind), [[strap]] or [[opening]] table."""
    if isinstance(item, Bag):
        return _kind_keys(loader.BAG_KEYS, item.kind)
    return loader.STRAP_KEYS if isinstance(item, Strap) else loader.OPENING_KEYS


def _kind_keys(keys_by_kind, kind) -> tuple:
    """The keys of a kind's table; of an unknown kind just those the loader reads to
    report it (name and kind)."""
    known = isinstance(kind, str) and kind in keys_by_kind
    return keys_by_kind[kind] if known else ("name", "kind")


def _part(value, cls, field):
    if not isinstance(value, cls):
        raise InputError(PROBLEM, field, f"must be an eqsolve {cls.__name__}, got "
                         f"{type(value).__name__}")  # fmt: skip
    return value


def _table(obj, keys, sources=None) -> dict:
    """{key: value} of the keys that obj (or the first of `sources` that has the key)
    holds and that are not None, as tomllib types."""
    out = {}
    for key in keys:
        for src in sources or (obj,):
            if hasattr(src, key):
                value = getattr(src, key)
                break
        else:
            continue
        if value is not None:
            out[key] = _plain(value)
    return out


def _plain(value):
    """A value as tomllib gives it: tuples and arrays as lists, numpy scalars as Python
    numbers, paths as strings; anything else unchanged (the loader judges it)."""
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, PurePath):
        return str(value)
    return value


@dataclass(frozen=True)
class LoadCase:
    """What a run changes on the file's problem, as the command line and studies give it.

    pressure  : None, a gauge pressure for every bag (Pa), or {bag name: Pa}
    failed    : names of failed bags
    rigid     : every bag rigid at its design shape
    items     : None, or {weight item name: kg}, those items' masses (a fuel state)
    wave      : None (the problem's own wave, if any), or the regular wave's values
                overriding it: a mapping with any of height, length, heading_deg,
                crest_m, profile (wave_overrides)
    """

    pressure: object = None
    failed: tuple = ()
    rigid: bool = False
    items: object = None
    wave: object = None

    def apply(self, problem: Problem, method: str, source: str = API,
              fields: Mapping[str, str] | None = None, max_elements=None,
              heels_deg=(0.0,)) -> Problem:
        """The problem of this load case, physically checked (a wave at heels_deg, deg);
        errors name `fields`."""
        fields = {"pressure": "pressure", "failed": "failed", "items": "items",
                  **(fields or {})}  # fmt: skip
        # items before failed: a failed bag's mass joins the body the items describe
        if self.items:
            problem = problem.with_items(self.items, source=source, field=fields["items"])
        # failed first: a pressure given for a failed bag is then refused (it holds no gas)
        if self.failed:
            problem = problem.with_failed(self.failed, source=source, field=fields["failed"])
        if self.pressure is not None:
            problem = problem.with_pressure(self.pressure, source=source,
                                            field=fields["pressure"])
        if self.rigid:
            problem = problem.with_rigid_bags()
        if self.wave is not None:
            wf = {"height": fields.get("wave", "wave"), "length": fields.get("wave", "wave"),
                  "heading_deg": fields.get("wave_heading", "wave"),
                  "crest_m": fields.get("wave_crest", "wave"),
                  "profile": fields.get("wave", "wave")}
            problem = problem.with_wave(**wave_overrides(self.wave, source, wf["height"]),
                                        source=source, fields=wf)
        check_physics(problem, max_elements=max_elements)
        if problem.wave is not None:
            check_wave_fits(problem, source, fields.get("wave", "wave"), heels_deg)
        return problem

    def settings(self, method: str) -> dict:
        """The load-case part of the stamped settings."""
        p = self.pressure
        out = {
            "rigid": bool(self.rigid or registry.METHODS[method].rigid_only),
            "pressure_override_Pa": dict(p) if isinstance(p, Mapping) else p,
            "failed_bags": list(self.failed),
        }
        if self.items:
            out["item_masses_kg"] = {k: float(v) for k, v in dict(self.items).items()}
        return out


WAVE_KEYS = ("height", "length", "heading_deg", "crest_m", "profile")


def wave_overrides(wave, source=API, field="wave") -> dict:
    """The `wave=` argument as keyword overrides of Problem.with_wave: a Wave, a mapping
    with any of WAVE_KEYS, or a (height, length) pair (m)."""
    if isinstance(wave, Wave):
        return {k: getattr(wave, k) for k in WAVE_KEYS}
    if isinstance(wave, Mapping):
        unknown = [k for k in wave if k not in WAVE_KEYS]
        if unknown:
            raise InputError(source, field, f"unknown wave key {unknown[0]!r} (keys: "
                             f"{', '.join(WAVE_KEYS)})")
        return dict(wave)
    if isinstance(wave, (tuple, list)) and len(wave) == 2:
        return {"height": wave[0], "length": wave[1]}
    raise InputError(source, field, "must be a Wave, a mapping of its values or a "
                     f"(height, length) pair, got {wave!r}")


@dataclass
class Curve:
    """A solved stability curve: the results document and what is needed to write it.

    document : the results document (what curve.json holds), states in ascending heel
    outcome  : the methods' CurveOutcome (world meshes, relax histories) for write()
    problem  : the problem as solved (after the load case)

    result is the typed results (eqsolve.results.CurveResult) of the document as it
    stands, carrying the problem; states and summary are its records, which also answer
    `state["righting_moment_Nm"]` and `summary.get(...)` as the document's objects.
    """

    document: dict
    outcome: CurveOutcome
    problem: Problem

    @property
    def result(self) -> CurveResult:
        # read afresh: the command line adds the comparison to the document after solve
        return curve_from_document(self.document, self.problem)

    @property
    def states(self) -> list:
        return list(self.result.states)

    @property
    def summary(self) -> Summary:
        return self.result.summary

    @property
    def method(self) -> str:
        return self.result.method

    def to_dict(self) -> dict:
        """The results document, equal to DIR/curve.json (a copy)."""
        return copy.deepcopy(self.document)

    def to_dataframe(self):
        """One row per state, the columns of curve.csv (needs pandas: eqsolve[dataframe])."""
        try:
            import pandas as pd  # optional dependency
        except ImportError as err:
            raise ImportError("Curve.to_dataframe needs pandas: pip install "
                              "'eqsolve[dataframe]'") from err  # fmt: skip
        text = files.curve_csv(self.document["states"])
        return pd.read_csv(io.StringIO(text), true_values=["true"], false_values=["false"])

    def plot(self):
        """The curve figure (curve.png) as a matplotlib Figure."""
        return curve_figure(self.result)

    def write(self, out_dir, export_meshes: bool = False, extra_files=None) -> list:
        """The files of --out DIR (all or none); returns the paths written. A folder that
        cannot be made or written is InputError("argument", "out_dir", ...)."""
        if not isinstance(out_dir, (str, PurePath)) or not str(out_dir).strip():
            raise _bad("out_dir", "a folder's path", out_dir)
        if not _is_bool(export_meshes):
            raise _bad("export_meshes", "True or False", export_meshes)
        if extra_files is not None and (not isinstance(extra_files, Mapping) or not all(
                isinstance(k, str) and isinstance(v, (bytes, str))
                for k, v in extra_files.items())):
            raise _bad("extra_files", "None or {file name: bytes or str}", extra_files)
        try:
            return files.write_results(Path(out_dir), self.document, self.outcome,
                                       export_meshes=bool(export_meshes),
                                       extra_files=extra_files,
                                       problem=self.problem)  # fmt: skip
        except (OSError, ValueError) as err:
            raise InputError(API, "out_dir", f"cannot write the results below {out_dir}: "
                             f"{getattr(err, 'strerror', None) or err}") from None

    def report(self, path, *, title=None, author=None, revision=None,
               command_line=None) -> Path:
        """Write the PDF report (what --report writes as DIR/report.pdf) to `path`, a
        file, atomically; returns its path. title, author, revision: the report's
        optional fields (strings), left out when None; command_line: the command it
        records (default: none, a report made from Python)."""
        if not isinstance(path, (str, PurePath)) or not str(path).strip():
            raise _bad("path", "a file's path", path)
        meta = {"title": title, "author": author, "revision": revision}
        for name, value in meta.items():
            if value is not None and not isinstance(value, str):
                raise _bad(name, "None or a string", value)
        pdf = report_pdf(self.document, command_line=command_line,
                         comparison=self.document.get("comparison"), problem=self.problem,
                         **{k: v for k, v in meta.items() if v is not None})
        try:
            return files.atomic_write(Path(path), pdf)
        except OSError as err:
            raise InputError(API, "path", f"cannot write the report to {path}: "
                             f"{err.strerror or err}") from None


def solve(
    problem: Problem,
    heels="0:5:90",
    method: str = "nlp",
    rigid: bool = False,
    pressure=None,
    failed=(),
    heeling_moment: Optional[float] = None,
    sensitivity: bool = False,
    progress: Optional[Callable] = None,
    settings: Optional[dict] = None,
    criteria=None,
    *,
    items: Optional[Mapping[str, float]] = None,
    max_elements: Optional[int] = None,
    source: str = API,
    fields: Optional[Mapping[str, str]] = None,
    heel_spec: Optional[str] = None,
    wave=None,
    compare: Optional[str] = None,
) -> Curve:
    """Solve the stability curve of `problem` and return it as a Curve.

    heels          : a SPEC string ("0:5:90", "0,10,35"), a list of degrees, or "free"
    method         : a name of eqsolve.methods.registry.METHODS
    rigid          : every bag rigid
    pressure       : None, Pa for every bag, or {bag name: Pa}
    failed         : names of failed bags (no gas; their mass stays on the body)
    heeling_moment : N m about the world +x axis, only with heels="free"
    sensitivity    : the pressure derivatives of every state (methods that give them)
    progress       : callable(done, total, heel_deg) or None
    settings       : further method settings by name (the registry's table)
    criteria       : a bundled criteria set's name, a criteria file, or a loaded
                     CriteriaSet; None is the default set (docs/criteria.md)
    items          : {weight item name: kg}: those [[body.item]] masses for this run
                     ({"fuel": 0.0}); the body is the new items' sum
    max_elements   : the cap on mesh triangles (None: the documented default)
    wave           : None (the problem's own [wave], if any: calm water without one),
                     or a regular wave overriding it: a Wave, a mapping with any of
                     height, length (m), heading_deg, crest_m (m), profile, or a
                     (height, length) pair (docs/waves.md)
    compare        : None, or "rigid": the same load case with every bag rigid, solved
                     by drainage at the same heels (or the same free heel), in the
                     document as "comparison" (what --compare rigid adds)
    source, fields : how errors name the input (the command line passes its options)
    """
    fields = {"heels": "heels", "method": "method", "heeling_moment": "heeling_moment",
              "sensitivity": "sensitivity", **(fields or {})}  # fmt: skip
    if source == API:
        # each argument checked where it enters, named as the argument (the command
        # line has checked its own options already)
        heels, rigid, pressure, failed, sensitivity, progress, settings, criteria = _arguments(
            heels, method, rigid, pressure, failed, heeling_moment, sensitivity, progress,
            settings, criteria, max_elements)
    if compare is not None and compare not in COMPARISONS:
        raise InputError(source, fields.get("compare", "compare"), f"must be None or "
                         f"{', '.join(map(repr, COMPARISONS))}, got {compare!r}")
    with _api_names(source):
        curve = _solve(problem, heels, method, rigid, pressure, failed, heeling_moment,
                       sensitivity, progress, settings, criteria, max_elements, source,
                       fields, heel_spec, items, wave, compare)
        if compare == "rigid":
            # drainage at the same heels (or the same free heel and moment): seconds
            asked = parse_heels(heels, source, fields["heels"], allow_free=True)
            curve.document["comparison"] = (
                rigid_free_comparison(curve.problem, heeling_moment) if asked == FREE
                else rigid_comparison(curve.problem, asked))
        return curve


#: what solve(..., compare=) accepts (the command line's --compare choices)
COMPARISONS = ("rigid",)


def _solve(problem, heels, method, rigid, pressure, failed, heeling_moment, sensitivity,
           progress, settings, criteria, max_elements, source, fields, heel_spec,
           items=None, wave=None, compare=None) -> Curve:
    problem = validate_problem(problem, max_elements)
    if method not in registry.METHODS:
        raise InputError(source, fields["method"], f"unknown method {method!r} "
                         f"(one of {', '.join(registry.METHODS)})")  # fmt: skip
    m = registry.METHODS[method]
    heel_list = parse_heels(heels, source, fields["heels"], allow_free=True)
    if heeling_moment is not None and heel_list != FREE:
        raise InputError(source, fields["heeling_moment"], "needs heels 'free' (the heel is "
                         "then the unknown that the moment sets)")  # fmt: skip
    given = dict(settings or {})
    if sensitivity:
        given["sensitivity"] = True
    criteria_set = criteria if isinstance(criteria, CriteriaSet) else load_criteria(
        DEFAULT_SET if criteria is None else criteria)  # fmt: skip
    if items is not None and not isinstance(items, Mapping):
        raise InputError(source, fields.get("items", "items"),
                         f"must be a mapping {{item name: kg}}, got {type(items).__name__}")
    case = LoadCase(pressure, tuple(failed or ()), bool(rigid), dict(items or {}) or None,
                    None if wave is None else wave_overrides(wave, source,
                                                             fields.get("wave", "wave")))
    solved = case.apply(problem, method, source, fields, max_elements,
                        (0.0,) if heel_list == FREE else tuple(heel_list))
    registry.check_capabilities(solved, m, free_heel=heel_list == FREE,
                                sensitivity=bool(sensitivity), source=source, fields=fields)
    no_effect_notes(solved, m, rigid=rigid, pressure=pressure,
                    sensitivity=bool(sensitivity or given.get("sensitivity")),
                    settings=given, free=heel_list == FREE,
                    criteria_given=criteria is not None, compare=compare, source=source,
                    fields=fields)
    check_against_problem(criteria_set, solved)  # before the solve, not after it
    resolved = m.resolve(given, source)
    if heel_list == FREE:
        moment = 0.0 if heeling_moment is None else _finite(heeling_moment, source,
                                                            fields["heeling_moment"])
        outcome = registry.solve_free(solved, method, resolved, moment, progress)
    else:
        outcome = registry.solve_curve(solved, heel_list, method, resolved, progress)
    stamped = {
        **case.settings(method),
        "heel_spec": heel_spec if heel_spec is not None else _spec_text(heels),
        "heeling_moment_Nm": None if heeling_moment is None else float(heeling_moment),
        **resolved,
    }
    document = build_document(solved, method, outcome, stamped)
    apply_criteria(document, criteria_set, solved)  # summary.criteria, .heeling_levers
    interrupts.check()  # a signal held back during the last CasADi call
    return Curve(document, outcome, solved)


#: relax settings that act on the flexible bags' nodes only
FLEXIBLE_ONLY_SETTINGS = ("mass_scaling", "time_step_s", "contact_stiffness_N_per_m")


def no_effect_notes(solved, m, *, rigid=False, pressure=None, sensitivity=False,
                    settings=None, free=False, criteria_given=False, compare=None,
                    source=API, fields=None) -> None:
    """One note per option asked for that changes nothing in the method asked (the
    option named as its entry point names it): it is said, never silently ignored.

    solved: the problem after its load case; m: the registry's Method; settings: the
    method settings given (a setting at its registry default counts as not given)."""
    fields = fields or {}
    cli = source != API
    flexible = [b.name for b in solved.bags if not (b.rigid or m.rigid_only)]
    all_rigid = not flexible
    if m.rigid_only:
        why = f"method {m.name} solves every bag rigid at its design shape"
    elif rigid:
        why = f"{'--rigid' if cli else 'rigid=True'} makes every bag rigid at its design shape"
    else:
        why = "every bag of the problem is rigid at its design shape"
    if rigid and m.rigid_only:
        note(f"{'--rigid' if cli else 'rigid=True'} has no effect here: method {m.name} "
             "solves every bag rigid already")
    if pressure is not None:
        name = fields.get("pressure", "pressure")
        named = set(pressure) if isinstance(pressure, Mapping) else None
        if all_rigid:
            note(f"{name} has no effect here: {why}, whatever its pressure")
        elif named is not None and not named & set(flexible):
            bags = ", ".join(sorted(named))
            note(f"{name} has no effect here: {bags} {'is' if len(named) == 1 else 'are'} "
                 "rigid at the design shape (the problem file), whatever the pressure")
    if sensitivity and all_rigid:
        note(f"{fields.get('sensitivity', 'sensitivity')} has no effect here: {why}, so M "
             "and GZ do not depend on any bag's pressure (every derivative is 0)")
    defaults = m.defaults()
    for key in FLEXIBLE_ONLY_SETTINGS:
        s = m.setting(key)
        given = (settings or {}).get(key, defaults.get(key))
        if s is not None and all_rigid and given != defaults.get(key):
            flag = s.flag if cli and s.flag else key
            note(f"{flag} has no effect here: {why}; it acts on the flexible bags' nodes")
    if criteria_given and free:
        note(f"{'--criteria' if cli else 'criteria'} has no effect here: a free heel is one "
             "state, and the criteria are judged on a righting-moment curve")
    if compare == "rigid" and all_rigid:
        name = "--compare rigid" if cli else 'compare="rigid"'
        note(f"{name} repeats the curve: {why}, so the rigid-bag comparison is the same "
             "curve")


#: A bound on |heeling_moment| (N m): the heaviest body (1e9 kg) at the strongest
#: gravity (1e3 m/s^2) at the farthest lever (1e4 m) of the problem file's bounds.
MAX_HEELING_MOMENT = 1.0e16


def _bad(field, accepts, value) -> InputError:
    text = repr(value)
    text = text if len(text) <= 80 else text[:77] + "..."
    return InputError(API, field, f"must be {accepts}, got {type(value).__name__} {text}")


def _is_bool(v) -> bool:
    return isinstance(v, (bool, np.bool_))


def _arguments(heels, method, rigid, pressure, failed, heeling_moment, sensitivity,
               progress, settings, criteria, max_elements):
    """solve()'s arguments checked as they enter: InputError naming the argument and
    what it accepts. Strings are never read as booleans (rigid="false") nor as lists of
    names (failed="port"). Returns the ones normalised (numpy arrays as lists, numpy
    booleans as bool, a mapping of settings as a dict)."""
    if isinstance(heels, (range, np.ndarray)):
        heels = as_heel_list(heels, API, "heels")
    if not isinstance(heels, (str, list, tuple)):
        raise _bad("heels", 'a SPEC string ("0:5:90", "0,10,35"), a list, range or '
                   'one-dimensional numpy array of degrees, or "free"', heels)
    if not isinstance(method, str):
        raise _bad("method", f"a method name ({', '.join(registry.METHODS)})", method)
    if not _is_bool(rigid):
        raise _bad("rigid", "True or False", rigid)
    if not _is_bool(sensitivity):
        raise _bad("sensitivity", "True or False", sensitivity)
    pressure = _pressure_argument(pressure)
    if isinstance(failed, (str, bytes)) or not isinstance(failed, (list, tuple)):
        if failed is not None:
            raise _bad("failed", 'a list of bag names (failed=["port"])', failed)
        failed = ()
    for i, name in enumerate(failed):
        if not isinstance(name, str):
            raise _bad(f"failed[{i}]", "a bag name (a string)", name)
    if heeling_moment is not None:
        _finite(heeling_moment, API, "heeling_moment")
    if progress is not None and not callable(progress):
        raise _bad("progress", "None or a callable(done, total, heel_deg)", progress)
    if settings is not None:
        if not isinstance(settings, Mapping):
            raise _bad("settings", "None or a mapping {setting name: value}", settings)
        for k in settings:
            if not isinstance(k, str):
                raise _bad("settings", "a mapping whose keys are setting names", settings)
        settings = dict(settings)
    if criteria is not None and not isinstance(criteria, (str, PurePath, CriteriaSet)):
        raise _bad("criteria", "None, a bundled set's name, a criteria file or a "
                   "CriteriaSet", criteria)
    if max_elements is not None and (_is_bool(max_elements) or not isinstance(
            max_elements, (int, np.integer)) or max_elements < 1):
        raise _bad("max_elements", "None or a whole number >= 1", max_elements)
    return heels, bool(rigid), pressure, tuple(failed), bool(sensitivity), progress, \
        settings, criteria


def _pressure_argument(pressure):
    """None, a gauge pressure in (0, 1e9] Pa, or {bag name: such a pressure}."""
    accepts = "None, a gauge pressure in Pa (> 0, <= 1e9) or {bag name: Pa}"

    def one(field, v):
        if _is_bool(v) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise _bad(field, accepts, v)
        try:
            x = float(v)
        except OverflowError:
            raise _bad(field, accepts, v) from None
        if not (x > 0 and x <= MAX_GAUGE_PRESSURE):
            raise _bad(field, accepts, v)
        return x

    if pressure is None:
        return None
    if isinstance(pressure, Mapping):
        out = {}
        for name, v in pressure.items():
            if not isinstance(name, str):
                raise _bad("pressure", "a mapping whose keys are bag names", pressure)
            out[name] = one(f"pressure[{name!r}]", v)
        return out
    return one("pressure", pressure)


@contextlib.contextmanager
def _api_names(source):
    """In Python, an error that a shared check words for the command line names the
    argument instead (--max-elements N is max_elements=N); the signal handling of
    eqsolve.interrupts while solving, when Ctrl-C is still Python's own."""
    with interrupts.handling(signals=(signal.SIGINT,), only_default=True):
        try:
            yield
        except InputError as err:
            if source != API or "--" not in err.message + err.field:
                raise
            raise InputError(err.file, _python_name(err.field),
                             _python_name(err.message)) from None


def _python_name(text: str) -> str:
    return re.sub(r"--([a-z][a-z-]*)( N)?", lambda m: m.group(1).replace("-", "_")
                  + ("=N" if m.group(2) else ""), text)


def _finite(value, source, field) -> float:
    try:
        v = float(value) if isinstance(value, (int, float, np.integer, np.floating)) \
            else float("nan")
    except OverflowError:  # an integer of 400 digits
        v = float("inf")
    if _is_bool(value) or not abs(v) <= MAX_HEELING_MOMENT:
        text = repr(value) if len(repr(value)) <= 80 else repr(value)[:77] + "..."
        raise InputError(source, field, f"must be a finite number of N m, at most "
                         f"{MAX_HEELING_MOMENT:g} in size, got {text}")  # fmt: skip
    return v


def _spec_text(heels) -> str:
    if isinstance(heels, (list, tuple)):
        return ",".join(f"{float(h):g}" for h in heels)
    return str(heels)
