"""The design loop: the least bag pressure whose curve meets a required righting moment.

The command line is `eqsolve design` (eqsolve.cli.design); this module solves and writes.
FILE.csv has the columns heel_deg,min_righting_moment_Nm. The design variables are one
gauge pressure for every flexible bag, or with --per-pair one per pair of mirrored bags
(same x and z, opposite y: front and rear on the bundled model). Rigid bags keep their
pressure: it does not enter their model.

Sequential convex programming with a trust region (docs/sensitivity.md):

1. At the iterate q_k solve the nlp states at the required heels (a continuation from
   0 deg, as the curve solver does) and their dual sensitivities dM/dq
   (eqsolve.sensitivity: the KKT system, no extra solves).
2. Linearise M_h(q) ~ M_h(q_k) + G_h (q - q_k) and solve two linear programs with cvxpy
   inside |q - q_k| <= Delta and p_min <= q <= p_max: first the least linearised
   shortfall theta* = min sum_h max(0, R_h + margin - M_lin,h), then the least total
   bag pressure among the steps that keep that shortfall (a steering step: feasibility
   first, pressure second).
3. Re-solve the nlp states at the trial point. Accept it when the exact penalty merit
   phi = total pressure / p_max + rho * shortfall / M_ref falls by at least a tenth of
   what the linear model predicted; grow or shrink Delta as usual.
4. Stop when the iterate meets the requirement on its re-solved states and the step is
   below xtol (met), or when no step within the bounds reduces the linearised shortfall
   (unreachable: the report gives the shortfall at the best pressures found), when
   the trust region collapses (stalled), or after --max-iter iterations.

Finally the curve at the design pressures is solved afresh by the curve solver
(DIR/verified/, the same files as `eqsolve --out`), and the requirement is checked on
it: the status is "met" only when that curve meets it.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from eqsolve import __version__
from eqsolve.errors import InputError
from eqsolve.methods import registry
from eqsolve.methods.drainage import RigidFloat, continuation_order
from eqsolve.methods.nlp.sensitivity import kkt_derivatives
from eqsolve.methods.nlp.solver import NLPSolver, solve_with_retries
from eqsolve.physics.system import build_system
from eqsolve.report.document import build_document, dumps
from eqsolve.report.files import atomic_write, table_csv, write_results
from eqsolve.results import as_state, curve_from_document

P_MIN, P_MAX = 1000.0, 50000.0  # Pa gauge: default design range (the paper's study: 5-50 kPa)
MAX_ITER = 20
XTOL_REL = 1e-4  # step below this fraction of p_max: converged
# The linear model aims this fraction of max|R| above the requirement: more than the
# scatter of M between two converged solves of one state (another continuation path,
# or an IPOPT exit at its acceptable level: ~1e-5 relative), so the fresh curve
# verifies it.
MARGIN_REL = 1e-4
CHAIN_STEP_DEG = 5.0  # the first evaluation and the verified curve step at most this
ETA_ACCEPT, ETA_GOOD = 0.1, 0.75
COLUMNS = ("heel_deg", "min_righting_moment_Nm")


# --------------------------------------------------------------------------- input


def read_requirement(path) -> tuple[list, list]:
    """(heels_deg ascending, minimum righting moments N m) from FILE.csv.

    Header row heel_deg,min_righting_moment_Nm (any column order, no other columns);
    blank lines and lines starting with # are skipped; heels unique, in [-180, 180].
    """
    f = str(path)
    p = Path(path)
    if not p.is_file():
        raise InputError(f, "file", "no such file")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f, "file", f"cannot read it: {err}") from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]  # fmt: skip
    if not lines:
        raise InputError(f, "header", f"empty: expected the columns {','.join(COLUMNS)}")
    rows = list(csv.reader([ln for _, ln in lines]))
    header = [h.strip() for h in rows[0]]
    if sorted(header) != sorted(COLUMNS):
        raise InputError(f, "header", f"expected the columns {','.join(COLUMNS)}, "
                         f"got {','.join(header)}")  # fmt: skip
    ih, im = header.index(COLUMNS[0]), header.index(COLUMNS[1])
    heels, req = [], []
    for (lineno, _), row in zip(lines[1:], rows[1:], strict=True):
        if len(row) != 2:
            raise InputError(f, f"line {lineno}", f"expected 2 values, got {len(row)}")
        vals = []
        for k, name in ((ih, COLUMNS[0]), (im, COLUMNS[1])):
            try:
                v = float(row[k])
            except ValueError:
                raise InputError(f, f"line {lineno}: {name}",
                                 f"not a number: {row[k].strip()!r}") from None
            if not math.isfinite(v):
                raise InputError(f, f"line {lineno}: {name}", f"not finite: {row[k]!r}")
            vals.append(v)
        if abs(vals[0]) > 180.0:
            raise InputError(f, f"line {lineno}: heel_deg", f"{vals[0]:g} is outside [-180, 180]")
        if any(abs(vals[0] - h) < 1e-9 for h in heels):
            raise InputError(f, f"line {lineno}: heel_deg", f"heel {vals[0]:g} given twice")
        heels.append(vals[0] + 0.0)
        req.append(vals[1])
    if not heels:
        raise InputError(f, "rows", "no requirement rows below the header")
    order = np.argsort(heels)
    return [heels[i] for i in order], [req[i] for i in order]


@dataclass
class Group:
    name: str
    bags: list  # indices into Problem.bags


def pressure_groups(problem, per_pair: bool) -> list:
    """The design variables: one group of every flexible bag, or (per_pair) one group per
    pair of flexible bags mirrored about the centre plane (a bag without a mirror image
    is a group of its own)."""
    flex = [i for i, b in enumerate(problem.bags) if not b.rigid]
    if not per_pair:
        return [Group("all", flex)]
    groups, used = [], set()
    for i in flex:
        if i in used:
            continue
        ci = np.asarray(problem.bags[i].center, float)
        mate = None
        for j in flex:
            if j == i or j in used:
                continue
            cj = np.asarray(problem.bags[j].center, float)
            tol = 0.25 * max(problem.bags[i].radius, problem.bags[j].radius)
            if abs(ci[0] - cj[0]) < tol and abs(ci[2] - cj[2]) < tol and abs(ci[1] + cj[1]) < tol:
                mate = j
                break
        members = [i] if mate is None else [i, mate]
        used.update(members)
        groups.append(Group(_group_name([problem.bags[k].name for k in members]), members))
    return groups


def _group_name(names) -> str:
    """'front' for front_port + front_starboard, else the names joined by '+'."""
    if len(names) == 1:
        return names[0]
    a, b = names
    k = 0
    while k < min(len(a), len(b)) and a[k] == b[k]:
        k += 1
    prefix = a[:k].rstrip("_- ")
    return prefix if prefix else "+".join(names)


# --------------------------------------------------------------------------- evaluation


def continuation_heels(heels) -> list:
    """The required heels, 0, and every multiple of CHAIN_STEP_DEG between: the path of
    a curve run `--heel 0:5:...`, so that the design states lie on the curve's branch."""
    lo, hi = min(min(heels), 0.0), max(max(heels), 0.0)
    grid = CHAIN_STEP_DEG * np.arange(math.ceil(lo / CHAIN_STEP_DEG - 1e-9),
                                      math.floor(hi / CHAIN_STEP_DEG + 1e-9) + 1)
    return sorted(set(float(h) for h in heels) | {float(g) + 0.0 for g in grid})


@dataclass
class Evaluation:
    """The re-solved states at the required heels for one vector of group pressures."""

    q: np.ndarray  # (k,) Pa
    ok: bool
    M: np.ndarray  # (n_h,) N m
    G: np.ndarray  # (n_h, k) dM/dq, N m / Pa
    sols: dict = field(default_factory=dict)  # heel_deg -> Solution (0 included)
    failed: list = field(default_factory=list)  # heels that did not converge
    wall_s: float = 0.0
    solves: int = 0


class Evaluator:
    """One NLP for the whole design run: the pressures are NLP parameters, so a new
    design point is a change of p, not a rebuild."""

    def __init__(self, problem, groups, heels_deg):
        self.problem = problem
        self.groups = groups
        self.heels = list(heels_deg)
        self.chain_heels = continuation_heels(self.heels)
        self.order, self.start = continuation_order(self.chain_heels)
        system = build_system(problem)
        rig = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
        self.solver = NLPSolver(system, (rig.h, rig.trim, 0.0))
        self.design_x0 = self.solver.model.initial_guess((rig.h, rig.trim, 0.0))
        self.base_p = self.solver.p.copy()
        self.n_bags = len(problem.bags)
        self.A = np.zeros((self.n_bags, len(groups)))  # bag pressures = base + A q
        for j, g in enumerate(groups):
            self.A[g.bags, j] = 1.0
        self.mask = self.A.sum(axis=1) > 0

    def bag_pressures(self, q) -> np.ndarray:
        p = self.base_p[: self.n_bags].copy()
        p[self.mask] = (self.A @ np.asarray(q, float))[self.mask]
        return p

    def evaluate(self, q, warm: Evaluation | None = None) -> Evaluation:
        """States at every required heel for group pressures q, and dM/dq.

        Without `warm`: cold at 0 deg from the design shape, then a continuation in heel
        over continuation_heels, as the curve solver does. With `warm` (a nearby design
        point): only 0 and the required heels, each warm-started from its own state
        there; a failure falls back to the continuation from the neighbouring heel.
        """
        t0 = time.perf_counter()
        s = self.solver
        s.p = self.base_p.copy()
        s.p[: self.n_bags] = self.bag_pressures(q)
        sols, failed, solves = {}, [], 0
        last = {}
        for i in self.order:
            h = self.chain_heels[i]
            if warm is not None and h != 0.0 and h not in self.heels:
                continue
            side = "up" if i >= self.start else "down"
            heel = np.radians(h)
            sol = None
            if warm is not None and h in warm.sols:
                sol = s.solve(heel, warm.sols[h])
                solves += 1
            if sol is None or not sol.success:
                prev = last.get(side, sols.get(0.0))
                if prev is None:
                    sol = s.solve(heel, None, x0=s.model.initial_guess(
                        (self.design_x0[0], self.design_x0[1], heel)))
                    solves += 1
                else:
                    sol, _ = solve_with_retries(s, heel, prev, self.design_x0)
                    solves += 1
            if sol.success:
                sols[h] = sol
                last[side] = sol
            else:
                failed.append(h)
        n_h, k = len(self.heels), len(self.groups)
        M, G = np.full(n_h, np.nan), np.full((n_h, k), np.nan)
        W = s.model.W
        for a, h in enumerate(self.heels):
            if h in sols:
                M[a] = -sols[h].lam_g[0] * W
                dM = -W * kkt_derivatives(s, sols[h]).dlam_dp[0][: self.n_bags]
                G[a] = dM @ self.A
        return Evaluation(np.asarray(q, float).copy(), not failed, M, G, sols, failed,
                          time.perf_counter() - t0, solves)


# --------------------------------------------------------------------------- SCP


@dataclass
class DesignResult:
    status: str  # "met" | "unreachable" | "iteration_cap" | "stalled" | "failed"
    message: str
    q: np.ndarray
    best: Evaluation
    iterations: list
    rho: float


def _lp_step(ev: Evaluation, R, margin, c, lo, hi, delta, p_ref, m_ref):
    """The steering step of the linearised subproblem: (q_new, theta_lin, duals) or None."""
    # cvxpy takes 1.7 s to import: only the design loop pays it, not every command
    import cvxpy as cp

    k = len(ev.q)
    z0 = ev.q / p_ref
    Gs = ev.G * p_ref / m_ref  # (n_h, k): scaled moments per scaled pressure
    Ms, Rs = ev.M / m_ref, (np.asarray(R) + margin) / m_ref
    z = cp.Variable(k)
    t = cp.Variable(len(Ms), nonneg=True)
    lin = Ms + Gs @ (z - z0) + t >= Rs
    box = [z >= np.maximum(lo / p_ref, z0 - delta / p_ref),
           z <= np.minimum(hi / p_ref, z0 + delta / p_ref)]  # fmt: skip
    feas = cp.Problem(cp.Minimize(cp.sum(t)), [lin] + box)
    _solve_lp(feas)
    if feas.status not in ("optimal", "optimal_inaccurate"):
        return None
    theta = float(feas.value)
    z_feas = np.asarray(z.value, float)
    # second LP: least pressure among the steps that keep the least shortfall; if it
    # fails (an "optimal_inaccurate" theta can make the cap infeasible) the feasibility
    # step is taken, so a step that lowers the shortfall is never lost
    cap = cp.sum(t) <= theta + 1e-9 * (1.0 + theta)
    lin2 = Ms + Gs @ (z - z0) + t >= Rs
    opt = cp.Problem(cp.Minimize(c @ z), [lin2, cap] + box)
    _solve_lp(opt)
    z_step = np.asarray(z.value, float) if opt.status in ("optimal", "optimal_inaccurate") \
        else z_feas
    znew = np.clip(z_step, lo / p_ref, hi / p_ref)
    return znew * p_ref, theta * m_ref


def _solve_lp(problem):
    import cvxpy as cp  # as in _lp_step

    # Clarabel: HiGHS writes its banner to stdout whatever its options say.
    solver = "CLARABEL" if "CLARABEL" in cp.installed_solvers() else None
    # cvxpy warns on "optimal_inaccurate"; the callers read problem.status instead
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            problem.solve(solver=solver)
        except cp.error.SolverError:
            problem.solve()


def shortfall(M, R) -> np.ndarray:
    """(n_h,) max(0, R - M), N m; a heel that did not converge counts as infinite."""
    M = np.asarray(M, float)
    return np.where(np.isfinite(M), np.maximum(np.asarray(R) - M, 0.0), np.inf)


def design(evaluator: Evaluator, R, q0, lo, hi, max_iter=MAX_ITER, log=None) -> DesignResult:
    """Least total bag pressure with M_h(q) >= R_h at every required heel (module doc)."""
    R = np.asarray(R, float)
    k = len(q0)
    c = np.array([len(g.bags) for g in evaluator.groups], float)  # total bag pressure
    lo, hi = np.full(k, float(lo)), np.full(k, float(hi))
    p_ref = float(hi.max())
    m_ref = max(float(np.abs(R).max()), 1e-3 * evaluator.solver.model.W)
    margin = MARGIN_REL * m_ref
    xtol = XTOL_REL * p_ref
    delta = 0.25 * float((hi - lo).max())
    rho = 10.0

    def merit(ev, rho):
        return float(c @ ev.q) / p_ref + rho * float(shortfall(ev.M, R + margin).sum()) / m_ref

    q = np.clip(np.asarray(q0, float), lo, hi)
    cur = evaluator.evaluate(q)
    history = []

    def record(it, trial, accepted, ratio, theta_lin, note):
        sf = shortfall(trial.M, R)
        row = {"iteration": it, "accepted": accepted, "trust_radius_Pa": delta,
               "ratio": ratio, "rho": rho, "linearised_shortfall_Nm": theta_lin,
               "shortfall_Nm": float(sf.sum()) if np.all(np.isfinite(sf)) else None,
               "total_pressure_Pa": float(c @ trial.q), "solves": trial.solves,
               "wall_s": trial.wall_s, "note": note,
               "q_Pa": [float(v) for v in trial.q],
               "M_Nm": [None if not np.isfinite(v) else float(v) for v in trial.M]}  # fmt: skip
        history.append(row)
        if log:
            log(row)

    record(0, cur, True, None, None, "start")
    if not cur.ok:
        return DesignResult("failed", "the states at the starting pressures did not converge "
                            f"(heel {', '.join(f'{h:g}' for h in cur.failed)} deg)",
                            q, cur, history, rho)  # fmt: skip
    best = cur
    for it in range(1, max_iter + 1):
        step = _lp_step(cur, R, margin, c / k, lo, hi, delta, p_ref, m_ref)
        if step is None:
            return DesignResult("failed", "the linear subproblem could not be solved",
                                cur.q, best, history, rho)
        q_new, theta_lin = step
        theta_cur = float(shortfall(cur.M, R + margin).sum())
        feasible = bool(np.all(cur.M >= R))
        dq = q_new - cur.q
        if np.abs(dq).max() <= xtol:
            if feasible:
                return DesignResult("met", "requirement met", cur.q, cur, history, rho)
            if theta_lin >= theta_cur * (1 - 1e-6):
                return DesignResult("unreachable", _unreachable_text(cur, R, evaluator, lo, hi),
                                    cur.q, cur, history, rho)
        pred_theta = (theta_cur - theta_lin) / m_ref
        pred_p = -float(c @ dq) / p_ref
        if pred_theta > 0 and pred_p + rho * pred_theta < 0.5 * rho * pred_theta:
            rho = max(rho, -pred_p / (0.5 * pred_theta)) * 1.5
        pred = pred_p + rho * pred_theta
        trial = evaluator.evaluate(q_new, warm=cur)
        if not trial.ok:
            ratio, accepted, note = None, False, "re-solve failed at heel " + ", ".join(
                f"{h:g}" for h in trial.failed)
        else:
            actual = merit(cur, rho) - merit(trial, rho)
            ratio = actual / pred if pred > 0 else (1.0 if actual >= -1e-12 else -1.0)
            accepted = ratio >= ETA_ACCEPT
            note = ""
        step_len = float(np.abs(dq).max())
        if accepted:
            cur = trial
            if ratio >= ETA_GOOD and step_len >= 0.99 * delta:
                delta = min(2.0 * delta, float((hi - lo).max()))
            elif ratio < 0.25:
                delta = 0.5 * step_len
        else:
            delta = 0.5 * step_len
        record(it, trial, accepted, ratio, theta_lin, note)
        if _better(cur, best, R, c):
            best = cur
        if delta < xtol and not accepted:
            stalled = it
            break
    else:
        stalled = None
    feasible = bool(np.all(best.M >= R))
    if feasible and np.abs(best.q - cur.q).max() <= xtol:
        return DesignResult("met", "requirement met (trust region collapsed)", best.q, best,
                            history, rho)
    where = (f"no convergence within {max_iter} iterations" if stalled is None else
             f"the trust region collapsed below {xtol:g} Pa after {stalled} iterations "
             "(trial points rejected or not converging)")
    status = "iteration_cap" if stalled is None else "stalled"
    text = (f"{where}; the best pressures found {'meet' if feasible else 'do not meet'} "
            "the requirement")
    return DesignResult(status, text, best.q, best, history, rho)


def _better(a: Evaluation, b: Evaluation, R, c) -> bool:
    """Feasible beats infeasible; then less total pressure, or less shortfall."""
    fa, fb = bool(np.all(a.M >= R)), bool(np.all(b.M >= R))
    if fa != fb:
        return fa
    if fa:
        return float(c @ a.q) < float(c @ b.q)
    return float(shortfall(a.M, R).sum()) < float(shortfall(b.M, R).sum())


def _unreachable_text(ev, R, evaluator, lo, hi) -> str:
    sf = shortfall(ev.M, R)
    a = int(np.argmax(sf))
    h = evaluator.heels[a]
    at = ", ".join(f"{g.name} {v:.0f} Pa" for g, v in zip(evaluator.groups, ev.q, strict=True))
    bound = "the maximum pressure" if np.all(ev.q >= hi - 1.0) else "the best pressures"
    return (f"requirement unreachable with bag pressures in [{lo[0]:g}, {hi[0]:g}] Pa: at "
            f"{bound} ({at}) the righting moment at {h:g} deg is {ev.M[a]:.4g} N m, short "
            f"of the required {R[a]:.4g} N m by {sf[a]:.4g} N m ({100 * sf[a] / abs(R[a]):.3g} %)")


# --------------------------------------------------------------------------- run


def designed_problem(problem, evaluator, q):
    p = evaluator.bag_pressures(q)
    bags = tuple(dataclasses.replace(b, pressure=float(v))
                 for b, v in zip(problem.bags, p, strict=True))
    return dataclasses.replace(problem, bags=bags)


def run_design(problem, groups, heels, R, lo, hi, max_iter, out, extra_heels=(),
               requirement_file=None, log=None) -> dict:
    """The whole design: SCP, fresh verification, files below `out`. Returns the design
    document (design.json). `log`: None or callable(row), called with every iteration's
    row of iterations.csv as it is decided."""
    t0 = time.perf_counter()
    evaluator = Evaluator(problem, groups, heels)
    q0 = [float(np.mean([problem.bags[i].pressure for i in g.bags])) for g in groups]
    result = design(evaluator, R, q0, lo, hi, max_iter=max_iter, log=log)

    # Verification: the curve at the design pressures, solved afresh by the curve solver.
    final = designed_problem(problem, evaluator, result.q)
    v_heels = sorted(set(continuation_heels(heels)) | set(extra_heels))
    settings = registry.method("nlp").resolve({})
    curve = registry.solve_curve(final, v_heels, "nlp", dict(settings))
    doc = build_document(final, "nlp", curve, {"design": True, **settings})
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_results(out / "verified", doc, curve, problem=final)
    by_heel = {s.heel_deg: s for s in curve_from_document(doc, final).states}
    verified = []
    for h, r in zip(heels, R, strict=True):
        s = by_heel.get(h)
        M = s.righting_moment_Nm if s is not None and s.converged else None
        verified.append({"heel_deg": h, "min_righting_moment_Nm": r, "righting_moment_Nm": M,
                         "margin_Nm": None if M is None else M - r,
                         "met": M is not None and M >= r})  # fmt: skip
    all_met = all(v["met"] for v in verified)
    status, message = result.status, result.message
    if status == "met" and not all_met:
        status = "not_verified"
        message = ("the design loop met the requirement but the curve solved afresh at "
                   "those pressures does not (another equilibrium branch)")
    rigid = registry.solve_curve(problem.with_rigid_bags(), list(heels), "drainage")
    rigid_M = {st.heel_deg: st.righting_moment_Nm
               for st in (as_state(s.record) for s in rigid.states)}
    above_rigid = [h for h, r in zip(heels, R, strict=True)
                   if rigid_M.get(h) is not None and r > rigid_M[h]]  # fmt: skip
    if status != "met" and above_rigid:
        message += ("; the requirement is above even rigid bags (drainage) at heel "
                    + ", ".join(f"{h:g}" for h in above_rigid) + " deg")
    sf = [max(0.0, v["min_righting_moment_Nm"] - v["righting_moment_Nm"])
          if v["righting_moment_Nm"] is not None else None for v in verified]  # fmt: skip
    worst = None
    if any(x is not None for x in sf):
        a = int(np.nanargmax([np.nan if x is None else x for x in sf]))
        worst = {"heel_deg": heels[a], "shortfall_Nm": sf[a],
                 "relative": sf[a] / abs(R[a]) if R[a] else None}
    bag_p = evaluator.bag_pressures(result.q)
    document = {
        "eqsolve_version": __version__,
        "problem": {"name": problem.name,
                    "file": None if problem.file is None else str(problem.file),
                    "sha256": problem.sha256},
        "requirement": {"file": None if requirement_file is None else str(requirement_file),
                        "rows": [{"heel_deg": h, "min_righting_moment_Nm": r}
                                 for h, r in zip(heels, R, strict=True)]},
        "groups": [{"name": g.name, "bags": [problem.bags[i].name for i in g.bags]}
                   for g in groups],
        "bounds_Pa": [lo, hi],
        "settings": {"max_iter": max_iter, "xtol_Pa": XTOL_REL * hi,
                     "margin_Nm": MARGIN_REL * max(abs(r) for r in R),
                     "eta_accept": ETA_ACCEPT, "rho_final": result.rho},
        "status": status,
        "message": message,
        "pressures_Pa": {g.name: float(v) for g, v in zip(groups, result.q, strict=True)},
        "bag_pressures_Pa": {b.name: float(v) for b, v in zip(problem.bags, bag_p, strict=True)},
        "iterations": result.iterations,
        "n_iterations": len(result.iterations) - 1,
        "verified": verified,
        "worst_shortfall": worst,
        "rigid_reference_Nm": [{"heel_deg": h, "righting_moment_Nm": rigid_M.get(h)}
                               for h in heels],
        "wall_s": time.perf_counter() - t0,
    }  # fmt: skip
    rows = []
    for row in result.iterations:
        flat = {k: v for k, v in row.items() if k not in ("q_Pa", "M_Nm")}
        flat.update({f"p_{g.name}_Pa": v for g, v in zip(groups, row["q_Pa"], strict=True)})
        flat.update({f"M_{h:g}deg_Nm": v for h, v in zip(heels, row["M_Nm"], strict=True)})
        rows.append(flat)
    atomic_write(out / "iterations.csv", table_csv(rows, ["iteration", "accepted"]))
    atomic_write(out / "design.json", dumps(document))
    return document
