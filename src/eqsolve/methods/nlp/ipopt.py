"""IPOPT on the equilibrium NLP: cold and warm solves of one heel state, and the
path-following that halves a continuation step that fails (solve_with_retries)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eqsolve import interrupts
from eqsolve.methods.nlp.model import EquilibriumNLP
from eqsolve.methods.nlp.stop import StopOnInterrupt
from eqsolve.physics.pose import trim_is_yaw

IPOPT_TOL = 1e-10  # on the objective scaled to metres (Pi / W)
WARM_MAX_ITER = 100

IPOPT_OPTIONS = {
    "ipopt.tol": IPOPT_TOL,
    # No "acceptable level" stop: every state converges to tol or is retried. (Before
    # the bag frames of nlp_model, IPOPT crawled at a dual infeasibility of 1e-8..1e-7
    # near a bag floating on slack straps and stopped there after 3 such iterations;
    # such a stop could end on another of the nearly degenerate equilibria,
    # docs/sensitivity.md. With the frames the pressure study converges fully in all 60
    # states, M within 0.016 N m of the acceptable-level runs.)
    "ipopt.acceptable_iter": 0,
    # IPOPT can still end at the acceptable level when it cannot go on from a point that
    # meets these (reported as Solved_To_Acceptable_Level): keep them tight.
    "ipopt.acceptable_tol": 1e-7,
    "ipopt.acceptable_constr_viol_tol": 1e-7,
    "ipopt.acceptable_compl_inf_tol": 1e-7,
    "ipopt.max_iter": 300,
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.linear_solver": "mumps",
    # AMD ordering: 57-60 ms of IPOPT/MUMPS per iteration on the bundled model against
    # 66-68 ms with MUMPS' automatic choice (METIS 63, PORD 66, AMF 72), side by side.
    "ipopt.mumps_pivot_order": 0,
    "ipopt.mu_strategy": "adaptive",
    "print_time": False,
    # CasADi prints "NaN detected" when a trial point leaves the domain; IPOPT backs off
    # from it by itself, so the line is noise to a user
    "show_eval_warnings": False,
}
WARM_OPTIONS = {
    # A continuation step that needs more than this is crawling (a bag on slack straps,
    # or changing its seat); halved steps get there sooner (solve_with_retries).
    "ipopt.max_iter": WARM_MAX_ITER,
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_bound_frac": 1e-9,
    # The slacks of the inequality rows (contact, straps) too: IPOPT's default pushes
    # each 1e-3 into the interior, a millimetre off the hull for every node in contact,
    # and a warm start from the converged state itself then took 8 iterations (1 now).
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_frac": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
    "ipopt.mu_init": 1e-6,
}


#: the largest trim (rad) a warm start across 90 deg is given (carried_trim): at 90 deg
#: the pitch no longer depends on the trim, so a start there would have no direction
MAX_CARRIED_TRIM = np.radians(80.0)


def carried_trim(heel_from, trim, heel_to) -> float:
    """The trim (rad) that starts a step from (heel_from, trim) to heel_to (rad).

    The trim itself unless the step crosses heel +-90 deg. Under Rx(heel) Ry(trim) the
    body's pitch is asin(cos(heel) sin(trim)) (methods.skeleton.pitch_deg): across 90 deg
    cos(heel) changes sign, so the same trim would tilt the nose the other way, and the
    capsized side would start from the mirror of the attitude just left. Across it the
    start keeps the pitch instead: sin(trim') = sin(trim) cos(heel_from) / cos(heel_to),
    within +-MAX_CARRIED_TRIM. A step that does not cross 90 deg (every step of a curve
    that stays below it) is started exactly as before."""
    c0, c1 = np.cos(heel_from), np.cos(heel_to)
    if trim_is_yaw(heel_from) or trim_is_yaw(heel_to) or c0 * c1 > 0.0:
        return float(trim)
    s = np.clip(np.sin(trim) * c0 / c1, -np.sin(MAX_CARRIED_TRIM), np.sin(MAX_CARRIED_TRIM))
    return float(np.arcsin(s))


@dataclass
class Solution:
    heel: float
    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    f: float
    iterations: int
    status: str
    success: bool


class NLPSolver:
    """Builds the NLP once, then solves heel states."""

    def __init__(self, system, ref_pose, contact=True, options=None, heeling=False):
        self.model = EquilibriumNLP(system, ref_pose, contact=contact, heeling=heeling)
        self.p = self.model.parameters()
        # Ctrl-C inside a solve: IPOPT is told to stop (stop.py); kept, as it must
        # outlive the solvers
        self.stop = StopOnInterrupt(self.model.n_x, self.model.n_g, int(np.size(self.p)))
        stop = {"iteration_callback": self.stop}
        self.cold = self.model.nlp.solver({**IPOPT_OPTIONS, **(options or {}), **stop})
        self.warm = self.model.nlp.solver({**IPOPT_OPTIONS, **WARM_OPTIONS, **(options or {}),
                                           **stop})
        # Built by sensitivity.parameter_jacobians on first use, kept for later states.
        self.parameter_jacobians = None

    def solve(self, heel, start: Solution | None, x0=None) -> Solution:
        """Cold from x0 (start None), or warm from start's multipliers."""
        lbx, ubx, lbg, ubg = self.model.bounds(heel)
        held = trim_is_yaw(heel)  # trim held at 0 there (EquilibriumNLP.bounds)
        if start is None:
            if held and x0[1] != 0.0:
                x0 = self.model.initial_guess((x0[0], 0.0, heel), self.model.bag_body_vertices(x0))
            solver, args = self.cold, {"x0": x0}
        else:
            # The bags carried rigidly with the body to the new heel: no penetration.
            h, trim = start.x[0], 0.0 if held else carried_trim(start.heel, start.x[1], heel)
            x0 = self.model.initial_guess((h, trim, heel), self.model.bag_body_vertices(start.x))
            solver, args = self.warm, {"x0": x0, "lam_g0": start.lam_g, "lam_x0": start.lam_x}
        return self._run(heel, solver, self.p, (lbx, ubx, lbg, ubg), args)

    def solve_free(self, start: Solution, heeling_moment: float, heel_limit: float,
                   warm: bool = True) -> Solution:
        """The floating attitude (heel free within +-heel_limit rad) under a constant
        heeling moment (N m), from a converged state `start` (primal, and with `warm`
        its multipliers, the heel row's set to 0 as it is free now). Needs a solver built
        with heeling=True."""
        p = self.p.copy()
        p[-1] = heeling_moment / self.model.W
        args = {"x0": start.x}
        if warm:
            lam_g = start.lam_g.copy()
            lam_g[0] = 0.0
            args.update(lam_g0=lam_g, lam_x0=start.lam_x)
        solver = self.warm if warm else self.cold
        return self._run(None, solver, p, self.model.bounds_free(heel_limit), args)

    def _run(self, heel, solver, p, bounds, args) -> Solution:
        lbx, ubx, lbg, ubg = bounds
        r = solver(p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, **args)
        interrupts.check()  # a stop asked for by the interrupt is no failed state
        st = solver.stats()
        ok = bool(st["success"]) or st["return_status"] == "Solved_To_Acceptable_Level"
        x = np.asarray(r["x"]).ravel()
        ok = ok and np.all(np.isfinite(x))
        heel = float(x[2]) if heel is None else heel
        return Solution(heel, x, np.asarray(r["lam_g"]).ravel(), np.asarray(r["lam_x"]).ravel(),
                        float(r["f"]), int(st["iter_count"]), st["return_status"], ok)


MIN_STEP_FRACTION = 1 / 2  # the smallest sub-step, as a fraction of the step asked


def solve_with_retries(solver: NLPSolver, heel, prev: Solution, design_x0) -> tuple[Solution, int]:
    """Path-following from prev to heel: warm solves capped at WARM_OPTIONS' max_iter;
    a step that fails is halved (down to MIN_STEP_FRACTION of the whole), one that
    succeeds lets the next step double again. If even the smallest step fails: cold
    from the design shape at the target heel.

    Where a bag changes its seat the branch being followed can end and no step is small
    enough: hence the floor on the step and the cold solve. (Before the bag frames of
    nlp_model, the bundled 0:5:90 went cold at 70 deg; now every state is reached warm
    in one step, docs/performance.md.)"""
    total = 0
    span = heel - prev.heel
    step = span
    cur = prev
    while True:
        left = heel - cur.heel
        target = heel if abs(left) <= abs(step) * (1 + 1e-9) else cur.heel + step
        sol = solver.solve(target, cur)
        total += sol.iterations
        if sol.success:
            if target == heel:
                return sol, total
            cur = sol
            step = span if abs(2 * step) > abs(span) else 2 * step
        else:
            step = (target - cur.heel) / 2
            if abs(step) < abs(span) * MIN_STEP_FRACTION * (1 - 1e-9):
                break
    x0 = solver.model.initial_guess((design_x0[0], design_x0[1], heel))
    sol = solver.solve(heel, None, x0=x0)
    return sol, total + sol.iterations
