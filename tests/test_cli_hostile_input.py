"""Hostile input through the command line, as a user meets it: one `eqsolve: error:` line
before any solve, exit 2, DIR left byte for byte; hostile heels and --out paths."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from eqsolve.errors import InputError
from eqsolve.model import bounds
from eqsolve.model.loader import load_problem
from generic import BARGE, edited, run_eqsolve, sphere_barge_table, write_problem


# --------------------------------------------------------------------------- end to end
#
# The examples of the results and stderr families as a user meets them, DIR hashed
# before and after: `python -m eqsolve` in a subprocess where the process is what is
# tested (stderr as the terminal shows it, with what C libraries print; the umask; an
# internal error's log), cli.main in this process where only the command's answer is.
# Drainage on the barge at two heels keeps each solve to a few seconds.

SRC = Path(__file__).parents[1] / "src"


def _eqsolve(*args, code=None, env=None, umask=None, timeout=600):
    """`python -m eqsolve ARGS` (or `python -c CODE ARGS`) with this tree's package."""
    environ = dict(os.environ)
    environ["PYTHONPATH"] = os.pathsep.join([str(SRC), *filter(None, [environ.get("PYTHONPATH")])])
    environ.update(env or {})
    head = [sys.executable, "-c", code] if code is not None else [sys.executable, "-m", "eqsolve"]
    kwargs = {"umask": umask} if umask is not None else {}
    return subprocess.run([*head, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=environ, **kwargs)  # fmt: skip


def _tree(d: Path) -> dict:
    """Every path below d (d included): its kind, mode and (files) SHA-256; for folders
    the sorted listing. Byte for byte, folder for folder."""
    out = {}
    for p in [d, *sorted(d.rglob("*"))]:
        st = p.lstat()
        if p.is_dir() and not p.is_symlink():
            out[str(p.relative_to(d))] = ("dir", st.st_mode, sorted(os.listdir(p)))
        else:
            out[str(p.relative_to(d))] = ("file", st.st_mode, hashlib.sha256(p.read_bytes()).hexdigest())
    return out


def _only_line(stderr: str, start="eqsolve: error: ") -> str:
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(start), stderr
    return lines[0]


BARGE_RUN = ("--method", "drainage", "--heel", "0,10")


@pytest.fixture(scope="module")
def earlier(tmp_path_factory):
    """DIR holding the complete results of an earlier run (other heels) and a file of the
    user's: what every failing run below must leave exactly as it is."""
    d = tmp_path_factory.mktemp("earlier") / "out"
    r = _eqsolve(BARGE, "--method", "drainage", "--heel", "0,5",
                 "--out", d, "--export-meshes", "--quiet", umask=0o027)  # fmt: skip
    assert r.returncode == 0 and r.stderr == "", r.stderr
    (d / "notes.txt").write_text("mine\n")
    return d


def _copy_of(earlier, tmp_path) -> Path:
    import shutil

    out = tmp_path / "out"
    shutil.copytree(earlier, out, symlinks=True)
    return out


CJK_NAME = "直升机浮筒"


def _named_bag(tmp_path, name, problem_name=None) -> Path:
    data = sphere_barge_table()
    data["bag"][0]["name"] = name
    if problem_name is not None:
        data["name"] = problem_name
    for strap in data["strap"]:
        if strap["bag"] == "port":
            strap["bag"] = name
    return write_problem(tmp_path, data)


def test_cli_a_300_character_bag_name_is_refused_before_solving(tmp_path, earlier):
    out = _copy_of(earlier, tmp_path)
    before = _tree(out)
    r = run_eqsolve(_named_bag(tmp_path, "b" * 300), *BARGE_RUN, "--out", out, "--export-meshes")
    assert r.returncode == 2
    line = _only_line(r.stderr)  # no progress line either: nothing was solved
    assert ": bag[0].name: is 300 characters long, more than the limit of 256" in line
    assert r.stdout == "" and _tree(out) == before


def test_cli_the_longest_bag_name_makes_a_valid_mesh_file(tmp_path, earlier):
    """256 characters of CJK (768 bytes of UTF-8, three times what a file name may have):
    the mesh file's name is cut and hashed (safe_name), and the run succeeds."""
    from eqsolve.report.files import safe_name

    name = "名" * bounds.MAX_NAME_CHARS
    out = _copy_of(earlier, tmp_path)
    r = run_eqsolve(_named_bag(tmp_path, name, CJK_NAME), *BARGE_RUN, "--out", out,
                 "--export-meshes", "--quiet", "--json")  # fmt: skip
    # --quiet: not a line, though the figure's title is in a script its font may lack
    assert r.returncode == 0 and r.stderr == "", r.stderr
    doc = json.loads(r.stdout)
    assert doc["states"][0]["bags"][0]["name"] == name
    assert json.loads((out / "curve.json").read_text()) == doc
    for heel in ("heel_+000.0", "heel_+010.0"):
        ply = out / "meshes" / heel / f"{safe_name(name)}.ply"
        assert len(ply.name.encode()) <= 255 and ply.read_bytes().startswith(b"ply\n")
    vtu = ply.with_suffix(".vtu")  # the ParaView file of the same part, the same cut
    assert len(vtu.name.encode()) <= 255 and vtu.is_file()
    assert sorted(p.name for p in ply.parent.iterdir()) == sorted(
        [ply.name, "hull.ply", "starboard.ply", vtu.name, "hull.vtu", "starboard.vtu",
         "straps.vtu", "waterplane.vtu"])  # fmt: skip
    # the earlier run's port.ply files and the user's file are not this run's: left alone
    assert (out / "meshes" / "heel_+005.0" / "port.ply").is_file()
    assert (out / "meshes" / "heel_+000.0" / "port.ply").is_file()
    assert (out / "notes.txt").read_text() == "mine\n"
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []


@pytest.mark.parametrize("obstacle, named", [
    ("curve.json is a folder", "curve.json is a folder, not a results file"),
    ("meshes is a file", "meshes is a file, not a folder"),
    ("meshes is read-only", "meshes is not writable"),
])  # fmt: skip
def test_cli_an_obstacle_in_dir_is_exit_2_before_solving(tmp_path, earlier, obstacle, named):
    out = _copy_of(earlier, tmp_path)
    if obstacle == "curve.json is a folder":
        (out / "curve.json").unlink()
        (out / "curve.json").mkdir()
        (out / "curve.json" / "x").write_text("a file of the user's\n")
    elif obstacle == "meshes is a file":
        import shutil

        shutil.rmtree(out / "meshes")
        (out / "meshes").write_text("not a folder\n")
    else:
        if os.geteuid() == 0:
            pytest.skip("running as root: chmod does not stop root from writing, so a "
                        "read-only folder is no obstacle (the rollback is tested by "
                        "test_a_failure_while_moving_into_place_puts_the_old_files_back)")
        (out / "meshes").chmod(0o555)
    before = _tree(out)
    try:
        r = run_eqsolve(BARGE, *BARGE_RUN, "--out", out,
                     "--export-meshes")  # fmt: skip
        after = _tree(out)
    finally:
        if (out / "meshes").is_dir():
            (out / "meshes").chmod(0o755)
    assert r.returncode == 2
    line = _only_line(r.stderr)  # before solving: not one progress line
    assert line.startswith("eqsolve: error: command line: --out: ") and named in line, line
    assert after == before


def test_cli_an_obstacle_found_after_solving_leaves_dir_byte_for_byte(tmp_path, earlier):
    """A mesh file's place taken by a folder is only known once the heels are solved:
    the files already staged are dropped and DIR is as it was."""
    out = _copy_of(earlier, tmp_path)
    (out / "meshes" / "heel_+010.0" / "hull.ply").mkdir(parents=True)
    before = _tree(out)
    r = run_eqsolve(BARGE, *BARGE_RUN, "--out", out, "--export-meshes",
                 "--quiet")  # fmt: skip
    assert r.returncode == 2
    line = _only_line(r.stderr)
    assert "--out: " in line and "meshes/heel_+010.0/hull.ply is a folder" in line, line
    assert _tree(out) == before


def test_cli_results_files_get_the_users_umask(earlier):
    """The earlier run had umask 027: files 0640, folders 0750 (not mkstemp's 0600, nor a
    fixed 0644)."""
    paths = [earlier, *earlier.rglob("*")]
    files = [p for p in paths if p.is_file() and p.name != "notes.txt"]
    # curve.csv/.png/.json, straps.csv, meshes/curve.pvd; per heel the PLY of the hull
    # and two bags and the VTU of those three, the straps and the waterplane
    assert len(files) == 4 + 1 + 2 * (3 + 5)
    assert {p.stat().st_mode & 0o777 for p in files} == {0o640}
    assert {p.stat().st_mode & 0o777 for p in paths if p.is_dir()} == {0o750}


# Run eqsolve's console entry in a subprocess with eqsolve.api.solve wrapped: before the
# real solve it makes the noise of the issue (numpy floating-point warnings, a real
# CasADi "NaN detected" printout, a library deprecation warning), then it does what
# sys.argv[1] says: `input` raises bad input (exit 2), `boom` an internal error (3),
# `solve` solves (0).
NOISY_ENTRY = r"""
import sys, warnings
import numpy as np
import casadi as ca
import eqsolve.api as api
from eqsolve.errors import InputError

real = api.solve
what = sys.argv.pop(1)

def noisy_solve(*args, **kwargs):
    np.exp(np.array([1000.0])); np.log(np.array([-1.0, 0.0])); np.float64(1e308) * 10
    warnings.warn("the default will change", DeprecationWarning)
    x = ca.SX.sym("x")
    s = ca.nlpsol("s", "ipopt", {"x": x, "f": ca.sqrt(x - 1) + x**2},
                  {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    s(x0=0.0)
    if what == "input":
        raise InputError("command line", "--heel", "heel 1e+308 deg is outside [-180, 180]")
    if what == "boom":
        1 / 0
    return real(*args, **kwargs)

api.solve = noisy_solve
from eqsolve.cli import main
sys.exit(main())
"""


@pytest.mark.parametrize("what, rc", [("input", 2), ("solve", 0)])
def test_cli_stderr_holds_only_eqsolve_lines_whatever_the_libraries_print(tmp_path, what, rc):
    out = tmp_path / "out"
    r = _eqsolve(what, BARGE, *BARGE_RUN, "--out", out,
                 code=NOISY_ENTRY)  # fmt: skip
    assert r.returncode == rc, r.stderr
    if rc == 2:
        assert _only_line(r.stderr) == ("eqsolve: error: command line: --heel: heel 1e+308 "
                                        "deg is outside [-180, 180]")  # fmt: skip
        assert not out.exists()
    else:
        assert r.stderr and all(ln.startswith("eqsolve: state ") for ln in r.stderr.splitlines()), \
            r.stderr  # fmt: skip
    if rc != 2:
        return
    # the same with --debug: every warning comes through (so the run above made noise)
    r = _eqsolve(what, BARGE, *BARGE_RUN, "--quiet", "--debug",
                 code=NOISY_ENTRY)  # fmt: skip
    assert r.returncode == rc
    for noise in ("RuntimeWarning: overflow", "DeprecationWarning", "NaN detected"):
        assert noise in r.stderr, r.stderr


def test_cli_an_internal_error_is_one_line_exit_3_and_a_log(tmp_path, earlier):
    out = _copy_of(earlier, tmp_path)
    before = _tree(out)
    cache = tmp_path / "cache"
    r = _eqsolve("boom", BARGE, *BARGE_RUN, "--out", out,
                 code=NOISY_ENTRY, env={"EQSOLVE_CACHE": str(cache)})  # fmt: skip
    assert r.returncode == 3
    line = _only_line(r.stderr, "eqsolve: internal error: ZeroDivisionError: division by zero "
                                "(details in ")  # fmt: skip
    log = Path(line.split("(details in ", 1)[1][:-1])
    assert log.parent == cache / "logs"
    text = log.read_text()
    assert "Traceback (most recent call last)" in text and "noisy_solve" in text
    assert _tree(out) == before


def _has_glyphs(text) -> bool:
    """Whether matplotlib's default font draws every character of text."""
    from matplotlib import font_manager
    from matplotlib.ft2font import FT2Font

    font = FT2Font(font_manager.findfont(font_manager.FontProperties()))
    return all(font.get_char_index(ord(c)) for c in text if not c.isspace())


def test_cli_a_cjk_problem_name_gives_no_matplotlib_lines(tmp_path):
    """Without --quiet (with it: test_cli_the_longest_bag_name_makes_a_valid_mesh_file)."""
    name = CJK_NAME
    data = sphere_barge_table()
    data["name"] = f"{name} barge"
    path = write_problem(tmp_path, data)
    r = _eqsolve(path, *BARGE_RUN, "--out", tmp_path / "out")
    assert r.returncode == 0
    lines = r.stderr.splitlines()
    assert all(ln.startswith("eqsolve: ") for ln in lines), r.stderr
    notes = [ln for ln in lines if ln.startswith("eqsolve: warning: ")]
    if _has_glyphs(name):
        assert notes == []
    else:
        assert notes == [f"eqsolve: warning: the figures' font (DejaVu Sans) has no glyph for 5 "
                         f"characters of the names, drawn as empty boxes: {name}"]  # fmt: skip
    assert (tmp_path / "out" / "curve.png").read_bytes().startswith(b"\x89PNG")


def test_a_pressure_override_beyond_the_bound_names_the_option(tmp_path):
    problem = load_problem(write_problem(tmp_path, sphere_barge_table()))
    for value in (1.0e300, {"port": 2.0e9}):
        with pytest.raises(InputError) as info:
            problem.with_pressure(value)
        assert info.value.field == "--pressure" and "1e+09" in info.value.message
    assert problem.with_pressure(1.0e9).bags[0].pressure == 1.0e9


# --------------------------------------------------------------------------- arguments


HOSTILE_HEELS = ["0:5e-324:90", "-1e308:1:1e308", "0:1:1e400", "nan:1:10"]


def _study_file(tmp_path, heel) -> Path:
    (tmp_path / "barge.toml").write_text((BARGE).read_text())
    path = tmp_path / "study.toml"
    path.write_text(f'problem = "barge.toml"\nmethod = "drainage"\nheel = "{heel}"\n'
                    "[axes]\npressure = [20000.0]\n")  # fmt: skip
    return path


@pytest.mark.parametrize("spec", HOSTILE_HEELS)
@pytest.mark.parametrize("command", ["run", "study pressure", "study grid", "study limiting-cg",
                                     "study failures", "design"])  # fmt: skip
def test_hostile_heels_are_one_line_before_any_arithmetic(tmp_path, capsys, command, spec):
    """A step of 5e-324 would ask for 1.8e325 states, +-1e308 overflows START - STOP:
    exit 2 naming --heel (a study file: its `heel`) and nothing written, for every
    command that takes heels."""
    from eqsolve.cli import main

    out = tmp_path / "out"
    problem = str(BARGE)
    if command == "study grid":
        argv = ["study", "grid", str(_study_file(tmp_path, spec)), "--out", str(out)]
        field = ": heel: "
    else:
        argv = [*command.split(), problem, f"--heel={spec}", "--out", str(out), "--quiet"]
        field = "command line: --heel: "
        if command == "design":
            require = tmp_path / "require.csv"
            require.write_text("heel_deg,min_righting_moment_Nm\n10,100\n")
            argv += ["--require", str(require)]
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    assert field in _only_line(err)
    assert not out.exists()


def test_a_state_the_residuals_refuse_is_not_converged_through_the_command_line(
        monkeypatch, capsys):  # fmt: skip
    """The acceptance rule is applied to every method's states on the way out (the
    registry): with a tolerance no solve can meet, drainage's states are reported not
    converged with the residual as the reason, null values, exit 1."""
    import eqsolve.methods.registry as registry
    from eqsolve.cli import main
    from eqsolve.physics.acceptance import apply_acceptance

    monkeypatch.setattr(registry, "apply_acceptance", lambda record, weight, length:
                        apply_acceptance(record, weight, length, force_rtol=1e-300))  # fmt: skip
    rc = main([str(BARGE), *BARGE_RUN, "--json", "--quiet"])
    out, err = capsys.readouterr()
    assert rc == 1
    states = json.loads(out)["states"]
    assert [s["converged"] for s in states] == [False, False]
    assert all(s["failure"].startswith("the residual vertical_force_N") for s in states)
    assert all(s["righting_moment_Nm"] is None and s["residuals"] for s in states)
    assert _only_line(err, "eqsolve: warning: 2 of 2 states did not converge")


@pytest.mark.parametrize("out, message", [
    (lambda t: t / ("a" * 256) / "x", "a name in the path is 256 bytes, more than the file "
                                       "system's 255"),
    (lambda t: t / "/".join(["b" * 200] * 21), "the path is longer than 4096 bytes"),
    (lambda t: t / "file" / "out", "is not a directory, cannot create"),
])  # fmt: skip
def test_an_impossible_out_path_is_one_line_before_solving(tmp_path, capsys, out, message):
    from eqsolve.cli import main

    (tmp_path / "file").write_text("a file, not a folder\n")
    before = _tree(tmp_path)
    rc = main([str(BARGE), *BARGE_RUN, "--out", str(out(tmp_path))])
    line = _only_line(capsys.readouterr().err)  # no progress line: nothing solved
    assert rc == 2 and line.startswith("eqsolve: error: command line: --out: ") and message in line
    assert _tree(tmp_path) == before


def test_the_element_cap_through_the_command_line(tmp_path, capsys):
    from eqsolve.cli import main

    data = edited(sphere_barge_table(), lambda d: d["bag"][0].update(mesh_size=0.03))
    path = write_problem(tmp_path, data)
    assert main([str(path), *BARGE_RUN, "--max-elements", "1000"]) == 2
    line = _only_line(capsys.readouterr().err)
    assert ": bag[0].mesh_size: bag 'port': this mesh_size gives about 1280 triangles" in line
    for bad in ("0", "1.5", "1e400", "many"):
        assert main([str(path), *BARGE_RUN, "--max-elements", bad]) == 2
        assert "command line: --max-elements: " in _only_line(capsys.readouterr().err)
