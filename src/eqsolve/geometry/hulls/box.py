"""Hull kind "box": an axis-aligned box, `center` and `size` (lengths along x, y, z), m."""

from __future__ import annotations

from eqsolve.geometry.kinds import HullKind
from eqsolve.geometry.primitives import box_mesh, box_triangles, positive, vec3
from eqsolve.geometry.sdf import blend_width, box_distance, box_phi


def read(t) -> dict:
    mesh_size = t.length("mesh_size")
    center = t.vector("center")
    size = t.vector("size", gt=0.0, length=True)
    t.mesh_not_coarser(mesh_size, min(size), "the smallest side of the box")
    return dict(mesh_size=mesh_size, center=center, size=size)


def validate(hull) -> None:
    positive("mesh_size", hull.mesh_size)
    vec3("center", hull.center)
    for i, s in enumerate(vec3("size", hull.size)):
        positive(f"size[{i}]", s)


def mesh(hull):
    return box_mesh(hull.center, hull.size, hull.mesh_size)


def estimate(hull):
    return box_triangles(hull.size, hull.mesh_size), 0.0


def phi(hull, p, B):
    k = blend_width(hull.mesh_size, min(hull.size))
    return box_phi(p, hull.center, hull.size, k, B)


def depth(hull, hmesh):
    return lambda p: -box_distance(p, hull.center, hull.size)


KIND = HullKind(
    name="box", keys=("kind", "center", "size", "mesh_size"),
    read=read, validate=validate, mesh=mesh, phi=phi, depth=depth, estimate=estimate,
)  # fmt: skip
