"""The load-case parts of the results document: the two-sided summary, openings, failed
bags' records, reserve buoyancy and the stored problem path.

The synthetic curves are piecewise linear, so linear interpolation and the trapezoid
rule are exact on them and every expected value below is worked out by hand in the
comments. The real solves use drainage (rigid bags, fast) on small problems.
"""

import csv
import dataclasses
import io
import math
from pathlib import Path

import numpy as np
import pytest

from eqsolve.methods.registry import solve_curve
from eqsolve.model.loader import load_problem
from eqsolve.model.problem import Opening
from eqsolve.report import stability
from eqsolve.report.document import build_document, problem_file_text
from eqsolve.report.files import curve_csv
from eqsolve.report.table import format_load_case_summary
from generic import BARGE, barge_problem

DEG = math.pi / 180.0
SIDE_KEYS = {"max_gz_m", "angle_of_max_gz_deg", "angle_of_vanishing_stability_deg",
             "range_of_positive_stability_deg", "area_m_rad", "capsized_equilibrium_heel_deg",
             "area_vanishing_to_capsized_m_rad"}  # fmt: skip


def run(heels, g, ok=None):
    ok = [True] * len(heels) if ok is None else ok
    return stability.summary(list(heels), list(g), list(ok), None)


# --------------------------------------------------------------------------- two-sided


# An asymmetric curve (a listed float): GZ crosses 0 upward between 0 and 10 deg.
ASYM_HEELS = [-40.0, -30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0, 40.0]
ASYM_GZ = [0.05, -0.10, -0.20, -0.15, -0.05, 0.05, 0.15, 0.10, -0.05]


def refined_near(rec, sampled, heel, step):
    """The maximum of rec (a side or the summary) is the sampled one at `heel` refined
    between its neighbours (report.maximum): at least the sample, within a step of it."""
    value, angle = rec["max_gz_m"], rec["angle_of_max_gz_deg"]
    return value >= sampled - 1e-15 and abs(angle - heel) < step


def test_asymmetric_curve_by_hand():
    s = run(ASYM_HEELS, ASYM_GZ)
    # -0.05 at 0, +0.05 at 10: e = 0 + 0.05 * 10 / 0.10 = 5 deg. (-40 -> -30 goes from
    # + to -: a downward crossing, an unstable equilibrium, not counted.)
    assert s["equilibrium_heel_deg"] == pytest.approx(5.0, abs=1e-12)
    pos, neg = s["sides"]["positive"], s["sides"]["negative"]
    assert set(pos) == set(neg) == SIDE_KEYS
    # positive side: (5, 0) (10, .05) (20, .15) (30, .10) (40, -.05)
    # vanishing 30 + 0.10 * 10 / 0.15 = 36.667; area in deg m:
    # 0.5*.05*5 + 0.5*.20*10 + 0.5*.25*10 + 0.5*.10*(20/3) = 0.125 + 1 + 1.25 + 1/3
    assert refined_near(pos, 0.15, 20.0, 10.0)
    assert pos["angle_of_vanishing_stability_deg"] == pytest.approx(30 + 20 / 3, abs=1e-12)
    assert pos["range_of_positive_stability_deg"] == pytest.approx(25 + 20 / 3, abs=1e-12)
    assert pos["area_m_rad"] == pytest.approx((0.125 + 1 + 1.25 + 1 / 3) * DEG, rel=1e-12)
    # negative side, lever -GZ: (5, 0) (0, .05) (-10, .15) (-20, .20) (-30, .10) (-40, -.05)
    # vanishing -30 - 0.10 * 10 / 0.15 = -36.667, range 41.667; area in deg m:
    # 0.125 + 0.5*.20*10 + 0.5*.35*10 + 0.5*.30*10 + 1/3 = 0.125 + 1 + 1.75 + 1.5 + 1/3
    assert refined_near(neg, 0.20, -20.0, 10.0)
    assert neg["angle_of_vanishing_stability_deg"] == pytest.approx(-30 - 20 / 3, abs=1e-12)
    assert neg["range_of_positive_stability_deg"] == pytest.approx(35 + 20 / 3, abs=1e-12)
    assert neg["area_m_rad"] == pytest.approx((0.125 + 1 + 1.75 + 1.5 + 1 / 3) * DEG,
                                              rel=1e-12)  # fmt: skip
    # the single-sided summary is measured from the equilibrium, on heel >= 5: the
    # positive side's maximum, the same spline through the same states
    assert s["max_gz_sampled_m"] == 0.15
    assert (s["max_gz_m"], s["angle_of_max_gz_deg"]) == (pos["max_gz_m"],
                                                         pos["angle_of_max_gz_deg"])
    assert s["angle_of_vanishing_stability_deg"] == pytest.approx(30 + 20 / 3)


def gz_sym(deg, a=-0.1, b=0.3):  # the manufactured curve of test_report_stability.py
    p = np.radians(deg)
    return a * np.sin(p) + b * np.sin(2 * p)


def test_symmetric_curve_equal_sides_and_equilibrium_zero():
    heels = np.arange(-90.0, 90.1, 5.0)
    s = run(heels, gz_sym(heels))
    assert s["equilibrium_heel_deg"] == 0.0  # the state at 0 has GZ = 0, slope > 0
    pos, neg = s["sides"]["positive"], s["sides"]["negative"]
    for key in ("max_gz_m", "range_of_positive_stability_deg", "area_m_rad"):
        assert pos[key] == pytest.approx(neg[key], rel=1e-13), key
    for key in ("angle_of_max_gz_deg", "angle_of_vanishing_stability_deg"):
        assert pos[key] == pytest.approx(-neg[key], rel=1e-13), key
    # from an upright equilibrium the positive side is the single-sided summary
    assert pos["max_gz_m"] == s["max_gz_m"]
    assert pos["angle_of_max_gz_deg"] == s["angle_of_max_gz_deg"]
    assert pos["angle_of_vanishing_stability_deg"] == s["angle_of_vanishing_stability_deg"]
    assert pos["range_of_positive_stability_deg"] == s["angle_of_vanishing_stability_deg"]
    # area up to the vanishing angle: the exact integral a (1 - cos) + b (1 - cos 2) / 2
    # within the trapezoid bound (range) h^2/12 max|GZ''| plus the last, interpolated
    # piece's error (a triangle of the chord instead of the curve, <= h^2/8 |GZ''| h)
    pv = math.radians(pos["angle_of_vanishing_stability_deg"])
    exact = -0.1 * (1 - math.cos(pv)) + 0.3 * (1 - math.cos(2 * pv)) / 2
    h, f2 = math.radians(5.0), 0.1 + 4 * 0.3
    assert abs(pos["area_m_rad"] - exact) <= pv * h * h / 12 * f2 + h**3 / 8 * f2


def test_one_side_without_heels_is_null():
    heels = np.arange(0.0, 90.1, 5.0)
    s = run(heels, gz_sym(heels))
    assert s["equilibrium_heel_deg"] == 0.0
    assert s["sides"]["negative"] is None
    assert set(s["sides"]["positive"]) == SIDE_KEYS


def test_equilibrium_between_samples_by_interpolation():
    # The manufactured curve shifted to an equilibrium at 3.3 deg: the summary gives
    # the linear interpolation between the states at 0 and 5, within the bound of
    # linear root finding h^2/8 max|GZ''| / |GZ'| (GZ' ~ GM0 = 0.5 there).
    heels = np.arange(-30.0, 30.1, 5.0)
    g = gz_sym(heels - 3.3)
    s = run(heels, g)
    g0, g5 = gz_sym(-3.3), gz_sym(5 - 3.3)
    by_hand = 0.0 - g0 * 5.0 / (g5 - g0)
    assert s["equilibrium_heel_deg"] == pytest.approx(by_hand, abs=1e-12)
    bound = math.degrees(math.radians(5.0) ** 2 / 8 * 1.3 / 0.45)
    assert abs(s["equilibrium_heel_deg"] - 3.3) <= bound
    assert s["equilibrium_heel_deg"] != 3.3  # interpolated, not the exact root
    # both sides start at e: the first lever on each side is that of the first state
    assert s["sides"]["positive"]["max_gz_m"] > 0 and s["sides"]["negative"]["max_gz_m"] > 0


def test_equilibrium_state_exactly_at_zero_and_the_nearest_of_several():
    assert run([-10.0, 0.0, 10.0], [-0.1, 0.0, 0.1])["equilibrium_heel_deg"] == 0.0
    assert run([0.0, 10.0], [0.0, 0.1])["equilibrium_heel_deg"] == 0.0
    assert run([-10.0, 0.0], [-0.1, 0.0])["equilibrium_heel_deg"] == 0.0
    # round-off at the upright of a symmetric problem counts as 0 (1e-13 of max |GZ|)
    assert run([0.0, 10.0, 20.0], [1e-14, 0.1, 0.2])["equilibrium_heel_deg"] == 0.0
    # upward crossings at -55 (between -60 and -50) and 15: the one nearest 0
    heels = [-60.0, -50.0, -40.0, 0.0, 10.0, 20.0]
    g = [-0.1, 0.1, 0.05, -0.2, -0.1, 0.1]
    assert run(heels, g)["equilibrium_heel_deg"] == pytest.approx(15.0)


@pytest.mark.parametrize("heels, g", [
    ([0.0, 10.0, 20.0], [0.01, 0.1, 0.2]),  # equilibrium below the heels asked
    ([-10.0, 0.0, 10.0], [0.1, 0.0, 0.1]),  # touches 0 without crossing
    ([-10.0, 0.0, 10.0], [0.1, 0.0, -0.1]),  # crosses downward: unstable
    ([0.0], [0.0]),  # no slope at all
    ([], []),
])  # fmt: skip
def test_no_equilibrium_means_null_sides(heels, g):
    s = run(heels, g)
    assert s["equilibrium_heel_deg"] is None
    assert s["sides"] == {"positive": None, "negative": None}


def test_side_that_does_not_vanish_has_no_range_or_area():
    s = run([0.0, 10.0, 20.0, 30.0], [0.0, 0.1, 0.2, 0.15])
    pos = s["sides"]["positive"]
    assert refined_near(pos, 0.2, 20.0, 10.0)
    assert pos["angle_of_vanishing_stability_deg"] is None
    assert pos["range_of_positive_stability_deg"] is None and pos["area_m_rad"] is None


def test_two_sided_stops_at_the_first_dip():
    # The lever dips below 0 between 20 and 30 and rises again: the range of positive
    # stability ends at 20 + 0.1 * 10 / 0.2 = 25, the max is taken before it, the area
    # 0.5*.1*10 + 0.5*.2*10 + 0.5*.1*5 deg m.
    heels = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0]
    s = run(heels, [0.0, 0.1, 0.1, -0.1, 0.5, -0.2])
    pos = s["sides"]["positive"]
    assert pos["angle_of_vanishing_stability_deg"] == pytest.approx(25.0)
    # the first of the equal samples (10 deg), refined toward 20, before the dip
    assert refined_near(pos, 0.1, 10.0, 10.0) and pos["angle_of_max_gz_deg"] < 25.0
    assert pos["area_m_rad"] == pytest.approx((0.5 + 1.0 + 0.25) * DEG, rel=1e-12)


def test_non_converged_states_do_not_enter_the_two_sided_summary():
    ok = [True] * len(ASYM_HEELS) + [False]
    full = run(ASYM_HEELS, ASYM_GZ)
    assert run(ASYM_HEELS + [7.0], ASYM_GZ + [5.0], ok) == full


# --------------------------------------------------------------------------- openings


def test_immersion_heels_by_interpolation():
    heels = [-20.0, -10.0, 0.0, 10.0, 20.0]
    free = [0.1, 0.3, 0.5, 0.2, -0.1]
    ok = [True] * 5
    # e = 5: freeboard there (0.5 + 0.2) / 2 = 0.35; toward +: 0.2 at 10, -0.1 at 20:
    # 10 + 0.2 * 10 / 0.3; toward -: 0.5, 0.3, 0.1, never 0.
    pos, neg = stability.immersion_heels(heels, free, ok, 5.0)
    assert pos == pytest.approx(10 + 20 / 3, abs=1e-12) and neg is None
    # already immersed at the equilibrium: immersed at e on both sides
    assert stability.immersion_heels(heels, [-0.1] * 5, ok, 5.0) == (5.0, 5.0)
    # no equilibrium, or no heel beyond it on a side: null
    assert stability.immersion_heels(heels, free, ok, None) == (None, None)
    assert stability.immersion_heels(heels, free, ok, 20.0)[0] is None
    # a state that did not converge is left out (its freeboard is null)
    pos, _ = stability.immersion_heels(heels + [15.0], free + [None], ok + [False], 5.0)
    assert pos == pytest.approx(10 + 20 / 3, abs=1e-12)


def Rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


@pytest.fixture(scope="module")
def barge_with_openings():
    """The barge with its CG moved 0.1 m aft (so it trims) and three openings: the port
    deck edge amidships, a starboard sill aft and a point of the hull's bottom mesh."""
    p = barge_problem()
    body = dataclasses.replace(p.body, center_of_gravity=(2.1, 0.0, 0.05))
    from eqsolve.geometry import hull_mesh

    hull = hull_mesh(body.hull)
    k = int(np.argmin(hull.vertices[:, 2] + 1e-3 * hull.vertices[:, 0]))  # a bottom vertex
    openings = (Opening("deck_port", (2.0, -0.5, 0.3)), Opening("sill_stbd", (3.5, 0.4, 0.25)),
                Opening("hull_vertex", tuple(float(v) for v in hull.vertices[k])))
    p = dataclasses.replace(p, body=body, openings=openings)
    heels = [-60.0, -30.0, 0.0, 10.0, 20.0, 30.0, 45.0, 60.0, 90.0]
    curve = solve_curve(p, heels, "drainage", {})
    return p, curve, k, build_document(p, "drainage", curve, {})


def test_opening_freeboard_is_the_pose_formula(barge_with_openings):
    p, curve, k, doc = barge_with_openings
    G = np.array(p.body.center_of_gravity)
    trims = []
    for s in doc["states"]:
        assert s["converged"], s.get("failure")
        heel, trim, h = math.radians(s["heel_deg"]), math.radians(s["trim_deg"]), s["cg_height_m"]
        trims.append(s["trim_deg"])
        assert [o["name"] for o in s["openings"]] == ["deck_port", "sill_stbd", "hull_vertex"]
        for o, op in zip(s["openings"], p.openings):
            X = Rx(heel) @ Ry(trim) @ (np.array(op.position) - G) + np.array([0, 0, h])
            assert o["freeboard_m"] == pytest.approx(X[2], abs=1e-12)
    assert max(abs(t) for t in trims[:-1]) > 0.1  # the pose's trim is exercised
    # the solver's own world hull mesh places that vertex at the same height
    for state, s in zip(curve.states, doc["states"]):
        world = state.meshes["hull"].vertices[k]
        assert s["openings"][2]["freeboard_m"] == pytest.approx(world[2], abs=1e-12)


def test_opening_immersion_heel_on_a_real_curve(barge_with_openings):
    _, _, _, doc = barge_with_openings
    summ = doc["summary"]
    assert summ["equilibrium_heel_deg"] == pytest.approx(0.0, abs=1e-9)
    heels = [s["heel_deg"] for s in doc["states"]]
    by_name = {o["name"]: o for o in summ["openings"]}
    # deck_port: positive heel lowers port; the first sign change of its freeboard
    # above 0 deg, interpolated by hand from the states' freeboards
    free = [s["openings"][0]["freeboard_m"] for s in doc["states"]]
    j = next(i for i in range(len(heels) - 1)
             if heels[i] >= 0 and free[i] > 0 >= free[i + 1])  # fmt: skip
    hand = heels[j] + free[j] * (heels[j + 1] - heels[j]) / (free[j] - free[j + 1])
    assert by_name["deck_port"]["immersion_heel_positive_deg"] == pytest.approx(hand, abs=1e-12)
    assert 10.0 < hand < 60.0
    # heeling to starboard raises the port deck edge from the equilibrium on
    assert by_name["deck_port"]["immersion_heel_negative_deg"] is None
    # a point of the hull's bottom is under water at the equilibrium already
    assert by_name["hull_vertex"]["immersion_heel_positive_deg"] == summ["equilibrium_heel_deg"]


def test_openings_in_the_csv(barge_with_openings):
    _, _, _, doc = barge_with_openings
    rows = list(csv.DictReader(io.StringIO(curve_csv(doc["states"]))))
    for row, s in zip(rows, doc["states"]):
        for o in s["openings"]:
            assert float(row[f"freeboard_{o['name']}_m"]) == o["freeboard_m"]


def test_openings_null_when_not_converged():
    from eqsolve.methods.records import CurveOutcome, StateOutcome
    from eqsolve.report.document import opening_freeboards

    p = dataclasses.replace(barge_problem(), openings=(Opening("door", (1.0, 0.0, 0.3)),))
    rec = {"heel_deg": 40.0, "righting_moment_Nm": None, "gz_m": None, "trim_deg": None,
           "cg_height_m": None, "converged": False, "bags": []}  # fmt: skip
    assert opening_freeboards(p, rec) == [{"name": "door", "freeboard_m": None}]
    doc = build_document(p, "drainage", CurveOutcome([StateOutcome(rec)]), {})
    assert doc["states"][0]["openings"] == [{"name": "door", "freeboard_m": None}]
    assert doc["summary"]["openings"] == [{"name": "door", "immersion_heel_positive_deg": None,
                                           "immersion_heel_negative_deg": None}]  # fmt: skip


# --------------------------------------------------------------------------- failed bags


@pytest.fixture(scope="module")
def barge_failed():
    intact = barge_problem()
    failed = intact.with_failed(["port"])
    heels = [-20.0, -10.0, 0.0, 10.0, 20.0]
    curve = solve_curve(failed, heels, "drainage", {})
    intact_curve = solve_curve(intact, [0.0], "drainage", {})
    return intact, failed, build_document(failed, "drainage", curve, {}), intact_curve


def test_failed_bag_records(barge_failed):
    intact, failed, doc, intact_curve = barge_failed
    design_port = intact_curve.states[0].record["bags"][0]["design_volume_m3"]
    assert doc["settings"]["failed_bags"] == ["port"]
    for s in doc["states"]:
        assert s["converged"]
        # file order: port (failed) first, though the solver lists starboard only
        assert [b["name"] for b in s["bags"]] == ["port", "starboard"]
        port, stbd = s["bags"]
        assert port == {
            "name": "port", "failed": True, "design_volume_m3": design_port,
            "design_pressure_Pa": 20000.0, "volume_m3": 0.0, "pressure_gauge_Pa": None,
            "submerged_volume_m3": 0.0, "contact_force_N": 0.0,
            "strap_tension_N": [0.0, 0.0, 0.0, 0.0],
        }  # fmt: skip
        assert stbd["failed"] is False and stbd["volume_m3"] == stbd["design_volume_m3"]
    # the bag's mass stays aboard: the weight is the intact problem's
    assert doc["total_mass_kg"] == pytest.approx(intact.total_mass, rel=1e-15)
    # losing the port bag's buoyancy lists the barge to port (positive heel)
    assert doc["summary"]["equilibrium_heel_deg"] > 0.0
    rows = list(csv.DictReader(io.StringIO(curve_csv(doc["states"]))))
    assert rows[0]["port_failed"] == "true" and rows[0]["starboard_failed"] == "false"


def test_failed_bags_setting_stamped_by_the_caller_wins(barge_failed):
    intact, failed, _, _ = barge_failed
    curve = solve_curve(intact, [0.0], "drainage", {})
    doc = build_document(intact, "drainage", curve, {})
    assert doc["settings"]["failed_bags"] == []
    assert all(b["failed"] is False for b in doc["states"][0]["bags"])
    curve = solve_curve(failed, [0.0], "drainage", {})
    doc = build_document(failed, "drainage", curve, {"failed_bags": ["port"]})
    assert doc["settings"]["failed_bags"] == ["port"]


# --------------------------------------------------------------------------- reserve buoyancy

BOX = """\
name = "box with two side bags"

[environment]
water_density = 1000.0

[body]
mass = 300.0
center_of_gravity = [0.0, 0.0, 0.1]

[body.hull]
kind = "box"
center = [0.0, 0.0, 0.0]
size = [2.0, 1.0, 0.5]
mesh_size = 0.25
"""
BOX_BAG = """
[[bag]]
name = "{name}"
kind = "cylinder"
center = [0.0, {y}, 0.0]
axis = [1.0, 0.0, 0.0]
radius = 0.2
length = 1.6
pressure = 20000.0
mass = {mass}
rigid = true
mesh_size = 0.1
"""


def test_reserve_buoyancy_by_hand_on_the_box(tmp_path):
    path = tmp_path / "box.toml"
    path.write_text(BOX + BOX_BAG.format(name="port", y=-0.7, mass=1.0)
                    + BOX_BAG.format(name="stbd", y=0.7, mass=2.0))  # fmt: skip
    box = load_problem(path)
    doc = build_document(box, "drainage", solve_curve(box, [0.0], "drainage", {}), {})
    v = [b["design_volume_m3"] for b in doc["states"][0]["bags"]]
    # each bag a meshed cylinder of pi r^2 L = 0.2011 m^3 with its nodes on the surface:
    # the chords cut off a few % (12 chords a turn would leave 12 sin(30 deg) / (2 pi)
    # = 0.955 of the section; mesh_size 0.1 on r = 0.2 gives more than 12)
    for vi in v:
        assert 0.95 * math.pi * 0.04 * 1.6 < vi < math.pi * 0.04 * 1.6
    mass = 300.0 + 1.0 + 2.0
    assert doc["summary"]["reserve_buoyancy"] == pytest.approx(1000.0 * (v[0] + v[1]) / mass - 1,
                                                               rel=1e-14)  # fmt: skip
    ref = doc["summary"]["reserve_buoyancy_reference"]
    assert ref["single_float"] == 0.5 and ref["multiple_floats"] == 0.6
    assert "29.751" in ref["note"]
    # port failed: only starboard's volume counts, the mass is the same
    failed = box.with_failed(["port"])
    doc = build_document(failed, "drainage", solve_curve(failed, [0.0], "drainage", {}), {})
    assert doc["summary"]["reserve_buoyancy"] == pytest.approx(1000.0 * v[1] / mass - 1,
                                                               rel=1e-14)  # fmt: skip


# --------------------------------------------------------------------------- problem path


def test_problem_path_names_no_machine(tmp_path, monkeypatch):
    import eqsolve

    bundled = Path(eqsolve.__file__).parent / "problems" / "ac313_1to5.toml"
    assert problem_file_text(bundled) == "<bundled>/ac313_1to5.toml"
    assert problem_file_text(bundled, cwd=bundled.parent.parent) == "<bundled>/ac313_1to5.toml"
    inside = tmp_path / "work" / "problems" / "a.toml"
    inside.parent.mkdir(parents=True)
    inside.write_text("")
    assert problem_file_text(inside, cwd=tmp_path / "work") == "problems/a.toml"
    monkeypatch.chdir(tmp_path / "work")
    assert problem_file_text(inside) == "problems/a.toml"
    outside = tmp_path / "elsewhere.toml"
    assert problem_file_text(outside, given="../elsewhere.toml") == "../elsewhere.toml"
    assert problem_file_text(outside) == str(outside)
    assert problem_file_text(None) is None


def test_document_stores_the_relative_path(barge_failed, monkeypatch):
    _, failed, _, _ = barge_failed
    monkeypatch.chdir(BARGE.parent.parent)
    doc = build_document(failed, "drainage", solve_curve(failed, [0.0], "drainage", {}), {})
    assert doc["problem"]["file"] == "data/barge_two_spheres.toml"
    assert doc["problem"]["sha256"] == failed.sha256


# --------------------------------------------------------------------------- table lines


def test_table_lines():
    s = run(ASYM_HEELS, ASYM_GZ)
    s["reserve_buoyancy"] = 0.25
    s["reserve_buoyancy_reference"] = {"single_float": 0.5, "multiple_floats": 0.6}
    s["openings"] = [{"name": "door", "immersion_heel_positive_deg": 12.5,
                      "immersion_heel_negative_deg": None}]  # fmt: skip
    lines = format_load_case_summary(s)
    text = "\n".join(lines)
    neg_max = f"{s['sides']['negative']['max_gz_m']:.5f} m"
    assert "5.000 deg" in text and "-36.67 deg" in text and neg_max in text
    assert "25.0 %" in text and "50 % single float" in text
    door = next(ln for ln in lines if ln.strip().startswith("door"))
    assert "12.50 deg" in door and "not reached" in door
    lines = format_load_case_summary(run([0.0, 10.0], [0.01, 0.1]))
    assert any("equilibrium heel" in ln and "n/a" in ln for ln in lines)
