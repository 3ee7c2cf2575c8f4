"""IPOPT's intermediate callback: stop the solve when the run has been interrupted.

CasADi calls it once per IPOPT iteration (the nlpsol option iteration_callback);
returning 1 makes IPOPT end with User_Requested_Stop. It returns 1 once a signal has
been recorded (eqsolve.interrupts), so that Ctrl-C inside a solve of hundreds of
iterations ends it within one iteration, and the solver's caller raises Interrupted
(NLPSolver._run) instead of treating the stop as a failed state.
"""

from __future__ import annotations

import casadi as ca

from eqsolve import interrupts


class StopOnInterrupt(ca.Callback):
    """The iteration callback of an NLP with n_x unknowns, n_g constraints, n_p
    parameters (the sizes of nlpsol's outputs it is handed)."""

    def __init__(self, n_x: int, n_g: int, n_p: int):
        ca.Callback.__init__(self)
        self._sizes = {"f": 1, "x": n_x, "lam_x": n_x, "g": n_g, "lam_g": n_g, "lam_p": n_p}
        self.construct("eqsolve_stop_on_interrupt", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "stop"

    def get_sparsity_in(self, i):
        n = self._sizes.get(ca.nlpsol_out(i), 0)
        return ca.Sparsity.dense(n, 1) if n else ca.Sparsity(0, 0)

    def eval(self, args):
        return [1 if interrupts.requested() is not None else 0]
