"""The water's potential of a triangle beneath a regular wave, as a CasADi kernel.

Beneath the surface Z = zeta(xi), xi = X cos(beta) + Y sin(beta) (physics.wave), the
water's potential of a closed outward surface is rho g times the integral of the depth
D = zeta - Z over the submerged volume, i.e. (divergence theorem, the field
(0, 0, -D+^2 / 2) vanishing on the free surface inside the body)

    Pi_w = -rho g * sum over triangles T of integral_T D+^2 / 2 n_z dA,

the calm-water kernel's (energy.hydrostatic) when zeta = 0. Its negative gradient with
respect to the vertices is the pressure rho g D+ on each triangle, inward: the wave's
static Froude-Krylov load, consistent with the energy.

A triangle is integrated against the curved surface, not a tangent plane: along a
line of constant xi in the triangle's plane zeta is constant and D linear, so the
triangle is cut by the line of constant xi through its middle vertex (in xi) into two
parts swept by such chords; on each chord the integral of D+^2 / 2 is in closed form,
chord length times the divided difference K[D_a, D_b] of K(D) = D+^3 / 6 (guarded as
in energy.hydrostatic: CasADi evaluates every branch). Across the chords the integrand
is analytic where the surface does not cross the chord's ends and C2 where it does
(K is C2); N_GAUSS_KERNEL Gauss-Legendre points per part integrate it (the error is
measured against the exact numpy integration, physics.wave, in tests/test_methods_nlp_wave.py).
The kernel holds no number of the problem: the wave is its parameters.

Kernels (cached):

wave_triangle_kernel(profile)   x (9, 1) world [X1; X2; X3], m;
                                p (6, 1) [rho g, a, k, cos beta, sin beta, k crest]
                                -> energy, J
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from eqsolve.energy.common import guard, make_kernel
from eqsolve.physics.wave import zeta_of_xi

N_GAUSS_KERNEL = 6
_X, _W = np.polynomial.legendre.leggauss(N_GAUSS_KERNEL)
_X, _W = 0.5 * (_X + 1.0), 0.5 * _W

N_WAVE_PARAMS = 6


def _k3(d):
    return ca.fmax(d, 0) ** 3 / 6.0


def _chord_mean(da, db):
    """Mean over a chord of D+^2 / 2, D linear from da to db: K[da, db]."""
    both_wet = ca.logic_and(da > 0, db > 0)
    both_dry = ca.logic_and(da <= 0, db <= 0)
    mixed = (_k3(da) - _k3(db)) / guard(da - db)  # one wet, one dry: da - db != 0
    return ca.if_else(both_wet, (da * da + da * db + db * db) / 6.0,
                      ca.if_else(both_dry, 0.0, mixed))


def _select(c0, c1, v0, v1, v2):
    return ca.if_else(c0, v0, ca.if_else(c1, v1, v2))


def wave_mean_depth_energy(P, q, profile):
    """Mean over the triangle of D+^2 / 2 (m^2), as SX. P: three SX (3, 1) world
    vertices; q: [a, k, cos beta, sin beta, k crest] (SX)."""
    a, k, cb, sb, phase = (q[i] for i in range(5))
    xi = [cb * p[0] + sb * p[1] for p in P]
    is0 = (xi[0] - xi[1]) * (xi[0] - xi[2]) <= 0
    is1 = (xi[1] - xi[0]) * (xi[1] - xi[2]) <= 0
    Pm = _select(is0, is1, P[0], P[1], P[2])
    Pa = _select(is0, is1, P[1], P[2], P[0])
    Pb = _select(is0, is1, P[2], P[0], P[1])
    xm = _select(is0, is1, xi[0], xi[1], xi[2])
    xa = _select(is0, is1, xi[1], xi[2], xi[0])
    xb = _select(is0, is1, xi[2], xi[0], xi[1])
    span = xb - xa
    # xi constant on the triangle (perpendicular to the travel): zeta is constant on it,
    # and any split through the middle vertex is one of constant xi.
    m = ca.if_else(ca.fabs(span) < 1e-14, 0.5, (xm - xa) / guard(span, 1e-14))
    m = ca.fmin(ca.fmax(m, 0.0), 1.0)
    total = 0
    for s, w in zip(_X, _W):
        for part in (0, 1):
            if part == 0:
                t = m * s
                B = Pa + s * (Pm - Pa)
                weight = 2.0 * m * s
            else:
                t = m + (1.0 - m) * s
                B = Pm + s * (Pb - Pm)
                weight = 2.0 * (1.0 - m) * (1.0 - s)
            A = Pa + t * (Pb - Pa)
            zeta = zeta_of_xi(xa + t * span, a, k, phase, profile, ca)
            total += w * weight * _chord_mean(zeta - A[2], zeta - B[2])
    return total


def _area_z(P):
    e1, e2 = P[1] - P[0], P[2] - P[0]
    return e1[0] * e2[1] - e1[1] * e2[0]


@functools.lru_cache(maxsize=None)
def wave_triangle_kernel(profile: str = "sine") -> ca.Function:
    """(x (9, 1) world m, p (6, 1) [rho g, a, k, cos beta, sin beta, k crest]) ->
    -rho g integral_T D+^2 / 2 n_z dA, J."""
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", N_WAVE_PARAMS)
    P = [x[3 * i : 3 * i + 3] for i in range(3)]
    mean = wave_mean_depth_energy(P, p[1:6], profile)
    # integral over T of f n_z dA = (c_z / 2) mean(f), c_z = 2 n_z A
    return make_kernel(f"wave_triangle_{profile}", x, p, -p[0] * 0.5 * _area_z(P) * mean)


def crest_level(p, profile):
    """The surface's highest Z from a kernel's wave parameters [a, k, ...] (SX)."""
    a, k = p[0], p[1]
    return a + 0.5 * k * a * a if profile == "trochoid" else a
