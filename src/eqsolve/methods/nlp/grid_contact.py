"""Contact rows phi(y(x)) >= 0 against a sampled hull implicit (a mesh hull).

The generated hull kinds give phi as an SX expression, so their contact rows are an
ordinary ElementGroup whose kernel is compiled with the rest. A mesh hull's phi is a
spline on a grid of up to millions of coefficients (geometry/grid_implicit.py): no
kernel can carry it. Here the element is split at the point y, the node's body-frame
position (as chain_rule_hessian splits it):

    value     phi(y)                          numpy, all nodes at once (GridPhi)
    gradient  J' grad phi(y)                  J = dy/dx, compiled SX kernel
    Hessian   J' H_phi J + sum_k dphi/dy_k d2 y_k / dx2    compiled SX kernel

so the numbers are exactly those of the composition, with phi, grad phi and H_phi from
the spline's own basis derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import casadi as ca
import numpy as np

from eqsolve.jit import compile_kernels
from eqsolve.methods.nlp.assembly import ElementGroup

_IU = np.triu_indices(3)  # (0,0) (0,1) (0,2) (1,1) (1,2) (2,2): the order of the h6 rows


class GridPhi(ca.Callback):
    """y (3, n) -> phi (1, n), grad phi (3, n), upper Hessian entries (6, n) of a
    GridImplicit; the last point's numbers are kept (the value, the Jacobian and the
    Hessian of one iterate ask for the same y)."""

    def __init__(self, name, implicit, n):
        ca.Callback.__init__(self)
        self.implicit, self.n = implicit, n
        self._key, self._out = None, None
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 3

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(3, self.n)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense((1, 3, 6)[i], self.n)

    def numbers(self, Y):
        """(phi (n,), grad (n, 3), H (n, 3, 3)) at body-frame points Y (n, 3)."""
        Y = np.ascontiguousarray(Y, float)
        key = Y.tobytes()
        if key != self._key:
            self._out = self.implicit.evaluate(Y, order=2)
            self._key = key
        return self._out

    def eval(self, args):
        phi, grad, H = self.numbers(np.asarray(args[0]).T)
        return [ca.DM(phi[None, :]), ca.DM(grad.T), ca.DM(H[:, _IU[0], _IU[1]].T)]


@dataclass
class GridContactGroup(ElementGroup):
    """Contact rows of one bag's nodes against a GridImplicit. `kernel` is the place
    function (x, p) -> y (3, 1), the node's body-frame position; `implicit` the hull's
    GridImplicit. It compiles its own kernels (AssembledNLP asks `own_kernels`)."""

    implicit: Optional[object] = None
    _fns: dict = field(default_factory=dict, repr=False)

    own_kernels = True

    def compile_own(self) -> bool:
        n, k = self.n_local, self.params.shape[1]
        xs, ps = ca.SX.sym("x", n), ca.SX.sym("p", k)
        gy, h6, ws = ca.SX.sym("gy", 3), ca.SX.sym("hy", 6), ca.SX.sym("w")
        y = self.kernel(xs, ps)
        J = ca.jacobian(y, xs)
        Hy = ca.SX(3, 3)
        for m, (i, j) in enumerate(zip(*_IU)):
            Hy[int(i), int(j)] = h6[m]
            Hy[int(j), int(i)] = h6[m]
        curv, _ = ca.hessian(ca.dot(gy, y), xs)  # sum_k gy_k d2 y_k / dx2
        H = ca.mtimes([J.T, Hy, J]) + curv
        a, b = np.triu_indices(n)
        entries = ca.vertcat(*[H[int(i), int(j)] for i, j in zip(a, b)])
        fns = {
            "grid_contact_place": ca.Function("p", [xs, ps], [y]),
            "grid_contact_grad": ca.Function("g", [xs, ps, gy], [ca.mtimes(J.T, gy)]),
            "grid_contact_hess": ca.Function("h", [xs, ps, ws, gy, h6], [ws * entries]),
        }
        compiled, ok = compile_kernels(fns)
        self._fns = compiled
        self._triu = (a, b)
        self._phi = GridPhi(f"{self.name}_phi", self.implicit, self.n_elements)
        return ok

    def _place(self, x, p):
        place = self._fns["grid_contact_place"].map(self.n_elements)
        return place(self.local_inputs(x), self.local_params(p))

    def values(self, x, p, compiled: bool = False):
        return self._phi(self._place(x, p))[0]

    def values_and_gradients(self, x, p):
        phi, gy, _ = self._phi(self._place(x, p))
        grad = self._fns["grid_contact_grad"].map(self.n_elements)
        gr = grad(self.local_inputs(x), self.local_params(p), gy)
        return phi, ca.reshape(gr, -1, 1)

    def hessian_entries(self, x, p, w):
        _, gy, h6 = self._phi(self._place(x, p))
        hess = self.hessian_map(self._fns["grid_contact_hess"])
        ent = hess(self.local_inputs(x), self.local_params(p), w, gy, h6)
        return ent, self._triu[0], self._triu[1]
