"""Hull kind "sphere": `center` and `radius`, m."""

from __future__ import annotations

from eqsolve.geometry.kinds import HullKind
from eqsolve.geometry.primitives import positive, vec3, sphere_mesh
from eqsolve.geometry.sdf import sphere_distance, sphere_phi


def read(t) -> dict:
    mesh_size = t.number("mesh_size", gt=0.0)
    center = t.vector("center")
    radius = t.number("radius", gt=0.0)
    t.mesh_not_coarser(mesh_size, radius, "the radius")
    return dict(mesh_size=mesh_size, center=center, radius=radius)


def validate(hull) -> None:
    positive("mesh_size", hull.mesh_size)
    vec3("center", hull.center)
    positive("radius", hull.radius)


def mesh(hull):
    return sphere_mesh(hull.center, hull.radius, hull.mesh_size)


def phi(hull, p, B):
    return sphere_phi(p, hull.center, float(hull.radius), B)


def depth(hull, hmesh):
    return lambda p: -sphere_distance(p, hull.center, hull.radius)


KIND = HullKind(
    name="sphere", keys=("kind", "center", "radius", "mesh_size"),
    read=read, validate=validate, mesh=mesh, phi=phi, depth=depth,
)  # fmt: skip
