"""What the test modules share: data paths, tolerances and the standard problems.

Each standard problem has one name here, used by every module that needs it:

  * BARGE, barge_problem(): the box barge on two sphere bags (tests/data), the small
    flexible test problem; conftest.py's fixture `barge` (built once per test run) is this problem;
  * cylinder_barge(): a box barge with a flexible cylinder bag along each side, as the
    dict a problem file reads into (the loader's bad-input tests edit it; dumps() writes it);
  * BOX_RIGID_BAGS, BOX_FLEXIBLE_BAGS: a 2 x 1 x 0.5 m box on two cylinder bags, as
    problem-file text (the command line's tests);
  * box_toml(): a 2 x 1 x 0.5 m box on two strapped flexible cylinder bags whose every
    rigid motion is restrained (sensitivities, design);
  * PLATE, plate_contact(): a box pressing a cylinder bag flat (nlp's contact);
  * rigid_box(): a rigid wall-sided box whose second-order terms are known by hand.

RIGID_AGREEMENT is how close each method comes to drainage on rigid bags. Also here:
the dicts of the barge's and the bundled model's files (sphere_barge_table,
bundled_table) and their writer (dumps, write_problem); the barge's nlp states
(barge_nlp_states); an `eqsolve` command run in this process (run_eqsolve).

The BUNDLED helicopter model is problems/ac313_1to5.toml (the package ships an identical
copy). A module imports what it uses from here (`from generic import BARGE`); no test
module imports another.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import functools
import io
import json
import os
import time
import tomllib
from types import SimpleNamespace
from pathlib import Path

import numpy as np

from eqsolve.cli import main as eqsolve_main
from eqsolve.geometry.implicit import hull_phi_numpy
from eqsolve.methods.drainage import RigidFloat
from eqsolve.methods.nlp import api as nlp
from eqsolve.methods.nlp.solver import NLP
from eqsolve.methods.records import StateOutcome
from eqsolve.methods.skeleton import Attempt, ContinuationMethod, Measure
from eqsolve.model.loader import load_problem
from eqsolve.physics.pose import rotation
from eqsolve.physics.system import build_system

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
BUNDLED = REPO / "problems" / "ac313_1to5.toml"
BARGE = DATA / "barge_two_spheres.toml"
PLATE = DATA / "plate_on_cylinder_bag.toml"

#: (M as a fraction of max |M|, trim deg, CG height m) by which a method's states on
#: rigid bags may differ from drainage's, which integrates the triangles exactly.
RIGID_AGREEMENT = {
    "drainage": (0.0, 0.0, 0.0),
    # the same triangles and the same exact integration, to IPOPT's tolerance
    # (measured 3e-11, 4e-16 deg, 2e-12 m on the rigid barge)
    "nlp": (1e-6, 1e-6, 1e-8),
    # the uniform centroid pressure errs on the triangles the waterline cuts (the
    # barge's hull: 25 cm ones), and the rest state is found to relax's force and moment
    # tolerances (measured 0.74 %, 0.009 deg, 0.2 mm on the rigid barge)
    "relax": (1e-2, 0.05, 1e-3),
}


@functools.cache
def barge_problem():
    """The two-sphere barge, loaded once per process (a Problem is frozen: sharing it is
    safe)."""
    return load_problem(BARGE)


@functools.cache
def bundled_problem():
    """The bundled helicopter model, loaded once per process."""
    return load_problem(BUNDLED)


def with_bag_mesh(problem, mesh_size):
    bags = tuple(dataclasses.replace(b, mesh_size=mesh_size) for b in problem.bags)
    return dataclasses.replace(problem, bags=bags)


def with_membrane(problem, membrane):
    bags = tuple(dataclasses.replace(b, membrane=membrane) for b in problem.bags)
    return dataclasses.replace(problem, bags=bags)


# --------------------------------------------------------------------------- problem files


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)  # nan and inf are TOML too
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def dumps(data: dict, prefix: str = "") -> str:
    """TOML text for a dict of scalars, tables and arrays of tables (tests only)."""
    lines, later = [], []
    for key, value in data.items():
        name = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            later.append(f"\n[{name}]\n" + dumps(value, name))
        elif isinstance(value, list) and value and all(isinstance(x, dict) for x in value):
            later.extend(f"\n[[{name}]]\n" + dumps(x, name) for x in value)
        else:
            lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + "\n" + "".join(later)


def cylinder_barge() -> dict:
    """A box barge with a flexible cylinder bag along each side, two straps per bag."""
    bag = {
        "kind": "cylinder",
        "axis": [1.0, 0.0, 0.0],
        "radius": 0.25,
        "length": 2.0,
        "pressure": 20000.0,
        "mass": 5.0,
        "youngs_modulus": 1.0e9,
        "poisson_ratio": 0.3,
        "thickness": 0.002,
        "mesh_size": 0.1,
    }
    straps = []
    for name, side in (("port", -1.0), ("starboard", 1.0)):
        for x in (-0.5, 0.5):
            straps.append(
                {
                    "bag": name,
                    "anchor": [x, side * 1.0, 0.0],  # on the hull's side face
                    "attach": [x, side * 1.05, 0.0],  # on the bag's inner generator
                    "youngs_modulus": 3.0e9,
                    "width": 0.075,
                    "thickness": 0.002,
                    "mass": 0.01,
                }
            )
    return {
        "name": "box barge",
        "body": {
            "mass": 2000.0,
            "center_of_gravity": [0.0, 0.0, -0.1],
            "hull": {"kind": "box", "center": [0, 0, 0], "size": [4, 2, 1], "mesh_size": 0.25},
        },
        "bag": [
            dict(bag, name="port", center=[0.0, -1.3, 0.0]),
            dict(bag, name="starboard", center=[0.0, 1.3, 0.0]),
        ],
        "strap": straps,
    }


def sphere_barge_table() -> dict:
    """The two-sphere barge's file as the dict it reads into: mass 560, CG [2, 0, 0.05],
    box [2, 0, 0] of [4, 1, 0.6]."""
    return tomllib.loads(BARGE.read_text())


def bundled_table() -> dict:
    """The bundled model's file as the dict it reads into."""
    return tomllib.loads(BUNDLED.read_text())


def edited(data: dict, edit) -> dict:
    """A deep copy of `data` with `edit(copy)` applied."""
    data = copy.deepcopy(data)
    edit(data)
    return data


def write_problem(tmp_path: Path, data: dict | str, name: str = "problem.toml") -> Path:
    """`data` (TOML text, or a dict written by dumps) as tmp_path / name."""
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else dumps(data), encoding="utf-8")
    return path


BOX_RIGID_BAGS = """\
name = "box with two side bags"

[environment]
water_density = 1000.0

[body]
mass = 300.0
center_of_gravity = [0.0, 0.0, 0.1]

[body.hull]
kind = "box"
center = [0.0, 0.0, 0.0]
size = [2.0, 1.0, 0.5]
mesh_size = 0.25

[[bag]]
name = "port"
kind = "cylinder"
center = [0.0, -0.7, 0.0]
axis = [1.0, 0.0, 0.0]
radius = 0.2
length = 1.6
pressure = 20000.0
mass = 1.0
rigid = true
mesh_size = 0.1

[[bag]]
name = "stbd"
kind = "cylinder"
center = [0.0, 0.7, 0.0]
axis = [1.0, 0.0, 0.0]
radius = 0.2
length = 1.6
pressure = 20000.0
mass = 1.0
rigid = true
mesh_size = 0.1
"""


BOX_FLEXIBLE_BAGS = (
    BOX_RIGID_BAGS.replace(
        "rigid = true",
        "rigid = false\nyoungs_modulus = 83.0e9\npoisson_ratio = 0.3\nthickness = 0.0022",
    )
    + """
[[strap]]
bag = "port"
anchor = [0.0, -0.45, 0.0]
attach = [0.0, -0.5, 0.0]
youngs_modulus = 3.0e9
width = 0.075
thickness = 0.002

[[strap]]
bag = "stbd"
anchor = [0.0, 0.45, 0.0]
attach = [0.0, 0.5, 0.0]
youngs_modulus = 3.0e9
width = 0.075
thickness = 0.002
"""
)


def one_error_line(err: str):
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("eqsolve: error: "), err
    assert "Traceback" not in err
    return lines[0]


def run_eqsolve(*args, cwd=None) -> SimpleNamespace:
    """`eqsolve ARGS` run in this process (cli.main) from `cwd`, as (returncode, stdout,
    stderr): for the tests of what a command does. A test of the process itself (signals,
    a fresh interpreter, stderr as the terminal shows it) starts one instead."""
    out, err, here = io.StringIO(), io.StringIO(), os.getcwd()
    try:
        os.chdir(cwd or here)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = eqsolve_main([str(a) for a in args])
    finally:
        os.chdir(here)
    return SimpleNamespace(returncode=rc, stdout=out.getvalue(), stderr=err.getvalue())


def box_toml(mesh_bag=0.12, pressure=20000.0, rigid=False, youngs_modulus=5.0e9) -> str:
    """A 2 x 1 x 0.5 m box (250 kg) on two flexible cylinder bags (r 0.15 m, 1.2 m long),
    each 0.03 m off a side wall at its design shape and held by four straps: two from
    the wall above it, two from below (taut and unstressed at the design shape), so that
    buoyancy presses it on the wall and every rigid motion of the bag is restrained."""
    lines = [
        'name = "box on two flexible bags"', "[environment]", "water_density = 1000.0",
        "[body]", "mass = 250.0", "center_of_gravity = [0.02, 0.01, 0.05]",
        "[body.hull]", 'kind = "box"', "center = [0.0, 0.0, 0.0]", "size = [2.0, 1.0, 0.5]",
        "mesh_size = 0.25",
    ]  # fmt: skip
    r, zc, c = 0.15, -0.12, np.sqrt(0.5)
    straps = []
    for name, sy in (("port", -1), ("stbd", 1)):
        yc = sy * 0.68
        lines += [
            "[[bag]]", f'name = "{name}"', 'kind = "cylinder"', f"center = [0.0, {yc}, {zc}]",
            "axis = [1.0, 0.0, 0.0]", f"radius = {r}", "length = 1.2",
            f"pressure = {pressure}", "mass = 0.5", f"rigid = {str(rigid).lower()}",
            f"youngs_modulus = {youngs_modulus}", "poisson_ratio = 0.3",
            "thickness = 0.0022", f"mesh_size = {mesh_bag}",
        ]  # fmt: skip
        for xs in (-1, 1):
            for up, za in ((1, 0.06), (-1, -0.2)):
                att = (xs * 0.45, yc - sy * r * c, zc + up * r * c)
                straps += [
                    "[[strap]]", f'bag = "{name}"', f"anchor = [{xs * 0.5}, {sy * 0.5}, {za}]",
                    "attach = [{:.6f}, {:.6f}, {:.6f}]".format(*att),
                    "youngs_modulus = 3.0e9", "width = 0.075", "thickness = 0.002",
                    "mass = 0.003",
                ]  # fmt: skip
    return "\n".join(lines + straps) + "\n"


def rigid_box(L, B, T, KG):
    """A rigid box hull L x B x depth 2 (x, y, z), keel at z = -1, floating at draught
    T with its CG KG above the keel, centred fore and aft."""
    import trimesh

    from eqsolve.geometry.mesh import TriMesh
    from eqsolve.model.problem import Body, Environment, Hull, Problem
    from eqsolve.physics.system import System

    b = trimesh.creation.box(extents=[L, B, 2.0])
    cg = np.array([0.0, 0.0, -1.0 + KG])
    mass = 1025.0 * L * B * T
    prob = Problem(name="box", environment=Environment(1025.0, 9.80665, 101325.0),
                   body=Body(mass=mass, center_of_gravity=tuple(cg), hull=Hull(kind="mesh")))
    return prob, System(prob, TriMesh(np.asarray(b.vertices), np.asarray(b.faces)), (), mass,
                        cg, cg)


# --------------------------------------------------------------------------- solved states


def barge_nlp_states(heels):
    """(the NLP method on the barge, [upright state, the states at `heels` deg]), each
    state solved from the one before."""
    m = NLP(barge_problem(), {"sensitivity": False})
    start = m.upright()
    out = [start]
    for heel in heels:
        a = m.solve_state(np.radians(heel), start)
        assert a.converged
        start = a.result
        out.append(start)
    return m, out


ON_PLATE = 1e-5  # m: a node with phi below this lies on the plate


def solve_upright(problem, options=None, start=None):
    """(system, solver, solution) of the upright state: as nlp.solve_curve does (from
    the rigid equilibrium, cold from the design shape), or warm from `start`, a
    solution of the same problem with the other membrane law (the unknowns are the
    same)."""
    system = build_system(problem)
    rig = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
    solver = nlp.NLPSolver(system, (rig.h, rig.trim, 0.0), options=options)
    if start is None:
        sol = solver.solve(0.0, None, x0=solver.model.initial_guess((rig.h, rig.trim, 0.0)))
    else:
        sol = solver.solve(0.0, start)
    return system, solver, sol


def plate_contact(problem, options=None) -> dict:
    """Solve the upright state and measure the bag's contact force and contact area.

    SVK bags: cold, as nlp.solve_curve does. Tension-field bags: from the SVK state
    (the same problem with membrane = "svk"), warm. Cold from the stress-free design
    shape, IPOPT's first steps run along the slack skin's zero-stiffness directions
    (IPOPT's steps grow to 10^3 in the scaled unknowns at iterations 2-4) and end on
    another equilibrium of this problem, 188 iterations later: the box turned over in
    pitch (trim 180 deg), floating by itself with the weightless bag out of the water
    on its cords, potential 0.78 W m lower than the upright state's. That is a branch
    of the problem (trim is free), not the state this test is about."""
    t0 = time.perf_counter()
    start = None
    if any(b.membrane == "tension-field" for b in problem.bags):
        _, _, start = solve_upright(with_membrane(problem, "svk"), options)
        assert start.success, start.status
    system, solver, sol = solve_upright(problem, options, start)
    model = solver.model
    assert sol.success, sol.status
    outcome, _ = nlp.state_outcome(solver, sol, time.perf_counter() - t0)
    record = outcome.record
    bag = record["bags"][0]
    R = rotation(sol.x[2], sol.x[1])

    # Contact force on every node from its multiplier, as state_outcome sums it
    # (body frame; the plate's outward normal is -z there).
    lay = model.layout[0]
    X = model.bag_body_vertices(sol.x)[0]
    lam = sol.lam_g[lay.contact_row0 : lay.contact_row0 + lay.n_nodes]
    grad = nlp.contact_gradients(model, X)
    f = (-model.W * lam)[:, None] * grad
    F_body = f.sum(axis=0)

    # The contact area from the geometry alone.
    faces = system.bags[0].mesh.faces
    on = hull_phi_numpy(problem.body.hull, X) < ON_PLATE
    tri = X[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    node_area = np.zeros(len(X))
    for k in range(3):
        np.add.at(node_area, faces[:, k], area / 3.0)
    n_on = on[faces].sum(axis=1)
    # Inside the band: on the flat face (away from the box's rounded edges), and so is
    # every neighbour.
    flat = on & (np.abs(grad[:, 2] + 1.0) < 1e-9)
    flat_face = flat[faces].all(axis=1)
    interior = flat.copy()
    for k in range(3):
        np.logical_and.at(interior, faces[:, k], flat_face)

    # The cords' pull on the box (world frame), from the recorded tensions.
    bs = system.bags[0]
    pull = np.zeros(3)
    for T, j, n in zip(bag["strap_tension_N"], bs.strap_index, bs.strap_nodes, strict=True):
        d = X[n] - np.asarray(problem.straps[j].anchor, float)
        pull += T * (R @ d) / np.linalg.norm(d)
    return {
        "record": record,
        "bag": bag,
        "nodes": len(X),
        "p": bag["pressure_gauge_Pa"],
        "F": float(np.linalg.norm(F_body)),
        "F_normal": float(-F_body[2]),  # along the plate's normal, pressing the bag
        "F_world": R @ F_body,  # on the bag
        "cord_pull_world": pull,  # on the box
        "box_weight": system.body_mass * problem.environment.gravity,
        "hull_min_z": float(outcome.meshes["hull"].vertices[:, 2].min()),
        "f": f,
        "on": on,
        "interior": interior,
        "node_area": node_area,
        "A_node": float(node_area[on].sum()),
        "A_inner": float(area[n_on == 3].sum()),
        "A_outer": float(area[n_on >= 1].sum()),
        "iterations": sol.iterations,
        "pose": sol.x[:3].copy(),
        "law": problem.bags[0].membrane,
        "status": sol.status,
        "wall_s": time.perf_counter() - t0,
    }


# --------------------------------------------------------------------------- double well

K_TILT = 0.01  # tilt of the double well per degree of heel
PHI0 = 50.0  # heel (deg) of the untilted well
WL = 100.0  # N m: the potential's scale
OVERSHOOT = 8.0  # the toy solver's predictor overshoots the tangent by this factor


def _wells(t):
    """The stationary points of theta^4 / 4 - theta^2 / 2 + t theta, ascending: roots of
    theta^3 - theta + t = 0 (two minima and a maximum for |t| < 2 / (3 sqrt 3))."""
    r = np.roots([1.0, 0.0, -1.0, t])
    return np.sort(r[np.abs(r.imag) < 1e-12].real)


class DoubleWell(ContinuationMethod):
    """A one-unknown model of a branch that ends: Pi(theta; phi) = WL (theta^4 / 4 -
    theta^2 / 2 + t theta), t = K_TILT (phi - PHI0) with phi in deg. By the envelope
    theorem M = dPi*/dphi (per rad) = WL K_TILT (180 / pi) theta*. The right-hand well
    ends at t = 2 / (3 sqrt 3), phi = 88.49 deg (a fold); before it both wells are
    minima. Its solver predicts theta along the tangent, overshooting it OVERSHOOT
    times (as a Newton step can), then falls into the minimum of that basin: a long
    step near the fold lands in the other well, short ones do not."""

    adaptive = True

    def __init__(self):
        super().__init__(None)
        self.solves = 0

    def upright(self):
        return self.solve_state(0.0, None).result

    def solve_state(self, heel, start):
        self.solves += 1
        phi = np.degrees(heel)
        r = _wells(K_TILT * (phi - PHI0))
        if start is None:
            guess = r[-1]
        else:
            phi_a, th_a = start
            guess = th_a - OVERSHOOT * K_TILT * (phi - phi_a) / (3 * th_a**2 - 1)
        theta = r[0] if len(r) == 1 else (r[0] if guess < r[1] else r[2])
        return Attempt(True, (phi, float(theta)))

    @staticmethod
    def moment(theta):
        return WL * K_TILT * np.degrees(1.0) * theta

    def measure(self, attempt, heel_deg):
        return Measure(heel_deg, self.moment(attempt.result[1]), 100.0, frozenset(), attempt)

    def branch_record(self, m, from_heel_deg, curve):
        return {"curve": curve, "righting_moment_Nm": m.moment_Nm,
                "reached_from_heel_deg": from_heel_deg}

    def converged_outcome(self, attempt, heel_deg, wall_s):
        phi, theta = attempt.result
        return StateOutcome({"heel_deg": heel_deg, "theta": theta,
                             "righting_moment_Nm": self.moment(theta)}), None
