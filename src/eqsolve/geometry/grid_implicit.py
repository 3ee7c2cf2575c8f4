"""A C2 implicit description of a closed triangle mesh: a saturated signed distance on a
narrow band of a regular grid, interpolated by tensor-product cubic B-splines.

The contact constraints need phi(p) < 0 inside, > 0 outside, about the signed distance
near the surface, with exact first and second derivatives (IPOPT's Hessian). A mesh
from CAD has no formula, so phi is sampled:

1. the exact signed distance d of the mesh (closest point on its triangles, libigl's
   AABB tree; the sign from the angle-weighted pseudonormal, exact for the closed,
   consistently oriented meshes eqsolve accepts) at the nodes of a regular grid of
   spacing h, computed only in the narrow band of bricks (B^3 nodes) that come
   within D + h of a triangle's bounding box; the bricks off the band are inside or
   outside by region (one generalised winding number per connected region);
2. saturated, f = D q(d / D), q'(t) = (1 - t^4)^2, q(t) = t - 2 t^5 / 5 + t^9 / 9 for
   |t| <= 1 and q(+-1) = +-32/45 beyond: q(0) = 0, q'(0) = 1 and the next three
   derivatives vanish at 0 (f is d to O(d^5) near the surface, so the spline
   interpolates it there as well as it would d), and q', q'' vanish at |t| = 1, so f
   is C2, keeps the zero level and the unit slope of d at the surface exactly, and is
   a constant +-32 D / 45 away from it (the bricks outside the band store nothing);
3. turned into B-spline coefficients c = f - (1/6) sum_k delta_k^2 f (delta_k^2 the
   second difference along axis k): the uniform cubic B-spline through c then
   reproduces f at the nodes to O(h^4) instead of the O(h^2) of using f itself, whose
   bias shifts the zero level of a surface of radius R by about h^2 / (6 R).

phi is the spline: C2 everywhere, exact derivatives to any order by differentiating
the basis. Its error against the mesh's own distance is that of cubic interpolation of
d where d is smooth, and near a facet edge or a sharp corner, where d is not smooth
on the scale of h, the spline rounds the edge over about h (docs/own-aircraft.md gives
the measured figures and the default h).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

#: Nodes per side of a brick of the narrow band.
BRICK = 2
#: Saturation distance D in grid spacings.
BAND_SPACINGS = 4.0
#: q(1): the saturated value of f / D.
Q_SAT = 32.0 / 45.0
#: Evaluated in chunks of this many points (bounded memory for (n, 4, 4, 4) gathers).
_CHUNK = 20_000
#: Distance queries per thread below which one thread does them all.
_PARALLEL_BATCH = 50_000


def saturate(d, D):
    """f = D q(d / D) (module docstring): the C2 saturation of a signed distance."""
    t = np.clip(np.asarray(d, float) / D, -1.0, 1.0)
    t4 = t**4
    return D * t * (1.0 - 0.4 * t4 + t4 * t4 / 9.0)


@dataclass(frozen=True)
class GridImplicit:
    """The spline phi of a mesh: origin (3,) m of node (0, 0, 0), spacing h (m), band D
    (m), brick table (nb_x, nb_y, nb_z) int32 of block numbers (0: all +F outside,
    1: all -F inside, >= 2: a stored block), blocks (n_blocks, BRICK^3) of coefficients.
    """

    origin: np.ndarray
    h: float
    band: float
    table: np.ndarray
    blocks: np.ndarray

    @property
    def n_nodes(self) -> np.ndarray:
        return np.asarray(self.table.shape) * BRICK

    @property
    def stored_nodes(self) -> int:
        return int((self.blocks.shape[0] - 2) * BRICK**3)

    def evaluate(self, points, order: int = 2):
        """phi (n,) m; with order >= 1 also grad (n, 3); with order 2 also the Hessian
        (n, 3, 3) 1/m, of the spline at points (n, 3) m."""
        p = np.asarray(points, float).reshape(-1, 3)
        bad = ~np.isfinite(p).all(axis=1)
        if bad.any():  # a diverged iterate: NaN out, as a closed-form phi would give
            p = np.where(bad[:, None], self.origin, p)
        n = len(p)
        phi = np.empty(n)
        grad = np.empty((n, 3)) if order >= 1 else None
        hess = np.empty((n, 3, 3)) if order >= 2 else None
        for a in range(0, n, _CHUNK):
            b = min(a + _CHUNK, n)
            out = self._evaluate(p[a:b], order)
            phi[a:b] = out[0]
            if order >= 1:
                grad[a:b] = out[1]
            if order >= 2:
                hess[a:b] = out[2]
        if bad.any():
            phi[bad] = np.nan
            for arr in (grad, hess):
                if arr is not None:
                    arr[bad] = np.nan
        if order == 0:
            return phi
        if order == 1:
            return phi, grad
        return phi, grad, hess

    def __call__(self, points):
        return self.evaluate(points, order=0)

    def _evaluate(self, p, order):
        N = self.n_nodes
        t = (p - self.origin) / self.h
        # Outside [1, N - 3) every node of the stencil is in an outside brick (the
        # grid's margin), so the spline is the constant there: clamping is exact.
        t = np.clip(t, 1.0, N - 3.0 - 1e-9)
        i = np.floor(t).astype(np.int64)
        # A stencil (nodes i-1 .. i+2 on each axis) spans at most two bricks a side:
        # where all eight corner bricks are the same constant block, so is the spline
        # (most of a bag's nodes, away from the hull), and only the rest is evaluated.
        lo, hi = (i - 1) // BRICK, (i + 2) // BRICK
        corners = [self.table[a[:, 0], b[:, 1], c[:, 2]]
                   for a in (lo, hi) for b in (lo, hi) for c in (lo, hi)]
        first = corners[0]
        const = first < 2
        for other in corners[1:]:
            const &= other == first
        n = len(p)
        phi = np.where(first == 1, -1.0, 1.0) * self.band * Q_SAT
        grad = np.zeros((n, 3)) if order >= 1 else None
        hess = np.zeros((n, 3, 3)) if order >= 2 else None
        live = np.flatnonzero(~const)
        if len(live):
            out = self._spline(t[live], i[live], order)
            phi[live] = out[0]
            if order >= 1:
                grad[live] = out[1]
            if order >= 2:
                hess[live] = out[2]
        return (phi, grad, hess)[: order + 1]

    def _spline(self, t, i, order):
        u = t - i
        nodes = i[:, :, None] + np.arange(-1, 3)[None, None, :]  # (n, 3, 4)
        brick, local = np.divmod(nodes, BRICK)
        blk = self.table[brick[:, 0, :, None, None], brick[:, 1, None, :, None],
                         brick[:, 2, None, None, :]]
        loc = (local[:, 0, :, None, None] * BRICK + local[:, 1, None, :, None]) * BRICK \
            + local[:, 2, None, None, :]
        c = self.blocks.reshape(-1)[blk.astype(np.int64) * BRICK**3 + loc]  # (n, 4, 4, 4)
        w = _basis(u, order)  # w[k][axis]: (n, 4), k-th derivative in t
        inv_h = 1.0 / self.h

        def contract(kx, ky, kz):
            cz = np.einsum("nabc,nc->nab", c, w[kz][2])
            cy = np.einsum("nab,nb->na", cz, w[ky][1])
            return np.einsum("na,na->n", cy, w[kx][0])

        phi = contract(0, 0, 0)
        if order == 0:
            return (phi,)
        grad = np.stack([contract(1, 0, 0), contract(0, 1, 0), contract(0, 0, 1)], -1) * inv_h
        if order == 1:
            return phi, grad
        hess = np.empty((len(t), 3, 3))
        for r, s in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)):
            k = [0, 0, 0]
            k[r] += 1
            k[s] += 1
            hess[:, r, s] = hess[:, s, r] = contract(*k) * inv_h * inv_h
        return phi, grad, hess

    def arrays(self) -> dict:
        """The arrays that define it (for the disk cache)."""
        return dict(origin=self.origin, h=np.float64(self.h), band=np.float64(self.band),
                    table=self.table, blocks=self.blocks)

    @classmethod
    def from_arrays(cls, a) -> "GridImplicit":
        return cls(np.asarray(a["origin"], float), float(a["h"]), float(a["band"]),
                   np.asarray(a["table"], np.int32), np.asarray(a["blocks"], float))


def _basis(u, order):
    """Uniform cubic B-spline weights of the four nodes i-1..i+2 at u in [0, 1) of cell
    i, and their first and second derivatives in u: [w, w', w''][k] is (n, 3, 4) read
    as w[k][:, axis] via w[k][axis] below."""
    u2, u3 = u * u, u * u * u
    w0 = np.stack([(1 - u) ** 3, 3 * u3 - 6 * u2 + 4, -3 * u3 + 3 * u2 + 3 * u + 1, u3],
                  -1) / 6.0
    out = [w0]
    if order >= 1:
        out.append(np.stack([-(1 - u) ** 2, 3 * u2 - 4 * u, -3 * u2 + 2 * u + 1, u2], -1) / 2.0)
    if order >= 2:
        out.append(np.stack([1 - u, 3 * u - 2, 1 - 3 * u, u], -1))
    return [[wk[:, 0], wk[:, 1], wk[:, 2]] for wk in out]


def signed_distance(vertices, faces, points, sign: str = "pseudonormal") -> np.ndarray:
    """Exact distance to the closest point of the triangles, m, < 0 inside; libigl's AABB
    tree. sign "pseudonormal": from the angle-weighted normal at the closest feature,
    exact for a closed, consistently oriented mesh (what eqsolve accepts); "winding":
    from the fast generalised winding number (robust to holes, about twice the cost)."""
    import igl

    P = np.ascontiguousarray(points, float).reshape(-1, 3)
    if len(P) == 0:
        return np.zeros(0)
    kind = (igl.SIGNED_DISTANCE_TYPE_PSEUDONORMAL if sign == "pseudonormal"
            else igl.SIGNED_DISTANCE_TYPE_FAST_WINDING_NUMBER)
    V = np.ascontiguousarray(vertices, float)
    F = np.ascontiguousarray(faces, np.int64)

    def query(chunk):
        return np.asarray(igl.signed_distance(chunk, V, F, sign_type=kind)[0], float)

    # libigl's query is serial and releases the GIL: large batches go to one thread a
    # core (each builds its own tree, a small cost against the queries).
    n = min(os.cpu_count() or 1, 4, len(P) // _PARALLEL_BATCH)
    if n <= 1:
        return query(P)
    with ThreadPoolExecutor(n) as pool:
        return np.concatenate(list(pool.map(query, np.array_split(P, n))))


def _band_bricks(tri, origin, h, nb, reach):
    """(nb) bool: a conservative band of bricks, every node of the others farther than
    `reach` (m) from the surface: the bricks a triangle's bounding box touches, dilated
    by `reach` rounded up to whole bricks."""
    from scipy import ndimage

    size = BRICK * h
    lo = np.clip(np.floor((tri.min(axis=1) - origin) / size).astype(np.int64), 0, nb - 1)
    hi = np.clip(np.floor((tri.max(axis=1) - origin) / size).astype(np.int64), 0, nb - 1)
    span = hi - lo
    mark = np.zeros(tuple(nb), bool)
    for dx in range(int(span[:, 0].max()) + 1):
        for dy in range(int(span[:, 1].max()) + 1):
            for dz in range(int(span[:, 2].max()) + 1):
                ok = (span[:, 0] >= dx) & (span[:, 1] >= dy) & (span[:, 2] >= dz)
                mark[lo[ok, 0] + dx, lo[ok, 1] + dy, lo[ok, 2] + dz] = True
    r = int(np.ceil(reach / size))
    return ndimage.maximum_filter(mark, size=2 * r + 1, mode="constant", cval=False)


def _outside_sign(active, centres_of, vertices, faces):
    """(nb) int32 of 0 (outside) or 1 (inside) for the bricks off the band: each
    connected region of them is wholly on one side of the closed surface (the band
    separates the sides), so one winding-number query per region decides it."""
    from scipy import ndimage

    labels, n = ndimage.label(~active)
    side = np.zeros(n + 1, np.int32)
    if n:
        first = ndimage.minimum_position(np.arange(labels.size).reshape(labels.shape),
                                         labels, np.arange(1, n + 1))
        probe = centres_of(np.asarray(first, np.int64).reshape(-1, 3))
        d = signed_distance(vertices, faces, probe, sign="winding")
        side[1:] = (d < 0).astype(np.int32)
    return side[labels]


def build_grid_implicit(vertices, faces, h: float, band: float | None = None) -> GridImplicit:
    """The GridImplicit of a closed, outward mesh (vertices (n, 3) m, faces (m, 3)) at grid
    spacing h (m); band: the saturation distance D (default BAND_SPACINGS h)."""
    V = np.asarray(vertices, float)
    Fc = np.asarray(faces, np.int64)
    h = float(h)
    D = float(band) if band is not None else BAND_SPACINGS * h
    lo, hi = V.min(axis=0), V.max(axis=0)
    # Off-band bricks all round: the stencil of a clamped point sees constants only.
    margin = D + 2.0 * h + 2.0 * BRICK * h
    origin = lo - margin
    nb = np.ceil((hi - lo + 2.0 * margin) / (BRICK * h)).astype(int) + 1
    # The band: every brick with a node within D + h of the surface. The nodes of the
    # others and their neighbours are then all saturated, so their coefficients are
    # the constant +-F exactly (f - lap f / 6 with a constant f).
    active = _band_bricks(V[Fc], origin, h, nb, D + h)

    def centres_of(b):
        return origin + (b * BRICK + 0.5 * (BRICK - 1)) * h

    # Trim the band: a brick whose centre is farther than D + h + its half diagonal
    # from the surface has no node within D + h (one query per brick, 1/64 of a node's).
    half_diag = 0.5 * np.sqrt(3.0) * (BRICK - 1) * h
    cand = np.argwhere(active)
    d_c = signed_distance(V, Fc, centres_of(cand))
    far = np.abs(d_c) >= D + h + half_diag
    active[tuple(cand[far].T)] = False
    table = _outside_sign(active, centres_of, V, Fc)
    act_b = np.argwhere(active)
    n_act = len(act_b)
    table[active] = 2 + np.arange(n_act, dtype=np.int32)
    # Exact distances at the band's nodes, saturated: f in blocks like the coefficients.
    off = np.stack(np.meshgrid(*[np.arange(BRICK)] * 3, indexing="ij"), -1).reshape(-1, 3)
    nodes = (act_b[:, None, :] * BRICK + off[None, :, :]).reshape(-1, 3)  # block order
    F = D * Q_SAT
    f_blocks = np.empty((n_act + 2, BRICK**3))
    f_blocks[0], f_blocks[1] = F, -F
    f_blocks[2:] = saturate(signed_distance(V, Fc, origin + nodes * h), D).reshape(n_act, -1)
    # The six neighbours' f: in the band, from its blocks; off it, the constant of the
    # brick (every node there is saturated).
    lap = -6.0 * f_blocks[2:].reshape(-1)
    Ntot = nb * BRICK
    for axis in range(3):
        for step in (-1, 1):
            nbr = nodes.copy()
            nbr[:, axis] = np.clip(nbr[:, axis] + step, 0, Ntot[axis] - 1)
            brick, local = np.divmod(nbr, BRICK)
            blk = table[brick[:, 0], brick[:, 1], brick[:, 2]].astype(np.int64)
            loc = (local[:, 0] * BRICK + local[:, 1]) * BRICK + local[:, 2]
            lap += f_blocks.reshape(-1)[blk * BRICK**3 + loc]
    blocks = f_blocks.copy()
    blocks[2:] -= lap.reshape(n_act, -1) / 6.0
    return GridImplicit(origin, h, D, table.astype(np.int32), blocks)
