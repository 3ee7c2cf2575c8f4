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

    @property
    def enclosed_volume(self) -> float:
        """m^3: the volume the closed mesh encloses (divergence theorem, sum of det / 6)."""
        tri = self.triangles
        return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)

    def transformed(self, fn) -> "TriMesh":
        """The same connectivity with vertices mapped by fn((n, 3)) -> (n, 3)."""
        return TriMesh(np.asarray(fn(self.vertices), float), self.faces)
