"""`eqsolve study pressure` on the study engine: the same curves, files and numbers as
the loop it replaces, resumable, with a row for a case that fails.

The reference is the pressure study as it was solved before it became a study of the
engine: in this process, one curve after another (Problem.with_pressure or
with_rigid_bags, the method registry with the sensitivities where the method has them,
the results document with the study's settings), summarised by the same curve_entry.
The engine must give every field of every curve.json and of the summary equal to it,
bar the wall times and what the engine adds (each curve's `study_case` setting, its
status). Alone, the two give the same bits. Within the whole suite they agreed to the
solver's tolerance only, and once a stability verdict differed (true against null): an
earlier test's LocalCluster with dask's defaults had left one-thread BLAS/OpenMP caps in
this process's environment, which the engine's workers inherited. The engine now starts
its workers in the driver's environment (test_study_grid, the thread caps test), and
after the rest of the suite in one process this test passes; the tolerances stay, for
the solves' rounding within the whole suite, so the numbers are compared to 1e-6
relative, a hundred times that tolerance (1e-10 absolute for the values that are zero); the residuals, zero to rounding, to 1e-6
absolute; the sensitivities' KKT diagnostics, ratios of numbers near zero, to 1e-4
relative; the stability check's smallest curvature to 1e-9 relative.

The two-sphere barge (tests/data), one flexible pressure and the rigid curve, three
heels: about ten seconds of solving.
"""

from __future__ import annotations

import csv
import io
import json

import pytest

from eqsolve.cli import main as eqsolve_main
from eqsolve.methods.registry import solve_curve
from eqsolve.model.loader import load_problem
from eqsolve.report.document import build_document
from eqsolve.studies import grid, pressure
from eqsolve.studies.grid import CaseResult
from generic import BARGE

HEELS = "0:10:20"
SENS = [10.0, 20.0]
P = 15000.0
TIMES = ("wall_s", "cpu_s", "build_s")
ADDED_SETTINGS = ("study_case", "failed_bags")  # the engine's, beside the loop's


def strip(obj):
    """obj without wall times, the engine's added settings and the statuses."""
    if isinstance(obj, dict):
        return {k: strip(v) for k, v in obj.items()
                if k not in TIMES + ADDED_SETTINGS + ("status",)}  # fmt: skip
    if isinstance(obj, list):
        return [strip(v) for v in obj]
    return obj


def assert_equal_docs(got, ref, path=""):
    """Equal field by field; min_curvature to 1e-9 relative (module doc)."""
    if isinstance(ref, dict):
        assert set(got) == set(ref), path
        for k in ref:
            assert_equal_docs(got[k], ref[k], f"{path}.{k}")
    elif isinstance(ref, list):
        assert len(got) == len(ref), path
        for i, (a, b) in enumerate(zip(got, ref)):
            assert_equal_docs(a, b, f"{path}[{i}]")
    elif path.endswith(".min_curvature") and ref is not None:
        assert got == pytest.approx(ref, rel=1e-9), path
    elif ".kkt." in path and isinstance(ref, float):
        # the KKT diagnostics divide by slacks and multipliers near zero: a difference in
        # the solution at rounding (below) shows in their sixth digit (a margin came out
        # 1099175.7 against 1099170.5 within the whole suite)
        assert got == pytest.approx(ref, rel=1e-4), path
    elif ".residuals." in path and isinstance(ref, float):
        # the residuals are sums of forces that cancel to rounding (~1e-8 N m against a
        # 5.5 kN weight): alone the two runs give the same bits, within the whole suite
        # they came out -4.44e-8 against -4.56e-8 N m
        assert got == pytest.approx(ref, abs=1e-6), path
    elif isinstance(ref, float) and isinstance(got, float):
        # alone, the two give the same bits; within the whole suite the process that
        # makes the reference has solved much before, and the two agree to the solver's
        # tolerance only: a moment of zero (heel 0) came out 3e-14 N m against -5e-14, a
        # strap tension 3.73825441 against 3.73825447 N (1.7e-8 relative)
        assert got == pytest.approx(ref, rel=1e-6, abs=1e-10), path
    else:
        assert got == ref, path


def serial_loop(heels):
    """The pressure study's curves one after another in this process (module doc):
    {dir: (document, curve_entry)}."""
    problem = load_problem(BARGE, check=False)
    runs = [(f"{P:g} Pa", P, pressure.label_dir(P), problem.with_pressure(P), "nlp"),
            ("rigid", None, "rigid", problem.with_rigid_bags(), "drainage")]  # fmt: skip
    out = {}
    for label, p, sub, prob, method in runs:
        settings = pressure.curve_settings(method)
        curve = solve_curve(prob, heels, method, dict(settings))
        doc = build_document(prob, method, curve, {
            "rigid": p is None, "pressure_override_Pa": p, "heel_spec": HEELS,
            "study": "pressure", **settings})  # fmt: skip
        doc = json.loads(json.dumps(doc))  # as written: tuples become lists
        out[sub] = (doc, pressure.curve_entry(label, p, sub, method, doc, SENS, None))
    return out


@pytest.fixture(scope="module")
def studied(tmp_path_factory):
    """The study run once through the command line with two workers."""
    out = tmp_path_factory.mktemp("pressure") / "study"
    argv = ["study", "pressure", str(BARGE), "--pressures", f"{P:g}", "--heel", HEELS,
            "--sensitivity-heels", "10,20", "--out", str(out), "--jobs", "2", "--quiet"]
    code = eqsolve_main(argv)
    return out, code, argv


# Slow: it failed within the whole default suite (a verdict true against null) until the
# engine's workers stopped inheriting the thread caps an earlier test's cluster left
# (module doc); it passes there now, and stays here until CI has shown that too.
@pytest.mark.slow
def test_the_engine_gives_the_serial_loop_s_curves_and_summary(studied):
    out, code, _ = studied
    assert code == 0
    ref = serial_loop([0.0, 10.0, 20.0])
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [*ref, "pressure_study.png", "summary.csv", "summary.json"])  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    for (sub, (doc, entry)), c in zip(ref.items(), summary["curves"], strict=True):
        got = json.loads((out / sub / "curve.json").read_text())
        assert got["settings"]["study_case"] == sub
        assert_equal_docs(strip(got), strip(doc), sub)
        assert_equal_docs(strip(c), strip(entry), f"summary {sub}")
        assert c["status"] == "done" and c["wall_s"] > 0
        inputs = json.loads((out / sub / "inputs.json").read_text())
        assert inputs["method"] == entry["method"] and inputs["status"] == "done"
    assert summary["n_failed_states"] == 0 and summary["n_failed_cases"] == 0
    assert summary["pressures_Pa"] == [P] and summary["rigid_method"] == "drainage"
    # The rigid curve and the flexible one differ: the bags' flexibility is in the solve.
    flex, rigid = summary["curves"]
    assert flex["summary"]["gm0_m"] != rigid["summary"]["gm0_m"]
    # summary.csv: the loop's columns, then status
    rows = list(csv.DictReader(io.StringIO((out / "summary.csv").read_text())))
    header = (out / "summary.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["label", "pressure_Pa", "method"] and header[-2:] == ["wall_s",
                                                                              "status"]
    assert [r["label"] for r in rows] == ["15000 Pa", "rigid"]
    assert float(rows[0]["max_gz_m"]) == ref[pressure.label_dir(P)][0]["summary"]["max_gz_m"]
    assert float(rows[0]["sens_10deg_d_righting_moment_d_pressure_Nm_per_Pa"]) == (
        ref[pressure.label_dir(P)][1]["sensitivity"]["10"]
        ["d_righting_moment_d_pressure_Nm_per_Pa"])  # fmt: skip
    assert (out / "pressure_study.png").read_bytes()[:4] == b"\x89PNG"


def test_a_rerun_solves_nothing_and_reports_the_same(studied, monkeypatch, capsys):
    out, _, argv = studied
    before = json.loads((out / "summary.json").read_text())
    inodes = {p.name: (p / "curve.json").stat().st_ino for p in out.iterdir() if p.is_dir()}

    def no_cluster(*args):
        raise AssertionError("a cluster was started with nothing to solve")

    monkeypatch.setattr(grid, "open_client", no_cluster)
    capsys.readouterr()
    assert eqsolve_main(argv) == 0
    assert "skipped" in capsys.readouterr().out
    after = json.loads((out / "summary.json").read_text())
    assert [c["status"] for c in after["curves"]] == ["skipped", "skipped"]
    assert strip(after) == strip(before)
    # the stored wall times are reported again, not those of this run
    assert [c["wall_s"] for c in after["curves"]] == [c["wall_s"] for c in before["curves"]]
    for name, ino in inodes.items():
        assert (out / name / "curve.json").stat().st_ino == ino  # not rewritten


def test_a_case_without_results_gets_its_row(tmp_path):
    """A failed case (here the rigid one, as the engine reports a lost worker) has a
    summary entry with its status, empty figures, and the exit code says so."""
    study = pressure.pressure_study(BARGE, [P], HEELS)
    results = [CaseResult(c.case_id, c.parameters, "failed: worker lost: KilledWorker: x")
               for c in study.cases]  # fmt: skip
    summary = pressure.summary_document(study, results, tmp_path, SENS, "drainage")
    assert summary["n_failed_cases"] == 2 and summary["n_failed_states"] == 0
    c = summary["curves"][1]
    assert (c["label"], c["method"], c["status"]) == ("rigid", "drainage", results[1].status)
    assert c["summary"] == {} and c["sensitivity"] == {"10": None, "20": None}
    text = pressure.summary_csv(summary)
    rows = list(csv.DictReader(io.StringIO(text)))
    assert rows[1]["status"] == results[1].status and rows[1]["max_gz_m"] == ""
    assert text.splitlines()[0].split(",")[-1] == "status"
    assert pressure.overlay_png(summary)[:4] == b"\x89PNG"
    from eqsolve.cli.study import format_summary

    assert format_summary(summary).splitlines()[-1].endswith(results[1].status)


def test_study_and_its_cases(tmp_path):
    study = pressure.pressure_study(BARGE, [20e3, 5e3], "0,10")
    assert [c.case_id for c in study.cases] == ["pressure_005000Pa", "pressure_020000Pa",
                                                "rigid"]  # fmt: skip
    assert [study.case_method(c)[0] for c in study.cases] == ["nlp", "nlp", "drainage"]
    assert study.case_method(study.cases[0])[1]["sensitivity"] is True
    assert study.cases_dir == "" and grid.case_root(study, tmp_path) == tmp_path
    # the method is part of a case's inputs: the rigid case by nlp is another case
    other = pressure.pressure_study(BARGE, [5e3], "0,10", rigid_method="nlp")
    assert other.inputs_sha256(other.cases[-1]) != study.inputs_sha256(study.cases[-1])
    assert other.inputs_sha256(other.cases[0]) == study.inputs_sha256(study.cases[0])


@pytest.mark.parametrize("extra, fld", [(["--jobs", "0"], "--jobs"),
                                        (["--jobs", "2", "--scheduler", "tcp://x:1"], "--jobs")])
def test_engine_options_are_checked_before_anything_is_written(tmp_path, capsys, extra, fld):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_bytes(b"mine")
    code = eqsolve_main(["study", "pressure", str(BARGE), "--heel", "0", "--out", str(out),
                         *extra])  # fmt: skip
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("eqsolve: error: ") and fld in err
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    assert (out / "keep.txt").read_bytes() == b"mine"
