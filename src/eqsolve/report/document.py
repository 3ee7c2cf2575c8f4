"""The results document (docs/reference.md, results document): what `--json` prints and DIR/curve.json holds.

What this module adds to the solvers' state records:

- bags: every state lists the bags in the problem file's order, each with "failed"
  (true for a bag of the load case's failed bags). A failed bag's record is the same
  in every state: volume, submerged volume and contact force 0, no gauge pressure
  (null), a zero tension per strap, and its design volume and design pressure.
- openings: every state lists each opening's freeboard, the world z (m) of its body
  point under the state's pose X = Rx(heel) Ry(trim) (x - G) + (0, 0, h), G the rigid
  body's centre of gravity, heel, trim and h (cg_height_m) the state's own, less the
  wave's elevation there in a wave (its height above the local surface); null in a
  state that did not converge. The summary lists each opening's immersion heels
  (eqsolve.report.stability, "immersion_heels").
- straps: every state lists every strap of the problem file, and the summary each
  strap's largest tension (eqsolve.report.straps).
- summary: the single- and two-sided stability summary (eqsolve.report.stability),
  openings, reserve_buoyancy and its regulatory reference figures.
- problem.file: the problem file as text that names no machine (problem_file_text).
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path, PurePath

import numpy as np

import eqsolve
from eqsolve import __version__
from eqsolve.errors import InputError
from eqsolve.geometry import bag_mesh
from eqsolve.physics.pose import body_to_world
from eqsolve.physics.system import enclosed_volume
from eqsolve.model.buoyancy import (
    CS_751A_RESERVE_MULTIPLE_FLOATS,
    CS_751A_RESERVE_SINGLE_FLOAT,
    reserve_buoyancy,
)
from eqsolve.results import BagState, CurveResult, Record, as_result, as_state
from eqsolve.report.stability import RESERVE_BUOYANCY_NOTE, immersion_heels, summary
from eqsolve.report.straps import state_straps, strap_summary

BUNDLED = "<bundled>"  # stands for the package's own problems/ directory


def jsonable(obj):
    """A copy of obj made of dict/list/str/int/float/bool/None only.

    numpy scalars and arrays become Python numbers and lists, tuples become lists,
    paths strings, typed results records (eqsolve.results) their document objects,
    and every non-finite float (nan, +-inf) becomes None: the document
    must load in any strict JSON reader.
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, Record):  # a typed record: its document object
        return jsonable(obj.to_document())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (dict, Mapping)):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [jsonable(v) for v in (obj.tolist() if isinstance(obj, np.ndarray) else obj)]
    if isinstance(obj, PurePath):
        return str(obj)
    raise TypeError(f"not JSON-ready: {type(obj).__name__}")


def dumps(document) -> str:
    """The document as indented JSON text (strict: no NaN/Infinity), newline-terminated."""
    return json.dumps(jsonable(document), indent=2, allow_nan=False) + "\n"


def bag_model(problem, method) -> str:
    """How the bags are modelled in this run: "none" | "rigid" | "flexible" | "mixed".

    drainage treats every bag as rigid (docs/cli.md), whatever the file says.
    """
    if not problem.bags:
        return "none"
    rigid = [method == "drainage" or b.rigid for b in problem.bags]
    return "rigid" if all(rigid) else "flexible" if not any(rigid) else "mixed"


def describe_bags(problem, method) -> str:
    """'flexible bags', 'rigid bags', 'no bags' or 'flexible bags (rigid: a, b)'."""
    mode = bag_model(problem, method)
    if mode == "mixed":
        names = ", ".join(b.name for b in problem.bags if b.rigid)
        return f"flexible bags (rigid: {names})"
    return {"none": "no bags", "rigid": "rigid bags", "flexible": "flexible bags"}[mode]


def sorted_states(curve):
    """The StateOutcomes of a CurveOutcome in ascending heel."""
    # a free-heel state that found no equilibrium has no heel: it goes last
    def key(s):
        h = as_state(s.record).heel_deg
        return (h is None, 0.0 if h is None else float(h))

    return sorted(curve.states, key=key)


def problem_file_text(path, given=None, cwd=None):
    """How the results document names the problem file: no machine-specific path.

    path  : the problem file (Problem.file, absolute) or None (a problem built in Python)
    given : the path as the user typed it, if known
    cwd   : the directory relative paths are taken from (default: the current one)

    A file of the package's bundled problems -> "<bundled>/NAME" (wherever the package
    is installed); a file below cwd -> its path relative to cwd, with "/" separators
    ("problems/ac313_1to5.toml" when run from a repository holding it there); any
    other -> `given` when known, else the path as it is. None -> None.
    """
    if path is None:
        return None
    p = Path(path).resolve()
    bundled = (Path(eqsolve.__file__).resolve().parent / "problems").resolve()
    if p.is_relative_to(bundled):
        return f"{BUNDLED}/{p.relative_to(bundled).as_posix()}"
    base = (Path.cwd() if cwd is None else Path(cwd)).resolve()
    if p.is_relative_to(base):
        return p.relative_to(base).as_posix()
    return str(path) if given is None else str(given)


def design_volume(bag) -> float:
    """The enclosed volume (m^3) of the bag's meshed design shape: the bag records'
    design_volume_m3, computed by the same meshing and volume functions the solvers use."""
    return enclosed_volume(bag_mesh(bag))


def bag_file_order(problem) -> list:
    """The names of the intact and failed bags in the problem file's order.

    A Problem keeps its intact bags and its failed bags apart, each in file order; the
    file interleaves them. The order is read back from the problem file when it is
    the file loaded (same sha256) and names exactly these bags; otherwise (a problem
    built in Python) the intact bags come first, then the failed ones.
    """
    names = [b.name for b in problem.bags] + [f.name for f in problem.failed]
    if not problem.failed or problem.file is None or problem.sha256 is None:
        return names
    try:
        raw = Path(problem.file).read_bytes()
        if hashlib.sha256(raw).hexdigest() != problem.sha256:
            return names
        listed = [t.get("name") for t in tomllib.loads(raw.decode("utf-8")).get("bag", [])]
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, AttributeError):
        return names
    return listed if sorted(listed) == sorted(names) else names


def failed_bag_record(failed, volume_m3) -> dict:
    """The bag record of a failed bag (eqsolve.model.problem.FailedBag), any state."""
    return BagState.of(name=failed.name, failed=True, design_volume_m3=float(volume_m3),
                       design_pressure_Pa=float(failed.bag.pressure), volume_m3=0.0,
                       pressure_gauge_Pa=None, submerged_volume_m3=0.0, contact_force_N=0.0,
                       strap_tension_N=[0.0] * len(failed.straps))  # fmt: skip


def state_bags(records_bags, order, failed_records) -> list:
    """One state's bags in file order: its intact records marked "failed": false and
    the failed bags' records at their places."""
    intact = {b.get("name"): b for b in records_bags or []}
    out = []
    for name in order:
        if name in failed_records:
            out.append(dict(failed_records[name]))
        elif name in intact:
            rec = intact.pop(name)
            out.append({"name": name, "failed": False, **{k: v for k, v in rec.items()
                                                            if k != "name"}})
    # a record the order does not know keeps its place at the end rather than vanish
    out += [{"name": n, "failed": False, **{k: v for k, v in r.items() if k != "name"}}
            for n, r in intact.items()]
    return out


def opening_freeboards(problem, record) -> list:
    """[{"name", "freeboard_m"}] of one state record: the world z of each opening under
    the state's pose (module doc); freeboard null when the state did not converge."""
    if not problem.openings:
        return []
    pose = [record.get(k) for k in ("heel_deg", "trim_deg", "cg_height_m")]
    if not record.get("converged") or any(v is None for v in pose):
        return [{"name": o.name, "freeboard_m": None} for o in problem.openings]
    heel, trim, h = float(pose[0]), float(pose[1]), float(pose[2])
    points = np.array([o.position for o in problem.openings], float).reshape(-1, 3)
    X = body_to_world(points, math.radians(heel), math.radians(trim), h,
                      problem.body.center_of_gravity)  # fmt: skip
    z = X[:, 2]
    if problem.wave is not None:  # above the local surface, the body held at its heading
        wave = problem.wave.in_pose(math.radians(heel), math.radians(trim))
        z = z - wave.elevation(X[:, 0], X[:, 1])
    return [{"name": o.name, "freeboard_m": float(v)} for o, v in zip(problem.openings, z)]


def build_document(problem, method, curve, settings, problem_file_given=None) -> dict:
    """The docs/reference.md document of one run.

    problem  : eqsolve.model.Problem as solved (after --rigid / --pressure / --failed)
    method   : "nlp" | "relax" | "drainage"
    curve    : eqsolve.methods.records.CurveOutcome
    settings : the run's settings from the command line (rigid, pressure_override_Pa,
               failed_bags, method options...); the solver's own curve.settings are
               added to them, without overriding rigid and pressure_override_Pa.
               failed_bags defaults to the problem's failed bags.
    problem_file_given : the problem path as the user typed it (problem_file_text)
    """
    merged = dict(settings or {})
    for key, value in (curve.settings or {}).items():
        if key not in ("rigid", "pressure_override_Pa") or key not in merged:
            merged[key] = value
    merged.setdefault("rigid", False)
    merged.setdefault("pressure_override_Pa", None)
    merged.setdefault("failed_bags", [f.name for f in problem.failed])
    merged.setdefault("bag_model", bag_model(problem, method))

    env = problem.environment
    order = bag_file_order(problem)
    failed = {f.name: failed_bag_record(f, design_volume(f.bag)) for f in problem.failed}
    records = []
    for state in sorted_states(curve):
        rec = jsonable(state.record)
        rec["bags"] = state_bags(rec.get("bags"), order, failed)
        rec["openings"] = opening_freeboards(problem, rec)
        rec["straps"] = state_straps(problem, rec.pop("straps", None))
        records.append(rec)
    heels = [r["heel_deg"] for r in records]
    converged = [bool(r.get("converged")) for r in records]
    summ = summary(heels, [r.get("gz_m") for r in records], converged, curve.gm0_waterplane_m,
                   heel_free=[bool(r.get("heel_free")) for r in records])
    openings = []
    for j, o in enumerate(problem.openings):
        free = [r["openings"][j]["freeboard_m"] for r in records]
        pos, neg = immersion_heels(heels, free, converged, summ["equilibrium_heel_deg"])
        openings.append({"name": o.name, "immersion_heel_positive_deg": pos,
                         "immersion_heel_negative_deg": neg})  # fmt: skip
    summ["openings"] = openings
    unasked_sides(summ, records)
    if records and all(r.get("heel_free") for r in records):
        summ["floating_attitude"] = floating_attitude(records[0], merged)
    summ["straps"] = strap_summary(records, problem)
    summ["reserve_buoyancy"] = reserve_buoyancy(problem)
    summ["reserve_buoyancy_reference"] = {
        "single_float": CS_751A_RESERVE_SINGLE_FLOAT,
        "multiple_floats": CS_751A_RESERVE_MULTIPLE_FLOATS,
        "note": RESERVE_BUOYANCY_NOTE,
    }
    document = jsonable(
        {
            "eqsolve_version": __version__,
            "problem": {
                "name": problem.name,
                "file": problem_file_text(problem.file, problem_file_given),
                "sha256": problem.sha256,
            },
            "method": method,
            "settings": merged,
            "environment": {
                "water_density": env.water_density,
                "gravity": env.gravity,
                "atmospheric_pressure": env.atmospheric_pressure,
                "wave": None if problem.wave is None else problem.wave.as_record(),
            },
            "total_mass_kg": problem.total_mass,
            **weight_items(problem),
            "weight_N": problem.weight,
            "timing_s": curve.timing_s,  # null for a curve not run by methods.registry
            "states": records,
            "summary": summ,
        }
    )
    document["summary"]["heeling_levers"] = problem_levers(problem, document)
    return document


def problem_levers(problem, document) -> list:
    """The summary's heeling_levers of the problem's own [[heeling_lever]] rows on this
    curve (a criteria set's levers join them in eqsolve.report.criteria.apply_criteria)."""
    if not getattr(problem, "heeling_levers", ()):
        return []
    from eqsolve.report.criteria.curve import curve_from_document
    from eqsolve.report.criteria.levers import lever_summary, run_levers

    curve = curve_from_document(document)
    curve.levers = run_levers(problem.heeling_levers, document, problem)
    return jsonable(lever_summary(curve.levers, curve))


def unasked_sides(summ, records) -> None:
    """A side of the two-sided summary (and the openings' immersion heels toward it)
    whose only states beyond the equilibrium heel were added to bracket it (a state's
    "added") is a side without heels asked: null, as docs/reference.md has it, rather
    than a maximum read off the one state put there for the equilibrium."""
    e = summ.get("equilibrium_heel_deg")
    if e is None or not any(r.get("added") for r in records):
        return
    for side, sign, key in (("positive", 1.0, "immersion_heel_positive_deg"),
                            ("negative", -1.0, "immersion_heel_negative_deg")):
        asked = [r for r in records if r.get("converged") and not r.get("added")
                 and r.get("heel_deg") is not None and sign * (r["heel_deg"] - e) > 0]
        if not asked:
            if isinstance(summ.get("sides"), dict):
                summ["sides"][side] = None
            for o in summ.get("openings") or []:
                o[key] = None


#: what a free-heel run lacks to give its margin to the maximum righting moment
MARGIN_NEEDS = ("the righting-moment curve of the same load case (an imposed-heel run, "
                "e.g. --heel 0:5:90): the margin is its maximum righting moment minus "
                "the heeling moment")


def floating_attitude(record, settings) -> dict:
    """The summary of a free-heel run (`floating_attitude`): its one state's attitude.

    heel_deg, trim_deg, pitch_deg (null when no attitude was found: a capsize, whose
    reason is `failure`), heeling_moment_Nm (0 without one), every opening's freeboard
    (m), and the margin to the maximum righting moment: a single state does not know
    the curve's maximum, so max_righting_moment_Nm and margin_Nm are null and
    margin_needs says what gives them."""
    moment = settings.get("heeling_moment_Nm")
    return {
        "heel_deg": record.get("heel_deg"),
        "trim_deg": record.get("trim_deg"),
        "pitch_deg": record.get("pitch_deg"),
        "heeling_moment_Nm": 0.0 if moment is None else float(moment),
        "converged": bool(record.get("converged")),
        "failure": record.get("failure"),
        "openings": [{"name": o.get("name"), "freeboard_m": o.get("freeboard_m")}
                     for o in record.get("openings") or []],
        "max_righting_moment_Nm": None,
        "margin_Nm": None,
        "margin_needs": MARGIN_NEEDS,
    }


_STATE_NUMBERS = ("heel_deg", "righting_moment_Nm", "gz_m", "trim_deg", "cg_height_m")


def is_number_or_null(v) -> bool:
    """None, or a finite int or float that is not a bool."""
    if v is None:
        return True
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def states_shape_problem(document, numbers=_STATE_NUMBERS) -> str | None:
    """What keeps `document` from having the shape of a results document's states (an
    object whose states are objects with these keys numbers or null and `converged` a
    bool), or None: the one test that the report's functions and a study's resume
    share, each wording its own error around it."""
    if not isinstance(document, dict):
        return f"got {type(document).__name__}, not an object"
    states = document.get("states")
    if not isinstance(states, list) or not all(isinstance(x, dict) for x in states):
        return "its states are not a list of objects"
    for i, st in enumerate(states):
        for key in numbers:
            if not is_number_or_null(st.get(key)):
                return f"states[{i}].{key} is not a number or null"
        if not isinstance(st.get("converged", False), bool):
            return f"states[{i}].converged is not true or false"
    return None


def check_document(document, field="document") -> dict:
    """`document` if it has the shape of a results document (the states and summary the
    figures and the report read), else InputError("argument", field, ...): a function
    handed something else says so instead of failing deep inside."""
    def bad(what):
        return InputError("argument", field, f"must be a results document "
                          f"(Curve.to_dict(), curve.json): {what}")  # fmt: skip

    problem = states_shape_problem(document)
    if problem is not None:
        raise bad(problem)
    for key in ("summary", "problem", "settings"):
        if not isinstance(document.get(key), dict):
            raise bad(f"its {key} is not an object")
    return document


def checked_result(document, problem=None, field="document") -> CurveResult:
    """The typed results of `document` (a CurveResult, or a results document checked
    by check_document first), carrying `problem` when given."""
    if not isinstance(document, CurveResult):
        check_document(document, field)
    return as_result(document, problem)


def weight_items(problem) -> dict:
    """{"items": [{"name", "mass_kg", "center_of_gravity_m"}]}: the body's weight items as
    run (after --item), for a body given as [[body.item]] rows; {} for one mass."""
    items = problem.body.items
    if not items:
        return {}
    return {"items": [{"name": it.name, "mass_kg": float(it.mass),
                       "center_of_gravity_m": [float(c) for c in it.center_of_gravity]}
                      for it in items]}  # fmt: skip
