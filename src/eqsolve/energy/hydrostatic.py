"""Hydrostatic potential of a closed surface, per triangle, with exact waterline clipping.

For a closed, outward-oriented surface S in world coordinates (z up, still
water z = 0, water below) the hydrostatic potential is (docs/theory-energy.md)

    Pi_h = rho g * integral over the submerged enclosed volume of (-z) dV
         = -rho g * sum over triangles T of  integral_T F(z) n_z dA,
    F(z) = min(z, 0)^2 / 2.

Its negative gradient with respect to the vertices is exactly the hydrostatic
pressure rho g max(-z, 0) acting inward (the consistent "gradient pressure").

Exact clipping in closed form. On a triangle z is linear, so by the
Hermite-Genocchi formula the mean of F over T is 2 G[z1, z2, z3], the second
divided difference of G(z) = min(z, 0)^4 / 24 (G'' = F), and

    integral_T F n_z dA = (n_z A) * 2 G[z1, z2, z3] = c_z * G[z1, z2, z3],
    c_z = z-component of (X2 - X1) x (X3 - X1)   (= 2 n_z A).

G[...] is evaluated without sorting, by the number of wet (z < 0) vertices:

- none wet: 0;
- one wet, i: G(z_i) / ((z_i - z_j)(z_i - z_k))  (wet minus dry: never 0);
- two wet, a <= b, dry k: (P[a, b] - G(b)/(b - z_k)) / (a - z_k), where
  P[a, b] = (a + b)(a^2 + b^2)/24 is G[a, b] for both wet (G = z^4/24 there)
  and G[b, z_k] = G(b)/(b - z_k); taking the deeper wet vertex a in the outer
  denominator keeps the subtraction free of cancellation;
- three wet: P[z1, z2, z3] = (z1^2 + z2^2 + z3^2 + z1 z2 + z2 z3 + z3 z1)/24.

CasADi evaluates every branch of an if_else, so every difference that can be 0
in an unused branch is guarded (equal vertex heights are common: flat decks,
flat ends, horizontal triangles on z = 0). The result is C^1 in the vertices
with a bounded, piecewise-smooth Hessian (G[...] = integral of F over the
simplex, F in C^{1,1}).

The submerged volume is likewise  sum over T of  integral_T min(z, 0) n_z dA
= c_z K[z1, z2, z3] with K(z) = min(z, 0)^3 / 6 (K'' = min(z, 0)), evaluated by
the same case split with K[a, b] = (a^2 + a b + b^2)/6 and
K[z1, z2, z3] = (z1 + z2 + z3)/6 for wet points. It is C^1 only (a diagnostic
and a constraint value, not an energy).

Kernels (all cached, calling convention of eqsolve.energy.common):

hydrostatic_triangle_kernel()       x (9, 1) world [X1; X2; X3], m; p (1, 1) [rho g], N/m^3
                                     -> energy, J
submerged_volume_triangle_kernel()  x (9, 1) world, m; p (0, 1) -> volume, m^3
enclosed_volume_triangle_kernel()   x (9, 1) any frame, m; p (0, 1) -> volume, m^3
                                     = X1 . (X2 x X3) / 6, the signed tetrahedron on the
                                     origin; summed over a closed outward mesh: the volume.
"""

from __future__ import annotations

import functools

import casadi as ca

from eqsolve.energy.common import guard, make_kernel

# The two families of clipped functions: g(z) = min(z, 0)^n / n! with its
# polynomial (all points wet) first and second divided differences.


def _g4(z):
    return ca.fmin(z, 0) ** 4 / 24.0


def _p4_2(a, b):
    return (a + b) * (a * a + b * b) / 24.0


def _p4_3(a, b, c):
    return (a * a + b * b + c * c + a * b + b * c + c * a) / 24.0


def _g3(z):
    return ca.fmin(z, 0) ** 3 / 6.0


def _p3_2(a, b):
    return (a * a + a * b + b * b) / 6.0


def _p3_3(a, b, c):
    return (a + b + c) / 6.0


def clipped_second_divided_difference(z, g, p2, p3):
    """g[z1, z2, z3] for g(z) = min(z, 0)^n / n!, n >= 3, as an SX expression.

    z : three SX scalars (heights, m). g, p2, p3: g itself and the first and
    second divided differences of its polynomial part z^n / n!.
    """
    z0, z1, z2 = z
    wet = [zi < 0 for zi in z]
    n_wet = wet[0] + wet[1] + wet[2]

    # At most one wet vertex: the divided-difference sum reduces to the wet term
    # (g vanishes, with its derivatives, at the dry ones).
    one = 0
    for i in range(3):
        j, k = [m for m in range(3) if m != i]
        one += g(z[i]) / (guard(z[i] - z[j]) * guard(z[i] - z[k]))

    # Exactly two wet vertices, dry vertex k.
    def two_wet(a, b, zk):  # a <= b < 0 <= zk in the branch that is used
        return (p2(a, b) - g(b) / guard(b - zk)) / guard(a - zk)

    def with_dry(k):
        i, j = [m for m in range(3) if m != k]
        return ca.if_else(
            z[i] <= z[j], two_wet(z[i], z[j], z[k]), two_wet(z[j], z[i], z[k])
        )

    two = ca.if_else(z0 >= 0, with_dry(0), ca.if_else(z1 >= 0, with_dry(1), with_dry(2)))

    return ca.if_else(n_wet <= 1, one, ca.if_else(n_wet == 2, two, p3(z0, z1, z2)))


def _area_z(x):
    """c_z = z-component of (X2 - X1) x (X3 - X1) = 2 n_z A, m^2."""
    e1 = x[3:6] - x[0:3]
    e2 = x[6:9] - x[0:3]
    return e1[0] * e2[1] - e1[1] * e2[0]


@functools.lru_cache(maxsize=None)
def hydrostatic_triangle_kernel() -> ca.Function:
    """(x (9, 1) world m, p = [rho g] N/m^3) -> -rho g integral_T min(z,0)^2/2 n_z dA, J."""
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 1)
    G = clipped_second_divided_difference((x[2], x[5], x[8]), _g4, _p4_2, _p4_3)
    return make_kernel("hydrostatic_triangle", x, p, -p[0] * _area_z(x) * G)


@functools.lru_cache(maxsize=None)
def submerged_volume_triangle_kernel() -> ca.Function:
    """(x (9, 1) world m, p (0, 1)) -> integral_T min(z, 0) n_z dA, m^3."""
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 0)
    K = clipped_second_divided_difference((x[2], x[5], x[8]), _g3, _p3_2, _p3_3)
    return make_kernel("submerged_volume_triangle", x, p, _area_z(x) * K, out="volume")


@functools.lru_cache(maxsize=None)
def enclosed_volume_triangle_kernel() -> ca.Function:
    """(x (9, 1) any frame m, p (0, 1)) -> X1 . (X2 x X3) / 6, m^3."""
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 0)
    v = ca.dot(x[0:3], ca.cross(x[3:6], x[6:9])) / 6.0
    return make_kernel("enclosed_volume_triangle", x, p, v, out="volume")


@functools.lru_cache(maxsize=None)
def rigid_hydrostatic_triangle_kernel() -> ca.Function:
    """The hydrostatic kernel of a triangle fixed in a rigid body, in the fewest unknowns.

    x (4, 1) = [h; r], h the height of the body's reference point G (m) and r the third
    row of the body's rotation matrix (world z of the body axes, unit vector);
    p (13, 1) = [Y1; Y2; Y3 (body-frame vertices minus G, m); N (body-frame
    (Y2 - Y1) x (Y3 - Y1), m^2); rho g].
    World heights are z_i = r . Y_i + h and, because a rotation carries cross products
    along, the world c_z = r . N: the energy is that of hydrostatic_triangle_kernel,
    as a function of 4 unknowns with no trigonometry (the NLP ties r to the angles
    with three constraints), so its Hessian is small and one chain rule serves all
    triangles.
    """
    x = ca.SX.sym("x", 4)
    p = ca.SX.sym("p", 13)
    h, r = x[0], x[1:4]
    z = tuple(ca.dot(r, p[3 * i : 3 * i + 3]) + h for i in range(3))
    G = clipped_second_divided_difference(z, _g4, _p4_2, _p4_3)
    return make_kernel("rigid_hydrostatic_triangle", x, p, -p[12] * ca.dot(r, p[9:12]) * G)
