"""The implicit description of the hull, phi(p) < 0 inside, > 0 outside, for contact.

Each generated hull kind gives its phi expression (its `phi` in
geometry.hulls.HULL_KINDS, built from the smooth shapes of geometry.sdf); here it
becomes a CasADi Function (the contact constraints) or is evaluated on numpy arrays.
A kind without a closed form (a `mesh` hull) gives a sampled implicit instead
(`implicit`, a geometry.grid_implicit.GridImplicit evaluated in numpy with exact
derivatives); `hull_grid_implicit` returns it, and every method's contact takes one
or the other.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from eqsolve.geometry.hulls import validate_hull
from eqsolve.geometry.sdf import CASADI, NUMPY


def hull_phi_expression(hull, p, B=NUMPY):
    """phi of a hull at p = (x, y, z) with backend B, or None (a kind with no implicit)."""
    kind = validate_hull(hull)
    if kind.phi is None:
        return None
    return kind.phi(hull, p, B)


def hull_implicit(hull) -> "ca.Function | None":
    """CasADi Function phi(p), p 3x1 body-frame point (m) -> scalar (m), or None.

    Negative inside the hull, positive outside, about the signed distance near
    the surface, C2. Built from SX; evaluates on DM, on SX/MX symbols, and with
    `.map(n)` on 3xn. None for a kind without a closed form (kind "mesh"), whose
    contact goes through hull_grid_implicit.
    """
    p = ca.SX.sym("p", 3)
    expr = hull_phi_expression(hull, (p[0], p[1], p[2]), CASADI)
    if expr is None:
        return None
    return ca.Function("hull_phi", [p], [expr], ["p"], ["phi"])


def hull_grid_implicit(hull):
    """The sampled implicit (GridImplicit) of a kind without a closed-form phi, or None."""
    kind = validate_hull(hull)
    if kind.phi is not None or kind.implicit is None:
        return None
    return kind.implicit(hull)


def hull_has_implicit(hull) -> bool:
    """Whether contact against this hull can be resolved (a closed form or a sampled phi)."""
    kind = validate_hull(hull)
    return kind.phi is not None or kind.implicit is not None


def hull_phi_numpy(hull, points) -> np.ndarray:
    """phi at points (n, 3), m -> (n,), m: the numpy twin of hull_implicit, or the
    sampled implicit of a mesh hull."""
    pts = np.asarray(points, float).reshape(-1, 3)
    out = hull_phi_expression(hull, (pts[:, 0], pts[:, 1], pts[:, 2]), NUMPY)
    if out is None:
        grid = hull_grid_implicit(hull)
        if grid is None:
            raise ValueError(f"hull kind {hull.kind!r} has no implicit description")
        return grid.evaluate(pts, order=0)
    return np.asarray(out, float)
