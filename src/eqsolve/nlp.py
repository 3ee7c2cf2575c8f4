"""The nlp method: each heel state is a minimum of total potential at fixed heel.

A curve is a continuation in heel from the state nearest 0 deg outwards, warm-started
primal and dual from the last converged state. A state that fails is retried from a
nearer heel (intermediate steps), then from the design shape; if nothing converges it
is reported with converged = false and no numbers.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .drainage import RigidFloat, continuation_order, failed_record
from .energy.gas import gauge_pressure
from .equilibrium import final_geometry
from .energy.strap import axial_stiffness, strap_tension
from .geometry.mesh import TriMesh
from .nlp_model import DISPLACEMENT_SCALE, EquilibriumNLP
from .pose import body_to_world, rotation
from .results import CurveOutcome, StateOutcome
from .system import build_system, enclosed_volume

IPOPT_TOL = 1e-10  # on the objective scaled to metres (Pi / W)

IPOPT_OPTIONS = {
    "ipopt.tol": IPOPT_TOL,
    # Near a bag that floats on slack straps (a soft mode) IPOPT can crawl at a dual
    # infeasibility of 1e-8..1e-7 (1-10 mN on a node, 1e-4 mm of contact
    # penetration); it stops there as "Solved_To_Acceptable_Level" (reported per state).
    "ipopt.acceptable_tol": 1e-7,
    "ipopt.acceptable_iter": 3,
    "ipopt.acceptable_constr_viol_tol": 1e-7,
    "ipopt.acceptable_compl_inf_tol": 1e-7,
    "ipopt.max_iter": 300,
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.linear_solver": "mumps",
    "ipopt.mu_strategy": "adaptive",
    "print_time": False,
}
WARM_OPTIONS = {
    # A continuation step that needs more than 100 iterations is crawling (a bag on slack
    # straps); sub-steps from the last state get there sooner (0:5:30 on the bundled
    # model: 472 iterations, 191 s, against 822 and 387 s with the cold solve's 300).
    "ipopt.max_iter": 100,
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
        lbx, ubx, lbg, ubg = self.model.bounds(heel)
        if start is None:
            solver, args = self.cold, {"x0": x0}
        else:
            # The bags carried rigidly with the body to the new heel: no penetration.
            h, trim = start.x[0], start.x[1]
            x0 = self.model.initial_guess((h, trim, heel), self.model.bag_body_vertices(start.x))
            solver, args = self.warm, {"x0": x0, "lam_g0": start.lam_g, "lam_x0": start.lam_x}
        r = solver(p=self.p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, **args)
        st = solver.stats()
        ok = bool(st["success"]) or st["return_status"] == "Solved_To_Acceptable_Level"
        x = np.asarray(r["x"]).ravel()
        ok = ok and np.all(np.isfinite(x))
        return Solution(heel, x, np.asarray(r["lam_g"]).ravel(), np.asarray(r["lam_x"]).ravel(),
                        float(r["f"]), int(st["iter_count"]), st["return_status"], ok)


def solve_with_retries(solver: NLPSolver, heel, prev: Solution, design_x0) -> tuple[Solution, int]:
    """Warm from prev; else in 2, then 4 sub-steps from prev; else cold from the design shape."""
    total = 0
    sol = solver.solve(heel, prev)
    total += sol.iterations
    if sol.success:
        return sol, total
    for n_sub in (2, 4):
        cur, ok = prev, True
        for k in range(1, n_sub + 1):
            cur = solver.solve(prev.heel + (heel - prev.heel) * k / n_sub, cur)
            total += cur.iterations
            if not cur.success:
                ok = False
                break
        if ok:
            return cur, total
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

    p = ca.SX.sym("p", 3)
    jac = ca.Function("dphi", [p], [ca.gradient(model.phi(p), p)])
    return np.asarray(jac.map(len(X))(X.T)).T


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
                from .sensitivity import state_sensitivities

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
