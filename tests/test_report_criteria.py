"""Criteria as data (eqsolve.report.criteria, docs/criteria.md).

Every kind is checked against a value worked out by hand in the test (trapezoids, linear
interpolation, the three-point difference) from a solved curve: the barge of
tests/data/barge_two_spheres.toml with rigid bags (drainage), heels -90:5:90. The IMO set
must give the verdicts of the summary's ship_criteria on every stored curve.
"""

from __future__ import annotations

import copy
import dataclasses
import glob
import json
import math
from pathlib import Path

import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.methods.registry import solve_curve
from eqsolve.model.problem import Opening
from eqsolve.physics.pose import body_to_world
from eqsolve.report.criteria import (
    bundled_sets,
    evaluate,
    evaluate_detailed,
    load_criteria,
    parse_criteria,
)
from eqsolve.report.criteria.registry import KINDS
from eqsolve.report.document import build_document
from generic import REPO, barge_problem

STEP = math.radians(5.0)  # the heel step of the barge curve, rad
DOOR = (2.0, -0.5, 0.1)  # body frame: on the port side, 0.2 m below the deck


def _barge_doc(heels, openings=()):
    problem = barge_problem()
    problem = dataclasses.replace(problem, openings=tuple(openings))
    curve = solve_curve(problem, heels, "drainage", {})
    return problem, build_document(problem, "drainage", curve, {})


@pytest.fixture(scope="module")
def door_curve():
    problem, doc = _barge_doc([float(h) for h in range(-90, 91, 5)], [Opening("door", DOOR)])
    gz = {s["heel_deg"]: s["gz_m"] for s in doc["states"]}
    return problem, doc, gz


EVERY_KIND = """
name = "every kind"

[[criterion]]
name = "area_0_30"
kind = "area"
from = 0
to = 30.0
comparison = ">="
limit = 0.04

[[criterion]]
name = "area_12.5_37.5"
kind = "area"
from = 12.5
to = 37.5
comparison = ">="
limit = 1.0

[[criterion]]
name = "area_0_min_40_vanishing"
kind = "area"
from = 0.0
to = [40.0, "vanishing"]
comparison = ">="
limit = 0.05

[[criterion]]
name = "area_0_vanishing"
kind = "area"
from = 0.0
to = "vanishing"
comparison = ">="
limit = 0.1

[[criterion]]
name = "area_0_door"
kind = "area"
from = 0.0
to = [40.0, "opening:door"]
comparison = ">="
limit = 0.01

[[criterion]]
name = "gz_beyond_32.5"
kind = "gz_at_or_beyond"
angle = 32.5
comparison = ">="
limit = 0.15

[[criterion]]
name = "angle_of_max_gz"
kind = "angle_of_max_gz"
comparison = "<="
limit = 25.0

[[criterion]]
name = "gm0"
kind = "gm0"
comparison = ">="
limit = 0.15

[[criterion]]
name = "range_positive"
kind = "range_of_positive_stability"
comparison = ">="
limit = 60.0

[[criterion]]
name = "range_negative"
kind = "range_of_positive_stability"
side = "negative"
comparison = ">="
limit = 80.0

[[criterion]]
name = "equilibrium_heel"
kind = "equilibrium_heel"
comparison = "<="
limit = 0.5

[[criterion]]
name = "door_freeboard"
kind = "opening_freeboard"
opening = "door"
comparison = ">="
limit = 0.30

[[criterion]]
name = "reserve_buoyancy"
kind = "reserve_buoyancy"
comparison = ">="
limit = 0.6
"""


def _trapezoid(xs_deg, ys):
    """Hand trapezoid rule, x in deg, the integral in m rad."""
    return sum(
        0.5 * (ys[k] + ys[k + 1]) * math.radians(xs_deg[k + 1] - xs_deg[k])
        for k in range(len(xs_deg) - 1)
    )


def _crossing(x0, y0, x1, y1):
    """Where the line through (x0, y0), (x1, y1) crosses y = 0."""
    return x0 + (0.0 - y0) * (x1 - x0) / (y1 - y0)


def test_every_kind_against_hand_computation(door_curve):
    problem, doc, gz = door_curve
    crit = parse_criteria(EVERY_KIND, "every_kind.toml")
    res = {r.criterion.name: r for r in evaluate_detailed(crit, doc)}
    out = evaluate(crit, doc)
    assert out["set"] == "every_kind.toml"
    assert [set(r) for r in out["results"]] == [{"name", "value", "limit", "unit", "pass",
                                                 "reference_deg"}] * 13
    # each result's unit is its kind's (the registry row): the limit is in it
    kinds = {c.name: c.kind for c in crit.criteria}
    assert {r["name"]: r["unit"] for r in out["results"]} == {
        n: KINDS[k].unit for n, k in kinds.items()}
    assert {r["name"]: r["unit"] for r in out["results"]}["area_0_30"] == "m rad"
    # angles in deg from 0 (the old form of a file: plain angles) say so
    assert {r["name"]: r["reference_deg"] for r in out["results"]}["area_0_30"] == 0.0

    # area 0-30 on the 5 deg grid: six trapezoids
    a030 = sum(0.5 * (gz[h] + gz[h + 5.0]) * STEP for h in (0.0, 5.0, 10.0, 15.0, 20.0, 25.0))
    assert res["area_0_30"].value == pytest.approx(a030, rel=1e-12)
    assert res["area_0_30"].passed is (a030 >= 0.04)

    # ends between samples: GZ interpolated linearly at 12.5 and 37.5
    g125, g375 = 0.5 * (gz[10.0] + gz[15.0]), 0.5 * (gz[35.0] + gz[40.0])
    xs = [12.5, 15.0, 20.0, 25.0, 30.0, 35.0, 37.5]
    ys = [g125, gz[15.0], gz[20.0], gz[25.0], gz[30.0], gz[35.0], g375]
    assert res["area_12.5_37.5"].value == pytest.approx(_trapezoid(xs, ys), rel=1e-12)
    assert res["area_12.5_37.5"].passed is False

    # the vanishing angle: GZ goes + to - between 75 and 80 deg
    assert gz[75.0] > 0.0 > gz[80.0]
    vanishing = _crossing(75.0, gz[75.0], 80.0, gz[80.0])
    xs = [float(h) for h in range(0, 41, 5)]
    a040 = _trapezoid(xs, [gz[h] for h in xs])
    assert res["area_0_min_40_vanishing"].details["to_deg"] == 40.0
    assert res["area_0_min_40_vanishing"].value == pytest.approx(a040, rel=1e-12)
    xs = [float(h) for h in range(0, 76, 5)]
    a0v = _trapezoid(xs, [gz[h] for h in xs]) + 0.5 * gz[75.0] * math.radians(vanishing - 75.0)
    assert res["area_0_vanishing"].details["to_deg"] == pytest.approx(vanishing, abs=1e-12)
    assert res["area_0_vanishing"].value == pytest.approx(a0v, rel=1e-12)
    assert res["area_0_vanishing"].passed is (a0v >= 0.1)

    # the door's freeboard: the world z of its point under each state's pose
    G = problem.body.center_of_gravity
    fb = {}
    for s in doc["states"]:
        heel, trim = math.radians(s["heel_deg"]), math.radians(s["trim_deg"])
        point = body_to_world(np.array([DOOR]), heel, trim, s["cg_height_m"], G)[0]
        fb[s["heel_deg"]] = float(point[2])
        assert s["openings"] == [{"name": "door", "freeboard_m": pytest.approx(
            fb[s["heel_deg"]], abs=1e-12)}]
    # it immerses where the freeboard crosses 0 on the positive side
    k = next(h for h in sorted(fb) if h >= 0.0 and fb[h] > 0.0 >= fb[h + 5.0])
    door = _crossing(k, fb[k], k + 5.0, fb[k + 5.0])
    assert 0.0 < door < 40.0  # so the door, not 40 deg, ends the area
    xs = [float(h) for h in range(0, int(k) + 1, 5)] + [door]
    ys = [gz[h] for h in xs[:-1]] + [float(np.interp(door, [k, k + 5.0], [gz[k], gz[k + 5.0]]))]
    assert res["area_0_door"].details["to_deg"] == pytest.approx(door, abs=1e-12)
    assert res["area_0_door"].value == pytest.approx(_trapezoid(xs, ys), rel=1e-12)

    # the largest GZ beyond 32.5 deg and the heel of the largest GZ: the refined
    # maximum (report.maximum), at least the sampled one and within a step of it
    beyond = max(gz[h] for h in gz if h >= 32.5)
    sampled_at = max((h for h in gz if h >= 32.5), key=lambda h: gz[h])
    got = res["gz_beyond_32.5"]
    assert beyond <= got.value <= beyond + 0.01 and got.details["heel_deg"] >= 32.5
    assert abs(got.details["heel_deg"] - sampled_at) < 5.0
    assert got.passed is (got.value >= 0.15)

    angle = max((h for h in gz if h >= 0.0), key=lambda h: gz[h])
    assert abs(res["angle_of_max_gz"].value - angle) < 5.0
    assert res["angle_of_max_gz"].passed is (res["angle_of_max_gz"].value <= 25.0)

    # GM0: the central difference through -5 and 5 deg (even spacing)
    gm0 = (gz[5.0] - gz[-5.0]) / (2.0 * STEP)
    assert res["gm0"].value == pytest.approx(gm0, rel=1e-9)
    assert res["gm0"].passed is True

    # equilibrium: GZ(0) is round-off (below 1e-9 of the largest |GZ|, a numerical zero)
    # between GZ < 0 at -5 deg and GZ > 0 at 5 deg: the upright
    assert abs(gz[0.0]) <= 1e-9 * max(abs(v) for v in gz.values())
    assert gz[-5.0] < 0.0 < gz[5.0]
    eq = 0.0
    assert res["equilibrium_heel"].value == eq
    assert res["equilibrium_heel"].passed is True
    assert res["range_positive"].value == pytest.approx(vanishing - eq, abs=1e-12)
    # negative side: the restoring lever -GZ vanishes between -75 and -80 deg
    neg = _crossing(75.0, -gz[-75.0], 80.0, -gz[-80.0])
    assert res["range_negative"].value == pytest.approx(neg + eq, abs=1e-12)
    assert res["range_negative"].passed is False  # ~79.8 deg < 80

    door_eq = fb[0.0] + (fb[5.0] - fb[0.0]) * (eq - 0.0) / 5.0
    assert res["door_freeboard"].value == pytest.approx(door_eq, abs=1e-15)
    assert res["door_freeboard"].passed is (door_eq >= 0.30)

    # reserve buoyancy: rho V_bags / m - 1, V_bags the two meshed spheres (r = 0.2 m):
    # a polyhedron inscribed in the sphere, a little less than 4/3 pi r^3
    v = [b["design_volume_m3"] for b in doc["states"][0]["bags"]]
    assert 0.9 < sum(v) / (2 * 4.0 / 3.0 * math.pi * 0.2**3) < 1.0
    reserve = 1025.0 * sum(v) / problem.total_mass - 1.0
    assert res["reserve_buoyancy"].value == pytest.approx(reserve, rel=1e-12)
    assert res["reserve_buoyancy"].passed is False


def _summary_now(doc):
    from eqsolve.report import stability

    states = doc["states"]
    return stability.summary([s["heel_deg"] for s in states], [s["gz_m"] for s in states],
                             [s["converged"] for s in states],
                             heel_free=[s.get("heel_free", False) for s in states])


def _stored_curves():
    return sorted(glob.glob(str(REPO / "results" / "**" / "curve.json"), recursive=True))


@pytest.mark.parametrize("heels", ["-90:5:90", "0:5:25", "0:5:40", "20:5:60"])
def test_imo_set_gives_the_ship_criteria_verdicts(heels):
    """The bundled default transcribes ship_criteria: same verdicts, None included."""
    a, s, b = (float(x) for x in heels.split(":"))
    _, doc = _barge_doc(list(np.arange(a, b + 0.5 * s, s)))
    imo = load_criteria("imo-2008-is-2.2")
    results = evaluate(imo, doc)["results"]
    ship = doc["summary"]["ship_criteria"]
    assert {r["name"]: r["pass"] for r in results} == {k: v for k, v in ship.items()
                                                      if k != "note"}  # fmt: skip


def test_imo_set_on_stored_curves():
    files = _stored_curves()
    assert files, "the repository's results/ hold stored curves"
    imo = load_criteria("imo-2008-is-2.2")
    for f in files:
        doc = json.loads(Path(f).read_text())
        # the summary as this version makes it from the stored states
        doc["summary"].update(_summary_now(doc))
        verdicts = {r["name"]: r["pass"] for r in evaluate(imo, doc)["results"]}
        ship = {k: v for k, v in doc["summary"]["ship_criteria"].items() if k != "note"}
        assert verdicts == ship, f
    # and the values are the summary's own numbers
    doc = json.loads(Path(files[-1]).read_text())
    doc["summary"].update(_summary_now(doc))
    values = {r["name"]: r["value"] for r in evaluate(imo, doc)["results"]}
    for key in ("area_0_30", "area_0_40", "area_30_40"):
        assert values[key] == pytest.approx(doc["summary"][f"{key}_m_rad"], rel=1e-12)
    # GM: the slope at the reference heel (the equilibrium, or the upright 0 when the
    # heels bracket none, as in this stored curve starting at 0 with GZ(0) > 0)
    from eqsolve.report import stability

    h = [s["heel_deg"] for s in doc["states"]]
    g = [s["gz_m"] for s in doc["states"]]
    ref, _ = stability.reference_heel(h, g, doc["summary"]["equilibrium_heel_deg"])
    assert values["gm0"] == stability.slope_at(h, g, ref)


def test_bundled_sets():
    assert set(bundled_sets()) >= {"imo-2008-is-2.2", "rotorcraft-example"}
    rot = load_criteria("rotorcraft-example")
    assert "example" in rot.title.lower()
    kinds = {c.kind: c for c in rot.criteria}
    assert kinds["reserve_buoyancy"].limit == 0.6  # CS 27/29.751(a)(2), multiple floats
    assert "range_of_positive_stability" in kinds
    assert load_criteria("imo-2008-is-2.2").set_id == "imo-2008-is-2.2"


def test_not_computable_gives_none():
    _, doc = _barge_doc([float(h) for h in range(0, 61, 5)])  # vanishing (~80 deg) not reached
    text = EVERY_KIND.replace('"opening:door"', "45.0")
    text = text[: text.index('name = "door_freeboard"') - len("[[criterion]]\n")]
    crit = parse_criteria(text + """
[[criterion]]
name = "range_70"
kind = "range_of_positive_stability"
comparison = ">="
limit = 70.0

[[criterion]]
name = "gz_beyond_65"
kind = "gz_at_or_beyond"
angle = 65.0
comparison = ">="
limit = 0.0
""", "t.toml")  # fmt: skip
    res = {r["name"]: r for r in evaluate(crit, doc)["results"]}
    assert res["area_0_vanishing"]["value"] is None and res["area_0_vanishing"]["pass"] is None
    # the vanishing angle lies beyond 60 deg, so min(40, vanishing) is 40
    assert res["area_0_min_40_vanishing"]["value"] == pytest.approx(
        doc["summary"]["area_0_40_m_rad"], rel=1e-12)
    # positive to 60 deg: a range >= 60 is shown, >= 70 is not known
    assert res["range_positive"]["value"] is None and res["range_positive"]["pass"] is True
    assert res["range_70"]["value"] is None and res["range_70"]["pass"] is None
    assert res["range_negative"]["pass"] is None  # no negative heels asked
    assert res["gz_beyond_65"]["value"] is None and res["gz_beyond_65"]["pass"] is None

    # no upward zero crossing of GZ within 10..60 deg: no equilibrium, no freeboard there
    problem, doc = _barge_doc([float(h) for h in range(10, 61, 5)], [Opening("door", DOOR)])
    res = {r["name"]: r for r in evaluate(parse_criteria(EVERY_KIND, "t.toml"), doc)["results"]}
    for name in ("equilibrium_heel", "door_freeboard", "gm0", "area_0_30", "range_positive"):
        assert res[name]["value"] is None and res[name]["pass"] is None, name
    # measured from 0 (a plain angle), the maximum is there
    assert res["angle_of_max_gz"]["value"] is not None


def test_angle_of_max_gz_at_the_end_of_the_heels():
    _, doc = _barge_doc([0.0, 5.0, 10.0, 15.0, 20.0])  # GZ still rising at 20 deg
    crit = parse_criteria("""
name = "max at end"
[[criterion]]
name = "at_least_25"
kind = "angle_of_max_gz"
comparison = ">="
limit = 25.0
[[criterion]]
name = "at_least_15"
kind = "angle_of_max_gz"
comparison = ">="
limit = 15.0
[[criterion]]
name = "at_most_10"
kind = "angle_of_max_gz"
comparison = "<="
limit = 10.0
""", "t.toml")  # fmt: skip
    res = {r["name"]: r["pass"] for r in evaluate(crit, doc)["results"]}
    # the true angle is >= 20: at least 15 holds, at most 10 fails, at least 25 unknown
    assert res == {"at_least_25": None, "at_least_15": True, "at_most_10": False}


def test_summary_values_take_precedence():
    """Values the summary carries (the results document's own) are the ones used."""
    _, doc = _barge_doc([float(h) for h in range(0, 61, 5)])
    doc = copy.deepcopy(doc)
    doc["summary"].update({
        "equilibrium_heel_deg": -1.25, "reserve_buoyancy": 0.7,
        "sides": {"positive": {"range_of_positive_stability_deg": 77.0}, "negative": None},
    })  # fmt: skip
    res = {r["name"]: r for r in evaluate(parse_criteria(EVERY_KIND.replace(
        '"opening:door"', "45.0").split('name = "door_freeboard"')[0].rsplit(
        "[[criterion]]", 1)[0] + """
[[criterion]]
name = "reserve_buoyancy"
kind = "reserve_buoyancy"
comparison = ">="
limit = 0.6
""", "t.toml"), doc)["results"]}  # fmt: skip
    assert res["equilibrium_heel"]["value"] == 1.25 and res["equilibrium_heel"]["pass"] is False
    assert res["reserve_buoyancy"]["value"] == 0.7 and res["reserve_buoyancy"]["pass"] is True
    assert res["range_positive"]["value"] == 77.0
    assert res["range_negative"]["value"] is None and res["range_negative"]["pass"] is None


GOOD = """
name = "ok"
[[criterion]]
name = "a"
kind = "area"
from = 0.0
to = 30.0
comparison = ">="
limit = 0.05
"""


@pytest.mark.parametrize(
    "edit, field, words",
    [
        (lambda t: t + 'colour = "red"\n', "criterion[0].colour", "unknown key"),
        (lambda t: "nmae = 'x'\n" + t.replace('name = "ok"', ""), "nmae", "unknown key"),
        (lambda t: t.replace('name = "ok"', ""), "name", "missing"),
        (lambda t: t + "angle = 30.0\n", "criterion[0].angle", "gz_at_or_beyond"),
        (lambda t: t.replace("limit = 0.05", ""), "criterion[0].limit", "missing"),
        (lambda t: t.replace("limit = 0.05", 'limit = "high"'), "criterion[0].limit", "number"),
        (lambda t: t.replace("limit = 0.05", "limit = true"), "criterion[0].limit", "number"),
        (lambda t: t.replace('">="', '">"'), "criterion[0].comparison", "<="),
        (lambda t: t.replace('comparison = ">="', ""), "criterion[0].comparison", "missing"),
        (lambda t: t.replace('"area"', '"areaa"'), "criterion[0].kind", "area"),
        (lambda t: t.replace('kind = "area"', ""), "criterion[0].kind", "missing"),
        (lambda t: t.replace("to = 30.0", 'to = "flooding"'), "criterion[0].to", "opening:NAME"),
        (lambda t: t.replace("to = 30.0", 'to = [40.0, "opening:"]'), "criterion[0].to[1]",
         "opening:NAME"),
        (lambda t: t.replace("to = 30.0", "to = []"), "criterion[0].to", "empty"),
        (lambda t: t.replace("to = 30.0", "to = 400.0"), "criterion[0].to", "[-180, 180]"),
        (lambda t: t.replace("from = 0.0\n", ""), "criterion[0].from", "missing"),
        (lambda t: t + t[t.index("[[criterion]]"):], "criterion[1].name", "duplicate"),
        (lambda t: t[: t.index("[[criterion]]")], "criterion", "at least one"),
        (lambda t: t + "[oops\n", "<toml>", "malformed"),
    ],
)
def test_bad_criteria_files_name_the_field(tmp_path, edit, field, words):
    path = tmp_path / "mine.toml"
    path.write_text(edit(GOOD))
    with pytest.raises(InputError) as info:
        load_criteria(path)
    assert info.value.file == str(path)
    assert info.value.field == field
    assert words in info.value.message


def test_side_and_opening_errors(tmp_path, door_curve):
    path = tmp_path / "s.toml"
    path.write_text(GOOD.replace('kind = "area"\nfrom = 0.0\nto = 30.0',
                                 'kind = "range_of_positive_stability"\nside = "port"'))
    with pytest.raises(InputError) as info:
        load_criteria(path)
    assert info.value.field == "criterion[0].side"
    # an opening the problem does not have: named at evaluation, with the file
    _, doc, _ = door_curve
    path.write_text(GOOD.replace("to = 30.0", 'to = [40.0, "opening:hatch"]'))
    crit = load_criteria(path)
    with pytest.raises(InputError) as info:
        evaluate(crit, doc)
    assert (info.value.file, info.value.field) == (str(path), "criterion[0].to[1]")
    assert "door" in info.value.message


def test_missing_file_and_unknown_set(tmp_path):
    with pytest.raises(InputError) as info:
        load_criteria(tmp_path / "nowhere.toml")
    assert info.value.field == "file"
    with pytest.raises(InputError) as info:
        load_criteria("imo-2008")
    assert info.value.field == "criteria" and "imo-2008-is-2.2" in info.value.message
