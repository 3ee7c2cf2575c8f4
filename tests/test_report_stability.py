"""The stability summary against a GZ curve whose every summary value is known exactly.

Manufactured curve:  GZ(phi) = a sin(phi) + b sin(2 phi),  a = -0.1 m, b = 0.3 m.

  GM0 = GZ'(0) = a + 2b = 0.5 m
  area(t0, t1) = a (cos t0 - cos t1) + b (cos 2t0 - cos 2t1) / 2       (m rad)
  max:   GZ' = a cos + 2b cos 2phi = 0  ->  4b c^2 + a c - 2b = 0, c = cos(phi_max)
  vanishing:  GZ = sin(phi) (a + 2b cos phi) = 0  ->  cos(phi_v) = -a / (2b)

The discretisation tolerances are the textbook error bounds of each rule with the
derivative bounds of this curve: |GZ''| <= |a| + 4|b|, |GZ'''| <= |a| + 8|b|.
"""

import math

import numpy as np
import pytest

from eqsolve.report import stability

A, B = -0.1, 0.3
GM0 = A + 2 * B
F2 = abs(A) + 4 * abs(B)  # bound of |GZ''|, m/rad^2
F3 = abs(A) + 8 * abs(B)  # bound of |GZ'''|


def gz(deg, a=A, b=B):
    p = np.radians(deg)
    return a * np.sin(p) + b * np.sin(2 * p)


def exact_area(d0, d1, a=A, b=B):
    t0, t1 = math.radians(d0), math.radians(d1)
    return a * (math.cos(t0) - math.cos(t1)) + b * (math.cos(2 * t0) - math.cos(2 * t1)) / 2


def exact_max(a=A, b=B):
    c = (-a + math.sqrt(a * a + 32 * b * b)) / (8 * b)
    phi = math.acos(c)
    return math.degrees(phi), a * math.sin(phi) + b * math.sin(2 * phi)


PHI_V = math.degrees(math.acos(-A / (2 * B)))  # 80.406 deg


def curve(start, step, stop, **kw):
    heels = np.arange(start, stop + step / 2, step)
    return heels, gz(heels, **kw), np.ones(len(heels), bool)


def run(heels, g, ok, gm0_wp=None):
    return stability.summary(list(heels), list(g), list(ok), gm0_wp)


def test_manufactured_curve_is_what_the_docstring_says():
    phi_max, gz_max = exact_max()
    assert phi_max == pytest.approx(41.4096, abs=1e-3)
    assert gz(phi_max) == pytest.approx(gz_max)
    assert gz(PHI_V) == pytest.approx(0.0, abs=1e-15)
    h = 1e-6
    assert (gz(math.degrees(h)) - gz(-math.degrees(h))) / (2 * h) == pytest.approx(GM0)


@pytest.mark.parametrize("step", [5.0, 2.5, 1.0])
def test_areas_within_trapezoid_error_bound(step):
    s = run(*curve(0, step, 90))
    h = math.radians(step)
    for key, (d0, d1) in {
        "area_0_30_m_rad": (0, 30),
        "area_0_40_m_rad": (0, 40),
        "area_30_40_m_rad": (30, 40),
    }.items():
        bound = math.radians(d1 - d0) * h * h / 12 * F2
        assert abs(s[key] - exact_area(d0, d1)) <= bound, key


def test_area_error_is_second_order():
    errs = []
    for step in (5.0, 2.5, 1.25):
        s = run(*curve(0, step, 90))
        errs.append(abs(s["area_0_40_m_rad"] - exact_area(0, 40)))
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert rates == pytest.approx([2.0, 2.0], abs=0.05)


@pytest.mark.parametrize("start", [0, -90])
@pytest.mark.parametrize("step", [5.0, 2.0])
def test_gm0_slope_at_zero(start, step):
    # Central (start -90) or one-sided (start 0); GZ''(0) = 0 for this odd curve, so
    # both are second order with the bound h^2/6 |GZ'''|.
    s = run(*curve(start, step, 90))
    h = math.radians(step)
    assert abs(s["gm0_m"] - GM0) <= h * h / 6 * F3
    assert abs(s["gm0_m"] - GM0) > 0  # a difference quotient, not the exact value


def test_gm0_three_point_on_uneven_spacing():
    # Three-point formula with h1 != h2 is exact for a quadratic: GZ = 0.01 + 0.4 phi + 2 phi^2.
    heels = np.array([-4.0, 0.0, 10.0, 20.0])
    p = np.radians(heels)
    s = run(heels, 0.01 + 0.4 * p + 2 * p**2, [True] * 4)
    assert s["gm0_m"] == pytest.approx(0.4, rel=1e-12)


def test_gm0_central_when_zero_not_converged():
    heels, g, ok = curve(-10, 5, 90)
    ok[heels == 0] = False
    g = g.copy()
    g[heels == 0] = 7.0  # junk in a failed state must not matter
    s = run(heels, g, ok)
    h = math.radians(5)
    assert s["gm0_m"] == pytest.approx((gz(5) - gz(-5)) / (2 * h), rel=1e-12)


def test_gm0_waterplane_passed_through():
    s = run(*curve(0, 5, 90), gm0_wp=0.4321)
    assert s["gm0_waterplane_m"] == 0.4321
    assert run(*curve(0, 5, 90))["gm0_waterplane_m"] is None
    assert run(*curve(0, 5, 90), gm0_wp=float("nan"))["gm0_waterplane_m"] is None


@pytest.mark.parametrize("step", [5.0, 1.0])
def test_max_gz_refined_and_sampled_beside_it(step):
    heels, g, ok = curve(-90, step, 90)
    s = run(heels, g, ok)
    phi_max, gz_max = exact_max()
    i = int(np.argmax(g))
    assert s["max_gz_sampled_m"] == g[i]
    # the sampled max is below the true max by at most |GZ''| (h/2)^2 / 2 ...
    assert 0 <= gz_max - s["max_gz_sampled_m"] <= F2 * (math.radians(step) / 2) ** 2 / 2
    # ... the spline's maximum (fourth order in the step) much closer: a hundredth of
    # the sampled error at 5 deg, and its angle within 0.1 deg of the exact 41.41 deg
    assert abs(s["max_gz_m"] - gz_max) <= max(0.01 * (gz_max - g[i]), 1e-7)
    assert s["angle_of_max_gz_deg"] == pytest.approx(phi_max, abs=0.1)
    assert s["max_gz_at_end_of_range"] is False


def test_max_gz_ignores_negative_heels():
    # A curve that is larger on the negative side: only heel >= 0 counts.
    heels = np.array([-30.0, -10.0, 0.0, 10.0, 20.0, 30.0])
    g = np.array([5.0, 1.0, 0.0, 0.1, 0.3, 0.2])
    s = run(heels, g, [True] * 6)
    assert s["max_gz_sampled_m"] == 0.3
    # refined between the neighbours 10 and 30 deg, never below the sampled value
    assert 10.0 < s["angle_of_max_gz_deg"] < 30.0 and s["max_gz_m"] >= 0.3


@pytest.mark.parametrize("step", [5.0, 2.5, 1.0])
def test_vanishing_angle_linear_interpolation(step):
    s = run(*curve(0, step, 120))
    # linear interpolation of a root: |error| <= h^2/8 max|GZ''| / |GZ'(phi_v)|
    p = math.radians(PHI_V)
    slope = abs(A * math.cos(p) + 2 * B * math.cos(2 * p))
    bound = math.degrees(math.radians(step) ** 2 / 8 * F2 / slope)
    assert abs(s["angle_of_vanishing_stability_deg"] - PHI_V) <= bound


def test_vanishing_angle_first_change_after_max():
    heels = np.array([0.0, 10, 20, 30, 40, 50, 60])
    g = np.array([0.0, -0.01, 0.2, 0.3, 0.1, -0.1, 0.2])
    s = run(heels, g, [True] * 7)
    assert s["angle_of_vanishing_stability_deg"] == pytest.approx(45.0)


def test_nulls_when_range_not_covered():
    s = run(*curve(0, 5, 20))
    for key in ("area_0_30_m_rad", "area_0_40_m_rad", "area_30_40_m_rad",
                "angle_of_vanishing_stability_deg"):
        assert s[key] is None, key
    assert s["max_gz_at_end_of_range"] is True
    c = s["ship_criteria"]
    assert c["area_0_30"] is None and c["area_0_40"] is None and c["area_30_40"] is None
    assert c["gz_at_30_or_more"] is None
    assert c["angle_of_max_gz"] is None  # still rising at 20 deg: undecided, not false
    assert c["gm0"] is True

    s = run(*curve(5, 5, 90))  # 0 deg not in the curve, no equilibrium bracketed:
    # nothing to measure the areas, the maximum and GM from
    assert s["gm0_m"] is None and s["area_0_30_m_rad"] is None
    assert s["area_30_40_m_rad"] is None and s["max_gz_m"] is None
    assert s["ship_criteria"]["gm0"] is None

    s = run(*curve(0, 5, 35))  # 40 not reached
    assert s["area_0_30_m_rad"] is not None and s["area_0_40_m_rad"] is None
    assert s["angle_of_vanishing_stability_deg"] is None

    s = stability.summary([], [], [], None)
    assert s["gm0_m"] is None and s["max_gz_m"] is None and s["area_0_30_m_rad"] is None


def test_area_end_interpolated_when_bracketed():
    heels = np.array([0.0, 10.0, 20.0, 30.0, 45.0])
    g = gz(heels)
    s = run(heels, g, [True] * 5)
    g40 = g[3] + (g[4] - g[3]) * 10 / 15
    x = np.radians([0, 10, 20, 30, 40])
    y = np.array([*g[:4], g40])
    expected = float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))
    assert s["area_0_40_m_rad"] == pytest.approx(expected, rel=1e-14)
    assert s["area_30_40_m_rad"] == pytest.approx(
        0.5 * (g[3] + g40) * math.radians(10), rel=1e-14
    )


def test_non_converged_states_excluded():
    heels, g, ok = curve(0, 5, 90)
    full = run(heels, g, ok)
    heels2 = np.append(heels, [42.5, 60.0])
    g2 = np.append(g, [10.0, -5.0])  # junk that would change every value
    ok2 = np.append(ok, [False, False])
    g2 = [None if not k else v for v, k in zip(g2, ok2)]
    g2[-2] = 10.0  # a failed state may still carry a number: ignored too
    assert run(heels2, g2, ok2) == full


def test_ship_criteria_booleans():
    s = run(*curve(0, 1, 90))
    c = s["ship_criteria"]
    # areas 0.0616 / 0.1006 / 0.0390, GZ(30) 0.2098, max at 41.4 deg, GM0 0.5
    assert exact_area(0, 30) == pytest.approx(0.06160, abs=1e-4)
    assert c == {**c, "area_0_30": True, "area_0_40": True, "area_30_40": True,
                 "gz_at_30_or_more": True, "angle_of_max_gz": True, "gm0": True}
    assert "MSC.267(85)" in c["note"] and "reference only" in c["note"]

    # half the curve: every area and GZ fails, angle and GM0 (0.25) still pass
    c = run(*curve(0, 1, 90, a=A / 2, b=B / 2))["ship_criteria"]
    assert [c[k] for k in ("area_0_30", "area_0_40", "area_30_40", "gz_at_30_or_more")] == [
        False] * 4
    assert c["angle_of_max_gz"] is True and c["gm0"] is True

    # max GZ at 20 deg inside the range: angle criterion false; small GM0 false
    heels = np.array([0.0, 10, 20, 30, 40, 50])
    g = np.array([0.0, 0.01, 0.05, 0.04, 0.02, -0.01])
    c = run(heels, g, [True] * 6)["ship_criteria"]
    assert c["angle_of_max_gz"] is False and c["gm0"] is False
    assert c["gz_at_30_or_more"] is False


def test_summary_is_json_ready():
    import json

    s = run(*curve(0, 5, 90), gm0_wp=0.5)
    json.dumps(s, allow_nan=False)
    for v in s.values():
        assert v is None or isinstance(v, (bool, float, dict))


def test_single_sided_fields_kept_two_sided_added():
    s = run(*curve(-90, 5, 90))
    assert list(s)[:11] == [
        "gm0_m", "gm0_waterplane_m", "max_gz_m", "max_gz_sampled_m", "angle_of_max_gz_deg",
        "max_gz_at_end_of_range", "angle_of_vanishing_stability_deg", "area_0_30_m_rad",
        "area_0_40_m_rad", "area_30_40_m_rad", "ship_criteria",
    ]  # fmt: skip
    assert set(s) - set(list(s)[:11]) == {"equilibrium_heel_deg", "gm_equilibrium_m", "sides"}
    # this odd curve: upright equilibrium, the positive side is the single-sided summary
    # and the negative side its mirror image
    assert s["equilibrium_heel_deg"] == 0.0
    pos, neg = s["sides"]["positive"], s["sides"]["negative"]
    assert pos["max_gz_m"] == s["max_gz_m"] == neg["max_gz_m"]
    assert pos["angle_of_vanishing_stability_deg"] == s["angle_of_vanishing_stability_deg"]
    assert neg["angle_of_vanishing_stability_deg"] == pytest.approx(
        -pos["angle_of_vanishing_stability_deg"], rel=1e-13)
    # area to the vanishing angle, against the exact integral (trapezoid bound plus the
    # interpolated last piece, h^3/8 |GZ''|)
    h = math.radians(5)
    pv = math.radians(pos["angle_of_vanishing_stability_deg"])
    assert abs(pos["area_m_rad"] - exact_area(0, math.degrees(pv))) <= (
        pv * h * h / 12 * F2 + h**3 / 8 * F2)
