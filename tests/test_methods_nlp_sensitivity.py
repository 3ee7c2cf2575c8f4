"""Sensitivities of nlp states (eqsolve.sensitivity) against re-solved finite differences.

Every derivative dM/dp_j from the KKT system is compared with the central difference
(M(p + d e_j) - M(p - d e_j)) / 2d of states re-solved by IPOPT (warm-started from the
solution, IPOPT tol 1e-10) at several heels, flexible and rigid bags, and must agree
within 1 % relative wherever it is not negligible (NEGLIGIBLE below).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from eqsolve.methods.drainage import RigidFloat
from eqsolve.methods.nlp.solver import NLPSolver
from eqsolve.model.loader import load_problem
from eqsolve.methods.nlp.sensitivity import kkt_derivatives, parameter_jacobians, state_sensitivities
from eqsolve.physics.system import build_system
from generic import BUNDLED, box_toml, bundled_problem

RTOL = 0.01
# Finite differences need converged re-solves: IPOPT's "acceptable" exit (tol 1e-8,
# which the curve solver allows) leaves errors of the order of a 1 Pa step's effect.
TIGHT = {"ipopt.acceptable_iter": 0, "ipopt.max_iter": 1000}
# |dM/dp_j| * scale_j below this many N m (for the step over the parameter's own value:
# 100 % of a pressure, 1 kg, 1 m of CG height) is negligible: 1e-6 of the weight in m.
NEGLIGIBLE_GZ = 1e-6


def box_problem(tmp_dir, **kw):
    f = Path(tmp_dir) / "box.toml"
    f.write_text(box_toml(**kw))
    return load_problem(f)


def coarse_bundled(bag_mesh=0.06, hull_mesh=0.08, rigid=False):
    """The bundled model with coarser meshes (dataclasses.replace), for speed."""
    p = load_problem(BUNDLED, check=False)
    hull = dataclasses.replace(p.body.hull, mesh_size=hull_mesh)
    p = dataclasses.replace(p, body=dataclasses.replace(p.body, hull=hull),
                            bags=tuple(dataclasses.replace(b, mesh_size=bag_mesh)
                                       for b in p.bags))  # fmt: skip
    return p.with_rigid_bags() if rigid else p


class Curve:
    """An NLPSolver and its solutions at the heels asked, by continuation from 0 deg."""

    def __init__(self, problem, heels_deg):
        system = build_system(problem)
        rig = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
        self.solver = NLPSolver(system, (rig.h, rig.trim, 0.0), options=TIGHT)
        model = self.solver.model
        sol = self.solver.solve(0.0, None, x0=model.initial_guess((rig.h, rig.trim, 0.0)))
        assert sol.success, sol.status
        self.states = {}
        for h in heels_deg:
            sol = self.solver.solve(np.radians(h), sol)
            assert sol.success, (h, sol.status)
            self.states[h] = sol

    def moment(self, sol):
        return -sol.lam_g[0] * self.solver.model.W

    def central_difference(self, sol, j, step):
        """dM/dp_j by re-solving at p +- step e_j, warm from sol."""
        s = self.solver
        p0 = s.p.copy()
        M = []
        try:
            for sign in (1.0, -1.0):
                s.p = p0.copy()
                s.p[j] += sign * step
                r = s.solve(sol.heel, sol)
                assert r.success, r.status
                M.append(self.moment(r))
        finally:
            s.p = p0
        return (M[0] - M[1]) / (2.0 * step)


def fd_steps(problem):
    """Central-difference steps: 1 % of each pressure, 0.1 kg, 1 mm."""
    return [0.01 * b.pressure for b in problem.bags] + [0.1, 1e-3]


def parameter_scales(problem):
    return [b.pressure for b in problem.bags] + [1.0, 1.0]


def check_against_fd(curve, problem, heels):
    """Every parameter at every heel: returns the number of non-negligible comparisons."""
    W = curve.solver.model.W
    steps, scales = fd_steps(problem), parameter_scales(problem)
    compared = 0
    for h in heels:
        sol = curve.states[h]
        dM = -W * kkt_derivatives(curve.solver, sol).dlam_dp[0]
        for j in range(len(steps)):
            fd = curve.central_difference(sol, j, steps[j])
            if max(abs(fd), abs(dM[j])) * scales[j] < NEGLIGIBLE_GZ * W:
                continue
            compared += 1
            assert dM[j] == pytest.approx(fd, rel=RTOL), (h, j, dM[j], fd)
    return compared


@pytest.fixture(scope="module")
def box_flexible(tmp_path_factory):
    prob = box_problem(tmp_path_factory.mktemp("box"))
    return prob, Curve(prob, [5.0, 20.0, 45.0])


@pytest.fixture(scope="module")
def box_tension_field(tmp_path_factory):
    """The flexible box with the tension-field membrane (docs/tension-field.md): a smooth
    energy, so the KKT derivative exists and must equal the re-solved differences."""

    prob = box_problem(tmp_path_factory.mktemp("boxtf"))
    bags = tuple(dataclasses.replace(b, membrane="tension-field") for b in prob.bags)
    prob = dataclasses.replace(prob, bags=bags)
    return prob, Curve(prob, [5.0, 20.0, 45.0])


@pytest.fixture(scope="module")
def box_rigid(tmp_path_factory):
    prob = box_problem(tmp_path_factory.mktemp("boxr"), rigid=True)
    return prob, Curve(prob, [5.0, 20.0, 45.0])


def test_contract_fields(box_flexible):
    prob, curve = box_flexible
    s = state_sensitivities(curve.solver, curve.states[20.0])
    assert set(s) >= {"d_righting_moment_d_pressure_Nm_per_Pa", "d_gz_d_pressure_m_per_Pa",
                      "per_bag", "d_righting_moment_d_cg_height_Nm_per_m",
                      "d_righting_moment_d_body_mass_Nm_per_kg"}  # fmt: skip
    assert list(s["per_bag"]) == [b.name for b in prob.bags]
    total = s["d_righting_moment_d_pressure_Nm_per_Pa"]
    assert total == pytest.approx(sum(s["per_bag"].values()), rel=1e-12)
    assert s["d_gz_d_pressure_m_per_Pa"] == pytest.approx(total / curve.solver.model.W)
    assert s["kkt"]["residual"] < 1e-10
    # The immersed (port) bag's pressure matters, and at 20 deg more than the lifted one's.
    assert abs(s["per_bag"]["port"]) > 10 * abs(s["per_bag"]["stbd"]) > 0


def test_parameter_jacobians_against_finite_differences(box_flexible):
    """d(grad_x L)/dp and dg/dp from the parameter groups only equal central differences
    of the NLP's own full gradient and Jacobian: nothing else in f or g depends on p."""
    _, curve = box_flexible
    s, sol = curve.solver, curve.states[20.0]
    nlp = s.model.nlp
    Lxp, gp = parameter_jacobians(s)(sol.x, s.p, sol.lam_g)
    Lxp, gp = Lxp.toarray(), gp.toarray()

    def grad_L(p):
        _, gf = nlp.grad_f(sol.x, p)
        g, J = nlp.jac_g(sol.x, p)
        gL = np.asarray(gf).ravel() + np.asarray(J.T @ sol.lam_g).ravel()
        return gL, np.asarray(g).ravel()

    for j, step in enumerate(fd_steps(s.model.system.problem)):
        pp, pm = s.p.copy(), s.p.copy()
        pp[j] += step
        pm[j] -= step
        (a, ga), (b, gb) = grad_L(pp), grad_L(pm)
        fd = (a - b) / (2 * step)
        scale = np.abs(fd).max() + np.abs(Lxp[:, j]).max()
        assert scale > 0
        np.testing.assert_allclose(Lxp[:, j], fd, rtol=0, atol=1e-6 * scale)
        np.testing.assert_allclose(gp[:, j], (ga - gb) / (2 * step), rtol=0, atol=1e-12)


def test_flexible_box_matches_central_differences(box_flexible):
    prob, curve = box_flexible
    assert check_against_fd(curve, prob, [5.0, 20.0, 45.0]) >= 9


def test_tension_field_box_central_differences_converge_to_kkt(box_tension_field):
    """With the tension-field membrane M(p) bends sharply where wrinkled regions grow
    (at 45 deg the port bag's 1 % pressure step is already off by 2 %), so the central
    difference is checked by its convergence: its error against the KKT derivative
    falls as step^2 (a factor ~4 per halving; measured 2.2e-7, 8.7e-8, 2.3e-8, 3.9e-9,
    9.2e-10 N m/Pa from 1 % down to 0.05 %) and ends within 1e-3 of it. The mass and CG
    derivatives, which wrinkling hardly bends, match at the usual steps."""
    prob, curve = box_tension_field
    W = curve.solver.model.W
    sol = curve.states[45.0]
    dM = -W * kkt_derivatives(curve.solver, sol).dlam_dp[0]
    p0 = prob.bags[0].pressure
    errors = [abs(curve.central_difference(sol, 0, f * p0) - dM[0]) for f in (2e-3, 1e-3, 5e-4)]
    assert errors[0] / errors[1] > 2.5 and errors[1] / errors[2] > 2.5, errors
    assert errors[2] < 1e-3 * abs(dM[0])
    n = len(prob.bags)
    for h in (5.0, 20.0, 45.0):
        s = curve.states[h]
        d = -W * kkt_derivatives(curve.solver, s).dlam_dp[0]
        for j, step in ((n, 0.1), (n + 1, 1e-3)):  # body mass (kg), CG height (m)
            assert d[j] == pytest.approx(curve.central_difference(s, j, step), rel=RTOL)


def test_rigid_box_matches_central_differences_and_pressure_is_zero(box_rigid):
    prob, curve = box_rigid
    for h in (5.0, 20.0, 45.0):
        s = state_sensitivities(curve.solver, curve.states[h])
        assert all(v == 0.0 for v in s["per_bag"].values())
        assert s["d_righting_moment_d_pressure_Nm_per_Pa"] == 0.0
        assert s["d_righting_moment_d_body_mass_Nm_per_kg"] != 0.0
    assert check_against_fd(curve, prob, [5.0, 20.0, 45.0]) == 6  # mass and CG, 3 heels


@pytest.mark.parametrize("which", ["box_flexible", "box_tension_field", "box_rigid"])
def test_cg_height_derivative_is_minus_weight_sin_heel(which, request):
    """Raising the body's CG by dz (body frame) changes Pi* by m g cos(phi) cos(theta) dz
    (envelope theorem), so dM/dz = -m g (sin phi cos theta + cos phi sin theta dtheta/dphi):
    -m g sin(phi) up to the (small, here < 3 deg) trim terms."""
    prob, curve = request.getfixturevalue(which)
    mg = prob.body.mass * prob.environment.gravity
    for h, sol in curve.states.items():
        trim = sol.x[1]
        assert abs(trim) < np.radians(3.0)
        s = state_sensitivities(curve.solver, sol)
        assert s["d_righting_moment_d_cg_height_Nm_per_m"] == pytest.approx(
            -mg * np.sin(np.radians(h)), rel=2e-2)


def test_rigid_bundled_model_matches_central_differences():
    """The bundled model with rigid bags (full meshes: three unknowns)."""
    prob = bundled_problem().with_rigid_bags()
    curve = Curve(prob, [10.0, 30.0, 60.0])
    assert check_against_fd(curve, prob, [10.0, 30.0, 60.0]) == 6
    s = state_sensitivities(curve.solver, curve.states[30.0])
    assert s["d_righting_moment_d_pressure_Nm_per_Pa"] == 0.0


@pytest.mark.slow
def test_coarse_bundled_model_matches_central_differences():
    """The bundled model, flexible bags, bag mesh 0.06 m and hull 0.08 m (slow: ~2 min)."""
    prob = coarse_bundled()
    curve = Curve(prob, [10.0, 20.0, 30.0])
    assert check_against_fd(curve, prob, [10.0, 20.0, 30.0]) >= 12


def test_mumps_and_superlu_agree(box_flexible):
    _, curve = box_flexible
    sol = curve.states[45.0]
    a = kkt_derivatives(curve.solver, sol, linear_solver="mumps")
    b = kkt_derivatives(curve.solver, sol, linear_solver="splu")
    assert a.residual < 1e-10 and b.residual < 1e-10
    np.testing.assert_allclose(a.dlam_dp[0], b.dlam_dp[0], rtol=1e-8, atol=1e-14)


def test_drainage_states_against_drainage_finite_differences(tmp_path):
    """Sensitivities of drainage states (rigid nlp at the drainage pose) against central
    differences of drainage curves with the body's mass and CG height changed in the
    problem itself: an independent check of the parameter mapping of the NLP."""
    from eqsolve.methods import drainage
    from eqsolve.methods.nlp.sensitivity import rigid_state_sensitivities

    prob = box_problem(tmp_path)  # flexible in the file: drainage treats the bags as rigid
    heels = [10.0, 30.0]
    base = drainage.solve_curve(prob, heels, {})
    system = build_system(prob)

    def moments(body):
        p = dataclasses.replace(prob, body=body)
        return np.array([s.record["righting_moment_Nm"]
                         for s in drainage.solve_curve(p, heels, {}).states])

    b = prob.body
    cg = np.asarray(b.center_of_gravity)
    dm, dz = 0.1, 1e-3
    fd_m = (moments(dataclasses.replace(b, mass=b.mass + dm))
            - moments(dataclasses.replace(b, mass=b.mass - dm))) / (2 * dm)
    fd_z = (moments(dataclasses.replace(b, center_of_gravity=tuple(cg + [0, 0, dz])))
            - moments(dataclasses.replace(b, center_of_gravity=tuple(cg - [0, 0, dz])))) / (2 * dz)
    for k, s in enumerate(base.states):
        r = s.record
        sens = rigid_state_sensitivities(system, np.radians(r["heel_deg"]),
                                         np.radians(r["trim_deg"]), r["cg_height_m"])
        assert sens["d_righting_moment_d_pressure_Nm_per_Pa"] == 0.0
        assert sens["d_righting_moment_d_body_mass_Nm_per_kg"] == pytest.approx(fd_m[k], rel=1e-3)
        assert sens["d_righting_moment_d_cg_height_Nm_per_m"] == pytest.approx(fd_z[k], rel=1e-4)
