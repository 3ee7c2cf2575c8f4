"""Triangle mesh of the zero set of an implicit function: marching tetrahedra.

1. Sample phi on a regular grid (spacing <= h) over the box [lo - h, hi + h].
2. Split every cube into the six Kuhn tetrahedra around its main diagonal (the
   split of each cube face is the same from both sides, so the surface is
   closed) and cut each tetrahedron that changes sign by one triangle or a
   quad (two triangles). A vertex is identified by the grid edge it lies on,
   so neighbouring tetrahedra share it: the surface is watertight by
   construction. Orientation: normal from the negative (inside) corners to the
   positive ones, i.e. outward.
3. Project every vertex onto phi = 0 by Newton steps along grad phi
   (central differences), so mesh vertices lie on the implicit surface.
4. Collapse edges shorter than `collapse * h` (the slivers marching
   tetrahedra makes where the surface passes near a grid node), merging each
   cluster of short edges into one vertex, re-project, drop the faces that
   degenerated, and check that every edge is shared by exactly two faces with
   opposite orientation; if the collapse broke that, it is retried with a
   smaller threshold, and finally without collapsing.

Vectorised numpy: a fuselage at h = 0.05 m takes a fraction of a second.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from eqsolve.geometry.mesh import TriMesh

# corner offsets (bit 0: x, bit 1: y, bit 2: z) of the six Kuhn tetrahedra
_KUHN = np.array(
    [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]]
)
_EDGES = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]


def _edge_id(a, b):
    return _EDGES.index((min(a, b), max(a, b)))


def _case_table():
    """(16, 2, 3) local edge indices of the triangles of each sign case, -1 = none."""
    table = -np.ones((16, 2, 3), np.int64)
    for code in range(1, 15):
        inside = [i for i in range(4) if code >> i & 1]
        outside = [i for i in range(4) if not code >> i & 1]
        if len(inside) in (1, 3):
            lone = inside[0] if len(inside) == 1 else outside[0]
            others = [i for i in range(4) if i != lone]
            table[code, 0] = [_edge_id(lone, o) for o in others]
        else:
            i, j = inside
            k, m = outside
            quad = [_edge_id(i, k), _edge_id(i, m), _edge_id(j, m), _edge_id(j, k)]
            table[code, 0] = [quad[0], quad[1], quad[2]]
            table[code, 1] = [quad[0], quad[2], quad[3]]
    return table


_TABLE = _case_table()


def _gradient(fn, p, step):
    g = np.empty_like(p)
    for i in range(3):
        e = np.zeros(3)
        e[i] = step
        g[:, i] = (fn(p + e) - fn(p - e)) / (2 * step)
    return g


def project(fn, p, iters=4, step=1e-6):
    """Newton steps p <- p - phi grad / |grad|^2 towards phi = 0; (n, 3) m."""
    p = np.array(p, float)
    for _ in range(iters):
        f = fn(p)
        g = _gradient(fn, p, step)
        gg = np.maximum(np.einsum("ij,ij->i", g, g), 1e-12)
        p -= (f / gg)[:, None] * g
    return p


def _raw(fn, lo, hi, h):
    lo = np.asarray(lo, float) - h
    hi = np.asarray(hi, float) + h
    n = np.maximum(np.ceil((hi - lo) / h).astype(int) + 1, 2)
    axes = [np.linspace(lo[i], hi[i], n[i]) for i in range(3)]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    F = np.asarray(fn(pts), float)
    F = np.where(F == 0.0, 1e-12 * h, F)  # a node exactly on the surface counts as outside
    Fg = F.reshape(n)
    # cubes that change sign
    cmin = np.full(n - 1, np.inf)
    cmax = np.full(n - 1, -np.inf)
    for c in range(8):
        dx, dy, dz = c & 1, c >> 1 & 1, c >> 2 & 1
        sub = Fg[dx : n[0] - 1 + dx, dy : n[1] - 1 + dy, dz : n[2] - 1 + dz]
        cmin = np.minimum(cmin, sub)
        cmax = np.maximum(cmax, sub)
    ci, cj, ck = np.nonzero((cmin < 0) & (cmax > 0))
    base = (ci * n[1] + cj) * n[2] + ck
    offs = np.array([((c & 1) * n[1] + (c >> 1 & 1)) * n[2] + (c >> 2 & 1) for c in range(8)])
    tets = (base[:, None, None] + offs[_KUHN][None, :, :]).reshape(-1, 4)
    inside = F[tets] < 0
    code = (inside * (1 << np.arange(4))).sum(1)
    keep = (code > 0) & (code < 15)
    tets, code, inside = tets[keep], code[keep], inside[keep]
    ea = np.array([e[0] for e in _EDGES])
    eb = np.array([e[1] for e in _EDGES])
    ga, gb = tets[:, ea], tets[:, eb]  # (nt, 6) global node ids of each local edge
    lo_id, hi_id = np.minimum(ga, gb), np.maximum(ga, gb)
    keys = lo_id.astype(np.int64) * len(F) + hi_id
    tris_local = _TABLE[code]  # (nt, 2, 3)
    valid = tris_local[:, :, 0] >= 0
    t_idx, s_idx = np.nonzero(valid)
    loc = tris_local[t_idx, s_idx]  # (m, 3) local edges
    tri_keys = keys[t_idx[:, None], loc]
    uk, inv = np.unique(tri_keys.ravel(), return_inverse=True)
    faces = inv.reshape(-1, 3)
    a_id, b_id = uk // len(F), uk % len(F)
    fa, fb = F[a_id], F[b_id]
    t = fa / (fa - fb)
    verts = pts[a_id] + t[:, None] * (pts[b_id] - pts[a_id])
    # outward orientation: normal towards the positive corners of the tetrahedron
    P = pts[tets[t_idx]]  # (m, 4, 3)
    ins = inside[t_idx][:, :, None]
    din = (P * ins).sum(1) / ins.sum(1)
    dout = (P * ~ins).sum(1) / (~ins).sum(1)
    tri = verts[faces]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", nrm, dout - din) < 0
    faces[flip] = faces[flip][:, [0, 2, 1]]
    return verts, faces


def is_closed_manifold(faces) -> bool:
    """Every directed edge once, and its reverse once: closed, consistently wound."""
    f = np.asarray(faces)
    if len(f) == 0:
        return False
    d = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    nv = int(f.max()) + 1
    key = d[:, 0].astype(np.int64) * nv + d[:, 1]
    rkey = d[:, 1].astype(np.int64) * nv + d[:, 0]
    uk, cnt = np.unique(key, return_counts=True)
    if np.any(cnt != 1):
        return False
    return bool(np.all(np.isin(rkey, uk)))


def _collapse(fn, verts, faces, tol):
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    ln = np.linalg.norm(verts[e[:, 0]] - verts[e[:, 1]], axis=1)
    short = e[ln < tol]
    n = len(verts)
    graph = coo_matrix((np.ones(len(short)), (short[:, 0], short[:, 1])), shape=(n, n))
    ncomp, label = connected_components(graph, directed=False)
    counts = np.bincount(label, minlength=ncomp)
    pos = np.zeros((ncomp, 3))
    np.add.at(pos, label, verts)
    pos /= counts[:, None]
    pos = project(fn, pos, iters=3)
    f = label[faces]
    ok = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    f = f[ok]
    # pairs of faces on the same three vertices (a zero-volume fin): drop both
    srt = np.sort(f, axis=1)
    _, inv, cnt = np.unique(srt, axis=0, return_inverse=True, return_counts=True)
    f = f[cnt[inv.reshape(-1)] == 1]
    used = np.unique(f)
    remap = -np.ones(ncomp, np.int64)
    remap[used] = np.arange(len(used))
    return pos[used], remap[f]


def contour(fn, lo, hi, h, collapse=0.25) -> TriMesh:
    """Closed outward mesh of {phi = 0} inside the box [lo, hi] (m), edge ~ h (m).

    fn : callable (n, 3) float m -> (n,) float, negative inside, ~ signed distance.
    The surface must lie strictly inside [lo, hi]. Raises RuntimeError if no
    closed manifold could be produced (a bug or an unresolved feature).
    """
    verts, faces = _raw(fn, lo, hi, h)
    verts = project(fn, verts)
    for tau in (collapse, 0.5 * collapse, 0.0):
        if tau > 0:
            v, f = _collapse(fn, verts, faces, tau * h)
        else:
            v, f = verts, faces
        if is_closed_manifold(f):
            return TriMesh(v, f)
    raise RuntimeError("marching tetrahedra did not give a closed manifold surface")


def _unique_edges(faces):
    """(edges (k, 2) sorted pairs, face_edge (m, 3) edge ids of edges 01, 12, 20)."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    e.sort(axis=1)
    edges, inv = np.unique(e, axis=0, return_inverse=True)
    return edges, inv.reshape(3, -1).T


def _split(faces, face_edge, marked, mid_id):
    """The faces with their marked edges bisected, and each new face's parent. One
    marked edge: the midpoint joined to the opposite corner (two triangles); two: the
    two midpoints joined and the quad left beside them cut from the corner between the
    whole edge and the first split one (three); three: four triangles. Winding is kept."""
    k = marked[face_edge].sum(axis=1)
    keep = np.flatnonzero(k == 0)
    out, parent = [faces[keep]], [keep]
    one = np.flatnonzero(k == 1)
    if len(one):
        j = np.argmax(marked[face_edge[one]], axis=1)  # which edge: 01, 12 or 20
        f = faces[one]
        a = f[np.arange(len(one)), j]
        b = f[np.arange(len(one)), (j + 1) % 3]
        c = f[np.arange(len(one)), (j + 2) % 3]
        m = mid_id[face_edge[one, j]]
        out += [np.stack([a, m, c], 1), np.stack([m, b, c], 1)]
        parent += [one, one]
    two = np.flatnonzero(k == 2)
    if len(two):
        r = np.arange(len(two))
        u = np.argmin(marked[face_edge[two]], axis=1)  # the whole edge: f[u] f[u+1]
        f = faces[two]
        # relabelled so that the whole edge is g2 g0 and the split ones g0 g1, g1 g2
        g0, g1, g2 = f[r, (u + 1) % 3], f[r, (u + 2) % 3], f[r, u]
        m01 = mid_id[face_edge[two, (u + 1) % 3]]
        m12 = mid_id[face_edge[two, (u + 2) % 3]]
        out += [np.stack([m01, g1, m12], 1), np.stack([g0, m01, m12], 1),
                np.stack([g0, m12, g2], 1)]
        parent += [two, two, two]
    three = np.flatnonzero(k == 3)
    if len(three):
        f = faces[three]
        m01, m12, m20 = (mid_id[face_edge[three, i]] for i in range(3))
        out += [np.stack([f[:, 0], m01, m20], 1), np.stack([m01, f[:, 1], m12], 1),
                np.stack([m20, m12, f[:, 2]], 1), np.stack([m01, m12, m20], 1)]
        parent += [three] * 4
    return np.concatenate(out), np.concatenate(parent)


def _normals(v, f):
    t = v[f]
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return n, t.mean(axis=1)


def refine_chordal(fn, mesh: TriMesh, tolerance: float, min_edge: float,
                   passes: int = 6) -> TriMesh:
    """The mesh with its edges bisected where the facets depart from phi = 0 by more
    than `tolerance` (m), the new vertices projected onto the surface.

    A CAD system's STL export bounds the chord height, not the edge length: a uniform
    mesh of edge h leaves a sagitta of h^2 / (8 R) on a blend of radius R (about 4 mm
    for 25 mm facets on a 20 mm blend), which is the error of the hull's waterplane and,
    for a mesh read back from that file, of the contact surface. Here an edge is split
    when |phi| at its midpoint or at the centroid of a face it bounds exceeds the
    tolerance (phi is close to a signed distance near the surface, so |phi| is the
    facet's departure), while it is longer than `min_edge`, which bounds the work at a
    sharp crease whose sagitta no bisection removes. An edge is split for both its
    faces, so the surface stays closed and consistently wound; a split whose projected
    midpoint would fold a new face over (against the face it came from) is not made.
    """
    v, f = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    for _ in range(passes):
        edges, face_edge = _unique_edges(f)
        pa, pb = v[edges[:, 0]], v[edges[:, 1]]
        length = np.linalg.norm(pb - pa, axis=1)
        marked = np.abs(np.asarray(fn(0.5 * (pa + pb)), float)) > tolerance
        # a face whose centroid sags although its edges do not: split its longest edge
        sag = np.abs(np.asarray(fn(v[f].mean(axis=1)), float)) > tolerance
        longest = face_edge[np.arange(len(f)), np.argmax(length[face_edge], axis=1)]
        marked[longest[sag]] = True
        marked &= length > min_edge
        # only the edges to split are projected (Newton steps on phi are the cost)
        mid = np.zeros_like(pa)
        mid[marked] = project(fn, 0.5 * (pa[marked] + pb[marked]))
        n0, _ = _normals(v, f)
        while marked.any():
            mid_id = np.full(len(edges), -1, np.int64)
            mid_id[marked] = len(v) + np.arange(np.count_nonzero(marked))
            v_new = np.vstack([v, mid[marked]])
            f_new, parent = _split(f, face_edge, marked, mid_id)
            # where the surface turns faster than an edge resolves (a tight concave
            # corner), a projected midpoint can fold a new face over (it faces against
            # the face it came from): that edge is not split, its faces keep their
            # departure
            n, _ = _normals(v_new, f_new)
            bad = f_new[np.einsum("ij,ij->i", n, n0[parent]) <= 0.0]
            bad = bad[bad >= len(v)] - len(v)
            if not len(bad):
                break
            marked[np.flatnonzero(marked)[np.unique(bad)]] = False
        if not marked.any():
            break
        v, f = v_new, f_new
    return TriMesh(v, f)
