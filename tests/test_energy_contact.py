"""energy.contact: the penalty on the hull's gap that relax applies."""

from __future__ import annotations

import numpy as np

from eqsolve.energy.contact import penalty_forces


def test_penalty_pushes_a_node_out_along_the_normal_by_stiffness_times_depth():
    """A sphere of radius R as phi = 2 (|Y| - R) (|grad phi| = 2, not a distance): a node
    at depth d inside gets k d along the outward normal; one outside gets nothing."""
    R, k = 1.5, 2.0e5
    rng = np.random.default_rng(0)
    n = rng.standard_normal((4, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    depth = np.array([1e-3, 2e-6, -1e-3, 0.0])  # > 0 inside
    Y = (R - depth)[:, None] * n
    phi = 2 * (np.linalg.norm(Y, axis=1) - R)
    grad = 2 * Y / np.linalg.norm(Y, axis=1)[:, None]
    inside, f = penalty_forces(phi, grad, k)
    assert inside.tolist() == [True, True, False, False]
    np.testing.assert_allclose(f, k * depth[:2, None] * n[:2], rtol=1e-9)
