"""pitch_deg on every state, and the nlp second-order check (stable, min_curvature)."""

import dataclasses

import numpy as np
import pytest

from eqsolve.methods import drainage
from eqsolve.methods.skeleton import StateRecord, pitch_deg
from eqsolve.physics.pose import body_to_world, rotation
from generic import barge_problem, rigid_box


def _record(heel_deg, trim_deg):
    return StateRecord(heel_deg, 0.0, 1.0, np.radians(trim_deg), 0.0, np.zeros(3), 0.0, 0,
                       0.0, {}, []).as_record()


def test_pitch_is_the_trim_upright():
    for t in (-7.0, 0.0, 2.5, 30.0):
        assert _record(0.0, t)["pitch_deg"] == pytest.approx(t, abs=1e-12)


@pytest.mark.parametrize("heel", [-60.0, -20.0, 15.0, 45.0, 85.0, 120.0, 180.0])
@pytest.mark.parametrize("trim", [-10.0, 3.0, 20.0])
def test_pitch_closed_form_at_heel(heel, trim):
    """Under X = Rx(h) Ry(t) x the body's +x axis is R e_x = (cos t, sin h sin t,
    -cos h sin t); the nose is the -x end, so it stands above the tail by
    sin(pitch) = cos(h) sin(t) of the unit axis. Checked here against the two ends of
    a body segment carried by the pose itself (physics.pose.body_to_world), and
    against the closed form pitch = asin(cos h sin t)."""
    h, t = np.radians(heel), np.radians(trim)
    nose, tail = body_to_world(np.array([[0.0, 0.3, 0.1], [2.0, 0.3, 0.1]]), h, t, 0.4,
                               (1.0, 0.0, 0.0))
    rise = (nose[2] - tail[2]) / np.linalg.norm(nose - tail)
    p = _record(heel, trim)["pitch_deg"]
    assert np.sin(np.radians(p)) == pytest.approx(rise, abs=1e-12)
    assert p == pytest.approx(np.degrees(np.arcsin(np.cos(h) * np.sin(t))), abs=1e-12)
    # the angle to the water plane: that of the axis to its horizontal projection
    ax = rotation(h, t)[:, 0]
    assert abs(p) == pytest.approx(np.degrees(np.arctan2(abs(ax[2]), np.hypot(ax[0], ax[1]))),
                                   abs=1e-9)


def test_pitch_vanishes_where_trim_is_a_yaw():
    """At +-90 deg Ry(trim) turns the body about the vertical (physics.pose.trim_is_yaw):
    the x axis stays level whatever the trim, so pitch is 0 exactly."""
    for heel in (90.0, -90.0):
        for trim in (0.0, 20.0, -35.0):
            assert _record(heel, trim)["pitch_deg"] == 0.0
    # 85 deg with a 20 deg trim is a pitch of about 1.7 deg, not 20
    assert pitch_deg(85.0, np.radians(20.0)) == pytest.approx(1.7, abs=0.05)


def test_drainage_pitch_of_a_barge_trimmed_by_its_cg():
    """The barge's CG moved 0.3 m aft (to larger x, the tail): the tail sinks, so the
    nose rises and pitch is positive; at every heel pitch is the rise of the body's x
    axis in the solved pose, and at 90 deg it is 0."""
    prob = barge_problem()
    x, y, z = prob.body.center_of_gravity
    prob = dataclasses.replace(
        prob, body=dataclasses.replace(prob.body, center_of_gravity=(x + 0.3, y, z)))
    heels = [0.0, 30.0, 60.0, 90.0]
    curve = drainage.solve_curve(prob, heels, {})
    for heel, s in zip(heels, curve.states):
        r = s.record
        assert r["converged"]
        h, t = np.radians(heel), np.radians(r["trim_deg"])
        ax = rotation(h, t)[:, 0]
        assert r["pitch_deg"] == pytest.approx(np.degrees(np.arcsin(-ax[2])), abs=1e-9)
        if heel < 90.0:
            assert r["pitch_deg"] > 0.5
    assert curve.states[0].record["pitch_deg"] == pytest.approx(
        curve.states[0].record["trim_deg"], abs=1e-12)
    assert curve.states[-1].record["pitch_deg"] == 0.0


# ---------------------------------------------------------------- stable, min_curvature

@pytest.mark.parametrize("KG, stable", [(0.3, True), (0.8, False)])
def test_rigid_box_trim_curvature_by_hand(KG, stable):
    """A box 1 m long, 4 m wide at draught T = 0.5 m, heel imposed at 0: trim is its
    one soft direction. The reduced potential Pi(h, trim) / W of a wall-sided hull has
    d2/dh2 = rho g A_wp / W = 1 / T and d2/dtrim2 = GM_L = KB + L^2 / (12 T) - KG
    (metacentric height, e.g. Biran, Ship Hydrostatics and Stability, ch. 2), and no
    cross term by symmetry. The NLP's tangent directions are (dh, dtrim, dr) with
    dr = dr/dtrim dtrim, |dr/dtrim| = cos(heel) = 1, so in its orthonormal null space
    basis the trim eigenvalue is GM_L / 2. With KG = 0.8 GM_L < 0: IPOPT started on the
    symmetric pose stays at that stationary point, a maximum in trim, and the check says
    so. The eigenvalues also agree with a finite-difference Hessian of the NLP's own
    objective along the constraint manifold."""
    import casadi as ca

    from eqsolve.methods.nlp.ipopt import NLPSolver
    from eqsolve.methods.nlp.stability import (active_system, reduced_hessian_dense,
                                               state_stability)

    L, B, T = 1.0, 4.0, 0.5
    prob, system = rigid_box(L, B, T, KG)
    h0 = KG - T  # CG height above the water at even keel
    solver = NLPSolver(system, (h0, 0.0, 0.0))
    sol = solver.solve(0.0, None, x0=solver.model.initial_guess((h0, 0.0, 0.0)))
    assert sol.success and sol.x[1] == pytest.approx(0.0, abs=1e-12)
    GM_L = T / 2 + L**2 / (12 * T) - KG
    out = state_stability(solver, sol)
    assert out["stable"] is stable
    H, JA = active_system(solver, sol)
    full = reduced_hessian_dense(H, JA)
    np.testing.assert_allclose(np.sort(full), np.sort([1 / T, GM_L / 2]), rtol=1e-6)
    assert out["min_curvature"] == pytest.approx(min(1 / T, GM_L / 2), rel=1e-6)
    # finite differences of f(h, trim) = Pi / W on the manifold r = r(trim, 0)
    nlp = solver.model.nlp
    f = ca.Function("f", [nlp.x, nlp.p], [nlp.f])
    p = solver.p

    def fr(h, t):
        return float(f(solver.model.initial_guess((h, t, 0.0)), p))

    d = 1e-4
    h, t = sol.x[0], sol.x[1]
    Fhh = (fr(h + d, t) - 2 * fr(h, t) + fr(h - d, t)) / d**2
    Ftt = (fr(h, t + d) - 2 * fr(h, t) + fr(h, t - d)) / d**2
    Fht = (fr(h + d, t + d) - fr(h + d, t - d) - fr(h - d, t + d) + fr(h - d, t - d)) / (4 * d * d)
    M = np.diag([1.0, 2.0])  # |(dh, dtrim, dr)|^2 per unit of (dh, dtrim)
    Hr = np.array([[Fhh, Fht], [Fht, Ftt]])
    fd = np.linalg.eigvalsh(np.linalg.inv(np.sqrt(M)) @ Hr @ np.linalg.inv(np.sqrt(M)))
    np.testing.assert_allclose(np.sort(full), fd, rtol=1e-4)


def _barge_states(heels):
    from eqsolve.methods.nlp.solver import NLP

    m = NLP(barge_problem(), {"sensitivity": False})
    start, out = m.upright(), []
    for heel in heels:
        a = m.solve_state(np.radians(heel), start)
        assert a.converged
        start = a.result
        out.append(a.result)
    return m, out


def test_barge_at_10_deg_is_a_strict_minimum():
    """The barge heeled 10 deg presses its bags on taut straps: a strict minimum. The
    sparse check (inertia, eigenvalue nearest 0) agrees with the whole dense spectrum of
    the reduced Hessian."""
    from eqsolve.methods.nlp.stability import (active_system, negative_curvatures,
                                               reduced_hessian_dense, state_stability)

    m, (sol,) = _barge_states([10.0])
    out = state_stability(m.solver, sol)
    assert out["stable"] is True and out["min_curvature"] > 0
    H, JA = active_system(m.solver, sol)
    assert negative_curvatures(H, JA) == 0
    full = reduced_hessian_dense(H, JA)
    assert out["min_curvature"] == pytest.approx(full[0], rel=1e-6)


def test_nlp_records_carry_stable_and_min_curvature():
    from eqsolve.methods.nlp import api as nlp

    curve = nlp.solve_curve(barge_problem(), [10.0],
                            {"sensitivity": False})
    r = curve.states[0].record
    assert r["stable"] is True and r["min_curvature"] > 0
    assert list(r)[-6:] == ["stable", "min_curvature", "soft_mode", "refinement", "branches",
                            "timing_s"]
    assert set(r["refinement"]) == {"reason", "intermediate_heels_deg", "iterations",
                                    "converged"}
    assert r["branches"] == []
