"""The criterion-kind registry (eqsolve.report.criteria.registry): a kind is one module and
one row, evaluated on a curve's arrays; the IMO limits live only in the criteria file."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.report import stability
from eqsolve.report.criteria import (
    KINDS, CriterionKind, Curve, CurveInput, evaluate, evaluate_curve, load_criteria,
    parse_criteria,
)  # fmt: skip
from eqsolve.report.criteria.verdicts import Verdict

SRC = Path(__file__).resolve().parents[1] / "src" / "eqsolve"


# --------------------------------------------------------------------------- a new kind
# The whole of a new kind: its reader, its evaluation (this "module") and one row.


def read_gz_at_heel(t) -> dict:
    """[[criterion]] kind = "gz_at_heel": `heel` in deg, required."""
    return {"heel": t.number("heel", ge=-180.0, le=180.0)}


def gz_at_heel(crit, curve) -> Verdict:
    """GZ at the heel asked, interpolated linearly; None outside the heels computed."""
    h = crit.params["heel"]
    if not len(curve.heels) or not curve.heels[0] <= h <= curve.heels[-1]:
        return Verdict(None)
    return Verdict(float(np.interp(h, curve.heels, curve.gz)), {"heel_deg": h})


GZ_AT_HEEL = CriterionKind("gz_at_heel", "GZ at one heel", "m", ("heel",), read_gz_at_heel,
                           gz_at_heel)

SET = """
name = "with a new kind"
[[criterion]]
name = "gz_15"
kind = "gz_at_heel"
heel = 15.0
comparison = ">="
limit = 0.1
"""


@pytest.fixture
def new_kind(monkeypatch):
    monkeypatch.setitem(KINDS, GZ_AT_HEEL.name, GZ_AT_HEEL)


def sine_curve(amplitude=0.4):
    """GZ = a sin(2 phi) at every 5 deg from 0 to 90: a curve with a closed form."""
    heels = np.arange(0.0, 91.0, 5.0)
    return heels, amplitude * np.sin(2.0 * np.radians(heels))


def test_a_new_kind_is_one_row_read_and_evaluated_on_arrays(new_kind):
    heels, gz = sine_curve()
    crit = parse_criteria(SET, "new.toml")
    (result,) = evaluate_curve(crit, Curve(CurveInput(heels, gz)))
    # 15 deg is a sample: the value is the curve's, 0.4 sin 30 deg = 0.2 >= 0.1
    assert result.value == pytest.approx(0.2, rel=1e-12) and result.passed is True
    assert result.details == {"heel_deg": 15.0}
    # between samples: linear interpolation of the two neighbours
    off = parse_criteria(SET.replace("15.0", "12.5"), "new.toml")
    (r,) = evaluate_curve(off, Curve(CurveInput(heels, gz)))
    assert r.value == pytest.approx(0.2 * (math.sin(math.radians(20)) + 0.5), rel=1e-12)
    # outside the heels computed: not computable, not decided
    far = parse_criteria(SET.replace("15.0", "120.0"), "new.toml")
    assert evaluate_curve(far, Curve(CurveInput(heels, gz)))[0].passed is None


def test_a_new_kind_gets_the_shared_readers_checks(new_kind):
    with pytest.raises(InputError) as err:
        parse_criteria(SET.replace("heel = 15.0", "heel = 200.0"), "new.toml")
    assert (err.value.field, err.value.message) == (
        "criterion[0].heel", "must be <= 180 (the documented bound), got 200")
    with pytest.raises(InputError) as err:
        parse_criteria(SET.replace("heel = 15.0", "angle = 15.0"), "new.toml")
    assert err.value.field == "criterion[0].angle"
    assert err.value.message == "not a key of kind gz_at_heel (it belongs to kind " \
        "gz_at_or_beyond)"
    with pytest.raises(InputError) as err:
        parse_criteria(SET.replace('"gz_at_heel"', '"gz_at_heal"'), "new.toml")
    assert "; did you mean 'gz_at_heel'?" in err.value.message


def test_the_new_kind_on_a_results_document(new_kind):
    """The document adapter hands the kind the converged imposed-heel states only."""
    heels, gz = sine_curve()
    states = [{"heel_deg": float(h), "gz_m": float(g), "converged": True, "heel_free": False}
              for h, g in zip(heels, gz)]
    states[3]["converged"] = False  # 15 deg: left out, so 15 is interpolated from 10, 20
    res = evaluate(parse_criteria(SET, "new.toml"), {"states": states})["results"][0]
    expected = 0.4 * 0.5 * (math.sin(math.radians(20)) + math.sin(math.radians(40)))
    assert res["value"] == pytest.approx(expected, rel=1e-12)


def test_without_the_row_the_kind_is_unknown():
    assert "gz_at_heel" not in KINDS
    with pytest.raises(InputError) as err:
        parse_criteria(SET, "new.toml")
    assert err.value.field == "criterion[0].kind"
    assert err.value.message.startswith("unknown criterion kind 'gz_at_heel' (one of area,")


def test_every_row_has_a_label_a_unit_and_its_keys():
    units = {name: k.unit for name, k in KINDS.items()}
    assert units == {"area": "m rad", "gz_at_or_beyond": "m", "angle_of_max_gz": "deg",
                     "gm0": "m", "gm": "m", "range_of_positive_stability": "deg",
                     "equilibrium_heel": "deg", "opening_freeboard": "m",
                     "reserve_buoyancy": "", "intercept_angle": "deg",
                     "residual_area": "m rad", "area_ratio": "",
                     "gz_margin_at_intercept": "m"}
    assert all(k.label and k.name == name for name, k in KINDS.items())


# --------------------------------------------------------------------------- the IMO limits


def test_the_ship_criteria_limits_are_the_bundled_sets():
    imo = load_criteria("imo-2008-is-2.2")
    assert stability.ship_limits() == {c.name: c.limit for c in imo.criteria}


def test_the_summary_decides_at_the_bundled_limit():
    """GZ = a sin(2 phi): the area 0-30 deg is a (1 - cos 60 deg) / 2 = a / 4 m rad in
    closed form, so a = 4 x the file's limit sits on it and the verdict flips there."""
    limit = stability.ship_limits()["area_0_30"]
    heels = np.linspace(0.0, 90.0, 1801)
    for scale, verdict in ((1.01, True), (0.99, False)):
        gz = 4.0 * limit * scale * np.sin(2.0 * np.radians(heels))
        summ = stability.summary(heels, gz, [True] * len(heels))
        assert summ["area_0_30_m_rad"] == pytest.approx(limit * scale, rel=1e-5)
        assert summ["ship_criteria"]["area_0_30"] is verdict


def test_no_python_module_copies_an_imo_limit():
    """The area limits (0.055, 0.090, 0.030 m rad) are distinctive numbers: only the
    criteria file may hold them."""
    limits = [f"{v:.3f}" for k, v in stability.ship_limits().items() if k.startswith("area")]
    assert limits == ["0.055", "0.090", "0.030"]
    copies = [f"{path.relative_to(SRC)}: {x}" for path in SRC.rglob("*.py")
              for x in limits if x in path.read_text()]
    assert copies == []
