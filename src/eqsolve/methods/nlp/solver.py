"""The nlp method: each heel state is a minimum of total potential at fixed heel.

A curve is a continuation in heel from the state nearest 0 deg outwards, warm-started
primal and dual from the last converged state; a step that fails is halved
(solve_with_retries), and where even a half step fails the state is solved cold
from the design shape. If nothing converges it is reported with converged = false and
no numbers.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from eqsolve.methods.drainage import RigidFloat, continuation_order, failed_record
from eqsolve.energy.gas import gauge_pressure
from eqsolve.physics.residuals import final_geometry
from eqsolve.energy.strap import axial_stiffness, strap_tension
from eqsolve.geometry.mesh import TriMesh
from eqsolve.methods.nlp.model import DISPLACEMENT_SCALE, EquilibriumNLP
from eqsolve.physics.pose import body_to_world, rotation, trim_is_yaw
from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.physics.system import build_system, enclosed_volume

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
}
WARM_OPTIONS = {
    # A continuation step that needs more than this is crawling (a bag on slack straps,
    # or changing its seat); halved steps get there sooner (solve_with_retries).
    "ipopt.max_iter": WARM_MAX_ITER,
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
    "ipopt.mu_init": 1e-6,
}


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

    def __init__(self, system, ref_pose, contact=True, options=None):
        self.model = EquilibriumNLP(system, ref_pose, contact=contact)
        self.p = self.model.parameters()
        self.cold = self.model.nlp.solver({**IPOPT_OPTIONS, **(options or {})})
        self.warm = self.model.nlp.solver({**IPOPT_OPTIONS, **WARM_OPTIONS, **(options or {})})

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
            h, trim = start.x[0], 0.0 if held else start.x[1]
            x0 = self.model.initial_guess((h, trim, heel), self.model.bag_body_vertices(start.x))
            solver, args = self.warm, {"x0": x0, "lam_g0": start.lam_g, "lam_x0": start.lam_x}
        r = solver(p=self.p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, **args)
        st = solver.stats()
        ok = bool(st["success"]) or st["return_status"] == "Solved_To_Acceptable_Level"
        x = np.asarray(r["x"]).ravel()
        ok = ok and np.all(np.isfinite(x))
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


def state_outcome(solver: NLPSolver, sol: Solution, wall_s: float) -> StateOutcome:
    model = solver.model
    system = model.system
    prob = system.problem
    env = prob.environment
    h, trim, heel = sol.x[:3]
    G = model.G
    W = model.W
    to_world = lambda v: body_to_world(v, heel, trim, h, G)  # noqa: E731
    bag_body = model.bag_body_vertices(sol.x)
    hull_w = system.hull.transformed(to_world)
    bag_w = [TriMesh(to_world(v), b.mesh.faces) for v, b in zip(bag_body, system.bags)]
    fg = final_geometry(system, hull_w, bag_w, heel, trim, h)
    per_surface, cg, residuals = fg.per_surface, fg.cg, fg.residuals
    R = rotation(heel, trim)
    bags = []
    flex = {lay.bag: lay for lay in model.layout}
    for i, (bag, bs) in enumerate(zip(prob.bags, system.bags)):
        rec = {"name": bag.name, "design_volume_m3": bs.design_volume,
               "design_pressure_Pa": bag.pressure}
        if i in flex:
            lay = flex[i]
            V = enclosed_volume(TriMesh(bag_body[i], bs.mesh.faces))
            rec["volume_m3"] = V
            rec["pressure_gauge_Pa"] = float(gauge_pressure(
                V, bag.pressure, bs.design_volume, env.atmospheric_pressure, bag.gas,
                bag.heat_capacity_ratio))
            rec["submerged_volume_m3"] = float(per_surface[i + 1])
            if lay.contact_row0 >= 0:
                lam = sol.lam_g[lay.contact_row0 : lay.contact_row0 + lay.n_nodes]
                grad = contact_gradients(model, bag_body[i])
                f_body = (-W * lam)[:, None] * grad  # force of the hull on each node
                f_world = f_body.sum(axis=0) @ R.T  # body-frame gradient -> world
                rec["contact_force_N"] = float(np.linalg.norm(f_world))
                rec["contact_force_vector_N"] = [float(v) for v in f_world]
            else:
                rec["contact_force_N"] = None
            straps = [prob.straps[j] for j in bs.strap_index]
            rec["strap_tension_N"] = [
                float(strap_tension(np.asarray(s.anchor), bag_body[i][n],
                                    axial_stiffness(s.youngs_modulus, s.width, s.thickness), L0))
                for s, n, L0 in zip(straps, bs.strap_nodes, bs.strap_rest)]
            rec["gas_pressure_multiplier_Pa"] = float(sol.lam_g[lay.vol_row] * W / bs.design_volume)
        else:
            rec.update({"volume_m3": bs.design_volume, "pressure_gauge_Pa": bag.pressure,
                        "submerged_volume_m3": float(per_surface[i + 1]),
                        "contact_force_N": None, "strap_tension_N": None})
        bags.append(rec)
    M = -sol.lam_g[0] * W
    record = {
        "heel_deg": float(np.degrees(heel)),
        "righting_moment_Nm": float(M),
        "gz_m": float(M / W),
        "trim_deg": float(np.degrees(trim)),
        "cg_height_m": float(h),
        "cg_world_m": [float(v) for v in cg],
        "potential_J": float(sol.f * W),
        "converged": True,
        "iterations": int(sol.iterations),
        "wall_s": float(wall_s),
        "residuals": residuals,
        "solver_status": sol.status,
        "bags": bags,
    }
    meshes = {"hull": hull_w}
    meshes.update({b.name: m for b, m in zip(prob.bags, bag_w)})
    return StateOutcome(record, meshes), fg.gm_waterplane


def contact_gradients(model: EquilibriumNLP, X) -> np.ndarray:
    """(n, 3) gradient of the hull's implicit at body-frame points X (n, 3)."""
    import casadi as ca

    cache = model.__dict__.setdefault("_contact_gradient_maps", {})  # built once per size
    if len(X) not in cache:
        p = ca.SX.sym("p", 3)
        jac = ca.Function("dphi", [p], [ca.gradient(model.phi(p), p)])
        cache[len(X)] = jac.map(len(X))
    return np.asarray(cache[len(X)](X.T)).T


def solve_curve(problem, heels_deg, settings, progress=None, system=None) -> CurveOutcome:
    t_build = time.perf_counter()
    system = system or build_system(problem)
    # The upright rigid equilibrium is the start of the continuation.
    rigid = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
    solver = NLPSolver(system, (rigid.h, rigid.trim, 0.0))
    build_s = time.perf_counter() - t_build
    design_x0 = solver.model.initial_guess((rigid.h, rigid.trim, 0.0))
    sol0 = solver.solve(0.0, None, x0=design_x0)
    order, start = continuation_order(heels_deg)
    outcomes = [None] * len(heels_deg)
    last = {}
    gm0 = None
    for done, i in enumerate(order):
        heel = np.radians(heels_deg[i])
        side = "up" if i >= start else "down"
        prev = last.get(side, sol0 if sol0.success else None)
        t0 = time.perf_counter()
        if prev is None:
            x0 = solver.model.initial_guess((rigid.h, rigid.trim, heel))
            sol = solver.solve(heel, None, x0=x0)
            iters = sol.iterations
        else:
            sol, iters = solve_with_retries(solver, heel, prev, design_x0)
        wall = time.perf_counter() - t0
        if sol.success:
            sol.iterations = iters
            outcomes[i], gm_wp = state_outcome(solver, sol, wall)
            outcomes[i].record["heel_deg"] = float(heels_deg[i])
            if settings.get("sensitivity"):
                from eqsolve.methods.nlp.sensitivity import state_sensitivities

                outcomes[i].record["sensitivity"] = state_sensitivities(solver, sol)
            last[side] = sol
            if heels_deg[i] == 0.0:
                gm0 = gm_wp
        else:
            outcomes[i] = StateOutcome(
                failed_record(heels_deg[i], wall, f"IPOPT: {sol.status}", problem))
        if progress:
            progress(done + 1, len(heels_deg), heels_deg[i])
    settings_out = {
        "ipopt_tol": IPOPT_TOL,
        "displacement_scale_m": DISPLACEMENT_SCALE,
        "contact": solver.model.phi is not None,
        "n_unknowns": solver.model.n_x,
        "n_constraints": solver.model.n_g,
        "build_s": build_s,
    }
    return CurveOutcome(outcomes, settings_out, gm0)
