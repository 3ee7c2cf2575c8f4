"""Immutable model objects: what a problem file describes, after validation.

All lengths in m, masses in kg, pressures in Pa (gauge for bags), moduli in Pa,
points in the body frame (origin at the nose, x aft, y starboard, z up).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from eqsolve.errors import InputError
from eqsolve.physics.wave import BREAKING_STEEPNESS, PROFILES, Wave

# Where the load-case overrides come from when they are bad: the command line's
# options (the Python API reports its arguments under the same names).
COMMAND_LINE = "command line"

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Environment:
    water_density: float = 1025.0  # kg/m^3
    gravity: float = 9.80665  # m/s^2
    atmospheric_pressure: float = 101325.0  # Pa


@dataclass(frozen=True)
class Hull:
    """The rigid closed surface of the body.

    kind: a key of eqsolve.geometry.HULL_KINDS ("box" | "cylinder" | "sphere" | "mesh" |
    "fuselage"); each kind uses its own fields:
    box: center, size; cylinder: center, axis, radius, length; sphere: center, radius;
    mesh: file (absolute Path), scale, contact_resolution (m or None: the default
    rule of geometry/hulls/mesh_file.py); fuselage: fuselage (FuselageParams),
    chordal_tolerance (m or None: the mesh's facets depart from the surface by at most
    this much, as a CAD system's STL export bounds its chord height).
    """

    kind: str
    mesh_size: Optional[float] = None
    center: Optional[Vec3] = None
    size: Optional[Vec3] = None
    axis: Optional[Vec3] = None
    radius: Optional[float] = None
    length: Optional[float] = None
    file: Optional[Path] = None
    scale: float = 1.0
    contact_resolution: Optional[float] = None
    fuselage: Optional[object] = None  # eqsolve.geometry.FuselageParams
    chordal_tolerance: Optional[float] = None


@dataclass(frozen=True)
class WeightItem:
    """One row of the aircraft's weight list ([[body.item]]): a mass at its own CG."""

    name: str
    mass: float  # kg, >= 0 (an empty tank, no crew)
    center_of_gravity: Vec3  # body frame, m
    inertia: Optional[tuple[Vec3, Vec3, Vec3]] = None  # kg m^2 about the item's own CG


@dataclass(frozen=True)
class Body:
    """The rigid body. With weight items, mass, center_of_gravity and inertia are their
    sum (sum_items): every method reads only these three, whichever form the file uses."""

    mass: float
    center_of_gravity: Vec3
    hull: Hull
    inertia: Optional[tuple[Vec3, Vec3, Vec3]] = None  # kg m^2 about the body CG
    items: tuple[WeightItem, ...] = ()  # the weight list these sum, or () for one mass

    @classmethod
    def from_items(cls, items, hull) -> "Body":
        """The body that is the sum of weight items (a weight list built in Python)."""
        items = tuple(items)
        mass, cg, inertia = sum_items(items)
        return cls(mass=mass, center_of_gravity=cg, hull=hull, inertia=inertia, items=items)

    @property
    def is_item_sum(self) -> bool:
        """The body is its items' sum (not changed since, e.g. by failed bags' masses)."""
        if not self.items:
            return False
        mass, cg, inertia = sum_items(self.items)
        return (mass, cg, inertia) == (self.mass, tuple(self.center_of_gravity), self.inertia)


def sum_items(items) -> tuple:
    """(mass, CG, inertia about that CG) of weight items: the parallel-axis theorem.

    mass    : the sum of the items' masses, kg
    CG      : the mass-weighted mean of their CGs, body frame, m (needs mass > 0)
    inertia : sum of I_i + m_i (|d_i|^2 E - d_i d_i^T), d_i = c_i - CG, an item without
              inertia counted as a point mass; None when no item gives an inertia, as a
              body of one mass without inertia has none (relax then spreads the mass over
              the hull skin: docs/file-format.md)
    """
    masses = np.array([float(it.mass) for it in items])
    points = np.array([it.center_of_gravity for it in items], float).reshape(-1, 3)
    mass = float(masses.sum())
    if not mass > 0.0:
        raise ValueError(f"the weight items' masses sum to {mass:g} kg: the body needs a "
                         "mass > 0")  # fmt: skip
    # math.fsum per coordinate: the CG of items that repeat one mass and point is that
    # point to the last bit, and a lone item's CG is its own
    cg = tuple(math.fsum(m * c for m, c in zip(masses, points[:, k])) / mass for k in range(3))
    if not any(it.inertia is not None for it in items):
        return mass, cg, None
    total = np.zeros((3, 3))
    for m, c, it in zip(masses, points, items):
        d = c - np.array(cg)
        total += m * (float(d @ d) * np.eye(3) - np.outer(d, d))
        if it.inertia is not None:
            total += np.array(it.inertia, float)
    total = 0.5 * (total + total.T)
    return mass, cg, tuple(tuple(float(v) for v in row) for row in total)


@dataclass(frozen=True)
class Bag:
    name: str
    kind: str  # a key of eqsolve.geometry.BAG_KINDS: "cylinder" | "sphere" | "mesh"
    # A mesh bag's center, radius and mesh_size come from its file (geometry/bags/
    # mesh_file.py: volume centroid, 2 V / A, mean edge length), not from keys.
    center: Vec3
    radius: float
    pressure: float  # Pa gauge at the design (stress-free) shape
    mass: float
    mesh_size: float
    axis: Optional[Vec3] = None  # cylinder only (unit vector)
    length: Optional[float] = None  # cylinder only, overall, flat ends
    file: Optional[Path] = None  # mesh only: the design surface's file, absolute
    scale: float = 1.0  # mesh only: the factor from the file's units to metres
    rigid: bool = False
    youngs_modulus: Optional[float] = None
    poisson_ratio: Optional[float] = None
    thickness: Optional[float] = None
    gas: str = "isothermal"  # "isothermal" | "adiabatic"
    heat_capacity_ratio: float = 1.4  # adiabatic only
    # Plate bending stiffness D, N m: None -> the shell value E t^3 / (12 (1 - nu^2))
    # (the paper models the bags as shells); 0 -> membrane only.
    bending_stiffness: Optional[float] = None
    # "svk" | "tension-field" (energy.tension_field: no compressive stress, wrinkling)
    membrane: str = "svk"
    # The tension-field energy's smoothing width, in strain; None -> 1 % of the design
    # hoop strain p R / (E t), which keeps its stress errors below 1 % (docs/tension-field.md).
    tension_field_width: Optional[float] = None

    @property
    def membrane_width(self) -> float:
        if self.tension_field_width is not None:
            return float(self.tension_field_width)
        return 0.01 * self.pressure * self.radius / (self.youngs_modulus * self.thickness)

    @property
    def plate_bending_stiffness(self) -> float:
        if self.bending_stiffness is not None:
            return float(self.bending_stiffness)
        E, nu, t = self.youngs_modulus, self.poisson_ratio, self.thickness
        return E * t**3 / (12.0 * (1.0 - nu * nu))


@dataclass(frozen=True)
class Strap:
    bag: str
    anchor: Vec3
    attach: Vec3
    youngs_modulus: float
    width: float
    thickness: float
    length: float  # rest length (defaults to |anchor - attach| when loading)
    mass: float = 0.0


@dataclass(frozen=True)
class Opening:
    """A point of the body that must stay above the water: an exit's sill, a door, an intake."""

    name: str
    position: Vec3  # body frame, m


@dataclass(frozen=True)
class FailedBag:
    """A bag that has lost its gas (a load case, not part of the file).

    It gives no buoyancy, stiffness or contact; its mass and its straps' masses ride on the
    rigid body as one point mass at the bag's `center`, already added to `Problem.body`.
    """

    bag: Bag
    straps: tuple[Strap, ...]
    #: the problem file's number of each of `straps` (Problem.strap_numbers)
    strap_numbers: tuple[int, ...] = ()

    @property
    def name(self) -> str:
        return self.bag.name

    @property
    def point_mass(self) -> float:
        return self.bag.mass + sum(s.mass for s in self.straps)


@dataclass(frozen=True)
class Problem:
    name: str
    body: Body
    environment: Environment = field(default_factory=Environment)
    bags: tuple[Bag, ...] = ()
    straps: tuple[Strap, ...] = ()
    description: str = ""
    file: Optional[Path] = None  # the problem file, absolute
    sha256: Optional[str] = None  # of the problem file's bytes
    openings: tuple[Opening, ...] = ()
    failed: tuple[FailedBag, ...] = ()  # in file order; their masses are in body.mass
    wave: Optional[Wave] = None  # None: calm water
    #: the number of each of `straps` in the problem file (its place in the [[strap]]
    #: list, from 0), so that a strap keeps its number when a failed bag's straps are
    #: left out; empty: 0, 1, 2, ... (none left out)
    strap_numbers: tuple[int, ...] = ()
    heeling_levers: tuple = ()  # eqsolve.model.levers.LeverSpec, the [[heeling_lever]] rows

    @property
    def total_mass(self) -> float:
        return self.body.mass + sum(b.mass for b in self.bags) + sum(s.mass for s in self.straps)

    @property
    def weight(self) -> float:
        return self.total_mass * self.environment.gravity

    def with_pressure(self, pressure, *, source=COMMAND_LINE, field="--pressure") -> "Problem":
        """Design gauge pressures overridden (the `--pressure` option).

        pressure : a number, Pa, for every bag; or a mapping {bag name: Pa} for those bags
                   (the others keep the file's pressure).
        Every value must be a finite number > 0, every name a bag of this problem (a
        failed bag is not: it holds no gas). Else InputError(source, field, message).
        """
        if isinstance(pressure, Mapping):
            wanted = {}
            for name, value in pressure.items():
                self._check_bag_name(name, source, field)
                wanted[name] = _gauge_pressure(value, source, field, f"bag {name!r}: ")
        else:
            value = _gauge_pressure(pressure, source, field, "")
            wanted = {b.name: value for b in self.bags}
        bags = tuple(
            dataclasses.replace(b, pressure=wanted[b.name]) if b.name in wanted else b
            for b in self.bags
        )
        return dataclasses.replace(self, bags=bags)

    def with_items(self, masses, *, source=COMMAND_LINE, field="--item") -> "Problem":
        """Weight items' masses set for a run (the `--item` option: a fuel state, no crew).

        masses : {item name: kg}; the items not named keep the file's masses. Each name
                 must be an item of the body, each mass a finite number >= 0 (an empty
                 tank), and the items together must keep a mass > 0. The body's mass, CG
                 and inertia become the new items' sum. Else InputError(source, field, ...).
        """
        masses = dict(masses or {})
        if not masses:
            return self
        items = self.body.items
        known = [it.name for it in items]
        for name, value in masses.items():
            if name not in known:
                listed = (", ".join(known) if known else
                          "none: the body is one mass and center_of_gravity, not "
                          "[[body.item]] rows")  # fmt: skip
                raise InputError(source, field, f"no weight item named {name!r} "
                                 f"(items: {listed})")  # fmt: skip
            ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
            v = float(value) if ok else math.nan
            if not (math.isfinite(v) and 0.0 <= v <= MAX_ITEM_MASS):
                raise InputError(source, field, f"item {name!r}: the mass must be a finite "
                                 f"number in [0, {MAX_ITEM_MASS:g}] kg, got {value!r}")
        new = tuple(dataclasses.replace(it, mass=float(masses[it.name]))
                    if it.name in masses else it for it in items)  # fmt: skip
        if not sum(it.mass for it in new) > 0.0:
            raise InputError(source, field, "the weight items' masses would sum to 0 kg: "
                             "the body needs a mass > 0")  # fmt: skip
        mass, cg, inertia = sum_items(new)
        # bags failed before keep their masses on the body, as with_failed put them
        moment = [mass * c for c in cg]
        for fb in self.failed:
            mass += fb.point_mass
            moment = [m + fb.point_mass * c for m, c in zip(moment, fb.bag.center)]
        cg = tuple(m / mass for m in moment) if self.failed else cg
        body = dataclasses.replace(self.body, mass=mass, center_of_gravity=cg,
                                   inertia=inertia, items=new)  # fmt: skip
        return dataclasses.replace(self, body=body)

    def with_failed(self, names, *, source=COMMAND_LINE, field="--failed") -> "Problem":
        """Those bags failed: removed with their straps, their masses moved into the body.

        The body's mass grows by each bag's and its straps' masses and its CG moves to the
        combined centre of mass, the bag's mass taken at the bag's `center`; the total mass
        and the weight do not change. `names` (an iterable of bag names, repeats ignored)
        must be bags of this problem that have not failed yet: else
        InputError(source, field, message). Whether the rest still floats is a physical
        check (eqsolve.model.checks.check_physics).
        """
        names = list(names)
        for n in names:
            self._check_bag_name(n, source, field)
        if not names:
            return self
        chosen = set(names)
        failed = list(self.failed)
        mass = self.body.mass
        moment = [mass * c for c in self.body.center_of_gravity]
        numbers = self.strap_number_list()
        for b in self.bags:
            if b.name in chosen:
                fb = FailedBag(b, self.straps_of(b.name),
                               tuple(n for n, s in zip(numbers, self.straps) if s.bag == b.name))
                failed.append(fb)
                mass += fb.point_mass
                moment = [m + fb.point_mass * c for m, c in zip(moment, b.center)]
        cg = tuple(m / mass for m in moment)
        body = dataclasses.replace(self.body, mass=mass, center_of_gravity=cg)
        order = {b.name: i for i, b in enumerate(self.bags)}
        failed.sort(key=lambda f: order.get(f.name, -1))
        return dataclasses.replace(
            self, body=body,
            bags=tuple(b for b in self.bags if b.name not in chosen),
            straps=tuple(s for s in self.straps if s.bag not in chosen),
            strap_numbers=tuple(n for n, s in zip(numbers, self.straps) if s.bag not in chosen),
            failed=tuple(failed),
        )  # fmt: skip

    def _check_bag_name(self, name, source, field) -> None:
        known = [b.name for b in self.bags]
        if name in known:
            return
        if any(f.name == name for f in self.failed):
            raise InputError(source, field, f"bag {name!r} has failed: it holds no gas")
        listed = ", ".join(known) if known else "none"
        raise InputError(source, field, f"no bag named {name!r} (bags: {listed})")

    def with_wave(self, height=None, length=None, heading_deg=None, crest_m=None,
                  profile=None, *, source=COMMAND_LINE, fields=None) -> "Problem":
        """This problem in a regular wave (the `--wave` options, the API's `wave=`).

        Each argument not None overrides the problem's wave (its file's [wave]); a
        wave needs a height and a length from one or the other. heading_deg defaults
        to 0 (head sea, travelling aft along +x), crest_m to 0, profile to "sine".
        fields: the name of each argument where an error is reported (default the
        command line's options). Bad values: InputError(source, field, message)
        (make_wave)."""
        names = {"height": "--wave", "length": "--wave", "heading_deg": "--wave-heading",
                 "crest_m": "--wave-crest", "profile": "profile"}
        names.update(fields or {})
        old = self.wave
        given = {"height": height, "length": length, "heading_deg": heading_deg,
                 "crest_m": crest_m, "profile": profile}
        values = {}
        for key, value in given.items():
            if value is None and old is not None:
                value = getattr(old, key)
            values[key] = value
        if values["height"] is None or values["length"] is None:
            raise InputError(source, names["height"],
                             "a wave needs its height and its length (HEIGHT,LENGTH)")
        wave = make_wave(source, names, **values)
        return dataclasses.replace(self, wave=wave)

    def with_rigid_bags(self) -> "Problem":
        """Every bag rigid at its design shape (the `--rigid` switch)."""
        bags = tuple(dataclasses.replace(b, rigid=True) for b in self.bags)
        return dataclasses.replace(self, bags=bags)

    def straps_of(self, bag_name: str) -> tuple[Strap, ...]:
        return tuple(s for s in self.straps if s.bag == bag_name)

    def strap_number_list(self) -> list[int]:
        """The problem file's number of each of `straps` (strap_numbers)."""
        return list(self.strap_numbers) if self.strap_numbers else list(range(len(self.straps)))

    def numbered_straps(self) -> list:
        """[(number, Strap, failed)] of every strap of the file, the intact bags' and the
        failed bags', by number."""
        out = [(n, s, False) for n, s in zip(self.strap_number_list(), self.straps)]
        for fb in self.failed:
            numbers = fb.strap_numbers or [None] * len(fb.straps)
            out += [(n, s, True) for n, s in zip(numbers, fb.straps)]
        # a failed bag made without numbers (in Python) takes the numbers after the rest
        top = max((n for n, _, _ in out if n is not None), default=-1)
        for k, (n, s, f) in enumerate(out):
            if n is None:
                top += 1
                out[k] = (top, s, f)
        return sorted(out, key=lambda t: t[0])


def _gauge_pressure(value, source, field, what) -> float:
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    v = float(value) if ok else math.nan
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(
            source, field,
            f"{what}the design gauge pressure must be a finite number > 0 Pa, got {value!r}",
        )  # fmt: skip
    if v > MAX_GAUGE_PRESSURE:
        raise InputError(
            source, field,
            f"{what}the design gauge pressure must be <= {MAX_GAUGE_PRESSURE:g} Pa (the "
            f"documented bound), got {value!r}",
        )  # fmt: skip
    return v


# The bound of a bag's design pressure in the file (eqsolve.model.bounds.MAX_PRESSURE,
# docs/robustness.md), for the overrides too; bounds.py imports it from here.
MAX_GAUGE_PRESSURE = 1.0e9  # Pa
# The bound of a weight item's mass, in the file and in --item (bounds.MAX_MASS).
MAX_ITEM_MASS = 1.0e9  # kg


def make_wave(source, fields, height, length, heading_deg=None, crest_m=None,
              profile=None) -> Wave:
    """The Wave of these values, checked: height > 0, length > 0, height / length <=
    1/7 (the steepest regular wave; beyond it the wave breaks), every number finite,
    profile one of PROFILES; else InputError(source, fields[key], message)."""
    heading_deg = 0.0 if heading_deg is None else heading_deg
    crest_m = 0.0 if crest_m is None else crest_m
    profile = "sine" if profile is None else profile

    def number(key, value):
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise InputError(source, fields[key], f"{key} must be a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise InputError(source, fields[key], f"{key} must be finite, got {value!r}")
        return value

    H, L = number("height", height), number("length", length)
    if not H > 0:
        raise InputError(source, fields["height"], f"wave height must be > 0 m, got {H:g}")
    if not L > 0:
        raise InputError(source, fields["length"], f"wave length must be > 0 m, got {L:g}")
    if H / L > BREAKING_STEEPNESS:
        raise InputError(
            source, fields["height"],
            f"wave steepness height/length = {H / L:.4g} is beyond breaking (1/7 = "
            f"{BREAKING_STEEPNESS:.4g}): no regular wave is that steep")
    beta, crest = number("heading_deg", heading_deg), number("crest_m", crest_m)
    if not isinstance(profile, str) or profile not in PROFILES:
        raise InputError(source, fields["profile"],
                         f"profile must be one of {', '.join(PROFILES)}, got {profile!r}")
    return Wave(H, L, beta, crest, profile)
