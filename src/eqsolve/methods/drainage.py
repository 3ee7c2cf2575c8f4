"""The drainage-volume method: every bag rigid at its design shape, free heave and trim.

At each heel phi the pose (h, trim) is found so that the displaced water weighs as much
as the system (rho g V_sub = W) and the centre of buoyancy lies under the centre of
gravity along the world x axis (free trim). Then M = W (Y_G - Y_B), which equals
dPi*/dphi (docs/reference.md, frames and signs) because the water and gravity forces form a couple.

The equilibrium itself (physics.rigid.RigidFloat) is shared: nlp and relax start from
its upright state. solve_free finds the floating attitude, heel an unknown too, under a
constant heeling moment M_h: the heel where M = M_h (free_equilibrium).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.methods.skeleton import (CAPSIZES, HEEL_LIMIT_FREE_DEG, Attempt,
                                      ContinuationMethod, StateRecord, continuation_order,
                                      failed_record, rigid_bag_record, world_meshes)
from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.residuals import gm_waterplane, trim_axis_moment
from eqsolve.physics.rigid import HEAVE_TOL, TRIM_XTOL, RigidFloat, RigidState
from eqsolve.physics.system import build_system
from eqsolve.physics.wave import heading_frame, held_heading_moments, state_fields

# studies.design imports RigidFloat and continuation_order from here.
__all__ = ["Drainage", "RigidFloat", "continuation_order", "solve_curve", "solve_free"]


def righting_moment(rf: RigidFloat, st: RigidState) -> float:
    """M = W (Y_G - Y_B), N m: buoyancy and weight form a couple. Beneath a wave the
    water's force has a horizontal part too, whose lever counts, and the body is held
    at its heading: M = dPi*/dheel = minus the moment of water and gravity about the
    world x axis through the CG point plus the yaw moment's share
    (physics.wave.held_heading_moments)."""
    if st.moment is not None:
        return held_heading_moments(st.heel, st.trim, _total_moment(rf, st))[0]
    return rf.weight * (st.cg_world[1] - st.sub.centroid[1])


def _total_moment(rf: RigidFloat, st: RigidState) -> np.ndarray:
    """The moment (3,) N m of water and gravity about the CG point (0, 0, h)."""
    return st.moment + np.cross(st.cg_world - [0.0, 0.0, st.h], [0.0, 0.0, -rf.weight])


def state_record(rf: RigidFloat, st: RigidState, heel_deg: float, wall_s: float,
                 heeling_moment=None) -> StateRecord:
    """The record of an equilibrium; heeling_moment (N m): the state is the floating
    attitude under it (heel free)."""
    system = rf.system
    W = rf.weight
    M = righting_moment(rf, st)
    residuals = {
        "vertical_force_N": float(rf.rho_g * st.sub.volume - W),
        "trim_moment_Nm": trim_residual(rf, st),
    }
    extra = {}
    if st.force is not None:
        hull = rf.world_triangles(st.heel, st.trim, st.h)[: rf.face_counts[0]].reshape(-1, 3)
        extra = state_fields(system.problem, st.heel, st.trim, st.h, hull,
                             heading_frame(st.heel, st.trim, st.force))
    if heeling_moment is not None:
        residuals["heel_moment_Nm"] = float(M - heeling_moment)
    per_surface = hs.submerged_volume_per_surface(
        rf.world_triangles(st.heel, st.trim, st.h), rf.face_counts,
        rf.wave_in_pose(st.heel, st.trim))
    bags = [rigid_bag_record(bag, bs, per_surface[i + 1])
            for i, (bag, bs) in enumerate(zip(system.problem.bags, system.bags))]
    return StateRecord(
        heel_deg=heel_deg,
        righting_moment_Nm=M if heeling_moment is None else heeling_moment,
        weight_N=W,
        trim_rad=st.trim,
        cg_height_m=st.h,
        cg_world_m=st.cg_world,
        potential_J=W * st.cg_world[2] + rf.rho_g * st.sub.potential_per_rho_g,
        iterations=st.evaluations,
        wall_s=wall_s,
        residuals=residuals,
        bags=bags,
        heel_free=heeling_moment is not None,
        extra=extra,
    )


def trim_residual(rf: RigidFloat, st: RigidState) -> float:
    """Moment of buoyancy and weight about the heeled transverse axis (the axis trim turns
    about, as physics.residuals.final_geometry reports for nlp and relax): the world pitch
    couple of two vertical forces, which has no other component."""
    if st.moment is not None:  # minus dPi/dtrim, the body held at its heading
        return -held_heading_moments(st.heel, st.trim, _total_moment(rf, st))[1]
    F = rf.rho_g * st.sub.volume
    couple_y = rf.weight * st.cg_world[0] - F * st.sub.centroid[0]  # about any vertical line
    return trim_axis_moment(st.heel, np.array([0.0, couple_y, 0.0]))


class Drainage(ContinuationMethod):
    """The drainage method on one system: each state from the last on its side."""

    def __init__(self, problem, system=None):
        super().__init__(problem)
        self.system = system or build_system(problem)
        self.rf = RigidFloat(self.system)

    def upright(self):
        return self.rf.equilibrium(0.0, 0.0, 0.0)

    def solve_state(self, heel, start) -> Attempt:
        try:
            return Attempt(True, self.rf.equilibrium(heel, start.trim, start.h))
        except RuntimeError as err:
            return Attempt(False, None, str(err))

    def converged_outcome(self, attempt, heel_deg, wall_s):
        st = attempt.result
        record = state_record(self.rf, st, heel_deg, wall_s).as_record()
        meshes = world_meshes(self.system, st.heel, st.trim, st.h)
        return StateOutcome(record, meshes), gm_waterplane(st.sub, st.cg_world)

    def curve_settings(self) -> dict:
        return {"trim_xtol_rad": TRIM_XTOL, "heave_rtol": HEAVE_TOL}


def solve_curve(problem, heels_deg, settings, progress=None, system=None) -> CurveOutcome:
    """drainage at every heel (deg, ascending); it has no settings."""
    return Drainage(problem, system).solve_curve(heels_deg, progress)


class Capsize(Exception):
    """No floating attitude: the heeling moment exceeds the largest righting moment."""


FREE_HEEL_MAX_STEP_DEG = 5.0  # the longest step of the march toward the floating attitude
FREE_HEEL_XTOL = 1e-13  # rad


def free_equilibrium(rf: RigidFloat, upright: RigidState, heeling_moment: float) -> RigidState:
    """The floating attitude: heel such that M(heel) = heeling_moment, heave and trim
    free (nested: RigidFloat.equilibrium at each heel), on the branch reached from
    `upright`.

    The heel is marched toward the side the unbalanced moment turns it, each step 1.5
    times the secant (first: the upright stiffness W GM0) prediction of the root, at
    most FREE_HEEL_MAX_STEP_DEG, until M - M_h changes sign; then Brent's method. The
    body turns while the moment on it keeps its sign, so the attitude is the first
    root on that side whatever M does on the way: a local maximum of M below M_h (the
    bundled model with every bag failed: M 2.00 N m at 0 deg, 2.09 at -4, 0 at
    -10.7) is passed, not taken for a capsize. Where M - M_h, after approaching 0,
    turns away from it, its extremum between the last three heels is searched, so that
    two roots closer than a step are not stepped over. Only a heel beyond
    +-HEEL_LIMIT_FREE_DEG without a root is a Capsize."""
    last = [upright]
    solved = {0.0: upright}  # heel -> equilibrium: Brent asks again for the bracket's ends

    def f(phi):
        phi = float(phi)
        if phi not in solved:
            solved[phi] = last[0] = rf.equilibrium(phi, last[0].trim, last[0].h)
        return righting_moment(rf, solved[phi]) - heeling_moment

    f0 = righting_moment(rf, upright) - heeling_moment
    if f0 == 0.0:
        return upright
    s = 1.0 if f0 < 0 else -1.0  # M < M_h: the body heels toward +heel
    max_step, limit = np.radians(FREE_HEEL_MAX_STEP_DEG), np.radians(HEEL_LIMIT_FREE_DEG)
    # a step in the direction s nears the root where dM/dphi > 0 (W GM0 upright)
    slope = rf.weight * gm_waterplane(upright.sub, upright.cg_world)
    seen = [(0.0, f0)]
    bracket = None
    while bracket is None:
        phi_a, f_a = seen[-1]
        if abs(phi_a) >= limit:
            raise Capsize(CAPSIZES)
        step = 1.5 * abs(f_a) / slope if slope > 0 else max_step
        phi = s * min(abs(phi_a) + min(step, max_step), limit)
        fk = f(phi)
        if fk == 0.0 or np.sign(fk) != np.sign(f_a):
            bracket = (phi_a, phi)
            break
        approached = len(seen) > 1 and s * (f_a - seen[-2][1]) > 0
        if s * (fk - f_a) <= 0 and approached:
            # turned away from 0: does its extremum between the last heels reach it?
            lo, hi = sorted((seen[-2][0], phi))
            best = minimize_scalar(lambda t: -s * f(t), bounds=(lo, hi), method="bounded",
                                   options={"xatol": 1e-3})
            if s * f(best.x) >= 0:
                first = seen[-2][0] if s * best.x < s * phi_a else phi_a
                bracket = (first, float(best.x))
                break
        slope = (fk - f_a) / (phi - phi_a)
        seen.append((phi, fk))
    phi = bracket[1]
    if bracket[0] != bracket[1]:
        phi = brentq(f, min(bracket), max(bracket), xtol=FREE_HEEL_XTOL,
                     rtol=4 * np.finfo(float).eps, maxiter=200)
    return solved.get(float(phi)) or rf.equilibrium(phi, last[0].trim, last[0].h)


def solve_free(problem, settings, heeling_moment_Nm=0.0, progress=None,
               system=None) -> CurveOutcome:
    """The floating attitude under a constant heeling moment (N m, heels toward +heel):
    one state with heel free, from the upright equilibrium (free_equilibrium)."""
    d = Drainage(problem, system)
    M_h = float(heeling_moment_Nm)
    t0 = time.perf_counter()
    start = d.rf.evaluations
    upright = d.upright()
    try:
        st = free_equilibrium(d.rf, upright, M_h)
        failure = None
    except (Capsize, RuntimeError) as err:
        st, failure = None, str(err)
    wall = time.perf_counter() - t0
    if st is None:
        outcome = StateOutcome(failed_record(None, wall, failure, problem, heel_free=True))
    else:
        st.evaluations = d.rf.evaluations - start
        record = state_record(d.rf, st, np.degrees(st.heel), wall, heeling_moment=M_h)
        outcome = StateOutcome(record.as_record(), world_meshes(d.system, st.heel, st.trim, st.h))
    if progress:
        progress(1, 1, outcome.record["heel_deg"])
    settings_out = {**d.curve_settings(), "heeling_moment_Nm": M_h,
                    "heel_limit_deg": HEEL_LIMIT_FREE_DEG}
    return CurveOutcome([outcome], settings_out, gm_waterplane(upright.sub, upright.cg_world))
