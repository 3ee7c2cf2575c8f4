"""A study's cases: what a case is, its id, and what its parameters do to the problem.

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
    criteria          str        a criteria set (a bundled set's name, or a criteria file
                                 relative to the study file) judged on the case's curve:
                                 it changes no solve, so cases that differ only in it
                                 share one (Study.solve_key)
    case              str        the name of a [[case]] entry (a label, changes nothing)

Case ids are built from the parameters alone (case_id), so a study that gains an axis
value keeps the ids, and the results, of the cases it already had.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from typing import Optional

from eqsolve import __version__
from eqsolve.errors import InputError
from eqsolve.model.schema import WAVE_KEYS

# Axis order: the order of the summary columns and of the parts of a case id.
AXES = ("case", "pressure", "item", "body_mass", "cg", "cg_z", "rigid", "failed", "wave",
        "criteria")
MAX_ID_LENGTH = 100  # longer ids are cut and get a hash of the whole (file-name limits)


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
    criteria      : the study's criteria set for cases without a `criteria` parameter
                    (None: the default set a single run gets)
    criteria_sets : {criteria text as written: its CriteriaSet}, read when the study
                    file was, for the workers (which share no file system)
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
    criteria: Optional[str] = None
    criteria_sets: dict = field(default_factory=dict)

    def case_criteria(self, case: Case) -> Optional[str]:
        """The criteria set a case is judged by, as written (None: the default set)."""
        return case.parameters.get("criteria", self.criteria)

    def solve_key(self, case: Case) -> str:
        """What the case's curve depends on (inputs_record without the criteria, which
        are judged on the curve): cases with one key are solved once."""
        record = self.inputs_record(case)
        record["parameters"] = {k: v for k, v in case.parameters.items() if k != "criteria"}
        record.pop("criteria", None)
        text = json.dumps(record, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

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
            # a study-wide set changes the judged results (a per-case one is a parameter)
            **({"criteria": self.criteria} if self.criteria is not None else {}),
        }  # fmt: skip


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
