"""The results files as a run leaves them: written together or not at all, DIR as it
was when a run fails, the user's umask, bag names made valid file names (report/files.py)."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import pytest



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
    assert len(files) == 4 + 2 * 3 + 1  # curve.csv/.png/.json, straps.csv; meshes; single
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
