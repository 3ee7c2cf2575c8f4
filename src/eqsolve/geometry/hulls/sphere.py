"""Hull kind "sphere": `center` and `radius`, m."""

from __future__ import annotations

from eqsolve.geometry.kinds import HullKind
from eqsolve.geometry.primitives import positive, sphere_mesh, sphere_triangles, vec3
from eqsolve.geometry.sdf import sphere_distance, sphere_phi


def read(t) -> dict:
    mesh_size = t.length("mesh_size")
    center = t.vector("center")
    radius = t.length("radius")
    t.mesh_not_coarser(mesh_size, radius, "the radius")
    return dict(mesh_size=mesh_size, center=center, radius=radius)


def validate(hull) -> None:
    positive("mesh_size", hull.mesh_size)
    vec3("center", hull.center)
    positive("radius", hull.radius)


def mesh(hull):
    return sphere_mesh(hull.center, hull.radius, hull.mesh_size)


def estimate(hull):
    return sphere_triangles(hull.radius, hull.mesh_size), 0.0


def phi(hull, p, B):
    return sphere_phi(p, hull.center, float(hull.radius), B)


def depth(hull, hmesh):
    return lambda p: -sphere_distance(p, hull.center, hull.radius)


KIND = HullKind(
    name="sphere", keys=("kind", "center", "radius", "mesh_size"),
    read=read, validate=validate, mesh=mesh, phi=phi, depth=depth, estimate=estimate,
)  # fmt: skip
