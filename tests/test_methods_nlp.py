"""The nlp method: rigid limit, M = dPi*/dphi, inflation, contact, the bundled model."""


import casadi as ca
import numpy as np
import pytest
import trimesh

from eqsolve.methods import drainage
from eqsolve.methods.nlp import api as nlp
from eqsolve.energy.gas import gas_kernel
from eqsolve.energy.hydrostatic import enclosed_volume_triangle_kernel
from eqsolve.energy.membrane import svk_triangle_kernel
from eqsolve.geometry.mesh import TriMesh
from eqsolve.model.problem import Body, Environment, Hull, Problem
from eqsolve.methods.nlp.assembly import AssembledNLP, ElementGroup
from eqsolve.model.loader import load_problem
from eqsolve.physics.system import System, build_system
from generic import RIGID_AGREEMENT

RHO, G_ACC = 1025.0, 9.80665


def rigid_problem(mesh, mass, cg):
    prob = Problem(name="rigid", environment=Environment(RHO, G_ACC, 101325.0),
                   body=Body(mass=mass, center_of_gravity=tuple(cg), hull=Hull(kind="mesh")))
    cg = np.asarray(cg, float)
    return prob, System(prob, mesh, (), mass, cg, cg)


def both_methods(prob, system, heels):
    d = drainage.solve_curve(prob, heels, {}, system=system)
    n = nlp.solve_curve(prob, heels, {}, system=system)
    return d, n


def assert_same_curve(d, n, rtol=RIGID_AGREEMENT["nlp"][0]):
    Md = np.array([s.record["righting_moment_Nm"] for s in d.states])
    Mn = np.array([s.record["righting_moment_Nm"] for s in n.states])
    assert all(s.record["converged"] for s in n.states)
    scale = np.abs(Md).max()
    np.testing.assert_allclose(Mn, Md, rtol=0, atol=rtol * scale)
    for a, b in zip(d.states, n.states):
        assert b.record["trim_deg"] == pytest.approx(a.record["trim_deg"], abs=1e-6)
        assert b.record["cg_height_m"] == pytest.approx(a.record["cg_height_m"], abs=1e-8)


def test_rigid_nlp_equals_drainage_box():
    b = trimesh.creation.box(extents=[10.0, 4.0, 3.0])
    prob, system = rigid_problem(TriMesh(b.vertices, b.faces), RHO * 10 * 4 * 1.2, (0, 0, -0.1))
    assert_same_curve(*both_methods(prob, system, [0.0, 10.0, 25.0, 40.0, 60.0, 80.0]))


def test_rigid_nlp_equals_drainage_cylinder():
    c = trimesh.creation.cylinder(radius=1.0, height=6.0, sections=48)
    c.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    prob, system = rigid_problem(TriMesh(c.vertices, c.faces), RHO * 6 * 0.4 * np.pi,
                                 (0.0, 0.0, -0.3))
    assert_same_curve(*both_methods(prob, system, [0.0, 20.0, 45.0, 70.0]))


def asymmetric_hull_problem():
    """A wedge-ended barge with an offset CG: it trims at every heel."""
    pts = np.array([[0, -1, -0.5], [0, 1, -0.5], [0, -1, 0.6], [0, 1, 0.6],
                    [5, -1.2, -0.6], [5, 1.2, -0.6], [5, -1.2, 0.7], [5, 1.2, 0.7],
                    [7, -0.4, 0.2], [7, 0.4, 0.2], [7, -0.6, 0.8], [7, 0.6, 0.8]], float)
    tm = trimesh.convex.convex_hull(pts)
    return rigid_problem(TriMesh(tm.vertices, tm.faces), 0.35 * tm.volume * RHO,
                         (3.0, 0.05, 0.1))


def test_rigid_nlp_equals_drainage_asymmetric_free_trim():
    prob, system = asymmetric_hull_problem()
    d, n = both_methods(prob, system, [0.0, 15.0, 30.0, 50.0])
    assert_same_curve(d, n)
    at_30 = next(s for s in d.states if s.record["heel_deg"] == 30.0)
    assert abs(at_30.record["trim_deg"]) > 0.1


def test_at_90_deg_trim_is_a_yaw_and_both_methods_hold_it_at_zero():
    """At heel 90 deg Rx(heel) Ry(trim) turns the body about the vertical by trim
    (Rx(90) Ry(t) = Rz(t) Rx(90)), so the potential does not depend on trim: both
    methods hold it at 0 (pose.trim_is_yaw) and agree there; beside 90 deg trim is free."""
    prob, system = asymmetric_hull_problem()
    rf = drainage.RigidFloat(system)
    W = rf.weight

    def potential(heel, trim):
        h, sub = rf.heave(heel, trim, 0.0)
        return W * rf.cg_world(heel, trim, h)[2] + rf.rho_g * sub.potential_per_rho_g

    side = [potential(np.pi / 2, np.radians(t)) for t in (0.0, 10.0, 35.0)]
    np.testing.assert_allclose(side, side[0], rtol=1e-12)
    assert abs(potential(np.radians(80.0), np.radians(10.0)) - potential(np.radians(80.0), 0.0)) \
        > 1e-6 * abs(side[0])
    d, n = both_methods(prob, system, [-90.0, 0.0, 80.0, 90.0])
    assert_same_curve(d, n)
    for curve in (d, n):
        assert [s.record["trim_deg"] for s in curve.states][::3] == [0.0, 0.0]
        assert abs(curve.states[3].record["residuals"]["trim_moment_Nm"]) < 1e-9 * W


def test_rigid_nlp_equals_drainage_bundled_model():
    prob = load_problem(_bundled()).with_rigid_bags()
    system = build_system(prob)
    assert_same_curve(*both_methods(prob, system, [0.0, 10.0, 30.0, 50.0, 70.0, 85.0, 90.0]))


def _bundled():
    from pathlib import Path

    return Path(__file__).resolve().parents[1] / "problems" / "ac313_1to5.toml"


def test_inflated_sphere_linear_membrane_growth():
    """A sealed spherical membrane inflated from its stress-free design shape grows by
    dR = p R^2 (1 - nu) / (2 E t) (thin-shell membrane theory; e.g. Timoshenko &
    Woinowsky-Krieger, Theory of Plates and Shells, ch. 14), p the final gauge
    pressure; and the isothermal law (p + p_atm) V = (p0 + p_atm) V0 holds."""
    R, E, nu, t, p0, patm = 0.5, 2.0e8, 0.3, 0.001, 20000.0, 101325.0
    s = trimesh.creation.icosphere(subdivisions=3, radius=R)
    X0, faces = np.asarray(s.vertices), np.asarray(s.faces)
    n = len(X0)
    scale = 1e-3  # m per unknown
    V0 = float(np.einsum("ij,ij->i", X0[faces[:, 0]],
                         np.cross(X0[faces[:, 1]], X0[faces[:, 2]])).sum() / 6)
    svk, vol, gas = svk_triangle_kernel(), enclosed_volume_triangle_kernel(), gas_kernel()
    x, p = ca.SX.sym("x", 9), ca.SX.sym("p", 21)
    memb = ca.Function("m", [x, p], [svk(p[0:9] + scale * x, p[9:21])])
    pv = ca.SX.sym("p", 10)
    volk = ca.Function("v", [x, pv], [-vol(pv[0:9] + scale * x, ca.SX(0, 1)) * pv[9]])
    xg, pg = ca.SX.sym("x", 1), ca.SX.sym("p", 4)
    gask = ca.Function("g", [xg, pg], [gas(V0 * xg, pg)])
    node = 3 * np.arange(n)[:, None] + np.arange(3)
    utri = node[faces].reshape(-1, 9)
    Xt = X0[faces].reshape(-1, 9)
    nf = len(faces)
    groups = [
        ElementGroup("memb", memb, utri, np.hstack([Xt, Xt, np.tile([E, nu, t], (nf, 1))])),
        ElementGroup("vol", volk, utri, np.hstack([Xt, np.full((nf, 1), 1 / V0)]),
                     rows=np.zeros(nf, int)),
        ElementGroup("gas", gask, np.array([[3 * n]]), np.array([[p0, V0, patm, 1.4]])),
    ]
    import scipy.sparse as sps

    # Row 0: v - Vol/V0 = 0; rows 1-6 pin the rigid motion (node 0 fully, two more
    # coordinates of node 1 and one of node 2).
    pins = [0, 1, 2, 3 * 1 + 1, 3 * 1 + 2, 3 * 2 + 2]
    rows = [0] + list(range(1, 7))
    cols = [3 * n] + pins
    G = sps.csr_matrix((np.ones(7), (rows, cols)), shape=(7, 3 * n + 1))
    asm = AssembledNLP(3 * n + 1, groups, 7, G)
    S = asm.solver({"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-12})
    x0 = np.zeros(3 * n + 1)
    x0[-1] = 1.0
    r = S(x0=x0, lbg=0, ubg=0)
    assert S.stats()["success"]
    V = V0 * float(r["x"][-1])
    pg_final = (p0 + patm) * V0 / V - patm
    R0_eq = (3 * V0 / (4 * np.pi)) ** (1 / 3)
    dR = (3 * V / (4 * np.pi)) ** (1 / 3) - R0_eq
    dR_theory = pg_final * R0_eq**2 * (1 - nu) / (2 * E * t)
    assert dR == pytest.approx(dR_theory, rel=0.02)
    # The gas multiplier of the volume row is the gauge pressure (docs/theory.md).
    assert float(r["lam_g"][0]) / V0 == pytest.approx(pg_final, rel=1e-6)


def test_righting_moment_is_derivative_of_potential_rigid():
    """M = dPi*/dphi (docs/reference.md, frames and signs): central difference of potential_J."""
    prob = load_problem(_bundled()).with_rigid_bags()
    system = build_system(prob)
    h = 0.5
    heels = [30.0 - h, 30.0, 30.0 + h]
    n = nlp.solve_curve(prob, heels, {}, system=system)
    P = [s.record["potential_J"] for s in n.states]
    dP = (P[2] - P[0]) / np.radians(2 * h)
    assert n.states[1].record["righting_moment_Nm"] == pytest.approx(dP, rel=1e-4)


class _StepLimitedSolver:
    """A stand-in for NLPSolver whose warm solve converges only over a step of at most
    `reach` rad, and whose cold solve always converges: the path-following logic alone."""

    def __init__(self, reach):
        self.reach = reach
        self.calls = []
        self.model = type("M", (), {"initial_guess": staticmethod(lambda pose: np.zeros(3))})

    def solve(self, heel, start, x0=None):
        ok = start is None or abs(heel - start.heel) <= self.reach + 1e-12
        self.calls.append((None if start is None else start.heel, heel, ok))
        return nlp.Solution(heel, np.zeros(3), np.zeros(1), np.zeros(3), 0.0, 5,
                            "Solve_Succeeded" if ok else "Maximum_Iterations_Exceeded", ok)


def _start(heel):
    return nlp.Solution(heel, np.zeros(3), np.zeros(1), np.zeros(3), 0.0, 0, "", True)


def test_path_following_halves_failed_steps_and_reaches_the_target():
    """A 5-unit step that only converges in pieces of <= 2.6: fails, halves to 2.5
    (ok), then the rest, 2.5 (ok): ends exactly on the target, never asking the same
    step twice, without a cold solve."""
    s = _StepLimitedSolver(reach=2.6)
    sol, _ = nlp.solve_with_retries(s, 5.0, _start(0.0), (0.0, 0.0, 0.0))
    assert sol.success and sol.heel == 5.0
    assert all(start is not None for start, _, _ in s.calls)
    tried = [(a, b) for a, b, _ in s.calls]
    assert len(tried) == len(set(tried))
    assert all(abs(b - a) <= 2.6 for a, b, ok in s.calls if ok)
    assert [b for _, b, _ in s.calls] == [5.0, 2.5, 5.0]


def test_path_following_goes_cold_when_even_the_smallest_step_fails():
    """Where a branch ends (a bag changing its seat) no step converges: after the
    smallest step (MIN_STEP_FRACTION of the whole) fails, one cold solve at the target."""
    s = _StepLimitedSolver(reach=0.0)
    sol, _ = nlp.solve_with_retries(s, 5.0, _start(0.0), (0.0, 0.0, 0.0))
    assert sol.success and sol.heel == 5.0
    assert s.calls[-1][0] is None  # the last call is the cold one
    smallest = min(abs(b - a) for a, b, _ in s.calls[:-1])
    assert smallest == pytest.approx(5.0 * nlp.MIN_STEP_FRACTION)
