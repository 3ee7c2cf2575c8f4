"""The bag kinds: one module per kind, one row per kind in BAG_KINDS.

A new bag kind is a module here that defines KIND (a geometry.kinds.BagKind:
its extra file keys and reader, its design mesh and the exact distance to its
design surface) and one entry in BAG_KINDS below.

cylinder.py   bag kind "cylinder": flat ends, unit `axis`, `radius`, overall `length`
              along the axis, m
mesh_file.py  bag kind "mesh": a bag's design shape read from `file` (any format trimesh
              reads), times `scale`
sphere.py     bag kind "sphere": `radius` about `center`, m
"""

from __future__ import annotations

import numpy as np

from eqsolve.geometry.bags import cylinder, mesh_file, sphere
from eqsolve.geometry.kinds import BagKind
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.primitives import positive

BAG_KINDS: dict[str, BagKind] = {k.name: k for k in (cylinder.KIND, sphere.KIND, mesh_file.KIND)}


def bag_kind(bag) -> BagKind:
    """The registry row of `bag` (a model.problem.Bag); ValueError for an unknown kind."""
    try:
        return BAG_KINDS[bag.kind]
    except KeyError:
        kinds = " or ".join(BAG_KINDS)
        raise ValueError(f"bag {bag.name!r}: unknown kind {bag.kind!r} ({kinds})") from None


def bag_mesh(bag) -> TriMesh:
    """Closed, outward mesh of the bag's design shape; target edge bag.mesh_size (m).

    cylinder: flat ends, overall length bag.length along the unit bag.axis;
    sphere: bag.radius. Every vertex is on the exact design surface; the
    triangles are near-equilateral (staggered rings on the barrel, concentric
    rings on the ends), as the membrane elements need. mesh: bag.file's own
    triangles times bag.scale, as checked when it was read. ValueError for
    impossible parameters.
    """
    positive(f"bag {bag.name!r} mesh_size", bag.mesh_size)
    return bag_kind(bag).mesh(bag)


def bag_signed_distance(bag, points) -> np.ndarray:
    """Signed distance (n,) m of points (n, 3) to a bag's design surface, < 0 inside."""
    return bag_kind(bag).signed_distance(bag, points)
