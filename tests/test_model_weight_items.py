"""Weight items ([[body.item]], docs/file-format.md): the body as the sum of a weight list.

The physics: items that sum to a single mass and CG are that body (the same curve to
1e-9 of max |M|, drainage and nlp, on the two-sphere barge of tests/data); the sum's
inertia is the parallel-axis theorem, checked against a hand computation; `--item`,
solve(items=...) and the study axis item.NAME change the mass the curve is solved for.
Each bad input is one `eqsolve: error:` line naming the file (or option) and field.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from eqsolve import api
from eqsolve.cli import main as eqsolve_main
from eqsolve.errors import InputError
from eqsolve.model.loader import load_problem
from eqsolve.model.problem import WeightItem, sum_items
from eqsolve.studies.grid import _task, solve_case
from eqsolve.studies.study_file import apply_parameters, load_study
from generic import BARGE

SINGLE = """[body]
mass = 560.0
center_of_gravity = [2.0, 0.0, 0.05]
"""
# 400 kg at (2.2, 0.01, 0) and 160 kg at (1.5, -0.025, 0.175): 560 kg at (2, 0, 0.05).
ITEMS = """[[body.item]]
name = "airframe"
mass = 400.0
center_of_gravity = [2.2, 0.01, 0.0]

[[body.item]]
name = "fuel"
mass = 160.0
center_of_gravity = [1.5, -0.025, 0.175]
"""


def barge_text(body=ITEMS) -> str:
    text = BARGE.read_text()
    assert SINGLE in text
    return text.replace(SINGLE, body)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("items")
    (d / "items.toml").write_text(barge_text())
    return d


@pytest.fixture(scope="module")
def single():
    return load_problem(BARGE)


@pytest.fixture(scope="module")
def items(files):
    return load_problem(files / "items.toml")


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("eqsolve: error: "), err
    assert "Traceback" not in err
    return lines[0]


# --------------------------------------------------------------------------- the sum


def test_items_sum_to_the_single_body(items, single):
    assert items.body.mass == pytest.approx(single.body.mass, rel=1e-15)
    assert np.allclose(items.body.center_of_gravity, single.body.center_of_gravity,
                       rtol=0, atol=1e-15)  # fmt: skip
    assert items.total_mass == pytest.approx(single.total_mass, rel=1e-15)
    assert [it.name for it in items.body.items] == ["airframe", "fuel"]
    assert items.body.inertia is None  # point masses only: as a body without inertia


def test_parallel_axis_theorem_by_hand():
    # m1 = 2 kg at (1, 0, 0) with I1 = diag(1, 2, 3) about its own CG; m2 = 2 kg point
    # mass at (-1, 0, 0). CG (0, 0, 0); each item is 1 m off it along x, so each adds
    # m (d^2 E - d d^T) = 2 diag(0, 1, 1): diag(1, 2, 3) + 2 * 2 diag(0, 1, 1).
    a = WeightItem("a", 2.0, (1.0, 0.0, 0.0), ((1.0, 0, 0), (0, 2.0, 0), (0, 0, 3.0)))
    b = WeightItem("b", 2.0, (-1.0, 0.0, 0.0))
    mass, cg, inertia = sum_items([a, b])
    assert mass == 4.0 and cg == (0.0, 0.0, 0.0)
    assert np.allclose(inertia, np.diag([1.0, 6.0, 7.0]), rtol=0, atol=1e-14)

    # Off-diagonal terms: 3 kg at (0, 1, 1) with I = E, 1 kg at (0, -3, -3). CG (0, 0, 0).
    # 3 [[2,0,0],[0,1,-1],[0,-1,1]] + 1 [[18,0,0],[0,9,-9],[0,-9,9]] + E.
    c = WeightItem("c", 3.0, (0.0, 1.0, 1.0), ((1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0)))
    d = WeightItem("d", 1.0, (0.0, -3.0, -3.0))
    mass, cg, inertia = sum_items([c, d])
    assert mass == 4.0 and np.allclose(cg, 0.0, atol=1e-15)
    want = np.array([[25.0, 0, 0], [0, 13.0, -12.0], [0, -12.0, 13.0]])
    assert np.allclose(inertia, want, rtol=0, atol=1e-13)


def test_file_inertia_is_summed_about_the_combined_cg(tmp_path):
    body = ITEMS.replace('name = "fuel"', 'name = "fuel"\ninertia = [[4.0, 0, 0], '
                         '[0, 5.0, 0], [0, 0, 6.0]]')  # fmt: skip
    p = tmp_path / "inertia.toml"
    p.write_text(barge_text(body))
    b = load_problem(p).body
    # fuel: d = (-0.5, -0.025, 0.125); airframe: d = (0.2, 0.01, -0.05)
    want = np.diag([4.0, 5.0, 6.0])
    for m, d in ((160.0, [-0.5, -0.025, 0.125]), (400.0, [0.2, 0.01, -0.05])):
        d = np.array(d)
        want = want + m * (d @ d * np.eye(3) - np.outer(d, d))
    assert np.allclose(b.inertia, want, rtol=1e-12, atol=1e-12)


# --------------------------------------------------------------------------- same curve


def _close_curves(a, b, tol=1e-9):
    ma = [s["righting_moment_Nm"] for s in a.states]
    mb = [s["righting_moment_Nm"] for s in b.states]
    scale = max(abs(m) for m in ma)
    assert scale > 1.0
    assert all(s["converged"] for s in a.states + b.states)
    assert np.max(np.abs(np.subtract(ma, mb))) <= tol * scale, (ma, mb)
    for key in ("trim_deg", "cg_height_m", "gz_m"):
        va = np.array([s[key] for s in a.states])
        vb = np.array([s[key] for s in b.states])
        assert np.max(np.abs(va - vb)) <= tol * max(1.0, float(np.max(np.abs(va)))), key


def test_same_curve_drainage(items, single):
    heels = "0:10:60"
    _close_curves(api.solve(single, heels, "drainage"), api.solve(items, heels, "drainage"))


def test_same_curve_nlp(items, single):
    heels = [20.0]
    a = api.solve(single, heels, "nlp")
    b = api.solve(items, heels, "nlp")
    _close_curves(a, b)
    assert all(not s.get("failed") for s in b.states[0]["bags"])  # the flexible model ran
    assert b.document["settings"]["bag_model"] == "flexible"


# --------------------------------------------------------------------------- a run's items


def test_api_items_change_the_mass_and_are_in_the_document(items):
    full = api.solve(items, "0,10", "drainage")
    dry = api.solve(items, "0,10", "drainage", items={"fuel": 0.0})
    bags = items.total_mass - items.body.mass
    assert full.document["total_mass_kg"] == pytest.approx(560.0 + bags, rel=1e-14)
    assert dry.document["total_mass_kg"] == pytest.approx(400.0 + bags, rel=1e-14)
    assert dry.problem.body.center_of_gravity == pytest.approx((2.2, 0.01, 0.0), abs=1e-15)
    assert dry.document["items"] == [
        {"name": "airframe", "mass_kg": 400.0, "center_of_gravity_m": [2.2, 0.01, 0.0]},
        {"name": "fuel", "mass_kg": 0.0, "center_of_gravity_m": [1.5, -0.025, 0.175]},
    ]
    assert dry.document["settings"]["item_masses_kg"] == {"fuel": 0.0}
    # lighter: the keel (body z = -0.3 m) rides higher, world z = h + (-0.3 - G_z)
    def keel(curve):
        return curve.states[0]["cg_height_m"] - 0.3 - curve.problem.body.center_of_gravity[2]

    assert keel(dry) > keel(full) + 0.02
    # and the lower CG (the fuel sat high) steepens GZ at 10 deg
    def gz_at_10(curve):
        return next(s["gz_m"] for s in curve.states if s["heel_deg"] == 10.0)

    assert gz_at_10(dry) > gz_at_10(full)
    # the same curve for the same loading, whichever way it is given
    assert "items" not in api.solve(load_problem(BARGE), "0", "drainage").document


def test_command_line_item_option(files, capsys):
    out = files / "out"
    rc = eqsolve_main([str(files / "items.toml"), "--method", "drainage", "--heel", "0,10",
                       "--item", "fuel=40,airframe=380", "--out", str(out), "--quiet"])
    text = capsys.readouterr().out
    assert rc == 0
    doc = json.loads((out / "curve.json").read_text())
    assert [it["mass_kg"] for it in doc["items"]] == [380.0, 40.0]
    bags = doc["total_mass_kg"] - 420.0
    assert bags == pytest.approx(1.0, abs=1e-12)  # two 0.5 kg bags, weightless straps
    assert "weight items: airframe 380 kg at (2.2, 0.01, 0) m; fuel 40 kg" in text
    assert list(doc).index("items") == list(doc).index("total_mass_kg") + 1


@pytest.mark.parametrize("option, words", [
    ("fool=0", "no weight item named 'fool' (items: airframe, fuel)"),
    ("fuel=abc", "fuel: must be NAME=KG"),
    ("fuel=-1", "fuel: must be NAME=KG[,NAME=KG...], masses in kg >= 0, got '-1'"),
    ("fuel=nan", "fuel: must be NAME=KG"),
    ("fuel", "must be NAME=KG"),
    ("fuel=1,fuel=2", "item 'fuel' given twice"),
    ("fuel=0,airframe=0", "the weight items' masses would sum to 0 kg"),
])  # fmt: skip
def test_bad_item_option_is_one_line_exit_2(files, capsys, option, words):
    rc = eqsolve_main([str(files / "items.toml"), "--method", "drainage", "--heel", "0",
                       "--item", option, "--quiet"])  # fmt: skip
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    line = one_error_line(err)
    assert line.startswith("eqsolve: error: command line: --item: "), line
    assert words in line, line


def test_item_option_on_a_single_mass_body(capsys):
    rc = eqsolve_main([str(BARGE), "--method", "drainage", "--heel", "0", "--item", "fuel=0"])
    line = one_error_line(capsys.readouterr().err)
    assert rc == 2 and "no weight item named 'fuel' (items: none" in line


def test_api_bad_items_name_the_argument(items):
    with pytest.raises(InputError) as e:
        api.solve(items, "0", "drainage", items={"crew": 80.0})
    assert (e.value.file, e.value.field) == ("argument", "items")
    assert "airframe, fuel" in e.value.message
    with pytest.raises(InputError) as e:
        api.solve(items, "0", "drainage", items={"fuel": -5.0})
    assert "finite number in [0" in e.value.message
    with pytest.raises(InputError):
        api.solve(items, "0", "drainage", items=[("fuel", 0.0)])


# --------------------------------------------------------------------------- bad files


@pytest.mark.parametrize("body, field, words", [
    (ITEMS + "[body]\nmass = 560.0\n", None, None),  # TOML: [body] defined twice
    ("[body]\nmass = 560.0\n" + ITEMS, "body.mass", "either mass and center_of_gravity"),
    ("[body]\ncenter_of_gravity = [0, 0, 0]\n" + ITEMS, "body.center_of_gravity",
     "not both"),
    (ITEMS.replace("mass = 160.0", "mass = -1.0"), "body.item[1].mass", "must be >= 0"),
    (ITEMS.replace("mass = 160.0\n", ""), "body.item[1].mass", "required key is missing"),
    (ITEMS.replace('"fuel"', '"airframe"'), "body.item[1].name", "duplicate item name"),
    (ITEMS.replace("center_of_gravity = [1.5, -0.025, 0.175]", "cg = [1, 2, 3]"),
     "body.item[1].cg", "unknown key"),
    (ITEMS.replace("mass = 400.0", "mass = 0.0").replace("mass = 160.0", "mass = 0.0"),
     "body.item", "sum to 0 kg"),
    (ITEMS.replace('name = "fuel"', 'name = "fuel"\ninertia = [[1, 0, 0], [0, 1, 0]]'),
     "body.item[1].inertia", "3x3"),
    (ITEMS.replace('name = "fuel"', 'name = "fuel"\ninertia = [[1, 0, 0], [0, 1, 0], '
                   '[0, 0, 5]]'), "body.item[1].inertia", "not the inertia of any real body"),
])  # fmt: skip
def test_bad_items_are_one_line_exit_2(tmp_path, capsys, body, field, words):
    p = tmp_path / "bad.toml"
    p.write_text(barge_text(body))
    rc = eqsolve_main(["check", str(p)])
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    line = one_error_line(err)
    if field is not None:
        assert line.startswith(f"eqsolve: error: {p}: {field}: "), line
        assert words in line, line


# --------------------------------------------------------------------------- study axis


def test_study_axis_item(files):
    study_file = files / "study.toml"
    study_file.write_text('problem = "items.toml"\nmethod = "drainage"\nheel = "0,10"\n'
                          "[axes]\nitem.fuel = [0.0, 160.0]\n")  # fmt: skip
    study = load_study(study_file)
    assert study.axes == ("item.fuel",)
    assert [c.case_id for c in study.cases] == ["item.fuel=0", "item.fuel=160"]
    problem, settings = apply_parameters(study.problem, study.cases[0].parameters)
    assert problem.body.mass == 400.0 and settings["item_masses_kg"] == {"fuel": 0.0}
    res = solve_case(_task(study, study.cases[0]))
    assert res["ok"], res
    doc = json.loads(res["files"]["curve.json"])
    assert doc["items"][1] == {"name": "fuel", "mass_kg": 0.0,
                               "center_of_gravity_m": [1.5, -0.025, 0.175]}
    assert doc["total_mass_kg"] == pytest.approx(401.0, abs=1e-12)
    # body_mass sets the body itself: the weight list no longer describes it
    p2, _ = apply_parameters(study.problem, {"body_mass": 500.0})
    assert p2.body.items == () and p2.body.mass == 500.0


def test_study_axis_unknown_item(files):
    study_file = files / "bad_study.toml"
    study_file.write_text('problem = "items.toml"\nmethod = "drainage"\n'
                          "[axes]\nitem.crew = [0.0, 80.0]\n")  # fmt: skip
    with pytest.raises(InputError) as e:
        load_study(study_file)
    assert e.value.field == "axes.item.crew"
    assert "its items: airframe, fuel" in e.value.message


def test_api_round_trip_keeps_the_items(items):
    back = api.validate_problem(items)
    assert back.body == items.body


def test_items_after_failed_bags_keep_the_failed_masses(items):
    """with_items on a problem with a failed bag: the bag's mass stays on the body, so
    the order of the two load cases does not matter."""
    a = items.with_items({"fuel": 20.0}).with_failed(["port"])
    b = items.with_failed(["port"]).with_items({"fuel": 20.0})
    assert b.body.mass == pytest.approx(a.body.mass, rel=1e-15)
    assert np.allclose(b.body.center_of_gravity, a.body.center_of_gravity, atol=1e-15)
    assert a.total_mass == pytest.approx(420.0 + 1.0, rel=1e-15)


def test_check_line_counts_the_items(files, capsys):
    assert eqsolve_main(["check", str(files / "items.toml")]) == 0
    assert "2 weight items, total mass 561 kg" in capsys.readouterr().out


def test_report_inputs_page_lists_the_items(items):
    from eqsolve.report.pdf import report_pages

    curve = api.solve(items, "0,10", "drainage", items={"fuel": 10.0})
    text = report_pages(curve.document, problem=curve.problem)[0].splitlines()
    assert "weight items" in text
    assert "2, summed into the rigid body (set for this run: fuel)" in text
    assert "10.000 kg at x 1.5000, y -0.0250, z 0.1750 m" in text
    assert "400.000 kg at x 2.2000, y 0.0100, z 0.0000 m" in text


def test_a_weight_list_built_in_python(items):
    """Body.from_items is the file's sum; solve() reads it back with its items."""
    import dataclasses

    body = type(items.body).from_items(items.body.items, items.body.hull)
    assert body == items.body
    problem = dataclasses.replace(items, body=body, file=None, sha256=None)
    doc = api.solve(problem, "0", "drainage", items={"fuel": 0.0}).document
    assert [it["mass_kg"] for it in doc["items"]] == [400.0, 0.0]
