"""What the console answers where an answer exists (issue: no n/a where the answer exists).

Drainage on the bundled model throughout (seconds): a free heel with a failed bag, a
capsize under a heeling moment, reserve buoyancy in every summary, the rigid comparison
on the console, the failure study's two sides, the --export-meshes help.
"""

import json
import math

import pytest

from eqsolve.results import Summary
from eqsolve.studies import failures
from eqsolve.studies.grid import CaseResult, StudyOutcome
from generic import one_error_line, run_eqsolve

DRAINAGE = ("--method", "drainage", "--quiet")


def test_free_heel_with_a_failed_bag_gives_its_attitude_and_freeboards(tmp_path):
    """--heel free --failed rear_port: the heel found is the equilibrium itself, its
    pitch beside it, every door's freeboard (as in --json: the world z of the door's
    point under the state's pose) and what the margin to the maximum righting moment
    needs; no column of n/a criteria."""
    r = run_eqsolve("--heel", "free", "--failed", "rear_port", *DRAINAGE, "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "curve.json").read_text())
    (state,) = doc["states"]
    fa = doc["summary"]["floating_attitude"]
    assert fa["heel_deg"] == state["heel_deg"] and 7.0 < fa["heel_deg"] < 8.5
    assert fa["pitch_deg"] == state["pitch_deg"]
    assert [o["freeboard_m"] for o in fa["openings"]] == [o["freeboard_m"]
                                                           for o in state["openings"]]
    assert fa["margin_Nm"] is None and "curve" in fa["margin_needs"]
    out = r.stdout
    assert f"equilibrium heel               {state['heel_deg']:.3f} deg (the state itself)" in out
    assert f"pitch (nose up)                {state['pitch_deg']:.3f} deg" in out
    for o in state["openings"]:
        line = next(ln for ln in out.splitlines() if ln.strip().startswith(o["name"]))
        assert f"{o['freeboard_m']:.4f} m" in line
    assert "margin to max righting moment  n/a: needs the righting-moment curve" in out
    assert "reserve buoyancy of the bags" in out
    assert "criteria imo-2008-is-2.2: not judged" in out
    assert " n/a\n" not in out.split("floating attitude")[1]


def test_a_capsize_says_why_on_stderr_and_exits_1(tmp_path):
    """1000 N m is above the bundled model's largest righting moment (184 N m with rigid
    bags): no floating attitude. Exit 1, never 3, the reason on stderr and in the
    summary."""
    r = run_eqsolve("--heel", "free", "--heeling-moment", "1000", *DRAINAGE, "--out", tmp_path)
    assert r.returncode == 1, r.stderr
    assert "internal error" not in r.stderr
    assert "capsizes: heeling moment above the maximum righting moment" in r.stderr
    assert "equilibrium heel               none: capsizes" in r.stdout
    assert "none: the heeling moment exceeds the maximum righting moment" in r.stdout
    fa = json.loads((tmp_path / "curve.json").read_text())["summary"]["floating_attitude"]
    assert fa["heel_deg"] is None and fa["failure"].startswith("capsizes")


@pytest.mark.parametrize("args", [
    ("--heel", "0,20"),
    ("--heel", "free"),
    ("--heel", "0,20", "--failed", "rear_port"),
    ("--heel", "0", "--wave", "0.1,3"),
])  # fmt: skip
def test_reserve_buoyancy_is_in_every_summary(args, tmp_path):
    """rho V / m - 1 of the intact bags' design volumes, on the console and in the
    summary of curve.json, curve or free heel, intact or with a failed bag, calm or in
    a wave."""
    r = run_eqsolve(*args, *DRAINAGE, "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    rb = json.loads((tmp_path / "curve.json").read_text())["summary"]["reserve_buoyancy"]
    assert rb is not None and math.isfinite(rb)
    (line,) = [ln for ln in r.stdout.splitlines() if "reserve buoyancy of the bags" in ln]
    assert f"{100 * rb:.1f} %" in line


def test_compare_rigid_is_on_the_console():
    """--compare rigid: both curves' GZ per heel and their summaries side by side. With
    drainage the comparison is the same curve (a note says so): every difference 0."""
    r = run_eqsolve("--heel", "0,20,40", "--compare", "rigid", *DRAINAGE)
    assert r.returncode == 0, r.stderr
    assert "--compare rigid repeats the curve" in r.stderr
    block = r.stdout.split("rigid-bag comparison")[1].splitlines()
    table = block[:next(i for i, ln in enumerate(block) if ln.split()[:2] == ["drainage", "rigid"])]
    rows = [ln.split() for ln in table if ln.strip()[:1].isdigit()]
    assert [float(x[0]) for x in rows] == [0.0, 20.0, 40.0]
    assert all(float(x[1]) == float(x[2]) and float(x[3]) == 0.0 for x in rows)
    maxgz = next(ln for ln in block if ln.strip().startswith("max GZ"))
    assert maxgz.split()[2] == maxgz.split()[4]


def test_export_meshes_help_names_the_paraview_files():
    r = run_eqsolve("run", "--help")
    text = " ".join(r.stdout.split())
    i = text.index("--export-meshes with --out")
    assert "ParaView" in text[i:i + 300] and "PLY" in text[i:i + 300]


def test_report_fields_need_the_report():
    r = run_eqsolve("--heel", "0", "--title", "Flotation", *DRAINAGE)
    assert r.returncode == 2
    assert "--title" in one_error_line(r.stderr)


def _side(rng, gz):
    return {"max_gz_m": gz, "range_of_positive_stability_deg": rng}


def test_failure_study_table_gives_both_sides_and_the_weaker():
    """Three cases by hand: the one whose negative side is weakest is named worst, and
    its row shows that side; a table of the positive side only would call it the best."""
    def case(cid, eq, pos, neg):
        s = Summary.from_document({"max_gz_m": pos["max_gz_m"], "equilibrium_heel_deg": eq,
                                   "sides": {"positive": pos, "negative": neg}})
        return CaseResult(cid, {}, "done", s, [], 13, 13)

    results = [case("intact", -0.13, _side(None, 0.176), _side(None, 0.173)),
               case("rear_port", 7.8, _side(48.7, 0.072), _side(None, 0.173)),
               case("rear_starboard", -8.2, _side(None, 0.18), _side(47.8, 0.070))]
    outcome = StudyOutcome("DIR", results, {"verdict": failures.verdict(results)}, 0.0)
    text = failures.format_failures(outcome)
    assert outcome.summary["verdict"]["worst_case"] == "rear_starboard"
    row = next(ln.split() for ln in text.splitlines() if ln.startswith("rear_starboard"))
    # equil, pos max GZ, pos range, neg max GZ, neg range, weaker
    assert row[1:7] == ["-8.200", "0.18000", "open", "0.07000", "47.80", "negative"]
    port = next(ln.split() for ln in text.splitlines() if ln.startswith("rear_port"))
    assert port[3] == "48.70" and port[6] == "positive"
    assert "worst case: rear_starboard, its negative side (range of positive stability " \
           "47.80 deg" in text
