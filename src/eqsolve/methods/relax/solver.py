"""The relax method: the paper's damped pressure method ("gradient/equivalent pressure").

Each heel state is re-solved by explicit damped time stepping to rest (relax_dynamics)
of the rigid body (heave and trim free, heel imposed) and of every flexible bag node,
under the forces of relax_model: a uniform water pressure per element from the depth
of its centroid, a damping pressure -c v per element, the gas pressure of the current
volume, membrane, strap and penalty contact forces. The righting moment is the torque
that holds the heel at rest. It shares the model, the geometry and the constitutive
laws with nlp, and nothing of nlp's solver. docs/relax.md has the equations.

Settings (solve_curve's `settings` dict, complete: methods.registry holds the defaults;
every value used is stamped into the results):

    damping        "critical" (default) or c >= 0 in Pa s/m (= N s/m^3): the damping
                   pressure on an element is -c v, v the element's velocity
    mass_scaling   bool, default True: scale the flexible nodes' masses up to a
                   stable time step (gravity keeps the physical masses)
    time_step_s    target step of the mass scaling (default: the stable step when the
                   flexible nodes weigh DYNAMIC_MASS_RATIO x the rigid body, see plan_steps)
    ke_tol_J, force_tol_N, moment_tol_Nm: the tolerances (None: derived from the
                   weight W and the hull length L, below); M's spread over the last
                   REST_PERIODS heave periods is recorded at the stop (relax_dynamics)
    stall_periods  the stall window, in heave periods T (plan_steps): at rest within
                   the floor (relax_dynamics) when the window shows it
    max_heave_periods, max_time_s, max_steps: the caps; max_time_s None is
                   max_heave_periods x T, max_steps None is max_time_s / dt
    continuation_step_deg: the largest heel step between two relaxed states; heels
                   further apart (or from the upright) are walked in even steps
    contact_stiffness_N_per_m: penalty stiffness (default 0.1 E t of the stiffest bag)
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from eqsolve.methods.records import CurveOutcome, StateOutcome, strap_records
from eqsolve.methods.relax.dynamics import (REST_MOMENT_RTOL, REST_MOMENT_RULE, REST_PERIODS,
                                            STALL_FALL_TOL, STALL_MOMENT_RTOL, STALL_RISE_TOL,
                                            StepSettings, relax_state)
from eqsolve.methods.relax.model import RelaxModel
from eqsolve.methods.skeleton import (Attempt, ContinuationMethod, StateRecord, bag_record_head,
                                      failed_record, rigid_bag_record, world_meshes)
from eqsolve.physics.pose import rotation, trim_is_yaw
from eqsolve.physics.residuals import final_geometry
from eqsolve.physics.rigid import RigidFloat
from eqsolve.physics.system import build_system
from eqsolve.results import BagState

#: dt = STABILITY_FACTOR * 2 / omega_max (central differences are stable below 2 / omega).
STABILITY_FACTOR = 0.8
#: A rigid-body run (no flexible node) takes at least this many steps per period of its
#: fastest body mode, so that the histories are smooth.
STEPS_PER_BODY_PERIOD = 60
#: Defaults of the stopping criteria: KE <= KE_TOL W L, residual force <= FORCE_TOL W,
#: residual trim moment <= FORCE_TOL W L (W the weight, L the hull's largest extent).
#: On the bundled model (W L = 3.9 kJ) they stop a state when M is within about 0.05 %
#: of its rest value (docs/relax.md, "Stopping").
KE_TOL = 3e-7
FORCE_TOL = 1e-4
#: M's steadiness over the stall window is relative to max(|M|, STALL_MOMENT_SCALE W L):
#: absolute for the small moments near the upright (0.008 N m on the bundled model).
STALL_MOMENT_SCALE = 0.01
#: Intermediate heels of the continuation (not reported) stop at this multiple of every
#: tolerance: they only carry the bags' seats from one heel to the next.
CONTINUATION_TOL_FACTOR = 10.0


@dataclass
class Plan:
    """The numbers fixed once per run: step, masses, damping."""

    dt: float
    node_mass: np.ndarray
    damping: float
    critical: float
    stable_step_unscaled_s: float
    waterplane_area: float
    dynamic_mass: float
    heave_period_s: float
    settings: dict


def _body_omega2(model: RelaxModel, rigid_state) -> float:
    """Largest squared frequency (rad/s)^2 of the body's heave/trim at the upright pose.

    Finite-difference stiffness of the generalised forces (flexible bags carried rigidly),
    doubled for margin: the waterplane grows when deck or bags go under.
    """
    q = np.array([rigid_state.h, rigid_state.trim])
    K = np.zeros((2, 2))
    for k, eps in enumerate((1e-4, 1e-4)):
        dq = np.zeros(2)
        dq[k] = eps
        Xp = model.world_nodes(0.0, q + dq, model.X0)
        Xm = model.world_nodes(0.0, q - dq, model.X0)
        Qp, Qm = model.evaluate(0.0, q + dq, Xp).Q, model.evaluate(0.0, q - dq, Xm).Q
        K[:, k] = -(Qp - Qm) / (2 * eps)
    Minv = np.diag([1.0 / model.rig_mass, 1.0 / model.rig_inertia])
    lam = np.linalg.eigvals(Minv @ (0.5 * (K + K.T)))
    return 2.0 * float(np.max(np.abs(lam)))


def node_omega2(model: RelaxModel, rigid_state, m_dyn, iterations: int = 40) -> float:
    """Largest squared frequency (rad/s)^2 of the flexible nodes (body held), masses m_dyn.

    Power iteration on M^-1 K, K v by central differences of the nodal forces at the
    design shape in the upright rigid pose; then, for what the design shape does not
    show (straps that go taut, contact that engages), the bound of Weyl's inequality:
    + max_i EA / (L0 m_i) over the attach nodes + max_i k_c / m_i.
    """
    q = np.array([rigid_state.h, rigid_state.trim])
    X = model.world_nodes(0.0, q, model.X0)
    scale = float(np.ptp(model.X0, axis=0).max())
    v = np.random.default_rng(0).standard_normal(X.shape)
    lam = 0.0
    for _ in range(iterations):
        v /= np.linalg.norm(v)
        eps = 1e-6 * scale
        Kv = -(model.evaluate(0.0, q, X + eps * v).f - model.evaluate(0.0, q, X - eps * v).f)
        w = Kv / (2 * eps) / m_dyn[:, None]
        lam = float(np.sum(v * w))
        v = w
    model.reset_contact()
    extra = np.zeros_like(m_dyn)
    np.add.at(extra, model.s_node, model.s_EA / model.s_L0)
    return lam + float(np.max(extra / m_dyn)) + float(np.max(model.k_contact / m_dyn))


def plan_steps(model: RelaxModel, rigid_state, opts: dict) -> Plan:
    """Time step, dynamic node masses and damping of a run (docs/relax.md)."""
    S = model.node_stiffness_bound()
    m_phys = model.node_mass
    w2_body = _body_omega2(model, rigid_state)
    dt_body = STABILITY_FACTOR * 2.0 / np.sqrt(w2_body)
    dt_unscaled = (STABILITY_FACTOR * 2.0 / np.sqrt(node_omega2(model, rigid_state, m_phys))
                   if len(S) else np.inf)
    m_dyn = m_phys.copy()
    scaled = bool(opts["mass_scaling"]) and len(S) > 0
    if scaled:
        dt_target = opts.get("time_step_s")
        if dt_target is None:
            dt_target = default_time_step(model, S, rigid_state)
        # m_i = max(m_i, alpha S_i): every scaled node has the same Gershgorin frequency
        # sqrt(S_i / m_i); alpha such that the estimated stable step (node_omega2) is
        # dt_target. Frequencies scale as alpha^-1/2: one correction of the first guess.
        alpha = (dt_target / (2.0 * STABILITY_FACTOR)) ** 2
        for _ in range(2):
            m_dyn = np.maximum(m_phys, alpha * S)
            dt_nodes = STABILITY_FACTOR * 2.0 / np.sqrt(node_omega2(model, rigid_state, m_dyn))
            alpha *= (dt_target / dt_nodes) ** 2
    elif len(S):
        dt_nodes = dt_unscaled
    else:
        dt_nodes = np.inf
    if len(S):
        dt = min(dt_nodes, dt_body)
    else:
        dt = min(dt_body, 2 * np.pi / (np.sqrt(w2_body / 2.0) * STEPS_PER_BODY_PERIOD))
    M_dyn = model.rig_mass + float(m_dyn.sum())
    A_wp = float(rigid_state.sub.waterplane_area)
    # Critical damping of the heave mode, 2 sqrt(k m) in N s/m with k = rho g A_wp and m
    # the total (physical) mass, spread over every element: c_cr = 2 sqrt(k m) / A_total
    # in Pa s/m. Mass scaling does not change it (docs/relax.md, "Damping").
    critical = 2.0 * np.sqrt(model.rho_g * A_wp * model.system.total_mass) / model.total_area
    damping = opts["damping"]
    c = critical if damping == "critical" else float(damping)
    # The settling time scale: the heave period of the dynamic system (the flexible
    # nodes' dynamic masses ride along), T = 2 pi sqrt(M_dyn / (rho g A_wp)). The stall
    # window and the simulated-time cap are multiples of it (docs/relax.md, "Stopping").
    T_heave = 2.0 * np.pi * np.sqrt(M_dyn / (model.rho_g * A_wp))
    max_time = (float(opts["max_time_s"]) if opts["max_time_s"] is not None
                else float(opts["max_heave_periods"]) * T_heave)
    max_steps = (int(opts["max_steps"]) if opts["max_steps"] is not None
                 else int(np.ceil(max_time / dt)) + 1)
    window = float(opts["stall_periods"]) * T_heave
    settings = {
        "damping": damping,
        "damping_Pa_s_per_m": c,
        "critical_damping_Pa_s_per_m": critical,
        "damping_ratio": c / critical,
        "damped_area_m2": model.total_area,
        "critical_waterplane_area_m2": A_wp,
        "mass_scaling": scaled,
        "dynamic_mass_kg": M_dyn,
        "flexible_node_mass_kg": float(m_phys.sum()),
        "flexible_node_dynamic_mass_kg": float(m_dyn.sum()),
        "time_step_s": dt,
        "stable_step_unscaled_s": float(min(dt_unscaled, dt_body)),
        "body_inertia_yy_kg_m2": model.rig_inertia,
        "contact_stiffness_N_per_m": model.k_contact,
        "contact": model.contact is not None,
        "membrane_jit": bool(model.membrane.jit) if model.membrane is not None else None,
        "heave_period_s": float(T_heave),
        "max_heave_periods": float(opts["max_heave_periods"]),
        "max_steps": max_steps,
        "max_time_s": max_time,
        "stall_periods": float(opts["stall_periods"]),
        "stall_window_s": window,
        "stall_fall_tol": STALL_FALL_TOL,
        "stall_rise_tol": STALL_RISE_TOL,
        "stall_moment_rtol": STALL_MOMENT_RTOL,
        "stall_moment_scale_Nm": None,
        "rest_periods": REST_PERIODS,
        "rest_window_s": REST_PERIODS * float(T_heave),
        "rest_moment_rtol": REST_MOMENT_RTOL,
        "rest_moment_rule": REST_MOMENT_RULE,
        "continuation_step_deg": float(opts["continuation_step_deg"]),
        "continuation_tol_factor": CONTINUATION_TOL_FACTOR,
        "ke_tol_J": float(opts["ke_tol_J"]),
        "force_tol_N": float(opts["force_tol_N"]),
        "moment_tol_Nm": float(opts["moment_tol_Nm"]),
        "pressure_model": "uniform per element at the centroid depth (paper section 2.3)",
    }
    return Plan(dt, m_dyn, c, critical, float(min(dt_unscaled, dt_body)), A_wp, M_dyn,
                float(T_heave), settings)


#: With mass scaling and no time_step_s, the flexible nodes' dynamic mass totals this
#: multiple of the rigid body's mass (docs/relax.md, "Mass scaling", has the measurements).
DYNAMIC_MASS_RATIO = 4.0


def default_time_step(model: RelaxModel, S, rigid_state) -> float:
    """The stable step once m_i = alpha S_i with sum m_i = DYNAMIC_MASS_RATIO m_body."""
    alpha = DYNAMIC_MASS_RATIO * model.rig_mass / float(np.sum(S))
    m = np.maximum(model.node_mass, alpha * S)
    return STABILITY_FACTOR * 2.0 / np.sqrt(node_omega2(model, rigid_state, m))


def resolve_settings(problem, settings, hull_extent) -> dict:
    """The settings of a run: the given ones, complete (methods.registry holds every
    default), with the tolerances given as None derived from the problem: KE_TOL W L,
    FORCE_TOL W and FORCE_TOL W L (W the weight, L = hull_extent, the hull's largest
    extent). time_step_s, max_steps, max_time_s and contact_stiffness_N_per_m stay None
    for plan_steps and RelaxModel to derive."""
    W = problem.weight

    def derived(key, default):
        return float(default if settings[key] is None else settings[key])

    return {
        "damping": settings["damping"],
        "mass_scaling": bool(settings["mass_scaling"]),
        "time_step_s": settings["time_step_s"],
        "max_steps": settings["max_steps"],
        "max_time_s": settings["max_time_s"],
        "max_heave_periods": float(settings["max_heave_periods"]),
        "stall_periods": float(settings["stall_periods"]),
        "continuation_step_deg": float(settings["continuation_step_deg"]),
        "ke_tol_J": derived("ke_tol_J", KE_TOL * W * hull_extent),
        "force_tol_N": derived("force_tol_N", FORCE_TOL * W),
        "moment_tol_Nm": derived("moment_tol_Nm", FORCE_TOL * W * hull_extent),
        "contact_stiffness_N_per_m": settings["contact_stiffness_N_per_m"],
    }


def continuation_heels(start_rad: float, heel_rad: float, step_deg: float) -> list:
    """The intermediate heels (rad) from start to heel, evenly spaced, none more than
    step_deg apart, ends excluded: [] when the two are at most step_deg apart."""
    n = int(np.ceil(abs(np.degrees(heel_rad - start_rad)) / step_deg - 1e-9))
    return [start_rad + k * (heel_rad - start_rad) / n for k in range(1, n)]


def held_trim(heel, q):
    """(h, trim) to start a run at heel from: the trim set to 0 where it is a yaw and
    held there (physics.pose.trim_is_yaw), else q."""
    if trim_is_yaw(heel):
        return np.array([q[0], 0.0])
    return q


class Relax(ContinuationMethod):
    """The relax method on one system: the step plan fixed once, each state relaxed to
    rest from the last state on its side (converged or not, while finite), through
    intermediate heels at most continuation_step_deg apart."""

    def __init__(self, problem, settings, system=None):
        super().__init__(problem)
        system = system or build_system(problem)
        extent = float(np.ptp(system.hull.vertices, axis=0).max())
        opts = resolve_settings(problem, settings, extent)
        self.model = model = RelaxModel(system, contact_stiffness=opts["contact_stiffness_N_per_m"])
        rigid0 = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
        self.plan = plan = plan_steps(model, rigid0, opts)
        ps = plan.settings
        ps["stall_moment_scale_Nm"] = STALL_MOMENT_SCALE * problem.weight * extent
        self.step = StepSettings(plan.damping, plan.dt, plan.node_mass, ps["max_steps"],
                                 ps["max_time_s"], opts["ke_tol_J"], opts["force_tol_N"],
                                 opts["moment_tol_Nm"], ps["stall_window_s"],
                                 ps["stall_moment_scale_Nm"], ps["rest_window_s"],
                                 REST_MOMENT_RULE)
        f = CONTINUATION_TOL_FACTOR
        # the intermediate heels only carry the bags' seats: looser tolerances, and no
        # steadiness test of M
        self.step_intermediate = replace(self.step, ke_tol_J=f * self.step.ke_tol_J,
                                         force_tol_N=f * self.step.force_tol_N,
                                         moment_tol_Nm=f * self.step.moment_tol_Nm,
                                         rest_window_s=0.0, history_rows=10)
        self.continuation_step_deg = ps["continuation_step_deg"]
        flex_j = {i: j for j, i in enumerate(model.flex)}
        self.columns = [(b.name, flex_j.get(i)) for i, b in enumerate(problem.bags)]
        self.design = (0.0, np.array([rigid0.h, rigid0.trim]), model.X0.copy())

    def upright(self):
        return self.design

    def solve_state(self, heel, start) -> Attempt:
        """start: (heel rad, (h, trim), body-frame nodes) of a rest state (or the design)."""
        h0, q, Y = start
        walked, steps = [], 0
        for hk in continuation_heels(h0, heel, self.continuation_step_deg):
            q = held_trim(hk, q)
            run = relax_state(self.model, hk, q, self.model.world_nodes(hk, q, Y),
                              self.step_intermediate, self.columns)
            steps += run.steps
            walked.append({"heel_deg": float(np.degrees(hk)), "reason": run.reason,
                           "steps": run.steps, "time_s": run.time_s})
            if np.all(np.isfinite(run.q)) and np.all(np.isfinite(run.X)):
                q, Y = run.q, self.model.body_nodes(hk, run.q, run.X)
        q = held_trim(heel, q)
        run = relax_state(self.model, heel, q, self.model.world_nodes(heel, q, Y),
                          self.step, self.columns)
        run.continuation = walked
        run.total_steps = steps + run.steps
        return Attempt(run.converged, (heel, run), f"relax: {run.reason} after {run.steps} "
                       f"steps ({run.time_s:.3g} s simulated)")

    def converged_outcome(self, attempt, heel_deg, wall_s):
        heel, run = attempt.result
        outcome, gm = state_outcome(self.model, heel, run, wall_s, heel_deg)
        outcome.history = run.history
        return outcome, gm

    def failed_outcome(self, attempt, heel_deg, wall_s):
        heel, run = attempt.result
        rec = failed_record(heel_deg, wall_s, attempt.failure, self.problem,
                            run.total_steps or run.steps)
        return StateOutcome(rec.with_fields(stop=stop_record(run)), {}, run.history)

    def next_start(self, attempt):
        heel, run = attempt.result
        if np.all(np.isfinite(run.q)) and np.all(np.isfinite(run.X)):
            return heel, run.q.copy(), self.model.body_nodes(heel, run.q, run.X)
        return None

    def curve_settings(self) -> dict:
        return self.plan.settings


def stop_record(run) -> dict:
    """Why and when a state's time stepping stopped (the record's "stop"): reason
    "at rest" (every tolerance met), "at rest within the floor" (the stall window:
    `floor` says what it showed) or "time limit: still moving"; time_s and steps of
    the state's own run; `continuation` the intermediate heels walked before it."""
    return {"kinetic_energy_J": run.kinetic_energy_J, "force_residual_N": run.force_residual_N,
            "moment_residual_Nm": run.moment_residual_Nm, "reason": run.reason,
            "time_s": run.time_s, "steps": run.steps, "floor": run.floor,
            "rest_moment_spread_Nm": run.rest_moment_spread_Nm,
            "continuation": list(run.continuation)}


def solve_curve(problem, heels_deg, settings, progress=None, system=None) -> CurveOutcome:
    """relax at every heel (deg, ascending); settings complete (methods.registry; the
    module docstring lists them); the problem one relax can solve (its row's
    capabilities, methods.registry.check_capabilities: SVK membranes, no wave)."""
    return Relax(problem, settings, system).solve_curve(heels_deg, progress)


def state_outcome(model: RelaxModel, heel, run, wall_s, heel_deg=None):
    """(StateOutcome, waterplane GM (m)) of a state at rest; heel_deg: the heel asked for
    (default: `heel`, rad, in degrees)."""
    system = model.system
    prob = system.problem
    h, trim = float(run.q[0]), float(run.q[1])
    W = model.weight
    bag_world = [None] * len(prob.bags)
    for j, i in enumerate(model.flex):
        bag_world[i] = run.X[model.node_offsets[j] : model.node_offsets[j + 1]].copy()
    meshes = world_meshes(system, heel, trim, h, bag_world)
    bag_w = [meshes[b.name] for b in prob.bags]
    # Independent residuals, CG and submerged volumes from the final geometry (as nlp).
    fg = final_geometry(system, meshes["hull"], bag_w, heel, trim, h)
    sub, per_surface, cg = fg.sub, fg.per_surface, fg.cg

    fr = model.evaluate(heel, run.q, run.X, detail=True)
    # The same energy terms as nlp, through the kernels of the forces; the water's exact.
    potential = (model.rho_g * sub.potential_per_rho_g
                 + model.potential(heel, run.q, run.X, fr.detail.get("volume")))
    bags = []
    straps = []
    if len(model.s_node):
        # the strap's pull on the body: along the strap, from the world geometry the
        # kernel's forces were taken from, turned into the body frame
        R = rotation(heel, trim)
        ends = (run.X[model.s_node] - np.array([0.0, 0.0, h])) @ R + system.G
        numbers = prob.strap_number_list()
        straps = strap_records([numbers[k] for k in model.s_index],
                               [prob.bags[model.flex[j]].name for j in model.s_bag],
                               model.s_anchor, ends, fr.detail["strap_tension"])
    for i, (bag, bs) in enumerate(zip(prob.bags, system.bags)):
        if bag.rigid:
            bags.append(rigid_bag_record(bag, bs, per_surface[i + 1]))
            continue
        j = model.flex.index(i)
        V = float(fr.detail["volume"][j])
        cf = fr.detail["contact_force"][j]
        sel = model.s_bag == j
        T = fr.detail["strap_tension"][sel]
        rec = bag_record_head(bag, bs)
        rec.update({"volume_m3": V, "pressure_gauge_Pa": float(fr.detail["gauge"][j]),
                    "submerged_volume_m3": float(per_surface[i + 1]),
                    "contact_force_N": float(np.linalg.norm(cf)),
                    "contact_force_vector_N": [float(v) for v in cf],
                    "strap_tension_N": [float(v) for v in T]})
        bags.append(BagState.of(**rec))
    record = StateRecord(
        heel_deg=np.degrees(heel) if heel_deg is None else heel_deg,
        righting_moment_Nm=fr.heel_moment,
        weight_N=W,
        trim_rad=trim,
        cg_height_m=h,
        cg_world_m=cg,
        potential_J=potential,
        iterations=run.total_steps or run.steps,
        wall_s=wall_s,
        residuals=fg.residuals,
        bags=bags,
        # -(x-moment) of all external forces on the whole system (uniform water pressure
        # and gravity): equal to the holding torque at rest, the difference says how near.
        whole_system_moment_Nm=fr.detail["whole_system_moment"],
        extra={"straps": sorted(straps, key=lambda r: r["index"]), "stop": stop_record(run)},
    )
    fc = np.zeros((len(run.X), 3))  # the penalty force on each node, world frame
    if model.n_nodes:
        fc[fr.detail["contact_index"]] = fr.detail["contact_node_force"]
    contact = {prob.bags[i].name: fc[model.node_offsets[j] : model.node_offsets[j + 1]]
               for j, i in enumerate(model.flex)}
    return StateOutcome(record.as_record(), meshes, contact_forces=contact), fg.gm_waterplane
