"""The methods hand back typed results records (eqsolve.results): a converged state is
a ConvergedState whose bags are BagStates, a state not reached a FailedState, and what
the continuation adds (timing_s) is in the record without changing it in place."""

from __future__ import annotations

from pathlib import Path

import pytest

from eqsolve.methods import registry
from eqsolve.model.loader import load_problem
from eqsolve.results import BagState, ConvergedState, FailedState

BARGE = Path(__file__).resolve().parent / "data" / "barge_two_spheres.toml"


@pytest.fixture(scope="module")
def drainage_curve():
    problem = load_problem(BARGE)
    return problem, registry.solve_curve(problem, [0.0, 20.0], "drainage", {})


def test_drainage_states_are_typed_records(drainage_curve):
    problem, curve = drainage_curve
    for outcome in curve.states:
        rec = outcome.record
        assert isinstance(rec, ConvergedState) and rec.converged
        assert [b.name for b in rec.bags] == [b.name for b in problem.bags]
        assert all(isinstance(b, BagState) for b in rec.bags)
        # rigid bags: at their design volume, straps carrying nothing defined
        assert all(b.volume_m3 == b.design_volume_m3 and b.strap_tension_N is None
                   for b in rec.bags)
        assert rec.gz_m == pytest.approx(rec.righting_moment_Nm / problem.weight, rel=1e-12)
        assert rec["gz_m"] == rec.gz_m  # the document's value, as a dict gives it
        assert set(rec.timing_s) == {"solve", "refine", "check"}
        with pytest.raises(TypeError):
            rec["gz_m"] = 0.0


def test_a_state_not_reached_is_a_failed_state():
    from eqsolve.methods.skeleton import failed_record

    problem = load_problem(BARGE)
    rec = failed_record(30.0, 0.5, "no equilibrium: test", problem)
    assert isinstance(rec, FailedState) and not rec.converged
    assert rec.failure == "no equilibrium: test" and rec.gz_m is None
    assert [b.name for b in rec.bags] == ["port", "starboard"]
    assert rec.bags[0].straps == ()  # a failed state's bag lists its name only
