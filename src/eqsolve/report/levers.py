"""Heeling levers drawn on a GZ curve: their intercepts and the areas between.

A heeling lever l(phi) (m) is a heeling moment divided by the weight, as a function of
heel. Three kinds:

    wind      l = P A Z / W cos^n(phi)       P wind pressure (Pa), A projected lateral
                                             area (m^2), Z its lever arm (m), W weight (N)
    table     l interpolated linearly in (heel_deg, lever_m), held at its end values
    constant  l = l0

The GZ curve is the piecewise-linear curve through the converged states (the same
interpolation as the areas of report.stability). Measured from the equilibrium heel e
toward positive heel:

    first intercept   phi_1: the first heel >= e where GZ - l turns from < 0 to >= 0
                      (the static heel under the lever)
    second intercept  phi_2: the first heel > phi_1 where GZ - l falls back below 0
    residual area     the integral of (GZ - l) dphi from phi_1 to an end (m rad)
    area ratio        the weather criterion's b / a (IMO 2008 IS Code, part A 2.3): the
                      gust lever l2 = gust_factor * l; phi_0 the first intercept of the
                      steady lever l; a = integral of (l2 - GZ) from phi_0 - roll_back to
                      the first intercept of l2, b = integral of (GZ - l2) from there to
                      min(end, the second intercept of l2)

Intercepts are exact roots of the piecewise-linear GZ minus the lever (each bracket
solved by Brent's method); areas are integrated on a grid of 0.05 deg refined between
the states, exact for the linear GZ and second order in the lever's curvature.

Everything here is pure: arrays in, numbers out (None where the curve does not reach an
answer: no intercept within the heels solved, an end beyond them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy.optimize import brentq

# the lever kinds themselves are data of the criteria and problem files
from eqsolve.model.levers import (  # noqa: F401
    HeelingLever, constant_lever, cos_lever, table_lever, wind_lever,
)  # fmt: skip

FINE_STEP_DEG = 0.05  # the integration grid between states


def _gz(heels_deg, gz_m):
    return lambda x: np.interp(x, heels_deg, gz_m)


def _root(f, a, b):
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return float(a)
    if fb == 0.0:
        return float(b)
    return float(brentq(f, a, b, xtol=1e-10))


def _fine_grid(heels_deg, lo, hi):
    """Heels from lo to hi (deg): the states between and a FINE_STEP_DEG subdivision."""
    n = max(int(np.ceil((hi - lo) / FINE_STEP_DEG)), 1)
    inside = heels_deg[(heels_deg > lo) & (heels_deg < hi)]
    return np.unique(np.concatenate([np.linspace(lo, hi, n + 1), inside]))


def _residual(heels_deg, gz_m, lever):
    gz = _gz(heels_deg, gz_m)
    return lambda x: float(gz(x) - lever(x))


def first_intercept(heels_deg, gz_m, lever, from_deg) -> Optional[float]:
    """The first heel >= from_deg where GZ - l turns from < 0 to >= 0; from_deg itself
    when GZ >= l there already; None when GZ stays below l over the heels solved."""
    h = np.asarray(heels_deg, float)
    if len(h) < 2 or from_deg < h[0] or from_deg > h[-1]:
        return None
    f = _residual(h, gz_m, lever)
    x = _fine_grid(h, from_deg, h[-1])
    r = np.array([f(v) for v in x])
    if r[0] >= 0.0:
        return float(from_deg)
    k = np.flatnonzero((r[:-1] < 0.0) & (r[1:] >= 0.0))
    return None if not len(k) else _root(f, x[k[0]], x[k[0] + 1])


def second_intercept(heels_deg, gz_m, lever, first_deg) -> Optional[float]:
    """The first heel > first_deg where GZ - l falls back below 0, or None."""
    h = np.asarray(heels_deg, float)
    if first_deg is None or first_deg >= h[-1]:
        return None
    f = _residual(h, gz_m, lever)
    x = _fine_grid(h, first_deg, h[-1])
    r = np.array([f(v) for v in x])
    k = np.flatnonzero((r[:-1] >= 0.0) & (r[1:] < 0.0))
    return None if not len(k) else _root(f, x[k[0]], x[k[0] + 1])


def area_between(heels_deg, gz_m, lever, lo_deg, hi_deg) -> Optional[float]:
    """Integral of (GZ - l) dphi over [lo, hi] deg, phi in rad (m rad); None when the
    interval leaves the heels solved."""
    h = np.asarray(heels_deg, float)
    if lo_deg is None or hi_deg is None or lo_deg < h[0] - 1e-9 or hi_deg > h[-1] + 1e-9:
        return None
    if hi_deg <= lo_deg:
        return 0.0
    x = _fine_grid(h, lo_deg, hi_deg)
    y = np.interp(x, h, gz_m) - lever(x)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(np.radians(x))))


@dataclass(frozen=True)
class LeverAnswer:
    """A lever on a curve: its intercepts and the residual area to `end_deg`."""

    first_intercept_deg: Optional[float]
    second_intercept_deg: Optional[float]
    end_deg: Optional[float]
    residual_area_m_rad: Optional[float]


def lever_on_curve(heels_deg, gz_m, lever, equilibrium_deg, end_deg=None) -> LeverAnswer:
    """Intercepts measured from the equilibrium heel, and the residual area from the
    first intercept to min(end_deg, the second intercept) (end_deg None: the second
    intercept alone)."""
    phi1 = first_intercept(heels_deg, gz_m, lever, equilibrium_deg)
    phi2 = second_intercept(heels_deg, gz_m, lever, phi1)
    ends = [v for v in (end_deg, phi2) if v is not None]
    end = min(ends) if ends else None
    area = None if phi1 is None or end is None else area_between(
        heels_deg, gz_m, lever, phi1, max(end, phi1))
    return LeverAnswer(phi1, phi2, end, area)


def area_ratio(heels_deg, gz_m, lever, equilibrium_deg, roll_back_deg,
               gust_factor=1.5, end_deg=None) -> Optional[float]:
    """The weather criterion's b / a (module doc), or None when the curve does not
    reach its areas."""
    phi0 = first_intercept(heels_deg, gz_m, lever, equilibrium_deg)
    if phi0 is None:
        return None
    l2 = HeelingLever(f"{lever.name} x {gust_factor:g}", lever.kind,
                      lambda h: gust_factor * lever(h))
    start = phi0 - roll_back_deg
    phi_g = first_intercept(heels_deg, gz_m, l2, phi0)  # GZ = l < l2 at phi0
    if phi_g is None:
        return None
    phi_c = second_intercept(heels_deg, gz_m, l2, phi_g)
    ends = [v for v in (end_deg, phi_c) if v is not None]
    if not ends:
        return None
    a = area_between(heels_deg, gz_m, l2, start, phi_g)
    b = area_between(heels_deg, gz_m, l2, phi_g, min(ends))
    if a is None or b is None:
        return None
    a = -a  # the lever above GZ before its intercept
    return None if a <= 0.0 else float(b / a)
