"""The study engine (eqsolve.studies.grid, study_file, failures): grids of load cases on
dask.distributed, resumable, fault tolerant; the kernel cache under concurrent compiles.

Drainage on the two-sphere barge with few heels: a case costs a few tenths of a second
(mostly its curve.png), so what is measured is the engine. One LocalCluster of two
workers is shared by the module; the serial reference is the same cases made by hand in
this process (Problem methods, the method registry, the report) and compared field by
field; the lost-worker test runs the engine's own LocalCluster (jobs=2).
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
import random
import re
import shutil
import signal
from pathlib import Path

import pytest

from eqsolve.errors import InputError
from eqsolve.studies import cluster, failures, grid
from eqsolve.studies.study_file import apply_parameters, case_id, load_study
from generic import BARGE

HEELS = "-20:10:30"


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")  # fmt: skip
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def write_study(tmp_path, text, name="study.toml") -> Path:
    shutil.copy(BARGE, tmp_path / BARGE.name)
    p = tmp_path / name
    p.write_text(f'problem = "{BARGE.name}"\n' + text)
    return p


GRID = f"""
name = "barge grid"
method = "drainage"
heel = "{HEELS}"
[axes]
pressure = [10000.0, 20000.0]
cg_z = [0.05, 0.08]
failed = [[], ["port"]]
"""


def strip_walls(obj):
    """obj without its wall and CPU times (the fields a rerun may change)."""
    if isinstance(obj, dict):
        return {k: strip_walls(v) for k, v in obj.items()
                if k not in ("wall_s", "cpu_s", "timing_s")}
    if isinstance(obj, list):
        return [strip_walls(v) for v in obj]
    return obj


def curve_doc(out, cid):
    return json.loads((Path(out) / "cases" / cid / "curve.json").read_text())


# --------------------------------------------------------------------------- study file


def test_full_grid_ids_and_parameters(tmp_path):
    study = load_study(write_study(tmp_path, GRID))
    assert study.axes == ("pressure", "cg_z", "failed")
    assert len(study.cases) == 8
    ids = [c.case_id for c in study.cases]
    assert ids[0] == "pressure=10000_cg_z=0.05_failed=none"
    assert ids[-1] == "pressure=20000_cg_z=0.08_failed=port"
    assert len(set(ids)) == 8
    # An id depends on the case's parameters only: a grown axis keeps the old ids.
    grown = load_study(write_study(tmp_path, GRID.replace("[10000.0, 20000.0]",
                                                          "[10000.0, 15000.0, 20000.0]"),
                                   "grown.toml"))  # fmt: skip
    assert set(ids) <= {c.case_id for c in grown.cases} and len(grown.cases) == 12


def test_defaults_the_bundled_model_nlp_and_0_5_90(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text('[axes]\nfailed = [[], ["rear_port"]]\n')
    study = load_study(path)
    assert study.method == "nlp" and study.settings == {"sensitivity": False}
    assert study.heels_deg == tuple(float(h) for h in range(0, 91, 5))
    assert study.problem.file.name == "ac313_1to5.toml"
    assert [c.case_id for c in study.cases] == ["failed=none", "failed=rear_port"]
    assert study.overlay == ("failed=none", "failed=rear_port") and study.name == "study"


def test_listed_cases_times_axes_and_per_bag_pressure(tmp_path):
    text = """
method = "drainage"
heel = [0, 10]
[axes]
pressure = {starboard = [15000.0, 25000.0]}
[[case]]
name = "light"
body_mass = 500.0
cg = [2.0, 0.01, 0.06]
[[case]]
name = "heavy"
body_mass = 600.0
rigid = true
"""
    study = load_study(write_study(tmp_path, text))
    assert study.heels_deg == (0.0, 10.0)
    assert study.axes == ("case", "pressure.starboard", "body_mass", "cg", "rigid")
    assert [c.case_id for c in study.cases] == [
        "light_pressure.starboard=15000_body_mass=500_cg=2,0.01,0.06",
        "light_pressure.starboard=25000_body_mass=500_cg=2,0.01,0.06",
        "heavy_pressure.starboard=15000_body_mass=600_rigid=true",
        "heavy_pressure.starboard=25000_body_mass=600_rigid=true",
    ]
    p, settings = apply_parameters(study.problem, study.cases[3].parameters)
    bags = {b.name: b for b in p.bags}
    assert bags["starboard"].pressure == 25000.0 and bags["port"].pressure == 20000.0
    assert all(b.rigid for b in p.bags) and p.body.mass == 600.0
    assert settings["pressure_override_Pa"] == {"port": 20000.0, "starboard": 25000.0}
    p, _ = apply_parameters(study.problem, study.cases[0].parameters)
    assert p.body.center_of_gravity == (2.0, 0.01, 0.06)


def test_failed_after_body_changes_keeps_total_mass(tmp_path):
    study = load_study(write_study(tmp_path, GRID))
    base = study.problem
    params = {"cg_z": 0.08, "failed": ["port"]}
    p, settings = apply_parameters(base, params)
    # The failed bag's 0.5 kg (and its straps') joins a body whose CG is at z 0.08.
    assert p.total_mass == pytest.approx(base.total_mass, rel=1e-15)
    fb = base.bags[0]
    m_straps = sum(s.mass for s in base.straps_of("port"))
    m = base.body.mass + fb.mass + m_straps
    assert p.body.center_of_gravity[2] == pytest.approx(
        (base.body.mass * 0.08 + (fb.mass + m_straps) * fb.center[2]) / m, rel=1e-14)
    assert settings["failed_bags"] == ["port"] and [b.name for b in p.bags] == ["starboard"]


BAD = [
    ("mehtod = 'nlp'\n", "mehtod", "did you mean 'method'"),
    ("method = 'simplex'\n", "method", "unknown method"),
    ("heel = '0:-5:90'\n", "heel", "STEP"),
    ("[axes]\npressure = [10000.0, -1.0]\n", "axes.pressure[1]", "> 0 Pa"),
    ("[axes]\npressure = 10000.0\n", "axes.pressure", "non-empty array"),
    ("[axes]\nfailed = [['port'], ['rear_port']]\n", "axes.failed[1][0]", "no bag named"),
    ("[axes]\npressure = {rear = [1.0e4]}\n", "axes.pressure.rear", "no bag named"),
    ("[axes]\nbody_mass = ['heavy']\n", "axes.body_mass[0]", "must be a number"),
    ("[axes]\nrigid = [1]\n", "axes.rigid[0]", "true or false"),
    ("[axes]\ncg = [[1.0, 2.0]]\n", "axes.cg[0]", "point"),
    ("[axes]\ncg_z = [0.1, 0.1]\n", "axes.cg_z[1]", "repeats"),
    ("[axes]\nwind = [1.0]\n", "axes.wind", "unknown key"),
    ("[axes]\nbody_mass = [500.0]\n[[case]]\nbody_mass = 600.0\n", "axes.body_mass", "both"),
    ("[[case]]\ncg = [2, 0, 0.1]\ncg_z = 0.1\n", "cg_z", "both"),
    ("[[case]]\nname = 'a'\n[[case]]\nname = 'a'\n", "case[1].name", "already"),
    ("[[case]]\nbody_mass = 500\n[[case]]\nbody_mass = 500.0\n", "case", "same parameters"),
    ("[[case]]\nfailed = ['port', 'port']\n", "case[0].failed[1]", "named twice"),
    ("[overlay]\nquantity = 'gm'\n", "overlay.quantity", "must be one of"),
    ("heel = 5\n", "heel", "SPEC"),
    ("[settings]\ndamping = 1.0\n", "settings.damping", "not a setting"),
    ("[overlay]\ncases = ['nothing']\n", "overlay.cases[0]", "no case"),
    ("problem = 'missing.toml'\n", "problem", "not found"),
]


@pytest.mark.parametrize("text, fld, words", BAD)
def test_bad_study_file_names_file_and_field_and_touches_nothing(tmp_path, text, fld, words):
    out = tmp_path / "out"
    (out / "cases" / "old").mkdir(parents=True)
    (out / "summary.csv").write_text("earlier results\n")
    before = sorted((str(p), p.stat().st_mtime_ns) for p in out.rglob("*"))
    body = text if "method =" in text else f'method = "drainage"\n{text}'
    path = tmp_path / "bad.toml"
    if text.startswith("problem"):
        path.write_text(body)
    else:
        shutil.copy(BARGE, tmp_path / BARGE.name)
        path.write_text(f'problem = "{BARGE.name}"\n' + body)
    with pytest.raises(InputError) as err:
        grid.run_study(path, out)
    assert err.value.file == str(path.resolve())
    assert err.value.field == fld
    assert words in err.value.message
    assert str(err.value).startswith(f"{path.resolve()}: {fld}: ")
    assert sorted((str(p), p.stat().st_mtime_ns) for p in out.rglob("*")) == before


def snapshot(root):
    """Every entry below root: its bytes (files), its mode and mtime."""
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None,
                                       p.stat().st_mode, p.stat().st_mtime_ns)
            for p in sorted(root.rglob("*"))}  # fmt: skip


@pytest.mark.parametrize("text, fld, words", [BAD[0], BAD[3], BAD[6], BAD[-1]])
def test_bad_study_file_on_the_command_line(tmp_path, capsys, text, fld, words):
    """One stderr line naming the file and the field, exit 2, DIR byte for byte as it was
    (a previous study's results in it)."""
    from eqsolve.cli import main as eqsolve_main

    out = tmp_path / "out"
    (out / "cases" / "old").mkdir(parents=True)
    (out / "cases" / "old" / "curve.json").write_bytes(b'{"states": []}\n')
    (out / "summary.csv").write_bytes(b"case_id,status\nold,done\n")
    before = snapshot(out)
    body = text if "method =" in text else f'method = "drainage"\n{text}'
    path = tmp_path / "bad.toml"
    if text.startswith("problem"):
        path.write_text(body)
    else:
        shutil.copy(BARGE, tmp_path / BARGE.name)
        path.write_text(f'problem = "{BARGE.name}"\n' + body)
    assert eqsolve_main(["study", "grid", str(path), "--out", str(out), "--jobs", "2"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1
    assert captured.err.startswith(f"eqsolve: error: {path.resolve()}: {fld}: ")
    assert words in captured.err
    assert snapshot(out) == before


def test_out_dir_that_is_a_file_is_refused_before_writing(tmp_path):
    study = write_study(tmp_path, GRID)
    out = tmp_path / "out"
    out.write_text("not a directory")
    with pytest.raises(InputError) as err:
        grid.run_study(study, out)
    assert (err.value.file, err.value.field) == ("command line", "--out")
    assert out.read_text() == "not a directory"


def test_format_progress():
    assert grid.format_progress(0, 0, 0, 8, None, width=8) == "[--------] 0/8 cases"
    text = grid.format_progress(5, 2, 1, 8, 190.4, width=8)
    assert text == "[######--] 6/8 cases, 2 running, 1 failed, about 3 min 10 s left"
    assert grid.format_progress(7, 0, 1, 8, 0.0, width=8) == "[########] 8/8 cases, 1 failed"


def test_case_id_forms():
    assert case_id({}) == "base"
    assert case_id({"failed": []}) == "failed=none"
    assert case_id({"failed": ["a", "b"], "pressure": 1e-5}) == "pressure=1e-05_failed=a+b"
    long = case_id({"case": "x" * 300})
    assert len(long) == 100 and "~" in long
    assert long != case_id({"case": "x" * 299 + "y"})


# --------------------------------------------------------------------------- the engine


def reference_case(problem, case, out):
    """One case made by hand in this process (Problem methods, the registry, the report,
    judged by the default criteria as a single run is), its files written to `out`: the
    serial run the engine must reproduce."""
    from eqsolve.methods.registry import solve_curve
    from eqsolve.report.criteria import DEFAULT_SET, evaluate, load_criteria
    from eqsolve.report.document import build_document
    from eqsolve.report.files import write_results
    from eqsolve.studies.study_file import parse_heel_value

    params = case.parameters
    p = problem.with_pressure(params["pressure"])
    x, y, _ = p.body.center_of_gravity
    p = dataclasses.replace(p, body=dataclasses.replace(
        p.body, center_of_gravity=(x, y, params["cg_z"])))  # fmt: skip
    p = p.with_failed(params["failed"])
    _, heels = parse_heel_value("test", "heel", HEELS)
    curve = solve_curve(p, heels, "drainage")
    settings = {"rigid": False, "pressure_override_Pa": params["pressure"],
                "failed_bags": params["failed"], "criteria": DEFAULT_SET, "heel_spec": HEELS,
                "study": "barge grid", "study_case": case.case_id}  # fmt: skip
    doc = build_document(p, "drainage", curve, settings)
    doc["summary"]["criteria"] = evaluate(load_criteria(DEFAULT_SET), doc)
    write_results(out, doc, curve)
    return doc


def test_two_workers_equal_a_serial_run(tmp_path, client):
    study = load_study(write_study(tmp_path, GRID))
    seen = []
    par = grid.run_study(study, tmp_path / "par", scheduler=client,
                         progress=lambda *a: seen.append(a))  # fmt: skip
    assert [r.status for r in par.results] == ["done"] * 8 and par.exit_code == 0
    for case in study.cases:
        doc = curve_doc(tmp_path / "par", case.case_id)
        ref = reference_case(study.problem, case, tmp_path / "ser" / case.case_id)
        assert strip_walls(doc) == strip_walls(ref)  # every field but the wall times
        assert doc["settings"]["failed_bags"] == case.parameters["failed"]
        a = (tmp_path / "par" / "cases" / case.case_id / "curve.csv").read_text()
        b = (tmp_path / "ser" / case.case_id / "curve.csv").read_text()
        assert _drop_column(a, "wall_s") == _drop_column(b, "wall_s")
        inputs = json.loads((tmp_path / "par" / "cases" / case.case_id / "inputs.json")
                            .read_text())  # fmt: skip
        assert inputs["inputs_sha256"] == study.inputs_sha256(case)
        assert inputs["parameters"] == case.parameters and inputs["status"] == "done"
    # the summary row of each case holds its curve's summary
    for r in par.results:
        assert r.summary == curve_doc(tmp_path / "par", r.case_id)["summary"]
    # progress: one call before the first case and one after each, counts adding up
    assert seen[0] == (0, 0, 0, 8, None) and seen[1] == (0, 2, 0, 8, None)
    assert len(seen) == 10 and seen[-1] == (8, 0, 0, 8, 0.0)
    assert [s[0] for s in seen[2:]] == list(range(1, 9)) and seen[5][4] > 0
    # summary.csv: case_id, the axes, the summary fields, status (last)
    lines = (tmp_path / "par" / "summary.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[:4] == ["case_id", "pressure", "cg_z", "failed"] and header[-1] == "status"
    assert "max_gz_m" in header and len(lines) == 9
    row = dict(zip(header, lines[2].split(",")))
    assert row["case_id"] == study.cases[1].case_id and row["failed"] == "port"
    assert row["pressure"] == "10000" and row["status"] == "done"
    assert float(row["max_gz_m"]) == par.results[1].summary["max_gz_m"]
    assert lines[1].split(",")[3] == ""  # failed: empty for none
    doc = json.loads((tmp_path / "par" / "summary.json").read_text())
    assert [c["case_id"] for c in doc["cases"]] == [c.case_id for c in study.cases]
    assert doc["cases"][1]["parameters"] == {"pressure": 10000.0, "cg_z": 0.05,
                                             "failed": ["port"]}  # fmt: skip
    png = (tmp_path / "par" / "overlay.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def _drop_column(text, name):
    lines = [ln.split(",") for ln in text.splitlines()]
    k = lines[0].index(name)
    return [ln[:k] + ln[k + 1:] for ln in lines]


def _counting_solve_case(task):
    """The engine's task, each solve logged beside the problem file (on any worker)."""
    with open(Path(task["problem_file"]).parent / "solves.log", "a") as f:
        f.write(task["case_id"] + "\n")
    return _REAL_SOLVE_CASE(task)


def solves(tmp_path):
    log = tmp_path / "solves.log"
    found = sorted(log.read_text().split()) if log.exists() else []
    log.unlink(missing_ok=True)
    return found


def test_rerun_solves_only_what_is_missing(tmp_path, client, monkeypatch):
    small = GRID.replace("cg_z = [0.05, 0.08]\n", "")
    first = write_study(tmp_path, small.replace("[10000.0, 20000.0]", "[10000.0]"), "part.toml")
    full = write_study(tmp_path, small, "full.toml")
    out = tmp_path / "out"
    monkeypatch.setattr(grid, "solve_case", _counting_solve_case)
    # The study interrupted after its first two cases: what it leaves is what the part
    # study (those two cases) writes.
    part = grid.run_study(first, out, scheduler=client)
    assert [r.status for r in part.results] == ["done"] * 2
    assert solves(tmp_path) == sorted(r.case_id for r in part.results)
    stamps = {p.name: (p / "curve.json").stat().st_ino for p in (out / "cases").iterdir()}
    # A driver killed while writing a case leaves only a hidden temporary directory.
    leftover = out / "cases" / ".tmp-pressure=20000_failed=none-x"
    leftover.mkdir()
    (leftover / "curve.csv").write_text("")

    rest = grid.run_study(full, out, scheduler=client)
    status = {r.case_id: r.status for r in rest.results}
    # only the two cases missing were solved
    assert solves(tmp_path) == sorted(c for c in status if not c.startswith("pressure=10000"))
    old = {cid for cid in status if cid.startswith("pressure=10000")}
    assert old == set(stamps) and len(status) == 4
    assert all(status[c] == "skipped" for c in old)
    assert all(s == "done" for c, s in status.items() if c not in old)
    assert rest.n_skipped == 2 and rest.n_done == 2 and rest.exit_code == 0
    for cid, ino in stamps.items():  # not rewritten
        assert (out / "cases" / cid / "curve.json").stat().st_ino == ino
    assert sorted(p.name for p in (out / "cases").iterdir()) == sorted(status)
    # the summary holds every case, the skipped ones with their stored results
    doc = json.loads((out / "summary.json").read_text())
    assert all(c["summary"]["max_gz_m"] is not None for c in doc["cases"])

    # Nothing left to solve: no cluster is started, nothing is solved.
    def no_cluster(*args):
        raise AssertionError("a cluster was started with nothing to solve")

    monkeypatch.setattr(grid, "open_client", no_cluster)
    again = grid.run_study(full, out, jobs=1)
    assert again.n_skipped == 4 and solves(tmp_path) == []
    monkeypatch.setattr(grid, "open_client", _REAL_CLIENT)

    # Other inputs (the heels here) make another hash: solved again, replaced whole.
    changed = write_study(tmp_path, small.replace(HEELS, "-20:10:20"), "full.toml")
    third = grid.run_study(changed, out, scheduler=client)
    assert third.n_done == 4 and len(solves(tmp_path)) == 4
    assert len(curve_doc(out, third.results[0].case_id)["states"]) == 5
    assert sorted(p.name for p in (out / "cases").iterdir()) == sorted(status)


def test_a_failing_case_does_not_stop_the_others(tmp_path, client):
    text = f"""
method = "drainage"
heel = "{HEELS}"
[axes]
body_mass = [560.0, 5000.0, 500.0]
"""
    out = tmp_path / "out"
    outcome = grid.run_study(write_study(tmp_path, text), out, scheduler=client)
    status = {r.case_id: r.status for r in outcome.results}
    assert status["body_mass=560"] == status["body_mass=500"] == "done"
    bad = status["body_mass=5000"]
    assert bad.startswith("failed: bad parameters: ") and "sinks" in bad
    assert outcome.exit_code == 1 and outcome.n_failed == 1
    lines = grid.format_outcome(outcome).splitlines()
    assert lines[2].startswith("body_mass=5000 ") and lines[2].endswith(bad)
    assert lines[-1].startswith("3 cases: 2 done, 0 skipped, 1 failed")
    assert not (out / "cases" / "body_mass=5000").exists()
    rows = (out / "summary.csv").read_text().splitlines()
    header = rows[0].split(",")
    cells = dict(zip(header, next(r for r in rows if r.startswith("body_mass=5000,")).split(
        ",", len(header) - 1)))  # fmt: skip
    assert cells["max_gz_m"] == "" and cells["status"].startswith("failed: bad parameters")
    doc = json.loads((out / "summary.json").read_text())
    assert doc["n_failed"] == 1 and doc["n_done"] == 2
    # A rerun tries the failed case again and skips the others.
    again = grid.run_study(write_study(tmp_path, text), out, scheduler=client)
    assert [r.status[:6] for r in again.results] == ["skippe", "failed", "skippe"]


def _solver_raises_on_heavy_case(task):
    """The engine's task, the method raising on the 600 kg case (as IPOPT's interface
    may): within solve_case, in the worker process."""
    if task["parameters"].get("body_mass") != 600.0:
        return _REAL_SOLVE_CASE(task)

    def raises(*args, **kwargs):
        raise RuntimeError("the method gave up")

    real, grid.solve_curve = grid.solve_curve, raises
    try:
        return _REAL_SOLVE_CASE(task)
    finally:
        grid.solve_curve = real


def test_each_kind_of_failing_case_gets_its_row(tmp_path, client, monkeypatch):
    """A solver error, states that did not converge (the CG over the bow end: no trim
    balances it) and bad parameters each get their row; the other case is done; exit 1.
    (A lost worker: test_a_lost_worker_fails_its_case_only_with_jobs.)"""
    text = f"""
method = "drainage"
heel = "{HEELS}"
[[case]]
name = "ok"
[[case]]
name = "raises"
body_mass = 600.0
[[case]]
name = "bow"
cg = [0.0, 0.0, 0.05]
[[case]]
name = "sinks"
body_mass = 5000.0
"""
    monkeypatch.setattr(grid, "solve_case", _solver_raises_on_heavy_case)
    out = tmp_path / "out"
    outcome = grid.run_study(write_study(tmp_path, text), out, scheduler=client)
    status = {r.case_id.split("_")[0]: r.status for r in outcome.results}
    assert status["ok"] == "done"
    assert status["raises"] == "failed: solver error: RuntimeError: the method gave up"
    assert re.fullmatch(r"failed: [1-6] of 6 states did not converge \(heel -?\d.* deg\)",
                        status["bow"]), status["bow"]
    assert status["sinks"].startswith("failed: bad parameters: ")
    assert outcome.exit_code == 1 and outcome.n_failed == 3
    bow = next(r for r in outcome.results if r.case_id.startswith("bow"))
    assert (out / "cases" / bow.case_id / "curve.json").is_file()  # its files are kept
    assert not any(p.name.startswith(("raises", "sinks")) for p in (out / "cases").iterdir())
    rows = (out / "summary.csv").read_text().splitlines()
    assert sum("failed: " in r for r in rows) == 3  # the status cell, quoted when it has commas


def _dies_on_heavy_case(task):
    """The engine's task, except that the worker process is killed (SIGKILL, as by the
    kernel's out-of-memory killer) on the 600 kg case, once the driver has written the
    other case (its result no longer on a worker, nor that case waiting behind this one
    on the dying worker, where dask would count it a suspect of the death too)."""
    if task["parameters"].get("body_mass") == 600.0:
        _wait_for(Path(task["problem_file"]).parent / "out" / "cases" / "body_mass=560")
        os.kill(os.getpid(), signal.SIGKILL)
    return _REAL_SOLVE_CASE(task)


def _wait_for(path, timeout_s=300.0):
    import time

    t0 = time.monotonic()
    while not path.exists() and time.monotonic() - t0 < timeout_s:
        time.sleep(0.1)


_REAL_SOLVE_CASE = grid.solve_case
_REAL_CLIENT = grid.open_client


def test_a_lost_worker_fails_its_case_only_with_jobs(tmp_path, monkeypatch):
    import dask

    text = f"""
method = "drainage"
heel = "{HEELS}"
[axes]
body_mass = [560.0, 600.0]
"""
    study = write_study(tmp_path, text)
    monkeypatch.setattr(grid, "solve_case", _dies_on_heavy_case)
    # No retries: the first death is final (the default is three). Two workers, one case
    # each: the 600 kg case's worker dies once the other case is written.
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        # the LocalCluster the engine starts itself, under this configuration
        outcome = grid.run_study(study, tmp_path / "out", jobs=2)
    status = {r.case_id: r.status for r in outcome.results}
    assert status["body_mass=560"] == "done"
    assert status["body_mass=600"].startswith("failed: worker lost: KilledWorker")
    assert outcome.exit_code == 1


KILLER = """
import os, signal, sys, time
from pathlib import Path

from eqsolve.studies import grid

_real = grid.solve_case


def dies(task):
    if task["parameters"].get("body_mass") == 600.0:  # once the other case is written
        other = Path(task["problem_file"]).parent / "out" / "cases" / "body_mass=560"
        t0 = time.monotonic()
        while not other.exists() and time.monotonic() - t0 < 300.0:
            time.sleep(0.1)
        os.kill(os.getpid(), signal.SIGKILL)
    return _real(task)


if __name__ == "__main__":
    from eqsolve.cli import main

    import killer  # the workers unpickle killer.dies: this file, on their path

    grid.solve_case = killer.dies
    sys.exit(main(sys.argv[1:]))
"""


def run_cli(tmp_path, args, kill=False):
    """`eqsolve ARGS` in a process of its own (its stderr is what a user sees); with
    `kill`, through a script whose worker is killed on the 600 kg case once the 560 kg
    case is written (as _dies_on_heavy_case), dask allowing no retry."""
    import subprocess
    import sys

    env = dict(os.environ)
    src = Path(grid.__file__).resolve().parents[2]
    env["PYTHONPATH"] = os.pathsep.join([str(src), str(tmp_path)])
    if kill:
        (tmp_path / "killer.py").write_text(KILLER)
        env["DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES"] = "0"
        cmd = [sys.executable, str(tmp_path / "killer.py"), *args]
    else:
        cmd = [sys.executable, "-m", "eqsolve", *args]
    return subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=600)  # fmt: skip


def foreign_lines(stderr):
    return [ln for ln in stderr.splitlines() if not ln.startswith("eqsolve")]


@pytest.mark.parametrize("kill", [False, True], ids=["clean", "a-worker-killed"])
def test_a_two_worker_study_prints_only_eqsolve_lines_on_stderr(tmp_path, kill):
    """The command line with --jobs 2: on stderr the progress bar and eqsolve's warning,
    nothing of dask.distributed's (the cluster's start and shutdown, and with a worker
    killed the scheduler's and nanny's reports of it and the worker's restart)."""
    text = f"""
method = "drainage"
heel = "{HEELS}"
[axes]
body_mass = [560.0, 600.0]
"""
    write_study(tmp_path, text)
    done = run_cli(tmp_path, ["study", "grid", "study.toml", "--out", "out", "--jobs", "2"],
                   kill=kill)  # fmt: skip
    assert foreign_lines(done.stderr) == [], done.stderr
    lines = done.stderr.splitlines()
    assert lines[0] == "eqsolve study: [------------------------] 0/2 cases"
    assert lines[1].endswith("0/2 cases, 2 running")
    status = {r["case_id"]: r["status"] for r in
              json.loads((tmp_path / "out" / "summary.json").read_text())["cases"]}  # fmt: skip
    if not kill:
        assert done.returncode == 0 and set(status.values()) == {"done"}
        return
    assert done.returncode == 1
    assert status["body_mass=560"] == "done"
    assert status["body_mass=600"].startswith("failed: worker lost: KilledWorker")
    assert lines[-1].startswith("eqsolve: warning: 1 of 2 cases failed")
    assert "body_mass=600" in done.stdout and "failed: worker lost" in done.stdout


def test_failure_study_cases_mirror_and_verdict(tmp_path, client):
    cases = failures.failure_study_cases(load_study(write_study(tmp_path, GRID)).problem,
                                         pairs=True)  # fmt: skip
    assert [c.case_id for c in cases] == ["intact", "port", "starboard", "port+starboard"]
    out = tmp_path / "fail"
    # --scheduler ADDRESS: the engine connects to the running scheduler by its address
    address = client.scheduler.address
    assert address.startswith("tcp://")
    outcome = failures.run_failure_study(BARGE, "-30:10:30", "drainage", out, scheduler=address)
    assert [r.case_id for r in outcome.results] == ["intact", "port", "starboard"]
    assert outcome.exit_code == 0
    # The barge is mirror symmetric: port failed at +heel is starboard failed at -heel,
    # GZ changing sign (an invariance of the physics, not of the engine).
    gp = {s["heel_deg"]: s["gz_m"] for s in curve_doc(out, "port")["states"]}
    gs = {s["heel_deg"]: s["gz_m"] for s in curve_doc(out, "starboard")["states"]}
    for h, g in gp.items():
        assert g == pytest.approx(-gs[-h], abs=1e-9)
    gi = {s["heel_deg"]: s["gz_m"] for s in curve_doc(out, "intact")["states"]}
    assert gp[20.0] < gi[20.0]  # the side of the failed bag is weaker
    v = outcome.summary["verdict"]
    assert v["worst_case"] in ("port", "starboard") and v["ranking"][-1]["case"] == "intact"
    weaker = {e["case"]: e["weaker_side"] for e in v["ranking"]}
    assert weaker["port"] != weaker["starboard"]
    header = (out / "summary.csv").read_text().splitlines()[0].split(",")
    assert header[:2] == ["case", "failed_bags"] and header[-1] == "status"
    doc = json.loads((out / "summary.json").read_text())
    assert [c["case"] for c in doc["cases"]] == ["intact", "port", "starboard"]
    assert doc["cases"][1]["failed_bags"] == ["port"]


def test_sides_from_curve_by_hand():
    # GZ = sin(2 (h - 5 deg)) sampled every 10 deg from -90 to 60: equilibrium at 5 deg by
    # linear interpolation between 0 and 10 (exact: the samples are antisymmetric about 5),
    # the lever peaks at 1 (heels 50 and -40) and vanishes 90 deg from the equilibrium, at
    # -85 (interpolation exact again), beyond the samples at +95.
    import math

    curve = [{"heel_deg": h, "gz_m": math.sin(math.radians(2 * (h - 5))), "converged": True}
             for h in range(-90, 61, 10)]  # fmt: skip
    got = failures.sides_from_curve(curve)
    assert got["equilibrium_heel_deg"] == pytest.approx(5.0, abs=1e-12)
    assert got["sides"]["positive"]["range_of_positive_stability_deg"] is None
    assert got["sides"]["positive"]["max_gz_m"] == pytest.approx(1.0, abs=1e-15)
    neg = got["sides"]["negative"]
    assert neg["range_of_positive_stability_deg"] == pytest.approx(90.0, abs=1e-12)
    assert neg["max_gz_m"] == pytest.approx(1.0, abs=1e-15)


def test_summary_rows_share_the_side_columns_when_a_side_is_null():
    """A curve that starts at its upright has no negative side (null) and another with a
    failed bag has both: the two rows of summary.csv still have the same columns, the
    null side's as empty cells, and no column holds a whole side."""
    from eqsolve.report.stability import SIDE_FIELDS, two_sided
    from eqsolve.studies.grid_summary import flat_summary

    import numpy as np

    heels = np.arange(0.0, 61.0, 10.0)
    _, sides = two_sided(heels, np.sin(np.radians(2 * heels)))
    assert sides["negative"] is None and list(sides["positive"]) == list(SIDE_FIELDS)
    one = flat_summary({"sides": sides})
    both = flat_summary({"sides": {"positive": sides["positive"],
                                   "negative": sides["positive"]}})  # fmt: skip
    assert list(one) == list(both)
    assert "sides_negative" not in one and "sides_positive" not in one
    assert all(one[f"sides_negative_{f}"] is None for f in SIDE_FIELDS)
    assert one["sides_positive_max_gz_m"] == sides["positive"]["max_gz_m"]
    assert list(flat_summary({"sides": None})) == list(both)


def test_a_worker_rebuilds_the_problem_and_its_mesh_file_from_the_task(tmp_path):
    """The task alone makes the case: the problem file and the mesh file it names
    (relative, above it) travel as bytes; the originals may be gone from the worker."""
    import trimesh

    (tmp_path / "meshes").mkdir()
    (tmp_path / "problems").mkdir()
    trimesh.creation.box(extents=(4.0, 1.0, 0.6)).apply_translation((2.0, 0.0, 0.0)).export(
        tmp_path / "meshes" / "box.stl")  # fmt: skip
    text = BARGE.read_text().replace(
        'kind = "box"\ncenter = [2.0, 0.0, 0.0]\nsize = [4.0, 1.0, 0.6]\nmesh_size = 0.25',
        'kind = "mesh"\nfile = "../meshes/box.stl"')  # fmt: skip
    assert 'file = "../meshes/box.stl"' in text
    (tmp_path / "problems" / "barge.toml").write_text(text)
    (tmp_path / "study.toml").write_text(
        f'problem = "problems/barge.toml"\nmethod = "drainage"\nheel = "{HEELS}"\n'
        "[axes]\nbody_mass = [550.0]\n")  # fmt: skip
    study = load_study(tmp_path / "study.toml")
    assert list(study.extra_files) == [os.path.join("..", "meshes", "box.stl")]
    task = grid._task(study, study.cases[0])
    shutil.rmtree(tmp_path / "meshes")  # the worker has only the bytes
    res = grid.solve_case(task)
    assert res["ok"], res
    doc = json.loads(res["files"]["curve.json"])
    assert doc["problem"]["file"] == str(tmp_path / "problems" / "barge.toml")
    assert doc["problem"]["sha256"] == study.problem_sha256
    assert all(s["converged"] for s in doc["states"])
    assert {"curve.json", "curve.csv", "curve.png"} <= set(res["files"])
    # A worker with another eqsolve refuses the case: the version is an input.
    res = grid.solve_case({**task, "eqsolve_version": "0.0.0-other"})
    assert not res["ok"] and res["error"].startswith("worker runs eqsolve ")


def _environ_of(keys):
    return {k: os.environ.get(k) for k in keys}


def test_workers_do_not_inherit_the_thread_caps_another_cluster_left(monkeypatch):
    """dask's nannies leave OMP/MKL/OPENBLAS_NUM_THREADS=1 (and malloc's trim threshold)
    in the os.environ of the process that started them; the engine's workers must still
    run in the environment the driver had, as the serial command does."""
    import dask

    leaked = {k: str(v) for k, v in dask.config.get("distributed.nanny.pre-spawn-environ").items()}
    assert leaked, "dask no longer sets pre-spawn variables: this test checks nothing"
    for k, v in leaked.items():
        monkeypatch.setenv(k, v)
    with grid.quiet_dask(), grid.open_client(1, None) as c:
        (worker_env,) = c.run(_environ_of, list(leaked)).values()
    assert worker_env == cluster._DRIVER_SPAWN_ENV
    assert all(os.environ[k] == v for k, v in leaked.items())  # the process's own, kept


# --------------------------------------------------------------------------- kernel cache


def _compile_in_child(cache, constant, barrier, queue):
    os.environ["EQSOLVE_CACHE"] = cache
    import casadi as ca

    from eqsolve.jit import compile_kernels

    x = ca.SX.sym("x", 3)
    f = ca.Function("k", [x], [ca.sin(x) * constant + ca.dot(x, x)])
    barrier.wait()  # both start the compile at the same moment
    out, compiled = compile_kernels({"study_grid_kernel": f})
    value = out["study_grid_kernel"]([0.1, 0.2, 0.3]).full().ravel().tolist()
    queue.put((compiled, value))


def test_two_processes_compiling_the_same_kernel(tmp_path):
    from eqsolve.jit import compiler

    if compiler() is None:
        pytest.skip("no C compiler: kernels run interpreted, nothing is cached")
    ctx = multiprocessing.get_context("spawn")
    barrier, queue = ctx.Barrier(2), ctx.Queue()
    constant = random.uniform(1.0, 2.0)  # a kernel no earlier run has compiled
    procs = [ctx.Process(target=_compile_in_child,
                         args=(str(tmp_path), constant, barrier, queue)) for _ in range(2)]
    for p in procs:
        p.start()
    got = [queue.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
        assert p.exitcode == 0
    import math

    expect = [math.sin(v) * constant + 0.14 for v in (0.1, 0.2, 0.3)]
    for compiled, value in got:
        assert compiled is True
        assert value == pytest.approx(expect, rel=1e-14)
    files = sorted(p.name for p in tmp_path.iterdir())
    assert len(files) == 1 and files[0].startswith("kernel_") and files[0].endswith(".so")
