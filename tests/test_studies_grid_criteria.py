"""Criteria in every study (eqsolve.studies: the `criteria` axis, a study-wide
`criteria` key, the default set): read and checked before any solve, judged on each
case's curve as a single run judges it, per-criterion columns in summary.csv, and one
solve for the cases that differ only in their criteria.

Drainage on the two-sphere barge with four heels: the engine's cost, not the solver's.
"""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

import eqsolve
from eqsolve.errors import InputError
from eqsolve.report.criteria import DEFAULT_SET
from eqsolve.studies import grid
from eqsolve.studies.study_file import load_study
from generic import BARGE, one_error_line, run_eqsolve

HEELS = "-10:10:20"
OWN_SET = """\
name = "own set"
[[criterion]]
name = "area_0_20"
kind = "area"
from = 0.0
to = 20.0
comparison = ">="
limit = 0.01
"""


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                           dashboard_address=":0")  # fmt: skip
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def write_study(tmp_path, text) -> Path:
    shutil.copy(BARGE, tmp_path / BARGE.name)
    (tmp_path / "sets").mkdir(exist_ok=True)
    (tmp_path / "sets" / "own.toml").write_text(OWN_SET)
    p = tmp_path / "study.toml"
    p.write_text(f'problem = "{BARGE.name}"\nmethod = "drainage"\nheel = "{HEELS}"\n' + text)
    return p


def _logging_solve_case(task):
    """The engine's task, logged (one line per solve: the case and those sharing it)."""
    with open(Path(task["problem_file"]).parent / "solves.log", "a") as f:
        f.write(" ".join([task["case_id"], *[c["case_id"] for c in task["shared"]]]) + "\n")
    return _REAL_SOLVE_CASE(task)


_REAL_SOLVE_CASE = grid.solve_case


def rows(out):
    with open(out / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_the_criteria_axis_is_judged_per_case_from_one_solve(tmp_path, client, monkeypatch):
    """Two pressures x three sets (the default, a bundled one, a file beside the study):
    two solves, six cases; each case's criteria are those a single run with that set
    gives for that pressure, and summary.csv has their pass and value columns."""
    study = load_study(write_study(tmp_path, """
[axes]
pressure = [10000.0, 20000.0]
criteria = ["imo-2008-is-2.2", "rotorcraft-example", "sets/own.toml"]
"""))
    monkeypatch.setattr(grid, "solve_case", _logging_solve_case)
    out = tmp_path / "out"
    outcome = grid.run_study(study, out, scheduler=client)
    assert outcome.exit_code == 0 and len(outcome.results) == 6
    solves = (tmp_path / "solves.log").read_text().splitlines()
    assert len(solves) == 2 and sorted(len(s.split()) for s in solves) == [3, 3]
    table = {r["case_id"]: r for r in rows(out)}
    problem = eqsolve.load_problem(BARGE)
    for case in study.cases:
        doc = json.loads((out / "cases" / case.case_id / "curve.json").read_text())
        text = case.parameters["criteria"]
        crit = doc["summary"]["criteria"]
        assert crit["set"] == text and doc["settings"]["criteria"] == text
        single = eqsolve.solve(problem, heels=HEELS, method="drainage",
                               pressure=case.parameters["pressure"],
                               criteria=tmp_path / text if text.endswith(".toml") else text)
        assert [(r["name"], r["value"], r["pass"]) for r in crit["results"]] == [
            (r["name"], r["value"], r["pass"]) for r in single.summary.criteria["results"]]
        label = "own" if text.endswith(".toml") else text
        row = table[case.case_id]
        for r in crit["results"]:
            passed = row[f"criteria_{label}_{r['name']}_pass"]
            assert passed == ("" if r["pass"] is None else str(r["pass"]).lower())
            value = row[f"criteria_{label}_{r['name']}_value"]
            assert (value == "") if r["value"] is None else float(value) == r["value"]
    # the cases of one pressure share one curve
    a, b = (json.loads((out / "cases" / c.case_id / "curve.json").read_text())["states"]
            for c in study.cases if c.parameters["pressure"] == 10000.0
            and c.parameters["criteria"] in ("imo-2008-is-2.2", "sets/own.toml"))
    assert [s["righting_moment_Nm"] for s in a] == [s["righting_moment_Nm"] for s in b]
    # a rerun finds every case, criteria included, where it left it
    again = grid.run_study(study, out, scheduler=client)
    assert [r.status for r in again.results] == ["skipped"] * 6


def test_every_case_gets_the_default_set_or_the_studys(tmp_path, client):
    plain = load_study(write_study(tmp_path, "[axes]\ncg_z = [0.05]\n"))
    out = grid.run_study(plain, tmp_path / "a", scheduler=client)
    (r,) = out.results
    assert r.summary.criteria["set"] == DEFAULT_SET
    assert f"criteria_{DEFAULT_SET}_gm0_pass" in rows(tmp_path / "a")[0]
    wide = load_study(write_study(tmp_path, 'criteria = "rotorcraft-example"\n'
                                  "[axes]\ncg_z = [0.05]\n"))
    out = grid.run_study(wide, tmp_path / "b", scheduler=client)
    assert out.results[0].summary.criteria["set"] == "rotorcraft-example"


@pytest.mark.parametrize("text, field, words", [
    ('[axes]\ncriteria = ["imo-2008-is-2.2", "rotorcraft-exampel"]\n', "axes.criteria[1]",
     "did you mean 'rotorcraft-example'"),
    ('[[case]]\nname = "a"\ncriteria = "imo-2008"\n', "case[0].criteria", "not a bundled set"),
    ('criteria = "sets/none.toml"\n', "criteria", "sets/none.toml"),
    ('[axes]\ncriteria = ["sets/bad.toml"]\n', "axes.criteria[0]", "limit"),
    ('[axes]\ncriteria = [3]\n', "axes.criteria[0]", ""),
])  # fmt: skip
def test_a_bad_set_is_one_error_naming_the_study_file_and_field(tmp_path, text, field, words):
    path = write_study(tmp_path, text)
    (tmp_path / "sets" / "bad.toml").write_text(OWN_SET.replace("limit = 0.01", "limit = \"x\""))
    with pytest.raises(InputError) as err:
        load_study(path)
    assert err.value.file == str(path) and err.value.field == field, err.value
    assert words in str(err.value)
    r = run_eqsolve("study", "grid", path, "--out", tmp_path / "out")
    assert r.returncode == 2
    line = one_error_line(r.stderr)
    assert f"{path}: {field}:" in line
    assert not (tmp_path / "out").exists()


def test_the_console_counts_the_criteria_passed():
    results = [{"pass": True}, {"pass": False}, {"pass": None}, {"pass": True}]
    assert grid.criteria_count({"set": "x", "results": results}) == "2/4 pass, 1 n/a"
    assert grid.criteria_count({"set": "x", "results": results[:2]}) == "1/2 pass"
    assert grid.criteria_count(None) == "-"
