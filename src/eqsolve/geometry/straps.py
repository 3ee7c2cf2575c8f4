"""Where straps meet the bags: the mesh node that carries each strap."""

from __future__ import annotations

import numpy as np

from eqsolve.geometry.mesh import TriMesh


def strap_attach_nodes(mesh: TriMesh, points) -> np.ndarray:
    """Index of the vertex of `mesh` nearest to each attach point.

    mesh   : TriMesh, vertices (n, 3) m
    points : (k, 3) float, m (a single (3,) point is accepted)
    returns: (k,) int64. Ties go to the lowest index (np.argmin).
    """
    v = np.asarray(mesh.vertices, float)
    p = np.asarray(points, float).reshape(-1, 3)
    if len(v) == 0:
        raise ValueError("the mesh has no vertices")
    out = np.empty(len(p), np.int64)
    for i, q in enumerate(p):  # k is small (a few straps per bag)
        out[i] = int(np.argmin(np.einsum("ij,ij->i", v - q, v - q)))
    return out
