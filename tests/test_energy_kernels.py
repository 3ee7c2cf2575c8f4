"""The per-element energy kernels of eqsolve.energy against hand-derived values.

Every test compares with something derived independently of the code under
test: closed-form integrals, the numpy hydrostatics module, hand-derived
forces, central finite differences, invariances.
"""

from __future__ import annotations

import itertools
import time
from fractions import Fraction

import casadi as ca
import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from eqsolve.energy import bending, gas, gravity, hydrostatic, membrane, strap
from eqsolve.energy import tension_field as tf
from eqsolve.energy.common import with_derivatives
from eqsolve.physics.hydrostatics import hydrostatic_potential, submerged_properties

RHO, G = 1025.0, 9.80665
RHO_G = RHO * G


# --- helpers -----------------------------------------------------------------


def mapped_sum(kernel, triangles, p):
    """Sum of a triangle kernel over triangles (m, 3, 3), p (n_p,) the same for all."""
    tri = np.asarray(triangles, float)
    m = len(tri)
    ps = np.tile(np.asarray(p, float).reshape(-1, 1), (1, m))
    return float(np.sum(np.asarray(kernel.map(m)(tri.reshape(m, 9).T, ps))))


def mapped_grad(kernel, vertices, faces, p):
    """(n, 3) gradient of the kernel summed over a mesh, by vertex."""
    m = len(faces)
    D = with_derivatives(kernel).map(m)
    ps = np.tile(np.asarray(p, float).reshape(-1, 1), (1, m))
    _, g, _ = D(vertices[faces].reshape(m, 9).T, ps)
    out = np.zeros_like(vertices, dtype=float)
    np.add.at(out, faces.ravel(), np.asarray(g).T.reshape(-1, 3))
    return out


def central_fd(fun, x, h):
    x = np.asarray(x, float)
    return np.array([(fun(x + h * e) - fun(x - h * e)) / (2 * h) for e in np.eye(len(x))])


def box_mesh(lengths, center):
    """Closed outward box (12 triangles); exact vertex coordinates center +- lengths/2."""
    b = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    return b.vertices * np.asarray(lengths, float) + np.asarray(center, float), b.faces


def diamond_prism(d, length, dz):
    """A box heeled 45 deg about x: section vertices (y, z) = (0, +-d) + dz, (+-d, 0) + dz.

    Built from the unit box by the exact linear map y' = d (y - z), z' = d (y + z)
    (a rotation by 45 deg with scaling, determinant 2 d^2 > 0, so faces stay
    outward), then moved by dz: with dz = 0 the two side edges lie exactly on z = 0.
    """
    b = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    v = b.vertices
    out = np.c_[(v[:, 0] + 0.5) * length, d * (v[:, 1] - v[:, 2]), d * (v[:, 1] + v[:, 2]) + dz]
    return out, b.faces


# --- hydrostatics --------------------------------------------------------------


@pytest.mark.parametrize(
    "z_bottom, z_top",
    [(-0.7, 0.5), (-1.5, 0.0), (-2.0, -0.25), (0.0, 1.0), (0.25, 1.0)],
    ids=["cut", "top-on-waterline", "submerged", "bottom-on-waterline", "dry"],
)
def test_hydrostatic_upright_box_exact(z_bottom, z_top):
    """Upright box of plan area A: integral over V_sub of (-z) dV = A (zb^2 - zt^2)/2 with
    zb, zt the clipped bottom and top heights min(z, 0) (hand integration of a
    prism). Includes horizontal faces lying exactly on z = 0 and below it."""
    L, B = 2.0, 1.5
    H = z_top - z_bottom
    V, F = box_mesh((L, B, H), (0.3, -0.2, (z_top + z_bottom) / 2))
    assert V[:, 2].max() == z_top and V[:, 2].min() == z_bottom  # exact, by construction
    zb, zt = min(z_bottom, 0.0), min(z_top, 0.0)
    exact = L * B * (zb**2 - zt**2) / 2
    pi = mapped_sum(hydrostatic.hydrostatic_triangle_kernel(), V[F], [RHO_G])
    assert pi / RHO_G == pytest.approx(exact, rel=1e-14, abs=1e-15)
    vol = mapped_sum(hydrostatic.submerged_volume_triangle_kernel(), V[F], [])
    assert vol == pytest.approx(L * B * (zt - zb), rel=1e-14, abs=1e-15)
    assert pi == pytest.approx(hydrostatic_potential(V[F], RHO, G), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("dz", [0.0, -0.25, 0.125])
def test_hydrostatic_box_heeled_45_exact(dz):
    """Square box heeled 45 deg (section a diamond of half-diagonal d, centre at dz).
    By hand, per unit length, integral of (-z) over the wet part of the section:
    if the centre is above water (dz >= 0) the wet part is a triangle of height
    h = d - dz and half-width h, so I = h^3 / 3; if it is below, the full diamond
    gives 2 d^2 (-dz), minus the dry cap above z = 0, a triangle of height
    h = d + dz whose integral of (-z) is -h^3/3: I = -2 d^2 dz + h^3 / 3.
    dz = 0 puts vertices exactly on z = 0."""
    d, L = 0.5, 3.0
    V, F = diamond_prism(d, L, dz)
    exact = L * ((d - dz) ** 3 / 3 if dz >= 0 else -2 * d**2 * dz + (d + dz) ** 3 / 3)
    pi = mapped_sum(hydrostatic.hydrostatic_triangle_kernel(), V[F], [RHO_G])
    assert pi / RHO_G == pytest.approx(exact, rel=1e-14)
    assert pi == pytest.approx(hydrostatic_potential(V[F], RHO, G), rel=1e-12)


def _posed_icosphere(seed, depth_fraction):
    """Icosphere (642 vertices) rotated at random, lowered so that one vertex lies
    exactly on z = 0 (z_i - z_i is exactly 0 in floating point)."""
    rng = np.random.default_rng(seed)
    s = trimesh.creation.icosphere(subdivisions=3, radius=0.7)
    V = Rotation.random(random_state=rng).apply(s.vertices) + rng.normal(size=3)
    z = V[:, 2]
    target = z.min() + depth_fraction * (z.max() - z.min())
    i = int(np.argmin(np.abs(z - target)))
    V[:, 2] -= V[i, 2]
    assert np.count_nonzero(V[:, 2] == 0.0) >= 1
    return V, s.faces


@pytest.mark.parametrize("seed, depth_fraction", [(0, 0.3), (1, 0.5), (2, 0.9)])
def test_hydrostatic_icosphere_matches_hydrostatics_module(seed, depth_fraction):
    """Sum of the kernel = eqsolve.hydrostatics (explicit polygon clipping, written
    independently) to round-off; also the submerged volume kernel and the
    closed-surface identity sum over vertices of dPi/dz = -rho g V_sub (raising
    the body by dh changes Pi by -rho g V_sub dh; Archimedes), and no net
    horizontal force."""
    V, F = _posed_icosphere(seed, depth_fraction)
    pi = mapped_sum(hydrostatic.hydrostatic_triangle_kernel(), V[F], [RHO_G])
    ref = hydrostatic_potential(V[F], RHO, G)
    assert pi == pytest.approx(ref, rel=1e-12)
    vol = mapped_sum(hydrostatic.submerged_volume_triangle_kernel(), V[F], [])
    assert vol == pytest.approx(submerged_properties(V[F]).volume, rel=1e-12)
    grad = mapped_grad(hydrostatic.hydrostatic_triangle_kernel(), V, F, [RHO_G])
    total = grad.sum(axis=0)
    scale = RHO_G * vol
    assert total[2] == pytest.approx(-scale, rel=1e-12)
    assert np.abs(total[:2]).max() < 1e-12 * scale


def test_enclosed_volume_kernel_box_and_sphere():
    """Signed tetrahedra X1.(X2 x X3)/6 summed over a closed outward mesh = its volume,
    in any frame (the box L B H, and trimesh's own volume of an icosphere)."""
    V, F = box_mesh((2.0, 1.5, 0.8), (10.0, -3.0, 2.0))
    k = hydrostatic.enclosed_volume_triangle_kernel()
    assert mapped_sum(k, V[F], []) == pytest.approx(2.0 * 1.5 * 0.8, rel=1e-13)
    s = trimesh.creation.icosphere(subdivisions=2, radius=0.3)
    assert mapped_sum(k, s.vertices[s.faces] + 5.0, []) == pytest.approx(s.volume, rel=1e-12)


def _exact_clip_g4(z):
    """g[z1, z2, z3] of g = min(z, 0)^4 / 24 in exact rational arithmetic (distinct z)."""
    zf = [Fraction(v) for v in z]
    out = Fraction(0)
    for i in range(3):
        j, k = [m for m in range(3) if m != i]
        out += min(zf[i], 0) ** 4 / 24 / ((zf[i] - zf[j]) * (zf[i] - zf[k]))
    return out


def test_hydrostatic_triangle_against_exact_rational_divided_difference():
    """Per triangle: -rho g c_z g[z1, z2, z3] (Hermite-Genocchi: the mean of g'' over the
    triangle is 2 g[z1, z2, z3]; C. de Boor, "Divided differences", Surveys in
    Approximation Theory 1, 2005, eq. (29)) computed with Fractions from the
    textbook sum over vertices, which cancels catastrophically in floating point
    near ties but is exact in rationals. Near-ties and near-waterline heights
    included: 1e-12 relative."""
    rng = np.random.default_rng(3)
    k = hydrostatic.hydrostatic_triangle_kernel()
    worst = 0.0
    for trial in range(400):
        z = rng.normal(size=3) * 10 ** rng.uniform(-3, 1)
        if trial % 3 == 0:
            z[1] = z[0] * (1 + 1e-9 * rng.normal())
        if trial % 4 == 0:
            z[2] = -1e-7 * z[2]
        if len(set(z)) < 3:
            continue
        X = np.c_[rng.normal(size=(3, 2)), z]
        cz = np.cross(X[1] - X[0], X[2] - X[0])[2]
        exact = -Fraction(float(cz)) * _exact_clip_g4(z)
        if exact == 0:
            assert float(k(X.ravel(), 1.0)) == 0.0
            continue
        worst = max(worst, abs(float((Fraction(float(k(X.ravel(), 1.0))) - exact) / exact)))
    assert worst < 1e-12


HEIGHTS = [-1.0, -0.5, 0.0, 0.5, 1.0, -1e-300, 5e-324]


@pytest.mark.parametrize(
    "kernel, p",
    [
        (hydrostatic.hydrostatic_triangle_kernel(), [RHO_G]),
        (hydrostatic.submerged_volume_triangle_kernel(), []),
    ],
    ids=["potential", "submerged-volume"],
)
def test_hydrostatic_derivatives_finite_on_degenerate_heights(kernel, p):
    """Value, gradient and Hessian finite for all 343 height triples from HEIGHTS:
    ties, vertices on z = 0, horizontal triangles on and below z = 0, and heights
    so small (1e-300, subnormal) that products of differences underflow. CasADi
    evaluates both if_else branches, so an unguarded 0/0 in a branch not taken
    would show up here as NaN."""
    D = with_derivatives(kernel)
    rng = np.random.default_rng(4)
    combos = list(itertools.product(HEIGHTS, repeat=3))
    X = np.array([np.c_[rng.normal(size=(3, 2)), z].ravel() for z in combos]).T
    ps = np.tile(np.asarray(p, float).reshape(-1, 1), (1, X.shape[1]))
    v, g, H = (np.asarray(a) for a in D.map(X.shape[1])(X, ps))
    assert np.isfinite(v).all() and np.isfinite(g).all() and np.isfinite(H).all()


@pytest.mark.parametrize(
    "z",
    [(-0.3, 0.4, 0.7), (-0.3, -0.5, 0.7), (0.0, -0.4, 0.6), (0.0, 0.0, -0.5), (-0.4, -0.4, 0.3),
     (0.3, 0.3, -0.4), (-0.2, -0.2, -0.2), (-0.2, -0.2, -0.7), (0.0, 0.5, 0.5), (-1e-9, 0.5, 0.2)],
)
def test_hydrostatic_gradient_equals_central_differences(z):
    """Gradient of one triangle's potential with respect to its 9 coordinates equals
    central differences (h = 1e-6 m; the energy is C^1 with Lipschitz gradient, so
    the difference error is O(h)), including ties and vertices on z = 0."""
    rng = np.random.default_rng(5)
    X = np.c_[rng.normal(size=(3, 2)), z].ravel()
    k = hydrostatic.hydrostatic_triangle_kernel()
    g = np.asarray(with_derivatives(k)(X, RHO_G)[1]).ravel()
    fd = central_fd(lambda x: float(k(x, RHO_G)), X, 1e-6)
    assert np.abs(g - fd).max() < 1e-5 * RHO_G


def test_hydrostatic_hessian_equals_differences_of_gradient():
    """Hessian of a waterline-cut triangle = central differences of its gradient."""
    rng = np.random.default_rng(6)
    X = np.c_[rng.normal(size=(3, 2)), (-0.4, 0.3, -0.1)].ravel()
    D = with_derivatives(hydrostatic.hydrostatic_triangle_kernel())
    H = np.asarray(D(X, 1.0)[2])
    fd = np.array([central_fd(lambda x: np.asarray(D(x, 1.0)[1]).ravel()[i], X, 1e-6)
                   for i in range(9)])
    assert np.abs(H - fd).max() < 1e-6


# --- gas -------------------------------------------------------------------------


@pytest.mark.parametrize("law, gamma", [("isothermal", 1.4), ("adiabatic", 1.4), ("adiabatic", 1.3)])
def test_gas_derivative_is_minus_gauge_pressure(law, gamma):
    """dPi/dV = -(gauge pressure), and the gas law: Boyle (p + p_atm) V = const for
    isothermal, (p + p_atm) V^gamma = const for adiabatic, with p = p0 at V0."""
    p0, V0, p_atm = 20e3, 0.0242, 101325.0
    k = gas.gas_kernel(law)
    V = ca.SX.sym("V")
    dPi = ca.Function("dPi", [V], [ca.gradient(k(V, ca.DM([p0, V0, p_atm, gamma])), V)])
    Vs = V0 * np.array([0.8, 0.95, 1.0, 1.1, 1.5])
    pg = gas.gauge_pressure(Vs, p0, V0, p_atm, law, gamma)
    for Vi, pi in zip(Vs, pg):
        assert float(dPi(Vi)) == pytest.approx(-pi, rel=1e-13)
    n = 1.0 if law == "isothermal" else gamma
    invariant = (pg + p_atm) * Vs**n
    np.testing.assert_allclose(invariant, (p0 + p_atm) * V0**n, rtol=1e-14)
    assert gas.gauge_pressure(V0, p0, V0, p_atm, law, gamma) == pytest.approx(p0, rel=1e-13)


def test_gas_rejects_unknown_law():
    with pytest.raises(ValueError):
        gas.gas_kernel("polytropic")


# --- membrane ----------------------------------------------------------------------

E_Y, NU, T = 2.0e8, 0.3, 0.002
EPS = 1e-5  # the tension-field energy's smoothing width, strain

# The membrane laws a bag can have (Bag.membrane): kernel, and its parameters after
# [X0 (9), E, nu, t]. The tension-field energy (energy.tension_field) equals SVK wherever
# both principal stresses are tensile, so every SVK result of a taut state holds for it
# too; where SVK carries compression it carries none (and the expected result changes).
MEMBRANES = {
    "svk": (membrane.svk_triangle_kernel, []),
    "tension-field": (tf.tension_field_kernel, [EPS]),
}


def _lame(E, nu):
    return E / (2 * (1 + nu)), E * nu / (1 - nu**2)


@pytest.mark.parametrize("law", MEMBRANES)
def test_svk_zero_at_reference_and_invariant_under_rigid_motion(law):
    """W = 0 and dW/dx = 0 at the reference; W unchanged (1e-12 relative to the stretched
    state's energy) by a random rotation and translation of a stretched state, with
    the reference triangle itself in a random 3D plane. Tension-field: at the reference
    the smoothing leaves an energy below E eps^2 A0 t and the isotropic residual stress
    rest_tension(nu) E eps (0.58 E eps, docs/tension-field.md), so forces of that stress
    times the element's size."""
    rng = np.random.default_rng(7)
    build, extra = MEMBRANES[law]
    k = build()
    D = with_derivatives(k)
    X0 = rng.normal(size=(3, 3))
    p = np.r_[X0.ravel(), E_Y, NU, T, extra]
    w0, g0, _ = D(X0.ravel(), p)
    if law == "svk":
        assert abs(float(w0)) < 1e-20 * E_Y and np.abs(np.asarray(g0)).max() < 1e-9 * E_Y * T
    else:
        d1, d2 = X0[1] - X0[0], X0[2] - X0[0]
        A0 = np.linalg.norm(np.cross(d1, d2)) / 2
        size = max(np.linalg.norm(X0[i] - X0[j]) for i, j in ((0, 1), (1, 2), (2, 0)))
        assert 0 < float(w0) < E_Y * EPS**2 * A0 * T
        g0 = np.abs(np.asarray(g0)).max()
        s0 = tf.rest_tension(NU) * E_Y * EPS
        assert 0.1 * s0 * T * A0 / size < g0 < 2 * s0 * T * size
    X = X0 @ (np.eye(3) + 0.1 * rng.normal(size=(3, 3))).T
    W = float(k(X.ravel(), p))
    assert W > 0
    R = Rotation.random(random_state=rng).as_matrix()
    Xm = X @ R.T + rng.normal(size=3) * 10
    assert abs(float(k(Xm.ravel(), p)) - W) < 1e-12 * W


@pytest.mark.parametrize("law", MEMBRANES)
@pytest.mark.parametrize("stretch", [1.1, 0.9])
def test_svk_uniaxial_stretch_hand_derived_forces(stretch, law):
    """Right triangle X1 = 0, X2 = (a, 0), X3 = (0, b), stretched by lambda along x.
    By hand (Bonet & Wood, Nonlinear Continuum Mechanics for FEA, 2nd ed., sections
    6.5 and 9.4): F = diag(lambda, 1), E11 = (lambda^2 - 1)/2, E22 = E12 = 0,
    S = lam tr(E) I + 2 mu E so S11 = (lam + 2 mu) E11, S22 = lam E11; grad N2 = (1/a, 0),
    grad N3 = (0, 1/b), grad N1 = -(grad N2 + grad N3); f_a = -A0 t F S grad N_a:
    f2 = -A0 t (lambda S11 / a, 0), f3 = -A0 t (0, S22 / b), f1 = -(f2 + f3);
    W = A0 t (mu + lam/2) E11^2. Checked in the xy plane and after rotating the
    whole set-up (reference and current) into a random plane: forces rotate along.
    Tension-field: stretched (1.1) the strip is taut (S22 = lam E11 > 0): the same
    forces, and the energy plus the smoothing's constant A0 t E eps^2 / (1 + nu)
    (docs/tension-field.md, taut); compressed (0.9) SVK's S11 < 0 is what fabric cannot
    carry, and the relaxed energy's answer (Pipkin 1986: slack) is no force, to within
    the smoothing's 0.35 E eps in the unstrained lateral direction (softplus'(0) sp(0)
    = ln 2 / 2)."""
    a, b = 0.3, 0.2
    mu, lam = _lame(E_Y, NU)
    A0 = a * b / 2
    E11 = (stretch**2 - 1) / 2
    S11, S22 = (lam + 2 * mu) * E11, lam * E11
    f2 = -A0 * T * np.array([stretch * S11 / a, 0, 0])
    f3 = -A0 * T * np.array([0, S22 / b, 0])
    f_hand = np.array([-(f2 + f3), f2, f3])
    W_hand = A0 * T * (mu + lam / 2) * E11**2
    X0 = np.array([[0, 0, 0], [a, 0, 0], [0, b, 0]], float)
    X = X0 * [stretch, 1, 1]
    R = Rotation.random(random_state=np.random.default_rng(8)).as_matrix()
    build, extra = MEMBRANES[law]
    D = with_derivatives(build())
    if law == "tension-field":
        faces = np.array([[0, 1, 2]])
        W, f = tf.tension_field_energy_and_forces(X, faces, X0, E_Y, NU, T, EPS)
        if stretch < 1:
            f_hand, W_hand = np.zeros((3, 3)), 0.0
            atol = 0.35 * E_Y * EPS * T * A0 * (1 / a + 1 / b)
            assert 0 < W < E_Y * EPS**2 * A0 * T
            assert np.abs(f).max() > 0.1 * atol
        else:
            W_hand += A0 * T * E_Y * EPS**2 / (1 + NU)
            atol = 1e-12 * np.abs(f_hand).max()
            assert W == pytest.approx(W_hand, rel=1e-13)
        np.testing.assert_allclose(f, f_hand, atol=atol)
    else:
        atol = 1e-12 * np.abs(f_hand).max()
    for Q in (np.eye(3), R):
        p = np.r_[(X0 @ Q.T).ravel(), E_Y, NU, T, extra]
        W, g, _ = D((X @ Q.T).ravel(), p)
        slack = law == "tension-field" and stretch < 1
        assert float(W) == pytest.approx(W_hand, rel=1e-13, abs=E_Y * EPS**2 * A0 * T * slack)
        np.testing.assert_allclose(-np.asarray(g).reshape(3, 3), f_hand @ Q.T, atol=atol)
    if law == "tension-field":
        return
    faces = np.array([[0, 1, 2]])
    np.testing.assert_allclose(membrane.svk_forces(X, faces, X0, E_Y, NU, T), f_hand,
                               atol=1e-12 * np.abs(f_hand).max())
    assert membrane.svk_energy(X, faces, X0, E_Y, NU, T) == pytest.approx(W_hand, rel=1e-13)


@pytest.mark.parametrize("law", MEMBRANES)
def test_svk_gradient_and_hessian_equal_central_differences(law):
    """Random 3D deformation of a random triangle: gradient = central differences of W,
    Hessian = central differences of the gradient (W is a polynomial in x). Tension-field
    with eps = 0.01 here, so that the 1e-6 steps resolve its smoothing (the derivatives
    are the same code whatever eps; test_tension_field checks them at 1e-5)."""
    rng = np.random.default_rng(9)
    X0 = rng.normal(size=(3, 3))
    X = X0 + 0.2 * rng.normal(size=(3, 3))
    build, extra = MEMBRANES[law]
    p = np.r_[X0.ravel(), E_Y, NU, T, [0.01] * len(extra)]
    k = build()
    D = with_derivatives(k)
    _, g, H = D(X.ravel(), p)
    g, H = np.asarray(g).ravel(), np.asarray(H)
    fd = central_fd(lambda x: float(k(x, p)), X.ravel(), 1e-6)
    assert np.abs(g - fd).max() < 1e-6 * np.abs(g).max()
    fdH = np.array([central_fd(lambda x: np.asarray(D(x, p)[1]).ravel()[i], X.ravel(), 1e-6)
                    for i in range(9)])
    assert np.abs(H - fdH).max() < 1e-6 * np.abs(H).max()


def _energy_and_forces(law):
    """(X, F, X0) -> (W, forces) of the whole mesh: the kernel map for SVK, the numpy
    version (its own analytic gradient) for the tension-field energy, eps = 1e-3 (the
    1e-7 differences below resolve it)."""
    if law == "svk":
        return lambda X, F, X0: membrane.svk_energy_and_forces(X, F, X0, E_Y, NU, T)
    return lambda X, F, X0: tf.tension_field_energy_and_forces(X, F, X0, E_Y, NU, T, 1e-3)


@pytest.mark.parametrize("law", MEMBRANES)
def test_svk_mesh_forces_balance_and_match_element_sum(law):
    """On a deformed icosphere: svk_forces is minus the gradient of svk_energy (central
    differences at three coordinates), and the internal forces have zero resultant
    and zero moment (a consequence of the rigid-motion invariance). The deformation
    (1.05, 0.97, 1.01 and noise) leaves taut, wrinkled and slack faces for the
    tension-field energy."""
    rng = np.random.default_rng(10)
    s = trimesh.creation.icosphere(subdivisions=2, radius=0.2)
    X0, F = s.vertices, s.faces
    X = X0 * [1.05, 0.97, 1.01] + 0.003 * rng.normal(size=X0.shape)
    energy_and_forces = _energy_and_forces(law)
    if law == "tension-field":
        assert set(tf.wrinkle_state(X, F, X0, NU).tolist()) == {tf.TAUT, tf.WRINKLED, tf.SLACK}
    W, f = energy_and_forces(X, F, X0)
    fmax = np.abs(f).max()
    assert np.abs(f.sum(axis=0)).max() < 1e-10 * fmax
    assert np.abs(np.cross(X, f).sum(axis=0)).max() < 1e-10 * fmax
    h = 1e-7
    for node, comp in [(0, 0), (17, 1), (100, 2)]:
        Xp, Xm = X.copy(), X.copy()
        Xp[node, comp] += h
        Xm[node, comp] -= h
        dW = energy_and_forces(Xp, F, X0)[0] - energy_and_forces(Xm, F, X0)[0]
        assert -dW / (2 * h) == pytest.approx(f[node, comp], rel=1e-5, abs=1e-6 * fmax)
    if law == "svk":
        assert W == pytest.approx(membrane.svk_energy(X, F, X0, E_Y, NU, T), rel=1e-15)
    else:  # the numpy version is the kernel's function
        k, m = tf.tension_field_kernel(), len(F)
        ps = np.vstack([X0[F].reshape(m, 9).T, np.tile([[E_Y], [NU], [T], [1e-3]], m)])
        Wk = float(np.sum(np.asarray(k.map(m)(X[F].reshape(m, 9).T, ps))))
        assert W == pytest.approx(Wk, rel=1e-12)


def test_tension_field_taut_wrinkled_slack():
    """Relaxed energy (Pipkin, IMA J. Appl. Math. 36, 1986) on a right triangle with
    F = diag(lambda1, lambda2) (principal Green strains e_i = (lambda_i^2 - 1)/2):
    taut (e2 > -nu e1): = SVK; wrinkled: = A0 t E e1^2 / 2 (uniaxial stress), below
    SVK, which carries the compression; slack (biaxial compression): 0 with zero
    gradient while SVK > 0. At the reference (equal principal strains, guarded sqrt)
    value, gradient and Hessian are finite and zero/finite; gradient = central
    differences in a sheared wrinkled state; rigid-motion invariant."""
    a, b = 0.3, 0.2
    A0 = a * b / 2
    X0 = np.array([[0, 0, 0], [a, 0, 0], [0, b, 0]], float)
    p = np.r_[X0.ravel(), E_Y, NU, T]
    relaxed = membrane.tension_field_triangle_kernel()
    svk = membrane.svk_triangle_kernel()
    Dr = with_derivatives(relaxed)

    def both(l1, l2):
        x = (X0 * [l1, l2, 1]).ravel()
        return float(relaxed(x, p)), float(svk(x, p))

    w_r, w_s = both(1.02, 1.01)  # taut
    assert w_r == pytest.approx(w_s, rel=1e-14)
    l1, l2 = 1.02, 0.99  # e2 = -0.00995 < -nu e1 = -0.00606: wrinkled
    w_r, w_s = both(l1, l2)
    e1 = (l1**2 - 1) / 2
    assert w_r == pytest.approx(A0 * T * E_Y * e1**2 / 2, rel=1e-13)
    assert w_s > w_r
    w_r, w_s = both(0.98, 0.97)  # slack
    assert w_r == 0.0 and w_s > 0
    v, g, H = (np.asarray(o) for o in Dr((X0 * [0.98, 0.97, 1]).ravel(), p))
    assert np.all(g == 0.0)
    v, g, H = (np.asarray(o) for o in Dr(X0.ravel(), p))
    assert v.item() == 0.0 and np.isfinite(g).all() and np.isfinite(H).all()
    assert np.abs(g).max() < 1e-9 * E_Y * T

    # sheared and rotated wrinkled state: derivatives and invariance
    rng = np.random.default_rng(14)
    R2 = Rotation.from_euler("z", 0.6).as_matrix()
    X = (X0 @ R2.T) * [1.03, 0.98, 1] @ R2
    assert float(relaxed(X.ravel(), p)) < float(svk(X.ravel(), p))
    gr = np.asarray(Dr(X.ravel(), p)[1]).ravel()
    fd = central_fd(lambda y: float(relaxed(y, p)), X.ravel(), 1e-7)
    assert np.abs(gr - fd).max() < 1e-5 * np.abs(gr).max()
    Q = Rotation.random(random_state=rng).as_matrix()
    W = float(relaxed(X.ravel(), p))
    assert float(relaxed((X @ Q.T + 1.0).ravel(), p)) == pytest.approx(W, rel=1e-12)
    # the relaxed mesh helpers use the relaxed kernel
    faces = np.array([[0, 1, 2]])
    assert membrane.svk_energy(X, faces, X0, E_Y, NU, T, relaxed=True) == pytest.approx(W, rel=1e-14)


def test_tension_field_is_c1_across_the_wrinkling_boundary():
    """W and its gradient continuous where e2 = -nu e1 (taut meets wrinkled, S22 = 0
    there): at +-1e-7 in lambda2 the slopes differ by no more than the step times
    the taut side's second derivative (the Hessian jumps, the gradient does not)."""
    a, b = 0.3, 0.2
    X0 = np.array([[0, 0, 0], [a, 0, 0], [0, b, 0]], float)
    p = np.r_[X0.ravel(), E_Y, NU, T]
    k = membrane.tension_field_triangle_kernel()
    D = with_derivatives(k)
    l1 = 1.02
    e1 = (l1**2 - 1) / 2
    l2c = np.sqrt(1 - 2 * NU * e1)  # e2 = -nu e1
    step = 1e-7
    vals, slopes, curv = [], [], []
    for l2 in (l2c - step, l2c + step):
        v, g, H = D((X0 * [l1, l2, 1]).ravel(), p)
        vals.append(float(v))
        slopes.append(np.asarray(g).ravel()[7])  # y of vertex 3 = b lambda2
        curv.append(abs(np.asarray(H)[7, 7]))
    assert vals[0] == pytest.approx(vals[1], rel=1e-5)
    assert abs(slopes[0] - slopes[1]) <= 1.01 * 2 * step * b * max(curv)
    assert max(curv) > 0


# --- strap -----------------------------------------------------------------------


def test_strap_slack_taut_and_direction():
    """Tension-only spring: zero energy and force when slack (L < L0, also L = 0);
    when taut dPi/dnode = T u with T = EA (L - L0)/L0 along u = (node - anchor)/L and
    dPi/danchor = -T u; strap_tension agrees; EA = E w t."""
    EA = strap.axial_stiffness(3.0e9, 0.075, 0.002)
    assert EA == pytest.approx(3.0e9 * 0.075 * 0.002)
    L0 = 0.096
    D = with_derivatives(strap.strap_kernel())
    anchor = np.array([0.5, -0.22, 0.10])
    rng = np.random.default_rng(11)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    for L in (0.0, 0.05, 0.0959):
        v, g, H = (np.asarray(a) for a in D(np.r_[anchor, anchor + L * u], [EA, L0]))
        assert v.item() == 0.0 and np.all(g == 0.0) and np.isfinite(H).all()
        assert strap.strap_tension(anchor, anchor + L * u, EA, L0) == 0.0
    L = 0.1
    v, g, _ = D(np.r_[anchor, anchor + L * u], [EA, L0])
    T = EA * (L - L0) / L0
    assert float(v) == pytest.approx(EA / (2 * L0) * (L - L0) ** 2, rel=1e-12)
    g = np.asarray(g).ravel()
    np.testing.assert_allclose(g[3:], T * u, rtol=1e-10)
    np.testing.assert_allclose(g[:3], -T * u, rtol=1e-10)
    assert strap.strap_tension(anchor, anchor + L * u, EA, L0) == pytest.approx(T, rel=1e-12)


# --- gravity ------------------------------------------------------------------------


def test_gravity_node():
    """Pi = m g z, gradient (0, 0, m g)."""
    v, g, H = with_derivatives(gravity.gravity_node_kernel())([1.0, 2.0, -0.3], 0.71 * G)
    assert float(v) == pytest.approx(-0.3 * 0.71 * G, rel=1e-15)
    np.testing.assert_array_equal(np.asarray(g).ravel(), [0.0, 0.0, 0.71 * G])
    assert np.all(np.asarray(H) == 0)


# --- bending --------------------------------------------------------------------------


def test_hinge_bending_angle_rest_invariance_and_gradient():
    """A hinge folded by a known angle a: theta = a (positive for a convex ridge of an
    outward surface, as on every hinge of an icosphere); W = 0 with zero gradient at
    rest; invariant under rigid motion; gradient = central differences.
    Form of Grinspun et al., "Discrete shells", SCA 2003."""
    a = 0.4
    # triangle (x0, x1, x2) in the plane z = 0 with normal +z; the second wing bent down
    x = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -np.cos(a), -np.sin(a)]], float)
    hinges = np.array([[0, 1, 2, 3]])
    theta0, l0, A0 = bending.hinge_rest_parameters(x, hinges)
    assert theta0[0] == pytest.approx(a, rel=1e-14)
    assert l0[0] == pytest.approx(1.0) and A0[0] == pytest.approx(1.0)
    s = trimesh.creation.icosphere(subdivisions=1)
    th, _, _ = bending.hinge_rest_parameters(s.vertices, bending.interior_hinges(s.faces))
    assert len(th) == len(s.edges_unique) and np.all(th > 0)

    k = bending.hinge_bending_kernel()
    D = with_derivatives(k)
    p = np.array([0.3, theta0[0], l0[0], A0[0]])
    v, g, _ = D(x.ravel(), p)
    assert abs(float(v)) < 1e-28 and np.abs(np.asarray(g)).max() < 1e-14
    rng = np.random.default_rng(12)
    xd = x + 0.05 * rng.normal(size=x.shape)
    W = float(k(xd.ravel(), p))
    R = Rotation.random(random_state=rng).as_matrix()
    assert float(k((xd @ R.T + 3.0).ravel(), p)) == pytest.approx(W, rel=1e-12)
    gd = np.asarray(D(xd.ravel(), p)[1]).ravel()
    fd = central_fd(lambda y: float(k(y, p)), xd.ravel(), 1e-6)
    assert np.abs(gd - fd).max() < 1e-7 * max(1.0, np.abs(gd).max())


# --- cost -------------------------------------------------------------------------------

BUILDERS = [
    (hydrostatic.hydrostatic_triangle_kernel, [RHO_G]),
    (hydrostatic.submerged_volume_triangle_kernel, []),
    (hydrostatic.enclosed_volume_triangle_kernel, []),
    (lambda: gas.gas_kernel.__wrapped__("adiabatic"), None),
    (membrane.svk_triangle_kernel, None),
    (membrane.tension_field_triangle_kernel, None),
    (strap.strap_kernel, [1e5, 0.1]),
    (gravity.gravity_node_kernel, [7.0]),
    (bending.hinge_bending_kernel, [0.1, 0.0, 1.0, 1.0]),
]


@pytest.mark.parametrize("builder, p", BUILDERS, ids=lambda b: getattr(b, "__name__", ""))
def test_kernels_build_fast_and_map_over_many_elements(builder, p):
    """A fresh build (cache bypassed) of each kernel with its Hessian takes < 1 s of CPU,
    and value, gradient and Hessian mapped over 10^4 elements evaluate in < 2 s, finite
    (CPU time: what the build costs, whatever else the machine runs).
    The NLP maps these kernels over every element; docs/theory-energy.md."""
    raw = getattr(builder, "__wrapped__", builder)
    t0 = time.process_time()
    k = raw()
    D = with_derivatives.__wrapped__(k)
    assert time.process_time() - t0 < 1.0
    n = 10_000
    rng = np.random.default_rng(13)
    nx, npar = k.size1_in(0), k.size1_in(1)
    xs = rng.uniform(-1, 1, size=(nx, n))
    if k.name() in ("svk_triangle", "tension_field_triangle"):
        ps = np.vstack([xs + 0.01 * rng.normal(size=xs.shape), np.tile([[E_Y], [NU], [T]], n)])
    elif k.name().startswith("gas"):
        xs = rng.uniform(0.02, 0.03, size=(1, n))
        ps = np.tile([[2e4], [0.025], [101325.0], [1.4]], n)
    else:
        ps = np.tile(np.asarray(p, float).reshape(npar, 1), n)
    t0 = time.process_time()
    out = D.map(n)(xs, ps)
    assert time.process_time() - t0 < 2.0
    assert all(np.isfinite(np.asarray(o)).all() for o in out)
