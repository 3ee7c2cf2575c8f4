"""Derivatives of an nlp heel state with respect to the NLP parameters.

At a solution (x*, lam*) of  min f(x, p)  s.t.  lbg <= g(x, p) <= ubg, lbx <= x <= ubx
(eqsolve.nlp_model.EquilibriumNLP; p = [design gauge pressure of every bag (Pa), body
mass (kg), body CG z (m, body frame)]) the implicit-function theorem on the KKT
conditions gives, for every parameter at once,

    [ H     J_A' ] [ dx/dp     ]     [ d(grad_x L)/dp ]
    [ J_A   -D   ] [ dlam_A/dp ] = - [ d(g_A)/dp      ]          (KKT)

with L = f + lam_g' g (CasADi's sign), H its Hessian in x (from the NLP's own
assembled `hess_lag`, an upper triangle made symmetric), J_A the Jacobian rows of
the equality constraints, of the inequality constraints that are not clearly
inactive, and of the bounds (rows e_i') likewise. D is diagonal: 0 on equality rows,
slack_i / |lam_i| on an inequality row or bound. That last term is the linearised
complementarity |lam_i| dslack_i + slack_i d|lam_i| = 0 of the interior-point
solution IPOPT returns (lam_i slack_i = mu, the final barrier parameter), as in
sIPOPT (Pirnay, Lopez-Negrete and Biegler, Math. Prog. Comp. 4, 2012):

- strictly active (|lam| >> slack): D ~ 0, the row is held, dslack = 0;
- clearly inactive (|lam| / slack < RATIO_DROP): left out, dlam = 0;
- in between (a contact node a few micrometres off the hull with a few millinewtons
  on it, a strap at its rest length): the smooth derivative of the barrier solution,
  which is what re-solved states follow. A hard active/inactive choice there gives a
  one-sided derivative that finite differences straddle (activity="strict" keeps that
  choice, |lam| > slack, for comparison).

The heel row is an equality, and the righting moment is M = -W lam_heel (W the
weight the objective is scaled by), so

    dM/dp = -W dlam_heel/dp,    dGZ/dp = (dM/dp) / W.

K is factorised once for all parameters (solve_kkt: MUMPS through CasADi, or scipy's
SuperLU). The right-hand side comes from CasADi AD of the parameter-dependent element groups
only (EquilibriumNLP.groups with a p_map: the gas groups carry the pressures, the
body's gravity group its mass and CG height). The rest of the objective, the rigid
hydrostatics in particular (a numpy Callback with reverse derivatives only), does not
depend on p and contributes nothing there.

Rigid bags have no pressure in the NLP at all (they keep their design shape whatever
the gas does), so their dM/dp_bag is exactly 0.

`activity_margin` reports the closest call: the smallest max(|lam|/slack, slack/|lam|)
over all inequality rows and bounds, in the NLP's scaled units (f in m, rows in m). A
value near 1 means some row is degenerate (the derivative is then the barrier one and
changes quickly with p); strictly complementary it is large.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from eqsolve.methods.nlp.ipopt import NLPSolver

TINY = 1e-300  # guards the |lam| / slack ratios
RATIO_DROP = 1e-8  # |lam| / slack below this: the row is inactive, dlam = 0
RESIDUAL_RETRY = 1e-8  # relative KKT residual above which MUMPS's answer is redone by SuperLU
FIELDS = (
    "d_righting_moment_d_pressure_Nm_per_Pa",
    "d_gz_d_pressure_m_per_Pa",
    "per_bag",
    "d_righting_moment_d_cg_height_Nm_per_m",
    "d_righting_moment_d_body_mass_Nm_per_kg",
)


@dataclass
class KKTDerivatives:
    """The full derivative of one solution with respect to p (n_p parameters).

    dx_dp      : (n_x, n_p) d x* / dp (NLP units)
    dlam_dp    : (n_g, n_p) d lam_g* / dp (zero on inactive rows)
    n_active   : number of active inequality rows
    n_bound    : number of unknowns held on an active bound
    margin     : activity margin (module doc), inf when there are no inequalities
    residual   : relative residual of the KKT solve
    wall_s     : time of the whole computation, s
    """

    dx_dp: np.ndarray
    dlam_dp: np.ndarray
    n_active: int
    n_bound: int
    margin: float
    residual: float
    wall_s: float


class _ParameterJacobians:
    """CasADi Functions (x, p, lam_g) -> d(grad_x L)/dp (n_x, n_p), dg/dp (n_g, n_p),
    built once per NLP from its parameter-dependent element groups."""

    def __init__(self, nlp):
        x, p = nlp.x, nlp.p
        lam = ca.MX.sym("lam_g", nlp.n_g)
        L = ca.MX(0)
        g = ca.MX.zeros(nlp.n_g, 1) if nlp.n_g else ca.MX(0, 1)
        self.groups = []
        for grp in nlp.groups:
            if grp.p_map is None or not np.any(grp.p_map >= 0):
                continue
            self.groups.append(grp.name)
            vals = grp.values(x, p)  # (1, n_e)
            if grp.rows is None:
                L = L + ca.sum2(vals)
            else:
                S = sps.csc_matrix(
                    (np.ones(grp.n_elements), (grp.rows, np.arange(grp.n_elements))),
                    shape=(nlp.n_g, grp.n_elements),
                )
                rows_val = ca.mtimes(ca.DM(S), vals.T)
                g = g + rows_val
                L = L + ca.dot(lam, rows_val)
        Lxp = ca.jacobian(ca.gradient(L, x), p)
        gp = ca.jacobian(g, p)
        self.fn = ca.Function("param_jacobians", [x, p, lam], [Lxp, gp])

    def __call__(self, x, p, lam):
        Lxp, gp = self.fn(x, p, lam)
        return _to_csc(Lxp), _to_csc(gp)


def _to_csc(m) -> sps.csc_matrix:
    m = ca.DM(m)
    sp = m.sparsity()
    return sps.csc_matrix(
        (np.asarray(m.nonzeros(), float), np.asarray(sp.row()), np.asarray(sp.colind())),
        shape=m.shape,
    )


def parameter_jacobians(solver) -> _ParameterJacobians:
    """The parameter Jacobians of a solver's NLP, built on first use and kept on the
    solver (NLPSolver.parameter_jacobians) for its later states."""
    if solver.parameter_jacobians is None:
        solver.parameter_jacobians = _ParameterJacobians(solver.model.nlp)
    return solver.parameter_jacobians


def _ratio(value, lower, upper, lam):
    """(|lam| / slack, slack) of rows or bounds lower <= value <= upper (n,), with
    multipliers lam (CasADi: lam < 0 at the lower bound, > 0 at the upper)."""
    slack = np.maximum(np.minimum(value - lower, upper - value), 0.0)
    return (np.abs(lam) + TINY) / (slack + TINY), slack


def solve_kkt(K: sps.csc_matrix, rhs: np.ndarray, linear_solver: str = "mumps") -> np.ndarray:
    """K X = rhs for the symmetric indefinite KKT matrix K (n, n) and rhs (n, n_p).

    "mumps": CasADi's MUMPS interface (the factorisation IPOPT uses), about ten times
    faster than SuperLU here: the pose unknowns and each bag's volume row are dense
    rows and columns of K, which SuperLU's column orderings fill in (measured at 2.3k
    unknowns: 0.04 s against 0.3-0.6 s). "splu": scipy's SuperLU. A factorisation that
    fails or gives non-finite values falls back to SuperLU, which raises RuntimeError
    on an exactly singular K.
    """
    if linear_solver == "mumps" and ca.has_linsol("mumps"):
        Kc = K.tocsc()
        Kc.sort_indices()
        sp = ca.Sparsity(Kc.shape[0], Kc.shape[1], Kc.indptr.tolist(), Kc.indices.tolist())
        Kdm = ca.DM(sp, Kc.data)
        try:
            ls = ca.Linsol("kkt", "mumps", sp)
            ls.sfact(Kdm)
            ls.nfact(Kdm)
            X = np.asarray(ls.solve(Kdm, ca.DM(rhs)), float).reshape(rhs.shape)
            if np.all(np.isfinite(X)):
                return X
        except RuntimeError:
            pass
    elif linear_solver not in ("mumps", "splu"):
        raise ValueError(f"unknown linear solver {linear_solver!r}")
    return spla.splu(K.tocsc()).solve(rhs)


def kkt_derivatives(solver, sol, p=None, linear_solver: str = "mumps",
                    activity: str = "barrier") -> KKTDerivatives:
    """d(x*, lam*)/dp of a converged Solution by the KKT system (module doc).

    activity : "barrier" (default) every inequality row and bound with
               |lam| / slack > RATIO_DROP enters with its complementarity row
               J_i dx - (slack_i / |lam_i|) dlam_i = -dg_i/dp; "strict": rows with
               |lam| > slack enter as equalities, the others are left out.
    """
    t0 = time.perf_counter()
    model = solver.model
    nlp = model.nlp
    p = np.asarray(solver.p if p is None else p, float)
    x, lam_g, lam_x = sol.x, sol.lam_g, sol.lam_x
    lbx, ubx, lbg, ubg = model.bounds(sol.heel)
    n_x, n_g, n_p = len(x), len(lam_g), len(p)

    H = _to_csc(nlp.hess_lag(x, p, 1.0, lam_g))
    H = (H + H.T - sps.diags(H.diagonal())).tocsc()
    g, J = nlp.jac_g(x, p)
    g = np.asarray(g, float).ravel()
    J = _to_csc(J)
    Lxp, gp = parameter_jacobians(solver)(x, p, lam_g)

    # Constraint rows then bound rows (Jacobian e_i, no parameter dependence).
    eq = lbg == ubg
    bounded = np.flatnonzero(np.isfinite(lbx) | np.isfinite(ubx))
    value = np.concatenate([g, x[bounded]])
    lower = np.concatenate([lbg, lbx[bounded]])
    upper = np.concatenate([ubg, ubx[bounded]])
    lam = np.concatenate([lam_g, lam_x[bounded]])
    is_eq = np.concatenate([eq, np.zeros(len(bounded), bool)])
    ratio, slack = _ratio(value, lower, upper, lam)
    ineq = ~is_eq
    margin = float(np.min(np.maximum(ratio[ineq], 1.0 / ratio[ineq]))) if ineq.any() else np.inf
    if activity == "barrier":
        keep = is_eq | (ratio > RATIO_DROP)
        d = np.where(is_eq, 0.0, slack / (np.abs(lam) + TINY))
    elif activity == "strict":
        keep = is_eq | (ratio > 1.0)
        d = np.zeros(len(lam))
    else:
        raise ValueError(f"unknown activity rule {activity!r}")
    rows = np.flatnonzero(keep)
    JB = sps.csr_matrix((np.ones(len(bounded)), (np.arange(len(bounded)), bounded)),
                        shape=(len(bounded), n_x))
    JA = sps.vstack([J, JB]).tocsr()[rows]
    gpA = sps.vstack([gp, sps.csr_matrix((len(bounded), n_p))]).tocsr()[rows]
    K = sps.bmat([[H, JA.T], [JA, -sps.diags(d[rows])]], format="csc")
    rhs = -sps.vstack([Lxp, gpA]).toarray()
    sol_k = solve_kkt(K, rhs, linear_solver)
    scale = max(np.abs(rhs).max(), TINY)
    residual = float(np.abs(K @ sol_k - rhs).max() / scale)
    if residual > RESIDUAL_RETRY and linear_solver != "splu":
        sol_k = solve_kkt(K, rhs, "splu")
        residual = float(np.abs(K @ sol_k - rhs).max() / scale)

    dx = sol_k[:n_x]
    dlam_all = np.zeros((len(lam), n_p))
    dlam_all[rows] = sol_k[n_x:]
    active = ineq & (ratio > 1.0)
    return KKTDerivatives(dx, dlam_all[:n_g], int(active[:n_g].sum()),
                          int(active[n_g:].sum()), margin, residual,
                          time.perf_counter() - t0)


def state_sensitivities(solver, sol, with_diagnostics: bool = True) -> dict:
    """The docs/reference.md `sensitivity` fields of one converged nlp state.

    d_righting_moment_d_pressure_Nm_per_Pa : dM/dp0 with every bag's design gauge
        pressure raised together (the sum of per_bag), N m / Pa
    d_gz_d_pressure_m_per_Pa               : that divided by the weight W, m / Pa
    per_bag                                : {bag name: dM/dp_bag}, N m / Pa (0 for a
                                             rigid bag, exactly)
    d_righting_moment_d_cg_height_Nm_per_m : dM/dz_G, the body's CG raised in the body
                                             frame (problem file center_of_gravity[2]),
                                             N m / m
    d_righting_moment_d_body_mass_Nm_per_kg: dM/dm_body at fixed CG, N m / kg
    and, with_diagnostics, "kkt": {n_active_inequalities, n_active_bounds,
    activity_margin, residual, wall_s} (or {error} and every value None when the
    KKT matrix is singular: a degenerate state has no derivative).

    nlp.solve_curve adds it to each converged state's record when settings["sensitivity"].
    """
    model = solver.model
    W = model.W
    bags = model.system.problem.bags
    try:
        d = kkt_derivatives(solver, sol)
    except RuntimeError as err:  # a singular KKT matrix: a degenerate state
        out = {k: None for k in FIELDS}
        out["per_bag"] = {b.name: (0.0 if b.rigid else None) for b in bags}
        if with_diagnostics:
            out["kkt"] = {"error": f"KKT system not solved: {err}"}
        return out
    dM = -W * d.dlam_dp[0]  # (n_p,)
    nb = len(bags)
    per_bag = {b.name: (0.0 if b.rigid else float(dM[i])) for i, b in enumerate(bags)}
    total = float(sum(per_bag.values()))
    out = {
        "d_righting_moment_d_pressure_Nm_per_Pa": total,
        "d_gz_d_pressure_m_per_Pa": total / W,
        "per_bag": per_bag,
        "d_righting_moment_d_cg_height_Nm_per_m": float(dM[nb + 1]),
        "d_righting_moment_d_body_mass_Nm_per_kg": float(dM[nb]),
    }
    if with_diagnostics:
        out["kkt"] = {
            "n_active_inequalities": d.n_active,
            "n_active_bounds": d.n_bound,
            "activity_margin": d.margin,
            "residual": d.residual,
            "wall_s": d.wall_s,
        }
    return out


class RigidSensitivities:
    """The `sensitivity` fields of drainage states (every bag rigid) of one system: the
    rigid nlp (six unknowns) is solved at each drainage pose, where it converges in a
    few iterations, and differentiated like any nlp state. Pressure derivatives are 0
    (exactly: rigid bags). The rigid nlp is built once, for every state of the system."""

    def __init__(self, system, ref_pose):
        """ref_pose: (h, trim, heel) of a drainage state of `system`."""
        self.system = system
        rigid = dataclasses.replace(system, problem=system.problem.with_rigid_bags())
        self.solver = NLPSolver(rigid, ref_pose)

    def __call__(self, heel, trim, h, with_diagnostics: bool = True) -> dict:
        """The fields at the drainage pose (heel, trim in rad, h in m); None values if the
        rigid nlp fails there."""
        solver = self.solver
        sol = solver.solve(heel, None, x0=solver.model.initial_guess((h, trim, heel)))
        if not sol.success:
            out = {k: None for k in FIELDS}
            out["per_bag"] = {b.name: 0.0 for b in self.system.problem.bags}
            out["d_righting_moment_d_pressure_Nm_per_Pa"] = 0.0
            out["d_gz_d_pressure_m_per_Pa"] = 0.0
            if with_diagnostics:
                out["kkt"] = {"error": f"rigid nlp at the drainage pose: {sol.status}"}
            return out
        return state_sensitivities(solver, sol, with_diagnostics)


def rigid_state_sensitivities(system, heel, trim, h, with_diagnostics: bool = True) -> dict:
    """RigidSensitivities of one drainage state (heel, trim in rad, h in m)."""
    return RigidSensitivities(system, (h, trim, 0.0))(heel, trim, h, with_diagnostics)
