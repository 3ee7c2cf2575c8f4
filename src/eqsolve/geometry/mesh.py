"""The triangle-mesh value type shared by geometry, hydrostatics and the solvers."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class TriMesh(NamedTuple):
    """A closed, outward-oriented triangle mesh.

    vertices : (n, 3) float, m
    faces    : (m, 3) int, counter-clockwise seen from outside (normals outward)
    """

    vertices: np.ndarray
    faces: np.ndarray

    @property
    def triangles(self) -> np.ndarray:
        """(m, 3, 3) float, m: the vertex coordinates of every face."""
        return self.vertices[self.faces]

    def transformed(self, fn) -> "TriMesh":
        """The same connectivity with vertices mapped by fn((n, 3)) -> (n, 3)."""
        return TriMesh(np.asarray(fn(self.vertices), float), self.faces)
