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

A state's record is a StateRecord turned into the typed results record of
docs/reference.md (eqsolve.results.ConvergedState) in one place, StateRecord.as_record;
a bag that is part of the body is rigid_bag_record (a BagState); a state not reached is
failed_record (a FailedState). Records are read-only: what the continuation adds to a
state (refinement, branches, timing_s) makes a new record (Record.with_fields).

Adaptive continuation (a method that sets `adaptive = True` and implements measure and
branch_record; nlp does). After each converged state b, reached from the last accepted
state a on its side, the step is checked:

- the set of bags in contact with the hull (a contact force above CONTACT_FRACTION of
  the weight W) differs between a and b; or
- M(b) departs from the secant through the two states before it (a and the one before
  a) by more than ADAPT_M_FRACTION of the largest |M| accepted so far plus
  ADAPT_FLOOR_GZ_M times W. A smooth curve passes this with the steps users take;
  landing on another equilibrium, a bag changing its seat, does not. The first step
  from the start of a side has no secant: only the contact test applies to it.

Where the method gives the slope dM/dheel of a state (the hook `slope`; nlp does,
heel_slope.py), a step either test flags is then in doubt only when M(b) also departs
from what the slopes of its two ends predict (slope_miss: the trapezoid M(a) + (M'(a) +
M'(b)) (heel_b - heel_a) / 2, or either end's tangent, whichever is nearest) by more
than the same ADAPT_M_FRACTION tolerance, or, where the bags in contact differ, by more
than ADAPT_CONTACT_M_FRACTION of max |M| plus the floor. A step that lands on another
equilibrium moves M off every line the slopes of its two ends draw, while a bag that
lifts off or comes to rest on the hull along the branch followed only bends them: each
end's slope holds its own active set, so where a contact changes within the step one
end's slope is one-sided (on the bundled model at 85 deg, -19 N m/deg between -5 and -7
on the secants), and the tangent of the other end or the trapezoid still follows the
branch. The slopes are asked for only where a step is flagged.

Such a step is re-solved through its midpoint (each half checked the same way,
recursively, down to steps of ADAPT_MIN_STEP_DEG). When the refined path ends on the
same equilibrium as the direct step (M within BRANCH_M_FRACTION of the largest |M| plus
BRANCH_FLOOR_GZ_M W, and the same bags in contact), the state is the direct one, as
without the check; when it ends on another, both are kept in the state's `branches` and
the refined one, continued from the upright through the finer steps, is the curve's.
Every nlp state says what happened in `refinement` (docs/reference.md).

The upright equilibrium (added states). A problem a little off symmetry (the bundled
CG is 2.1 mm off the centre line) floats upright at a small heel that a list of heels
from 0 outwards does not reach, so that nothing measured from the equilibrium could be
given. When the 0 deg state has |GZ| above UPRIGHT_GZ_TOL_M and no heel was asked on
the side where its equilibrium lies (toward -sign M(0), the upright being stable), one
state is added there: at twice the heel that the slope at 0 (the secant to the nearest
state on the other side, else the method's slope) predicts, so that M changes sign
between it and 0 deg even where the curve bends; where it does not, the heel is doubled,
up to ADDED_TRIES solves within ADDED_MAX_HEEL_DEG. The added state carries
`"added": UPRIGHT_ADDED` (asked states have no such key); none is kept that does not
bracket the equilibrium.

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

from eqsolve import interrupts
from eqsolve.geometry.mesh import TriMesh
from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.physics.pose import body_to_world, trim_is_yaw
from eqsolve.results import BagState, ConvergedState, FailedState, as_state


CAPSIZES = "capsizes: heeling moment above the maximum righting moment"
#: The floating attitude is sought within +-HEEL_LIMIT_FREE_DEG of upright (at 90 deg
#: trim turns into a yaw, physics.pose.trim_is_yaw); reaching it is capsizing.
HEEL_LIMIT_FREE_DEG = 89.0


#: Adaptive continuation (module doc): a step is refined when M departs from the secant
#: of the two states before it by more than ADAPT_M_FRACTION * max|M| + ADAPT_FLOOR_GZ_M * W
ADAPT_M_FRACTION = 0.1
ADAPT_FLOOR_GZ_M = 1e-3  # m of GZ
ADAPT_MIN_STEP_DEG = 1.25  # no sub-step shorter than this
#: with slopes, a step across a change of the bags in contact is refined when M departs
#: from what they predict (slope_miss) by more than this fraction of max|M| (plus the
#: floor): on the bundled 0:5:90 such steps miss by about 3 N m, 1.8 % of max|M|
ADAPT_CONTACT_M_FRACTION = 0.05
#: a bag is in contact with the hull when its contact force exceeds this fraction of W
CONTACT_FRACTION = 1e-2  # (1e-3 flickered with bags resting at a few N on the hull)
#: two converged states at one heel are different equilibria when their M differ by more
#: than BRANCH_M_FRACTION * max|M| + BRANCH_FLOOR_GZ_M * W (well above the solver's
#: repeatability, 1e-10 W m on Pi / W) or their bags in contact differ
BRANCH_M_FRACTION = 1e-4
BRANCH_FLOOR_GZ_M = 1e-6


#: |GZ| at 0 deg above which the upright equilibrium is bracketed by an added state
#: (module doc): well above the solvers' repeatability on a symmetric model, far below
#: the 2 mm of the bundled one
UPRIGHT_GZ_TOL_M = 1e-6
UPRIGHT_ADDED = "brackets the upright equilibrium"
ADDED_TRIES = 3
ADDED_MAX_HEEL_DEG = 30.0


def no_refinement() -> dict:
    """The `refinement` of a state reached by one step (or not continued at all)."""
    return {"reason": None, "intermediate_heels_deg": [], "iterations": 0, "converged": None}


def adaptive_settings() -> dict:
    """The adaptive continuation's tolerances, as a run stamps them into its settings."""
    return {"m_fraction": ADAPT_M_FRACTION, "contact_m_fraction": ADAPT_CONTACT_M_FRACTION,
            "floor_gz_m": ADAPT_FLOOR_GZ_M,
            "min_step_deg": ADAPT_MIN_STEP_DEG, "contact_fraction": CONTACT_FRACTION,
            "branch_m_fraction": BRANCH_M_FRACTION, "branch_floor_gz_m": BRANCH_FLOOR_GZ_M}


@dataclass
class Measure:
    """What the adaptive continuation compares between neighbouring states."""

    heel_deg: float
    moment_Nm: float
    weight_N: float
    contact: frozenset  # names of the bags in contact with the hull
    attempt: Any = None
    slope: Optional[float] = None  # dM/dheel, N m per deg, where the method gives it


def slope_miss(a: Measure, b: Measure) -> float:
    """How far (N m) M(b) lies from what the slopes of a step's two ends predict: the
    least miss of the trapezoid M(a) + (M'(a) + M'(b)) step / 2 and of either end's
    tangent. One end's slope holds its own active set; where a contact changes within
    the step it is a one-sided derivative, and one of the three still follows the branch
    (module doc); a step onto another equilibrium is off all three."""
    step = b.heel_deg - a.heel_deg
    trapezoid = a.moment_Nm + (a.slope + b.slope) * step / 2
    return min(abs(b.moment_Nm - trapezoid), abs(b.moment_Nm - a.moment_Nm - a.slope * step),
               abs(b.moment_Nm - a.moment_Nm - b.slope * step))


def pitch_deg(heel_deg, trim_rad) -> float:
    """The angle (deg) between the body's +x axis and the water plane, positive nose up.

    Under the pose Rx(heel) Ry(trim) the body's +x axis points along
    (cos t, sin h sin t, -cos h sin t) in the world, so the nose (the -x end) rises by
    sin(pitch) = cos(heel) sin(trim): the trim itself at heel 0, shrinking with the heel.
    At heel +-90 deg Ry(trim) is a yaw (physics.pose.trim_is_yaw) and the axis is level
    whatever the trim: 0 there exactly, not the rounding of cos(pi/2)."""
    heel = np.radians(float(heel_deg))
    if trim_is_yaw(heel):
        return 0.0
    s = np.cos(heel) * np.sin(float(trim_rad))
    return float(np.degrees(np.arcsin(np.clip(s, -1.0, 1.0))))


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

    def as_record(self) -> ConvergedState:
        """The state's typed results record, its fields in the document's order."""
        M = self.righting_moment_Nm
        rec = {
            "heel_deg": float(self.heel_deg),
            "heel_free": bool(self.heel_free),
            "righting_moment_Nm": float(M),
            "gz_m": float(M / self.weight_N),
            "trim_deg": float(np.degrees(self.trim_rad)),
            "pitch_deg": pitch_deg(self.heel_deg, self.trim_rad),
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
        return ConvergedState.from_document(rec)


def failed_record(heel_deg, wall, reason, problem, iterations=None,
                  heel_free=False) -> FailedState:  # fmt: skip
    """A state the solver did not reach: every number null (the heel too when it was an
    unknown), converged false."""
    return FailedState.from_document({
        "heel_deg": None if heel_deg is None else float(heel_deg),
        "heel_free": bool(heel_free),
        "righting_moment_Nm": None,
        "gz_m": None,
        "trim_deg": None,
        "pitch_deg": None,
        "cg_height_m": None,
        "cg_world_m": None,
        "potential_J": None,
        "converged": False,
        "iterations": None if iterations is None else int(iterations),
        "wall_s": float(wall),
        "residuals": None,
        "bags": [{"name": b.name} for b in problem.bags],
        "failure": reason,
    })


def bag_record_head(bag, bs) -> dict:
    """The fields every bag record starts with: name and design state (keyword arguments
    of eqsolve.results.BagState.of, with the fields of the bag's state)."""
    return {"name": bag.name, "design_volume_m3": bs.design_volume,
            "design_pressure_Pa": bag.pressure}


def rigid_bag_record(bag, bs, submerged_volume_m3) -> BagState:
    """A bag at its design shape, part of the body: no contact, and its straps carry
    nothing defined."""
    return BagState.of(**bag_record_head(bag, bs), volume_m3=bs.design_volume,
                       pressure_gauge_Pa=bag.pressure,
                       submerged_volume_m3=float(submerged_volume_m3), contact_force_N=None,
                       strap_tension_N=None)  # fmt: skip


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

    # ---- adaptive continuation (module doc)
    adaptive = False
    #: seconds the last converged_outcome spent checking its state (timing_s.check)
    check_s = 0.0

    def measure(self, attempt: Attempt, heel_deg: float) -> Measure:
        """M, W and the bags in contact of a converged attempt (adaptive methods)."""
        raise NotImplementedError

    def branch_record(self, m: Measure, from_heel_deg: float, curve: bool) -> dict:
        """The `branches` entry of one equilibrium found at a heel (adaptive methods)."""
        raise NotImplementedError

    def add_iterations(self, attempt: Attempt, n: int) -> None:
        """Count n further solver iterations (a refinement) on the attempt's result."""

    #: seconds the measure of the current state's direct step took (timing_s.check)
    measure_s = 0.0

    def _timed_measure(self, attempt: Attempt, heel_deg: float) -> Measure:
        t0 = time.perf_counter()
        m = self.measure(attempt, heel_deg)
        self.measure_s += time.perf_counter() - t0
        return m

    def _reaches(self, attempt) -> int:
        return int(getattr(attempt.result, "iterations", 0) or 0)

    def slope(self, attempt: Attempt, heel_deg: float) -> Optional[float]:
        """dM/dheel (N m per deg) of a converged attempt, or None: a method that gives it
        (nlp) has the steps its plain test flags confirmed by it (module doc)."""
        return None

    def _slope_of(self, m: Measure, timed: bool) -> Optional[float]:
        """m.slope, asked of the method on first use; timed: counted in measure_s."""
        if m.slope is None and m.attempt is not None:
            t0 = time.perf_counter()
            m.slope = self.slope(m.attempt, m.heel_deg)
            if timed:
                self.measure_s += time.perf_counter() - t0
        return m.slope

    def _jump(self, hist, b: Measure, scale, timed: bool = False):
        """Why the step from hist[-1] to b is refined, or None (module doc); timed: the
        slopes asked for count in measure_s (the direct step's check)."""
        a = hist[-1]
        floor = ADAPT_FLOOR_GZ_M * b.weight_N
        tol = ADAPT_M_FRACTION * scale + floor
        reason = None
        if b.contact != a.contact:
            reason = "bags in contact"
        elif len(hist) >= 2 and abs(a.heel_deg - hist[-2].heel_deg) >= 1e-12:
            p = hist[-2]
            pred = a.moment_Nm + (a.moment_Nm - p.moment_Nm) * (b.heel_deg - a.heel_deg) / (
                a.heel_deg - p.heel_deg)
            if abs(b.moment_Nm - pred) > tol:
                reason = "righting moment"
        if reason is None or self._slope_of(a, timed) is None \
                or self._slope_of(b, timed) is None:
            return reason
        miss = slope_miss(a, b)
        if miss > tol:
            return "righting moment"
        if b.contact != a.contact and miss > ADAPT_CONTACT_M_FRACTION * scale + floor:
            return "bags in contact"
        return None

    @staticmethod
    def _same(a: Measure, b: Measure, scale) -> bool:
        tol = BRANCH_M_FRACTION * scale + BRANCH_FLOOR_GZ_M * a.weight_N
        return a.contact == b.contact and abs(a.moment_Nm - b.moment_Nm) <= tol

    def _walk(self, hist, target_deg, scale, found, visited):
        """The state at target_deg reached from hist[-1], a step refined through its
        midpoint where it jumps (recursively, down to ADAPT_MIN_STEP_DEG). Accepted
        states are appended to hist; a converged step to target_deg that a finer path
        superseded goes to `found` with the heel it came from; each midpoint to
        `visited`. Returns (the Measure reached or None if a step failed, iterations)."""
        a = hist[-1]
        attempt = self.solve_state(np.radians(target_deg), a.attempt.result)
        iters = self._reaches(attempt)
        if not attempt.converged:
            return None, iters
        b = self.measure(attempt, target_deg)
        step = target_deg - a.heel_deg
        if abs(step) <= ADAPT_MIN_STEP_DEG * (1 + 1e-9) or self._jump(hist, b, scale) is None:
            hist.append(b)
            return b, iters
        found.append((b, a.heel_deg))
        mid = a.heel_deg + step / 2
        m, it = self._walk(hist, mid, scale, [], visited)
        iters += it
        if m is None:
            return None, iters
        visited.append(mid)
        r, it = self._walk(hist, target_deg, scale, found, visited)
        return r, iters + it

    def _adapt(self, hist, heel_deg, direct: Attempt, scale):
        """(attempt, refinement, branches) of a converged direct step to heel_deg from
        hist[-1] (module doc); hist gets the accepted states."""
        a = hist[-1]
        b = self._timed_measure(direct, heel_deg)
        if abs(heel_deg - a.heel_deg) <= 1e-12:  # the start itself, solved again
            hist[-1] = b
            return direct, no_refinement(), []
        scale = max(scale, abs(b.moment_Nm))
        reason = self._jump(hist, b, scale, timed=True)
        if reason is None:
            hist.append(b)
            return direct, no_refinement(), []
        sub, found, visited = list(hist), [], []
        mid = a.heel_deg + (heel_deg - a.heel_deg) / 2
        m, iters = self._walk(sub, mid, scale, [], visited)
        refined = None
        if m is not None:
            visited.append(mid)
            refined, it = self._walk(sub, heel_deg, scale, found, visited)
            iters += it
        refinement = {"reason": reason,
                      "intermediate_heels_deg": sorted(visited, key=lambda h: abs(h - a.heel_deg)),
                      "iterations": int(iters), "converged": refined is not None}
        total = self._reaches(direct) + iters
        if refined is None or self._same(b, refined, scale):
            self.add_iterations(direct, iters)
            hist.append(b)
            return direct, refinement, []
        # another equilibrium: the refined path's is the curve's, then the others found
        kept = [(refined, sub[-2].heel_deg)]
        for m_, frm in [(b, a.heel_deg)] + found:
            if all(not self._same(m_, k, scale) for k, _ in kept):
                kept.append((m_, frm))
        branches = [self.branch_record(m_, frm, n == 0) for n, (m_, frm) in enumerate(kept)]
        self.add_iterations(refined.attempt, total - self._reaches(refined.attempt))
        hist[:] = sub
        return refined.attempt, refinement, branches

    # ---- the continuation
    def solve_curve(self, heels_deg, progress=None) -> CurveOutcome:
        order, start = continuation_order(heels_deg)
        outcomes = [None] * len(heels_deg)
        upright = self.upright()
        starts = {}
        gm0 = None
        zero = None  # (index, attempt, next start) of the converged 0 deg state
        hist = {}
        if self.adaptive and upright is not None:
            m0 = self.measure(Attempt(True, upright), 0.0)
            hist = {True: [m0], False: [m0]}
        for done, i in enumerate(order):
            heel_deg = float(heels_deg[i])
            side = i >= start
            t0 = time.perf_counter()
            attempt = self.solve_state(np.radians(heel_deg), starts.get(side, upright))
            t_solve = time.perf_counter() - t0
            self.measure_s = 0.0
            extra = None
            if self.adaptive and attempt.converged:
                if side in hist:
                    scale = max(abs(m.moment_Nm) for ms in hist.values() for m in ms)
                    attempt, refinement, branches = self._adapt(hist[side], heel_deg, attempt,
                                                                scale)
                else:  # a cold start: the history of this side begins here
                    hist[side] = [self._timed_measure(attempt, heel_deg)]
                    refinement, branches = no_refinement(), []
                extra = {"refinement": refinement, "branches": branches}
            wall = time.perf_counter() - t0 - self.measure_s
            self.check_s = 0.0
            if attempt.converged:
                outcomes[i], gm = self.converged_outcome(attempt, heel_deg, wall)
                if extra is not None:
                    outcomes[i].record = as_state(outcomes[i].record).with_fields(**extra)
                if heel_deg == 0.0:
                    gm0 = gm
            else:
                outcomes[i] = self.failed_outcome(attempt, heel_deg, wall)
            # solve: the direct step (its retries included); refine: the adaptive
            # continuation's re-solves through intermediate heels; check: the method's
            # verification of the state (nlp: the second-order check, check_s, and the
            # direct state's measure, its dM/dheel)
            refine = wall - t_solve if self.adaptive else 0.0
            outcomes[i].record = as_state(outcomes[i].record).with_fields(timing_s={
                "solve": wall - refine, "refine": refine,
                "check": float(self.check_s + self.measure_s)})
            nxt = self.next_start(attempt)
            if nxt is not None:
                starts[side] = nxt
            if heel_deg == 0.0 and attempt.converged:
                zero = (i, attempt, nxt)
            interrupts.check()  # a signal held back during the state's CasADi calls
            if progress:
                progress(done + 1, len(heels_deg), heels_deg[i])
        if zero is not None:
            outcomes = self._bracket_upright(heels_deg, outcomes, *zero)
        return CurveOutcome(outcomes, self.curve_settings(), gm0)

    def _bracket_upright(self, heels_deg, outcomes, i0, attempt0, start0) -> list:
        """The outcomes with the added state of the upright equilibrium where one is
        needed (module doc), at its place in ascending heel."""
        rec0 = as_state(outcomes[i0].record)
        m0, gz0 = rec0.righting_moment_Nm, rec0.gz_m
        if m0 is None or gz0 is None or not abs(gz0) > UPRIGHT_GZ_TOL_M:
            return outcomes
        toward = -1.0 if m0 > 0 else 1.0  # where a stable upright's equilibrium lies
        if any(float(h) * toward > 0 for h in heels_deg):
            return outcomes  # the heels asked reach that side: theirs to bracket it
        slope = None  # dM/dheel at 0, N m per deg
        others = [as_state(o.record) for o in outcomes]
        others = [r for r in others if r.converged and r.heel_deg != 0.0]
        if others:
            near = min(others, key=lambda r: abs(r.heel_deg))
            slope = (near.righting_moment_Nm - m0) / near.heel_deg
        elif start0 is not None:
            slope = self.slope(attempt0, 0.0)
        if slope is None or not slope > 0:
            return outcomes  # no stable upright to bracket
        target = float(f"{-2.0 * m0 / slope:.3g}")  # a heel a reader can copy
        start = start0 if start0 is not None else self.upright()
        for _ in range(ADDED_TRIES):
            if abs(target) > ADDED_MAX_HEEL_DEG:
                break
            t0 = time.perf_counter()
            self.check_s = 0.0
            attempt = self.solve_state(np.radians(target), start)
            if not attempt.converged:
                break
            outcome, _ = self.converged_outcome(attempt, target, time.perf_counter() - t0)
            wall = time.perf_counter() - t0
            rec = as_state(outcome.record)
            if rec.righting_moment_Nm is not None and rec.righting_moment_Nm * m0 < 0:
                extra = {"refinement": no_refinement(), "branches": []} if self.adaptive \
                    else {}
                outcome.record = rec.with_fields(**extra, added=UPRIGHT_ADDED, timing_s={
                    "solve": wall - self.check_s, "refine": 0.0, "check": float(self.check_s)})
                at = 0 if toward < 0 else len(outcomes)
                return outcomes[:at] + [outcome] + outcomes[at:]
            nxt = self.next_start(attempt)
            start = nxt if nxt is not None else start
            target = float(f"{2.0 * target:.3g}")
        return outcomes
