"""--export-meshes' VTK files (report/vtk.py) and the fields in them (physics/fields.py).

Written by a short nlp run of the barge and read back with meshio: the files and the
field names of docs/cli.md; the pvd over heel; and the fields against what the state
records and the laws say: each bag's node contact forces sum to its record's
contact_force_vector_N, its water pressure integrates to minus the weight of the water
it displaces (Archimedes: the integral of p n over a closed surface is -rho g V_sub e_z,
which the cell means reproduce to rounding), Pascal's rho g depth on fully wet faces,
the SVK stress law, strap tensions as recorded; drainage's rigid bags.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

import eqsolve
from eqsolve.energy.membrane import lame_plane_stress
from eqsolve.model.problem import Bag
from eqsolve.physics import fields
from eqsolve.physics.system import build_system
from eqsolve.report.files import heel_label, safe_name

BAG_CELL = {"water_pressure_Pa": 1, "wet_fraction": 1, "membrane_strain_principal": 2,
            "membrane_stress_principal_Pa": 2, "wrinkled": 1}  # fmt: skip
BAG_POINT = {"displacement_m": 3, "contact_force_N": 3}
HEELS = [0.0, 20.0]


def _run(problem, method, out):
    curve = eqsolve.solve(problem, heels=HEELS, method=method)
    curve.write(out, export_meshes=True)
    return curve, out


@pytest.fixture(scope="module")
def nlp(barge, tmp_path_factory):
    return _run(barge, "nlp", tmp_path_factory.mktemp("nlp"))


@pytest.fixture(scope="module")
def drainage(barge, tmp_path_factory):
    return _run(barge, "drainage", tmp_path_factory.mktemp("drainage"))


def _read(out, heel, part):
    return meshio.read(out / "meshes" / heel_label(heel) / f"{part}.vtu")


def _cell(m, name):
    return m.cell_data[name][0]


def _area_vectors(m):
    tri = m.points[m.cells[0].data]
    return 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])


def _components(a):
    return 1 if a.ndim == 1 else a.shape[1]


def test_every_part_reads_back_with_the_documented_fields(nlp):
    curve, out = nlp
    doc = json.loads((out / "curve.json").read_text())
    for state, outcome in zip(doc["states"], curve.outcome.states):
        heel = state["heel_deg"]
        hull = _read(out, heel, "hull")
        assert hull.cells[0].type == "triangle"
        assert {k: _components(v[0]) for k, v in hull.cell_data.items()} == {
            "water_pressure_Pa": 1, "wet_fraction": 1}  # fmt: skip
        np.testing.assert_array_equal(hull.points, outcome.meshes["hull"].vertices)
        for bag in state["bags"]:
            m = _read(out, heel, bag["name"])
            np.testing.assert_array_equal(m.points, outcome.meshes[bag["name"]].vertices)
            np.testing.assert_array_equal(m.cells[0].data, outcome.meshes[bag["name"]].faces)
            assert {k: _components(v[0]) for k, v in m.cell_data.items()} == BAG_CELL
            assert {k: _components(v) for k, v in m.point_data.items()} == BAG_POINT
            assert set(np.unique(_cell(m, "wrinkled"))) <= {0, 1}
        straps = _read(out, heel, "straps")
        assert straps.cells[0].type == "line" and len(straps.cells[0].data) == 8
        assert set(straps.cell_data) == {"strap_index", "tension_N"}
        # the cells are the document's straps, by their numbers, with the same tensions
        np.testing.assert_array_equal(_cell(straps, "strap_index"),
                                      [s["index"] for s in state["straps"]])
        np.testing.assert_allclose(_cell(straps, "tension_N"),
                                   [s["tension_N"] for s in state["straps"]], rtol=1e-9,
                                   atol=1e-9)
        water = _read(out, heel, "waterplane")
        assert water.cells[0].type == "quad"
        np.testing.assert_array_equal(water.points[:, 2], 0.0)
        body = np.concatenate([hull.points] + [_read(out, heel, b["name"]).points
                                               for b in state["bags"]])  # fmt: skip
        assert (water.points[:, :2].min(axis=0) < body[:, :2].min(axis=0)).all()
        assert (water.points[:, :2].max(axis=0) > body[:, :2].max(axis=0)).all()


def test_the_pvd_lists_every_part_of_every_heel_with_the_heel_as_time(nlp):
    curve, out = nlp
    root = ET.parse(out / "meshes" / "curve.pvd").getroot()
    assert root.get("type") == "Collection"
    sets = root.findall("./Collection/DataSet")
    parts = ["hull", "port", "starboard", "straps", "waterplane"]
    assert [(float(d.get("timestep")), d.get("name")) for d in sets] == [
        (h, p) for h in HEELS for p in parts]  # fmt: skip
    for d in sets:
        assert (out / "meshes" / d.get("file")).is_file()
        assert d.get("file") == f"{heel_label(float(d.get('timestep')))}/{d.get('name')}.vtu"


def test_node_contact_forces_sum_to_the_records_contact_force(nlp):
    curve, out = nlp
    pressed = 0
    for state in curve.states:
        for bag in state["bags"]:
            f = _read(out, state["heel_deg"], bag["name"]).point_data["contact_force_N"]
            total = np.asarray(bag["contact_force_vector_N"])
            np.testing.assert_allclose(f.sum(axis=0), total, rtol=1e-9, atol=1e-9)
            pressed += bag["contact_force_N"] > 1.0
    assert pressed  # the heeled state presses a bag on the hull: the test sees a force


def test_water_pressure_integrates_to_the_displaced_water_of_each_part(nlp):
    """sum p A n = -rho g V_sub e_z per bag (V_sub from its record) to 1e-12 relative,
    and over every part together it balances the weight up to the state's residual."""
    curve, out = nlp
    rho_g = 1025.0 * 9.80665
    for state in curve.states:
        heel = state["heel_deg"]
        total = np.zeros(3)
        for bag in state["bags"]:
            m = _read(out, heel, bag["name"])
            F = (_cell(m, "water_pressure_Pa")[:, None] * _area_vectors(m)).sum(axis=0)
            scale = rho_g * 0.2**3
            np.testing.assert_allclose(F, [0, 0, -rho_g * bag["submerged_volume_m3"]],
                                       rtol=0, atol=1e-12 * scale)  # fmt: skip
            total += F
        hull = _read(out, heel, "hull")
        total += (_cell(hull, "water_pressure_Pa")[:, None] * _area_vectors(hull)).sum(axis=0)
        W = curve.problem.weight
        assert -total[2] == pytest.approx(W + state["residuals"]["vertical_force_N"], rel=1e-12)
        assert np.abs(total[:2]).max() < 1e-12 * W


def test_pascal_on_fully_wet_faces_and_nothing_on_dry_ones(nlp):
    """A face entirely below the water carries rho g times the depth of its centroid (the
    mean of a linear pressure); one entirely above carries none; wet_fraction 1 and 0."""
    curve, out = nlp
    rho_g = 1025.0 * 9.80665
    for state in curve.states:
        for part in ["hull"] + [b["name"] for b in state["bags"]]:
            m = _read(out, state["heel_deg"], part)
            z = m.points[m.cells[0].data][:, :, 2]
            p, wet = _cell(m, "water_pressure_Pa"), _cell(m, "wet_fraction")
            under, over = (z < 0).all(axis=1), (z > 0).all(axis=1)
            np.testing.assert_allclose(p[under], -rho_g * z[under].mean(axis=1), rtol=1e-13)
            np.testing.assert_array_equal(wet[under], 1.0)
            np.testing.assert_array_equal(p[over], 0.0)
            np.testing.assert_array_equal(wet[over], 0.0)
            cut = ~under & ~over
            assert ((wet[cut] >= 0) & (wet[cut] <= 1)).all()
    keel = _read(out, 0.0, "hull")
    assert _cell(keel, "water_pressure_Pa").max() == pytest.approx(
        -rho_g * keel.points[:, 2].min(), rel=1e-12)  # the flat bottom, upright  # fmt: skip


def test_wrinkled_is_a_principal_stress_below_zero(nlp):
    curve, out = nlp
    seen = set()
    for state in curve.states:
        for bag in state["bags"]:
            m = _read(out, state["heel_deg"], bag["name"])
            s = _cell(m, "membrane_stress_principal_Pa")
            assert (s[:, 0] >= s[:, 1]).all()
            e = _cell(m, "membrane_strain_principal")
            assert (e[:, 0] >= e[:, 1]).all()
            np.testing.assert_array_equal(_cell(m, "wrinkled"), (s[:, 1] < 0).astype(np.uint8))
            seen |= set(np.unique(_cell(m, "wrinkled")).tolist())
    assert seen == {0, 1}  # the barge's pressed bag wrinkles where it bears on the hull


def test_membrane_stress_is_the_svk_law_and_the_inflated_sphere_membrane_stress(nlp, barge):
    """The stress read off the energy kernel's gradient is S = lam tr(E) I + 2 mu E; the
    dry, hanging bag is near the thin sphere's p R / (2 t) (Laplace)."""
    curve, out = nlp
    system = build_system(curve.problem)
    state = curve.outcome.states[1]
    for bag, bs in zip(curve.problem.bags, system.bags):
        X = state.meshes[bag.name].vertices
        S, F, Eg = fields.second_piola_kirchhoff(bag, X, bs.mesh.vertices, bs.mesh.faces)
        mu, lam = lame_plane_stress(bag.youngs_modulus, bag.poisson_ratio)
        tr = Eg[:, 0, 0] + Eg[:, 1, 1]
        expect = lam * tr[:, None, None] * np.eye(2) + 2 * mu * Eg
        np.testing.assert_allclose(S, expect, rtol=0, atol=1e-9 * np.abs(expect).max())
    rec = curve.states[1]["bags"][1]
    assert rec["submerged_volume_m3"] == 0.0  # starboard is dry at 20 deg
    s = _cell(_read(out, 20.0, "starboard"), "membrane_stress_principal_Pa")
    laplace = rec["pressure_gauge_Pa"] * 0.2 / (2 * 0.001)
    assert np.median(s) == pytest.approx(laplace, rel=0.1)


def test_cauchy_stress_of_a_stretched_triangle_by_hand():
    """One triangle stretched by l1, l2 along its own axes: E_i = (l_i^2 - 1)/2,
    S_i = lam (E1 + E2) + 2 mu E_i, Cauchy sigma_i = l_i^2 S_i / (l1 l2) (push-forward,
    area stretch l1 l2); both membrane laws agree where taut."""
    X0 = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    l1, l2 = 1.02, 1.01
    R = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])  # and turned: no effect
    X = (X0 * [l1, l2, 1]) @ R.T + [3.0, -2.0, 1.0]
    E_Y, nu, t = 2.0e8, 0.3, 0.002
    mu, lam = lame_plane_stress(E_Y, nu)
    E1, E2 = (l1**2 - 1) / 2, (l2**2 - 1) / 2
    S1, S2 = lam * (E1 + E2) + 2 * mu * E1, lam * (E1 + E2) + 2 * mu * E2
    cauchy = [l1**2 * S1 / (l1 * l2), l2**2 * S2 / (l1 * l2)]
    for law, width in (("svk", None), ("tension-field", 1e-6)):
        bag = Bag("b", "sphere", (0, 0, 0), 1.0, 1e4, 1.0, 0.1, youngs_modulus=E_Y,
                  poisson_ratio=nu, thickness=t, membrane=law, tension_field_width=width)
        e, s, w = fields.membrane_fields(bag, X, X0, np.array([[0, 1, 2]]))
        np.testing.assert_allclose(e[0], [E1, E2], rtol=1e-12)
        np.testing.assert_allclose(s[0], cauchy, rtol=1e-6)
        assert w[0] == 0
    # compressed across: SVK goes negative and wrinkles; the tension field carries none
    X = (X0 * [1.02, 0.97, 1])
    for law, width in (("svk", None), ("tension-field", 1e-6)):
        bag = Bag("b", "sphere", (0, 0, 0), 1.0, 1e4, 1.0, 0.1, youngs_modulus=E_Y,
                  poisson_ratio=nu, thickness=t, membrane=law, tension_field_width=width)
        _, s, w = fields.membrane_fields(bag, X, X0, np.array([[0, 1, 2]]))
        assert w[0] == 1
        assert (s[0, 1] < 0) == (law == "svk")


def test_strap_tensions_are_the_records(nlp):
    curve, out = nlp
    for state in curve.states:
        t = _cell(_read(out, state["heel_deg"], "straps"), "tension_N")
        by_bag = {b["name"]: iter(b["strap_tension_N"]) for b in state["bags"]}
        expect = [next(by_bag[s.bag]) for s in curve.problem.straps]
        np.testing.assert_allclose(t, expect, rtol=1e-9, atol=1e-9)
    assert t.max() > 10.0  # a strap is taut at 20 deg


def test_drainage_rigid_bags_have_no_membrane_contact_or_strap_numbers(drainage):
    """Rigid bags keep their design shape (displacement 0, no strain or stress); the
    force between them and the hull and their strap tensions are not part of the rigid
    model (null in the records): NaN."""
    curve, out = drainage
    for state in curve.states:
        for bag in state["bags"]:
            m = _read(out, state["heel_deg"], bag["name"])
            assert bag["contact_force_N"] is None
            np.testing.assert_allclose(m.point_data["displacement_m"], 0.0, atol=1e-12)
            for name in ("membrane_strain_principal", "membrane_stress_principal_Pa",
                         "wrinkled"):  # fmt: skip
                np.testing.assert_array_equal(_cell(m, name), 0)
            assert np.isnan(m.point_data["contact_force_N"]).all()
            F = (_cell(m, "water_pressure_Pa")[:, None] * _area_vectors(m)).sum(axis=0)
            assert F[2] == pytest.approx(-1025.0 * 9.80665 * bag["submerged_volume_m3"],
                                         rel=1e-12, abs=1e-12)  # fmt: skip
        assert np.isnan(_cell(_read(out, state["heel_deg"], "straps"), "tension_N")).all()


def test_part_file_names_never_collide():
    names = fields.part_names(["port", "Straps", "waterplane", "a/b"], safe_name)
    assert names[0] == "hull" and names[-2:] == ["straps", "waterplane"]
    assert names[1] == "port" and names[4] == "a_b"
    assert names[2].startswith("Straps~") and names[3].startswith("waterplane~")
    assert len({n.lower() for n in names}) == len(names)


def test_without_export_meshes_no_vtk(barge, tmp_path):
    curve = eqsolve.solve(barge, heels=[0.0], method="drainage")
    curve.write(tmp_path)
    assert not (tmp_path / "meshes").exists()


def test_a_problem_without_straps_writes_an_empty_straps_grid(barge, tmp_path):
    """Both bags failed: the hull alone floats the barge; straps.vtu holds no cells."""
    curve = eqsolve.solve(barge, heels=[0.0], method="drainage", failed=["port", "starboard"])
    curve.write(tmp_path, export_meshes=True)
    d = tmp_path / "meshes" / heel_label(0.0)
    assert sorted(p.name for p in d.glob("*.vtu")) == ["hull.vtu", "straps.vtu",
                                                        "waterplane.vtu"]  # fmt: skip
    piece = ET.parse(d / "straps.vtu").getroot().find("./UnstructuredGrid/Piece")
    assert (piece.get("NumberOfPoints"), piece.get("NumberOfCells")) == ("0", "0")
    hull = meshio.read(d / "hull.vtu")
    F = (_cell(hull, "water_pressure_Pa")[:, None] * _area_vectors(hull)).sum(axis=0)
    assert -F[2] == pytest.approx(curve.problem.weight, rel=1e-9)  # it carries everything


@pytest.mark.slow
def test_relax_node_contact_forces_and_strap_tensions_are_its_records(barge, tmp_path):
    """relax's penalty contact per node (about a minute of dynamic relaxation)."""
    curve = eqsolve.solve(barge, heels=[20.0], method="relax")
    curve.write(tmp_path, export_meshes=True)
    state = curve.states[0]
    assert state["converged"]
    for bag in state["bags"]:
        f = _read(tmp_path, 20.0, bag["name"]).point_data["contact_force_N"]
        np.testing.assert_allclose(f.sum(axis=0), bag["contact_force_vector_N"],
                                   rtol=1e-9, atol=1e-9)  # fmt: skip
    assert state["bags"][0]["contact_force_N"] > 1.0
    by_bag = {b["name"]: iter(b["strap_tension_N"]) for b in state["bags"]}
    np.testing.assert_allclose(_cell(_read(tmp_path, 20.0, "straps"), "tension_N"),
                               [next(by_bag[s.bag]) for s in curve.problem.straps],
                               rtol=1e-9, atol=1e-9)  # fmt: skip
