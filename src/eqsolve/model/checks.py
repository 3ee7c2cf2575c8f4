"""Physical sanity checks on a loaded problem: the rules that need geometry.

check_physics(problem) raises InputError(problem.file, field, message) for the
first rule broken, in this order:

  bag[i].pressure       a design gauge pressure > 0 (again: --pressure may change it)
  bag[i]                a flexible bag has at least one strap (else it floats away)
  body.hull.file        a mesh hull is closed (watertight), consistently wound and
                        outward (enclosed volume > 0)
  body.hull             the generated hull is closed and outward (a geometry bug if not)
  bag[i].center         a bag at its design shape is clear of the hull ...
  bag[j].center         ... and of every other bag (bag j the later of the two)
  strap[k].anchor       an anchor is on or outside the hull skin (ANCHOR_DEPTH_TOL)
  strap[k].attach       an attach point is on its bag's design surface (within the
                        bag's mesh_size)
  body.mass             hull and bags fully immersed displace more than the total mass

The command line calls it again after --rigid or --pressure overrides the file.
The rules and tolerances are documented in docs/file-format.md.
"""

from __future__ import annotations

import numpy as np

from eqsolve.errors import InputError

# A bag or hull node may sit this far inside the other surface and still count
# as touching: the meshes are inscribed polyhedra of the design surfaces, and a
# bag laid against a curved hull crosses the hull's facets by their sagitta.
CONTACT_TOL = 1e-3  # m
# Strap anchors sit on the skin; a few mm inside is the skin's own thickness.
ANCHOR_DEPTH_TOL = 5e-3  # m
# Points compared against a mesh in blocks of this many (point, triangle) pairs.
_BLOCK = 500_000


def check_physics(problem) -> None:
    """Raise InputError for the first physical impossibility in `problem`."""
    from eqsolve.geometry import bag_mesh, hull_mesh

    file = problem.file if problem.file is not None else "problem"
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
    if hull.kind == "mesh":
        _check_mesh_file(file, hull)
    try:
        hmesh = hull_mesh(hull)
    except ValueError as err:
        field = "body.hull.file" if hull.kind == "mesh" else "body.hull"
        raise InputError(file, field, f"hull mesh: {err}")
    hull_volume = _check_closed(file, "body.hull", "the hull mesh", hmesh)
    depth_in_hull = _hull_depth_function(hull, hmesh)

    meshes = []
    bag_volumes = []
    for i, bag in enumerate(bags):
        try:
            m = bag_mesh(bag)
        except ValueError as err:
            raise InputError(file, f"bag[{i}]", f"bag {bag.name!r} mesh: {err}")
        bag_volumes.append(_check_closed(file, f"bag[{i}]", f"the mesh of bag {bag.name!r}", m))
        meshes.append(np.asarray(m.vertices, float))

    for i, bag in enumerate(bags):
        d_bag = depth_in_hull(meshes[i])
        d_hull = -bag_signed_distance(bag, hmesh.vertices)
        deepest = max(float(d_bag.max(initial=0.0)), float(d_hull.max(initial=0.0)))
        if deepest > CONTACT_TOL:
            raise InputError(
                file, f"bag[{i}].center",
                f"bag {bag.name!r} at its design shape intersects the hull "
                f"({np.count_nonzero(d_bag > CONTACT_TOL)} of its {len(meshes[i])} nodes "
                f"inside the hull, {np.count_nonzero(d_hull > CONTACT_TOL)} hull nodes inside "
                f"the bag, the deepest by {deepest * 1e3:.1f} mm): move it clear of the hull",
            )  # fmt: skip
    for j, b in enumerate(bags):
        for i in range(j):
            a = bags[i]
            deepest = max(
                float((-bag_signed_distance(a, meshes[j])).max(initial=0.0)),
                float((-bag_signed_distance(b, meshes[i])).max(initial=0.0)),
            )
            if deepest > CONTACT_TOL:
                raise InputError(
                    file, f"bag[{j}].center",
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
    if not capacity > need:
        raise InputError(
            file, "body.mass",
            f"the system sinks: it needs {need:.4g} kg of buoyancy but hull and bags displace "
            f"at most {capacity:.4g} kg (short by {need - capacity:.4g} kg)",
        )  # fmt: skip


# --------------------------------------------------------------------------- the hull


def _check_mesh_file(file, hull) -> None:
    """A user's mesh file: closed, consistently wound, outward (trimesh's own tests)."""
    import trimesh

    mesh = trimesh.load(hull.file, force="mesh")
    field = "body.hull.file"
    if not mesh.is_watertight:
        edges = trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1)
        raise InputError(
            file, field,
            f"mesh {hull.file} is not closed: {len(edges)} edges belong to one triangle only "
            "(the hull must be watertight to enclose a volume)",
        )  # fmt: skip
    if not mesh.is_winding_consistent:
        raise InputError(
            file, field,
            f"mesh {hull.file} is not consistently oriented: neighbouring triangles disagree "
            "on which side is outside",
        )  # fmt: skip
    if not mesh.volume > 0.0:
        raise InputError(
            file, field,
            f"mesh {hull.file} has inward normals (enclosed volume {mesh.volume:.4g} m^3 "
            "before scaling): flip its faces so that they face the water",
        )  # fmt: skip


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


def _hull_depth_function(hull, hmesh):
    """points (n, 3) body frame -> (n,) m: how deep each point is inside the hull (<= 0 outside).

    Box, cylinder and sphere: the exact signed distance of the sharp design
    shape (stricter at edges than the rounded implicit the solvers use).
    Fuselage: minus the hull implicit, a signed distance near the surface and
    the very function the contact constraints use.
    Mesh: the winding number of its triangles decides inside, the distance to
    the nearest triangle is the depth.
    """
    if hull.kind == "box":
        return lambda p: -_box_sd(p, hull.center, hull.size)
    if hull.kind == "sphere":
        return lambda p: -_sphere_sd(p, hull.center, hull.radius)
    if hull.kind == "cylinder":
        return lambda p: -_cylinder_sd(p, hull.center, hull.axis, hull.radius, hull.length)
    if hull.kind == "fuselage":
        from eqsolve.geometry import hull_phi_numpy

        return lambda p: -hull_phi_numpy(hull, p)

    tri = np.asarray(hmesh.triangles, float)
    lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)

    def depth(points):
        points = np.asarray(points, float).reshape(-1, 3)
        out = np.zeros(len(points))
        near = np.all((points >= lo - CONTACT_TOL) & (points <= hi + CONTACT_TOL), axis=1)
        idx = np.flatnonzero(near)
        if len(idx) == 0:
            return out
        inside = winding_number(tri, points[idx]) > 0.5
        for k in idx[inside]:
            out[k] = _distance_to_triangles(tri, points[k])
        return out

    return depth


def winding_number(triangles, points) -> np.ndarray:
    """Generalised winding number of a closed outward mesh at points: 1 inside, 0 outside.

    triangles : (m, 3, 3) float, m
    points    : (n, 3) float, m
    returns   : (n,) float. Van Oosterom and Strackee's solid angle of each
    triangle, summed over the mesh and divided by 4 pi.
    """
    points = np.asarray(points, float).reshape(-1, 3)
    out = np.empty(len(points))
    step = max(1, _BLOCK // max(1, len(triangles)))
    for s in range(0, len(points), step):
        p = points[s : s + step, None, None, :]
        a, b, c = (triangles[None, :, k, :] - p[:, :, 0, :] for k in range(3))
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("ijk,ijk->ij", a, b) * lc
            + np.einsum("ijk,ijk->ij", b, c) * la
            + np.einsum("ijk,ijk->ij", c, a) * lb
        )
        out[s : s + step] = np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)
    return out


def _distance_to_triangles(triangles, point) -> float:
    """Distance (m) from one point (3,) to the nearest of triangles (m, 3, 3)."""
    import trimesh

    q = np.broadcast_to(np.asarray(point, float), (len(triangles), 3))
    closest = trimesh.triangles.closest_point(triangles, q)
    return float(np.linalg.norm(closest - q, axis=1).min())


# --------------------------------------------------------------------------- exact shapes


def bag_signed_distance(bag, points) -> np.ndarray:
    """Signed distance (n,) m of points (n, 3) to a bag's design surface, < 0 inside."""
    if bag.kind == "sphere":
        return _sphere_sd(points, bag.center, bag.radius)
    return _cylinder_sd(points, bag.center, bag.axis, bag.radius, bag.length)


def _sphere_sd(points, center, radius):
    return np.linalg.norm(np.asarray(points, float) - center, axis=-1) - radius


def _box_sd(points, center, size):
    q = np.abs(np.asarray(points, float) - center) - 0.5 * np.asarray(size, float)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(q.max(axis=-1), 0.0)


def _cylinder_sd(points, center, axis, radius, length):
    """Closed cylinder with flat ends: `length` overall along the unit `axis`."""
    d = np.asarray(points, float) - center
    along = d @ np.asarray(axis, float)
    radial = np.linalg.norm(d - along[:, None] * np.asarray(axis, float), axis=-1)
    q = np.stack([radial - radius, np.abs(along) - 0.5 * length], axis=-1)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(q.max(axis=-1), 0.0)
