"""The results document (docs/reference.md, results document): what `--json` prints and DIR/curve.json holds."""

from __future__ import annotations

import json
import math
from pathlib import PurePath

import numpy as np

from eqsolve import __version__
from eqsolve.report.stability import summary


def jsonable(obj):
    """A copy of obj made of dict/list/str/int/float/bool/None only.

    numpy scalars and arrays become Python numbers and lists, tuples become lists,
    paths strings, and every non-finite float (nan, +-inf) becomes None: the document
    must load in any strict JSON reader.
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, dict):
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
    return sorted(curve.states, key=lambda s: float(s.record["heel_deg"]))


def build_document(problem, method, curve, settings) -> dict:
    """The docs/reference.md document of one run.

    problem  : eqsolve.model.Problem as solved (after --rigid / --pressure)
    method   : "nlp" | "relax" | "drainage"
    curve    : eqsolve.results.CurveOutcome
    settings : the run's settings from the command line (rigid, pressure_override_Pa,
               method options...); the solver's own curve.settings are added to them,
               without overriding rigid and pressure_override_Pa.
    """
    merged = dict(settings or {})
    for key, value in (curve.settings or {}).items():
        if key not in ("rigid", "pressure_override_Pa") or key not in merged:
            merged[key] = value
    merged.setdefault("rigid", False)
    merged.setdefault("pressure_override_Pa", None)
    merged.setdefault("bag_model", bag_model(problem, method))

    env = problem.environment
    records = [jsonable(s.record) for s in sorted_states(curve)]
    summ = summary(
        [r["heel_deg"] for r in records],
        [r.get("gz_m") for r in records],
        [bool(r.get("converged")) for r in records],
        curve.gm0_waterplane_m,
    )
    return jsonable(
        {
            "eqsolve_version": __version__,
            "problem": {
                "name": problem.name,
                "file": None if problem.file is None else str(problem.file),
                "sha256": problem.sha256,
            },
            "method": method,
            "settings": merged,
            "environment": {
                "water_density": env.water_density,
                "gravity": env.gravity,
                "atmospheric_pressure": env.atmospheric_pressure,
            },
            "total_mass_kg": problem.total_mass,
            "weight_N": problem.weight,
            "states": records,
            "summary": summ,
        }
    )
