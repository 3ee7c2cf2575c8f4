"""Hostile input to the problem loader and the physical checks: each example is one
InputError naming the field (the command line prints it as one `eqsolve: error:` line,
exit 2). The bounds are those of docs/robustness.md (eqsolve.model.bounds).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from eqsolve.errors import InputError
from eqsolve.model import bounds
from eqsolve.model.checks import check_physics
from eqsolve.model.loader import load_problem
from generic import (BARGE, BUNDLED, DATA, bundled_table, cylinder_barge, dumps, edited,
                     sphere_barge_table, write_problem)


def _input_error(path, field, *, max_elements=None) -> InputError:
    """load_problem then check_physics (as the command line runs them): one InputError."""
    with pytest.raises(InputError) as info:
        problem = load_problem(path, check=False, max_elements=max_elements)
        check_physics(problem, max_elements=max_elements)
    err = info.value
    assert err.field == field, str(err)
    assert "\n" not in str(err) and len(str(err)) < 1000, str(err)
    return err


# --------------------------------------------------------------------------- resources


def test_box_hull_mesh_size_1e_4_is_refused_with_the_estimate(tmp_path):
    data = edited(sphere_barge_table(), lambda d: d["body"]["hull"].update(mesh_size=1.0e-4))
    err = _input_error(write_problem(tmp_path, data), "body.hull.mesh_size")
    # box_mesh makes 4 (n0 n1 + n1 n2 + n0 n2) triangles, n = ceil(side / h)
    assert "2.8e+09 triangles" in err.message and "--max-elements" in err.message


def test_bag_mesh_size_1e_4_is_refused(tmp_path):
    data = edited(sphere_barge_table(), lambda d: d["bag"][1].update(mesh_size=1.0e-4))
    err = _input_error(write_problem(tmp_path, data), "bag[1].mesh_size")
    assert "9.68e+07 triangles" in err.message  # 20 f^2, f = ceil(1.1 r / h) = 2200


def test_cylinder_bag_of_1e5_m_is_refused(tmp_path):
    data = edited(cylinder_barge(), lambda d: d["bag"][0].update(length=1.0e5))
    err = _input_error(write_problem(tmp_path, data), "bag[0].length")
    assert "<= 10000" in err.message


def test_box_of_1000_km_is_refused(tmp_path):
    data = edited(sphere_barge_table(), lambda d: d["body"]["hull"].update(size=[1.0e6, 1.0, 0.6]))
    _input_error(write_problem(tmp_path, data), "body.hull.size[0]")


def test_dev_zero_is_not_a_problem_file():
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    err = _input_error("/dev/zero", "file")
    assert "device" in err.message


def test_a_fifo_does_not_block(tmp_path):
    fifo = tmp_path / "problem.toml"
    os.mkfifo(fifo)
    err = _input_error(fifo, "file")
    assert "FIFO" in err.message


def test_a_directory_is_not_a_problem_file(tmp_path):
    err = _input_error(tmp_path, "file")
    assert "directory" in err.message


def test_a_problem_file_above_the_size_cap(tmp_path):
    path = write_problem(tmp_path, dumps(sphere_barge_table()) + "#" * bounds.MAX_PROBLEM_BYTES)
    err = _input_error(path, "file")
    assert str(bounds.MAX_PROBLEM_BYTES) in err.message


def test_the_element_cap_is_a_parameter(tmp_path):
    # A sphere bag of r = 0.2 m at h = 0.03 m: f = ceil(7.33) = 8, 20 f^2 = 1280
    # triangles; the hull has 496 (box), the other bag 180 (f = 3).
    data = edited(sphere_barge_table(), lambda d: d["bag"][0].update(mesh_size=0.03))
    path = write_problem(tmp_path, data)
    err = _input_error(path, "bag[0].mesh_size", max_elements=1000)
    assert "1280 triangles" in err.message and "limit of 1000" in err.message
    # Within each part's cap, but not together: the largest part is named.
    err = _input_error(path, "bag[0].mesh_size", max_elements=1500)
    assert "1956 triangles" in err.message and "together" in err.message
    problem = load_problem(path, max_elements=2000)  # raised: loads and checks
    assert problem.bags[0].mesh_size == 0.03


def test_the_element_cap_must_be_a_positive_integer(tmp_path):
    path = write_problem(tmp_path, sphere_barge_table())
    for bad in (0, -5, 1.5, True):
        with pytest.raises(InputError) as info:
            load_problem(path, max_elements=bad)
        assert info.value.field == "--max-elements"


def test_a_fuselage_grid_too_fine_is_refused_before_meshing(tmp_path, monkeypatch):
    import eqsolve.geometry.marching as marching

    def no_meshing(*args, **kwargs):
        raise AssertionError("meshed before the estimate refused it")

    monkeypatch.setattr(marching, "contour", no_meshing)
    data = edited(bundled_table(), lambda d: d["body"]["hull"].update(mesh_size=0.002))
    err = _input_error(write_problem(tmp_path, data), "body.hull.mesh_size")
    assert "triangles" in err.message or "cells" in err.message


# --------------------------------------------------------------------------- bounds


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d["environment"].update(water_density=1.0e300), "environment.water_density"),
        (lambda d: d["body"].update(center_of_gravity=[1.0e300, 0.0, 0.05]),
         "body.center_of_gravity[0]"),
        (lambda d: d["bag"][0].update(center=[2.0, -1.0e6, 0.0], rigid=True),
         "bag[0].center[1]"),
        (lambda d: d["body"].update(mass=1.0e300), "body.mass"),
        (lambda d: d["bag"][0].update(pressure=1.0e300), "bag[0].pressure"),
        (lambda d: d["bag"][0].update(youngs_modulus=1.0e300), "bag[0].youngs_modulus"),
        (lambda d: d["bag"][0].update(thickness=5.0), "bag[0].thickness"),
        (lambda d: d["bag"][0].update(radius=1.0e-9), "bag[0].radius"),
        (lambda d: d.update(environment={"gravity": 1.0e300}), "environment.gravity"),
        (lambda d: d["strap"][0].update(anchor=[1.9, -0.5, 1.0e5]), "strap[0].anchor[2]"),
        (lambda d: d.update(name="x" * 300), "name"),
        (lambda d: d["bag"][0].update(name="p" * 300), "bag[0].name"),
    ],
)  # fmt: skip
def test_extreme_numbers_are_refused_by_the_documented_bounds(tmp_path, edit, field):
    _input_error(write_problem(tmp_path, edited(sphere_barge_table(), edit)), field)


def test_the_bounds_admit_the_test_problems_and_the_bundled_model():
    for path in (BARGE, DATA / "plate_on_cylinder_bag.toml", BUNDLED):
        load_problem(path)


# --------------------------------------------------------------------------- loader escapes


def test_fuselage_wing_ahead_of_the_nose_is_refused(tmp_path):
    data = edited(bundled_table(), lambda d: d["body"]["hull"].update(wing_x0=-1.0))
    err = _input_error(write_problem(tmp_path, data), "body.hull.wing_x0")
    assert "nose_x" in err.message


def test_fuselage_mesh_size_1e300_is_refused(tmp_path):
    data = edited(bundled_table(), lambda d: d["body"]["hull"].update(mesh_size=1.0e300))
    _input_error(write_problem(tmp_path, data), "body.hull.mesh_size")


def test_fuselage_mesh_coarser_than_its_thinnest_part_is_refused(tmp_path):
    data = edited(bundled_table(), lambda d: d["body"]["hull"].update(mesh_size=0.5))
    err = _input_error(write_problem(tmp_path, data), "body.hull.mesh_size")
    assert "coarser" in err.message and "boom_radius_aft" in err.message


@pytest.mark.parametrize("hull, bag, field", [
    ({"kind": "box", "center": [2.0, 0.0, 0.0], "size": [4.0, 1.0, 0.6], "mesh_size": 0.61},
     None, "body.hull.mesh_size"),
    ({"kind": "cylinder", "center": [2.0, 0.0, 0.0], "axis": [1.0, 0.0, 0.0], "radius": 0.4,
      "length": 4.0, "mesh_size": 0.41}, None, "body.hull.mesh_size"),
    ({"kind": "sphere", "center": [2.0, 0.0, 0.0], "radius": 1.0, "mesh_size": 1.01},
     None, "body.hull.mesh_size"),
    (None, {"mesh_size": 0.21}, "bag[0].mesh_size"),  # a sphere bag of radius 0.2
])  # fmt: skip
def test_no_mesh_may_be_coarser_than_its_part(tmp_path, hull, bag, field):
    """The not-coarser rule of every kind with a mesh_size (a fuselage: above)."""
    data = sphere_barge_table()
    if hull is not None:
        data["body"]["hull"] = hull
    if bag is not None:
        data["bag"][0].update(bag)
    err = _input_error(write_problem(tmp_path, data), field)
    assert "coarser than" in err.message
    ok = float(err.message.split("(")[1].split(" m)")[0])  # the limit it names: accepted
    if hull is not None:
        data["body"]["hull"]["mesh_size"] = ok
    else:
        data["bag"][0]["mesh_size"] = ok
    load_problem(write_problem(tmp_path, data), check=False)


def test_a_fuselage_that_cannot_be_meshed_names_body_hull(tmp_path, monkeypatch):
    import eqsolve.geometry.hulls.fuselage as fuselage

    def fails(*args, **kwargs):
        raise RuntimeError("marching tetrahedra did not give a closed manifold surface")

    monkeypatch.setattr(fuselage, "contour", fails)
    fuselage._fuselage_mesh_cached.cache_clear()
    # a mesh size no other test uses, so that no cached mesh answers
    data = edited(bundled_table(), lambda d: d["body"]["hull"].update(mesh_size=0.0499))
    try:
        err = _input_error(write_problem(tmp_path, data), "body.hull")
    finally:
        fuselage._fuselage_mesh_cached.cache_clear()
    assert "could not be meshed" in err.message


def test_5000_nested_arrays_are_one_toml_error(tmp_path):
    path = write_problem(tmp_path, "x = " + "[" * 5000 + "]" * 5000 + "\n")
    err = _input_error(path, "<toml>")
    assert "nested" in err.message


def test_a_5000_digit_integer_is_one_toml_error(tmp_path):
    path = write_problem(tmp_path, 'name = "x"\nmass = ' + "9" * 5000 + "\n")
    _input_error(path, "<toml>")


def test_a_symlink_loop_is_refused(tmp_path):
    loop = tmp_path / "problem.toml"
    loop.symlink_to(tmp_path / "other.toml")
    (tmp_path / "other.toml").symlink_to(loop)
    err = _input_error(loop, "file")
    assert "cannot read" in err.message


def test_a_mesh_file_name_of_300_characters_names_the_field(tmp_path):
    data = edited(sphere_barge_table(), lambda d: d["body"].update(hull={"kind": "mesh",
                                                                     "file": "h" * 300 + ".stl"}))
    err = _input_error(write_problem(tmp_path, data), "body.hull.file")
    assert "name too long" in err.message.lower() or "cannot open" in err.message


def test_a_mesh_file_that_is_a_fifo_does_not_block(tmp_path):
    os.mkfifo(tmp_path / "hull.stl")
    data = edited(sphere_barge_table(), lambda d: d["body"].update(hull={"kind": "mesh",
                                                                     "file": "hull.stl"}))
    err = _input_error(write_problem(tmp_path, data), "body.hull.file")
    assert "not a regular file" in err.message


def test_a_key_with_a_newline_stays_on_one_line(tmp_path):
    path = write_problem(tmp_path, dumps(sphere_barge_table()) + '\n[environment2]\n"a\\nb" = 1\n')
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert "\n" not in str(info.value)


def test_docs_state_the_bounds_the_code_applies():
    """docs/robustness.md and docs/file-format.md quote the constants of model.bounds."""
    from eqsolve.physics import acceptance

    robustness = (Path(__file__).parents[1] / "docs" / "robustness.md").read_text()
    file_format = (Path(__file__).parents[1] / "docs" / "file-format.md").read_text()
    B = bounds
    assert B.MAX_PROBLEM_BYTES == 1 << 20 and "1 MiB" in robustness and "1 MiB" in file_format
    assert B.MAX_MESH_FILE_BYTES == 64 << 20 and "64 MiB" in robustness
    assert f"{B.MAX_ELEMENTS:,}".replace(",", " ") in robustness
    assert f"{B.GRID_CELLS_PER_ELEMENT} x the triangle cap" in robustness
    for doc in (robustness, file_format):
        assert f"\\|x\\| <= {B.MAX_COORDINATE:.0e}".replace("e+0", "e") in doc
        assert f"[{B.MIN_LENGTH:.0e}, {B.MAX_LENGTH:.0e}] m".replace("e-0", "e-").replace(
            "e+0", "e") in doc  # fmt: skip
        assert f"[{B.WATER_DENSITY[0]:g}, {B.WATER_DENSITY[1]:.0e}]".replace("e+0", "e") in doc
    assert acceptance.FORCE_RTOL == acceptance.MOMENT_RTOL == 1e-2
    assert "<= 1e-2 W and" in robustness and "1e-2 W L" in robustness
