"""Which equilibrium: the second-order check of an nlp heel state.

At a solution (x*, lam*) of the NLP (methods.nlp.model) the state is a strict local
minimum of the potential at its imposed heel when the Hessian of the Lagrangian
L = f + lam_g' g, H, is positive definite on the null space of the Jacobian J_A of the
active constraints: the heel row, the attitude rows, every bag's volume and gauge rows
(equalities), and the contact rows, strap rows and bounds (the trim held at heel 90 deg)
that are active, |lam| > slack (the rule sensitivity.py calls "strict").

Two numbers, both from sparse factorisations of the KKT matrix:

- the inertia (`negative_curvatures`): by Sylvester's law and the Schur complement,
  K_eps = [[H, J_A'], [J_A, -eps I]] has m + (the number of negative eigenvalues of
  Z' H Z) negative eigenvalues, Z a basis of null(J_A), m the active rows, for eps
  small; a symmetric sparse elimination (SuperLU, diagonal pivots only, a symmetric
  minimum-degree ordering: K = L D L', eps keeps the pivots off zero) counts them; where
  SuperLU had to leave the diagonal the count is unknown (null). The verdict does not depend on how the unknowns are scaled.
- the eigenvalues nearest 0 (`reduced_eigenvalues`): the upper-left block of the
  inverse of K(sigma) = [[H - sigma I, J_A'], [J_A, 0]] is Z (Z' (H - sigma I) Z)^-1 Z'
  for an orthonormal Z, with eigenvalues 1 / (lambda_i - sigma) on the null space; one
  SuperLU factorisation (that of K_eps, shifted, with iterative refinement) and Lanczos (scipy eigsh) on v -> [K(sigma)^-1 (v, 0)]_x give
  the N_EIG eigenvalues nearest the shift. Where the inertia counts negative ones the
  most negative values of that operator (which="SA") are the negative eigenvalues.

stable: no negative curvature and lambda_min > STABLE_TOL; min_curvature: lambda_min.
Both null when the inertia cannot be trusted: it counts fewer negative pivots than
active rows (impossible in exact arithmetic), or a negative curvature that the bounded
search for negative eigenvalues (SA_MAXITER restarts) does not find. The pivots are
taken without a stability test on a matrix whose Schur complement carries J_A' J_A /
EPS, so a curvature below about 1e-6 of the largest entries can lose its sign; Lanczos
resolves those (min_curvature), the inertia the large negative ones. On the bundled
0:5:180 curve 3 of 37 states came out null this way (40, 100 and 105 deg), on
-180:5:180 14 of 73. The count is that fragile where the state has near-neutral
directions (curvatures 4e-9 to 4e-7, pivots down to 1e-15): on bundled states at 15
and 40 deg that read stable, of eps = 1e-12, 1e-11, ..., 1e-7 two count two negative
pivots more than the rows (1e-12 and 1e-11 at 15 deg, 1e-12 and 1e-8 at 40 deg), the
others none, and the Lanczos ends find no negative eigenvalue; the same equilibrium reached by 5 and 2.5 deg steps can read
true on one curve and null on the other. A null is therefore the check's limit, not a
property of the state.
`reduced_hessian_dense` forms Z (QR of J_A') and the whole spectrum, for tests.

A negative curvature that is the mesh's. The test barge upright reads stable false,
min_curvature -4.7e-6: its straps hang slack by 3-9 mm (rows not active), so each bag
is free to turn about its own centre, and the eigenvector pair is exactly that, one
bag each, turning about the body's y axis with the pose at rest. The curvature is the
bag's hydrostatic term (-4.76e-6; membrane +3e-8, gravity +2e-11): a faceted sphere
spinning in the water, where a round one is neutral. It is no tolerance (the dense
spectrum gives it, 4e4 times IPOPT's), and no threshold tells it from a real negative
curvature without a scale for "the mesh's": with the bags meshed at 0.06 and 0.05 m it
is +2.7e-12 and +1.7e-10. The verdict is left as the second-order test gives it; the
pose of such a state takes no part in the mode (tests/test_capsize.py).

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
import scipy.sparse.linalg as spla

from eqsolve.methods.nlp.sensitivity import TINY, _ratio, _to_csc

N_EIG = 3  # eigenvalues nearest the shift
SIGMA = -1e-9  # the shift, NLP units (m per unit^2): below 0 so a neutral K is regular
EPS = 1e-10  # the regularisation of K_eps for the inertia
#: stable when lambda_min > STABLE_TOL (NLP units): below it the direction is neutral to
#: IPOPT's tolerance (1e-10 on f), such as a bag afloat on slack straps drifting fore
#: and aft (1.8e-12 on the test barge upright); the softest stiff direction of the
#: barge heeled 5-10 deg is 2.3e-8. Not a scale of the model: a curvature well above
#: it but negative is one the discrete potential has (module doc, "A negative
#: curvature that is the mesh's").
STABLE_TOL = 1e-10


def active_system(solver, sol):
    """(H (n, n) symmetric csc, J_A (m, n) csr) at a converged Solution."""
    model = solver.model
    nlp = model.nlp
    p = np.asarray(solver.p, float)
    x, lam_g, lam_x = sol.x, sol.lam_g, sol.lam_x
    lbx, ubx, lbg, ubg = model.bounds(sol.heel)
    H = _to_csc(nlp.hess_lag(x, p, 1.0, lam_g))
    H = (H + H.T - sps.diags(H.diagonal())).tocsc()
    g, J = nlp.jac_g(x, p)
    g = np.asarray(g, float).ravel()
    J = _to_csc(J).tocsr()
    eq = lbg == ubg
    ratio, _ = _ratio(g, lbg, ubg, lam_g)
    rows = np.flatnonzero(eq | (ratio > 1.0))
    bounded = np.flatnonzero(np.isfinite(lbx) | np.isfinite(ubx))
    rb, _ = _ratio(x[bounded], lbx[bounded], ubx[bounded], lam_x[bounded])
    held = bounded[(lbx[bounded] == ubx[bounded]) | (rb > 1.0)]
    JB = sps.csr_matrix((np.ones(len(held)), (np.arange(len(held)), held)),
                        shape=(len(held), len(x)))
    return H, sps.vstack([J[rows], JB]).tocsr()


def _symmetric_lu(H, JA, shift, eps):
    """SuperLU of [[H - shift I, J_A'], [J_A, -eps I]] by symmetric elimination (diagonal
    pivots, one symmetric minimum-degree ordering): few fill-ins, as K = L D L'. The
    partial pivoting of the exact KKT matrix (zero block) fills in ~30 times more on the
    bundled model (8 s against 0.4 s)."""
    n, m = H.shape[0], JA.shape[0]
    K = sps.bmat([[H - shift * sps.identity(n), JA.T], [JA, -eps * sps.identity(m)]],
                 format="csc")
    return spla.splu(K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True})


def negative_curvatures(H, JA, eps=EPS):
    """The number of negative eigenvalues of the reduced Hessian (the inertia of K_eps),
    or None when the factorisation left the diagonal (then the count is not known)."""
    lu = _symmetric_lu(H, JA, 0.0, eps)
    # K = L D L' with U = D L': the signs of U's diagonal are the inertia (Sylvester).
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    d = lu.U.diagonal()
    if not np.all(np.isfinite(d)) or np.any(d == 0):
        return None
    return int(np.sum(d < 0)) - JA.shape[0]


REFINE = 3  # refinement steps of a K(sigma) solve on the K_eps factorisation
SA_MAXITER = 30  # Lanczos restarts in the search for negative eigenvalues
LM_MAXITER = 60  # Lanczos restarts in the search for the eigenvalues nearest sigma


def reduced_eigenvalues(H, JA, k=N_EIG, sigma=SIGMA, which="LM") -> np.ndarray:
    """Eigenvalues of the reduced Hessian Z' H Z, ascending: the k nearest sigma
    ("LM"), or the k negative ones nearest 0 (which="SA", sigma below 0).

    K(sigma) (zero lower block) is solved by iterative refinement on the factorisation
    with -EPS I there, whose error contracts by O(EPS) a step."""
    n, m = H.shape[0], JA.shape[0]
    K = sps.bmat([[H - sigma * sps.identity(n), JA.T], [JA, None]], format="csr")
    lu = _symmetric_lu(H, JA, sigma, EPS)
    pad = np.zeros(m)

    def op(v):
        b = np.concatenate([np.ravel(v), pad])
        y = lu.solve(b)
        for _ in range(REFINE):
            y = y + lu.solve(b - K @ y)
        return y[:n]

    k = max(1, min(k, n - m - 1))
    A = spla.LinearOperator((n, n), matvec=op, dtype=float)
    # ARPACK's default start is a random vector: the digits of min_curvature, and the
    # Lanczos iteration count, then depend on the process (a study worker against the
    # serial run). A fixed start, mapped once into the operator's range (the tangent
    # space of the active constraints), makes the search nearest sigma reproducible. The
    # negative-end search below still varies in its last digits from call to call
    # (measured: 1e-13 relative on the same matrices), most likely because ARPACK draws
    # the vectors of its restarts from a random seed it keeps between calls
    # (docs/theory.md, section 7).
    v0 = op(np.random.default_rng(0).standard_normal(n))
    if which != "SA":
        # Bounded as the search below: on a tension-field state (wrinkled skin, a
        # cluster of near-zero curvatures near sigma) the unbounded default ran for
        # minutes. What converged are the eigenvalues nearest sigma; none is an error.
        try:
            mu = spla.eigsh(A, k=k, which=which, return_eigenvectors=False, tol=1e-9,
                            v0=v0, maxiter=LM_MAXITER)
        except spla.ArpackNoConvergence as e:
            mu = np.asarray(e.eigenvalues, float)
            if mu.size == 0:
                raise
        return np.sort(sigma + 1.0 / mu)
    # Without an eigenvalue below sigma the smallest values of the operator are the
    # cluster 1 / lambda of the stiff directions near 0+, on which Lanczos does not
    # converge (minutes on the bundled model): bounded, and what converged is kept.
    try:
        mu = spla.eigsh(A, k=k, which=which, return_eigenvectors=False, tol=1e-9,
                        maxiter=SA_MAXITER, v0=v0)
    except spla.ArpackNoConvergence as e:
        mu = np.asarray(e.eigenvalues, float)
    mu = mu[mu < 0]
    return np.sort(sigma + 1.0 / mu)


def reduced_hessian_dense(H, JA) -> np.ndarray:
    """The whole spectrum of Z' H Z (dense; small problems), ascending."""
    A = JA.toarray()
    Q, R = sla.qr(A.T, mode="full")
    rank = int(np.sum(np.abs(np.diag(R)) > 1e-12 * max(np.abs(R).max(), TINY)))
    Z = Q[:, rank:]
    HZ = H @ Z
    return np.linalg.eigvalsh(Z.T @ HZ)


def state_stability(solver, sol) -> dict:
    """{"stable", "min_curvature"} of a converged state at an imposed heel (module doc);
    both None when the KKT matrix cannot be factorised (a degenerate state)."""
    try:
        H, JA = active_system(solver, sol)
        n_neg = negative_curvatures(H, JA)
        if n_neg is None or n_neg < 0:  # fewer negative pivots than active rows: the
            return {"stable": None, "min_curvature": None}  # pivots lost their sign
        ev = list(reduced_eigenvalues(H, JA))
        if n_neg > 0:
            neg = list(reduced_eigenvalues(H, JA, k=min(n_neg, N_EIG), which="SA"))
            if not neg and min(ev) > 0:
                # the inertia counts a negative curvature that the eigenvalue search
                # does not find: the two disagree, and the verdict is not known
                return {"stable": None, "min_curvature": None}
            ev += neg
    except (RuntimeError, ValueError, spla.ArpackNoConvergence, np.linalg.LinAlgError):
        return {"stable": None, "min_curvature": None}
    lam = float(min(ev))
    if not np.isfinite(lam):
        return {"stable": None, "min_curvature": None}
    return {"stable": bool(n_neg == 0 and lam > STABLE_TOL), "min_curvature": lam}
