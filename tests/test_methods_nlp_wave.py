"""nlp beneath a regular wave: the triangle kernel against the exact integration, nlp
against drainage on rigid bags, M = dPi*/dheel on flexible bags, relax refusing."""


import casadi as ca
import numpy as np
import pytest

from eqsolve.energy.wave import wave_triangle_kernel
from eqsolve.errors import InputError
from eqsolve.geometry.primitives import sphere_mesh
from eqsolve.methods import registry
from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.pose import rotation
from eqsolve.physics.wave import Wave, triangle_integrals
from generic import barge_problem

RHO_G = 1025.0 * 9.80665


def kernel_values(tri, wave):
    k = wave_triangle_kernel(wave.profile).map(len(tri))
    p = np.r_[RHO_G, wave.parameters()]
    return np.asarray(k(tri.reshape(-1, 9).T, np.tile(p[:, None], (1, len(tri))))).ravel()


@pytest.mark.parametrize("profile", ["sine", "trochoid"])
def test_kernel_against_exact_integration(profile):
    """The kernel's energy of every triangle of a heeled sphere cut by the wave against
    physics.wave's integration (exact but for quadrature on analytic pieces), on a
    mesh of 2 cm triangles in a 3 m wave: the kernel's Gauss rule across a crossing of
    the surface (C2 there) leaves a relative 1e-9 on the sum (measured 2e-11 to 3e-10)."""
    wave = Wave(0.2, 3.0, 37.0, 0.3, profile)
    tri = sphere_mesh((0, 0, 0), 0.25, 0.02).triangles @ rotation(0.3, 0.1).T + [0.1, 0.2, 0]
    S, q = triangle_integrals(tri, wave)
    exact = -RHO_G * S[:, 2] * q["DD"]
    v = kernel_values(tri, wave)
    assert abs(v.sum() - exact.sum()) < 1e-9 * abs(exact.sum())
    assert np.abs(v - exact).max() < 1e-7 * np.abs(exact).max()


def test_kernel_gradient_is_the_wave_pressure():
    """The kernel's energy is the water's potential: its derivative under a translation
    of the whole closed surface (the sum of the vertex gradients) is minus the
    resultant of the pressure rho g D+ (physics.wave.force_and_moment), and under a
    rotation about a point minus its moment (the gradient's moment about that point)."""
    wave = Wave(0.25, 2.5, 70.0, 0.2, "sine")
    m = sphere_mesh((0, 0, 0), 0.3, 0.03)
    tri = m.triangles @ rotation(0.2, 0.0).T + [0.0, 0.0, 0.05]
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 6)
    k = wave_triangle_kernel("sine")
    grad = ca.Function("g", [x, p], [ca.gradient(k(x, p), x)]).map(len(tri))
    pv = np.r_[RHO_G, wave.parameters()]
    g = np.asarray(grad(tri.reshape(-1, 9).T, np.tile(pv[:, None], (1, len(tri))))).T
    g = g.reshape(-1, 3, 3)  # per triangle, per vertex
    F, M = hs.hydrostatic_force_and_moment(tri, 1.0, RHO_G, [0.0, 0.0, 0.0], wave)
    np.testing.assert_allclose(-g.sum(axis=(0, 1)), F, atol=1e-6 * np.abs(F).max())
    Mk = -np.cross(tri, g).sum(axis=(0, 1))
    np.testing.assert_allclose(Mk, M, atol=1e-6 * np.abs(F).max())


def barge_in_wave(rigid, wave=(0.3, 4.0, 60.0, 0.5)):
    p = barge_problem().with_wave(*wave)
    return p.with_rigid_bags() if rigid else p


def test_nlp_equals_drainage_on_rigid_bags_in_a_wave():
    """Two independent solutions of the rigid system in the same oblique wave: drainage
    (nested 1-D solves on the exact numpy integration) and nlp (IPOPT on the kernels).
    The hull's 25 cm triangles in a 4 m wave leave the kernel's quadrature a relative
    1e-5 of the largest moment (measured 1.6e-5 at 0-30 deg): the tolerance is 5e-5."""
    prob = barge_in_wave(rigid=True)
    heels = [10.0, 30.0]
    d = registry.solve_curve(prob, heels, "drainage").states
    n = registry.solve_curve(prob, heels, "nlp").states
    scale = max(abs(s.record["righting_moment_Nm"]) for s in d)
    for a, b in zip(d, n):
        assert a.record["converged"] and b.record["converged"]
        assert b.record["righting_moment_Nm"] == pytest.approx(
            a.record["righting_moment_Nm"], abs=5e-5 * scale)
        assert b.record["trim_deg"] == pytest.approx(a.record["trim_deg"], abs=1e-3)
        np.testing.assert_allclose(b.record["wave_horizontal_force_N"],
                                   a.record["wave_horizontal_force_N"], rtol=1e-4)
        # the wave is felt: an oblique sea pushes the body sideways and along
        assert min(abs(v) for v in a.record["wave_horizontal_force_N"]) > 1.0


def test_flexible_moment_is_derivative_of_potential_in_a_wave():
    """(d) M = dPi*/dheel for flexible bags in an oblique wave: the heel row's
    multiplier against the central difference of potential_J over +-0.5 deg. The
    difference's truncation error M'' h^2 / 6 is 3e-5 of M here; the rest of the
    tolerance is the potential's own precision at IPOPT's tolerance (the calm-water
    test of the same barge needs 2e-3; measured 1.8e-4 in this wave, 2.0e-4 in calm
    water)."""
    prob = barge_in_wave(rigid=False)
    curve = registry.solve_curve(prob, [19.5, 20.0, 20.5], "nlp").states
    assert all(s.record["converged"] for s in curve)
    P = [s.record["potential_J"] for s in curve]
    dP = (P[2] - P[0]) / np.radians(1.0)
    assert curve[1].record["righting_moment_Nm"] == pytest.approx(dP, rel=1e-3)
    calm = registry.solve_curve(barge_problem(), [20.0],
                                "nlp").states[0]
    # the wave changes the answer well beyond that tolerance
    assert abs(calm.record["righting_moment_Nm"] - curve[1].record["righting_moment_Nm"]) \
        > 0.05 * abs(calm.record["righting_moment_Nm"])


def test_relax_refuses_a_wave():
    """relax has no wave model: it refuses, naming itself, rather than solve calm water."""
    with pytest.raises(InputError, match="method relax cannot solve in a wave"):
        registry.solve_curve(barge_in_wave(rigid=False), [0.0], "relax")
