"""The Python API checks its arguments where they enter: a wrong type or value raises
eqsolve.InputError naming the argument and what it accepts; strings are never read as
booleans or as lists of names; an error from Python names the argument, not a
command-line option; the user's own progress callback's exception passes through."""

import dataclasses

import numpy as np
import pytest

import eqsolve
from eqsolve import InputError
from eqsolve.report.figures import curve_figure
from eqsolve.report.pdf import report_pdf
from eqsolve.studies.limiting_cg import run_limiting_cg
from generic import BARGE


def solve(problem, **kw):
    return eqsolve.solve(problem, **{"heels": "0", "method": "drainage", **kw})


@pytest.mark.parametrize("kw, field", [
    (dict(method=["drainage"]), "method"),
    (dict(method=None), "method"),
    (dict(heels=True), "heels"),
    (dict(heels=5), "heels"),
    (dict(rigid="false"), "rigid"),
    (dict(rigid=1), "rigid"),
    (dict(sensitivity="yes"), "sensitivity"),
    (dict(pressure=10**45), "pressure"),
    (dict(pressure="1e4"), "pressure"),
    (dict(pressure=-1.0), "pressure"),
    (dict(pressure=float("nan")), "pressure"),
    (dict(pressure={"port": "1"}), "pressure['port']"),
    (dict(pressure={1: 1e4}), "pressure"),
    (dict(failed="port"), "failed"),
    (dict(failed=5), "failed"),
    (dict(failed=[5]), "failed[0]"),
    (dict(heels="free", heeling_moment=10**45), "heeling_moment"),
    (dict(heels="free", heeling_moment=10**400), "heeling_moment"),
    (dict(heels="free", heeling_moment="1"), "heeling_moment"),
    (dict(heels="free", heeling_moment=True), "heeling_moment"),
    (dict(progress=5), "progress"),
    (dict(settings=5), "settings"),
    (dict(settings="x"), "settings"),
    (dict(criteria=5), "criteria"),
    (dict(max_elements=0), "max_elements"),
    (dict(max_elements=True), "max_elements"),
])  # fmt: skip
def test_a_wrong_argument_is_an_input_error_naming_it(barge, kw, field):
    with pytest.raises(InputError) as e:
        solve(barge, **kw)
    assert e.value.file == "argument" and e.value.field == field
    assert "must be" in e.value.message


def test_errors_name_arguments_not_options(barge):
    with pytest.raises(InputError) as e:
        solve(barge, max_elements=10)
    assert "--" not in str(e.value) and "max_elements=N" in e.value.message
    with pytest.raises(InputError) as e:
        solve(barge, failed=["nope"])
    assert e.value.field == "failed" and "--" not in str(e.value)


def test_accepted_forms(barge):
    a = solve(barge, heels=np.array([0.0, 10.0]), rigid=np.bool_(True), failed=("port",))
    b = solve(barge, heels=[0.0, 10.0], rigid=True, failed=["port"])
    def key(curve):
        return [(s["heel_deg"], s["righting_moment_Nm"]) for s in curve.states]

    assert key(a) == key(b) and len(key(a)) == 2
    assert solve(barge, pressure={"port": np.float64(2e4)}).states[0]["converged"]


def test_a_problem_with_failed_names_instead_of_records(barge):
    with pytest.raises(InputError) as e:
        solve(dataclasses.replace(barge, failed=("port",)))
    assert e.value.field == "failed"


def test_the_users_progress_exception_passes_through(barge):
    class Mine(Exception):
        pass

    def progress(done, total, heel):
        raise Mine("from the callback")

    with pytest.raises(Mine, match="from the callback"):
        solve(barge, progress=progress)


def test_write_to_a_folder_that_cannot_be_made(barge, tmp_path):
    curve = solve(barge)
    for bad in ("/dev/null", str(tmp_path / "f" / "x")):
        (tmp_path / "f").write_text("a file")
        with pytest.raises(InputError) as e:
            curve.write(bad)
        assert e.value.field == "out_dir"
    with pytest.raises(InputError) as e:
        curve.write("")
    assert e.value.field == "out_dir"
    with pytest.raises(InputError) as e:
        curve.write(tmp_path / "ok", export_meshes="yes")
    assert e.value.field == "export_meshes"


@pytest.mark.parametrize("fn, arg", [(curve_figure, None), (report_pdf, {"states": [1]}),
                                     (curve_figure, {"states": [{"heel_deg": "x"}]})])
def test_figures_and_report_check_their_document(fn, arg):
    with pytest.raises(InputError) as e:
        fn(arg)
    assert e.value.field == "document"


def test_limiting_cg_refuses_bad_jobs(tmp_path):
    for jobs in (-1, 0, True, 1.5):
        with pytest.raises(InputError) as e:
            run_limiting_cg(BARGE, "imo-2008-is-2.2", tmp_path / "out", jobs=jobs)
        assert e.value.field == "jobs"
    assert not (tmp_path / "out").exists()
