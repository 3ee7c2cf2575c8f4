"""Read a problem file (docs/file-format.md) into eqsolve.model objects.

load_problem(path) -> Problem validates every field and raises only
InputError(file, field, message), FIELD being a dotted path into the file:
`name`, `environment.gravity`, `body.hull.size`, `bag[2].radius`,
`strap[0].bag`, `opening[1].position`, `body.inertia[1][2]`. Array indices count from 0 (bag[0] is
the first [[bag]] table in the file). The rules are written out in
docs/file-format.md; this module and that page change together.

Shape rules live here; rules that need geometry (a closed hull, bags clear of
the hull and of each other, a system that floats) live in eqsolve.model.checks,
which load_problem calls last. The keys and reading of each hull and bag kind
come from the kind registries (eqsolve.geometry.HULL_KINDS, BAG_KINDS): a
kind's reader gets the _Table of its section.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import re
from pathlib import Path

import numpy as np

from eqsolve import readers
from eqsolve.errors import InputError
from eqsolve.geometry import BAG_KINDS, HULL_KINDS, ParameterError
from eqsolve.model import bounds as B
from eqsolve.model.bounds import check_elements
from eqsolve.model.checks import check_physics
from eqsolve.model.problem import (
    Bag, Body, Environment, Hull, Opening, Problem, Strap, WeightItem, sum_items,
)  # fmt: skip

GAS_LAWS = ("isothermal", "adiabatic")
MEMBRANES = ("svk", "tension-field")  # model.problem.Bag.membrane

TOP_KEYS = ("name", "description", "environment", "body", "bag", "strap", "opening", "wave")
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

_MISSING = object()


def load_problem(path, *, check: bool = True, max_elements=None) -> Problem:
    """The validated problem in the TOML file at `path`.

    path         : str or Path; made absolute. Paths inside the file are relative to
                   the file's directory. It must be a regular file of at most
                   bounds.MAX_PROBLEM_BYTES (not a directory, FIFO or device).
    check        : run eqsolve.model.checks.check_physics on the result (default). The
                   command line passes False when it applies --rigid / --pressure
                   first and checks the overridden problem itself.
    max_elements : the cap on the triangles of all meshes (None: bounds.MAX_ELEMENTS;
                   the command line's --max-elements). The estimate from the sizes is
                   checked even with check=False: it meshes nothing.
    Raises InputError only.
    """
    path = readers.resolved(path, "problem file")
    raw = readers.read_regular(path, "problem file", B.MAX_PROBLEM_BYTES)
    data = readers.parse_toml(raw, path)

    return problem_from_data(data, path, sha256=hashlib.sha256(raw).hexdigest(), check=check,
                             max_elements=max_elements)


def problem_from_data(data, file, *, sha256=None, check: bool = True,
                      max_elements=None) -> Problem:
    """The validated problem of `data`, the tables of a problem file as tomllib gives them
    (also a Problem built in Python, written out as such: eqsolve.api), every error an
    InputError naming `file` (a Path) and the field; check and max_elements as
    load_problem."""
    path = Path(file)
    top = _Table(path, "", data)
    top.check_keys(TOP_KEYS)
    name = _printable_name(top, "name")
    description = top.string(
        "description", default="", nonempty=False, max_chars=B.MAX_DESCRIPTION_CHARS
    )
    env_table = top.table("environment", required=False)
    environment = _environment(env_table) if env_table is not None else Environment()
    body = _body(top.table("body", required=True))
    bags = tuple(_bag(t) for t in top.tables("bag"))
    _check_bag_names(path, bags)
    straps = tuple(_strap(t, bags) for t in top.tables("strap"))
    openings = tuple(_opening(t) for t in top.tables("opening"))
    _check_opening_names(path, openings)

    problem = Problem(
        name=name,
        body=body,
        environment=environment,
        bags=bags,
        straps=straps,
        description=description,
        file=path,
        sha256=sha256,
        openings=openings,
    )
    wave_table = top.table("wave", required=False)
    if wave_table is not None:
        problem = _wave(wave_table, problem)
    check_elements(problem, max_elements)
    if check:
        check_physics(problem, max_elements=max_elements)
    return problem


def _why(err) -> str:
    return _one_line(getattr(err, "strerror", None) or err)


def _one_line(text) -> str:
    """An error text on one line, at most 500 characters."""
    out = " ".join(str(text).split()) or "unknown error"
    return out if len(out) <= 500 else out[:497] + "..."


# --------------------------------------------------------------------------- sections


def _environment(t: "_Table") -> Environment:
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


def _wave(t: "_Table", problem: Problem) -> Problem:
    """[wave]: height and length required; the checks are make_wave's (model.problem)."""
    t.check_keys(WAVE_KEYS)
    values = {key: t._get(key, None) for key in WAVE_KEYS}
    fields = {key: t.field(key) for key in WAVE_KEYS}
    for key in ("height", "length"):
        if values[key] is None:
            raise t.error(key, "required key is missing")
    return problem.with_wave(**values, source=t.file, fields=fields)


def _body(t: "_Table") -> Body:
    t.check_keys(BODY_KEYS)
    if "item" in t.data:
        return _body_of_items(t)
    mass = t.number("mass", gt=0.0, le=B.MAX_MASS)
    cog = t.vector("center_of_gravity")
    inertia = _inertia(t) if "inertia" in t.data else None
    hull = _hull(t.table("hull", required=True))
    return Body(mass=mass, center_of_gravity=cog, hull=hull, inertia=inertia)


def _body_of_items(t: "_Table") -> Body:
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


def _inertia(t: "_Table"):
    field = t.field("inertia")
    rows = t.data["inertia"]
    if not isinstance(rows, list) or len(rows) != 3:
        raise t.error(
            "inertia", f"must be a 3x3 array (three rows of three numbers), got {_describe(rows)}"
        )
    m = []
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != 3:
            raise InputError(
                t.file, f"{field}[{i}]", f"must be a row of three numbers, got {_describe(row)}"
            )
        m.append([_as_number(t.file, f"{field}[{i}][{j}]", v) for j, v in enumerate(row)])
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


def _hull(t: "_Table") -> Hull:
    kind = _kind(t, tuple(HULL_KINDS), HULL_KEYS, "hull")
    t.check_keys(HULL_KEYS[kind], others=HULL_KEYS, what=f"a {kind} hull")
    try:
        fields = HULL_KINDS[kind].read(t)
    except ParameterError as err:
        raise InputError(t.file, t.field(err.key) if err.key else t.path, str(err))
    return Hull(kind=kind, **fields)


def _like(file, field, value, default):
    """`value` checked against the type (and, for a tuple, the length) of `default`."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise InputError(file, field, f"must be true or false, got {_describe(value)}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(file, field, f"must be an integer, got {_describe(value)}")
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise InputError(file, field, f"must be a string, got {_describe(value)}")
        return value
    if isinstance(default, (tuple, list)):
        if not isinstance(value, list) or len(value) != len(default):
            raise InputError(
                file, field, f"must be an array of {len(default)} values, got {_describe(value)}"
            )
        return tuple(
            _like(file, f"{field}[{i}]", v, d) for i, (v, d) in enumerate(zip(value, default))
        )
    # Parameters read this way are lengths (m) or angles (degrees): the coordinate bound.
    out = _as_number(file, field, value)
    if not abs(out) <= B.MAX_COORDINATE:
        raise InputError(
            file, field, f"must be at most {B.MAX_COORDINATE:g} in magnitude, got {out:g}"
        )
    return out


def _bag(t: "_Table") -> Bag:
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
    needed = _MISSING if not rigid else None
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


def _check_bag_names(file, bags) -> None:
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


def _strap(t: "_Table", bags) -> Strap:
    t.check_keys(STRAP_KEYS)
    names = [b.name for b in bags]
    bag = t.string("bag")
    if bag not in names:
        if not names:
            raise t.error("bag", f"no bag named {bag!r}: the file defines no [[bag]]")
        raise t.error(
            "bag", f"no bag named {bag!r}{_suggest(bag, names)} (bags: {', '.join(names)})"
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


def _opening(t: "_Table") -> Opening:
    t.check_keys(OPENING_KEYS)
    return Opening(name=_printable_name(t, "name"), position=t.vector("position"))


def _printable_name(t: "_Table", key) -> str:
    """A name that prints on one line of a table or a report: no control characters."""
    name = t.string(key)
    bad = next((c for c in name if ord(c) < 32 or ord(c) == 127), None)
    if bad is not None:
        raise t.error(key, f"contains the control character {bad!r}: names print on one line")
    return name


def _check_opening_names(file, openings) -> None:
    seen = {}
    for i, opening in enumerate(openings):
        if opening.name in seen:
            raise InputError(
                file, f"opening[{i}].name",
                f"duplicate opening name {opening.name!r}: opening[{seen[opening.name]}] has it "
                "already",
            )  # fmt: skip
        seen[opening.name] = i


def _kind(t: "_Table", kinds, keys_by_kind, what) -> str:
    """The `kind` of a table, checked before its other keys (they depend on it)."""
    if "kind" not in t.data or not isinstance(t.data["kind"], str) or t.data["kind"] not in kinds:
        # A misspelt key (`knd`) is reported as such before a missing kind.
        t.check_keys(tuple(dict.fromkeys(k for ks in keys_by_kind.values() for k in ks)))
    kind = t.string("kind")
    if kind not in kinds:
        raise t.error(
            "kind",
            f"unknown {what} kind {kind!r}{_suggest(kind, kinds)} (one of {', '.join(kinds)})",
        )
    return kind


# --------------------------------------------------------------------------- reading values


class _Table:
    """One TOML table being read: its dotted path in the file and its raw data."""

    def __init__(self, file: Path, path: str, data):
        self.file = file
        self.path = path
        self.data = data

    def field(self, key: str) -> str:
        # A key that is not a bare TOML key (spaces, dots, control characters) is shown
        # quoted, as TOML writes it, so the field stays unambiguous and on one line.
        if not _BARE_KEY.fullmatch(key):
            key = json.dumps(key)
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, message: str) -> InputError:
        return InputError(self.file, self.field(key), message)

    def check_keys(self, allowed, others=None, what=None) -> None:
        """Every key of the table is in `allowed`; else an error naming the first stray key.

        others : {kind: keys} so that a key valid only for another kind says so.
        """
        for key in self.data:
            if key in allowed:
                continue
            owners = [k for k, keys in (others or {}).items() if key in keys]
            if owners:
                raise self.error(
                    key,
                    f"not a key of {what} (it belongs to kind"
                    f"{'s' if len(owners) > 1 else ''} {', '.join(owners)})",
                )
            raise self.error(key, f"unknown key {key!r}{_suggest(key, allowed)}")

    def mesh_not_coarser(self, mesh_size, limit, what) -> None:
        """`mesh_size` (the table's mesh_size key, m) resolves a shape dimension `limit`."""
        if mesh_size > limit:
            raise self.error(
                "mesh_size",
                f"{mesh_size:g} m is coarser than {what} ({limit:g} m): "
                "the mesh would not resolve the shape",
            )

    def like(self, key, default):
        """The value of `key` checked against the type (and tuple length) of `default`."""
        return _like(self.file, self.field(key), self.data[key], default)

    def _get(self, key, default):
        if key in self.data:
            return self.data[key]
        if default is _MISSING:
            raise self.error(key, "required key is missing")
        return default

    def number(self, key, default=_MISSING, gt=None, ge=None, lt=None, le=None, why=None):
        """A finite number; gt, ge, lt, le its bounds (the first broken one is reported).

        `why` explains the lower bounds; an upper bound `le` is a documented physical
        bound (docs/robustness.md).
        """
        value = self._get(key, default)
        if key not in self.data:
            return value
        value = _check_range(self.file, self.field(key), value, gt, ge, lt, le, why)
        return value

    def length(self, key, default=_MISSING):
        """A length in [MIN_LENGTH, MAX_LENGTH] m: a size, radius, length or mesh size."""
        return self.number(key, default, gt=0.0, ge=B.MIN_LENGTH, le=B.MAX_LENGTH)

    def thickness(self, key, default=_MISSING):
        """A skin or strap thickness in [MIN_THICKNESS, MAX_THICKNESS] m."""
        return self.number(key, default, gt=0.0, ge=B.MIN_THICKNESS, le=B.MAX_THICKNESS)

    def vector(self, key, n=3, gt=None, length=False):
        """n numbers; each a coordinate (|x| <= MAX_COORDINATE), or with length=True
        a length in [MIN_LENGTH, MAX_LENGTH] (a box's size); gt: a lower bound."""
        value = self._get(key, _MISSING)
        if not isinstance(value, list) or len(value) != n:
            raise self.error(key, f"must be an array of {n} numbers, got {_describe(value)}")
        out = []
        for i, v in enumerate(value):
            field = f"{self.field(key)}[{i}]"
            if length:
                out.append(_check_range(self.file, field, v, gt, B.MIN_LENGTH, None, B.MAX_LENGTH))
            else:
                x = _check_range(self.file, field, v, gt)
                if not abs(x) <= B.MAX_COORDINATE:
                    raise InputError(
                        self.file, field,
                        f"must be at most {B.MAX_COORDINATE:g} m in magnitude (the bound on "
                        f"every coordinate), got {x:g}",
                    )  # fmt: skip
                out.append(x)
        return tuple(out)

    def check_extent(self, key, points, what) -> None:
        """Every coordinate of `points` (array-like, m) within MAX_COORDINATE, else an
        error naming `key` (for shapes whose points are not keys of the file)."""
        worst = float(np.abs(np.asarray(points, float)).max(initial=0.0))
        if not worst <= B.MAX_COORDINATE:
            raise self.error(
                key, f"{what} reaches a coordinate of {worst:g} m, more than the limit of "
                f"{B.MAX_COORDINATE:g} m",
            )  # fmt: skip

    def unit_vector(self, key):
        v = self.vector(key)
        norm = math.sqrt(sum(c * c for c in v))
        if not norm > 0.0:
            raise self.error(key, "must be a nonzero direction, got [0, 0, 0]")
        return tuple(c / norm for c in v)

    def string(self, key, default=_MISSING, nonempty=True, choices=None, max_chars=None):
        """A string of at most max_chars (None: MAX_NAME_CHARS) characters."""
        value = self._get(key, default)
        if key not in self.data:
            return value
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {_describe(value)}")
        limit = B.MAX_NAME_CHARS if max_chars is None else max_chars
        if len(value) > limit:
            raise self.error(
                key, f"is {len(value)} characters long, more than the limit of {limit}"
            )
        if nonempty and not value.strip():
            raise self.error(key, "must not be empty")
        if choices is not None and value not in choices:
            raise self.error(
                key, f"must be one of {', '.join(choices)}, got {value!r}{_suggest(value, choices)}"
            )
        return value

    def boolean(self, key, default=_MISSING):
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {_describe(value)}")
        return value

    def table(self, key, required):
        if key not in self.data:
            if required:
                raise self.error(key, f"required table [{self.field(key)}] is missing")
            return None
        value = self.data[key]
        if not isinstance(value, dict):
            raise self.error(key, f"must be a table [{self.field(key)}], got {_describe(value)}")
        return _Table(self.file, self.field(key), value)

    def tables(self, key):
        value = self.data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(
                key, f"must be an array of tables, written [[{key}]], got {_describe(value)}"
            )
        return [_Table(self.file, f"{self.field(key)}[{i}]", v) for i, v in enumerate(value)]


def _check_range(file, field, value, gt=None, ge=None, lt=None, le=None, why=None):
    """`value` as a finite float within the bounds given, else InputError naming field."""
    value = _as_number(file, field, value)
    bad = (
        (gt is not None and not value > gt and f"> {gt:g}")
        or (ge is not None and not value >= ge and f">= {ge:g}")
        or (lt is not None and not value < lt and f"< {lt:g}")
    )
    if bad:
        if gt is not None and lt is not None:
            bad = f"in ({gt:g}, {lt:g})"
        tail = f": {why}" if why else ""
        raise InputError(file, field, f"must be {bad}, got {value:g}{tail}")
    if le is not None and not value <= le:
        raise InputError(file, field, f"must be <= {le:g} (the documented bound), got {value:g}")
    return value


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _as_number(file, field, value) -> float:
    # bool is an int in Python; `true` for a length is a mistake, not 1.0.
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(file, field, f"must be a number, got {_describe(value)}")
    try:
        out = float(value)
    except OverflowError:
        raise InputError(file, field, f"integer {value} is too large")
    if not math.isfinite(out):
        raise InputError(file, field, f"must be a finite number, got {value}")
    return out


def _describe(value) -> str:
    """A TOML user's name for a value's type, with the value when short."""
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, int):
        return f"integer {value}"
    if isinstance(value, float):
        return f"float {value}"
    if isinstance(value, str):
        return f"string {value!r}" if len(value) <= 60 else f"a string of {len(value)} characters"
    if isinstance(value, list):
        return f"an array of {len(value)} value{'s' if len(value) != 1 else ''}"
    if isinstance(value, dict):
        return "a table"
    return f"{type(value).__name__} {value}"  # TOML dates and times


def _suggest(word, choices) -> str:
    close = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


# The study-file reader validates its values with the same rules and words.
as_number = _as_number
describe = _describe
suggest = _suggest
