"""dM/dheel of an nlp state (methods/nlp/heel_slope.py) against the moment of states
solved on either side of it."""

import numpy as np
import pytest

from eqsolve.methods.nlp.heel_slope import heel_slope
from eqsolve.methods.nlp.solver import NLP

DH_DEG = 0.2


@pytest.fixture(scope="module")
def barge_nlp(barge):
    m = NLP(barge, {"sensitivity": False})
    return m, m.solve_state(np.radians(10.0), m.upright()).result


def _moment(m, sol):
    return -sol.lam_g[0] * m.solver.model.W


def test_the_slope_is_the_central_difference_of_the_moment(barge_nlp):
    """The flexible barge at 10 deg, its contacts and straps unchanged within +-0.2 deg:
    the KKT derivative equals (M(10.2) - M(9.8)) / 0.4 deg to its O(h^2) and IPOPT's
    tolerance, and matches the heel's units (N m per rad)."""
    m, sol = barge_nlp
    slope = heel_slope(m.solver, sol)
    up = m.solve_state(np.radians(10.0 + DH_DEG), sol).result
    down = m.solve_state(np.radians(10.0 - DH_DEG), sol).result
    assert up.success and down.success
    fd = (_moment(m, up) - _moment(m, down)) / np.radians(2 * DH_DEG)
    assert slope == pytest.approx(fd, rel=1e-4)  # 2.5e-6 as measured
    assert abs(slope) > 1.0  # a righting curve that rises here, not a zero derivative


def test_the_slope_is_the_same_bits_for_the_same_state(barge_nlp):
    m, sol = barge_nlp
    assert heel_slope(m.solver, sol) == heel_slope(m.solver, sol)
