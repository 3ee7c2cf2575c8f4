"""The adaptive continuation with slopes: a step is re-solved through intermediate heels
only when M departs from the trapezoid of its two ends' dM/dheel (methods.skeleton)."""

import numpy as np
import pytest

from eqsolve.methods.skeleton import (ADAPT_CONTACT_M_FRACTION, ADAPT_FLOOR_GZ_M,
                                      ADAPT_M_FRACTION, Measure)
from generic import K_TILT, DoubleWell

WEIGHT = 100.0  # N


class SlopedWell(DoubleWell):
    """The double well (tests/generic.py) whose states carry their exact slope
    dM/dphi = WL K_TILT (180 / pi) dtheta*/dphi, dtheta*/dphi = -K_TILT / (3 theta*^2 - 1),
    and, from `contact_from` deg on, a bag in contact (a change of contact along the branch)."""

    def __init__(self, contact_from=None):
        super().__init__()
        self.contact_from = contact_from

    def measure(self, attempt, heel_deg):
        theta = attempt.result[1]
        slope = self.moment(1.0) * (-K_TILT / (3 * theta**2 - 1))
        touching = (frozenset({"bag"}) if self.contact_from is not None
                    and heel_deg >= self.contact_from else frozenset())
        return Measure(heel_deg, self.moment(theta), WEIGHT, touching, attempt, slope)


def _curve(step, **kw):
    m = SlopedWell(**kw)
    heels = list(np.arange(0.0, 120.0 + 1e-9, step))
    return {s.record["heel_deg"]: s.record for s in m.solve_curve(heels).states}, m


def test_a_jump_to_the_other_well_is_refined_and_both_are_reported():
    """The 5 deg step from 80 to 85 deg lands in the other well (M off its ends' trapezoid
    by far more than the tolerance); re-solved through 82.5 deg it stays on the branch
    from upright, and both minima are listed. Every state equals the 2.5 deg curve's."""
    c5, _ = _curve(5.0)
    c25, _ = _curve(2.5)
    for heel, r in c5.items():
        assert r["theta"] == pytest.approx(c25[heel]["theta"], abs=1e-12), heel
    at85 = c5[85.0]
    assert at85["theta"] > 0
    assert at85["refinement"]["reason"] == "righting moment"
    assert at85["refinement"]["intermediate_heels_deg"] == [82.5]
    assert [b["curve"] for b in at85["branches"]] == [True, False]


def test_smooth_steps_are_not_refined():
    """Away from the fold the trapezoid of the exact slopes predicts M to O(step^3): no
    step before 80 deg is refined, and no state before it is solved twice."""
    c5, m = _curve(5.0)
    for heel, r in c5.items():
        if heel <= 80.0:
            assert r["refinement"]["reason"] is None, heel
            assert r["refinement"]["intermediate_heels_deg"] == []


def test_a_change_of_contact_along_the_branch_is_not_refined():
    """The bags in contact change at 31 deg while M follows its slopes: the step to 35 deg
    is the direct one, unrefined (without slopes the change alone refines it)."""
    c5, _ = _curve(5.0, contact_from=31.0)
    assert c5[35.0]["refinement"]["reason"] is None
    assert c5[35.0]["branches"] == []


def test_a_change_of_contact_tightens_the_moment_test():
    """A step the plain test flags (a change of contact, or M off the secant of the two
    states before) is refined across a change of contact from ADAPT_CONTACT_M_FRACTION
    of max |M| off the slopes' prediction, otherwise from ADAPT_M_FRACTION; unflagged, it
    is not refined whatever the slopes say."""
    m = SlopedWell()
    scale = 100.0
    floor = ADAPT_FLOOR_GZ_M * WEIGHT
    p = Measure(-1.0, -10.0, WEIGHT, frozenset(), None, 10.0)
    a = Measure(0.0, 0.0, WEIGHT, frozenset(), None, 10.0)
    miss = 0.5 * (ADAPT_CONTACT_M_FRACTION + ADAPT_M_FRACTION) * scale + floor
    b_same = Measure(1.0, 10.0 + miss, WEIGHT, frozenset(), None, 10.0)
    b_touch = Measure(1.0, 10.0 + miss, WEIGHT, frozenset({"bag"}), None, 10.0)
    assert m._jump([p, a], b_same, scale) is None
    assert m._jump([p, a], b_touch, scale) == "bags in contact"
    far = Measure(1.0, 10.0 + ADAPT_M_FRACTION * scale + 1.01 * floor, WEIGHT, frozenset(),
                  None, 10.0)
    assert m._jump([p, a], far, scale) == "righting moment"
    assert m._jump([a], far, scale) is None  # no secant and no change of contact


def test_slopes_are_asked_for_only_where_a_step_is_flagged():
    """The slope hook runs only on a step the plain test flags (nlp: one KKT solve each)."""

    class Counting(SlopedWell):
        asked = 0

        def measure(self, attempt, heel_deg):
            m = super().measure(attempt, heel_deg)
            m.slope = None
            return m

        def slope(self, attempt, heel_deg):
            Counting.asked += 1
            return self.moment(1.0) * (-K_TILT / (3 * attempt.result[1] ** 2 - 1))

    Counting().solve_curve(list(np.arange(0.0, 60.0 + 1e-9, 5.0)))
    assert Counting.asked == 0
    recs = Counting().solve_curve(list(np.arange(0.0, 90.0 + 1e-9, 5.0))).states
    assert Counting.asked >= 2  # the fold's step: both ends' slopes
    assert recs[-2].record["refinement"]["reason"] == "righting moment"  # 85 deg
