"""The equilibrium NLP of one system: unknowns, element groups, constraints.

Unknowns x (all O(1)):
  x[0] = h (m), x[1] = trim (rad), x[2] = heel (rad)   the rigid body's pose
  x[3:6] = r, the third row of the body's rotation matrix (world z of the body axes),
  tied to (trim, heel) by three constraints: every body-fixed term (hull and rigid-bag
  hydrostatics, gravity) is then a function of (h, r) without trigonometry
  then for every flexible bag, its node positions in the WORLD frame as displacements
  from a reference placement X_ref (the design shape at the upright rigid pose), in
  units of DISPLACEMENT_SCALE (m), node-major [u1x, u1y, u1z, u2x, ...]. World
  coordinates keep the costly clipped hydrostatic kernel a function of 9 unknowns
  (not 12 with the pose), make gravity linear, and leave the membrane and the volume
  unchanged (both invariant under rigid motion); only straps and contact see the pose.
  then for every flexible bag v = V / V0 (its volume over the design volume).
Objective: total potential / W (m), W the total weight, so the heel multiplier is
  -GZ and M = -W lam_heel (CasADi's Lagrangian is f + lam' g).
Constraints (rows): 0 heel - target = 0; 1-3 r - r(trim, heel) = 0;
  then per flexible bag v - Vol(x)/V0 = 0;
  then per flexible-bag node phi_hull(X) >= 0 (contact with the hull's implicit).
NLP parameters p: the design gauge pressure of every bag (Pa), then the body mass
  (kg) and the height of the body's CG in the body frame (m), so that sensitivities
  follow from the KKT system.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sps

from .energy.bending import hinge_bending_kernel, hinge_rest_parameters, interior_hinges
from .energy.gas import gas_kernel
from .energy.hydrostatic import enclosed_volume_triangle_kernel, hydrostatic_triangle_kernel
from .energy.membrane import svk_triangle_kernel
from .energy.strap import axial_stiffness
from .nlp_assembly import AssembledNLP, DenseTerm, ElementGroup
from .pose import body_to_world, rotation, world_to_body
from .geometry.mesh import TriMesh
from .rigid_hydrostatics import RigidHydrostatics
from .system import System

DISPLACEMENT_SCALE = 0.01  # m: one unit of a node unknown
STRAP_SCALE = 1e-5  # m: one unit of a strap elongation (100 N stretches a strap ~20 um)


def _world(pose, Xb, G):
    """SX world coordinates (3, 1) of a body-frame point Xb (3, 1)."""
    R = rotation(pose[2], pose[1], ca)
    return ca.mtimes(R, Xb - G) + ca.vertcat(0, 0, pose[0])


def _world_triangle(pose, X9, G):
    return ca.vertcat(*[_world(pose, X9[3 * k : 3 * k + 3], G) for k in range(3)])


def _kernels(W: float):
    """The composed SX kernels of the NLP, energies divided by the weight W."""
    hyd, vol = hydrostatic_triangle_kernel(), enclosed_volume_triangle_kernel()
    svk = svk_triangle_kernel()
    bend = hinge_bending_kernel()
    pose = ca.SX.sym("pose", 3)
    s = DISPLACEMENT_SCALE
    k = {}
    # Rigid point mass: x = [h; r], p = [X (3), G (3), m (kg), g]
    x = ca.SX.sym("x", 4)
    p = ca.SX.sym("p", 8)
    k["rigid_gravity"] = ca.Function(
        "rigid_gravity", [x, p], [p[6] * p[7] * (ca.dot(x[1:4], p[0:3] - p[3:6]) + x[0]) / W]
    )
    # Attitude: x = [trim, heel], p = e (3): -e . r(trim, heel), the nonlinear part of
    # the row r_k - r_k(trim, heel) = 0.
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 3)
    R = rotation(x[1], x[0], ca)
    k["attitude"] = ca.Function("attitude", [x, p], [-ca.dot(p, R[2, :].T)])
    # Flexible triangle, hydrostatics: x = u (9), p = [X_ref (9), rho g]
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 10)
    k["bag_hydro"] = ca.Function("bag_hydro", [x, p], [hyd(p[0:9] + s * x, p[9]) / W])
    # Flexible node, gravity (linear in the unknowns): x = u (3), p = [X_ref (3), m g]
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 4)
    k["node_gravity"] = ca.Function("node_gravity", [x, p], [p[3] * (p[2] + s * x[2]) / W])
    # Membrane: x = u (9), p = [X_ref (9), X_design (9), E, nu, t]
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 21)
    k["membrane"] = ca.Function("membrane", [x, p], [svk(p[0:9] + s * x, p[9:21]) / W])
    # Bending hinge: x = u (12), p = [X_ref (12), k_b, theta0, l0, A0]
    x12 = ca.SX.sym("x", 12)
    p = ca.SX.sym("p", 16)
    k["bending"] = ca.Function("bending", [x12, p], [bend(p[0:12] + s * x12, p[12:16]) / W])
    # Volume, constraint part: x = u (9), p = [X_ref (9), 1/V0]
    p = ca.SX.sym("p", 10)
    k["volume"] = ca.Function("volume", [x, p], [-vol(p[0:9] + s * x, ca.SX(0, 1)) * p[9]])
    # Strap, as a smooth pair: energy EA/(2 L0) e^2 of its elongation unknown e >= 0
    # (x = [e / STRAP_SCALE], p = [EA, L0]) and the row L(pose, u) - L0 - e <= 0
    # (x = [pose; u (3); e / STRAP_SCALE], p = [anchor (3, body), G (3), X_ref (3), L0]).
    # Minimising over e gives e = max(L - L0, 0): the tension-only law of energy.strap
    # without its kink, which a stiff strap sitting at its rest length turns into
    # Newton steps that flip between slack and taut.
    x = ca.SX.sym("x", 1)
    p = ca.SX.sym("p", 2)
    e = STRAP_SCALE * x[0]
    k["strap_energy"] = ca.Function("strap_energy", [x, p], [p[0] / (2 * p[1]) * e * e / W])
    x = ca.SX.sym("x", 7)
    p = ca.SX.sym("p", 10)
    d = p[6:9] + s * x[3:6] - _world(x[0:3], p[0:3], p[3:6])
    k["strap_row"] = ca.Function(
        "strap_row", [x, p], [ca.sqrt(ca.dot(d, d)) - p[9] - STRAP_SCALE * x[6]]
    )
    return k


@dataclass
class Layout:
    """Where each flexible bag's unknowns and constraint rows are."""

    bag: int  # index in Problem.bags
    u0: int  # first node unknown
    n_nodes: int
    v: int  # index of its volume unknown
    vol_row: int
    contact_row0: int  # -1 when there is no contact
    e0: int = -1  # first strap elongation unknown (one per strap of the bag)
    strap_row0: int = -1
    n_straps: int = 0


class EquilibriumNLP:
    """The NLP of one system (built once; solved at every heel)."""

    def __init__(self, system: System, ref_pose, contact: bool = True):
        """ref_pose: (h, trim, heel) of the reference placement X_ref of the bags."""
        self.system = system
        prob = system.problem
        env = prob.environment
        self.g = env.gravity
        self.rho_g = env.water_density * env.gravity
        self.W = system.total_mass * env.gravity
        self.G = np.asarray(system.G, float)
        self.ref_pose = tuple(float(v) for v in ref_pose)
        k = _kernels(self.W)
        flex = [i for i, b in enumerate(prob.bags) if not b.rigid]
        self.phi = None
        if flex and contact:
            from .geometry import hull_implicit

            self.phi = hull_implicit(prob.body.hull)

        # Unknown and row layout.
        n_x, n_row = 6, 4 + len(flex)
        self.layout = []
        for j, i in enumerate(flex):
            n = len(system.bags[i].mesh.vertices)
            self.layout.append(Layout(i, n_x, n, -1, 4 + j, -1))
            n_x += 3 * n
        for lay in self.layout:
            lay.v = n_x
            n_x += 1
            if self.phi is not None:
                lay.contact_row0 = n_row
                n_row += lay.n_nodes
            lay.n_straps = len(system.bags[lay.bag].strap_nodes)
            lay.e0, lay.strap_row0 = n_x, n_row
            n_x += lay.n_straps
            n_row += lay.n_straps
        self.n_x, self.n_g = n_x, n_row
        self.n_bags = len(prob.bags)
        self.n_p = self.n_bags + 2  # pressures, body mass, body CG z

        groups = []
        G = self.G
        # Rigid surfaces (the hull and every rigid bag): one numpy term in (h, r).
        rigid_tri = [system.hull.triangles]
        rigid_tri += [system.bags[i].mesh.triangles for i, b in enumerate(prob.bags) if b.rigid]
        self.rigid_hydro = RigidHydrostatics(np.concatenate(rigid_tri), G, self.rho_g)
        W = self.W

        def hull_term(x4):
            v, g, H = self.rigid_hydro.evaluate(x4)
            return v / W, g / W, H / W

        dense = [DenseTerm("rigid_hydro", [0, 3, 4, 5], hull_term)]
        hr = np.array([0, 3, 4, 5])
        # Rigid masses: the body (its mass and CG height are NLP parameters), rigid bags.
        pts, masses, pmap = [np.asarray(prob.body.center_of_gravity, float)], [prob.body.mass], []
        pmap.append([-1, -1, self.n_bags + 1, -1, -1, -1, self.n_bags, -1])
        cg_strap = system.body_mass * system.body_cg - prob.body.mass * G
        strap_mass = system.body_mass - prob.body.mass
        if strap_mass > 0:  # half of every strap, lumped on its anchor
            pts.append(cg_strap / strap_mass)
            masses.append(strap_mass)
            pmap.append([-1] * 8)
        for i, b in enumerate(prob.bags):
            if b.rigid:
                bs = system.bags[i]
                pts.append(bs.node_mass @ bs.mesh.vertices / bs.node_mass.sum())
                masses.append(bs.node_mass.sum())
                pmap.append([-1] * 8)
        pts = np.asarray(pts)
        par = np.hstack(
            [pts, np.tile(G, (len(pts), 1)), np.asarray(masses)[:, None],
             np.full((len(pts), 1), self.g)]
        )
        groups.append(ElementGroup("rigid_gravity", k["rigid_gravity"], np.tile(hr, (len(pts), 1)),
                                   par, p_map=np.asarray(pmap, int)))
        groups.append(ElementGroup("attitude", k["attitude"], np.tile([1, 2], (3, 1)), np.eye(3),
                                   rows=np.array([1, 2, 3])))
        # Flexible bags.
        lin_r, lin_c, lin_v = [0, 1, 2, 3], [2, 3, 4, 5], [1.0, 1.0, 1.0, 1.0]
        gas_idx, gas_par, gas_map, self.gas_law = [], [], [], []
        for lay in self.layout:
            bag, bs = prob.bags[lay.bag], system.bags[lay.bag]
            X0, faces = bs.mesh.vertices, bs.mesh.faces
            Xr = self.reference_positions(lay)
            unode = lay.u0 + 3 * np.arange(lay.n_nodes)[:, None] + np.arange(3)  # (n, 3)
            utri = unode[faces].reshape(-1, 9)
            X0t, Xrt = X0[faces].reshape(-1, 9), Xr[faces].reshape(-1, 9)
            nf = len(faces)
            groups.append(ElementGroup(
                f"{bag.name}_hydro", k["bag_hydro"], utri,
                np.hstack([Xrt, np.full((nf, 1), self.rho_g)])))
            groups.append(ElementGroup(
                f"{bag.name}_gravity", k["node_gravity"], unode,
                np.hstack([Xr, (bs.node_mass * self.g)[:, None]])))
            groups.append(ElementGroup(
                f"{bag.name}_membrane", k["membrane"], utri,
                np.hstack([Xrt, X0t, np.tile([bag.youngs_modulus, bag.poisson_ratio,
                                              bag.thickness], (nf, 1))])))
            D = bag.plate_bending_stiffness
            if D > 0:
                hinges = interior_hinges(faces)
                theta0, l0, A0 = hinge_rest_parameters(X0, hinges)
                # k_b = D / 2: the discrete-shells weight (energy.bending) for plate stiffness D
                groups.append(ElementGroup(
                    f"{bag.name}_bending", k["bending"], unode[hinges].reshape(-1, 12),
                    np.hstack([Xr[hinges].reshape(-1, 12), np.full((len(hinges), 1), D / 2),
                               theta0[:, None], l0[:, None], A0[:, None]])))
            groups.append(ElementGroup(
                f"{bag.name}_volume", k["volume"], utri,
                np.hstack([Xrt, np.full((nf, 1), 1.0 / bs.design_volume)]),
                rows=np.full(nf, lay.vol_row)))
            lin_r.append(lay.vol_row), lin_c.append(lay.v), lin_v.append(1.0)
            if len(bs.strap_nodes):
                straps = [prob.straps[i] for i in bs.strap_index]
                e_idx = lay.e0 + np.arange(lay.n_straps)
                par = np.array([[axial_stiffness(st.youngs_modulus, st.width, st.thickness), L0]
                                for st, L0 in zip(straps, bs.strap_rest)])
                groups.append(ElementGroup(f"{bag.name}_straps", k["strap_energy"],
                                           e_idx[:, None], par))
                par = np.array([[*st.anchor, *G, *Xr[n], L0]
                                for st, n, L0 in zip(straps, bs.strap_nodes, bs.strap_rest)])
                idx = np.hstack([np.tile(np.arange(3), (len(straps), 1)),
                                 unode[bs.strap_nodes], e_idx[:, None]])
                groups.append(ElementGroup(f"{bag.name}_strap_rows", k["strap_row"], idx, par,
                                           rows=lay.strap_row0 + np.arange(lay.n_straps)))
            if self.phi is not None:
                groups.append(self._contact_group(bag.name, unode, Xr, lay.contact_row0))
            gas = gas_kernel(bag.gas)
            V0 = bs.design_volume
            xs, ps = ca.SX.sym("x", 1), ca.SX.sym("p", 4)
            kern = ca.Function("gas", [xs, ps], [gas(V0 * xs, ps) / self.W])
            groups.append(ElementGroup(
                f"{bag.name}_gas", kern, np.array([[lay.v]]),
                np.array([[bag.pressure, V0, prob.environment.atmospheric_pressure,
                           bag.heat_capacity_ratio]]),
                p_map=np.array([[lay.bag, -1, -1, -1]])))
        G_lin = sps.csr_matrix((lin_v, (lin_r, lin_c)), shape=(self.n_g, self.n_x))
        self.groups = groups
        self.nlp = AssembledNLP(self.n_x, groups, self.n_g, G_lin, n_p=self.n_p,
                                dense_terms=dense)

    def _contact_group(self, name, unode, Xr, row0):
        """phi_hull(body-frame position of each node) >= 0; x = [pose; u], p = [X_ref]."""
        x, p = ca.SX.sym("x", 6), ca.SX.sym("p", 3)
        pose = x[0:3]
        R = rotation(pose[2], pose[1], ca)
        Xw = p + DISPLACEMENT_SCALE * x[3:6]
        body = ca.mtimes(R.T, Xw - ca.vertcat(0, 0, pose[0])) + ca.DM(self.G)
        kern = ca.Function("contact", [x, p], [self.phi(body)])
        idx = np.hstack([np.tile(np.arange(3), (len(Xr), 1)), unode])
        return ElementGroup(f"{name}_contact", kern, idx, Xr, rows=row0 + np.arange(len(Xr)))

    def reference_positions(self, lay: Layout) -> np.ndarray:
        """(n, 3) world positions X_ref of a flexible bag's nodes (u = 0), m."""
        h, trim, heel = self.ref_pose
        return body_to_world(self.system.bags[lay.bag].mesh.vertices, heel, trim, h, self.G)

    # ---- numbers in and out -------------------------------------------------

    def parameters(self) -> np.ndarray:
        prob = self.system.problem
        return np.array([b.pressure for b in prob.bags]
                        + [prob.body.mass, prob.body.center_of_gravity[2]], float)

    def bounds(self, heel: float):
        """(lbx, ubx, lbg, ubg) of the state at `heel` (rad)."""
        lbg = np.zeros(self.n_g)
        ubg = np.zeros(self.n_g)
        lbg[0] = ubg[0] = heel
        lbx = np.full(self.n_x, -np.inf)
        ubx = np.full(self.n_x, np.inf)
        for lay in self.layout:
            if lay.contact_row0 >= 0:
                ubg[lay.contact_row0 : lay.contact_row0 + lay.n_nodes] = np.inf
            lbg[lay.strap_row0 : lay.strap_row0 + lay.n_straps] = -np.inf
            # No bound e >= 0: min EA/(2 L0) e^2 over e >= L - L0 already gives
            # e = max(L - L0, 0), and a slack strap then sits strictly inside (e = 0,
            # row slack > 0) instead of on a bound with a zero multiplier (degenerate).
        return lbx, ubx, lbg, ubg

    def initial_guess(self, pose, bag_body=None) -> np.ndarray:
        """x with the body at pose (h, trim, heel) and each flexible bag carried rigidly
        with it, at its design shape or at the given body-frame vertices (list per bag)."""
        h, trim, heel = pose
        x0 = np.zeros(self.n_x)
        x0[:3] = pose
        x0[3:6] = rotation(heel, trim)[2]
        for lay in self.layout:
            b = self.system.bags[lay.bag].mesh.vertices if bag_body is None else bag_body[lay.bag]
            Xw = body_to_world(b, heel, trim, h, self.G)
            u = (Xw - self.reference_positions(lay)) / DISPLACEMENT_SCALE
            x0[lay.u0 : lay.u0 + 3 * lay.n_nodes] = u.ravel()
            x0[lay.v] = 1.0 if bag_body is None else self._volume_ratio(lay, b)
            x0[lay.e0 : lay.e0 + lay.n_straps] = self._elongations(lay, b) / STRAP_SCALE
        return x0

    def _volume_ratio(self, lay, body_vertices):
        from .system import enclosed_volume

        bs = self.system.bags[lay.bag]
        return enclosed_volume(TriMesh(body_vertices, bs.mesh.faces)) / bs.design_volume

    def _elongations(self, lay, body_vertices):
        """(k,) max(L - L0, 0) of the bag's straps, m, for body-frame bag vertices."""
        bs = self.system.bags[lay.bag]
        straps = [self.system.problem.straps[i] for i in bs.strap_index]
        anchors = np.array([st.anchor for st in straps]).reshape(-1, 3)
        L = np.linalg.norm(body_vertices[bs.strap_nodes] - anchors, axis=1)
        return np.maximum(L - bs.strap_rest, 0.0)

    def world_positions(self, x, lay: Layout) -> np.ndarray:
        """(n, 3) world node positions of a flexible bag, m."""
        u = np.asarray(x[lay.u0 : lay.u0 + 3 * lay.n_nodes]).reshape(-1, 3)
        return self.reference_positions(lay) + DISPLACEMENT_SCALE * u

    def bag_body_vertices(self, x) -> list:
        """Body-frame vertices of every bag (design shape for rigid bags)."""
        h, trim, heel = x[:3]
        out = [b.mesh.vertices for b in self.system.bags]
        for lay in self.layout:
            out[lay.bag] = world_to_body(self.world_positions(x, lay), heel, trim, h, self.G)
        return out
