"""The added state that brackets the upright equilibrium (methods.skeleton, "added").

The bundled CG is 2.1 mm off the centre line, so its upright equilibrium lies at a small
negative heel that heels from 0 outwards do not reach. Drainage (rigid bags, seconds)
on it, and the symmetric two-sphere barge as the case where nothing is added.
"""

import json

import pytest

import eqsolve
from eqsolve.methods.skeleton import UPRIGHT_ADDED
from generic import BARGE, run_eqsolve


@pytest.fixture(scope="module")
def bundled():
    return eqsolve.bundled_problem()


@pytest.fixture(scope="module")
def curve(bundled):
    return eqsolve.solve(bundled, heels="0:10:60", method="drainage")


def test_the_added_state_brackets_the_equilibrium_and_the_asked_heels_stay(curve):
    """M(0) > 0 (the CG off to starboard heels the body toward -heel), so one state is
    added at a negative heel where M < 0, and every asked heel is there as asked."""
    heels = [s.heel_deg for s in curve.states]
    assert [h for h, s in zip(heels, curve.states) if not s.added] == [0, 10, 20, 30, 40, 50, 60]
    (added,) = [s for s in curve.states if s.added]
    assert added.added == UPRIGHT_ADDED and added.converged
    zero = next(s for s in curve.states if s.heel_deg == 0.0)
    assert zero.righting_moment_Nm > 0 > added.righting_moment_Nm
    assert -1.0 < added.heel_deg < 0.0
    assert heels == sorted(heels)
    e = curve.summary.equilibrium_heel_deg
    assert added.heel_deg < e < 0.0


def test_the_interpolated_equilibrium_is_the_free_heel_attitude(bundled, curve):
    """Method against method: the floating attitude solved with heel as an unknown
    (drainage --heel free, no heeling moment) is the zero of M; the curve's equilibrium
    heel, linear between the added state and 0 deg (0.26 deg apart, where M is linear
    to within M'' h^2 / 8, far below 1e-3 deg of heel), is the same heel."""
    free = eqsolve.solve(bundled, heels="free", method="drainage")
    e_free = free.states[0].heel_deg
    assert abs(curve.summary.equilibrium_heel_deg - e_free) < 1e-3
    # and it is the first-order estimate -GZ(0) / GM of the upright (GM in m per rad)
    gz0 = next(s.gz_m for s in curve.states if s.heel_deg == 0.0)
    gm = curve.summary.gm0_waterplane_m
    assert abs(e_free - (-gz0 / gm * 180.0 / 3.141592653589793)) < 0.01


def test_a_side_with_only_the_added_state_is_a_side_without_heels(curve):
    """The negative side holds only the state added for the equilibrium: null, not a
    maximum GZ read off it; the positive side and the openings' immersion toward +heel
    are measured from the equilibrium heel."""
    sides = curve.summary.sides
    assert sides["negative"] is None
    # the positive side's maximum is the curve's, refined between the states the same
    # way, and at least the largest sampled GZ
    sampled = max(s.gz_m for s in curve.states if s.converged)
    assert sides["positive"]["max_gz_m"] == pytest.approx(curve.summary.max_gz_m, abs=1e-9)
    assert sides["positive"]["max_gz_m"] >= sampled
    for o in curve.summary.openings:
        assert o["immersion_heel_negative_deg"] is None


def test_nothing_is_added_where_it_is_not_needed(bundled):
    """A symmetric problem (GZ(0) ~ 1e-17 m) and heels asked on both sides add nothing."""
    barge = eqsolve.solve(eqsolve.load_problem(BARGE), heels="0,10", method="drainage")
    assert [s.heel_deg for s in barge.states] == [0.0, 10.0]
    both = eqsolve.solve(bundled, heels="-10,0,10", method="drainage")
    assert [s.heel_deg for s in both.states] == [-10.0, 0.0, 10.0]
    assert not any(s.added for s in both.states)
    assert -1.0 < both.summary.equilibrium_heel_deg < 0.0


def test_the_console_and_csv_mark_the_added_state(tmp_path):
    r = run_eqsolve("--method", "drainage", "--heel", "0,10", "--quiet", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    assert "3 states (2 asked, 1 added)" in r.stdout
    assert "not asked: added, brackets the upright equilibrium" in r.stdout
    row = next(ln for ln in r.stdout.splitlines() if ln.rstrip().endswith("yes *"))
    assert float(row.split()[0]) < 0
    # the two-sided summary now has its answers: the equilibrium and the positive side
    assert "equilibrium heel               -0.1" in r.stdout
    doc = json.loads((tmp_path / "curve.json").read_text())
    assert [s.get("added") for s in doc["states"]] == [UPRIGHT_ADDED, None, None]
    header = (tmp_path / "curve.csv").read_text().splitlines()[0].split(",")
    assert "added" in header


@pytest.mark.slow
def test_the_flexible_bundled_curve_brackets_its_equilibrium(bundled):
    """nlp on the bundled model at the default heels: the added state is an nlp state
    like the others (its refinement record, its second-order check), M changes sign
    between it and 0 deg, and the answers measured from the equilibrium exist: the
    positive side and the door immersion heels toward +heel."""
    curve = eqsolve.solve(bundled, heels="0:5:90", method="nlp")
    (added,) = [s for s in curve.states if s.added]
    zero = next(s for s in curve.states if s.heel_deg == 0.0)
    assert added.converged and added.stable is True
    assert added.refinement["reason"] is None and added.branches == ()
    assert zero.righting_moment_Nm * added.righting_moment_Nm < 0
    e = curve.summary.equilibrium_heel_deg
    assert min(added.heel_deg, 0.0) < e < max(added.heel_deg, 0.0)
    assert curve.summary.sides["positive"]["range_of_positive_stability_deg"] is not None
    assert any(o["immersion_heel_positive_deg"] is not None for o in curve.summary.openings)
    assert len(curve.states) == 20
