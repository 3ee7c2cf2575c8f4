"""Ctrl-C and SIGTERM: exit 130 / 143 with one `eqsolve: interrupted` line within about
a second, also inside an IPOPT solve (the iteration callback stops it); DIR as it was,
no staging folder left, a stale one from an earlier kill removed; an interrupted study
keeps its finished cases and a rerun completes it to the same summary."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from eqsolve import interrupts
from eqsolve.cli import main as eqsolve_main
from eqsolve.report import files
from generic import BARGE, REPO


ENV = {**os.environ, "PYTHONPATH": str(REPO / "src")}

# Runs the command line with IPOPT's iteration callback wrapped: at its first call it
# writes MARKER and waits (inside the solve, under CasADi) until the signal the test
# sends has been recorded, then lets the real callback answer.
INSIDE_IPOPT = textwrap.dedent("""\
    import os, sys, time
    from eqsolve import interrupts
    from eqsolve.methods.nlp import stop
    real = stop.StopOnInterrupt.eval
    def eval(self, args):
        if not os.path.exists(os.environ["MARKER"]):
            open(os.environ["MARKER"], "w").close()
            t = time.time()
            while interrupts.requested() is None and time.time() - t < 60:
                time.sleep(0.005)
        return real(self, args)
    stop.StopOnInterrupt.eval = eval
    from eqsolve.cli import main
    sys.exit(main(sys.argv[1:]))
""")


def _snapshot(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.fixture
def old_results(tmp_path):
    """DIR with the results of an earlier run, to be left byte for byte as it is."""
    out = tmp_path / "out"
    assert eqsolve_main([str(BARGE), "--heel", "0", "--method", "drainage", "--out", str(out),
                         "--quiet"]) == 0
    return out


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_inside_an_ipopt_solve(tmp_path, old_results, capfd, sig, code):
    capfd.readouterr()
    before = _snapshot(old_results)
    script = tmp_path / "run.py"
    script.write_text(INSIDE_IPOPT)
    marker = tmp_path / "marker"
    p = subprocess.Popen([sys.executable, str(script), str(BARGE), "--heel", "0:10:40",
                          "--out", str(old_results), "--quiet"],
                         env={**ENV, "MARKER": str(marker)}, stderr=subprocess.PIPE,
                         stdout=subprocess.PIPE, text=True)  # fmt: skip
    t_end = time.time() + 300
    while not marker.exists():
        assert p.poll() is None, p.communicate()
        assert time.time() < t_end
        time.sleep(0.02)
    t0 = time.perf_counter()
    p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    elapsed = time.perf_counter() - t0
    assert p.returncode == code, err
    assert err == "eqsolve: interrupted\n"
    assert elapsed < 5.0  # about 1 s here, the interpreter's exit included
    assert _snapshot(old_results) == before
    assert not list(old_results.glob(".eqsolve-staging-*"))


def test_interrupt_in_plain_python_code_raises_at_once():
    with interrupts.handling():
        with pytest.raises(interrupts.Interrupted) as e:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)
    assert e.value.exit_code == 143
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_a_signal_inside_deferred_is_raised_by_check():
    with interrupts.handling():
        with interrupts.deferred():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            assert interrupts.requested() == signal.SIGINT
        with pytest.raises(interrupts.Interrupted) as e:
            interrupts.check()
    assert e.value.exit_code == 130
    assert interrupts.requested() is None


def test_interrupt_while_the_files_are_moved_puts_dir_back(old_results, monkeypatch):
    """A signal during the moves is held back until they are done, then every move is
    undone: DIR is as it was, and no staging folder is left."""
    before = _snapshot(old_results)
    real = os.replace
    calls = []

    def replace(src, dst):
        real(src, dst)
        calls.append(dst)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)

    entries = [("curve.csv", "new csv"), ("curve.png", b"new png"), ("curve.json", "{}")]
    monkeypatch.setattr(files.os, "replace", replace)
    with interrupts.handling():
        with pytest.raises(interrupts.Interrupted):
            files.write_files(old_results, entries)
    monkeypatch.undo()
    assert _snapshot(old_results) == before
    assert not list(old_results.glob(".eqsolve-staging-*"))


def test_stale_staging_folders_are_removed_by_the_next_run(old_results):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = old_results / f"{files.STAGING_PREFIX}{dead.pid}-abcd1234"
    stale.mkdir()
    (stale / "000000.new").write_text("left by a killed run")
    unnamed = old_results / f"{files.STAGING_PREFIX}k3j4h5g6"
    unnamed.mkdir()
    old = time.time() - 2 * files.STALE_STAGING_S
    os.utime(unnamed, (old, old))
    live = old_results / f"{files.STAGING_PREFIX}{os.getppid()}-zzzz9999"
    live.mkdir()
    assert eqsolve_main([str(BARGE), "--heel", "0", "--method", "drainage", "--out",
                         str(old_results), "--quiet"]) == 0
    assert not stale.exists() and not unnamed.exists()
    assert live.exists()  # another process, still running, may be writing there


STUDY = f"""\
problem = "{BARGE}"
method = "drainage"
heel = "0:15:30"
[axes]
body_mass = [500.0, 520.0, 540.0, 560.0]
"""


@pytest.mark.slow
def test_interrupted_study_keeps_its_cases_and_resumes_to_the_same_summary(tmp_path):
    """Ctrl-C from a terminal reaches the whole process group (driver and workers):
    one line, exit 130, the finished cases kept; a rerun gives the summary of an
    uninterrupted run."""
    study = tmp_path / "s.toml"
    study.write_text(STUDY)
    ref = tmp_path / "ref"
    assert eqsolve_main(["study", "grid", str(study), "--out", str(ref), "--quiet"]) == 0
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "eqsolve", "study", "grid", str(study),
                          "--out", str(out), "--jobs", "1"], env=ENV,
                         stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                         start_new_session=True)  # fmt: skip
    t_end = time.time() + 600
    while not (out / "cases").exists() or not [
            d for d in (out / "cases").iterdir() if not d.name.startswith(".")]:
        assert p.poll() is None, p.communicate()
        assert time.time() < t_end
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130
    assert err.strip().splitlines()[-1] == "eqsolve: interrupted"
    assert "Traceback" not in err
    kept = [d.name for d in (out / "cases").iterdir() if not d.name.startswith(".")]
    assert kept and not (out / "summary.json").exists()
    assert eqsolve_main(["study", "grid", str(study), "--out", str(out), "--quiet"]) == 0
    a = json.loads((ref / "summary.json").read_text())["cases"]
    b = json.loads((out / "summary.json").read_text())["cases"]
    assert [c["summary"] for c in a] == [c["summary"] for c in b]
    assert {c["case_id"] for c in b if c["status"] == "skipped"} >= set(kept)


@pytest.mark.slow
def test_ctrl_c_during_a_real_nlp_curve_of_the_bundled_model(tmp_path):
    """No wrapping: Ctrl-C half a second after the first state of the bundled flexible
    curve was reported lands in IPOPT (or the stability check after it); the run stops
    within a few seconds, nothing written."""
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "eqsolve", "--heel", "0:5:30", "--out",
                          str(out)], env=ENV, stderr=subprocess.PIPE, text=True)  # fmt: skip
    lines = []
    while not any("state 1/" in line for line in lines):
        line = p.stderr.readline()
        assert line, "".join(lines)
        lines.append(line)
    time.sleep(0.5)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    rest = p.communicate(timeout=60)[1]
    assert p.returncode == 130
    assert time.perf_counter() - t0 < 5.0
    assert rest.strip().splitlines()[-1] == "eqsolve: interrupted"
    assert "Traceback" not in rest
    assert not out.exists()
