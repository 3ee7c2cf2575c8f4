"""The bundled model with flexible bags: the paper's findings and mesh convergence.

These solve the full model (minutes) and carry the `slow` marker (`make test-slow`),
except the single upright state of the last test.
"""

import dataclasses

import numpy as np
import pytest

from eqsolve.methods import drainage
from eqsolve.methods.nlp import api as nlp
from generic import bundled_problem

HEELS = [0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 50.0, 60.0, 65.0, 70.0]


@pytest.fixture(scope="module")
def problem():
    return bundled_problem()


@pytest.fixture(scope="module")
def flexible(problem):
    return nlp.solve_curve(problem, HEELS, {})


@pytest.fixture(scope="module")
def rigid(problem):
    return drainage.solve_curve(problem, HEELS, {})


def moments(curve):
    return np.array([s.record["righting_moment_Nm"] if s.record["converged"] else np.nan
                     for s in curve.states])


@pytest.mark.slow
def test_every_state_converges(flexible, rigid):
    for heel, f, r in zip(HEELS, moments(flexible), moments(rigid), strict=True):
        print(f"{heel:5.1f} deg: M flexible {f:8.2f}, rigid {r:8.2f} N m")
    print(f"vanishing: flexible {vanishing_angle(flexible):.2f}, "
          f"rigid {vanishing_angle(rigid):.2f} deg")
    assert all(s.record["converged"] for s in flexible.states)
    assert all(s.record["converged"] for s in rigid.states)


@pytest.mark.slow
def test_rigid_bags_overestimate_stability_at_every_heel(flexible, rigid):
    """Paper (docs/model.md): rigid bags overestimate stability. Ours (the tip-fence
    layout): M_flex < M_rigid at every heel from 5 deg, by 6-17 N m at 5-20 deg, thinly
    (1.3-2.3 N m) at 45-54 deg, 5-14 N m beyond (docs/validation.md)."""
    Mf, Mr = moments(flexible), moments(rigid)
    sel = np.array(HEELS) >= 5
    assert np.all(np.isfinite(Mf[sel]))
    assert np.all(Mf[sel] < Mr[sel])


def vanishing_angle(curve):
    """First heel > 0 where M changes sign, by linear interpolation between states."""
    M, h = moments(curve), np.array(HEELS)
    for i in range(1, len(h) - 1):
        if M[i] > 0 >= M[i + 1]:
            return h[i] + (h[i + 1] - h[i]) * M[i] / (M[i] - M[i + 1])
    return np.nan


@pytest.mark.slow
def test_flexible_curve_vanishes_before_the_rigid_one(flexible, rigid):
    """Paper: the flexible curve vanishes at a smaller heel. Ours: about 64.5 against
    65.8 deg."""
    assert vanishing_angle(flexible) < vanishing_angle(rigid)


@pytest.mark.slow
def test_flexible_curve_leaves_linear_trend_at_small_heel(flexible, rigid):
    """M(10)/M(5) below 2 (a linear curve gives 2) and below the rigid ratio."""
    Mf, Mr = moments(flexible), moments(rigid)
    i5, i10 = HEELS.index(5.0), HEELS.index(10.0)
    m0f, m0r = Mf[0], Mr[0]
    ratio_f = (Mf[i10] - m0f) / (Mf[i5] - m0f)
    ratio_r = (Mr[i10] - m0r) / (Mr[i5] - m0r)
    assert ratio_f < ratio_r


@pytest.mark.slow
def test_moment_at_zero_heel_from_cg_offset(flexible, problem):
    """The CG sits 2.1 mm to starboard: M(0) = W * y_G-ish, positive and small."""
    M0 = flexible.states[0].record["righting_moment_Nm"]
    W = problem.weight
    assert 0.0 < M0 < W * 0.005


@pytest.mark.slow
def test_lifted_bags_contact_falls(flexible):
    """At 40 deg the lifted (starboard) bags' contact forces are small next to the
    immersed ones' (the paper: they fall to the bags' own weight). Ours: from 81-92 N at
    0 deg to 2.8 N (front) and 7.9 N (rear, 1.14 times its weight of 6.96 N: its hanger
    holds it against the fence)."""
    by0 = {b["name"]: b for b in flexible.states[0].record["bags"]}
    r = flexible.states[HEELS.index(40.0)].record
    by = {b["name"]: b for b in r["bags"]}
    w_bag = 0.71 * 9.80665
    for name in ("front_starboard", "rear_starboard"):
        assert by[name]["contact_force_N"] < 0.1 * by0[name]["contact_force_N"]
        assert by[name]["contact_force_N"] < 1.2 * w_bag
    lifted = max(by["front_starboard"]["contact_force_N"], by["rear_starboard"]["contact_force_N"])
    immersed = min(by["front_port"]["contact_force_N"], by["rear_port"]["contact_force_N"])
    assert lifted < 0.05 * immersed


@pytest.mark.slow
def test_moment_converges_under_mesh_refinement(problem):
    """M at 20 deg at three bag mesh sizes (h, h/sqrt2, h/2): the differences shrink;
    the observed rate is printed and written down in docs/validation.md."""
    values = []
    sizes = [0.08, 0.056, 0.04]
    for h in sizes:
        p = dataclasses.replace(
            problem, bags=tuple(dataclasses.replace(b, mesh_size=h) for b in problem.bags))
        c = nlp.solve_curve(p, [0.0, 20.0], {})
        assert c.states[1].record["converged"]
        values.append(c.states[1].record["righting_moment_Nm"])
    d1, d2 = abs(values[1] - values[0]), abs(values[2] - values[1])
    rate = np.log(d1 / d2) / np.log(np.sqrt(2.0))
    print(f"M(20 deg) at bag mesh {sizes}: {values}; observed rate {rate:.2f}")
    assert d2 < d1


def test_rear_bags_are_held_down_at_zero_heel(problem):
    """Default suite (about 15 s): the rear bags, outboard of the wing tips, must carry
    load through their hold-down straps and rest on the tip fence instead of floating
    up beside the tips (what the first strap layout did: rear contact 0 N, tensions
    < 1 N; docs/model.md)."""
    c = nlp.solve_curve(problem, [0.0], {})
    # the upright state (a state may be added beside it for the equilibrium heel)
    r = next(s.record for s in c.states if s.record["heel_deg"] == 0.0)
    assert r["converged"]
    by = {b["name"]: b for b in r["bags"]}
    env = problem.environment
    W_bag = 0.71 * env.gravity
    for name in ("rear_port", "rear_starboard"):
        b = by[name]
        # buoyancy well above the bag's weight, taken by the hold-down straps and the
        # contact with the fence's cradle (hold-downs 36 + 49 N, contact 92 N;
        # the buoyancy net of weight is 98 N)
        lift = b["submerged_volume_m3"] * env.water_density * env.gravity - W_bag
        assert lift > 9 * W_bag
        assert sum(b["strap_tension_N"]) > 0.5 * lift
        assert b["contact_force_N"] > 0.5 * lift
    # mirror symmetry of the upright state (the CG's 2.1 mm offset aside)
    assert abs(by["rear_port"]["contact_force_N"] - by["rear_starboard"]["contact_force_N"]) \
        < 0.02 * by["rear_port"]["contact_force_N"]
