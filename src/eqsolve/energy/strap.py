"""Strap energy: a tension-only linear spring from a body anchor to a bag node.

    L  = |x_node - x_anchor|                        m
    Pi = EA / (2 L0) * max(L - L0, 0)^2             J
    T  = EA * max(L - L0, 0) / L0                   N (tension, >= 0)
    EA = E w t                                      N (Young's modulus x width x thickness)

A slack strap (L <= L0) carries nothing, which lets a bag move towards the
fuselage. Pi is C^1 at L = L0 (its Hessian jumps from 0 to EA/L0 along the
strap); it is written as (sqrt(max(L^2, L0^2)) - L0)^2 so that a strap of zero
length (anchor on the node) has finite derivatives too.

The one definition of the law is `elongation_energy` (Pi of the elongation e >= 0)
and `strap_length`; the kernels below compose them:

strap_kernel()              x (6, 1) [anchor (3); node (3)], m; p (2, 1) [EA N, L0 m]
                            -> energy, J (relax: its gradient is the strap's force)
strap_elongation_kernel()   x (1, 1) [e] m; p (2, 1) [EA N, L0 m] -> energy, J. The NLP
                            carries e as an unknown with the row L - L0 - e <= 0
                            (`strap_length`): minimising over e gives e = max(L - L0, 0),
                            the law above without its kink.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from eqsolve.energy.common import make_kernel


def axial_stiffness(E, width, thickness):
    """EA = E w t, N (E in Pa, width and thickness in m)."""
    return E * width * thickness


def elongation_energy(e, EA, L0):
    """EA / (2 L0) e^2, J: the strain energy of a strap stretched by e >= 0 (m)."""
    return EA / (2 * L0) * e * e


def strap_length(anchor, node):
    """|node - anchor|, m, of SX 3-vectors."""
    d = node - anchor
    return ca.sqrt(ca.dot(d, d))


@functools.lru_cache(maxsize=None)
def strap_kernel() -> ca.Function:
    """(x = [anchor; node] (6, 1) m, p = [EA N, L0 m]) -> strap energy, J."""
    x = ca.SX.sym("x", 6)
    p = ca.SX.sym("p", 2)
    EA, L0 = p[0], p[1]
    d = x[3:6] - x[0:3]
    L_taut = ca.sqrt(ca.fmax(ca.dot(d, d), L0 * L0))  # = max(L, L0), smooth where it matters
    return make_kernel("strap", x, p, elongation_energy(L_taut - L0, EA, L0))


@functools.lru_cache(maxsize=None)
def strap_elongation_kernel() -> ca.Function:
    """(x = [e] m, p = [EA N, L0 m]) -> EA / (2 L0) e^2, J."""
    x = ca.SX.sym("x", 1)
    p = ca.SX.sym("p", 2)
    return make_kernel("strap_elongation", x, p, elongation_energy(x[0], p[0], p[1]))


def strap_tension(anchor, node, EA, L0):
    """Tension, N (>= 0), of straps from anchor (..., 3) m to node (..., 3) m."""
    L = np.linalg.norm(np.asarray(node, float) - np.asarray(anchor, float), axis=-1)
    return EA * np.maximum(L - L0, 0.0) / L0
