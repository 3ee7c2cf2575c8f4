"""Everything checkable is checked before the first solve: bad input is one line, exit 2,
and DIR is neither made nor touched."""

import pytest

from eqsolve.cli import main as eqsolve_main
from eqsolve.cli.common import join_heel_value
from generic import BARGE


CRITERIA = """\
name = "an opening"
[[criterion]]
name = "door"
kind = "opening_freeboard"
comparison = ">="
limit = 0.1
opening = "door"
[[criterion]]
name = "area to flooding"
kind = "area"
comparison = ">="
limit = 0.01
from = 0.0
to = [40.0, "opening:hatch"]
"""


def one_error(capsys, args):
    rc = eqsolve_main([str(a) for a in args])
    _, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("eqsolve: error: "), err
    return lines[0]


@pytest.fixture
def criteria(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(CRITERIA)
    return f


def test_a_criterion_naming_a_missing_opening_is_refused_before_the_solve(tmp_path, capsys,
                                                                         criteria):
    out = tmp_path / "out"
    line = one_error(capsys, [BARGE, "--heel", "0", "--method", "drainage", "--criteria",
                              criteria, "--out", out])
    assert "criterion[0].opening" in line and "no opening named 'door'" in line
    assert not out.exists()


def test_limiting_cg_checks_the_openings_before_making_dir(tmp_path, capsys, criteria):
    out = tmp_path / "out"
    line = one_error(capsys, ["study", "limiting-cg", BARGE, "--criteria", criteria,
                              "--heel", "0:10:40", "--method", "drainage", "--out", out])
    assert "no opening named" in line
    assert not out.exists()


def test_the_area_end_opening_is_checked_too(tmp_path, capsys, criteria):
    f = tmp_path / "c2.toml"
    f.write_text(CRITERIA.split("[[criterion]]\nname = \"area")[0].replace(
        'opening = "door"', 'opening = "cabin_door_port"') + "[[criterion]]\nname = \"area"
        + CRITERIA.split("[[criterion]]\nname = \"area")[1])
    line = one_error(capsys, ["--heel", "0", "--method", "drainage", "--criteria", f])
    assert "criterion[1].to[1]" in line and "'hatch'" in line


@pytest.mark.parametrize("args", [["--out", ""], ["--out", " "]])
def test_an_empty_out_is_refused(capsys, args):
    line = one_error(capsys, [BARGE, "--heel", "0", "--method", "drainage", *args])
    assert "--out" in line


def test_an_empty_out_for_a_study(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text(f'problem = "{BARGE}"\nmethod = "drainage"\nheel = "0"\n')
    line = one_error(capsys, ["study", "grid", f, "--out", ""])
    assert "--out" in line


def test_a_negative_number_is_an_options_value():
    assert join_heel_value(["--heeling-moment", "-1e6", "--heel", "free"]) == [
        "--heeling-moment=-1e6", "--heel=free"]
    assert join_heel_value(["--pressure", "-.5"]) == ["--pressure=-.5"]
    assert join_heel_value(["--quiet", "--out", "d"]) == ["--quiet", "--out", "d"]


def test_negative_heeling_moment_reaches_the_solver(capsys):
    rc = eqsolve_main([str(BARGE), "--heel", "free", "--heeling-moment", "-1e6", "--method",
                       "drainage", "--quiet"])
    _, err = capsys.readouterr()
    assert rc == 1 and "capsizes" in err  # -1e6 N m, read as a number: a real capsize


@pytest.mark.parametrize("args, option", [
    (["--pressure", "1e4", "--pressure", "2e4"], "--pressure"),
    (["--method", "drainage", "--method=nlp"], "--method"),
    (["--heel", "0", "--heel", "10"], "--heel"),
])  # fmt: skip
def test_a_single_valued_option_given_twice(capsys, args, option):
    line = one_error(capsys, [BARGE, *args])
    assert f"command line: {option}: given 2 times" in line


def test_failed_accumulates(capsys):
    rc = eqsolve_main([str(BARGE), "--heel", "0", "--method", "drainage", "--json",
                       "--failed", "port", "--failed", "starboard", "--quiet"])
    out, err = capsys.readouterr()
    import json

    doc = json.loads(out)
    assert sorted(doc["settings"]["failed_bags"]) == ["port", "starboard"]
    line = one_error(capsys, [BARGE, "--failed", "port", "--failed", "port"])
    assert "named twice" in line


def test_control_characters_in_opening_and_problem_names(tmp_path, capsys):
    text = BARGE.read_text()
    f = tmp_path / "p.toml"
    f.write_text(text + '\n[[opening]]\nname = "door\\nhatch"\nposition = [0.0, 0.0, 0.5]\n')
    line = one_error(capsys, [f, "--heel", "0", "--method", "drainage"])
    assert "opening[0].name" in line and "control character" in line
    f.write_text(text.replace('name = "barge with two sphere bags"',
                              'name = "barge\\u001b[31m red"', 1))
    line = one_error(capsys, [f, "--heel", "0", "--method", "drainage"])
    assert ": name: contains the control character" in line
