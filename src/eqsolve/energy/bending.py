"""Optional bending energy: discrete hinges on the interior edges of a membrane mesh.

For an edge (x0, x1) shared by the triangles (x0, x1, x2) and (x1, x0, x3),
both ordered as in the outward-oriented mesh, with n1 = (x1 - x0) x (x2 - x0)
and n2 = (x0 - x1) x (x3 - x1) (unnormalised, m^2) and e = x1 - x0:

    theta = atan2( (n1 x n2) . e, |e| n1 . n2 )                   rad
    W     = k_b (theta - theta0)^2 * 3 l0^2 / A0                  J

theta is the signed angle between the two normals: 0 when flat, positive on
a convex ridge of an outward-oriented surface (every hinge of a sphere). theta0, l0 and A0 are the rest angle, the rest edge length and the
sum of the two rest triangle areas; 3 l0^2 / A0 = l0 / h0 with h0 a third of the
mean height of the two triangles is the "discrete shells" weight (Grinspun,
Hirani, Desbrun & Schroeder, "Discrete shells", SCA 2003; Tamstorf & Grinspun,
"Discrete bending forces and their Jacobians", Graph. Models 75, 2013). k_b (J)
is of the order of the plate stiffness D = E t^3 / (12 (1 - nu^2)) / 2; the
exact factor that makes the sum converge to the Kirchhoff plate energy depends
on the mesh (Tamstorf & Grinspun 2013), which is why this term is optional and
meant as a regulariser of wrinkling modes, not as calibrated plate physics.

W is invariant under rigid motion, smooth for |theta| < pi and non-degenerate
triangles (atan2 is singular only when a triangle collapses).

Kernel (cached, calling convention of eqsolve.energy.common):

hinge_bending_kernel()   x (12, 1) [x0; x1; x2; x3], m;
                         p (4, 1) [k_b J, theta0 rad, l0 m, A0 m^2] -> energy, J

numpy helpers: `interior_hinges(faces)` -> (k, 4) int [x0, x1, x2, x3] per
interior edge; `hinge_rest_parameters(X0, hinges)` -> (theta0, l0, A0), each (k,).
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from eqsolve.energy.common import make_kernel


def _hinge_angle(x0, x1, x2, x3, lib):
    """Signed dihedral angle of the hinge, rad (lib: casadi or a numpy-like namespace)."""
    e = x1 - x0
    n1 = lib.cross(x1 - x0, x2 - x0)
    n2 = lib.cross(x0 - x1, x3 - x1)
    if lib is ca:
        return ca.atan2(ca.dot(ca.cross(n1, n2), e), ca.norm_2(e) * ca.dot(n1, n2))
    return np.arctan2(
        np.einsum("...i,...i", np.cross(n1, n2), e),
        np.linalg.norm(e, axis=-1) * np.einsum("...i,...i", n1, n2),
    )


@functools.lru_cache(maxsize=None)
def hinge_bending_kernel() -> ca.Function:
    """(x (12, 1) m, p = [k_b J, theta0 rad, l0 m, A0 m^2]) -> hinge bending energy, J."""
    x = ca.SX.sym("x", 12)
    p = ca.SX.sym("p", 4)
    theta = _hinge_angle(x[0:3], x[3:6], x[6:9], x[9:12], ca)
    k_b, theta0, l0, A0 = p[0], p[1], p[2], p[3]
    return make_kernel("hinge_bending", x, p, k_b * (theta - theta0) ** 2 * 3 * l0**2 / A0)


def interior_hinges(faces):
    """(k, 4) int rows [x0, x1, x2, x3]: every edge shared by two faces (m, 3) int.

    Face (x0, x1, x2) and face (x1, x0, x3) in their mesh order. Boundary edges
    are skipped; an edge shared by more than two faces raises ValueError.
    """
    faces = np.asarray(faces, int)
    seen = {}
    hinges = []
    for f in faces:
        for i in range(3):
            a, b, c = f[i], f[(i + 1) % 3], f[(i + 2) % 3]
            key = (min(a, b), max(a, b))
            if key not in seen:
                seen[key] = (a, b, c)
            elif seen[key] is None:
                raise ValueError(f"edge {key} is shared by more than two faces")
            else:
                a0, b0, c0 = seen[key]
                if (a0, b0) != (b, a):
                    raise ValueError(f"faces at edge {key} are not consistently oriented")
                hinges.append((a0, b0, c0, c))
                seen[key] = None
    return np.array(hinges, int).reshape(-1, 4)


def hinge_rest_parameters(X0, hinges):
    """(theta0 rad, l0 m, A0 m^2), each (k,), of the hinges (k, 4) at rest positions X0 (n, 3)."""
    P = np.asarray(X0, float)[np.asarray(hinges, int)]  # (k, 4, 3)
    x0, x1, x2, x3 = P[:, 0], P[:, 1], P[:, 2], P[:, 3]
    theta0 = _hinge_angle(x0, x1, x2, x3, np)
    l0 = np.linalg.norm(x1 - x0, axis=1)
    A0 = 0.5 * (
        np.linalg.norm(np.cross(x1 - x0, x2 - x0), axis=1)
        + np.linalg.norm(np.cross(x0 - x1, x3 - x1), axis=1)
    )
    return theta0, l0, A0
