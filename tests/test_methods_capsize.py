"""The curve to 180 deg: the capsized-side summary, continuation through 90 deg, the
adaptive continuation and its branch report."""


import numpy as np
import pytest

from eqsolve.methods import drainage
from eqsolve.methods.skeleton import ADAPT_MIN_STEP_DEG
from eqsolve.model.loader import load_problem
from eqsolve.report.stability import summary
from generic import DATA, K_TILT, PHI0, REPO, DoubleWell, _wells

NO_FENCE = REPO / "problems" / "variants" / "ac313_1to5_no_fence.toml"


# ------------------------------------------------------------ the capsized-side summary

HEELS = [0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0]


def test_capsized_equilibrium_of_a_hand_curve():
    """GZ 0, 0.2, 0.1, -0.1, -0.3, -0.1, 0.1 m at 0..180 deg every 30: L falls through
    0 at 60 + 30 * 0.1 / 0.2 = 75 deg and comes back up at 150 + 30 * 0.1 / 0.2 = 165 deg.
    The lobe between, by trapezoids from 75 through 90, 120, 150 to 165 deg:
    (0 - 0.1) / 2 * 15 + (-0.1 - 0.3) / 2 * 30 + (-0.3 - 0.1) / 2 * 30 + (-0.1 + 0) / 2 * 15
    = -13.5 m deg = -13.5 pi / 180 m rad."""
    gz = [0.0, 0.2, 0.1, -0.1, -0.3, -0.1, 0.1]
    pos = summary(HEELS, gz, [True] * 7)["sides"]["positive"]
    assert pos["angle_of_vanishing_stability_deg"] == pytest.approx(75.0, abs=1e-12)
    assert pos["capsized_equilibrium_heel_deg"] == pytest.approx(165.0, abs=1e-12)
    assert pos["area_vanishing_to_capsized_m_rad"] == pytest.approx(-13.5 * np.pi / 180,
                                                                    rel=1e-12)
    # the mirror image: the negative side, heels signed, the same lobe
    neg = summary([-h for h in HEELS], [-g for g in gz], [True] * 7)["sides"]["negative"]
    assert neg["capsized_equilibrium_heel_deg"] == pytest.approx(-165.0, abs=1e-12)
    assert neg["area_vanishing_to_capsized_m_rad"] == pytest.approx(-13.5 * np.pi / 180,
                                                                    rel=1e-12)


def test_capsized_equilibrium_at_the_last_heel_and_a_touch_of_zero():
    """A state at GZ = 0 after GZ < 0 counts when it is the last heel asked: the lobe is
    then -13.5 m deg with the last trapezoid (-0.1 + 0) / 2 * 30 instead of * 15, i.e.
    -14.25 m deg. A zero between two negative values is a touch, not an equilibrium;
    a curve that never comes back up has none, and no area (not guessed)."""
    end = summary(HEELS, [0.0, 0.2, 0.1, -0.1, -0.3, -0.1, 0.0], [True] * 7)
    pos = end["sides"]["positive"]
    assert pos["capsized_equilibrium_heel_deg"] == 180.0
    assert pos["area_vanishing_to_capsized_m_rad"] == pytest.approx(-14.25 * np.pi / 180,
                                                                    rel=1e-12)
    touch = summary(HEELS, [0.0, 0.2, 0.1, -0.1, 0.0, -0.1, -0.05], [True] * 7)
    pos = touch["sides"]["positive"]
    assert pos["capsized_equilibrium_heel_deg"] is None
    assert pos["area_vanishing_to_capsized_m_rad"] is None
    # a touch, then a real crossing: the crossing (150 + 30 * 0.1 / 0.2 = 165)
    later = summary(HEELS, [0.0, 0.2, 0.1, -0.1, 0.0, -0.1, 0.1], [True] * 7)
    assert later["sides"]["positive"]["capsized_equilibrium_heel_deg"] == pytest.approx(165.0)
    # stable all the way: no vanishing angle, no capsized equilibrium
    up = summary(HEELS[:3], [0.0, 0.2, 0.1], [True] * 3)["sides"]["positive"]
    assert up["capsized_equilibrium_heel_deg"] is None
    assert up["area_vanishing_to_capsized_m_rad"] is None


def test_barge_floats_inverted_at_180_deg(barge):
    """The box barge with its bags is symmetric about its x-z plane, so at 180 deg
    (upside down) M = 0 by symmetry, and it is a stable equilibrium: M < 0 just before
    (restoring toward 180). The summary finds it there, and the lobe between the
    vanishing angle and 180 deg is the potential barrier of the envelope theorem:
    W * integral of GZ d(phi) = Pi*(180) - Pi*(phi_v) (docs/reference.md, M = dPi*/dphi),
    checked on a 1 deg curve against the states' own potentials (trapezoid error
    O(step^2))."""
    heels = list(np.arange(0.0, 180.0 + 1e-9, 1.0))
    curve = drainage.solve_curve(barge, heels, {})
    recs = [s.record for s in curve.states]
    assert all(r["converged"] for r in recs)
    M = np.array([r["righting_moment_Nm"] for r in recs])
    W = recs[10]["righting_moment_Nm"] / recs[10]["gz_m"]
    assert abs(M[-1]) < 1e-9 * np.abs(M).max() and M[-2] < 0
    s = summary(heels, [r["gz_m"] for r in recs], [True] * len(recs))
    pos = s["sides"]["positive"]
    assert pos["capsized_equilibrium_heel_deg"] == 180.0
    vanish = pos["angle_of_vanishing_stability_deg"]
    k = int(np.ceil(vanish))  # the first sample beyond the vanishing angle
    Pi = np.array([r["potential_J"] for r in recs])
    # from the vanishing angle to sample k by the linear interpolation the summary uses
    head = 0.5 * (0.0 + M[k]) * np.radians(k - vanish)
    barrier = (Pi[-1] - Pi[k] + head) / W
    assert pos["area_vanishing_to_capsized_m_rad"] < 0
    assert pos["area_vanishing_to_capsized_m_rad"] == pytest.approx(barrier, rel=2e-4)
    # on a 10 deg curve the same equilibrium, and the area within the trapezoid error
    coarse = [r for r, h in zip(recs, heels) if h % 10 == 0]
    s10 = summary([r["heel_deg"] for r in coarse], [r["gz_m"] for r in coarse],
                  [True] * len(coarse))["sides"]["positive"]
    assert s10["capsized_equilibrium_heel_deg"] == 180.0
    assert s10["area_vanishing_to_capsized_m_rad"] == pytest.approx(barrier, rel=0.03)


# ------------------------------------------------------------ continuation through 90 deg

def test_a_warm_start_keeps_the_pitch_across_90_deg():
    """Pitch = asin(cos(heel) sin(trim)): across 90 deg the same trim tilts the nose the
    other way, so the start of a step across it keeps the pitch instead; a step that
    stays on one side keeps the trim exactly (every state below 90 deg starts as before)."""
    from eqsolve.methods.nlp.ipopt import MAX_CARRIED_TRIM, carried_trim
    from eqsolve.methods.skeleton import pitch_deg

    r = np.radians
    for a, b in [(0.0, 10.0), (80.0, 85.0), (85.0, 89.0), (95.0, 120.0), (-85.0, -60.0),
                 (170.0, 180.0), (-175.0, 180.0)]:
        assert carried_trim(r(a), r(7.0), r(b)) == r(7.0)
    for a, b, t in [(85.0, 95.0, 20.0), (80.0, 100.0, -11.0), (88.0, 95.0, 30.0),
                    (-85.0, -95.0, 20.0), (100.0, 80.0, 3.0)]:
        t2 = carried_trim(r(a), r(t), r(b))
        assert pitch_deg(b, t2) == pytest.approx(pitch_deg(a, r(t)), abs=1e-12)
    # from 60 deg, trim 20 deg (pitch 9.8 deg) to 95 deg: out of reach, the bound
    assert carried_trim(r(60.0), r(20.0), r(95.0)) == pytest.approx(-MAX_CARRIED_TRIM)
    # at 90 deg itself the trim is held at 0 (physics.pose.trim_is_yaw): nothing to map
    assert carried_trim(r(90.0), 0.0, r(95.0)) == 0.0


def _nlp_curve(problem, heels, adaptive=True, warm_map=True, monkeypatch=None):
    from eqsolve.methods.nlp import ipopt
    from eqsolve.methods.nlp.solver import NLP

    if not warm_map:
        monkeypatch.setattr(ipopt, "carried_trim", lambda h0, t, h1: float(t))
    m = NLP(problem, {"sensitivity": False})
    m.adaptive = adaptive
    out = m.solve_curve(heels)
    if not warm_map:
        monkeypatch.undo()
    return [s.record for s in out.states]


def _rel(a, b, scale):
    return abs(a - b) / scale


def test_rigid_nlp_equals_drainage_to_180_on_the_barge(barge):
    """Rigid bags: nlp and drainage solve the same problem by different means (one NLP
    against nested 1-D solves), through 90 deg (trim held) and on to 180 deg."""
    rigid = barge.with_rigid_bags()
    heels = list(np.arange(0.0, 180.0 + 1e-9, 10.0))
    d = [s.record for s in drainage.solve_curve(rigid, heels, {}).states]
    n = _nlp_curve(rigid, heels)
    scale = max(abs(r["righting_moment_Nm"]) for r in d)
    for a, b in zip(d, n):
        assert a["converged"] and b["converged"]
        assert _rel(a["righting_moment_Nm"], b["righting_moment_Nm"], scale) < 1e-6
        assert b["stable"] is True


@pytest.mark.parametrize("which", ["barge", pytest.param("bundled", marks=pytest.mark.slow)])
def test_states_below_90_do_not_depend_on_the_continuation_beyond(which, barge, monkeypatch):
    """Rigid bags to 180 deg every 10 deg: every state below 90 deg equals, to 1e-9
    relative, the same state (a) of a curve that stops at 80 deg, and (b) of the curve
    solved as before the continuation through 90 deg was handled: the warm start across
    90 deg carrying the trim unchanged and no adaptive continuation, wherever the
    adaptive continuation found no second branch (where it does, `branches` says so)."""
    from eqsolve import bundled_problem

    prob = (barge if which == "barge" else bundled_problem()).with_rigid_bags()
    heels = list(np.arange(0.0, 180.0 + 1e-9, 10.0))
    full = _nlp_curve(prob, heels)
    short = _nlp_curve(prob, [h for h in heels if h <= 80.0])
    plain = _nlp_curve(prob, heels, adaptive=False, warm_map=False,
                       monkeypatch=monkeypatch)
    scale = max(abs(r["righting_moment_Nm"]) for r in full)
    for a, b, c in zip(full, short, plain):
        assert a["converged"]
        if a["heel_deg"] > 80.0:
            continue
        for key in ("righting_moment_Nm", "trim_deg", "cg_height_m", "potential_J"):
            ref = max(abs(a[key]), 1e-9 * scale if key == "righting_moment_Nm" else 1e-12)
            assert abs(a[key] - b[key]) <= 1e-9 * ref + 1e-15, key
            if not a["branches"]:
                assert abs(a[key] - c[key]) <= 1e-9 * ref + 1e-15, key


# ------------------------------------------------------------ adaptive continuation


def _toy(step, adaptive=True):
    m = DoubleWell()
    m.adaptive = adaptive
    heels = list(np.arange(0.0, 120.0 + 1e-9, step))
    return {s.record["heel_deg"]: s.record for s in m.solve_curve(heels).states}, m.solves


def test_double_well_branches_are_the_analytic_minima():
    """Every state and every branch reported is a minimum of the double well (a root of
    theta^3 - theta + t with 3 theta^2 - 1 > 0), and M = WL K (180/pi) theta there."""
    states, _ = _toy(5.0)
    for heel, r in states.items():
        t = K_TILT * (heel - PHI0)
        minima = [x for x in _wells(t) if 3 * x**2 - 1 > 0]
        assert min(abs(r["theta"] - x) for x in minima) < 1e-12
        for b in r.get("branches") or []:
            th = b["righting_moment_Nm"] / DoubleWell.moment(1.0)
            assert min(abs(th - x) for x in minima) < 1e-12


def test_adaptive_continuation_follows_the_branch_from_upright():
    """Without the check the 5 deg curve jumps to the other well at 85 deg, before the
    fold at 88.49 deg, while the 2.5 deg curve stays on the branch it came along: the
    curve depended on the step. With it, the 5 deg step from 80 to 85 deg jumps in M,
    is re-solved through 82.5 deg, lands on the branch continued from upright, and both
    equilibria are reported at 85 deg (the curve's first). Both curves then agree at
    every common heel."""
    plain5, _ = _toy(5.0, adaptive=False)
    plain25, _ = _toy(2.5, adaptive=False)
    assert plain5[85.0]["theta"] < 0 < plain25[85.0]["theta"]  # the step decided
    c5, n5 = _toy(5.0)
    c25, _ = _toy(2.5)
    for heel, r in c5.items():
        assert r["theta"] == pytest.approx(c25[heel]["theta"], abs=1e-12)
    at85 = c5[85.0]
    assert at85["theta"] > 0
    assert at85["refinement"]["reason"] == "righting moment"
    assert at85["refinement"]["intermediate_heels_deg"] == [82.5]
    b = at85["branches"]
    assert [x["curve"] for x in b] == [True, False]
    assert b[0]["righting_moment_Nm"] == pytest.approx(at85["righting_moment_Nm"])
    assert b[0]["reached_from_heel_deg"] == 82.5 and b[1]["reached_from_heel_deg"] == 80.0
    assert b[1]["righting_moment_Nm"] == pytest.approx(plain5[85.0]["righting_moment_Nm"])
    # past the fold one well is left: refined (M jumps) but a single equilibrium
    assert c5[90.0]["branches"] == [] and c5[90.0]["refinement"]["reason"] is not None
    assert c5[90.0]["theta"] < 0
    # the smooth part is not refined at all
    assert all(c5[h]["refinement"]["reason"] is None for h in (20.0, 40.0, 60.0))
    assert c5[20.0]["refinement"]["intermediate_heels_deg"] == []
    # the refinement never goes below the minimum step
    for r in c5.values():
        heels = r["refinement"]["intermediate_heels_deg"]
        gaps = np.abs(np.diff(sorted(heels + [r["heel_deg"]])))
        assert np.all(gaps >= ADAPT_MIN_STEP_DEG * (1 - 1e-9))
    assert n5 < 3 * len(c5)


def test_adaptive_continuation_refines_on_a_change_of_contact():
    """The set of bags in contact changing between neighbours is the other trigger; the
    refined path of a state that lands on the same equilibrium keeps the direct state."""

    class Touch(DoubleWell):
        def measure(self, attempt, heel_deg):
            m = super().measure(attempt, heel_deg)
            m.contact = frozenset({"bag"}) if heel_deg >= 31.0 else frozenset()
            return m

    m = Touch()
    heels = [0.0, 10.0, 20.0, 30.0, 40.0]
    recs = {s.record["heel_deg"]: s.record for s in m.solve_curve(heels).states}
    ref = recs[40.0]["refinement"]
    assert ref["reason"] == "bags in contact"
    assert ref["intermediate_heels_deg"] == [31.25, 32.5, 35.0]
    assert recs[40.0]["branches"] == []
    assert recs[30.0]["refinement"]["reason"] is None


# ------------------------------------------------------------ the bundled model (slow)

def _same_or_explained(a, b, tol):
    """States a and b of one heel from two curves: the same equilibrium (M within tol),
    or one of them lists the other's M among its branches (the report says why not)."""
    Ma, Mb = a["righting_moment_Nm"], b["righting_moment_Nm"]
    if abs(Ma - Mb) <= tol:
        return True
    for s, other in ((a, Mb), (b, Ma)):
        if any(abs(br["righting_moment_Nm"] - other) <= tol for br in s["branches"]):
            return True
    return False


@pytest.mark.slow
@pytest.mark.parametrize("which", ["bundled", "no_fence"])
def test_five_and_two_and_a_half_degree_steps_give_one_curve(which):
    """0:5:90 against 0:2.5:90 with flexible bags, the bundled model (its hard states
    near 70 and 85-90 deg) and the no-fence variant (a bag that changes its seat near
    71 deg): at every common heel the same equilibrium, or a branch report naming the
    other one. Without the adaptive continuation the 90 deg state depended on the step
    in earlier versions (-80.5 against -109.9 N m for 5 and 10 deg steps)."""
    from eqsolve import bundled_problem

    prob = bundled_problem() if which == "bundled" else load_problem(NO_FENCE)
    c5 = {r["heel_deg"]: r for r in _nlp_curve(prob, list(np.arange(0.0, 90.0 + 1e-9, 5.0)))}
    c25 = {r["heel_deg"]: r for r in _nlp_curve(prob, list(np.arange(0.0, 90.0 + 1e-9, 2.5)))}
    assert all(r["converged"] for r in list(c5.values()) + list(c25.values()))
    scale = max(abs(r["righting_moment_Nm"]) for r in c25.values())
    for heel, r in c5.items():
        assert _same_or_explained(r, c25[heel], 1e-3 * scale), heel


@pytest.mark.slow
def test_bundled_flexible_curve_to_180_converges_at_every_state():
    """`eqsolve --heel 0:5:180` with flexible bags: every state converges, through 90 deg
    (trim held) and on to 180 deg; states that the check calls stable or unstable carry
    a finite curvature of the matching sign."""
    from eqsolve import bundled_problem

    recs = _nlp_curve(bundled_problem(), list(np.arange(0.0, 180.0 + 1e-9, 5.0)))
    assert len(recs) == 37
    assert all(r["converged"] for r in recs), [r["heel_deg"] for r in recs if not r["converged"]]
    for r in recs:
        if r["stable"] is True:
            assert r["min_curvature"] > 0
        if r["stable"] is False and r["min_curvature"] is not None:
            assert r["min_curvature"] < 1e-10
    M = {r["heel_deg"]: r["righting_moment_Nm"] for r in recs}
    assert M[90.0] < 0 and M[180.0] < 0  # past vanishing, inverted still turning on


@pytest.mark.slow
def test_rigid_nlp_equals_drainage_to_180_on_the_bundled_model():
    """Rigid bags on the bundled model, 0:5:180: nlp against drainage to 1e-6 of max |M|
    at every heel, through the 85-95 deg states where trim is large, then held, then
    small again (the warm start across 90 deg keeps the pitch)."""
    from eqsolve import bundled_problem

    rigid = bundled_problem().with_rigid_bags()
    heels = list(np.arange(0.0, 180.0 + 1e-9, 5.0))
    d = [s.record for s in drainage.solve_curve(rigid, heels, {}).states]
    n = _nlp_curve(rigid, heels)
    scale = max(abs(r["righting_moment_Nm"]) for r in d)
    for a, b in zip(d, n):
        assert a["converged"] and b["converged"]
        assert _rel(a["righting_moment_Nm"], b["righting_moment_Nm"], scale) < 1e-6, a["heel_deg"]
    # a step across 90 deg that skips it: 85 -> 95 directly, the same 95 deg state
    n2 = _nlp_curve(rigid, [85.0, 95.0])
    assert _rel(n2[1]["righting_moment_Nm"], d[19]["righting_moment_Nm"], scale) < 1e-6


# ------------------------------------------------------------ the barge upright: stable false

def _barge_upright(path):
    from eqsolve.methods.nlp.solver import NLP

    m = NLP(load_problem(path), {"sensitivity": False})
    return m, m.upright()


def test_the_barge_upright_is_a_bag_spinning_on_slack_straps():
    """The test barge upright reads stable false with min_curvature -4.7e-6: a real
    negative pair of the discrete potential, not the solver's tolerance (1e-10) nor the
    inertia's eps (the dense reduced Hessian gives it too). Each eigenvector is one bag
    turning about its own centre, about the body's y axis (|w_y| ~ 1), with the
    helicopter's pose at rest: the straps hang slack by millimetres (their rows are not
    active), so nothing holds the bag's attitude but its hydrostatics, and the
    curvature is that of its faceted sphere spinning in the water (the bag's
    hydrostatic term gives all of it). A round sphere is neutral in that direction; the
    facets of this 0.08 m mesh make it slightly negative (finer bags: next test)."""
    import casadi as ca
    import scipy.linalg as sla

    from eqsolve.methods.nlp.sensitivity import _ratio
    from eqsolve.methods.nlp.stability import active_system, state_stability

    m, sol = _barge_upright(DATA / "barge_two_spheres.toml")
    out = state_stability(m.solver, sol)
    assert out["stable"] is False and -1e-5 < out["min_curvature"] < -1e-6
    H, JA = active_system(m.solver, sol)
    Q, R = sla.qr(JA.toarray().T, mode="full")
    Z = Q[:, JA.shape[0]:]
    assert np.abs(np.diag(R)).min() > 1e-12 * np.abs(R).max()  # J_A of full rank
    w, V = np.linalg.eigh(Z.T @ (H @ Z))
    assert w[0] == pytest.approx(out["min_curvature"], rel=1e-6)
    assert w[1] == pytest.approx(w[0], rel=1e-6) and w[2] > -1e-10  # one per bag
    model = m.solver.model
    x = sol.x
    lbx, ubx, lbg, ubg = model.bounds(sol.heel)
    g = np.asarray(model.nlp.jac_g(x, m.solver.p)[0], float).ravel()
    # The pair is degenerate: eigh may return any basis of its plane. Its basis with
    # each vector's w_y on one bag only (the plane is the two spins exactly when that
    # basis exists and nothing else moves in it).
    P = Z @ V[:, :2]
    A = np.array([[P[lay.q0 + 4, j] for j in range(2)] for lay in m.solver.model.layout])
    assert np.linalg.svd(A, compute_uv=False).min() > 0.99
    P = P @ np.linalg.inv(A)
    P /= np.linalg.norm(P, axis=0)
    for j in range(2):
        v = P[:, j]
        assert np.sum(v[:6] ** 2) < 1e-12  # the pose (h, trim, heel, r) takes no part
        spin = [abs(v[lay.q0 + 4]) for lay in model.layout]  # w_y of each bag
        assert max(spin) > 0.99 and min(spin) < 1e-6
    for lay in model.layout:
        rows = slice(lay.strap_row0, lay.strap_row0 + lay.n_straps)
        ratio, slack = _ratio(g[rows], lbg[rows], ubg[rows], sol.lam_g[rows])
        assert np.all(slack > 1e-3) and np.all(ratio < 1e-3)  # slack by > 1 mm: inactive
    # the curvature along the first pair's vector, by term: the bag's hydrostatics
    v = P[:, 0]
    nlp, p = model.nlp, np.asarray(m.solver.p, float)
    lay = next(lay for lay in model.layout if abs(v[lay.q0 + 4]) > 0.99)
    name = m.problem.bags[lay.bag].name
    grp = next(gr for gr in nlp.groups if gr.name == f"{name}_hydro")
    fg = ca.sum2(grp.values(nlp.x, nlp.p, compiled=False))
    hv = ca.Function("hv", [nlp.x, nlp.p], [ca.jtimes(ca.gradient(fg, nlp.x), nlp.x, ca.DM(v))])
    hydro = float(v @ np.asarray(hv(x, p), float).ravel())
    assert hydro == pytest.approx(w[0], rel=0.02)


@pytest.mark.slow
def test_the_spinning_bag_is_neutral_on_a_finer_mesh(tmp_path):
    """The same barge with its bags meshed at 0.05 m instead of 0.08 m: the spin's
    curvature is then of the order of the solver's tolerance, not -4.7e-6, and of the
    other sign (1.7e-10 measured): the discrete curvature of a physically neutral
    direction, which the facets decide. The verdict is left as the second-order test
    gives it (a strict minimum or not); docs/theory.md, section 7, explains it."""
    text = (DATA / "barge_two_spheres.toml").read_text()
    path = tmp_path / "barge_fine.toml"
    path.write_text(text.replace("mesh_size = 0.08", "mesh_size = 0.05"))
    from eqsolve.methods.nlp.stability import state_stability

    m, sol = _barge_upright(path)
    out = state_stability(m.solver, sol)
    assert abs(out["min_curvature"]) < 1e-8


@pytest.mark.slow
def test_bundled_whole_turn_finds_the_inverted_equilibrium_beyond_180():
    """`eqsolve --heel -180:5:180` with flexible bags: M(180) < 0 (the inverted body
    still turns on, the model being slightly asymmetric), so the inverted equilibrium
    lies just beyond 180 deg. Over the whole turn the positive side of the summary goes
    on past 180 with the states at -175, ... and finds it between 180 and 185 deg; the
    negative side reaches the same pose from its own end (within the 3e-5 of max |M| by
    which the two continuations' states at +-180 differ); without -180 it is null."""
    from eqsolve import bundled_problem

    heels = list(np.arange(-180.0, 180.0 + 1e-9, 5.0))
    recs = _nlp_curve(bundled_problem(), heels)
    assert all(r["converged"] for r in recs)
    M = {r["heel_deg"]: r["righting_moment_Nm"] for r in recs}
    scale = max(abs(v) for v in M.values())
    assert M[180.0] < 0 and M[-180.0] < 0
    assert abs(M[180.0] - M[-180.0]) < 1e-4 * scale  # one pose, reached from both ends
    s = summary([r["heel_deg"] for r in recs], [r["gz_m"] for r in recs], [True] * len(recs))
    pos, neg = s["sides"]["positive"], s["sides"]["negative"]
    assert 180.0 < pos["capsized_equilibrium_heel_deg"] < 185.0
    assert neg["capsized_equilibrium_heel_deg"] == pytest.approx(
        pos["capsized_equilibrium_heel_deg"] - 360.0, abs=0.01)
    assert pos["area_vanishing_to_capsized_m_rad"] < 0
    short = [r for r in recs if r["heel_deg"] >= -10.0]
    s10 = summary([r["heel_deg"] for r in short], [r["gz_m"] for r in short],
                  [True] * len(short))["sides"]["positive"]
    assert s10["capsized_equilibrium_heel_deg"] is None
    assert s10["angle_of_vanishing_stability_deg"] == pytest.approx(
        pos["angle_of_vanishing_stability_deg"], abs=1e-12)
