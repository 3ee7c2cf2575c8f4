"""relax, the model: the forces of the paper's damped pressure method (numpy).

Unknowns (docs/relax.md, "Equations"): the rigid body's heave h (m) and trim theta
(rad) at the imposed heel phi, pose of docs/reference.md, frames and signs,

    X = Rx(phi) Ry(theta) (x - G) + (0, 0, h),

so that d X / d theta is a rotation about the heeled transverse axis a = Rx(phi) y
through c = (0, 0, h); and the world positions X_i (n, 3) of every node of every
flexible bag. Rigid bags are part of the body.

Forces, all in N (world frame unless said):

- water, per triangle e (hull, rigid and flexible bags): the uniform pressure of
  its centroid depth, p_e = rho g max(-z_centroid, 0), along the inward normal,
  f_e = -p_e n_e A_e, one third to each vertex (the paper's assumption, section
  2.3; nlp integrates the linear pressure exactly);
- gas, per flexible bag: gauge pressure p_g(V) = -dPi/dV of energy.gas's potential at
  the current enclosed volume (fixed gas amount), +p_g n_e A_e on each face;
- the terms of the bags' nodes (energy.terms, the rows nlp sums too): minus the
  gradient of the membrane (its law, energy.membrane_laws), the bending hinges
  (k_b = D / 2, none when the plate bending stiffness D is 0) and the gravity of the
  physical masses (mass scaling changes inertia, never loads);
- straps: minus the gradient of energy.strap's kernel (tension T = EA max(L - L0, 0)
  / L0 from the body anchor to the attach node), the anchor's share on the body;
- contact: energy.contact's penalty between flexible-bag nodes and the hull implicit
  phi (body frame): depth d = -phi / |grad phi| (> 0 inside), force k_c d along
  grad phi / |grad phi| on the node, the reaction on the body at the node.

Damping (element pressure -c v, c in Pa s/m = N s/m^3) is applied by the
integrator (relax_dynamics), with the lumped areas and the 2x2 body matrix here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import scipy.sparse as sps

from eqsolve.energy.common import with_derivatives
from eqsolve.energy.contact import penalty_forces
from eqsolve.energy.gas import gas_kernel
from eqsolve.energy.strap import axial_stiffness, strap_kernel
from eqsolve.energy.terms import bag_elements
from eqsolve.geometry import hull_phi_numpy
from eqsolve.methods.relax.kernels import (BagFaceForces, HullImplicit, KernelForces,
                                           NodeElementForces)
from eqsolve.physics.pose import rotation
from eqsolve.physics.system import System

# The rigid surfaces carry the uniform centroid pressure on every triangle split this
# many times into four by its edge midpoints: the same surface, finer pressure
# elements. On the bundled model with rigid bags, one split takes relax from 0.16 /
# 0.22 / 0.19 % of max |M| off drainage at 10 / 30 / 50 deg to 0.03 / 0.06 / 0.06 %;
# the hull mesh is a marching-tetrahedra pattern whose centroid-rule moment error
# does not average out at 0.05 m (docs/relax.md). Flexible bags keep one pressure per
# element: their nodes carry it, and that error is the one the refinement study
# measures.
RIGID_PRESSURE_SUBDIVISION = 1


def midpoint_subdivision(tri: np.ndarray, levels: int) -> np.ndarray:
    """(m, 3, 3) triangles -> (4^levels m, 3, 3): each split into four at its edge
    midpoints, `levels` times (same surface, same orientation)."""
    for _ in range(levels):
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
        ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
        tri = np.concatenate([np.stack(t, axis=1) for t in
                              ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
    return tri


#: Contact penalty stiffness per node as a fraction of the stiffest bag's membrane
#: stiffness E t (N/m): 0.1 E t. On the bundled model 1.1e6 N/m, so a node pressed
#: with 10 N sits 9 um inside the hull, while it adds under 1 % to the node's
#: stiffness, hence nothing to the stable time step.
CONTACT_STIFFNESS_FRACTION = 0.1
#: Nodes with phi below this (m) are contact candidates between two full checks; a
#: full check (phi at every node) is redone once any node has moved, relative to the
#: body, by more than a quarter of it. Correct for any |grad phi| <= 2.
CONTACT_MARGIN = 0.02

Y_AXIS = np.array([0.0, 1.0, 0.0])


def _cross3(a, b) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross costs 100 us per call: too much per step)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _cross(a, b):
    """Row-wise cross product of (k, 3) arrays (np.cross is several times slower here)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _cat(arrays, empty_shape) -> np.ndarray:
    """np.concatenate, or an empty array of the given shape when there is nothing."""
    return np.concatenate(arrays) if arrays else np.zeros(empty_shape)


@dataclass
class Forces:
    """The static forces at one configuration (no damping, no inertia)."""

    Q: np.ndarray  # (2,) generalised forces on the body: [N along z, N m about a]
    f: np.ndarray  # (n, 3) N on the flexible nodes
    heel_moment: float  # N m: righting moment M = -(x-moment of the forces on the body)
    R: np.ndarray  # (3, 3) the body's rotation at this configuration
    detail: Optional[dict] = field(default=None)


class RelaxModel:
    """Precomputed arrays of one system and its force function."""

    def __init__(self, system: System, contact_stiffness=None, jit: bool = True):
        prob = system.problem
        env = prob.environment
        self.system = system
        self.rho_g = env.water_density * env.gravity
        self.g = env.gravity
        self.p_atm = env.atmospheric_pressure
        self.G = np.asarray(system.G, float)
        self.weight = system.total_mass * env.gravity
        self.jit = jit
        self.flex = [i for i, b in enumerate(prob.bags) if not b.rigid]
        self.n_flex = len(self.flex)
        self._rigid_body()
        self._flexible_nodes()
        # A term of the bags' nodes alone is a row of energy.terms (_node_terms); one that
        # couples them to the body or to the volume is a builder here.
        self._membrane_and_water()
        self._node_terms()
        self._straps()
        self._gas()
        self._contact(contact_stiffness)
        self._cand = None  # contact candidates
        self._cand_Y = None

    def _flex_bags(self):
        """(j, bag, BagSystem, first node) of every flexible bag, nodes numbered bag after bag."""
        prob, system = self.system.problem, self.system
        return [(j, prob.bags[i], system.bags[i], self.node_offsets[j])
                for j, i in enumerate(self.flex)]

    def _rigid_body(self):
        """The rigid body: hull and rigid bags, body frame; its pressure elements, mass,
        CG and pitch inertia."""
        system, prob = self.system, self.system.problem
        rigid_bags = [i for i, b in enumerate(prob.bags) if b.rigid]
        tri = np.concatenate([system.hull.triangles]
                             + [system.bags[i].mesh.triangles for i in rigid_bags])
        tri = midpoint_subdivision(tri, RIGID_PRESSURE_SUBDIVISION)
        self.rig_r = tri.mean(axis=1) - self.G  # (m, 3) centroid - G
        self.rig_N = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])  # n A
        self.rig_rN = np.cross(self.rig_r, self.rig_N)
        self.rig_N_rN = np.hstack([self.rig_N, self.rig_rN])  # one matvec per step
        self.rig_A = np.linalg.norm(self.rig_N, axis=1)
        self.rig_area = float(self.rig_A.sum())
        r = self.rig_r
        self.rig_S1 = self.rig_A @ r  # sum A r, m^3
        self.rig_Jd = float(self.rig_A @ (r[:, 0] ** 2 + r[:, 2] ** 2))  # sum A |y x r|^2
        self.rig_P2 = (Y_AXIS * float(self.rig_A @ np.einsum("ij,ij->i", r, r))
                       - (self.rig_A * r[:, 1]) @ r)
        self.rig_yS1 = np.cross(Y_AXIS, self.rig_S1)
        moment = system.body_mass * system.body_cg
        mass = system.body_mass
        inertia = self.body_inertia_yy()
        for i in rigid_bags:
            bs = system.bags[i]
            mass += bs.node_mass.sum()
            moment = moment + bs.node_mass @ bs.mesh.vertices
            d = bs.mesh.vertices - self.G
            inertia += float(bs.node_mass @ (d[:, 0] ** 2 + d[:, 2] ** 2))
        self.rig_mass = float(mass)
        self.rig_cg = moment / mass  # body frame
        self.rig_inertia = float(inertia)

    def _flexible_nodes(self):
        """The nodes and faces of every flexible bag (bag after bag), their masses
        (gravity) and lumped design areas (damping, water stiffness)."""
        system = self.system
        self.node_offsets = [0]
        for i in self.flex:
            self.node_offsets.append(self.node_offsets[-1] + len(system.bags[i].mesh.vertices))
        self.n_nodes = self.node_offsets[-1]
        bags = self._flex_bags()
        self.faces = _cat([bs.mesh.faces + off for _, _, bs, off in bags], (0, 3)).astype(int)
        self.X0 = _cat([bs.mesh.vertices for _, _, bs, _ in bags], (0, 3))  # body frame design
        self.node_mass = _cat([bs.node_mass for _, _, bs, _ in bags], (0,))
        self.face_bag = _cat([np.full(len(bs.mesh.faces), j) for j, _, bs, _ in bags],
                             (0,)).astype(int)
        self.node_bag = _cat([np.full(len(bs.mesh.vertices), j) for j, _, bs, _ in bags],
                             (0,)).astype(int)
        self.face_area0 = np.zeros(0)
        self.node_area = np.zeros(0)
        if self.n_nodes:
            m = len(self.faces)
            # node <- face sums (1/3 of each face to each of its vertices)
            self.S3 = sps.csr_matrix((np.full(3 * m, 1.0 / 3.0),
                                      (self.faces.ravel(), np.repeat(np.arange(m), 3))),
                                     shape=(self.n_nodes, m))
            tri0 = self.X0[self.faces]
            self.face_area0 = 0.5 * np.linalg.norm(
                np.cross(tri0[:, 1] - tri0[:, 0], tri0[:, 2] - tri0[:, 0]), axis=1)
            self.node_area = self.S3 @ self.face_area0  # lumped design area, m^2

    def _membrane_and_water(self):
        """The bags' materials per face (stiffness bounds, contact stiffness) and the
        uniform water pressure per face, with the area vectors and volume shares, in one
        compiled call (kernels.BagFaceForces)."""
        bags = self._flex_bags()
        per_face = lambda value: _cat([np.full(len(bs.mesh.faces), value(bag))  # noqa: E731
                                       for _, bag, bs, _ in bags], (0,))
        self.face_E = per_face(lambda bag: bag.youngs_modulus)
        self.face_nu = per_face(lambda bag: bag.poisson_ratio)
        self.face_t = per_face(lambda bag: bag.thickness)
        self.face_water = (BagFaceForces(self.faces, self.n_nodes, self.rho_g, jit=self.jit)
                           if self.n_nodes else None)

    def _node_terms(self):
        """The registered terms of the bags' nodes (energy.terms: membrane, bending,
        gravity, ...): minus their gradient, one compiled call per term and kernel over
        every flexible bag. Keeps each term's elements (`term_elements`: nodes, numbers,
        bag) and the bending hinges (for the stiffness bound)."""
        env = self.system.problem.environment
        groups = {}
        for j, bag, bs, off in self._flex_bags():
            for term, el in bag_elements(bag, bs, env):
                nodes, par, owner = groups.setdefault((term.name, el.kernel), ([], [], []))
                nodes.append(el.nodes + off)
                par.append(el.params)
                owner.append(np.full(len(el.nodes), j))
        self.term_elements = {key: (np.concatenate(n), np.concatenate(p), np.concatenate(o))
                              for key, (n, p, o) in groups.items()}
        self.node_terms = {key: NodeElementForces(key[1], n, p, self.n_nodes, jit=self.jit)
                           for key, (n, p, _) in self.term_elements.items()}
        # the membrane's forces (its .jit: whether compiled, in the run's settings)
        self.membrane = next((f for (name, _), f in self.node_terms.items()
                              if name == "membrane"), None)
        bend = [v for (name, _), v in self.term_elements.items() if name == "bending"]
        self.hinges = _cat([n for n, _, _ in bend], (0, 4)).astype(int)
        self.hinge_par = _cat([p for _, p, _ in bend], (0, 4))
        self.hinge_bag = _cat([o for _, _, o in bend], (0,)).astype(int)

    def _term_forces(self, X, names=None) -> np.ndarray:
        """(n, 3) N: minus the gradient of the registered node terms (those in names)."""
        f = np.zeros((self.n_nodes, 3))
        for (name, _), forces in self.node_terms.items():
            if names is None or name in names:
                f += forces(X)
        return f

    def _straps(self):
        """Tension-only straps from body anchors to attach nodes (energy.strap)."""
        straps = self.system.problem.straps
        rows = [(off + n, k, L0, j) for j, _, bs, off in self._flex_bags()
                for k, n, L0 in zip(bs.strap_index, bs.strap_nodes, bs.strap_rest)]
        self.s_node = np.asarray([r[0] for r in rows], int)
        self.s_anchor = np.asarray([straps[r[1]].anchor for r in rows], float).reshape(-1, 3)
        self.s_EA = np.asarray([axial_stiffness(straps[r[1]].youngs_modulus, straps[r[1]].width,
                                                straps[r[1]].thickness) for r in rows], float)
        self.s_L0 = np.asarray([r[2] for r in rows], float)  # as meshed (System.strap_rest)
        self.s_bag = np.asarray([r[3] for r in rows], int)
        self.s_index = np.asarray([r[1] for r in rows], int)
        self.straps = (KernelForces(strap_kernel(), np.column_stack([self.s_EA, self.s_L0]),
                                    jit=self.jit) if rows else None)

    def _gas(self):
        """Each flexible bag's gas (fixed amount), grouped by gas law: the gauge pressure
        is minus the derivative of energy.gas's potential, one compiled call per law."""
        prob, system = self.system.problem, self.system
        self.gas = [(prob.bags[i].pressure, system.bags[i].design_volume, prob.bags[i].gas,
                     prob.bags[i].heat_capacity_ratio) for i in self.flex]
        self._gas_groups = []
        for law in sorted({g[2] for g in self.gas}):
            idx = np.array([j for j, g in enumerate(self.gas) if g[2] == law], int)
            par = np.array([[self.gas[j][0], self.gas[j][1], self.p_atm, self.gas[j][3]]
                            for j in idx])
            self._gas_groups.append((law, idx, KernelForces(gas_kernel(law), par, jit=self.jit)))
        # d(gauge)/dV at the design volume, Pa/m^3 (the Hessian of the potential)
        self.gas_stiffness = np.zeros(len(self.gas))
        for j, (p0, V0, law, gamma) in enumerate(self.gas):
            hess = with_derivatives(gas_kernel(law))(V0, [p0, V0, self.p_atm, gamma])[2]
            self.gas_stiffness[j] = float(hess)

    def _contact(self, contact_stiffness):
        """Penalty contact of the flexible nodes with the hull implicit."""
        self.k_contact = 0.0
        self.contact = None
        if not self.n_nodes:
            return
        Et = float((self.face_E * self.face_t).max())
        self.k_contact = (CONTACT_STIFFNESS_FRACTION * Et if contact_stiffness is None
                          else float(contact_stiffness))
        if self.k_contact > 0:
            # Every hull kind has an implicit (closed-form or sampled): a hull without
            # one is an error here, never a run without contact.
            self.contact = HullImplicit(self.system.problem.body.hull, jit=self.jit)

    # ---------------------------------------------------------------- masses

    def body_inertia_yy(self) -> float:
        """I about the body y axis through G, kg m^2: Problem.body.inertia, else a thin shell.

        Without an inertia in the problem file the body's mass is spread over the hull
        surface by area (a documented estimate: it changes the transient, never the
        rest state). Half of every strap's mass sits on its anchor.
        """
        prob, system = self.system.problem, self.system
        if prob.body.inertia is not None:
            I_yy = float(prob.body.inertia[1][1])
        else:
            tri = system.hull.triangles
            c = tri.mean(axis=1) - self.G
            A = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                                     axis=1)
            I_yy = prob.body.mass * float(A @ (c[:, 0] ** 2 + c[:, 2] ** 2)) / float(A.sum())
        for s in prob.straps:
            d = np.asarray(s.anchor, float) - self.G
            I_yy += 0.5 * s.mass * (d[0] ** 2 + d[2] ** 2)
        return I_yy

    @property
    def total_area(self) -> float:
        """Area of every damped element (hull, rigid and flexible bags), m^2."""
        return self.rig_area + float(self.face_area0.sum())

    def node_stiffness_bound(self) -> np.ndarray:
        """(n,) N/m: Gershgorin bound of each flexible node's row of the tangent stiffness.

        Membrane (constant-strain triangle at small strain): the node-pair block of
        a triangle is bounded by 1.5 t A E / (1 - nu) |grad N_a| |grad N_b|
        (1.5 bounds the strain operator, E / (1 - nu) the plane-stress matrix);
        plus the strap EA / L0 on attach nodes, the contact penalty k_c, the gas
        (rank one: |dp/dV| A_i A_bag) and the water (rho g A_i).
        """
        if not self.n_nodes:
            return np.zeros(0)
        tri = self.X0[self.faces]
        A = self.face_area0
        opp = np.stack([np.linalg.norm(tri[:, (k + 2) % 3] - tri[:, (k + 1) % 3], axis=1)
                        for k in range(3)], axis=1)
        gradN = opp / (2 * A[:, None])  # (m, 3) |grad N_a|, 1/m
        coef = 1.5 * self.face_t * A * self.face_E / (1 - self.face_nu)
        row = coef[:, None] * gradN * gradN.sum(axis=1, keepdims=True)
        S = np.zeros(self.n_nodes)
        np.add.at(S, self.faces.ravel(), row.ravel())
        np.add.at(S, self.s_node, self.s_EA / self.s_L0)
        if len(self.hinges):
            # hinge: |d theta / d x| <= 1/h1 + 1/h2 at the edge nodes, 1/h at the tips
            # (h the triangle heights over the edge); stiffness 2 k_b (3 l0^2 / A0) g g^T
            P = self.X0[self.hinges]
            e = np.linalg.norm(P[:, 1] - P[:, 0], axis=1)
            h1 = np.linalg.norm(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), axis=1) / e
            h2 = np.linalg.norm(np.cross(P[:, 1] - P[:, 0], P[:, 3] - P[:, 0]), axis=1) / e
            g = np.column_stack([1 / h1 + 1 / h2, 1 / h1 + 1 / h2, 1 / h1, 1 / h2])
            kb, l0, A0 = self.hinge_par[:, 0], self.hinge_par[:, 2], self.hinge_par[:, 3]
            w = 2 * kb * 3 * l0**2 / A0
            np.add.at(S, self.hinges.ravel(), (w[:, None] * g * g.sum(axis=1, keepdims=True))
                      .ravel())
        S += self.k_contact + self.rho_g * self.node_area
        for j, dpdV in enumerate(self.gas_stiffness):
            sel = self.node_bag == j
            S[sel] += dpdV * self.node_area[sel] * self.node_area[sel].sum()
        return S

    # ---------------------------------------------------------------- energy

    def potential(self, heel, q, X, V=None) -> float:
        """J: the total potential but the water's, of the kernels the forces are minus the
        gradient of: the rigid masses' gravity, the bags' node terms (energy.terms), their
        gas at volumes V (n_flex,) m^3 (None without flexible bags) and the straps, at
        pose q, world nodes X (n, 3)."""
        R = rotation(heel, q[1])
        total = self.rig_mass * self.g * (float(R[2] @ (self.rig_cg - self.G)) + q[0])
        for (_, kernel), (nodes, par, _) in self.term_elements.items():
            x = X[nodes].reshape(len(nodes), -1)
            total += float(np.asarray(kernel.map(len(nodes))(x.T, par.T)).sum())
        for law, idx, gas in self._gas_groups:
            energy = gas_kernel(law).map(len(idx))(V[idx][None, :], gas.params.T)
            total += float(np.asarray(energy).sum())
        if self.straps is not None:
            Aw = (self.s_anchor - self.G) @ R.T + np.array([0.0, 0.0, q[0]])
            x = np.hstack([Aw, X[self.s_node]])
            par = np.column_stack([self.s_EA, self.s_L0])
            total += float(np.asarray(strap_kernel().map(len(x))(x.T, par.T)).sum())
        return total

    # ---------------------------------------------------------------- poses

    def world_nodes(self, heel, q, Y) -> np.ndarray:
        """World positions (n, 3) of body-frame node positions Y (n, 3) at pose q = (h, trim)."""
        R = rotation(heel, q[1])
        return (Y - self.G) @ R.T + np.array([0.0, 0.0, q[0]])

    def body_nodes(self, heel, q, X) -> np.ndarray:
        R = rotation(heel, q[1])
        return (X - np.array([0.0, 0.0, q[0]])) @ R + self.G

    def body_damping(self, R, c) -> np.ndarray:
        """2x2 damping matrix [N s/m, N s; N s, N m s] of the body's elements at rotation R.

        The element velocities are h' z + theta' a x (R r_e), a = R y, so with
        S1 = sum A_e r_e: C = c [[A, R_z . (y x S1)], [same, sum A_e |y x r_e|^2]].
        """
        s = float(R[2] @ self.rig_yS1)
        return c * np.array([[self.rig_area, s], [s, self.rig_Jd]])

    def body_damping_heel_torque(self, R, qd, c) -> float:
        """x-moment (N m) of the damping forces on the body's elements at rotation R."""
        return -c * (qd[0] * float(R[1] @ self.rig_S1) + qd[1] * float(R[0] @ self.rig_P2))

    # ---------------------------------------------------------------- forces

    def reset_contact(self):
        self._cand = None
        self._cand_Y = None

    def _contact_candidates(self, Y):
        if self._cand_Y is not None:
            moved = np.sqrt(np.max(np.einsum("ij,ij->i", Y - self._cand_Y, Y - self._cand_Y)))
            if moved < 0.25 * CONTACT_MARGIN:
                return self._cand
        phi = (self.contact.grid.evaluate(Y, order=0) if self.contact.grid is not None
               else hull_phi_numpy(self.system.problem.body.hull, Y))
        self._cand = np.flatnonzero(phi < CONTACT_MARGIN)
        self._cand_Y = Y.copy()
        return self._cand

    def _contact_forces(self, X, R, c):
        """(node indices (k,), world forces (k, 3) N) of the hull on the nodes inside it."""
        none = (np.zeros(0, int), np.zeros((0, 3)))
        if self.contact is None:
            return none
        Y = (X - c) @ R + self.G
        cand = self._contact_candidates(Y)
        if not len(cand):
            return none
        inside, f_body = penalty_forces(*self.contact(Y[cand]), self.k_contact)
        return cand[inside], f_body @ R.T

    def evaluate(self, heel, q, X, detail: bool = False) -> Forces:
        """Static forces at heel (rad), body pose q = (h, trim) (m, rad), nodes X (n, 3) world."""
        h, trim = float(q[0]), float(q[1])
        R = rotation(heel, trim)
        c = np.array([0.0, 0.0, h])
        # Rigid surfaces: uniform centroid pressure, body frame sums then rotated.
        p = self.rho_g * np.maximum(-(self.rig_r @ R[2] + h), 0.0)
        FM = p @ self.rig_N_rN
        F = R @ -FM[:3]
        M = R @ -FM[3:]  # about c
        Fg = np.array([0.0, 0.0, -self.rig_mass * self.g])
        F = F + Fg
        M = M + _cross3(R @ (self.rig_cg - self.G), Fg)
        f = np.zeros((self.n_nodes, 3))
        info = {}
        M_external = M.copy()  # water and gravity on the whole system (detail only)
        if self.n_nodes:
            # Water, area vectors and volumes per face in one compiled call, the gas
            # pressure of the volumes just computed, then the node terms.
            np.take(X, self.faces, axis=0, out=self.face_water.triangles)
            f_water, nA, vol = self.face_water.evaluate()
            V = np.bincount(self.face_bag, weights=vol, minlength=self.n_flex)
            pg = np.empty(self.n_flex)
            for _, idx, gas in self._gas_groups:
                pg[idx] = gas(V[idx])[:, 0]
            f = f_water + self.S3 @ (pg[self.face_bag][:, None] * nA) + self._term_forces(X)
            if detail:
                f_ext = f_water + self._term_forces(X, ("gravity",))
                M_external = M_external + _cross(X - c, f_ext).sum(axis=0)
            # Straps: -grad of energy.strap's kernel; the anchor's share acts on the body.
            T = np.zeros(len(self.s_node))
            if self.straps is not None:
                Aw = (self.s_anchor - self.G) @ R.T + c
                fs = self.straps(np.hstack([Aw, X[self.s_node]]))
                f_anchor = fs[:, 0:3]
                np.add.at(f, self.s_node, fs[:, 3:6])
                F = F + f_anchor.sum(axis=0)
                M = M + _cross(Aw - c, f_anchor).sum(axis=0)
                T = np.linalg.norm(fs[:, 3:6], axis=1)
            # Contact: energy.contact's penalty on the candidates inside the hull.
            fc_idx, fc_nodes = self._contact_forces(X, R, c)
            if len(fc_idx):
                f[fc_idx] += fc_nodes
                F = F - fc_nodes.sum(axis=0)
                M = M - _cross(X[fc_idx] - c, fc_nodes).sum(axis=0)
            if detail:
                fc_bag = np.zeros((self.n_flex, 3))
                if len(fc_idx):
                    np.add.at(fc_bag, self.node_bag[fc_idx], fc_nodes)
                info.update(volume=V, gauge=pg, strap_tension=T, contact_force=fc_bag,
                            contact_nodes=len(fc_idx), contact_index=fc_idx,
                            contact_node_force=fc_nodes)
        Q = np.array([F[2], float(R[:, 1] @ M)])
        if detail:
            info.update(force=F, moment=M, whole_system_moment=float(-M_external[0]))
        return Forces(Q, f, float(-M[0]), R, info if detail else None)
