"""A resumed study trusts nothing it reads back: a case folder whose files are corrupt,
of the wrong shape, a directory or a FIFO is solved again with one note, never a crash;
targets in the way of the summary are refused before any solve."""

import json
import os
import shutil

import pytest

from eqsolve.cli import main as eqsolve_main
from eqsolve.errors import InputError
from eqsolve.notes import notes_to
from eqsolve.studies import grid
from eqsolve.studies.study_file import load_study
from generic import BARGE


STUDY = f"""\
problem = "{BARGE}"
method = "drainage"
heel = "0:30:30"
[axes]
body_mass = [100.0, 110.0]
"""


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    root = tmp_path_factory.mktemp("resume")
    f = root / "s.toml"
    f.write_text(STUDY)
    study = load_study(f)
    out = root / "out"
    outcome = grid.run_study(study, out)
    assert outcome.exit_code == 0
    return study, out, outcome


def _corrupt(case_dir, kind):
    curve = case_dir / "curve.json"
    doc = json.loads(curve.read_text())
    if kind == "truncated":
        curve.write_text(curve.read_text()[:100])
    elif kind in ("list", "number", "null"):
        curve.write_text({"list": "[1, 2]", "number": "3", "null": "null"}[kind])
    elif kind == "states-type":
        doc["states"] = {"a": 1}
        curve.write_text(json.dumps(doc))
    elif kind == "state-heel-string":
        doc["states"][0]["heel_deg"] = "x"
        curve.write_text(json.dumps(doc))
    elif kind == "summary-list":
        doc["summary"] = [1]
        curve.write_text(json.dumps(doc))
    elif kind == "deep":
        curve.write_text("[" * 100000 + "]" * 100000)
    elif kind == "directory":
        curve.unlink()
        curve.mkdir()
    elif kind == "fifo":
        curve.unlink()
        os.mkfifo(curve)
    elif kind == "inputs-garbage":
        (case_dir / "inputs.json").write_text("{nope")
    elif kind == "inputs-list":
        (case_dir / "inputs.json").write_text("[]")
    elif kind == "case-is-a-file":
        shutil.rmtree(case_dir)
        case_dir.write_text("x")
    elif kind == "edited-but-valid":
        doc["summary"]["max_gz_m"] = 99.0
        curve.write_text(json.dumps(doc))


KINDS = ["truncated", "list", "number", "null", "states-type", "state-heel-string",
         "summary-list", "deep", "directory", "fifo", "inputs-garbage", "inputs-list",
         "case-is-a-file", "edited-but-valid"]


@pytest.mark.parametrize("kind", KINDS)
def test_a_corrupt_case_folder_is_solved_again_with_a_note(solved, tmp_path, kind):
    study, out, _ = solved
    case = study.cases[0]
    cases = tmp_path / "cases"
    shutil.copytree(out / "cases", cases)
    _corrupt(cases / case.case_id, kind)
    notes = []
    with notes_to(notes.append):
        got = grid._stored_result(cases / case.case_id, case, study.inputs_sha256(case))
    assert got is None
    assert len(notes) == 1 and case.case_id in notes[0] and "solving it again" in notes[0]
    # the untouched case still resumes
    other = study.cases[1]
    with notes_to(notes.append):
        kept = grid._stored_result(cases / other.case_id, other, study.inputs_sha256(other))
    assert kept is not None and kept.status == "skipped" and len(notes) == 1


def test_resume_end_to_end_re_solves_only_the_corrupt_cases(solved, tmp_path, capsys):
    study, out, first = solved
    again = tmp_path / "out"
    shutil.copytree(out, again)
    _corrupt(again / "cases" / study.cases[0].case_id, "list")
    _corrupt(again / "cases" / study.cases[1].case_id, "fifo")
    rc = eqsolve_main(["study", "grid", str(study.source), "--out", str(again), "--quiet"])
    _, err = capsys.readouterr()
    assert rc == 0, err
    assert err.count("eqsolve: note: case ") == 2 and "Traceback" not in err
    summary = json.loads((again / "summary.json").read_text())
    assert [c["status"] for c in summary["cases"]] == ["done", "done"]
    assert [c["summary"] for c in summary["cases"]] == [c["summary"] for c in first.summary["cases"]]
    rc = eqsolve_main(["study", "grid", str(study.source), "--out", str(again), "--quiet"])
    _, err = capsys.readouterr()
    assert rc == 0 and "note" not in err
    statuses = [c["status"] for c in json.loads((again / "summary.json").read_text())["cases"]]
    assert statuses == ["skipped", "skipped"]


@pytest.mark.parametrize("target", ["summary.json", "summary.csv", "overlay.png", "cases"])
def test_targets_in_the_way_are_refused_before_any_solve(solved, tmp_path, capsys, target):
    study, _, _ = solved
    out = tmp_path / "out"
    out.mkdir()
    if target == "cases":
        (out / "cases").write_text("a file")
    else:
        (out / target).mkdir()
    before = sorted(p.name for p in out.iterdir())
    rc = eqsolve_main(["study", "grid", str(study.source), "--out", str(out), "--quiet"])
    _, err = capsys.readouterr()
    assert rc == 2 and err.startswith("eqsolve: error: command line: --out:")
    assert target in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in out.iterdir()) == before
    with pytest.raises(InputError):
        grid.run_study(study, out)
