"""The fields of a solved state on its surfaces, straps and waterplane (numpy; no I/O).

What `--export-meshes` writes as VTK (report/vtk.py, docs/cli.md lists the fields) is
computed here from a state's world meshes, its record (the body's pose) and the
discretised problem, with the laws the energy uses:

- water pressure: `water_pressure_Pa` of a triangle is the mean of rho g max(-z, 0)
  over the whole triangle at its world position (its dry part counting 0), from the
  exact per-face pressure resultant of physics.hydrostatics (the face clipped at
  z = 0, the linear pressure integrated in closed form). The pressure times the area
  vector of every face is then minus that resultant, so over a closed surface
  sum p A n = -rho g V_sub e_z, exact up to rounding (a few 1e-15 relative on the test
  problems). `wet_fraction` is the wet area over the area, from the same clipping.
- membrane strain: the principal values (e1 >= e2) of the Green-Lagrange strain
  E = (F^T F - I) / 2 of each triangle, from the design (stress-free) triangle to the
  world one; the energy (energy.membrane) is a function of this E.
- membrane stress: the second Piola-Kirchhoff stress S is read off the gradient of the
  bag's own membrane law's kernel (energy.membrane_laws: SVK, or the tension-field
  energy when the bag asks for it), so it is the stress law the solver minimised,
  whatever it is: for a triangle dW/d[x2 - x1, x3 - x1] = A0 t F S D0^-T
  (energy.membrane), hence
  S = C^-1 F^T (dW/dDs) D0^T / (A0 t). The Cauchy stress F S F^T / J (J = a / A0, the
  area stretch) has the principal values of L^T S L / J, C = L L^T. It is in Pa for
  the design thickness t (the model does not follow the thickness), i.e. the stress
  resultant in N/m is the value times t.
- `wrinkled`: 1 where a principal stress of the elastic law is below zero: the minimum
  exported principal stress < 0, unless the law's row says otherwise. The
  tension-field energy carries no compression, and marks the faces it relaxes
  (wrinkled or slack, energy.tension_field.wrinkle_state).
- displacement: world node position minus the design shape carried by the body's pose
  (zero for a rigid bag, to rounding).
- contact force: the hull's force on each node as the method gives it
  (methods.records.StateOutcome.contact_forces); NaN where the method has none (a rigid
  bag is part of the body: its record's contact_force_N is null too).
- strap tension: energy.strap's tension-only law from its world anchor to its attach
  node; NaN for the straps of a rigid bag (null in the record).
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from eqsolve.energy.membrane_laws import membrane_law
from eqsolve.energy.strap import axial_stiffness, strap_tension
from eqsolve.energy.tension_field import _kinematics
from eqsolve.physics import hydrostatics as hs
from eqsolve.physics.wave import triangle_integrals
from eqsolve.physics.pose import body_to_world

#: Names of the parts besides the bags (their VTK file names); a bag whose file name
#: would be one of them gets a tag (part_names).
HULL, STRAPS, WATERPLANE = "hull", "straps", "waterplane"
#: The waterplane quad reaches this fraction of the body's largest horizontal extent
#: beyond the body on every side.
WATERPLANE_MARGIN = 0.25


@dataclass
class Part:
    """One piece of a state for the VTK files.

    points     : (n, 3) world frame, m
    cell_type  : "triangle", "line" or "quad" (meshio's names)
    cells      : (k, 3 | 2 | 4) int, indices into points
    cell_data  : {name: (k,) or (k, c)}; point_data: {name: (n,) or (n, c)}
    """

    points: np.ndarray
    cell_type: str
    cells: np.ndarray
    cell_data: dict = field(default_factory=dict)
    point_data: dict = field(default_factory=dict)


def water_pressure(triangles, rho: float, g: float, wave=None):
    """(mean water pressure Pa (m,), wet fraction (m,)) of each face at its world position.

    triangles : (m, 3, 3) m. The mean is over the whole face, its dry part counting 0,
    so that p * (area vector) is minus the face's exact pressure resultant
    (hydrostatics.pressure_loads_per_triangle). A face of zero area gets 0 and 0.
    """
    tri = np.asarray(triangles, float).reshape(-1, 3, 3)
    a = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    a2 = np.einsum("ij,ij->i", a, a)
    if wave is not None and not wave.calm:  # beneath a wave (physics.wave)
        _, q = triangle_integrals(tri, wave)
        ok = a2 > 0
        return np.where(ok, rho * g * q["D"], 0.0) + 0.0, np.where(ok, np.clip(q["W"], 0, 1), 0.0)
    load = hs.pressure_loads_per_triangle(tri, rho, g)  # parallel to -a
    safe = np.where(a2 > 0, a2, 1.0)
    p = np.where(a2 > 0, -np.einsum("ij,ij->i", load, a) / safe, 0.0) + 0.0  # no -0.0
    wet, src = hs._clip(tri)  # the same exact clipping as the loads
    wet_area = np.bincount(src, weights=np.linalg.norm(
        0.5 * np.cross(wet[:, 1] - wet[:, 0], wet[:, 2] - wet[:, 0]), axis=1),
        minlength=len(tri))  # fmt: skip
    frac = np.clip(np.where(a2 > 0, wet_area / np.sqrt(safe), 0.0), 0.0, 1.0)
    frac[(tri[:, :, 2] <= 0.0).all(axis=1) & (a2 > 0)] = 1.0  # not clipped: 1, not 1 - ulp
    return p, frac


@functools.lru_cache(maxsize=None)
def _membrane_gradient(kernel: ca.Function, n_faces: int) -> ca.Function:
    """The gradient (9, 1) in the current vertices of a membrane law's kernel, mapped
    over n_faces triangles: inputs (x (9, m), p (9 + the law's numbers, m))."""
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", kernel.size1_in(1))
    return ca.Function(f"{kernel.name()}_grad", [x, p],
                       [ca.gradient(kernel(x, p), x)]).map(n_faces)


def second_piola_kirchhoff(bag, X, X0, faces):
    """(S (m, 2, 2) Pa, F (m, 3, 2), Green strain (m, 2, 2)) of a flexible bag's
    triangles, S from the gradient of the bag's membrane energy kernel (module doc).

    bag : model.problem.Bag (its material and membrane law); X : (n, 3) current
    vertices, X0 : (n, 3) design (stress-free) vertices, any frames, m; faces (m, 3).
    S and the strain are written in each design triangle's own basis (energy.membrane).
    """
    faces = np.asarray(faces, int)
    m = len(faces)
    F, Eg, Dinv, A0 = _kinematics(X, faces, X0)
    law = membrane_law(bag.membrane)
    mat = law.parameters(bag)
    par = np.vstack([np.asarray(X0, float)[faces].reshape(m, 9).T,
                     np.tile(np.asarray(mat, float)[:, None], (1, m))])  # fmt: skip
    xs = np.asarray(X, float)[faces].reshape(m, 9).T
    g = np.asarray(_membrane_gradient(law.kernel(), m)(xs, par)).T  # (m, 9)
    dW = np.stack([g[:, 3:6], g[:, 6:9]], axis=2)  # dW/dDs, (m, 3, 2)
    Ft = np.swapaxes(F, 1, 2)
    D0T = np.swapaxes(np.linalg.inv(Dinv), 1, 2)
    S = np.linalg.solve(Ft @ F, Ft @ dW @ D0T) / (A0 * bag.thickness)[:, None, None]
    return 0.5 * (S + np.swapaxes(S, 1, 2)), F, Eg


def membrane_fields(bag, X, X0, faces):
    """(principal Green strains (m, 2), principal Cauchy stresses Pa (m, 2), wrinkled
    (m,) uint8) of a flexible bag's triangles, largest first; arguments as
    second_piola_kirchhoff."""
    S, F, Eg = second_piola_kirchhoff(bag, X, X0, faces)
    C = np.swapaxes(F, 1, 2) @ F
    L = np.linalg.cholesky(C)
    J = np.sqrt(np.linalg.det(C))  # the area stretch a / A0
    cauchy = np.linalg.eigvalsh(np.swapaxes(L, 1, 2) @ S @ L / J[:, None, None])[:, ::-1]
    strain = np.linalg.eigvalsh(Eg)[:, ::-1]
    law = membrane_law(bag.membrane)
    wrinkled = (cauchy[:, 1] < 0.0 if law.wrinkled is None
                else law.wrinkled(bag, X, faces, X0, cauchy))
    return strain, cauchy, wrinkled.astype(np.uint8)


def pose_of(record):
    """(heel rad, trim rad, h m) of a converged state record."""
    return (np.radians(record["heel_deg"]), np.radians(record["trim_deg"]),
            float(record["cg_height_m"]))  # fmt: skip


def part_names(bag_names, safe) -> list:
    """File names (before .vtu) of hull, every bag, straps and waterplane, in that order.

    safe : the file-name function for bag names (report.files.safe_name). A bag whose
    file name is the name of another part (case-insensitively: 'straps', 'waterplane')
    gets '~' and 10 hex digits of the SHA-256 of its name appended, as a long name does.
    """
    fixed = {HULL, STRAPS, WATERPLANE}
    out = [HULL]
    for name in bag_names:
        s = safe(name)
        if s.lower() in fixed:
            s += "~" + hashlib.sha256(str(name).encode("utf-8")).hexdigest()[:10]
        out.append(s)
    return out + [STRAPS, WATERPLANE]


def state_parts(system, outcome, rigid: bool = False) -> list:
    """[(part, Part)] of one converged state: "hull", every bag by name, "straps",
    "waterplane", in that order.

    system  : physics.system.System of the problem as solved (its design meshes, strap
              nodes and rest lengths; the same meshes as the state's)
    outcome : methods.records.StateOutcome with its world meshes
    rigid   : every bag was carried rigidly at its design shape (drainage, --rigid),
              whatever its own `rigid` says
    """
    prob = system.problem
    env = prob.environment
    rho, g = env.water_density, env.gravity
    rec = outcome.record
    heel, trim, h = pose_of(rec)
    meshes = outcome.meshes
    parts = []

    hull = meshes[HULL]
    p, wet = water_pressure(hull.triangles, rho, g, prob.wave)
    parts.append((HULL, Part(np.asarray(hull.vertices, float), "triangle",
                             np.asarray(hull.faces, int),
                             {"water_pressure_Pa": p, "wet_fraction": wet})))  # fmt: skip

    world = {}
    for bag, bs in zip(prob.bags, system.bags):
        mesh = meshes[bag.name]
        X = np.asarray(mesh.vertices, float)
        faces = np.asarray(mesh.faces, int)
        if faces.shape != bs.mesh.faces.shape or np.any(faces != bs.mesh.faces):
            raise ValueError(f"bag {bag.name!r}: the state's mesh is not the problem's mesh")
        world[bag.name] = X
        p, wet = water_pressure(mesh.triangles, rho, g, prob.wave)
        nf = len(faces)
        if rigid or bag.rigid:
            strain, stress = np.zeros((nf, 2)), np.zeros((nf, 2))
            wrinkled = np.zeros(nf, np.uint8)
        else:
            strain, stress, wrinkled = membrane_fields(bag, X, bs.mesh.vertices, faces)
        design = body_to_world(bs.mesh.vertices, heel, trim, h, system.G)
        contact = outcome.contact_forces.get(bag.name)
        contact = (np.full_like(X, np.nan) if contact is None
                   else np.asarray(contact, float).reshape(X.shape))  # fmt: skip
        parts.append((bag.name, Part(X, "triangle", faces, {
            "water_pressure_Pa": p, "wet_fraction": wet,
            "membrane_strain_principal": strain, "membrane_stress_principal_Pa": stress,
            "wrinkled": wrinkled,
        }, {"displacement_m": X - design, "contact_force_N": contact})))

    parts.append((STRAPS, _straps(system, world, heel, trim, h, rigid)))
    parts.append((WATERPLANE, _waterplane([m.vertices for m in meshes.values()])))
    return parts


def _straps(system, world, heel, trim, h, rigid) -> Part:
    """Every strap as a line from its world anchor to its attach node, with its tension."""
    prob = system.problem
    pts, tension = [], []
    by_strap = {}
    for bag, bs in zip(prob.bags, system.bags):
        for k, (j, node) in enumerate(zip(bs.strap_index, bs.strap_nodes)):
            by_strap[int(j)] = (bag, world[bag.name][node], bs.strap_rest[k])
    for j, s in enumerate(prob.straps):
        bag, node, rest = by_strap[j]
        anchor = body_to_world(np.asarray(s.anchor, float)[None, :], heel, trim, h, system.G)[0]
        pts += [anchor, node]
        EA = axial_stiffness(s.youngs_modulus, s.width, s.thickness)
        carried = rigid or bag.rigid  # part of the body: its tension is not computed
        tension.append(np.nan if carried else float(strap_tension(anchor, node, EA, rest)))
    n = len(prob.straps)
    return Part(np.asarray(pts, float).reshape(-1, 3), "line",
                np.arange(2 * n, dtype=int).reshape(n, 2),
                {"tension_N": np.asarray(tension, float)})  # fmt: skip


def _waterplane(vertex_sets) -> Part:
    """The still water z = 0 as one quad (normal +z) around the body's horizontal extent,
    WATERPLANE_MARGIN of its largest side beyond it on every side."""
    pts = np.concatenate([np.asarray(v, float).reshape(-1, 3) for v in vertex_sets])
    lo, hi = pts[:, :2].min(axis=0), pts[:, :2].max(axis=0)
    pad = WATERPLANE_MARGIN * float(np.max(hi - lo))
    (x0, y0), (x1, y1) = lo - pad, hi + pad
    quad = np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])
    return Part(quad, "quad", np.array([[0, 1, 2, 3]]))
