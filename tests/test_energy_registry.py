"""The registries of energy/: a new bag term, membrane law or gas law is one module and
one row, and then both methods use it, nlp its value (and derivatives), relax minus its
gradient as the force. Each toy row here is registered for one test and removed after."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from eqsolve.energy import gas as gas_mod
from eqsolve.energy.common import make_kernel, with_derivatives
from eqsolve.energy.gas import GAS_LAWS, GasLaw, register_gas_law
from eqsolve.energy.membrane import svk_energy, svk_forces
from eqsolve.energy.membrane_laws import (MEMBRANE_LAWS, MembraneLaw, membrane_law,
                                          register_membrane_law)
from eqsolve.energy.terms import BAG_TERMS, BagElements, BagTerm, register_bag_term
from eqsolve.methods.nlp.model import EquilibriumNLP
from eqsolve.methods.relax.kernels import KernelForces, NodeElementForces
from eqsolve.methods.relax.model import RelaxModel
from eqsolve.model import loader
from eqsolve.model.loader import load_problem
from eqsolve.physics.system import build_system

BARGE = Path(__file__).parent / "data" / "barge_two_spheres.toml"
POSE = (0.12, 0.01, 0.25)  # h m, trim rad, heel rad: a heeled state, bags deformed below


@pytest.fixture(autouse=True)
def interpreted(monkeypatch):
    """The toy kernels run interpreted: the same numbers, no compiling for one test."""
    monkeypatch.setenv("EQSOLVE_NO_JIT", "1")


@pytest.fixture(scope="module")
def barge():
    return load_problem(BARGE)


@pytest.fixture
def registered():
    """register(registry, row_adder, row): the row, removed (or restored) after the test."""
    undo = []

    def register(registry, add, row):
        undo.append((registry, row.name, registry.get(row.name)))
        return add(row)

    yield register
    for registry, name, old in reversed(undo):
        if old is None:
            del registry[name]
        else:
            registry[name] = old
    gas_mod.gas_kernel.cache_clear()


def nlp_objective(system, x=None):
    """(f J / W, x) of the barge's NLP at x (default: the bags carried rigidly to POSE and
    perturbed by a fixed random field)."""
    nlp = EquilibriumNLP(system, POSE)
    if x is None:
        x = nlp.initial_guess(POSE)
        x[6:] += 0.3 * np.random.default_rng(4).standard_normal(len(x) - 6)
    return float(nlp.nlp.grad_f(x, nlp.parameters())[0]), x, nlp


def relax_state(system):
    """(RelaxModel, world node positions X (n, 3) near POSE)."""
    model = RelaxModel(system)
    X = model.world_nodes(POSE[2], POSE[:2], model.X0)
    return model, X + 2e-3 * np.random.default_rng(5).standard_normal(X.shape)


# ---- a new bag term: a linear spring of every node to a fixed world point ----------

SPRING_K, SPRING_POINT = 300.0, np.array([0.4, -0.2, 1.5])  # N/m, m


def _spring_kernel():
    x, p = ca.SX.sym("x", 3), ca.SX.sym("p", 4)
    d = x - p[1:4]
    return make_kernel("toy_node_spring", x, p, p[0] / 2 * ca.dot(d, d))


SPRING = _spring_kernel()


def _spring_elements(bag, bs, env):
    n = len(bs.mesh.vertices)
    return BagElements(SPRING, np.arange(n)[:, None], np.tile([SPRING_K, *SPRING_POINT], (n, 1)))


def test_a_registered_bag_term_enters_the_nlp_objective_and_the_relax_forces(barge, registered):
    system = build_system(barge)
    f0, x, _ = nlp_objective(system)
    model0, X = relax_state(system)
    forces0 = model0.evaluate(POSE[2], POSE[:2], X).f
    registered(BAG_TERMS, register_bag_term, BagTerm("node_spring", _spring_elements, False))

    f1, _, nlp = nlp_objective(system, x)
    assert any(g.name.endswith("_node_spring") for g in nlp.groups)
    Xn = np.concatenate([nlp.world_positions(x, lay) for lay in nlp.layout])
    expected = SPRING_K / 2 * np.sum((Xn - SPRING_POINT) ** 2) / nlp.W
    assert f1 - f0 == pytest.approx(expected, rel=1e-9)

    forces1 = RelaxModel(system).evaluate(POSE[2], POSE[:2], X).f
    np.testing.assert_allclose(forces1 - forces0, -SPRING_K * (X - SPRING_POINT),
                               rtol=1e-9, atol=1e-9 * np.abs(forces0).max())


# ---- a new membrane law: a spring along every edge of the triangle ------------------


def _edge_spring_kernel():
    """Edges as springs of stiffness p[9] (N/m): sum k/2 (|e| - |E0|)^2, J."""
    x, p = ca.SX.sym("x", 9), ca.SX.sym("p", 10)
    W = 0
    for a, b in ((0, 1), (1, 2), (2, 0)):
        e = x[3 * b : 3 * b + 3] - x[3 * a : 3 * a + 3]
        E0 = p[3 * b : 3 * b + 3] - p[3 * a : 3 * a + 3]
        W = W + p[9] / 2 * (ca.norm_2(e) - ca.norm_2(E0)) ** 2
    return make_kernel("toy_edge_springs", x, p, W)


EDGE_SPRINGS = _edge_spring_kernel()


def _edge_energy(X, X0, faces, k):
    W = 0.0
    for a, b in ((0, 1), (1, 2), (2, 0)):
        L = np.linalg.norm(X[faces[:, b]] - X[faces[:, a]], axis=1)
        L0 = np.linalg.norm(X0[faces[:, b]] - X0[faces[:, a]], axis=1)
        W += np.sum(k / 2 * (L - L0) ** 2)
    return W


def test_a_registered_membrane_law_is_the_bags_membrane_in_nlp_and_relax(barge, registered):
    """The same bags with the toy law instead of SVK: the objective changes by the
    difference of the two energies, relax's forces by minus the difference of their
    gradients."""
    svk_system = build_system(barge)
    f_svk, x, _ = nlp_objective(svk_system)
    model_svk, X = relax_state(svk_system)
    forces_svk = model_svk.evaluate(POSE[2], POSE[:2], X).f
    registered(MEMBRANE_LAWS, register_membrane_law, MembraneLaw(
        "edge-springs", lambda: EDGE_SPRINGS, lambda bag: [bag.youngs_modulus * bag.thickness]))
    bags = tuple(dataclasses.replace(b, membrane="edge-springs") for b in barge.bags)
    system = build_system(dataclasses.replace(barge, bags=bags))

    f_toy, _, nlp = nlp_objective(system, x)
    expected = 0.0
    for lay in nlp.layout:
        bag, bs = bags[lay.bag], system.bags[lay.bag]
        X_now, X0, faces = nlp.world_positions(x, lay), bs.mesh.vertices, bs.mesh.faces
        expected += _edge_energy(X_now, X0, faces, bag.youngs_modulus * bag.thickness)
        expected -= svk_energy(X_now, faces, X0, bag.youngs_modulus, bag.poisson_ratio,
                               bag.thickness)
    assert f_toy - f_svk == pytest.approx(expected / nlp.W, rel=1e-9)

    model = RelaxModel(system)
    X0, faces, E, nu, t = model.X0, model.faces, model.face_E, model.face_nu, model.face_t
    df = (model.evaluate(POSE[2], POSE[:2], X).f - forces_svk
          + svk_forces(X, faces, X0, E, nu, t))
    k = bags[0].youngs_modulus * bags[0].thickness  # both bags the same
    rng = np.random.default_rng(6)
    for _ in range(3):  # the force is minus the gradient of the law's energy
        d, h = rng.standard_normal(X.shape), 1e-6
        fd = -(_edge_energy(X + h * d, X0, faces, k) - _edge_energy(X - h * d, X0, faces, k))
        assert np.sum(df * d) == pytest.approx(fd / (2 * h), rel=1e-6)


# ---- a new gas law: a constant absolute pressure ------------------------------------


def _constant_potential(V, p0, V0, p_atm, gamma):
    return p_atm * V - (p0 + p_atm) * V


def _constant_pressure(V, p0, V0, p_atm, gamma):
    return np.full_like(np.asarray(V, float), p0 + p_atm)


def test_a_registered_gas_law_gives_its_pressure_to_nlp_and_relax(barge, registered):
    registered(GAS_LAWS, register_gas_law, GasLaw("constant", _constant_potential,
                                                  _constant_pressure))
    bags = tuple(dataclasses.replace(b, gas="constant") for b in barge.bags)
    system = build_system(dataclasses.replace(barge, bags=bags))
    model, X = relax_state(system)
    detail = model.evaluate(POSE[2], POSE[:2], X * 1.01, detail=True).detail
    np.testing.assert_allclose(detail["gauge"], [b.pressure for b in bags], rtol=1e-12)
    nlp = EquilibriumNLP(system, POSE)
    gas = [g for g in nlp.groups if g.name.endswith("_gas")]
    v, grad, _ = with_derivatives(gas[0].kernel)(1.2, gas[0].params[0])
    V0 = gas[0].params[0][1]
    assert float(grad) == pytest.approx(-bags[0].pressure * V0, rel=1e-12)  # d/d(V/V0)
    assert gas_mod.gauge_pressure(0.5, 2.0e4, 1.0, 1.0e5, "constant") == pytest.approx(2.0e4)


# ---- the registries and the problem file -------------------------------------------


def test_the_problem_file_offers_the_built_in_laws():
    """model/ sits below energy/ and keeps its own list of names: the same ones."""
    assert set(loader.GAS_LAWS) == set(GAS_LAWS)
    assert set(loader.MEMBRANES) == set(MEMBRANE_LAWS)


@pytest.mark.parametrize("name", ["isothermal", "adiabatic"])
def test_each_gas_laws_pressure_is_minus_the_derivative_of_its_potential(name):
    p0, V0, p_atm, gamma = 2.0e4, 0.03, 101325.0, 1.35
    k = gas_mod.gas_kernel(name)
    for V in V0 * np.array([0.7, 1.0, 1.3]):
        dPi = float(with_derivatives(k)(V, [p0, V0, p_atm, gamma])[1])
        assert gas_mod.gauge_pressure(V, p0, V0, p_atm, name, gamma) == pytest.approx(
            -dPi, rel=1e-13)


def test_unknown_laws_name_the_known_ones():
    with pytest.raises(ValueError, match="isothermal"):
        gas_mod.gas_kernel("polytropic")
    with pytest.raises(ValueError, match="tension-field"):
        membrane_law("mooney")


def test_relax_node_forces_compiled_and_interpreted_agree(barge, monkeypatch):
    bag, bs = barge.bags[0], build_system(barge).bags[0]
    el = BAG_TERMS["membrane"].elements(bag, bs, barge.environment)
    X = bs.mesh.vertices * 1.01
    interpreted = NodeElementForces(el.kernel, el.nodes, el.params, len(X))
    monkeypatch.delenv("EQSOLVE_NO_JIT")
    compiled = NodeElementForces(el.kernel, el.nodes, el.params, len(X))
    assert interpreted.jit is False
    np.testing.assert_allclose(compiled(X), interpreted(X), rtol=1e-12,
                               atol=1e-12 * np.abs(interpreted(X)).max())
    strap = KernelForces(SPRING, [[1.0, 0.0, 0.0, 0.0]], jit=False)
    np.testing.assert_allclose(strap([[1.0, 2.0, 3.0]]), [[-1.0, -2.0, -3.0]])
