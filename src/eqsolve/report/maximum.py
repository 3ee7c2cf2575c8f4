"""The maximum of a GZ curve between its states, and the angle where it occurs.

The sampled maximum moves with the heel step (the true peak lies between states), and so
does every answer built on it (the limiting CG). The refined maximum is the maximum of
the cubic spline through the states (not-a-knot ends) on the two intervals beside the
largest sampled GZ: fourth order in the heel step where the curve is smooth.

A spline overshoots where the curve has a kink (a bag leaving the water, a strap going
slack), so the refinement is accepted only when it stays within the bracket the samples
allow: above the sampled maximum by no more than the larger rise of GZ into it from
either neighbour. Otherwise, and when the sampled maximum is the first or last state
(the peak is not bracketed), the sampled maximum is returned as it is.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline


def refined_maximum(heels_deg, gz_m) -> tuple[float, float]:
    """(max GZ m, its heel deg) from sorted, distinct, finite heels and their GZ."""
    h = np.asarray(heels_deg, float)
    g = np.asarray(gz_m, float)
    k = int(np.argmax(g))
    if k == 0 or k == len(h) - 1 or len(h) < 4:
        return float(g[k]), float(h[k])
    return refine_at(h, g, k)


def maximum_from(heels_deg, gz_m, start_deg, tol_deg=1e-9):
    """(max GZ m, its heel deg, the sampled max GZ m, at the last heel) over the heels
    >= start_deg of sorted, distinct, finite samples; Nones when none lies there.

    The sampled maximum over those heels is refined as refined_maximum does, with the
    spline through every state (its neighbours below start_deg included); a refined
    peak that falls below start_deg is not one of these heels' and the sampled maximum
    stands. At the last heel (GZ may still rise beyond), nothing is refined.
    """
    h = np.asarray(heels_deg, float)
    g = np.asarray(gz_m, float)
    idx = np.flatnonzero(h >= start_deg - tol_deg)
    if not len(idx):
        return None, None, None, None
    k = int(idx[np.argmax(g[idx])])
    sampled = float(g[k])
    at_end = bool(k == len(h) - 1)
    if k == 0 or at_end or len(h) < 4:
        return sampled, float(h[k]), sampled, at_end
    value, angle = refine_at(h, g, k)
    if angle < start_deg - tol_deg:
        return sampled, float(h[k]), sampled, at_end
    return value, angle, sampled, at_end


def refine_at(h, g, k):
    """refined_maximum's refinement around the sampled peak at index k."""
    spline = CubicSpline(h, g, bc_type="not-a-knot")
    x = np.linspace(h[k - 1], h[k + 1], 801)
    y = spline(x)
    j = int(np.argmax(y))
    rise = max(g[k] - g[k - 1], g[k] - g[k + 1])
    if y[j] < g[k] or y[j] > g[k] + rise:
        return float(g[k]), float(h[k])
    lo, hi = x[max(j - 1, 0)], x[min(j + 1, len(x) - 1)]
    d = spline.derivative()
    if d(lo) > 0.0 > d(hi):
        from scipy.optimize import brentq
        xm = brentq(d, lo, hi, xtol=1e-10)
        return float(spline(xm)), float(xm)
    return float(y[j]), float(x[j])
