"""The skeleton every method shares: the continuation in heel and the state records.

A method is a subclass of ContinuationMethod that implements four hooks:

    upright()                        the start of both continuation branches
    solve_state(heel, start)         one heel state (rad) from a start -> Attempt
    converged_outcome(attempt, heel_deg, wall_s) -> (StateOutcome, waterplane GM (m))
    next_start(attempt)              the start of the next state on the same side, or None
                                     to keep the current one

and may override failed_outcome (what a state the method did not reach reports) and
curve_settings (what the curve stamps into the results). ContinuationMethod.solve_curve
runs the heels from the one nearest 0 deg outwards, each side warm-started from the last
state on that side, and reports progress.

A state's record is a StateRecord (typed) turned into the JSON-ready dict of
docs/reference.md in one place, StateRecord.as_record; a bag that is part of the body
is rigid_bag_record; a state not reached is failed_record.

The floating attitude (heel an unknown too, under a constant heeling moment M_h that
heels toward +heel) is one state: its righting moment is M_h, its residuals add
heel_moment_Nm (the righting moment of its final geometry minus M_h), and where no
equilibrium exists it is the failed record with CAPSIZES as its failure.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from eqsolve.geometry.mesh import TriMesh
from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.physics.pose import body_to_world


CAPSIZES = "capsizes: heeling moment above the maximum righting moment"
#: The floating attitude is sought within +-HEEL_LIMIT_FREE_DEG of upright (at 90 deg
#: trim turns into a yaw, physics.pose.trim_is_yaw); reaching it is capsizing.
HEEL_LIMIT_FREE_DEG = 89.0


def continuation_order(heels_deg):
    """(indices, start): from the heel nearest 0 outwards, the side of larger heels first;
    `start` is the index of that first heel (indices >= start are the upper side)."""
    heels = np.asarray(heels_deg, float)
    start = int(np.argmin(np.abs(heels)))
    up = list(range(start, len(heels)))
    down = list(range(start - 1, -1, -1))
    return up + down, start


@dataclass
class Attempt:
    """What one method made of one heel state.

    converged : the state is an equilibrium to the method's tolerance
    result    : the method's own solution object (passed back to its hooks)
    failure   : why not, for the record ("failure" field), when not converged
    """

    converged: bool
    result: Any
    failure: Optional[str] = None


@dataclass
class StateRecord:
    """The fields of one converged state (docs/reference.md, "states"); SI units.

    righting_moment_Nm and weight_N give gz_m; heel_free: heel was an unknown (the
    floating attitude, free_state_record), not imposed; solver_status (nlp) and
    whole_system_moment_Nm (relax) appear only when set; extra holds further fields
    appended after the rest (relax's stop, nlp's sensitivity).
    """

    heel_deg: float
    righting_moment_Nm: float
    weight_N: float
    trim_rad: float
    cg_height_m: float
    cg_world_m: Any
    potential_J: float
    iterations: int
    wall_s: float
    residuals: dict
    bags: list
    heel_free: bool = False
    solver_status: Optional[str] = None
    whole_system_moment_Nm: Optional[float] = None
    extra: dict = field(default_factory=dict)

    def as_record(self) -> dict:
        M = self.righting_moment_Nm
        rec = {
            "heel_deg": float(self.heel_deg),
            "heel_free": bool(self.heel_free),
            "righting_moment_Nm": float(M),
            "gz_m": float(M / self.weight_N),
            "trim_deg": float(np.degrees(self.trim_rad)),
            "cg_height_m": float(self.cg_height_m),
            "cg_world_m": [float(v) for v in self.cg_world_m],
            "potential_J": float(self.potential_J),
            "converged": True,
            "iterations": int(self.iterations),
            "wall_s": float(self.wall_s),
            "residuals": self.residuals,
        }
        if self.solver_status is not None:
            rec["solver_status"] = self.solver_status
        rec["bags"] = self.bags
        if self.whole_system_moment_Nm is not None:
            rec["whole_system_moment_Nm"] = self.whole_system_moment_Nm
        rec.update(self.extra)
        return rec


def failed_record(heel_deg, wall, reason, problem, iterations=None, heel_free=False) -> dict:
    """A state the solver did not reach: every number null (the heel too when it was an
    unknown), converged false."""
    return {
        "heel_deg": None if heel_deg is None else float(heel_deg),
        "heel_free": bool(heel_free),
        "righting_moment_Nm": None,
        "gz_m": None,
        "trim_deg": None,
        "cg_height_m": None,
        "cg_world_m": None,
        "potential_J": None,
        "converged": False,
        "iterations": None if iterations is None else int(iterations),
        "wall_s": float(wall),
        "residuals": None,
        "bags": [{"name": b.name} for b in problem.bags],
        "failure": reason,
    }


def bag_record_head(bag, bs) -> dict:
    """The fields every bag record starts with: name and design state."""
    return {"name": bag.name, "design_volume_m3": bs.design_volume,
            "design_pressure_Pa": bag.pressure}


def rigid_bag_record(bag, bs, submerged_volume_m3) -> dict:
    """A bag at its design shape, part of the body: no contact, and its straps carry
    nothing defined."""
    rec = bag_record_head(bag, bs)
    rec.update({"volume_m3": bs.design_volume, "pressure_gauge_Pa": bag.pressure,
                "submerged_volume_m3": float(submerged_volume_m3),
                "contact_force_N": None, "strap_tension_N": None})
    return rec


def world_meshes(system, heel, trim, h, bag_world=None) -> dict:
    """The state's surfaces in the world frame: "hull" and one TriMesh per bag name.

    bag_world: per bag, its world vertices (n, 3), or None for a bag carried with the
    body at its design shape; None for all bags so carried.
    """
    fn = lambda v: body_to_world(v, heel, trim, h, system.G)  # noqa: E731
    meshes = {"hull": system.hull.transformed(fn)}
    for i, (bag, bs) in enumerate(zip(system.problem.bags, system.bags)):
        X = None if bag_world is None else bag_world[i]
        meshes[bag.name] = bs.mesh.transformed(fn) if X is None else TriMesh(X, bs.mesh.faces)
    return meshes


class ContinuationMethod:
    """One method run over a list of heels; subclasses implement the hooks (module doc)."""

    def __init__(self, problem):
        self.problem = problem

    # ---- hooks
    def upright(self):
        raise NotImplementedError

    def solve_state(self, heel: float, start) -> Attempt:
        raise NotImplementedError

    def converged_outcome(self, attempt: Attempt, heel_deg: float, wall_s: float):
        raise NotImplementedError

    def next_start(self, attempt: Attempt):
        return attempt.result if attempt.converged else None

    def failed_outcome(self, attempt: Attempt, heel_deg: float, wall_s: float) -> StateOutcome:
        return StateOutcome(failed_record(heel_deg, wall_s, attempt.failure, self.problem))

    def curve_settings(self) -> dict:
        return {}

    # ---- the continuation
    def solve_curve(self, heels_deg, progress=None) -> CurveOutcome:
        order, start = continuation_order(heels_deg)
        outcomes = [None] * len(heels_deg)
        upright = self.upright()
        starts = {}
        gm0 = None
        for done, i in enumerate(order):
            heel_deg = float(heels_deg[i])
            side = i >= start
            t0 = time.perf_counter()
            attempt = self.solve_state(np.radians(heel_deg), starts.get(side, upright))
            wall = time.perf_counter() - t0
            if attempt.converged:
                outcomes[i], gm = self.converged_outcome(attempt, heel_deg, wall)
                if heel_deg == 0.0:
                    gm0 = gm
            else:
                outcomes[i] = self.failed_outcome(attempt, heel_deg, wall)
            nxt = self.next_start(attempt)
            if nxt is not None:
                starts[side] = nxt
            if progress:
                progress(done + 1, len(heels_deg), heels_deg[i])
        return CurveOutcome(outcomes, self.curve_settings(), gm0)
