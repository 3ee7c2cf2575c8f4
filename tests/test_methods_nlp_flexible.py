"""The nlp method with flexible bags, on a small well-posed problem (a box barge with
two sphere bags strapped to its sides, tests/data/barge_two_spheres.toml).

The checks on the solved curve (M = dPi*/dphi, the isothermal law, zero moment upright,
flexible below rigid, contact and straps) run for both membrane laws: the St
Venant-Kirchhoff default and the tension-field membrane (docs/tension-field.md), whose
energy must give the same physics wherever it applies."""

import dataclasses

import numpy as np
import pytest

from eqsolve.methods import drainage
from eqsolve.methods.nlp import api as nlp
from eqsolve.model.loader import load_problem
from generic import BARGE, REPO


@pytest.fixture(scope="module", params=["svk", "tension-field"])
def curve(barge, request):
    bags = tuple(dataclasses.replace(b, membrane=request.param) for b in barge.bags)
    problem = dataclasses.replace(barge, bags=bags)
    return nlp.solve_curve(problem, [0.0, 9.5, 10.0, 10.5, 20.0, 30.0], {})


def rec(curve, heel):
    return next(s.record for s in curve.states if s.record["heel_deg"] == heel)


def test_converges_with_small_independent_residuals(curve, barge):
    W = barge.weight
    for s in curve.states:
        r = s.record
        assert r["converged"]
        # Net vertical force and trim moment recomputed from the final geometry with
        # the numpy hydrostatics, not taken from the solver.
        assert abs(r["residuals"]["vertical_force_N"]) < 1e-4 * W
        assert abs(r["residuals"]["trim_moment_Nm"]) < 1e-4 * W


def test_righting_moment_is_derivative_of_potential_flexible(curve):
    """M = dPi*/dphi (docs/reference.md, frames and signs): central difference of potential_J, which
    carries the total potential up to one constant shared by the run."""
    dP = (rec(curve, 10.5)["potential_J"] - rec(curve, 9.5)["potential_J"]) / np.radians(1.0)
    assert rec(curve, 10.0)["righting_moment_Nm"] == pytest.approx(dP, rel=2e-3)


def test_isothermal_law_holds_in_results(curve):
    """(p_gauge + p_atm) V = (p0 + p_atm) V0 exactly (docs/reference.md, results document), and the
    multiplier of the volume definition equals the gauge pressure (docs/theory.md)."""
    p_atm = 101325.0
    for s in curve.states:
        for b in s.record["bags"]:
            lhs = (b["pressure_gauge_Pa"] + p_atm) * b["volume_m3"]
            rhs = (b["design_pressure_Pa"] + p_atm) * b["design_volume_m3"]
            assert lhs == pytest.approx(rhs, rel=1e-12)
            assert b["gas_pressure_multiplier_Pa"] == pytest.approx(b["pressure_gauge_Pa"],
                                                                     rel=1e-5)


def test_flexible_bags_give_less_moment_than_rigid(curve, barge):
    """The paper's first finding: rigid bags overestimate stability."""
    rigid = drainage.solve_curve(barge, [10.0, 20.0, 30.0], {})
    for s in rigid.states:
        r = rec(curve, s.record["heel_deg"])
        assert 0 < r["righting_moment_Nm"] < s.record["righting_moment_Nm"]


def test_immersed_bag_is_pressed_and_its_straps_carry_the_buoyancy(curve):
    """At 30 deg the port (immersed) bag presses on the hull and its lower straps are
    taut; the lifted bag's contact force is small. Contact forces come from the
    multipliers of the contact constraints."""
    r = rec(curve, 30.0)
    port, stbd = r["bags"]
    assert port["contact_force_N"] > 10 * max(stbd["contact_force_N"], 1.0)
    assert max(port["strap_tension_N"]) > 0.0
    assert port["submerged_volume_m3"] > stbd["submerged_volume_m3"]


def test_symmetric_problem_gives_zero_moment_upright(curve, barge):
    assert abs(rec(curve, 0.0)["righting_moment_Nm"]) < 1e-6 * barge.weight


def test_cli_nlp_writes_every_contract_field(tmp_path, capsys):
    """`eqsolve FILE --heel 0,10 --out DIR --export-meshes` with the default method."""
    import json

    import trimesh

    from eqsolve.cli.run import main

    out = tmp_path / "run"
    code = main([str(BARGE), "--heel", "0,10", "--out", str(out), "--export-meshes", "--quiet"])
    assert code == 0
    text = capsys.readouterr().out
    assert "method nlp" in text and "flexible" in text
    doc = json.loads((out / "curve.json").read_text())
    assert doc["method"] == "nlp"
    state = doc["states"][1]
    for key in ("heel_deg", "righting_moment_Nm", "gz_m", "trim_deg", "cg_height_m",
                "cg_world_m", "potential_J", "converged", "iterations", "wall_s", "residuals"):
        assert key in state
    for b in state["bags"]:
        for key in ("name", "design_volume_m3", "design_pressure_Pa", "volume_m3",
                    "pressure_gauge_Pa", "submerged_volume_m3", "contact_force_N",
                    "strap_tension_N"):
            assert key in b
        assert len(b["strap_tension_N"]) == 4
    bag = trimesh.load(out / "meshes" / "heel_+010.0" / "port.ply")
    assert bag.is_watertight and bag.volume > 0
    # The exported bag is the deformed one: its volume is the reported volume.
    assert bag.volume == pytest.approx(state["bags"][0]["volume_m3"], rel=1e-9)


def test_rodrigues_numpy_and_casadi_agree_and_are_smooth_at_zero():
    """R(w) = I + sin t / t K + (1 - cos t) / t^2 K^2 (Rodrigues' formula; e.g.
    Murray, Li & Sastry, A Mathematical Introduction to Robotic Manipulation, 1994,
    eq. 2.14): the SX form must equal scipy's rotation, stay orthogonal, and have finite
    derivatives at w = 0, where the series branch stands in."""
    import casadi as ca

    from eqsolve.methods.nlp.model import rodrigues

    w = ca.SX.sym("w", 3)
    R = ca.Function("R", [w], [ca.reshape(rodrigues(w), 9, 1)])
    J = ca.Function("J", [w], [ca.jacobian(ca.reshape(rodrigues(w), 9, 1), w)])
    rng = np.random.default_rng(3)
    for v in [np.zeros(3), 1e-5 * rng.normal(size=3), 0.3 * rng.normal(size=3),
              np.array([0.0, 0.0, 3.0])]:
        Rs = np.asarray(R(v)).reshape(3, 3, order="F")
        assert np.allclose(Rs, rodrigues(v, np), atol=1e-14)
        assert np.allclose(Rs.T @ Rs, np.eye(3), atol=1e-14)
        assert np.all(np.isfinite(np.asarray(J(v))))
    # d R / d w_z at 0 is skew(e_z)
    dz = np.asarray(J(np.zeros(3)))[:, 2].reshape(3, 3, order="F")
    assert np.allclose(dz, [[0, -1, 0], [1, 0, 0], [0, 0, 0]], atol=1e-14)


def test_bag_frame_decomposition_round_trip_and_gauge(barge):
    """initial_guess splits a rigidly moved, deformed bag into a shape u and a frame q:
    the world positions come back exactly, and the six gauge rows (sum u = 0,
    sum (X_ref - C0) x u = 0) hold, so q carries the whole rigid motion."""
    from eqsolve.physics.pose import body_to_world, world_to_body
    from eqsolve.physics.system import build_system

    system = build_system(barge)
    rig = drainage.RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
    solver = nlp.NLPSolver(system, (rig.h, rig.trim, 0.0))
    m = solver.model
    rng = np.random.default_rng(5)
    pose = (rig.h + 0.01, 0.02, np.radians(35.0))
    bag_body = [b.mesh.vertices + 1e-3 * rng.normal(size=b.mesh.vertices.shape)
                for b in system.bags]
    x = m.initial_guess(pose, bag_body)
    g = np.asarray(m.nlp.jac_g(x, solver.p)[0]).ravel()
    for lay in m.layout:
        Xw = body_to_world(bag_body[lay.bag], pose[2], pose[1], pose[0], m.G)
        assert np.allclose(m.world_positions(x, lay), Xw, atol=1e-12)
        assert np.allclose(world_to_body(Xw, pose[2], pose[1], pose[0], m.G),
                           m.bag_body_vertices(x)[lay.bag], atol=1e-12)
        assert np.abs(g[lay.gauge_row0 : lay.gauge_row0 + 6]).max() < 1e-12
        # the bag turned with the body by 35 deg: the frame carries it
        assert abs(np.degrees(np.linalg.norm(x[lay.q0 + 3 : lay.q0 + 6])) - 35.0) < 0.5


def test_gated_threaded_kernels_equal_the_plain_sx_derivatives(barge):
    """The assembled f, grad f, g, its Jacobian and the Hessian of the Lagrangian
    (compiled value-and-gradient and Hessian kernels, dry bag
    triangles skipped by their branch, costly maps threaded) equal CasADi's own AD of
    the plain SX kernels, at a heeled, deformed state with wet, cut and dry triangles."""
    import casadi as ca

    from eqsolve.physics.system import build_system

    system = build_system(barge)
    rig = drainage.RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
    solver = nlp.NLPSolver(system, (rig.h, rig.trim, 0.0))
    m, A = solver.model, solver.model.nlp
    rng = np.random.default_rng(11)
    x = m.initial_guess((rig.h, rig.trim, np.radians(20.0)))
    for lay in m.layout:
        x[lay.u0 : lay.u0 + 3 * lay.n_nodes] += 0.2 * rng.normal(size=3 * lay.n_nodes)
    p = solver.p
    lam_g = rng.normal(size=m.n_g)
    gated = [g for g in A.groups if g.zero_when is not None]
    assert gated
    s = np.concatenate([  # both kinds of triangle are present
        np.asarray(grp.zero_when.map(grp.n_elements)(x[grp.index].T, grp.params.T)).ravel()
        for grp in gated])
    assert 0.05 < np.mean(s >= 0) < 0.95

    X, P = A.x, A.p
    f = sum(out[0] for out in A._dense_out)
    g = ca.mtimes(ca.DM(A.g_linear.toarray()), X)
    for grp in A.groups:
        vals = grp.values(X, P, compiled=False)
        if grp.rows is None:
            f = f + ca.sum2(vals)
        else:
            S = np.zeros((m.n_g, grp.n_elements))
            S[grp.rows, np.arange(grp.n_elements)] = 1.0
            g = g + ca.mtimes(ca.DM(S), vals.T)
    L = f + ca.dot(ca.DM(lam_g), g)
    ref = ca.Function("ref", [X, P], [f, ca.gradient(f, X), ca.triu(ca.hessian(L, X)[0]),
                                      g, ca.jacobian(g, X)])
    f_ref, grad_ref, H_ref, g_ref, J_ref = ref(x, p)
    f_asm, grad_asm = A.grad_f(x, p)
    g_asm, J_asm = A.jac_g(x, p)
    assert np.allclose(np.asarray(g_asm).ravel(), np.asarray(g_ref).ravel(), rtol=1e-12,
                       atol=1e-14)
    Ja, Jr = np.asarray(ca.DM(J_asm).full()), np.asarray(ca.DM(J_ref).full())
    assert np.abs(Ja - Jr).max() <= 1e-10 * np.abs(Jr).max()
    H_asm = A.hess_lag(x, p, 1.0, lam_g)
    assert abs(float(f_asm) - float(f_ref)) <= 1e-12 * abs(float(f_ref))
    assert np.allclose(np.asarray(grad_asm).ravel(), np.asarray(grad_ref).ravel(),
                       rtol=1e-10, atol=1e-12)
    Ha, Hr = np.asarray(ca.DM(H_asm).full()), np.asarray(ca.DM(H_ref).full())
    assert np.abs(Ha - Hr).max() <= 1e-9 * np.abs(Hr).max()


def test_chain_rule_element_hessians_equal_casadi_hessian_of_the_composition(barge):
    """The contact and bag-hydrostatics element Hessians, taken by the chain rule
    (nlp_assembly.chain_rule_hessian), equal ca.hessian of the composed kernel at random
    elements: on the barge's box hull and on the bundled fuselage with its fence, with
    wet, cut and dry triangles."""
    import casadi as ca

    from eqsolve.methods.nlp.assembly import chain_rule_hessian
    from eqsolve.methods.nlp.model import EquilibriumNLP
    from eqsolve.physics.system import build_system

    bundled = load_problem(REPO / "problems" / "ac313_1to5.toml")
    rng = np.random.default_rng(5)
    checked = set()
    for prob in (barge, bundled):
        system = build_system(prob)
        rig = drainage.RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
        m = EquilibriumNLP(system, (rig.h, rig.trim, 0.0))
        x0 = m.initial_guess((rig.h, rig.trim, np.radians(25.0)))
        for grp in m.groups:
            if grp.chain is None:
                continue
            xs = ca.SX.sym("x", grp.n_local)
            ps = ca.SX.sym("p", grp.params.shape[1])
            H_ref = ca.Function("ref", [xs, ps], [ca.hessian(grp.kernel(xs, ps), xs)[0]])
            H_chain = ca.Function("chain", [xs, ps], [chain_rule_hessian(*grp.chain, xs, ps)])
            pick = rng.choice(grp.n_elements, 8, replace=False)
            if grp.zero_when is not None:  # wet and cut triangles, and two dry ones
                zw = np.asarray(grp.zero_when.map(grp.n_elements)(
                    x0[grp.index].T, grp.params.T)).ravel()
                wet, dry = np.flatnonzero(zw < 0), np.flatnonzero(zw >= 0)
                if len(wet) == 0:  # a lifted bag
                    continue
                pick = np.r_[rng.choice(wet, min(6, len(wet)), replace=False),
                             rng.choice(dry, min(2, len(dry)), replace=False)]
            ref, chain = [], []
            for e in pick:
                # the element's unknowns at a heeled state, its bag shifted and deformed
                xe = x0[grp.index[e]] + 0.05 * rng.normal(size=grp.n_local)
                ref.append(np.asarray(H_ref(xe, grp.params[e])))
                chain.append(np.asarray(H_chain(xe, grp.params[e])))
            ref, chain = np.array(ref), np.array(chain)
            assert np.abs(ref).max() > 0
            assert np.abs(chain - ref).max() <= 1e-10 * np.abs(ref).max()
            checked.add(grp.name.rsplit("_", 1)[-1])
    assert checked == {"hydro", "contact"}
