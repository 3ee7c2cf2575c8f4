"""The documented bounds of a problem: ranges of the numbers, size caps, element caps.

Every number of a problem file is checked against a range before anything is built
from it, and the work the problem asks for (the triangles of every mesh, the cells of
the fuselage's marching grid) is estimated from its sizes before any meshing, so that
a typo cannot exhaust memory or time. docs/robustness.md lists each bound and why it
is where it is; this module and that page change together.

The ranges are wide (several orders of magnitude beyond any flotation problem) but
finite: inside them every derived quantity (weights, moments, pressures times areas)
stays far from float overflow, and the solvers' tolerances, relative to the weight,
stay meaningful.
"""

from __future__ import annotations

# Two bounds live where they are applied and are listed here with the others.
from eqsolve.errors import InputError
from eqsolve.geometry.hulls.mesh_file import MAX_MESH_FILE_BYTES, MESH_SCALE  # noqa: F401
from eqsolve.model.problem import MAX_GAUGE_PRESSURE as MAX_PRESSURE  # noqa: F401

# --- the problem file itself
MAX_PROBLEM_BYTES = 1 << 20  # 1 MiB: the bundled model is 5 kB
MAX_NAME_CHARS = 256  # `name`, bag and opening names (they title figures, name files)
MAX_DESCRIPTION_CHARS = 10_000

# --- numbers (SI units)
MAX_COORDINATE = 1.0e4  # m: |every coordinate| of every point (centres, CG, anchors, ...)
MIN_LENGTH, MAX_LENGTH = 1.0e-4, 1.0e4  # m: sizes, radii, lengths, mesh sizes, widths
MIN_THICKNESS, MAX_THICKNESS = 1.0e-7, 1.0  # m: bag skin and strap thickness
WATER_DENSITY = (1.0, 1.0e5)  # kg/m^3: from a gas to beyond mercury (13 546)
GRAVITY = (1.0e-3, 1.0e3)  # m/s^2
ATMOSPHERIC_PRESSURE = (1.0, 1.0e9)  # Pa
MAX_MASS = 1.0e9  # kg: body, bag or strap
# MAX_PRESSURE (imported above): 1e9 Pa gauge, a bag's design pressure in the file
# and in --pressure (model/problem.py applies it to the overrides)
MAX_MODULUS = 1.0e13  # Pa: Young's moduli (diamond is 1.2e12)
MAX_BENDING_STIFFNESS = 1.0e12  # N m
MAX_HEAT_CAPACITY_RATIO = 3.0  # an ideal gas has gamma <= 5/3
MAX_INERTIA = 1.0e15  # kg m^2: |every entry| of body.inertia
# MESH_SCALE, MAX_MESH_FILE_BYTES (imported above): a mesh hull's scale factor in
# [1e-6, 1e6] and its file at most 64 MiB (geometry/hulls/mesh_file.py)

# --- work caps
# Triangles of all meshes together (hull and bags), estimated from the sizes. The
# bundled model has about 14 000; a fuselage at mesh_size 0.01 m (330 000) takes a
# minute and 0.7 GB to mesh, more than a run should cost without being asked.
MAX_ELEMENTS = 200_000
# The fuselage is meshed on a regular grid over its bounding box; the grid may hold
# this many cells per allowed triangle (so --max-elements raises both caps together).
GRID_CELLS_PER_ELEMENT = 20


def max_elements_or_default(max_elements) -> int:
    """The triangle cap to apply: `max_elements`, or MAX_ELEMENTS when None."""
    if max_elements is None:
        return MAX_ELEMENTS
    if isinstance(max_elements, bool) or not isinstance(max_elements, int) or max_elements < 1:
        raise InputError(
            "command line", "--max-elements", f"must be a whole number >= 1, got {max_elements!r}"
        )
    return max_elements


def check_elements(problem, max_elements=None) -> None:
    """Raise InputError when the meshes of `problem` would exceed the work caps.

    Estimates only (closed forms of each kind's mesher, a mesh hull's triangle count):
    nothing is meshed. The error names the mesh_size (or, for a mesh hull, file) field
    of the part at fault and the estimate. max_elements: the triangle cap (None:
    MAX_ELEMENTS); the fuselage grid may have GRID_CELLS_PER_ELEMENT times as many cells.
    """
    from eqsolve.geometry import ParameterError
    from eqsolve.geometry.bags import bag_kind
    from eqsolve.geometry.hulls import hull_kind

    cap = max_elements_or_default(max_elements)
    file = problem.file if problem.file is not None else "problem"
    raise_hint = "(--max-elements N raises the cap)"
    parts = []  # (field, triangles, what)
    hull = problem.body.hull
    try:
        triangles, cells = hull_kind(hull).estimate(hull)
    except ParameterError as err:
        raise InputError(file, f"body.hull.{err.key}" if err.key else "body.hull", str(err))
    except ValueError as err:
        raise InputError(file, "body.hull", str(err))
    hull_field = "body.hull.file" if hull.kind == "mesh" else "body.hull.mesh_size"
    if cells > GRID_CELLS_PER_ELEMENT * cap:
        what = (f"contact_resolution {_resolution(hull):.3g} m "
                "needs a contact grid" if hull.kind == "mesh"
                else f"mesh_size {hull.mesh_size:g} m needs a meshing grid")
        raise InputError(
            file, "body.hull.contact_resolution" if hull.kind == "mesh" else hull_field,
            f"{what} of about {cells:.3g} cells, "
            f"more than the limit of {GRID_CELLS_PER_ELEMENT * cap:.3g} "
            f"({GRID_CELLS_PER_ELEMENT} per allowed triangle) {raise_hint}",
        )  # fmt: skip
    parts.append((hull_field, triangles, "the hull"))
    for i, bag in enumerate(problem.bags):
        try:
            n = bag_kind(bag).estimate(bag)
        except ValueError as err:
            raise InputError(file, f"bag[{i}]", str(err))
        # a mesh bag's triangles are its file's: the file is what to change
        key = "mesh_size" if bag_kind(bag).generated else "file"
        parts.append((f"bag[{i}].{key}", n, f"bag {bag.name!r}"))
    for field, n, what in parts:
        if not n <= cap:
            # a mesh file's count is exact, a mesh_size's an estimate
            size = "its file has" if field.endswith(".file") else "this mesh_size gives about"
            raise InputError(
                file, field,
                f"{what}: {size} {_count(n)} triangles, more than the limit of "
                f"{cap} {raise_hint}",
            )  # fmt: skip
    total = sum(n for _, n, _ in parts)
    if not total <= cap:
        field, n, what = max(parts, key=lambda p: p[1])
        raise InputError(
            file, field,
            f"the hull and the bags together give about {_count(total)} triangles "
            f"({what}: {_count(n)}), more than the limit of {cap} {raise_hint}",
        )  # fmt: skip


def _resolution(hull) -> float:
    from eqsolve.geometry.hulls.mesh_file import contact_resolution

    return contact_resolution(hull)


def _count(n) -> str:
    return f"{n:.0f}" if n < 1e7 else f"{n:.3g}"

