"""dM/dheel of a converged nlp state, the slope the adaptive continuation predicts with.

The heel is the right-hand side of the NLP's row 0 (heel - target = 0) and the righting
moment is M = -W lam_0 (methods.nlp.model). The implicit-function theorem on the KKT
conditions, with the activity rule of sensitivity.kkt_derivatives ("barrier": every
row or bound with |lam| / slack above RATIO_DROP enters with its linearised
complementarity), gives d(x, lam)/d target from one solve

    [ H     J_A' ] [ dx   ]   [ 0   ]
    [ J_A   -D   ] [ dlam ] = [ e_0 ]

(d g_0 / d target = -1). The derivative holds the active set: across a change of the
bags in contact it is each end's one-sided slope, which is what the continuation's
trapezoid compares (methods.skeleton, "Adaptive continuation").
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sps

from eqsolve.methods.nlp.ldl import factorise
from eqsolve.methods.nlp.sensitivity import RATIO_DROP, TINY, _ratio
from eqsolve.methods.nlp.stability import kkt_parts


def heel_slope(solver, sol) -> float | None:
    """dM/dheel (N m per rad) of a converged Solution at an imposed heel; None where the
    KKT matrix cannot be factorised or the answer is not finite."""
    model = solver.model
    x, lam_g, lam_x = sol.x, sol.lam_g, sol.lam_x
    H, g, J, (lbx, ubx, lbg, ubg) = kkt_parts(solver, sol)
    bounded = np.flatnonzero(np.isfinite(lbx) | np.isfinite(ubx))
    value = np.concatenate([g, x[bounded]])
    lam = np.concatenate([lam_g, lam_x[bounded]])
    is_eq = np.concatenate([lbg == ubg, np.zeros(len(bounded), bool)])
    ratio, slack = _ratio(value, np.concatenate([lbg, lbx[bounded]]),
                          np.concatenate([ubg, ubx[bounded]]), lam)
    rows = np.flatnonzero(is_eq | (ratio > RATIO_DROP))
    d = np.where(is_eq, 0.0, slack / (np.abs(lam) + TINY))[rows]
    JB = sps.csr_matrix((np.ones(len(bounded)), (np.arange(len(bounded)), bounded)),
                        shape=(len(bounded), len(x)))
    JA = sps.vstack([J, JB]).tocsr()[rows]
    K = sps.bmat([[H, JA.T], [JA, -sps.diags(d)]], format="csr")
    rhs = np.zeros(K.shape[0])
    rhs[len(x)] = 1.0  # row 0 is an equality: the first of the kept rows
    try:
        lu = factorise(K)
    except RuntimeError:
        return None
    try:
        dlam0 = float(lu.solve(rhs)[len(x)])
    except RuntimeError:
        return None
    finally:
        lu.free()
    slope = -model.W * dlam0
    return slope if np.isfinite(slope) else None
