"""The stability summary of a GZ curve (docs/reference.md, "summary"): pure numpy, no I/O.

Every value is computed from the converged states only and is None (JSON null) when
the heels asked for do not reach it: no guess, no extrapolation beyond the samples.

Definitions (angles in degrees on the outside, radians inside the integrals):

gm0_m
    dGZ/dphi at phi = 0, per radian (m). From the converged states nearest 0:
    with 0 sampled and a neighbour on each side, the second-order three-point
    difference (the central difference for even spacing); with 0 sampled and
    neighbours on one side only, the one-sided difference from 0 to the next;
    with 0 not sampled (or not converged) but bracketed, the central difference
    through the two bracketing states; None when 0 lies outside the converged heels.
max_gz_m, angle_of_max_gz_deg
    The largest sampled GZ over the converged states with heel >= 0 and its heel.
    Deliberately the sampled maximum, not a parabola vertex: it is a value the
    solver computed, and it equals max(gz_m) of the states in the document.
    max_gz_at_end_of_range tells when that maximum sits at the largest heel asked
    (GZ may still rise beyond).
angle_of_vanishing_stability_deg
    The first heel after the maximum where GZ changes sign from + to -, by linear
    interpolation between the two states around the change; None if not reached.
area_0_30_m_rad, area_0_40_m_rad, area_30_40_m_rad
    Integral of GZ d(phi) over the range, phi in rad, by the trapezoid rule over the
    converged states inside the range; an end that is not a sample but is bracketed
    is interpolated linearly. None when the converged heels do not cover the range.
ship_criteria
    The general intact stability criteria for ships of the IMO 2008 IS Code,
    resolution MSC.267(85), Part A, 2.2 (2.2.1 areas, 2.2.2 GZ at >= 30 deg,
    2.2.3 angle of max GZ, 2.2.4 GM0), each True/False, None when not computable.
    For reference only: rotorcraft flotation rules set no such criteria.
"""

from __future__ import annotations

import numpy as np

HEEL_TOL_DEG = 1e-9  # two heels closer than this are the same heel

# IMO 2008 IS Code (MSC.267(85)) Part A, 2.2: general criteria for ships.
AREA_0_30_MIN = 0.055  # m rad, 2.2.1
AREA_0_40_MIN = 0.090  # m rad, 2.2.1 (40 deg or the flooding angle, if less)
AREA_30_40_MIN = 0.030  # m rad, 2.2.1
GZ_AT_30_MIN = 0.20  # m, 2.2.2, at a heel >= 30 deg
ANGLE_OF_MAX_GZ_MIN = 25.0  # deg, 2.2.3 (preferably > 30)
GM0_MIN = 0.15  # m, 2.2.4

SHIP_CRITERIA_NOTE = (
    "IMO 2008 Intact Stability Code (resolution MSC.267(85), Part A, 2.2) general "
    "criteria for ships: area 0-30 deg >= 0.055 m rad, area 0-40 deg >= 0.090 m rad, "
    "area 30-40 deg >= 0.030 m rad, GZ >= 0.20 m at a heel >= 30 deg, angle of max GZ "
    ">= 25 deg, GM0 >= 0.15 m. Shown for reference only: rotorcraft flotation "
    "rules set no such criteria. null: not computable from the heels asked."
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


def _at_least(value, limit):
    return None if value is None else bool(value >= limit)


def summary(heels_deg, gz_m, converged, gm0_waterplane_m=None) -> dict:
    """The stability summary of one curve.

    heels_deg        : (n,) float, deg, any order
    gz_m             : (n,) float or None, m (None / non-finite for a failed state)
    converged        : (n,) bool; non-converged states are left out of everything
    gm0_waterplane_m : float or None, m, passed through (the solver's waterplane GM0)

    Returns the JSON-ready dict of the "summary" of the results document, docs/reference.md (module doc).
    """
    h, g = _converged_curve(heels_deg, gz_m, converged)

    gm0 = slope_at_zero(h, g)

    pos = np.flatnonzero(h >= -HEEL_TOL_DEG)
    max_gz = angle_max = vanishing = None
    max_at_end = None
    if len(pos):
        i = int(pos[np.argmax(g[pos])])
        max_gz, angle_max = float(g[i]), float(h[i])
        max_at_end = bool(i == len(h) - 1)
        vanishing = vanishing_angle(h, g, i)

    a030 = area(h, g, 0.0, 30.0)
    a040 = area(h, g, 0.0, 40.0)
    a3040 = area(h, g, 30.0, 40.0)

    beyond_30 = h >= 30.0 - HEEL_TOL_DEG
    gz_30 = bool(g[beyond_30].max() >= GZ_AT_30_MIN) if beyond_30.any() else None

    if angle_max is None:
        angle_ok = None
    elif angle_max >= ANGLE_OF_MAX_GZ_MIN:
        angle_ok = True
    elif max_at_end:
        angle_ok = None  # GZ still rising at the last heel asked: the max may lie beyond
    else:
        angle_ok = False

    gm0_wp = None
    if gm0_waterplane_m is not None and np.isfinite(gm0_waterplane_m):
        gm0_wp = float(gm0_waterplane_m)

    return {
        "gm0_m": gm0,
        "gm0_waterplane_m": gm0_wp,
        "max_gz_m": max_gz,
        "angle_of_max_gz_deg": angle_max,
        "max_gz_at_end_of_range": max_at_end,
        "angle_of_vanishing_stability_deg": vanishing,
        "area_0_30_m_rad": a030,
        "area_0_40_m_rad": a040,
        "area_30_40_m_rad": a3040,
        "ship_criteria": {
            "area_0_30": _at_least(a030, AREA_0_30_MIN),
            "area_0_40": _at_least(a040, AREA_0_40_MIN),
            "area_30_40": _at_least(a3040, AREA_30_40_MIN),
            "gz_at_30_or_more": gz_30,
            "angle_of_max_gz": angle_ok,
            "gm0": _at_least(gm0, GM0_MIN),
            "note": SHIP_CRITERIA_NOTE,
        },
    }
