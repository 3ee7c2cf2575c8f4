"""The subcommands of `eqsolve` (docs/cli.md): help at every level, check, example, the
method options built from the registry, and one flexible relax state through the
command line against the same state through the library."""

from __future__ import annotations

import argparse
import dataclasses
import importlib.resources
import json
import subprocess
import sys
from pathlib import Path

import pytest

import eqsolve
from eqsolve.report.criteria import DEFAULT_SET, evaluate, load_criteria

from eqsolve.cli import commands, common, run, study
from eqsolve.cli import main as eqsolve_main
from eqsolve.errors import InputError
from eqsolve.methods import registry
from eqsolve.model.loader import load_problem
from eqsolve.report.document import build_document, jsonable

from generic import BARGE, BOX_FLEXIBLE_BAGS, BOX_RIGID_BAGS, REPO, one_error_line


def bundled_bytes() -> bytes:
    ref = importlib.resources.files("eqsolve").joinpath("problems", common.DEFAULT_PROBLEM)
    return ref.read_bytes()


# --------------------------------------------------------------------------- --help


@pytest.mark.parametrize(
    "argv, listed",
    [
        (["--help"], ["run", "study", "design", "check", "example"]),
        (["-h"], ["run", "study", "design", "check", "example"]),
        (["run", "--help"], ["--heel", "--method", "--sensitivity", "--damping",
                             "--mass-scaling", "--no-mass-scaling", "--rigid", "--out"]),
        (["--heel", "0", "--help"], ["--heel", "--method"]),  # the default command's help
        (["study", "--help"], ["pressure"]),
        (["study", "pressure", "--help"], ["--pressures", "--sensitivity-heels", "--out"]),
        (["design", "--help"], ["--require", "--per-pair", "--p-min", "--max-iter"]),
        (["check", "--help"], ["PROBLEM.toml"]),
        (["example", "--help"], ["stdout"]),
    ],
)  # fmt: skip
def test_help_at_every_level(argv, listed, capsys):
    assert eqsolve_main(argv) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert out.startswith("usage: eqsolve")
    for word in listed:
        assert word in out, (argv, word)


def test_help_through_the_console_entry():
    """`python -m eqsolve --help`, `study --help` and `design --help` as a user types them."""
    cases = ((["--help"], "example"), (["study", "--help"], "pressure"),
             (["design", "--help"], "--require"))  # fmt: skip
    # side by side: each process spends its time importing, on a core of its own
    procs = [(subprocess.Popen([sys.executable, "-m", "eqsolve", *argv],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True),
              word) for argv, word in cases]  # fmt: skip
    for p, word in procs:
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
        assert word in out and err == ""


def test_every_registry_flag_is_an_option_of_run():
    parser = run.build_parser()
    option_strings = {o for a in parser._actions for o in a.option_strings}
    for m in registry.METHODS.values():
        for s in m.settings:
            if s.flag is None:
                continue
            assert s.flag in option_strings
            if s.is_switch and s.default:
                assert "--no-" + s.flag[2:] in option_strings


# --------------------------------------------------------------------------- check


def test_check_a_good_file_is_one_line_and_exit_0(tmp_path, capsys):
    assert eqsolve_main(["check", str(BARGE)]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    (line,) = out.splitlines()
    assert line.startswith(f"{BARGE}: valid: 'barge with two sphere bags': hull box, ")
    assert "2 bags (2 flexible), 8 straps" in line
    assert "total mass 561 kg" in line  # 560 kg body and two 0.5 kg bags

    f = tmp_path / "box.toml"
    f.write_text(BOX_RIGID_BAGS)
    assert eqsolve_main(["check", str(f)]) == 0
    assert "2 bags (2 rigid), 0 straps" in capsys.readouterr().out


def test_check_a_bad_file_is_one_error_line_and_exit_2(tmp_path, capsys):
    cases = {
        "syntax.toml": "name = \n",
        "unknown.toml": "colour = 'red'\n" + BOX_RIGID_BAGS,
        # physical checks, not field checks: a strap anchored inside the hull, and a
        # flexible bag without a strap, which would float away
        "anchor_inside.toml": BOX_FLEXIBLE_BAGS,
        "no_strap.toml": BARGE.read_text().split("[[strap]]")[0],
    }
    for name, text in cases.items():
        f = tmp_path / name
        f.write_text(text)
        assert eqsolve_main(["check", str(f)]) == 2, name
        out, err = capsys.readouterr()
        assert out == ""
        assert one_error_line(err).startswith(f"eqsolve: error: {f}: "), err
    assert "bag[0]" in err and "no strap" in err
    assert eqsolve_main(["check", str(tmp_path / "missing.toml")]) == 2
    one_error_line(capsys.readouterr().err)


# --------------------------------------------------------------------------- example


def template_bytes():
    return (REPO / "src" / "eqsolve" / "problems" / "template.toml").read_bytes()


def test_example_prints_the_template(capsys):
    assert eqsolve_main(["example"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert out == template_bytes().decode("utf-8")
    # short and commented: a file to edit, not the generated helicopter
    lines = out.splitlines()
    assert len(lines) < len(bundled_bytes().decode("utf-8").splitlines()) / 2
    assert sum(1 for ln in lines if "#" in ln) >= 15


def test_example_bundled_prints_the_bundled_file(capsys):
    assert eqsolve_main(["example", "--bundled"]) == 0
    out, err = capsys.readouterr()
    assert err == "" and out == bundled_bytes().decode("utf-8")


def test_example_output_is_a_valid_problem_that_floats(tmp_path):
    f = tmp_path / "mine.toml"
    with f.open("wb") as fh:
        r = subprocess.run([sys.executable, "-m", "eqsolve", "example"], stdout=fh,
                           stderr=subprocess.PIPE, text=False, timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert f.read_bytes() == template_bytes()
    mine = load_problem(f)
    assert len(mine.bags) == 2 and len(mine.straps) == 8
    # drainage floats it upright and rights it at 20 deg (the rigid-bag curve)
    curve = eqsolve.solve(mine, heels=[0.0, 20.0], method="drainage")
    m0, m20 = (s.righting_moment_Nm for s in curve.states)
    assert abs(m0) < 1e-6 * abs(m20) and m20 > 0


# --------------------------------------------------------------------------- method options


@pytest.mark.parametrize(
    "method, option",
    [("drainage", ["--sensitivity"]), ("relax", ["--sensitivity"]),
     ("nlp", ["--damping", "critical"]), ("nlp", ["--mass-scaling"]),
     ("drainage", ["--no-mass-scaling"])],
)  # fmt: skip
def test_an_option_the_method_does_not_take_is_a_usage_error(tmp_path, method, option,
                                                             capsys):
    f = tmp_path / "box.toml"
    f.write_text(BOX_RIGID_BAGS)
    out_dir = tmp_path / "out"
    rc = eqsolve_main([str(f), "--method", method, *option, "--out", str(out_dir)])
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    flag = option[0].replace("--no-", "--")
    line = one_error_line(err)
    assert line.startswith(f"eqsolve: error: command line: {flag}: ")
    assert f"not of {method}" in line
    assert not out_dir.exists()


def test_a_new_registry_setting_is_a_new_option(monkeypatch):
    """A bool setting with default True gets --X / --no-X, a valued one takes text through
    its parse; read back, they are the method's resolved settings."""
    extra = (
        registry.Setting("polish", True, registry.as_bool, "polish the state", "--polish"),
        registry.Setting("max_steps", None, registry.positive_int_or_none, "cap",
                         "--max-steps", "N"),
    )  # fmt: skip
    toy = registry.Method("toy", "a toy", lambda *a: None, extra)
    monkeypatch.setitem(registry.METHODS, "toy", toy)
    parser = run.build_parser()

    def read(*argv):
        return run.read_method(parser.parse_args(["--method", "toy", *argv]))

    assert read() == ("toy", {"polish": True, "max_steps": None})
    assert read("--no-polish", "--max-steps", "40") == ("toy", {"polish": False,
                                                                "max_steps": 40})
    with pytest.raises(InputError) as e:
        read("--max-steps", "4.5")
    assert e.value.field == "--max-steps" and "whole number" in e.value.message
    with pytest.raises(InputError) as e:
        run.read_method(parser.parse_args(["--method", "nlp", "--no-polish"]))
    assert e.value.field == "--polish" and "--method toy, not of nlp" in e.value.message


def test_subcommands_are_the_table():
    parser = commands.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert list(sub.choices) == list(commands.COMMANDS)


# --------------------------------------------------------------------------- relax: CLI = API


@pytest.fixture(scope="module")
def coarse_barge(tmp_path_factory):
    """The strapped barge with its sphere bags meshed at 14 cm instead of 8 (about 60
    nodes a bag): one flexible relax state in a few seconds."""
    text = BARGE.read_text()
    assert text.count("mesh_size = 0.08") == 2
    f = tmp_path_factory.mktemp("barge") / "barge_coarse.toml"
    f.write_text(text.replace("mesh_size = 0.08", "mesh_size = 0.14"))
    return f


def _without_wall(record):
    return {k: v for k, v in record.items() if k not in ("wall_s", "timing_s")}


def test_relax_flexible_state_cli_equals_library(tmp_path, coarse_barge, capsys):
    """The command line's defaults are the library's: the stamped settings are the
    registry's resolved settings with what the solver reports it used (mass scaling on,
    the same time step), and the state is the same to the last bit, wall time aside."""
    out_dir = tmp_path / "cli"
    rc = eqsolve_main([str(coarse_barge), "--method", "relax", "--heel", "10", "--quiet",
                       "--out", str(out_dir)])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    cli_doc = json.loads((out_dir / "curve.json").read_text())

    problem = load_problem(coarse_barge)
    resolved = registry.METHODS["relax"].resolve({})
    curve = registry.solve_curve(problem, [10.0], "relax", resolved)
    used = jsonable(curve.settings)

    stamped = cli_doc["settings"]
    assert stamped["mass_scaling"] is True and used["mass_scaling"] is True
    for key, value in jsonable(resolved).items():
        assert stamped[key] == used.get(key, value), key
    for key, value in used.items():
        assert stamped[key] == value, key
    assert (stamped["rigid"], stamped["pressure_override_Pa"], stamped["heel_spec"]) == (
        False, None, "10")
    lib_doc = build_document(problem, "relax", curve, {})
    lib_doc["summary"]["criteria"] = evaluate(load_criteria(DEFAULT_SET), lib_doc)
    (cli_state,), (lib_state,) = cli_doc["states"], lib_doc["states"]
    assert cli_state["converged"] is True
    assert _without_wall(cli_state) == _without_wall(lib_state)
    assert cli_doc["summary"] == lib_doc["summary"]


def test_docs_method_settings_table_is_the_registry():
    """docs/cli.md shows the registry's settings, defaults and options as they are."""
    table = run.method_settings_table()
    text = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    assert table in text, "docs/cli.md, section Method settings, should read:\n" + table


def test_only_the_command_line_prints_or_parses_arguments():
    """Outside eqsolve/cli/ no module imports argparse or eqsolve.cli, calls print or
    writes to sys.stdout / sys.stderr: the library reports through return values and
    callbacks."""
    import ast

    src = Path(__file__).resolve().parents[1] / "src" / "eqsolve"
    offenders = []
    for f in sorted(src.rglob("*.py")):
        rel = f.relative_to(src).as_posix()
        if rel.startswith("cli/") or rel == "__main__.py":
            continue
        for node in ast.walk(ast.parse(f.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            if any(n == "argparse" or n.startswith("eqsolve.cli") for n in names):
                offenders.append(f"{rel}: imports {names}")
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "print":
                offenders.append(f"{rel}:{node.lineno}: print")
            if (isinstance(node, ast.Attribute) and node.attr in ("stdout", "stderr")
                    and getattr(node.value, "id", None) == "sys"):
                offenders.append(f"{rel}:{node.lineno}: sys.{node.attr}")
    assert offenders == []


def test_study_progress_lines(capsys):
    """Every study's callback: one line per engine call on stderr, the bar over cases."""
    p = study.CaseProgress()
    p(0, 0, 0, 3, None)
    p(1, 2, 0, 3, 12.0)
    p(2, 0, 1, 3, 0.0)
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "eqsolve study: [------------------------] 0/3 cases"
    assert lines[1] == ("eqsolve study: [########----------------] 1/3 cases, 2 running, "
                        "about 12 s left")
    assert lines[2] == "eqsolve study: [########################] 3/3 cases, 1 failed"
    study.CaseProgress(enabled=False)(1, 1, 0, 3, None)
    assert capsys.readouterr().err == ""
