"""relax, the time stepping: explicit central differences with element damping, to rest.

Per step n (docs/relax.md, "Time stepping"), with the static forces F_n of
relax_model at the positions of step n:

    body   (M_b / dt + C_b / 2) v_{n+1/2} = (M_b / dt - C_b / 2) v_{n-1/2} + Q_n
    nodes  (m_i / dt + c A_i / 2) v_{n+1/2} = (m_i / dt - c A_i / 2) v_{n-1/2} + f_i,n
    then   x_{n+1} = x_n + dt v_{n+1/2}

M_b = diag(m_body, I_a) for (h, theta); C_b the body's element damping (2x2), c A_i
that of node i (lumped area A_i). The damping term is centred (trapezoidal), so it
never limits the step: any c >= 0 is stable at dt <= 2 / omega_max.

A state stops (checked every CHECK_EVERY steps) when either

    at rest                   kinetic energy <= ke_tol_J, force residual <= force_tol_N
                              (largest |f_i| of a node, and |Q_h|), moment residual
                              <= moment_tol_Nm (|Q_theta|), at the check (and, with
                              rest_moment_rule, M steady over the last rest_window_s:
                              spread <= REST_MOMENT_RTOL max(|M|, moment_scale_Nm));
    at rest within the floor  over the last stall_window_s of simulated time: the
                              kinetic energy <= ke_tol_J at every check, each residual
                              either below its tolerance now or at a floor (the mean of
                              the window's second half neither below (1 - STALL_FALL_TOL)
                              nor above (1 + STALL_RISE_TOL) times the first half's),
                              and the static holding moment M steady (its spread over
                              the window <= STALL_MOMENT_RTOL max(|M|, moment_scale_Nm));

a run that reaches max_steps or max_time_s first is "still moving" and has not
converged (docs/relax.md, "Stopping"). At heel +-90 deg the trim is a yaw
(physics.pose.trim_is_yaw): held at 0, the heave alone is stepped.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from eqsolve.methods.relax.model import RelaxModel
from eqsolve.physics.pose import trim_is_yaw

CHECK_EVERY = 10  # steps between two checks of the stopping criteria
HISTORY_STRIDE0 = 4  # steps between two history rows at first (doubled as rows fill up)
#: A residual is at a floor over the stall window when the mean of the window's second
#: half is not below (1 - STALL_FALL_TOL) times the first half's, nor above
#: (1 + STALL_RISE_TOL) times it: a floor is stationary, a creep falls monotonically
#: (however slowly: an over-damped trim mode creeping 5 % per half window is still
#: moving), and a stationary floor's half means straddle each other, so the test
#: passes within a few checks of the sliding window (docs/relax.md, "Stopping").
STALL_FALL_TOL = 0.02
STALL_RISE_TOL = 0.25
#: M is steady over the stall window when its spread (max - min of the static holding
#: moment at the checks) is at most this fraction of max(|M|, moment_scale_Nm): 2e-4,
#: the accuracy "at rest" gives M on the bundled model (docs/relax.md, "Stopping").
STALL_MOMENT_RTOL = 2e-4

#: M's spread over the last REST_PERIODS heave periods is recorded at every stop.
#: With REST_MOMENT_RULE, "at rest" would also ask it to be at most REST_MOMENT_RTOL
#: max(|M|, moment_scale_Nm), so that a momentary dip of the residuals while M drifts
#: is not taken for rest. Off: at 1e-3 it kept the bundled flexible 30 deg state
#: running for over 1 s simulated past the check where the three tolerances held
#: (docs/relax.md, "Stopping").
REST_PERIODS = 0.5
REST_MOMENT_RTOL = 1e-3
REST_MOMENT_RULE = False

AT_REST = "at rest"
AT_REST_FLOOR = "at rest within the floor"


@dataclass
class StepSettings:
    damping: float  # c, Pa s/m
    dt: float  # s
    node_mass: np.ndarray  # (n,) kg, dynamic (possibly scaled) masses of the flexible nodes
    max_steps: int
    max_time_s: float
    ke_tol_J: float
    force_tol_N: float
    moment_tol_Nm: float
    stall_window_s: float = float("inf")  # inf: no stall detection
    moment_scale_Nm: float = 0.0  # the |M| below which M's steadiness is absolute
    rest_window_s: float = 0.0  # M steady over this long for "at rest" (0: no such test)
    rest_moment_rule: bool = True  # False: the spread is recorded, not required
    history_rows: int = 3000


@dataclass
class RelaxRun:
    """Where a state's relaxation ended, and how."""

    q: np.ndarray  # (2,) h m, trim rad
    X: np.ndarray  # (n, 3) world node positions, m
    steps: int
    time_s: float
    converged: bool
    reason: str
    kinetic_energy_J: float
    force_residual_N: float
    moment_residual_Nm: float
    history: list = field(default_factory=list)
    floor: Optional[dict] = None  # at rest within the floor: what the window showed
    rest_moment_spread_Nm: Optional[float] = None  # M's spread over the rest window
    continuation: list = field(default_factory=list)  # intermediate heels walked first
    total_steps: Optional[int] = None  # steps with the intermediate heels' (None: steps)


def residuals(fr) -> tuple:
    """(force residual N, moment residual N m) of the static forces.

    force: the largest |f_i| of a flexible node and |Q_h|; moment: |Q_theta|.
    """
    f = abs(float(fr.Q[0]))
    if len(fr.f):
        f = max(f, float(np.sqrt(np.max(np.einsum("ij,ij->i", fr.f, fr.f)))))
    return f, abs(float(fr.Q[1]))


def _row(t, q, moment, ke, fr, columns, hold_trim=False) -> dict:
    row = {"time_s": t, "cg_height_m": q[0], "trim_deg": np.degrees(q[1]),
           "moment_Nm": moment, "kinetic_energy_J": ke}
    cf = fr.detail.get("contact_force")
    for name, j in columns:
        row[f"{name}_contact_force_N"] = None if j is None else float(np.linalg.norm(cf[j]))
    row["force_residual_N"], row["moment_residual_Nm"] = residuals(fr)
    if hold_trim:  # the trim is held: its moment is a constraint torque, not a residual
        row["moment_residual_Nm"] = 0.0
    # Where the residual sits: the largest |f_i| over the nodes the contact penalty
    # presses, and over the rest (docs/relax.md, "Stopping": the floor).
    idx = fr.detail.get("contact_index")
    if idx is not None and len(fr.f):
        f2 = np.einsum("ij,ij->i", fr.f, fr.f)
        free = np.ones(len(f2), bool)
        free[idx] = False
        row["force_residual_contact_N"] = float(np.sqrt(f2[idx].max())) if len(idx) else 0.0
        row["force_residual_free_N"] = float(np.sqrt(f2[free].max())) if free.any() else 0.0
    return row


class StallWindow:
    """The last `n` checks (kinetic energy, residuals, M) and the stall test over them."""

    def __init__(self, n: int, s: StepSettings):
        self.n = max(int(n), 4)
        self.data = np.zeros((self.n, 4))  # ke, force residual, moment residual, M
        self.count = 0
        self.s = s

    def add(self, ke, fres, mres, moment):
        self.data[self.count % self.n] = (ke, fres, mres, moment)
        self.count += 1

    def stalled(self) -> Optional[dict]:
        """The floor record when the window shows rest within the floor, else None."""
        if self.count < self.n:
            return None
        s = self.s
        k = self.count % self.n
        d = np.roll(self.data, -k, axis=0)  # oldest first
        ke, fres, mres, M = d.T
        if ke.max() > s.ke_tol_J:
            return None
        half = self.n // 2
        for r, tol in ((fres, s.force_tol_N), (mres, s.moment_tol_Nm)):
            if r[-1] <= tol:
                continue
            a, b = r[:half].mean(), r[half:].mean()
            if not (1.0 - STALL_FALL_TOL) * a <= b <= (1.0 + STALL_RISE_TOL) * a:
                return None
        spread = float(M.max() - M.min())
        if spread > STALL_MOMENT_RTOL * max(abs(M[-1]), s.moment_scale_Nm):
            return None
        return {"force_floor_N": float(fres.max()), "moment_floor_Nm": float(mres.max()),
                "force_mean_N": float(fres.mean()), "moment_spread_Nm": spread,
                "kinetic_energy_max_J": float(ke.max()), "window_checks": self.n}

    @staticmethod
    def checks(window_s: float, dt: float) -> Optional[int]:
        if not np.isfinite(window_s):
            return None
        return int(np.ceil(window_s / (CHECK_EVERY * dt)))


class RestWindow:
    """The static holding moment M at the last `n` checks and the steadiness "at rest"
    asks of it: a spread (max - min) of at most REST_MOMENT_RTOL max(|M|,
    moment_scale_Nm) over a full window. n = 0: no window, M is not tested. With
    s.rest_moment_rule False the spread is only recorded."""

    def __init__(self, n: int, s: StepSettings):
        self.n = int(n)
        self.M = deque(maxlen=max(self.n, 1))
        self.s = s

    def add(self, moment):
        self.M.append(float(moment))

    def spread(self) -> Optional[float]:
        """M's spread over the checks held (None: no window)."""
        if not self.n or not self.M:
            return None
        return max(self.M) - min(self.M)

    def steady(self) -> bool:
        if not self.n or not self.s.rest_moment_rule:
            return True
        if len(self.M) < self.n:
            return False
        return self.spread() <= REST_MOMENT_RTOL * max(abs(self.M[-1]), self.s.moment_scale_Nm)

    @staticmethod
    def checks(window_s: float, dt: float) -> int:
        """The checks that span window_s of simulated time (0 for none)."""
        if not window_s > 0 or not np.isfinite(window_s):
            return 0
        return int(np.ceil(window_s / (CHECK_EVERY * dt))) + 1


def relax_state(model: RelaxModel, heel: float, q0, X0, s: StepSettings, columns) -> RelaxRun:
    """Damped explicit time stepping from rest at (q0, X0) at heel (rad), to rest.

    columns: (bag name, index among the flexible bags or None) per bag, for the
    history's <bag>_contact_force_N columns.
    """
    dt, c = s.dt, s.damping
    q = np.array(q0, float)
    # At +-90 deg the trim is a yaw with no stiffness: held at 0 as by every method
    # (physics.pose.trim_is_yaw), so M is the moment about the body's own x axis.
    hold = trim_is_yaw(heel)
    if hold:
        q[1] = 0.0
    X = np.array(X0, float).reshape(-1, 3)
    vb = np.zeros(2)
    V = np.zeros_like(X)
    Mb = np.diag([model.rig_mass, model.rig_inertia])
    m = np.asarray(s.node_mass, float)[:, None]
    cA = (c * model.node_area)[:, None]
    a_n = (m / dt - cA / 2) / (m / dt + cA / 2)
    b_n = 1.0 / (m / dt + cA / 2)
    model.reset_contact()

    history, stride = [], HISTORY_STRIDE0
    t, ke, fres, mres = 0.0, 0.0, np.inf, np.inf
    reason, converged, n, floor = "time limit", False, 0, None
    max_steps = int(min(s.max_steps, np.ceil(s.max_time_s / dt)))
    n_window = StallWindow.checks(s.stall_window_s, dt)
    # a window longer than the run can never fill: no stall test
    window = (StallWindow(n_window, s) if n_window and n_window <= max_steps // CHECK_EVERY
              else None)
    rest = RestWindow(RestWindow.checks(s.rest_window_s, dt), s)
    for n in range(max_steps + 1):
        record = n % stride == 0
        check = n % CHECK_EVERY == 0 or n == max_steps
        fr = model.evaluate(heel, q, X, detail=record)
        Cb = model.body_damping(fr.R, c)
        if hold:  # heave only
            vb_new = np.array([((Mb[0, 0] / dt - Cb[0, 0] / 2) * vb[0] + fr.Q[0])
                               / (Mb[0, 0] / dt + Cb[0, 0] / 2), 0.0])
        else:
            vb_new = np.linalg.solve(Mb / dt + Cb / 2, (Mb / dt - Cb / 2) @ vb + fr.Q)
        V_new = a_n * V + b_n * fr.f
        if record or check:
            vb_mid, V_mid = 0.5 * (vb + vb_new), 0.5 * (V + V_new)
            ke = 0.5 * (vb_mid @ Mb @ vb_mid + float(np.sum(m * V_mid * V_mid)))
        if record:
            torque = model.body_damping_heel_torque(fr.R, vb_mid, c)
            row = _row(t, q, fr.heel_moment - torque, ke, fr, columns, hold)
            history.append(row)
            if len(history) > s.history_rows:
                history = history[::2]
                stride *= 2
        if check:
            fres, mres = residuals(fr)
            if hold:
                mres = 0.0
            if not (np.isfinite(ke) and np.isfinite(fres) and np.all(np.isfinite(q))):
                reason = "diverged (non-finite state)"
                break
            rest.add(fr.heel_moment)
            if (ke <= s.ke_tol_J and fres <= s.force_tol_N and mres <= s.moment_tol_Nm
                    and rest.steady()):
                converged, reason = True, AT_REST
                break
            if window is not None:
                window.add(ke, fres, mres, fr.heel_moment)
                floor = window.stalled() if ke <= s.ke_tol_J else None
                if floor is not None:
                    converged, reason = True, AT_REST_FLOOR
                    break
        if n == max_steps:
            break
        vb, V = vb_new, V_new
        q = q + dt * vb
        X = X + dt * V
        t += dt
    # The last row is the state reported (static moment, no damping torque).
    if history and history[-1]["time_s"] == t:
        history.pop()
    fr = model.evaluate(heel, q, X, detail=True)
    history.append(_row(t, q, fr.heel_moment, ke, fr, columns, hold))
    if reason == "time limit" and window is not None:
        reason = "time limit: still moving"
    return RelaxRun(q, X, n, t, converged, reason, float(ke), float(fres), float(mres), history,
                    floor, rest.spread())
