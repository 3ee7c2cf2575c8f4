"""The nlp method with flexible bags, on a small well-posed problem (a box barge with
two sphere bags strapped to its sides, tests/data/barge_two_spheres.toml)."""

from pathlib import Path

import numpy as np
import pytest

from eqsolve import drainage, nlp
from eqsolve.problem_file import load_problem

BARGE = Path(__file__).parent / "data" / "barge_two_spheres.toml"


@pytest.fixture(scope="module")
def barge():
    return load_problem(BARGE)


@pytest.fixture(scope="module")
def curve(barge):
    return nlp.solve_curve(barge, [0.0, 9.5, 10.0, 10.5, 20.0, 30.0], {})


def rec(curve, heel):
    return next(s.record for s in curve.states if s.record["heel_deg"] == heel)


def test_converges_with_small_independent_residuals(curve, barge):
    W = barge.weight
    for s in curve.states:
        r = s.record
        assert r["converged"]
        # Net vertical force and trim moment recomputed from the final geometry with
        # the numpy hydrostatics, not taken from the solver.
        assert abs(r["residuals"]["vertical_force_N"]) < 1e-4 * W
        assert abs(r["residuals"]["trim_moment_Nm"]) < 1e-4 * W


def test_righting_moment_is_derivative_of_potential_flexible(curve):
    """M = dPi*/dphi (CONTRACT section 1): central difference of potential_J, which
    carries the total potential up to one constant shared by the run."""
    dP = (rec(curve, 10.5)["potential_J"] - rec(curve, 9.5)["potential_J"]) / np.radians(1.0)
    assert rec(curve, 10.0)["righting_moment_Nm"] == pytest.approx(dP, rel=2e-3)


def test_isothermal_law_holds_in_results(curve):
    """(p_gauge + p_atm) V = (p0 + p_atm) V0 exactly (CONTRACT section 4), and the
    multiplier of the volume definition equals the gauge pressure (DESIGN section 8)."""
    p_atm = 101325.0
    for s in curve.states:
        for b in s.record["bags"]:
            lhs = (b["pressure_gauge_Pa"] + p_atm) * b["volume_m3"]
            rhs = (b["design_pressure_Pa"] + p_atm) * b["design_volume_m3"]
            assert lhs == pytest.approx(rhs, rel=1e-12)
            assert b["gas_pressure_multiplier_Pa"] == pytest.approx(b["pressure_gauge_Pa"],
                                                                     rel=1e-5)


def test_flexible_bags_give_less_moment_than_rigid(curve, barge):
    """The paper's first finding: rigid bags overestimate stability."""
    rigid = drainage.solve_curve(barge, [10.0, 20.0, 30.0], {})
    for s in rigid.states:
        r = rec(curve, s.record["heel_deg"])
        assert 0 < r["righting_moment_Nm"] < s.record["righting_moment_Nm"]


def test_immersed_bag_is_pressed_and_its_straps_carry_the_buoyancy(curve):
    """At 30 deg the port (immersed) bag presses on the hull and its lower straps are
    taut; the lifted bag's contact force is small. Contact forces come from the
    multipliers of the contact constraints."""
    r = rec(curve, 30.0)
    port, stbd = r["bags"]
    assert port["contact_force_N"] > 10 * max(stbd["contact_force_N"], 1.0)
    assert max(port["strap_tension_N"]) > 0.0
    assert port["submerged_volume_m3"] > stbd["submerged_volume_m3"]


def test_symmetric_problem_gives_zero_moment_upright(curve, barge):
    assert abs(rec(curve, 0.0)["righting_moment_Nm"]) < 1e-6 * barge.weight


def test_cli_nlp_writes_every_contract_field(tmp_path, capsys):
    """`eqsolve FILE --heel 0,10 --out DIR --export-meshes` with the default method."""
    import json

    import trimesh

    from eqsolve.cli import main

    out = tmp_path / "run"
    code = main([str(BARGE), "--heel", "0,10", "--out", str(out), "--export-meshes", "--quiet"])
    assert code == 0
    text = capsys.readouterr().out
    assert "method nlp" in text and "flexible" in text
    doc = json.loads((out / "curve.json").read_text())
    assert doc["method"] == "nlp"
    state = doc["states"][1]
    for key in ("heel_deg", "righting_moment_Nm", "gz_m", "trim_deg", "cg_height_m",
                "cg_world_m", "potential_J", "converged", "iterations", "wall_s", "residuals"):
        assert key in state
    for b in state["bags"]:
        for key in ("name", "design_volume_m3", "design_pressure_Pa", "volume_m3",
                    "pressure_gauge_Pa", "submerged_volume_m3", "contact_force_N",
                    "strap_tension_N"):
            assert key in b
        assert len(b["strap_tension_N"]) == 4
    bag = trimesh.load(out / "meshes" / "heel_+010.0" / "port.ply")
    assert bag.is_watertight and bag.volume > 0
    # The exported bag is the deformed one: its volume is the reported volume.
    assert bag.volume == pytest.approx(state["bags"][0]["volume_m3"], rel=1e-9)
