"""Sums of small element functions as one CasADi NLP, with an assembled exact Hessian.

A flat SX graph over tens of thousands of triangles takes minutes to build and its
Hessian by CasADi's graph colouring is slow (docs/theory.md). Here every term is an
ElementGroup: one small SX kernel mapped over its elements. Values and first
derivatives go through CasADi's `map`; the Hessian of the Lagrangian is assembled
from the kernels' own small dense Hessians with one constant sparse matrix, and is
handed to IPOPT as `hess_lag`.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from typing import Optional

import casadi as ca
import numpy as np
import scipy.sparse as sps

from eqsolve.jit import compile_kernels

# Threads of the maps of the costly element groups (ElementGroup.parallel); the cheap
# ones lose more to starting threads than they gain. EQSOLVE_THREADS=1: serial.
THREADS = int(os.environ.get("EQSOLVE_THREADS") or min(2, os.cpu_count() or 1))


def sparse_dm(M) -> ca.DM:
    """A scipy sparse matrix as a CasADi DM, built from its CSC arrays (casadi.DM of a
    scipy matrix took 6 s for the bundled model's scatter matrices; this takes 0.1 s)."""
    M = sps.csc_matrix(M)
    M.sort_indices()
    sp = ca.Sparsity(M.shape[0], M.shape[1], M.indptr.tolist(), M.indices.tolist())
    return ca.DM(sp, M.data.tolist())


@dataclass
class ElementGroup:
    """One term of the objective, or a part of some constraint rows.

    kernel : casadi.Function (x (n_loc, 1), p (n_p, 1)) -> (1, 1), built from SX
    index  : (n_e, n_loc) int, the global unknown of each local input
    params : (n_e, n_p) float, the parameters of each element
    rows   : None for an objective term; else (n_e,) int, the constraint row each
             element's value is added to
    p_map  : None, or (n_e, n_p) int: where >= 0, that parameter is taken from the
             NLP parameter vector at this index instead of `params` (design
             pressures, masses: what sensitivities are taken with respect to)
    zero_when : None, or casadi.Function (x, p) -> (1, 1) s: where s >= 0 the element's
             value and all its derivatives are exactly zero (a bag triangle wholly
             above the water). The compiled kernels then branch on s and skip the
             element's arithmetic; the SX kernel is unchanged.
    parallel : map the compiled Hessian kernel over THREADS threads (costly kernels
             only; for values and gradients the threads cost what they save).
    chain    : None, or (place, outer): casadi.Functions with kernel(x, p) =
             outer(place(x, p), p), place (x, p) -> y (n_y, 1) with n_y < n_loc. The
             element Hessian is then taken by the chain rule (chain_rule_hessian).
    divisor  : a constant every element's value and derivatives are divided by, outside
             the kernel (the objective's W): the compiled kernels then hold no number of
             the problem, so one compiled kernel serves every problem (jit.py's cache).
    """

    name: str
    kernel: ca.Function
    index: np.ndarray
    params: np.ndarray
    rows: Optional[np.ndarray] = None
    p_map: Optional[np.ndarray] = None
    zero_when: Optional[ca.Function] = None
    parallel: bool = False
    chain: Optional[tuple] = None
    divisor: float = 1.0

    def hessian_map(self, fn: ca.Function) -> ca.Function:
        """fn mapped over the elements, on THREADS threads for a `parallel` group."""
        if self.parallel and THREADS > 1:
            return fn.map(self.n_elements, "thread", THREADS)
        return fn.map(self.n_elements)

    @property
    def n_elements(self) -> int:
        return self.index.shape[0]

    @property
    def n_local(self) -> int:
        return self.index.shape[1]

    def local_inputs(self, x: ca.MX) -> ca.MX:
        """(n_loc, n_e) MX: the element inputs gathered from the unknowns."""
        flat = x[self.index.ravel().tolist()]
        return ca.reshape(flat, self.n_local, self.n_elements)

    def local_params(self, p: ca.MX):
        """(n_p, n_e): the element parameters, constant or taken from the NLP's p."""
        if self.p_map is None or not np.any(self.p_map >= 0):
            return ca.DM(self.params.T)
        const = np.where(self.p_map >= 0, 0.0, self.params).T  # (n_p, n_e)
        slots = np.flatnonzero(self.p_map.T.ravel(order="F") >= 0)
        src = self.p_map.T.ravel(order="F")[slots]
        sel = sps.csc_matrix(
            (np.ones(len(slots)), (slots, src)), shape=(const.size, p.numel())
        )
        flat = ca.DM(const.ravel(order="F")) + ca.mtimes(sparse_dm(sel), p)
        return ca.reshape(flat, const.shape[0], const.shape[1])

    def values(self, x: ca.MX, p: ca.MX, compiled: bool = False) -> ca.MX:
        """(1, n_e) MX: every element's value. compiled: through the C kernel (fast,
        but without derivatives: for the NLP's f and g, whose derivatives are the
        assembled functions below); else through the SX kernel (differentiable)."""
        kernel = getattr(self, "_value_kernel", None) if compiled else None
        f = (kernel or self.kernel).map(self.n_elements)
        return self._scaled(f(self.local_inputs(x), self.local_params(p)))

    def _scaled(self, v):
        return v if self.divisor == 1.0 else v / self.divisor

    def gradient_kernel(self) -> ca.Function:
        """(x, p) -> (the element's value (1, 1), its gradient (n_loc, 1)): one kernel,
        so that grad f and the Jacobian carry f and g at the cost of the gradients."""
        if getattr(self, "_grad_kernel", None) is not None:
            return self._grad_kernel
        xs = ca.SX.sym("x", self.n_local)
        ps = ca.SX.sym("p", self.params.shape[1])
        v = self.kernel(xs, ps)
        self._grad_kernel = ca.Function("elem_grad", [xs, ps], [v, ca.gradient(v, xs)])
        return self._grad_kernel

    def values_and_gradients(self, x: ca.MX, p: ca.MX) -> tuple[ca.MX, ca.MX]:
        """((1, n_e) every element's value, (n_loc * n_e, 1) every element's gradient,
        element-major)."""
        gk = self.gradient_kernel().map(self.n_elements)
        v, gr = gk(self.local_inputs(x), self.local_params(p))
        return self._scaled(v), self._scaled(ca.reshape(gr, -1, 1))

    #: A group that compiles its own kernels (compile_own) instead of through
    #: AssembledNLP._compile_kernels: one whose element is not one SX kernel
    #: (methods/nlp/grid_contact.py).
    own_kernels = False

    def hessian_entries(self, x: ca.MX, p: ca.MX, w: ca.MX):
        """((n_ut, n_e) MX: w times the upper-triangular entries of every element's
        Hessian, element by element; the local (a, b) pair of each entry)."""
        hk, a, b = self.hessian_kernel()
        return self.hessian_map(hk)(self.local_inputs(x), self.local_params(p), w), a, b

    def hessian_kernel(self) -> tuple[ca.Function, np.ndarray, np.ndarray]:
        """(x, p, w) -> w * upper-triangular entries of the element Hessian, with the
        local (a, b) pair of every entry."""
        n = self.n_local
        a, b = np.triu_indices(n)
        if getattr(self, "_hess_kernel", None) is not None:
            return self._hess_kernel, a, b
        xs = ca.SX.sym("x", n)
        ps = ca.SX.sym("p", self.params.shape[1])
        ws = ca.SX.sym("w")
        if self.chain is not None:
            H = chain_rule_hessian(*self.chain, xs, ps)
        else:
            H, _ = ca.hessian(self.kernel(xs, ps), xs)
        entries = ca.vertcat(*[H[int(i), int(j)] for i, j in zip(a, b)])
        self._hess_kernel = ca.Function("elem_hess", [xs, ps, ws], [ws * entries])
        return self._hess_kernel, a, b


def chain_rule_hessian(place: ca.Function, outer: ca.Function, xs: ca.SX, ps: ca.SX) -> ca.SX:
    """The Hessian in x of outer(place(x, p), p), as J' H_y J + sum_k (d outer/d y_k)
    d2 y_k / dx2 with J = d place / dx and H_y the Hessian of outer in y.

    The same matrix as ca.hessian of the composition, to round-off; but CasADi's
    forward-over-reverse Hessian of the composition sweeps `outer` (the hull's implicit,
    the triangle's clipped hydrostatics) once per unknown x, and this once per y: the
    contact kernel (12 unknowns, 3 y) shrinks from 24,100 to 8,400 instructions, the bag
    hydrostatics (15 unknowns, 9 y) from 13,200 to 7,200."""
    y = place(xs, ps)
    ys = ca.SX.sym("y", y.shape[0])
    H_y, g_y = ca.hessian(outer(ys, ps), ys)
    J = ca.jacobian(y, xs)
    seed = ca.SX.sym("gy", y.shape[0])
    curv, _ = ca.hessian(ca.dot(seed, y), xs)  # sum_k seed_k d2 y_k / dx2
    H = ca.mtimes([J.T, H_y, J]) + ca.substitute(curv, seed, g_y)
    return ca.substitute(H, ys, y)


class _Stage(ca.Callback):
    """One derivative order of a DenseTerm: 0 value, 1 gradient, 2 Hessian (dense).

    Reverse mode of order n is order n+1 times the seed, so CasADi can differentiate the
    value twice (what nlpsol's factory asks for); the Hessian has no derivatives.
    """

    def __init__(self, name, k, order, evaluate, higher):
        ca.Callback.__init__(self)
        self.k, self.order, self.fn, self.higher = k, order, evaluate, higher
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.k, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(*[(1, 1), (self.k, 1), (self.k, self.k)][self.order])

    def eval(self, args):
        return [ca.DM(self.fn(np.asarray(args[0]).ravel())[self.order])]

    def has_reverse(self, nadj):
        return nadj == 1 and self.higher is not None

    def get_reverse(self, nadj, name, inames, onames, opts):
        x = ca.MX.sym(inames[0], self.k, 1)
        out = ca.MX.sym(inames[1], self.sparsity_out(0))
        seed = ca.MX.sym(inames[2], self.sparsity_out(0))
        if self.order == 0:
            xbar = self.higher(x) * seed
        else:  # the Hessian is symmetric
            xbar = ca.mtimes(self.higher(x), seed)
        return ca.Function(name, [x, out, seed], [xbar], inames, onames, opts)


class DenseTerm:
    """An objective term of a few unknowns evaluated outside CasADi (numpy), with its
    exact gradient and Hessian: evaluate(x_k) -> (value, gradient (k,), Hessian (k, k)).
    """

    def __init__(self, name, index, evaluate):
        self.index = np.asarray(index, int)
        self.k = len(self.index)
        self.triu = np.triu_indices(self.k)
        self.hessian = _Stage(name + "_hess", self.k, 2, evaluate, None)
        self.gradient = _Stage(name + "_grad", self.k, 1, evaluate, self.hessian)
        self.value = _Stage(name, self.k, 0, evaluate, self.gradient)

    def __call__(self, xk):
        """(value, gradient, upper-triangular Hessian entries in np.triu_indices order)."""
        H = self.hessian(xk)
        entries = ca.vertcat(*[H[int(i), int(j)] for i, j in zip(*self.triu)])
        return self.value(xk), self.gradient(xk), entries


def _gated(fn: ca.Function, zero_when: ca.Function) -> ca.Function:
    """fn, evaluated only where zero_when(x, p) < 0 and exactly zero elsewhere: an MX
    conditional (short-circuit), which code generation turns into a C branch."""
    args = fn.mx_in()
    skip = zero_when(args[0], args[1]) >= 0
    outs = [ca.if_else(skip, ca.MX.zeros(o.sparsity()), o, True) for o in fn.call(args)]
    return ca.Function(fn.name() + "_gated", args, outs, fn.name_in(), fn.name_out())


def dense_rows_sum(group: ElementGroup, values: ca.MX, n_rows: int) -> ca.MX:
    """(n_rows, 1): the element values summed into their constraint rows."""
    S = sps.csc_matrix(
        (np.ones(group.n_elements), (group.rows, np.arange(group.n_elements))),
        shape=(n_rows, group.n_elements),
    )
    return ca.mtimes(sparse_dm(S), values.T)


class AssembledNLP:
    """An NLP min f(x) s.t. lbg <= g(x) <= ubg from element groups.

    f = sum of the objective groups; g = G_lin x + sum of the constraint groups'
    elements in their rows (G_lin a constant sparse matrix for linear rows).
    """

    def __init__(self, n_x: int, groups, n_g: int, g_linear: sps.spmatrix, n_p: int = 0,
                 dense_terms=()):
        self.n_x, self.n_g = n_x, n_g
        self.groups = list(groups)
        self.dense_terms = list(dense_terms)
        self.x = ca.MX.sym("x", n_x)
        self.p = ca.MX.sym("p", n_p)
        self.compiled = self._compile_kernels()
        self._dense_out = [t(self.x[t.index.tolist()]) for t in self.dense_terms]
        f = 0
        for out in self._dense_out:
            f = f + out[0]
        g = ca.mtimes(sparse_dm(g_linear), self.x) if n_g else ca.MX(0, 1)
        for grp in self.groups:
            vals = grp.values(self.x, self.p, compiled=True)
            if grp.rows is None:
                f = f + ca.sum2(vals)
            else:
                g = g + dense_rows_sum(grp, vals, n_g)
        self.f, self.g = f, g
        self.g_linear = sps.csc_matrix(g_linear)
        self.hess_lag = self._hessian_function()
        self.grad_f = self._gradient_function()
        self.jac_g = self._jacobian_function()
        # What solver() hands IPOPT; kept here, as the Callbacks must outlive the solvers.
        f_grad, g_jac = SharedEvaluation(self.grad_f), SharedEvaluation(self.jac_g)
        self._shared = {
            "f": SharedOutput("nlp_f_shared", f_grad, [0]),
            "grad_f": SharedOutput("nlp_grad_f_shared", f_grad, [0, 1]),
            "g": SharedOutput("nlp_g_shared", g_jac, [0]),
            "jac_g": SharedOutput("nlp_jac_g_shared", g_jac, [0, 1]),
        }

    def _compile_kernels(self) -> bool:
        """Compile every group's value, gradient and Hessian kernel to C (jit.py); the
        value kernel is used for f and g only (grp.values(compiled=True)). Identical
        kernels (the same term on several bags) are compiled once."""
        unique, owner, own_ok = {}, [], True
        for grp in self.groups:
            if grp.own_kernels:
                own_ok = grp.compile_own() and own_ok
                continue
            for kind, fn in (("v", grp.kernel), ("g", grp.gradient_kernel()),
                             ("h", grp.hessian_kernel()[0])):
                if grp.zero_when is not None:
                    fn = _gated(fn, grp.zero_when)
                key = fn.serialize()
                # named by content, not by order: the same kernel has the same C source
                # (and cached library) in every problem
                digest = hashlib.sha256(key.encode()).hexdigest()[:16]
                name = unique.setdefault(key, (f"k{digest}_{kind}", fn))[0]
                owner.append((grp, kind, name))
        compiled, ok = compile_kernels({name: fn for name, fn in unique.values()})
        for grp, kind, name in owner:
            if kind == "v":
                if ok:
                    grp._value_kernel = compiled[name]
            elif kind == "g":
                grp._grad_kernel = compiled[name]
            else:
                grp._hess_kernel = compiled[name]
        return ok and own_ok

    def _gradient_function(self) -> ca.Function:
        """grad f assembled from the element gradients (one constant scatter matrix)."""
        cols, chunks, f = [], [], 0
        for grp in self.groups:
            if grp.rows is None:
                cols.append(grp.index.ravel())
                v, gr = grp.values_and_gradients(self.x, self.p)
                f = f + ca.sum2(v)
                chunks.append(gr)
        for t, out in zip(self.dense_terms, self._dense_out):
            cols.append(t.index)
            chunks.append(out[1])
            f = f + out[0]
        c = np.concatenate(cols)
        A = sps.csc_matrix((np.ones(len(c)), (c, np.arange(len(c)))), shape=(self.n_x, len(c)))
        grad = ca.densify(ca.mtimes(sparse_dm(A), ca.vertcat(*chunks)))  # IPOPT reads it dense
        return ca.Function("nlp_grad_f", [self.x, self.p], [f, grad], ["x", "p"],
                           ["f", "grad_f_x"])

    def _jacobian_function(self) -> ca.Function:
        """Jacobian of g assembled from the element gradients and the linear rows.

        CasADi's own Jacobian colours either rows or columns; with the pose in every
        contact row and every node in its bag's volume row, both colourings need as
        many sweeps as there are unknowns.
        """
        lin = sps.coo_matrix(self.g_linear)
        rows, cols, chunks = [lin.row], [lin.col], [ca.DM(lin.data)]
        g = ca.mtimes(sparse_dm(self.g_linear), self.x) if self.n_g else ca.MX(0, 1)
        for grp in self.groups:
            if grp.rows is not None:
                rows.append(np.repeat(grp.rows, grp.n_local))
                cols.append(grp.index.ravel())
                v, gr = grp.values_and_gradients(self.x, self.p)
                g = g + dense_rows_sum(grp, v, self.n_g)
                chunks.append(gr)
        r, c = np.concatenate(rows), np.concatenate(cols)
        keys = c.astype(np.int64) * self.n_g + r
        unique = np.unique(keys)
        pos = np.searchsorted(unique, keys)
        A = sps.csc_matrix((np.ones(len(r)), (pos, np.arange(len(r)))), shape=(len(unique), len(r)))
        rows_u, cols_u = unique % self.n_g, unique // self.n_g
        colind = np.searchsorted(cols_u, np.arange(self.n_x + 1))
        sp = ca.Sparsity(self.n_g, self.n_x, colind.tolist(), rows_u.tolist())
        J = ca.MX(sp, ca.mtimes(sparse_dm(A), ca.vertcat(*chunks)))
        return ca.Function("nlp_jac_g", [self.x, self.p], [g, J], ["x", "p"],
                           ["g", "jac_g_x"])

    def _hessian_function(self) -> ca.Function:
        lam_f = ca.MX.sym("lam_f")
        lam_g = ca.MX.sym("lam_g", self.n_g)
        rows_all, cols_all, chunks = [], [], []
        for grp in self.groups:
            if grp.rows is None:
                w = ca.repmat(lam_f, 1, grp.n_elements)
            else:
                w = lam_g[grp.rows.tolist()].T
            w = grp._scaled(w)
            ent, a, b = grp.hessian_entries(self.x, self.p, w)
            gi, gj = grp.index[:, a], grp.index[:, b]  # (n_e, n_ut)
            rows_all.append(np.minimum(gi, gj).ravel())
            cols_all.append(np.maximum(gi, gj).ravel())
            chunks.append(ca.reshape(ent, -1, 1))  # element-major, as rows_all
        for t, out in zip(self.dense_terms, self._dense_out):
            gi, gj = t.index[t.triu[0]], t.index[t.triu[1]]
            rows_all.append(np.minimum(gi, gj))
            cols_all.append(np.maximum(gi, gj))
            chunks.append(lam_f * out[2])
        r = np.concatenate(rows_all + [np.arange(self.n_x)])
        c = np.concatenate(cols_all + [np.arange(self.n_x)])
        # Structure: the union of all entries and the diagonal. CSC order is the order
        # of the key column * n + row, so each entry's nonzero slot is a searchsorted.
        keys = c.astype(np.int64) * self.n_x + r
        unique = np.unique(keys)
        n_entries = len(r) - self.n_x
        pos = np.searchsorted(unique, keys[:n_entries])
        A = sps.csc_matrix(
            (np.ones(n_entries), (pos, np.arange(n_entries))), shape=(len(unique), n_entries)
        )
        rows_u, cols_u = unique % self.n_x, unique // self.n_x
        colind = np.searchsorted(cols_u, np.arange(self.n_x + 1))
        nz = ca.mtimes(sparse_dm(A), ca.vertcat(*chunks))
        sp = ca.Sparsity(self.n_x, self.n_x, colind.tolist(), rows_u.tolist())
        H = ca.MX(sp, nz)
        return ca.Function(
            "nlp_hess_l",
            [self.x, self.p, lam_f, lam_g],
            [H],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        )

    def solver(self, options: dict) -> ca.Function:
        """An IPOPT nlpsol of this NLP. IPOPT asks for f at a trial point and, when the
        point is accepted (nearly always here), for grad f at the same point; likewise g
        and its Jacobian. The value-and-gradient kernels give both at the price of the
        gradient, so f and g are read from one evaluation per point (SharedEvaluation):
        about 4 ms an iteration less on the bundled model (docs/performance.md)."""
        sh = self._shared
        nlp = {"x": self.x, "p": self.p, "f": sh["f"](self.x, self.p),
               "g": sh["g"](self.x, self.p)}
        opts = dict(options)
        opts["hess_lag"] = self.hess_lag
        # lam_p would need derivatives of f and g in p, which the compiled value kernels
        # do not have; sensitivities come from the KKT system (sensitivity.py).
        opts["calc_lam_p"] = False
        opts["no_nlp_grad"] = True
        opts["grad_f"] = sh["grad_f"]
        opts["jac_g"] = sh["jac_g"]
        return ca.nlpsol("equilibrium", "ipopt", nlp, opts)


class SharedEvaluation:
    """fn(x, p), evaluated once per distinct (x, p) and kept for the next caller."""

    def __init__(self, fn: ca.Function):
        self.fn = fn
        self.key = None
        self.out = None

    def __call__(self, x: ca.DM, p: ca.DM):
        key = (np.asarray(x).tobytes(), np.asarray(p).tobytes())
        if key != self.key:
            self.out = self.fn(x, p)
            self.key = key
        return self.out


class SharedOutput(ca.Callback):
    """Some outputs of a SharedEvaluation as a CasADi Function of (x, p), with the
    names and sparsities of the evaluated function's outputs. No derivatives: the NLP
    is handed its grad f, Jacobian and Hessian."""

    def __init__(self, name: str, shared: SharedEvaluation, outputs):
        ca.Callback.__init__(self)
        self.shared, self.outputs = shared, list(outputs)
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return len(self.outputs)

    def get_name_in(self, i):
        return self.shared.fn.name_in(i)

    def get_name_out(self, i):
        return self.shared.fn.name_out(self.outputs[i])

    def get_sparsity_in(self, i):
        return self.shared.fn.sparsity_in(i)

    def get_sparsity_out(self, i):
        return self.shared.fn.sparsity_out(self.outputs[i])

    def eval(self, args):
        out = self.shared(args[0], args[1])
        return [out[k] for k in self.outputs]
