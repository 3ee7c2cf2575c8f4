"""The rigid system's hydrostatic equilibrium at an imposed heel: free heave and trim.

Every bag at its design shape, part of the body. At heel phi the pose (h, trim) is found
so that the displaced water weighs as much as the system (rho g V_sub = W) and the
centre of buoyancy lies under the centre of gravity along the world x axis (free trim).
The drainage method is this at every heel; nlp and relax start from its upright state.

Nested one-dimensional solves are used instead of a 2-D Newton because they are robust
to 180 deg: heave by safeguarded Newton (dV_sub/dh = -A_waterplane exactly), trim by a
bracketed Brent search started at the previous state's trim (continuation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.pose import body_to_world, rotation, trim_is_yaw
from eqsolve.physics.system import System
from eqsolve.physics.wave import held_heading_moments

HEAVE_TOL = 1e-13  # m^3 relative to the required volume; the tests ask 1e-6 of M
TRIM_XTOL = 1e-13  # rad
TRIM_FTOL = 1e-13  # lever X_B - X_G accepted as zero, relative to the body's size


class NoEquilibrium(RuntimeError):
    """The rigid body has no equilibrium where it was looked for (e.g. a CG beyond the
    end of the hull: no trim balances it). Reported as a state not converged."""


@dataclass
class RigidState:
    heel: float  # rad
    trim: float  # rad
    h: float  # m
    sub: object  # hydrostatics.Submerged of the whole system
    cg_world: np.ndarray  # (3,)
    evaluations: int
    # In a wave: the water's force (3,) N on the system and its moment (3,) N m about
    # the CG point (0, 0, h) the pose turns about; None in calm water.
    force: object = None
    moment: object = None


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
        wave = p.wave
        self.wave = None if wave is None or wave.calm else wave
        # the surface's extreme heights: the body is fully wet or dry beyond them
        self.levels = (0.0, 0.0) if self.wave is None else (wave.trough_level, wave.crest_level)

    def world_triangles(self, heel, trim, h):
        R = rotation(heel, trim)
        return (self.tri_body - self.G) @ R.T + np.array([0.0, 0.0, h])

    def wave_in_pose(self, heel, trim):
        """The wave in the pose's world coordinates, the body held at its heading
        (physics.wave.Wave.in_pose); None in calm water."""
        return None if self.wave is None else self.wave.in_pose(heel, trim)

    def submerged(self, heel, trim, h):
        self.evaluations += 1
        return hs.submerged_properties(self.world_triangles(heel, trim, h),
                                       self.wave_in_pose(heel, trim))

    def loads(self, heel, trim, h):
        """(force (3,) N, moment (3,) N m about (0, 0, h)) of the water on the system, in
        the pose's world coordinates."""
        return hs.hydrostatic_force_and_moment(self.world_triangles(heel, trim, h), 1.0,
                                               self.rho_g, [0.0, 0.0, h],
                                               self.wave_in_pose(heel, trim))

    def total_moment(self, heel, trim, h):
        """The moment (3,) N m of the water and of gravity about (0, 0, h); with the
        water's force and moment."""
        F, Mw = self.loads(heel, trim, h)
        cg = self.cg_world(heel, trim, h)
        Mg = np.cross(cg - np.array([0.0, 0.0, h]), [0.0, 0.0, -self.weight])
        return Mw + Mg, F, Mw

    def cg_world(self, heel, trim, h):
        return body_to_world(self.cg_body[None, :], heel, trim, h, self.G)[0]

    def heave(self, heel, trim, h0):
        """h at which rho g V_sub = W, for a fixed attitude; and its Submerged."""
        R = rotation(heel, trim)
        z = ((self.tri_body.reshape(-1, 3) - self.G) @ R.T)[:, 2]
        lo, hi = self.levels[0] - z.max(), self.levels[1] - z.min()  # fully wet, dry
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
        """A lever (m) that is zero at the trim equilibrium: X_B - X_G in calm water;
        beneath a wave, whose pressure has a horizontal resultant with its own lever,
        dPi/dtrim of the body held at its heading (physics.wave.held_heading_moments: the
        moment of water and gravity about the axis trim turns about, Rx(heel) y through
        the CG point, and the yaw moment's share), over W (the same sign as X_B - X_G in
        calm water)."""
        h, sub = self.heave(heel, trim, h0)
        if self.wave is None:
            return sub.centroid[0] - self.cg_world(heel, trim, h)[0], h, sub
        T = self.total_moment(heel, trim, h)[0]
        return held_heading_moments(heel, trim, T)[1] / self.weight, h, sub

    def equilibrium(self, heel, trim0, h0) -> RigidState:
        """Free-trim equilibrium at `heel` (rad), searched outwards from trim0. At +-90
        deg trim is a turn about the vertical (pose.trim_is_yaw): held at 0."""
        start = self.evaluations
        if trim_is_yaw(heel):
            h, sub = self.heave(heel, 0.0, h0)
            return self._state(heel, 0.0, h, sub, start)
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
            raise NoEquilibrium("no trim equilibrium within 60 deg of the previous state")
        trim = bracket[0]
        if bracket[0] != bracket[1]:
            try:
                trim = brentq(f, *bracket, xtol=TRIM_XTOL, rtol=4 * np.finfo(float).eps,
                              maxiter=200)
            except ValueError:  # the ends re-evaluated within round-off of zero
                trim = bracket[0] if abs(f(bracket[0])) < abs(f(bracket[1])) else bracket[1]
        h, sub = self.heave(heel, trim, last_h[0])
        return self._state(heel, trim, h, sub, start)

    def _state(self, heel, trim, h, sub, start) -> RigidState:
        st = RigidState(heel, trim, h, sub, self.cg_world(heel, trim, h), self.evaluations - start)
        if self.wave is not None:
            st.force, st.moment = self.loads(heel, trim, h)
        return st
