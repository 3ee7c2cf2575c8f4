"""The body held at its heading beneath a wave (physics.wave, "The body's heading").

The pose of calm water Rx(heel) Ry(trim) also turns the body's x axis about the
vertical; beneath a wave the body is held at its heading, its attitude
Rz(-alpha) Rx(heel) Ry(trim), and the wave is turned instead (Wave.in_pose).
"""

import numpy as np
import pytest

from eqsolve.geometry.primitives import box_mesh
from eqsolve.methods import drainage
from eqsolve.model.problem import Body, Environment, Hull, Problem
from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.pose import rotation
from eqsolve.physics.system import System
from eqsolve.physics.wave import Wave, heading_frame, heading_yaw, held_heading_moments

RHO, G_ACC = 1025.0, 9.80665
L, B, D = 2.0, 0.8, 0.5


def box_triangles(mesh_size=0.1):
    return box_mesh((0.0, 0.0, 0.0), (L, B, D), mesh_size).triangles


def held_attitude(heel, trim):
    """The held body's rotation built from its definition, independently of pose and
    physics.wave: its x axis in the world xz plane at the pitch p of the calm pose's x
    axis (sin p = cos(heel) sin(trim), the z of Rx(heel) Ry(trim) x), its y axis at the
    heel's inclination (z = sin(heel), as Rx(heel) Ry(trim) y = (0, cos heel, sin heel))
    and perpendicular to x; z = x cross y."""
    p = np.arcsin(np.cos(heel) * np.sin(trim))
    ex = np.array([np.cos(p), 0.0, -np.sin(p)])
    sh = np.sin(heel)
    yx = sh * np.tan(p)
    ey = np.array([yx, np.sqrt(1.0 - sh * sh - yx * yx), sh])
    return np.column_stack([ex, ey, np.cross(ex, ey)])


POSES = [(0.3, 0.2), (1.2, 0.4), (1.4, -0.9), (-0.8, 0.5)]


@pytest.mark.parametrize("heel, trim", POSES)
def test_the_turned_wave_is_the_held_body(heel, trim):
    """The calm pose beneath the turned wave integrates as the held body beneath the
    wave itself: volume, centre of buoyancy (turned), potential, force (in the frame
    of the body's heading) to round-off, in an oblique short wave that cuts the box."""
    wave = Wave(0.3, 2.5, 60.0, 0.4, "sine")
    tri = box_triangles()
    Rh = held_attitude(heel, trim)
    Ra = rotation(heel, trim)
    a = heading_yaw(heel, trim)
    Rz = np.array([[np.cos(a), np.sin(a), 0.0], [-np.sin(a), np.cos(a), 0.0], [0, 0, 1.0]])
    np.testing.assert_allclose(Rh, Rz @ Ra, atol=1e-14)  # Rz(-alpha) Rx Ry
    held = hs.submerged_properties(tri @ Rh.T, wave)
    posed = hs.submerged_properties(tri @ Ra.T, wave.in_pose(heel, trim))
    assert 0.05 < held.volume / (L * B * D) < 0.95  # cut by the surface
    assert posed.volume == pytest.approx(held.volume, rel=1e-12)
    assert posed.potential_per_rho_g == pytest.approx(held.potential_per_rho_g, rel=1e-12)
    np.testing.assert_allclose(Rz @ posed.centroid, held.centroid, atol=1e-12)
    Fh, _ = hs.hydrostatic_force_and_moment(tri @ Rh.T, RHO, G_ACC, [0, 0, 0], wave)
    Fa, _ = hs.hydrostatic_force_and_moment(tri @ Ra.T, RHO, G_ACC, [0, 0, 0],
                                            wave.in_pose(heel, trim))
    np.testing.assert_allclose(heading_frame(heel, trim, Fa), Fh[:2], atol=1e-9 * Fh[2])
    # the calm pose beneath the wave itself is another body: the test can tell
    other = hs.submerged_properties(tri @ Ra.T, wave)
    assert abs(other.potential_per_rho_g - held.potential_per_rho_g) > 1e-4 * abs(
        held.potential_per_rho_g)


def test_trim_is_nothing_at_90_deg_heel_in_a_wave():
    """At heel 90 deg the calm pose's trim is a turn about the vertical; the held body
    does not turn, so the potential does not depend on the trim in a wave either (the
    methods hold trim at 0 there, as in calm water)."""
    wave = Wave(0.3, 2.5, 90.0, 0.4, "sine")
    tri = box_triangles() - [0.0, 0.0, 0.1]
    h = np.pi / 2
    pots = [hs.submerged_properties(tri @ rotation(h, t).T, wave.in_pose(h, t))
            .potential_per_rho_g for t in (0.0, 0.3, 1.0)]
    np.testing.assert_allclose(pots, pots[0], rtol=1e-12)
    turned = hs.submerged_properties(tri @ rotation(h, 0.3).T, wave).potential_per_rho_g
    assert abs(turned - pots[0]) > 1e-3 * abs(pots[0])


def potential(tri, cg, heel, trim, h, wave, W):
    """Pi (J) of the rigid box held at its heading: W Z_G + rho g times the integral of
    the depth zeta - Z over the submerged volume (docs/waves.md)."""
    R = held_attitude(heel, trim)
    X = (tri - cg) @ R.T + [0.0, 0.0, h]
    return W * h + RHO * G_ACC * hs.submerged_properties(X, wave).potential_per_rho_g


def test_held_moments_are_the_potential_derivatives():
    """held_heading_moments: dPi/dheel and dPi/dtrim of the held body from the moment of
    water and gravity about the CG point, against central differences (step 1e-4 rad,
    truncation ~1e-8 relative) of the potential of the independently built attitude, at
    a high heel and trim in an oblique wave where the yaw moment's share is large."""
    wave = Wave(0.3, 2.5, 60.0, 0.4, "sine")
    tri = box_triangles(0.05)
    cg = np.array([0.3, 0.05, 0.05])
    heel, trim, h = 1.1, 0.5, 0.05
    W = 0.5 * RHO * G_ACC * L * B * D
    Ra = rotation(heel, trim)
    X = (tri - cg) @ Ra.T + [0.0, 0.0, h]
    # the CG is the point the moment is taken about: gravity adds none
    _, T = hs.hydrostatic_force_and_moment(X, RHO, G_ACC, [0.0, 0.0, h],
                                           wave.in_pose(heel, trim))
    d_heel, d_trim = held_heading_moments(heel, trim, T)
    e = 1e-4
    fd_heel = (potential(tri, cg, heel + e, trim, h, wave, W)
               - potential(tri, cg, heel - e, trim, h, wave, W)) / (2 * e)
    fd_trim = (potential(tri, cg, heel, trim + e, h, wave, W)
               - potential(tri, cg, heel, trim - e, h, wave, W)) / (2 * e)
    scale = abs(T).max()
    assert d_heel == pytest.approx(fd_heel, abs=1e-6 * scale)
    assert d_trim == pytest.approx(fd_trim, abs=1e-6 * scale)
    # without the yaw moment's share both would be off by far more than the tolerance
    assert abs(-T[0] - fd_heel) > 1e-3 * scale
    axis = np.array([0.0, np.cos(heel), np.sin(heel)])
    assert abs(-axis @ T - fd_trim) > 1e-3 * scale


def test_drainage_at_high_heel_in_a_beam_sea_keeps_its_heading():
    """A box whose CG is 0.3 m aft of its middle, beam-on to a wave three beams long,
    at 60 and 80 deg: drainage's trimmed states balance dPi/dtrim of the held body and
    their M is dPi*/dheel, the central difference of the states' potentials over
    +-0.5 deg (truncation M'' h^2 / 6, ~1e-6 of M)."""
    mesh = box_mesh((0.0, 0.0, D / 2), (L, B, D), 0.1)
    cg = (0.3, 0.0, 0.2)
    mass = RHO * L * B * 0.2
    prob = Problem(name="box", environment=Environment(RHO, G_ACC, 101325.0),
                   body=Body(mass=mass, center_of_gravity=cg, hull=Hull(kind="mesh")),
                   wave=Wave(0.3, 2.4, 90.0, 0.6, "sine"))
    system = System(prob, mesh, (), mass, np.array(cg), np.array(cg))
    heels = [60.0, 79.5, 80.0, 80.5]
    states = [s.record for s in drainage.solve_curve(prob, heels, {}, system=system).states]
    assert all(s["converged"] for s in states)
    W = mass * G_ACC
    for s in states:
        assert abs(s["residuals"]["trim_moment_Nm"]) < 1e-6 * W
        assert abs(s["trim_deg"]) > 1.0  # the aft CG trims it
    P = [s["potential_J"] for s in states[1:]]
    dP = (P[2] - P[0]) / np.radians(1.0)
    assert states[2]["righting_moment_Nm"] == pytest.approx(dP, rel=1e-4, abs=1e-4 * W)
