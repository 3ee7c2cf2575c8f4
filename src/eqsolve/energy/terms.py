"""The energy terms of a flexible bag's nodes, one registry row each.

A row (BagTerm) gives, for one bag, its elements: the kernel of one element
(energy.common's convention: x stacks the current positions of the element's j nodes,
3 j coordinates in m; p its numbers; -> J), the (k, j) node indices of the k elements
and their (k, n_p) numbers. nlp sums the kernel over the elements (value, gradient and
Hessian, methods.nlp.assembly.ElementGroup); relax applies minus its gradient as the
nodes' forces (methods.relax.kernels.NodeElementForces). A new term is its kernel's
module and one `register_bag_term` row.

rigid_invariant: the energy is unchanged by a rigid motion of the element's nodes
(membrane, bending), so nlp may evaluate it on the bag's shape without the bag frame's
rotation (methods.nlp.model), which keeps the rotation out of its Hessian.

Rows: gravity (energy.gravity, the lumped node masses), membrane (its law from
energy.membrane_laws), bending (energy.bending, none where the bag's plate bending
stiffness is 0). The terms with more than a bag's nodes in them (water: the methods
integrate the pressure differently; gas, through the volume; straps and contact,
through the body's pose) are built by each method from the kernels of their modules.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import casadi as ca
import numpy as np

from eqsolve.energy.bending import hinge_bending_kernel, hinge_rest_parameters, interior_hinges
from eqsolve.energy.gravity import gravity_node_kernel
from eqsolve.energy.membrane_laws import membrane_law


@dataclass(frozen=True)
class BagElements:
    """The elements of one term on one bag."""

    kernel: ca.Function  # (x (3 j, 1) m, p (n_p, 1)) -> J
    nodes: np.ndarray  # (k, j) int, node indices in the bag's mesh
    params: np.ndarray  # (k, n_p)


@dataclass(frozen=True)
class BagTerm:
    """One row of BAG_TERMS: elements(bag, bag_system, environment) -> BagElements, or
    None when the bag has none of this term."""

    name: str
    elements: Callable
    rigid_invariant: bool


BAG_TERMS: dict[str, BagTerm] = {}


def register_bag_term(term: BagTerm) -> BagTerm:
    """Add (or replace) a row of BAG_TERMS."""
    BAG_TERMS[term.name] = term
    return term


def bag_elements(bag, bag_system, environment) -> list:
    """[(term, BagElements)] of every registered term the bag has, in registry order."""
    out = []
    for term in BAG_TERMS.values():
        el = term.elements(bag, bag_system, environment)
        if el is not None and len(el.nodes):
            out.append((term, el))
    return out


def _membrane(bag, bs, env) -> BagElements:
    """One element per face: [design vertices (9), the law's numbers]."""
    law = membrane_law(bag.membrane)
    faces = bs.mesh.faces
    X0t = bs.mesh.vertices[faces].reshape(-1, 9)
    par = np.tile(np.asarray(law.parameters(bag), float), (len(faces), 1))
    return BagElements(law.kernel(), faces, np.hstack([X0t, par]))


def _bending(bag, bs, env) -> Optional[BagElements]:
    """One element per interior edge, k_b = D / 2: the discrete-shells weight
    (energy.bending) of plate bending stiffness D."""
    D = bag.plate_bending_stiffness
    if D <= 0:
        return None
    hinges = interior_hinges(bs.mesh.faces)
    theta0, l0, A0 = hinge_rest_parameters(bs.mesh.vertices, hinges)
    par = np.column_stack([np.full(len(hinges), D / 2), theta0, l0, A0])
    return BagElements(hinge_bending_kernel(), hinges, par)


def _gravity(bag, bs, env) -> BagElements:
    """One element per node: its lumped mass times g."""
    n = len(bs.mesh.vertices)
    return BagElements(gravity_node_kernel(), np.arange(n)[:, None],
                       (bs.node_mass * env.gravity)[:, None])


# In this order nlp sums the groups (the order of its floating-point sums).
register_bag_term(BagTerm("gravity", _gravity, rigid_invariant=False))
register_bag_term(BagTerm("membrane", _membrane, rigid_invariant=True))
register_bag_term(BagTerm("bending", _bending, rigid_invariant=True))
