"""Shared conventions of the per-element energy kernels.

Every kernel is a small scalar-valued casadi.Function built from SX with the
calling convention

    kernel(x, p) -> value

x : (n_x, 1) the element's node coordinates stacked as a column, m
    (or the unknown itself, e.g. a volume in m^3 for the gas term);
p : (n_p, 1) the element's parameters, SI units;
value : (1, 1) the element's energy in J (volumes in m^3 for the volume kernels).

Inputs are named "x" and "p"; the output "energy" (or "volume"). The NLP maps
the kernels over thousands of elements (`kernel.map(n)`) and assembles the
element Hessians itself; `with_derivatives` gives the value, gradient and
Hessian of one element in one Function for that.
"""

from __future__ import annotations

import functools

import casadi as ca


def make_kernel(name: str, x: ca.SX, p: ca.SX, value: ca.SX, out: str = "energy") -> ca.Function:
    """A named casadi.Function (x, p) -> value, x and p dense SX columns."""
    return ca.Function(name, [x, p], [value], ["x", "p"], [out])


@functools.lru_cache(maxsize=None)
def with_derivatives(kernel: ca.Function) -> ca.Function:
    """(x, p) -> (value, gradient (n_x, 1), Hessian (n_x, n_x) dense) of a kernel.

    The derivatives are with respect to x only; p is held fixed.
    """
    x = ca.SX.sym("x", kernel.size1_in(0), kernel.size2_in(0))
    p = ca.SX.sym("p", kernel.size1_in(1), kernel.size2_in(1))
    v = kernel(x, p)
    H, g = ca.hessian(v, x)
    return ca.Function(
        kernel.name() + "_derivs",
        [x, p],
        [v, g, ca.densify(H)],
        ["x", "p"],
        [kernel.name_out(0), "grad", "hess"],
    )


#: Differences below this, in m, are treated as zero by `guard`. Exact zeros
#: are not enough: with heights of 1e-300 m the products of two differences
#: underflow to 0 and the unused branch turns NaN all the same. At 1e-30 m the
#: unused branches stay finite (their worst terms are ~ z^4 / d^4), and a used
#: denominator (always a wet-minus-dry difference, |d| >= |z_wet|) is only
#: replaced when the term it divides is itself below 1e-60 m^2.
TINY_LENGTH = 1e-30


def guard(d: ca.SX, tiny: float = TINY_LENGTH) -> ca.SX:
    """d with |d| < tiny replaced by 1: denominators of an if_else branch that may be unused.

    CasADi evaluates both branches of an if_else; a 0/0 or an overflow there
    is NaN in the partials and poisons reverse-mode derivatives even though the
    branch is not selected.
    """
    return ca.if_else(ca.fabs(d) < tiny, 1.0, d)
