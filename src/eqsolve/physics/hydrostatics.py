"""Exact hydrostatics of closed triangulated surfaces in still water (numpy core).

Every function takes ``triangles : (m, 3, 3) float, m``: world coordinates of the
faces of one or several closed, outward-oriented surfaces concatenated (vertices
counter-clockwise seen from outside). The still water plane is z = 0, water
below. Nothing here does I/O or keeps state. The functions that take `wave` (a
physics.wave.Wave) integrate beneath that wave's surface instead (physics.wave).

Method (docs/theory-hydrostatics.md): the surface is clipped exactly at z = 0
(`clip_below`), and every quantity is a closed-surface integral over the wet
part whose integrand vanishes on the waterplane cap z = 0, so the cap is never
built. The integrands are polynomials of degree <= 2 on each flat triangle and
are integrated in closed form (barycentric monomial integrals), hence exactly.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from eqsolve.physics import wave as _wave

# --- tolerances (the only ones in this module) -------------------------------
#
# The waterline classification is exact: a vertex is wet iff z <= 0 (a vertex
# exactly on z = 0 counts as on the waterline). There is deliberately no snapping
# tolerance: snapping vertices "near" the plane moves the geometry and makes
# the integrals non-smooth in the pose (a fault seen in peer codes).
#
# ZERO_MEASURE_RTOL decides when a computed volume or waterplane area is "zero"
# (rounding noise, e.g. the waterplane area of a fully submerged body): a
# volume below ZERO_MEASURE_RTOL * L**3, or an area below ZERO_MEASURE_RTOL * L**2,
# with L the largest coordinate extent of the input triangles. Such a measure
# has no meaningful centroid; the centroid is then returned NaN-filled.
ZERO_MEASURE_RTOL = 1e-10


class Submerged(NamedTuple):
    """Hydrostatic properties of the part of the enclosed volume below z = 0.

    volume              : float, m^3, submerged volume V.
    centroid            : (3,) float, m, centre of buoyancy (world); NaN-filled
                          when the volume is zero (see ZERO_MEASURE_RTOL).
    potential_per_rho_g : float, m^4, integral of (-z) dV over the submerged
                          volume; the hydrostatic potential is rho g times it.
    waterplane_area     : float, m^2, area A_wp of the section by z = 0.
    waterplane_centroid : (2,) float, m, (x, y) centroid of the waterplane;
                          NaN-filled when the waterplane area is zero.
    i_xx                : float, m^4, integral of (y - yc)^2 dA over the
                          waterplane (transverse second moment, BM = i_xx / V).
    i_yy                : float, m^4, integral of (x - xc)^2 dA (longitudinal).
    i_xy                : float, m^4, integral of (x - xc)(y - yc) dA.
                          The three are 0.0 when the waterplane area is zero.
    """

    volume: float
    centroid: np.ndarray
    potential_per_rho_g: float
    waterplane_area: float
    waterplane_centroid: np.ndarray
    i_xx: float
    i_yy: float
    i_xy: float


# --- small helpers -----------------------------------------------------------


def _waved(wave) -> bool:
    """A wave of nonzero height: the integrals beneath it (physics.wave); height 0 is
    calm water and takes the calm-water path, bit for bit."""
    return wave is not None and not wave.calm


def _as_triangles(triangles) -> np.ndarray:
    tri = np.asarray(triangles, dtype=float)
    if tri.size == 0:
        return tri.reshape(0, 3, 3)
    if tri.ndim != 3 or tri.shape[1:] != (3, 3):
        raise ValueError(f"triangles must have shape (m, 3, 3), got {tri.shape}")
    return tri


def _extent(tri: np.ndarray) -> float:
    """Largest coordinate extent L of the triangles, m (0 for none)."""
    if len(tri) == 0:
        return 0.0
    pts = tri.reshape(-1, 3)
    return float(np.max(pts.max(axis=0) - pts.min(axis=0)))


def _area_vectors(tri: np.ndarray) -> np.ndarray:
    """(k, 3) area vectors n dA = (b - a) x (c - a) / 2 of the triangles, m^2."""
    return 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])


def _mean1(f: np.ndarray) -> np.ndarray:
    """Mean over each triangle of the linear interpolant of vertex values f (k, 3)."""
    return f.sum(axis=1) / 3.0


def _mean2(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Exact mean over each triangle of the product of two linear interpolants.

    f, g : (k, 3) vertex values. From the barycentric integrals
    mean(l_i l_j) = (1 + delta_ij) / 12:  (sum f g + sum f * sum g) / 12.
    """
    return ((f * g).sum(axis=1) + f.sum(axis=1) * g.sum(axis=1)) / 12.0


def _cut(wet: np.ndarray, dry: np.ndarray) -> np.ndarray:
    """Points (k, 3) where the edges wet -> dry cross z = 0.

    wet has z <= 0 and dry has z > 0, so the denominator is strictly negative
    and never zero. A wet vertex on the waterline gives the vertex itself
    exactly (t = 0). The z of the result is set to exactly 0.
    """
    zw, zd = wet[:, 2], dry[:, 2]
    t = zw / (zw - zd)
    p = wet + t[:, None] * (dry - wet)
    p[:, 2] = 0.0
    return p


def _roll(tri: np.ndarray, first: np.ndarray) -> np.ndarray:
    """Cyclically reorder each triangle's vertices to start at index `first` (k,).

    A cyclic shift keeps the orientation (and so the outward normal).
    """
    order = (first[:, None] + np.arange(3)[None, :]) % 3
    return np.take_along_axis(tri, order[:, :, None], axis=1)


def _clip(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Wet triangles (k, 3, 3) and the index (k,) of the input face each comes from.

    A vertex is wet iff z <= 0. Faces with no dry vertex are kept whole (also
    faces lying in z = 0); a face with one dry vertex gives the wet
    quadrilateral as two triangles, one with two dry vertices the wet triangle.
    Pieces of zero area that arise when wet vertices lie exactly on z = 0
    (a wet edge or a wet point only) are dropped by exact tests on z, not by
    a tolerance. Output keeps the order of the input faces.
    """
    if len(tri) == 0:
        return tri.reshape(0, 3, 3), np.zeros(0, dtype=np.intp)
    dry = tri[:, :, 2] > 0.0
    n_dry = dry.sum(axis=1)
    pieces, sources = [], []

    i0 = np.flatnonzero(n_dry == 0)
    pieces.append(tri[i0])
    sources.append(i0)

    # One dry vertex: order (a, b, c) with c dry; wet polygon a, b, p, q.
    i1 = np.flatnonzero(n_dry == 1)
    if len(i1):
        t = _roll(tri[i1], (np.argmax(dry[i1], axis=1) + 1) % 3)
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        p, q = _cut(b, c), _cut(a, c)
        keep1 = b[:, 2] < 0.0  # z_b == 0 makes p == b: (a, b, p) degenerate
        keep2 = a[:, 2] < 0.0  # z_a == 0 makes q == a: (a, p, q) degenerate
        pieces.append(np.stack([a, b, p], axis=1)[keep1])
        sources.append(i1[keep1])
        pieces.append(np.stack([a, p, q], axis=1)[keep2])
        sources.append(i1[keep2])

    # Two dry vertices: order (a, b, c) with a wet; wet triangle a, p, q.
    i2 = np.flatnonzero(n_dry == 2)
    if len(i2):
        t = _roll(tri[i2], np.argmin(dry[i2], axis=1))
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        keep = a[:, 2] < 0.0  # z_a == 0: only the point a is wet
        pieces.append(np.stack([a, _cut(a, b), _cut(a, c)], axis=1)[keep])
        sources.append(i2[keep])

    wet = np.concatenate(pieces, axis=0)
    src = np.concatenate(sources)
    order = np.argsort(src, kind="stable")
    return wet[order], src[order]


# --- public API --------------------------------------------------------------


def clip_below(triangles) -> np.ndarray:
    """Exact wet part (z <= 0) of a triangulated surface, as triangles.

    triangles : (m, 3, 3) float, m, world coordinates.
    Returns (k, 3, 3) float, m: every face with no vertex above z = 0 unchanged
    (faces lying in the plane z = 0 included), every face cut by the plane
    replaced by its wet part as 1 or 2 triangles with the same orientation;
    the cut points have z exactly 0. No NaN for vertices exactly on z = 0;
    zero-area pieces (a face touching the water along an edge or at a vertex
    only) are dropped. Faces keep their input order.
    """
    return _clip(_as_triangles(triangles))[0]


def enclosed_volume(triangles) -> float:
    """Volume enclosed by closed outward-oriented surface(s), m^3.

    triangles : (m, 3, 3) float, m. V = (1/3) closed integral of (r - r0) . n dA,
    r0 the mean vertex (any point gives the same value; this one limits rounding).
    """
    return _enclosed_moments(_as_triangles(triangles))[0]


def enclosed_centroid(triangles) -> np.ndarray:
    """Centroid (3,) of the volume enclosed by closed surface(s), m.

    triangles : (m, 3, 3) float, m. Integral of r_i dV = closed integral of
    r_i^2 / 2 n_i dA (divergence theorem, per component). NaN-filled if the
    enclosed volume is zero.
    """
    tri = _as_triangles(triangles)
    vol, first, r0 = _enclosed_moments(tri)
    if not abs(vol) > ZERO_MEASURE_RTOL * _extent(tri) ** 3:
        return np.full(3, np.nan)
    return r0 + first / vol


def _enclosed_moments(tri: np.ndarray):
    """(V m^3, integral of (r - r0) dV (3,) m^4, r0 (3,) m) of closed surface(s)."""
    if len(tri) == 0:
        return 0.0, np.zeros(3), np.zeros(3)
    r0 = tri.reshape(-1, 3).mean(axis=0)
    t = tri - r0
    nda = _area_vectors(t)
    vol = float(np.sum(nda * t.mean(axis=1)) / 3.0)
    first = np.array([np.sum(nda[:, i] * _mean2(t[:, :, i], t[:, :, i])) / 2.0 for i in range(3)])
    return vol, first, r0


def submerged_properties(triangles, wave=None) -> Submerged:
    """Submerged volume, centre of buoyancy, potential and waterplane properties.

    triangles : (m, 3, 3) float, m, world coordinates of closed outward surface(s).
    Returns a `Submerged` (fields and units there). With W the wet part of the
    surface (`clip_below`) and n_z dA the z-component of its area vectors:

        V          = integral_W z n_z dA
        int x dV   = integral_W x z n_z dA,  int y dV = integral_W y z n_z dA
        int z dV   = integral_W z^2/2 n_z dA
        int_cap g dA = -integral_W g(x, y) n_z dA   (waterplane, g = 1, x, y, x^2, ...)

    each exact (the integrands vanish on the cap z = 0, which closes W). x and y
    are measured from a reference point near the wet part before integrating,
    so the results do not lose digits when the body is far from the origin.
    If the submerged volume is zero (dry body, or touching the water at a
    point, an edge or a face only) the centroid is NaN-filled; if the
    waterplane area is zero (dry or fully submerged) the waterplane centroid
    is NaN-filled and i_xx = i_yy = i_xy = 0.
    """
    tri = _as_triangles(triangles)
    if _waved(wave):
        return _wave.submerged_properties(tri, wave)
    wet, _ = _clip(tri)
    scale = _extent(tri)
    if len(wet) == 0:
        nan3, nan2 = np.full(3, np.nan), np.full(2, np.nan)
        return Submerged(0.0, nan3, 0.0, 0.0, nan2, 0.0, 0.0, 0.0)

    x0, y0 = wet[:, :, 0].mean(), wet[:, :, 1].mean()
    x, y, z = wet[:, :, 0] - x0, wet[:, :, 1] - y0, wet[:, :, 2]
    # z-component of the area vector; translation in x, y does not change it.
    dx1, dy1 = x[:, 1] - x[:, 0], y[:, 1] - y[:, 0]
    dx2, dy2 = x[:, 2] - x[:, 0], y[:, 2] - y[:, 0]
    nz = 0.5 * (dx1 * dy2 - dy1 * dx2)

    vol = float(np.sum(nz * _mean1(z)))
    mx = float(np.sum(nz * _mean2(x, z)))
    my = float(np.sum(nz * _mean2(y, z)))
    mz = float(np.sum(nz * _mean2(z, z)) / 2.0)
    if vol > ZERO_MEASURE_RTOL * scale**3:
        centroid = np.array([x0 + mx / vol, y0 + my / vol, mz / vol])
    else:
        centroid = np.full(3, np.nan)

    area = float(-np.sum(nz))
    if area > ZERO_MEASURE_RTOL * scale**2:
        sx = float(-np.sum(nz * _mean1(x)))
        sy = float(-np.sum(nz * _mean1(y)))
        sxx = float(-np.sum(nz * _mean2(x, x)))
        syy = float(-np.sum(nz * _mean2(y, y)))
        sxy = float(-np.sum(nz * _mean2(x, y)))
        xc, yc = sx / area, sy / area
        wp_centroid = np.array([x0 + xc, y0 + yc])
        i_xx, i_yy, i_xy = syy - sy * yc, sxx - sx * xc, sxy - sx * yc
    else:
        wp_centroid = np.full(2, np.nan)
        i_xx = i_yy = i_xy = 0.0

    return Submerged(vol, centroid, -mz, area, wp_centroid, i_xx, i_yy, i_xy)


def hydrostatic_potential(triangles, rho: float, g: float) -> float:
    """Hydrostatic potential Pi_h = rho g integral over V_sub of (-z) dV, J.

    triangles : (m, 3, 3) float, m; rho kg/m^3; g m/s^2. Equal to
    -rho g closed integral of F(z) n_z dA with F(z) = min(z, 0)^2 / 2 (docs/theory-
    hydrostatics.md), evaluated exactly on the clipped wet surface. Its derivative
    with respect to a rise h of the body is -rho g V_sub.
    """
    return rho * g * submerged_properties(triangles).potential_per_rho_g


def wet_surface_area(triangles, wave=None) -> float:
    """Area of the part of the surface with z <= 0, m^2.

    triangles : (m, 3, 3) float, m. Faces lying exactly in z = 0 count as wet.
    """
    if _waved(wave):
        return _wave.wet_surface_area(_as_triangles(triangles), wave)
    wet, _ = _clip(_as_triangles(triangles))
    return float(np.linalg.norm(_area_vectors(wet), axis=1).sum())


def submerged_volume_per_surface(triangles, face_counts, wave=None) -> np.ndarray:
    """Submerged volume of each of several concatenated closed surfaces, m^3.

    triangles   : (m, 3, 3) float, m, the surfaces' faces one after the other.
    face_counts : (k,) int, number of faces of each surface, summing to m.
    Returns (k,) float, m^3: integral over each surface's wet part of z n_z dA.
    """
    tri = _as_triangles(triangles)
    counts = np.asarray(face_counts, dtype=np.intp).reshape(-1)
    if np.any(counts < 0) or counts.sum() != len(tri):
        raise ValueError(f"face_counts must be >= 0 and sum to {len(tri)}, got sum {counts.sum()}")
    if _waved(wave):
        return _wave.submerged_volume_per_surface(tri, wave, counts)
    surface = np.repeat(np.arange(len(counts)), counts)
    wet, src = _clip(tri)
    dv = _area_vectors(wet)[:, 2] * _mean1(wet[:, :, 2])
    return np.bincount(surface[src], weights=dv, minlength=len(counts)).astype(float)


def pressure_loads_per_triangle(triangles, rho: float, g: float, wave=None) -> np.ndarray:
    """Exact resultant of the hydrostatic pressure on each face, N.

    triangles : (m, 3, 3) float, m; rho kg/m^3; g m/s^2.
    Returns (m, 3) float, N: integral over the face's wet part of p (-n) dA,
    p = rho g max(-z, 0), i.e. rho g * mean(z) * (area vector) summed over the
    wet pieces (zero for dry faces). The load points into the surface.
    """
    tri = _as_triangles(triangles)
    if _waved(wave):
        return _wave.pressure_loads_per_triangle(tri, wave, rho, g)
    wet, src = _clip(tri)
    f = rho * g * _mean1(wet[:, :, 2])[:, None] * _area_vectors(wet)
    out = np.zeros((len(tri), 3))
    np.add.at(out, src, f)
    return out


def hydrostatic_force_and_moment(triangles, rho: float, g: float, about, wave=None):
    """Resultant force (3,) N and moment (3,) N m of the hydrostatic pressure.

    triangles : (m, 3, 3) float, m; rho kg/m^3; g m/s^2; about : (3,) m, the
    point the moment is taken about.
    F = integral_W p (-n) dA = rho g integral_W z n dA,
    M = integral_W (r - about) x p (-n) dA = rho g sum over wet faces of
        mean(z (r - about)) x (area vector),
    both exact (polynomials of degree <= 2 on each flat face). For a closed
    body F = (0, 0, rho g V_sub) and M = (r_B - about) x F (Archimedes).
    """
    tri = _as_triangles(triangles)
    if _waved(wave):
        return _wave.force_and_moment(tri, wave, rho, g, about)
    wet, _ = _clip(tri)
    about = np.asarray(about, dtype=float).reshape(3)
    if len(wet) == 0:
        return np.zeros(3), np.zeros(3)
    nda = _area_vectors(wet)
    z = wet[:, :, 2]
    force = rho * g * np.sum(_mean1(z)[:, None] * nda, axis=0)
    rel = wet - about
    zr = np.stack([_mean2(z, rel[:, :, i]) for i in range(3)], axis=1)
    moment = rho * g * np.sum(np.cross(zr, nda), axis=0)
    return force, moment
