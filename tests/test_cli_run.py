"""The command line, the results document and the results files (docs/cli.md, docs/reference.md).

Three layers:
  * parsing and validation, in-process through main([...]) and once as a subprocess;
  * the document and the writers, on a synthetic CurveOutcome whose values are known
    (a fake solver stands in for solve_curve and check_physics where noted);
  * end to end with the drainage solver on a small box problem.
"""

import csv
import dataclasses
import io
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eqsolve import __version__, api
from eqsolve.cli import common, run, study
from eqsolve.cli import main as eqsolve_main
from eqsolve.report import files as output
from eqsolve.report.document import build_document, jsonable
from eqsolve.errors import InputError
from eqsolve.geometry.mesh import TriMesh
from eqsolve.cli.progress import Progress
from eqsolve.methods import registry
from eqsolve.methods.records import CurveOutcome, StateOutcome
from generic import BOX_FLEXIBLE_BAGS, BOX_RIGID_BAGS, one_error_line, run_eqsolve

# The same box with flexible bags (for the header text; solver and physics faked).
STATE_KEYS = {
    "heel_deg", "righting_moment_Nm", "gz_m", "trim_deg", "cg_height_m", "cg_world_m",
    "potential_J", "converged", "iterations", "wall_s", "residuals", "bags",
}  # fmt: skip
BAG_KEYS = {
    "name", "design_volume_m3", "design_pressure_Pa", "volume_m3", "pressure_gauge_Pa",
    "submerged_volume_m3", "contact_force_N", "strap_tension_N",
}  # fmt: skip
SUMMARY_KEYS = {
    "gm0_m", "gm0_waterplane_m", "max_gz_m", "angle_of_max_gz_deg",
    "angle_of_vanishing_stability_deg", "area_0_30_m_rad", "area_0_40_m_rad",
    "area_30_40_m_rad", "ship_criteria",
}  # fmt: skip
CRITERIA_KEYS = {"area_0_30", "area_0_40", "area_30_40", "gz_at_30_or_more",
                 "angle_of_max_gz", "gm0", "note"}  # fmt: skip
TOP_KEYS = {"eqsolve_version", "problem", "method", "settings", "environment",
            "total_mass_kg", "weight_N", "timing_s", "states", "summary"}  # fmt: skip


@pytest.fixture
def box_file(tmp_path):
    p = tmp_path / "box.toml"
    p.write_text(BOX_RIGID_BAGS)
    return p


# --------------------------------------------------------------------------- --heel


@pytest.mark.parametrize(
    "spec, n, first, last",
    [
        ("0:5:90", 19, 0.0, 90.0),
        ("-90:10:90", 19, -90.0, 90.0),
        ("0:0.1:1", 11, 0.0, 1.0),  # 10 * 0.1 != 1 in binary: STOP within tolerance
        ("0:5:92", 19, 0.0, 90.0),  # STOP not on the grid: the last step below it
        ("30:5:30", 1, 30.0, 30.0),
        ("-180:90:180", 5, -180.0, 180.0),
    ],
)
def test_heel_range(spec, n, first, last):
    heels = common.parse_heels(spec)
    assert len(heels) == n and heels[0] == first and heels[-1] == last
    assert heels == sorted(heels)
    assert np.allclose(np.diff(heels), heels[1] - heels[0]) if n > 1 else True


def test_heel_range_values_are_clean():
    assert common.parse_heels("0:0.1:0.3") == [0.0, 0.1, 0.2, 0.3]
    assert common.parse_heels("-10:5:0")[-1] == 0.0
    assert math.copysign(1.0, common.parse_heels("-10:5:0")[-1]) == 1.0  # not -0.0


def test_heel_list():
    assert common.parse_heels("0,10,35") == [0.0, 10.0, 35.0]
    assert common.parse_heels("35, 0,10,10, 0") == [0.0, 10.0, 35.0]
    assert common.parse_heels("-5") == [-5.0]
    assert common.parse_heels("180,-180") == [-180.0, 180.0]


@pytest.mark.parametrize(
    "spec",
    ["5:0:10", "10:5:0", "a:b", "0:5", "", "  ", "0:-5:90", "0:5:90:1", "a:5:90", "0,,10",
     "0,10,", "x", "0:5:200", "-181,0", "nan", "0,inf", "0:1e-9:90", "0;10"],
)  # fmt: skip
def test_heel_bad(spec):
    with pytest.raises(InputError) as e:
        common.parse_heels(spec)
    assert e.value.file == "command line" and e.value.field == "--heel"


# --------------------------------------------------------------------------- bad input


def _bad_cases(tmp_path, box_file):
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("name = \n")
    unknown_key = tmp_path / "unknown.toml"
    unknown_key.write_text("colour = 'red'\n" + BOX_RIGID_BAGS)
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    b = str(box_file)
    cases = [
        [b, "--heel", "5:0:10"],
        [b, "--heel", "10:5:0"],
        [b, "--heel", "a:b"],
        [b, "--heel", "0:5"],
        [b, "--heel", ""],
        [b, "--heel=-200:10:0"],
        [b, "--heel"],
        [b, "--method", "fem"],
        [b, "--pressure", "0"],
        [b, "--pressure", "-5"],
        [b, "--pressure", "abc"],
        [b, "--pressure", "nan"],
        [b, "--export-meshes"],
        [b, "--method", "relax", "--damping", "-1"],
        [b, "--method", "relax", "--damping", "soft"],
        [b, "--method", "drainage", "--damping", "critical"],
        [b, "--mass-scaling"],
        [b, "--no-mass-scaling"],
        [b, "--method", "drainage", "--sensitivity"],
        [b, "--method", "relax", "--sensitivity"],
        [b, "--method", "nlp", "--damping", "1"],
        [b, "--bogus"],
        [b, b],
        [b, "--out", str(a_file)],
        [b, "--out", str(a_file / "sub")],
        [str(tmp_path / "missing.toml")],
        [str(bad_toml)],
        [str(unknown_key)],
        [str(tmp_path)],  # a directory, not a file
    ]
    return cases


def test_every_bad_input_is_one_line_and_exit_2(tmp_path, box_file, capsys):
    for argv in _bad_cases(tmp_path, box_file):
        rc = eqsolve_main(argv + ["--quiet"])
        out, err = capsys.readouterr()
        assert rc == 2, (argv, err)
        one_error_line(err)
        assert out == "", argv


def test_error_names_file_and_field(tmp_path, box_file, capsys):
    assert eqsolve_main([str(box_file), "--heel", "10:5:0"]) == 2
    assert one_error_line(capsys.readouterr().err).startswith(
        "eqsolve: error: command line: --heel: "
    )
    assert eqsolve_main([str(box_file), "--method", "fem"]) == 2
    assert "command line: --method: " in capsys.readouterr().err
    bad = tmp_path / "unknown.toml"
    bad.write_text("colour = 'red'\n" + BOX_RIGID_BAGS)
    assert eqsolve_main([str(bad)]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert line.startswith(f"eqsolve: error: {bad}: colour")


def test_subcommand_dispatch(tmp_path, monkeypatch, capsys):
    """`study` starts the subcommand; `./study`, a file of that name, is a problem file."""
    seen = {}

    def execute_pressure(args):
        seen["args"] = args
        return 0

    monkeypatch.setattr(study, "execute_pressure", execute_pressure)
    assert eqsolve_main(["study", "pressure", "--out", str(tmp_path / "o"), "--heel",
                         "-10,0"]) == 0  # fmt: skip
    assert seen["args"].heel == "-10,0" and seen["args"].out == str(tmp_path / "o")

    assert eqsolve_main(["study"]) == 2
    assert one_error_line(capsys.readouterr().err).startswith(
        "eqsolve: error: command line: study: which study?")

    def execute_run(args):
        seen["run"] = args.problem
        return 0

    monkeypatch.setattr(run, "execute", execute_run)
    monkeypatch.chdir(tmp_path)
    assert eqsolve_main(["./study", "--heel", "0"]) == 0
    assert seen["run"] == "./study"
    assert eqsolve_main(["run", "./design"]) == 0 and seen["run"] == "./design"
    assert eqsolve_main([]) == 0 and seen["run"] is None  # the bundled problem


def test_out_dir_untouched_on_bad_input(tmp_path, box_file, capsys):
    out = tmp_path / "results"
    out.mkdir()
    keep = out / "curve.json"
    keep.write_text("precious")
    os.utime(keep, (1_000_000_000, 1_000_000_000))
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("name = 'x'\n[body]\nmass = -1\n")
    for argv in (
        [str(box_file), "--heel", "10:5:0"],
        [str(box_file), "--pressure", "-1"],
        [str(bad_toml)],
        [str(tmp_path / "missing.toml")],
        [str(box_file), "--method", "fem"],
    ):
        assert eqsolve_main(argv + ["--out", str(out), "--export-meshes"]) == 2
        one_error_line(capsys.readouterr().err)
        assert sorted(p.name for p in out.iterdir()) == ["curve.json"]
        assert keep.read_text() == "precious"
        assert keep.stat().st_mtime == 1_000_000_000


def test_out_dir_not_created_on_bad_input(tmp_path, box_file, capsys):
    out = tmp_path / "new" / "results"
    assert eqsolve_main([str(box_file), "--heel", "0:5", "--out", str(out)]) == 2
    capsys.readouterr()
    assert not (tmp_path / "new").exists()


def test_subprocess_bad_input(box_file):
    r = subprocess.run(
        [sys.executable, "-m", "eqsolve", str(box_file), "--heel", "10:5:0"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2
    one_error_line(r.stderr)
    assert r.stdout == ""
    r = subprocess.run([sys.executable, "-m", "eqsolve", "--version"],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 0 and r.stdout.strip() == f"eqsolve {__version__}"


def test_readme_example_prints_what_the_readme_says(capsys):
    """README.md's example command gives the block printed below it, line for line."""
    page = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = page[page.index("## Example"):]
    command = section.split("```")[1].strip().removeprefix("$ ").split()
    expected = section.split("```")[3].strip("\n")
    assert command[:1] == ["eqsolve"]
    assert eqsolve_main(command[1:]) == 0
    got = capsys.readouterr().out.strip("\n").splitlines()
    # the closing line's wall time is the machine's; the rest is the same to the digit
    time_of = re.compile(r"[0-9.]+ s in all$")
    assert [time_of.sub("T s in all", g) for g in got] == [
        time_of.sub("T s in all", e) for e in expected.splitlines()]


def test_negative_heel_start_as_separate_argument(monkeypatch):
    # `--heel -90:10:90` must not be taken for an option
    assert common.join_heel_value(["--heel", "-90:10:90", "x"]) == ["--heel=-90:10:90", "x"]
    args = run.build_parser().parse_args(common.join_heel_value(["--heel", "-10,0,10"]))
    assert common.parse_heels(args.heel) == [-10.0, 0.0, 10.0]


# --------------------------------------------------------------------------- synthetic runs


def cube(center, size=0.2) -> TriMesh:
    import trimesh

    m = trimesh.creation.box(extents=[size] * 3)
    return TriMesh(np.asarray(m.vertices) + center, np.asarray(m.faces))


def synthetic_curve(heels, failed=(), history=False, bags=("port", "stbd")):
    """A CurveOutcome with GZ = 0.3 sin(2 phi), W = 1000 N, cubes for meshes."""
    states = []
    for h in heels:
        gz = 0.3 * math.sin(2 * math.radians(h))
        ok = h not in failed
        rec = {
            "heel_deg": float(h),
            "righting_moment_Nm": 1000.0 * gz if ok else None,
            "gz_m": gz if ok else float("nan"),
            "trim_deg": 0.5,
            "cg_height_m": np.float64(0.05),
            "cg_world_m": np.array([0.0, 0.01, 0.04]),
            "potential_J": -12.3 + h,
            "converged": ok,
            "iterations": np.int64(7),
            "wall_s": 0.01,
            # a state that failed may carry a non-finite residual (written as null)
            "residuals": {"vertical_force_N": 1e-9,
                          "trim_moment_Nm": 1e-9 if ok else float("inf")},
            "bags": [
                {"name": b, "design_volume_m3": 0.02, "design_pressure_Pa": 2e4,
                 "volume_m3": 0.0199, "pressure_gauge_Pa": 20100.0,
                 "submerged_volume_m3": 0.01, "contact_force_N": 3.0,
                 "strap_tension_N": [1.0, 2.0]}
                for b in bags
            ],  # fmt: skip
            "sensitivity": {"d_righting_moment_d_pressure_Nm_per_Pa": 1e-4,
                            "d_gz_d_pressure_m_per_Pa": 1e-7,
                            "per_bag": {b: 2e-5 for b in bags}},  # fmt: skip
        }
        meshes = {"hull": cube([0.0, 0.0, 0.0])}
        meshes.update({b: cube([0.0, 0.5 * (i + 1), 0.0]) for i, b in enumerate(bags)})
        hist = None
        if history:
            hist = [
                {"time_s": t, "cg_height_m": 0.05, "trim_deg": 0.1, "moment_Nm": 1.0,
                 "kinetic_energy_J": 0.5 / (1 + t),
                 **{f"{b}_contact_force_N": 2.0 for b in bags}}
                for t in (0.0, 0.1, 0.2)
            ]  # fmt: skip
        states.append(StateOutcome(rec, meshes, hist))
    states.reverse()  # the solver's order need not be ascending
    return CurveOutcome(states, {"tol": 1e-9, "rigid": True}, 0.61)


@pytest.fixture
def problem(box_file):
    from eqsolve.model.loader import load_problem

    return load_problem(box_file, check=False)


def test_document_layout(problem):
    curve = synthetic_curve([-10.0, 0.0, 10.0, 20.0, 30.0, 40.0], failed=(20.0,))
    doc = build_document(problem, "nlp", curve,
                         {"rigid": False, "pressure_override_Pa": None, "sensitivity": True})
    assert set(doc) == TOP_KEYS
    assert doc["eqsolve_version"] == __version__
    assert doc["problem"] == {"name": problem.name, "file": str(problem.file),
                              "sha256": problem.sha256}  # fmt: skip
    assert doc["method"] == "nlp"
    # the command line's rigid wins over the solver's; the solver's own keys are added
    assert doc["settings"]["rigid"] is False and doc["settings"]["tol"] == 1e-9
    assert doc["settings"]["pressure_override_Pa"] is None
    assert doc["settings"]["sensitivity"] is True
    assert doc["environment"] == {"water_density": 1000.0, "gravity": 9.80665,
                                  "atmospheric_pressure": 101325.0,
                                  "wave": None}  # fmt: skip
    assert doc["total_mass_kg"] == pytest.approx(302.0)
    assert doc["weight_N"] == pytest.approx(302.0 * 9.80665)
    heels = [s["heel_deg"] for s in doc["states"]]
    assert heels == sorted(heels)
    for s in doc["states"]:
        assert STATE_KEYS <= set(s)
        for b in s["bags"]:
            assert BAG_KEYS <= set(b)
    assert set(doc["summary"]) >= SUMMARY_KEYS
    assert set(doc["summary"]["ship_criteria"]) == CRITERIA_KEYS
    assert doc["summary"]["gm0_waterplane_m"] == 0.61
    # non-finite numbers are null, numpy types plain Python
    failed = doc["states"][heels.index(20.0)]
    assert failed["gz_m"] is None and failed["converged"] is False
    assert failed["residuals"]["trim_moment_Nm"] is None
    assert type(doc["states"][0]["iterations"]) is int
    json.dumps(doc, allow_nan=False)
    # the failed state at 20 deg is left out of the summary: max over 0, 10, 30, 40
    assert doc["summary"]["max_gz_m"] == pytest.approx(0.3 * math.sin(math.radians(80)))


def test_jsonable():
    assert jsonable({"a": (1, np.float32(2.5)), "b": np.array([np.nan, 1.0]),
                     "c": -math.inf, "d": np.bool_(True), "e": Path("/x")}) == {
        "a": [1, 2.5], "b": [None, 1.0], "c": None, "d": True, "e": "/x"}  # fmt: skip
    with pytest.raises(TypeError):
        jsonable({"x": object()})


def test_write_results_files(tmp_path, problem):
    heels = [-10.0, 0.0, 10.0, 30.0]
    curve = synthetic_curve(heels, failed=(10.0,), history=True)
    doc = build_document(problem, "relax", curve, {"rigid": False})
    out = tmp_path / "out"
    output.write_results(out, doc, curve, export_meshes=True)

    assert json.loads((out / "curve.json").read_text()) == doc
    assert "NaN" not in (out / "curve.json").read_text()

    rows = list(csv.DictReader(io.StringIO((out / "curve.csv").read_text())))
    assert len(rows) == len(heels)
    assert [float(r["heel_deg"]) for r in rows] == heels
    cols = list(rows[0])
    assert cols[:12] == output.FIXED_COLUMNS
    for c in ("residual_vertical_force_N", "port_volume_m3", "port_pressure_gauge_Pa",
              "port_submerged_volume_m3", "port_contact_force_N", "stbd_volume_m3",
              "sensitivity_d_righting_moment_d_pressure_Nm_per_Pa",
              "sensitivity_per_bag_port"):
        assert c in cols, c
    assert [r["converged"] for r in rows] == ["true", "true", "false", "true"]
    assert rows[2]["gz_m"] == "" and rows[2]["righting_moment_Nm"] == ""
    assert float(rows[3]["gz_m"]) == doc["states"][3]["gz_m"]  # full precision
    assert float(rows[0]["cg_world_y_m"]) == 0.01

    assert (out / "curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    import trimesh

    for label in ("heel_-010.0", "heel_+000.0", "heel_+010.0", "heel_+030.0"):
        d = out / "meshes" / label
        assert sorted(p.name for p in d.iterdir()) == ["hull.ply", "port.ply", "stbd.ply"]
        m = trimesh.load(d / "port.ply", process=False)
        assert m.is_watertight and m.volume == pytest.approx(0.008)  # outward, closed
        src = next(st for st in curve.states if output.heel_label(st.record["heel_deg"]) == label)
        assert np.array_equal(m.vertices, src.meshes["port"].vertices)  # doubles, exact
        assert np.array_equal(m.faces, src.meshes["port"].faces)
        hist = list(csv.DictReader(io.StringIO((out / f"history_{label}.csv").read_text())))
        assert len(hist) == 3
        assert list(hist[0]) == ["time_s", "cg_height_m", "trim_deg", "moment_Nm",
                                 "kinetic_energy_J", "port_contact_force_N",
                                 "stbd_contact_force_N"]  # fmt: skip

    leftovers = [p for p in out.rglob("*") if p.name.startswith(".") or p.suffix == ".tmp"]
    assert leftovers == []


def test_write_results_without_meshes(tmp_path, problem):
    curve = synthetic_curve([0.0, 30.0])
    doc = build_document(problem, "nlp", curve, {})
    output.write_results(tmp_path / "o", doc, curve, export_meshes=False)
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [
        "curve.csv", "curve.json", "curve.png", "straps.csv"]  # fmt: skip


def test_heel_label():
    assert output.heel_label(30) == "heel_+030.0"
    assert output.heel_label(-10) == "heel_-010.0"
    assert output.heel_label(-0.0) == "heel_+000.0"
    assert output.heel_label(180) == "heel_+180.0"
    assert output.heel_label(2.5) == "heel_+002.5"


def test_atomic_write_replaces_whole_or_not_at_all(tmp_path, monkeypatch):
    target = tmp_path / "curve.json"
    output.atomic_write(target, "old")
    assert target.read_text() == "old"
    output.atomic_write(target, b"new")
    assert target.read_text() == "new"
    assert os.listdir(tmp_path) == ["curve.json"]

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(output.os, "replace", broken_replace)
    with pytest.raises(OSError):
        output.atomic_write(target, "half")
    assert target.read_text() == "new"
    assert os.listdir(tmp_path) == ["curve.json"]  # the temporary file is gone too


@pytest.fixture
def fake_solver(monkeypatch):
    """Every method's solve_curve and the physical checks replaced; records what the
    command line passed."""
    seen = {"checked": []}

    def fake(method):
        def solve_curve(problem, heels, settings, progress=None):
            seen.update(problem=problem, heels=list(heels), method=method, settings=settings)
            for i, h in enumerate(heels):
                progress(i + 1, len(heels), h)
            return synthetic_curve(heels, failed=seen.get("failed", ()))

        return solve_curve

    for name, m in list(registry.METHODS.items()):
        monkeypatch.setitem(registry.METHODS, name, dataclasses.replace(m, solve_curve=fake(name)))
    monkeypatch.setattr(api, "check_physics", lambda p, **kw: seen["checked"].append(p))
    return seen


def test_cli_table_and_overrides(tmp_path, fake_solver, capsys, monkeypatch):
    flex = tmp_path / "flex.toml"
    flex.write_text(BOX_FLEXIBLE_BAGS)
    monkeypatch.chdir(tmp_path)
    rc = eqsolve_main([str(flex), "--heel", "0,10,35", "--pressure", "15000", "--sensitivity"])
    out, err = capsys.readouterr()
    assert rc == 0
    lines = out.splitlines()
    assert "box with two side bags" in lines[0] and "method nlp, flexible bags" in lines[0]
    assert len([ln for ln in lines if ln.strip().endswith(("yes", "no"))]) == 3
    assert "stability summary" in out and "MSC.267(85)" in out
    # progress: one line per state on a non-terminal stderr
    assert len([ln for ln in err.splitlines() if ln.startswith("eqsolve: state ")]) == 3
    # the overridden problem is what is checked and solved
    (checked,) = fake_solver["checked"]
    assert all(b.pressure == 15000.0 for b in checked.bags)
    assert fake_solver["problem"] is checked
    assert fake_solver["heels"] == [0.0, 10.0, 35.0]
    assert fake_solver["settings"]["sensitivity"] is True
    assert sorted(os.listdir(tmp_path)) == ["flex.toml"]  # nothing written without --out

    rc = eqsolve_main([str(flex), "--heel", "0:10:20", "--rigid", "--quiet"])
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    assert "method nlp, rigid bags" in out.splitlines()[0]
    assert all(b.rigid for b in fake_solver["checked"][-1].bags)


def test_cli_json_and_exit_1(tmp_path, box_file, fake_solver, capsys):
    fake_solver["failed"] = (10.0,)
    out_dir = tmp_path / "res"
    rc = eqsolve_main([str(box_file), "--heel", "0:10:40", "--method", "relax", "--damping", "0.5",
                   "--mass-scaling", "--json", "--quiet", "--out", str(out_dir)])
    out, err = capsys.readouterr()
    assert rc == 1
    doc = json.loads(out)
    assert doc == json.loads((out_dir / "curve.json").read_text())
    assert doc["method"] == "relax"
    assert doc["settings"]["damping"] == 0.5 and doc["settings"]["mass_scaling"] is True
    assert fake_solver["settings"]["damping"] == 0.5
    assert [s["converged"] for s in doc["states"]] == [True, False, True, True, True]
    assert "did not converge" in err
    assert len(list(csv.DictReader(io.StringIO((out_dir / "curve.csv").read_text())))) == 5

    # without the options: the registry's defaults, passed to the solver and stamped
    rc = eqsolve_main([str(box_file), "--heel", "0:10:40", "--method", "relax", "--json",
                       "--quiet"])  # fmt: skip
    settings = json.loads(capsys.readouterr().out)["settings"]
    defaults = registry.METHODS["relax"].defaults()
    assert defaults["mass_scaling"] is True and defaults["damping"] == "critical"
    assert fake_solver["settings"] == defaults
    assert {k: settings[k] for k in defaults} == defaults
    rc = eqsolve_main([str(box_file), "--heel", "0", "--method", "relax", "--no-mass-scaling",
                       "--json", "--quiet"])  # fmt: skip
    assert json.loads(capsys.readouterr().out)["settings"]["mass_scaling"] is False
    assert fake_solver["settings"]["mass_scaling"] is False


def test_progress_bar():
    class Tty(io.StringIO):
        def isatty(self):
            return True

    clock = iter([0.0, 1.0, 2.5]).__next__
    s = Tty()
    p = Progress(s, clock=clock)
    p(1, 2, 0.0)
    p(2, 2, 10.0)
    p.close()
    text = s.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n") and text.count("\n") == 1
    assert "2/2" in text and "+10.0 deg" in text and "2.5 s" in text

    s = io.StringIO()
    p = Progress(s, clock=iter([0.0, 1.0, 2.0]).__next__)
    p(1, 2, -5.0)
    p(2, 2, 5.0)
    p.close()
    assert s.getvalue().splitlines() == [
        "eqsolve: state 1/2 heel   -5.0 deg done, 1.0 s",
        "eqsolve: state 2/2 heel   +5.0 deg done, 2.0 s",
    ]
    s = io.StringIO()
    p = Progress(s, enabled=False)
    p(1, 1, 0.0)
    p.close()
    assert s.getvalue() == ""


# --------------------------------------------------------------------------- end to end


def test_end_to_end_drainage(tmp_path, box_file, capsys):
    out = tmp_path / "run"
    rc = eqsolve_main([str(box_file), "--method", "drainage", "--heel", "0:10:40", "--out",
                   str(out), "--export-meshes", "--json", "--quiet"])  # fmt: skip
    stdout, err = capsys.readouterr()
    assert rc == 0, err
    doc = json.loads((out / "curve.json").read_text())
    assert json.loads(stdout) == doc
    assert set(doc) == TOP_KEYS
    assert set(doc["problem"]) == {"name", "file", "sha256"}
    assert doc["problem"]["file"] == str(box_file.resolve())
    assert {"rigid", "pressure_override_Pa"} <= set(doc["settings"])
    assert set(doc["environment"]) == {"water_density", "gravity", "atmospheric_pressure",
                                       "wave"}
    assert doc["environment"]["wave"] is None  # calm water
    assert doc["total_mass_kg"] == pytest.approx(302.0)
    assert [s["heel_deg"] for s in doc["states"]] == [0.0, 10.0, 20.0, 30.0, 40.0]
    for s in doc["states"]:
        assert STATE_KEYS <= set(s)
        assert s["converged"] is True
        assert [b["name"] for b in s["bags"]] == ["port", "stbd"]
        for b in s["bags"]:
            assert BAG_KEYS <= set(b)
    assert set(doc["summary"]) >= SUMMARY_KEYS
    assert set(doc["summary"]["ship_criteria"]) == CRITERIA_KEYS
    # a symmetric box: GZ(0) = 0 and stable upright
    assert doc["states"][0]["gz_m"] == pytest.approx(0.0, abs=1e-6)
    assert doc["summary"]["gm0_m"] > 0
    rows = list(csv.DictReader(io.StringIO((out / "curve.csv").read_text())))
    assert len(rows) == 5
    assert (out / "curve.png").stat().st_size > 0
    for h in ("+000.0", "+010.0", "+020.0", "+030.0", "+040.0"):
        d = out / "meshes" / f"heel_{h}"
        assert sorted(p.name for p in d.glob("*.ply")) == ["hull.ply", "port.ply", "stbd.ply"]
        assert sorted(p.name for p in d.glob("*.vtu")) == [
            "hull.vtu", "port.vtu", "stbd.vtu", "straps.vtu", "waterplane.vtu"]  # fmt: skip
    assert [p for p in out.rglob("*.tmp")] == []
    import trimesh

    d = out / "meshes" / "heel_+030.0"
    hull = trimesh.load(d / "hull.ply", process=False)
    assert hull.is_watertight and hull.volume == pytest.approx(2.0 * 1.0 * 0.5, rel=1e-9)
    port = trimesh.load(d / "port.ply", process=False)
    design = doc["states"][3]["bags"][0]["design_volume_m3"]
    assert port.is_watertight and port.volume == pytest.approx(design, rel=1e-9)
    # world frame: heeled 30 deg, the hull straddles the water plane z = 0
    assert hull.bounds[0][2] < 0.0 < hull.bounds[1][2]


def test_end_to_end_overrides_stamped(box_file, capsys):
    rc = eqsolve_main([str(box_file), "--method", "drainage", "--heel", "0,20", "--pressure",
                   "30000", "--rigid", "--json", "--quiet"])  # fmt: skip
    out, err = capsys.readouterr()
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["settings"]["pressure_override_Pa"] == 30000.0
    assert doc["settings"]["rigid"] is True
    assert all(b["design_pressure_Pa"] == 30000.0 for s in doc["states"] for b in s["bags"])


def test_end_to_end_drainage_table(tmp_path, box_file):
    r = run_eqsolve(box_file, "--method", "drainage", "--heel", "-20:10:20", "--pressure", "30000")
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stdout.splitlines()
    assert "method drainage, rigid bags" in lines[0]
    assert len([ln for ln in lines if ln.strip().endswith("yes")]) == 5


def test_heel_labels_that_would_collide_get_more_digits():
    assert output._unique_labels([2.25, 2.2, 30.0]) == [
        "heel_+2.250000", "heel_+2.200000", "heel_+030.0"]  # fmt: skip


def test_default_problem_is_the_bundled_one():
    import importlib.resources

    ref = importlib.resources.files("eqsolve").joinpath("problems", common.DEFAULT_PROBLEM)
    assert ref.is_file()
    p = common.load(None)
    assert p.file is not None and p.file.name == common.DEFAULT_PROBLEM
