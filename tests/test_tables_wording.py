"""The one reader of TOML tables (eqsolve.tables): a problem file, a criteria file and a
study file word an unknown key, a suggestion and a wrong type the same way."""

from __future__ import annotations

from pathlib import Path

import pytest

from eqsolve.errors import InputError
from eqsolve.model.loader import load_problem
from eqsolve.report.criteria import load_criteria
from eqsolve.studies.study_file import load_study
from eqsolve.tables import Table, describe, suggest, unknown_key

DATA = Path(__file__).parent / "data"
CRITERIA = """name = "ok"
[[criterion]]
name = "a"
kind = "gm0"
comparison = ">="
limit = 0.1
"""


def error_of(load, path) -> InputError:
    with pytest.raises(InputError) as info:
        load(path)
    return info.value


def problem_with(tmp_path, line) -> Path:
    text = (DATA / "barge_two_spheres.toml").read_text()
    path = tmp_path / "barge.toml"
    path.write_text(text.replace('name = "barge with two sphere bags"\n',
                                 f'name = "barge with two sphere bags"\n{line}\n'))
    return path


def criteria_with(tmp_path, line) -> Path:
    path = tmp_path / "mine.toml"
    path.write_text(f"{line}\n{CRITERIA}")
    return path


def study_with(tmp_path, line) -> Path:
    (tmp_path / "barge.toml").write_text((DATA / "barge_two_spheres.toml").read_text())
    path = tmp_path / "study.toml"
    path.write_text(f'problem = "barge.toml"\n{line}\n')
    return path


FILES = [(load_problem, problem_with, "descriptoin", "description"),
         (load_criteria, criteria_with, "sourse", "source"),
         (load_study, study_with, "mehtod", "method")]


@pytest.mark.parametrize("load, write, typo, key", FILES)
def test_a_misspelt_key_reads_the_same_in_every_file(tmp_path, load, write, typo, key):
    err = error_of(load, write(tmp_path, f'{typo} = "x"'))
    assert err.field == typo
    assert err.message == f"unknown key {typo!r}; did you mean {key!r}?"


@pytest.mark.parametrize("load, write, typo, key", FILES)
def test_a_stray_key_lists_the_keys_of_its_table(tmp_path, load, write, typo, key):
    err = error_of(load, write(tmp_path, 'zzz = "x"'))
    assert err.field == "zzz"
    assert err.message.startswith("unknown key 'zzz' (keys here: name, description")


def test_a_wrong_type_is_described_alike(tmp_path):
    (tmp_path / "mine.toml").write_text(CRITERIA.replace("0.1", '"high"'))
    crit = error_of(load_criteria, tmp_path / "mine.toml")
    assert (crit.field, crit.message) == ("criterion[0].limit",
                                          "must be a number, got string 'high'")
    text = (DATA / "barge_two_spheres.toml").read_text()
    (tmp_path / "m.toml").write_text(text.replace("mass = 560.0", 'mass = "high"'))
    prob = error_of(load_problem, tmp_path / "m.toml")
    assert (prob.field, prob.message) == ("body.mass", "must be a number, got string 'high'")


def test_the_helpers():
    assert suggest("radus", ("radius", "center")) == "; did you mean 'radius'?"
    assert suggest("q", ("radius",)) == ""
    assert unknown_key("q", ("a", "b")) == "unknown key 'q' (keys here: a, b)"
    assert describe(True) == "boolean true" and describe([1]) == "an array of 1 value"
    t = Table("f.toml", "bag[0]", {"a b": 1, "n": -1.0})
    assert t.field("a b") == 'bag[0]."a b"'
    with pytest.raises(InputError) as info:
        t.number("n", gt=0.0, why="a size")
    assert str(info.value.message) == "must be > 0, got -1: a size"
    assert t.child("bag[0].x", {}).file == "f.toml"
