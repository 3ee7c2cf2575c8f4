"""Write the worked example problems/examples/cad_aircraft/: the bundled model as a CAD
system would hand it over, files only.

* fuselage.stl: the bundled fuselage meshed at 0.025 m (45,210 triangles), a closed
  binary STL in metres, body axes (x aft, y starboard, z up);
* one STL per bag: each bag's design surface (the cylinder eqsolve generates for the
  bundled file, its own triangles);
* aircraft.toml: a `mesh` hull, `mesh` bags, the bundled straps and openings by
  coordinates, and a weight list of five items that sums to the bundled model's mass,
  CG and inertia (the parallel-axis theorem gives the structure item's own inertia).

Because every file is a copy of the bundled model, the example's curve can be checked
against it (tests/test_model_cad_example.py); a user's CAD system writes the same kinds of
file for a real aircraft (docs/own-aircraft.md).

    PYTHONPATH=src python scripts/cad_example.py           # (re)writes the folder
    PYTHONPATH=src python scripts/cad_example.py --check   # exit 1 if a file differs
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np
import trimesh

from eqsolve.geometry import bag_mesh, hull_mesh
from eqsolve.model.loader import load_problem

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"
OUT = ROOT / "problems" / "examples" / "cad_aircraft"
HULL_MESH_SIZE = 0.025

# The weight list (kg, body frame m): a tank model's ballast and fittings; the
# structure item takes the rest of the bundled mass, CG and inertia.
ITEMS = [
    ("ballast_forward", 8.0, (0.45, 0.0, 0.05)),
    ("ballast_aft", 6.0, (2.60, 0.0, 0.10)),
    ("instrumentation", 3.5, (1.20, 0.06, 0.30)),
    ("tow_fitting", 1.2, (1.32, 0.0, 0.42)),
]


def parallel_axis(m, r):
    r = np.asarray(r, float)
    return m * (r @ r * np.eye(3) - np.outer(r, r))


def structure_item(problem):
    """(mass, CG, inertia about its CG) of the structure: the bundled body less ITEMS."""
    M = problem.body.mass
    G = np.asarray(problem.body.center_of_gravity, float)
    I_G = np.asarray(problem.body.inertia, float)
    m_s = M - sum(m for _, m, _ in ITEMS)
    c_s = (M * G - sum(m * np.asarray(c) for _, m, c in ITEMS)) / m_s
    I_s = I_G - sum(parallel_axis(m, np.asarray(c) - G) for _, m, c in ITEMS) \
        - parallel_axis(m_s, c_s - G)
    assert np.all(np.linalg.eigvalsh(I_s) > 0), "the structure's inertia must be positive"
    return m_s, c_s, I_s


def vec(v) -> str:
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def toml_text(problem, bag_files) -> str:
    src = BUNDLED.read_text()
    m_s, c_s, I_s = structure_item(problem)
    lines = [
        "# Worked example: the bundled AC313 1:5 model as CAD files only (a fuselage STL,",
        "# one STL per bag, straps by coordinates, a weight list). Written by",
        "# scripts/cad_example.py; see docs/own-aircraft.md.",
        'name = "AC313 1:5 tank model from CAD files"',
        'description = "the bundled model handed over as STL files and a weight list"',
        "",
        "[environment]",
        "water_density = 1000.0",
        "gravity = 9.80665",
        "atmospheric_pressure = 101325.0",
        "",
        "[[body.item]]",
        'name = "structure"',
        f"mass = {m_s!r}",
        f"center_of_gravity = {vec(c_s)}",
        f"inertia = [{vec(I_s[0])}, {vec(I_s[1])}, {vec(I_s[2])}]",
    ]
    for name, m, c in ITEMS:
        lines += ["", "[[body.item]]", f'name = "{name}"', f"mass = {m!r}",
                  f"center_of_gravity = {vec(c)}"]
    lines += ["", "[body.hull]", 'kind = "mesh"', 'file = "fuselage.stl"', "scale = 1.0"]
    for bag in problem.bags:
        lines += ["", "[[bag]]", f'name = "{bag.name}"', 'kind = "mesh"',
                  f'file = "{bag_files[bag.name]}"', "scale = 1.0",
                  f"pressure = {bag.pressure!r}", f"mass = {bag.mass!r}",
                  f"rigid = {'true' if bag.rigid else 'false'}",
                  f"youngs_modulus = {bag.youngs_modulus!r}",
                  f"poisson_ratio = {bag.poisson_ratio!r}", f"thickness = {bag.thickness!r}"]
    for st in problem.straps:
        lines += ["", "[[strap]]", f'bag = "{st.bag}"', f"anchor = {vec(st.anchor)}", f"attach = {vec(st.attach)}",
                  f"youngs_modulus = {st.youngs_modulus!r}", f"width = {st.width!r}",
                  f"thickness = {st.thickness!r}", f"length = {st.length!r}",
                  f"mass = {st.mass!r}"]
    # the openings (door sills) as the bundled file gives them, comments and all
    opening = src[src.index("[[opening]]"):] if "[[opening]]" in src else ""
    return "\n".join(lines) + "\n" + ("\n" + opening if opening else "")


def write(folder: Path) -> None:
    problem = load_problem(BUNDLED)
    folder.mkdir(parents=True, exist_ok=True)
    hull = dataclasses.replace(problem.body.hull, mesh_size=HULL_MESH_SIZE)
    hm = hull_mesh(hull)
    trimesh.Trimesh(hm.vertices, hm.faces, process=False).export(folder / "fuselage.stl")
    files = {}
    for bag in problem.bags:
        bm = bag_mesh(bag)
        files[bag.name] = f"bag_{bag.name}.stl"
        trimesh.Trimesh(bm.vertices, bm.faces, process=False).export(folder / files[bag.name])
    (folder / "aircraft.toml").write_text(toml_text(problem, files))


def main(argv) -> int:
    if "--check" in argv:
        with tempfile.TemporaryDirectory() as tmp:
            write(Path(tmp))
            bad = [p.name for p in Path(tmp).iterdir()
                   if not (OUT / p.name).exists() or (OUT / p.name).read_bytes() != p.read_bytes()]
        if bad:
            print("differs: " + ", ".join(sorted(bad)))
            return 1
        return 0
    write(OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
