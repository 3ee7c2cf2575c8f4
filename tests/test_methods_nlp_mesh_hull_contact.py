"""Flexible bags in contact with a `mesh` hull: the same problem with its generated hull
written out as an STL file and read back gives the same equilibrium.

A case against its equivalent: tests/data/plate_on_cylinder_bag.toml presses a
flexible cylinder bag against the flat bottom of a box (tests/test_methods_nlp_contact_plate.py
derives why the contact force there is the gauge pressure times the footprint). With
the box as a `mesh` hull, the hydrostatics see the STL's triangles and the contact the
sampled implicit (geometry/grid_implicit.py) instead of the rounded closed-form box.
The plate is flat where the bag touches it, so both implicits have the same zero
level and normal there: the contact force, the bag's pressure and the pose agree to
the IPOPT tolerance and the spline's error on a flat face (1e-4 relative here).
The bundled fuselage read back from an STL is benchmarks/mesh_hull_contact.py (slow:
two flexible curves).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import trimesh

from eqsolve.errors import InputError
from eqsolve.geometry import hull_grid_implicit, hull_has_implicit, hull_mesh
from eqsolve.methods import registry
from eqsolve.model.loader import load_problem

from generic import PLATE, bundled_problem, plate_contact, with_bag_mesh


def as_mesh_hull(problem, folder, mesh_size=None, resolution=None):
    hull = problem.body.hull
    if mesh_size is not None:
        hull = dataclasses.replace(hull, mesh_size=mesh_size)
    m = hull_mesh(hull)
    stl = Path(folder) / "hull.stl"
    trimesh.Trimesh(m.vertices, m.faces, process=False).export(stl)
    mesh_hull = dataclasses.replace(hull, kind="mesh", file=stl, scale=1.0, center=None,
                                    size=None, fuselage=None, contact_resolution=resolution,
                                    chordal_tolerance=None)
    return dataclasses.replace(problem, body=dataclasses.replace(problem.body, hull=mesh_hull))


@pytest.fixture(scope="module")
def plate_pair(tmp_path_factory):
    p = with_bag_mesh(load_problem(PLATE), 0.15)
    pm = as_mesh_hull(p, tmp_path_factory.mktemp("plate"), mesh_size=0.1, resolution=0.05)
    return plate_contact(p), plate_contact(pm), pm


def test_mesh_hull_has_a_sampled_implicit(plate_pair):
    _, _, pm = plate_pair
    assert hull_has_implicit(pm.body.hull)
    g = hull_grid_implicit(pm.body.hull)
    assert g is not None and g.h == 0.05
    # the plate (bottom face z = 0.5) is the zero level and -z its normal, to the cubic
    # interpolation of the saturated distance f = D q(d / D) (D = 4 h: grad phi within
    # about (h / D)^3 / 2 = 0.8 % of f's)
    phi, grad = g.evaluate(np.array([[0.0, 0.0, 0.5], [0.3, -0.2, 0.5]]), order=1)
    assert np.abs(phi).max() < 5e-4 * g.h
    assert np.allclose(grad, [0, 0, -1], atol=1e-2)
    assert np.abs(grad[:, :2]).max() < 1e-3


def test_plate_contact_against_the_stl_hull_matches_the_box(plate_pair):
    box, mesh, _ = plate_pair
    assert box["status"] == mesh["status"] == "Solve_Succeeded"
    # the box's weight less the cords' pull: the same load through the same footprint
    assert mesh["F"] == pytest.approx(box["F"], rel=1e-4)
    assert mesh["p"] == pytest.approx(box["p"], rel=3e-3)
    assert mesh["A_node"] == pytest.approx(box["A_node"], rel=1e-3)
    # the heave; the trim is soft and the problem symmetric fore and aft, so each run
    # may settle on either of the two mirrored trims (measured: -1.75 and +1.66 deg)
    assert mesh["pose"][0] == pytest.approx(box["pose"][0], abs=5e-4)
    assert abs(mesh["pose"][1]) == pytest.approx(abs(box["pose"][1]), abs=3e-3)
    # the contact force is on the band's nodes, normal to the plate
    F = mesh["F_world"]
    assert abs(F[2]) > 0.999 * np.linalg.norm(F)


def test_every_method_with_contact_supports_every_hull_kind(plate_pair):
    _, _, pm = plate_pair
    for m in registry.METHODS.values():
        if m.contact_hull_kinds is not None:
            assert "mesh" in m.contact_hull_kinds
        registry.check_supported(pm, m)


def test_an_unsupported_hull_kind_is_refused_not_run_without_contact(plate_pair):
    _, _, pm = plate_pair
    row = dataclasses.replace(registry.METHODS["nlp"], contact_hull_kinds=("box",))
    with pytest.raises(InputError, match="cannot resolve the contact of flexible bags "
                                         "against a mesh hull"):
        registry.check_supported(pm, row)
    rigid = dataclasses.replace(pm, bags=tuple(dataclasses.replace(b, rigid=True)
                                               for b in pm.bags))
    registry.check_supported(rigid, row)  # rigid bags: no contact to resolve


def test_the_implicit_is_cached_on_disk_per_content_and_spacing(tmp_path, monkeypatch):
    from eqsolve.geometry.hulls import mesh_file

    monkeypatch.setenv("EQSOLVE_CACHE", str(tmp_path / "cache"))
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    ball.export(tmp_path / "ball.stl")
    hull = load_problem(PLATE).body.hull
    hull = dataclasses.replace(hull, kind="mesh", file=tmp_path / "ball.stl", scale=1.0,
                               center=None, size=None, contact_resolution=0.05)
    mesh_file._implicit.cache_clear()
    first = hull_grid_implicit(hull)
    files = sorted((tmp_path / "cache").glob("implicit_*.npz"))
    assert len(files) == 1
    mesh_file._implicit.cache_clear()
    again = hull_grid_implicit(hull)  # read back from the file
    assert np.array_equal(again.blocks, first.blocks) and again.h == first.h
    hull2 = dataclasses.replace(hull, contact_resolution=0.04)
    assert hull_grid_implicit(hull2).h == 0.04
    assert len(list((tmp_path / "cache").glob("implicit_*.npz"))) == 2
    # another content (scaled) is another entry
    hull3 = dataclasses.replace(hull, scale=1.1)
    hull_grid_implicit(hull3)
    assert len(list((tmp_path / "cache").glob("implicit_*.npz"))) == 3
    mesh_file._implicit.cache_clear()


def _contact_nodes(curve, problem):
    """Body-frame positions of the bag nodes the hull pushes on, over every state."""
    from eqsolve.physics.pose import world_to_body

    G = np.asarray(problem.body.center_of_gravity, float)
    pts = []
    for st in curve.outcome.states:
        r = st.record
        for name, f in (st.contact_forces or {}).items():
            on = np.linalg.norm(f, axis=1) > 1e-6 * problem.weight
            pts.append(world_to_body(st.meshes[name].vertices[on], np.radians(r["heel_deg"]),
                                     np.radians(r["trim_deg"]), r["cg_height_m"], G))
    return np.vstack(pts)


@pytest.mark.slow
def test_bundled_fuselage_from_its_stl_gives_the_parametric_curve(tmp_path):
    """The bundled model at hull mesh_size 0.025 on its parametric fuselage and on that
    fuselage written out as an STL and read back as a mesh hull, both meshed as a CAD
    export is, to a chord height of 0.15 mm (158,576 triangles: at uniform 25 mm edges
    the facets sag up to 10 mm on the 2-3 cm blends, more than any contact accuracy):
    the flexible curve 0:10:60 within 2 % of max |M|, every state converged, the same
    bags in contact; at every bag node the parametric fuselage pushes on, the STL's
    implicit phi within 0.5 mm of 0 (those nodes lie on the parametric surface to the
    IPOPT tolerance) and |grad phi| within 2 % of 1 (measured 0.21 mm and 1.7 %:
    benchmarks/mesh_hull_contact.py, with the implicit's cost)."""
    import eqsolve

    base = bundled_problem()
    base = dataclasses.replace(base, body=dataclasses.replace(
        base.body, hull=dataclasses.replace(base.body.hull, mesh_size=0.025,
                                            chordal_tolerance=0.15e-3)))
    stl = as_mesh_hull(base, tmp_path, resolution=0.005)
    assert len(trimesh.load(stl.body.hull.file).faces) == 158576
    a = eqsolve.solve(base, heels="0:10:60", criteria=None, max_elements=400_000)
    b = eqsolve.solve(stl, heels="0:10:60", criteria=None, max_elements=400_000)
    assert all(s["converged"] for s in a.states + b.states)
    Ma = np.array([s["righting_moment_Nm"] for s in a.states])
    Mb = np.array([s["righting_moment_Nm"] for s in b.states])
    assert np.abs(Mb - Ma).max() < 0.02 * np.abs(Ma).max()

    def touching(s):
        return sorted(x["name"] for x in s["bags"] if (x.get("contact_force_N") or 0) > 1.0)

    assert [touching(s) for s in a.states] == [touching(s) for s in b.states]

    phi, grad = hull_grid_implicit(stl.body.hull).evaluate(_contact_nodes(a, base), order=1)
    assert np.abs(phi).max() < 5e-4
    assert np.abs(np.linalg.norm(grad, axis=1) - 1.0).max() < 0.02


def test_relax_contact_uses_the_same_sampled_implicit(plate_pair):
    """relax's penalty contact reads phi and grad phi of a mesh hull from the GridImplicit
    the nlp's contact rows use (one description of the hull for both methods)."""
    from eqsolve.methods.relax.kernels import HullImplicit

    _, _, pm = plate_pair
    contact = HullImplicit(pm.body.hull)
    g = hull_grid_implicit(pm.body.hull)
    assert contact.grid is g
    P = np.array([[0.0, 0.0, 0.49], [0.2, 0.1, 0.52], [3.0, 0.0, 0.0]])
    phi, grad = contact(P)
    ref_phi, ref_grad = g.evaluate(P, order=1)
    assert np.array_equal(phi, ref_phi) and np.array_equal(grad, ref_grad)
    assert phi[0] > 0 > phi[1]  # below the plate (outside), inside the box


@pytest.mark.slow
def test_relax_on_the_stl_hull_matches_the_box(plate_pair):
    """relax at rest on the plate case: the same contact force and heave with the box as
    a mesh hull (measured: 12592.8 against 12593.7 N, heave 0.67462 against 0.67438 m)."""
    import eqsolve

    box, _, pm = plate_pair
    p = dataclasses.replace(pm, body=dataclasses.replace(pm.body, hull=load_problem(
        PLATE).body.hull))
    p = with_bag_mesh(p, 0.15)
    a = eqsolve.solve(p, heels="0", method="relax", criteria=None).states[0]
    b = eqsolve.solve(pm, heels="0", method="relax", criteria=None).states[0]
    assert a["converged"] and b["converged"]
    Fa, Fb = a["bags"][0]["contact_force_N"], b["bags"][0]["contact_force_N"]
    assert Fb == pytest.approx(Fa, rel=1e-3)
    assert b["cg_height_m"] == pytest.approx(a["cg_height_m"], abs=1e-3)


def test_the_cli_table_of_method_capabilities_is_the_registry():
    text = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    for name, m in registry.METHODS.items():
        row = next(line for line in text.splitlines()
                   if line.startswith(f"| {name} | ") and "hull kind" in line
                   or line.startswith(f"| {name} | (every bag rigid"))
        if m.contact_hull_kinds is None:
            assert "no contact" in row
        else:
            assert "every hull kind" in row and set(m.contact_hull_kinds) == set(
                registry.HULL_KINDS)
        assert row.rstrip().endswith("yes |") == (m.solve_free is not None)
