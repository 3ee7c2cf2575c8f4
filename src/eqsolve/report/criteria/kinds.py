"""The criterion kinds of eqsolve: each kind's reader of its [[criterion]] keys and its
evaluation on a Curve (the rows that list them are eqsolve.report.criteria.registry).

A reader takes the entry's table (eqsolve.tables.Table, the kind's own keys only: the
common keys name, kind, limit, comparison and description are read by
eqsolve.report.criteria.reading) and returns the kind's params. An evaluation takes the
Criterion and the Curve (eqsolve.report.criteria.curve) and returns a Verdict. A kind
that names openings lists them, as (key, opening name), in `openings`.
"""

from __future__ import annotations

import numpy as np

from eqsolve.errors import InputError
from eqsolve.report import stability
from eqsolve.report.criteria.verdicts import Verdict, compare
from eqsolve.report.stability import HEEL_TOL_DEG
from eqsolve.tables import as_number

SIDES = ("positive", "negative")
VANISHING = "vanishing"
OPENING_PREFIX = "opening:"
_END_WORDS = "an angle in deg, \"vanishing\", \"opening:NAME\" or an array of them"


# --------------------------------------------------------------------------- readers


def angle(file, field, value) -> float:
    """An angle in [-180, 180] deg."""
    v = as_number(file, field, value)
    if not -180.0 <= v <= 180.0:
        raise InputError(file, field, f"must be an angle in [-180, 180] deg, got {v:g}")
    return v


def _end(t, key) -> tuple:
    """An end of an area: the tuple of its items (package doc)."""
    value = t.get(key, missing=f"required key is missing ({_END_WORDS})")
    items = value if isinstance(value, list) else [value]
    if not items:
        raise t.error(key, "must not be an empty array")
    out = []
    for j, v in enumerate(items):
        where = f"{t.field(key)}[{j}]" if isinstance(value, list) else t.field(key)
        if not isinstance(v, str):
            out.append(angle(t.file, where, v))
        elif v == VANISHING:
            out.append(v)
        elif v.startswith(OPENING_PREFIX) and v[len(OPENING_PREFIX):].strip():
            out.append(OPENING_PREFIX + v[len(OPENING_PREFIX):].strip())
        else:
            raise InputError(t.file, where, f"must be an angle in deg, \"vanishing\" or "
                             f"\"opening:NAME\", got {v!r}")  # fmt: skip
    return tuple(out)


def read_area(t) -> dict:
    return {"from": _end(t, "from"), "to": _end(t, "to")}


def read_gz_at_or_beyond(t) -> dict:
    return {"angle": angle(t.file, t.field("angle"),
                           t.get("angle", missing="required key is missing (deg)"))}


def read_side(t) -> dict:
    side = t.get("side", "positive")
    if side not in SIDES:
        raise t.error("side", f"must be \"positive\" or \"negative\", got {side!r}")
    return {"side": side}


def read_opening(t) -> dict:
    return {"opening": t.string("opening", max_chars=256, printable=True)}


def read_nothing(t) -> dict:
    return {}


def area_openings(crit):
    """(key, opening name) of every "opening:NAME" end of an area."""
    out = []
    for key in ("from", "to"):
        end = crit.params[key]
        for j, item in enumerate(end):
            if isinstance(item, str) and item.startswith(OPENING_PREFIX):
                out.append((f"{key}[{j}]" if len(end) > 1 else key, item[len(OPENING_PREFIX):]))
    return out


def opening_openings(crit):
    return [("opening", crit.params["opening"])]


# --------------------------------------------------------------------------- evaluations


def _resolve_end(curve, end, key):
    """The angle (deg) of an area end: the smallest of its items, or None (package doc)."""
    known, beyond = [], False
    for j, item in enumerate(end):
        if isinstance(item, float):
            known.append(item)
        elif item == VANISHING:
            v = curve.vanishing()
            if v is not None:
                known.append(float(v))
            else:
                mx = curve.max_gz()[0]
                if mx is None or mx <= 0.0:
                    return None  # no positive stability: no vanishing angle to speak of
                beyond = True
        else:
            name = item[len(OPENING_PREFIX):]
            curve.require_opening(name, key if len(end) == 1 else f"{key}[{j}]")
            v, ok = curve.immersion_positive(name)
            if v is not None:
                known.append(float(v))
            elif ok:
                beyond = True
            else:
                return None
    if not known:
        return None
    lowest = min(known)
    if beyond and (curve.last_heel is None or lowest > curve.last_heel + HEEL_TOL_DEG):
        return None  # an item beyond the last heel might still be the smallest
    return lowest


def area(crit, curve) -> Verdict:
    lo = _resolve_end(curve, crit.params["from"], "from")
    hi = _resolve_end(curve, crit.params["to"], "to")
    value = None
    if lo is not None and hi is not None:
        value = 0.0 if hi <= lo else stability.area(curve.heels, curve.gz, lo, hi)
    return Verdict(value, {"from_deg": lo, "to_deg": hi})


def gz_at_or_beyond(crit, curve) -> Verdict:
    beyond = curve.heels >= crit.params["angle"] - HEEL_TOL_DEG
    if not beyond.any():
        return Verdict(None)
    i = int(np.flatnonzero(beyond)[np.argmax(curve.gz[beyond])])
    return Verdict(float(curve.gz[i]), {"heel_deg": float(curve.heels[i])})


def angle_of_max_gz(crit, curve) -> Verdict:
    _, heel, at_end = curve.max_gz()
    if heel is not None and at_end:
        # GZ still rising at the last heel asked: the true angle is at least this one
        ok = compare(heel, crit.limit, crit.comparison)
        decided = (True if ok else None) if crit.comparison == ">=" else (None if ok else False)
        return Verdict(heel, {"at_end_of_range": True}, decided)
    return Verdict(heel)


def gm0(crit, curve) -> Verdict:
    return Verdict(curve.gm0())


def range_of_positive_stability(crit, curve) -> Verdict:
    value, reaches = curve.range_of_positive_stability(crit.params["side"])
    details = {"start_deg": curve.equilibrium()}
    if value is not None or reaches is None:
        return Verdict(value, details)
    # the range reaches past the last heel: a lower bound decides some limits
    details["reaches_beyond_deg"] = reaches
    decided = True if crit.comparison == ">=" and reaches >= crit.limit else None
    if crit.comparison == "<=" and reaches > crit.limit:
        decided = False
    return Verdict(None, details, decided)


def equilibrium_heel(crit, curve) -> Verdict:
    eq = curve.equilibrium()
    return Verdict(None if eq is None else abs(float(eq)), {"heel_deg": eq})


def opening_freeboard(crit, curve) -> Verdict:
    name = crit.params["opening"]
    curve.require_opening(name, "opening")
    eq = curve.equilibrium()
    fb = curve.freeboards(name)
    value = None
    if eq is not None and fb is not None:
        h, f = fb
        if h[0] - HEEL_TOL_DEG <= eq <= h[-1] + HEEL_TOL_DEG:
            value = float(np.interp(eq, h, f))
    return Verdict(value, {"heel_deg": eq})


def reserve_buoyancy(crit, curve) -> Verdict:
    return Verdict(curve.reserve_buoyancy())
