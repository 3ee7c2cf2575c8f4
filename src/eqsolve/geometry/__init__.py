"""Geometry: meshes and implicit descriptions of the hull and the bags (body frame).

Public API (others code against these names):

    hull_mesh(hull) -> TriMesh                 closed, outward, edge ~ hull.mesh_size
    hull_implicit(hull) -> casadi.Function | None   phi(p): < 0 inside, > 0 outside
    hull_phi_numpy(hull, points) -> (n,)       the numpy twin of hull_implicit (or the sampled phi)
    hull_grid_implicit(hull) -> GridImplicit | None   the sampled phi of a mesh hull
    hull_has_implicit(hull) -> bool            contact against the hull can be resolved
    bag_mesh(bag) -> TriMesh                   the design (stress-free) bag surface
    strap_attach_nodes(mesh, points) -> (k,) int    nearest vertex to each point
    FuselageParams                             the parametric fuselage (hulls/fuselage.py)
    HULL_KINDS, BAG_KINDS                      the kind registries (hulls/, bags/)

Layout: kinds.py (what a kind supplies), hulls/ and bags/ (one module per kind
and the registry), sdf.py (smooth and exact signed distances of the shapes),
primitives.py (meshes of the box, cylinder and sphere), marching.py (meshing
an implicit), inside.py (winding number), implicit.py (phi as a CasADi
Function), grid_implicit.py (the sampled phi of a triangle mesh), mesh.py
(TriMesh), straps.py.

surface_checks.py  what is wrong with a triangle surface from a file, where, and how to
                   fix it
"""

from eqsolve.geometry.bags import BAG_KINDS, bag_mesh, bag_signed_distance
from eqsolve.geometry.hulls import HULL_KINDS, hull_kind, hull_mesh
from eqsolve.geometry.hulls.fuselage import FuselageParams
from eqsolve.geometry.grid_implicit import GridImplicit
from eqsolve.geometry.implicit import (
    hull_grid_implicit,
    hull_has_implicit,
    hull_implicit,
    hull_phi_numpy,
)
from eqsolve.geometry.kinds import BagKind, HullKind, ParameterError
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.straps import strap_attach_nodes

__all__ = [
    "BAG_KINDS",
    "BagKind",
    "FuselageParams",
    "GridImplicit",
    "HULL_KINDS",
    "HullKind",
    "ParameterError",
    "TriMesh",
    "bag_mesh",
    "bag_signed_distance",
    "hull_grid_implicit",
    "hull_has_implicit",
    "hull_implicit",
    "hull_kind",
    "hull_mesh",
    "hull_phi_numpy",
    "strap_attach_nodes",
]
