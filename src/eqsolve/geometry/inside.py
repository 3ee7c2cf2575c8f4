"""Inside or outside a closed triangle mesh: the winding number and the depth below the skin."""

from __future__ import annotations

import numpy as np
import trimesh

from eqsolve.geometry.mesh import TriMesh

# Points compared against a mesh in blocks of this many (point, triangle) pairs.
_BLOCK = 500_000
# Points farther than this outside the mesh's bounding box are outside without a
# winding number (m): it only skips work, points on the box itself are still tested.
BOX_MARGIN = 1e-3


def winding_number(triangles, points) -> np.ndarray:
    """Generalised winding number of a closed outward mesh at points: 1 inside, 0 outside.

    triangles : (m, 3, 3) float, m
    points    : (n, 3) float, m
    returns   : (n,) float. Van Oosterom and Strackee's solid angle of each
    triangle, summed over the mesh and divided by 4 pi.
    """
    points = np.asarray(points, float).reshape(-1, 3)
    out = np.empty(len(points))
    step = max(1, _BLOCK // max(1, len(triangles)))
    for s in range(0, len(points), step):
        p = points[s : s + step, None, None, :]
        a, b, c = (triangles[None, :, k, :] - p[:, :, 0, :] for k in range(3))
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("ijk,ijk->ij", a, b) * lc
            + np.einsum("ijk,ijk->ij", b, c) * la
            + np.einsum("ijk,ijk->ij", c, a) * lb
        )
        out[s : s + step] = np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)
    return out


def distance_to_triangles(triangles, point) -> float:
    """Distance (m) from one point (3,) to the nearest of triangles (m, 3, 3)."""
    q = np.broadcast_to(np.asarray(point, float), (len(triangles), 3))
    closest = trimesh.triangles.closest_point(triangles, q)
    return float(np.linalg.norm(closest - q, axis=1).min())


def mesh_depth_function(mesh: TriMesh):
    """points (n, 3) -> (n,) m: the depth of each point inside the closed mesh (0 outside).

    The exact signed distance to the triangles (libigl's AABB tree, the sign by the
    generalised winding number: geometry.grid_implicit.signed_distance): a mesh of
    10^4-10^5 triangles is queried in milliseconds, where the brute-force winding
    number above costs each point a pass over every triangle.
    """
    from eqsolve.geometry.grid_implicit import signed_distance

    V = np.asarray(mesh.vertices, float)
    F = np.asarray(mesh.faces, np.int64)
    lo, hi = V.min(axis=0), V.max(axis=0)

    def depth(points):
        points = np.asarray(points, float).reshape(-1, 3)
        out = np.zeros(len(points))
        near = np.all((points >= lo - BOX_MARGIN) & (points <= hi + BOX_MARGIN), axis=1)
        idx = np.flatnonzero(near)
        if len(idx) == 0:
            return out
        d = signed_distance(V, F, points[idx], sign="winding")
        out[idx] = np.maximum(-d, 0.0)
        return out

    return depth
