"""The output formats' registry (eqsolve.report.files.FORMATS): a new format is a
writer and one row, and write_results (so `--out` and Curve.write) writes it with the
rest, all or none, curve.json still last."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.report import files
from eqsolve.results import curve_from_document

DOCUMENT = Path(__file__).resolve().parent / "data" / "barge_nlp_document.json"


def run_of_barge(heels=(0.0, 10.0, 20.0)):
    """The recorded barge document cut to a few heels, and a CurveOutcome of its states
    (no meshes: no solve needed)."""
    doc = json.loads(DOCUMENT.read_text(encoding="utf-8"))
    doc["states"] = [s for s in doc["states"] if s["heel_deg"] in heels]
    return doc, CurveOutcome([StateOutcome(dict(s)) for s in doc["states"]])


def toy_summary(run):
    """A toy format: one line per converged state, its heel and GZ, read from the
    typed results (eqsolve.results)."""
    result = curve_from_document(run.document, run.problem)
    text = "".join(f"{s.heel_deg:g} {s.gz_m:.6f}\n" for s in result.converged_states())
    return [("toy_gz.txt", text)]


def test_a_registered_toy_format_is_written_with_the_rest(tmp_path, monkeypatch):
    monkeypatch.setitem(files.FORMATS, "toy", toy_summary)
    doc, curve = run_of_barge()
    written = files.write_results(tmp_path, doc, curve)
    lines = (tmp_path / "toy_gz.txt").read_text().splitlines()
    assert [ln.split()[0] for ln in lines] == ["0", "10", "20"]
    assert float(lines[1].split()[1]) == pytest.approx(doc["states"][1]["gz_m"], abs=1e-6)
    assert written[-1] == tmp_path / "curve.json"  # still moved last
    assert tmp_path / "toy_gz.txt" in written


def test_a_format_that_fails_leaves_nothing(tmp_path, monkeypatch):
    def broken(run):
        return [("broken.txt", lambda: 1 / 0)]

    monkeypatch.setitem(files.FORMATS, "broken", broken)
    doc, curve = run_of_barge()
    with pytest.raises(ZeroDivisionError):
        files.write_results(tmp_path / "out", doc, curve)
    assert not (tmp_path / "out").exists()


def test_without_its_row_a_format_is_not_written(tmp_path, monkeypatch):
    monkeypatch.delitem(files.FORMATS, "curve.csv")
    doc, curve = run_of_barge()
    files.write_results(tmp_path, doc, curve)
    assert not (tmp_path / "curve.csv").exists()
    assert (tmp_path / "curve.json").is_file() and (tmp_path / "curve.png").is_file()
