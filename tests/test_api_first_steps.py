"""The API's first steps: heels as numpy arrays and ranges, solve(..., compare="rigid"),
Curve.report(path). Drainage on the symmetric two-sphere barge (nothing is added to
its heels), a fraction of a second a curve."""

import numpy as np
import pytest

import eqsolve
from eqsolve import InputError
from eqsolve.report import pdf
from generic import BARGE

HEELS = [0.0, 10.0, 20.0, 30.0]


@pytest.fixture(scope="module")
def barge():
    return eqsolve.load_problem(BARGE)


@pytest.fixture(scope="module")
def reference(barge):
    return eqsolve.solve(barge, heels="0:10:30", method="drainage")


@pytest.mark.parametrize("heels", [
    range(0, 31, 10),
    np.arange(0, 31, 10),
    np.linspace(0.0, 30.0, 4),
    np.array([30, 0, 20, 10], dtype=np.int32),
    [np.float64(h) for h in HEELS],
    tuple(HEELS),
])  # fmt: skip
def test_heels_as_arrays_and_ranges_give_the_spec_curve(barge, reference, heels):
    """Each form is the same four heels, so the same states, bit for bit."""
    curve = eqsolve.solve(barge, heels=heels, method="drainage")
    assert [s.heel_deg for s in curve.states] == HEELS
    assert [s.righting_moment_Nm for s in curve.states] == [
        s.righting_moment_Nm for s in reference.states]
    assert all(isinstance(s.heel_deg, float) for s in curve.states)


@pytest.mark.parametrize("heels, words", [
    (np.zeros((2, 2)), "one-dimensional, got shape (2, 2)"),
    (np.array([]), "empty list of heels"),
    (np.array(["a"]), "every heel must be a number"),
    (np.array([0.0, np.nan]), "every heel must be a number"),
    (np.array([0.0, 200.0]), "outside [-180, 180]"),
    (range(0, 0), "empty list of heels"),
    ((h for h in HEELS), "a SPEC string"),
])  # fmt: skip
def test_bad_arrays_are_input_errors_naming_heels(barge, heels, words):
    with pytest.raises(InputError) as err:
        eqsolve.solve(barge, heels=heels, method="drainage")
    assert err.value.field == "heels" and words in err.value.message, err.value


def test_compare_rigid_carries_the_rigid_comparison(barge, reference):
    """The rigid-bag drainage curve at the same heels is what --compare rigid adds;
    drainage is itself rigid, so the comparison of its curve is that curve, state for
    state (and of a free heel, the same free attitude)."""
    curve = eqsolve.solve(barge, heels=HEELS, method="drainage", compare="rigid")
    cmp = curve.to_dict()["comparison"]
    assert [s["heel_deg"] for s in cmp["states"]] == HEELS
    assert [s["righting_moment_Nm"] for s in cmp["states"]] == [
        s.righting_moment_Nm for s in reference.states]
    assert cmp["summary"]["max_gz_m"] == reference.summary.max_gz_m
    assert curve.result.comparison is not None
    free = eqsolve.solve(barge, heels="free", method="drainage", compare="rigid")
    (state,) = free.to_dict()["comparison"]["states"]
    assert state["heel_free"] and state["heel_deg"] == pytest.approx(free.states[0].heel_deg)


def test_compare_takes_rigid_only(barge):
    with pytest.raises(InputError) as err:
        eqsolve.solve(barge, heels="0", method="drainage", compare="flexible")
    assert err.value.field == "compare"


def test_report_writes_the_pdf(reference, tmp_path, monkeypatch):
    path = reference.report(tmp_path / "report.pdf")
    assert path == tmp_path / "report.pdf"
    assert path.read_bytes()[:5] == b"%PDF-"
    # title, author and revision are handed to the report as they are
    seen = {}

    def fake(document, **kw):
        seen.update(kw)
        return b"%PDF-1.4 fake"

    monkeypatch.setattr("eqsolve.api.report_pdf", fake)
    reference.report(tmp_path / "r2.pdf", title="Flotation", author="A. Engineer",
                     revision="B")
    assert (seen["title"], seen["author"], seen["revision"]) == ("Flotation", "A. Engineer", "B")
    assert seen["problem"] is reference.problem
    seen.clear()
    reference.report(tmp_path / "r3.pdf")
    assert not {"title", "author", "revision"} & set(seen)  # left out when None


def test_report_bad_arguments(reference, tmp_path):
    with pytest.raises(InputError) as err:
        reference.report(tmp_path / "x.pdf", title=3)
    assert err.value.field == "title"
    with pytest.raises(InputError) as err:
        reference.report("")
    assert err.value.field == "path"
    with pytest.raises(InputError) as err:
        reference.report(tmp_path / "no" / "such" / "dir" / "x.pdf")
    assert err.value.field == "path"


def test_report_cli_passes_its_fields(tmp_path, monkeypatch):
    from generic import run_eqsolve

    seen = {}

    def fake(document, **kw):
        seen.update(kw)
        return b"%PDF-1.4 fake"

    monkeypatch.setattr("eqsolve.cli.run.report_pdf", fake)
    r = run_eqsolve(BARGE, "--heel", "0", "--method", "drainage", "--quiet", "--out",
                    tmp_path, "--report", "--title", "Flotation", "--revision", "C")
    assert r.returncode == 0, r.stderr
    assert seen["title"] == "Flotation" and seen["revision"] == "C" and "author" not in seen
    assert (tmp_path / "report.pdf").read_bytes() == b"%PDF-1.4 fake"
    assert pdf.report_pdf is not fake
