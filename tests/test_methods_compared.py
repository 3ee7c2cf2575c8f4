"""Every registered method (methods/registry.py) on one small problem, against the others.

The barge with its bags made rigid is a problem every method solves: drainage exactly
(nested 1-D solves on the exact integration of the triangles), nlp as a minimum of the
potential on the same triangles, relax by time stepping to rest under a uniform pressure
per pressure element. Each method's agreement with drainage is its row of
generic.RIGID_AGREEMENT; a method added to the registry without one fails here until it
states how close it comes.
"""

from __future__ import annotations

import numpy as np
import pytest

from eqsolve.methods import registry
from generic import RIGID_AGREEMENT

HEELS = [0.0, 10.0, 25.0]


@pytest.fixture(scope="module")
def curves(barge):
    rigid = barge.with_rigid_bags()
    return {name: registry.solve_curve(rigid, HEELS, name) for name in registry.METHODS}


def test_every_registered_method_states_its_agreement():
    assert set(RIGID_AGREEMENT) == set(registry.METHODS)


@pytest.mark.parametrize("name", sorted(registry.METHODS))
def test_every_registered_method_agrees_with_drainage_on_rigid_bags(curves, name):
    exact = [s.record for s in curves["drainage"].states]
    got = [s.record for s in curves[name].states]
    m_tol, trim_tol, height_tol = RIGID_AGREEMENT[name]
    scale = max(abs(r["righting_moment_Nm"]) for r in exact)
    assert [r["heel_deg"] for r in got] == HEELS
    assert all(r["converged"] for r in got)
    np.testing.assert_allclose([r["righting_moment_Nm"] for r in got],
                               [r["righting_moment_Nm"] for r in exact],
                               rtol=0, atol=m_tol * scale + 1e-9)
    np.testing.assert_allclose([r["trim_deg"] for r in got], [r["trim_deg"] for r in exact],
                               rtol=0, atol=trim_tol + 1e-12)
    np.testing.assert_allclose([r["cg_height_m"] for r in got],
                               [r["cg_height_m"] for r in exact], rtol=0, atol=height_tol + 1e-12)


def test_the_rigid_barge_rights_itself_and_is_symmetric_upright(curves):
    """What the agreement is about: M = 0 upright by symmetry, then rising with heel."""
    for name, curve in curves.items():
        M = [s.record["righting_moment_Nm"] for s in curve.states]
        assert abs(M[0]) < 1e-9 * abs(M[2]), name
        assert 0.0 < M[1] < M[2], name
