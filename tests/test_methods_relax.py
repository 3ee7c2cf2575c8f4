"""The relax method (the paper's damped pressure method) against drainage, nlp and itself.

relax shares the model with nlp and drainage but none of their solvers: its rest
state is that of the paper's uniform element pressure, so on a given mesh it differs
from the exact methods by the uniform-pressure error (paper section 2.5), which
shrinks with refinement (benchmarks/relax_mesh_refinement.py; slow test below).
Long runs carry the `slow` marker (`make test-slow`).
"""

import csv
import dataclasses
import json

import numpy as np
import pytest

from eqsolve.methods import drainage
from eqsolve.methods.relax import api as relax
from eqsolve.methods.relax import solver as relax_solver
from eqsolve.methods.relax.dynamics import REST_MOMENT_RTOL
from eqsolve.energy.bending import hinge_bending_kernel, hinge_rest_parameters, interior_hinges
from eqsolve.energy.membrane import svk_forces
from eqsolve.geometry import hull_phi_numpy
from eqsolve.heels import parse_heels
from eqsolve.model.problem import Body, Environment, Hull, Problem
from eqsolve.physics.pose import rotation
from eqsolve.energy.terms import BAG_TERMS
from eqsolve.methods.relax.kernels import (BagFaceForces, HingeForces, HullImplicit,
                                           NodeElementForces)
from eqsolve.methods.relax.model import RIGID_PRESSURE_SUBDIVISION, midpoint_subdivision
from eqsolve.physics.system import build_system
from generic import REPO, bundled_problem

RESULTS = REPO / "results" / "relax"


def remeshed(problem, hull=None, bags=None):
    """problem with other hull / bag mesh sizes (m)."""
    body = problem.body
    if hull is not None:
        body = dataclasses.replace(body, hull=dataclasses.replace(body.hull, mesh_size=hull))
    bag_list = problem.bags
    if bags is not None:
        bag_list = tuple(dataclasses.replace(b, mesh_size=bags) for b in problem.bags)
    return dataclasses.replace(problem, body=body, bags=bag_list)


def moments(curve):
    """M of the heels asked (a state added to bracket the upright equilibrium left out)."""
    return np.array([s.record["righting_moment_Nm"] for s in curve.states
                     if not s.record.get("added")], float)


@pytest.fixture(scope="module")
def bundled():
    return bundled_problem()


@pytest.fixture(scope="module")
def bundled_rigid(bundled):
    return bundled.with_rigid_bags()


def membrane_term(bag, bs):
    """The elements of the bag's registered membrane term (energy.terms)."""
    return BAG_TERMS["membrane"].elements(bag, bs, None)


# ---------------------------------------------------------------- the kernels


def test_membrane_forces_equal_svk_forces_and_face_kernel_areas_and_volume(barge):
    """relax's membrane forces (the registered term's compiled gradient) are exactly
    energy.membrane's SVK forces; the face kernel's area vectors and volume shares are
    the triangles'."""
    system = build_system(barge)
    bag, bs = barge.bags[0], system.bags[0]
    X0 = bs.mesh.vertices
    X = X0 + 2e-3 * np.random.default_rng(1).standard_normal(X0.shape)
    el = membrane_term(bag, bs)
    f = NodeElementForces(el.kernel, el.nodes, el.params, len(X0))(X)
    ref = svk_forces(X, bs.mesh.faces, X0, bag.youngs_modulus, bag.poisson_ratio, bag.thickness)
    np.testing.assert_allclose(f, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    _, nA, vol = BagFaceForces(bs.mesh.faces, len(X0), rho_g=0.0)(X)
    tri = X[bs.mesh.faces]
    np.testing.assert_allclose(nA, 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                               atol=1e-15)
    V = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6
    assert vol.sum() == pytest.approx(V, rel=1e-12)


def test_water_part_of_face_kernel_is_uniform_centroid_pressure(barge):
    """Each vertex gets -rho g max(-z_c, 0) n A / 3: the paper's uniform pressure."""
    system = build_system(barge)
    bs = system.bags[0]
    X = bs.mesh.vertices - np.array([0.0, 0.0, 0.05])  # partly under water
    rho_g = 1025.0 * 9.80665
    f_w = BagFaceForces(bs.mesh.faces, len(X), rho_g=rho_g)(X)[0]
    tri = X[bs.mesh.faces]
    nA = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    p = rho_g * np.maximum(-tri[:, :, 2].mean(axis=1), 0)
    ref = np.zeros_like(X)
    for a in range(3):
        np.add.at(ref, bs.mesh.faces[:, a], -p[:, None] * nA / 3)
    np.testing.assert_allclose(f_w, ref, atol=1e-9 * np.abs(ref).max())
    # A closed surface: the resultant is the (approximate) buoyancy, upwards.
    assert f_w.sum(axis=0)[2] > 0


def test_hinge_forces_are_minus_gradient_of_bending_energy(barge):
    system = build_system(barge)
    bs = system.bags[0]
    X0 = bs.mesh.vertices
    hinges = interior_hinges(bs.mesh.faces)
    theta0, l0, A0 = hinge_rest_parameters(X0, hinges)
    par = np.column_stack([np.full(len(hinges), 0.3), theta0, l0, A0])
    X = X0 + 3e-3 * np.random.default_rng(2).standard_normal(X0.shape)
    f = HingeForces(hinges, par, len(X0))(X)
    energy = hinge_bending_kernel().map(len(hinges))

    def W(Y):
        return float(np.sum(np.asarray(energy(Y[hinges].reshape(-1, 12).T, par.T))))

    rng = np.random.default_rng(3)
    for _ in range(3):
        d = rng.standard_normal(X.shape)
        eps = 1e-6
        fd = -(W(X + eps * d) - W(X - eps * d)) / (2 * eps)
        assert np.sum(f * d) == pytest.approx(fd, rel=1e-6)


def test_hull_implicit_and_gradient(bundled):
    hull = bundled.body.hull
    imp = HullImplicit(hull)
    pts = np.random.default_rng(4).uniform([0.2, -0.7, -0.2], [2.4, 0.7, 0.4], (40, 3))
    phi, grad = imp(pts)
    np.testing.assert_allclose(phi, hull_phi_numpy(hull, pts), atol=1e-13)
    eps = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = eps
        fd = (hull_phi_numpy(hull, pts + e) - hull_phi_numpy(hull, pts - e)) / (2 * eps)
        np.testing.assert_allclose(grad[:, k], fd, atol=1e-6)


# ---------------------------------------------------------------- rigid bags


def box_problem(mesh_size):
    """A wall-sided box barge 4 x 1.2 x 0.8 m, draft about 0.3 m, CG 0.05 m above water."""
    return Problem(
        name="box", environment=Environment(1025.0, 9.80665, 101325.0),
        body=Body(mass=1025.0 * 4.0 * 1.2 * 0.3, center_of_gravity=(0.0, 0.0, -0.05),
                  hull=Hull(kind="box", center=(0.0, 0.0, 0.0), size=(4.0, 1.2, 0.8),
                            mesh_size=mesh_size)))


def test_rigid_box_relax_equals_drainage():
    """A box has flat faces, so the uniform pressure is exact on every wet triangle and
    errs only on those the waterline cuts: on a 2 cm mesh relax equals drainage within
    0.1 % of max |M| (drainage is exact on the box: tests/test_methods_drainage.py)."""
    prob = box_problem(0.02)
    heels = [5.0, 15.0, 25.0, 35.0]
    Md = moments(drainage.solve_curve(prob, heels, {}))
    r = relax.solve_curve(prob, heels, {})
    assert all(s.record["converged"] for s in r.states)
    assert np.max(np.abs(moments(r) - Md)) < 1e-3 * np.max(np.abs(Md))


def test_rigid_rest_state_is_the_uniform_pressure_equilibrium(bundled_rigid):
    """At rest: the uniform centroid pressure on every pressure element (the mesh
    triangles split RIGID_PRESSURE_SUBDIVISION times at their edge midpoints),
    recomputed here in plain numpy from the world meshes, carries the weight with no
    trim moment, and its moment about x with gravity's is the reported M = W (Y_G - Y_P)
    (Y_P its centre). The whole system's external moment equals the holding torque."""
    prob = bundled_rigid
    out = relax.solve_curve(prob, [30.0], {})
    st = out.states[0]
    r = st.record
    assert r["converged"] and r["stop"]["reason"] == "at rest"
    tri = np.concatenate([m.triangles for m in st.meshes.values()])
    tri = midpoint_subdivision(tri, RIGID_PRESSURE_SUBDIVISION)
    env = prob.environment
    nA = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    cen = tri.mean(axis=1)
    p = env.water_density * env.gravity * np.maximum(-cen[:, 2], 0)
    F = -(p[:, None] * nA).sum(axis=0)
    W = prob.weight
    tol = out.settings["force_tol_N"]
    assert F[2] == pytest.approx(W, abs=2 * tol)
    cg = np.array(r["cg_world_m"])
    c = np.array([0.0, 0.0, r["cg_height_m"]])
    Mw = np.cross(cen - c, -p[:, None] * nA).sum(axis=0) + np.cross(cg - c, [0, 0, -W])
    heel = np.radians(30.0)
    axis = rotation(heel, 0.0) @ [0.0, 1.0, 0.0]
    assert abs(axis @ Mw) < 2 * out.settings["moment_tol_Nm"]
    assert r["righting_moment_Nm"] == pytest.approx(-Mw[0], abs=2 * out.settings["moment_tol_Nm"])
    assert r["whole_system_moment_Nm"] == pytest.approx(r["righting_moment_Nm"], rel=1e-9)


def test_bundled_rigid_relax_vs_drainage_default_mesh(bundled_rigid):
    """The issue's claim for rigid bags: relax = the exact hydrostatics (drainage, equal
    to rigid nlp to 1e-6: test_methods_nlp.py) within 0.1 % of max |M| at 10, 30 and 50 deg on
    the bundled default mesh (measured 0.03 / 0.06 / 0.06 %, with relax's pressure
    elements split once on the rigid surfaces; 0.16 / 0.22 / 0.19 % unsplit).
    M > 0 for a small positive heel, and M(0) != 0 from the 2.1 mm CG offset."""
    curve = drainage.solve_curve(bundled_rigid, [float(h) for h in range(0, 91, 5)], {})
    D = {s.record["heel_deg"]: s.record["righting_moment_Nm"] for s in curve.states}
    max_M = max(abs(v) for v in D.values())
    heels = [0.0, 10.0, 30.0, 50.0]
    r = relax.solve_curve(bundled_rigid, heels, {})
    Mr, Md = moments(r), np.array([D[h] for h in heels])
    assert all(s.record["converged"] for s in r.states)
    assert np.max(np.abs(Mr - Md)[1:]) < 1e-3 * max_M
    assert Mr[1] > 0
    assert Mr[0] == pytest.approx(Md[0], abs=0.05)  # W * 2.1 mm = 2.1 N m
    assert r.gm0_waterplane_m is not None


# ---------------------------------------------------------------- damping


DAMPING_HEEL = 50.0


@pytest.fixture(scope="module")
def damping_runs(bundled_rigid):
    """The paper's damping study on the rigid bundled model at 50 deg, at its damping
    ratios zeta = c / c_cr: 0, 6000/22574, 1 and 100000/22574 (benchmarks/damping_study.py).
    50 deg, not 30: on the tip-fence model the 30 deg rest pose is within 0.25 mm and
    0.3 deg of the upright start, so there is hardly a transient to damp (the under-damped
    run stops after 1 s with its M never 0.1 % off its rest value); at 50 deg the rest
    lies 9.4 mm lower."""
    # the paper's study imposes the heel at once on the upright: no continuation
    jump = {"continuation_step_deg": 90.0}
    crit = relax.solve_curve(bundled_rigid, [DAMPING_HEEL], {"damping": "critical", **jump})
    c_cr = crit.settings["critical_damping_Pa_s_per_m"]
    runs = {"critical": crit}
    for key, zeta in (("c0", 0.0), ("under", 6000 / 22574), ("over", 100000 / 22574)):
        settings = {"damping": zeta * c_cr, **jump}
        if key == "c0":
            settings["max_time_s"] = 20.0
        runs[key] = relax.solve_curve(bundled_rigid, [DAMPING_HEEL], settings)
    return runs


def _settle(curve):
    """(time after which M stays within 0.1 % of its rest value, crossings of the rest h)."""
    st = curve.states[0]
    h = np.array([row["cg_height_m"] for row in st.history])
    M = np.array([row["moment_Nm"] for row in st.history])
    t = np.array([row["time_s"] for row in st.history])
    M_rest = st.record["righting_moment_Nm"]
    bad = np.flatnonzero(np.abs(M - M_rest) > 1e-3 * abs(M_rest))
    d = h - st.record["cg_height_m"]
    sign = np.sign(d[np.abs(d) > 1e-6])  # round-off at rest is not a crossing
    return t[bad[-1] + 1], int(np.count_nonzero(np.diff(sign) != 0))


def test_damped_runs_share_one_rest_state(damping_runs):
    recs = [damping_runs[k].states[0].record for k in ("under", "critical", "over")]
    assert all(r["converged"] for r in recs)
    for r in recs[1:]:
        assert r["cg_height_m"] == pytest.approx(recs[0]["cg_height_m"], abs=1e-4)
        # relax stops at a trim moment of 0.39 N m (moment_tol_Nm), which leaves about
        # 0.03 deg of trim on this model (measured: 0.024 deg between the runs at 50 deg)
        assert r["trim_deg"] == pytest.approx(recs[0]["trim_deg"], abs=0.05)
        assert r["righting_moment_Nm"] == pytest.approx(recs[0]["righting_moment_Nm"], rel=2e-4)


def test_critical_settles_fastest_under_rings_over_creeps(damping_runs):
    t_under, x_under = _settle(damping_runs["under"])
    t_crit, x_crit = _settle(damping_runs["critical"])
    t_over, x_over = _settle(damping_runs["over"])
    assert x_under >= 3  # rings: crosses its rest height several times
    assert x_over <= 1  # creeps: (almost) never overshoots
    assert t_crit < t_under < t_over
    assert t_over > 3 * t_crit


def test_undamped_never_settles_and_reports_no_numbers(damping_runs):
    st = damping_runs["c0"].states[0]
    r = st.record
    assert r["converged"] is False
    assert r["righting_moment_Nm"] is None and r["gz_m"] is None and r["trim_deg"] is None
    assert r["stop"]["reason"] == "time limit: still moving" and r["iterations"] > 0
    assert r["stop"]["floor"] is None
    # its history is kept: the heave keeps its amplitude (no damping, symplectic steps)
    h = np.array([row["cg_height_m"] for row in st.history])
    t = np.array([row["time_s"] for row in st.history])
    first, last = h[t < 4.0], h[t > 16.0]
    # the start is the upright equilibrium; the 50 deg rest lies ~9 mm lower, so the
    # free heave swings by more than 1 cm peak to peak and must keep that amplitude
    assert np.ptp(last) > 0.8 * np.ptp(first) > 0.005


def test_history_rows_and_columns(damping_runs, bundled_rigid):
    st = damping_runs["critical"].states[0]
    hist = st.history
    assert 10 < len(hist) <= 3001
    names = [b.name for b in bundled_rigid.bags]
    first = ["time_s", "cg_height_m", "trim_deg", "moment_Nm", "kinetic_energy_J"]
    for row in hist:
        assert all(k in row for k in first)
        assert all(f"{n}_contact_force_N" in row for n in names)
    t = [row["time_s"] for row in hist]
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert hist[-1]["kinetic_energy_J"] <= damping_runs["critical"].settings["ke_tol_J"]
    assert hist[-1]["moment_Nm"] == pytest.approx(st.record["righting_moment_Nm"], rel=1e-9)


def test_settings_stamp_damping_and_step(damping_runs):
    s = damping_runs["critical"].settings
    assert s["damping_Pa_s_per_m"] == s["critical_damping_Pa_s_per_m"] > 0
    assert s["damping_ratio"] == 1.0
    # c_cr = 2 sqrt(rho g A_wp m) / A_total, m the total mass (docs/relax.md)
    prob = bundled_problem()
    k = prob.environment.water_density * prob.environment.gravity
    expect = 2 * np.sqrt(k * s["critical_waterplane_area_m2"] * prob.total_mass)
    assert s["critical_damping_Pa_s_per_m"] * s["damped_area_m2"] == pytest.approx(expect)
    assert 0 < s["time_step_s"] <= s["stable_step_unscaled_s"]


# ---------------------------------------------------------------- stopping, continuation


def _window(n=200, ke_tol=1e-3, f_tol=0.1, m_tol=0.4):
    from eqsolve.methods.relax.dynamics import StallWindow, StepSettings

    s = StepSettings(0.0, 1e-4, np.zeros(0), 10**6, 1e3, ke_tol, f_tol, m_tol)
    return StallWindow(n, s), s


def _first_stall(ke, fres, mres, M, n=200):
    """Feed the checks one by one to a window of n, as relax_state does: the first
    verdict "at rest within the floor" (its floor record), or None."""
    window, _ = _window(n)
    for row in zip(ke, fres, mres, M):
        window.add(*row)
        floor = window.stalled()
        if floor is not None:
            return floor
    return None


def test_stall_window_on_synthetic_histories():
    """The stall detector on a history built to be at rest at a floor above the force
    tolerance (stationary chatter), and on four that are not at rest: a residual
    creeping down smoothly, one that jumps up, M creeping, a kinetic-energy spike.
    Only the first is "at rest within the floor", and its floor is the largest
    residual of the window that showed it."""
    from eqsolve.methods.relax.dynamics import STALL_FALL_TOL, STALL_MOMENT_RTOL

    n, m = 200, 600  # window and history, checks
    rng = np.random.default_rng(0)
    ke = np.full(m, 1e-5)
    chatter = 0.15 * (1 + 0.3 * rng.standard_normal(m).clip(-3, 3))  # flat, above 0.1 N
    mres = np.full(m, 0.05)
    M = 163.6 + 1e-3 * rng.standard_normal(m)
    floor = _first_stall(ke, chatter, mres, M, n)
    assert floor is not None and floor["window_checks"] == n
    assert 0.1 < floor["force_floor_N"] <= chatter.max()
    assert floor["force_floor_N"] >= 0.15 and floor["moment_spread_Nm"] <= np.ptp(M)
    # not full yet: no verdict
    assert _first_stall(ke[: n - 1], chatter, mres, M, n) is None
    # a smooth creep, 2 STALL_FALL_TOL per half window, never "at a floor"
    creep_f = 0.3 * np.exp(-np.arange(m) * 4 * STALL_FALL_TOL / n)
    assert _first_stall(ke, creep_f, mres, M, n) is None
    # a residual that grows by half again per half window: something is changing
    rising = 0.15 * 1.5 ** (np.arange(m) / (n / 2))
    assert _first_stall(ke, rising, mres, M, n) is None
    # M creeps by twice its steady tolerance per window
    creep_M = 163.6 * (1 + np.arange(m) * 2 * STALL_MOMENT_RTOL / n)
    assert _first_stall(ke, chatter, mres, creep_M, n) is None
    # the kinetic energy above its tolerance at one check in every window
    spike = ke.copy()
    spike[:: n // 2] = 2e-3
    assert _first_stall(spike, chatter, mres, M, n) is None
    # the moment residual may sit at a floor as well
    assert _first_stall(ke, chatter, 0.5 + 0.1 * chatter, M, n) is not None
    # the ring buffer keeps only the last n checks: a creeping start is forgotten
    late = np.concatenate([creep_f[:n], chatter[:m - n]])
    assert _first_stall(ke, late, mres, M, n) is not None


def test_rest_window_steadiness_of_the_moment():
    """The window of M that every stop records, and the test "at rest" makes of it
    with rest_moment_rule on (off by default, docs/relax.md "Stopping"): M steady over
    the last REST_PERIODS heave periods, spread <= REST_MOMENT_RTOL max(|M|, scale). A
    window not yet full, or M drifting by twice the tolerance over it (the residuals
    momentarily below their tolerances while the body still creeps), is not at rest;
    M constant, or noisy well within the tolerance, is. Recorded, not required, with
    the rule off; no window, no test."""
    from eqsolve.methods.relax.dynamics import REST_MOMENT_RTOL, RestWindow

    _, s = _window()
    s = dataclasses.replace(s, moment_scale_Nm=39.0, rest_moment_rule=True)
    n = 66
    assert RestWindow.checks(0.0, 1e-4) == 0
    assert RestWindow.checks(0.5, 1e-3) == 51  # ceil(0.5 s / (10 steps x 1 ms)) + 1

    def verdict(M, rule=True):
        w = RestWindow(n, dataclasses.replace(s, rest_moment_rule=rule))
        for m in M:
            w.add(m)
        return w.steady(), w.spread()

    rng = np.random.default_rng(1)
    M0 = 163.6
    assert verdict(np.full(n, M0)) == (True, 0.0)
    assert verdict(np.full(n - 1, M0))[0] is False  # not full yet
    noisy = M0 + 0.2 * REST_MOMENT_RTOL * M0 * rng.uniform(-1, 1, 3 * n)
    assert verdict(noisy)[0] is True
    drift = M0 * (1 + np.linspace(0, 2 * REST_MOMENT_RTOL, n))
    steady, spread = verdict(drift)
    assert steady is False and spread == pytest.approx(2 * REST_MOMENT_RTOL * M0)
    assert verdict(drift, rule=False) == (True, spread)
    # the last n checks count: a drift that has stopped is forgotten
    assert verdict(np.concatenate([drift, np.full(n, drift[-1])]))[0] is True
    # small moments: the tolerance is absolute, REST_MOMENT_RTOL x scale
    small = 1.8 + np.linspace(0, 0.5 * REST_MOMENT_RTOL * 39.0, n)
    assert verdict(small)[0] is True
    assert verdict(1.8 + np.linspace(0, 2 * REST_MOMENT_RTOL * 39.0, n))[0] is False
    empty = RestWindow(0, s)
    empty.add(M0)
    assert empty.steady() is True and empty.spread() is None


def test_relax_holds_trim_at_90_deg(bundled_rigid):
    """At heel 90 deg the trim is a yaw with no stiffness (docs/theory.md, "Heel 90
    deg"): relax holds it at 0 like drainage and nlp, so all report the moment about
    the body's own x axis, and relax equals drainage within 0.1 % of max |M| there (it
    rested at 3.8 deg of free trim, 0.69 % off, when the trim was free). Its moment
    residual is a constraint torque there, not a residual: 0 in the record."""
    heels = [20.0, 90.0]
    r = relax.solve_curve(bundled_rigid, heels, {})
    d = drainage.solve_curve(bundled_rigid, heels, {})
    r90, d90 = r.states[1].record, d.states[1].record
    assert r90["converged"] and r90["trim_deg"] == 0.0 == d90["trim_deg"]
    assert r90["stop"]["moment_residual_Nm"] == 0.0
    assert all(row["moment_residual_Nm"] == 0.0 for row in r.states[1].history)
    M_max = abs(d.states[0].record["righting_moment_Nm"])  # 20 deg: the curve's largest
    assert r90["righting_moment_Nm"] == pytest.approx(d90["righting_moment_Nm"],
                                                      abs=1e-3 * M_max)


def test_continuation_heels_are_even_and_at_most_one_step_apart():
    from eqsolve.methods.relax.solver import continuation_heels

    deg = lambda a, b, step: list(np.round(np.degrees(  # noqa: E731
        continuation_heels(np.radians(a), np.radians(b), step)), 9))
    assert deg(0, 30, 10) == [10.0, 20.0]
    assert deg(10, 30, 10) == [20.0]
    assert deg(0, 10, 10) == [] and deg(30, 30, 10) == []
    assert deg(0, 25, 10) == pytest.approx([25 / 3, 50 / 3])
    assert deg(0, -30, 10) == [-10.0, -20.0]


def test_continuation_reports_only_the_heels_asked(bundled_rigid):
    """relax walks 0 -> 10 -> 20 -> 30 deg for --heel 30 (continuation_step_deg 10)
    and reports the 30 deg state only; rigid bags have one rest state, so the walk
    and the jump (continuation_step_deg 90) agree to the stopping tolerance."""
    walk = relax.solve_curve(bundled_rigid, [30.0], {})
    jump = relax.solve_curve(bundled_rigid, [30.0], {"continuation_step_deg": 90.0})
    assert [s.record["heel_deg"] for s in walk.states] == [30.0]
    rw, rj = walk.states[0].record, jump.states[0].record
    assert rw["converged"] and rj["converged"]
    assert [c["heel_deg"] for c in rw["stop"]["continuation"]] == pytest.approx([10.0, 20.0])
    assert rj["stop"]["continuation"] == []
    assert rw["iterations"] == rw["stop"]["steps"] + sum(
        c["steps"] for c in rw["stop"]["continuation"])
    tol = walk.settings["moment_tol_Nm"]
    assert rw["righting_moment_Nm"] == pytest.approx(rj["righting_moment_Nm"], abs=tol)
    # the history is the reported state's own run, from t = 0
    assert walk.states[0].history[0]["time_s"] == 0.0


def test_caps_follow_from_the_heave_period(damping_runs, bundled_rigid):
    """The simulated-time cap is max_heave_periods heave periods of the dynamic
    system, T = 2 pi sqrt(M_dyn / (rho g A_wp)); the step cap is that time over dt;
    the stall window is stall_periods periods."""
    s = damping_runs["critical"].settings
    env = bundled_rigid.environment
    k = env.water_density * env.gravity * s["critical_waterplane_area_m2"]
    T = 2 * np.pi * np.sqrt(s["dynamic_mass_kg"] / k)
    assert s["heave_period_s"] == pytest.approx(T, rel=1e-12)
    assert s["max_time_s"] == pytest.approx(s["max_heave_periods"] * T, rel=1e-12)
    assert s["max_steps"] == int(np.ceil(s["max_time_s"] / s["time_step_s"])) + 1
    assert s["stall_window_s"] == pytest.approx(s["stall_periods"] * T, rel=1e-12)
    # the undamped run's cap was set by hand and is stamped as given
    assert damping_runs["c0"].settings["max_time_s"] == 20.0


# ---------------------------------------------------------------- flexible bags


def test_mass_scaling_leaves_the_rest_state(barge, monkeypatch):
    """Two different mass scalings (the default, and lighter nodes for half the time
    step): the same rest state, since gravity keeps the physical masses and inertia is
    absent at rest. Both runs also ask M to be steady at the stop (the rest-moment rule:
    its spread over half a heave period within REST_MOMENT_RTOL of |M|): without it a
    run stops where the residuals first dip below their tolerances while M still drifts
    (2.4 and 8.3 N m over the last half period, recorded as rest_moment_spread_Nm), and
    which of the two stops nearer was the rounding's choice: another BLAS kernel gave
    750.50 against 753.17 N m."""
    monkeypatch.setattr(relax_solver, "REST_MOMENT_RULE", True)
    loose = {"ke_tol_J": 0.05, "force_tol_N": 2.0}  # 7x and 3.5x the defaults: quicker
    a = relax.solve_curve(barge, [20.0], loose)
    dt = a.settings["time_step_s"]
    b = relax.solve_curve(barge, [20.0], {**loose, "time_step_s": 0.5 * dt})
    assert b.settings["time_step_s"] == pytest.approx(0.5 * dt, rel=0.05)
    assert b.settings["dynamic_mass_kg"] < a.settings["dynamic_mass_kg"]
    ra, rb = a.states[0].record, b.states[0].record
    assert ra["converged"] and rb["converged"]
    for r in (ra, rb):
        assert r["stop"]["rest_moment_spread_Nm"] <= REST_MOMENT_RTOL * abs(r["righting_moment_Nm"])
    assert rb["righting_moment_Nm"] == pytest.approx(ra["righting_moment_Nm"], rel=3e-3)
    assert rb["cg_height_m"] == pytest.approx(ra["cg_height_m"], abs=2e-4)


def test_live_flexible_relax_vs_nlp_barge(barge):
    """Flexible bags, relax against nlp on the strapped barge (hull refined to 5 cm, the
    uniform-pressure error of its 25 cm default mesh is 6 % at 10 deg): within 1 %."""
    from eqsolve.methods.nlp import api as nlp

    prob = remeshed(barge, hull=0.05)
    heels = [20.0]
    r = relax.solve_curve(prob, heels, {})
    n = nlp.solve_curve(prob, heels, {})
    for a, b in zip(r.states, n.states):
        ra, rb = a.record, b.record
        assert ra["converged"] and rb["converged"]
        assert ra["righting_moment_Nm"] == pytest.approx(rb["righting_moment_Nm"], rel=1e-2)
        port_a, port_b = ra["bags"][0], rb["bags"][0]
        assert port_a["contact_force_N"] == pytest.approx(port_b["contact_force_N"], rel=0.05)
        assert port_a["pressure_gauge_Pa"] == pytest.approx(port_b["pressure_gauge_Pa"],
                                                            rel=1e-3)
        # isothermal gas with a fixed amount, as the contract states
        p_atm = prob.environment.atmospheric_pressure
        for bag in ra["bags"]:
            assert (bag["pressure_gauge_Pa"] + p_atm) * bag["volume_m3"] == pytest.approx(
                (bag["design_pressure_Pa"] + p_atm) * bag["design_volume_m3"], rel=1e-12)


# ---------------------------------------------------------------- command line, results


def test_cli_relax_writes_history(tmp_path):
    from eqsolve.cli import run as cli

    out = tmp_path / "run"
    code = cli.main(["--method", "relax", "--rigid", "--heel", "30", "--quiet", "--out",
                     str(out)])
    assert code == 0
    doc = json.loads((out / "curve.json").read_text())
    assert doc["method"] == "relax"
    assert doc["settings"]["damping"] == "critical"
    with open(out / "history_heel_+030.0.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:5] == ["time_s", "cg_height_m", "trim_deg", "moment_Nm", "kinetic_energy_J"]
    assert "front_port_contact_force_N" in rows[0]
    assert len(rows) > 10


def _stored(kind):
    path = RESULTS / kind / "curve.json"
    if not path.exists():
        pytest.skip(f"{path} missing: run scripts/regenerate_relax_results.py")
    return json.loads(path.read_text())


def test_stored_rigid_curve_is_reproduced(bundled_rigid):
    """results/relax/rigid (written by the CLI) is what relax computes now."""
    doc = _stored("rigid")
    assert doc["method"] == "relax" and doc["settings"]["bag_model"] == "rigid"
    states = [s for s in doc["states"] if s["heel_deg"] in (10.0, 40.0)]
    r = relax.solve_curve(bundled_rigid, [s["heel_deg"] for s in states], {})
    M_max = max(abs(s["righting_moment_Nm"]) for s in doc["states"])
    for old, new in zip(states, r.states):
        assert new.record["righting_moment_Nm"] == pytest.approx(old["righting_moment_Nm"],
                                                                 abs=1e-4 * M_max)


def test_stored_curves_are_complete():
    """Every heel of 0:10:90 is there and converged, each at rest (within the floor
    where the residual stalls above its tolerance), with the defaults of the command
    line: mass scaling on the flexible curve, the caps from the heave period."""
    for kind in ("rigid", "flexible"):
        doc = _stored(kind)
        heels = [s["heel_deg"] for s in doc["states"]]
        assert heels == [float(h) for h in range(0, 91, 10)]
        assert doc["settings"]["mass_scaling"] is (kind == "flexible")
        assert doc["settings"]["max_steps"] is not None and doc["settings"]["heave_period_s"]
        for s in doc["states"]:
            assert s["converged"], (kind, s["heel_deg"], s.get("failure"))
            assert s["stop"]["reason"] in ("at rest", "at rest within the floor")
        assert (RESULTS / kind / "curve.csv").exists()


# ---------------------------------------------------------------- slow


@pytest.mark.slow
def test_uniform_pressure_error_shrinks_with_refinement(bundled):
    """Paper section 2.5: the uniform-pressure error vanishes with the element size.
    Rigid bags, hull and bags refined together: relax - drainage on the same mesh."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "relax_mesh_refinement", REPO / "benchmarks" / "relax_mesh_refinement.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    sizes = [0.1, 0.05, 0.025]
    errors = [mod.uniform_pressure_error(bundled, h)[0] for h in sizes]
    assert errors[0] > errors[1] > errors[2]
    assert mod.observed_rate(sizes, errors) > 1.0
    assert errors[-1] < 1e-3


def _cli(tmp_path, name, *args):
    """eqsolve on the bundled model with the defaults, in process: (exit code, curve.json)."""
    from eqsolve.cli import run as cli

    out = tmp_path / name
    code = cli.main([*args, "--quiet", "--out", str(out)])
    return code, json.loads((out / "curve.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("heels", ["30", "10,30,50", "0:10:90"])
def test_cli_relax_converges_and_equals_nlp(tmp_path, heels):
    """The user's commands: `eqsolve --method relax --heel H` with the defaults (mass
    scaling, critical damping, continuation in 10 deg steps, the stall window) converges
    at every heel, each state "at rest" or "at rest within the floor" with the floor
    reported, and equals `eqsolve --method nlp --heel H` within 1 % of max |M| at
    every heel (at 90 deg both hold the trim at 0, where it is a yaw)."""
    code_r, r = _cli(tmp_path, "relax", "--method", "relax", "--heel", heels)
    code_n, n = _cli(tmp_path, "nlp", "--method", "nlp", "--heel", heels)
    assert code_n == 0 and code_r == 0
    assert r["settings"]["mass_scaling"] is True
    for s in r["states"]:
        assert s["converged"], s.get("failure")
        assert s["stop"]["reason"] in ("at rest", "at rest within the floor")
        if s["stop"]["reason"] == "at rest within the floor":
            assert s["stop"]["floor"]["force_floor_N"] is not None
        assert s["stop"]["kinetic_energy_J"] <= r["settings"]["ke_tol_J"]
    Mr = np.array([s["righting_moment_Nm"] for s in r["states"]])
    Mn = np.array([s["righting_moment_Nm"] for s in n["states"]])
    heel = [s["heel_deg"] for s in r["states"]]
    assert heel == [s["heel_deg"] for s in n["states"]] == parse_heels(heels)
    assert np.all(np.abs(Mr - Mn) < 1e-2 * np.max(np.abs(Mn))), (heel, Mr, Mn)


def test_stall_detector_on_a_state_built_to_stall(bundled_rigid):
    """A state built to stall: the rigid bundled model at 30 deg with force and moment
    tolerances of 1e-13 N and N m, below the round-off of forces of the order of its
    weight (1 kN: ~1e-13 relative), so the residuals reach a floor above their
    tolerances with the body at rest. relax must report "at rest within the floor"
    with that floor (above the tolerances, the kinetic energy below its own at every
    check of the window, M steady), never "at rest" (a false convergence) nor a time
    limit, and its M must be the default tolerances' M. (A flexible one built by a
    contact penalty 1e4 times the default, on the strapped barge, does not come to
    rest at all: it still rang at 0.65 J and 345 N after 99 s simulated, 562,000 steps,
    at its first intermediate heel: "still moving".)"""
    heels = [30.0]
    base = relax.solve_curve(bundled_rigid, heels, {})
    tiny = {"force_tol_N": 1e-13, "moment_tol_Nm": 1e-13}
    stall = relax.solve_curve(bundled_rigid, heels, tiny)
    rb, rs = base.states[0].record, stall.states[0].record
    assert rb["converged"] and rb["stop"]["reason"] == "at rest"
    assert rs["converged"], rs.get("failure")
    assert rs["stop"]["reason"] == "at rest within the floor"
    floor = rs["stop"]["floor"]
    assert max(floor["force_floor_N"], floor["moment_floor_Nm"]) > 1e-13
    assert floor["kinetic_energy_max_J"] <= stall.settings["ke_tol_J"]
    assert floor["moment_spread_Nm"] <= 2e-4 * max(abs(rs["righting_moment_Nm"]),
                                                   stall.settings["stall_moment_scale_Nm"])
    # at rest on both: M within what the default tolerances leave
    assert rs["righting_moment_Nm"] == pytest.approx(rb["righting_moment_Nm"],
                                                     abs=base.settings["moment_tol_Nm"])


@pytest.mark.slow
def test_flexible_relax_vs_nlp_bundled(bundled):
    """The issue's claim: flexible relax = flexible nlp within 1 % of max |M| at 10, 30
    and 50 deg on the bundled model (default mesh)."""
    from eqsolve.methods.nlp import api as nlp

    heels = [10.0, 30.0, 50.0]
    r = relax.solve_curve(bundled, heels, {})
    n = nlp.solve_curve(bundled, heels, {})
    Mr, Mn = moments(r), moments(n)
    assert all(s.record["converged"] for s in r.states + n.states)
    assert np.max(np.abs(Mr - Mn)) < 1e-2 * np.max(np.abs(Mn))


@pytest.mark.slow
def test_flexible_relax_vs_nlp_bundled_coarse(bundled):
    from eqsolve.methods.nlp import api as nlp

    prob = remeshed(bundled, hull=0.1, bags=0.08)
    heels = [10.0, 30.0]
    Mr = moments(relax.solve_curve(prob, heels, {}))
    Mn = moments(nlp.solve_curve(prob, heels, {}))
    assert np.max(np.abs(Mr - Mn)) < 1e-2 * np.max(np.abs(Mn))


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["rigid", "flexible"])
def test_nlp_matches_stored_relax_curves(bundled, kind):
    """Regression: nlp against the relaxation curves in results/relax (0.1 % of max |M|
    with rigid bags, 1 % flexible)."""
    from eqsolve.methods.nlp import api as nlp

    # flexible: every heel (at most 0.50 %, at 10 deg); rigid: 0-70 deg (at most
    # 0.07 %), since at 80 deg, where the trim stiffness is nearly gone, the rigid
    # relax state rests within the floor 0.21 % off (docs/relax.md)
    doc = _stored(kind)
    prob = bundled.with_rigid_bags() if kind == "rigid" else bundled
    states = [s for s in doc["states"] if kind == "flexible" or s["heel_deg"] <= 70.0]
    heels = [s["heel_deg"] for s in states]
    Mn = moments(nlp.solve_curve(prob, heels, {}))
    Mr = np.array([s["righting_moment_Nm"] for s in states])
    tol = 1e-3 if kind == "rigid" else 1e-2  # the 0.1 % (rigid) and 1 % (flexible)
    assert np.max(np.abs(Mn - Mr)) < tol * np.max(np.abs(Mr))
