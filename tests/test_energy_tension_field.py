"""The smoothed tension-field membrane (eqsolve.energy.tension_field) against physics.

Relaxed energy of Pipkin (IMA J. Appl. Math. 36, 1986) and Steigmann (Proc. R. Soc.
Lond. A 429, 1990), smoothed with a width eps in strain (docs/tension-field.md):
compression carries no stress, biaxial tension is SVK, uniaxial tension with any
lateral contraction beyond Poisson's is the 1D bar; gradients and Hessians against
central differences; C2 where the unsmoothed energy is only C1; the inflated cylinder
in bending (Stein and Hedgepeth 1961; Comer and Levy 1963) wrinkles at p pi R^3 / 2
and approaches collapse at p pi R^3, where SVK keeps stiffening.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from eqsolve.energy import membrane
from eqsolve.energy import tension_field as tf
from eqsolve.energy.common import with_derivatives
from generic import BARGE, barge_problem

E_Y, NU, T, EPS = 2.0e8, 0.3, 0.002, 1e-5
A, B = 0.3, 0.2  # strip (right triangle legs), m
X0 = np.array([[0, 0, 0], [A, 0, 0], [0, B, 0]], float)
P_TF = np.r_[X0.ravel(), E_Y, NU, T, EPS]
P_SVK = np.r_[X0.ravel(), E_Y, NU, T]
A0 = A * B / 2
KERNEL = tf.tension_field_kernel()
D_TF = with_derivatives(KERNEL)
D_SVK = with_derivatives(membrane.svk_triangle_kernel())


def stretched(l1, l2, shear=0.0, Q=None):
    """Current vertices of the reference triangle under F = [[l1, shear], [0, l2]] (in
    its plane), then turned by Q; principal stretches l1, l2 when shear = 0."""
    Fm = np.array([[l1, shear, 0], [0, l2, 0], [0, 0, 1.0]])
    X = X0 @ Fm.T
    return X if Q is None else X @ Q.T + np.array([0.3, -1.0, 2.0])


def evaluate(D, X, p):
    v, g, H = D(np.asarray(X).ravel(), p)
    return float(v), np.asarray(g).ravel(), np.asarray(H)


def green(l):
    return (l * l - 1) / 2


def central_fd(fun, x, h):
    x = np.asarray(x, float)
    return np.array([(fun(x + h * e) - fun(x - h * e)) / (2 * h) for e in np.eye(len(x))])


# --- the three states ------------------------------------------------------------


@pytest.mark.parametrize("l1, l2", [(1.0, 0.99), (0.99, 0.97), (0.995, 0.995), (0.9, 1.0)],
                         ids=["uniaxial-lateral-free", "biaxial", "equibiaxial", "strip"])
def test_compression_carries_no_stress(l1, l2):
    """A strip compressed (no principal strain above 0) is slack: the energy is below
    the blend's E eps^2 A0 t and the nodal forces below E eps t times the edge length,
    while SVK, which carries the compression, has energy ~ E e^2 A0 t and forces
    ~ E |e| t b. Also rotated into a random plane (the energy sees only C)."""
    Q = Rotation.random(random_state=np.random.default_rng(3)).as_matrix()
    X = stretched(l1, l2, Q=Q)
    w, g, H = evaluate(D_TF, X, P_TF)
    ws, gs, _ = evaluate(D_SVK, X, P_SVK)
    e_max = abs(green(min(l1, l2)))
    assert ws > 0.1 * E_Y * e_max**2 * A0 * T  # SVK does carry it
    assert 0 <= w <= E_Y * EPS**2 * A0 * T
    assert np.abs(g).max() <= E_Y * EPS * T * max(A, B)
    assert np.abs(g).max() < 1e-2 * np.abs(gs).max()
    assert np.isfinite(H).all()


def strip_stresses(ex, ey, eps):
    """(S_x, S_y) in Pa, 2nd Piola-Kirchhoff, of a rectangular strip (two triangles) at
    Green strains ex along x and ey across, from the nodal forces on its edges."""
    L, b = 0.5, 0.1
    V0 = np.array([[0, 0, 0], [L, 0, 0], [L, b, 0], [0, b, 0]], float)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    l1, l2 = np.sqrt(1 + 2 * ex), np.sqrt(1 + 2 * ey)
    _, f = tf.tension_field_energy_and_forces(V0 * [l1, l2, 1.0], faces, V0, E_Y, NU, T, eps)
    return -f[[1, 2], 0].sum() / (T * b * l1), -f[[2, 3], 1].sum() / (T * L * l2)


def test_compressed_strip_residual_stress_converges_with_the_width():
    """A strip shortened by 0.1 % along x, its width held (ey = 0): SVK's stresses are
    S_x = -E/(1 - nu^2) 1e-3 = -220 kPa, S_y = nu S_x; the relaxed energy's are 0
    (slack: e1 = 0). The smoothed energy leaves S_x >= 0 (no compression at all) below
    0.4 E eps (eps/|ex|)^2, and across the strip, where the strain is exactly 0,
    S_y = E sp(0) sp'(0) = E eps ln(2)/2 to O(eps/|ex|): the residual stress is linear
    in eps (702 Pa at eps = 1e-5, E = 200 MPa, against SVK's 220 kPa of compression)
    and goes to 0 with it (docs/tension-field.md)."""
    ex = -1e-3
    for eps in (1e-4, 1e-5, 1e-6, 1e-7):
        sx, sy = strip_stresses(ex, 0.0, eps)
        assert 0 <= sx < 0.4 * E_Y * eps * (eps / ex) ** 2
        # rho rounds e1 up by ~eps^2/(2 |ex|/2) and the softplus slope with it: O(eps/|ex|)
        assert sy == pytest.approx(E_Y * eps * np.log(2) / 2, rel=2 * eps / abs(ex))
    # with any lateral shortening too, both vanish exponentially
    sx, sy = strip_stresses(ex, -1e-4, 1e-5)
    assert abs(sx) < 1e-6 * E_Y * 1e-5 and abs(sy) < 1e-6 * E_Y * 1e-5


def test_biaxial_tension_equals_svk():
    """Both principal stresses > 0 by many eps: the stress is SVK's exactly (the rounded
    eigenvalues enter SVK's quadratic form in (tr E, r^2) affinely) and the energy is
    SVK's plus the stated constant A0 t E eps^2/(1 + nu); gradient and Hessian to
    round-off, also sheared and in a random plane."""
    Q = Rotation.random(random_state=np.random.default_rng(4)).as_matrix()
    for X in (stretched(1.02, 1.01), stretched(1.01, 1.03, 0.004, Q), stretched(1.003, 1.002)):
        w, g, H = evaluate(D_TF, X, P_TF)
        ws, gs, Hs = evaluate(D_SVK, X, P_SVK)
        assert w == pytest.approx(ws + A0 * T * E_Y * EPS**2 / (1 + NU), rel=1e-12)
        assert np.abs(g - gs).max() < 1e-9 * np.abs(gs).max()
        assert np.abs(H - Hs).max() < 1e-9 * np.abs(Hs).max()


@pytest.mark.parametrize("l2", [0.97, 0.99, 0.996])
def test_uniaxial_tension_with_lateral_contraction_is_the_bar(l2):
    """Stretched by l1 with a lateral contraction beyond Poisson's (e2 < -nu e1), the
    strip wrinkles and is a 1D bar: energy E t b L e1^2 / 2 (the uniaxial strain energy,
    Timoshenko and Goodier, Theory of Elasticity, section 95; the wrinkled branch of
    Pipkin 1986) whatever l2, the pull on the loaded edge E t b e1 l1 (1st Piola-Kirchhoff
    stress l1 S1 over the reference width b) and no lateral force. Accuracy
    (eps/e1)^2/(1 + nu) (docs/tension-field.md). SVK carries the lateral compression."""
    # a rectangular strip of two triangles, L along x, b along y
    L, b = 0.5, 0.1
    V0 = np.array([[0, 0, 0], [L, 0, 0], [L, b, 0], [0, b, 0]], float)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    l1 = 1.01
    e1 = green(l1)
    assert green(l2) < -NU * e1
    V = V0 * [l1, l2, 1.0]
    W, f = tf.tension_field_energy_and_forces(V, faces, V0, E_Y, NU, T, EPS)
    bound = (EPS / e1) ** 2 / (1 + NU)
    assert W == pytest.approx(E_Y * T * b * L * e1**2 / 2, rel=3 * bound + 1e-12)
    pull = E_Y * T * b * e1 * l1
    assert -f[[1, 2], 0].sum() == pytest.approx(pull, rel=3 * bound + 1e-12)
    assert np.abs(f[:, 1]).max() < 10 * bound * pull
    Ws = membrane.svk_energy(V, faces, V0, E_Y, NU, T)
    assert Ws > W * (1 + 0.1 * (green(l2) + NU * e1) ** 2 / e1**2)
    # the kernel is the same function as the numpy version
    wk = sum(float(KERNEL(V[fc].ravel(), np.r_[V0[fc].ravel(), E_Y, NU, T, EPS]))
             for fc in faces)
    assert wk == pytest.approx(W, rel=1e-13)


def test_wrinkled_accuracy_matches_the_stated_bound():
    """The rounded eigenvalue over-estimates e1 by sqrt(r^2 + eps^2) - r <= eps^2/(2r):
    the stress error of a wrinkled state at e1 = 10 eps lies within the stated
    (eps/e1)^2/(1 + nu) and is not far below it (the bound is the actual size)."""
    for e1 in (10 * EPS, 30 * EPS):
        l1 = np.sqrt(1 + 2 * e1)
        l2 = np.sqrt(1 - 2 * 2 * e1)  # e2 = -2 e1, deep in the wrinkled branch
        X = stretched(l1, l2)
        _, g, _ = evaluate(D_TF, X, P_TF)
        # exact: only S1 = E e1 along x; the x-force on vertex 2 is A0 t l1 S1 / A
        exact = A0 * T * l1 * E_Y * e1 / A
        err = abs(g[3] - exact) / exact
        bound = (EPS / e1) ** 2 / (1 + NU)
        assert 0.2 * bound < err < 1.5 * bound


def test_wrinkle_state_classification():
    """The exact criteria: taut, wrinkled (e1 > 0 > e2 + nu e1), slack (e1 <= 0)."""
    faces = np.array([[0, 1, 2]])
    got = [int(tf.wrinkle_state(stretched(l1, l2), faces, X0, NU)[0])
           for l1, l2 in [(1.02, 1.01), (1.02, 0.99), (0.98, 0.97)]]
    assert got == [tf.TAUT, tf.WRINKLED, tf.SLACK]


def test_rest_state_residual_tension():
    """At the reference (E = 0, equal principal strains: the cone of the unsmoothed
    energy) value, gradient and Hessian are finite, and the nodal forces are those of
    the stated isotropic residual stress s0 = rest_tension(nu) E eps:
    f_a = -A0 t s0 grad N_a (F = I)."""
    w, g, H = evaluate(D_TF, X0, P_TF)
    assert np.isfinite(H).all() and w > 0
    s0 = tf.rest_tension(NU) * E_Y * EPS
    Dinv = np.array([[1 / A, 0], [0, 1 / B]])  # right triangle
    gradN = np.vstack([-Dinv.sum(axis=0), Dinv])  # rows: grad N_1, N_2, N_3 (in x, y)
    expected = (A0 * T * s0 * gradN)  # dW/dx_a = A0 t S grad N_a
    assert g.reshape(3, 3)[:, :2] == pytest.approx(expected, rel=1e-9)
    assert tf.rest_tension(0.3) == pytest.approx(0.5756, abs=1e-4)


def test_rigid_motion_invariance_and_numpy_matches_kernel():
    """Energy is a function of C only; the numpy energy and forces equal the kernel's
    value and minus its gradient on a random mesh of states in all three regimes."""
    rng = np.random.default_rng(5)
    X = stretched(1.03, 0.98, 0.01)
    Q = Rotation.random(random_state=rng).as_matrix()
    w = float(KERNEL(X.ravel(), P_TF))
    assert float(KERNEL((X @ Q.T + 1.0).ravel(), P_TF)) == pytest.approx(w, rel=1e-12)
    V0 = rng.uniform(size=(30, 3))
    faces = np.array([rng.choice(30, 3, replace=False) for _ in range(40)])
    V = V0 * (1 + rng.normal(scale=0.01, size=V0.shape)) @ Q.T
    W, f = tf.tension_field_energy_and_forces(V, faces, V0, E_Y, NU, T, EPS)
    states = tf.wrinkle_state(V, faces, V0, NU)
    assert {tf.TAUT, tf.WRINKLED, tf.SLACK} <= set(states.tolist())
    m = len(faces)
    ps = np.vstack([V0[faces].reshape(m, 9).T, np.tile([[E_Y], [NU], [T], [EPS]], m)])
    v, g, _ = D_TF.map(m)(V[faces].reshape(m, 9).T, ps)
    assert W == pytest.approx(float(np.sum(np.asarray(v))), rel=1e-12)
    gk = np.zeros_like(V)
    np.add.at(gk, faces.ravel(), np.asarray(g).T.reshape(-1, 3))
    assert np.abs(f + gk).max() < 1e-10 * np.abs(gk).max()


# --- derivatives and smoothness -----------------------------------------------------

STATES = {
    "taut": stretched(1.02, 1.01, 0.003),
    "wrinkled": stretched(1.02, 0.985, 0.004),
    "slack": stretched(0.99, 0.98, 0.002),
    "near-wrinkling-switch": stretched(1.02, np.sqrt(1 - 2 * NU * green(1.02)) + 2e-6),
    "near-slack-switch": stretched(1 + 1e-5, 0.99),
    "equal-principal": stretched(1.01, 1.01),
    "rest": X0,
}


@pytest.mark.parametrize("name", STATES)
def test_gradient_and_hessian_against_central_differences(name):
    """Kernel gradient (reverse mode) = central differences of the value; Hessian
    (with_derivatives, ca.hessian) = central differences of the gradient, including at
    the switches and the equal-principal-strain states that are the unsmoothed
    energy's kinks. Steps of 1e-3 eps times the size keep the FD error small against
    the blend's scale."""
    X = STATES[name].ravel()
    w, g, H = evaluate(D_TF, X, P_TF)
    h = 1e-3 * EPS * A
    fd = central_fd(lambda y: float(KERNEL(y, P_TF)), X, h)
    gscale = E_Y * T * A0 / A * max(abs(green(1.02)), EPS)
    assert np.abs(g - fd).max() < 1e-4 * gscale
    Hfd = np.array([(np.asarray(D_TF(X + h * e, P_TF)[1]).ravel()
                     - np.asarray(D_TF(X - h * e, P_TF)[1]).ravel()) / (2 * h)
                    for e in np.eye(9)])
    Hscale = E_Y * T * A0 / A**2
    assert np.abs(H - H.T).max() < 1e-12 * Hscale
    assert np.abs(H - Hfd).max() < 1e-5 * Hscale


@pytest.mark.parametrize("eps", [1e-3, 1e-5, 1e-8])
def test_hessian_stays_of_svk_size_whatever_the_width(eps):
    """The Hessian is bounded by 1.3 times SVK's at the same state (stated:
    d2 sp(z)^2/dz2 <= 2.09, the cone's curvature times a stress ~ E rho), for widths of
    1e-3 to 1e-8 and states on and near the switches: no 1/eps stiffness for IPOPT."""
    p = np.r_[X0.ravel(), E_Y, NU, T, eps]
    rng = np.random.default_rng(6)
    e1 = 50 * eps
    worst = 0.0
    for _ in range(200):
        l1 = np.sqrt(1 + 2 * e1 * rng.uniform(-2, 2))
        l2 = np.sqrt(1 + 2 * e1 * rng.uniform(-2, 2))
        X = stretched(l1, l2, e1 * rng.normal())
        H = np.asarray(D_TF(X.ravel(), p)[2])
        Hs = np.asarray(D_SVK(X.ravel(), P_SVK)[2])
        worst = max(worst, np.linalg.norm(H, 2) / np.linalg.norm(Hs, 2))
    assert worst < 1.3


def _hessian_jump(D, p, l2s):
    """Largest change of the Hessian between neighbouring states along l2, over the
    Hessian's size: a C2 energy gives ~ the step over its scale, a C1 one O(1)."""
    Hs = [np.asarray(D(stretched(1.02, l2).ravel(), p)[2]) for l2 in l2s]
    scale = max(np.abs(H).max() for H in Hs)
    return max(np.abs(b - a).max() for a, b in zip(Hs, Hs[1:])) / scale


def test_c2_across_the_wrinkling_switch_where_the_unsmoothed_energy_is_c1():
    """Along l2 through the taut/wrinkled switch (e2 = -nu e1) with steps of eps/50 in
    strain, the smoothed Hessian changes by less than 5 % between steps; the unsmoothed
    relaxed energy (energy.membrane.tension_field_triangle_kernel) jumps by O(1) there
    (which is what makes this test able to fail)."""
    l2c = np.sqrt(1 - 2 * NU * green(1.02))
    l2s = l2c + (EPS / 50) * np.arange(-200, 201)
    smooth = _hessian_jump(D_TF, P_TF, l2s)
    kinked = _hessian_jump(with_derivatives(membrane.tension_field_triangle_kernel()), P_SVK, l2s)
    assert smooth < 0.05
    assert kinked > 0.3


def test_kernel_builds_fast_and_maps_over_many_elements():
    """Fresh build with its Hessian < 1 s; value, gradient, Hessian over 10^4 random
    elements < 2 s and finite (overflow-free softplus, no guard needed); CPU time, what
    the build costs whatever else the machine runs."""
    t0 = time.process_time()
    k = tf.tension_field_kernel.__wrapped__()
    D = with_derivatives.__wrapped__(k)
    assert time.process_time() - t0 < 1.0
    n = 10_000
    rng = np.random.default_rng(13)
    xs = rng.uniform(-1, 1, size=(9, n))
    ps = np.vstack([xs + 0.01 * rng.normal(size=xs.shape), np.tile([[E_Y], [NU], [T], [EPS]], n)])
    t0 = time.process_time()
    out = D.map(n)(xs, ps)
    assert time.process_time() - t0 < 2.0
    assert all(np.isfinite(np.asarray(o)).all() for o in out)


# --- inflated cylinder in bending ---------------------------------------------------------


def _load_beam_script():
    path = Path(__file__).resolve().parents[1] / "scripts" / "inflated_beam.py"
    spec = importlib.util.spec_from_file_location("inflated_beam", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("inflated_beam", mod)  # its dataclass looks itself up there
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def beams():
    """Tension-field and SVK tubes, R = 1 m, L = 3 m, E t = 1e7 N/m, p = 1e4 Pa (hoop
    strain 1e-3), eps = 1e-5, mesh 24 x 8 (the figure's script uses 32 x 12)."""
    mod = _load_beam_script()
    kw = dict(R=1.0, L=3.0, n_c=24, n_a=8, E=1e10, nu=0.3, t=1e-3, p=1e4)
    return mod, mod.InflatedBeam(**kw, eps=1e-5), mod.InflatedBeam(**kw, membrane="svk")


def comer_levy_moment(kappa_over_kappa_w):
    """M / (p pi R^3) of the partly wrinkled tube at curvature kappa (Comer and Levy,
    AIAA J. 1, 1963): taut arc |phi| < a with sin a - a cos a = pi kappa_w / kappa."""
    a = brentq(lambda a: np.sin(a) - a * np.cos(a) - np.pi / kappa_over_kappa_w, 1e-9, np.pi)
    return (a - np.sin(a) * np.cos(a)) / (2 * (np.sin(a) - a * np.cos(a)))


def test_inflated_beam_wrinkles_at_half_the_collapse_moment(beams):
    """Below onset both membranes give the same moment, on the beam line
    M = E t pi R^3 theta/L within the mesh's 1.5 % (CST in-plane bending stiffness of
    the walls, 0.8 % at 32 x 12, docs/tension-field.md); the first face wrinkles
    (exact criterion) at M = p pi R^3 / 2 within 1 % (Stein and Hedgepeth 1961), found
    by bisection on the end rotation."""
    _, tfb, svb = beams
    th_w = tfb.L * tfb.p / (2 * tfb.E * tfb.t)
    a, b = tfb.solve(0.5 * th_w), svb.solve(0.5 * th_w)
    assert a.success and b.success and a.wrinkled_fraction == 0.0
    assert a.moment == pytest.approx(b.moment, rel=1e-3)
    assert a.moment == pytest.approx(tfb.linear_moment(a.theta), rel=0.015)
    lo, hi, x = 0.8, 1.2, a.x
    assert tfb.solve(hi * th_w, x).wrinkled_fraction > 0
    for _ in range(7):
        mid = (lo + hi) / 2
        s = tfb.solve(mid * th_w, x)
        assert s.success
        if s.wrinkled_fraction > 0:
            hi = mid
        else:
            lo, x, m_lo = mid, s.x, s.moment
    assert hi - lo < 0.004
    assert m_lo == pytest.approx(tfb.wrinkling_moment, rel=0.01)


def test_inflated_beam_approaches_collapse_while_svk_keeps_stiffening(beams):
    """Past onset the tension-field moment follows Comer and Levy's partly wrinkled
    beam (M/(p pi R^3) 0.705, 0.818, 0.914 at 2, 4 and 12 times the onset curvature)
    within 1.5 %, rises monotonically and stays below p pi R^3, reaching 0.9 p pi R^3;
    the wrinkled part of the surface matches the analytic 1 - a/pi within a face row.
    SVK stays on its straight line (within 2 %) to 4 times the collapse moment."""
    _, tfb, svb = beams
    th_w = tfb.L * tfb.p / (2 * tfb.E * tfb.t)
    ks = [1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0]
    c_tf = tfb.curve([k * th_w for k in ks])
    Mc = tfb.collapse_moment
    ms = [s.moment / Mc for s in c_tf]
    assert all(s.success for s in c_tf)
    assert all(b > a for a, b in zip(ms, ms[1:])) and ms[-1] < 1.0 and ms[-1] > 0.9
    for k, m, s in zip(ks, ms, c_tf):
        assert m == pytest.approx(comer_levy_moment(k), rel=0.015)
        a = brentq(lambda a: np.sin(a) - a * np.cos(a) - np.pi / k, 1e-9, np.pi)
        assert abs(s.wrinkled_fraction - (1 - a / np.pi)) < 2.0 / tfb.n_c
    c_sv = svb.curve([k * th_w for k in (2.0, 4.0, 8.0)])
    for s in c_sv:
        assert s.success
        assert s.moment == pytest.approx(svb.linear_moment(s.theta), rel=0.02)
    assert c_sv[-1].moment > 3.9 * Mc


def test_inflated_sphere_grows_as_membrane_theory():
    """The sealed sphere of test_nlp's SVK check (here 162 nodes), with the tension-field
    membrane: taut everywhere (equibiaxial tension), so it must grow by
    dR = p R^2 (1 - nu) / (2 E t) (thin-shell membrane theory; Timoshenko and
    Woinowsky-Krieger, Theory of Plates and Shells, ch. 14), p the final gauge pressure
    of the isothermal gas, within 1 % (0.37 % on this mesh), and as SVK's sphere to
    1e-8 (its stress is SVK's there; eps = 1 % of the hoop strain)."""
    import trimesh

    from eqsolve.energy.gas import gas_kernel
    from eqsolve.energy.hydrostatic import enclosed_volume_triangle_kernel

    R, E, nu, t, p0, patm = 0.5, 2.0e8, 0.3, 0.001, 20000.0, 101325.0
    eps = 0.01 * p0 * R / (2 * E * t)
    s = trimesh.creation.icosphere(subdivisions=2, radius=R)
    X0, faces = np.asarray(s.vertices), np.asarray(s.faces)
    V0 = float(np.einsum("ij,ij->i", X0[faces[:, 0]],
                         np.cross(X0[faces[:, 1]], X0[faces[:, 2]])).sum() / 6)
    scale = 1e-3
    u = ca.SX.sym("u", X0.size)
    X = ca.reshape(ca.DM(X0.T) + scale * ca.reshape(u, 3, -1), -1, 1)
    vol = enclosed_volume_triangle_kernel()
    grows = {}
    for name, kern, mat in (("tf", KERNEL, [E, nu, t, eps]),
                            ("svk", membrane.svk_triangle_kernel(), [E, nu, t])):
        W, V = 0, 0
        for f in faces:
            xt = ca.vertcat(*[X[3 * a: 3 * a + 3] for a in f])
            W += kern(xt, ca.DM(np.r_[X0[f].ravel(), mat]))
            V += vol(xt, ca.DM(0, 1))
        # the volume as its own unknown v = V/V0 (as in the NLP): the gas term of
        # Vol(u) itself would make the Hessian dense
        v = ca.SX.sym("v")
        Pi = W + gas_kernel()(V0 * v, ca.DM([p0, V0, patm, 1.4]))
        pins = [0, 1, 2, 4, 5, 8]  # node 0 fully, two coordinates of node 1, one of node 2
        S = ca.nlpsol("sphere", "ipopt",
                      {"x": ca.vertcat(u, v), "f": Pi / (p0 * V0),
                       "g": ca.vertcat(V / V0 - v, u[pins])},
                      {"ipopt.print_level": 0, "print_time": 0, "ipopt.tol": 1e-12,
                       "ipopt.sb": "yes"})
        r = S(x0=np.r_[np.zeros(X0.size), 1.0], lbg=0, ubg=0)
        assert S.stats()["success"]
        Vf = V0 * float(r["x"][-1])
        pg = (p0 + patm) * V0 / Vf - patm
        R0 = (3 * V0 / (4 * np.pi)) ** (1 / 3)
        dR = (3 * Vf / (4 * np.pi)) ** (1 / 3) - R0
        assert dR == pytest.approx(pg * R0**2 * (1 - nu) / (2 * E * t), rel=0.01)
        grows[name] = dR
    assert grows["tf"] == pytest.approx(grows["svk"], rel=1e-8)


# ---------------------------------------------------------------- the per-bag option


def _barge_text(membrane_line: str) -> str:
    """The test barge with `membrane_line` added to its first bag table (both bags when
    it names no bag)."""
    text = BARGE.read_text()
    return text.replace('thickness = 0.001\n', f'thickness = 0.001\n{membrane_line}\n')


def test_a_bad_membrane_value_is_an_input_error_naming_the_field(tmp_path):
    from eqsolve.errors import InputError
    from eqsolve.model.loader import load_problem

    f = tmp_path / "bad.toml"
    f.write_text(_barge_text('membrane = "wrinkly"'))
    with pytest.raises(InputError) as err:
        load_problem(f)
    assert "bag[0].membrane" in str(err.value) and "tension-field" in str(err.value)
    f.write_text(_barge_text('membrane = "tension-field"\ntension_field_width = -1.0'))
    with pytest.raises(InputError) as err:
        load_problem(f)
    assert "bag[0].tension_field_width" in str(err.value)
    f.write_text(_barge_text('membrane = "tension-field"'))
    prob = load_problem(f)
    assert [b.membrane for b in prob.bags] == ["tension-field"] * 2
    bag = prob.bags[0]
    # the default width: 1 % of the design hoop strain p R / (E t)
    assert bag.membrane_width == pytest.approx(0.01 * 2e4 * 0.2 / (1e9 * 1e-3), rel=1e-12)


def test_relax_refuses_the_tension_field_membrane(tmp_path):
    from eqsolve.errors import InputError
    from eqsolve.methods.relax import api as relax
    from eqsolve.model.loader import load_problem

    f = tmp_path / "tf.toml"
    f.write_text(_barge_text('membrane = "tension-field"'))
    with pytest.raises(InputError) as err:
        relax.solve_curve(load_problem(f), [0.0])
    assert "bag[0].membrane" in str(err.value)


def test_barge_with_tension_field_equals_svk_while_taut_and_differs_when_it_wrinkles(tmp_path):
    """The test barge: at 10 deg its skins are taut (the gas keeps both principal
    stresses positive), so the tension-field energy gives SVK's M to the cost of its
    smoothing (docs/tension-field.md, taut: the stress within eps e^(-z/eps)); at 20 deg
    the bag pressed on the hull wrinkles, where SVK's compressive stiffness props it up
    (measured: M 743.4 N m against SVK's 757.7)."""
    from eqsolve.methods.nlp import api as nlp
    from eqsolve.model.loader import load_problem

    f = tmp_path / "tf.toml"
    f.write_text(_barge_text('membrane = "tension-field"'))
    heels = [0.0, 10.0, 20.0]
    M = {}
    for name, prob in (("svk", barge_problem()), ("tf", load_problem(f))):
        curve = nlp.solve_curve(prob, heels, {"sensitivity": False})
        assert all(s.record["converged"] for s in curve.states)
        M[name] = np.array([s.record["righting_moment_Nm"] for s in curve.states])
    assert M["tf"][1] == pytest.approx(M["svk"][1], rel=1e-4)
    assert abs(M["tf"][2] - M["svk"][2]) > 1e-2 * abs(M["svk"][2])
    assert M["tf"][2] < M["svk"][2]  # no compressive stiffness: softer
