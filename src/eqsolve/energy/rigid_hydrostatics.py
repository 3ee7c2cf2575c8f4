"""Hydrostatic potential of the surfaces fixed to the rigid body, with its exact
gradient and Hessian, as a function of the 4 numbers that place them.

A triangle fixed in the body, with vertices Y_i (body frame, minus G), has world
heights z_i = r . Y_i + h, r the third row of the body's rotation matrix, and world
c_z = r . N with N = (Y2 - Y1) x (Y3 - Y1) (a rotation carries cross products along).
Its potential is -rho g c_z G[z1, z2, z3] (eqsolve.energy.hydrostatic). On the hull's
thousands of triangles three cases occur at any pose:

- dry (every z >= 0): nothing;
- wet (every z <= 0): G[...] = ((z1 + z2 + z3)^2 + z1^2 + z2^2 + z3^2) / 48, a quadratic
  form x' M x in x = (h, r), so the triangle's potential is the cubic
  -rho g (n . x)(x' M x), n = (0, N), differentiated here in closed form;
- cut by the waterline (a few per cent): the clipped CasADi kernel and its exact
  derivatives, evaluated numerically on those triangles only.

This replaces ~4,500 SX instructions of kernel Hessian per triangle on every triangle
by a few dozen flops on the wet ones. Pure numpy apart from the numeric kernel call.
"""

from __future__ import annotations

import numpy as np

from eqsolve.energy.common import with_derivatives
from eqsolve.energy.hydrostatic import rigid_hydrostatic_triangle_kernel
from eqsolve.jit import compile_kernels


PAD = 64  # cut-triangle batches are padded to a multiple of this


class RigidHydrostatics:
    """Pi_h(x), x = (h, r1, r2, r3), of a set of body-fixed triangles.

    triangles : (m, 3, 3) body-frame vertices, m
    G         : (3,) the pose's reference point (body frame), m
    rho_g     : N/m^3
    """

    def __init__(self, triangles, G, rho_g):
        Y = np.asarray(triangles, float) - np.asarray(G, float)
        self.Y = Y  # (m, 3, 3)
        self.N = np.cross(Y[:, 1] - Y[:, 0], Y[:, 2] - Y[:, 0])  # (m, 3)
        self.rho_g = float(rho_g)
        a = np.concatenate([np.ones((len(Y), 3, 1)), Y], axis=2)  # (m, 3, 4): z_i = a_i . x
        s = a.sum(axis=1)
        self.M = (np.einsum("ta,tb->tab", s, s) + np.einsum("tia,tib->tab", a, a)) / 48.0
        self.n = np.concatenate([np.zeros((len(Y), 1)), self.N], axis=1)  # (m, 4)
        self.params = np.hstack([Y.reshape(-1, 9), self.N, np.full((len(Y), 1), self.rho_g)])
        derivs = with_derivatives(rigid_hydrostatic_triangle_kernel())
        self.kernel = compile_kernels({"rigid_hydro_derivs": derivs})[0]["rigid_hydro_derivs"]
        self._maps = {}
        self._cache = (None, None)

    def _cut_terms(self, x, cut):
        """Sums of value, gradient and Hessian over the cut triangles (CasADi kernel)."""
        k = int(cut.sum())
        n = PAD * -(-k // PAD)  # padded: one mapped Function per size class, not per call
        f = self._maps.get(n)
        if f is None:
            f = self._maps[n] = self.kernel.map(n)
        par = np.zeros((13, n))  # padding rows: zero area, so zero contribution
        par[:, :k] = self.params[cut].T
        v, g, H = (m.full() for m in f(np.tile(x[:, None], (1, n)), par))
        return float(v.sum()), g.sum(axis=1), H.reshape(4, n, 4).sum(axis=1)

    def evaluate(self, x):
        """(value J, gradient (4,), Hessian (4, 4)) at x = (h, r1, r2, r3)."""
        x = np.asarray(x, float).ravel()
        if self._cache[0] is not None and np.array_equal(self._cache[0], x):
            return self._cache[1]
        z = np.einsum("tij,j->ti", self.Y, x[1:4]) + x[0]
        wet = np.all(z <= 0.0, axis=1)
        cut = ~wet & ~np.all(z >= 0.0, axis=1)
        value, grad, hess = 0.0, np.zeros(4), np.zeros((4, 4))
        if np.any(wet):
            M, n = self.M[wet], self.n[wet]
            Mx = M @ x  # (w, 4)
            P = Mx @ x
            c = n @ x
            value += -self.rho_g * float(c @ P)
            grad += -self.rho_g * (P @ n + 2.0 * c @ Mx)
            nMx = np.einsum("ta,tb->ab", n, Mx)
            hess += -self.rho_g * 2.0 * (nMx + nMx.T + np.einsum("t,tab->ab", c, M))
        if np.any(cut):
            v, g, H = self._cut_terms(x, cut)
            value, grad, hess = value + v, grad + g, hess + H
        out = (value, grad, hess)
        self._cache = (x.copy(), out)
        return out
