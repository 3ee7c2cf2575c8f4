"""Every registered method (methods/registry.py) on one small problem, against the others.

The barge with its bags made rigid is a problem every method solves: drainage exactly
(nested 1-D solves on the exact integration of the triangles), nlp as a minimum of the
potential on the same triangles, relax by time stepping to rest under a uniform pressure
per pressure element. Each method's agreement with drainage is the tolerance below; a
method added to the registry without one fails here until it states how close it is.
"""

from __future__ import annotations

import numpy as np
import pytest

from eqsolve.methods import registry

HEELS = [0.0, 10.0, 25.0]

# (M as a fraction of max |M|, trim deg, CG height m) each method's states may differ
# from drainage's by.
AGREEMENT = {
    "drainage": (0.0, 0.0, 0.0),
    # the same triangles and the same exact integration, to IPOPT's tolerance
    # (measured 3e-11, 4e-16 deg, 2e-12 m)
    "nlp": (1e-6, 1e-6, 1e-8),
    # the uniform centroid pressure errs on the triangles the waterline cuts, 25 cm ones
    # on this hull, and the rest state is found to relax's force and moment tolerances
    # (measured 0.74 %, 0.009 deg, 0.2 mm)
    "relax": (1e-2, 0.05, 1e-3),
}


@pytest.fixture(scope="module")
def curves(barge):
    rigid = barge.with_rigid_bags()
    return {name: registry.solve_curve(rigid, HEELS, name) for name in registry.METHODS}


def test_every_registered_method_states_its_agreement():
    assert set(AGREEMENT) == set(registry.METHODS)


@pytest.mark.parametrize("name", sorted(registry.METHODS))
def test_every_registered_method_agrees_with_drainage_on_rigid_bags(curves, name):
    exact = [s.record for s in curves["drainage"].states]
    got = [s.record for s in curves[name].states]
    m_tol, trim_tol, height_tol = AGREEMENT[name]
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
