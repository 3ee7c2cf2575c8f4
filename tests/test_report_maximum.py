"""The refined maximum of GZ: against curves whose peak is known in closed form."""

import numpy as np
import pytest

from eqsolve.report.maximum import refined_maximum


@pytest.mark.parametrize("step", [5.0, 10.0])
def test_peak_between_states_of_a_smooth_curve(step):
    # GZ = A sin(2 (phi - phi_s)) peaks at 45 + phi_s with the value A; with phi_s = 3
    # the peak lies between states of either step.
    A, shift = 0.25, 3.0
    h = np.arange(0.0, 90.01, step)
    g = A * np.sin(2 * np.radians(h - shift))
    value, angle = refined_maximum(h, g)
    assert value == pytest.approx(A, abs=2e-4 * A)
    assert angle == pytest.approx(45.0 + shift, abs=0.3)
    assert value >= g.max()


def test_the_two_steps_agree_closer_than_the_sampled_maxima():
    # peak at 53 deg: sampled at 55 with 5 deg steps, at 50 with 10 deg steps
    A, shift = 0.25, 8.0
    f = lambda h: A * np.sin(2 * np.radians(h - shift))
    h5, h10 = np.arange(0.0, 90.01, 5.0), np.arange(0.0, 90.01, 10.0)
    r5, r10 = refined_maximum(h5, f(h5))[0], refined_maximum(h10, f(h10))[0]
    sampled_gap = abs(f(h5).max() - f(h10).max())
    assert sampled_gap > 5e-4
    assert abs(r5 - r10) < 0.05 * sampled_gap


def test_peak_at_the_end_of_the_range_is_the_sampled_one():
    h = np.arange(0.0, 40.01, 10.0)
    g = 0.1 * np.sin(np.radians(h))
    assert refined_maximum(h, g) == (pytest.approx(g[-1]), 40.0)


def test_a_kink_is_not_smoothed_into_a_higher_peak():
    # A tent: GZ rises linearly to a corner at 40 deg and falls; the spline through the
    # states would overshoot the corner's neighbourhood, the sampled peak is the answer.
    h = np.arange(0.0, 90.01, 10.0)
    g = np.where(h <= 40.0, h / 40.0, 1.0 - (h - 40.0) / 20.0) * 0.2
    value, angle = refined_maximum(h, g)
    assert value <= 0.2 + 0.2 * 0.5  # never more than the rise into it allows
    assert 30.0 <= angle <= 50.0
