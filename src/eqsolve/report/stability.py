"""The stability summary of a GZ curve (docs/reference.md, "summary"): pure numpy, no I/O.

Every value is computed from the converged states only and is None (JSON null) when
the heels asked for do not reach it: no guess, no extrapolation beyond the samples.

Definitions (angles in degrees on the outside, radians inside the integrals):

gm0_m
    dGZ/dphi at phi = 0, per radian (m), whatever the equilibrium heel. From the converged states nearest 0:
    with 0 sampled and a neighbour on each side, the second-order three-point
    difference (the central difference for even spacing); with 0 sampled and
    neighbours on one side only, the one-sided difference from 0 to the next;
    with 0 not sampled (or not converged) but bracketed, the central difference
    through the two bracketing states; None when 0 lies outside the converged heels.
reference heel
    What the areas, the maximum and GM are measured from (reference_heel): the
    equilibrium heel (below; the free-heel state's heel for a --heel free run), or 0
    (upright) when the heels asked bracket no equilibrium and 0 lies within them; None
    otherwise, and every value measured from it is None.
gm_equilibrium_m
    dGZ/dphi per radian at the equilibrium heel (slope_at: the slope there of the
    parabola through the three converged states nearest it); None without an
    equilibrium or with fewer than two imposed-heel states.
max_gz_m, angle_of_max_gz_deg, max_gz_sampled_m
    The maximum of GZ over the converged states with heel >= the reference heel,
    refined between the states (report.maximum: the cubic spline through them, kept
    when it does not overshoot), its heel, and the largest sampled GZ it refines.
    max_gz_at_end_of_range tells when the sampled maximum sits at the largest heel
    asked (GZ may still rise beyond; nothing is refined there).
angle_of_vanishing_stability_deg
    The first heel after the sampled maximum where GZ changes sign from + to -, by
    linear interpolation between the two states around the change; None if not reached.
area_0_30_m_rad, area_0_40_m_rad, area_30_40_m_rad
    Integral of GZ d(phi) from the reference heel e: e to e + 30, e to e + 40, e + 30 to
    e + 40 deg, phi in rad, by the trapezoid rule over the converged states inside the
    range; an end that is not a sample but is bracketed is interpolated linearly. None
    when the converged heels do not cover the range.
ship_criteria
    The general intact stability criteria for ships of the IMO 2008 IS Code,
    resolution MSC.267(85), Part A, 2.2 (2.2.1 areas, 2.2.2 GZ at >= 30 deg,
    2.2.3 angle of max GZ, 2.2.4 GM), each True/False, None when not computable: the
    verdicts of the bundled default criteria set (SHIP_SET) on this curve, every angle
    from the reference heel, so that the two never disagree.
    For reference only: rotorcraft flotation rules set no such criteria.

The two-sided summary (a curve that need not be symmetric, e.g. with a failed bag):

equilibrium_heel_deg
    The heel nearest 0 where GZ (so M) crosses 0 with positive slope: between two
    consecutive converged states with GZ < 0 then GZ > 0, by linear interpolation;
    a state at GZ = 0 whose neighbours (those that exist, at least one) are < 0 below
    and > 0 above counts as it is (several such states in a row: the one nearest 0).
    "At 0" means |GZ| <= ZERO_GZ_REL * max|GZ| of the curve, a numerical zero well
    below the solvers' tolerances. Of two candidates equally near 0, the lower heel.
    None when the heels asked bracket no such crossing (e.g. 0:5:90 on a curve whose
    equilibrium lies at a small negative heel).
sides
    {"positive": {...}, "negative": {...}}: the curve measured from the equilibrium
    heel e toward +heel and toward -heel. The restoring lever is L = GZ on the
    positive side and L = -GZ on the negative side, so that it is positive on both
    sides of a stable equilibrium. Each side is the point (e, L = 0) followed by the
    converged states beyond e on that side, in order of increasing distance from e:
      angle_of_vanishing_stability_deg  the first heel from e where L goes from > 0
          to <= 0, linearly interpolated between the two states around the change;
          None when L stays positive up to the last heel asked.
      range_of_positive_stability_deg  |vanishing - e| (deg, >= 0); None with it.
      max_gz_m, angle_of_max_gz_deg  the largest sampled L within the range of
          positive stability (over the whole side when L does not vanish) and its
          heel, the first of equal maxima, the one nearest e; refined between the
          states with the spline through the whole curve, as max_gz_m is.
      area_m_rad  integral of L d(phi), phi in rad, from e to the vanishing angle
          (the whole area under the restoring lever), trapezoid rule through the
          states between them, both ends at L = 0; None when L does not vanish
          within the heels asked (the area is not known, and not guessed).
      capsized_equilibrium_heel_deg  the second equilibrium on that side, the stable
          one beyond the vanishing angle (a side-floating or inverted body): the first
          heel beyond the vanishing angle where L goes from < 0 back to >= 0 (M = 0
          with restoring slope dM/dphi > 0), linearly interpolated between the two
          states around the change; a state at L = 0 (|GZ| <= ZERO_GZ_REL max|GZ|, as
          for the equilibrium heel) after L < 0 counts as it is when it is the last
          heel asked or L is > 0 beyond it (a touch of 0 between two negative values is
          no crossing). None when L does not come back up within the heels asked (or
          does not vanish); beyond +-180 deg only when the heels asked span a whole
          turn (periodic, below). A box barge upright on its flat bottom has it at 180
          deg by symmetry.
      area_vanishing_to_capsized_m_rad  integral of L d(phi), phi in rad, from the
          vanishing angle to the capsized equilibrium, trapezoid rule, both ends at
          L = 0: the negative lobe of the curve, signed (<= 0 when L stays negative in
          between). Its magnitude times W is the work needed to heel the body back from
          the capsized equilibrium over the vanishing angle. None with the capsized
          equilibrium.
    Angles are heels as in the states (signed: the negative side's are < 0); the
    range is a width. A side is None when no heel beyond e was asked on it, and both
    are None when equilibrium_heel_deg is None (nothing to measure from).
    For a curve that crosses once per side, the positive side's values equal the
    single-sided max_gz_m, angle_of_max_gz_deg and angle_of_vanishing_stability_deg
    of an upright equilibrium; where L dips below 0 before its largest value the
    single-sided summary looks past the dip, the two-sided one stops at it (beyond
    it the body heels on by itself).
periodic (heel is an angle: the pose at heel h + 360 is the pose at h)
    When the heels asked span a whole turn (-180 to 180 deg, converged or not at the
    ends), each side goes on past its end of the range into the other end of the
    curve: the positive side after +180 with the states at -175, -170, ... as heels
    185, 190, ... (h + 360), the negative side after -180 with 175, 170, ... as -185,
    -190, ... (h - 360), both up to one turn from e; a side keeps its own state at
    +-180 (the other end's, the same pose, is not used twice). A value found there is
    reported as such a continued heel, beyond +-180 (a capsized equilibrium at 181.5 deg
    on the positive side is the pose at heel -178.5 deg), so that a side's heels grow
    steadily from e and its ranges and areas read as they do below 180. A curve that
    stops at 180 deg without -180 (-10:5:180) does not wrap: an equilibrium just beyond
    180 deg is then not reached within the heels asked (None); ask -180:5:180.
    A slightly asymmetric model can have its inverted equilibrium just beyond 180 deg
    (the bundled one: upright at about -0.1 deg, M(180) < 0): on the positive side
    only the whole turn reaches it.

immersion_heels (the openings of the results document)
    The first heel from e toward each side where a point's freeboard (height above
    the water, m) reaches 0: the freeboard at e by linear interpolation between the
    states around e, then the states beyond e in order; e itself when the point is
    already at or below the water at e; linear interpolation between the two states
    around the change; None when not reached within the heels asked, when no heel
    beyond e was asked on that side, or when e is None.

reserve_buoyancy
    rho * V_bags / m - 1, V_bags the total design volume of the intact bags (the
    enclosed volume of each meshed bag at its design shape), m the total mass and rho
    the problem's water density: the buoyancy the bags alone could give beyond that
    needed to carry the weight, as a fraction of it. CS 27.751 (a) and CS 29.751 (a)
    ask the buoyancy of the main floats needed to support the maximum weight in fresh
    water to be exceeded by 50 % for single floats and 60 % for multiple floats
    (eqsolve.model.buoyancy), i.e. a reserve
    of 0.5 or 0.6 here when rho is that of fresh water (1000 kg/m^3). The hull's own
    buoyancy is not counted.
"""

from __future__ import annotations

import numpy as np

from eqsolve.report.maximum import maximum_from, refine_at

HEEL_TOL_DEG = 1e-9  # two heels closer than this are the same heel
FULL_TURN_DEG = 360.0  # heel is periodic: the pose at h + 360 is the pose at h
# |GZ| at or below this fraction of the curve's max |GZ| is a state at GZ = 0
# (round-off of a symmetric upright state is ~1e-16 of it)
ZERO_GZ_REL = 1e-9

# IMO 2008 IS Code (MSC.267(85)) Part A, 2.2: general criteria for ships. Their limits
# are those of the bundled criteria set of that name, their one source.
SHIP_SET = "imo-2008-is-2.2"


def ship_limits() -> dict:
    """{criterion name: limit} of the bundled IMO set (eqsolve/criteria/*.toml)."""
    from eqsolve.report.criteria import bundled_limits  # that package reads this module

    return bundled_limits(SHIP_SET)


def ship_criteria_note() -> str:
    L = ship_limits()
    return (
        "IMO 2008 Intact Stability Code (resolution MSC.267(85), Part A, 2.2) general "
        "criteria for ships, every angle measured from the equilibrium heel (upright, 0, "
        f"when the heels asked bracket none): area 0-30 deg >= {L['area_0_30']:.3f} m rad, area 0-40 deg >= "
        f"{L['area_0_40']:.3f} m rad, area 30-40 deg >= {L['area_30_40']:.3f} m rad, GZ >= "
        f"{L['gz_at_30_or_more']:.2f} m at a heel >= 30 deg, angle of max GZ >= "
        f"{L['angle_of_max_gz']:g} deg, GM >= {L['gm0']:.2f} m at the equilibrium. Shown for reference only: "
        "rotorcraft flotation rules set no such criteria. null: not computable from the "
        "heels asked."
    )


RESERVE_BUOYANCY_NOTE = (
    "reserve_buoyancy = water_density * total design volume of the intact bags / total "
    "mass - 1 (the hull's buoyancy not counted). CS 27.751 (a) / CS 29.751 (a): the "
    "buoyancy needed to support the maximum weight in fresh water exceeded by 50 % "
    "(single float) or 60 % (multiple floats), i.e. 0.5 or 0.6 here with fresh water. "
    "For reference only: eqsolve does not decide which applies."
)


def _converged_curve(heels_deg, gz_m, converged):
    """Sorted (heel_deg (n,), gz_m (n,)) of the converged states with finite values."""
    heels = np.array([np.nan if v is None else v for v in heels_deg], float).reshape(-1)
    gz = np.array([np.nan if v is None else v for v in gz_m], float).reshape(-1)
    ok = np.array([bool(c) for c in converged], bool).reshape(-1)
    if not (len(heels) == len(gz) == len(ok)):
        raise ValueError("heels_deg, gz_m and converged must have the same length")
    keep = ok & np.isfinite(heels) & np.isfinite(gz)
    heels, gz = heels[keep], gz[keep]
    order = np.argsort(heels, kind="stable")
    heels, gz = heels[order], gz[order]
    if len(heels) > 1:  # one value per heel: the first of any repeats
        first = np.concatenate([[True], np.diff(heels) > HEEL_TOL_DEG])
        heels, gz = heels[first], gz[first]
    return heels, gz


def slope_at_zero(heels_deg, gz_m):
    """dGZ/dphi at 0 (m per rad) from sorted converged samples, or None (see module doc)."""
    h = np.radians(heels_deg)
    n = len(h)
    if n < 2 or h[0] > np.radians(HEEL_TOL_DEG) or h[-1] < -np.radians(HEEL_TOL_DEG):
        return None
    zero = np.flatnonzero(np.abs(heels_deg) <= HEEL_TOL_DEG)
    if len(zero):
        j = int(zero[0])
        f0 = gz_m[j]
        if 0 < j < n - 1:
            h1, h2 = -h[j - 1], h[j + 1]  # both > 0
            return float(
                -h2 / (h1 * (h1 + h2)) * gz_m[j - 1]
                + (h2 - h1) / (h1 * h2) * f0
                + h1 / (h2 * (h1 + h2)) * gz_m[j + 1]
            )
        k = j + 1 if j < n - 1 else j - 1
        return float((gz_m[k] - f0) / (h[k] - h[j]))
    k = int(np.searchsorted(h, 0.0))  # h[k-1] < 0 < h[k]
    return float((gz_m[k] - gz_m[k - 1]) / (h[k] - h[k - 1]))


def slope_at(heels_deg, gz_m, at_deg):
    """dGZ/dphi at heel at_deg (m per rad) from sorted converged samples, or None.

    The derivative at at_deg of the parabola through the three samples nearest it (the
    three-point difference of gm0_m when at_deg is a sample between two others: second
    order in the heel step), the secant of the two samples when there are two, and the
    one-sided difference to the next sample at an end of them (gm0_m's rule); None when
    at_deg lies outside the samples."""
    h = np.asarray(heels_deg, float)
    g = np.asarray(gz_m, float)
    if at_deg is None or len(h) < 2 or not h[0] - HEEL_TOL_DEG <= at_deg <= h[-1] + HEEL_TOL_DEG:
        return None
    if len(h) == 2:
        return float((g[1] - g[0]) / np.radians(h[1] - h[0]))
    # at an end of the samples, the one-sided difference to the next (as gm0_m): a
    # parabola extrapolated to its end weighs a kink of the curve (a bag reaching the
    # water) at twice the step
    for j, k in ((0, 1), (len(h) - 1, len(h) - 2)):
        if abs(h[j] - at_deg) <= HEEL_TOL_DEG:
            return float((g[k] - g[j]) / np.radians(h[k] - h[j]))
    near = np.sort(np.argsort(np.abs(h - at_deg), kind="stable")[:3])
    x = np.radians(h[near] - at_deg)
    y = g[near]
    # derivative at 0 of the Lagrange parabola through (x_i, y_i)
    x0, x1, x2 = x
    return float(-y[0] * (x1 + x2) / ((x0 - x1) * (x0 - x2))
                 - y[1] * (x0 + x2) / ((x1 - x0) * (x1 - x2))
                 - y[2] * (x0 + x1) / ((x2 - x0) * (x2 - x1)))


UPRIGHT = "upright (the heels asked bracket no equilibrium)"


def reference_heel(heels_deg, gz_m, equilibrium_deg=None):
    """(reference heel deg, why) the criteria measure from (module doc, "reference").

    equilibrium_deg: the equilibrium heel when already known (a free-heel state);
    otherwise the one equilibrium_heel finds; without one, 0 deg (upright) when the
    converged heels cover it; (None, None) otherwise."""
    h = np.asarray(heels_deg, float)
    e = equilibrium_deg if equilibrium_deg is not None else equilibrium_heel(
        h, np.asarray(gz_m, float))
    if e is not None:
        return float(e), "equilibrium"
    if len(h) and h[0] - HEEL_TOL_DEG <= 0.0 <= h[-1] + HEEL_TOL_DEG:
        return 0.0, UPRIGHT
    return None, None


def area(heels_deg, gz_m, lo_deg, hi_deg):
    """Integral of GZ over [lo, hi] deg, phi in rad (m rad), trapezoid rule; or None."""
    if len(heels_deg) == 0:
        return None
    if heels_deg[0] > lo_deg + HEEL_TOL_DEG or heels_deg[-1] < hi_deg - HEEL_TOL_DEG:
        return None
    inside = (heels_deg > lo_deg + HEEL_TOL_DEG) & (heels_deg < hi_deg - HEEL_TOL_DEG)
    x = np.concatenate([[lo_deg], heels_deg[inside], [hi_deg]])
    y = np.interp(x, heels_deg, gz_m)
    xr = np.radians(x)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(xr)))


def vanishing_angle(heels_deg, gz_m, start):
    """First heel after index `start` where GZ goes from + to - (linear interp.), or None."""
    for k in range(start, len(heels_deg) - 1):
        a, b = gz_m[k], gz_m[k + 1]
        if a > 0.0 and b <= 0.0:
            return float(heels_deg[k] + a * (heels_deg[k + 1] - heels_deg[k]) / (a - b))
    return None


def equilibrium_heel(heels_deg, gz_m):
    """Heel (deg) nearest 0 where GZ crosses 0 upward, from sorted samples; or None."""
    n = len(heels_deg)
    if n == 0:
        return None
    tol = ZERO_GZ_REL * float(np.max(np.abs(gz_m)))
    sign = np.where(gz_m > tol, 1, np.where(gz_m < -tol, -1, 0))
    candidates = []
    k = 0
    while k < n:
        if sign[k] == 0:  # a run of states at GZ = 0: k .. j-1
            j = k
            while j < n and sign[j] == 0:
                j += 1
            below_ok = k == 0 or sign[k - 1] < 0
            above_ok = j == n or sign[j] > 0
            if below_ok and above_ok and (k > 0 or j < n):
                run = heels_deg[k:j]
                candidates.append(float(run[np.argmin(np.abs(run))]))
            k = j
            continue
        if k + 1 < n and sign[k] < 0 and sign[k + 1] > 0:
            a, b = gz_m[k], gz_m[k + 1]
            candidates.append(float(heels_deg[k] - a * (heels_deg[k + 1] - heels_deg[k]) / (b - a)))
        k += 1
    if not candidates:
        return None
    return min(candidates, key=lambda e: (abs(e), e))


def full_turn(heels_deg):
    """True when the heels span a whole turn (max - min >= 360 deg): the curve is then
    periodic, the pose at heel h + 360 being the pose at h (module doc, "periodic")."""
    h = np.array([np.nan if v is None else v for v in heels_deg], float).reshape(-1)
    h = h[np.isfinite(h)]
    return bool(len(h) > 1 and h.max() - h.min() >= FULL_TURN_DEG - HEEL_TOL_DEG)


def _side(heels_deg, values, e, sign, periodic=False):
    """(x, v): the samples beyond heel e toward sign (+1 / -1), nearest e first.

    periodic: past the last sample on that side the curve goes on with the samples of
    the other end shifted by one turn (h + 360 on the positive side, h - 360 on the
    negative), up to one turn from e; a shifted sample that repeats the side's own end
    (-180 shifted onto +180) is left out, so each side keeps its own end state."""
    if sign < 0:  # the positive side of the mirrored curve (heel -> -heel), mirrored back
        x, v = _side(-heels_deg[::-1], values[::-1], -e, +1, periodic)
        return -x, v
    keep = heels_deg > e + HEEL_TOL_DEG
    x, v = heels_deg[keep], values[keep]
    if periodic and len(heels_deg):
        ext = heels_deg + FULL_TURN_DEG
        more = (ext > heels_deg[-1] + HEEL_TOL_DEG) & (ext < e + FULL_TURN_DEG - HEEL_TOL_DEG)
        x, v = np.concatenate([x, ext[more]]), np.concatenate([v, values[more]])
    return x, v


def _first_drop(x, v):
    """(index k, heel) of the first change of v from > 0 to <= 0 between x[k] and x[k+1],
    linearly interpolated; (None, None) when v does not change so."""
    for k in range(len(x) - 1):
        a, b = v[k], v[k + 1]
        if a > 0.0 and b <= 0.0:
            return k, float(x[k] + a * (x[k + 1] - x[k]) / (a - b))
    return None, None


def _capsized(x, lever, k, vanishing, side_sign, tol):
    """(heel, area_m_rad) of the capsized equilibrium on one side (module doc), or
    (None, None). x, lever: the side's samples from e outwards (lever[0] = 0 at e); the
    vanishing angle lies between x[k] and x[k + 1]; |L| <= tol is L = 0."""
    sign = np.where(lever > tol, 1, np.where(lever < -tol, -1, 0))
    n = len(x)
    j = k + 1
    while j < n and sign[j] >= 0:  # the first sample below 0 beyond the vanishing angle
        j += 1
    found = None
    while found is None and j < n - 1:
        if sign[j + 1] > 0:
            a, b = lever[j], lever[j + 1]
            found = (j, float(x[j] - a * (x[j + 1] - x[j]) / (b - a)))
        elif sign[j + 1] == 0:
            m = j + 1
            while m < n and sign[m] == 0:
                m += 1
            if m == n or sign[m] > 0:
                found = (j, float(x[j + 1]))
            j = m  # else a touch of 0 between negative values: go on from there
        else:
            j += 1
    if found is None:
        return None, None
    j, heel = found
    xa = np.radians(np.concatenate([[vanishing], x[k + 1 : j + 1], [heel]]))
    ya = np.concatenate([[0.0], lever[k + 1 : j + 1], [0.0]])
    return heel, float(side_sign * np.sum(0.5 * (ya[1:] + ya[:-1]) * np.diff(xa)))


def _refined_side_max(heels_deg, gz_m, heel, value, sign, e):
    """The side's largest lever refined between the states as the single-sided maximum
    is (report.maximum, the spline through the whole curve, sign * GZ), so that an
    upright equilibrium's positive side gives the very same number; the sampled one
    when that state is an end of the curve or a continued heel of a whole turn, or
    when the refined peak falls on the other side of e."""
    h, g = np.asarray(heels_deg, float), np.asarray(gz_m, float)
    k = np.flatnonzero(np.abs(h - heel) <= HEEL_TOL_DEG)
    if not len(k) or not 0 < k[0] < len(h) - 1 or len(h) < 4:
        return value, heel
    v, a = refine_at(h, sign * g, int(k[0]))
    if not sign * (a - e) > 0.0:
        return value, heel
    return v, a


def side_summary(heels_deg, gz_m, e, sign, periodic=None):
    """The summary of one side of a sorted curve from its equilibrium heel e (module doc).

    heels_deg, gz_m : sorted converged samples (deg, m); e : deg; sign : +1 or -1;
    periodic : go on past +-180 deg into the other end of the curve (module doc,
    "periodic"); None: when the samples themselves span a whole turn (full_turn).
    Returns the JSON-ready dict, or None when no heel beyond e was asked on that side.
    """
    if periodic is None:
        periodic = full_turn(heels_deg)
    xs, gs = _side(heels_deg, gz_m, e, sign, periodic)
    if len(xs) == 0:
        return None
    x = np.concatenate([[e], xs])
    lever = np.concatenate([[0.0], sign * gs])
    k, vanishing = _first_drop(x, lever)
    last = len(x) - 1 if k is None else k  # the last sample of the positive range
    i = 1 + int(np.argmax(lever[1 : last + 1]))  # lever[0] is the equilibrium itself
    capsized = capsized_area = None
    if k is None:
        span = area_m_rad = None
    else:
        tol = ZERO_GZ_REL * float(np.max(np.abs(gz_m)))
        capsized, capsized_area = _capsized(x, lever, k, vanishing, sign, tol)
        span = abs(vanishing - e)
        xa = np.radians(np.concatenate([x[: k + 1], [vanishing]]))
        ya = np.concatenate([lever[: k + 1], [0.0]])
        area_m_rad = float(sign * np.sum(0.5 * (ya[1:] + ya[:-1]) * np.diff(xa)))
    max_gz, angle_max = _refined_side_max(heels_deg, gz_m, float(x[i]), float(lever[i]),
                                          sign, e)
    return {
        "max_gz_m": max_gz,
        "angle_of_max_gz_deg": angle_max,
        "angle_of_vanishing_stability_deg": vanishing,
        "range_of_positive_stability_deg": span,
        "area_m_rad": area_m_rad,
        "capsized_equilibrium_heel_deg": capsized,
        "area_vanishing_to_capsized_m_rad": capsized_area,
    }


# The fields of one side of the summary, in the order side_summary returns them.
SIDE_FIELDS = ("max_gz_m", "angle_of_max_gz_deg", "angle_of_vanishing_stability_deg",
               "range_of_positive_stability_deg", "area_m_rad",
               "capsized_equilibrium_heel_deg", "area_vanishing_to_capsized_m_rad")


def two_sided(heels_deg, gz_m, periodic=None):
    """(equilibrium_heel_deg, sides) of sorted converged samples (module doc);
    periodic as in side_summary."""
    e = equilibrium_heel(heels_deg, gz_m)
    if e is None:
        return None, {"positive": None, "negative": None}
    if periodic is None:
        periodic = full_turn(heels_deg)
    return e, {
        "positive": side_summary(heels_deg, gz_m, e, +1, periodic),
        "negative": side_summary(heels_deg, gz_m, e, -1, periodic),
    }


def immersion_heels(heels_deg, freeboard_m, converged, equilibrium_heel_deg):
    """(positive, negative): first heel from the equilibrium where freeboard reaches 0.

    heels_deg            : (n,) deg, any order
    freeboard_m          : (n,) m or None (a state that did not converge)
    converged            : (n,) bool
    equilibrium_heel_deg : the summary's equilibrium heel, or None
    Each is a heel in deg, or None when not reached within the heels asked (module doc).
    Periodic (beyond +-180 deg) when the heels asked span a whole turn, as the sides.
    """
    periodic = full_turn(heels_deg)
    h, f = _converged_curve(heels_deg, freeboard_m, converged)
    e = equilibrium_heel_deg
    if e is None or len(h) == 0 or e < h[0] - HEEL_TOL_DEG or e > h[-1] + HEEL_TOL_DEG:
        return None, None
    f_e = float(np.interp(e, h, f))
    out = []
    for sign in (+1, -1):
        xs, fs = _side(h, f, e, sign, periodic)
        if len(xs) == 0:
            out.append(None)
        elif f_e <= 0.0:
            out.append(float(e))
        else:
            out.append(_first_drop(np.concatenate([[e], xs]), np.concatenate([[f_e], fs]))[1])
    return tuple(out)


def gz_at_or_beyond(heels_deg, gz_m, angle_deg):
    """(the largest GZ at heels >= angle_deg m, its heel deg) of sorted converged samples,
    or (None, None) when none lies there: the refined maximum (report.maximum) when it
    lies at or beyond the angle, else the largest of GZ at the angle (linear between the
    states around it) and the states beyond it."""
    h, g = np.asarray(heels_deg, float), np.asarray(gz_m, float)
    if not len(h) or h[-1] < angle_deg - HEEL_TOL_DEG:
        return None, None
    value, heel, _, _ = maximum_from(h, g, angle_deg, HEEL_TOL_DEG)
    if h[0] <= angle_deg:
        at = float(np.interp(angle_deg, h, g))
        if value is None or at > value:
            return at, float(angle_deg)
    return value, heel


def summary(heels_deg, gz_m, converged, gm0_waterplane_m=None, heel_free=None) -> dict:
    """The stability summary of one curve.

    heels_deg        : (n,) float, deg, any order
    gz_m             : (n,) float or None, m (None / non-finite for a failed state)
    converged        : (n,) bool; non-converged states are left out of everything
    gm0_waterplane_m : float or None, m, passed through (the solver's waterplane GM0)
    heel_free        : (n,) bool or None: the states whose heel was an unknown (the
                       floating attitude of --heel free); such a state is the
                       equilibrium heel and no point of the curve

    Returns the JSON-ready dict of the "summary" of the results document, docs/reference.md (module doc).
    """
    free = [bool(f) for f in heel_free] if heel_free is not None else [False] * len(converged)
    free_heel = None
    for hf, c, hd, gv in zip(free, converged, heels_deg, gz_m):
        if hf and c and hd is not None and gv is not None and free_heel is None:
            free_heel = float(hd)
    imposed = [bool(c) and not f for c, f in zip(converged, free)]
    h, g = _converged_curve(heels_deg, gz_m, imposed)

    gm0 = slope_at_zero(h, g)
    equilibrium, sides = two_sided(h, g, full_turn(heels_deg))
    if free_heel is not None:
        equilibrium = free_heel
    ref, _ = reference_heel(h, g, equilibrium)
    gm_eq = slope_at(h, g, ref) if equilibrium is not None else None

    max_gz = angle_max = vanishing = max_sampled = max_at_end = None
    if ref is not None and len(h):
        max_gz, angle_max, max_sampled, max_at_end = maximum_from(h, g, ref, HEEL_TOL_DEG)
        if max_gz is not None:
            i = int(np.flatnonzero(np.abs(h - _sampled_heel(h, g, ref)) <= HEEL_TOL_DEG)[0])
            vanishing = vanishing_angle(h, g, i)

    def area_from(lo, hi):
        return None if ref is None else area(h, g, ref + lo, ref + hi)

    a030, a040, a3040 = area_from(0.0, 30.0), area_from(0.0, 40.0), area_from(30.0, 40.0)

    gm0_wp = None
    if gm0_waterplane_m is not None and np.isfinite(gm0_waterplane_m):
        gm0_wp = float(gm0_waterplane_m)

    out = {
        "gm0_m": gm0,
        "gm0_waterplane_m": gm0_wp,
        "max_gz_m": max_gz,
        "max_gz_sampled_m": max_sampled,
        "angle_of_max_gz_deg": angle_max,
        "max_gz_at_end_of_range": max_at_end,
        "angle_of_vanishing_stability_deg": vanishing,
        "area_0_30_m_rad": a030,
        "area_0_40_m_rad": a040,
        "area_30_40_m_rad": a3040,
        "ship_criteria": None,
        "equilibrium_heel_deg": equilibrium,
        "gm_equilibrium_m": gm_eq,
        "sides": sides,
    }
    out["ship_criteria"] = _ship_criteria(h, g, out)
    return out


def _sampled_heel(h, g, ref):
    idx = np.flatnonzero(h >= ref - HEEL_TOL_DEG)
    return h[idx[np.argmax(g[idx])]]


def _ship_criteria(h, g, summ) -> dict:
    """The verdicts of the default criteria set (SHIP_SET) on this curve, by the criteria
    package itself, on the summary's own values: the two cannot disagree."""
    from eqsolve.report.criteria import Curve, CurveInput, evaluate_curve, load_criteria

    known = {k: summ[k] for k in ("equilibrium_heel_deg", "angle_of_vanishing_stability_deg",
                                  "gm0_m")}  # fmt: skip
    known["max_gz"] = (summ["max_gz_m"], summ["angle_of_max_gz_deg"],
                       summ["max_gz_at_end_of_range"])  # fmt: skip
    results = evaluate_curve(load_criteria(SHIP_SET), Curve(CurveInput(h, g, known=known)))
    out = {r.criterion.name: r.passed for r in results}
    out["note"] = ship_criteria_note()
    return out
