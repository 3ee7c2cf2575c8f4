"""The equilibrium NLP of one system: unknowns, element groups, constraints.

Unknowns x (all O(1)):
  x[0] = h (m), x[1] = trim (rad), x[2] = heel (rad)   the rigid body's pose
  x[3:6] = r, the third row of the body's rotation matrix (world z of the body axes),
  tied to (trim, heel) by three constraints: every body-fixed term (hull and rigid-bag
  hydrostatics, gravity) is then a function of (h, r) without trigonometry
  then for every flexible bag (co-rotational bag frame):
    u, its node displacements from a reference placement X_ref (the design shape at
    the upright rigid pose, world frame), in units of DISPLACEMENT_SCALE (m),
    node-major [u1x, u1y, u1z, u2x, ...]: the bag's shape Y = X_ref + s u;
    q = [c (3, units of DISPLACEMENT_SCALE), w (3, rad)], a rigid motion of that shape:
    the world node positions are X = C0 + s c + R(w) (Y - C0), C0 the centroid of
    X_ref, R(w) the rotation of rotation vector w (Rodrigues).
  Membrane, bending and volume are functions of Y alone (they are invariant under rigid
  motion); hydrostatics, gravity, straps and contact see X. A Newton step in w is then
  an exact rotation: with rotations carried by the node displacements, a step that
  turns a bag by theta also stretches it by ~theta^2/2, as much as the gas pressure
  does at a degree, and the line search cut the steps of a lifted bag floating on
  slack straps (free in yaw and about its axis) to a fraction. Six linear rows per bag
  fix the redundancy: sum u = 0 and sum (X_ref - C0) x u = 0.
  then for every flexible bag v = V / V0 (its volume over the design volume).
Objective: total potential / W (m), W the total weight, so the heel multiplier is
  -GZ and M = -W lam_heel (CasADi's Lagrangian is f + lam' g).
Constraints (rows): 0 heel - target = 0; 1-3 r - r(trim, heel) = 0;
  then per flexible bag v - Vol(Y)/V0 = 0;
  then per flexible-bag node phi_hull(X) >= 0 (contact with the hull's implicit);
  then per flexible bag its strap rows and its six gauge rows.
NLP parameters p: the design gauge pressure of every bag (Pa), then the body mass
  (kg) and the height of the body's CG in the body frame (m), so that sensitivities
  follow from the KKT system.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sps
from scipy.spatial.transform import Rotation

from eqsolve.energy.gas import gas_kernel
from eqsolve.energy.gravity import gravity_node_kernel
from eqsolve.energy.hydrostatic import enclosed_volume_triangle_kernel, hydrostatic_triangle_kernel
from eqsolve.energy.rigid_hydrostatics import RigidHydrostatics
from eqsolve.energy.strap import axial_stiffness, strap_elongation_kernel, strap_length
from eqsolve.energy.terms import bag_elements
from eqsolve.energy.wave import N_WAVE_PARAMS, crest_level, wave_triangle_kernel
from eqsolve.geometry import hull_grid_implicit, hull_implicit
from eqsolve.geometry.mesh import TriMesh
from eqsolve.methods.nlp.assembly import AssembledNLP, DenseTerm, ElementGroup
from eqsolve.methods.nlp.grid_contact import GridContactGroup
from eqsolve.physics.pose import body_to_world, rotation, trim_is_yaw, world_to_body
from eqsolve.physics.system import System, enclosed_volume

DISPLACEMENT_SCALE = 0.01  # m: one unit of a node unknown
STRAP_SCALE = 1e-5  # m: one unit of a strap elongation (100 N stretches a strap ~20 um)


def _world(pose, Xb, G):
    """SX world coordinates (3, 1) of a body-frame point Xb (3, 1)."""
    R = rotation(pose[2], pose[1], ca)
    return ca.mtimes(R, Xb - G) + ca.vertcat(0, 0, pose[0])


def rodrigues(w, lib=ca):
    """Rotation matrix (3, 3) of rotation vector w (3,): numpy or casadi SX.

    Below |w| = 1e-3 the series of sin(t)/t and (1 - cos t)/t^2 (exact to 1e-20) stand
    in, and the square root is guarded, so the SX derivatives at w = 0 are finite."""
    if lib is np:
        return Rotation.from_rotvec(np.asarray(w, float)).as_matrix()
    t2 = ca.dot(w, w)
    small = t2 < 1e-6
    t2s = ca.if_else(small, 1.0, t2)
    t = ca.sqrt(t2s)
    a = ca.if_else(small, 1 - t2 / 6 + t2 * t2 / 120, ca.sin(t) / t)
    b = ca.if_else(small, 0.5 - t2 / 24 + t2 * t2 / 720, (1 - ca.cos(t)) / t2s)
    K = ca.skew(w)
    return ca.SX.eye(3) + a * K + b * ca.mtimes(K, K)


def _place(q, Y, C0, R=None):
    """SX world position of bag-shape point Y (3, 1) under the bag's rigid motion q (6);
    R: rodrigues(q[3:6]), when the caller shares it among several points."""
    R = rodrigues(q[3:6]) if R is None else R
    return C0 + DISPLACEMENT_SCALE * q[0:3] + ca.mtimes(R, Y - C0)


# The composed SX kernels of the NLP's terms; each builds once per EquilibriumNLP
# (EquilibriumNLP._kernel) and serves every bag. They hold no number of the problem:
# every one is an input (element parameters, NLP parameters), and the energies are in J,
# the objective's W the groups' divisor (assembly.ElementGroup), so that the compiled
# kernels of one problem serve every other (jit.py).


def _rigid_gravity_kernel():
    """Rigid point mass (energy.gravity): x = [h; r], p = [X (3), G (3), m (kg), g]; its
    world height is r . (X - G) + h."""
    x = ca.SX.sym("x", 4)
    p = ca.SX.sym("p", 8)
    Z = ca.dot(x[1:4], p[0:3] - p[3:6]) + x[0]
    return ca.Function("rigid_gravity", [x, p],
                       [gravity_node_kernel()(ca.vertcat(0, 0, Z), p[6] * p[7])])


def _attitude_kernel():
    """Attitude: x = [trim, heel], p = e (3): -e . r(trim, heel), the nonlinear part of
    the row r_k - r_k(trim, heel) = 0."""
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 3)
    R = rotation(x[1], x[0], ca)
    return ca.Function("attitude", [x, p], [-ca.dot(p, R[2, :].T)])


def _bag_hydro_kernels():
    """Flexible triangle, hydrostatics: x = [u (9), q (6)], p = [X_ref (9), C0 (3), rho g].

    (kernel, dry, chain): dry is its lowest vertex height (a triangle with none below
    the water contributes exactly zero, value and derivatives: min(z, 0)^4 and its first
    two derivatives vanish); chain = (place: world vertices, outer: their hydrostatics)
    for the chain-rule element Hessian (assembly.chain_rule_hessian)."""
    hyd = hydrostatic_triangle_kernel()
    s = DISPLACEMENT_SCALE
    x = ca.SX.sym("x", 15)
    p = ca.SX.sym("p", 13)
    Rq = rodrigues(x[12:15])
    Xw = ca.vertcat(*[_place(x[9:15], p[3 * j : 3 * j + 3] + s * x[3 * j : 3 * j + 3],
                             p[9:12], Rq) for j in range(3)])
    y = ca.SX.sym("y", 9)
    place = ca.Function("bag_place", [x, p], [Xw])
    outer = ca.Function("bag_hydro_world", [y, p], [hyd(y, p[12])])
    kernel = ca.Function("bag_hydro", [x, p], [outer(Xw, p)])
    dry = ca.Function("bag_hydro_dry", [x, p], [ca.mmin(Xw[2::3])])
    return kernel, dry, (place, outer)


def _bag_wave_kernels(profile):
    """Flexible triangle beneath a wave: as _bag_hydro_kernels, x = [u (9), q (6)],
    p = [X_ref (9), C0 (3), rho g, the wave's 5 numbers (energy.wave)]; dry: its lowest
    vertex height above the crest."""
    wav = wave_triangle_kernel(profile)
    s = DISPLACEMENT_SCALE
    x = ca.SX.sym("x", 15)
    p = ca.SX.sym("p", 12 + N_WAVE_PARAMS)
    Rq = rodrigues(x[12:15])
    Xw = ca.vertcat(*[_place(x[9:15], p[3 * j : 3 * j + 3] + s * x[3 * j : 3 * j + 3],
                             p[9:12], Rq) for j in range(3)])
    y = ca.SX.sym("y", 9)
    place = ca.Function("bag_place", [x, p], [Xw])
    outer = ca.Function("bag_wave_world", [y, p], [wav(y, p[12:])])
    kernel = ca.Function("bag_wave", [x, p], [outer(Xw, p)])
    dry = ca.Function("bag_wave_dry", [x, p], [ca.mmin(Xw[2::3]) - crest_level(p[13:], profile)])
    return kernel, dry, (place, outer)


def _rigid_wave_kernels(profile):
    """Body-fixed triangle beneath a wave: x = [h, trim, heel], p = [Y (9, body frame
    minus G), rho g, the wave's 5 numbers]. Beneath a wave the potential depends on the
    horizontal world positions too, hence on the whole rotation, not only on its third
    row r (energy.rigid_hydrostatics' reduction): the pose angles are its unknowns."""
    wav = wave_triangle_kernel(profile)
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 9 + N_WAVE_PARAMS)
    R = rotation(x[2], x[1], ca)
    Xw = ca.vertcat(*[ca.mtimes(R, p[3 * j : 3 * j + 3]) + ca.vertcat(0, 0, x[0])
                      for j in range(3)])
    y = ca.SX.sym("y", 9)
    place = ca.Function("rigid_place", [x, p], [Xw])
    outer = ca.Function("rigid_wave_world", [y, p], [wav(y, p[9:])])
    kernel = ca.Function("rigid_wave", [x, p], [outer(Xw, p)])
    dry = ca.Function("rigid_wave_dry", [x, p], [ca.mmin(Xw[2::3]) - crest_level(p[10:], profile)])
    return kernel, dry, (place, outer)


def _bag_term_kernel(kernel: ca.Function, j: int, rigid_invariant: bool) -> ca.Function:
    """A registered bag term (energy.terms) on the NLP's unknowns, its element of j nodes:
    rigid-invariant, on the bag's shape: x = u (3 j), p = [X_ref (3 j), the term's p];
    else on the world positions: x = [u (3 j), q (6)], p = [X_ref (3 j), C0 (3), the
    term's p]."""
    s, n = DISPLACEMENT_SCALE, 3 * j
    n_p = kernel.size1_in(1)
    if rigid_invariant:
        x = ca.SX.sym("x", n)
        p = ca.SX.sym("p", n + n_p)
        return ca.Function(kernel.name(), [x, p], [kernel(p[0:n] + s * x, p[n:])])
    x = ca.SX.sym("x", n + 6)
    p = ca.SX.sym("p", n + 3 + n_p)
    Rq = rodrigues(x[n + 3 : n + 6])
    Xw = ca.vertcat(*[_place(x[n:], p[3 * a : 3 * a + 3] + s * x[3 * a : 3 * a + 3],
                             p[n : n + 3], Rq) for a in range(j)])
    return ca.Function(kernel.name(), [x, p], [kernel(Xw, p[n + 3 :])])


def _volume_kernel():
    """Volume, constraint part: x = u (9), p = [X_ref (9), 1/V0]."""
    vol = enclosed_volume_triangle_kernel()
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 10)
    return ca.Function("volume", [x, p],
                       [-vol(p[0:9] + DISPLACEMENT_SCALE * x, ca.SX(0, 1)) * p[9]])


def _strap_kernels():
    """Strap, as a smooth pair (energy.strap): energy EA/(2 L0) e^2 of its elongation
    unknown e (x = [e / STRAP_SCALE], p = [EA, L0]) and the row L(pose, X) - L0 - e <= 0
    (x = [pose; u (3); q (6); e / STRAP_SCALE],
     p = [anchor (3, body), G (3), X_ref (3), C0 (3), L0]).
    Minimising over e gives e = max(L - L0, 0): the tension-only law of energy.strap
    without its kink, which a stiff strap sitting at its rest length turns into Newton
    steps that flip between slack and taut."""
    x = ca.SX.sym("x", 1)
    p = ca.SX.sym("p", 2)
    energy = ca.Function("strap_energy", [x, p],
                         [strap_elongation_kernel()(STRAP_SCALE * x[0], p)])
    x = ca.SX.sym("x", 13)
    p = ca.SX.sym("p", 13)
    node = _place(x[6:12], p[6:9] + DISPLACEMENT_SCALE * x[3:6], p[9:12])
    length = strap_length(_world(x[0:3], p[0:3], p[3:6]), node)
    row = ca.Function("strap_row", [x, p], [length - p[12] - STRAP_SCALE * x[12]])
    return energy, row


@dataclass
class Layout:
    """Where each flexible bag's unknowns and constraint rows are."""

    bag: int  # index in Problem.bags
    u0: int  # first node unknown
    n_nodes: int
    q0: int  # first of the six unknowns of the bag frame's rigid motion
    v: int  # index of its volume unknown
    vol_row: int
    contact_row0: int  # -1 when there is no contact
    e0: int = -1  # first strap elongation unknown (one per strap of the bag)
    strap_row0: int = -1
    n_straps: int = 0
    gauge_row0: int = -1  # sum u = 0 (3 rows), sum (X_ref - C0) x u = 0 (3 rows)


@dataclass
class _BagTerms:
    """What every builder of a flexible bag's terms needs: its layout, data, reference
    placement and the unknown indices of its nodes, faces and frame."""

    lay: Layout
    bag: object  # model.problem.Bag
    bs: object  # physics.system.BagSystem
    Xr: np.ndarray  # (n, 3) X_ref
    C0: np.ndarray  # (3,) centroid of X_ref
    unode: np.ndarray  # (n, 3) unknown index of each node coordinate
    utri: np.ndarray  # (faces, 9) the same per face
    qf: np.ndarray  # (faces, 6) the bag frame's unknowns, per face
    qn: np.ndarray  # (n, 6) the same per node

    @property
    def name(self):
        return self.bag.name

    @property
    def X0(self):
        return self.bs.mesh.vertices

    @property
    def faces(self):
        return self.bs.mesh.faces

    @property
    def n(self):
        return self.lay.n_nodes

    @property
    def nf(self):
        return len(self.faces)

    @property
    def Xrt(self):
        return self.Xr[self.faces].reshape(-1, 9)

    @classmethod
    def of(cls, nlp: "EquilibriumNLP", lay: Layout) -> "_BagTerms":
        bs = nlp.system.bags[lay.bag]
        Xr, C0 = nlp._reference(lay)
        n, nf = lay.n_nodes, len(bs.mesh.faces)
        unode = lay.u0 + 3 * np.arange(n)[:, None] + np.arange(3)
        q = lay.q0 + np.arange(6)
        return cls(lay, nlp.system.problem.bags[lay.bag], bs, Xr, C0, unode,
                   unode[bs.mesh.faces].reshape(-1, 9), np.tile(q, (nf, 1)), np.tile(q, (n, 1)))


class EquilibriumNLP:
    """The NLP of one system (built once; solved at every heel)."""

    #: The builders of a flexible bag's terms, in the order their groups are assembled.
    #: A term of the bag's nodes alone is a row of energy.terms (_bag_energy_terms);
    #: one that couples them to the pose or the volume is a builder here.
    BAG_TERMS = ("_bag_hydrostatics", "_bag_energy_terms", "_bag_gauge", "_bag_volume",
                 "_bag_straps", "_bag_contact", "_bag_gas")

    def __init__(self, system: System, ref_pose, contact: bool = True, heeling: bool = False):
        """ref_pose: (h, trim, heel) of the reference placement X_ref of the bags;
        heeling: add the potential -M_h heel of a constant heeling moment M_h, whose
        M_h / W is the last NLP parameter (the floating attitude, bounds_free)."""
        self.system = system
        prob = system.problem
        env = prob.environment
        self.g = env.gravity
        self.rho_g = env.water_density * env.gravity
        self.W = system.total_mass * env.gravity
        self.G = np.asarray(system.G, float)
        wave = prob.wave
        # Beneath a wave the hydrostatic terms are energy.wave's; height 0 is calm water.
        self.wave = None if wave is None or wave.calm else wave
        self.wave_params = (None if self.wave is None
                            else np.r_[self.rho_g, self.wave.parameters()])
        self.ref_pose = tuple(float(v) for v in ref_pose)
        # solver.contact_gradients: one mapped gradient Function per node count.
        self.contact_gradient_maps = {}
        self._kernels = {}  # _kernel: each term's kernels, built once
        flex = [i for i, b in enumerate(prob.bags) if not b.rigid]
        # The hull's implicit: a closed-form SX phi (generated kinds), or the sampled
        # GridImplicit of a mesh hull (grid_phi); contact needs one of the two.
        self.phi = hull_implicit(prob.body.hull) if flex and contact else None
        self.grid_phi = (hull_grid_implicit(prob.body.hull)
                         if flex and contact and self.phi is None else None)
        if flex and contact and self.phi is None and self.grid_phi is None:
            raise ValueError(f"hull kind {prob.body.hull.kind!r} has no implicit description: "
                             "contact of the flexible bags against it cannot be resolved")
        self._lay_out(flex)
        self.n_bags = len(prob.bags)
        self.heeling = heeling
        # pressures, body mass, body CG z (, heeling moment / W)
        self.n_p = self.n_bags + 2 + int(heeling)

        self.groups, self.dense = [], []
        # The linear rows (row, column, value): the heel row and r's linear part first.
        self.lin = ([0, 1, 2, 3], [2, 3, 4, 5], [1.0, 1.0, 1.0, 1.0])
        self._rigid_hydrostatics()
        self._rigid_gravity()
        self._attitude()
        if heeling:
            self._heeling_moment()
        for lay in self.layout:
            bag = _BagTerms.of(self, lay)
            for name in self.BAG_TERMS:
                getattr(self, name)(bag)
        lin_r, lin_c, lin_v = self.lin
        G_lin = sps.csr_matrix((lin_v, (lin_r, lin_c)), shape=(self.n_g, self.n_x))
        self.nlp = AssembledNLP(self.n_x, self.groups, self.n_g, G_lin, n_p=self.n_p,
                                dense_terms=self.dense)

    def _lay_out(self, flex):
        """Unknowns and rows of every flexible bag (Layout), and the reference placement
        X_ref of its nodes with its centroid C0."""
        system = self.system
        n_x, n_row = 6, 4 + len(flex)
        self.layout = []
        for j, i in enumerate(flex):
            n = len(system.bags[i].mesh.vertices)
            self.layout.append(Layout(i, n_x, n, n_x + 3 * n, -1, 4 + j, -1))
            n_x += 3 * n + 6
        for lay in self.layout:
            lay.v = n_x
            n_x += 1
            if self.has_contact:
                lay.contact_row0 = n_row
                n_row += lay.n_nodes
            lay.n_straps = len(system.bags[lay.bag].strap_nodes)
            lay.e0, lay.strap_row0 = n_x, n_row
            n_x += lay.n_straps
            n_row += lay.n_straps
            lay.gauge_row0 = n_row
            n_row += 6
        self.n_x, self.n_g = n_x, n_row
        h, trim, heel = self.ref_pose
        self._refs = {}
        for lay in self.layout:
            Xr = body_to_world(system.bags[lay.bag].mesh.vertices, heel, trim, h, self.G)
            self._refs[lay.bag] = (Xr, Xr.mean(axis=0))

    def _kernel(self, build, *args):
        """build(*args): the kernel(s) of a term, built on first use by this NLP."""
        key = (build, args)
        if key not in self._kernels:
            self._kernels[key] = build(*args)
        return self._kernels[key]

    def _linear(self, rows, cols, values):
        lin_r, lin_c, lin_v = self.lin
        lin_r += list(rows)
        lin_c += list(cols)
        lin_v += list(values)

    # ---- the body's terms ---------------------------------------------------

    def _rigid_hydrostatics(self):
        """The hull and every rigid bag: one numpy term in (h, r) (energy.rigid_hydrostatics)."""
        system, prob = self.system, self.system.problem
        rigid_tri = [system.hull.triangles]
        rigid_tri += [system.bags[i].mesh.triangles for i, b in enumerate(prob.bags) if b.rigid]
        if self.wave is not None:
            tri = np.concatenate(rigid_tri) - self.G
            kernel, dry, chain = self._kernel(_rigid_wave_kernels, self.wave.profile)
            self.rigid_hydro = None
            self.groups.append(ElementGroup(
                "rigid_wave", kernel, np.tile([0, 1, 2], (len(tri), 1)),
                np.hstack([tri.reshape(-1, 9), np.tile(self.wave_params, (len(tri), 1))]),
                zero_when=dry, parallel=True, chain=chain, divisor=self.W))
            return
        self.rigid_hydro = RigidHydrostatics(np.concatenate(rigid_tri), self.G, self.rho_g)
        W = self.W

        def hull_term(x4):
            v, g, H = self.rigid_hydro.evaluate(x4)
            return v / W, g / W, H / W

        self.dense.append(DenseTerm("rigid_hydro", [0, 3, 4, 5], hull_term))

    def _rigid_gravity(self):
        """Rigid point masses: the body (its mass and CG height are NLP parameters), half
        of every strap lumped on its anchor, every rigid bag."""
        system, prob, G = self.system, self.system.problem, self.G
        pts, masses, pmap = [np.asarray(prob.body.center_of_gravity, float)], [prob.body.mass], []
        pmap.append([-1, -1, self.n_bags + 1, -1, -1, -1, self.n_bags, -1])
        cg_strap = system.body_mass * system.body_cg - prob.body.mass * G
        strap_mass = system.body_mass - prob.body.mass
        if strap_mass > 0:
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
        hr = np.array([0, 3, 4, 5])
        self.groups.append(ElementGroup("rigid_gravity", self._kernel(_rigid_gravity_kernel),
                                        np.tile(hr, (len(pts), 1)), par,
                                        p_map=np.asarray(pmap, int), divisor=self.W))

    def _attitude(self):
        """Rows 1-3: r - r(trim, heel) = 0, their nonlinear part."""
        self.groups.append(ElementGroup("attitude", self._kernel(_attitude_kernel),
                                        np.tile([1, 2], (3, 1)),
                                        np.eye(3), rows=np.array([1, 2, 3])))

    def _heeling_moment(self):
        """-(M_h / W) heel: the work of a constant heeling moment, M_h / W the last NLP
        parameter."""
        x, p = ca.SX.sym("x", 1), ca.SX.sym("p", 1)
        kern = ca.Function("heeling_moment", [x, p], [-p[0] * x[0]])
        self.groups.append(ElementGroup("heeling_moment", kern, np.array([[2]]),
                                        np.array([[0.0]]),
                                        p_map=np.array([[self.n_p - 1]])))

    # ---- a flexible bag's terms (BAG_TERMS) ---------------------------------

    def _bag_hydrostatics(self, b: "_BagTerms"):
        if self.wave is not None:
            kernel, dry, chain = self._kernel(_bag_wave_kernels, self.wave.profile)
            self.groups.append(ElementGroup(
                f"{b.name}_hydro", kernel, np.hstack([b.utri, b.qf]),
                np.hstack([b.Xrt, np.tile(b.C0, (b.nf, 1)),
                           np.tile(self.wave_params, (b.nf, 1))]),
                zero_when=dry, parallel=True, chain=chain, divisor=self.W))
            return
        kernel, dry, chain = self._kernel(_bag_hydro_kernels)
        self.groups.append(ElementGroup(
            f"{b.name}_hydro", kernel, np.hstack([b.utri, b.qf]),
            np.hstack([b.Xrt, np.tile(b.C0, (b.nf, 1)), np.full((b.nf, 1), self.rho_g)]),
            zero_when=dry, parallel=True, chain=chain, divisor=self.W))

    def _bag_energy_terms(self, b: "_BagTerms"):
        """The registered terms of the bag's nodes (energy.terms: membrane, bending,
        gravity, ...), one group each."""
        env = self.system.problem.environment
        for term, el in bag_elements(b.bag, b.bs, env):
            k, j = el.nodes.shape
            kernel = self._kernel(_bag_term_kernel, el.kernel, j, term.rigid_invariant)
            idx = b.unode[el.nodes].reshape(k, 3 * j)
            par = [b.Xr[el.nodes].reshape(k, 3 * j)]
            if not term.rigid_invariant:
                idx = np.hstack([idx, np.tile(b.qn[0], (k, 1))])
                par.append(np.tile(b.C0, (k, 1)))
            self.groups.append(ElementGroup(f"{b.name}_{term.name}", kernel, idx,
                                            np.hstack(par + [el.params]), divisor=self.W))

    def _bag_gauge(self, b: "_BagTerms"):
        """Gauge rows (linear): the shape Y carries no net translation or infinitesimal
        rotation of X_ref; the bag frame q carries them."""
        n, unode = b.n, b.unode
        d = b.Xr - b.C0
        r0 = b.lay.gauge_row0
        for a in range(3):
            self._linear([r0 + a] * n, unode[:, a], [1.0 / n] * n)
        for a, (b1, b2) in enumerate(((1, 2), (2, 0), (0, 1))):
            # (d x u)_a = d_b1 u_b2 - d_b2 u_b1
            self._linear([r0 + 3 + a] * (2 * n), list(unode[:, b2]) + list(unode[:, b1]),
                         list(d[:, b1] / n) + list(-d[:, b2] / n))

    def _bag_volume(self, b: "_BagTerms"):
        """The row v - Vol(Y)/V0 = 0: its volume part here, v linear."""
        lay = b.lay
        self.groups.append(ElementGroup(
            f"{b.name}_volume", self._kernel(_volume_kernel), b.utri,
            np.hstack([b.Xrt, np.full((b.nf, 1), 1.0 / b.bs.design_volume)]),
            rows=np.full(b.nf, lay.vol_row)))
        self._linear([lay.vol_row], [lay.v], [1.0])

    def _bag_straps(self, b: "_BagTerms"):
        bs, lay = b.bs, b.lay
        if not len(bs.strap_nodes):
            return
        energy, row = self._kernel(_strap_kernels)
        straps = [self.system.problem.straps[i] for i in bs.strap_index]
        e_idx = lay.e0 + np.arange(lay.n_straps)
        par = np.array([[axial_stiffness(st.youngs_modulus, st.width, st.thickness), L0]
                        for st, L0 in zip(straps, bs.strap_rest)])
        self.groups.append(ElementGroup(f"{b.name}_straps", energy,
                                        e_idx[:, None], par, divisor=self.W))
        par = np.array([[*st.anchor, *self.G, *b.Xr[j], *b.C0, L0]
                        for st, j, L0 in zip(straps, bs.strap_nodes, bs.strap_rest)])
        idx = np.hstack([np.tile(np.arange(3), (len(straps), 1)),
                         b.unode[bs.strap_nodes], b.qn[: len(straps)], e_idx[:, None]])
        self.groups.append(ElementGroup(f"{b.name}_strap_rows", row, idx, par,
                                        rows=lay.strap_row0 + np.arange(lay.n_straps)))

    @property
    def has_contact(self) -> bool:
        """Whether the flexible bags have contact rows against the hull."""
        return self.phi is not None or self.grid_phi is not None

    def contact_gradients(self, X) -> np.ndarray:
        """(n, 3) grad phi of the hull's implicit at body-frame points X (n, 3)."""
        if self.grid_phi is not None:
            return self.grid_phi.evaluate(X, order=1)[1]
        maps = self.contact_gradient_maps
        if len(X) not in maps:
            p = ca.SX.sym("p", 3)
            jac = ca.Function("dphi", [p], [ca.gradient(self.phi(p), p)])
            maps[len(X)] = jac.map(len(X))
        return np.asarray(maps[len(X)](X.T)).T

    def _bag_contact(self, b: "_BagTerms"):
        """phi_hull(body-frame position of each node) >= 0; x = [pose; u; q],
        p = [X_ref; C0; G]."""
        if not self.has_contact:
            return
        x, p = ca.SX.sym("x", 12), ca.SX.sym("p", 9)
        pose = x[0:3]
        R = rotation(pose[2], pose[1], ca)
        Xw = _place(x[6:12], p[0:3] + DISPLACEMENT_SCALE * x[3:6], p[3:6])
        body = ca.mtimes(R.T, Xw - ca.vertcat(0, 0, pose[0])) + p[6:9]
        Xr = b.Xr
        idx = np.hstack([np.tile(np.arange(3), (len(Xr), 1)), b.unode, b.qn])
        par = np.hstack([Xr, np.tile(b.C0, (len(Xr), 1)), np.tile(self.G, (len(Xr), 1))])
        if self.grid_phi is not None:
            self.groups.append(GridContactGroup(
                f"{b.name}_contact", ca.Function("contact_place", [x, p], [body]), idx, par,
                rows=b.lay.contact_row0 + np.arange(len(Xr)), parallel=True,
                implicit=self.grid_phi))
            return
        y = ca.SX.sym("y", 3)
        chain = (ca.Function("contact_place", [x, p], [body]),
                 ca.Function("contact_phi", [y, p], [self.phi(y)]))
        kern = ca.Function("contact", [x, p], [chain[1](body, p)])
        self.groups.append(ElementGroup(
            f"{b.name}_contact", kern, idx, par, rows=b.lay.contact_row0 + np.arange(len(Xr)),
            parallel=True, chain=chain))

    def _bag_gas(self, b: "_BagTerms"):
        bag, lay = b.bag, b.lay
        gas = gas_kernel(bag.gas)
        V0 = b.bs.design_volume
        xs, ps = ca.SX.sym("x", 1), ca.SX.sym("p", 4)
        kern = ca.Function("gas", [xs, ps], [gas(ps[1] * xs, ps)])  # ps[1] = V0
        self.groups.append(ElementGroup(
            f"{b.name}_gas", kern, np.array([[lay.v]]),
            np.array([[bag.pressure, V0, self.system.problem.environment.atmospheric_pressure,
                       bag.heat_capacity_ratio]]),
            p_map=np.array([[lay.bag, -1, -1, -1]]), divisor=self.W))

    def reference_positions(self, lay: Layout) -> np.ndarray:
        """(n, 3) world positions X_ref of a flexible bag's nodes (u = 0), m."""
        return self._reference(lay)[0]

    def _reference(self, lay: Layout):
        """(X_ref (n, 3), C0 (3,)): the bag's reference placement and its centroid, the
        origin of the bag frame's rotation."""
        return self._refs[lay.bag]

    # ---- numbers in and out -------------------------------------------------

    def parameters(self) -> np.ndarray:
        prob = self.system.problem
        return np.array([b.pressure for b in prob.bags]
                        + [prob.body.mass, prob.body.center_of_gravity[2]]
                        + [0.0] * int(self.heeling), float)

    def bounds(self, heel: float):
        """(lbx, ubx, lbg, ubg) of the state at `heel` (rad)."""
        lbg = np.zeros(self.n_g)
        ubg = np.zeros(self.n_g)
        lbg[0] = ubg[0] = heel
        lbx = np.full(self.n_x, -np.inf)
        ubx = np.full(self.n_x, np.inf)
        if trim_is_yaw(heel):  # trim turns the body about the vertical: held at 0
            lbx[1] = ubx[1] = 0.0
        for lay in self.layout:
            if lay.contact_row0 >= 0:
                ubg[lay.contact_row0 : lay.contact_row0 + lay.n_nodes] = np.inf
            lbg[lay.strap_row0 : lay.strap_row0 + lay.n_straps] = -np.inf
            # No bound e >= 0: min EA/(2 L0) e^2 over e >= L - L0 already gives
            # e = max(L - L0, 0), and a slack strap then sits strictly inside (e = 0,
            # row slack > 0) instead of on a bound with a zero multiplier (degenerate).
        return lbx, ubx, lbg, ubg

    def bounds_free(self, heel_limit: float):
        """(lbx, ubx, lbg, ubg) of the floating attitude: the heel row free, the heel
        bounded to +-heel_limit (rad)."""
        lbx, ubx, lbg, ubg = self.bounds(0.0)
        lbg[0], ubg[0] = -np.inf, np.inf
        lbx[2], ubx[2] = -heel_limit, heel_limit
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
            u, q = self._frame_and_shape(lay, Xw)
            x0[lay.u0 : lay.u0 + 3 * lay.n_nodes] = u.ravel()
            x0[lay.q0 : lay.q0 + 6] = q
            x0[lay.v] = 1.0 if bag_body is None else self._volume_ratio(lay, b)
            x0[lay.e0 : lay.e0 + lay.n_straps] = self._elongations(lay, b) / STRAP_SCALE
        return x0

    def _frame_and_shape(self, lay, Xw):
        """(u (n, 3), q (6,)) placing the bag's nodes at world positions Xw (n, 3), with
        the gauge rows satisfied: the translation is the centroid's, the rotation the
        one that best maps X_ref - C0 onto Xw - centroid (Kabsch, whose stationarity is
        sum (X_ref - C0) x R^T (Xw - centroid) = 0)."""
        Xr, C0 = self._reference(lay)
        m = Xw.mean(axis=0)
        A, B = Xr - C0, Xw - m
        U, _, Vt = np.linalg.svd(A.T @ B)
        D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
        R = Vt.T @ D @ U.T  # B ~ A R^T
        Y = C0 + B @ R
        s = DISPLACEMENT_SCALE
        q = np.concatenate([(m - C0) / s, Rotation.from_matrix(R).as_rotvec()])
        return (Y - Xr) / s, q

    def _volume_ratio(self, lay, body_vertices):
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
        s = DISPLACEMENT_SCALE
        u = np.asarray(x[lay.u0 : lay.u0 + 3 * lay.n_nodes]).reshape(-1, 3)
        q = np.asarray(x[lay.q0 : lay.q0 + 6], float)
        Xr, C0 = self._reference(lay)
        return C0 + s * q[:3] + (Xr + s * u - C0) @ rodrigues(q[3:], np).T

    def bag_body_vertices(self, x) -> list:
        """Body-frame vertices of every bag (design shape for rigid bags)."""
        h, trim, heel = x[:3]
        out = [b.mesh.vertices for b in self.system.bags]
        for lay in self.layout:
            out[lay.bag] = world_to_body(self.world_positions(x, lay), heel, trim, h, self.G)
        return out
