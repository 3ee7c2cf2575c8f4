"""The Python API: the worked example of docs/api.md runs and prints what the page says;
the API's document equals the files it writes; arguments are validated like options."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest

import eqsolve

ROOT = Path(__file__).resolve().parents[1]
BARGE = ROOT / "tests" / "data" / "barge_two_spheres.toml"


def _blocks(text):
    return re.findall(r"```(python)?\n(.*?)```", text, flags=re.S)


def test_the_worked_example_prints_what_the_page_says(monkeypatch):
    """docs/api.md: the example's code block run from the repository root gives the
    printed block below it, line for line."""
    page = (ROOT / "docs" / "api.md").read_text()
    section = page[page.index("## A worked example"):]
    blocks = _blocks(section)
    code = next(b for lang, b in blocks if lang == "python")
    expected = next(b for lang, b in blocks if lang == "")
    monkeypatch.chdir(ROOT)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "docs/api.md", "exec"), {})
    assert out.getvalue().splitlines() == expected.splitlines()


def test_document_equals_the_written_files_and_heels_ascend(tmp_path):
    problem = eqsolve.load_problem(BARGE)
    curve = eqsolve.solve(problem, heels=[30, 0, 10], method="drainage")
    assert [s["heel_deg"] for s in curve.states] == [0.0, 10.0, 30.0]
    curve.write(tmp_path)
    assert json.loads((tmp_path / "curve.json").read_text()) == curve.to_dict()
    header = (tmp_path / "curve.csv").read_text().splitlines()[0].split(",")
    assert list(curve.to_dataframe().columns) == header


def test_failed_bag_through_the_api_equals_the_model_transformation():
    """solve(failed=[B]) is the curve of problem.with_failed([B]) with the same settings."""
    problem = eqsolve.load_problem(BARGE)
    a = eqsolve.solve(problem, heels="0:10:30", method="drainage", failed=["port"])
    b = eqsolve.solve(problem.with_failed(["port"]), heels="0:10:30", method="drainage")
    ma = [s["righting_moment_Nm"] for s in a.states]
    mb = [s["righting_moment_Nm"] for s in b.states]
    assert ma == pytest.approx(mb, rel=1e-12, abs=1e-9)
    assert a.document["settings"]["failed_bags"] == ["port"]


@pytest.mark.parametrize("kwargs, field", [
    ({"failed": ["keel"]}, "failed"),
    ({"pressure": {"keel": 1000.0}}, "pressure"),
    ({"pressure": -5.0}, "pressure"),
    ({"heels": "0:5e-324:90"}, "heels"),
    ({"heels": "nonsense"}, "heels"),
    ({"method": "fem"}, "method"),
    ({"sensitivity": True}, "sensitivity"),
    ({"heeling_moment": 10.0}, "heeling_moment"),
])  # fmt: skip
def test_bad_arguments_raise_input_error_naming_the_argument(kwargs, field):
    problem = eqsolve.load_problem(BARGE)
    args = {"heels": "0,10", "method": "drainage", **kwargs}
    with pytest.raises(eqsolve.InputError) as err:
        eqsolve.solve(problem, **args)
    assert f": {field}: " in str(err.value)
    assert "\n" not in str(err.value)


def test_bundled_problem_is_the_repository_file():
    assert eqsolve.bundled_problem().sha256 == eqsolve.load_problem(
        ROOT / "problems" / "ac313_1to5.toml").sha256  # fmt: skip
