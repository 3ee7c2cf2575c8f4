"""Bag kind "sphere": `radius` about `center`, m."""

from __future__ import annotations

from eqsolve.geometry.kinds import BagKind
from eqsolve.geometry.primitives import sphere_mesh, sphere_triangles
from eqsolve.geometry.sdf import sphere_distance


def read(t) -> dict:
    return {}


def mesh(bag):
    return sphere_mesh(bag.center, bag.radius, bag.mesh_size)


def signed_distance(bag, points):
    return sphere_distance(points, bag.center, bag.radius)


def estimate(bag):
    return sphere_triangles(bag.radius, bag.mesh_size)


KIND = BagKind(
    name="sphere", keys=(), read=read, mesh=mesh, signed_distance=signed_distance,
    estimate=estimate,
)  # fmt: skip
