"""Signed distance functions of the shapes: smooth (C2) implicits and exact sharp distances.

Both are < 0 inside and > 0 outside. The smooth ones (smooth_abs, smax, ...,
box_phi, cylinder_phi, sphere_phi) describe the hull for the contact
constraints; the exact distances of the sharp shapes (box_distance, ...) serve
the physical checks, which must be stricter at edges than the rounded implicit.

The same formulas evaluate on numpy arrays (meshing, checks) and on CasADi SX
(the contact constraints phi(node) >= 0 of the NLP): every shape function takes
a backend `B` (NUMPY or CASADI) that supplies abs, sqrt and where.

Smoothing (docs/model.md, "Implicit hull"):

    smooth_abs(x, k) = |x|                                  for |x| >= k
                     = 3k/8 + 3x^2/(4k) - x^4/(8k^3)          for |x| <  k

matches |x| in value, slope and curvature at |x| = k, so it is C2 everywhere
(C-infinity away from |x| = k). From it

    smax(a, b, k) = (a + b + smooth_abs(a - b, k)) / 2       (C2, >= max(a, b))
    smin(a, b, k) = -smax(-a, -b, k)                          (smooth union)

smax equals max(a, b) exactly where |a - b| >= k: a shape built from planes,
spheres and cylinders with smax coincides with the sharp shape everywhere
except within about k of its edges, where the edge is rounded inwards; at a
right-angled edge the zero set passes 3k/16 inside the sharp corner
(smooth_abs(0) = 3k/8). Each plane term is an exact signed distance, so phi is
a signed distance (|grad phi| = 1) away from the blends and 1/sqrt(2) <=
|grad phi| <= 1 inside them.
"""

from __future__ import annotations

from types import SimpleNamespace

import casadi as ca
import numpy as np

# Regularisation inside square roots, m: keeps gradients finite on an axis or
# at a centre (far from the surface); shifts the surface by EPS^2 / (2 r), nil.
EPS = 1e-9

NUMPY = SimpleNamespace(abs=np.abs, sqrt=np.sqrt, where=np.where, name="numpy")
CASADI = SimpleNamespace(abs=ca.fabs, sqrt=ca.sqrt, where=ca.if_else, name="casadi")


def smooth_abs(x, k, B=NUMPY):
    """C2 approximation of |x| that is exact for |x| >= k > 0 (module docstring)."""
    ax = B.abs(x)
    poly = 3.0 * k / 8.0 + 3.0 * x * x / (4.0 * k) - x**4 / (8.0 * k**3)
    return B.where(ax < k, poly, ax)


def smax(a, b, k, B=NUMPY):
    """C2 smooth maximum, exact where |a - b| >= k (intersection of shapes)."""
    return 0.5 * (a + b + smooth_abs(a - b, k, B))


def smin(a, b, k, B=NUMPY):
    """C2 smooth minimum, exact where |a - b| >= k (union of shapes)."""
    return -smax(-a, -b, k, B)


def _fold(op, values, k, B):
    values = list(values)
    out = values[0]
    for v in values[1:]:
        out = op(out, v, k, B)
    return out


def smax_all(values, k, B=NUMPY):
    """smax folded over a sequence (left to right)."""
    return _fold(smax, values, k, B)


def smin_all(values, k, B=NUMPY):
    """smin folded over a sequence (left to right)."""
    return _fold(smin, values, k, B)


# --- primitive shapes; p = (x, y, z) with x, y, z arrays (numpy) or SX scalars


def sphere_phi(p, center, radius, B=NUMPY):
    """|p - c| - r: the exact signed distance of a sphere (m)."""
    d = [p[i] - center[i] for i in range(3)]
    return B.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + EPS * EPS) - radius


def box_phi(p, center, size, k, B=NUMPY):
    """Rounded box: smax of the six face planes, blend width k (m).

    Exact signed distance to the flat faces wherever the point is at least
    about k from an edge; edges rounded inwards (module docstring).
    """
    d = [smooth_abs(p[i] - center[i], k, B) - 0.5 * size[i] for i in range(3)]
    return smax(smax(d[0], d[1], k, B), d[2], k, B)


def cylinder_phi(p, center, axis, radius, length, k, B=NUMPY):
    """Cylinder with flat ends: smax(radial distance, axial distance), blend k (m)."""
    d = [p[i] - center[i] for i in range(3)]
    u = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2]
    v = [d[i] - u * axis[i] for i in range(3)]
    rho = B.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + EPS * EPS)
    return smax(rho - radius, smooth_abs(u, k, B) - 0.5 * length, k, B)


def blend_width(mesh_size, smallest_dimension):
    """Edge blend width k of the box and cylinder implicits, m.

    k = mesh_size (the implicit departs from the sharp shape only within about
    one facet of an edge, the resolution of the mesh anyway), capped at a fifth
    of the smallest dimension so that a face keeps a flat part.
    """
    return float(min(mesh_size, 0.2 * smallest_dimension))


# --- exact signed distances of the sharp shapes (numpy; points (n, 3) -> (n,), m)


def sphere_distance(points, center, radius):
    """|p - c| - r, m; < 0 inside."""
    return np.linalg.norm(np.asarray(points, float) - center, axis=-1) - radius


def box_distance(points, center, size):
    """Exact signed distance of the sharp axis-aligned box, m; < 0 inside."""
    q = np.abs(np.asarray(points, float) - center) - 0.5 * np.asarray(size, float)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(q.max(axis=-1), 0.0)


def cylinder_distance(points, center, axis, radius, length):
    """Closed cylinder with flat ends, `length` overall along the unit `axis`; m, < 0 inside."""
    d = np.asarray(points, float) - center
    along = d @ np.asarray(axis, float)
    radial = np.linalg.norm(d - along[:, None] * np.asarray(axis, float), axis=-1)
    q = np.stack([radial - radius, np.abs(along) - 0.5 * length], axis=-1)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(q.max(axis=-1), 0.0)
