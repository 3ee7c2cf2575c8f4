"""Where the time goes, in the results: each state's timing_s {solve, refine, check},
the curve's {build, compile, states, total}, and the console's closing line
(docs/reference.md)."""

from __future__ import annotations

import json

import pytest

from eqsolve.cli import main as eqsolve_main
from generic import BARGE


def _run(capsys, argv):
    rc = eqsolve_main(argv)
    out, err = capsys.readouterr()
    assert rc == 0, err
    return out, err


def _check_timing(doc, method):
    t = doc["timing_s"]
    assert set(t) == {"build", "compile", "states", "total"}
    assert all(v >= 0.0 for v in t.values())
    assert t["compile"] <= t["build"] + 1e-9 or method != "nlp"
    assert t["build"] + t["states"] == pytest.approx(t["total"], rel=1e-9)
    states_s = 0.0
    for s in doc["states"]:
        ts = s["timing_s"]
        assert set(ts) == {"solve", "refine", "check"} and all(v >= 0.0 for v in ts.values())
        # wall_s is the state's solve and refinement; the check comes after it
        assert ts["solve"] + ts["refine"] == pytest.approx(s["wall_s"], rel=1e-9, abs=1e-12)
        if method == "nlp":
            assert ts["check"] > 0.0
        else:
            assert ts["refine"] == 0.0 and ts["check"] == 0.0
        states_s += ts["solve"] + ts["refine"] + ts["check"]
    assert states_s <= t["states"]  # the rest: the upright start, the records


@pytest.mark.parametrize("method", ["nlp", "drainage"])
def test_curve_json_carries_the_timings_and_the_console_its_closing_line(tmp_path, capsys,
                                                                         method):
    out, _ = _run(capsys, [str(BARGE), "--heel", "0,10,20", "--method", method,
                           "--out", str(tmp_path), "--quiet"])
    doc = json.loads((tmp_path / "curve.json").read_text())
    _check_timing(doc, method)
    last = out.strip().splitlines()[-1]
    iters = sum(s["iterations"] for s in doc["states"])
    word = "IPOPT iterations" if method == "nlp" else "iterations"
    assert last.startswith(f"3 of 3 states converged, {iters} {word}, ")
    total = float(last.split(", ")[-1].split(" s")[0])
    assert total >= doc["timing_s"]["total"] - 0.05  # the command's time includes the run's


def test_with_json_the_closing_line_goes_to_stderr(capsys):
    out, err = _run(capsys, [str(BARGE), "--heel", "0,10", "--method", "drainage", "--json"])
    doc = json.loads(out)  # stdout is the document alone
    assert err.strip().splitlines()[-1].startswith("eqsolve: 2 of 2 states converged, ")
    _check_timing(doc, "drainage")
