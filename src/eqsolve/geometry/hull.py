"""The mesh of the rigid hull, body frame."""

from __future__ import annotations

from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.primitives import box_mesh, cylinder_mesh, load_mesh_file, sphere_mesh, validate_hull


def hull_mesh(hull) -> TriMesh:
    """Closed, outward triangle mesh of the hull; target edge length hull.mesh_size (m).

    box (center, size), cylinder with flat ends (center, axis, radius, length),
    sphere (center, radius): vertices on the exact surface (primitives.py).
    fuselage (hull.fuselage, a FuselageParams): the zero set of the fuselage
    implicit, marching tetrahedra plus projection (marching.py), so the mesh
    and hull_implicit agree. mesh: hull.file read by trimesh, times hull.scale;
    ValueError if it is not watertight, not consistently wound, or inward.
    ValueError for impossible parameters.
    """
    validate_hull(hull)
    kind = hull.kind
    if kind == "box":
        return box_mesh(hull.center, hull.size, hull.mesh_size)
    if kind == "cylinder":
        return cylinder_mesh(hull.center, hull.axis, hull.radius, hull.length, hull.mesh_size)
    if kind == "sphere":
        return sphere_mesh(hull.center, hull.radius, hull.mesh_size)
    if kind == "mesh":
        return load_mesh_file(hull.file, hull.scale)
    from eqsolve.geometry.fuselage import FuselageParams, fuselage_mesh

    params = hull.fuselage if hull.fuselage is not None else FuselageParams()
    return fuselage_mesh(params, hull.mesh_size)
