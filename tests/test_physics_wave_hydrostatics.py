"""Hydrostatics and the drainage curve beneath a regular wave, against closed forms.

The water's pressure is rho g (zeta(X, Y) - Z) where positive (static Froude-Krylov);
the body's horizontal position is held (physics.wave, docs/waves.md).
"""

import numpy as np
import pytest

from eqsolve.geometry.primitives import box_mesh
from eqsolve.methods import drainage
from eqsolve.model.problem import Body, Environment, Hull, Problem
from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.pose import rotation
from eqsolve.physics.system import System
from eqsolve.physics.wave import Wave

RHO, G_ACC = 1025.0, 9.80665
# A box barge: length 3 m (one wave length of the head-sea tests), beam 1 m, depth
# 0.8 m, mean draft 0.35 m, KG 0.3 m: BM = B^2 / (12 T) = 0.238 m, GM = 0.113 m.
L, B, D, TM, KG = 3.0, 1.0, 0.8, 0.35, 0.3


def box_problem(wave, mesh_size=0.1):
    mesh = box_mesh((0.0, 0.0, D / 2), (L, B, D), mesh_size)  # keel at z = 0
    cg = np.array([0.0, 0.0, KG])
    mass = RHO * L * B * TM
    prob = Problem(name="box", environment=Environment(RHO, G_ACC, 101325.0),
                   body=Body(mass=mass, center_of_gravity=tuple(cg), hull=Hull(kind="mesh")),
                   wave=wave)
    return prob, System(prob, mesh, (), mass, cg, cg)


def gz_of(wave, heels, mesh_size=0.1):
    prob, system = box_problem(wave, mesh_size)
    curve = drainage.solve_curve(prob, list(heels), {}, system=system)
    assert all(s.record["converged"] for s in curve.states)
    return np.array([s.record["gz_m"] for s in curve.states]), curve


def section_by_section_gz(zeta_of_x, phi):
    """GZ of the wall-sided box in a head sea, summed section by section.

    A section at x sees a level surface at height zeta(x), so its wet part is the
    rectangle's trapezoid below the line z' = T(x) - y' tan(phi) in the body's section
    coordinates (y' from the centre line, z' from the keel), with the local draft
    T(x) = T0 + zeta(x) / cos(phi) (the surface raised by zeta, measured along the
    heeled body axis). Its area is B T, its centroid
    y_c = -tan(phi) B^2 / (12 T), z_c = T / 2 + tan(phi)^2 B^2 / (24 T)
    (the wall-sided trapezoid). The water on the section is its buoyancy rho g B T
    through the centroid (no transverse slope in a head sea), and
    M = W Y_G - rho g integral B T(x) Y_c(x) dx with Y_c = cos(phi) y_c -
    sin(phi) (z_c - KG) (Rx(phi)), Y_G = 0; the mean draft T0 = V / (B L) because
    zeta integrates to 0 over one wave length. In calm water this is the wall-sided
    formula sin(phi) (GM + BM tan^2(phi) / 2) (Principles of Naval Architecture,
    vol. I, ch. II). The x-integral is a midpoint sum of a smooth periodic function
    (exact to round-off with 20,000 sections)."""
    n = 20000
    x = (np.arange(n) + 0.5) / n * L - L / 2
    z = zeta_of_x(x)
    out = []
    for p in np.atleast_1d(phi):
        c, s, t = np.cos(p), np.sin(p), np.tan(p)
        T = TM + z / c
        yc = -t * B**2 / (12 * T)
        zc = T / 2 + t**2 * B**2 / (24 * T)
        out.append(-np.mean(T * (c * yc - s * (zc - KG))) / TM)
    return np.array(out)


def trochoid_elevation(x, H, lam, crest):
    """The Gerstner profile from its parametric form (independently of physics.wave):
    x = crest + theta / k - a sin(theta), z = a cos(theta) + k a^2 / 2, sampled finely
    in theta and interpolated (periodic)."""
    a, k = H / 2, 2 * np.pi / lam
    theta = np.linspace(-np.pi, np.pi, 400001)
    xs = theta / k - a * np.sin(theta)
    zs = a * np.cos(theta) + k * a * a / 2
    xr = (x - crest + lam / 2) % lam - lam / 2
    return np.interp(xr, xs, zs)


HEELS = [0.0, 5.0, 10.0, 15.0, 20.0]  # wall-sided: the bilge and the deck edge stay dry


@pytest.mark.parametrize("crest", [0.0, L / 2], ids=["crest amidships", "trough amidships"])
def test_a_wall_sided_box_head_sea_sine(crest):
    """(a) Head sea, lambda = L, crest or trough at the box's middle, against the
    section-by-section wall-sided formula; trim 0 and no horizontal force by symmetry."""
    H, lam = 0.2, L
    wave = Wave(H, lam, 0.0, crest, "sine")
    gz, curve = gz_of(wave, HEELS)
    exact = section_by_section_gz(
        lambda x: H / 2 * np.cos(2 * np.pi * (x - crest) / lam), np.radians(HEELS))
    np.testing.assert_allclose(gz, exact, rtol=1e-9, atol=1e-12)
    calm = np.sin(np.radians(HEELS)) * (TM / 2 + B**2 / (12 * TM) - KG
                                        + B**2 / (24 * TM) * np.tan(np.radians(HEELS))**2)
    assert np.all(gz[1:] > calm[1:])  # sum of T^2 grows: the wave adds <zeta^2>/(2 T0 cos^2)
    W = RHO * G_ACC * L * B * TM
    for s in curve.states:
        assert s.record["trim_deg"] == pytest.approx(0.0, abs=1e-9)
        assert np.allclose(s.record["wave_horizontal_force_N"], 0.0, atol=1e-12 * W)


@pytest.mark.parametrize("crest", [0.0, L / 2])
def test_a_wall_sided_box_head_sea_trochoid(crest):
    """(a) as above, the Gerstner profile (H / lambda = 1/15)."""
    H, lam = 0.2, L
    gz, _ = gz_of(Wave(H, lam, 0.0, crest, "trochoid"), HEELS)
    exact = section_by_section_gz(lambda x: trochoid_elevation(x, H, lam, crest),
                                  np.radians(HEELS))
    np.testing.assert_allclose(gz, exact, rtol=1e-7, atol=1e-10)


def test_a_coarse_mesh_still_exact():
    """Triangles of a fifth of the wave length, cut by the curved surface, still give
    the section formula: the cut triangles are integrated against the wave."""
    H, lam = 0.2, L
    wave = Wave(H, lam, 0.0, 0.0, "sine")
    gz, _ = gz_of(wave, [10.0, 20.0], mesh_size=0.6)
    exact = section_by_section_gz(lambda x: H / 2 * np.cos(2 * np.pi * x / lam),
                                  np.radians([10.0, 20.0]))
    np.testing.assert_allclose(gz, exact, rtol=1e-9)


def test_b_long_beam_sea_is_the_calm_curve_at_the_relative_heel():
    """(b) Beam sea, lambda = 1000 B, the CG where the surface is steepest
    (zeta = a sin(k Y)): over the box the surface is the plane Z = sigma Y, sigma =
    a k, tilted by alpha = atan(sigma). The pressure rho g (sigma Y - Z) is the calm
    pressure of a gravity g / cos(alpha) normal to that plane, so in the plane's frame
    Pi(h, phi) = [W d + rho g P_calm(d, phi - alpha)] / cos(alpha), d = h cos(alpha)
    the CG's height above the plane: Pi*(phi) = Pi*_calm(phi - alpha) / cos(alpha) and
    GZ(phi) = GZ_calm(phi - alpha) / cos(alpha); the holding takes the horizontal
    force -W tan(alpha) (the buoyancy is normal to the plane). The surface's curvature
    over the waterline is a relative (k B / 2)^2 / 6 = 2e-6: the tolerance."""
    lam = 1000.0
    H = lam / 10
    wave = Wave(H, lam, 90.0, lam / 4, "sine")
    alpha = np.arctan(np.pi * H / lam)
    heels = np.array([0.0, 10.0, 20.0, 25.0])
    gz, curve = gz_of(wave, heels)
    gz_calm, _ = gz_of(None, heels - np.degrees(alpha))
    np.testing.assert_allclose(gz, gz_calm / np.cos(alpha), rtol=0, atol=2e-6 * np.abs(gz_calm).max())
    W = curve.states[0].record["righting_moment_Nm"] / curve.states[0].record["gz_m"]
    for s in curve.states:
        fx, fy = s.record["wave_horizontal_force_N"]
        assert fy == pytest.approx(-W * np.tan(alpha), rel=1e-5)
        assert abs(fx) < 1e-9 * W


def test_b_free_heel_follows_the_slope():
    """With the heel free and no heeling moment the box in the long beam sea floats at
    the heel where GZ_calm(phi - alpha) = 0, phi = alpha: it lies on the slope."""
    lam = 1000.0
    wave = Wave(lam / 10, lam, 90.0, lam / 4, "sine")
    prob, system = box_problem(wave)
    out = drainage.solve_free(prob, {}, 0.0, system=system)
    rec = out.states[0].record
    assert rec["converged"] and rec["heel_free"]
    assert rec["heel_deg"] == pytest.approx(np.degrees(np.arctan(np.pi / 10)), abs=1e-3)


def test_c_zero_height_is_calm_bit_for_bit():
    """(c) A wave of height 0 is calm water: every record equal, bit for bit, but the
    wave's own field."""
    heels = [0.0, 15.0, 40.0, 70.0]
    _, calm = gz_of(None, heels)
    _, flat = gz_of(Wave(0.0, 3.0, 30.0, 0.4, "sine"), heels)
    for a, b in zip(calm.states, flat.states):
        ra = {k: v for k, v in a.record.items() if k not in ("wall_s", "timing_s")}
        rb = {k: v for k, v in b.record.items() if k not in ("wall_s", "timing_s")}
        assert ra == rb


def test_c_small_height_tends_to_calm():
    """The wave path itself (not the calm one) at a tiny height: the same hydrostatics
    to round-off plus the wave's first-order change (|dV| <= a times the waterplane)."""
    prob, system = box_problem(None)
    tri = system.hull.triangles @ rotation(0.3, 0.05).T - [0.0, 0.0, 0.3]
    calm = hs.submerged_properties(tri)
    for a in (1e-9, 1e-6):
        w = Wave(2 * a, 3.0, 20.0, 0.1, "sine")
        sub = hs.submerged_properties(tri, w)
        assert abs(sub.volume - calm.volume) <= 1.01 * a * calm.waterplane_area + 1e-15
        np.testing.assert_allclose(sub.centroid, calm.centroid, atol=20 * a + 1e-14)
        assert sub.waterplane_area == pytest.approx(calm.waterplane_area, rel=1e-6)


def box_fourier(R, centre, half, q):
    """Integral of exp(i q . r) over a box of centre c, axes the columns of R, half
    sizes half: exp(i q . c) prod_j 2 sin(q_j s_j) / q_j, q_j = q . e_j."""
    qj = R.T @ q
    f = np.where(np.abs(qj) > 1e-300, 2 * np.sin(qj * half) / np.where(qj == 0, 1, qj),
                 2 * half)
    return np.exp(1j * q @ centre) * np.prod(f)


@pytest.mark.parametrize("crest", [0.0, 0.7, 1.9])
def test_e_fully_submerged_body(crest):
    """(e) A body below the trough: its volume and centre of buoyancy, its vertical force
    and, in a head sea, its heeling moment are those of the body, whatever the crest;
    the wave shows only in the horizontal force rho g integral -grad zeta dV and in the
    potential's rho g integral zeta dV, both closed forms for a box: with
    zeta = a Re exp(i (q . r - k crest)), q = k d, the integral of zeta over the box is
    a Re[exp(-i k crest) F(q)] (box_fourier) and that of grad zeta a Re[i q exp(-i k
    crest) F(q)]."""
    H, lam, beta = 0.2, 2.5, 35.0
    wave = Wave(H, lam, beta, crest, "sine")
    Rb = rotation(0.4, 0.2)
    size = np.array([L, B, D])
    centre = np.array([0.1, -0.2, -1.0])
    _, system = box_problem(None, mesh_size=0.2)
    body = system.hull.triangles - [0.0, 0.0, D / 2]  # centred on the origin
    tri = body @ Rb.T + centre
    sub = hs.submerged_properties(tri, wave)
    V = L * B * D
    assert sub.volume == pytest.approx(V, rel=1e-12)
    np.testing.assert_allclose(sub.centroid, centre, atol=1e-12)
    k = 2 * np.pi / lam
    q = k * np.array([np.cos(np.radians(beta)), np.sin(np.radians(beta)), 0.0])
    Fq = box_fourier(Rb, centre, size / 2, q)
    int_zeta = H / 2 * np.real(np.exp(-1j * k * crest) * Fq)
    int_grad = H / 2 * np.real(1j * q * np.exp(-1j * k * crest) * Fq)
    # potential / (rho g) = integral of (zeta - Z) dV
    assert sub.potential_per_rho_g == pytest.approx(int_zeta - centre[2] * V, rel=1e-12)
    F, M = hs.hydrostatic_force_and_moment(tri, RHO, G_ACC, [0.0, 0.0, 0.0], wave)
    np.testing.assert_allclose(F, RHO * G_ACC * np.array([-int_grad[0], -int_grad[1], V]),
                               rtol=1e-11, atol=1e-9)
    head = Wave(H, lam, 0.0, crest, "sine")
    _, Mh = hs.hydrostatic_force_and_moment(tri, RHO, G_ACC, [0.0, 0.0, 0.0], head)
    assert Mh[0] == pytest.approx(RHO * G_ACC * V * centre[1], rel=1e-11)
