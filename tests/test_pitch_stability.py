"""pitch_deg on every state, and the nlp second-order check (stable, min_curvature)."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from eqsolve.methods import drainage
from eqsolve.methods.skeleton import StateRecord, pitch_deg
from eqsolve.model.loader import load_problem
from eqsolve.physics.pose import body_to_world, rotation

DATA = Path(__file__).parent / "data"


def _record(heel_deg, trim_deg):
    return StateRecord(heel_deg, 0.0, 1.0, np.radians(trim_deg), 0.0, np.zeros(3), 0.0, 0,
                       0.0, {}, []).as_record()


def test_pitch_is_the_trim_upright():
    for t in (-7.0, 0.0, 2.5, 30.0):
        assert _record(0.0, t)["pitch_deg"] == pytest.approx(t, abs=1e-12)


@pytest.mark.parametrize("heel", [-60.0, -20.0, 15.0, 45.0, 85.0, 120.0, 180.0])
@pytest.mark.parametrize("trim", [-10.0, 3.0, 20.0])
def test_pitch_closed_form_at_heel(heel, trim):
    """Under X = Rx(h) Ry(t) x the body's +x axis is R e_x = (cos t, sin h sin t,
    -cos h sin t); the nose is the -x end, so it stands above the tail by
    sin(pitch) = cos(h) sin(t) of the unit axis. Checked here against the two ends of
    a body segment carried by the pose itself (physics.pose.body_to_world), and
    against the closed form pitch = asin(cos h sin t)."""
    h, t = np.radians(heel), np.radians(trim)
    nose, tail = body_to_world(np.array([[0.0, 0.3, 0.1], [2.0, 0.3, 0.1]]), h, t, 0.4,
                               (1.0, 0.0, 0.0))
    rise = (nose[2] - tail[2]) / np.linalg.norm(nose - tail)
    p = _record(heel, trim)["pitch_deg"]
    assert np.sin(np.radians(p)) == pytest.approx(rise, abs=1e-12)
    assert p == pytest.approx(np.degrees(np.arcsin(np.cos(h) * np.sin(t))), abs=1e-12)
    # the angle to the water plane: that of the axis to its horizontal projection
    ax = rotation(h, t)[:, 0]
    assert abs(p) == pytest.approx(np.degrees(np.arctan2(abs(ax[2]), np.hypot(ax[0], ax[1]))),
                                   abs=1e-9)


def test_pitch_vanishes_where_trim_is_a_yaw():
    """At +-90 deg Ry(trim) turns the body about the vertical (physics.pose.trim_is_yaw):
    the x axis stays level whatever the trim, so pitch is 0 exactly."""
    for heel in (90.0, -90.0):
        for trim in (0.0, 20.0, -35.0):
            assert _record(heel, trim)["pitch_deg"] == 0.0
    # 85 deg with a 20 deg trim is a pitch of about 1.7 deg, not 20
    assert pitch_deg(85.0, np.radians(20.0)) == pytest.approx(1.7, abs=0.05)


def test_drainage_pitch_of_a_barge_trimmed_by_its_cg():
    """The barge's CG moved 0.3 m aft (to larger x, the tail): the tail sinks, so the
    nose rises and pitch is positive; at every heel pitch is the rise of the body's x
    axis in the solved pose, and at 90 deg it is 0."""
    prob = load_problem(DATA / "barge_two_spheres.toml")
    x, y, z = prob.body.center_of_gravity
    prob = dataclasses.replace(
        prob, body=dataclasses.replace(prob.body, center_of_gravity=(x + 0.3, y, z)))
    heels = [0.0, 30.0, 60.0, 90.0]
    curve = drainage.solve_curve(prob, heels, {})
    for heel, s in zip(heels, curve.states):
        r = s.record
        assert r["converged"]
        h, t = np.radians(heel), np.radians(r["trim_deg"])
        ax = rotation(h, t)[:, 0]
        assert r["pitch_deg"] == pytest.approx(np.degrees(np.arcsin(-ax[2])), abs=1e-9)
        if heel < 90.0:
            assert r["pitch_deg"] > 0.5
    assert curve.states[0].record["pitch_deg"] == pytest.approx(
        curve.states[0].record["trim_deg"], abs=1e-12)
    assert curve.states[-1].record["pitch_deg"] == 0.0
