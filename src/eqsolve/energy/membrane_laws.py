"""The membrane laws a flexible bag can have (Bag.membrane), one registry row each.

A law is a triangle kernel of energy.common's convention,

    x (9, 1) [x1; x2; x3] current vertices, m;
    p (9 + n, 1) [X1; X2; X3 design vertices m; the law's n numbers] -> energy, J,

and the function that reads those n numbers off the bag. nlp sums the kernel over the
bag's faces, relax applies minus its gradient, physics.fields reads the stress off
its gradient: a new law is its kernel's module and one `register_membrane_law` row.

wrinkled(bag, X, faces, X0, cauchy) -> (m,) bool, the faces the law calls wrinkled;
None: those whose smaller principal Cauchy stress (cauchy[:, 1]) is compressive.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

from eqsolve.energy.membrane import svk_triangle_kernel
from eqsolve.energy.tension_field import TAUT, tension_field_kernel, wrinkle_state


@dataclass(frozen=True)
class MembraneLaw:
    """One row of MEMBRANE_LAWS (module doc)."""

    name: str
    kernel: Callable  # () -> casadi.Function, cached
    parameters: Callable  # (model.problem.Bag) -> list of the law's numbers
    wrinkled: Optional[Callable] = None


MEMBRANE_LAWS: dict[str, MembraneLaw] = {}


def register_membrane_law(law: MembraneLaw) -> MembraneLaw:
    """Add (or replace) a row of MEMBRANE_LAWS; Bag.membrane names it."""
    MEMBRANE_LAWS[law.name] = law
    return law


def membrane_law(name: str) -> MembraneLaw:
    """The row called name; ValueError naming the known ones otherwise."""
    if name not in MEMBRANE_LAWS:
        raise ValueError(f"membrane law must be one of {tuple(MEMBRANE_LAWS)}, not {name!r}")
    return MEMBRANE_LAWS[name]


def _material(bag) -> list:
    return [bag.youngs_modulus, bag.poisson_ratio, bag.thickness]


def _tension_field_wrinkled(bag, X, faces, X0, cauchy):
    return wrinkle_state(X, faces, X0, bag.poisson_ratio) != TAUT


register_membrane_law(MembraneLaw("svk", svk_triangle_kernel, _material))
register_membrane_law(MembraneLaw(
    "tension-field", tension_field_kernel, lambda bag: _material(bag) + [bag.membrane_width],
    _tension_field_wrinkled))
