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

Laws (GAS_LAWS, one row each; `register_gas_law` adds one): a row holds the potential
Pi(V) and the absolute pressure p_abs(V) = p_atm - dPi/dV it implies, the latter for
the results (a closed form, checked against the potential's derivative by the tests).

Kernel (cached, calling convention of eqsolve.energy.common):

gas_kernel(law)   x (1, 1) [V], m^3; p (4, 1) [p0_gauge Pa, V0 m^3, p_atm Pa, gamma -]
                  -> energy, J. gamma is read only by laws that use it ("adiabatic";
                  pass anything for "isothermal", e.g. 1.4, to keep one parameter layout).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import casadi as ca
import numpy as np

from eqsolve.energy.common import make_kernel


@dataclass(frozen=True)
class GasLaw:
    """A gas law: its potential (SX, J) and absolute pressure (numpy, Pa), both of
    (V m^3, p0 gauge Pa at V0, V0 m^3, p_atm Pa, gamma -)."""

    name: str
    potential: Callable
    absolute_pressure: Callable


GAS_LAWS: dict[str, GasLaw] = {}


def register_gas_law(law: GasLaw) -> GasLaw:
    """Add (or replace) a row of GAS_LAWS; Bag.gas names it."""
    GAS_LAWS[law.name] = law
    gas_kernel.cache_clear()
    return law


def gas_law(name: str) -> GasLaw:
    """The row of GAS_LAWS called name; ValueError naming the known ones otherwise."""
    if name not in GAS_LAWS:
        raise ValueError(f"gas law must be one of {tuple(GAS_LAWS)}, not {name!r}")
    return GAS_LAWS[name]


def _isothermal_potential(V, p0, V0, p_atm, gamma):
    C = (p0 + p_atm) * V0
    return p_atm * V - C * ca.log(V)


def _isothermal_pressure(V, p0, V0, p_atm, gamma):
    return (p0 + p_atm) * V0 / V


def _adiabatic_potential(V, p0, V0, p_atm, gamma):
    C = (p0 + p_atm) * V0**gamma
    return p_atm * V + C * V ** (1 - gamma) / (gamma - 1)


def _adiabatic_pressure(V, p0, V0, p_atm, gamma):
    return (p0 + p_atm) * (V0 / V) ** gamma


@functools.lru_cache(maxsize=None)
def gas_kernel(law: str = "isothermal") -> ca.Function:
    """(x = [V] m^3, p = [p0_gauge, V0, p_atm, gamma]) -> gas potential, J."""
    row = gas_law(law)
    x = ca.SX.sym("x", 1)
    p = ca.SX.sym("p", 4)
    return make_kernel(f"gas_{law}", x, p, row.potential(x[0], p[0], p[1], p[2], p[3]))


def absolute_pressure(V, p0, V0, p_atm, law: str = "isothermal", gamma: float = 1.4):
    """Absolute gas pressure, Pa, at volume V (m^3, scalar or array)."""
    return gas_law(law).absolute_pressure(np.asarray(V, float), p0, V0, p_atm, gamma)


def gauge_pressure(V, p0, V0, p_atm, law: str = "isothermal", gamma: float = 1.4):
    """Gauge gas pressure, Pa, at volume V (m^3): -dPi/dV of `gas_kernel(law)`."""
    return absolute_pressure(V, p0, V0, p_atm, law, gamma) - p_atm


register_gas_law(GasLaw("isothermal", _isothermal_potential, _isothermal_pressure))
register_gas_law(GasLaw("adiabatic", _adiabatic_potential, _adiabatic_pressure))
