"""The Python API: the worked example of docs/api.md runs and prints what the page says;
the API's document equals the files it writes; arguments are validated like options."""

from __future__ import annotations

import contextlib
import io
import json
import re

import dataclasses

import numpy as np
import pytest

import eqsolve
from eqsolve.api import validate_problem
from eqsolve.report.files import flatten_record
from generic import BARGE, REPO


def _blocks(text):
    return re.findall(r"```(python)?\n(.*?)```", text, flags=re.S)


def test_the_worked_example_prints_what_the_page_says(monkeypatch):
    """docs/api.md: the example's code block run from the repository root gives the
    printed block below it, line for line."""
    page = (REPO / "docs" / "api.md").read_text()
    section = page[page.index("## A worked example"):]
    blocks = _blocks(section)
    code = next(b for lang, b in blocks if lang == "python")
    expected = next(b for lang, b in blocks if lang == "")
    monkeypatch.chdir(REPO)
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
        REPO / "problems" / "ac313_1to5.toml").sha256  # fmt: skip


# ---- a Problem built in Python is validated as the file is


def _barge_in_python():
    """tests/data/barge_two_spheres.toml written as Python objects."""
    from eqsolve.model.problem import Bag, Body, Environment, Hull, Problem, Strap

    hull = Hull(kind="box", center=(2.0, 0.0, 0.0), size=(4.0, 1.0, 0.6), mesh_size=0.25)
    bags, straps = [], []
    for name, side in (("port", -1.0), ("starboard", 1.0)):
        bags.append(Bag(name=name, kind="sphere", center=(2.0, side * 0.725, 0.0), radius=0.2,
                        pressure=20000.0, mass=0.5, mesh_size=0.08, youngs_modulus=1.0e9,
                        poisson_ratio=0.3, thickness=0.001))  # fmt: skip
    for name, side in (("port", -1.0), ("starboard", 1.0)):
        for z_anchor, z_attach in ((-0.12, -0.1), (0.12, 0.1)):
            for x in (1.9, 2.1):
                anchor, attach = (x, side * 0.5, z_anchor), (x, side * 0.55, z_attach)
                straps.append(Strap(bag=name, anchor=anchor, attach=attach,
                                    youngs_modulus=1.0e9, width=0.05, thickness=0.002,
                                    length=float(np.linalg.norm(np.subtract(anchor, attach)))))
    return Problem(name="barge with two sphere bags", environment=Environment(1025.0),
                   body=Body(mass=560.0, center_of_gravity=[2.0, 0.0, 0.05], hull=hull),
                   bags=tuple(bags), straps=tuple(straps))  # fmt: skip


def test_a_problem_built_in_python_is_the_files_problem_and_solves_the_same():
    built = _barge_in_python()
    from_file = eqsolve.load_problem(BARGE)
    assert validate_problem(built) == dataclasses.replace(from_file, file=None, sha256=None)
    a = eqsolve.solve(built, heels=[10.0], method="nlp")
    b = eqsolve.solve(from_file, heels=[10.0], method="nlp")
    # the same problem solves to the same numbers (to the last digits of the stability
    # eigenvalue, whose LAPACK threads may sum in another order)
    ra, rb = (flatten_record(c.states[0]) for c in (a, b))
    assert ra.keys() == rb.keys()
    for key in ra.keys() - {"wall_s"}:
        va, vb = ra[key], rb[key]
        if isinstance(va, float):
            assert va == pytest.approx(vb, rel=1e-9, abs=1e-12), key
        else:
            assert va == vb, key
    assert a.states[0]["righting_moment_Nm"] == b.states[0]["righting_moment_Nm"]


@pytest.mark.parametrize("path", [BARGE, REPO / "tests" / "data" / "plate_on_cylinder_bag.toml",
                                  REPO / "problems" / "ac313_1to5.toml"])  # fmt: skip
def test_a_loaded_problem_validates_to_itself(path):
    problem = eqsolve.load_problem(path)
    assert validate_problem(problem) == problem


def _with(problem, part, index=None, **changes):
    if part == "body":
        return dataclasses.replace(problem, body=dataclasses.replace(problem.body, **changes))
    items = list(getattr(problem, part))
    items[index] = dataclasses.replace(items[index], **changes)
    return dataclasses.replace(problem, **{part: tuple(items)})


@pytest.mark.parametrize("change, field, file_text", [
    (lambda p: _with(p, "body", mass=-1.0), "body.mass", ("mass = 560.0", "mass = -1.0")),
    (lambda p: _with(p, "bags", 0, pressure=-5.0), "bag[0].pressure",
     ("pressure = 20000.0", "pressure = -5.0")),
    (lambda p: _with(p, "bags", 1, radius=0.0), "bag[1].radius",
     ('name = "starboard"\nkind = "sphere"\ncenter = [2.0, 0.725, 0.0]\nradius = 0.2',
      'name = "starboard"\nkind = "sphere"\ncenter = [2.0, 0.725, 0.0]\nradius = 0.0')),
    (lambda p: _with(p, "straps", 5, bag="keel"), "strap[5].bag", None),
    (lambda p: _with(p, "body", mass=True), "body.mass", ("mass = 560.0", "mass = true")),
    (lambda p: _with(p, "bags", 0, membrane="fabric"), "bag[0].membrane", None),
    (lambda p: dataclasses.replace(p, body="heavy"), "body", None),
])  # fmt: skip
def test_a_bad_problem_built_in_python_is_the_files_error(change, field, file_text, tmp_path):
    """The error names the field as the loader names it for the same mistake in a file
    (the message too), instead of a solve that dies (mass -1 was a ZeroDivisionError)."""
    with pytest.raises(eqsolve.InputError) as err:
        eqsolve.solve(change(_barge_in_python()), heels=[0.0], method="drainage")
    assert err.value.file == "problem" and err.value.field == field
    if file_text is not None:
        text = BARGE.read_text()
        assert text.count(file_text[0]) >= 1
        bad = tmp_path / "bad.toml"
        bad.write_text(text.replace(file_text[0], file_text[1], 1))
        with pytest.raises(eqsolve.InputError) as from_file:
            eqsolve.load_problem(bad)
        assert (from_file.value.field, from_file.value.message) == (field, err.value.message)


def test_an_unknown_failed_bag_of_a_python_problem_names_the_argument():
    with pytest.raises(eqsolve.InputError) as err:
        eqsolve.solve(_barge_in_python(), heels=[0.0], method="drainage", failed=["keel"])
    assert err.value.field == "failed" and "no bag named 'keel'" in err.value.message
