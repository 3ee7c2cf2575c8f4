"""Bag kind "mesh": a bag's design shape read from `file` (any format trimesh reads), times `scale`.

The surface is the bag's membrane as given: its triangles are the finite elements,
its vertices the nodes, and nothing is remeshed or repaired. It must be one closed,
manifold, consistently outward surface of triangles that are neither degenerate nor
needles (geometry.surface_checks; each problem is an error naming bag[i].file, with
where and how to fix it). The Bag's center is the enclosed volume's centroid, its
radius 2 V / A (the radius of a long cylinder of that volume and area; 2/3 of a
sphere's: it only sets the default tension-field width, which it then errs small, on
the accurate side), and its mesh_size the mean edge length (the tolerance of a strap's
attach point, as for the generated kinds). The file is read through the hull kind's
guarded reader: a regular file below the size cap.
"""

from __future__ import annotations

import functools
import os

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from eqsolve.geometry.hulls.mesh_file import MESH_SCALE, _regular_file, _trimesh
from eqsolve.geometry.inside import BOX_MARGIN, winding_number
from eqsolve.geometry.kinds import BagKind, ParameterError
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.surface_checks import surface_problem

# Point-triangle pairs handed to trimesh's exact closest point at a time.
_PAIR_BLOCK = 200_000


@functools.lru_cache(maxsize=16)
def _design(path, mtime_ns, size, scale):
    """(TriMesh or None, problem text or None) of a mesh file at a scale (cached)."""
    tm = _trimesh(path)
    v = np.asarray(getattr(tm, "vertices", np.zeros((0, 3))), float)
    f = np.asarray(getattr(tm, "faces", np.zeros((0, 3))), np.int64).reshape(-1, 3)
    problem = surface_problem(v, f, scale=scale)
    if problem is not None:
        return None, problem
    # nodes are the vertices the triangles use (a stray vertex would be a free node)
    used, faces = np.unique(f, return_inverse=True)
    return TriMesh(v[used] * float(scale), faces.reshape(-1, 3)), None


def _design_of(path, scale) -> TriMesh:
    """The checked design mesh; ParameterError("file") with the problem otherwise."""
    path = _regular_file(str(path), path)
    info = os.stat(path)
    mesh, problem = _design(path, info.st_mtime_ns, info.st_size, float(scale))
    if problem is not None:
        raise ParameterError("file", f"mesh file {path} {problem}")
    # copies: the cached arrays must not change under a caller that edits its mesh
    return TriMesh(mesh.vertices.copy(), mesh.faces.copy())


def shape_of(mesh: TriMesh) -> dict:
    """The Bag fields a mesh gives: center (volume centroid), radius (2 V / A) and
    mesh_size (mean edge length), m."""
    v, f = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    origin = v.mean(axis=0)  # tetrahedra from a point near the surface: fewer digits lost
    t = v[f] - origin
    vol6 = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2]))
    volume = vol6.sum() / 6.0
    centroid = origin + (vol6[:, None] * t.sum(axis=1)).sum(axis=0) / (24.0 * volume)
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum()
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    mean_edge = float(np.linalg.norm(v[edges[:, 0]] - v[edges[:, 1]], axis=1).mean())
    return dict(center=tuple(float(c) for c in centroid), radius=float(2.0 * volume / area),
                mesh_size=mean_edge)  # fmt: skip


def read(t) -> dict:
    name = t.string("file", max_chars=4096)  # a path; the file system has its own limits
    path = _regular_file(name, t.file.parent / name)
    scale = t.number("scale", default=1.0, gt=0.0, ge=MESH_SCALE[0], le=MESH_SCALE[1])
    tm = _trimesh(path)
    if len(getattr(tm, "faces", ())) == 0:
        raise ParameterError("file", f"mesh file {path} holds no triangles")
    t.check_extent("scale", np.asarray(tm.bounds, float) * scale, f"mesh file {path} scaled")
    mesh = _design_of(path, scale)
    return dict(file=path, scale=scale, **shape_of(mesh))


def mesh(bag) -> TriMesh:
    if bag.file is None:
        raise ValueError(f"mesh bag {bag.name!r} needs a file")
    try:
        return _design_of(bag.file, bag.scale)
    except ParameterError as err:
        raise ValueError(str(err)) from None


def unsigned_distance(mesh: TriMesh, points) -> np.ndarray:
    """(n,) m: the exact distance from each point to the nearest triangle of `mesh`.

    The nearest centroid bounds it from above (d_c); a triangle lies within `reach` of
    its centroid, so only triangles whose centroids are within d_c + reach can be
    nearer, and only those are measured.
    """
    tri = np.asarray(mesh.triangles, float)
    centroids = tri.mean(axis=1)
    reach = float(np.linalg.norm(tri - centroids[:, None, :], axis=2).max())
    tree = cKDTree(centroids)
    p = np.asarray(points, float).reshape(-1, 3)
    d_c, _ = tree.query(p)
    out = np.full(len(p), np.inf)
    cand = tree.query_ball_point(p, d_c + reach + 1e-12)
    pi = np.repeat(np.arange(len(p)), [len(c) for c in cand])
    ti = np.fromiter((j for c in cand for j in c), np.int64, count=len(pi))
    for s in range(0, len(pi), _PAIR_BLOCK):
        a, b = pi[s : s + _PAIR_BLOCK], ti[s : s + _PAIR_BLOCK]
        q = p[a]
        d = np.linalg.norm(trimesh.triangles.closest_point(tri[b], q) - q, axis=1)
        np.minimum.at(out, a, d)
    return out


def signed_distance(bag, points) -> np.ndarray:
    m = mesh(bag)
    p = np.asarray(points, float).reshape(-1, 3)
    d = unsigned_distance(m, p)
    flat = np.asarray(m.vertices, float)
    lo, hi = flat.min(axis=0), flat.max(axis=0)
    near = np.all((p >= lo - BOX_MARGIN) & (p <= hi + BOX_MARGIN), axis=1)
    sign = np.ones(len(p))
    if near.any():
        inside = winding_number(np.asarray(m.triangles, float), p[near]) > 0.5
        sign[np.flatnonzero(near)[inside]] = -1.0
    return sign * d


def estimate(bag) -> float:
    if bag.file is None:
        raise ValueError(f"mesh bag {bag.name!r} needs a file")
    return float(len(_trimesh(bag.file).faces))


KIND = BagKind(
    name="mesh", keys=("file", "scale"), read=read, mesh=mesh,
    signed_distance=signed_distance, estimate=estimate, generated=False,
)  # fmt: skip
