"""Checks of a solved state computed from its final geometry alone (numpy), so that a
method's residuals do not depend on that method's own equations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.pose import body_to_world, rotation
from eqsolve.physics.wave import heading_frame, held_heading_moments


@dataclass
class FinalGeometry:
    sub: object  # hydrostatics.Submerged of every surface together
    per_surface: np.ndarray  # (1 + n_bags,) submerged volume, hull first, m^3
    cg: np.ndarray  # (3,) world CG of the whole system, m
    residuals: dict  # net vertical force (N) and trim moment (N m)
    # (3,) N, the water's resultant on the system; in a wave its horizontal part in the
    # frame of the body's heading (physics.wave.heading_frame)
    water_force: object = None

    @property
    def gm_waterplane(self) -> float:
        """Z_B + I_T / V - Z_G, m: the waterplane GM of this state."""
        return gm_waterplane(self.sub, self.cg)


def gm_waterplane(sub, cg_world) -> float:
    """GM = Z_B + I_T / V - Z_G (m), the waterplane formula of naval architecture, of a
    state's submerged properties `sub` (hydrostatics.Submerged) and world CG."""
    return float(sub.centroid[2] + sub.i_xx / sub.volume - cg_world[2])


def trim_axis_moment(heel, moment) -> float:
    """The component (N m) of a moment (3,) about the heeled transverse axis Rx(heel) y,
    the axis trim turns the body about: the trim residual of a state."""
    axis = rotation(heel, 0.0) @ np.array([0.0, 1.0, 0.0])
    return float(axis @ moment)


def final_geometry(system, hull_w, bag_w, heel, trim, h, heeling_moment=None) -> FinalGeometry:
    """Hydrostatics, CG and residuals of a state.

    hull_w, bag_w : the world-frame hull mesh and the list of world bag meshes
    heel, trim (rad), h (m): the body's pose
    Beneath the problem's wave (if any) every integral is taken under its surface.
    The residuals are the net vertical force of water pressure and gravity on the whole
    system and their moment about the heeled transverse axis through (0, 0, h)
    (beneath a wave minus dPi/dtrim of the body held at its heading, which adds the yaw
    moment's share: physics.wave.held_heading_moments): straps, contact and gas are
    internal and cancel. With a heeling moment (N m, the
    floating attitude) also heel_moment_Nm: the righting moment of the same forces
    (minus their x-moment) less the heeling moment.
    """
    env = system.problem.environment
    W = system.total_mass * env.gravity
    tri = np.concatenate([hull_w.triangles] + [m.triangles for m in bag_w])
    counts = [len(hull_w.faces)] + [len(m.faces) for m in bag_w]
    wave = system.problem.wave
    waved = wave is not None and not wave.calm
    if waved:  # the body held at its heading (physics.wave)
        wave = wave.in_pose(heel, trim)
    sub = hs.submerged_properties(tri, wave)
    per_surface = hs.submerged_volume_per_surface(tri, counts, wave)
    moment = system.body_mass * body_to_world(system.body_cg[None, :], heel, trim, h, system.G)[0]
    for mw, bs in zip(bag_w, system.bags):
        moment = moment + bs.node_mass @ mw.vertices
    cg = moment / system.total_mass
    c = np.array([0.0, 0.0, h])
    F, Mw = hs.hydrostatic_force_and_moment(tri, env.water_density, env.gravity, about=c,
                                            wave=wave)
    Mg = np.cross(cg - c, [0.0, 0.0, -W])
    if waved:
        d_heel, d_trim = held_heading_moments(heel, trim, Mw + Mg)
        F = np.array([*heading_frame(heel, trim, F), F[2]])
    else:
        d_heel, d_trim = -(Mw + Mg)[0], -trim_axis_moment(heel, Mw + Mg)
    residuals = {"vertical_force_N": float(F[2] - W), "trim_moment_Nm": -d_trim}
    if heeling_moment is not None:
        residuals["heel_moment_Nm"] = float(d_heel - heeling_moment)
    return FinalGeometry(sub, per_surface, cg, residuals, F)
