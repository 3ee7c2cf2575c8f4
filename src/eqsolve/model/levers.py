"""Heeling levers as data: the `[[heeling_lever]]` tables of a criteria or problem file.

A heeling lever l(phi) (m) is a heeling moment divided by the weight W of the run, as a
function of heel. One LeverKind row per kind in LEVER_KINDS (its keys, its reader, its
lever function):

    wind      l = P A Z / W cos^n(phi)   pressure_Pa P, area_m2 A (or "hull"), lever_arm_m
                                         Z (or "hull"), cos_power n (default 0)
    table     l linear in (heel_deg, lever_m), held at the end rows beyond them
    constant  l = lever_m

A "hull" area or arm is the hull's lateral projection above the upright waterline and
its centroid's height above that waterline (eqsolve.report.criteria.levers works them
out from the hull mesh and the solved upright state); everything else here is pure.

    read_levers(table, file) -> (LeverSpec, ...)      the [[heeling_lever]] rows of a file
    make_lever(spec, weight_N, hull=None) -> HeelingLever | None
    lever_definition(spec, weight_N, hull=None) -> dict | None   what rebuilds it
    lever_from_definition(name, kind, definition) -> HeelingLever
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from eqsolve.errors import InputError
from eqsolve.tables import Table, as_number, describe, suggest

HULL = "hull"
OR_HULL = ' or "hull"'
MAX_LEVERS = 100
MAX_TABLE_ROWS = 10_000
MAX_PRESSURE_PA = 1.0e5  # 1 bar of wind pressure: far beyond any storm
MAX_AREA_M2 = 1.0e4
MAX_ARM_M = 1.0e3
MAX_LEVER_M = 1.0e3
MAX_COS_POWER = 10.0


@dataclass(frozen=True)
class HeelingLever:
    """A named heeling lever l(heel_deg) in m."""

    name: str
    kind: str
    lever_m: Callable[[np.ndarray], np.ndarray]

    def __call__(self, heel_deg):
        return self.lever_m(np.asarray(heel_deg, float))


def wind_lever(name, pressure_Pa, area_m2, lever_arm_m, weight_N, cos_power=0.0):
    """The wind's heeling lever P A Z / W cos^n(phi) (IS Code 2.3 with n = 0; n = 2
    for the lever's fall with heel that GHS and Maxsurf offer)."""
    return cos_lever(name, pressure_Pa * area_m2 * lever_arm_m / weight_N, cos_power)


def cos_lever(name, lever_upright_m, cos_power=0.0):
    """l0 |cos(phi)|^n."""
    l0, n = float(lever_upright_m), float(cos_power)
    return HeelingLever(name, "wind", lambda h: l0 * np.abs(np.cos(np.radians(h))) ** n)


def table_lever(name, heel_deg, lever_m):
    """A user's table of (heel, lever), linear between rows, held at the end rows."""
    h = np.asarray(heel_deg, float)
    v = np.asarray(lever_m, float)
    order = np.argsort(h)
    h, v = h[order], v[order]
    return HeelingLever(name, "table", lambda x: np.interp(x, h, v))


def constant_lever(name, lever_m):
    """A lever that does not change with heel."""
    l0 = float(lever_m)
    return HeelingLever(name, "constant", lambda x: np.full(np.shape(x), l0))


@dataclass(frozen=True)
class LeverSpec:
    """One [[heeling_lever]] row as read: kind's params (numbers, or "hull")."""

    name: str
    kind: str
    params: dict = field(default_factory=dict)
    file: str = ""
    field: str = ""

    @property
    def needs_hull(self) -> bool:
        return HULL in (self.params.get("area_m2"), self.params.get("lever_arm_m"))


# --------------------------------------------------------------------------- readers


def _number(t, key, lo, hi, what, default=None, allow_hull=False):
    if key not in t.data:
        if default is not None:
            return default
        hint = f" ({what}{OR_HULL if allow_hull else ''})"
        raise t.error(key, "required key is missing" + hint)
    v = t.data[key]
    if allow_hull and v == HULL:
        return HULL
    if isinstance(v, str):
        raise t.error(key, f"must be a number{OR_HULL if allow_hull else ''}, "
                      f"got {describe(v)}")  # fmt: skip
    v = as_number(t.file, t.field(key), v)
    if not lo <= v <= hi:
        raise t.error(key, f"must be in [{lo:g}, {hi:g}] ({what}), got {v:g}")
    return v


def _positive(t, key, hi, what, allow_hull=False):
    v = _number(t, key, 0.0, hi, what, allow_hull=allow_hull)
    if v != HULL and not v > 0.0:
        raise t.error(key, f"must be > 0 ({what}), got {v:g}")
    return v


def read_wind(t) -> dict:
    return {
        "pressure_Pa": _positive(t, "pressure_Pa", MAX_PRESSURE_PA, "Pa"),
        "area_m2": _positive(t, "area_m2", MAX_AREA_M2, "m^2", allow_hull=True),
        "lever_arm_m": _positive(t, "lever_arm_m", MAX_ARM_M, "m", allow_hull=True),
        "cos_power": _number(t, "cos_power", 0.0, MAX_COS_POWER, "the exponent n of cos^n",
                             default=0.0),
    }  # fmt: skip


def _array(t, key, what):
    v = t.get(key, missing=f"required key is missing (an array of {what})")
    if not isinstance(v, list) or not v:
        raise t.error(key, f"must be a non-empty array of numbers, got {describe(v)}")
    if len(v) > MAX_TABLE_ROWS:
        raise t.error(key, f"{len(v)} rows, more than the limit of {MAX_TABLE_ROWS}")
    return [as_number(t.file, f"{t.field(key)}[{j}]", x) for j, x in enumerate(v)]


def read_table(t) -> dict:
    heel = _array(t, "heel_deg", "heels in deg")
    lever = _array(t, "lever_m", "levers in m")
    if len(heel) != len(lever):
        raise t.error("lever_m", f"has {len(lever)} values for {len(heel)} heels in heel_deg")
    for j, h in enumerate(heel):
        if not -360.0 <= h <= 360.0:
            raise InputError(t.file, f"{t.field('heel_deg')}[{j}]",
                             f"must be an angle in [-360, 360] deg, got {h:g}")
        if j and not h > heel[j - 1]:
            raise InputError(t.file, f"{t.field('heel_deg')}[{j}]",
                             f"heels must increase, got {h:g} after {heel[j - 1]:g}")
    for j, v in enumerate(lever):
        if not abs(v) <= MAX_LEVER_M:
            raise InputError(t.file, f"{t.field('lever_m')}[{j}]",
                             f"must be within +-{MAX_LEVER_M:g} m, got {v:g}")
    return {"heel_deg": tuple(heel), "lever_m": tuple(lever)}


def read_constant(t) -> dict:
    return {"lever_m": _number(t, "lever_m", -MAX_LEVER_M, MAX_LEVER_M, "m")}


@dataclass(frozen=True)
class LeverKind:
    """One kind of heeling lever.

    keys : its own keys (beside name and kind)
    read : the row's Table -> params
    make : (params, weight_N, hull) -> the lever's definition (what lever_from_definition
           rebuilds it from), hull the (area m^2, centroid height m) of the hull's lateral
           projection or None; None when it needs the hull and has none
    build: (name, definition) -> HeelingLever
    """

    name: str
    keys: tuple
    read: Callable
    make: Callable
    build: Callable


def _wind_definition(p, weight_N, hull):
    area, arm = p["area_m2"], p["lever_arm_m"]
    if HULL in (area, arm):
        if hull is None:
            return None
        area = hull[0] if area == HULL else area
        arm = hull[1] if arm == HULL else arm
    return {"pressure_Pa": p["pressure_Pa"], "area_m2": float(area),
            "lever_arm_m": float(arm), "cos_power": p["cos_power"],
            "lever_upright_m": p["pressure_Pa"] * area * arm / weight_N}  # fmt: skip


LEVER_KINDS: dict[str, LeverKind] = {
    k.name: k
    for k in (
        LeverKind("wind", ("pressure_Pa", "area_m2", "lever_arm_m", "cos_power"), read_wind,
                  _wind_definition,
                  lambda n, d: cos_lever(n, d["lever_upright_m"], d["cos_power"])),
        LeverKind("table", ("heel_deg", "lever_m"), read_table,
                  lambda p, w, hull: {"heel_deg": list(p["heel_deg"]),
                                      "lever_m": list(p["lever_m"])},
                  lambda n, d: table_lever(n, d["heel_deg"], d["lever_m"])),
        LeverKind("constant", ("lever_m",), read_constant,
                  lambda p, w, hull: {"lever_m": p["lever_m"]},
                  lambda n, d: constant_lever(n, d["lever_m"])),
    )
}  # fmt: skip


def _lever(t) -> LeverSpec:
    names = tuple(LEVER_KINDS)
    kind = t.get("kind", missing=f"required key is missing (one of {', '.join(names)})")
    if not isinstance(kind, str) or kind not in LEVER_KINDS:
        raise t.error("kind", f"unknown heeling lever kind {kind!r}{suggest(kind, names)} "
                      f"(one of {', '.join(names)})")  # fmt: skip
    row = LEVER_KINDS[kind]
    others = {k.name: k.keys for k in LEVER_KINDS.values() if k.name != kind}
    t.check_keys(("name", "kind", "description") + row.keys, others, f"kind {kind}")
    name = t.string("name", max_chars=256, printable=True)
    if "description" in t.data:
        t.string("description", nonempty=False, max_chars=10_000)
    return LeverSpec(name, kind, row.read(t), str(t.file), t.path)


def read_levers(top: Table) -> tuple:
    """The [[heeling_lever]] rows of a file's top table (unique names), () when none."""
    rows = top.data.get("heeling_lever")
    if rows is None:
        return ()
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise top.error("heeling_lever", "must be an array of tables, written "
                        "[[heeling_lever]]")  # fmt: skip
    if len(rows) > MAX_LEVERS:
        raise top.error("heeling_lever", f"{len(rows)} levers, more than the limit of "
                        f"{MAX_LEVERS}")  # fmt: skip
    out, seen = [], set()
    for t in top.tables("heeling_lever"):
        spec = _lever(t)
        if spec.name in seen:
            raise t.error("name", f"duplicate heeling lever name {spec.name!r}")
        seen.add(spec.name)
        out.append(spec)
    return tuple(out)


def lever_definition(spec: LeverSpec, weight_N, hull=None) -> Optional[dict]:
    """The numbers that define the lever in this run (LeverKind.make), or None."""
    return LEVER_KINDS[spec.kind].make(spec.params, float(weight_N), hull)


def lever_from_definition(name, kind, definition) -> HeelingLever:
    return LEVER_KINDS[kind].build(name, definition)


def make_lever(spec: LeverSpec, weight_N, hull=None) -> Optional[HeelingLever]:
    d = lever_definition(spec, weight_N, hull)
    return None if d is None else lever_from_definition(spec.name, spec.kind, d)
