"""Gravity potential of a point mass (a lumped node mass, the body's CG).

    Pi = m g z        J  (m kg, g m/s^2, z the world height in m, z up)

Kept as its own kernel for the one-module-per-term layout; the NLP sums it
over the nodes like any other element.

Kernel (cached, calling convention of eqsolve.energy.common):

gravity_node_kernel()   x (3, 1) [X, Y, Z] world, m; p (1, 1) [m g], N -> energy, J
"""

from __future__ import annotations

import functools

import casadi as ca

from eqsolve.energy.common import make_kernel


@functools.lru_cache(maxsize=None)
def gravity_node_kernel() -> ca.Function:
    """(x = [X, Y, Z] world m, p = [m g] N) -> m g Z, J."""
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 1)
    return make_kernel("gravity_node", x, p, p[0] * x[2])
