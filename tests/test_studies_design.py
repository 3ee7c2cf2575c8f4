"""`eqsolve study pressure` and `eqsolve design` on a small model with soft bags.

The model is the strapped box of test_sensitivity with bags of an effective modulus
of 3e7 Pa (E t = 66 kN/m): the bags grow with pressure (hoop strain p r / (E t) =
0.5 % at 20 kPa), so the righting moment rises with pressure by several per cent over
5-50 kPa, enough for the design loop to have something to find.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from eqsolve.cli import main as eqsolve_main
from eqsolve.studies import design
from eqsolve.model.loader import load_problem
from generic import BUNDLED, box_toml

SOFT = 3.0e7


@pytest.fixture(scope="module")
def soft_box(tmp_path_factory):
    f = tmp_path_factory.mktemp("soft") / "soft_box.toml"
    f.write_text(box_toml(youngs_modulus=SOFT))
    return f


# ------------------------------------------------------------------ study


def test_study_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, soft_box):
    out = tmp_path / "out"
    for argv, field in (
        (["study", "pressure", str(soft_box), "--pressures", "5e3,-1", "--out", str(out)],
         "--pressures"),
        (["study", "pressure", str(soft_box), "--pressures", "5e3,x", "--out", str(out)],
         "--pressures"),
        (["study", "pressure", str(soft_box), "--heel", "0:10:30", "--sensitivity-heels",
          "15", "--out", str(out)], "--sensitivity-heels"),
        (["study", "volume", "--out", str(out)], "study"),
        (["study", "pressure", str(soft_box)], "--out"),
    ):  # fmt: skip
        assert eqsolve_main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("eqsolve: error: command line: ")
        assert field in err
    assert not out.exists()


def test_study_writes_curves_overlay_and_summary(tmp_path, capsys, soft_box):
    out = tmp_path / "study"
    argv = ["study", "pressure", str(soft_box), "--pressures", "40e3,20e3", "--heel",
            "0:10:20", "--sensitivity-heels", "10,20", "--out", str(out), "--quiet"]
    assert eqsolve_main(argv) == 0
    text = capsys.readouterr().out
    assert "pressure study" in text and "rigid" in text
    for sub in ("pressure_020000Pa", "pressure_040000Pa", "rigid"):
        assert (out / sub / "curve.json").is_file() and (out / sub / "curve.png").is_file()
    assert (out / "pressure_study.png").stat().st_size > 10_000
    summary = json.loads((out / "summary.json").read_text())
    labels = [c["label"] for c in summary["curves"]]
    assert labels == ["20000 Pa", "40000 Pa", "rigid"]  # ascending pressure, rigid last
    lo, hi, rigid = summary["curves"]
    # the three heels asked (and a state added at a small negative heel to bracket the
    # upright equilibrium of the soft box's off-centre CG, where there is one)
    asked = lambda c: [s for s in c["curve"] if s["heel_deg"] >= 0.0]  # noqa: E731
    assert [s["heel_deg"] for s in asked(lo)] == [s["heel_deg"] for s in asked(hi)] == [
        0.0, 10.0, 20.0]
    assert lo["n_converged"] == len(lo["curve"]) and rigid["method"] == "drainage"
    # Soft bags grow with pressure: more moment at every heel > 0, and the summary's
    # sensitivity says so with the right size (secant over 20 kPa within a factor 2).
    for a, b in zip(asked(lo)[1:], asked(hi)[1:], strict=True):
        assert b["righting_moment_Nm"] > a["righting_moment_Nm"]
    s20, s40 = lo["sensitivity"]["10"], hi["sensitivity"]["10"]
    secant = (s40["righting_moment_Nm"] - s20["righting_moment_Nm"]) / 20e3
    slopes = [s20["d_righting_moment_d_pressure_Nm_per_Pa"],
              s40["d_righting_moment_d_pressure_Nm_per_Pa"]]
    assert min(slopes) < secant < max(slopes)  # M(p) concave: the secant lies between
    assert set(s20["per_bag"]) == {"port", "stbd"}
    assert rigid["sensitivity"]["10"]["d_righting_moment_d_pressure_Nm_per_Pa"] == 0.0
    # The per-pressure document is the main command's, with the sensitivity records.
    doc = json.loads((out / "pressure_020000Pa" / "curve.json").read_text())
    assert doc["settings"]["pressure_override_Pa"] == 20000.0
    assert all("sensitivity" in s for s in doc["states"])
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert [r["label"] for r in rows] == labels
    assert "sens_10deg_d_righting_moment_d_pressure_Nm_per_Pa" in rows[0]
    assert float(rows[1]["max_gz_m"]) == pytest.approx(hi["summary"]["max_gz_m"])


# ------------------------------------------------------------------ design


def write_requirement(path, heels, moments):
    rows = "".join(f"{h:g},{float(m)!r}\n" for h, m in zip(heels, moments, strict=True))
    path.write_text("heel_deg,min_righting_moment_Nm\n" + rows)
    return path


def test_requirement_file_errors(tmp_path):
    bad = {
        "heel,moment\n10,1\n": "header",
        "heel_deg,min_righting_moment_Nm\n10,abc\n": "line 2: min_righting_moment_Nm",
        "heel_deg,min_righting_moment_Nm\n10,1\n10,2\n": "line 3: heel_deg",
        "heel_deg,min_righting_moment_Nm\n": "rows",
        "heel_deg,min_righting_moment_Nm\n200,1\n": "line 2: heel_deg",
    }
    for k, (text, field) in enumerate(bad.items()):
        f = tmp_path / f"r{k}.csv"
        f.write_text(text)
        with pytest.raises(Exception) as err:
            design.read_requirement(f)
        assert field in str(err.value)
    f = tmp_path / "ok.csv"
    f.write_text("# comment\nmin_righting_moment_Nm,heel_deg\n5,30\n1,10\n")
    assert design.read_requirement(f) == ([10.0, 30.0], [1.0, 5.0])


def test_pairs_of_the_bundled_model():
    prob = load_problem(BUNDLED, check=False)
    groups = design.pressure_groups(prob, per_pair=True)
    assert [(g.name, [prob.bags[i].name for i in g.bags]) for g in groups] == [
        ("front", ["front_port", "front_starboard"]), ("rear", ["rear_port", "rear_starboard"])]
    assert [g.name for g in design.pressure_groups(prob, per_pair=False)] == ["all"]


def test_design_bad_input(tmp_path, capsys, soft_box):
    req = write_requirement(tmp_path / "r.csv", [10.0], [1.0])
    for argv, field in (
        (["design", str(soft_box), "--require", str(tmp_path / "missing.csv"), "--out",
          str(tmp_path / "o")], "missing.csv: file"),
        (["design", str(soft_box), "--require", str(req), "--out", str(tmp_path / "o"),
          "--p-min", "6e4"], "--p-min"),
        (["design", str(soft_box), "--require", str(req), "--out", str(tmp_path / "o"),
          "--max-iter", "0"], "--max-iter"),
    ):  # fmt: skip
        assert eqsolve_main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and field in err
    assert not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def target(soft_box):
    """The moments of the soft box at 8 kPa, re-solved as the design loop does."""
    prob = load_problem(soft_box)
    heels = [10.0, 20.0]
    ev = design.Evaluator(prob, design.pressure_groups(prob, False), heels)
    e = ev.evaluate([8000.0])
    assert e.ok
    return heels, e.M, e.G


def test_design_finds_the_least_pressure(tmp_path, capsys, soft_box, target):
    """Requirement: the moments at 8 kPa (binding at 10 and 20 deg), starting from the
    file's 20 kPa. The answer is 8 kPa plus what the aimed margin (1e-4 of the largest
    requirement) costs: margin / (dM/dp), a few tens of Pa."""
    heels, M8, G8 = target
    req = write_requirement(tmp_path / "req.csv", heels, M8)
    out = tmp_path / "design"
    rc = eqsolve_main(["design", str(soft_box), "--require", str(req), "--out", str(out),
                   "--quiet"])  # fmt: skip
    text = capsys.readouterr().out
    assert rc == 0, text
    doc = json.loads((out / "design.json").read_text())
    assert doc["status"] == "met"
    p = doc["pressures_Pa"]["all"]
    extra = design.MARGIN_REL * max(M8) / G8.min()
    assert 8000.0 <= p <= 8000.0 + 3 * extra + 5.0, (p, extra)
    assert all(v["met"] for v in doc["verified"])
    assert 1 <= doc["n_iterations"] <= 8
    assert (out / "verified" / "curve.json").is_file() and (out / "iterations.csv").is_file()
    assert "met" in text and f"{p:.1f}" in text


def test_design_reports_an_unreachable_requirement(tmp_path, capsys, target):
    """80 N m above the moment at 8 kPa at 20 deg: about 26 N m more than the maximum
    pressure (50 kPa) gives. Started at 50 kPa (the file's pressure) so that the loop
    has nowhere to go: one evaluation, then the answer."""
    heels, M8, _ = target
    f = tmp_path / "soft_box_50kPa.toml"
    f.write_text(box_toml(youngs_modulus=SOFT, pressure=design.P_MAX))
    req = write_requirement(tmp_path / "req.csv", [20.0], [M8[1] + 80.0])
    out = tmp_path / "design"
    rc = eqsolve_main(["design", str(f), "--require", str(req), "--out", str(out),
                   "--quiet", "--max-iter", "8"])  # fmt: skip
    text = capsys.readouterr().out
    assert rc == 1
    doc = json.loads((out / "design.json").read_text())
    assert doc["status"] == "unreachable", doc["message"]
    assert doc["pressures_Pa"]["all"] == pytest.approx(design.P_MAX)
    short = doc["worst_shortfall"]
    assert short["heel_deg"] == 20.0 and 10.0 < short["shortfall_Nm"] < 80.0
    assert "unreachable" in text and "short" in text
    assert not doc["verified"][0]["met"]
    assert np.isfinite(doc["verified"][0]["righting_moment_Nm"])
    assert doc["n_iterations"] == 0 and "maximum pressure" in doc["message"]


@pytest.mark.slow
def test_design_climbs_to_the_maximum_pressure_before_giving_up(tmp_path, soft_box, target):
    """The same requirement from the file's 20 kPa: the trust region walks up to 50 kPa."""
    heels, M8, _ = target
    req = write_requirement(tmp_path / "req.csv", [20.0], [M8[1] + 80.0])
    out = tmp_path / "design"
    rc = eqsolve_main(["design", str(soft_box), "--require", str(req), "--out", str(out),
                   "--quiet", "--max-iter", "8"])  # fmt: skip
    assert rc == 1
    doc = json.loads((out / "design.json").read_text())
    assert doc["status"] == "unreachable" and 2 <= doc["n_iterations"] <= 6
    q = [row["q_Pa"][0] for row in doc["iterations"]]
    assert q == sorted(q) and q[-1] == pytest.approx(design.P_MAX)
