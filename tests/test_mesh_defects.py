"""The defects of a user's surface mesh, found with where they are and how to repair
them (geometry/mesh_defects.py), and `eqsolve check` on a mesh hull that has them.

Each defect is made on a sound closed mesh (an icosphere) by hand, so the count and
the place the finder must report are known: two removed triangles are two holes of
three edges each at those triangles; two triangles with reversed vertex order are
flipped against their six neighbouring edges; a reversed mesh encloses minus its
volume; two overlapping spheres in one file enclose their common lens twice.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import trimesh

from eqsolve.geometry import mesh_defects as D


@pytest.fixture()
def ball():
    return trimesh.creation.icosphere(subdivisions=3)


def test_a_sound_mesh_has_none(ball):
    assert D.defects(ball) == []


def test_holes_are_counted_and_located(ball):
    keep = np.ones(len(ball.faces), bool)
    keep[[5, 100]] = False
    holed = trimesh.Trimesh(ball.vertices, ball.faces[keep], process=False)
    (msg,) = D.defects(holed)
    assert msg.startswith("is not closed: 2 holes (6 edges")
    assert "fill_holes" in msg
    c = ball.triangles_center[5]
    assert f"{c[0]:.4g}" in msg or f"{ball.triangles_center[100][0]:.4g}" in msg


def test_flipped_faces(ball):
    F = ball.faces.copy()
    F[[3, 40]] = F[[3, 40]][:, ::-1]
    (msg,) = D.defects(trimesh.Trimesh(ball.vertices, F, process=False))
    assert "6 edges join triangles whose normals disagree" in msg and "fix_winding" in msg


def test_inverted_normals(ball):
    inv = ball.copy()
    inv.invert()
    (msg,) = D.defects(inv)
    assert msg.startswith("has inward normals") and "invert()" in msg


def test_overlapping_shells_intersect_themselves(ball):
    other = ball.copy()
    other.apply_translation([0.8, 0, 0])
    (msg,) = D.defects(trimesh.util.concatenate([ball, other]))
    assert msg.startswith("intersects itself") and "boolean union" in msg


def test_worst_triangle_aspect_ratio():
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0], [0.5, 0.01, 0]], float)
    m = trimesh.Trimesh(V, [[0, 1, 2], [0, 1, 3]], process=False)
    ratio, where = D.worst_triangle(m)
    # base 1, height 0.01: longest edge^2 / (2 area) = 1 / 0.01
    assert ratio == pytest.approx(100.0)
    assert np.allclose(where, V[[0, 1, 3]].mean(axis=0))


def test_check_command_names_the_hole(tmp_path, ball):
    keep = np.ones(len(ball.faces), bool)
    keep[7] = False
    trimesh.Trimesh(ball.vertices * 2.0, ball.faces[keep], process=False).export(
        tmp_path / "hull.stl")
    (tmp_path / "p.toml").write_text(
        'name = "holed"\n[body]\nmass = 100.0\ncenter_of_gravity = [0.0, 0.0, 0.0]\n'
        '[body.hull]\nkind = "mesh"\nfile = "hull.stl"\n')
    r = subprocess.run([sys.executable, "-m", "eqsolve", "check", str(tmp_path / "p.toml")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("eqsolve: error:")
    assert "body.hull.file" in lines[0] and "1 hole (3 edges" in lines[0]
    assert "Traceback" not in r.stderr
