"""What a hull kind and a bag kind supply: the rows of the kind registries.

A kind is one module (geometry/hulls/<kind>.py, geometry/bags/<kind>.py) that
defines one `KIND` row, listed in the registry of its package
(geometry/hulls/__init__.py, geometry/bags/__init__.py). Everything that
depends on the kind goes through its row: the keys and reading of its table
in the problem file, the validation of its parameters, its mesh, its implicit
description and the distances the physical checks use. Nothing else in
eqsolve branches on a kind.

`read(table)` receives the problem-file loader's table reader
(eqsolve.model.loader; its methods number, length, thickness, vector,
unit_vector, string, like, mesh_not_coarser, check_extent and its `file`,
`data` attributes; length and vector apply the documented bounds of
docs/robustness.md) and returns the
kind's fields of model.problem.Hull or Bag as a dict. Kinds raise
ParameterError (a ValueError that names the key at fault) for bad values, so
that the loader and the checks blame `body.hull.<key>` or `bag[i].<key>`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional


class ParameterError(ValueError):
    """An impossible parameter of a kind; `key` is its key in the table (None: the table)."""

    def __init__(self, key: Optional[str], message: str):
        super().__init__(message)
        self.key = key


@dataclass(frozen=True)
class HullKind:
    """One row of geometry.hulls.HULL_KINDS.

    name     : the `kind` string of [body.hull]
    keys     : every key its table may hold, "kind" included
    read     : loader table -> dict of Hull fields (kind excluded)
    validate : Hull -> None; ValueError (ParameterError) for impossible parameters
    mesh     : Hull -> TriMesh, closed and outward, body frame (validated first)
    phi      : (Hull, p, B) -> phi expression at p = (x, y, z) with backend B
               (geometry.sdf.NUMPY or CASADI), or None: the kind has no closed-form
               implicit (then `implicit` gives a sampled one)
    depth    : (Hull, TriMesh) -> function points (n, 3) -> (n,) m, how deep each
               point is inside the hull (<= 0 outside), for the physical checks
    check    : Hull -> None, the kind's own physical checks before meshing
               (ParameterError naming the key)
    estimate : Hull -> (triangles, grid_cells), floats: what meshing it would cost,
               computed without meshing (grid_cells: the cells of a meshing grid
               over its bounding box, or the nodes of a sampled implicit, 0 when the
               kind has none), so that the work caps (eqsolve.model.bounds) refuse a
               problem before any memory is spent
    implicit : None, or Hull -> geometry.grid_implicit.GridImplicit: the sampled C2
               implicit of a kind without a closed form (phi None), for contact
    """

    name: str
    keys: tuple[str, ...]
    read: Callable
    validate: Callable
    mesh: Callable
    phi: Optional[Callable]
    depth: Callable
    check: Callable = lambda hull: None
    estimate: Callable = lambda hull: (0.0, 0.0)
    implicit: Optional[Callable] = None


@dataclass(frozen=True)
class BagKind:
    """One row of geometry.bags.BAG_KINDS.

    name            : the `kind` string of a [[bag]]
    keys            : the keys of its table besides those every bag has
    read            : loader table -> dict of the kind's Bag fields
    mesh            : Bag -> TriMesh of the design shape (ValueError when impossible)
    signed_distance : (Bag, points (n, 3)) -> (n,) m to the exact design surface, < 0 inside
    estimate        : Bag -> float, the number of triangles its mesh would have,
                      computed without meshing (for the work caps)
    generated       : True: its mesh is generated from the keys `center`, `radius` and
                      `mesh_size`, which its table then has besides `keys`; False: the
                      shape is given whole (a mesh file) and `read` returns the Bag's
                      center, radius and mesh_size itself
    """

    name: str
    keys: tuple[str, ...]
    read: Callable
    mesh: Callable
    signed_distance: Callable
    estimate: Callable = lambda bag: 0.0
    generated: bool = True
