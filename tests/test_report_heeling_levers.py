"""Heeling levers in criteria and problem files, their criterion kinds against closed forms.

The curve is that of a wall-sided body. Heeled by phi, its waterplane turns about the
upright one's centre line (the immersed and emerged wedges are equal for vertical sides),
and the centre of buoyancy moves from B, in upright axes, by
(BM tan phi, BM tan^2 phi / 2), BM = I / V. The righting lever is the horizontal distance
from G to the line of buoyancy through the moved B, which gives the wall-sided formula

    GZ(phi) = sin(phi) (GM + BM/2 tan^2 phi)                      (odd in phi)

(e.g. Rawson and Tupper, Basic Ship Theory, ch. 4). Its integral follows from
d/dphi (sec phi + cos phi) = sin phi tan^2 phi:

    F(phi) = -GM cos(phi) + BM/2 (sec(phi) + cos(phi)),   area(a, b) = F(b) - F(a).

A lever l0 cos^n phi meets it where GZ = l: choosing the intercept phi1 gives l0 in closed
form (n = 0: l0 = GZ(phi1); n = 1: l0 = tan(phi1) (GM + BM/2 tan^2 phi1)), and the areas
between GZ and the lever are F minus the lever's own integral (l0 phi, l0 sin phi). The
curve is given as states 0.25 deg apart, so the piecewise-linear GZ the criteria read is
within GZ'' h^2 / 8 ~ 1e-6 m of the formula.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from eqsolve.errors import InputError
from eqsolve.model.levers import read_levers
from eqsolve.report import stability
from eqsolve.report.criteria import (apply_criteria, check_against_problem, evaluate,
                                     parse_criteria)
from eqsolve.tables import Table

GM, BM = 0.12, 0.30
W = 2000.0  # N
DEG = math.pi / 180
ROOT = Path(__file__).resolve().parents[1]
BARGE = ROOT / "tests" / "data" / "barge_two_spheres.toml"


def gz(phi_deg):
    p = np.radians(phi_deg)
    return np.sin(p) * (GM + 0.5 * BM * np.tan(p) ** 2)


def F(phi_deg):
    p = math.radians(phi_deg)
    return -GM * math.cos(p) + 0.5 * BM * (1.0 / math.cos(p) + math.cos(p))


def document(heels):
    """A results document of the wall-sided curve at these heels (what evaluate reads)."""
    g = [float(v) for v in gz(np.asarray(heels))]
    states = [{"heel_deg": float(h), "gz_m": v, "righting_moment_Nm": v * W,
               "converged": True} for h, v in zip(heels, g)]  # fmt: skip
    summ = stability.summary(list(heels), g, [True] * len(g))
    return {"weight_N": W, "states": states, "summary": summ}


HEELS = [float(h) for h in np.arange(-30.0, 45.0 + 1e-9, 0.25)]
PHI1 = 12.0
L0_CONST = float(gz(PHI1))


def criteria(text, levers):
    return parse_criteria(levers + text, "levers.toml")


CONSTANT = f"""
name = "wall-sided"
[[heeling_lever]]
name = "steady"
kind = "constant"
lever_m = {L0_CONST!r}
"""


def results(text, levers=CONSTANT, heels=HEELS):
    doc = document(heels)
    out = evaluate(criteria(text, levers), doc)
    return {r["name"]: r for r in out["results"]}, doc


def test_the_curve_is_the_wall_sided_formula_and_F_its_integral():
    h = 1e-3  # deg: the central difference errs by ~h^2 |F'''| / 6, far below 1e-6
    for phi in (5.0, 20.0, 40.0):
        assert (F(phi + h) - F(phi - h)) / math.radians(2 * h) == pytest.approx(
            float(gz(phi)), rel=1e-6)
    s = document(HEELS)["summary"]
    assert s["equilibrium_heel_deg"] == 0.0  # odd: GZ(0) = 0, negative below
    assert s["gm_equilibrium_m"] == pytest.approx(GM, rel=1e-4)


def test_intercept_angle_of_a_constant_lever():
    res, _ = results("""
[[criterion]]
name = "static_heel"
kind = "intercept_angle"
lever = "steady"
comparison = "<="
limit = 16.0
""")
    r = res["static_heel"]
    assert r["value"] == pytest.approx(PHI1, abs=1e-3)
    assert r["pass"] is True and r["reference_deg"] == 0.0


def test_residual_area_to_a_given_angle_and_to_the_second_intercept():
    text = """
[[criterion]]
name = "to_40"
kind = "residual_area"
lever = "steady"
to = 40.0
comparison = ">="
limit = 0.05

[[criterion]]
name = "to_second"
kind = "residual_area"
lever = "steady"
comparison = ">="
limit = 0.0
"""
    res, _ = results(text)
    exact = F(40.0) - F(PHI1) - L0_CONST * (40.0 - PHI1) * DEG
    assert res["to_40"]["value"] == pytest.approx(exact, rel=1e-4)
    assert res["to_40"]["pass"] is (exact >= 0.05)
    # the wall-sided GZ rises above the lever for good: no second intercept within the
    # heels asked, so an area to it is not known
    assert res["to_second"]["value"] is None and res["to_second"]["pass"] is None


def test_wind_lever_falling_as_cos_phi():
    """n = 1: tan(phi1) (GM + BM/2 tan^2 phi1) = l0 = P A Z / W."""
    t = math.tan(PHI1 * DEG)
    l0 = t * (GM + 0.5 * BM * t * t)
    P, A = 504.0, 0.9
    Z = l0 * W / (P * A)
    levers = f"""
name = "wind"
[[heeling_lever]]
name = "wind"
kind = "wind"
pressure_Pa = {P}
area_m2 = {A}
lever_arm_m = {Z!r}
cos_power = 1
"""
    res, doc = results("""
[[criterion]]
name = "phi0"
kind = "intercept_angle"
lever = "wind"
comparison = "<="
limit = 16.0

[[criterion]]
name = "area"
kind = "residual_area"
lever = "wind"
to = "equilibrium+40"
comparison = ">="
limit = 0.0
""", levers)
    assert res["phi0"]["value"] == pytest.approx(PHI1, abs=1e-3)
    exact = F(40.0) - F(PHI1) - l0 * (math.sin(40 * DEG) - math.sin(PHI1 * DEG))
    assert res["area"]["value"] == pytest.approx(exact, rel=1e-4)
    assert res["area"]["reference_deg"] == 0.0


def test_area_ratio_of_the_weather_criterion():
    """a = int (1.5 l - GZ) from phi0 - 15 to phi_g, b = int (GZ - 1.5 l) from phi_g to
    40 deg, phi_g the root of GZ = 1.5 l (brentq on the formula)."""
    res, _ = results("""
[[criterion]]
name = "ratio"
kind = "area_ratio"
lever = "steady"
roll_back_deg = 15.0
gust_factor = 1.5
to = 40.0
comparison = ">="
limit = 1.0
""")
    l2 = 1.5 * L0_CONST
    phi_g = brentq(lambda p: float(gz(p)) - l2, PHI1, 40.0, xtol=1e-12)
    start = PHI1 - 15.0
    a = l2 * (phi_g - start) * DEG - (F(phi_g) - F(start))
    b = F(40.0) - F(phi_g) - l2 * (40.0 - phi_g) * DEG
    assert res["ratio"]["value"] == pytest.approx(b / a, rel=1e-3)
    assert res["ratio"]["pass"] is (b / a >= 1.0)


def test_area_ratio_without_the_windward_heels_is_not_computable():
    res, _ = results("""
[[criterion]]
name = "ratio"
kind = "area_ratio"
lever = "steady"
roll_back_deg = 25.0
comparison = ">="
limit = 1.0
""", heels=[float(h) for h in np.arange(0.0, 45.01, 0.25)])
    assert res["ratio"]["value"] is None and res["ratio"]["pass"] is None


TABLE = f"""
name = "table"
[[heeling_lever]]
name = "rising"
kind = "table"
heel_deg = [0.0, 30.0, 40.0]
lever_m = [{L0_CONST!r}, {L0_CONST!r}, 0.5]
"""


def test_table_lever_second_intercept_and_the_margin_over_it():
    """The table lever is l0 up to 30 deg, then rises to 0.5 m at 40 deg: GZ meets it
    again on that segment (brentq), and the largest GZ - l beyond the first intercept is
    at its knee, GZ(30) - l0 (GZ rises, the lever is flat before 30 and steeper after)."""
    res, doc = results("""
[[criterion]]
name = "margin"
kind = "gz_margin_at_intercept"
lever = "rising"
comparison = ">="
limit = 0.05

[[criterion]]
name = "residual"
kind = "residual_area"
lever = "rising"
to = "second_intercept"
comparison = ">="
limit = 0.0
""", TABLE)
    knee = float(gz(30.0)) - L0_CONST
    assert res["margin"]["value"] == pytest.approx(knee, abs=1e-6)
    assert res["margin"]["pass"] is (knee >= 0.05)

    def lever(p):
        return L0_CONST + (0.5 - L0_CONST) * (p - 30.0) / 10.0

    phi2 = brentq(lambda p: float(gz(p)) - lever(p), 30.0, 40.0, xtol=1e-12)
    rise = (0.5 - L0_CONST) / 10.0  # m per deg
    lever_area = (L0_CONST * (30.0 - PHI1) + L0_CONST * (phi2 - 30.0)
                  + 0.5 * rise * (phi2 - 30.0) ** 2) * DEG  # fmt: skip
    exact = F(phi2) - F(PHI1) - lever_area
    assert res["residual"]["value"] == pytest.approx(exact, rel=1e-3)

    # the summary's entry of the lever: its intercepts and residual area
    apply_criteria(doc, criteria("""
[[criterion]]
name = "margin"
kind = "gz_margin_at_intercept"
lever = "rising"
comparison = ">="
limit = 0.05
""", TABLE))
    (entry,) = doc["summary"]["heeling_levers"]
    assert entry["name"] == "rising"
    assert entry["first_intercept_deg"] == pytest.approx(PHI1, abs=1e-3)
    assert entry["second_intercept_deg"] == pytest.approx(phi2, abs=1e-3)
    assert entry["residual_area_m_rad"] == pytest.approx(exact, rel=1e-3)


def test_a_lever_above_the_curve_has_no_intercept_and_says_why():
    doc = document(HEELS)
    crit = criteria("""
[[criterion]]
name = "phi0"
kind = "intercept_angle"
lever = "big"
comparison = "<="
limit = 16.0
""", """
name = "big"
[[heeling_lever]]
name = "big"
kind = "constant"
lever_m = 5.0
""")
    apply_criteria(doc, crit)
    (r,) = doc["summary"]["criteria"]["results"]
    assert r["value"] is None and r["pass"] is None
    (entry,) = doc["summary"]["heeling_levers"]
    assert entry["first_intercept_deg"] is None and "below the lever" in entry["reason"]


# --------------------------------------------------------------------------- the hull's


def test_hull_lateral_projection_of_the_box_barge():
    """The barge is a box 4 m long, its deck 0.30 m above the body origin, the CG 0.05 m
    above it: upright, the deck stands f = 0.25 + h above the water (h the CG's height),
    so the projection above the waterline is 4 f m^2 with its centroid f / 2 up."""
    from eqsolve.methods.registry import solve_curve
    from eqsolve.model.loader import load_problem
    from eqsolve.report.criteria.levers import hull_lateral_projection
    from eqsolve.report.document import build_document

    problem = load_problem(BARGE)
    doc = build_document(problem, "drainage", solve_curve(problem, [0.0, 10.0], "drainage"), {})
    h = doc["states"][0]["cg_height_m"]
    f = 0.25 + h
    area, height = hull_lateral_projection(problem, doc)
    assert area == pytest.approx(4.0 * f, rel=1e-9)
    assert height == pytest.approx(0.5 * f, rel=1e-9)


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("table, field, words", [
    ('kind = "gale"\nlever_m = 0.1', "heeling_lever[0].kind", "unknown heeling lever kind"),
    ('lever_m = 0.1', "heeling_lever[0].kind", "required key is missing"),
    ('kind = "wind"\narea_m2 = 1.0\nlever_arm_m = 0.3', "heeling_lever[0].pressure_Pa",
     "required key is missing"),
    ('kind = "wind"\npressure_Pa = -5.0\narea_m2 = 1.0\nlever_arm_m = 0.3',
     "heeling_lever[0].pressure_Pa", "must be in"),
    ('kind = "wind"\npressure_Pa = "hull"\narea_m2 = 1.0\nlever_arm_m = 0.3',
     "heeling_lever[0].pressure_Pa", "must be a number"),
    ('kind = "wind"\npressure_Pa = 500.0\narea_m2 = "ship"\nlever_arm_m = 0.3',
     "heeling_lever[0].area_m2", "must be a number or \"hull\""),
    ('kind = "table"\nheel_deg = [0.0, 10.0]\nlever_m = [0.1]', "heeling_lever[0].lever_m",
     "has 1 values for 2 heels"),
    ('kind = "table"\nheel_deg = [10.0, 0.0]\nlever_m = [0.1, 0.2]',
     "heeling_lever[0].heel_deg[1]", "heels must increase"),
    ('kind = "constant"\nlever_m = 0.1\ncos_power = 2', "heeling_lever[0].cos_power",
     "belongs to kind wind"),
    ('kind = "constant"\nlever = 0.1', "heeling_lever[0].lever", "unknown key"),
])  # fmt: skip
def test_each_bad_lever_is_one_error_naming_its_field(table, field, words):
    text = f'name = "bad"\n[[heeling_lever]]\nname = "w"\n{table}\n' + """
[[criterion]]
name = "g"
kind = "gm0"
comparison = ">="
limit = 0.1
"""
    with pytest.raises(InputError) as err:
        parse_criteria(text, "bad.toml")
    assert err.value.file == "bad.toml" and err.value.field == field
    assert words in err.value.message


@pytest.mark.parametrize("entry, field, words", [
    ('kind = "area_ratio"\nlever = "steady"', "criterion[0].roll_back_deg",
     "required key is missing"),
    ('kind = "area_ratio"\nlever = "steady"\nroll_back_deg = 120.0',
     "criterion[0].roll_back_deg", "must be <= 90"),
    ('kind = "residual_area"', "criterion[0].lever", "required key is missing"),
    ('kind = "residual_area"\nlever = "steady"\nto = "equilibrium+x"', "criterion[0].to",
     "must be an angle in deg"),
    ('kind = "intercept_angle"\nlever = "steady"\nroll_back_deg = 5.0',
     "criterion[0].roll_back_deg", "belongs to kind area_ratio"),
])  # fmt: skip
def test_each_bad_lever_criterion_is_one_error_naming_its_field(entry, field, words):
    text = CONSTANT + f'[[criterion]]\nname = "c"\n{entry}\ncomparison = ">="\nlimit = 1.0\n'
    with pytest.raises(InputError) as err:
        parse_criteria(text, "bad.toml")
    assert err.value.field == field and words in err.value.message


def test_an_unknown_lever_name_is_refused_before_any_solve(tmp_path):
    from eqsolve.model.loader import load_problem

    crit = criteria("""
[[criterion]]
name = "phi0"
kind = "intercept_angle"
lever = "stedy"
comparison = "<="
limit = 16.0
""", CONSTANT)
    with pytest.raises(InputError) as err:
        check_against_problem(crit, load_problem(BARGE, check=False))
    assert err.value.field == "criterion[0].lever"
    assert "no heeling lever named 'stedy'" in err.value.message
    assert "did you mean 'steady'" in err.value.message

    # the command line: one line, exit 2, and no solve (no output directory written)
    f = tmp_path / "bad.toml"
    f.write_text(CONSTANT + """
[[criterion]]
name = "phi0"
kind = "intercept_angle"
lever = "stedy"
comparison = "<="
limit = 16.0
""")
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "eqsolve", "run", str(BARGE), "--method",
                        "drainage", "--criteria", str(f), "--out", str(out), "--quiet"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)  # fmt: skip
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "criterion[0].lever" in lines[0] and "bad.toml" in lines[0]
    assert "Traceback" not in r.stderr and not out.exists()


# --------------------------------------------------------------------------- a problem's


def test_problem_file_levers_join_the_criteria_and_replace_a_namesake(tmp_path):
    from eqsolve import api
    from eqsolve.model.loader import load_problem

    text = BARGE.read_text() + """
[[heeling_lever]]
name = "steady"
kind = "constant"
lever_m = 0.03

[[heeling_lever]]
name = "wind"
kind = "wind"
pressure_Pa = 504.0
area_m2 = "hull"
lever_arm_m = "hull"
"""
    f = tmp_path / "barge_levers.toml"
    f.write_text(text)
    problem = load_problem(f)
    assert [s.name for s in problem.heeling_levers] == ["steady", "wind"]
    crit = criteria("""
[[criterion]]
name = "phi0"
kind = "intercept_angle"
lever = "steady"
comparison = "<="
limit = 16.0
""", CONSTANT)  # its own "steady" (l0 = GZ(12 deg) of the formula) is replaced
    curve = api.solve(problem, [float(h) for h in range(-10, 61, 5)], "drainage",
                      criteria=crit)  # fmt: skip
    summ = curve.summary
    entries = {e["name"]: e for e in summ["heeling_levers"]}
    assert set(entries) == {"steady", "wind"}
    assert entries["steady"]["definition"] == {"lever_m": 0.03}
    # the hull's area and arm, from the upright state (test above), P A Z / W
    wind = entries["wind"]["definition"]
    assert wind["lever_upright_m"] == pytest.approx(
        504.0 * wind["area_m2"] * wind["lever_arm_m"] / curve.to_dict()["weight_N"])
    # the verdict reads the problem's lever: GZ = 0.03 m between the states around it
    states = [s for s in curve.states if s.converged]
    h = [s.heel_deg for s in states]
    g = [s.gz_m for s in states]
    k = next(i for i in range(len(g) - 1) if g[i] < 0.03 <= g[i + 1] and h[i] >= 0)
    phi = h[k] + (0.03 - g[k]) * (h[k + 1] - h[k]) / (g[k + 1] - g[k])
    (r,) = summ["criteria"]["results"]
    e = summ["equilibrium_heel_deg"]
    assert r["value"] == pytest.approx(phi - e, abs=1e-6) and r["reference_deg"] == e
