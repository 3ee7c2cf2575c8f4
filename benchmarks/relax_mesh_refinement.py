"""The uniform-pressure error of relax (paper section 2.5) under mesh refinement.

With rigid bags the only difference between relax and drainage on the same mesh is
the pressure model: relax puts the pressure of each triangle's centroid depth,
rho g max(-z_c, 0), uniformly on the triangle; drainage (and nlp) integrate the exact
linear pressure. This script refines hull and bags together and prints, per mesh,
the worst difference max |M_relax - M_drainage| / max |M_drainage| over the heels,
and the observed rate p of error ~ h^p (least squares on log-log).

    python benchmarks/relax_mesh_refinement.py [--out FILE.json]

Run time: a few minutes (the finest fuselage mesh has about 40k triangles).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from eqsolve.methods import drainage
from eqsolve.methods.relax import api as relax
from eqsolve.methods.relax import model as relax_model
from eqsolve.model.loader import load_problem
from eqsolve.physics.system import build_system

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"
HEELS = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
#: hull edge length, m; the bags get 0.8 of it (the bundled ratio 0.04 / 0.05)
HULL_SIZES = [0.1, 0.07, 0.05, 0.035, 0.025]


def refined(problem, h):
    hull = dataclasses.replace(problem.body.hull, mesh_size=h)
    bags = tuple(dataclasses.replace(b, mesh_size=0.8 * h, rigid=True) for b in problem.bags)
    return dataclasses.replace(problem, body=dataclasses.replace(problem.body, hull=hull),
                               bags=bags)


def uniform_pressure_error(problem, h, heels=HEELS, subdivision=0):
    """(worst relative difference, per-heel relax and drainage moments, hull faces) at
    hull size h.

    subdivision: relax's pressure elements on rigid surfaces (relax_model.
    RIGID_PRESSURE_SUBDIVISION); 0 = one per mesh triangle, the paper's element."""
    p = refined(problem, h)
    system = build_system(p)
    d = drainage.solve_curve(p, heels, {}, system=system)
    saved = relax_model.RIGID_PRESSURE_SUBDIVISION
    relax_model.RIGID_PRESSURE_SUBDIVISION = subdivision
    try:
        r = relax.solve_curve(p, heels, {}, system=system)
    finally:
        relax_model.RIGID_PRESSURE_SUBDIVISION = saved
    Md = np.array([s.record["righting_moment_Nm"] for s in d.states])
    Mr = np.array([s.record["righting_moment_Nm"] for s in r.states])
    return float(np.max(np.abs(Mr - Md)) / np.max(np.abs(Md))), Mr, Md, len(system.hull.faces)


def observed_rate(sizes, errors) -> float:
    return float(np.polyfit(np.log(sizes), np.log(errors), 1)[0])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="write the table as JSON")
    args = ap.parse_args(argv)
    problem = load_problem(BUNDLED)
    out = {"heels_deg": HEELS}
    for level in (0, relax_model.RIGID_PRESSURE_SUBDIVISION):
        rows = []
        print(f"relax pressure elements: mesh triangles split {level} time(s) into four")
        print(f"{'hull h (m)':>10} {'bag h (m)':>10} {'faces':>7} {'max|dM|/max|M|':>15} {'s':>6}")
        for h in HULL_SIZES:
            t0 = time.perf_counter()
            err, Mr, Md, n = uniform_pressure_error(problem, h, subdivision=level)
            rows.append({"hull_mesh_size_m": h, "bag_mesh_size_m": 0.8 * h, "hull_faces": n,
                         "relative_error": err, "relax_Nm": Mr.tolist(),
                         "drainage_Nm": Md.tolist()})
            print(f"{h:10.3f} {0.8 * h:10.3f} {n:7d} {err:15.3e} {time.perf_counter() - t0:6.1f}")
        rate = observed_rate([r["hull_mesh_size_m"] for r in rows],
                             [r["relative_error"] for r in rows])
        print(f"observed rate: error ~ h^{rate:.2f}  (heels {HEELS} deg)")
        out[f"subdivision_{level}"] = {"rows": rows, "rate": rate}
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
