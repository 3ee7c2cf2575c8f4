"""Flexible bags in contact with a `mesh` hull: the same problem with its generated hull
written out as an STL file and read back gives the same equilibrium.

A case against its equivalent: tests/data/plate_on_cylinder_bag.toml presses a
flexible cylinder bag against the flat bottom of a box (tests/test_contact_plate.py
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
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from eqsolve.errors import InputError
from eqsolve.geometry import hull_grid_implicit, hull_has_implicit, hull_mesh
from eqsolve.methods import registry
from eqsolve.model.loader import load_problem

sys.path.insert(0, str(Path(__file__).parent))
import test_contact_plate as plate_case  # noqa: E402


def as_mesh_hull(problem, folder, mesh_size=None, resolution=None):
    hull = problem.body.hull
    if mesh_size is not None:
        hull = dataclasses.replace(hull, mesh_size=mesh_size)
    m = hull_mesh(hull)
    stl = Path(folder) / "hull.stl"
    trimesh.Trimesh(m.vertices, m.faces, process=False).export(stl)
    mesh_hull = dataclasses.replace(hull, kind="mesh", file=stl, scale=1.0, center=None,
                                    size=None, contact_resolution=resolution)
    return dataclasses.replace(problem, body=dataclasses.replace(problem.body, hull=mesh_hull))


@pytest.fixture(scope="module")
def plate_pair(tmp_path_factory):
    p = plate_case.with_bag_mesh(load_problem(plate_case.PLATE), 0.15)
    pm = as_mesh_hull(p, tmp_path_factory.mktemp("plate"), mesh_size=0.1, resolution=0.05)
    return plate_case.plate_contact(p), plate_case.plate_contact(pm), pm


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
