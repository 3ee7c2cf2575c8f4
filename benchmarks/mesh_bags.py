"""Mesh bags against the parametric bags they were written from, on the bundled model.

    python benchmarks/mesh_bags.py [--quick]

The bundled model's four cylinder bags are written out as binary STL files of their
own generated triangles and read back as `kind = "mesh"` bags (the rest of the file
unchanged). For each method the two curves are solved one after the other in this
process and compared: max |M| of the parametric curve, max |M_mesh - M_param| and its
ratio to max |M|, every state converged, and the wall times. Also the time to load
and check each problem (the mesh bags' surface checks and exact distances included).
drainage 0:10:90 and nlp 0:10:60 (nlp 0:30:60 with --quick). Writes
benchmarks/mesh_bags.json.
"""

from __future__ import annotations

import json
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from eqsolve import api
from eqsolve.geometry import bag_mesh
from eqsolve.model.loader import load_problem

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def mesh_file_text(text: str, files: dict) -> str:
    """The problem text with each [[bag]]'s shape keys replaced by `file`."""
    head, *blocks = text.split("[[bag]]")
    out = [head]
    for blk in blocks:
        name = re.search(r'name = "(\w+)"', blk).group(1)
        blk = re.sub(r'kind = "\w+"\n', f'kind = "mesh"\nfile = "{files[name]}"\n', blk,
                     count=1)  # fmt: skip
        for key in ("axis", "length", "center", "radius", "mesh_size"):
            blk = re.sub(rf"\n{key} = [^\n]*", "", blk, count=1)
        out.append(blk)
    return "[[bag]]".join(out)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    quick = "--quick" in argv
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        par, t_par = timed(lambda: load_problem(BUNDLED))
        for b in par.bags:
            m = bag_mesh(b)
            trimesh.Trimesh(m.vertices, m.faces, process=False).export(tmp / f"{b.name}.stl")
        text = mesh_file_text(BUNDLED.read_text(), {b.name: f"{b.name}.stl" for b in par.bags})
        (tmp / "mesh.toml").write_text(text)
        mesh, t_mesh = timed(lambda: load_problem(tmp / "mesh.toml"))
        _, t_mesh_again = timed(lambda: load_problem(tmp / "mesh.toml"))
        load = {"parametric_s": t_par, "mesh_first_s": t_mesh, "mesh_cached_s": t_mesh_again,
                "triangles_per_bag": [len(bag_mesh(b).faces) for b in mesh.bags]}
        print(f"load + check: parametric {t_par:.2f} s, mesh {t_mesh:.2f} s (again "
              f"{t_mesh_again:.2f} s)")
        cases = [("drainage", "0:10:90"), ("nlp", "0:30:60" if quick else "0:10:60")]
        for method, heels in cases:
            a, wa = timed(lambda: api.solve(par, heels, method))
            b, wb = timed(lambda: api.solve(mesh, heels, method))
            ma = np.array([s["righting_moment_Nm"] for s in a.states])
            mb = np.array([s["righting_moment_Nm"] for s in b.states])
            row = {"method": method, "heels": heels,
                   "converged": all(s["converged"] for s in a.states + b.states),
                   "max_abs_M_Nm": float(np.abs(ma).max()),
                   "max_abs_dM_Nm": float(np.abs(ma - mb).max()),
                   "ratio": float(np.abs(ma - mb).max() / np.abs(ma).max()),
                   "parametric_wall_s": wa, "mesh_wall_s": wb,
                   "M_parametric_Nm": ma.tolist(), "M_mesh_Nm": mb.tolist()}  # fmt: skip
            print(f"{method:8s} {heels:8s} converged {row['converged']}  max|M| "
                  f"{row['max_abs_M_Nm']:.4g} N m  max|dM| {row['max_abs_dM_Nm']:.2e} N m "
                  f"(ratio {row['ratio']:.1e})  wall {wa:.1f} s / {wb:.1f} s")
            rows.append(row)
    out = {"load": load, "curves": rows}
    (ROOT / "benchmarks" / "mesh_bags.json").write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
