"""Triangle meshes of the primitive shapes: box, cylinder with flat ends, sphere.

Every vertex lies on the exact surface, so the faceting error (volume, area,
centroid) is O(h^2) in the edge length h. Faces are counter-clockwise seen
from outside (outward normals). Pure numpy.

Cylinder (bags and cylinder hulls): n points per ring, n = ceil(2 pi r / h);
rings along the barrel spaced ~ (sqrt(3)/2) (2 pi r / n) and staggered by half
a step, which makes near-equilateral barrel triangles; each flat end is a
centre point and concentric rings (ring j of K has ~ n j / K points), zipped
ring to ring, so end triangles are near-equilateral too (no fan slivers).
Sphere: geodesic icosphere of frequency f (each icosahedron face cut into f^2
triangles, vertices projected on the sphere), f = ceil(1.1 r / h).
Box: a structured grid on each face, ceil(L / h) divisions per side.
"""

from __future__ import annotations

import math

import numpy as np

from eqsolve.geometry.mesh import TriMesh

SQRT3_2 = math.sqrt(3.0) / 2.0


# --- validation ---------------------------------------------------------------


def positive(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not (v > 0.0 and math.isfinite(v)):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return v


def vec3(name, value):
    try:
        a = np.asarray(value, float).reshape(3)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be three numbers, got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return a


def unit_axis(value):
    a = vec3("axis", value)
    n = float(np.linalg.norm(a))
    if not n > 0.0:
        raise ValueError(f"axis {list(a)} is the zero vector")
    return a / n


# --- triangle counts, estimated before meshing ---------------------------------
# Closed forms of the meshers below, in floats, so that an absurd size gives a huge
# number instead of an exhausted memory. They count what the mesher would make to
# within a few per cent (tests/test_geometry_meshes.py compares them with the meshes).


def _fceil(x: float) -> float:
    return float(math.ceil(x)) if x < 1e15 else float(x)


def cylinder_triangles(radius, length, h) -> float:
    """About how many triangles cylinder_mesh(., ., radius, length, h) makes."""
    r, L, h = positive("radius", radius), positive("length", length), positive("mesh_size", h)
    n = max(8.0, _fceil(2 * math.pi * r / h))
    ring = SQRT3_2 * 2 * r * math.sin(math.pi / n)  # the barrel's ring spacing
    m = max(1.0, round(L / ring) if L / ring < 1e15 else L / ring)
    k = max(1.0, round(r / ring) if r / ring < 1e15 else r / ring)
    return 2.0 * n * m + 2.0 * n * k


def sphere_triangles(radius, h) -> float:
    """How many triangles sphere_mesh(., radius, h) makes: 20 f^2."""
    r, h = positive("radius", radius), positive("mesh_size", h)
    f = max(1.0, _fceil(1.1 * r / h))
    return 20.0 * f * f


def box_triangles(size, h) -> float:
    """How many triangles box_mesh(., size, h) makes: two per grid square of each face."""
    s = [positive(f"size[{i}]", x) for i, x in enumerate(vec3("size", size))]
    h = positive("mesh_size", h)
    n = [max(1.0, _fceil(x / h)) for x in s]
    return 4.0 * (n[0] * n[1] + n[1] * n[2] + n[0] * n[2])


# --- small mesh utilities -----------------------------------------------------


def merge_vertices(vertices, faces, tol):
    """Merge vertices closer than about tol (grid snapping); drop collapsed faces."""
    key = np.round(np.asarray(vertices, float) / tol).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    v = np.asarray(vertices, float)[first]
    f = inverse[np.asarray(faces)]
    ok = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    return v, f[ok]


def orient_convex(vertices, faces, center):
    """Flip faces whose normal points towards `center` (valid for star-shaped surfaces)."""
    tri = vertices[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    out = np.einsum("ij,ij->i", n, tri.mean(axis=1) - np.asarray(center, float))
    f = faces.copy()
    flip = out < 0
    f[flip] = f[flip][:, [0, 2, 1]]
    return f


def _perpendicular_frame(axis):
    """Two unit vectors e1, e2 with (e1, e2, axis) right-handed and orthonormal."""
    a = unit_axis(axis)
    helper = np.array([0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(helper, a)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    return e1, e2


def _zip_rings(ia, angles_a, ib, angles_b):
    """Triangulate the band between two closed rings of points (indices, angles)."""
    ia, ib = list(ia), list(ib)
    a = np.mod(np.asarray(angles_a, float), 2 * np.pi)
    b = np.mod(np.asarray(angles_b, float), 2 * np.pi)
    oa, ob = np.argsort(a), np.argsort(b)
    ia = [ia[i] for i in oa]
    ib = [ib[i] for i in ob]
    a, b = a[oa], b[ob]
    # unwrap ring b so that it starts at the point nearest a[0]
    d = np.abs(np.angle(np.exp(1j * (b - a[0]))))
    j0 = int(np.argmin(d))
    ib = ib[j0:] + ib[:j0]
    b = np.concatenate([b[j0:], b[:j0] + 2 * np.pi])
    b = b - 2 * np.pi * np.floor((b[0] - a[0] + np.pi) / (2 * np.pi))
    na, nb = len(ia), len(ib)
    aa = np.concatenate([a, [a[0] + 2 * np.pi]])
    bb = np.concatenate([b, [b[0] + 2 * np.pi]])
    tris = []
    i = j = 0
    while i < na or j < nb:
        if j >= nb or (i < na and aa[i + 1] <= bb[j + 1]):
            tris.append((ia[i % na], ia[(i + 1) % na], ib[j % nb]))
            i += 1
        else:
            tris.append((ia[i % na], ib[(j + 1) % nb], ib[j % nb]))
            j += 1
    return tris


# --- shapes -------------------------------------------------------------------


def cylinder_mesh(center, axis, radius, length, h) -> TriMesh:
    """Closed cylinder with flat ends; vertices on the exact surface.

    center (3,) m, axis (3,) direction, radius m, length m (overall), h target
    edge length m. See the module docstring for the layout.
    """
    c = vec3("center", center)
    a = unit_axis(axis)
    r, L, h = positive("radius", radius), positive("length", length), positive("mesh_size", h)
    e1, e2 = _perpendicular_frame(a)
    n = max(8, int(math.ceil(2 * math.pi * r / h)))
    step = 2 * math.pi / n
    m = max(1, int(round(L / (SQRT3_2 * 2 * r * math.sin(step / 2)))))
    verts = []
    rings = []  # (indices, angles) of every barrel ring
    for i in range(m + 1):
        ang = step * (np.arange(n) + 0.5 * (i % 2))
        u = -0.5 * L + L * i / m
        pts = c + u * a + r * (np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2)
        start = sum(len(v) for v in verts)
        idx = np.arange(start, start + n)
        verts.append(pts)
        rings.append((idx, ang))
    faces = []
    for i in range(m):
        faces += _zip_rings(*rings[i], *rings[i + 1])
    # flat ends: concentric rings down to a centre point
    K = max(1, int(round(r / (SQRT3_2 * 2 * r * math.sin(step / 2)))))
    for end, u in ((0, -0.5 * L), (m, 0.5 * L)):
        outer = rings[end]
        for j in range(K - 1, -1, -1):
            start = sum(len(v) for v in verts)
            if j == 0:
                verts.append((c + u * a)[None, :])
                centre = start
                idx, ang = outer
                for t in range(len(idx)):
                    faces.append((idx[t], idx[(t + 1) % len(idx)], centre))
                break
            nj = max(6, int(round(n * j / K)))
            ang = 2 * math.pi * (np.arange(nj) + 0.5 * (j % 2)) / nj
            rj = r * j / K
            pts = c + u * a + rj * (np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2)
            idx = np.arange(start, start + nj)
            verts.append(pts)
            faces += _zip_rings(*outer, idx, ang)
            outer = (idx, ang)
    v = np.concatenate(verts)
    f = orient_convex(v, np.asarray(faces, np.int64), c)
    return TriMesh(v, f)


def _icosahedron():
    t = (1.0 + math.sqrt(5.0)) / 2.0
    v = np.array(
        [
            [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
            [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
            [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1],
        ],
        float,
    )  # fmt: skip
    f = np.array(
        [
            [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
            [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
            [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
            [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
        ],
        np.int64,
    )  # fmt: skip
    return v / np.linalg.norm(v, axis=1)[:, None], f


def sphere_mesh(center, radius, h) -> TriMesh:
    """Geodesic icosphere, vertices on the sphere; f = ceil(1.1 r / h)."""
    c = vec3("center", center)
    r, h = positive("radius", radius), positive("mesh_size", h)
    freq = max(1, int(math.ceil(1.1 * r / h)))
    iv, ifc = _icosahedron()
    # barycentric lattice of one face: points (i, j) with i + j <= f
    lat = [(i, j) for i in range(freq + 1) for j in range(freq + 1 - i)]
    lid = {p: k for k, p in enumerate(lat)}
    w = np.array([(freq - i - j, i, j) for i, j in lat], float) / freq
    tri_local = []
    for i in range(freq):
        for j in range(freq - i):
            tri_local.append((lid[(i, j)], lid[(i + 1, j)], lid[(i, j + 1)]))
            if i + j < freq - 1:
                tri_local.append((lid[(i + 1, j)], lid[(i + 1, j + 1)], lid[(i, j + 1)]))
    tri_local = np.asarray(tri_local, np.int64)
    pts = (w @ iv[ifc].reshape(20, 3, 3).transpose(1, 0, 2).reshape(3, -1)).reshape(len(w), 20, 3)
    pts = pts.transpose(1, 0, 2).reshape(-1, 3)
    faces = (tri_local[None, :, :] + len(w) * np.arange(20)[:, None, None]).reshape(-1, 3)
    pts /= np.linalg.norm(pts, axis=1)[:, None]
    v, f = merge_vertices(pts, faces, 1e-9)
    v = v / np.linalg.norm(v, axis=1)[:, None]
    v = c + r * v
    return TriMesh(v, orient_convex(v, f, c))


def box_mesh(center, size, h) -> TriMesh:
    """Axis-aligned box, a structured triangle grid on each face."""
    c = vec3("center", center)
    s = np.array([positive(f"size[{i}]", x) for i, x in enumerate(vec3("size", size))])
    h = positive("mesh_size", h)
    nd = [max(1, int(math.ceil(s[i] / h))) for i in range(3)]
    grids = [np.linspace(-0.5 * s[i], 0.5 * s[i], nd[i] + 1) for i in range(3)]
    verts, faces = [], []
    base = 0
    for ax in range(3):
        u, w = [i for i in range(3) if i != ax]
        gu, gw = np.meshgrid(grids[u], grids[w], indexing="ij")
        nu, nw = gu.shape
        ids = np.arange(nu * nw).reshape(nu, nw)
        a, b = ids[:-1, :-1].ravel(), ids[1:, :-1].ravel()
        cc, d = ids[1:, 1:].ravel(), ids[:-1, 1:].ravel()
        quad = np.concatenate([np.stack([a, b, cc], 1), np.stack([a, cc, d], 1)])
        for sign in (-1.0, 1.0):
            p = np.zeros((nu * nw, 3))
            p[:, ax] = sign * 0.5 * s[ax]
            p[:, u], p[:, w] = gu.ravel(), gw.ravel()
            verts.append(p)
            faces.append(quad + base)
            base += nu * nw
    v, f = merge_vertices(np.concatenate(verts), np.concatenate(faces), 1e-9 * float(s.max()))
    v = v + c
    return TriMesh(v, orient_convex(v, f, c))
