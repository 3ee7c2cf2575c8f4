"""Physical sanity checks on a loaded problem: the rules that need geometry.

check_physics(problem, max_elements=None) raises InputError(problem.file, field,
message) for the first rule broken, in this order:

  body.hull.mesh_size   the meshes the problem asks for stay within the work caps
  bag[i].mesh_size      (eqsolve.model.bounds.check_elements: estimated, not meshed;
  body.hull.file        max_elements raises the cap, as --max-elements does)
  bag[i].pressure       a design gauge pressure > 0 (again: --pressure may change it)
  bag[i]                a flexible bag has at least one strap (else it floats away)
  body.hull.file        a mesh hull is closed (watertight), consistently wound and
                        outward (enclosed volume > 0)
  body.hull             the generated hull is closed and outward (a geometry bug if not)
  bag[i].center         a bag at its design shape is clear of the hull ...
  bag[j].center         ... and of every other bag (bag j the later of the two); for a
                        mesh bag the field is bag[i].file (its file places it)
  strap[k].anchor       an anchor is on or outside the hull skin (ANCHOR_DEPTH_TOL)
  strap[k].attach       an attach point is on its bag's design surface (within the
                        bag's mesh_size)
  --failed              with failed bags (Problem.with_failed): the hull and the intact
                        bags fully immersed displace more than the total mass (the
                        source is "command line": the failure is a load case, not the file)
  body.mass             hull and bags fully immersed displace more than the total mass

The command line calls it again after --rigid, --pressure or --failed override the file.
The rules and tolerances are documented in docs/file-format.md.
"""

from __future__ import annotations

import numpy as np

from eqsolve.errors import InputError
from eqsolve.geometry import ParameterError, bag_mesh, bag_signed_distance, hull_kind, hull_mesh
from eqsolve.geometry.bags import bag_kind
from eqsolve.model.bounds import check_elements

# A bag or hull node may sit this far inside the other surface and still count
# as touching: the meshes are inscribed polyhedra of the design surfaces, and a
# bag laid against a curved hull crosses the hull's facets by their sagitta.
CONTACT_TOL = 1e-3  # m
# Strap anchors sit on the skin; a few mm inside is the skin's own thickness.
ANCHOR_DEPTH_TOL = 5e-3  # m
# Failed bags are a load case of the command line (--failed) or of the Python API's
# `failed` argument, reported under the option's name.
FAILED_SOURCE = "command line"
FAILED_FIELD = "--failed"


def check_physics(problem, max_elements=None) -> None:
    """Raise InputError for the first physical impossibility in `problem`.

    max_elements: the cap on the triangles of all meshes together (None:
    eqsolve.model.bounds.MAX_ELEMENTS), checked on estimates before anything is meshed.
    """
    file = problem.file if problem.file is not None else "problem"
    check_elements(problem, max_elements)
    bags = problem.bags
    for i, bag in enumerate(bags):
        if not bag.pressure > 0.0:
            raise InputError(
                file, f"bag[{i}].pressure",
                f"bag {bag.name!r} has gauge pressure {bag.pressure:g} Pa: it must be > 0, "
                "a bag at zero or negative gauge pressure is slack",
            )  # fmt: skip
    for i, bag in enumerate(bags):
        if not bag.rigid and not problem.straps_of(bag.name):
            raise InputError(
                file, f"bag[{i}]",
                f"flexible bag {bag.name!r} has no strap: it would float away. Add [[strap]] "
                f"tables with bag = {bag.name!r}, or make the bag rigid",
            )  # fmt: skip

    hull = problem.body.hull
    try:
        kind = hull_kind(hull)
        kind.check(hull)  # the kind's own checks (a user's mesh file: closed, outward)
    except ParameterError as err:
        raise InputError(file, _hull_field(err), str(err))
    except ValueError as err:
        raise InputError(file, "body.hull", str(err))
    try:
        hmesh = hull_mesh(hull)
    except ValueError as err:
        raise InputError(file, _hull_field(err), f"hull mesh: {err}")
    hull_volume = _check_closed(file, "body.hull", "the hull mesh", hmesh)
    # Box, cylinder, sphere: the exact signed distance of the sharp design shape
    # (stricter at edges than the rounded implicit the solvers use); fuselage: its
    # implicit, the function the contact constraints use; mesh: the winding number
    # decides inside, the distance to the nearest triangle is the depth.
    depth_in_hull = kind.depth(hull, hmesh)

    meshes = []
    bag_volumes = []
    for i, bag in enumerate(bags):
        try:
            m = bag_mesh(bag)
        except ValueError as err:
            field = f"bag[{i}]" if bag_kind(bag).generated else f"bag[{i}].file"
            raise InputError(file, field, f"bag {bag.name!r} mesh: {err}")
        bag_volumes.append(_check_closed(file, f"bag[{i}]", f"the mesh of bag {bag.name!r}", m))
        meshes.append(np.asarray(m.vertices, float))

    for i, bag in enumerate(bags):
        d_bag = depth_in_hull(meshes[i])
        d_hull = _depth_in_bag(bag, meshes[i], hmesh.vertices)
        deepest = max(float(d_bag.max(initial=0.0)), float(d_hull.max(initial=0.0)))
        if deepest > CONTACT_TOL:
            raise InputError(
                file, _where_field(bag, i),
                f"bag {bag.name!r} at its design shape intersects the hull "
                f"({np.count_nonzero(d_bag > CONTACT_TOL)} of its {len(meshes[i])} nodes "
                f"inside the hull, {np.count_nonzero(d_hull > CONTACT_TOL)} hull nodes inside "
                f"the bag, the deepest by {deepest * 1e3:.1f} mm): move it clear of the hull",
            )  # fmt: skip
    for j, b in enumerate(bags):
        for i in range(j):
            a = bags[i]
            deepest = max(
                float(_depth_in_bag(a, meshes[i], meshes[j]).max(initial=0.0)),
                float(_depth_in_bag(b, meshes[j], meshes[i]).max(initial=0.0)),
            )
            if deepest > CONTACT_TOL:
                raise InputError(
                    file, _where_field(b, j),
                    f"bag {b.name!r} intersects bag {a.name!r} (bag[{i}]) at their design "
                    f"shapes, by {deepest * 1e3:.1f} mm: move them apart",
                )  # fmt: skip

    by_name = {bag.name: bag for bag in bags}
    for k, strap in enumerate(problem.straps):
        depth = float(depth_in_hull(np.array([strap.anchor]))[0])
        if depth > ANCHOR_DEPTH_TOL:
            raise InputError(
                file, f"strap[{k}].anchor",
                f"anchor {list(strap.anchor)} is {depth * 1e3:.1f} mm inside the hull: it must "
                f"be on or outside the hull skin (tolerance {ANCHOR_DEPTH_TOL * 1e3:g} mm)",
            )  # fmt: skip
        bag = by_name[strap.bag]
        gap = abs(float(bag_signed_distance(bag, np.array([strap.attach]))[0]))
        if gap > bag.mesh_size:
            raise InputError(
                file, f"strap[{k}].attach",
                f"attach {list(strap.attach)} is {gap * 1e3:.1f} mm from the design surface of "
                f"bag {bag.name!r}: it must lie on it (tolerance: the bag's mesh_size, "
                f"{bag.mesh_size * 1e3:g} mm)",
            )  # fmt: skip

    rho = problem.environment.water_density
    capacity = rho * (hull_volume + sum(bag_volumes))
    need = problem.total_mass
    if not capacity > need and problem.failed:
        names = ", ".join(f.name for f in problem.failed)
        rest = "the hull alone" if not bags else "the hull and the intact bags"
        raise InputError(
            FAILED_SOURCE, FAILED_FIELD,
            f"with {names} failed the system sinks: {rest} displace at most "
            f"{capacity:.4g} kg fully immersed, the total mass is {need:.4g} kg "
            f"(body.mass {problem.body.mass:.4g} kg with the failed bags' masses)",
        )  # fmt: skip
    if not capacity > need:
        raise InputError(
            file, "body.mass",
            f"the system sinks: it needs {need:.4g} kg of buoyancy but hull and bags displace "
            f"at most {capacity:.4g} kg (short by {need - capacity:.4g} kg)",
        )  # fmt: skip


def _depth_in_bag(bag, bag_vertices, points) -> np.ndarray:
    """(n,) m: how deep each point is inside the bag's design surface (<= 0 outside).

    Only points near the bag's meshed box are measured: the design surface lies within
    one mesh_size of its mesh (a mesh bag's is its mesh), so a point farther out is
    outside, and a distance to a mesh bag's triangles is not spent on it.
    """
    points = np.asarray(points, float).reshape(-1, 3)
    out = np.zeros(len(points))
    margin = bag.mesh_size + CONTACT_TOL
    lo, hi = bag_vertices.min(axis=0) - margin, bag_vertices.max(axis=0) + margin
    near = np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))
    if len(near):
        out[near] = -bag_signed_distance(bag, points[near])
    return out


def _where_field(bag, i) -> str:
    """The key that places a bag: its center, or a mesh bag's file (its shape and place)."""
    return f"bag[{i}].center" if bag_kind(bag).generated else f"bag[{i}].file"


# --------------------------------------------------------------------------- the hull


def _hull_field(err) -> str:
    key = getattr(err, "key", None)
    return f"body.hull.{key}" if key else "body.hull"


def _check_closed(file, field, what, mesh) -> float:
    """The enclosed volume of a TriMesh (m^3), checked closed, oriented and outward."""
    v = np.asarray(mesh.vertices, float)
    f = np.asarray(mesh.faces, np.int64)
    n = len(v)
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    code = directed[:, 0] * n + directed[:, 1]
    reverse = directed[:, 1] * n + directed[:, 0]
    unique = np.unique(code)
    if len(f) == 0 or len(unique) != len(code) or not np.isin(reverse, unique).all():
        raise InputError(file, field, f"{what} is not closed and consistently oriented")
    t = v[f]
    volume = float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)
    if not volume > 0.0:
        raise InputError(file, field, f"{what} has inward normals (volume {volume:.4g} m^3)")
    return volume


def check_wave_fits(problem, source, field, heels_deg=(0.0,), crests_m=None) -> None:
    """InputError when the problem's wave swamps the floating system at one of the heels
    asked (and crest positions, default the wave's own) where calm water does not: a
    static curve beneath it means nothing (physics.wave.check_not_swamped,
    docs/waves.md)."""
    from eqsolve.physics.wave import check_not_swamped

    check_not_swamped(problem, source, field, heels_deg, crests_m)
