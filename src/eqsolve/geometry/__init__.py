"""Geometry: meshes and implicit descriptions of the hull and the bags (body frame).

Public API (others code against these names):

    hull_mesh(hull) -> TriMesh                 closed, outward, edge ~ hull.mesh_size
    hull_implicit(hull) -> casadi.Function | None   phi(p): < 0 inside, > 0 outside
    bag_mesh(bag) -> TriMesh                   the design (stress-free) bag surface
    strap_attach_nodes(mesh, points) -> (k,) int    nearest vertex to each point
    FuselageParams                             the parametric fuselage (fuselage.py)
"""

from eqsolve.geometry.bags import bag_mesh
from eqsolve.geometry.hull import hull_mesh
from eqsolve.geometry.fuselage import FuselageParams
from eqsolve.geometry.implicit import hull_implicit, hull_phi_numpy
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.straps import strap_attach_nodes

__all__ = [
    "FuselageParams",
    "TriMesh",
    "bag_mesh",
    "hull_implicit",
    "hull_mesh",
    "hull_phi_numpy",
    "strap_attach_nodes",
]
