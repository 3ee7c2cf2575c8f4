"""The bundled model on its own fuselage read back from an STL file: the `mesh` hull's
sampled contact implicit against the parametric fuselage's closed-form one.

    python benchmarks/mesh_hull_contact.py [--heel 0:10:60] [--out benchmarks/mesh_hull_contact.json]

1. The fuselage is meshed at mesh_size 0.025 m (45,210 triangles) and written as a
   binary STL; the same problem with the STL as a `mesh` hull and the parametric
   fuselage, both at hull mesh_size 0.025, so that the hydrostatics see the same
   triangles and only the contact implicit differs.
2. The implicit's build time (cold cache) and its accuracy: |phi| and | |grad phi| - 1 |
   at points of the parametric surface (the vertices of its mesh at 0.0125) near the
   bags, at the STL's own vertices and face centres near the bags, and at the nodes
   in contact in the parametric solution.
3. The flexible nlp curve of both, side by side: M against max |M|, the bags in
   contact, convergence, and the time per IPOPT iteration (the ratio).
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
from eqsolve.model.loader import load_problem

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"
NEAR_BAGS = 0.08  # m: a hull point this close to a bag's design surface "can be touched"


def stl_problem(problem, stl):
    hull = dataclasses.replace(problem.body.hull, kind="mesh", file=Path(stl), scale=1.0,
                               fuselage=None, contact_resolution=None)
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
    c = eqsolve.solve(problem, heels=heels, method="nlp", criteria=None)
    wall = time.perf_counter() - t
    d = c.to_dict()
    states = d["states"]
    return d, states, wall


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--heel", default="0:10:60")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    out = {"command": "python benchmarks/mesh_hull_contact.py --heel " + args.heel}
    base = load_problem(BUNDLED)
    base = dataclasses.replace(base, body=dataclasses.replace(
        base.body, hull=dataclasses.replace(base.body.hull, mesh_size=0.025)))
    with tempfile.TemporaryDirectory() as tmp:
        stl = Path(tmp) / "fuselage.stl"
        hm = hull_mesh(base.body.hull)
        trimesh.Trimesh(hm.vertices, hm.faces, process=False).export(stl)
        sp = stl_problem(base, stl)
        tm = mesh_file.load_mesh_file(stl, 1.0)
        h = mesh_file.contact_resolution(sp.body.hull)
        t = time.perf_counter()
        implicit = build_grid_implicit(tm.vertices, tm.faces, h)
        out["implicit"] = {"triangles": int(len(tm.faces)), "spacing_m": h,
                           "band_m": implicit.band, "stored_nodes": implicit.stored_nodes,
                           "build_s": time.perf_counter() - t}
        out["accuracy"] = accuracy(base, trimesh.Trimesh(tm.vertices, tm.faces), implicit)
        print(json.dumps(out, indent=1), flush=True)
        d_par, s_par, w_par = curve(base, args.heel)
        d_stl, s_stl, w_stl = curve(sp, args.heel)
        M_par = np.array([s["righting_moment_Nm"] for s in s_par], float)
        M_stl = np.array([s["righting_moment_Nm"] for s in s_stl], float)
        scale = np.nanmax(np.abs(M_par))
        it_par = sum(s.get("iterations") or 0 for s in s_par)
        it_stl = sum(s.get("iterations") or 0 for s in s_stl)
        out["curve"] = {
            "heel_deg": [s["heel_deg"] for s in s_par],
            "M_parametric_Nm": M_par.tolist(), "M_stl_Nm": M_stl.tolist(),
            "max_abs_dM_over_max_abs_M": float(np.nanmax(np.abs(M_stl - M_par)) / scale),
            "converged_parametric": [s["converged"] for s in s_par],
            "converged_stl": [s["converged"] for s in s_stl],
            "in_contact_parametric": [sorted(s.get("bags_in_contact") or []) for s in s_par],
            "in_contact_stl": [sorted(s.get("bags_in_contact") or []) for s in s_stl],
            "iterations_parametric": it_par, "iterations_stl": it_stl,
            "wall_parametric_s": w_par, "wall_stl_s": w_stl,
        }
        print(json.dumps(out["curve"], indent=1), flush=True)
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
