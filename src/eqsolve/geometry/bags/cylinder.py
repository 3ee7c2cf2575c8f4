"""Bag kind "cylinder": flat ends, unit `axis`, `radius`, overall `length` along the axis, m."""

from __future__ import annotations

from eqsolve.geometry.kinds import BagKind
from eqsolve.geometry.primitives import cylinder_mesh, cylinder_triangles
from eqsolve.geometry.sdf import cylinder_distance


def read(t) -> dict:
    return dict(axis=t.unit_vector("axis"), length=t.length("length"))


def mesh(bag):
    if bag.axis is None or bag.length is None:
        raise ValueError(f"cylinder bag {bag.name!r} needs an axis and a length")
    return cylinder_mesh(bag.center, bag.axis, bag.radius, bag.length, bag.mesh_size)


def signed_distance(bag, points):
    return cylinder_distance(points, bag.center, bag.axis, bag.radius, bag.length)


def estimate(bag):
    if bag.axis is None or bag.length is None:
        raise ValueError(f"cylinder bag {bag.name!r} needs an axis and a length")
    return cylinder_triangles(bag.radius, bag.length, bag.mesh_size)


KIND = BagKind(
    name="cylinder", keys=("axis", "length"),
    read=read, mesh=mesh, signed_distance=signed_distance, estimate=estimate,
)  # fmt: skip
