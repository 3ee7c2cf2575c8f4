"""The engineering GZ figure and the rigid-bag comparison (docs/report.md; report.pdf:
tests/test_report_pdf.py).

What the figure draws is checked against the summary it illustrates: the GM0 tangent's
slope is the summary's gm0_m, the shaded areas (the shoelace integral of their polygon
vertices) are its area_0_30_m_rad and area_30_40_m_rad, the verdict box shows each
ship criterion's verdict. Documents come from drainage runs of the two-sphere barge
(seconds) and from hand-made ones for the cases a solve does not give cheaply.
"""

from __future__ import annotations

import copy
import io
import math
import warnings

import numpy as np
import pytest
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from eqsolve.methods.registry import solve_curve
from eqsolve.report import stability
from eqsolve.report.document import build_document, jsonable
from eqsolve.report.figures import (
    ONE_RAD_DEG,
    area_polygon,
    curve_figure,
    polygon_integral,
    tangent_points,
)
from eqsolve.report.files import curve_png
from eqsolve.studies.comparison import rigid_comparison, rigid_document

HEELS = [-30.0, -20.0, -10.0, 0.0, 5.0, 10.0, 20.0, 30.0, 35.0, 40.0, 50.0, 60.0]


def drainage_document(problem, heels=HEELS, settings=None):
    curve = solve_curve(problem, heels, "drainage", {})
    return build_document(problem, "drainage", curve, {"rigid": True, **(settings or {})})


@pytest.fixture(scope="module")
def intact(barge):
    return drainage_document(barge)


@pytest.fixture(scope="module")
def failed(barge):
    return drainage_document(barge.with_failed(["port"]))


def rendered(fig):
    """Draw the figure to PNG bytes (layout and text warnings show up only when drawn)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def without_warnings(build):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = build()
        png = rendered(fig)
    assert png.startswith(b"\x89PNG")
    return fig


def artists(fig, gid, kind=None):
    found = [a for ax in fig.axes for a in ax.get_children() if a.get_gid() == gid]
    return [a for a in found if kind is None or isinstance(a, kind)]


def texts(fig):
    return [t.get_text() for ax in fig.axes for t in ax.texts] + [t.get_text()
                                                                 for t in fig.texts]


def legend_texts(fig):
    return [t.get_text() for ax in fig.axes if ax.get_legend()
            for t in ax.get_legend().get_texts()]  # fmt: skip


def verdicts(fig):
    return [t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == "verdict"]


def flexible_like(document):
    """A copy whose intact bags carry contact forces (as a flexible run's do)."""
    doc = copy.deepcopy(document)
    for k, s in enumerate(doc["states"]):
        for b in s["bags"]:
            if not b["failed"]:
                b["contact_force_N"] = 10.0 + k
    doc["settings"]["bag_model"] = "flexible"
    return doc


# --------------------------------------------------------------------------- building


def test_figure_builds_for_the_intact_and_the_failed_bag_curve(intact, failed):
    for doc in (intact, failed, flexible_like(intact)):
        fig = without_warnings(lambda: curve_figure(doc))
        assert len(artists(fig, "gz", Line2D)) == 1
        # GZ panel and the submerged-volume panel; contact force only with contact forces
        labels = [ax.get_ylabel() for ax in fig.axes if ax.get_ylabel()]
        assert "bag submerged volume (L)" in labels
        assert ("bag–hull contact force (N)" in labels) == (doc["settings"]["bag_model"]
                                                            == "flexible")
        assert all(ax.get_xlabel() == "" or "(deg)" in ax.get_xlabel() for ax in fig.axes)
    assert any("failed: port" in t for t in texts(curve_figure(failed)))


def test_figure_builds_for_one_free_heel_state_with_a_heeling_moment(intact):
    doc = copy.deepcopy(intact)
    state = next(s for s in doc["states"] if s["heel_deg"] == 10.0)
    state["heel_free"] = True
    doc["states"] = [state]
    doc["settings"]["heeling_moment_Nm"] = state["righting_moment_Nm"]
    doc["summary"] = jsonable(stability.summary([10.0], [state["gz_m"]], [True]))
    fig = without_warnings(lambda: curve_figure(doc))
    lever = state["righting_moment_Nm"] / doc["weight_N"]
    assert f"heeling lever M_h / W = {lever:.4f} m" in legend_texts(fig)
    assert not artists(fig, "gm0_tangent")  # one state: no slope at 0


def test_figure_builds_when_no_state_converged(intact):
    doc = copy.deepcopy(intact)
    for s in doc["states"]:
        s.update(converged=False, gz_m=None, righting_moment_Nm=None)
    doc["summary"] = jsonable(stability.summary([s["heel_deg"] for s in doc["states"]],
                                                [None] * len(doc["states"]),
                                                [False] * len(doc["states"])))  # fmt: skip
    fig = without_warnings(lambda: curve_figure(doc))
    (marks,) = artists(fig, "not_converged", Line2D)
    assert list(marks.get_xdata()) == [s["heel_deg"] for s in doc["states"]]
    assert not artists(fig, "area_0_30") and not artists(fig, "gm0_tangent")
    assert verdicts(fig) == ["n/a"] * 6  # every ship criterion undecided


def test_curve_png_is_the_figure_as_png(intact):
    assert curve_png(intact).startswith(b"\x89PNG")


# --------------------------------------------------------------------------- geometry


@pytest.mark.parametrize("which", ["intact", "failed"])
def test_the_tangent_has_slope_gm_and_reaches_one_radian(which, request):
    """The tangent starts on the curve at the equilibrium heel e and has the slope GM
    there (gm_equilibrium_m), reaching GZ(e) + GM one radian further on."""
    doc = request.getfixturevalue(which)
    summ = doc["summary"]
    e, gm = summ["equilibrium_heel_deg"], summ["gm_equilibrium_m"]
    assert e is not None and gm is not None
    (line,) = artists(curve_figure(doc), "gm0_tangent", Line2D)
    x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
    assert x[0] == e and x[-1] == pytest.approx(e + ONE_RAD_DEG, abs=1e-12)
    assert (y[-1] - y[0]) / math.radians(x[-1] - x[0]) == pytest.approx(gm, rel=1e-12)
    h = [s["heel_deg"] for s in doc["states"]]
    gz_e = float(np.interp(e, h, [s["gz_m"] for s in doc["states"]]))
    assert y[0] == pytest.approx(gz_e, abs=1e-15)  # it touches the curve at e
    assert tangent_points(doc)[1][1] == pytest.approx(gz_e + gm, abs=1e-15)


@pytest.mark.parametrize("which", ["intact", "failed"])
def test_shaded_areas_integrate_to_the_summary_areas(which, request):
    doc = request.getfixturevalue(which)
    fig = curve_figure(doc)
    for gid, key in (("area_0_30", "area_0_30_m_rad"), ("area_30_40", "area_30_40_m_rad")):
        (patch,) = artists(fig, gid, Polygon)
        assert polygon_integral(patch.get_xy()) == pytest.approx(doc["summary"][key],
                                                                 abs=1e-9)  # fmt: skip


def test_area_polygon_of_a_line_is_its_trapezoid_exactly():
    """GZ = c phi (rad) is integrated exactly by the trapezoid rule: c (b^2 - a^2) / 2,
    whichever samples fall inside and whether or not the ends are samples."""
    c = 0.8
    heels = np.array([-7.0, 3.0, 11.0, 26.0, 33.0, 47.0])
    poly = area_polygon(heels, c * np.radians(heels), 0.0, 30.0)
    assert polygon_integral(poly) == pytest.approx(c * math.radians(30.0) ** 2 / 2, rel=1e-12)
    assert area_polygon(heels, c * np.radians(heels), 0.0, 50.0) is None  # not covered


def test_verdicts_of_the_ship_criteria_are_shown(intact, failed):
    for doc in (intact, failed):
        crit = doc["summary"]["ship_criteria"]
        shown = verdicts(curve_figure(doc))
        for word, value in (("PASS", True), ("FAIL", False), ("n/a", None)):
            expected = sum(1 for k, v in crit.items() if k != "note" and v is value)
            assert shown.count(word) == expected


def test_criteria_from_summary_criteria_are_listed_instead(intact):
    doc = copy.deepcopy(intact)
    doc["summary"]["criteria"] = {"set": "example", "results": [
        {"name": "range positive", "value": 40.0, "limit": 30.0, "pass": True},
        {"name": "reserve", "value": None, "limit": 0.5, "pass": None},
        {"name": "GM0", "value": 0.1, "limit": 0.15, "pass": False}]}  # fmt: skip
    fig = without_warnings(lambda: curve_figure(doc))
    assert verdicts(fig) == ["PASS", "n/a", "FAIL"]
    assert "criteria: example" in texts(fig) and "range positive" in texts(fig)
    # the IMO limit lines belong to the IMO set only; the areas are summary values
    assert not any(t.startswith("limit ") for t in legend_texts(fig))
    assert artists(fig, "area_0_30")
    doc["summary"]["criteria"]["set"] = "imo-2008-is-2.2"
    assert sum(t.startswith("limit ") for t in legend_texts(curve_figure(doc))) == 2


# --------------------------------------------------------------------------- comparison


def test_rigid_comparison_is_the_drainage_document_of_the_rigid_problem(barge):
    heels = [0.0, 10.0, 20.0, 30.0]
    entry = rigid_comparison(barge, heels, {"heel_spec": "0:10:30"})
    assert set(entry) == {"states", "summary"}
    assert all(b["failed"] is False for s in entry["states"] for b in s["bags"])
    by_hand = drainage_document(barge.with_rigid_bags(), heels)
    assert entry["states"] == [{**s, "wall_s": t["wall_s"], "timing_s": t["timing_s"]}
                               for s, t in zip(by_hand["states"], entry["states"])]  # fmt: skip
    assert entry["summary"] == by_hand["summary"]
    assert [s["heel_deg"] for s in entry["states"]] == heels
    # the document with its comparison stays strict JSON and the figure overlays it
    doc = {**by_hand, "comparison": entry}
    assert jsonable(doc) == doc
    (line,) = artists(without_warnings(lambda: curve_figure(doc)), "comparison", Line2D)
    assert list(line.get_xdata()) == heels
    assert list(line.get_ydata()) == [s["gz_m"] for s in entry["states"]]


def test_rigid_document_keeps_the_failed_bags(barge):
    doc = rigid_document(barge.with_failed(["port"]), [0.0, 10.0])
    assert doc["settings"]["failed_bags"] == ["port"] and doc["settings"]["rigid"] is True
    assert [b["failed"] for b in doc["states"][0]["bags"]] == [True, False]

