"""The floating attitude: heel an unknown too, under an optional constant heeling moment.

drainage solves the rigid three-degree-of-freedom equilibrium (heave, trim, heel), nlp
the same NLP as an imposed heel without the heel row and with -M_h heel in the
potential. Checked against the imposed-heel solves of the same methods: at the heel the
free solve finds, the imposed solve's righting moment is the heeling moment; against
symmetry; against the list formula of an off-centre weight; and the capsize record
when the moment exceeds the largest righting moment of the curve.
"""


import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.methods import drainage, registry
from eqsolve.methods.nlp import api as nlp
from eqsolve.methods.skeleton import CAPSIZES
from generic import barge_problem, bundled_problem

NLP = {"sensitivity": False}


@pytest.fixture(scope="module")
def bundled_rigid():
    return bundled_problem().with_rigid_bags()


@pytest.fixture(scope="module")
def barge_rigid():
    return barge_problem().with_rigid_bags()


def free(method, problem, moment=0.0):
    c = registry.solve_free(problem, method, {}, moment)
    assert len(c.states) == 1
    return c.states[0].record


def imposed(method, problem, heel_deg):
    return registry.solve_curve(problem, [heel_deg], method, {}).states[0].record


@pytest.mark.parametrize("method", ["drainage", "nlp"])
def test_symmetric_barge_floats_upright(method, barge_rigid):
    """The barge and its two bags are symmetric about the centre plane: upright is the
    floating attitude, and the imposed-heel record at 0 agrees in heave and trim."""
    r = free(method, barge_rigid)
    assert r["converged"] and r["heel_free"] is True
    assert abs(r["heel_deg"]) < 1e-7
    assert r["righting_moment_Nm"] == 0.0 and r["gz_m"] == 0.0
    up = imposed(method, barge_rigid, 0.0)
    assert up["heel_free"] is False
    assert r["cg_height_m"] == pytest.approx(up["cg_height_m"], abs=1e-8)
    assert r["trim_deg"] == pytest.approx(up["trim_deg"], abs=1e-6)


@pytest.mark.parametrize("method", ["drainage", "nlp"])
def test_bundled_lists_from_the_cg_offset(method, bundled_rigid):
    """The bundled CG is 2.1 mm off the centre plane. The floating attitude is the heel
    where M = 0: to first order -M(0) / M'(0) (M' by central differences of imposed
    solves, 0.5 deg apart), and the list formula of an off-centre weight,
    tan(phi) = -(Y_G - Y_B) / GM0 with Y_G - Y_B = M(0) / W (Rawson and Tupper, Basic
    Ship Theory, 5th ed., section 4.9, list), within 2 %: the waterplane GM0 and the
    slope of the curve differ by the bags' waterplanes leaving the water."""
    r = free(method, bundled_rigid)
    assert r["converged"] and r["heel_free"]
    c = registry.solve_curve(bundled_rigid, [-0.25, 0.0, 0.25], method, {})
    M = np.array([s.record["righting_moment_Nm"] for s in c.states])
    W = M[1] / c.states[1].record["gz_m"]
    slope = (M[2] - M[0]) / np.radians(0.5)
    predicted = np.degrees(-M[1] / slope)
    assert M[1] > 1.0  # a list toward -heel, of a tenth of a degree
    assert r["heel_deg"] < 0
    assert r["heel_deg"] == pytest.approx(predicted, rel=1e-3)
    listed = np.degrees(np.arctan(-(M[1] / W) / c.gm0_waterplane_m))
    assert r["heel_deg"] == pytest.approx(listed, rel=0.02)
    assert abs(r["residuals"]["heel_moment_Nm"]) < 1e-6 * abs(M[1])


def test_drainage_and_nlp_agree_on_the_floating_attitude(bundled_rigid):
    a, b = free("drainage", bundled_rigid, 50.0), free("nlp", bundled_rigid, 50.0)
    assert a["heel_deg"] == pytest.approx(b["heel_deg"], rel=1e-7)
    assert a["trim_deg"] == pytest.approx(b["trim_deg"], rel=1e-7)
    assert a["cg_height_m"] == pytest.approx(b["cg_height_m"], abs=1e-9)


@pytest.mark.parametrize("method", ["drainage", "nlp"])
@pytest.mark.parametrize("case, moment", [("barge", 400.0), ("barge", -600.0),
                                          ("bundled", 100.0), ("bundled", -120.0)])
def test_imposed_heel_at_the_free_heel_gives_the_heeling_moment(method, case, moment,
                                                                 bundled_rigid, barge_rigid):
    """Equilibrium under M_h: the imposed-heel solve at the heel found has M = M_h, to
    the solver's tolerance (M is W x a lever solved to 1e-13 m, or IPOPT's 1e-10 in
    the potential over W)."""
    problem = bundled_rigid if case == "bundled" else barge_rigid
    r = free(method, problem, moment)
    assert r["converged"] and r["heel_free"]
    assert r["righting_moment_Nm"] == moment
    assert np.sign(r["heel_deg"]) == np.sign(moment)
    back = imposed(method, problem, r["heel_deg"])
    assert back["righting_moment_Nm"] == pytest.approx(moment, rel=1e-6)
    assert back["trim_deg"] == pytest.approx(r["trim_deg"], abs=1e-6)
    assert abs(r["residuals"]["heel_moment_Nm"]) < 1e-6 * abs(moment)


@pytest.fixture(scope="module")
def bundled_peak(bundled_rigid):
    """(largest M, its heel) of the rigid bundled curve on a 5 deg grid (185 N m near
    20 deg)."""
    heels = [10.0, 15.0, 20.0, 25.0, 30.0]
    M = [s.record["righting_moment_Nm"]
         for s in registry.solve_curve(bundled_rigid, heels, "drainage", {}).states]
    return max(M), heels[int(np.argmax(M))]


@pytest.mark.parametrize("method", ["drainage", "nlp"])
def test_moment_above_the_maximum_capsizes(method, bundled_rigid, bundled_peak):
    """1.2 times the largest righting moment has no equilibrium: the capsize record.
    Below the peak there is one, before the angle of the peak."""
    peak, at = bundled_peak
    r = free(method, bundled_rigid, 1.2 * peak)
    assert r["converged"] is False and r["heel_free"] is True
    assert r["failure"] == CAPSIZES
    assert r["heel_deg"] is None and r["righting_moment_Nm"] is None
    ok = free(method, bundled_rigid, 0.9 * peak)
    assert ok["converged"]
    assert 0 < ok["heel_deg"] < at + 5


def test_relax_has_no_free_heel(barge_rigid):
    with pytest.raises(InputError, match="no free heel"):
        registry.solve_free(barge_rigid, "relax", {}, 0.0)


def test_sensitivity_with_a_free_heel_is_an_error(barge_rigid):
    with pytest.raises(InputError, match="sensitivity"):
        registry.solve_free(barge_rigid, "nlp", {"sensitivity": True}, 0.0)


def test_free_heel_direct_calls(barge_rigid):
    """The method modules' own entry points, with complete settings."""
    assert drainage.solve_free(barge_rigid, {}, 0.0).states[0].record["converged"]
    c = nlp.solve_curve(barge_rigid, [0.0], {})
    assert c.states[0].record["heel_free"] is False


@pytest.mark.slow
def test_bundled_flexible_lists_from_the_cg_offset():
    """With flexible bags (nlp) the bundled model lists a little more than rigid (the
    bags give under the heel: measured -0.124 against -0.115 deg), and the imposed solve
    at that heel balances: M within 1e-6 of the upright M(0) it cancels."""
    problem = bundled_problem()
    r = free("nlp", problem)
    rigid = free("drainage", problem.with_rigid_bags())
    assert r["converged"] and r["heel_free"]
    assert rigid["heel_deg"] < 0 and r["heel_deg"] < rigid["heel_deg"]
    assert r["heel_deg"] == pytest.approx(rigid["heel_deg"], rel=0.2)
    c = registry.solve_curve(problem, [r["heel_deg"], 0.0], "nlp", {})
    M, M0 = (s.record["righting_moment_Nm"] for s in c.states)
    assert abs(M) < 1e-6 * abs(M0)
