"""Every file a user hands in goes through one guarded reader (eqsolve.readers): the
criteria and study files get exactly the problem file's guarantees. Each reproducer of
the hardening campaign is here: exit 2 with one `eqsolve: error:` line naming the file
and the field, no traceback, nothing written.
"""

import os
import subprocess
import sys
import time

import pytest

from eqsolve import readers
from eqsolve.cli import main as eqsolve_main
from eqsolve.errors import InputError
from eqsolve.report.criteria import load_criteria
from eqsolve.studies.study_file import MAX_CASES, load_study
from generic import BARGE, REPO


CRITERIA = """\
name = "one area"
[[criterion]]
name = "a"
kind = "area"
comparison = ">="
limit = LIMIT
from = FROM
to = 30.0
"""


def criteria_text(limit="0.05", frm="0.0"):
    return CRITERIA.replace("LIMIT", limit).replace("FROM", frm)


STUDY = f"""\
problem = "{BARGE}"
method = "drainage"
heel = "0"
[axes]
AXES
"""


def one_error(capsys, args):
    rc = eqsolve_main([str(a) for a in args])
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("eqsolve: error: "), err
    assert "Traceback" not in err
    return lines[0]


# --------------------------------------------------------------------------- criteria


@pytest.mark.parametrize("limit, frm, field", [
    ("1" + "0" * 200, "0.0", "criterion[0].limit"),
    ("0.05", "1" + "0" * 200, "criterion[0].from"),
    ("1e300", "0.0", "criterion[0].limit"),
])  # fmt: skip
def test_criteria_numbers_out_of_range(tmp_path, capsys, limit, frm, field):
    f = tmp_path / "c.toml"
    f.write_text(criteria_text(limit, frm))
    line = one_error(capsys, [BARGE, "--heel", "0", "--method", "drainage", "--criteria", f,
                              "--out", tmp_path / "out"])
    assert f"{f}: {field}:" in line
    assert not (tmp_path / "out").exists()


def test_criteria_deep_nesting_is_refused_before_parsing(tmp_path, capsys):
    f = tmp_path / "c.toml"
    f.write_text(criteria_text().replace("to = 30.0", "to = " + "[" * 5000 + "]" * 5000))
    line = one_error(capsys, ["--heel", "0", "--method", "drainage", "--criteria", f])
    assert "<toml>" in line and "nested" in line


def test_criteria_control_character_in_a_name(tmp_path, capsys):
    f = tmp_path / "c.toml"
    f.write_text(criteria_text().replace('name = "a"', 'name = "a\\nb"'))
    line = one_error(capsys, ["--heel", "0", "--method", "drainage", "--criteria", f])
    assert "criterion[0].name" in line and "control character" in line


@pytest.mark.parametrize("which", ["device", "directory"])
def test_criteria_not_a_regular_file(tmp_path, capsys, which):
    path = "/dev/zero" if which == "device" else tmp_path
    t0 = time.perf_counter()
    line = one_error(capsys, ["--heel", "0", "--method", "drainage", "--criteria", path])
    assert time.perf_counter() - t0 < 5.0
    assert ": file: is a " in line


def _subprocess(args, timeout=120):
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    return subprocess.run([sys.executable, "-m", "eqsolve", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=env)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_is_refused_at_once_criteria_and_study(tmp_path):
    """A FIFO nobody writes to would block a plain open() for ever."""
    fifo = tmp_path / "c.toml"
    os.mkfifo(fifo)
    for args in (["--heel", "0", "--method", "drainage", "--criteria", fifo],
                 ["study", "grid", fifo, "--out", tmp_path / "out"]):
        r = _subprocess(args)
        assert r.returncode == 2, r.stderr
        assert r.stderr.strip().splitlines() == [r.stderr.strip()]
        assert "FIFO" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_criteria_file_too_large(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(criteria_text() + "#" * (2 << 20))
    with pytest.raises(InputError) as e:
        load_criteria(str(f))
    assert e.value.field == "file" and "more than the limit" in e.value.message


def test_bundled_criteria_still_load():
    assert len(load_criteria("imo-2008-is-2.2").criteria) == 6


# --------------------------------------------------------------------------- study files


def study_file(tmp_path, axes):
    f = tmp_path / "s.toml"
    f.write_text(STUDY.replace("AXES", axes))
    return f


def test_study_deep_nesting(tmp_path, capsys):
    f = study_file(tmp_path, "failed = " + "[" * 5000 + "]" * 5000)
    line = one_error(capsys, ["study", "grid", f, "--out", tmp_path / "out"])
    assert f"{f}: <toml>:" in line and "nested" in line
    assert not (tmp_path / "out").exists()


def test_a_billion_cases_are_refused_in_well_under_a_second(tmp_path):
    def axis(name, start, step):
        return f"{name} = [{', '.join(repr(start + i * step) for i in range(1000))}]"

    f = study_file(tmp_path, "\n".join([axis("body_mass", 100.0, 1.0),
                                        axis("cg_z", 0.1, 1e-4),
                                        axis("pressure", 1000.0, 1.0)]))
    t0 = time.perf_counter()
    with pytest.raises(InputError) as e:
        load_study(f)
    assert time.perf_counter() - t0 < 1.0
    assert e.value.field == "axes" and f"{MAX_CASES:,}" in e.value.message
    assert "1,000,000,000 cases" in e.value.message


def test_max_cases_raises_and_lowers_the_cap(tmp_path, capsys):
    f = study_file(tmp_path, "body_mass = [100.0, 110.0]")
    line = one_error(capsys, ["study", "grid", f, "--out", tmp_path / "out", "--max-cases", "1"])
    assert "2 cases, more than the limit of 1" in line
    line = one_error(capsys, ["study", "grid", f, "--out", tmp_path / "out", "--max-cases", "x"])
    assert "--max-cases" in line
    assert len(load_study(f, max_cases=2).cases) == 2


@pytest.mark.parametrize("axes, field", [
    ("cg_z = [1e300]", "axes.cg_z[0]"),
    ("body_mass = [1e12]", "axes.body_mass[0]"),
    ("pressure = [1e20]", "axes.pressure[0]"),
    ("cg = [[0.0, 0.0, 1e9]]", "axes.cg[0][2]"),
    ("body_mass = [1" + "0" * 200 + "]", "axes.body_mass[0]"),
    ('criteria = ["a\\u0007b"]', "axes.criteria[0]"),
])  # fmt: skip
def test_study_axis_values_within_the_problem_bounds(tmp_path, capsys, axes, field):
    f = study_file(tmp_path, axes)
    line = one_error(capsys, ["study", "grid", f, "--out", tmp_path / "out"])
    assert f"{f}: {field}:" in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("address, word", [("ucx://host:8786", "ucx"),
                                           ("tls://host:8786", "TLS"),
                                           ("tcp://host", "HOST:PORT")])
def test_unsupported_scheduler_scheme(tmp_path, capsys, address, word):
    f = study_file(tmp_path, "body_mass = [100.0]")
    line = one_error(capsys, ["study", "grid", f, "--out", tmp_path / "out",
                              "--scheduler", address])
    assert "--scheduler" in line and word in line
    assert not (tmp_path / "out").exists()


def test_jobs_beyond_the_machine_is_capped_with_one_note(monkeypatch, capsys):
    from eqsolve.cli import study
    from eqsolve.notes import notes_to
    from eqsolve.studies import cluster

    monkeypatch.setattr(cluster, "machine_workers", lambda: (2, "2 CPUs"))

    class Args:
        jobs, scheduler = "64", None

    seen = []
    with notes_to(seen.append):
        assert study.read_jobs(Args) == 2
    assert seen == ["--jobs 64 is more than this machine runs at once (2 CPUs): 2 workers"]


def test_machine_workers_counts_cpus_and_memory():
    from eqsolve.studies import cluster

    cap, why = cluster.machine_workers()
    assert 1 <= cap <= (os.cpu_count() or 1)
    assert "CPU" in why or "memory" in why


# --------------------------------------------------------------------------- the reader


def test_nesting_is_counted_outside_strings_and_comments():
    text = 'a = "[[[[[[" # [[[[[[\nb = \'\'\'\n[[[[[[\n\'\'\'\nc = [[1], [2]]\n[[t]]\n'
    assert readers.toml_depth(text) == 2
    assert readers.toml_depth("x = " + "[" * 40 + "]" * 40) > readers.MAX_NESTING
    assert readers.json_depth('{"a": "[[[[\\"[[", "b": [[1]]}') == 3


@pytest.mark.parametrize("raw", [b"[" * 100 + b"]" * 100, b'{"a": 1' + b"0" * 40 + b"}",
                                 b'{"a": NaN}', b'{"a": 1e999}', b"\xff", b'{"a": '])
def test_json_reader_refuses(raw, tmp_path):
    with pytest.raises(InputError) as e:
        readers.parse_json(raw, tmp_path / "x.json")
    assert e.value.field == "<json>"


def test_problem_reader_keeps_its_messages(tmp_path):
    from eqsolve.model.loader import load_problem

    with pytest.raises(InputError) as e:
        load_problem(tmp_path)
    assert e.value.field == "file" and e.value.message == "is a directory, not a problem file"
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * ((1 << 20) + 1))
    with pytest.raises(InputError) as e:
        load_problem(big)
    assert "more than the limit of 1048576 bytes (1 MiB)" in e.value.message
    deep = tmp_path / "deep.toml"
    deep.write_text("name = " + "[" * 5000 + "]" * 5000)
    with pytest.raises(InputError) as e:
        load_problem(deep)
    assert e.value.field == "<toml>"
    wide = tmp_path / "int.toml"
    wide.write_text(BARGE.read_text().replace("mass = 560.0", "mass = 1" + "0" * 30, 1))
    with pytest.raises(InputError) as e:
        load_problem(wide)
    assert "64-bit" in e.value.message
