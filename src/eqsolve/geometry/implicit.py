"""Smooth implicit descriptions of the hull: phi(p) < 0 inside, > 0 outside.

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

import math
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


def smax_all(values, k, B=NUMPY):
    """smax folded over a sequence (left to right)."""
    values = list(values)
    out = values[0]
    for v in values[1:]:
        out = smax(out, v, k, B)
    return out


def smin_all(values, k, B=NUMPY):
    """smin folded over a sequence (left to right)."""
    values = list(values)
    out = values[0]
    for v in values[1:]:
        out = smin(out, v, k, B)
    return out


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


def _unit(axis):
    a = np.asarray(axis, float)
    n = float(np.linalg.norm(a))
    if not (n > 0 and math.isfinite(n)):
        raise ValueError(f"axis {list(axis)} is not a direction")
    return a / n


def hull_phi_expression(hull, p, B=NUMPY):
    """phi of a generated hull at p = (x, y, z) with backend B, or None (mesh kind)."""
    from eqsolve.geometry import fuselage as _fus
    from eqsolve.geometry.primitives import validate_hull

    validate_hull(hull)
    kind = hull.kind
    if kind == "mesh":
        return None
    if kind == "sphere":
        return sphere_phi(p, hull.center, float(hull.radius), B)
    if kind == "box":
        k = blend_width(hull.mesh_size, min(hull.size))
        return box_phi(p, hull.center, hull.size, k, B)
    if kind == "cylinder":
        r, L = float(hull.radius), float(hull.length)
        k = blend_width(hull.mesh_size, min(2 * r, L))
        return cylinder_phi(p, hull.center, tuple(_unit(hull.axis)), r, L, k, B)
    if kind == "fuselage":
        params = hull.fuselage if hull.fuselage is not None else _fus.FuselageParams()
        return _fus.fuselage_phi(p, params, B)
    raise ValueError(f"unknown hull kind {kind!r}")


def hull_implicit(hull) -> "ca.Function | None":
    """CasADi Function phi(p), p 3x1 body-frame point (m) -> scalar (m), or None.

    Negative inside the hull, positive outside, about the signed distance near
    the surface, C2. Built from SX; evaluates on DM, on SX/MX symbols, and with
    `.map(n)` on 3xn. Kind "mesh" has no implicit and returns None (contact of
    bags against a mesh hull is not supported).
    """
    p = ca.SX.sym("p", 3)
    expr = hull_phi_expression(hull, (p[0], p[1], p[2]), CASADI)
    if expr is None:
        return None
    return ca.Function("hull_phi", [p], [expr], ["p"], ["phi"])


def hull_phi_numpy(hull, points) -> np.ndarray:
    """phi at points (n, 3), m -> (n,), m, by the numpy twin of hull_implicit."""
    pts = np.asarray(points, float).reshape(-1, 3)
    out = hull_phi_expression(hull, (pts[:, 0], pts[:, 1], pts[:, 2]), NUMPY)
    if out is None:
        raise ValueError("a mesh hull has no implicit description")
    return np.asarray(out, float)
