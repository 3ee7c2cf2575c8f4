"""The drainage-volume method: every bag rigid at its design shape, free heave and trim.

At each heel phi the pose (h, trim) is found so that the displaced water weighs as much
as the system (rho g V_sub = W) and the centre of buoyancy lies under the centre of
gravity along the world x axis (free trim). Then M = W (Y_G - Y_B), which equals
dPi*/dphi (docs/reference.md, frames and signs) because the water and gravity forces form a couple.

Nested one-dimensional solves are used instead of a 2-D Newton because they are robust
to 180 deg: heave by safeguarded Newton (dV_sub/dh = -A_waterplane exactly), trim by a
bracketed Brent search started at the previous state's trim (continuation).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.pose import body_to_world, rotation, trim_is_yaw
from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.physics.system import System, build_system

HEAVE_TOL = 1e-13  # m^3 relative to the required volume; the tests ask 1e-6 of M
TRIM_XTOL = 1e-13  # rad
TRIM_FTOL = 1e-13  # lever X_B - X_G accepted as zero, relative to the body's size


@dataclass
class RigidState:
    heel: float  # rad
    trim: float  # rad
    h: float  # m
    sub: object  # hydrostatics.Submerged of the whole system
    cg_world: np.ndarray  # (3,)
    evaluations: int


class RigidFloat:
    """A rigid system: hull plus bags at design shape, with its mass and CG."""

    def __init__(self, system: System):
        p = system.problem
        self.system = system
        self.rho_g = p.environment.water_density * p.environment.gravity
        self.weight = system.total_mass * p.environment.gravity
        self.v_required = self.weight / self.rho_g
        surfaces = [system.hull] + [b.mesh for b in system.bags]
        self.tri_body = np.concatenate([m.triangles for m in surfaces])
        self.face_counts = [len(m.faces) for m in surfaces]
        self.G = system.G
        self.cg_body = system.rigid_cg()
        self.evaluations = 0
        pts = self.tri_body.reshape(-1, 3)
        self.length = float(np.ptp(pts, axis=0).max())

    def world_triangles(self, heel, trim, h):
        R = rotation(heel, trim)
        return (self.tri_body - self.G) @ R.T + np.array([0.0, 0.0, h])

    def submerged(self, heel, trim, h):
        self.evaluations += 1
        return hs.submerged_properties(self.world_triangles(heel, trim, h))

    def cg_world(self, heel, trim, h):
        return body_to_world(self.cg_body[None, :], heel, trim, h, self.G)[0]

    def heave(self, heel, trim, h0):
        """h at which rho g V_sub = W, for a fixed attitude; and its Submerged."""
        R = rotation(heel, trim)
        z = ((self.tri_body.reshape(-1, 3) - self.G) @ R.T)[:, 2]
        lo, hi = -z.max(), -z.min()  # fully wet at lo, fully dry at hi
        h = float(np.clip(h0, lo, hi))
        for _ in range(60):
            sub = self.submerged(heel, trim, h)
            r = sub.volume - self.v_required  # decreases with h
            if abs(r) <= HEAVE_TOL * self.v_required:
                return h, sub
            if r > 0:
                lo = h
            else:
                hi = h
            area = sub.waterplane_area
            step = r / area if area > 0 else np.inf
            h_new = h + step
            if not (lo < h_new < hi):
                h_new = 0.5 * (lo + hi)
            h = h_new
        return h, sub

    def trim_residual(self, heel, trim, h0):
        h, sub = self.heave(heel, trim, h0)
        return sub.centroid[0] - self.cg_world(heel, trim, h)[0], h, sub

    def equilibrium(self, heel, trim0, h0) -> RigidState:
        """Free-trim equilibrium at `heel` (rad), searched outwards from trim0. At +-90
        deg trim is a turn about the vertical (pose.trim_is_yaw): held at 0."""
        start = self.evaluations
        if trim_is_yaw(heel):
            h, sub = self.heave(heel, 0.0, h0)
            return RigidState(heel, 0.0, h, sub, self.cg_world(heel, 0.0, h),
                              self.evaluations - start)
        last_h = [h0]

        def f(t):
            r, h, _ = self.trim_residual(heel, t, last_h[0])
            last_h[0] = h
            return r

        ftol = TRIM_FTOL * self.length
        f0 = f(trim0)
        bracket = (trim0, trim0) if abs(f0) <= ftol else None
        step = np.radians(1.0)
        sides = {+1: (trim0, f0), -1: (trim0, f0)}
        for k in range(1, 61):
            if bracket:
                break
            for s in (+1, -1):
                t_prev, f_prev = sides[s]
                t = trim0 + s * k * step
                ft = f(t)
                if abs(ft) <= ftol:
                    bracket = (t, t)
                    break
                if np.sign(ft) != np.sign(f_prev):
                    bracket = (min(t, t_prev), max(t, t_prev))
                    break
                sides[s] = (t, ft)
        if bracket is None:
            raise RuntimeError("no trim equilibrium within 60 deg of the previous state")
        trim = bracket[0]
        if bracket[0] != bracket[1]:
            try:
                trim = brentq(f, *bracket, xtol=TRIM_XTOL, rtol=4 * np.finfo(float).eps,
                              maxiter=200)
            except ValueError:  # the ends re-evaluated within round-off of zero
                trim = bracket[0] if abs(f(bracket[0])) < abs(f(bracket[1])) else bracket[1]
        h, sub = self.heave(heel, trim, last_h[0])
        return RigidState(heel, trim, h, sub, self.cg_world(heel, trim, h), self.evaluations - start)


def gm0_waterplane(sub, cg_world) -> float:
    """GM0 = Z_B + I_T / V - Z_G (m), the waterplane formula of naval architecture."""
    return float(sub.centroid[2] + sub.i_xx / sub.volume - cg_world[2])


def state_record(rf: RigidFloat, st: RigidState, wall_s: float) -> dict:
    system = rf.system
    p = system.problem
    W = rf.weight
    M = W * (st.cg_world[1] - st.sub.centroid[1])
    potential = W * st.cg_world[2] + rf.rho_g * st.sub.potential_per_rho_g
    per_surface = hs.submerged_volume_per_surface(
        rf.world_triangles(st.heel, st.trim, st.h), rf.face_counts
    )
    bags = []
    for i, (bag, bs) in enumerate(zip(p.bags, system.bags)):
        bags.append(
            {
                "name": bag.name,
                "design_volume_m3": bs.design_volume,
                "design_pressure_Pa": bag.pressure,
                "volume_m3": bs.design_volume,
                "pressure_gauge_Pa": bag.pressure,
                "submerged_volume_m3": float(per_surface[i + 1]),
                "contact_force_N": None,  # rigid bags: part of the body, no contact
                "strap_tension_N": None,  # rigid bags: the straps carry nothing defined
            }
        )
    return {
        "heel_deg": float(np.degrees(st.heel)),
        "righting_moment_Nm": float(M),
        "gz_m": float(M / W),
        "trim_deg": float(np.degrees(st.trim)),
        "cg_height_m": float(st.h),
        "cg_world_m": [float(v) for v in st.cg_world],
        "potential_J": float(potential),
        "converged": True,
        "iterations": int(st.evaluations),
        "wall_s": float(wall_s),
        "residuals": {
            "vertical_force_N": float(rf.rho_g * st.sub.volume - W),
            "trim_moment_Nm": trim_axis_moment(rf, st),
        },
        "bags": bags,
    }


def trim_axis_moment(rf: RigidFloat, st: RigidState) -> float:
    """Moment of buoyancy and weight about the heeled transverse axis (the axis trim turns
    about, as equilibrium.final_geometry reports for nlp and relax): cos(heel) times the
    world pitch couple, and identically 0 at +-90 deg, where trim is a yaw."""
    F = rf.rho_g * st.sub.volume
    axis = rotation(st.heel, 0.0) @ np.array([0.0, 1.0, 0.0])
    couple_y = rf.weight * st.cg_world[0] - F * st.sub.centroid[0]  # about any vertical line
    return float(axis[1] * couple_y)


def world_meshes(rf: RigidFloat, st: RigidState) -> dict:
    system = rf.system
    fn = lambda v: body_to_world(v, st.heel, st.trim, st.h, system.G)  # noqa: E731
    meshes = {"hull": system.hull.transformed(fn)}
    for bag, bs in zip(system.problem.bags, system.bags):
        meshes[bag.name] = bs.mesh.transformed(fn)
    return meshes


def continuation_order(heels_deg):
    """Indices: from the heel nearest 0 outwards, each side in turn."""
    heels = np.asarray(heels_deg, float)
    start = int(np.argmin(np.abs(heels)))
    up = list(range(start, len(heels)))
    down = list(range(start - 1, -1, -1))
    return up + down, start


def solve_curve(problem, heels_deg, settings, progress=None, system=None) -> CurveOutcome:
    system = system or build_system(problem)
    rf = RigidFloat(system)
    order, start = continuation_order(heels_deg)
    outcomes = [None] * len(heels_deg)
    guess = {}
    # Upright equilibrium first: the start of both continuation branches.
    st0 = rf.equilibrium(0.0, 0.0, 0.0)
    gm0 = None
    for done, i in enumerate(order):
        heel = np.radians(heels_deg[i])
        t0 = time.perf_counter()
        prev = guess.get("up" if i >= start else "down", st0)
        failed = None
        try:
            st = rf.equilibrium(heel, prev.trim, prev.h)
        except RuntimeError as err:
            failed = str(err)
        wall = time.perf_counter() - t0
        if failed is None:
            rec = state_record(rf, st, wall)
            rec["heel_deg"] = float(heels_deg[i])  # the requested value, not a round trip
            outcomes[i] = StateOutcome(rec, world_meshes(rf, st))
            guess["up" if i >= start else "down"] = st
            if heels_deg[i] == 0.0:
                gm0 = gm0_waterplane(st.sub, st.cg_world)
        else:
            outcomes[i] = StateOutcome(failed_record(heels_deg[i], wall, failed, problem))
        if progress:
            progress(done + 1, len(heels_deg), heels_deg[i])
    settings = {"trim_xtol_rad": TRIM_XTOL, "heave_rtol": HEAVE_TOL}
    return CurveOutcome(outcomes, settings, gm0)


def failed_record(heel_deg, wall, reason, problem) -> dict:
    """A state the solver did not reach: every number null, converged false."""
    return {
        "heel_deg": float(heel_deg),
        "righting_moment_Nm": None,
        "gz_m": None,
        "trim_deg": None,
        "cg_height_m": None,
        "cg_world_m": None,
        "potential_J": None,
        "converged": False,
        "iterations": None,
        "wall_s": float(wall),
        "residuals": None,
        "bags": [{"name": b.name} for b in problem.bags],
        "failure": reason,
    }
