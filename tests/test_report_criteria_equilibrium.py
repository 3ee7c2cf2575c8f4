"""Criteria measured from the equilibrium heel: a curve whose values are known in closed
form, the bundled aircraft with a failed bag (it lists), and a free-heel state.

The hand curve is GZ(phi) = a sin(phi - phi_e): it crosses 0 upward at phi_e, its slope
there is a (GM at the equilibrium), its integral from phi_e to phi_e + t is
a (1 - cos t), and it peaks at phi_e + 90 deg with the value a. Measured from 0 instead,
GM0 = a cos(phi_e) and the area 0-30 is a (cos(-phi_e) - cos(30 - phi_e)): numbers the
criteria must no longer give.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from eqsolve.report import stability
from eqsolve.report.criteria import evaluate, load_criteria

A, PHI_E = 0.25, 10.8
DEG = math.pi / 180


def hand_document(step=0.5, lo=-20.0, hi=120.0):
    heels = [float(h) for h in np.arange(lo, hi + 1e-9, step)]
    g = [A * math.sin((h - PHI_E) * DEG) for h in heels]
    states = [{"heel_deg": h, "gz_m": v, "converged": True} for h, v in zip(heels, g)]
    return {"weight_N": 1000.0, "states": states,
            "summary": stability.summary(heels, g, [True] * len(g))}  # fmt: skip


def test_the_imo_set_from_the_equilibrium_of_a_hand_curve():
    doc = hand_document()
    s = doc["summary"]
    # the equilibrium: linear between the states at 10.5 and 11 deg, of a sine whose
    # curvature vanishes there: third order, 3e-7 deg off
    assert s["equilibrium_heel_deg"] == pytest.approx(PHI_E, abs=1e-6)
    assert s["gm_equilibrium_m"] == pytest.approx(A, rel=1e-4)
    assert s["gm0_m"] == pytest.approx(A * math.cos(PHI_E * DEG), rel=1e-4)  # at 0, kept
    assert s["max_gz_m"] == pytest.approx(A, rel=1e-9)
    assert s["angle_of_max_gz_deg"] == pytest.approx(PHI_E + 90.0, abs=0.01)
    for key, t0, t1 in (("area_0_30_m_rad", 0, 30), ("area_0_40_m_rad", 0, 40),
                        ("area_30_40_m_rad", 30, 40)):  # fmt: skip
        exact = A * (math.cos(t0 * DEG) - math.cos(t1 * DEG))
        # the trapezoid rule: within h^2/12 max|GZ''| (t1 - t0) of the integral
        assert s[key] == pytest.approx(exact, abs=A * (0.5 * DEG) ** 2 / 12 * 0.7), key

    res = {r["name"]: r for r in evaluate(load_criteria("imo-2008-is-2.2"), doc)["results"]}
    assert all(r["reference_deg"] == s["equilibrium_heel_deg"] for r in res.values())
    assert res["area_0_30"]["value"] == s["area_0_30_m_rad"]
    assert res["gm0"]["value"] == s["gm_equilibrium_m"]
    assert res["gz_at_30_or_more"]["value"] == pytest.approx(A, rel=1e-9)
    assert res["angle_of_max_gz"]["value"] == pytest.approx(90.0, abs=0.01)
    # the summary's own ship_criteria are the default set's verdicts
    ship = {k: v for k, v in s["ship_criteria"].items() if k != "note"}
    assert ship == {name: r["pass"] for name, r in res.items()}


def test_an_area_end_beyond_the_equilibrium():
    from eqsolve.report.criteria import parse_criteria

    crit = parse_criteria("""
name = "ends"
[[criterion]]
name = "e_to_e25"
kind = "area"
from = "equilibrium"
to = "equilibrium+25"
comparison = ">="
limit = 0.0

[[criterion]]
name = "gm_at_20"
kind = "gm"
at = 20.0
comparison = ">="
limit = 0.0
""", "ends.toml")
    res = {r["name"]: r for r in evaluate(crit, hand_document())["results"]}
    assert res["e_to_e25"]["value"] == pytest.approx(A * (1 - math.cos(25 * DEG)), rel=1e-4)
    # GM at a given heel: the slope there, and measured at that heel
    assert res["gm_at_20"]["value"] == pytest.approx(A * math.cos((20 - PHI_E) * DEG), rel=1e-4)
    assert res["gm_at_20"]["reference_deg"] == 20.0


@pytest.fixture(scope="module")
def rear_port():
    """The bundled aircraft with its rear port bag failed, rigid bags (drainage): it
    lists to about 8 deg, so every criterion is measured from there."""
    from eqsolve import api

    problem = api.bundled_problem()
    return api.solve(problem, "0:5:90", "drainage", failed=["rear_port"]).to_dict()


def test_the_failed_bag_case_is_judged_from_its_equilibrium(rear_port):
    doc = rear_port
    s = doc["summary"]
    h = np.array([x["heel_deg"] for x in doc["states"]])
    g = np.array([x["gz_m"] for x in doc["states"]])
    # the equilibrium: where GZ crosses 0 upward, linear between the two states around it
    k = int(np.flatnonzero((g[:-1] < 0) & (g[1:] > 0))[0])
    e = h[k] - g[k] * (h[k + 1] - h[k]) / (g[k + 1] - g[k])
    assert 5.0 < e < 12.0 and s["equilibrium_heel_deg"] == pytest.approx(e, abs=1e-12)
    assert g[0] < 0.0  # upright it heels on by itself: GZ(0) < 0

    res = {r["name"]: r for r in s["criteria"]["results"]}
    assert s["criteria"]["set"] == "imo-2008-is-2.2"
    assert all(r["reference_deg"] == pytest.approx(e, abs=1e-12) for r in res.values())

    # area from e to e + 30: trapezoids through the states between, GZ(e) = 0, GZ(e+30)
    # linear between its two states
    top = e + 30.0
    inside = (h > e) & (h < top)
    xs = np.concatenate([[e], h[inside], [top]])
    ys = np.concatenate([[0.0], g[inside], [np.interp(top, h, g)]])
    hand = float(np.sum(0.5 * (ys[1:] + ys[:-1]) * np.diff(np.radians(xs))))
    assert res["area_0_30"]["value"] == pytest.approx(hand, rel=1e-12)
    assert s["area_0_30_m_rad"] == pytest.approx(hand, rel=1e-12)

    # GM: the slope at e of the parabola through the three states nearest e
    near = np.sort(np.argsort(np.abs(h - e))[:3])
    p = np.polyfit(np.radians(h[near] - e), g[near], 2)
    assert res["gm0"]["value"] == pytest.approx(p[1], rel=1e-9)
    assert s["gm_equilibrium_m"] == pytest.approx(p[1], rel=1e-9)
    # the slope at 0, where GZ < 0, is another number (the one the old set judged)
    assert abs(s["gm0_m"] - p[1]) > 1e-3

    # the range of positive stability and the angle of max GZ are counted from e
    assert res["angle_of_max_gz"]["value"] == pytest.approx(s["angle_of_max_gz_deg"] - e)
    ship = {k: v for k, v in s["ship_criteria"].items() if k != "note"}
    assert ship == {name: r["pass"] for name, r in res.items()}
    assert s["max_gz_sampled_m"] == pytest.approx(float(g[h >= e].max()), rel=1e-12)
    assert s["max_gz_m"] >= s["max_gz_sampled_m"]


def test_a_free_heel_state_is_its_own_equilibrium():
    """One state whose heel was the unknown: the summary's equilibrium heel is it, and
    the criteria that read the equilibrium (its heel, an opening's freeboard there) are
    measured from it; the curve's areas and slopes are not known from one state."""
    from eqsolve import api

    curve = api.solve(api.bundled_problem(), "free", "drainage", failed=["rear_port"])
    doc = curve.to_dict()
    (state,) = doc["states"]
    s = doc["summary"]
    assert state["heel_free"] and s["equilibrium_heel_deg"] == state["heel_deg"]
    assert s["gm_equilibrium_m"] is None and s["max_gz_m"] is None
    res = {r["name"]: r for r in s["criteria"]["results"]}
    assert res["area_0_30"]["value"] is None  # one state: no area
    from eqsolve.report.criteria import parse_criteria

    crit = parse_criteria("""
name = "free"
[[criterion]]
name = "heel"
kind = "equilibrium_heel"
comparison = "<="
limit = 20.0

[[criterion]]
name = "door"
kind = "opening_freeboard"
opening = "cabin_door_port"
comparison = ">="
limit = 0.0
""", "free.toml")
    got = {r["name"]: r for r in evaluate(crit, doc)["results"]}
    assert got["heel"]["value"] == pytest.approx(abs(state["heel_deg"]))
    door = next(o for o in state["openings"] if o["name"] == "cabin_door_port")
    assert got["door"]["value"] == pytest.approx(door["freeboard_m"], abs=1e-15)
    assert got["door"]["reference_deg"] == state["heel_deg"]
