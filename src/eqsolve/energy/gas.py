"""Potential of the gas sealed in one bag, as a function of the bag's volume.

The bag's volume enters the NLP as its own unknown V (docs/theory-energy.md, with
the equality constraint V = Vol(x)), so the kernel is a function of V alone.
With p0 the gauge design pressure at the design volume V0 and p_atm the
atmospheric pressure (all Pa, volumes m^3):

isothermal:  Pi(V) = p_atm V - C ln V,                     C = (p0 + p_atm) V0
adiabatic:   Pi(V) = p_atm V + C V^(1 - gamma)/(gamma - 1), C = (p0 + p_atm) V0^gamma

so that dPi/dV = -(gauge pressure) = p_atm - p_abs(V) with
p_abs = C / V (isothermal, Boyle) or C / V^gamma (adiabatic). The atmosphere
pushing on the outside is the p_atm V term. Pi is defined up to a constant
(ln V of a dimensional V); only differences and derivatives matter.

Kernel (cached, calling convention of eqsolve.energy.common):

gas_kernel(law)   x (1, 1) [V], m^3; p (4, 1) [p0_gauge Pa, V0 m^3, p_atm Pa, gamma -]
                  -> energy, J. gamma is read only by "adiabatic" (pass anything
                  for "isothermal", e.g. 1.4, to keep one parameter layout).
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from eqsolve.energy.common import make_kernel

LAWS = ("isothermal", "adiabatic")


def _check_law(law: str) -> None:
    if law not in LAWS:
        raise ValueError(f"gas law must be one of {LAWS}, not {law!r}")


@functools.lru_cache(maxsize=None)
def gas_kernel(law: str = "isothermal") -> ca.Function:
    """(x = [V] m^3, p = [p0_gauge, V0, p_atm, gamma]) -> gas potential, J."""
    _check_law(law)
    x = ca.SX.sym("x", 1)
    p = ca.SX.sym("p", 4)
    V = x[0]
    p0, V0, p_atm, gamma = p[0], p[1], p[2], p[3]
    if law == "isothermal":
        C = (p0 + p_atm) * V0
        energy = p_atm * V - C * ca.log(V)
    else:
        C = (p0 + p_atm) * V0**gamma
        energy = p_atm * V + C * V ** (1 - gamma) / (gamma - 1)
    return make_kernel(f"gas_{law}", x, p, energy)


def absolute_pressure(V, p0, V0, p_atm, law: str = "isothermal", gamma: float = 1.4):
    """Absolute gas pressure, Pa, at volume V (m^3, scalar or array)."""
    _check_law(law)
    V = np.asarray(V, float)
    if law == "isothermal":
        return (p0 + p_atm) * V0 / V
    return (p0 + p_atm) * (V0 / V) ** gamma


def gauge_pressure(V, p0, V0, p_atm, law: str = "isothermal", gamma: float = 1.4):
    """Gauge gas pressure, Pa, at volume V (m^3): -dPi/dV of `gas_kernel(law)`."""
    return absolute_pressure(V, p0, V0, p_atm, law, gamma) - p_atm
