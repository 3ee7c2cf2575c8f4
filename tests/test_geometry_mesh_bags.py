"""Mesh bags (bag kind "mesh", docs/file-format.md): a bag's design shape from a file.

The round trip: the two-sphere barge of tests/data with cylinder bags instead, each bag's
own generated triangles written out as an STL and read back as a mesh bag, gives the
same curve within 1e-3 of max |M| (drainage and nlp): the triangles are the membrane's
elements as given. The volume and centre come from the mesh. Each bad surface (holes,
non-manifold edges, separate pieces, flipped faces, inward normals, degenerate and
needle triangles, too many triangles, a bag crossing the hull) is one `eqsolve: error:`
line naming bag[i].file, with where and the fix.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import trimesh

from eqsolve import api
from eqsolve.cli import main as eqsolve_main
from eqsolve.errors import InputError
from eqsolve.geometry import bag_mesh, bag_signed_distance
from eqsolve.geometry.bags.mesh_file import unsigned_distance
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.primitives import sphere_mesh
from eqsolve.geometry.surface_checks import MAX_ASPECT_RATIO, surface_problem
from eqsolve.model.loader import load_problem
from eqsolve.studies.study_file import load_base_problem
from generic import BARGE


def cylinder_text() -> str:
    """The barge with cylinder bags (r 0.2 m, 0.6 m along x) where the spheres were:
    the straps' attach points stay within 2 mm of the barrel."""
    text = BARGE.read_text()
    return text.replace('kind = "sphere"', 'kind = "cylinder"\naxis = [1.0, 0.0, 0.0]\n'
                        "length = 0.6")  # fmt: skip


def mesh_text(parametric: str, files: dict) -> str:
    """`parametric` with each [[bag]]'s shape keys replaced by `file = files[name]`."""
    head, *blocks = parametric.split("[[bag]]")
    out = [head]
    for blk in blocks:
        name = re.search(r'name = "(\w+)"', blk).group(1)
        blk = re.sub(r'kind = "\w+"\n', f'kind = "mesh"\nfile = "{files[name]}"\n', blk,
                     count=1)  # fmt: skip
        for key in ("axis", "length", "center", "radius", "mesh_size"):
            blk = re.sub(rf"\n{key} = [^\n]*", "", blk, count=1)
        out.append(blk)
    return "[[bag]]".join(out)


def export(mesh: TriMesh, path: Path, scale=1.0) -> Path:
    trimesh.Trimesh(np.asarray(mesh.vertices) * scale, mesh.faces, process=False).export(path)
    return path


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """(the cylinder-bag problem, the same bags read back from STL files of their meshes)."""
    d = tmp_path_factory.mktemp("mesh_bags")
    (d / "cylinder.toml").write_text(cylinder_text())
    cyl = load_problem(d / "cylinder.toml")
    for b in cyl.bags:
        export(bag_mesh(b), d / f"{b.name}.stl")
    (d / "mesh.toml").write_text(mesh_text(cylinder_text(), {b.name: f"{b.name}.stl"
                                                               for b in cyl.bags}))
    return cyl, load_problem(d / "mesh.toml"), d


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("eqsolve: error: "), err
    assert "Traceback" not in err
    return lines[0]


# --------------------------------------------------------------------------- the design


def test_mesh_bag_is_the_generated_mesh(pair):
    cyl, mesh, _ = pair
    for a, b in zip(cyl.bags, mesh.bags):
        assert b.kind == "mesh" and a.kind == "cylinder"
        ma, mb = bag_mesh(a), bag_mesh(b)
        assert len(ma.vertices) == len(mb.vertices) and len(ma.faces) == len(mb.faces)
        # the same triangles (STL keeps float32 coordinates): every vertex has its twin
        gap = np.min(np.linalg.norm(ma.vertices[:, None] - mb.vertices[None], axis=2), axis=1)
        assert gap.max() < 1e-7
        assert mb.enclosed_volume == pytest.approx(ma.enclosed_volume, rel=1e-6)
        # centre: the volume centroid (the cylinder's centre); radius 2 V / A
        assert np.allclose(b.center, a.center, rtol=0, atol=1e-7)
        area = trimesh.Trimesh(ma.vertices, ma.faces).area
        assert b.radius == pytest.approx(2 * ma.enclosed_volume / area, rel=1e-6)
        assert b.file.name == f"{a.name}.stl" and b.scale == 1.0


def test_volume_and_centroid_of_an_offset_sphere(tmp_path):
    """A sphere mesh 0.3 m in radius about (1, -2, 0.5): V and centroid from the mesh
    equal trimesh's mass properties of the same polyhedron."""
    from eqsolve.geometry.bags.mesh_file import shape_of

    m = sphere_mesh((1.0, -2.0, 0.5), 0.3, 0.05)
    shape = shape_of(m)
    ref = trimesh.Trimesh(m.vertices, m.faces, process=False)
    assert np.allclose(shape["center"], ref.center_mass, rtol=0, atol=1e-12)
    assert np.allclose(shape["center"], (1.0, -2.0, 0.5), atol=1e-12)
    assert shape["radius"] == pytest.approx(2 * ref.volume / ref.area, rel=1e-12)
    # 2/3 of the radius for a sphere, within the polyhedron's shortfall
    assert shape["radius"] == pytest.approx(0.2, rel=0.01)


def test_scale_reads_millimetres(pair, tmp_path):
    cyl, mesh, d = pair
    export(bag_mesh(cyl.bags[0]), tmp_path / "port_mm.stl", scale=1000.0)
    export(bag_mesh(cyl.bags[1]), tmp_path / "starboard.stl")
    text = mesh_text(cylinder_text(), {"port": "port_mm.stl", "starboard": "starboard.stl"})
    text = text.replace('file = "port_mm.stl"', 'file = "port_mm.stl"\nscale = 0.001', 1)
    (tmp_path / "mm.toml").write_text(text)
    mm = load_problem(tmp_path / "mm.toml")
    assert mm.bags[0].scale == 0.001
    v_mm, v_m = bag_mesh(mm.bags[0]).vertices, bag_mesh(mesh.bags[0]).vertices
    assert np.abs(v_mm - v_m).max() < 1e-6  # float32 of mm values, then scaled


def test_signed_distance_is_exact_and_signed(pair):
    _, mesh, _ = pair
    bag = mesh.bags[0]
    m = bag_mesh(bag)
    rng = np.random.default_rng(3)
    points = np.array(bag.center) + rng.uniform(-0.4, 0.4, (400, 3))
    tri = m.triangles
    brute = np.array([np.linalg.norm(trimesh.triangles.closest_point(
        tri, np.broadcast_to(p, (len(tri), 3))) - p, axis=1).min() for p in points])
    assert np.allclose(unsigned_distance(m, points), brute, rtol=0, atol=1e-12)
    sd = bag_signed_distance(bag, points)
    assert np.allclose(np.abs(sd), brute, atol=1e-12)
    # the sign against the exact cylinder (r 0.2, 0.6 long along x), away from the
    # facets' sagitta (0.2 (1 - cos(pi / 16)) < 4 mm)
    q = points - np.array(bag.center)
    exact_inside = (np.hypot(q[:, 1], q[:, 2]) < 0.2) & (np.abs(q[:, 0]) < 0.3)
    clear = brute > 0.01
    assert clear.sum() > 300 and (exact_inside & clear).sum() > 30
    assert np.array_equal((sd < 0)[clear], exact_inside[clear])


def test_api_round_trip_keeps_the_mesh_bags(pair):
    _, mesh, _ = pair
    back = api.validate_problem(mesh)
    assert back.bags == mesh.bags


def test_study_ships_the_bag_files(pair):
    _, _, d = pair
    _, _, extra = load_base_problem(d / "mesh.toml", "study")
    assert sorted(extra) == ["port.stl", "starboard.stl"]
    assert extra["port.stl"] == (d / "port.stl").read_bytes()


def test_a_worker_rebuilds_the_mesh_bags_from_the_task(pair, tmp_path):
    """The bag files travel as bytes with the problem file: the case solves on a worker
    that has neither (drainage, two heels)."""
    import shutil

    from eqsolve.studies import grid
    from eqsolve.studies.study_file import load_study

    _, _, d = pair
    home = tmp_path / "copy"
    home.mkdir()
    for name in ("mesh.toml", "port.stl", "starboard.stl"):
        shutil.copy(d / name, home / name)
    (home / "study.toml").write_text('problem = "mesh.toml"\nmethod = "drainage"\n'
                                     'heel = "0,20"\n[axes]\npressure = [15000.0]\n')
    study = load_study(home / "study.toml")
    task = grid._task(study, study.cases[0])
    (home / "port.stl").unlink()
    (home / "starboard.stl").unlink()
    res = grid.solve_case(task)
    assert res["ok"], res
    doc = json.loads(res["files"]["curve.json"])
    assert all(s["converged"] for s in doc["states"])
    assert doc["settings"]["pressure_override_Pa"] == 15000.0


# --------------------------------------------------------------------------- same curve


def _same_curve(a, b, tol=1e-3):
    assert all(s["converged"] for s in a.states + b.states)
    ma = np.array([s["righting_moment_Nm"] for s in a.states])
    mb = np.array([s["righting_moment_Nm"] for s in b.states])
    scale = np.abs(ma).max()
    assert scale > 100.0
    assert np.abs(ma - mb).max() <= tol * scale, (ma, mb)
    va = [bb["design_volume_m3"] for bb in a.states[0]["bags"]]
    vb = [bb["design_volume_m3"] for bb in b.states[0]["bags"]]
    assert np.allclose(va, vb, rtol=1e-6)


def test_same_curve_drainage(pair):
    cyl, mesh, _ = pair
    _same_curve(api.solve(cyl, "0:10:60", "drainage"), api.solve(mesh, "0:10:60", "drainage"))


def test_same_curve_nlp(pair):
    cyl, mesh, _ = pair
    a = api.solve(cyl, [20.0], "nlp")
    b = api.solve(mesh, [20.0], "nlp")
    assert b.document["settings"]["bag_model"] == "flexible"
    _same_curve(a, b)
    # the membranes did work: the gas was compressed from its design volume
    for s in b.states:
        for bag in s["bags"]:
            assert bag["volume_m3"] != pytest.approx(bag["design_volume_m3"], rel=1e-9)


# --------------------------------------------------------------------------- bad surfaces


def _bad(pair, tmp_path, vertices, faces):
    """`eqsolve check` of the mesh problem with bag 'port' replaced by this surface:
    (exit code, the error line)."""
    _, _, d = pair
    trimesh.Trimesh(vertices, faces, process=False).export(tmp_path / "port.stl")
    (tmp_path / "starboard.stl").write_bytes((d / "starboard.stl").read_bytes())
    (tmp_path / "bad.toml").write_text((d / "mesh.toml").read_text())
    return tmp_path / "bad.toml"


def _check_error(capsys, path, field="bag[0].file"):
    rc = eqsolve_main(["check", str(path)])
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    line = one_error_line(err)
    assert line.startswith(f"eqsolve: error: {path}: {field}: "), line
    return line


@pytest.fixture(scope="module")
def port(pair):
    m = bag_mesh(pair[0].bags[0])
    return np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)


def test_good_surface_passes_the_check(pair, capsys):
    _, _, d = pair
    assert eqsolve_main(["check", str(d / "mesh.toml")]) == 0
    assert "valid" in capsys.readouterr().out


def test_holes_count_and_where(pair, port, tmp_path, capsys):
    v, f = port
    c = v[f].mean(axis=1)
    ends = [int(np.argmin(c[:, 0])), int(np.argmax(c[:, 0]))]
    line = _check_error(capsys, _bad(pair, tmp_path, v, np.delete(f, ends, axis=0)))
    assert "is not closed: 2 holes (6 edges that belong to one triangle only" in line
    for k in ends:  # each hole's place is the centre of its three edges' vertices
        where = "(" + ", ".join(f"{x:.4g}" for x in v[f[k]].mean(axis=0)) + ")"
        assert where in line, (where, line)
    assert "fill_holes" in line


def test_non_manifold_edges(pair, port, tmp_path, capsys):
    v, f = port
    line = _check_error(capsys, _bad(pair, tmp_path, v, np.vstack([f, f[:1]])))
    assert "not a manifold surface: 3 edges belong to three or more triangles" in line


def test_flipped_faces_counted(pair, port, tmp_path, capsys):
    v, f = port
    c = v[f].mean(axis=1)
    near = np.argsort(np.linalg.norm(c - c[50], axis=1))[:6]
    g = f.copy()
    g[near] = g[near][:, ::-1]
    line = _check_error(capsys, _bad(pair, tmp_path, v, g))
    assert f"not consistently oriented: 6 of its {len(f)} triangles are wound against" in line
    assert "fix_normals" in line


def test_inverted_normals(pair, port, tmp_path, capsys):
    v, f = port
    line = _check_error(capsys, _bad(pair, tmp_path, v, f[:, ::-1]))
    assert "has inward normals" in line and "mesh.invert()" in line


def test_degenerate_triangles(pair, port, tmp_path, capsys):
    v, f = port
    w = v.copy()
    w[f[10, 1]] = w[f[10, 0]]  # two vertices of one triangle at one point
    line = _check_error(capsys, _bad(pair, tmp_path, w, f))
    assert "has degenerate triangles" in line


def test_needle_triangles_worst_ratio_and_where(pair, port, tmp_path, capsys):
    v, f = port
    w = v.copy()
    w[:, 0] = 2.0 + 30.0 * (w[:, 0] - 2.0)  # stretched 30 times along the axis
    line = _check_error(capsys, _bad(pair, tmp_path, w, f))
    aspect = np.sqrt(3) / 4 * np.max([np.sum((w[f[:, i]] - w[f[:, j]]) ** 2, axis=1)
                                      for i, j in ((0, 1), (1, 2), (2, 0))], axis=0)
    aspect /= 0.5 * np.linalg.norm(np.cross(w[f[:, 1]] - w[f[:, 0]], w[f[:, 2]] - w[f[:, 0]]),
                                   axis=1)  # fmt: skip
    k = int(np.argmax(aspect))
    assert f"above {MAX_ASPECT_RATIO:g}, the worst {aspect[k]:.3g} at" in line, line
    # where: the centroid of a worst triangle (symmetry makes several tie)
    where = re.search(r"the worst [0-9.]+ at \(([^)]*)\)", line).group(1)
    at = np.array([float(x) for x in where.split(",")])
    ties = np.flatnonzero(aspect > aspect[k] * (1 - 1e-5))
    assert np.min(np.linalg.norm(w[f[ties]].mean(axis=1) - at, axis=1)) < 1e-3 * 10
    assert f"{np.count_nonzero(aspect > MAX_ASPECT_RATIO)} of its {len(f)} triangles" in line


def test_two_pieces(pair, port, tmp_path, capsys):
    v, f = port
    line = _check_error(capsys, _bad(pair, tmp_path, np.vstack([v, v - [0, 0, 1.0]]),
                                     np.vstack([f, f + len(v)])))  # fmt: skip
    assert "holds 2 separate closed surfaces" in line and "one bag per file" in line


def test_bag_crossing_the_hull(pair, port, tmp_path, capsys):
    v, f = port
    line = _check_error(capsys, _bad(pair, tmp_path, v + [0, 0.1, 0], f))
    assert "intersects the hull" in line and "'port'" in line


@pytest.fixture(scope="module")
def coarse_hull(pair):
    """The mesh-bag problem on a box hull of 144 triangles: each bag (388) is the part
    over a cap of 300."""
    _, _, d = pair
    text = (d / "mesh.toml").read_text()
    assert "mesh_size = 0.25\n" in text
    (d / "coarse.toml").write_text(text.replace("mesh_size = 0.25\n", "mesh_size = 0.5\n"))
    return d / "coarse.toml"


def test_too_many_triangles(coarse_hull):
    with pytest.raises(InputError) as e:
        load_problem(coarse_hull, max_elements=300)
    assert e.value.field == "bag[0].file"
    assert "bag 'port': its file has 388 triangles, more than the limit of 300" \
        in e.value.message
    # within the cap for each part, over it together: the largest part is named
    with pytest.raises(InputError) as e:
        load_problem(coarse_hull, max_elements=800)
    assert e.value.field == "bag[0].file" and "together give about 920" in e.value.message
    load_problem(coarse_hull, max_elements=920)


def test_too_many_triangles_command_line(coarse_hull, capsys):
    rc = eqsolve_main([str(coarse_hull), "--heel", "0", "--max-elements", "300"])
    line = one_error_line(capsys.readouterr().err)
    assert rc == 2 and ": bag[0].file: bag 'port': its file has 388 triangles" in line


@pytest.mark.parametrize("key, value", [("center", "[2.0, -0.725, 0.0]"), ("radius", "0.2"),
                                        ("mesh_size", "0.08"), ("axis", "[1, 0, 0]")])
def test_shape_keys_are_not_keys_of_a_mesh_bag(pair, tmp_path, key, value):
    _, _, d = pair
    text = (d / "mesh.toml").read_text().replace('file = "port.stl"',
                                                 f'file = "{d}/port.stl"\n{key} = {value}')
    (tmp_path / "keys.toml").write_text(text)
    with pytest.raises(InputError) as e:
        load_problem(tmp_path / "keys.toml")
    assert e.value.field == f"bag[0].{key}"
    assert "not a key of a mesh bag" in e.value.message


def test_missing_file(pair, tmp_path):
    _, _, d = pair
    text = (d / "mesh.toml").read_text().replace('file = "port.stl"', 'file = "absent.stl"')
    (tmp_path / "absent.toml").write_text(text)
    with pytest.raises(InputError) as e:
        load_problem(tmp_path / "absent.toml")
    assert e.value.field == "bag[0].file" and "not found" in e.value.message


def test_surface_checks_pass_the_generated_meshes():
    """eqsolve's own bag meshes are good membranes by these rules, with room: their
    worst aspect ratio is at most 3 (the limit is 20)."""
    from eqsolve.geometry.primitives import cylinder_mesh
    from eqsolve.geometry.surface_checks import triangle_quality

    meshes = [sphere_mesh((0, 0, 0), 0.2, 0.03), sphere_mesh((1, 2, 3), 1.0, 0.3)]
    meshes += [cylinder_mesh((0, 0, 0), (1, 0, 0), 0.125, 0.494, h) for h in (0.01, 0.04, 0.12)]
    for m in meshes:
        assert surface_problem(m.vertices, m.faces) is None
        assert triangle_quality(m.vertices, m.faces)[0].max() <= 3.0 + 1e-9


@pytest.mark.parametrize("edit, words", [
    ("hole", "is not closed: 1 hole (3 edges that belong to one triangle only"),
    ("flip", "is not consistently oriented: 1 of its"),
    ("invert", "has inward normals"),
])  # fmt: skip
def test_mesh_hull_file_problems_say_where(tmp_path, edit, words):
    """A mesh hull's file gets the same diagnosis (not the element checks: a hull's
    triangles are a boundary, not elements)."""
    box = trimesh.creation.box(extents=(4.0, 1.0, 0.6))
    box.apply_translation((2.0, 0.0, 0.0))
    v, f = np.asarray(box.vertices), np.asarray(box.faces)
    if edit == "hole":
        f = f[1:]
    elif edit == "flip":
        f = f.copy()
        f[0] = f[0][::-1]
    else:
        f = f[:, ::-1]
    trimesh.Trimesh(v, f, process=False).export(tmp_path / "box.stl")
    text = BARGE.read_text().replace(
        'kind = "box"\ncenter = [2.0, 0.0, 0.0]\nsize = [4.0, 1.0, 0.6]\nmesh_size = 0.25',
        'kind = "mesh"\nfile = "box.stl"')  # fmt: skip
    (tmp_path / "hull.toml").write_text(text)
    with pytest.raises(InputError) as e:
        load_problem(tmp_path / "hull.toml")
    assert e.value.field == "body.hull.file"
    assert words in e.value.message, e.value.message
    if edit != "invert":
        where = "(" + ", ".join(f"{x:.4g}" for x in v[box.faces[0]].mean(axis=0)) + ")"
        assert where in e.value.message, (where, e.value.message)


@pytest.mark.slow
def test_bundled_model_with_its_bags_as_stl_gives_its_curve(tmp_path):
    """The bundled model's four cylinder bags written out as STL files of their own
    triangles and read back as mesh bags: the flexible curve 0:10:60 (nlp) within 1e-3
    of max |M| (measured: 9e-8; about two minutes each)."""
    problem = api.bundled_problem()
    for b in problem.bags:
        export(bag_mesh(b), tmp_path / f"{b.name}.stl")
    text = (Path(api.__file__).parent / "problems" / api.BUNDLED_PROBLEM).read_text()
    (tmp_path / "mesh.toml").write_text(mesh_text(text, {b.name: f"{b.name}.stl"
                                                          for b in problem.bags}))
    mesh = load_problem(tmp_path / "mesh.toml")
    assert [b.kind for b in mesh.bags] == ["mesh"] * 4
    _same_curve(api.solve(problem, "0:10:60", "nlp"), api.solve(mesh, "0:10:60", "nlp"))
