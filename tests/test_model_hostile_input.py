"""Hostile input, faults and false results (issue 19): each example gives its clean outcome.

In-process: the loader and the physical checks raise one InputError naming the field
(the command line prints it as one `eqsolve: error:` line, exit 2); the results writer
leaves DIR as it was when a run fails; the last-resort guard turns an escaped
exception into one line and a log file; the acceptance rule refuses a state whose
numbers are not finite or whose residuals are large. The bounds are those of
docs/robustness.md (eqsolve.model.bounds).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.model import bounds
from eqsolve.model.checks import check_physics
from eqsolve.model.loader import load_problem

sys.path.insert(0, str(Path(__file__).parent))
from test_problem_file import barge, dumps  # noqa: E402

DATA = Path(__file__).parent / "data"
BUNDLED = Path(__file__).parents[1] / "src" / "eqsolve" / "problems" / "ac313_1to5.toml"


def _barge_spheres() -> dict:
    """The barge of the issue: mass 560, CG [2, 0, 0.05], box [2, 0, 0] of [4, 1, 0.6]."""
    return tomllib.loads((DATA / "barge_two_spheres.toml").read_text())


def _fuselage() -> dict:
    return tomllib.loads(BUNDLED.read_text())


def _write(tmp_path, data, name="problem.toml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else dumps(data), encoding="utf-8")
    return path


def _input_error(path, field, *, max_elements=None) -> InputError:
    """load_problem then check_physics (as the command line runs them): one InputError."""
    with pytest.raises(InputError) as info:
        problem = load_problem(path, check=False, max_elements=max_elements)
        check_physics(problem, max_elements=max_elements)
    err = info.value
    assert err.field == field, str(err)
    assert "\n" not in str(err) and len(str(err)) < 1000, str(err)
    return err


def _edited(data, edit):
    data = copy.deepcopy(data)
    edit(data)
    return data


# --------------------------------------------------------------------------- resources


def test_box_hull_mesh_size_1e_4_is_refused_with_the_estimate(tmp_path):
    data = _edited(_barge_spheres(), lambda d: d["body"]["hull"].update(mesh_size=1.0e-4))
    err = _input_error(_write(tmp_path, data), "body.hull.mesh_size")
    # box_mesh makes 4 (n0 n1 + n1 n2 + n0 n2) triangles, n = ceil(side / h)
    assert "2.8e+09 triangles" in err.message and "--max-elements" in err.message


def test_bag_mesh_size_1e_4_is_refused(tmp_path):
    data = _edited(_barge_spheres(), lambda d: d["bag"][1].update(mesh_size=1.0e-4))
    err = _input_error(_write(tmp_path, data), "bag[1].mesh_size")
    assert "9.68e+07 triangles" in err.message  # 20 f^2, f = ceil(1.1 r / h) = 2200


def test_cylinder_bag_of_1e5_m_is_refused(tmp_path):
    data = _edited(barge(), lambda d: d["bag"][0].update(length=1.0e5))
    err = _input_error(_write(tmp_path, data), "bag[0].length")
    assert "<= 10000" in err.message


def test_box_of_1000_km_is_refused(tmp_path):
    data = _edited(_barge_spheres(), lambda d: d["body"]["hull"].update(size=[1.0e6, 1.0, 0.6]))
    _input_error(_write(tmp_path, data), "body.hull.size[0]")


def test_dev_zero_is_not_a_problem_file():
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    err = _input_error("/dev/zero", "file")
    assert "device" in err.message


def test_a_fifo_does_not_block(tmp_path):
    fifo = tmp_path / "problem.toml"
    os.mkfifo(fifo)
    err = _input_error(fifo, "file")
    assert "FIFO" in err.message


def test_a_directory_is_not_a_problem_file(tmp_path):
    err = _input_error(tmp_path, "file")
    assert "directory" in err.message


def test_a_problem_file_above_the_size_cap(tmp_path):
    path = _write(tmp_path, dumps(_barge_spheres()) + "#" * bounds.MAX_PROBLEM_BYTES)
    err = _input_error(path, "file")
    assert str(bounds.MAX_PROBLEM_BYTES) in err.message


def test_the_element_cap_is_a_parameter(tmp_path):
    # A sphere bag of r = 0.2 m at h = 0.03 m: f = ceil(7.33) = 8, 20 f^2 = 1280
    # triangles; the hull has 496 (box), the other bag 180 (f = 3).
    data = _edited(_barge_spheres(), lambda d: d["bag"][0].update(mesh_size=0.03))
    path = _write(tmp_path, data)
    err = _input_error(path, "bag[0].mesh_size", max_elements=1000)
    assert "1280 triangles" in err.message and "limit of 1000" in err.message
    # Within each part's cap, but not together: the largest part is named.
    err = _input_error(path, "bag[0].mesh_size", max_elements=1500)
    assert "1956 triangles" in err.message and "together" in err.message
    problem = load_problem(path, max_elements=2000)  # raised: loads and checks
    assert problem.bags[0].mesh_size == 0.03


def test_the_element_cap_must_be_a_positive_integer(tmp_path):
    path = _write(tmp_path, _barge_spheres())
    for bad in (0, -5, 1.5, True):
        with pytest.raises(InputError) as info:
            load_problem(path, max_elements=bad)
        assert info.value.field == "--max-elements"


def test_a_fuselage_grid_too_fine_is_refused_before_meshing(tmp_path, monkeypatch):
    import eqsolve.geometry.marching as marching

    def no_meshing(*args, **kwargs):
        raise AssertionError("meshed before the estimate refused it")

    monkeypatch.setattr(marching, "contour", no_meshing)
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(mesh_size=0.002))
    err = _input_error(_write(tmp_path, data), "body.hull.mesh_size")
    assert "triangles" in err.message or "cells" in err.message


# --------------------------------------------------------------------------- bounds


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d["environment"].update(water_density=1.0e300), "environment.water_density"),
        (lambda d: d["body"].update(center_of_gravity=[1.0e300, 0.0, 0.05]),
         "body.center_of_gravity[0]"),
        (lambda d: d["bag"][0].update(center=[2.0, -1.0e6, 0.0], rigid=True),
         "bag[0].center[1]"),
        (lambda d: d["body"].update(mass=1.0e300), "body.mass"),
        (lambda d: d["bag"][0].update(pressure=1.0e300), "bag[0].pressure"),
        (lambda d: d["bag"][0].update(youngs_modulus=1.0e300), "bag[0].youngs_modulus"),
        (lambda d: d["bag"][0].update(thickness=5.0), "bag[0].thickness"),
        (lambda d: d["bag"][0].update(radius=1.0e-9), "bag[0].radius"),
        (lambda d: d.update(environment={"gravity": 1.0e300}), "environment.gravity"),
        (lambda d: d["strap"][0].update(anchor=[1.9, -0.5, 1.0e5]), "strap[0].anchor[2]"),
        (lambda d: d.update(name="x" * 300), "name"),
        (lambda d: d["bag"][0].update(name="p" * 300), "bag[0].name"),
    ],
)  # fmt: skip
def test_extreme_numbers_are_refused_by_the_documented_bounds(tmp_path, edit, field):
    _input_error(_write(tmp_path, _edited(_barge_spheres(), edit)), field)


def test_the_bounds_admit_the_test_problems_and_the_bundled_model():
    for path in (DATA / "barge_two_spheres.toml", DATA / "plate_on_cylinder_bag.toml", BUNDLED):
        load_problem(path)


# --------------------------------------------------------------------------- loader escapes


def test_fuselage_wing_ahead_of_the_nose_is_refused(tmp_path):
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(wing_x0=-1.0))
    err = _input_error(_write(tmp_path, data), "body.hull.wing_x0")
    assert "nose_x" in err.message


def test_fuselage_mesh_size_1e300_is_refused(tmp_path):
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(mesh_size=1.0e300))
    _input_error(_write(tmp_path, data), "body.hull.mesh_size")


def test_fuselage_mesh_coarser_than_its_thinnest_part_is_refused(tmp_path):
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(mesh_size=0.5))
    err = _input_error(_write(tmp_path, data), "body.hull.mesh_size")
    assert "coarser" in err.message and "boom_radius_aft" in err.message


@pytest.mark.parametrize("hull, bag, field", [
    ({"kind": "box", "center": [2.0, 0.0, 0.0], "size": [4.0, 1.0, 0.6], "mesh_size": 0.61},
     None, "body.hull.mesh_size"),
    ({"kind": "cylinder", "center": [2.0, 0.0, 0.0], "axis": [1.0, 0.0, 0.0], "radius": 0.4,
      "length": 4.0, "mesh_size": 0.41}, None, "body.hull.mesh_size"),
    ({"kind": "sphere", "center": [2.0, 0.0, 0.0], "radius": 1.0, "mesh_size": 1.01},
     None, "body.hull.mesh_size"),
    (None, {"mesh_size": 0.21}, "bag[0].mesh_size"),  # a sphere bag of radius 0.2
])  # fmt: skip
def test_no_mesh_may_be_coarser_than_its_part(tmp_path, hull, bag, field):
    """The not-coarser rule of every kind with a mesh_size (a fuselage: above)."""
    data = _barge_spheres()
    if hull is not None:
        data["body"]["hull"] = hull
    if bag is not None:
        data["bag"][0].update(bag)
    err = _input_error(_write(tmp_path, data), field)
    assert "coarser than" in err.message
    ok = float(err.message.split("(")[1].split(" m)")[0])  # the limit it names: accepted
    if hull is not None:
        data["body"]["hull"]["mesh_size"] = ok
    else:
        data["bag"][0]["mesh_size"] = ok
    load_problem(_write(tmp_path, data), check=False)


def test_a_fuselage_that_cannot_be_meshed_names_body_hull(tmp_path, monkeypatch):
    import eqsolve.geometry.hulls.fuselage as fuselage

    def fails(*args, **kwargs):
        raise RuntimeError("marching tetrahedra did not give a closed manifold surface")

    monkeypatch.setattr(fuselage, "contour", fails)
    fuselage._fuselage_mesh_cached.cache_clear()
    # a mesh size no other test uses, so that no cached mesh answers
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(mesh_size=0.0499))
    try:
        err = _input_error(_write(tmp_path, data), "body.hull")
    finally:
        fuselage._fuselage_mesh_cached.cache_clear()
    assert "could not be meshed" in err.message


def test_5000_nested_arrays_are_one_toml_error(tmp_path):
    path = _write(tmp_path, "x = " + "[" * 5000 + "]" * 5000 + "\n")
    err = _input_error(path, "<toml>")
    assert "nested" in err.message


def test_a_5000_digit_integer_is_one_toml_error(tmp_path):
    path = _write(tmp_path, 'name = "x"\nmass = ' + "9" * 5000 + "\n")
    _input_error(path, "<toml>")


def test_a_symlink_loop_is_refused(tmp_path):
    loop = tmp_path / "problem.toml"
    loop.symlink_to(tmp_path / "other.toml")
    (tmp_path / "other.toml").symlink_to(loop)
    err = _input_error(loop, "file")
    assert "cannot read" in err.message


def test_a_mesh_file_name_of_300_characters_names_the_field(tmp_path):
    data = _edited(_barge_spheres(), lambda d: d["body"].update(hull={"kind": "mesh",
                                                                     "file": "h" * 300 + ".stl"}))
    err = _input_error(_write(tmp_path, data), "body.hull.file")
    assert "name too long" in err.message.lower() or "cannot open" in err.message


def test_a_mesh_file_that_is_a_fifo_does_not_block(tmp_path):
    os.mkfifo(tmp_path / "hull.stl")
    data = _edited(_barge_spheres(), lambda d: d["body"].update(hull={"kind": "mesh",
                                                                     "file": "hull.stl"}))
    err = _input_error(_write(tmp_path, data), "body.hull.file")
    assert "not a regular file" in err.message


def test_a_key_with_a_newline_stays_on_one_line(tmp_path):
    path = _write(tmp_path, dumps(_barge_spheres()) + '\n[environment2]\n"a\\nb" = 1\n')
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert "\n" not in str(info.value)


# --------------------------------------------------------------------------- results files


def _results(bag_names=("port", "stbd"), heels=(0.0, 10.0)):
    """A document and a curve of the shape write_results reads (no solve)."""
    from types import SimpleNamespace

    from eqsolve.geometry.primitives import box_mesh

    cube = box_mesh((0.0, 0.0, 0.0), (0.2, 0.2, 0.2), 0.1)
    states, records = [], []
    for h in heels:
        rec = {"heel_deg": h, "righting_moment_Nm": 10.0 * h, "gz_m": 0.01 * h, "trim_deg": 0.0,
               "cg_height_m": 0.1, "cg_world_m": [0.0, 0.0, 0.1], "potential_J": -1.0,
               "converged": True, "iterations": 3, "wall_s": 0.1,
               "residuals": {"vertical_force_N": 0.0, "trim_moment_Nm": 0.0},
               "bags": [{"name": b, "volume_m3": 0.008} for b in bag_names]}  # fmt: skip
        records.append(rec)
        meshes = {"hull": cube, **{b: cube for b in bag_names}}
        states.append(SimpleNamespace(record=rec, history=None, meshes=meshes))
    document = {"problem": {"name": "cube"}, "method": "drainage",
                "settings": {"bag_model": "rigid"}, "states": records, "summary": {}}  # fmt: skip
    return document, SimpleNamespace(states=states)


def _snapshot(d: Path) -> dict:
    """Every path below d: its kind, mode and (files) SHA-256 of its bytes."""
    out = {}
    for p in sorted(d.rglob("*")):
        st = p.lstat()
        digest = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None
        out[str(p.relative_to(d))] = (p.is_dir(), st.st_mode, digest)
    return out


def _earlier_results(tmp_path) -> Path:
    from eqsolve.report.files import write_results

    out = tmp_path / "out"
    document, curve = _results(heels=(0.0, 5.0))
    write_results(out, document, curve, export_meshes=True)
    (out / "notes.txt").write_text("mine\n")
    return out


def test_results_are_written_together_and_nothing_is_left_behind(tmp_path):
    from eqsolve.report.files import write_results

    out = _earlier_results(tmp_path)
    document, curve = _results(heels=(0.0, 10.0))
    written = write_results(out, document, curve, export_meshes=True)
    assert written[-1] == out / "curve.json"  # moved last
    assert json.loads((out / "curve.json").read_text()) == json.loads(json.dumps(document))
    assert (out / "meshes" / "heel_+010.0" / "port.ply").is_file()
    assert (out / "notes.txt").read_text() == "mine\n"  # not this run's: untouched
    assert [p for p in out.iterdir() if p.name.startswith(".")] == []


def test_a_failure_after_the_first_staged_file_leaves_dir_byte_for_byte(tmp_path, monkeypatch):
    import eqsolve.report.files as files

    out = _earlier_results(tmp_path)
    before = _snapshot(out)
    real = files._write_new
    calls = []

    def fail_second(path, data, mode):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        real(path, data, mode)

    monkeypatch.setattr(files, "_write_new", fail_second)
    document, curve = _results(heels=(0.0, 10.0))
    with pytest.raises(OSError, match="No space"):
        files.write_results(out, document, curve, export_meshes=True)
    assert len(calls) == 2
    assert _snapshot(out) == before


def test_a_failure_while_moving_into_place_puts_the_old_files_back(tmp_path, monkeypatch):
    import eqsolve.report.files as files

    out = _earlier_results(tmp_path)
    before = _snapshot(out)
    real = os.replace
    moves = []

    def fail_third_move(src, dst):
        if not str(src).endswith(".new"):
            return real(src, dst)  # staging a file, or putting an old one back
        moves.append(dst)
        if len(moves) == 3:
            raise PermissionError(13, "Permission denied", str(dst))
        return real(src, dst)

    monkeypatch.setattr(files.os, "replace", fail_third_move)
    document, curve = _results(heels=(0.0, 10.0))
    with pytest.raises(PermissionError):
        files.write_results(out, document, curve, export_meshes=True)
    assert len(moves) == 3
    assert _snapshot(out) == before


@pytest.mark.parametrize("obstacle", ["curve.json is a directory", "meshes is a file"])
def test_an_obstacle_in_dir_changes_nothing(tmp_path, obstacle):
    from eqsolve.report.files import write_results

    out = tmp_path / "out"
    out.mkdir()
    (out / "curve.csv").write_text("earlier\n")
    if obstacle == "curve.json is a directory":
        (out / "curve.json").mkdir()
    else:
        (out / "meshes").write_text("not a folder\n")
    before = _snapshot(out)
    document, curve = _results()
    with pytest.raises(OSError):
        write_results(out, document, curve, export_meshes=True)
    assert _snapshot(out) == before


def test_a_failed_write_into_a_new_dir_removes_it(tmp_path, monkeypatch):
    import eqsolve.report.files as files

    def broken(*args, **kwargs):
        raise RuntimeError("the figure could not be drawn")

    monkeypatch.setattr(files, "curve_png", broken)
    document, curve = _results()
    with pytest.raises(RuntimeError):
        files.write_results(tmp_path / "new" / "out", document, curve)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600)])
def test_results_files_get_the_users_umask(tmp_path, umask, mode):
    from eqsolve.report.files import atomic_write, write_results

    old = os.umask(umask)
    try:
        document, curve = _results()
        write_results(tmp_path / "out", document, curve, export_meshes=True)
        atomic_write(tmp_path / "single.csv", "x\n")
    finally:
        os.umask(old)
    files = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert len(files) == 3 + 2 * 3 + 1
    assert {p.stat().st_mode & 0o777 for p in files} == {mode}


def test_bag_names_become_valid_file_names():
    from eqsolve.report.files import NAME_BYTES, safe_name

    long_a, long_b = "a" * 299 + "x", "a" * 299 + "y"
    for name in (long_a, "名" * 300, "a/b\\c\0d\ne"):
        s = safe_name(name)
        assert len((s + ".ply").encode("utf-8")) <= 255 and len(s.encode()) <= NAME_BYTES
        assert not any(c in s for c in "/\\\0\n")
    assert safe_name(long_a) != safe_name(long_b)
    assert safe_name("port") == "port" and safe_name("..") == "_"


def test_a_file_name_of_252_bytes_is_written_atomically(tmp_path):
    """84 CJK characters: a valid name, whose temporary file beside it must be too."""
    from eqsolve.report.files import atomic_write

    path = atomic_write(tmp_path / ("名" * 84), "x\n")
    assert len(path.name.encode()) == 252 and path.read_text() == "x\n"
    assert os.listdir(tmp_path) == [path.name]


def test_a_300_character_bag_name_is_written(tmp_path):
    from eqsolve.report.files import safe_name, write_results

    name = "b" * 300
    document, curve = _results(bag_names=(name,))
    write_results(tmp_path, document, curve, export_meshes=True)
    assert (tmp_path / "meshes" / "heel_+010.0" / f"{safe_name(name)}.ply").is_file()


# --------------------------------------------------------------------------- the guard


def _boom(argv):
    def inner():
        raise ZeroDivisionError("float division by zero\nin the waterplane GM")

    inner()


def test_an_escaped_exception_is_one_line_exit_3_and_a_log(tmp_path, monkeypatch, capsys):
    from eqsolve.cli.guard import run_guarded

    monkeypatch.setenv("EQSOLVE_CACHE", str(tmp_path / "cache"))
    rc = run_guarded(_boom, ["problem.toml", "--heel", "0"])
    err = capsys.readouterr().err
    assert rc == 3
    lines = err.splitlines()
    assert len(lines) == 1, err
    head = "eqsolve: internal error: ZeroDivisionError: float division by zero in the waterplane GM"
    assert lines[0].startswith(head + " (details in "), err
    log = Path(lines[0][len(head + " (details in "):-1])
    assert log.parent == tmp_path / "cache" / "logs" and f"-{os.getpid()}" in log.name
    text = log.read_text()
    assert "Traceback (most recent call last)" in text and "in inner" in text
    assert "'--heel'" in text


def test_debug_prints_the_traceback_instead(tmp_path, monkeypatch, capsys):
    from eqsolve.cli.guard import run_guarded

    monkeypatch.setenv("EQSOLVE_CACHE", str(tmp_path / "cache"))
    assert run_guarded(_boom, [], debug=True) == 3
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "in inner" in err
    assert err.splitlines()[-1].startswith("eqsolve: internal error: ZeroDivisionError")
    assert not (tmp_path / "cache").exists()


def test_the_guard_passes_exit_codes_input_errors_and_interrupts(tmp_path, monkeypatch, capsys):
    from eqsolve.cli.guard import run_guarded

    monkeypatch.setenv("EQSOLVE_CACHE", str(tmp_path / "cache"))
    assert run_guarded(lambda argv: 1, []) == 1
    assert run_guarded(lambda argv: None, []) == 0

    def bad_input(argv):
        raise InputError("command line", "--heel", "must be finite")

    assert run_guarded(bad_input, []) == 2
    assert capsys.readouterr().err == "eqsolve: error: command line: --heel: must be finite\n"

    def interrupted(argv):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_guarded(interrupted, [])


def test_an_unwritable_log_folder_still_gives_one_line(tmp_path, monkeypatch, capsys):
    from eqsolve.cli.guard import run_guarded

    (tmp_path / "cache").write_text("a file where the cache folder should be\n")
    monkeypatch.setenv("EQSOLVE_CACHE", str(tmp_path / "cache"))
    assert run_guarded(_boom, []) == 3
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and "no log file" in lines[0] and "--debug" in lines[0]


def test_library_noise_stays_off_stderr_and_user_warnings_are_one_line(capsys):
    import warnings

    from eqsolve.cli.guard import quiet_noise

    with quiet_noise() as noise:
        np.log(np.array([-1.0, 0.0]))  # numpy: invalid value, divide by zero
        warnings.warn("overflow encountered in exp", RuntimeWarning)
        warnings.warn("Glyph 21517 (\\N{CJK UNIFIED IDEOGRAPH-540D}) missing from font(s) "
                      "DejaVu Sans.", UserWarning)  # fmt: skip
        sys.stderr.write("CasADi - 2026-12-17 WARNING(\"nlp_grad_f failed: NaN detected\")"
                         " [.../oracle_function.cpp:411]\n")  # fmt: skip
        sys.stderr.write("[####----]   1/2\r")
        warnings.warn("bag 'port' has no strap\non its outer side")
        warnings.warn("bag 'port' has no strap\non its outer side")
    err = capsys.readouterr().err
    assert err == ("[####----]   1/2\r"
                   "eqsolve: warning: bag 'port' has no strap on its outer side\n"
                   "eqsolve: warning: the figures' font (DejaVu Sans) has no glyph for 1 "
                   "character of the names, drawn as empty boxes: \u540d\n")  # fmt: skip
    assert any("NaN detected" in k for k in noise.suppressed)
    assert any("Glyph" in k for k in noise.suppressed)


def test_under_quiet_the_missing_glyphs_are_not_mentioned(capsys):
    import warnings

    from eqsolve.cli.guard import quiet_noise

    with quiet_noise(quiet=True) as noise:
        warnings.warn("Glyph 21517 (\\N{CJK UNIFIED IDEOGRAPH-540D}) missing from font(s) "
                      "DejaVu Sans.", UserWarning)  # fmt: skip
    assert capsys.readouterr().err == ""
    assert list(noise.glyphs) == ["\u540d"]


def test_casadi_nan_printouts_are_kept_off_stderr(capsys):
    import casadi as ca

    from eqsolve.cli.guard import quiet_noise

    x = ca.SX.sym("x")
    solver = ca.nlpsol("s", "ipopt", {"x": x, "f": ca.sqrt(x - 1) + x**2},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    with quiet_noise() as noise:
        solver(x0=0.0)  # sqrt of a negative number at the start: NaN in the gradient
    assert solver.stats()["return_status"] == "Invalid_Number_Detected"
    assert capsys.readouterr().err == ""
    assert any("NaN detected" in k for k in noise.suppressed)


# --------------------------------------------------------------------------- acceptance


def _record(**changes):
    rec = {"heel_deg": 10.0, "righting_moment_Nm": 120.0, "gz_m": 0.022, "trim_deg": 0.3,
           "cg_height_m": 0.05, "cg_world_m": [2.0, -0.01, 0.05], "potential_J": -3.0,
           "converged": True, "iterations": 12,
           "residuals": {"vertical_force_N": 1e-7, "trim_moment_Nm": -2e-7}}  # fmt: skip
    rec.update(changes)
    return rec


W_BARGE = 5.5e3  # N: the barge, 560 kg (plus its bags) at 9.81 m/s^2
L_BARGE = 4.0  # m


def test_a_balanced_finite_state_is_accepted():
    from eqsolve.physics.acceptance import accept_state

    assert accept_state(_record(), W_BARGE, L_BARGE) == (True, None)


def test_a_null_righting_moment_is_not_converged():
    from eqsolve.physics.acceptance import accept_state

    ok, why = accept_state(_record(righting_moment_Nm=None, gz_m=None), W_BARGE, L_BARGE)
    assert not ok and "righting_moment_Nm is null" in why


@pytest.mark.parametrize("key, value", [("gz_m", math.nan), ("trim_deg", math.inf),
                                        ("cg_world_m", [2.0, math.nan, 0.0]),
                                        ("cg_world_m", None), ("potential_J", "x"),
                                        ("cg_height_m", True)])  # fmt: skip
def test_every_reported_number_must_be_finite(key, value):
    from eqsolve.physics.acceptance import accept_state

    ok, why = accept_state(_record(**{key: value}), W_BARGE, L_BARGE)
    assert not ok and key in why


def test_a_vertical_force_residual_of_4e269_n_is_not_converged():
    from eqsolve.physics.acceptance import accept_state

    rec = _record(residuals={"vertical_force_N": 4e269, "trim_moment_Nm": 0.0})
    ok, why = accept_state(rec, W_BARGE, L_BARGE)
    assert not ok and "vertical_force_N" in why and "4e+269 N" in why and "55 N" in why


def test_the_residual_tolerances_are_relative_to_the_weight_and_length():
    from eqsolve.physics.acceptance import FORCE_RTOL, MOMENT_RTOL, accept_state

    f, m = FORCE_RTOL * W_BARGE, MOMENT_RTOL * W_BARGE * L_BARGE
    at = _record(residuals={"vertical_force_N": -0.999 * f, "trim_moment_Nm": 0.999 * m})
    assert accept_state(at, W_BARGE, L_BARGE)[0]
    over_f = _record(residuals={"vertical_force_N": 1.001 * f, "trim_moment_Nm": 0.0})
    over_m = _record(residuals={"vertical_force_N": 0.0, "trim_moment_Nm": -1.001 * m})
    assert accept_state(over_f, W_BARGE, L_BARGE)[1].startswith("the residual vertical_force_N")
    assert accept_state(over_m, W_BARGE, L_BARGE)[1].startswith("the residual trim_moment_Nm")
    missing = _record(residuals={"vertical_force_N": 0.0, "trim_moment_Nm": None})
    assert not accept_state(missing, W_BARGE, L_BARGE)[0]


def test_the_solvers_word_comes_first():
    from eqsolve.physics.acceptance import accept_state

    assert accept_state(_record(converged=False, failure="no trim equilibrium"), W_BARGE,
                        L_BARGE) == (False, "no trim equilibrium")  # fmt: skip
    assert accept_state(_record(converged=False), W_BARGE, L_BARGE)[1]


def test_apply_acceptance_nulls_what_was_not_reached():
    from eqsolve.physics.acceptance import apply_acceptance

    rec = _record(residuals={"vertical_force_N": 4e269, "trim_moment_Nm": 0.0})
    out = apply_acceptance(rec, W_BARGE, L_BARGE)
    assert out["converged"] is False and "vertical_force_N" in out["failure"]
    assert out["righting_moment_Nm"] is None and out["gz_m"] is None and out["cg_world_m"] is None
    assert out["heel_deg"] == 10.0 and out["residuals"] == rec["residuals"]
    assert rec["converged"] is True  # the input is not changed
    assert apply_acceptance(_record(), W_BARGE, L_BARGE) == _record()


def test_reference_length_is_the_hull_extent_along_x():
    from eqsolve.geometry.primitives import box_mesh
    from eqsolve.physics.acceptance import reference_length

    assert reference_length(box_mesh((2.0, 0.0, 0.0), (4.0, 1.0, 0.6), 0.25).vertices) == 4.0


def test_docs_state_the_bounds_the_code_applies():
    """docs/robustness.md and docs/file-format.md quote the constants of model.bounds."""
    from eqsolve.physics import acceptance

    robustness = (Path(__file__).parents[1] / "docs" / "robustness.md").read_text()
    file_format = (Path(__file__).parents[1] / "docs" / "file-format.md").read_text()
    B = bounds
    assert B.MAX_PROBLEM_BYTES == 1 << 20 and "1 MiB" in robustness and "1 MiB" in file_format
    assert B.MAX_MESH_FILE_BYTES == 64 << 20 and "64 MiB" in robustness
    assert f"{B.MAX_ELEMENTS:,}".replace(",", " ") in robustness
    assert f"{B.GRID_CELLS_PER_ELEMENT} x the triangle cap" in robustness
    for doc in (robustness, file_format):
        assert f"\\|x\\| <= {B.MAX_COORDINATE:.0e}".replace("e+0", "e") in doc
        assert f"[{B.MIN_LENGTH:.0e}, {B.MAX_LENGTH:.0e}] m".replace("e-0", "e-").replace(
            "e+0", "e") in doc  # fmt: skip
        assert f"[{B.WATER_DENSITY[0]:g}, {B.WATER_DENSITY[1]:.0e}]".replace("e+0", "e") in doc
    assert acceptance.FORCE_RTOL == acceptance.MOMENT_RTOL == 1e-2
    assert "<= 1e-2 W and" in robustness and "1e-2 W L" in robustness


def test_a_pressure_override_beyond_the_bound_names_the_option(tmp_path):
    problem = load_problem(_write(tmp_path, _barge_spheres()))
    for value in (1.0e300, {"port": 2.0e9}):
        with pytest.raises(InputError) as info:
            problem.with_pressure(value)
        assert info.value.field == "--pressure" and "1e+09" in info.value.message
    assert problem.with_pressure(1.0e9).bags[0].pressure == 1.0e9


def test_states_a_method_solved_are_accepted():
    """drainage on the barge: every converged state passes, with residuals at rounding."""
    import eqsolve
    from eqsolve.geometry import hull_mesh
    from eqsolve.physics.acceptance import accept_state, reference_length

    problem = load_problem(DATA / "barge_two_spheres.toml")
    doc = eqsolve.solve(problem, heels="0:30:90", method="drainage").to_dict()
    length = reference_length(hull_mesh(problem.body.hull).vertices)
    assert length == 4.0
    for state in doc["states"]:
        assert state["converged"] and accept_state(state, doc["weight_N"], length) == (True, None)
        assert abs(state["residuals"]["vertical_force_N"]) < 1e-9 * doc["weight_N"]


# --------------------------------------------------------------------------- end to end
#
# The examples of the results and stderr families as a user meets them: `python -m
# eqsolve` in a subprocess, stderr read as the terminal shows it, DIR hashed before and
# after. Drainage on the barge at two heels keeps each solve to a few seconds.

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
    r = _eqsolve(DATA / "barge_two_spheres.toml", "--method", "drainage", "--heel", "0,5",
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
    data = _barge_spheres()
    data["bag"][0]["name"] = name
    if problem_name is not None:
        data["name"] = problem_name
    for strap in data["strap"]:
        if strap["bag"] == "port":
            strap["bag"] = name
    return _write(tmp_path, data)


def test_cli_a_300_character_bag_name_is_refused_before_solving(tmp_path, earlier):
    out = _copy_of(earlier, tmp_path)
    before = _tree(out)
    r = _eqsolve(_named_bag(tmp_path, "b" * 300), *BARGE_RUN, "--out", out, "--export-meshes")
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
    r = _eqsolve(_named_bag(tmp_path, name, CJK_NAME), *BARGE_RUN, "--out", out,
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
        r = _eqsolve(DATA / "barge_two_spheres.toml", *BARGE_RUN, "--out", out,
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
    r = _eqsolve(DATA / "barge_two_spheres.toml", *BARGE_RUN, "--out", out, "--export-meshes",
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
    # curve.csv/.png/.json, meshes/curve.pvd; per heel the PLY of the hull and two bags
    # and the VTU of those three, the straps and the waterplane
    assert len(files) == 3 + 1 + 2 * (3 + 5)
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
    r = _eqsolve(what, DATA / "barge_two_spheres.toml", *BARGE_RUN, "--out", out,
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
    r = _eqsolve(what, DATA / "barge_two_spheres.toml", *BARGE_RUN, "--quiet", "--debug",
                 code=NOISY_ENTRY)  # fmt: skip
    assert r.returncode == rc
    for noise in ("RuntimeWarning: overflow", "DeprecationWarning", "NaN detected"):
        assert noise in r.stderr, r.stderr


def test_cli_an_internal_error_is_one_line_exit_3_and_a_log(tmp_path, earlier):
    out = _copy_of(earlier, tmp_path)
    before = _tree(out)
    cache = tmp_path / "cache"
    r = _eqsolve("boom", DATA / "barge_two_spheres.toml", *BARGE_RUN, "--out", out,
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
    data = _barge_spheres()
    data["name"] = f"{name} barge"
    path = _write(tmp_path, data)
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


# --------------------------------------------------------------------------- arguments


HOSTILE_HEELS = ["0:5e-324:90", "-1e308:1:1e308", "0:1:1e400", "nan:1:10"]


def _study_file(tmp_path, heel) -> Path:
    (tmp_path / "barge.toml").write_text((DATA / "barge_two_spheres.toml").read_text())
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
    problem = str(DATA / "barge_two_spheres.toml")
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
    rc = main([str(DATA / "barge_two_spheres.toml"), *BARGE_RUN, "--json", "--quiet"])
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
    rc = main([str(DATA / "barge_two_spheres.toml"), *BARGE_RUN, "--out", str(out(tmp_path))])
    line = _only_line(capsys.readouterr().err)  # no progress line: nothing solved
    assert rc == 2 and line.startswith("eqsolve: error: command line: --out: ") and message in line
    assert _tree(tmp_path) == before


def test_the_element_cap_through_the_command_line(tmp_path, capsys):
    from eqsolve.cli import main

    data = _edited(_barge_spheres(), lambda d: d["bag"][0].update(mesh_size=0.03))
    path = _write(tmp_path, data)
    assert main([str(path), *BARGE_RUN, "--max-elements", "1000"]) == 2
    line = _only_line(capsys.readouterr().err)
    assert ": bag[0].mesh_size: bag 'port': this mesh_size gives about 1280 triangles" in line
    for bad in ("0", "1.5", "1e400", "many"):
        assert main([str(path), *BARGE_RUN, "--max-elements", bad]) == 2
        assert "command line: --max-elements: " in _only_line(capsys.readouterr().err)
