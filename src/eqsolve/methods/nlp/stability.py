"""Which equilibrium: the second-order check of an nlp heel state.

At a solution (x*, lam*) of the NLP (methods.nlp.model) the state is a strict local
minimum of the potential at its imposed heel when the Hessian of the Lagrangian
L = f + lam_g' g, H, is positive definite on the null space of the Jacobian J_A of the
active constraints: the heel row, the attitude rows, every bag's volume and gauge rows
(equalities), and the contact rows, strap rows and bounds (the trim held at heel 90 deg)
that are active, |lam| > slack (the rule sensitivity.py calls "strict").

Everything comes from symmetric indefinite factorisations (ldl.py: MUMPS' LDL' with
1x1 and 2x2 threshold pivots, the factorisation IPOPT itself uses) of the exact KKT
matrix K(sigma) = [[H - sigma I, J_A'], [J_A, 0]]:

- the inertia: by Sylvester's law and the Schur complement K(sigma) has m + (the number
  of eigenvalues of Z' H Z below sigma) negative eigenvalues, Z a basis of null(J_A),
  m the active rows (J_A of full rank). The pivots of a stable LDL' count them exactly
  unless an eigenvalue lies within rounding of sigma. With sigma = SIGMA, just below 0,
  K(sigma) is regular even where the reduced Hessian is singular;
- the smallest eigenvalue and its eigenvector: the upper-left block of K(sigma)^-1 is
  Z (Z' (H - sigma I) Z)^-1 Z' for an orthonormal Z, with eigenvalues 1 / (lambda -
  sigma) on the null space. Where no eigenvalue is below sigma, the largest of them is
  1 / (lambda_min - sigma), which a Lanczos iteration (lanczos_top: fixed start, full
  reorthogonalisation, a fixed stopping rule) on v -> [K(sigma)^-1 (v, 0)]_x finds in a
  few tens of solves with the one factorisation. Where the inertia counts eigenvalues
  below SIGMA, the shift moves down (each new shift's inertia says whether it is below
  them all) until it is below lambda_min, and the same iteration runs there.

stable: no eigenvalue below SIGMA and lambda_min > STABLE_TOL; min_curvature:
lambda_min. A state whose reduced Hessian is singular (a direction neutral to IPOPT's
tolerance) reads stable false, min_curvature its eigenvalue nearest 0. Both are null
only for a state that is not checked (not converged, or heel free), and where the
factorisation fails (it has not on any state tried: the bundled 0:5:90, 0:5:180 and
-180:5:180). Every step is deterministic (sequential MUMPS with a fixed ordering,
Lanczos from a fixed vector with a fixed stopping rule): the same state gives the
same bits.

soft_mode: what the eigenvector of lambda_min moves most (soft_mode()).

A negative curvature that is the mesh's. The test barge upright reads stable false,
min_curvature -4.7e-6: its straps hang slack by 3-9 mm (rows not active), so each bag
is free to turn about its own centre, and the eigenvector pair is exactly that, one
bag each, turning about the body's y axis with the pose at rest. The curvature is the
bag's hydrostatic term (-4.76e-6; membrane +3e-8, gravity +2e-11): a faceted sphere
spinning in the water, where a round one is neutral. It is no tolerance (the dense
spectrum gives it, 4e4 times IPOPT's), and no threshold tells it from a real negative
curvature without a scale for "the mesh's": with the bags meshed at 0.06 and 0.05 m it
is +2.7e-12 and +1.7e-10. The verdict is left as the second-order test gives it, and
soft_mode names the bag and its rotation (tests/test_methods_capsize.py).

Units: the NLP's, f = potential / W (m) over its scaled unknowns (h in m, angles in
rad, node displacements and bag-frame translations in DISPLACEMENT_SCALE = 0.01 m,
strap elongations in STRAP_SCALE = 1e-5 m, volume ratios, the attitude row r), Z
orthonormal in those unknowns: min_curvature is in m per unit^2 (times W, J per
unit^2). A direction mixes units, so its sign compares across models, its size only
between states of one model.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sps

from eqsolve.methods.nlp.ldl import factorise
from eqsolve.methods.nlp.model import DISPLACEMENT_SCALE, rodrigues
from eqsolve.methods.nlp.sensitivity import TINY, _ratio
from eqsolve.physics.pose import rotation

SIGMA = -1e-9  # the first shift, NLP units (m per unit^2): below 0 so a neutral K is regular
#: stable when lambda_min > STABLE_TOL (NLP units): below it the direction is neutral to
#: IPOPT's tolerance (1e-10 on f), such as a bag afloat on slack straps drifting fore
#: and aft (1.8e-12 on the test barge upright); the softest stiff direction of the
#: barge heeled 5-10 deg is 2.3e-8. Not a scale of the model: a curvature well above
#: it but negative is one the discrete potential has (module doc, "A negative
#: curvature that is the mesh's").
STABLE_TOL = 1e-10
LANCZOS_STEPS = 120  # at most; the bundled states take 10-40
LANCZOS_TOL = 1e-8  # stop when the top Ritz pair's residual is below this times theta
SHIFT_TRIES = 60  # shifts tried below SIGMA for a state with negative curvature


class _SparseCall:
    """A CasADi Function evaluated straight into numpy buffers (Function.buffer), its
    outputs as numpy arrays or scipy csc matrices of their fixed sparsity: converting a
    DM's nonzeros through Python lists cost more than the Hessian's evaluation."""

    def __init__(self, fn):
        self.buf, self.trigger = fn.buffer()
        self.out, self.shapes = [], []
        for j in range(fn.n_out()):
            sp = fn.sparsity_out(j)
            self.out.append(np.zeros(sp.nnz()))
            self.shapes.append((sp.shape, np.asarray(sp.row()), np.asarray(sp.colind()),
                                sp.is_dense() and sp.shape[1] == 1))
            self.buf.set_res(j, memoryview(self.out[-1]))

    def __call__(self, *args):
        keep = [np.ascontiguousarray(a, dtype=float).ravel() for a in args]
        for i, a in enumerate(keep):
            self.buf.set_arg(i, memoryview(a))
        self.trigger()
        res = []
        for o, (shape, row, colind, vector) in zip(self.out, self.shapes):
            res.append(o.copy() if vector else
                       sps.csc_matrix((o.copy(), row, colind), shape=shape))
        return res


def _sparse_call(nlp, name):
    cache = nlp.__dict__.setdefault("_stability_calls", {})
    if name not in cache:
        cache[name] = _SparseCall(getattr(nlp, name))
    return cache[name]


def kkt_parts(solver, sol):
    """(H (n, n) symmetric csc, g (m,), J (m, n) csr, bounds (lbx, ubx, lbg, ubg)) of
    the NLP at a converged Solution: what the second-order check and the heel slope
    both factorise."""
    model = solver.model
    nlp = model.nlp
    p = np.asarray(solver.p, float)
    (H,) = _sparse_call(nlp, "hess_lag")(sol.x, p, [1.0], sol.lam_g)
    H = (H + sps.triu(H, 1).T).tocsc()  # hess_lag gives the upper triangle
    g, J = _sparse_call(nlp, "jac_g")(sol.x, p)
    return H, g, J.tocsr(), model.bounds(sol.heel)


def active_system(solver, sol):
    """(H (n, n) symmetric csc, J_A (m, n) csr) at a converged Solution."""
    model = solver.model
    x, lam_g, lam_x = sol.x, sol.lam_g, sol.lam_x
    H, g, J, (lbx, ubx, lbg, ubg) = kkt_parts(solver, sol)
    eq = lbg == ubg
    ratio, _ = _ratio(g, lbg, ubg, lam_g)
    rows = np.flatnonzero(eq | (ratio > 1.0))
    bounded = np.flatnonzero(np.isfinite(lbx) | np.isfinite(ubx))
    rb, _ = _ratio(x[bounded], lbx[bounded], ubx[bounded], lam_x[bounded])
    held = bounded[(lbx[bounded] == ubx[bounded]) | (rb > 1.0)]
    # The elongation unknown of a slack strap (its row inactive) is held too: it is an
    # auxiliary of the smooth strap law (model._strap_kernels), coupled to nothing but its
    # own energy EA/(2 L0) e^2, so minimising over it leaves the physical potential
    # unchanged and its curvature (EA STRAP_SCALE^2 / (L0 W), 4.3e-7 on the bundled
    # model) is no direction of the body or a bag.
    active = np.zeros(len(g), bool)
    active[rows] = True
    slack = [lay.e0 + k for lay in model.layout for k in range(lay.n_straps)
             if not active[lay.strap_row0 + k]]
    held = np.union1d(held, np.asarray(slack, int))
    JB = sps.csr_matrix((np.ones(len(held)), (np.arange(len(held)), held)),
                        shape=(len(held), len(x)))
    return H, sps.vstack([J[rows], JB]).tocsr()


def kkt_matrix(H, JA, sigma=0.0):
    """[[H - sigma I, J_A'], [J_A, 0]] (csr)."""
    n = H.shape[0]
    return sps.bmat([[H - sigma * sps.identity(n), JA.T], [JA, None]], format="csr")


class ShiftedKKT:
    """The factorisation of K(sigma) with its inertia: `below` eigenvalues of the
    reduced Hessian lie below sigma, `null` pivots were null (sigma an eigenvalue to
    rounding); solve_x(v) = [K(sigma)^-1 (v, 0)]_x."""

    def __init__(self, H, JA, sigma):
        self.n, self.m, self.sigma = H.shape[0], JA.shape[0], float(sigma)
        self.K = kkt_matrix(H, JA, sigma)
        self.lu = factorise(self.K)
        self.below = self.lu.negative - self.m
        self.null = self.lu.null
        self._pad = np.zeros(self.m)

    def solve_x(self, v):
        return self.lu.solve(np.concatenate([v, self._pad]))[: self.n]

    def free(self):
        self.lu.free()


def negative_curvatures(H, JA, sigma=0.0) -> int:
    """The number of eigenvalues of the reduced Hessian below sigma (default: negative
    ones), from the inertia of K(sigma)."""
    k = ShiftedKKT(H, JA, sigma)
    k.free()
    return k.below


def lanczos_top(op, v0, steps=LANCZOS_STEPS, tol=LANCZOS_TOL):
    """(theta, unit vector): the largest eigenvalue of the symmetric operator op and its
    Ritz vector, by Lanczos from v0 with full reorthogonalisation; it stops when the
    Ritz pair's residual bound beta_k |s_k| is below tol * |theta| (or the space is
    exhausted). Deterministic: no random restart, the same bits for the same input."""
    q = np.asarray(v0, float) / np.linalg.norm(v0)
    Q, alpha, beta = [q], [], []
    prev = np.zeros_like(q)
    theta, s = 0.0, np.ones(1)
    for k in range(steps):
        w = op(Q[-1])
        a = float(Q[-1] @ w)
        w = w - a * Q[-1] - (beta[-1] * prev if beta else 0.0)
        B = np.array(Q)
        for _ in range(2):  # twice is enough (Kahan's "twice is enough")
            w = w - B.T @ (B @ w)
        alpha.append(a)
        b = float(np.linalg.norm(w))
        T_vals, T_vecs = sla.eigh_tridiagonal(np.array(alpha), np.array(beta))
        theta, s = T_vals[-1], T_vecs[:, -1]
        if b * abs(s[-1]) <= tol * abs(theta) or b <= 1e-13 * max(np.abs(alpha)) \
                or k == steps - 1:
            break
        prev = Q[-1]
        beta.append(b)
        Q.append(w / b)
    v = np.array(Q).T @ s
    return float(theta), v / np.linalg.norm(v)


def _start(n):
    """The fixed start vector of every Lanczos run."""
    return np.random.default_rng(0).standard_normal(n)


def smallest_eigenpair(H, JA):
    """(lambda_min, eigenvector (n,) in the unknowns, eigenvalues below SIGMA) of the
    reduced Hessian (module doc)."""
    k = ShiftedKKT(H, JA, SIGMA)
    below = k.below
    try:
        for _ in range(SHIFT_TRIES):
            if k.below <= 0 and k.null == 0:
                break
            if k.null:  # the shift is an eigenvalue to rounding: just below it
                sigma = k.sigma - 1e-3 * max(abs(k.sigma), STABLE_TOL)
            else:
                # the eigenvalue nearest below the shift, from the negative end of the
                # same operator; the next shift is as far again below it
                theta, _ = lanczos_top(lambda v: -k.solve_x(v), k.solve_x(_start(k.n)))
                lam = k.sigma - 1.0 / theta
                sigma = lam - max(abs(lam), k.sigma - lam)
            k.free()
            k = ShiftedKKT(H, JA, sigma)
        else:
            raise RuntimeError("no shift below the smallest eigenvalue")
        theta, v = lanczos_top(k.solve_x, k.solve_x(_start(k.n)))
        return k.sigma + 1.0 / theta, v, below
    finally:
        k.free()


def reduced_hessian_dense(H, JA) -> np.ndarray:
    """The whole spectrum of Z' H Z (dense; small problems), ascending."""
    A = JA.toarray()
    Q, R = sla.qr(A.T, mode="full")
    rank = int(np.sum(np.abs(np.diag(R)) > 1e-12 * max(np.abs(R).max(), TINY)))
    Z = Q[:, rank:]
    HZ = H @ Z
    return np.linalg.eigvalsh(Z.T @ HZ)


def _unit(a):
    """a / |a|, its sign fixed so that its largest component is positive (an eigenvector
    has no sign; the report should not flip with rounding)."""
    a = np.asarray(a, float)
    nrm = np.linalg.norm(a)
    if nrm <= 0:
        return [0.0, 0.0, 0.0]
    a = a / nrm
    if a[np.argmax(np.abs(a))] < 0:
        a = -a
    return [float(c) for c in a]


def _gyration(d):
    """(3, 3) mean of |d|^2 I - d d' over points d (n, 3) about their centroid: the
    mean square displacement of the points under a rotation omega is omega' I omega."""
    d = d - d.mean(axis=0)
    return (np.sum(d * d) * np.eye(3) - d.T @ d) / len(d)


def soft_mode(model, x, v) -> dict:
    """What the eigenvector v (in the NLP's unknowns) moves most: the body or a flexible
    bag, by a translation or a rotation, about which body-frame axis, and that motion's
    share.

    Each part's motion is measured in metres, as the mean square displacement of its
    points (the body: the hull's vertices; a bag: its nodes), which splits exactly into
    a translation, a rotation about the part's centroid and, for a bag, a change of
    shape (its gauge rows make the three orthogonal). The share is the motion's part of
    the sum over all parts; what it leaves is other motions and the bags' changes of
    shape. The body's translation is h (along the world vertical), its rotation trim and
    heel; a bag's translation is its frame's c, its rotation its w as an angular
    velocity (the derivative of rodrigues(w) along v's w)."""
    s = DISPLACEMENT_SCALE
    h, trim, heel = x[:3]
    R = rotation(heel, trim)  # body -> world
    Ry = rotation(0.0, trim)
    hull = np.asarray(model.system.hull.vertices, float)
    w_body = v[1] * np.array([0.0, 1.0, 0.0]) + v[2] * (Ry.T @ np.array([1.0, 0.0, 0.0]))
    cands = [(float(v[0] ** 2), "body", "translation", R.T @ np.array([0.0, 0.0, v[0]])),
             (float(w_body @ _gyration(hull) @ w_body), "body", "rotation", w_body)]
    total = cands[0][0] + cands[1][0]
    names = [b.name for b in model.system.problem.bags]
    for lay in model.layout:
        q0 = lay.q0
        t = s * v[q0 : q0 + 3]
        w = np.asarray(x[q0 + 3 : q0 + 6], float)
        dw = v[q0 + 3 : q0 + 6]
        eps = 1e-6
        dR = (rodrigues(w + eps * dw, np) - rodrigues(w - eps * dw, np)) / (2 * eps)
        S = dR @ rodrigues(w, np).T
        omega = np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2
        rot = float(omega @ _gyration(model.world_positions(x, lay)) @ omega)
        shape = float(s * s * np.sum(v[lay.u0 : lay.u0 + 3 * lay.n_nodes] ** 2) / lay.n_nodes)
        cands += [(float(t @ t), names[lay.bag], "translation", R.T @ t),
                  (rot, names[lay.bag], "rotation", R.T @ omega)]
        total += float(t @ t) + rot + shape
    share, part, motion, axis = max(cands, key=lambda c: c[0])  # first of equals: body
    return {"part": part, "motion": motion, "axis": _unit(axis),
            "share": float(min(max(share / max(total, TINY), 0.0), 1.0))}


def unchecked() -> dict:
    """The verdict's fields of a state that is not checked."""
    return {"stable": None, "min_curvature": None, "soft_mode": None}


def verdict(H, JA):
    """(stable, lambda_min, its eigenvector) of the reduced Hessian of H on null(J_A)
    (module doc): stable when no eigenvalue is below SIGMA and lambda_min > STABLE_TOL,
    so a singular reduced Hessian reads false."""
    lam, v, below = smallest_eigenpair(H, JA)
    return bool(below == 0 and lam > STABLE_TOL), float(lam), v


def state_stability(solver, sol) -> dict:
    """{"stable", "min_curvature", "soft_mode"} of a converged state at an imposed heel
    (module doc); all None only where the factorisation fails."""
    try:
        H, JA = active_system(solver, sol)
        stable, lam, v = verdict(H, JA)
    except (RuntimeError, ValueError, np.linalg.LinAlgError):
        return unchecked()
    if not np.isfinite(lam):
        return unchecked()
    return {"stable": stable, "min_curvature": lam,
            "soft_mode": soft_mode(solver.model, sol.x, v)}
