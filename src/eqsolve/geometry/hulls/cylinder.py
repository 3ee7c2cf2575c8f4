"""Hull kind "cylinder": flat ends; `center`, unit `axis`, `radius`, overall `length`, m."""

from __future__ import annotations

from eqsolve.geometry.kinds import HullKind
from eqsolve.geometry.primitives import positive, vec3, cylinder_mesh, unit_axis
from eqsolve.geometry.sdf import blend_width, cylinder_distance, cylinder_phi


def read(t) -> dict:
    mesh_size = t.number("mesh_size", gt=0.0)
    center = t.vector("center")
    radius = t.number("radius", gt=0.0)
    t.mesh_not_coarser(mesh_size, radius, "the radius")
    axis = t.unit_vector("axis")
    length = t.number("length", gt=0.0)
    return dict(mesh_size=mesh_size, center=center, axis=axis, radius=radius, length=length)


def validate(hull) -> None:
    positive("mesh_size", hull.mesh_size)
    vec3("center", hull.center)
    positive("radius", hull.radius)
    positive("length", hull.length)
    unit_axis(hull.axis)


def mesh(hull):
    return cylinder_mesh(hull.center, hull.axis, hull.radius, hull.length, hull.mesh_size)


def phi(hull, p, B):
    r, L = float(hull.radius), float(hull.length)
    k = blend_width(hull.mesh_size, min(2 * r, L))
    return cylinder_phi(p, hull.center, tuple(unit_axis(hull.axis)), r, L, k, B)


def depth(hull, hmesh):
    return lambda p: -cylinder_distance(p, hull.center, hull.axis, hull.radius, hull.length)


KIND = HullKind(
    name="cylinder", keys=("kind", "center", "axis", "radius", "length", "mesh_size"),
    read=read, validate=validate, mesh=mesh, phi=phi, depth=depth,
)  # fmt: skip
