"""The hull kinds: one module per kind, one row per kind in HULL_KINDS.

A new hull kind is a module here that defines KIND (a geometry.kinds.HullKind:
its file keys and reader, validation, mesh, implicit and check distances) and
one entry in HULL_KINDS below; the loader, the checks, the meshing and the
contact implicit all find it there.

box.py        hull kind "box": an axis-aligned box, `center` and `size` (lengths along
              x, y, z), m
cylinder.py   hull kind "cylinder": flat ends; `center`, unit `axis`, `radius`, overall
              `length`, m
fuselage.py   hull kind "fuselage": the parametric fuselage of the bundled helicopter
              model
mesh_file.py  hull kind "mesh": a closed triangle mesh read from `file` (any format
              trimesh reads), times `scale`
sphere.py     hull kind "sphere": `center` and `radius`, m
"""

from __future__ import annotations

from eqsolve.geometry.hulls import box, cylinder, fuselage, mesh_file, sphere
from eqsolve.geometry.kinds import HullKind
from eqsolve.geometry.mesh import TriMesh

HULL_KINDS: dict[str, HullKind] = {
    k.name: k for k in (box.KIND, cylinder.KIND, sphere.KIND, mesh_file.KIND, fuselage.KIND)
}


def hull_kind(hull) -> HullKind:
    """The registry row of `hull` (a model.problem.Hull); ValueError for an unknown kind."""
    try:
        return HULL_KINDS[hull.kind]
    except KeyError:
        raise ValueError(f"unknown hull kind {hull.kind!r}") from None


def validate_hull(hull) -> HullKind:
    """Raise ValueError for impossible parameters of the hull; its registry row otherwise."""
    kind = hull_kind(hull)
    kind.validate(hull)
    return kind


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
    return validate_hull(hull).mesh(hull)
