"""The last-resort guard of the command line (cli/guard.py): an escaped exception is one
line, exit 3 and a log file; library noise stays off stderr."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

from eqsolve.errors import InputError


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
