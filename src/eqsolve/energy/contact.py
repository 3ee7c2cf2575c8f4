"""Contact of a flexible bag's nodes with the hull: the gap and its penalty.

The hull is the region phi_hull < 0 of its implicit (eqsolve.geometry: a closed form
for the generated kinds, a sampled spline for a mesh hull), evaluated at a node's
position Y in the body frame. That gap is the one definition both methods use, each
in its own way of finding the equilibrium:

- nlp: the row phi_hull(Y) >= 0 of every node; the contact force is its multiplier;
- relax: a penalty on the same gap, of energy k/2 d^2 with d = max(-phi, 0) / |grad phi|
  the depth along the normal n = grad phi / |grad phi|. `penalty_forces` gives its
  force k d n on the node, without the variation of |grad phi| across the penetration
  (micrometres at the default stiffness), which would need phi's Hessian.
"""

from __future__ import annotations

import numpy as np


def penalty_forces(phi, grad, k: float):
    """(inside (m,) bool, forces (k_in, 3) N on the nodes inside, in the frame of grad).

    phi (m,) m and grad (m, 3) of the hull's implicit at the nodes; k the penalty
    stiffness, N/m.
    """
    phi = np.asarray(phi, float)
    inside = phi < 0
    g = np.asarray(grad, float)[inside]
    gn = np.linalg.norm(g, axis=1)
    depth = -phi[inside] / gn
    return inside, (k * depth / gn)[:, None] * g
