"""The problem file's quantities: lengths, thicknesses, coordinates, each within its bound.

ProblemTable is the shared table reader (eqsolve.tables.Table) with the documented
bounds of a problem file (eqsolve.model.bounds, docs/robustness.md) applied to what it
reads: a length, a skin thickness, a point, a direction, a kind's parameter. The
section readers (eqsolve.model.schema) and the hull and bag kinds' readers
(geometry.kinds, `read(table)`) get one of these.
"""

from __future__ import annotations

import math

import numpy as np

from eqsolve.errors import InputError
from eqsolve.model import bounds as B
from eqsolve.tables import MISSING, Table, as_number, check_range, describe


class ProblemTable(Table):
    """One table of a problem file (eqsolve.tables.Table and the bounds of module doc)."""

    def string(self, key, default=MISSING, nonempty=True, choices=None, max_chars=None,
               printable=False):
        """A string of at most max_chars (None: MAX_NAME_CHARS) characters."""
        limit = B.MAX_NAME_CHARS if max_chars is None else max_chars
        return super().string(key, default, nonempty, choices, limit, printable)

    def length(self, key, default=MISSING):
        """A length in [MIN_LENGTH, MAX_LENGTH] m: a size, radius, length or mesh size."""
        return self.number(key, default, gt=0.0, ge=B.MIN_LENGTH, le=B.MAX_LENGTH)

    def thickness(self, key, default=MISSING):
        """A skin or strap thickness in [MIN_THICKNESS, MAX_THICKNESS] m."""
        return self.number(key, default, gt=0.0, ge=B.MIN_THICKNESS, le=B.MAX_THICKNESS)

    def vector(self, key, n=3, gt=None, length=False):
        """n numbers; each a coordinate (|x| <= MAX_COORDINATE), or with length=True
        a length in [MIN_LENGTH, MAX_LENGTH] (a box's size); gt: a lower bound."""
        value = self.get(key)
        if not isinstance(value, list) or len(value) != n:
            raise self.error(key, f"must be an array of {n} numbers, got {describe(value)}")
        out = []
        for i, v in enumerate(value):
            field = f"{self.field(key)}[{i}]"
            if length:
                out.append(check_range(self.file, field, v, gt, B.MIN_LENGTH, None, B.MAX_LENGTH))
            else:
                out.append(_coordinate(self.file, field, check_range(self.file, field, v, gt)))
        return tuple(out)

    def unit_vector(self, key):
        v = self.vector(key)
        norm = math.sqrt(sum(c * c for c in v))
        if not norm > 0.0:
            raise self.error(key, "must be a nonzero direction, got [0, 0, 0]")
        return tuple(c / norm for c in v)

    def check_extent(self, key, points, what) -> None:
        """Every coordinate of `points` (array-like, m) within MAX_COORDINATE, else an
        error naming `key` (for shapes whose points are not keys of the file)."""
        worst = float(np.abs(np.asarray(points, float)).max(initial=0.0))
        if not worst <= B.MAX_COORDINATE:
            raise self.error(
                key, f"{what} reaches a coordinate of {worst:g} m, more than the limit of "
                f"{B.MAX_COORDINATE:g} m",
            )  # fmt: skip

    def mesh_not_coarser(self, mesh_size, limit, what) -> None:
        """`mesh_size` (the table's mesh_size key, m) resolves a shape dimension `limit`."""
        if mesh_size > limit:
            raise self.error(
                "mesh_size",
                f"{mesh_size:g} m is coarser than {what} ({limit:g} m): "
                "the mesh would not resolve the shape",
            )

    def like(self, key, default):
        """The value of `key` checked against the type (and tuple length) of `default`."""
        return like(self.file, self.field(key), self.data[key], default)


def _coordinate(file, field, x):
    if not abs(x) <= B.MAX_COORDINATE:
        raise InputError(file, field, f"must be at most {B.MAX_COORDINATE:g} m in magnitude "
                         f"(the bound on every coordinate), got {x:g}")  # fmt: skip
    return x


def like(file, field, value, default):
    """`value` checked against the type (and, for a tuple, the length) of `default`."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise InputError(file, field, f"must be true or false, got {describe(value)}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(file, field, f"must be an integer, got {describe(value)}")
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise InputError(file, field, f"must be a string, got {describe(value)}")
        return value
    if isinstance(default, (tuple, list)):
        if not isinstance(value, list) or len(value) != len(default):
            raise InputError(
                file, field, f"must be an array of {len(default)} values, got {describe(value)}"
            )
        return tuple(
            like(file, f"{field}[{i}]", v, d) for i, (v, d) in enumerate(zip(value, default))
        )
    # Parameters read this way are lengths (m) or angles (degrees): the coordinate bound.
    out = as_number(file, field, value)
    if not abs(out) <= B.MAX_COORDINATE:
        raise InputError(
            file, field, f"must be at most {B.MAX_COORDINATE:g} in magnitude, got {out:g}"
        )
    return out
