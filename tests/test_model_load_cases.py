"""Load cases of the model: failed bags, per-bag pressure, openings, reserve buoyancy.

A failed bag (Problem.with_failed) is, by construction, the same problem as the file
with that bag and its straps deleted and their masses put into the body at the bag's
centre; the tests compare the two through the methods' public solve_curve, the second
written by hand here with the combined centre of gravity computed independently.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from scipy.optimize import brentq

from eqsolve.errors import InputError
from eqsolve.geometry import bag_mesh
from eqsolve.methods.registry import solve_curve
from eqsolve.model.buoyancy import design_volumes, reserve_buoyancy
from eqsolve.model.checks import check_physics
from eqsolve.model.loader import load_problem
from generic import BARGE, BUNDLED


# --------------------------------------------------------------------------- helpers


def _blocks(text):
    """The file split before every array-of-tables header: [preamble, '[[bag]]...', ...]."""
    parts = text.split("\n[[")
    return [parts[0]] + ["[[" + p for p in parts[1:]]


def without_bag(text, name, mass, cg):
    """`text` with bag `name` and its straps deleted and [body] mass and CG replaced."""
    kept = []
    for block in _blocks(text):
        data = tomllib.loads(block) if block.startswith("[[") else {}
        if block.startswith("[[bag]]") and data["bag"][0]["name"] == name:
            continue
        if block.startswith("[[strap]]") and data["strap"][0]["bag"] == name:
            continue
        kept.append(block)
    head = kept[0]
    body = tomllib.loads(text)["body"]
    head = head.replace(f"mass = {body['mass']}", f"mass = {mass!r}", 1)
    cg_line = next(ln for ln in head.splitlines() if ln.startswith("center_of_gravity"))
    head = head.replace(cg_line, f"center_of_gravity = [{cg[0]!r}, {cg[1]!r}, {cg[2]!r}]", 1)
    out = "\n".join([head] + kept[1:])
    assert tomllib.loads(out)["body"]["mass"] == mass  # the replacement took
    return out


def combined_mass(text, name):
    """Body mass and CG with bag `name` and its straps' masses at the bag's centre,
    from the file's own numbers."""
    data = tomllib.loads(text)
    bag = next(b for b in data["bag"] if b["name"] == name)
    extra = bag["mass"] + sum(s.get("mass", 0.0) for s in data["strap"] if s["bag"] == name)
    m0, g0 = data["body"]["mass"], np.array(data["body"]["center_of_gravity"])
    mass = m0 + extra
    return mass, tuple(float(c) for c in (m0 * g0 + extra * np.array(bag["center"])) / mass)


def moments(outcome):
    return np.array([s.record["righting_moment_Nm"] for s in outcome.states])


def assert_same_curve(a, b, rtol):
    Ma, Mb = moments(a), moments(b)
    assert all(s.record["converged"] for s in a.states + b.states)
    scale = np.abs(Ma).max()
    assert np.abs(Ma - Mb).max() <= rtol * scale, (Ma, Mb)
    for sa, sb in zip(a.states, b.states):
        assert sa.record["heel_deg"] == sb.record["heel_deg"]
        assert sa.record["trim_deg"] == pytest.approx(sb.record["trim_deg"], abs=1e3 * rtol)
        assert sa.record["cg_height_m"] == pytest.approx(sb.record["cg_height_m"], abs=rtol)


# --------------------------------------------------------------------------- failed bags


def test_failed_bag_keeps_total_mass_and_moves_it_to_the_bag_center():
    text = BUNDLED.read_text(encoding="utf-8")
    p = load_problem(BUNDLED)
    f = p.with_failed(["rear_port"])
    assert [b.name for b in f.bags] == ["front_port", "front_starboard", "rear_starboard"]
    assert all(s.bag != "rear_port" for s in f.straps) and len(f.straps) == 12
    assert [x.name for x in f.failed] == ["rear_port"]
    assert f.failed[0].point_mass == pytest.approx(0.71 + 4 * 0.003, rel=1e-15)
    assert f.total_mass == pytest.approx(p.total_mass, rel=1e-15)
    mass, cg = combined_mass(text, "rear_port")
    assert f.body.mass == pytest.approx(mass, rel=1e-15)
    np.testing.assert_allclose(f.body.center_of_gravity, cg, rtol=0, atol=1e-15)
    assert p.with_failed([]) is p


def test_failed_bag_drainage_equals_the_file_without_it(tmp_path):
    """Bundled model, rear port bag failed: the drainage curve equals that of the file
    with the bag and its straps deleted and their masses in [body] (to 1e-9 of max |M|)."""
    text = BUNDLED.read_text(encoding="utf-8")
    mass, cg = combined_mass(text, "rear_port")
    hand = tmp_path / "no_rear_port.toml"
    hand.write_text(without_bag(text, "rear_port", mass, cg), encoding="utf-8")
    heels = [-30.0, 0.0, 30.0]
    failed = load_problem(BUNDLED).with_failed(["rear_port"])
    check_physics(failed)
    a = solve_curve(failed, heels, "drainage")
    b = solve_curve(load_problem(hand), heels, "drainage")
    assert_same_curve(a, b, 1e-9)
    # and the failure matters: upright, the intact model is nearly balanced (its CG is
    # 2.1 mm off the centre plane), the failed one heels hard toward the failed bag
    intact = moments(solve_curve(load_problem(BUNDLED), [0.0], "drainage"))[0]
    assert moments(a)[1] < -10 * abs(intact)


@pytest.mark.slow
def test_failed_bag_nlp_flexible_equals_the_file_without_it(tmp_path):
    """The same on a small flexible problem (the two-sphere barge, straps given a mass):
    nlp with flexible bags, to 1e-6 of max |M|."""
    text = BARGE.read_text(encoding="utf-8").replace(
        "thickness = 0.002\n", "thickness = 0.002\nmass = 0.02\n"
    )
    source = tmp_path / "barge.toml"
    source.write_text(text, encoding="utf-8")
    mass, cg = combined_mass(text, "port")
    hand = tmp_path / "no_port.toml"
    hand.write_text(without_bag(text, "port", mass, cg), encoding="utf-8")
    heels = [-10.0, 0.0, 10.0]
    failed = load_problem(source).with_failed(["port"])
    a = solve_curve(failed, heels, "nlp")
    b = solve_curve(load_problem(hand), heels, "nlp")
    assert_same_curve(a, b, 1e-6)


# Box barge with two equal rigid side bags, fully immersed beside the hull: the hull is
# wall-sided over the heels that matter, so its heeled centre of buoyancy is exact
# (below), and an immersed rigid bag gives a fixed buoyancy at its volume centroid.
BARGE_L, BARGE_B, BARGE_D = 4.0, 2.0, 1.0
RHO = 1025.0


def _side_bag(name, y):
    return f"""
[[bag]]
name = "{name}"
kind = "cylinder"
center = [0.0, {y}, -0.33]
axis = [1.0, 0.0, 0.0]
radius = 0.12
length = 3.0
pressure = 20000.0
mass = 15.0
rigid = true
mesh_size = 0.04
"""


SIDE_BAGS = f"""\
name = "box barge, two immersed side bags"

[environment]
water_density = {RHO}

[body]
mass = 4000.0
center_of_gravity = [0.0, 0.0, 0.05]

[body.hull]
kind = "box"
center = [0.0, 0.0, 0.0]
size = [{BARGE_L}, {BARGE_B}, {BARGE_D}]
mesh_size = 0.25
""" + _side_bag("port", -1.2) + _side_bag("starboard", 1.2)


def _volume_and_centroid(mesh):
    """Enclosed volume and volume centroid of a closed outward mesh (divergence theorem:
    tetrahedra from the origin)."""
    t = mesh.vertices[mesh.faces]
    v6 = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2]))
    return v6.sum() / 6.0, (v6[:, None] * t.sum(axis=1)).sum(axis=0) / (4.0 * v6.sum())


def _mass_centroid(mesh):
    """Centroid of a bag's mass spread uniformly over its surface and lumped on the nodes
    (a third of each triangle's area to each of its corners)."""
    t = mesh.vertices[mesh.faces]
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    w = np.zeros(len(mesh.vertices))
    for k in range(3):
        np.add.at(w, mesh.faces[:, k], area / 3.0)
    return w @ mesh.vertices / w.sum()


def analytic_failed_heel(problem_intact, failed_name):
    """Equilibrium heel (deg) of the barge with one side bag failed, exactly.

    Rigid body, heel phi, t = tan(phi); world lateral lever of a body point p is
    p_y cos(phi) - p_z sin(phi) (heel a rotation about +x lowering port). Moment balance
    about the world x axis divided by cos(phi):
        rho V_h (y_B - z_B t) + rho V_b (c_y - c_z t) = M (G_y - G_z t)
    with V_b, c the intact bag's volume and centroid, V_h = M / rho - V_b the hull's
    share and, for the wall-sided box of beam B and centreline draft T = V_h / (L B)
    (Principles of Naval Architecture, Vol. I, ch. II, the wall-sided formula; the
    same balance gives Rawson & Tupper's tan(phi) = w d / (Delta GM) for an
    off-centre weight at small heel, Basic Ship Theory, ch. 4):
        y_B = -B^2 t / (12 T),   z_B = keel + T / 2 + B^2 t^2 / (24 T).
    G: body, failed bag's mass at its centre, intact bag's mass at its nodes' centroid.
    """
    bags = {b.name: b for b in problem_intact.bags}
    failed = bags.pop(failed_name)
    (intact,) = bags.values()
    mesh = bag_mesh(intact)
    Vb, c = _volume_and_centroid(mesh)
    body = problem_intact.body
    M = body.mass + failed.mass + intact.mass
    G = (body.mass * np.array(body.center_of_gravity) + failed.mass * np.array(failed.center)
         + intact.mass * _mass_centroid(mesh)) / M  # fmt: skip
    Vh = M / RHO - Vb
    T = Vh / (BARGE_L * BARGE_B)
    keel = -BARGE_D / 2

    def balance(phi):
        t = math.tan(phi)
        yB = -(BARGE_B**2) * t / (12 * T)
        zB = keel + T / 2 + BARGE_B**2 * t * t / (24 * T)
        return RHO * Vh * (yB - zB * t) + RHO * Vb * (c[1] - c[2] * t) - M * (G[1] - G[2] * t)

    phi = brentq(balance, math.radians(-25.0), math.radians(25.0), xtol=1e-15)
    # the wall-sided formula holds: neither deck edge immerses nor bilge emerges, and
    # the intact bag stays under the water (checked at the root)
    assert abs(math.tan(phi)) * BARGE_B / 2 < min(T, BARGE_D - T)
    return math.degrees(phi)


def test_symmetric_barge_with_one_bag_failed_lists_toward_it_to_the_analytic_heel(tmp_path):
    path = tmp_path / "side_bags.toml"
    path.write_text(SIDE_BAGS, encoding="utf-8")
    intact = load_problem(path)
    phi = analytic_failed_heel(intact, "port")
    assert 3.0 < phi < 15.0  # lists toward the failed port bag (positive heel lowers port)
    failed = intact.with_failed(["port"])
    check_physics(failed)
    out = solve_curve(failed, [phi - 1.0, phi, phi + 1.0], "drainage")
    lo, mid, hi = moments(out)
    assert lo < 0 < hi  # M crosses zero upward: a stable equilibrium
    slope = (hi - lo) / math.radians(2.0)
    assert abs(mid / slope) < math.radians(1e-5)  # the heel found, within 1e-5 deg
    assert all(abs(s.record["trim_deg"]) < 1e-6 for s in out.states)  # symmetric fore and aft
    (bag,) = out.states[1].record["bags"]  # the analytic balance assumed it fully immersed
    assert bag["submerged_volume_m3"] == pytest.approx(bag["design_volume_m3"], rel=1e-12)
    # the intact barge floats upright: M(0) = 0 by symmetry
    upright = moments(solve_curve(intact, [0.0], "drainage"))[0]
    assert abs(upright) < 1e-9 * abs(slope)


def test_failed_bag_errors_name_the_option(tmp_path):
    p = load_problem(BUNDLED)
    with pytest.raises(InputError) as info:
        p.with_failed(["rear_prot"])
    assert (info.value.file, info.value.field) == ("command line", "--failed")
    assert "rear_prot" in info.value.message and "rear_port" in info.value.message
    with pytest.raises(InputError) as info:
        p.with_failed(["rear_port"]).with_failed(["rear_port"])
    assert info.value.field == "--failed" and "has failed" in info.value.message
    with pytest.raises(InputError) as info:
        p.with_failed(["x"], source="failed", field="failed")
    assert (info.value.file, info.value.field) == ("failed", "failed")


def test_every_bag_failed_and_the_hull_sinks_names_failed(tmp_path):
    """The side-bag barge's hull alone displaces at most rho L B D = 8200 kg, its bags
    another 278 kg: 4030 kg float on the hull alone, 8330 kg only with the bags."""
    path = tmp_path / "heavy.toml"
    path.write_text(SIDE_BAGS.replace("mass = 4000.0", "mass = 8300.0"), encoding="utf-8")
    heavy = load_problem(path)  # intact: hull and bags carry it
    with pytest.raises(InputError) as info:
        check_physics(heavy.with_failed(["port", "starboard"]))
    assert (info.value.file, info.value.field) == ("command line", "--failed")
    assert "sinks" in info.value.message
    light = tmp_path / "light.toml"
    light.write_text(SIDE_BAGS, encoding="utf-8")
    check_physics(load_problem(light).with_failed(["port", "starboard"]))  # floats on its hull


# --------------------------------------------------------------------------- pressure


def test_per_bag_pressure_and_its_errors():
    p = load_problem(BUNDLED)
    q = p.with_pressure({"front_port": 30000.0})
    assert [b.pressure for b in q.bags] == [30000.0, 20000.0, 20000.0, 20000.0]
    assert [b.pressure for b in p.with_pressure(15000).bags] == [15000.0] * 4
    for bad, word in [({"front_prot": 1e4}, "front_prot"), ({"front_port": 0.0}, "> 0"),
                      ({"front_port": math.inf}, "finite"), (-5.0, "> 0"),
                      ({"front_port": "high"}, "finite")]:  # fmt: skip
        with pytest.raises(InputError) as info:
            p.with_pressure(bad)
        assert (info.value.file, info.value.field) == ("command line", "--pressure")
        assert word in info.value.message
    with pytest.raises(InputError) as info:
        p.with_failed(["rear_port"]).with_pressure({"rear_port": 1e4})
    assert "has failed" in info.value.message


# --------------------------------------------------------------------------- openings


def _with_openings(tmp_path, tables):
    path = tmp_path / "openings.toml"
    path.write_text(SIDE_BAGS + tables, encoding="utf-8")
    return path


def test_openings_load_in_file_order(tmp_path):
    p = load_problem(_with_openings(tmp_path, """
[[opening]]
name = "door"
position = [0.5, -1.0, 0.3]

[[opening]]
name = "intake"
position = [-1, 0, 0.5]
"""))
    assert [(o.name, o.position) for o in p.openings] == [
        ("door", (0.5, -1.0, 0.3)), ("intake", (-1.0, 0.0, 0.5))]
    bundled = load_problem(BUNDLED)
    names = [o.name for o in bundled.openings]
    assert names == ["cabin_door_port", "cabin_door_starboard"]
    port, stbd = (np.array(o.position) for o in bundled.openings)
    np.testing.assert_array_equal(port * [1, -1, 1], stbd)  # mirror images
    assert p.with_failed(["port"]).openings == p.openings


@pytest.mark.parametrize("tables, field, word", [
    ('[[opening]]\nname = "door"\n', "opening[0].position", "required"),
    ('[[opening]]\nposition = [0, 0, 0]\n', "opening[0].name", "required"),
    ('[[opening]]\nname = "a"\nposition = [0, 0]\n', "opening[0].position", "3 numbers"),
    ('[[opening]]\nname = "a"\nposition = [0, 0, 0]\nheight = 1\n', "opening[0].height",
     "unknown key"),
    ('[[opening]]\nname = "a"\nposition = [0, 0, 0]\n[[opening]]\nname = "a"\n'
     'position = [1, 0, 0]\n', "opening[1].name", "duplicate"),
    ('opening = 3\n', "opening", "array of tables"),
])  # fmt: skip
def test_bad_openings_name_the_field(tmp_path, tables, field, word):
    text = SIDE_BAGS.replace('name = "box barge', tables + 'name = "box barge') \
        if tables.startswith("opening =") else SIDE_BAGS + "\n" + tables
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert info.value.field == field and word in info.value.message


# --------------------------------------------------------------------------- reserve buoyancy


def test_reserve_buoyancy_by_hand_on_the_barge(tmp_path):
    """rho * (volume of the intact bags' meshes) / total mass - 1, with the meshed
    volume of each cylinder bag summed by hand over its triangles."""
    path = tmp_path / "side_bags.toml"
    path.write_text(SIDE_BAGS, encoding="utf-8")
    p = load_problem(path)
    V = [_volume_and_centroid(bag_mesh(b))[0] for b in p.bags]
    exact = math.pi * 0.12**2 * 3.0
    assert V[0] == pytest.approx(exact, rel=2e-2) and V[0] < exact  # inscribed mesh
    total = 4000.0 + 2 * 15.0
    assert p.total_mass == total
    assert reserve_buoyancy(p) == pytest.approx(RHO * (V[0] + V[1]) / total - 1.0, rel=1e-14)
    failed = p.with_failed(["port"])
    assert reserve_buoyancy(failed) == pytest.approx(RHO * V[1] / total - 1.0, rel=1e-14)
    assert design_volumes(failed) == {"starboard": pytest.approx(V[1], rel=1e-14)}


def test_reserve_buoyancy_uses_the_reported_design_volume():
    """The design volume is the value the results report (design_volume_m3)."""
    p = load_problem(BUNDLED)
    rec = solve_curve(p, [0.0], "drainage").states[0].record
    reported = sum(b["design_volume_m3"] for b in rec["bags"])
    assert reserve_buoyancy(p) == pytest.approx(1000.0 * reported / p.total_mass - 1, rel=1e-13)
