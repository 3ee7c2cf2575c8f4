"""Hostile input, faults and false results (issue 19): each example gives its clean outcome.

In-process: the loader and the physical checks raise one InputError naming the field
(the command line prints it as one `eqsolve: error:` line, exit 2); the results writer
leaves DIR as it was when a run fails; the last-resort guard turns an escaped
exception into one line and a log file; the acceptance rule refuses a state whose
numbers are not finite or whose residuals are large. The bounds are those of
docs/robustness.md (eqsolve.model.bounds).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.model import bounds
from eqsolve.model.checks import check_physics
from eqsolve.model.loader import load_problem

sys.path.insert(0, str(Path(__file__).parent))
from test_problem_file import barge, dumps  # noqa: E402

DATA = Path(__file__).parent / "data"
BUNDLED = Path(__file__).parents[1] / "src" / "eqsolve" / "problems" / "ac313_1to5.toml"


def _barge_spheres() -> dict:
    """The barge of the issue: mass 560, CG [2, 0, 0.05], box [2, 0, 0] of [4, 1, 0.6]."""
    return tomllib.loads((DATA / "barge_two_spheres.toml").read_text())


def _fuselage() -> dict:
    return tomllib.loads(BUNDLED.read_text())


def _write(tmp_path, data, name="problem.toml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else dumps(data), encoding="utf-8")
    return path


def _input_error(path, field, *, max_elements=None) -> InputError:
    """load_problem then check_physics (as the command line runs them): one InputError."""
    with pytest.raises(InputError) as info:
        problem = load_problem(path, check=False, max_elements=max_elements)
        check_physics(problem, max_elements=max_elements)
    err = info.value
    assert err.field == field, str(err)
    assert "\n" not in str(err) and len(str(err)) < 1000, str(err)
    return err


def _edited(data, edit):
    data = copy.deepcopy(data)
    edit(data)
    return data


# --------------------------------------------------------------------------- resources


def test_box_hull_mesh_size_1e_4_is_refused_with_the_estimate(tmp_path):
    data = _edited(_barge_spheres(), lambda d: d["body"]["hull"].update(mesh_size=1.0e-4))
    err = _input_error(_write(tmp_path, data), "body.hull.mesh_size")
    # box_mesh makes 4 (n0 n1 + n1 n2 + n0 n2) triangles, n = ceil(side / h)
    assert "2.8e+09 triangles" in err.message and "--max-elements" in err.message


def test_bag_mesh_size_1e_4_is_refused(tmp_path):
    data = _edited(_barge_spheres(), lambda d: d["bag"][1].update(mesh_size=1.0e-4))
    err = _input_error(_write(tmp_path, data), "bag[1].mesh_size")
    assert "9.68e+07 triangles" in err.message  # 20 f^2, f = ceil(1.1 r / h) = 2200


def test_cylinder_bag_of_1e5_m_is_refused(tmp_path):
    data = _edited(barge(), lambda d: d["bag"][0].update(length=1.0e5))
    err = _input_error(_write(tmp_path, data), "bag[0].length")
    assert "<= 10000" in err.message


def test_box_of_1000_km_is_refused(tmp_path):
    data = _edited(_barge_spheres(), lambda d: d["body"]["hull"].update(size=[1.0e6, 1.0, 0.6]))
    _input_error(_write(tmp_path, data), "body.hull.size[0]")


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
    path = _write(tmp_path, dumps(_barge_spheres()) + "#" * bounds.MAX_PROBLEM_BYTES)
    err = _input_error(path, "file")
    assert str(bounds.MAX_PROBLEM_BYTES) in err.message


def test_the_element_cap_is_a_parameter(tmp_path):
    # A sphere bag of r = 0.2 m at h = 0.03 m: f = ceil(7.33) = 8, 20 f^2 = 1280
    # triangles; the hull has 496 (box), the other bag 180 (f = 3).
    data = _edited(_barge_spheres(), lambda d: d["bag"][0].update(mesh_size=0.03))
    path = _write(tmp_path, data)
    err = _input_error(path, "bag[0].mesh_size", max_elements=1000)
    assert "1280 triangles" in err.message and "limit of 1000" in err.message
    # Within each part's cap, but not together: the largest part is named.
    err = _input_error(path, "bag[0].mesh_size", max_elements=1500)
    assert "1956 triangles" in err.message and "together" in err.message
    problem = load_problem(path, max_elements=2000)  # raised: loads and checks
    assert problem.bags[0].mesh_size == 0.03


def test_the_element_cap_must_be_a_positive_integer(tmp_path):
    path = _write(tmp_path, _barge_spheres())
    for bad in (0, -5, 1.5, True):
        with pytest.raises(InputError) as info:
            load_problem(path, max_elements=bad)
        assert info.value.field == "--max-elements"


def test_a_fuselage_grid_too_fine_is_refused_before_meshing(tmp_path, monkeypatch):
    import eqsolve.geometry.marching as marching

    def no_meshing(*args, **kwargs):
        raise AssertionError("meshed before the estimate refused it")

    monkeypatch.setattr(marching, "contour", no_meshing)
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(mesh_size=0.002))
    err = _input_error(_write(tmp_path, data), "body.hull.mesh_size")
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
    ],
)  # fmt: skip
def test_extreme_numbers_are_refused_by_the_documented_bounds(tmp_path, edit, field):
    _input_error(_write(tmp_path, _edited(_barge_spheres(), edit)), field)


def test_the_bounds_admit_the_test_problems_and_the_bundled_model():
    for path in (DATA / "barge_two_spheres.toml", DATA / "plate_on_cylinder_bag.toml", BUNDLED):
        load_problem(path)


# --------------------------------------------------------------------------- loader escapes


def test_fuselage_wing_ahead_of_the_nose_is_refused(tmp_path):
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(wing_x0=-1.0))
    err = _input_error(_write(tmp_path, data), "body.hull.wing_x0")
    assert "nose_x" in err.message


def test_fuselage_mesh_size_1e300_is_refused(tmp_path):
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(mesh_size=1.0e300))
    _input_error(_write(tmp_path, data), "body.hull.mesh_size")


def test_fuselage_mesh_coarser_than_its_thinnest_part_is_refused(tmp_path):
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(mesh_size=0.5))
    err = _input_error(_write(tmp_path, data), "body.hull.mesh_size")
    assert "coarser" in err.message and "boom_radius_aft" in err.message


def test_a_fuselage_that_cannot_be_meshed_names_body_hull(tmp_path, monkeypatch):
    import eqsolve.geometry.hulls.fuselage as fuselage

    def fails(*args, **kwargs):
        raise RuntimeError("marching tetrahedra did not give a closed manifold surface")

    monkeypatch.setattr(fuselage, "contour", fails)
    fuselage._fuselage_mesh_cached.cache_clear()
    # a mesh size no other test uses, so that no cached mesh answers
    data = _edited(_fuselage(), lambda d: d["body"]["hull"].update(mesh_size=0.0499))
    try:
        err = _input_error(_write(tmp_path, data), "body.hull")
    finally:
        fuselage._fuselage_mesh_cached.cache_clear()
    assert "could not be meshed" in err.message


def test_5000_nested_arrays_are_one_toml_error(tmp_path):
    path = _write(tmp_path, "x = " + "[" * 5000 + "]" * 5000 + "\n")
    err = _input_error(path, "<toml>")
    assert "nested" in err.message


def test_a_5000_digit_integer_is_one_toml_error(tmp_path):
    path = _write(tmp_path, 'name = "x"\nmass = ' + "9" * 5000 + "\n")
    _input_error(path, "<toml>")


def test_a_symlink_loop_is_refused(tmp_path):
    loop = tmp_path / "problem.toml"
    loop.symlink_to(tmp_path / "other.toml")
    (tmp_path / "other.toml").symlink_to(loop)
    err = _input_error(loop, "file")
    assert "cannot read" in err.message


def test_a_mesh_file_name_of_300_characters_names_the_field(tmp_path):
    data = _edited(_barge_spheres(), lambda d: d["body"].update(hull={"kind": "mesh",
                                                                     "file": "h" * 300 + ".stl"}))
    err = _input_error(_write(tmp_path, data), "body.hull.file")
    assert "name too long" in err.message.lower() or "cannot open" in err.message


def test_a_mesh_file_that_is_a_fifo_does_not_block(tmp_path):
    os.mkfifo(tmp_path / "hull.stl")
    data = _edited(_barge_spheres(), lambda d: d["body"].update(hull={"kind": "mesh",
                                                                     "file": "hull.stl"}))
    err = _input_error(_write(tmp_path, data), "body.hull.file")
    assert "not a regular file" in err.message


def test_a_key_with_a_newline_stays_on_one_line(tmp_path):
    path = _write(tmp_path, dumps(_barge_spheres()) + '\n[environment2]\n"a\\nb" = 1\n')
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert "\n" not in str(info.value)
