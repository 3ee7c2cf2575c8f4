"""The acceptance rule (physics/acceptance.py): a state whose numbers are not finite or
whose residuals are large is not converged, whatever the solver said."""

from __future__ import annotations

import math

import pytest

from eqsolve.model.loader import load_problem
from generic import BARGE


# --------------------------------------------------------------------------- acceptance


def _record(**changes):
    rec = {"heel_deg": 10.0, "righting_moment_Nm": 120.0, "gz_m": 0.022, "trim_deg": 0.3,
           "cg_height_m": 0.05, "cg_world_m": [2.0, -0.01, 0.05], "potential_J": -3.0,
           "converged": True, "iterations": 12,
           "residuals": {"vertical_force_N": 1e-7, "trim_moment_Nm": -2e-7}}  # fmt: skip
    rec.update(changes)
    return rec


W_BARGE = 5.5e3  # N: the barge, 560 kg (plus its bags) at 9.81 m/s^2
L_BARGE = 4.0  # m


def test_a_balanced_finite_state_is_accepted():
    from eqsolve.physics.acceptance import accept_state

    assert accept_state(_record(), W_BARGE, L_BARGE) == (True, None)


def test_a_null_righting_moment_is_not_converged():
    from eqsolve.physics.acceptance import accept_state

    ok, why = accept_state(_record(righting_moment_Nm=None, gz_m=None), W_BARGE, L_BARGE)
    assert not ok and "righting_moment_Nm is null" in why


@pytest.mark.parametrize("key, value", [("gz_m", math.nan), ("trim_deg", math.inf),
                                        ("cg_world_m", [2.0, math.nan, 0.0]),
                                        ("cg_world_m", None), ("potential_J", "x"),
                                        ("cg_height_m", True)])  # fmt: skip
def test_every_reported_number_must_be_finite(key, value):
    from eqsolve.physics.acceptance import accept_state

    ok, why = accept_state(_record(**{key: value}), W_BARGE, L_BARGE)
    assert not ok and key in why


def test_a_vertical_force_residual_of_4e269_n_is_not_converged():
    from eqsolve.physics.acceptance import accept_state

    rec = _record(residuals={"vertical_force_N": 4e269, "trim_moment_Nm": 0.0})
    ok, why = accept_state(rec, W_BARGE, L_BARGE)
    assert not ok and "vertical_force_N" in why and "4e+269 N" in why and "55 N" in why


def test_the_residual_tolerances_are_relative_to_the_weight_and_length():
    from eqsolve.physics.acceptance import FORCE_RTOL, MOMENT_RTOL, accept_state

    f, m = FORCE_RTOL * W_BARGE, MOMENT_RTOL * W_BARGE * L_BARGE
    at = _record(residuals={"vertical_force_N": -0.999 * f, "trim_moment_Nm": 0.999 * m})
    assert accept_state(at, W_BARGE, L_BARGE)[0]
    over_f = _record(residuals={"vertical_force_N": 1.001 * f, "trim_moment_Nm": 0.0})
    over_m = _record(residuals={"vertical_force_N": 0.0, "trim_moment_Nm": -1.001 * m})
    assert accept_state(over_f, W_BARGE, L_BARGE)[1].startswith("the residual vertical_force_N")
    assert accept_state(over_m, W_BARGE, L_BARGE)[1].startswith("the residual trim_moment_Nm")
    missing = _record(residuals={"vertical_force_N": 0.0, "trim_moment_Nm": None})
    assert not accept_state(missing, W_BARGE, L_BARGE)[0]


def test_the_solvers_word_comes_first():
    from eqsolve.physics.acceptance import accept_state

    assert accept_state(_record(converged=False, failure="no trim equilibrium"), W_BARGE,
                        L_BARGE) == (False, "no trim equilibrium")  # fmt: skip
    assert accept_state(_record(converged=False), W_BARGE, L_BARGE)[1]


def test_apply_acceptance_nulls_what_was_not_reached():
    from eqsolve.physics.acceptance import apply_acceptance

    rec = _record(residuals={"vertical_force_N": 4e269, "trim_moment_Nm": 0.0})
    out = apply_acceptance(rec, W_BARGE, L_BARGE)
    assert out["converged"] is False and "vertical_force_N" in out["failure"]
    assert out["righting_moment_Nm"] is None and out["gz_m"] is None and out["cg_world_m"] is None
    assert out["heel_deg"] == 10.0 and out["residuals"] == rec["residuals"]
    assert rec["converged"] is True  # the input is not changed
    assert apply_acceptance(_record(), W_BARGE, L_BARGE) == _record()


def test_reference_length_is_the_hull_extent_along_x():
    from eqsolve.geometry.primitives import box_mesh
    from eqsolve.physics.acceptance import reference_length

    assert reference_length(box_mesh((2.0, 0.0, 0.0), (4.0, 1.0, 0.6), 0.25).vertices) == 4.0


def test_states_a_method_solved_are_accepted():
    """drainage on the barge: every converged state passes, with residuals at rounding."""
    import eqsolve
    from eqsolve.geometry import hull_mesh
    from eqsolve.physics.acceptance import accept_state, reference_length

    problem = load_problem(BARGE)
    doc = eqsolve.solve(problem, heels="0:30:90", method="drainage").to_dict()
    length = reference_length(hull_mesh(problem.body.hull).vertices)
    assert length == 4.0
    for state in doc["states"]:
        assert state["converged"] and accept_state(state, doc["weight_N"], length) == (True, None)
        assert abs(state["residuals"]["vertical_force_N"]) < 1e-9 * doc["weight_N"]
