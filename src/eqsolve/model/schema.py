"""The problem file's schema: the keys of each table, their types, ranges and defaults.

One reader per section of a problem file (docs/file-format.md; this module and that
page change together), each taking the ProblemTable of its section
(eqsolve.model.values) and returning the eqsolve.model.problem object it describes:

    environment(t) -> Environment     body(t) -> Body (one mass or [[body.item]] rows)
    bag(t) -> Bag                     strap(t, bags) -> Strap
    opening(t) -> Opening             wave(t, problem) -> Problem with its wave
    heeling_levers(top) -> (LeverSpec, ...)   the [[heeling_lever]] rows (model.levers)
    printable_name(t, key)            check_bag_names, check_opening_names

The keys and reading of each hull and bag kind come from the kind registries
(eqsolve.geometry.HULL_KINDS, BAG_KINDS): a kind's reader gets the table of its
section. Reading the file and putting the sections together is eqsolve.model.loader.
"""

from __future__ import annotations

import math

import numpy as np

from eqsolve.errors import InputError
from eqsolve.geometry import BAG_KINDS, HULL_KINDS, ParameterError
from eqsolve.model import bounds as B
from eqsolve.model.levers import read_levers
from eqsolve.model.problem import Bag, Body, Environment, Hull, Opening, Strap, WeightItem, sum_items
from eqsolve.model.values import ProblemTable
from eqsolve.tables import MISSING, as_number, describe, suggest

GAS_LAWS = ("isothermal", "adiabatic")
MEMBRANES = ("svk", "tension-field")  # model.problem.Bag.membrane

TOP_KEYS = ("name", "description", "environment", "body", "bag", "strap", "opening", "wave",
            "heeling_lever")
WAVE_KEYS = ("height", "length", "heading_deg", "crest_m", "profile")
ENVIRONMENT_KEYS = ("water_density", "gravity", "atmospheric_pressure")
BODY_KEYS = ("mass", "center_of_gravity", "inertia", "hull", "item")
ITEM_KEYS = ("name", "mass", "center_of_gravity", "inertia")  # a [[body.item]] row
# The two forms of [body]'s mass: one mass, or the weight list that sums to it.
_SINGLE_MASS_KEYS = ("mass", "center_of_gravity", "inertia")
_BAG_COMMON = (
    "name", "kind", "center", "radius", "pressure", "mass", "rigid",
    "youngs_modulus", "poisson_ratio", "thickness", "mesh_size",
    "gas", "heat_capacity_ratio", "bending_stiffness", "membrane", "tension_field_width",
)  # fmt: skip
# The keys a generated bag kind's shape is made from; a kind given whole (a mesh file)
# has none of them (geometry.kinds.BagKind.generated).
_BAG_SHAPE = ("center", "radius", "mesh_size")
HULL_KEYS = {name: kind.keys for name, kind in HULL_KINDS.items()}
BAG_KEYS = {
    name: tuple(k for k in _BAG_COMMON if kind.generated or k not in _BAG_SHAPE) + kind.keys
    for name, kind in BAG_KINDS.items()
}  # fmt: skip
OPENING_KEYS = ("name", "position")
STRAP_KEYS = (
    "bag", "anchor", "attach", "youngs_modulus", "width", "thickness", "length", "mass",
)  # fmt: skip

# Relative tolerance on the symmetry and the triangle inequality of an inertia
# matrix: values typed from a CAD report carry about six significant digits.
INERTIA_RTOL = 1e-6
# Bag names become file names (meshes/heel_+030.0/<name>.ply, next to hull.ply).
_RESERVED_BAG_NAMES = ("hull", ".", "..")


# --------------------------------------------------------------------------- sections


def environment(t: ProblemTable) -> Environment:
    t.check_keys(ENVIRONMENT_KEYS)
    d = Environment()
    return Environment(
        water_density=t.number(
            "water_density", default=d.water_density, gt=0.0,
            ge=B.WATER_DENSITY[0], le=B.WATER_DENSITY[1],
        ),
        gravity=t.number("gravity", default=d.gravity, gt=0.0, ge=B.GRAVITY[0], le=B.GRAVITY[1]),
        atmospheric_pressure=t.number(
            "atmospheric_pressure", default=d.atmospheric_pressure, gt=0.0,
            ge=B.ATMOSPHERIC_PRESSURE[0], le=B.ATMOSPHERIC_PRESSURE[1],
        ),  # fmt: skip
    )


def wave(t: ProblemTable, problem) -> "Problem":
    """[wave]: height and length required; the checks are make_wave's (model.problem)."""
    t.check_keys(WAVE_KEYS)
    values = {key: t.get(key, None) for key in WAVE_KEYS}
    fields = {key: t.field(key) for key in WAVE_KEYS}
    for key in ("height", "length"):
        if values[key] is None:
            raise t.error(key, "required key is missing")
    return problem.with_wave(**values, source=t.file, fields=fields)


def body(t: ProblemTable) -> Body:
    t.check_keys(BODY_KEYS)
    if "item" in t.data:
        return _body_of_items(t)
    mass = t.number("mass", gt=0.0, le=B.MAX_MASS)
    cog = t.vector("center_of_gravity")
    inertia = _inertia(t) if "inertia" in t.data else None
    hull = _hull(t.table("hull", required=True))
    return Body(mass=mass, center_of_gravity=cog, hull=hull, inertia=inertia)


def _body_of_items(t: ProblemTable) -> Body:
    """[body] given as [[body.item]] rows: the body is their sum (model.problem.sum_items)."""
    both = [k for k in _SINGLE_MASS_KEYS if k in t.data]
    if both:
        raise t.error(
            both[0],
            "give either mass and center_of_gravity (and inertia) or [[body.item]] rows, "
            "not both: the items' sum is the body's mass, CG and inertia",
        )  # fmt: skip
    rows = t.tables("item")
    if not rows:
        raise t.error("item", "must hold at least one [[body.item]] row (name, mass, "
                      "center_of_gravity), or give mass and center_of_gravity instead")
    items, seen = [], {}
    for r in rows:
        r.check_keys(ITEM_KEYS)
        name = r.string("name")
        if name in seen:
            raise r.error("name", f"duplicate item name {name!r}: {t.field('item')}"
                          f"[{seen[name]}] has it already")  # fmt: skip
        seen[name] = len(items)
        mass = r.number("mass", ge=0.0, le=B.MAX_MASS,
                        why="0 is an empty tank or a seat without its crew")  # fmt: skip
        cog = r.vector("center_of_gravity")
        inertia = _inertia(r) if "inertia" in r.data else None
        items.append(WeightItem(name=name, mass=mass, center_of_gravity=cog, inertia=inertia))
    if not sum(it.mass for it in items) > 0.0:
        raise t.error("item", "the items' masses sum to 0 kg: the body needs a mass > 0")
    mass, cog, inertia = sum_items(items)
    hull = _hull(t.table("hull", required=True))
    return Body(mass=mass, center_of_gravity=cog, hull=hull, inertia=inertia,
                items=tuple(items))  # fmt: skip


def _inertia(t: ProblemTable):
    """The 3x3 inertia at t["inertia"]: symmetric, positive definite, physical."""
    field = t.field("inertia")
    rows = t.data["inertia"]
    if not isinstance(rows, list) or len(rows) != 3:
        raise t.error(
            "inertia", f"must be a 3x3 array (three rows of three numbers), got {describe(rows)}"
        )
    m = []
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != 3:
            raise InputError(
                t.file, f"{field}[{i}]", f"must be a row of three numbers, got {describe(row)}"
            )
        m.append([as_number(t.file, f"{field}[{i}][{j}]", v) for j, v in enumerate(row)])
    a = np.array(m)
    scale = float(np.abs(a).max())
    if scale > B.MAX_INERTIA:
        i, j = np.unravel_index(int(np.argmax(np.abs(a))), a.shape)
        raise InputError(
            t.file, f"{field}[{i}][{j}]",
            f"must be at most {B.MAX_INERTIA:g} kg m^2 in magnitude, got {a[i, j]:g}",
        )  # fmt: skip
    if scale == 0.0:
        raise InputError(t.file, field, "must be positive definite, got all zeros")
    asym = float(np.abs(a - a.T).max())
    if asym > INERTIA_RTOL * scale:
        i, j = np.unravel_index(int(np.argmax(np.abs(a - a.T))), a.shape)
        raise InputError(
            t.file, field,
            f"must be symmetric: [{i}][{j}] = {a[i, j]:g} but [{j}][{i}] = {a[j, i]:g}",
        )  # fmt: skip
    principal = np.linalg.eigvalsh(0.5 * (a + a.T))
    if principal[0] <= 1e-12 * scale:
        raise InputError(
            t.file, field,
            "must be positive definite (principal moments "
            + ", ".join(f"{p:g}" for p in principal) + " kg m^2)",
        )  # fmt: skip
    # Every real mass distribution has I1 <= I2 + I3 (I1 = int y^2 + z^2 dm etc.).
    if principal[2] > (principal[0] + principal[1]) * (1.0 + INERTIA_RTOL):
        raise InputError(
            t.file, field,
            "is not the inertia of any real body: the largest principal moment "
            f"{principal[2]:g} exceeds the sum of the other two "
            f"{principal[0]:g} + {principal[1]:g} kg m^2",
        )  # fmt: skip
    return tuple(tuple(r) for r in m)


def _hull(t: ProblemTable) -> Hull:
    kind = _kind(t, tuple(HULL_KINDS), HULL_KEYS, "hull")
    t.check_keys(HULL_KEYS[kind], others=HULL_KEYS, what=f"a {kind} hull")
    try:
        fields = HULL_KINDS[kind].read(t)
    except ParameterError as err:
        raise InputError(t.file, t.field(err.key) if err.key else t.path, str(err))
    return Hull(kind=kind, **fields)


def bag(t: ProblemTable) -> Bag:
    kind = _kind(t, tuple(BAG_KINDS), BAG_KEYS, "bag")
    t.check_keys(BAG_KEYS[kind], others=BAG_KEYS, what=f"a {kind} bag")
    name = t.string("name")
    if "/" in name or "\\" in name or any(ord(c) < 32 for c in name) or (
        name.strip().lower() in _RESERVED_BAG_NAMES
    ):
        raise t.error(
            "name",
            f"{name!r} cannot name a bag: bag names become mesh file names next to hull.ply, "
            "so no '/', '\\', control characters, '.', '..' or 'hull'",
        )
    generated = BAG_KINDS[kind].generated
    if generated:
        center = t.vector("center")
        radius = t.length("radius")
    try:
        # the kind's own keys (a cylinder's axis, length; a mesh bag's file, which gives
        # its center, radius and mesh_size too)
        shape = BAG_KINDS[kind].read(t)
    except ParameterError as err:
        raise InputError(t.file, t.field(err.key) if err.key else t.path, str(err))
    pressure = t.number(
        "pressure", gt=0.0, le=B.MAX_PRESSURE,
        why="a bag at zero or negative gauge pressure is slack",
    )  # fmt: skip
    mass = t.number("mass", ge=0.0, le=B.MAX_MASS)
    rigid = t.boolean("rigid", default=False)
    # Material: needed by a flexible bag; checked but unused when rigid, so that
    # one file serves flexible and rigid runs.
    needed = MISSING if not rigid else None
    youngs = t.number("youngs_modulus", default=needed, gt=0.0, le=B.MAX_MODULUS)
    poisson = t.number("poisson_ratio", default=needed, gt=-1.0, lt=0.5)
    thickness = t.thickness("thickness", default=needed)
    if generated:
        mesh_size = t.length("mesh_size")
        t.mesh_not_coarser(mesh_size, radius, "the radius")
        shape = dict(center=center, radius=radius, mesh_size=mesh_size, **shape)
    gas = t.string("gas", default="isothermal", choices=GAS_LAWS)
    gamma = t.number("heat_capacity_ratio", default=1.4, gt=1.0, le=B.MAX_HEAT_CAPACITY_RATIO)
    bending = t.number("bending_stiffness", default=None, ge=0.0, le=B.MAX_BENDING_STIFFNESS)
    membrane = t.string("membrane", default="svk", choices=MEMBRANES)
    width = t.number("tension_field_width", default=None, gt=0.0, le=1.0)
    return Bag(
        name=name, kind=kind, pressure=pressure, mass=mass, rigid=rigid,
        youngs_modulus=youngs, poisson_ratio=poisson, thickness=thickness,
        gas=gas, heat_capacity_ratio=gamma, bending_stiffness=bending,
        membrane=membrane, tension_field_width=width, **shape,
    )  # fmt: skip


def check_bag_names(file, bags) -> None:
    seen = {}
    for i, bag in enumerate(bags):
        # Case-insensitive: <name>.ply files must not collide on macOS or Windows.
        key = bag.name.lower()
        if key in seen:
            j = seen[key]
            same = (
                ""
                if bags[j].name == bag.name
                else f" (as {bags[j].name!r}: names that differ only in case collide as files)"
            )
            raise InputError(
                file,
                f"bag[{i}].name",
                f"duplicate bag name {bag.name!r}: bag[{j}] has it already{same}",
            )
        seen[key] = i


def strap(t: ProblemTable, bags) -> Strap:
    t.check_keys(STRAP_KEYS)
    names = [b.name for b in bags]
    bag = t.string("bag")
    if bag not in names:
        if not names:
            raise t.error("bag", f"no bag named {bag!r}: the file defines no [[bag]]")
        raise t.error(
            "bag", f"no bag named {bag!r}{suggest(bag, names)} (bags: {', '.join(names)})"
        )
    anchor = t.vector("anchor")
    attach = t.vector("attach")
    distance = math.dist(anchor, attach)
    if "length" in t.data:
        length = t.length("length")
    elif distance > 0.0:
        length = distance
    else:
        raise t.error(
            "length",
            "must be given: anchor and attach coincide, so the default rest length "
            "|anchor - attach| is 0",
        )
    return Strap(
        bag=bag,
        anchor=anchor,
        attach=attach,
        youngs_modulus=t.number("youngs_modulus", gt=0.0, le=B.MAX_MODULUS),
        width=t.length("width"),
        thickness=t.thickness("thickness"),
        length=length,
        mass=t.number("mass", default=0.0, ge=0.0, le=B.MAX_MASS),
    )


def opening(t: ProblemTable) -> Opening:
    t.check_keys(OPENING_KEYS)
    return Opening(name=printable_name(t, "name"), position=t.vector("position"))


def heeling_levers(top: ProblemTable) -> tuple:
    """The [[heeling_lever]] rows of a problem file, read as a criteria file's are
    (eqsolve.model.levers: the kinds, their keys and ranges)."""
    return read_levers(top)


def printable_name(t: ProblemTable, key) -> str:
    """A name that prints on one line of a table or a report: no control characters."""
    name = t.string(key)
    bad = next((c for c in name if ord(c) < 32 or ord(c) == 127), None)
    if bad is not None:
        raise t.error(key, f"contains the control character {bad!r}: names print on one line")
    return name


def check_opening_names(file, openings) -> None:
    seen = {}
    for i, opening in enumerate(openings):
        if opening.name in seen:
            raise InputError(
                file, f"opening[{i}].name",
                f"duplicate opening name {opening.name!r}: opening[{seen[opening.name]}] has it "
                "already",
            )  # fmt: skip
        seen[opening.name] = i


def _kind(t: ProblemTable, kinds, keys_by_kind, what) -> str:
    """The `kind` of a table, checked before its other keys (they depend on it)."""
    if "kind" not in t.data or not isinstance(t.data["kind"], str) or t.data["kind"] not in kinds:
        # A misspelt key (`knd`) is reported as such before a missing kind.
        t.check_keys(tuple(dict.fromkeys(k for ks in keys_by_kind.values() for k in ks)))
    kind = t.string("kind")
    if kind not in kinds:
        raise t.error(
            "kind",
            f"unknown {what} kind {kind!r}{suggest(kind, kinds)} (one of {', '.join(kinds)})",
        )
    return kind


