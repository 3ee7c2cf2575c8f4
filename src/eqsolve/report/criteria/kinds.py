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
from eqsolve.report import levers as L
from eqsolve.report import stability
from eqsolve.report.criteria.verdicts import Verdict, compare
from eqsolve.report.stability import HEEL_TOL_DEG
from eqsolve.tables import as_number

SIDES = ("positive", "negative")
VANISHING = "vanishing"
OPENING_PREFIX = "opening:"
EQUILIBRIUM = "equilibrium"
SECOND_INTERCEPT = "second_intercept"
_END_WORDS = ("an angle in deg, \"equilibrium\", \"equilibrium+N\", \"vanishing\", "
              "\"opening:NAME\" or an array of them")


def _equilibrium_offset(text):
    """N of "equilibrium" (0) or "equilibrium+N" (N >= 0 deg), or None for other text."""
    if text == EQUILIBRIUM:
        return 0.0
    if not text.startswith(EQUILIBRIUM + "+"):
        return None
    try:
        n = float(text[len(EQUILIBRIUM) + 1:])
    except ValueError:
        return None
    return n if 0.0 <= n <= 360.0 else None


# --------------------------------------------------------------------------- readers


def angle(file, field, value) -> float:
    """An angle in [-180, 180] deg."""
    v = as_number(file, field, value)
    if not -180.0 <= v <= 180.0:
        raise InputError(file, field, f"must be an angle in [-180, 180] deg, got {v:g}")
    return v


def _end(t, key, default=None, intercept=False) -> tuple:
    """An end of an area: the tuple of its items (package doc); intercept: the item
    "second_intercept" too (an area between GZ and a heeling lever)."""
    value = t.get(key, missing=f"required key is missing ({_END_WORDS})") \
        if default is None else t.get(key, default)
    items = value if isinstance(value, list) else [value]
    if not items:
        raise t.error(key, "must not be an empty array")
    out = []
    for j, v in enumerate(items):
        where = f"{t.field(key)}[{j}]" if isinstance(value, list) else t.field(key)
        if not isinstance(v, str):
            out.append(angle(t.file, where, v))
        elif v == VANISHING or (intercept and v == SECOND_INTERCEPT):
            out.append(v)
        elif _equilibrium_offset(v) is not None:
            out.append(v)
        elif v.startswith(OPENING_PREFIX) and v[len(OPENING_PREFIX):].strip():
            out.append(OPENING_PREFIX + v[len(OPENING_PREFIX):].strip())
        else:
            extra = ", \"second_intercept\"" if intercept else ""
            raise InputError(t.file, where, f"must be an angle in deg, \"equilibrium\", "
                             f"\"equilibrium+N\" (N >= 0 deg), \"vanishing\"{extra} or "
                             f"\"opening:NAME\", got {v!r}")  # fmt: skip
    return tuple(out)


def read_area(t) -> dict:
    return {"from": _end(t, "from"), "to": _end(t, "to")}


def _angle_or_equilibrium(t, key, default=None):
    """An angle in deg, or "equilibrium" / "equilibrium+N": a float or the text."""
    v = t.get(key, missing="required key is missing (an angle in deg, \"equilibrium\" or "
              "\"equilibrium+N\")") if default is None else t.get(key, default)
    if isinstance(v, str):
        if _equilibrium_offset(v) is None:
            raise t.error(key, f"must be an angle in deg, \"equilibrium\" or "
                          f"\"equilibrium+N\" (N >= 0 deg), got {v!r}")  # fmt: skip
        return v
    return angle(t.file, t.field(key), v)


def read_gz_at_or_beyond(t) -> dict:
    return {"angle": _angle_or_equilibrium(t, "angle")}


def read_angle_of_max_gz(t) -> dict:
    return {"from": _angle_or_equilibrium(t, "from", 0.0)}


def read_gm(t) -> dict:
    return {"at": _angle_or_equilibrium(t, "at", EQUILIBRIUM)}


def read_side(t) -> dict:
    side = t.get("side", "positive")
    if side not in SIDES:
        raise t.error("side", f"must be \"positive\" or \"negative\", got {side!r}")
    return {"side": side}


def read_opening(t) -> dict:
    return {"opening": t.string("opening", max_chars=256, printable=True)}


def read_nothing(t) -> dict:
    return {}


def area_openings_none(crit):
    return []


def area_openings(crit):
    """(key, opening name) of every "opening:NAME" end of an area."""
    out = []
    for key in ("from", "to"):
        end = crit.params.get(key)
        if not isinstance(end, tuple):
            continue
        for j, item in enumerate(end):
            if isinstance(item, str) and item.startswith(OPENING_PREFIX):
                out.append((f"{key}[{j}]" if len(end) > 1 else key, item[len(OPENING_PREFIX):]))
    return out


def opening_openings(crit):
    return [("opening", crit.params["opening"])]


# --------------------------------------------------------------------------- evaluations


def resolve_angle(curve, item):
    """An angle item (a float, or "equilibrium[+N]") in deg, or None without a
    reference heel."""
    if isinstance(item, float):
        return item
    ref = curve.reference()[0]
    return None if ref is None else ref + _equilibrium_offset(item)


def _reference(curve, *items):
    """The reference heel of a value read at these angle items: the curve's reference
    when any of them is measured from it, else 0 (the heels themselves)."""
    if any(isinstance(i, str) for i in items):
        return curve.reference()[0]
    return 0.0


def _resolve_end(curve, end, key, extra=None):
    """The angle (deg) of an area end: the smallest of its items, or None (package doc).
    extra: {item: angle or None} of further words (a lever's second intercept; None:
    not reached within the heels asked)."""
    known, beyond = [], False
    for j, item in enumerate(end):
        if isinstance(item, float) or (isinstance(item, str) and
                                       _equilibrium_offset(item) is not None):
            v = resolve_angle(curve, item)
            if v is None:
                return None
            known.append(v)
        elif extra is not None and item in extra:
            if extra[item] is None:
                beyond = True
            else:
                known.append(float(extra[item]))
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
    return Verdict(value, {"from_deg": lo, "to_deg": hi},
                   reference_deg=_reference(curve, *crit.params["from"], *crit.params["to"]))


def gz_at_or_beyond(crit, curve) -> Verdict:
    ref = _reference(curve, crit.params["angle"])
    at = resolve_angle(curve, crit.params["angle"])
    if at is None or not len(curve.heels):
        return Verdict(None, reference_deg=ref)
    value, heel = stability.gz_at_or_beyond(curve.heels, curve.gz, at)
    return Verdict(value, {"from_deg": at, "heel_deg": heel}, reference_deg=ref)


def angle_of_max_gz(crit, curve) -> Verdict:
    ref = _reference(curve, crit.params["from"])
    origin = resolve_angle(curve, crit.params["from"])
    start = "reference" if isinstance(crit.params["from"], str) else origin
    _, heel, at_end = curve.max_gz(start)
    if heel is None or origin is None:
        return Verdict(None, reference_deg=ref)
    value = float(heel) - origin
    if at_end:
        # GZ still rising at the last heel asked: the true angle is at least this one
        ok = compare(value, crit.limit, crit.comparison)
        decided = (True if ok else None) if crit.comparison == ">=" else (None if ok else False)
        return Verdict(value, {"heel_deg": heel, "at_end_of_range": True}, decided, ref)
    return Verdict(value, {"heel_deg": heel}, reference_deg=ref)


def gm0(crit, curve) -> Verdict:
    return Verdict(curve.gm0(), reference_deg=0.0)


def gm(crit, curve) -> Verdict:
    heel = resolve_angle(curve, crit.params["at"])
    return Verdict(curve.slope(heel), {"heel_deg": heel}, reference_deg=heel)


def range_of_positive_stability(crit, curve) -> Verdict:
    value, reaches = curve.range_of_positive_stability(crit.params["side"])
    details = {"start_deg": curve.equilibrium()}
    if value is not None or reaches is None:
        return Verdict(value, details, reference_deg=curve.equilibrium())
    # the range reaches past the last heel: a lower bound decides some limits
    details["reaches_beyond_deg"] = reaches
    decided = True if crit.comparison == ">=" and reaches >= crit.limit else None
    if crit.comparison == "<=" and reaches > crit.limit:
        decided = False
    return Verdict(None, details, decided, curve.equilibrium())


def equilibrium_heel(crit, curve) -> Verdict:
    eq = curve.equilibrium()
    return Verdict(None if eq is None else abs(float(eq)), {"heel_deg": eq}, reference_deg=0.0)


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
    return Verdict(value, {"heel_deg": eq}, reference_deg=eq)


def reserve_buoyancy(crit, curve) -> Verdict:
    return Verdict(curve.reserve_buoyancy())


# --------------------------------------------------------------------------- heeling levers


def read_lever(t) -> dict:
    return {"lever": t.string("lever", max_chars=256, printable=True)}


def read_intercept_angle(t) -> dict:
    return {**read_lever(t), "from": _angle_or_equilibrium(t, "from", EQUILIBRIUM)}


def read_residual_area(t) -> dict:
    return {**read_lever(t), "to": _end(t, "to", SECOND_INTERCEPT, intercept=True)}


def read_area_ratio(t) -> dict:
    return {**read_lever(t),
            "roll_back_deg": t.number("roll_back_deg", ge=0.0, le=90.0),
            "gust_factor": t.number("gust_factor", 1.5, gt=0.0, le=10.0),
            "to": _end(t, "to", SECOND_INTERCEPT, intercept=True)}  # fmt: skip


def lever_names(crit):
    """(key, lever name) of a kind that names a heeling lever."""
    return [("lever", crit.params["lever"])] if "lever" in crit.params else []


def _run_lever(crit, curve):
    """The criterion's RunLever (criteria.levers), UnknownLever when the run has none
    of that name."""
    name = crit.params["lever"]
    if name not in curve.levers:
        raise curve.unknown_lever(name)
    return curve.levers[name]


def _intercept(crit, curve):
    """(run lever, first intercept deg or None, reference deg, reason or None)."""
    rl = _run_lever(crit, curve)
    ref = curve.reference()[0]
    if rl.lever is None:
        return rl, None, ref, rl.reason
    if ref is None or len(curve.heels) < 2:
        return rl, None, ref, "no reference heel (equilibrium) to measure from"
    phi1 = L.first_intercept(curve.heels, curve.gz, rl.lever, ref)
    why = None if phi1 is not None else "GZ stays below the lever over the heels asked"
    return rl, phi1, ref, why


def intercept_angle(crit, curve) -> Verdict:
    rl, phi1, ref, why = _intercept(crit, curve)
    origin = resolve_angle(curve, crit.params["from"])
    reference = _reference(curve, crit.params["from"])
    if phi1 is None or origin is None:
        return Verdict(None, {"reason": why}, reference_deg=reference)
    return Verdict(phi1 - origin, {"heel_deg": phi1}, reference_deg=reference)


def residual_area(crit, curve) -> Verdict:
    rl, phi1, ref, why = _intercept(crit, curve)
    if phi1 is None:
        return Verdict(None, {"reason": why}, reference_deg=ref)
    phi2 = L.second_intercept(curve.heels, curve.gz, rl.lever, phi1)
    end = _resolve_end(curve, crit.params["to"], "to", {SECOND_INTERCEPT: phi2})
    details = {"from_deg": phi1, "to_deg": end, "second_intercept_deg": phi2}
    if end is None:
        details["reason"] = "its end lies beyond the heels asked"
        return Verdict(None, details, reference_deg=ref)
    value = L.area_between(curve.heels, curve.gz, rl.lever, phi1, max(end, phi1))
    return Verdict(value, details, reference_deg=ref)


def area_ratio(crit, curve) -> Verdict:
    rl, phi1, ref, why = _intercept(crit, curve)
    p = crit.params
    if phi1 is None:
        return Verdict(None, {"reason": why}, reference_deg=ref)
    ends = tuple(i for i in p["to"] if i != SECOND_INTERCEPT)
    end = _resolve_end(curve, ends, "to") if ends else None
    if ends and end is None:
        return Verdict(None, {"reason": "its end lies beyond the heels asked"},
                       reference_deg=ref)  # fmt: skip
    value = L.area_ratio(curve.heels, curve.gz, rl.lever, ref, p["roll_back_deg"],
                         p["gust_factor"], end)  # fmt: skip
    details = {"steady_intercept_deg": phi1, "roll_back_to_deg": phi1 - p["roll_back_deg"],
               "to_deg": end}  # fmt: skip
    if value is None:
        lo = float(curve.heels[0]) if len(curve.heels) else None
        details["reason"] = (f"the heels asked do not cover its areas (from "
                             f"{phi1 - p['roll_back_deg']:.1f} deg; lowest heel {lo})")
    return Verdict(value, details, reference_deg=ref)


def gz_margin_at_intercept(crit, curve) -> Verdict:
    """The largest margin of GZ over the lever, max (GZ - l), from the first intercept
    to the second (docs/criteria.md); beyond the last heel asked when GZ stays above the
    lever there, a lower bound that decides a >= limit it already meets."""
    rl, phi1, ref, why = _intercept(crit, curve)
    if phi1 is None:
        return Verdict(None, {"reason": why}, reference_deg=ref)
    h, g, lever = curve.heels, curve.gz, rl.lever
    phi2 = L.second_intercept(h, g, lever, phi1)
    hi = phi2 if phi2 is not None else float(h[-1])
    x = L._fine_grid(h, phi1, hi) if hi > phi1 else np.array([phi1])
    margin = np.interp(x, h, g) - lever(x)
    j = int(np.argmax(margin))
    details = {"first_intercept_deg": phi1, "heel_deg": float(x[j]),
               "gz_at_first_intercept_m": float(lever(phi1)),
               "second_intercept_deg": phi2}  # fmt: skip
    value = float(margin[j])
    if phi2 is None and j == len(x) - 1:
        # still rising at the last heel asked: a lower bound only
        details["at_end_of_range"] = True
        decided = True if crit.comparison == ">=" and value >= crit.limit else None
        if crit.comparison == "<=" and value > crit.limit:
            decided = False
        return Verdict(value, details, decided, ref)
    return Verdict(value, details, reference_deg=ref)
