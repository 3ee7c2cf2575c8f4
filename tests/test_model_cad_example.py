"""The worked example problems/examples/cad_aircraft/: the bundled model handed over as
CAD files (a fuselage STL, one STL per bag, straps by coordinates, a weight list).

A case against its equivalent: every file is a copy of the bundled model
(scripts/cad_example.py), so
- the weight list sums (parallel-axis theorem) to the bundled body's mass, CG and
  inertia, to round-off;
- the rigid-bag curve is the bundled model's at hull mesh_size 0.025 m, the STL's
  triangles being that mesh's in float32 (1e-7 relative);
- the flexible curve (slow) is within 2 % of max |M| of the parametric one: the mesh
  hull's contact goes through the sampled implicit instead of the closed form
  (benchmarks/mesh_hull_contact.py).
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

import eqsolve
from eqsolve.model.loader import load_problem
from generic import BUNDLED, REPO

EXAMPLE = REPO / "problems" / "examples" / "cad_aircraft" / "aircraft.toml"


@pytest.fixture(scope="module")
def pair():
    base = load_problem(BUNDLED)
    base = dataclasses.replace(base, body=dataclasses.replace(
        base.body, hull=dataclasses.replace(base.body.hull, mesh_size=0.025)))
    return base, load_problem(EXAMPLE)


def test_the_files_are_what_the_script_writes():
    r = subprocess.run([sys.executable, str(REPO / "scripts" / "cad_example.py"), "--check"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_weight_list_is_the_bundled_body(pair):
    base, cad = pair
    assert len(cad.body.items) == 5
    assert cad.body.mass == pytest.approx(base.body.mass, rel=1e-14)
    assert np.allclose(cad.body.center_of_gravity, base.body.center_of_gravity,
                       rtol=0, atol=1e-14)
    assert np.allclose(cad.body.inertia, base.body.inertia, rtol=0, atol=1e-12)
    assert cad.total_mass == pytest.approx(base.total_mass, rel=1e-14)


def test_rigid_curve_is_the_bundled_one(pair):
    base, cad = pair
    a = eqsolve.solve(base, heels="10,40", method="drainage", criteria=None).states
    b = eqsolve.solve(cad, heels="10,40", method="drainage", criteria=None).states
    Ma = np.array([s["righting_moment_Nm"] for s in a])
    Mb = np.array([s["righting_moment_Nm"] for s in b])
    assert all(s["converged"] for s in a + b)
    assert np.abs(Mb - Ma).max() < 1e-6 * np.abs(Ma).max()


def test_command_line_with_a_loading_condition(tmp_path, capsys):
    """No forward ballast: --item takes 8 kg off the bow, the CG moves aft, and the
    summary lists the items as run."""
    from eqsolve.cli import main

    # in this process: the console entry itself is run as a process in test_cli_subcommands
    rc = main([str(EXAMPLE), "--heel", "20", "--method", "drainage", "--item",
               "ballast_forward=0", "--json"])  # fmt: skip
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    doc = json.loads(captured.out)
    items = {it["name"]: it["mass_kg"] for it in doc["items"]}
    assert items["ballast_forward"] == 0.0 and items["structure"] > 80
    assert doc["total_mass_kg"] == pytest.approx(106.618 - 8.0, abs=1e-3)


@pytest.mark.slow
def test_flexible_curve_from_the_cad_files(pair):
    base, cad = pair
    a = eqsolve.solve(base, heels="0:10:60", criteria=None).states
    b = eqsolve.solve(cad, heels="0:10:60", criteria=None).states
    assert all(s["converged"] for s in a + b)
    Ma = np.array([s["righting_moment_Nm"] for s in a])
    Mb = np.array([s["righting_moment_Nm"] for s in b])
    assert np.abs(Mb - Ma).max() < 0.02 * np.abs(Ma).max()
