"""Heel is periodic: the summary's sides go on past +-180 deg when the heels asked span a
whole turn (eqsolve.report.stability, "periodic"; docs/reference.md, "summary").

The physics case: a bare box hull (no bags, rigid, drainage) with its centre of gravity
moved off the centre line, so that its inverted equilibrium lies a few degrees beyond
180 deg, where the wall-sided formula gives it in closed form (Principles of Naval
Architecture, SNAME 1988, Vol. I, ch. II). Heel is a rotation about +x lowering port;
turned over by 180 + d, the box floats on its deck as on a bottom, the body's +y and +z
pointing to world -y and down, so that with G at body (0, y_G, z_G), draft T = m /
(rho L B), BM0 = B^2 / (12 T) and the inverted centre of buoyancy B0' at T / 2 below
the waterline (BG' = D / 2 - T / 2 - z_G above it, as the deck is D / 2 above the box
centre):

    GZ(180 + d) = sin d (BM0 - BG' + BM0 tan^2 d / 2) - y_G cos d

while the waterline stays on the side walls (|tan d| B / 2 < min(T, D - T)). Its root
d* solves the cubic BM0 t^3 / 2 + (BM0 - BG') t - y_G = 0, t = tan d: with y_G > 0,
GZ(180) = -y_G < 0 and d* > 0, the inverted equilibrium beyond +180 deg, the pose at
heel -180 + d*.
"""

from pathlib import Path

import numpy as np
import pytest

from eqsolve.methods import drainage
from eqsolve.model.loader import load_problem
from eqsolve.report import stability
from eqsolve.report.stability import summary

RHO = 1000.0
L, B, D = 2.0, 1.0, 0.5  # box size (m): x, y, z, centred on the origin
MASS = 500.0  # kg: draft T = 0.25 m, half the depth
ZG = 0.1  # m above the box centre
YG = 0.016  # m off the centre line (toward +y, starboard)

BOX = """\
name = "off-centre box"

[environment]
water_density = {rho}

[body]
mass = {mass}
center_of_gravity = [0.0, {yg}, {zg}]

[body.hull]
kind = "box"
center = [0.0, 0.0, 0.0]
size = [{L}, {B}, {D}]
mesh_size = 0.25
"""


def _box(tmp_path: Path, yg):
    path = tmp_path / f"box_{yg}.toml"
    path.write_text(BOX.format(rho=RHO, mass=MASS, yg=yg, zg=ZG, L=L, B=B, D=D))
    return load_problem(path)


def _curve(problem, heels):
    recs = [s.record for s in drainage.solve_curve(problem, list(heels), {}).states]
    assert all(r["converged"] for r in recs)
    return recs


def _summary(recs):
    return summary([r["heel_deg"] for r in recs], [r["gz_m"] for r in recs],
                   [r["converged"] for r in recs])


def _turn(step):
    return np.arange(-180.0, 180.0 + 1e-9, step)


T = MASS / (RHO * L * B)
BM0 = B**2 / (12 * T)
BG_INV = D / 2 - T / 2 - ZG


def inverted_gz(d_rad, yg=YG):
    t = np.tan(d_rad)
    return np.sin(d_rad) * (BM0 - BG_INV + BM0 * t**2 / 2) - yg * np.cos(d_rad)


def inverted_root_deg(yg=YG):
    r = np.roots([BM0 / 2, 0.0, BM0 - BG_INV, -yg])
    (t,) = r[np.abs(r.imag) < 1e-12].real  # one real root: BM0 > BG', the box floats inverted
    assert abs(t) * B / 2 < min(T, D - T)  # wall-sided at the root
    return float(np.degrees(np.arctan(t)))


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    return _box(tmp_path_factory.mktemp("periodic"), YG)


def test_the_box_curve_beyond_180_is_the_wall_sided_one(box):
    """The states at 180, -175 (= 185), -170 (= 190) deg against the closed form: the
    samples the summary continues through are the physics, not a toy."""
    recs = _curve(box, [180.0, -175.0, -170.0, 175.0])
    for r in recs:
        d = np.radians(r["heel_deg"] - 180.0)
        assert r["gz_m"] == pytest.approx(inverted_gz(d), abs=1e-9)
    assert recs[0]["gz_m"] == pytest.approx(-YG, abs=1e-9)  # still turning on at 180


def test_inverted_equilibrium_beyond_180_over_the_whole_turn(box):
    """-180:5:180: the positive side finds the inverted equilibrium at 180 + d*, reported
    beyond 180 (the pose at -180 + d*), to the accuracy of the linear interpolation
    between 180 and 185 deg: f'' / (2 f') (x - 180)(x - 185) with f' = 0.308 m/rad and
    f'' = 0.052 m/rad^2 here, 0.009 deg; on a 1 deg turn 25 times less. The negative side
    reaches the same pose from its own side, by the same two states."""
    d_star = inverted_root_deg()
    assert 2.0 < d_star < 5.0  # between the samples 180 and 185 of a 5 deg turn
    s5 = _summary(_curve(box, _turn(5.0)))
    pos, neg = s5["sides"]["positive"], s5["sides"]["negative"]
    assert pos["capsized_equilibrium_heel_deg"] > 180.0
    assert pos["capsized_equilibrium_heel_deg"] == pytest.approx(180.0 + d_star, abs=0.015)
    assert neg["capsized_equilibrium_heel_deg"] == pytest.approx(
        pos["capsized_equilibrium_heel_deg"] - 360.0, abs=1e-9)
    s1 = _summary(_curve(box, _turn(1.0)))
    assert s1["sides"]["positive"]["capsized_equilibrium_heel_deg"] == pytest.approx(
        180.0 + d_star, abs=0.015 / 25)


def test_a_curve_that_stops_at_180_does_not_reach_it(box):
    """-10:5:180 (the upright equilibrium, about -8.1 deg, bracketed; no -180): L < 0 at
    180 deg, the equilibrium beyond is not reached within the heels asked: null, and so
    is the area to it; the rest of the positive side equals the whole turn's."""
    full = _summary(_curve(box, _turn(5.0)))["sides"]["positive"]
    short = _summary(_curve(box, np.arange(-10.0, 180.0 + 1e-9, 5.0)))
    assert short["equilibrium_heel_deg"] == pytest.approx(
        _summary(_curve(box, _turn(5.0)))["equilibrium_heel_deg"], abs=1e-12)
    pos = short["sides"]["positive"]
    assert pos["capsized_equilibrium_heel_deg"] is None
    assert pos["area_vanishing_to_capsized_m_rad"] is None
    for key in ("angle_of_vanishing_stability_deg", "area_m_rad", "max_gz_m"):
        # the maximum is refined by the spline through the whole curve, whose ends
        # differ between the two: the same to 1e-6, not to round-off
        assert pos[key] == pytest.approx(full[key], rel=1e-6 if key == "max_gz_m" else 1e-12)
    assert not stability.full_turn(np.arange(-10.0, 180.0 + 1e-9, 5.0))
    assert stability.full_turn(_turn(5.0))


def test_the_area_to_the_inverted_equilibrium_is_the_potential_barrier(box):
    """The lobe from the vanishing angle v to the inverted equilibrium c across 180 deg:
    by the envelope theorem (M = dPi*/dphi, docs/reference.md) W times its integral of GZ
    is Pi*(c) - Pi*(v), from two states solved at v and at c (c as the heel c - 360 in
    [-180, 180], the same pose). The summary's trapezoids through the 5 deg samples agree
    to their O(step^2) error (1.4e-3 measured), those of a 1 deg turn 25 times closer; and
    the summary's area is exactly the trapezoid rule through the samples it continues
    through: v, 70, ..., 180 from the positive end, then -175 as 185, and c."""
    recs = _curve(box, _turn(5.0))
    pos = _summary(recs)["sides"]["positive"]
    v, c = pos["angle_of_vanishing_stability_deg"], pos["capsized_equilibrium_heel_deg"]
    at = _curve(box, [v, c - 360.0])
    W = at[0]["righting_moment_Nm"] / at[0]["gz_m"]
    barrier = (at[1]["potential_J"] - at[0]["potential_J"]) / W
    assert barrier < 0
    assert pos["area_vanishing_to_capsized_m_rad"] == pytest.approx(barrier, rel=3e-3)
    gz = {r["heel_deg"]: r["gz_m"] for r in recs}
    x = [v] + [h for h in np.arange(70.0, 180.0 + 1e-9, 5.0)] + [185.0, c]
    y = [0.0] + [gz[h] for h in np.arange(70.0, 180.0 + 1e-9, 5.0)] + [gz[-175.0], 0.0]
    assert 180.0 < c < 185.0
    trap = float(np.sum(0.5 * (np.array(y[1:]) + y[:-1]) * np.diff(np.radians(x))))
    assert pos["area_vanishing_to_capsized_m_rad"] == pytest.approx(trap, rel=1e-12)
    fine = _summary(_curve(box, _turn(1.0)))["sides"]["positive"]
    at1 = _curve(box, [fine["angle_of_vanishing_stability_deg"],
                       fine["capsized_equilibrium_heel_deg"] - 360.0])
    barrier1 = (at1[1]["potential_J"] - at1[0]["potential_J"]) / W
    assert fine["area_vanishing_to_capsized_m_rad"] == pytest.approx(barrier1, rel=3e-3 / 25)


def test_the_centred_box_floats_inverted_at_180_on_both_sides(tmp_path):
    """y_G = 0: M(180) = 0 by symmetry and the box floats inverted there, at 180 on the
    positive side and -180 on the negative; the whole turn and 0:5:180 give the same
    positive side (nothing lies beyond 180 to continue to), and the two sides mirror."""
    box0 = _box(tmp_path, 0.0)
    assert inverted_root_deg(0.0) == 0.0
    s = _summary(_curve(box0, _turn(5.0)))
    pos, neg = s["sides"]["positive"], s["sides"]["negative"]
    assert pos["capsized_equilibrium_heel_deg"] == 180.0
    assert neg["capsized_equilibrium_heel_deg"] == -180.0
    half = _summary(_curve(box0, np.arange(0.0, 180.0 + 1e-9, 5.0)))["sides"]["positive"]
    for key, value in pos.items():
        refined = key in ("max_gz_m", "angle_of_max_gz_deg")  # the spline's ends differ
        assert half[key] == pytest.approx(value, rel=1e-6 if refined else 1e-12,
                                          abs=1e-15), key
    assert neg["area_vanishing_to_capsized_m_rad"] == pytest.approx(
        pos["area_vanishing_to_capsized_m_rad"], rel=1e-9)
    assert neg["angle_of_vanishing_stability_deg"] == pytest.approx(
        -pos["angle_of_vanishing_stability_deg"], abs=1e-9)


# ------------------------------------------------------------ the continuation itself

def test_a_failed_end_state_is_bridged_by_the_other_end():
    """The heels asked span the turn but the +180 state failed: the positive side goes
    on from 170 to -180 as 180, as it bridges any failed state, and finds the crossing
    between 180 (GZ -0.1) and 190 (GZ 0.3, the state at -170): 182.5 deg. With the -180
    state also failed the curve still wraps (the heels asked decide) and the chord from
    170 (GZ -0.3) to 190 gives 180."""
    heels = [0.0, 10.0, 90.0, 170.0, 180.0, -180.0, -170.0, -90.0, -10.0]
    gz = [0.0, 0.2, -0.2, -0.3, None, -0.1, 0.3, 0.2, -0.2]
    ok = [True, True, True, True, False, True, True, True, True]
    pos = summary(heels, gz, ok)["sides"]["positive"]
    assert pos["capsized_equilibrium_heel_deg"] == pytest.approx(182.5, abs=1e-12)
    ok[5] = False
    pos = summary(heels, gz, ok)["sides"]["positive"]
    assert pos["capsized_equilibrium_heel_deg"] == pytest.approx(180.0, abs=1e-12)


def test_immersion_heels_wrap_with_the_turn():
    """A point that stays dry up to 180 deg and goes under at -170 (as 190 deg on the
    positive side): found beyond 180 on the whole turn, None on 0..180."""
    heels = [-180.0, -170.0, -90.0, 0.0, 90.0, 180.0]
    free = [0.2, -0.2, 0.5, 1.0, 0.5, 0.2]
    pos, _ = stability.immersion_heels(heels, free, [True] * 6, 0.0)
    assert pos == pytest.approx(185.0, abs=1e-12)
    pos, _ = stability.immersion_heels(heels[3:], free[3:], [True] * 3, 0.0)
    assert pos is None
