"""The bundled model on its own fuselage read back from an STL file: the `mesh` hull's
sampled contact implicit against the parametric fuselage's closed-form one.

    python benchmarks/mesh_hull_contact.py [--heel 0:10:60] [--out benchmarks/mesh_hull_contact.json]

1. The fuselage is meshed at mesh_size 0.025 m with a chord height of 0.15 mm, as a
   CAD system exports an STL (158,576 triangles; 45,210 at uniform edges, whose facets
   sag up to 10 mm on the blends), and written as a binary STL; the same problem with
   the STL as a `mesh` hull (contact_resolution 5 mm) and the parametric fuselage, both
   at that mesh, so that the hydrostatics see the same triangles and only the contact
   implicit differs.
2. The implicit's build time (cold cache) and its accuracy: |phi| and | |grad phi| - 1 |
   at points of the parametric surface (the vertices of its mesh at 0.0125) near the
   bags, at the STL's own vertices and face centres near the bags, and at the nodes
   in contact in the parametric solution.
3. The time per IPOPT iteration of the two, side by side (the upright state, cold,
   alternating), and their flexible nlp curves: M against max |M|, the bags in
   contact, convergence; |phi| of the STL's implicit at the nodes the parametric
   fuselage pushes on.
4. The build time of the implicit of a fuselage mesh of about 100,000 triangles.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import cKDTree

import eqsolve
from eqsolve.geometry import bag_mesh, hull_mesh
from eqsolve.geometry.grid_implicit import build_grid_implicit, signed_distance
from eqsolve.geometry.hulls import mesh_file
from eqsolve.methods.drainage import RigidFloat
from eqsolve.methods.nlp.ipopt import NLPSolver
from eqsolve.model.loader import load_problem
from eqsolve.physics.pose import world_to_body
from eqsolve.physics.system import build_system

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"
NEAR_BAGS = 0.08  # m: a hull point this close to a bag's design surface "can be touched"
CHORDAL_TOLERANCE = 0.15e-3  # m: the STL export's chord height
CONTACT_RESOLUTION = 0.005  # m: the default rule (half the median edge) would give 3.5 mm


def stl_problem(problem, stl):
    hull = dataclasses.replace(problem.body.hull, kind="mesh", file=Path(stl), scale=1.0,
                               fuselage=None, contact_resolution=CONTACT_RESOLUTION,
                               chordal_tolerance=None)
    return dataclasses.replace(problem, body=dataclasses.replace(problem.body, hull=hull))


def accuracy(problem, stl_mesh, implicit):
    fine = hull_mesh(dataclasses.replace(problem.body.hull, mesh_size=0.0125))
    bags = np.vstack([bag_mesh(b).vertices for b in problem.bags])
    tree = cKDTree(bags)
    P = fine.vertices[tree.query(fine.vertices)[0] < NEAR_BAGS]
    phi, grad = implicit.evaluate(P, order=1)
    d_stl = signed_distance(stl_mesh.vertices, stl_mesh.faces, P)
    S = np.vstack([stl_mesh.vertices, stl_mesh.triangles_center])
    S = S[tree.query(S)[0] < NEAR_BAGS]
    phi_s, grad_s = implicit.evaluate(S, order=1)

    def stats(x):
        x = np.abs(x)
        return {"max": float(x.max()), "p99": float(np.percentile(x, 99)),
                "p90": float(np.percentile(x, 90)), "median": float(np.median(x))}

    return {
        "parametric_surface_points": int(len(P)),
        "phi_at_parametric_surface_m": stats(phi),
        "stl_distance_of_parametric_surface_m": stats(d_stl),
        "grad_norm_error_at_parametric_surface": stats(np.linalg.norm(grad, axis=1) - 1),
        "stl_surface_points": int(len(S)),
        "phi_at_stl_surface_m": stats(phi_s),
        "grad_norm_error_at_stl_surface": stats(np.linalg.norm(grad_s, axis=1) - 1),
    }


def curve(problem, heels):
    t = time.perf_counter()
    # the chordal mesh's estimate (geometry/hulls/fuselage.py) is above the default cap
    c = eqsolve.solve(problem, heels=heels, method="nlp", criteria=None,
                      max_elements=400_000)
    return c, time.perf_counter() - t


def contact_points(c, problem):
    """Body-frame positions of the bag nodes the hull pushes on, over every state."""
    G = np.asarray(problem.body.center_of_gravity, float)
    pts = []
    for st in c.outcome.states:
        r = st.record
        if not r.get("converged"):
            continue
        for name, f in (st.contact_forces or {}).items():
            on = np.linalg.norm(f, axis=1) > 1e-6 * problem.weight
            X = st.meshes[name].vertices[on]
            pts.append(world_to_body(X, np.radians(r["heel_deg"]), np.radians(r["trim_deg"]),
                                     r["cg_height_m"], G))
    return np.vstack(pts) if pts else np.zeros((0, 3))


def in_contact(state):
    return sorted(b["name"] for b in state["bags"] if (b.get("contact_force_N") or 0) > 1.0)


def seconds_per_iteration(problems, repeats=3):
    """The upright state of each problem solved cold from the same start, alternating:
    the least wall time per IPOPT iteration of each (the NLPs are built beforehand)."""
    solvers = {}
    for name, prob in problems.items():
        system = build_system(prob)
        rig = RigidFloat(system).equilibrium(0.0, 0.0, 0.0)
        solvers[name] = (NLPSolver(system, (rig.h, rig.trim, 0.0)), rig)
    best = {name: np.inf for name in problems}
    iters = {}
    for _ in range(repeats):
        for name, (solver, rig) in solvers.items():
            x0 = solver.model.initial_guess((rig.h, rig.trim, 0.0))
            t = time.perf_counter()
            sol = solver.solve(0.0, None, x0=x0)
            best[name] = min(best[name], (time.perf_counter() - t) / max(1, sol.iterations))
            iters[name] = sol.iterations
    return best, iters


def build_100k():
    """The implicit of the bundled fuselage meshed to about 100,000 triangles (0.0165 m)."""
    base = load_problem(BUNDLED)
    hm = hull_mesh(dataclasses.replace(base.body.hull, mesh_size=0.0165))
    h = 0.5 * float(np.median(trimesh.Trimesh(hm.vertices, hm.faces).edges_unique_length))
    t, c = time.perf_counter(), time.process_time()
    g = build_grid_implicit(hm.vertices, hm.faces, h)
    return {"triangles": int(len(hm.faces)), "spacing_m": h, "stored_nodes": g.stored_nodes,
            "build_s": time.perf_counter() - t, "build_cpu_s": time.process_time() - c,
            # the wall time depends on what else the machine runs
            "load_average_1min": os.getloadavg()[0]}


def build_only(path):
    """The two build figures measured again, written into the results file at `path`."""
    out = json.loads(Path(path).read_text()) if path else {}
    out["implicit_100k"] = build_100k()
    base = load_problem(BUNDLED)
    hm = hull_mesh(dataclasses.replace(base.body.hull, mesh_size=0.025,
                                       chordal_tolerance=CHORDAL_TOLERANCE))
    h = CONTACT_RESOLUTION
    t, c = time.perf_counter(), time.process_time()
    g = build_grid_implicit(hm.vertices, hm.faces, h)
    out.setdefault("implicit", {}).update(
        {"triangles": int(len(hm.faces)), "spacing_m": h, "stored_nodes": g.stored_nodes,
         "build_s": time.perf_counter() - t, "build_cpu_s": time.process_time() - c,
         "load_average_1min": os.getloadavg()[0]})
    print(json.dumps({k: out[k] for k in ("implicit", "implicit_100k")}, indent=1))
    if path:
        Path(path).write_text(json.dumps(out, indent=1) + "\n")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--heel", default="0:10:60")
    ap.add_argument("--out", default=None)
    ap.add_argument("--build-only", action="store_true",
                    help="measure the implicit's build again and update --out's file")
    args = ap.parse_args(argv)
    if args.build_only:
        return build_only(args.out)
    out = {"command": "python benchmarks/mesh_hull_contact.py --heel " + args.heel}
    base = load_problem(BUNDLED)
    base = dataclasses.replace(base, body=dataclasses.replace(
        base.body, hull=dataclasses.replace(base.body.hull, mesh_size=0.025,
                                            chordal_tolerance=CHORDAL_TOLERANCE)))
    out["implicit_100k"] = build_100k()
    print(json.dumps(out, indent=1), flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        stl = Path(tmp) / "fuselage.stl"
        hm = hull_mesh(base.body.hull)
        trimesh.Trimesh(hm.vertices, hm.faces, process=False).export(stl)
        sp = stl_problem(base, stl)
        tm = mesh_file.load_mesh_file(stl, 1.0)
        h = mesh_file.contact_resolution(sp.body.hull)
        t, c = time.perf_counter(), time.process_time()
        implicit = build_grid_implicit(tm.vertices, tm.faces, h)
        out["implicit"] = {"triangles": int(len(tm.faces)), "spacing_m": h,
                           "band_m": implicit.band, "stored_nodes": implicit.stored_nodes,
                           "build_s": time.perf_counter() - t,
                           "build_cpu_s": time.process_time() - c,
                           "load_average_1min": os.getloadavg()[0]}
        out["accuracy"] = accuracy(base, trimesh.Trimesh(tm.vertices, tm.faces), implicit)
        print(json.dumps(out, indent=1), flush=True)
        spi, its = seconds_per_iteration({"parametric": base, "stl": sp})
        out["iteration"] = {"seconds_per_iteration": spi, "upright_iterations": its,
                            "ratio_stl_over_parametric": spi["stl"] / spi["parametric"]}
        print(json.dumps(out["iteration"], indent=1), flush=True)
        c_par, w_par = curve(base, args.heel)
        c_stl, w_stl = curve(sp, args.heel)
        s_par, s_stl = c_par.states, c_stl.states
        M_par = np.array([s["righting_moment_Nm"] for s in s_par], float)
        M_stl = np.array([s["righting_moment_Nm"] for s in s_stl], float)
        scale = np.nanmax(np.abs(M_par))
        P = contact_points(c_par, base)
        phi_c, grad_c = implicit.evaluate(P, order=1)
        d_c = signed_distance(tm.vertices, tm.faces, P)
        out["at_parametric_contact_nodes"] = {
            "nodes": int(len(P)),
            # phi there: the STL's own departure from the parametric surface plus the
            # spline's from the STL
            "max_abs_phi_m": float(np.abs(phi_c).max()),
            "share_abs_phi_below_0.5mm": float(np.mean(np.abs(phi_c) < 5e-4)),
            "max_abs_stl_distance_m": float(np.abs(d_c).max()),
            "max_abs_phi_minus_stl_distance_m": float(np.abs(phi_c - d_c).max()),
            "max_grad_norm_error": float(np.abs(np.linalg.norm(grad_c, axis=1) - 1).max()),
            "share_grad_norm_error_below_2pct": float(np.mean(
                np.abs(np.linalg.norm(grad_c, axis=1) - 1) < 0.02)),
            "grad_norm_error_p90": float(np.percentile(
                np.abs(np.linalg.norm(grad_c, axis=1) - 1), 90)),
        }
        out["curve"] = {
            "heel_deg": [s["heel_deg"] for s in s_par],
            "M_parametric_Nm": M_par.tolist(), "M_stl_Nm": M_stl.tolist(),
            "max_abs_dM_over_max_abs_M": float(np.nanmax(np.abs(M_stl - M_par)) / scale),
            "converged_parametric": [s["converged"] for s in s_par],
            "converged_stl": [s["converged"] for s in s_stl],
            "in_contact_parametric": [in_contact(s) for s in s_par],
            "in_contact_stl": [in_contact(s) for s in s_stl],
            "iterations_parametric": sum(s.get("iterations") or 0 for s in s_par),
            "iterations_stl": sum(s.get("iterations") or 0 for s in s_stl),
            "wall_parametric_s": w_par, "wall_stl_s": w_stl,
        }
        print(json.dumps({k: out[k] for k in ("at_parametric_contact_nodes", "curve")},
                         indent=1), flush=True)
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
