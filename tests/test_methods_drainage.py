"""The drainage (rigid, free-trim) method against exact stability curves."""

import numpy as np
import pytest
import shapely.affinity
import shapely.geometry
import trimesh
from scipy.optimize import brentq, fsolve

from eqsolve.methods import drainage
from eqsolve.geometry.mesh import TriMesh
from eqsolve.model.problem import Body, Environment, Hull, Problem
from eqsolve.physics.system import System

RHO, G_ACC = 1025.0, 9.80665


def hull_only(mesh: TriMesh, mass, cg):
    """A Problem and System of a bare rigid hull (no bags), built from a given mesh."""
    prob = Problem(
        name="hull", environment=Environment(RHO, G_ACC, 101325.0),
        body=Body(mass=mass, center_of_gravity=tuple(cg), hull=Hull(kind="mesh")),
    )
    cg = np.asarray(cg, float)
    return prob, System(prob, mesh, (), mass, cg, cg)


def box_mesh(L, B, D):
    b = trimesh.creation.box(extents=[L, B, D])
    return TriMesh(np.asarray(b.vertices), np.asarray(b.faces))


def gz_curve(prob, system, heels):
    curve = drainage.solve_curve(prob, heels, {}, system=system)
    return np.array([s.record["gz_m"] for s in curve.states]), curve


def test_wall_sided_box_formula():
    """GZ = sin(phi) (GM + BM tan^2(phi) / 2) while the section stays wall-sided
    (Principles of Naval Architecture, Vol. I, ch. II, the wall-sided formula)."""
    L, B, D, T, KG = 10.0, 4.0, 3.0, 1.2, 1.4
    mesh = box_mesh(L, B, D)  # centred: keel at z = -1.5
    prob, system = hull_only(mesh, RHO * L * B * T, (0.0, 0.0, KG - D / 2))
    BM = B**2 / (12 * T)
    GM = T / 2 + BM - KG
    # Deck edge immerses at tan(phi) = (D - T) / (B / 2) -> 36.9 deg; bilge at T/(B/2) -> 31 deg.
    heels = [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
    gz, curve = gz_curve(prob, system, heels)
    phi = np.radians(heels)
    exact = np.sin(phi) * (GM + BM * np.tan(phi) ** 2 / 2)
    np.testing.assert_allclose(gz, exact, rtol=1e-9, atol=1e-12)
    assert curve.gm0_waterplane_m == pytest.approx(GM, rel=1e-12)
    for s in curve.states:
        assert s.record["trim_deg"] == pytest.approx(0.0, abs=1e-9)
        assert abs(s.record["residuals"]["vertical_force_N"]) < 1e-6 * prob.weight


def polygon_gz(section, area, zg, phi):
    """GZ of a prismatic section heeled by phi, by exact 2-D polygon clipping (shapely):
    the waterline height is found so that the wet area equals `area`."""
    rot = shapely.affinity.rotate(section, np.degrees(phi), origin=(0.0, zg), use_radians=False)
    x0, y0, x1, y1 = rot.bounds

    def wet(level):
        water = shapely.geometry.box(x0 - 1, y0 - 1, x1 + 1, level)
        return rot.intersection(water)

    level = brentq(lambda z: wet(z).area - area, y0, y1, xtol=1e-14)
    c = wet(level).centroid
    return 0.0 - c.x  # y_G = 0 after rotation about (0, zg); GZ = y_G - y_B


def test_box_past_deck_edge_against_polygon_clip():
    """Past deck-edge immersion the wall-sided formula fails; the reference is the
    exact clip of the heeled rectangle (a prism: trim stays 0)."""
    L, B, D, T, KG = 10.0, 4.0, 3.0, 1.2, 1.4
    mesh = box_mesh(L, B, D)
    zg = KG - D / 2
    prob, system = hull_only(mesh, RHO * L * B * T, (0.0, 0.0, zg))
    heels = [40.0, 50.0, 60.0, 75.0, 90.0, 120.0, 150.0, 180.0]
    gz, _ = gz_curve(prob, system, heels)
    # 2-D section in (y, z); shapely rotates counter-clockwise: +phi lowers -y.
    section = shapely.geometry.box(-B / 2, -D / 2, B / 2, D / 2)
    ref = [polygon_gz(section, B * T, zg, np.radians(h)) for h in heels]
    np.testing.assert_allclose(gz, ref, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("segments", [64])
def test_faceted_cylinder_against_polygon_and_circle(segments):
    """A cylinder lying along x: B moves on a circle about the axis, so
    GZ = (Z_C - Z_G) sin(phi) at every heel for the exact circle; the faceted hull
    is checked exactly against the clip of its own polygon, and within the faceting
    error against the circle formula."""
    R, L = 1.0, 6.0
    cyl = trimesh.creation.cylinder(radius=R, height=L, sections=segments)
    cyl.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    mesh = TriMesh(np.asarray(cyl.vertices), np.asarray(cyl.faces))
    zg = -0.3
    area = 0.4 * np.pi * R**2
    prob, system = hull_only(mesh, RHO * L * area, (0.0, 0.0, zg))
    heels = [0.0, 20.0, 45.0, 90.0, 135.0]
    gz, _ = gz_curve(prob, system, heels)
    verts = np.asarray(cyl.vertices)
    ring = verts[np.isclose(verts[:, 0], verts[:, 0].max())][:, 1:]
    ring = ring[np.linalg.norm(ring, axis=1) > 0.5 * R]  # drop the end cap's centre vertex
    ang = np.arctan2(ring[:, 1], ring[:, 0])
    section = shapely.geometry.Polygon(ring[np.argsort(ang)])
    ref = [polygon_gz(section, area, zg, np.radians(h)) for h in heels]
    np.testing.assert_allclose(gz, ref, rtol=1e-8, atol=1e-10)
    circle = (0.0 - zg) * np.sin(np.radians(heels))
    np.testing.assert_allclose(gz, circle, atol=2e-3 * R)


def test_sphere_gz_circle_converges_second_order():
    """A sphere: GZ = (Z_C - Z_G) sin(phi) exactly for the smooth surface; the faceted
    icosphere's error falls like h^2 (h ~ edge length, halved per subdivision); the
    icosphere's uneven faceting makes the step-to-step rates noisy (1.4, 2.3, 1.7), so
    the fitted slope over four levels is checked (observed 1.8)."""
    R, zg = 1.0, -0.25
    heels = [15.0, 40.0, 70.0]
    errors = []
    for sub in (2, 3, 4, 5):
        s = trimesh.creation.icosphere(subdivisions=sub, radius=R)
        mesh = TriMesh(np.asarray(s.vertices), np.asarray(s.faces))
        prob, system = hull_only(mesh, RHO * 0.5 * 4 / 3 * np.pi * R**3, (0.0, 0.0, zg))
        gz, _ = gz_curve(prob, system, heels)
        errors.append(np.abs(gz - (-zg) * np.sin(np.radians(heels))).max())
    # Least-squares slope of log2(error) against the subdivision level (h halves each).
    rate = -np.polyfit(np.arange(len(errors)), np.log2(errors), 1)[0]
    assert errors[-1] < 2e-5
    assert rate > 1.6, (errors, rate)


def test_free_trim_asymmetric_hull_against_independent_solve():
    """An asymmetric hull (a wedge-ended barge) with an offset CG: the heave/trim found
    by drainage equals an independent 2-D root solve of (rho g V = W, x_B = x_G) using
    trimesh's capped plane slicing for the buoyancy."""
    pts = np.array([[0, -1, -0.5], [0, 1, -0.5], [0, -1, 0.6], [0, 1, 0.6],
                    [5, -1.2, -0.6], [5, 1.2, -0.6], [5, -1.2, 0.7], [5, 1.2, 0.7],
                    [7, -0.4, 0.2], [7, 0.4, 0.2], [7, -0.6, 0.8], [7, 0.6, 0.8]], float)
    tm = trimesh.convex.convex_hull(pts)
    mesh = TriMesh(np.asarray(tm.vertices), np.asarray(tm.faces))
    cg = np.array([3.0, 0.05, 0.1])
    mass = 0.35 * tm.volume * RHO
    prob, system = hull_only(mesh, mass, cg)
    heel = np.radians(25.0)
    curve = drainage.solve_curve(prob, [25.0], {}, system=system)
    rec = curve.states[0].record

    def residual(v):
        h, trim = v
        from eqsolve.physics.pose import body_to_world

        m = trimesh.Trimesh(body_to_world(tm.vertices, heel, trim, h, cg), tm.faces)
        wet = m.slice_plane([0, 0, 0], [0, 0, -1], cap=True)
        tri = wet.triangles
        vol6 = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2]))
        V = vol6.sum() / 6
        xb = (vol6 * tri.sum(axis=1)[:, 0] / 4).sum() / 6 / V
        return [RHO * V / mass - 1.0, xb - 0.0]

    h, trim = fsolve(residual, [rec["cg_height_m"] + 0.01, np.radians(rec["trim_deg"]) + 0.01],
                     xtol=1e-13)
    assert rec["cg_height_m"] == pytest.approx(h, abs=1e-8)
    assert np.radians(rec["trim_deg"]) == pytest.approx(trim, abs=1e-8)
    assert abs(rec["trim_deg"]) > 0.2  # the hull really trims


def test_curve_is_continuous_and_reported_ascending():
    L, B, D, T, KG = 10.0, 4.0, 3.0, 1.2, 1.4
    prob, system = hull_only(box_mesh(L, B, D), RHO * L * B * T, (0.0, 0.0, KG - D / 2))
    heels = [-30.0, -10.0, 0.0, 10.0, 30.0]
    gz, curve = gz_curve(prob, system, heels)
    assert [s.record["heel_deg"] for s in curve.states] == heels
    np.testing.assert_allclose(gz, -gz[::-1], atol=1e-10)  # symmetric hull: odd curve
