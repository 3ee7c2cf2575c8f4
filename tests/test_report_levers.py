"""Heeling levers on GZ curves whose intercepts and areas are closed-form."""

import numpy as np
import pytest

from eqsolve.report import levers

DEG = np.pi / 180


def wall_sided_gz(phi_deg, gm, bm):
    """GZ of a wall-sided body, GZ = sin(phi) (GM + BM/2 tan^2 phi) (the wall-sided
    formula: e.g. Rawson and Tupper, Basic Ship Theory, ch. 4), valid while the deck
    edge stays dry and the bilge immersed."""
    p = np.radians(phi_deg)
    return np.sin(p) * (gm + 0.5 * bm * np.tan(p) ** 2)


def test_wind_lever_intercept_on_a_wall_sided_box():
    # A lever l0 cos(phi) meets the wall-sided GZ where tan(phi) (GM + BM/2 tan^2 phi)
    # = l0: choosing phi1, l0 follows in closed form.
    gm, bm, phi1 = 0.12, 0.30, 17.0
    t = np.tan(phi1 * DEG)
    l0 = t * (gm + 0.5 * bm * t * t)
    weight, pressure, area = 2000.0, 504.0, 0.9
    arm = l0 * weight / (pressure * area)
    lever = levers.wind_lever("wind", pressure, area, arm, weight, cos_power=1)
    h = np.arange(0.0, 40.01, 0.5)
    got = levers.first_intercept(h, wall_sided_gz(h, gm, bm), lever, 0.0)
    assert got == pytest.approx(phi1, abs=0.02)
    # the wall-sided GZ keeps rising above this lever: no second intercept
    assert levers.second_intercept(h, wall_sided_gz(h, gm, bm), lever, got) is None


def sine_gz(phi_deg, amplitude):
    return amplitude * np.sin(2 * np.radians(phi_deg))


def test_constant_lever_intercepts_and_residual_area():
    # GZ = A sin(2 phi), l = l0: sin(2 phi) = l0 / A at phi1 and at 90 - phi1;
    # integral of (A sin 2phi - l0) from phi1 to phi2 = A cos(2 phi1) - l0 (phi2 - phi1).
    A, l0 = 0.3, 0.1
    h = np.arange(-90.0, 90.01, 0.25)
    gz = sine_gz(h, A)
    lever = levers.constant_lever("steady", l0)
    phi1 = 0.5 * np.degrees(np.arcsin(l0 / A))
    phi2 = 90.0 - phi1
    ans = levers.lever_on_curve(h, gz, lever, equilibrium_deg=0.0)
    assert ans.first_intercept_deg == pytest.approx(phi1, abs=0.01)
    assert ans.second_intercept_deg == pytest.approx(phi2, abs=0.01)
    exact = A * np.cos(2 * phi1 * DEG) - l0 * (phi2 - phi1) * DEG
    assert ans.residual_area_m_rad == pytest.approx(exact, rel=2e-3)
    # an end before the second intercept cuts the area there
    cut = levers.lever_on_curve(h, gz, lever, 0.0, end_deg=40.0)
    exact40 = -A / 2 * (np.cos(80 * DEG) - np.cos(2 * phi1 * DEG)) - l0 * (40 - phi1) * DEG
    assert cut.end_deg == 40.0
    assert cut.residual_area_m_rad == pytest.approx(exact40, rel=2e-3)


def test_area_ratio_of_the_weather_criterion():
    A, l0, gust, roll = 0.3, 0.05, 1.5, 15.0
    h = np.arange(-90.0, 90.01, 0.25)
    gz = sine_gz(h, A)
    phi0 = 0.5 * np.degrees(np.arcsin(l0 / A))
    l2 = gust * l0
    phig = 0.5 * np.degrees(np.arcsin(l2 / A))
    start, end = phi0 - roll, 50.0  # 50 deg comes before the second intercept here
    a = l2 * (phig - start) * DEG + A / 2 * (np.cos(2 * phig * DEG) - np.cos(2 * start * DEG))
    b = -A / 2 * (np.cos(2 * end * DEG) - np.cos(2 * phig * DEG)) - l2 * (end - phig) * DEG
    got = levers.area_ratio(h, gz, levers.constant_lever("w", l0), 0.0, roll, gust, end)
    assert got == pytest.approx(b / a, rel=3e-3)


def test_table_lever_interpolates_and_holds_its_ends():
    lever = levers.table_lever("t", [30.0, 0.0, 60.0], [0.02, 0.04, 0.0])
    np.testing.assert_allclose(lever([-10.0, 0.0, 15.0, 45.0, 80.0]),
                               [0.04, 0.04, 0.03, 0.01, 0.0])


def test_no_answer_where_the_curve_does_not_reach_it():
    h = np.arange(0.0, 30.01, 1.0)
    gz = sine_gz(h, 0.1)
    high = levers.constant_lever("high", 0.5)  # above the whole curve
    ans = levers.lever_on_curve(h, gz, high, 0.0)
    assert ans.first_intercept_deg is None and ans.residual_area_m_rad is None
    # the roll-back reaches heels below the first state solved
    assert levers.area_ratio(h, gz, levers.constant_lever("w", 0.02), 0.0, 25.0) is None
