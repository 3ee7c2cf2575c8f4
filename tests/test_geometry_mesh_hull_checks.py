"""A mesh hull's file checked for what the shared surface checks cannot see, and
`eqsolve check` on a mesh hull with a hole.

Two overlapping spheres in one file are each closed, consistently wound and outward,
so the surface checks pass them; but the lens they share is enclosed twice, which the
winding number beside the faces inside it shows (2 instead of 1 just inside a face,
1 instead of 0 just outside): geometry.surface_checks.self_intersection.
(The holes, flipped faces and inward normals of a mesh hull are in
tests/test_geometry_mesh_bags.py, which shares the checks.)
"""

from __future__ import annotations


import numpy as np
import trimesh

from eqsolve.geometry.surface_checks import self_intersection, surface_problem
from generic import run_eqsolve


def test_overlapping_shells_pass_through_each_other():
    a = trimesh.creation.icosphere(subdivisions=3)
    b = a.copy()
    b.apply_translation([0.8, 0, 0])
    both = trimesh.util.concatenate([a, b])
    assert self_intersection(a.vertices, a.faces) is None
    msg = self_intersection(both.vertices, both.faces)
    assert msg.startswith("passes through itself") and "boolean union" in msg
    # the faces flagged are the ones inside the other sphere (but for a few that the
    # intersection line crosses, whose centres sit within the offset of the other skin)
    inside = 2 * (np.linalg.norm(a.triangles_center - [0.8, 0, 0], axis=1) < 1).sum()
    flagged = int(msg.split("beside ")[1].split()[0])
    assert abs(flagged - inside) <= 0.02 * inside


def test_check_command_names_the_hole(tmp_path):
    ball = trimesh.creation.icosphere(subdivisions=3)
    keep = np.ones(len(ball.faces), bool)
    keep[7] = False
    trimesh.Trimesh(ball.vertices * 2.0, ball.faces[keep], process=False).export(
        tmp_path / "hull.stl")
    assert surface_problem(ball.vertices, ball.faces[keep], elements=False) is not None
    (tmp_path / "p.toml").write_text(
        'name = "holed"\n[body]\nmass = 100.0\ncenter_of_gravity = [0.0, 0.0, 0.0]\n'
        '[body.hull]\nkind = "mesh"\nfile = "hull.stl"\n')
    r = run_eqsolve("check", tmp_path / "p.toml")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("eqsolve: error:")
    assert "body.hull.file" in lines[0] and "hole" in lines[0]
    assert "Traceback" not in r.stderr
