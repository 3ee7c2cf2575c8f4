"""The discretised system shared by every method: meshes, lumped masses, strap nodes.

Everything here is in the body frame (m, kg). Built once per run from a Problem.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eqsolve.geometry import bag_mesh, hull_mesh, strap_attach_nodes
from eqsolve.geometry.mesh import TriMesh
from eqsolve.model.problem import Problem


@dataclass(frozen=True)
class BagSystem:
    """One bag, discretised.

    mesh         : design shape, body frame
    node_mass    : (n,) kg, the bag's mass lumped on its nodes by tributary area,
                   plus half of each of its straps' mass on the strap's attach node
    strap_nodes  : (k,) int, the attach node of each of its straps
    strap_index  : (k,) int, index of each strap in Problem.straps
    strap_rest   : (k,) m, rest length of each strap as meshed: the file's length plus
                   the distance the attach point moved when snapped to the nearest node,
                   so a strap keeps its intended slack or pretension on any mesh
    design_volume: m^3, enclosed volume of the meshed design shape
    """

    mesh: TriMesh
    node_mass: np.ndarray
    strap_nodes: np.ndarray
    strap_index: np.ndarray
    strap_rest: np.ndarray
    design_volume: float


@dataclass(frozen=True)
class System:
    """The discretised problem.

    hull       : body-frame hull mesh
    bags       : BagSystem per Problem.bags entry, same order
    body_mass  : kg, the rigid body plus half of every strap (lumped on its anchor)
    body_cg    : (3,) m, centre of gravity of body_mass (body frame)
    G          : (3,) m, the rigid body's CG of the pose (docs/reference.md, frames and signs)
    """

    problem: Problem
    hull: TriMesh
    bags: tuple
    body_mass: float
    body_cg: np.ndarray
    G: np.ndarray

    @property
    def total_mass(self) -> float:
        return self.body_mass + sum(float(b.node_mass.sum()) for b in self.bags)

    def rigid_cg(self) -> np.ndarray:
        """(3,) m: CG of the whole system with every bag at its design shape."""
        m = self.body_mass * self.body_cg
        for b in self.bags:
            m = m + b.node_mass @ b.mesh.vertices
        return m / self.total_mass


def lumped_area_weights(mesh: TriMesh) -> np.ndarray:
    """(n,) fraction of the surface area attributed to each node (sums to 1)."""
    tri = mesh.triangles
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    w = np.zeros(len(mesh.vertices))
    for k in range(3):
        np.add.at(w, mesh.faces[:, k], area / 3.0)
    return w / w.sum()


def enclosed_volume(mesh: TriMesh) -> float:
    tri = mesh.triangles
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


def build_system(problem: Problem) -> System:
    hull = hull_mesh(problem.body.hull)
    G = np.asarray(problem.body.center_of_gravity, float)
    body_mass = problem.body.mass
    body_moment = body_mass * G
    bags = []
    for bag in problem.bags:
        mesh = bag_mesh(bag)
        node_mass = bag.mass * lumped_area_weights(mesh)
        idx = np.array([i for i, s in enumerate(problem.straps) if s.bag == bag.name], int)
        attach = np.array([problem.straps[i].attach for i in idx], float).reshape(-1, 3)
        nodes = strap_attach_nodes(mesh, attach) if len(idx) else np.zeros(0, int)
        rest = []
        for i, n in zip(idx, nodes):
            s = problem.straps[i]
            anchor = np.asarray(s.anchor, float)
            rest.append(s.length + np.linalg.norm(mesh.vertices[n] - anchor)
                        - np.linalg.norm(np.asarray(s.attach, float) - anchor))
            node_mass[n] += 0.5 * s.mass
            body_mass += 0.5 * s.mass
            body_moment = body_moment + 0.5 * s.mass * np.asarray(s.anchor, float)
        bags.append(BagSystem(mesh, node_mass, np.asarray(nodes, int), idx, np.asarray(rest, float),
                              enclosed_volume(mesh)))
    return System(problem, hull, tuple(bags), body_mass, body_moment / body_mass, G)
