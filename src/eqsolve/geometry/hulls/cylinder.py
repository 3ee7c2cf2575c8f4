"""Hull kind "cylinder": flat ends; `center`, unit `axis`, `radius`, overall `length`, m."""

from __future__ import annotations

from eqsolve.geometry.kinds import HullKind
from eqsolve.geometry.primitives import cylinder_mesh, cylinder_triangles, positive, unit_axis, vec3
from eqsolve.geometry.sdf import blend_width, cylinder_distance, cylinder_phi


def read(t) -> dict:
    mesh_size = t.length("mesh_size")
    center = t.vector("center")
    radius = t.length("radius")
    t.mesh_not_coarser(mesh_size, radius, "the radius")
    axis = t.unit_vector("axis")
    length = t.length("length")
    return dict(mesh_size=mesh_size, center=center, axis=axis, radius=radius, length=length)


def validate(hull) -> None:
    positive("mesh_size", hull.mesh_size)
    vec3("center", hull.center)
    positive("radius", hull.radius)
    positive("length", hull.length)
    unit_axis(hull.axis)


def mesh(hull):
    return cylinder_mesh(hull.center, hull.axis, hull.radius, hull.length, hull.mesh_size)


def estimate(hull):
    return cylinder_triangles(hull.radius, hull.length, hull.mesh_size), 0.0


def phi(hull, p, B):
    r, L = float(hull.radius), float(hull.length)
    k = blend_width(hull.mesh_size, min(2 * r, L))
    return cylinder_phi(p, hull.center, tuple(unit_axis(hull.axis)), r, L, k, B)


def depth(hull, hmesh):
    return lambda p: -cylinder_distance(p, hull.center, hull.axis, hull.radius, hull.length)


KIND = HullKind(
    name="cylinder", keys=("kind", "center", "axis", "radius", "length", "mesh_size"),
    read=read, validate=validate, mesh=mesh, phi=phi, depth=depth, estimate=estimate,
)  # fmt: skip
