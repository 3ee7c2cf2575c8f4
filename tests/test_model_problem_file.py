"""The problem-file loader and the physical checks: every class of bad input.

Each bad-input test asserts that load_problem raises InputError (nothing else)
and that the error names the expected FIELD, as in "FILE: FIELD: message".
The base problem is a box barge, 4 m x 2 m x 1 m, with a cylinder bag along
each side held by two straps.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import inspect
import math
import re
from pathlib import Path

import numpy as np
import pytest
import trimesh

from eqsolve.geometry import FuselageParams
from eqsolve.geometry.hulls import fuselage
from eqsolve.model.checks import check_physics
from eqsolve.errors import InputError
from eqsolve.model.problem import Bag, Body, Environment, Hull, Problem, Strap
from eqsolve.model.loader import load_problem
from generic import REPO, cylinder_barge, write_problem


# --------------------------------------------------------------------------- helpers


def error_of(tmp_path: Path, data, field: str, *, check: bool = True) -> InputError:
    """Load `data`, require an InputError naming `field`, and return it."""
    path = write_problem(tmp_path, data)
    with pytest.raises(InputError) as info:
        load_problem(path, check=check)
    err = info.value
    assert err.field == field, str(err)
    assert err.file == str(path.resolve())
    assert str(err) == f"{path.resolve()}: {field}: {err.message}"
    return err


def edited(edit) -> dict:
    data = cylinder_barge()
    edit(data)
    return data


def _write_box_stl(path: Path, *, drop_face=False, invert=False) -> None:
    box = trimesh.creation.box(extents=[4.0, 2.0, 1.0])
    if drop_face:
        box.update_faces(np.arange(len(box.faces) - 1))
    if invert:
        box.invert()
    box.export(path)


def _mesh_barge(tmp_path, **kwargs) -> dict:
    _write_box_stl(tmp_path / "hull.stl", **kwargs)
    return edited(lambda d: d["body"].update(hull={"kind": "mesh", "file": "hull.stl"}))


# --------------------------------------------------------------------------- valid files


def test_valid_file_loads_into_exact_values_with_defaults(tmp_path):
    data = cylinder_barge()
    data["bag"][1]["axis"] = [2.0, 0.0, 0.0]  # normalised on load
    data["strap"][3]["length"] = 0.2  # slack: a rest length longer than the gap is fine
    path = write_problem(tmp_path, data)
    p = load_problem(path)

    assert p.environment == Environment(1025.0, 9.80665, 101325.0)
    assert p.name == "box barge" and p.description == ""
    assert p.file == path.resolve()
    assert p.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
    assert p.body == Body(
        mass=2000.0,
        center_of_gravity=(0.0, 0.0, -0.1),
        hull=Hull(kind="box", mesh_size=0.25, center=(0.0, 0.0, 0.0), size=(4.0, 2.0, 1.0)),
        inertia=None,
    )
    common = dict(
        kind="cylinder", radius=0.25, pressure=20000.0, mass=5.0, mesh_size=0.1,
        axis=(1.0, 0.0, 0.0), length=2.0, rigid=False, youngs_modulus=1.0e9,
        poisson_ratio=0.3, thickness=0.002, gas="isothermal", heat_capacity_ratio=1.4,
    )  # fmt: skip
    assert p.bags == (
        Bag(name="port", center=(0.0, -1.3, 0.0), **common),
        Bag(name="starboard", center=(0.0, 1.3, 0.0), **common),
    )
    assert p.straps[0] == Strap(
        bag="port", anchor=(-0.5, -1.0, 0.0), attach=(-0.5, -1.05, 0.0),
        youngs_modulus=3.0e9, width=0.075, thickness=0.002,
        length=math.dist((-0.5, -1.0, 0.0), (-0.5, -1.05, 0.0)), mass=0.01,
    )  # fmt: skip
    assert p.straps[0].length == pytest.approx(0.05, abs=1e-15)
    assert p.straps[3].length == 0.2
    assert all(isinstance(x, float) for x in p.body.hull.size)  # integers became floats
    assert p.total_mass == pytest.approx(2000.0 + 2 * 5.0 + 4 * 0.01)


def test_optional_fields_and_additions_load(tmp_path):
    data = cylinder_barge()
    data["description"] = "free text"
    data["environment"] = {"water_density": 1000, "gravity": 9.81, "atmospheric_pressure": 1e5}
    data["body"]["inertia"] = [[500.0, 0, 10.0], [0, 2000.0, 0], [10.0, 0, 2000.0]]
    data["bag"][0].update(gas="adiabatic", heat_capacity_ratio=1.3)
    data["strap"][0]["length"] = 0.06
    p = load_problem(write_problem(tmp_path, data))
    assert p.description == "free text"
    assert p.environment == Environment(1000.0, 9.81, 1e5)
    assert p.body.inertia == ((500.0, 0.0, 10.0), (0.0, 2000.0, 0.0), (10.0, 0.0, 2000.0))
    assert (p.bags[0].gas, p.bags[0].heat_capacity_ratio) == ("adiabatic", 1.3)
    assert (p.bags[1].gas, p.bags[1].heat_capacity_ratio) == ("isothermal", 1.4)
    assert p.straps[0].length == 0.06


def test_rigid_bag_needs_no_material_and_no_strap(tmp_path):
    data = cylinder_barge()
    data["strap"] = [s for s in data["strap"] if s["bag"] == "starboard"]
    for key in ("youngs_modulus", "poisson_ratio", "thickness"):
        del data["bag"][0][key]
    data["bag"][0]["rigid"] = True
    p = load_problem(write_problem(tmp_path, data))
    assert p.bags[0].rigid and p.bags[0].youngs_modulus is None
    assert p.bags[0].poisson_ratio is None and p.bags[0].thickness is None


def test_paths_are_relative_to_the_problem_file(tmp_path, monkeypatch):
    sub = tmp_path / "case"
    sub.mkdir()
    data = _mesh_barge(sub)
    path = write_problem(sub, data)
    monkeypatch.chdir(tmp_path)
    p = load_problem(Path("case") / "problem.toml")
    assert p.file == path.resolve()
    assert p.body.hull == Hull(kind="mesh", file=(sub / "hull.stl").resolve(), scale=1.0)


def test_check_physics_after_overrides(tmp_path):
    data = cylinder_barge()
    data["strap"] = [s for s in data["strap"] if s["bag"] == "starboard"]
    p = load_problem(write_problem(tmp_path, data), check=False)
    check_physics(p.with_rigid_bags())  # --rigid: the unstrapped bag is fine now
    with pytest.raises(InputError) as info:
        check_physics(p)
    assert info.value.field == "bag[0]"
    full = load_problem(write_problem(tmp_path, cylinder_barge(), "full.toml"))
    with pytest.raises(InputError) as info:
        slack = dataclasses.replace(full.bags[0], pressure=0.0)  # with_pressure refuses 0 itself
        check_physics(dataclasses.replace(full, bags=(slack,) + full.bags[1:]))
    assert info.value.field == "bag[0].pressure"


def test_bundled_model_loads():
    p = load_problem(REPO / "problems" / "ac313_1to5.toml")
    assert p.body.mass == 103.73
    assert p.body.center_of_gravity == (1.3209, 0.0021, 0.2123)
    assert len(p.bags) == 4 and len(p.straps) == 16
    assert all(len(p.straps_of(b.name)) == 4 for b in p.bags)


def test_fuselage_hull_fields_are_those_of_fuselage_params(tmp_path):
    params = FuselageParams
    fields = dataclasses.fields(params)
    hull = {"kind": "fuselage", "mesh_size": 0.05}
    data = edited(lambda d: d["body"].update(hull=hull))
    p = load_problem(write_problem(tmp_path, data), check=False)
    assert p.body.hull == Hull(kind="fuselage", mesh_size=0.05, fuselage=params())

    first = fields[0]
    default = getattr(params(), first.name)
    given = list(default) if isinstance(default, tuple) else default
    p = load_problem(write_problem(tmp_path, edited(
        lambda d: d["body"].update(hull=dict(hull, **{first.name: given})))), check=False)
    assert getattr(p.body.hull.fuselage, first.name) == default

    error_of(tmp_path, edited(lambda d: d["body"].update(hull=dict(hull, **{first.name: "x"}))),
             f"body.hull.{first.name}")  # fmt: skip
    err = error_of(tmp_path, edited(lambda d: d["body"].update(hull=dict(hull, size=[1, 1, 1]))),
                   "body.hull.size")  # fmt: skip
    assert "box" in err.message
    # FuselageParams' own range checks are blamed on the key the file gives
    if "roof_z" in {f.name for f in fields} and "keel_z" in {f.name for f in fields}:
        err = error_of(tmp_path, edited(lambda d: d["body"].update(hull=dict(hull, roof_z=-9.0))),
                       "body.hull.roof_z", check=False)  # fmt: skip
        assert "keel_z" in err.message


# --------------------------------------------------------------------------- reading


def test_malformed_toml_names_line_and_column(tmp_path):
    err = error_of(tmp_path, 'name = "barge"\n[body\nmass = 1\n', "<toml>")
    assert "line 2" in err.message and "column" in err.message


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.toml"
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert info.value.field == "file" and info.value.file == str(path)
    assert "cannot read" in info.value.message


@pytest.mark.parametrize(
    "edit, field, suggestion",
    [
        (lambda d: d.update(nmae="x"), "nmae", "name"),
        (lambda d: d.update(environment={"gravty": 9.8}), "environment.gravty", "gravity"),
        (lambda d: d["body"].update(mas=1.0), "body.mas", "mass"),
        (lambda d: d["body"]["hull"].update(sise=[1, 1, 1]), "body.hull.sise", "size"),
        (lambda d: d["bag"][1].update(radus=0.2), "bag[1].radus", "radius"),
        (lambda d: d["strap"][2].update(widht=0.1), "strap[2].widht", "width"),
        (lambda d: d["body"]["hull"].update(knd="box"), "body.hull.knd", "kind"),
    ],
    ids=["top", "environment", "body", "hull", "bag", "strap", "hull-kind-misspelt"],
)
def test_unknown_key_at_every_level(tmp_path, edit, field, suggestion):
    err = error_of(tmp_path, edited(edit), field)
    assert "unknown key" in err.message and f"did you mean {suggestion!r}" in err.message


@pytest.mark.parametrize(
    "edit, field, kind",
    [
        (lambda d: d["body"]["hull"].update(radius=1.0), "body.hull.radius", "cylinder"),
        (lambda d: d["body"]["hull"].update(file="x.stl"), "body.hull.file", "mesh"),
        (lambda d: d["bag"][0].update(kind="sphere"), "bag[0].axis", "cylinder"),
    ],
    ids=["radius-on-box", "file-on-box", "axis-on-sphere-bag"],
)
def test_key_of_another_kind(tmp_path, edit, field, kind):
    err = error_of(tmp_path, edited(edit), field)
    assert kind in err.message


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d.pop("name"), "name"),
        (lambda d: d.pop("body"), "body"),
        (lambda d: d["body"].pop("mass"), "body.mass"),
        (lambda d: d["body"].pop("center_of_gravity"), "body.center_of_gravity"),
        (lambda d: d["body"].pop("hull"), "body.hull"),
        (lambda d: d["body"]["hull"].pop("kind"), "body.hull.kind"),
        (lambda d: d["body"]["hull"].pop("size"), "body.hull.size"),
        (lambda d: d["body"]["hull"].pop("mesh_size"), "body.hull.mesh_size"),
        (lambda d: d["bag"][0].pop("name"), "bag[0].name"),
        (lambda d: d["bag"][1].pop("pressure"), "bag[1].pressure"),
        (lambda d: d["bag"][1].pop("mass"), "bag[1].mass"),
        (lambda d: d["bag"][1].pop("youngs_modulus"), "bag[1].youngs_modulus"),
        (lambda d: d["bag"][0].pop("length"), "bag[0].length"),
        (lambda d: d["strap"][3].pop("width"), "strap[3].width"),
        (lambda d: d["strap"][0].pop("anchor"), "strap[0].anchor"),
    ],
)
def test_missing_required_key(tmp_path, edit, field):
    err = error_of(tmp_path, edited(edit), field)
    assert "missing" in err.message


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d.update(name=3), "name"),
        (lambda d: d.update(name="  "), "name"),
        (lambda d: d.update(environment=3), "environment"),
        (lambda d: d.update(bag={"name": "x"}), "bag"),
        (lambda d: d["body"].update(mass="100"), "body.mass"),
        (lambda d: d["body"].update(mass=True), "body.mass"),
        (lambda d: d["body"].update(mass=math.nan), "body.mass"),
        (lambda d: d["body"].update(center_of_gravity=[1.0, 2.0]), "body.center_of_gravity"),
        (lambda d: d["body"].update(center_of_gravity=[0, "a", 0]), "body.center_of_gravity[1]"),
        (lambda d: d["body"]["hull"].update(center=[0, 0, math.inf]), "body.hull.center[2]"),
        (lambda d: d["body"].update(inertia=[[1, 0, 0], [0, 1, 0]]), "body.inertia"),
        (lambda d: d["bag"][0].update(rigid=1), "bag[0].rigid"),
        (lambda d: d["bag"][0].update(gas="adiabatik"), "bag[0].gas"),
        (lambda d: d["bag"][0].update(axis=[0, 0, 0]), "bag[0].axis"),
        (lambda d: d["strap"][1].update(bag=1), "strap[1].bag"),
    ],
)
def test_wrong_type(tmp_path, edit, field):
    error_of(tmp_path, edited(edit), field)


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d["body"].update(mass=-1.0), "body.mass"),
        (lambda d: d["body"].update(mass=0), "body.mass"),
        (lambda d: d["body"]["hull"].update(size=[4, -2, 1]), "body.hull.size[1]"),
        (lambda d: d["body"]["hull"].update(mesh_size=0.0), "body.hull.mesh_size"),
        (lambda d: d["body"]["hull"].update(mesh_size=1.5), "body.hull.mesh_size"),
        (lambda d: d.update(environment={"gravity": 0.0}), "environment.gravity"),
        (lambda d: d.update(environment={"water_density": -1}), "environment.water_density"),
        (lambda d: d["bag"][0].update(radius=0.0), "bag[0].radius"),
        (lambda d: d["bag"][0].update(mass=-0.1), "bag[0].mass"),
        (lambda d: d["bag"][0].update(pressure=0.0), "bag[0].pressure"),
        (lambda d: d["bag"][1].update(pressure=-5000.0), "bag[1].pressure"),
        (lambda d: d["bag"][1].update(thickness=-0.002), "bag[1].thickness"),
        (lambda d: d["bag"][1].update(heat_capacity_ratio=1.0), "bag[1].heat_capacity_ratio"),
        (lambda d: d["strap"][0].update(width=-0.075), "strap[0].width"),
        (lambda d: d["strap"][0].update(length=0.0), "strap[0].length"),
        (lambda d: d["strap"][0].update(mass=-1.0), "strap[0].mass"),
        (lambda d: d["strap"][0].update(attach=d["strap"][0]["anchor"]), "strap[0].length"),
    ],
)
def test_negative_or_zero_quantities(tmp_path, edit, field):
    err = error_of(tmp_path, edited(edit), field)
    assert "must" in err.message or "coarser" in err.message


@pytest.mark.parametrize("nu", [0.5, -1.0, 0.7])
def test_bad_poisson_ratio(tmp_path, nu):
    err = error_of(tmp_path, edited(lambda d: d["bag"][1].update(poisson_ratio=nu)),
                   "bag[1].poisson_ratio")  # fmt: skip
    assert "(-1, 0.5)" in err.message


@pytest.mark.parametrize(
    "inertia, words",
    [
        ([[1, 0, 0], [0, 2, 0.5], [0, 0.4, 2]], "symmetric"),
        ([[1, 0, 0], [0, -2, 0], [0, 0, 2]], "positive definite"),
        ([[1, 0, 0], [0, 1, 0], [0, 0, 5]], "real body"),
    ],
)
def test_bad_inertia(tmp_path, inertia, words):
    err = error_of(tmp_path, edited(lambda d: d["body"].update(inertia=inertia)), "body.inertia")
    assert words in err.message


def test_duplicate_bag_names(tmp_path):
    err = error_of(tmp_path, edited(lambda d: d["bag"][1].update(name="port")), "bag[1].name")
    assert "duplicate" in err.message and "bag[0]" in err.message


def test_bag_name_that_cannot_be_a_file_name(tmp_path):
    error_of(tmp_path, edited(lambda d: d["bag"][1].update(name="hull")), "bag[1].name")
    error_of(tmp_path, edited(lambda d: d["bag"][1].update(name="a/b")), "bag[1].name")


def test_strap_naming_a_missing_bag(tmp_path):
    err = error_of(tmp_path, edited(lambda d: d["strap"][2].update(bag="starbord")), "strap[2].bag")
    assert "did you mean 'starboard'" in err.message


def test_unknown_hull_kind(tmp_path):
    err = error_of(tmp_path, edited(lambda d: d["body"]["hull"].update(kind="boxx")),
                   "body.hull.kind")  # fmt: skip
    assert "did you mean 'box'" in err.message


def test_unknown_bag_kind(tmp_path):
    error_of(tmp_path, edited(lambda d: d["bag"][0].update(kind="torus")), "bag[0].kind")


# --------------------------------------------------------------------------- mesh hulls


def test_mesh_hull_loads(tmp_path):
    data = _mesh_barge(tmp_path)
    data["body"]["hull"]["scale"] = 1
    p = load_problem(write_problem(tmp_path, data))
    assert p.body.hull == Hull(kind="mesh", file=(tmp_path / "hull.stl").resolve(), scale=1.0)


def test_mesh_file_missing(tmp_path):
    data = edited(lambda d: d["body"].update(hull={"kind": "mesh", "file": "absent.stl"}))
    err = error_of(tmp_path, data, "body.hull.file")
    assert "not found" in err.message


def test_mesh_file_unreadable(tmp_path):
    (tmp_path / "junk.stl").write_text("not a mesh")
    data = edited(lambda d: d["body"].update(hull={"kind": "mesh", "file": "junk.stl"}))
    error_of(tmp_path, data, "body.hull.file")


def test_mesh_hull_not_closed(tmp_path):
    err = error_of(tmp_path, _mesh_barge(tmp_path, drop_face=True), "body.hull.file")
    assert "not closed" in err.message


def test_mesh_hull_inward_normals(tmp_path):
    err = error_of(tmp_path, _mesh_barge(tmp_path, invert=True), "body.hull.file")
    assert "inward" in err.message


def test_mesh_size_not_allowed_on_a_mesh_hull(tmp_path):
    data = _mesh_barge(tmp_path)
    data["body"]["hull"]["mesh_size"] = 0.1
    error_of(tmp_path, data, "body.hull.mesh_size")


# --------------------------------------------------------------------------- physics


def test_bag_intersecting_the_hull(tmp_path):
    err = error_of(tmp_path, edited(lambda d: d["bag"][0].update(center=[0.0, -1.1, 0.0])),
                   "bag[0].center")  # fmt: skip
    assert "'port'" in err.message and "hull" in err.message and "150.0 mm" in err.message


def test_bag_intersecting_a_mesh_hull(tmp_path):
    data = _mesh_barge(tmp_path)
    data["bag"][1]["center"] = [0.0, 1.1, 0.0]
    err = error_of(tmp_path, data, "bag[1].center")
    assert "'starboard'" in err.message


def test_bag_touching_the_hull_is_fine(tmp_path):
    data = edited(lambda d: d["bag"][0].update(center=[0.0, -1.25, 0.0]))
    for s in data["strap"][:2]:
        s["attach"] = [s["anchor"][0], -1.0, 0.0]
        s["length"] = 0.05
    load_problem(write_problem(tmp_path, data))


def test_two_bags_intersecting(tmp_path):
    data = cylinder_barge()
    data["bag"][1]["center"] = [0.5, -1.4, 0.0]
    err = error_of(tmp_path, data, "bag[1].center")
    assert "'starboard'" in err.message and "'port'" in err.message


def test_strap_anchor_inside_the_hull(tmp_path):
    data = edited(lambda d: d["strap"][0].update(anchor=[-0.5, -0.9, 0.0]))
    err = error_of(tmp_path, data, "strap[0].anchor")
    assert "100.0 mm inside" in err.message
    # a few mm inside the skin is the skin
    skin = edited(lambda d: d["strap"][0].update(anchor=[-0.5, -0.997, 0]))
    load_problem(write_problem(tmp_path, skin))


def test_strap_attach_off_the_bag(tmp_path):
    data = edited(lambda d: d["strap"][1].update(attach=[0.5, -1.3, 0.0]))
    err = error_of(tmp_path, data, "strap[1].attach")
    assert "'port'" in err.message


def test_body_that_sinks(tmp_path):
    data = edited(lambda d: d["body"].update(mass=9500.0))
    err = error_of(tmp_path, data, "body.mass")
    capacity = 1025.0 * (8.0 + 2 * math.pi * 0.25**2 * 2.0)  # upper bound: inscribed meshes
    need = 9500.0 + 10.0 + 0.04
    assert "sinks" in err.message and "short by" in err.message
    short = float(err.message.split("short by ")[1].split(" kg")[0])
    assert need - capacity <= short < need - capacity + 0.02 * capacity


def test_flexible_bag_without_straps(tmp_path):
    data = edited(lambda d: d.update(strap=d["strap"][:2]))
    err = error_of(tmp_path, data, "bag[1]")
    assert "'starboard'" in err.message and "float away" in err.message


def test_errors_are_input_errors_only(tmp_path):
    """A fuzz of type swaps: every one is an InputError, never another exception."""
    rng = np.random.default_rng(7)
    junk = ["x", True, [1, 2], {"a": 1}, -1.0, math.nan, [[1]], 0]
    for _ in range(60):
        data = copy.deepcopy(cylinder_barge())
        section = [data, data["body"], data["body"]["hull"], data["bag"][0], data["strap"][0]]
        table = section[rng.integers(len(section))]
        key = list(table)[rng.integers(len(table))]
        table[key] = junk[rng.integers(len(junk))]
        try:
            load_problem(write_problem(tmp_path, data))
        except InputError:
            pass


def test_problem_dataclass_roundtrip_shape(tmp_path):
    p = load_problem(write_problem(tmp_path, cylinder_barge()))
    assert isinstance(p, Problem)
    assert p.straps_of("port") == p.straps[:2]


def test_docs_example_loads(tmp_path):
    """The example of docs/file-format.md loads; it pins the total mass, 2010.01 kg."""
    text = (REPO / "docs" / "file-format.md").read_text(encoding="utf-8")
    example = text.split("## Example")[1].split("```toml\n")[1].split("```")[0]
    p = load_problem(write_problem(tmp_path, example))
    assert p.total_mass == pytest.approx(2010.01, abs=1e-9)
    assert p.bags[1].rigid and p.straps[0].length == pytest.approx(0.05, abs=1e-12)


# --------------------------------------------------------------------------- docs in sync

_TABLE_BEGIN = "<!-- fuselage-keys:begin"
_TABLE_END = "<!-- fuselage-keys:end -->"


FLAGS = {"tip_fence"}  # 0 / 1 switches among the FuselageParams fields


def fuselage_keys_table() -> str:
    """The markdown table of the fuselage keys in docs/file-format.md, from FuselageParams.

    Regenerate after a change of FuselageParams:
        python tests/test_model_problem_file.py > table.md   (then paste it in)
    """
    notes = {}
    group = ""
    for line in inspect.getsource(fuselage.FuselageParams).splitlines():
        heading = re.match(r"\s+# (.*)", line)
        if heading:
            group = heading.group(1).split(" (")[0]
        field = re.match(r"\s+(\w+): \w+ = [^#]*(?:#\s*(.*))?$", line)
        if field:
            notes[field.group(1)] = (group, (field.group(2) or "").strip())
    rows = ["| key | default | unit | part | note |", "|---|---|---|---|---|"]
    for f in dataclasses.fields(fuselage.FuselageParams):
        unit = "degree" if f.name.endswith("_deg") else "" if f.name in FLAGS else "m"
        group, note = notes.get(f.name, ("", ""))
        note = note.replace("|", "\\|")  # a literal |y| inside a table cell
        rows.append(f"| `{f.name}` | {f.default!r} | {unit} | {group} | {note} |")
    return "\n".join(rows)


def test_docs_list_every_fuselage_key_with_its_default():
    text = (REPO / "docs" / "file-format.md").read_text(encoding="utf-8")
    table = text.split(_TABLE_BEGIN)[1].split("-->", 1)[1].split(_TABLE_END)[0].strip()
    documented = [tuple(c.strip() for c in row.split("|")[1:3]) for row in table.splitlines()[2:]]
    expected = [(f"`{f.name}`", repr(f.default)) for f in dataclasses.fields(FuselageParams)]
    assert documented == expected, "regenerate the table: python tests/test_model_problem_file.py"


if __name__ == "__main__":
    print(fuselage_keys_table())
