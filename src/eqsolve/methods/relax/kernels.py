"""relax: the two CasADi evaluations of a time step, fast enough for 1e4-1e5 steps.

The energy terms are energy/'s kernels, the ones nlp sums; here only how they are
called changes:

KernelForces    minus the gradient of an energy kernel over its elements (straps,
                gas); NodeElementForces sums it onto the nodes (the terms of
                energy.terms: membrane, bending, gravity), HingeForces is that of
                the bending hinges.
BagFaceForces   per face of every flexible bag: the uniform water pressure of the
                centroid depth (relax's own rule), the area vector and the volume
                share, in one compiled call.
HullImplicit    phi and grad phi of eqsolve.geometry.hull_implicit (or of a mesh
                hull's hull_grid_implicit) at body-frame
                points (penalty contact).

Why not call energy.membrane.svk_forces every step: measured on the bundled
model (3,056 faces), svk_forces takes 16 ms, of which 12 ms is the conversion of
the numpy inputs to casadi.DM and back. Here the mapped functions are compiled to C
by eqsolve.jit (once; the library is cached) and evaluated on preallocated numpy
buffers (Function.buffer): about 0.3 ms for the membrane. Without a C compiler, or with
EQSOLVE_NO_JIT=1, the same mapped Function runs interpreted (about 5 ms) and `jit`
is False.
The tests check the membrane part against svk_forces to round-off.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sps

from eqsolve.energy.bending import hinge_bending_kernel
from eqsolve.geometry import hull_grid_implicit, hull_implicit
from eqsolve.jit import compile_kernels

def _face_function():
    """SX Function of one flexible-bag face, (x (9,) m, p (1,)) -> (f (9,) N, nA (3,) m^2,
    v (1,) m^3).

    p = [rho g N/m^3]. f: the uniform water pressure of the centroid depth,
    -rho g max(-z_c, 0) n A / 3 on each vertex; nA = (x2 - x1) x (x3 - x1) / 2 (outward
    area vector; the gas pressure is applied with it once the bag volumes are known);
    v = centroid . nA / 3, the face's share of the enclosed volume.
    """
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 1)
    x1, x2, x3 = x[0:3], x[3:6], x[6:9]
    nA = ca.cross(x2 - x1, x3 - x1) / 2
    cen = (x1 + x2 + x3) / 3
    p_w = p[0] * ca.fmax(-cen[2], 0)
    f = ca.repmat(-p_w * nA / 3, 3, 1)
    return ca.Function("relax_bag_face", [x, p], [f, nA, ca.dot(cen, nA) / 3])


def _compiled_map(fn: ca.Function, n: int, jit: bool):
    """fn mapped over n columns, the loop itself in generated C code when jit works
    (eqsolve.jit: cached, and off with EQSOLVE_NO_JIT or without a C compiler).

    Wrapping the map in an MX Function and compiling that (instead of mapping a
    compiled kernel) removes CasADi's per-call overhead: measured 0.21 ms instead of
    0.73 ms for the SVK gradient of 3,056 faces. Returns (Function, jit used).
    """
    mapped = fn.map(n)
    if not jit:
        return mapped, False
    args = [ca.MX.sym(fn.name_in(i), fn.size1_in(i), n) for i in range(fn.n_in())]
    outs = mapped(*args)
    outs = list(outs) if isinstance(outs, (list, tuple)) else [outs]
    name = fn.name() + f"_map{n}"
    compiled, ok = compile_kernels({name: ca.Function(name, args, outs)})
    return (compiled[name], True) if ok else (mapped, False)


class BagFaceForces:
    """Per-step water forces, area vectors and volume shares of every flexible-bag face,
    evaluated in one compiled call.

    faces : (m, 3) int into the node array of n nodes; rho_g (N/m^3): the water's
    specific weight.

    Use: fill `triangles` ((m, 3, 3), the input buffer) with X[faces] and call
    `evaluate()` -> (nodal water forces (n, 3) N, area vectors (m, 3) m^2, volume shares
    (m,) m^3); `__call__(X)` does both.
    """

    def __init__(self, faces, n, rho_g: float, jit: bool = True):
        faces = np.asarray(faces, int)
        m = len(faces)
        self._fn, self.jit = _compiled_map(_face_function(), m, jit)
        # casadi reads column-major (k, m) blocks: a C-ordered (m, k) array is exactly that.
        self._x = np.zeros((m, 9))
        self._p = np.full((m, 1), float(rho_g))
        self._f = np.zeros((m, 9))
        self._nA = np.zeros((m, 3))
        self._v = np.zeros(m)
        self._buf, self._eval = self._fn.buffer()
        self._buf.set_arg(0, memoryview(self._x))
        self._buf.set_arg(1, memoryview(self._p))
        self._buf.set_res(0, memoryview(self._f))
        self._buf.set_res(1, memoryview(self._nA))
        self._buf.set_res(2, memoryview(self._v))
        self._faces = faces
        # node <- face-vertex sums
        self._S = sps.csr_matrix((np.ones(3 * m), (faces.ravel(), np.arange(3 * m))),
                                 shape=(n, 3 * m))

    @property
    def triangles(self) -> np.ndarray:
        """(m, 3, 3) view of the input buffer."""
        return self._x.reshape(-1, 3, 3)

    def evaluate(self):
        self._eval()
        return self._S @ self._f.reshape(-1, 3), self._nA, self._v

    def __call__(self, X):
        np.take(np.asarray(X, float), self._faces, axis=0, out=self.triangles)
        return self.evaluate()


class KernelForces:
    """Minus the gradient of an energy kernel (energy.common's (x, p) -> J) over k
    elements, evaluated in one compiled call on numpy buffers: the forces of a term
    whose energy nlp sums.

    params : (k, n_p) per element. Fill `x` ((k, n_x), the input buffer) and call
    `evaluate()` -> (k, n_x) -dE/dx, N for node coordinates in m; `__call__(x)` does both.
    """

    def __init__(self, kernel: ca.Function, params, jit: bool = True):
        n_x, n_p = kernel.size1_in(0), kernel.size1_in(1)
        params = np.asarray(params, float).reshape(-1, n_p)
        k = len(params)
        x = ca.SX.sym("x", n_x)
        p = ca.SX.sym("p", n_p)
        fn = ca.Function(f"relax_{kernel.name()}", [x, p],
                         [-ca.gradient(kernel(x, p), x)])
        self._fn, self.jit = _compiled_map(fn, k, jit)
        # casadi reads column-major (n, k) blocks: a C-ordered (k, n) array is exactly that.
        self.x = np.zeros((k, n_x))
        self._p = np.ascontiguousarray(params)
        self.params = self._p  # (k, n_p), read only
        self._f = np.zeros((k, n_x))
        self._buf, self._eval = self._fn.buffer()
        self._buf.set_arg(0, memoryview(self.x))
        self._buf.set_arg(1, memoryview(self._p))
        self._buf.set_res(0, memoryview(self._f))

    def evaluate(self) -> np.ndarray:
        self._eval()
        return self._f

    def __call__(self, x) -> np.ndarray:
        self.x[...] = np.asarray(x, float).reshape(self.x.shape)
        return self.evaluate()


class NodeElementForces:
    """Nodal forces (n, 3), N, of an energy kernel whose x stacks the positions of a few
    nodes per element (a triangle's 3, a hinge's 4): KernelForces summed onto the nodes.

    elements : (k, j) int node indices; params : (k, n_p); n nodes. Call with the
    current vertices X (n, 3), m.
    """

    def __init__(self, kernel: ca.Function, elements, params, n, jit: bool = True):
        elements = np.asarray(elements, int)
        k, j = elements.shape
        self._forces = KernelForces(kernel, params, jit)
        self.jit = self._forces.jit
        self._elements = elements
        self._S = sps.csr_matrix((np.ones(j * k), (elements.ravel(), np.arange(j * k))),
                                 shape=(n, j * k))

    def __call__(self, X) -> np.ndarray:
        np.take(np.asarray(X, float), self._elements, axis=0,
                out=self._forces.x.reshape(len(self._elements), -1, 3))
        return self._S @ self._forces.evaluate().reshape(-1, 3)


def HingeForces(hinges, params, n, jit: bool = True) -> NodeElementForces:
    """Nodal forces (n, 3), N, of the discrete-hinge bending energy (energy.bending).

    hinges : (k, 4) int rows [x0, x1, x2, x3] (energy.bending.interior_hinges);
    params : (k, 4) [k_b J, theta0 rad, l0 m, A0 m^2] per hinge; n nodes.
    Call with the current vertices X (n, 3), m. The same kernel nlp sums.
    """
    return NodeElementForces(hinge_bending_kernel(), np.asarray(hinges, int).reshape(-1, 4),
                             params, n, jit)


class HullImplicit:
    """phi (k,) m and grad phi (k, 3) of the hull's implicit at body-frame points (k, 3).

    phi < 0 inside the hull. Evaluated by a jit-compiled CasADi Function (the
    interpreted one without a compiler), mapped over blocks of BLOCK points; for a mesh
    hull, the sampled GridImplicit (`grid`) the nlp's contact rows use too.
    """

    BLOCK = 16

    def __init__(self, hull, jit: bool = True):
        phi = hull_implicit(hull)
        # A mesh hull: its sampled implicit, evaluated in numpy with its exact gradient.
        self.grid = hull_grid_implicit(hull) if phi is None else None
        if phi is None and self.grid is None:
            raise ValueError(f"hull kind {hull.kind!r} has no implicit description")
        if self.grid is not None:
            self.jit = False
            return
        p = ca.SX.sym("p", 3)
        e = phi(p)
        f = ca.Function("relax_hull_phi", [p], [e, ca.gradient(e, p)])
        # One mapped block evaluated on preallocated buffers (no DM conversions).
        self._fm, self.jit = _compiled_map(f, self.BLOCK, jit)
        self._p = np.zeros((self.BLOCK, 3))
        self._phi = np.zeros(self.BLOCK)
        self._grad = np.zeros((self.BLOCK, 3))
        self._buf, self._eval = self._fm.buffer()
        self._buf.set_arg(0, memoryview(self._p))
        self._buf.set_res(0, memoryview(self._phi))
        self._buf.set_res(1, memoryview(self._grad))

    def __call__(self, points):
        pts = np.asarray(points, float).reshape(-1, 3)
        if self.grid is not None:
            return self.grid.evaluate(pts, order=1)
        k = len(pts)
        phi, grad = np.zeros(k), np.zeros((k, 3))
        for a in range(0, k, self.BLOCK):
            b = min(a + self.BLOCK, k)
            self._p[: b - a] = pts[a:b]
            self._p[b - a :] = pts[a]
            self._eval()
            phi[a:b] = self._phi[: b - a]
            grad[a:b] = self._grad[: b - a]
        return phi, grad
