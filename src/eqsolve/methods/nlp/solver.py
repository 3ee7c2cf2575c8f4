"""The nlp method: each heel state is a minimum of total potential at fixed heel.

A curve is a continuation in heel from the state nearest 0 deg outwards, warm-started
primal and dual from the last converged state; a step that fails is halved
(solve_with_retries), and where even a half step fails the state is solved cold
from the design shape. If nothing converges it is reported with converged = false and
no numbers.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from eqsolve.energy.gas import gauge_pressure
from eqsolve.energy.strap import axial_stiffness, strap_tension
from eqsolve.geometry.mesh import TriMesh
from eqsolve.methods.nlp.heel_slope import heel_slope
from eqsolve.methods.nlp.ipopt import IPOPT_TOL, NLPSolver, Solution, solve_with_retries
from eqsolve.methods.nlp.model import DISPLACEMENT_SCALE, EquilibriumNLP
from eqsolve.methods.nlp.sensitivity import state_sensitivities
from eqsolve.methods.nlp.stability import state_stability, unchecked
from eqsolve.methods.records import CurveOutcome, StateOutcome, strap_records
from eqsolve.methods.skeleton import (CAPSIZES, CONTACT_FRACTION, HEEL_LIMIT_FREE_DEG, Attempt,
                                      ContinuationMethod, Measure, StateRecord,
                                      adaptive_settings, bag_record_head, failed_record,
                                      no_refinement,
                                      rigid_bag_record, world_meshes)
from eqsolve.physics.pose import body_to_world, rotation
from eqsolve.physics.residuals import final_geometry
from eqsolve.physics.rigid import RigidFloat
from eqsolve.physics.system import build_system, enclosed_volume
from eqsolve.physics.wave import state_fields
from eqsolve.results import BagState

def wave_fields(problem, fg, hull_world, pose) -> dict:
    """The wave's fields of a state beneath a wave (physics.wave.state_fields: the
    water's horizontal resultant, which the held body's restraint balances, and
    whether the state is swamped); {} in calm water. pose: (h, trim, heel)."""
    if problem.wave is None:
        return {}
    h, trim, heel = pose
    return state_fields(problem, heel, trim, h, hull_world, fg.water_force)


def state_outcome(solver: NLPSolver, sol: Solution, wall_s: float, heel_deg=None,
                  heeling_moment=None):
    """(StateOutcome, waterplane GM (m)) of a converged state; heel_deg: the heel asked
    for (default: the solution's own); heeling_moment (N m): the state is the floating
    attitude under it (heel free)."""
    model = solver.model
    system = model.system
    prob = system.problem
    env = prob.environment
    h, trim, heel = sol.x[:3]
    W = model.W
    bag_body = model.bag_body_vertices(sol.x)
    meshes = world_meshes(system, heel, trim, h,
                          [body_to_world(v, heel, trim, h, model.G) for v in bag_body])
    fg = final_geometry(system, meshes["hull"], [meshes[b.name] for b in prob.bags],
                        heel, trim, h, heeling_moment)
    per_surface = fg.per_surface
    R = rotation(heel, trim)
    bags, contact, straps = [], {}, []
    numbers = prob.strap_number_list()
    flex = {lay.bag: lay for lay in model.layout}
    for i, (bag, bs) in enumerate(zip(prob.bags, system.bags)):
        if i not in flex:
            bags.append(rigid_bag_record(bag, bs, per_surface[i + 1]))
            continue
        lay = flex[i]
        rec = bag_record_head(bag, bs)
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
            contact[bag.name] = f_body @ R.T
            rec["contact_force_N"] = float(np.linalg.norm(f_world))
            rec["contact_force_vector_N"] = [float(v) for v in f_world]
        else:
            rec["contact_force_N"] = None
        own = [prob.straps[j] for j in bs.strap_index]
        anchors = np.array([s.anchor for s in own], float).reshape(-1, 3)
        ends = bag_body[i][bs.strap_nodes]
        tensions = [float(strap_tension(a, e, axial_stiffness(s.youngs_modulus, s.width,
                                                              s.thickness), L0))
                    for s, a, e, L0 in zip(own, anchors, ends, bs.strap_rest)]  # fmt: skip
        rec["strap_tension_N"] = tensions
        straps += strap_records([numbers[j] for j in bs.strap_index], [bag.name] * len(own),
                                anchors, ends, tensions)
        rec["gas_pressure_multiplier_Pa"] = float(sol.lam_g[lay.vol_row] * W / bs.design_volume)
        bags.append(BagState.of(**rec))
    record = StateRecord(
        heel_deg=np.degrees(heel) if heel_deg is None else heel_deg,
        righting_moment_Nm=-sol.lam_g[0] * W if heeling_moment is None else heeling_moment,
        weight_N=W,
        trim_rad=trim,
        cg_height_m=h,
        cg_world_m=fg.cg,
        potential_J=sol.f * W,
        iterations=sol.iterations,
        wall_s=wall_s,
        residuals=fg.residuals,
        bags=bags,
        heel_free=heeling_moment is not None,
        solver_status=sol.status,
        extra={"straps": sorted(straps, key=lambda r: r["index"]),
               **wave_fields(prob, fg, meshes["hull"].vertices, (h, trim, heel))},
    )
    return StateOutcome(record.as_record(), meshes, contact_forces=contact), fg.gm_waterplane


def contact_forces(model: EquilibriumNLP, sol: Solution) -> dict:
    """{bag index: magnitude of the hull's resultant contact force on it (N)} of the
    flexible bags with contact rows, as state_outcome reports it."""
    h, trim, heel = sol.x[:3]
    bag_body = model.bag_body_vertices(sol.x)
    R = rotation(heel, trim)
    out = {}
    for lay in model.layout:
        if lay.contact_row0 < 0:
            continue
        lam = sol.lam_g[lay.contact_row0 : lay.contact_row0 + lay.n_nodes]
        f_body = (-model.W * lam)[:, None] * contact_gradients(model, bag_body[lay.bag])
        out[lay.bag] = float(np.linalg.norm(f_body.sum(axis=0) @ R.T))
    return out


def contact_gradients(model: EquilibriumNLP, X) -> np.ndarray:
    """(n, 3) gradient of the hull's implicit at body-frame points X (n, 3)
    (EquilibriumNLP.contact_gradients)."""
    return model.contact_gradients(X)


class NLP(ContinuationMethod):
    """The nlp method on one system: the NLP built once, each state warm-started from the
    last converged state on its side (solve_with_retries), or cold when there is none."""

    def __init__(self, problem, settings, system=None):
        super().__init__(problem)
        t_build = time.perf_counter()
        self.system = system or build_system(problem)
        # The upright rigid equilibrium is the start of the continuation.
        self.rigid = RigidFloat(self.system).equilibrium(0.0, 0.0, 0.0)
        self.solver = NLPSolver(self.system, (self.rigid.h, self.rigid.trim, 0.0))
        self.build_s = time.perf_counter() - t_build
        self.design_x0 = self.solver.model.initial_guess((self.rigid.h, self.rigid.trim, 0.0))
        self.sensitivity = bool(settings["sensitivity"])

    def upright(self):
        sol0 = self.solver.solve(0.0, None, x0=self.design_x0)
        return sol0 if sol0.success else None

    def solve_state(self, heel, start) -> Attempt:
        if start is None:
            x0 = self.solver.model.initial_guess((self.rigid.h, self.rigid.trim, heel))
            sol = self.solver.solve(heel, None, x0=x0)
        else:
            sol, iterations = solve_with_retries(self.solver, heel, start, self.design_x0)
            if sol.success:
                sol.iterations = iterations
        return Attempt(sol.success, sol, f"IPOPT: {sol.status}")

    # ---- adaptive continuation (methods.skeleton)
    adaptive = True

    def measure(self, attempt, heel_deg) -> Measure:
        sol = attempt.result
        model = self.solver.model
        names = [b.name for b in self.problem.bags]
        touching = frozenset(names[i] for i, f in contact_forces(model, sol).items()
                             if f > CONTACT_FRACTION * model.W)
        return Measure(heel_deg, float(-sol.lam_g[0] * model.W), model.W, touching, attempt)

    def slope(self, attempt, heel_deg):
        slope = heel_slope(self.solver, attempt.result)  # N m per rad
        return None if slope is None else float(np.radians(slope))

    def branch_record(self, m: Measure, from_heel_deg, curve) -> dict:
        sol = m.attempt.result
        out = {"curve": bool(curve), "righting_moment_Nm": m.moment_Nm,
               "gz_m": m.moment_Nm / m.weight_N, "potential_J": float(sol.f * m.weight_N),
               "trim_deg": float(np.degrees(sol.x[1])),
               "bags_in_contact": [b.name for b in self.problem.bags if b.name in m.contact],
               "reached_from_heel_deg": float(from_heel_deg),
               "step_deg": float(m.heel_deg - from_heel_deg)}
        out.update(state_stability(self.solver, sol))
        return out

    def add_iterations(self, attempt, n):
        attempt.result.iterations += int(n)

    def converged_outcome(self, attempt, heel_deg, wall_s):
        outcome, gm = state_outcome(self.solver, attempt.result, wall_s, heel_deg)
        t0 = time.perf_counter()
        outcome.record = outcome.record.with_fields(**state_stability(self.solver,
                                                                      attempt.result))
        self.check_s = time.perf_counter() - t0
        if self.sensitivity:
            outcome.record = outcome.record.with_fields(
                sensitivity=state_sensitivities(self.solver, attempt.result))
        return outcome, gm

    def curve_settings(self) -> dict:
        return stamped_settings(self.solver, self.build_s)


def stamped_settings(solver: NLPSolver, build_s: float) -> dict:
    """What an nlp run stamps into the results' settings."""
    model = solver.model
    return {
        "ipopt_tol": IPOPT_TOL,
        "displacement_scale_m": DISPLACEMENT_SCALE,
        "contact": model.has_contact,
        "n_unknowns": model.n_x,
        "n_constraints": model.n_g,
        "build_s": build_s,
        "adaptive_continuation": adaptive_settings(),
    }


def solve_curve(problem, heels_deg, settings, progress=None, system=None) -> CurveOutcome:
    """nlp at every heel (deg, ascending); settings complete (methods.registry): with
    "sensitivity" true every converged state gets its derivatives (sensitivity.py)."""
    return NLP(problem, settings, system).solve_curve(heels_deg, progress)


def solve_free(problem, settings, heeling_moment_Nm=0.0, progress=None,
               system=None) -> CurveOutcome:
    """The floating attitude under a constant heeling moment (N m, heels toward +heel):
    the NLP without its heel row and with -M_h heel added to the potential, from the
    upright state (warm, then cold if that fails). No minimum within
    +-HEEL_LIMIT_FREE_DEG (IPOPT fails, runs out of iterations, or ends on the bound):
    the capsize record."""
    t0 = time.perf_counter()
    system = system or build_system(problem)
    rigid = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
    solver = NLPSolver(system, (rigid.h, rigid.trim, 0.0), heeling=True)
    build_s = time.perf_counter() - t0
    M_h = float(heeling_moment_Nm)
    limit = np.radians(HEEL_LIMIT_FREE_DEG)
    sol0 = solver.solve(0.0, None, x0=solver.model.initial_guess((rigid.h, rigid.trim, 0.0)))
    gm0, sol, iterations = None, None, sol0.iterations
    if sol0.success:
        gm0 = state_outcome(solver, sol0, 0.0, 0.0)[1]
        for warm in (True, False):
            sol = solver.solve_free(sol0, M_h, limit, warm=warm)
            iterations += sol.iterations
            if sol.success:
                break
    wall = time.perf_counter() - t0 - build_s
    if sol is None:
        record = failed_record(None, wall, f"IPOPT: {sol0.status}", problem, sol0.iterations,
                               heel_free=True)
        outcome = StateOutcome(record)
    elif not sol.success or abs(sol.x[2]) >= limit * (1 - 1e-6):
        outcome = StateOutcome(failed_record(None, wall, CAPSIZES, problem, iterations,
                                             heel_free=True))
    else:
        sol.iterations = iterations
        outcome = state_outcome(solver, sol, wall, heeling_moment=M_h)[0]
        # not checked: the heel is an unknown here, not imposed
        outcome.record = outcome.record.with_fields(**unchecked(), refinement=no_refinement(),
                                                    branches=[])
    if progress:
        progress(1, 1, outcome.record["heel_deg"])
    settings_out = {**stamped_settings(solver, build_s), "heeling_moment_Nm": M_h,
                    "heel_limit_deg": HEEL_LIMIT_FREE_DEG}
    return CurveOutcome([outcome], settings_out, gm0)
