"""The drainage-volume method: every bag rigid at its design shape, free heave and trim.

At each heel phi the pose (h, trim) is found so that the displaced water weighs as much
as the system (rho g V_sub = W) and the centre of buoyancy lies under the centre of
gravity along the world x axis (free trim). Then M = W (Y_G - Y_B), which equals
dPi*/dphi (docs/reference.md, frames and signs) because the water and gravity forces form a couple.

The equilibrium itself (physics.rigid.RigidFloat) is shared: nlp and relax start from
its upright state.
"""

from __future__ import annotations

import numpy as np

from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.methods.skeleton import (Attempt, ContinuationMethod, StateRecord,
                                      continuation_order, rigid_bag_record, world_meshes)
from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.residuals import gm_waterplane, trim_axis_moment
from eqsolve.physics.rigid import HEAVE_TOL, TRIM_XTOL, RigidFloat, RigidState
from eqsolve.physics.system import build_system

# studies.design imports these two from here.
__all__ = ["Drainage", "RigidFloat", "continuation_order", "solve_curve"]

def state_record(rf: RigidFloat, st: RigidState, heel_deg: float, wall_s: float) -> StateRecord:
    system = rf.system
    W = rf.weight
    per_surface = hs.submerged_volume_per_surface(
        rf.world_triangles(st.heel, st.trim, st.h), rf.face_counts
    )
    bags = [rigid_bag_record(bag, bs, per_surface[i + 1])
            for i, (bag, bs) in enumerate(zip(system.problem.bags, system.bags))]
    return StateRecord(
        heel_deg=heel_deg,
        righting_moment_Nm=W * (st.cg_world[1] - st.sub.centroid[1]),
        weight_N=W,
        trim_rad=st.trim,
        cg_height_m=st.h,
        cg_world_m=st.cg_world,
        potential_J=W * st.cg_world[2] + rf.rho_g * st.sub.potential_per_rho_g,
        iterations=st.evaluations,
        wall_s=wall_s,
        residuals={
            "vertical_force_N": float(rf.rho_g * st.sub.volume - W),
            "trim_moment_Nm": trim_residual(rf, st),
        },
        bags=bags,
    )


def trim_residual(rf: RigidFloat, st: RigidState) -> float:
    """Moment of buoyancy and weight about the heeled transverse axis (the axis trim turns
    about, as physics.residuals.final_geometry reports for nlp and relax): the world pitch
    couple of two vertical forces, which has no other component."""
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
