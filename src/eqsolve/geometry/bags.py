"""The design (stress-free) surface of a bag, body frame."""

from __future__ import annotations

from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.primitives import _positive, cylinder_mesh, sphere_mesh


def bag_mesh(bag) -> TriMesh:
    """Closed, outward mesh of the bag's design shape; target edge bag.mesh_size (m).

    cylinder: flat ends, overall length bag.length along the unit bag.axis;
    sphere: bag.radius. Every vertex is on the exact design surface; the
    triangles are near-equilateral (staggered rings on the barrel, concentric
    rings on the ends), as the membrane elements need. ValueError for
    impossible parameters.
    """
    h = _positive(f"bag {bag.name!r} mesh_size", bag.mesh_size)
    if bag.kind == "cylinder":
        if bag.axis is None or bag.length is None:
            raise ValueError(f"cylinder bag {bag.name!r} needs an axis and a length")
        return cylinder_mesh(bag.center, bag.axis, bag.radius, bag.length, h)
    if bag.kind == "sphere":
        return sphere_mesh(bag.center, bag.radius, h)
    raise ValueError(f"bag {bag.name!r}: unknown kind {bag.kind!r} (cylinder or sphere)")
