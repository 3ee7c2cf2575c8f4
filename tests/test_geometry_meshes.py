"""Geometry: meshes closed and outward, faceting converges at the expected rate,
implicits are signed distances where they should be, the bundled model floats.

Exact formulas used (cited where used):
- cylinder: V = pi r^2 L; a prism on the regular n-gon inscribed in the circle
  has V_n = (n/2) r^2 sin(2 pi / n) L, with V - V_n ~ (2 pi^3 / 3) r^2 L / n^2 = O(h^2).
  The barrel rings are staggered by half a step, so the mesh encloses more than
  the n-gon prism and less than the 2n-gon prism: V_n < V_mesh < V_2n.
- sphere: V = 4/3 pi r^3; an inscribed polyhedron with edges h has V - V_h = O(h^2)
- box: V = a b c (exact for any grid)
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import time

import casadi as ca
import numpy as np
import pytest
import trimesh
from scipy.optimize import fsolve

from eqsolve.geometry import (
    BAG_KINDS,
    FuselageParams,
    bag_mesh,
    hull_implicit,
    hull_kind,
    hull_mesh,
    hull_phi_numpy,
    strap_attach_nodes,
)
from eqsolve.geometry.hulls import fuselage
from eqsolve.geometry.hulls.fuselage import fuselage_phi_numpy
from eqsolve.geometry.sdf import blend_width, smooth_abs
from eqsolve.model.loader import load_problem
from eqsolve.model.problem import Bag, Hull
from eqsolve.physics.pose import body_to_world
from generic import BUNDLED, REPO, bundled_problem

NO_FENCE = REPO / "problems" / "variants" / "ac313_1to5_no_fence.toml"  # the earlier bundled layout


def _tm(mesh):
    return trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)


def _closed_outward(mesh):
    t = _tm(mesh)
    assert t.is_watertight, "mesh is not closed"
    assert t.is_winding_consistent, "faces are not consistently wound"
    assert t.volume > 0, "normals point inwards"
    return t


def _quality(mesh):
    """4 sqrt(3) A / (sum of squared edges): 1 for an equilateral triangle."""
    q = mesh.triangles
    a = 0.5 * np.linalg.norm(np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]), axis=1)
    l2 = sum(((q[:, (i + 1) % 3] - q[:, i]) ** 2).sum(1) for i in range(3))
    return 4 * math.sqrt(3) * a / l2


def _bag(**kw):
    base = dict(
        name="b", kind="cylinder", center=(0.6, -0.34, 0.05), axis=(1.0, 0.0, 0.0),
        radius=0.125, length=0.494, pressure=2e4, mass=0.71, mesh_size=0.04,
    )  # fmt: skip
    base.update(kw)
    return Bag(**base)


HULLS = {
    "box": Hull(kind="box", center=(1.0, 0.0, 0.2), size=(2.0, 0.8, 0.5), mesh_size=0.1),
    "cylinder": Hull(
        kind="cylinder", center=(0.0, 0.1, 0.0), axis=(0.0, 0.6, 0.8), radius=0.4, length=1.5,
        mesh_size=0.08,
    ),
    "sphere": Hull(kind="sphere", center=(0.2, -0.1, 0.3), radius=0.5, mesh_size=0.08),
    "fuselage": Hull(kind="fuselage", mesh_size=0.05, fuselage=FuselageParams()),
}


# --- meshes: closed, outward, exact volumes -------------------------------------


@pytest.mark.parametrize("kind", sorted(HULLS))
def test_hull_mesh_closed_and_outward(kind):
    _closed_outward(hull_mesh(HULLS[kind]))


@pytest.mark.parametrize("kind", ["cylinder", "sphere"])
def test_bag_mesh_closed_outward_well_shaped(kind):
    m = bag_mesh(_bag(kind=kind))
    _closed_outward(m)
    # membrane elements: no slivers (structured rings / geodesic sphere)
    assert _quality(m).min() > 0.5


@pytest.mark.parametrize("kind", sorted(HULLS))
def test_hull_triangle_estimate_matches_the_mesh(kind):
    """The estimate the work caps use (before meshing) is the mesh's count: the closed
    forms of the primitive meshers to 1 %; the fuselage's area rule from above, within
    a factor 1.5 (docs/robustness.md)."""
    hull = HULLS[kind]
    triangles, cells = hull_kind(hull).estimate(hull)
    n = len(hull_mesh(hull).faces)
    if kind == "fuselage":
        assert n <= triangles <= 1.5 * n
        nx, ny, nz = hull.fuselage.grid_shape(hull.mesh_size)
        assert cells == (nx - 1) * (ny - 1) * (nz - 1) > 0
    else:
        assert abs(triangles - n) <= 0.01 * n and cells == 0.0


@pytest.mark.parametrize("kind, h", [("cylinder", 0.04), ("cylinder", 0.013), ("sphere", 0.04),
                                     ("sphere", 0.011)])  # fmt: skip
def test_bag_triangle_estimate_matches_the_mesh(kind, h):
    bag = _bag(kind=kind, mesh_size=h)
    n = len(bag_mesh(bag).faces)
    assert abs(BAG_KINDS[kind].estimate(bag) - n) <= 0.01 * n


def test_fuselage_bounds_hold_every_part():
    """A part moved beyond the bundled extremes (a wing below the keel) stays inside
    the meshing box, so the mesh still closes."""
    p = FuselageParams(wing_bottom_z=-0.3, wing_top_z=-0.1)
    lo, hi = p.bounds()
    assert lo[2] <= -0.3 - 0.05 + 1e-12
    _closed_outward(hull_mesh(Hull(kind="fuselage", mesh_size=0.05, fuselage=p)))


def test_box_volume_exact():
    h = HULLS["box"]
    assert _tm(hull_mesh(h)).volume == pytest.approx(2.0 * 0.8 * 0.5, rel=1e-12)


def test_cylinder_volume_converges_at_second_order():
    """V_n < V_mesh < V_2n (prisms on inscribed n-gons); V - V_mesh = O(h^2), slope 2."""
    r, L = 0.4, 1.3
    hs, errs = [], []
    for n in (16, 32, 64, 128):
        h = 2 * math.pi * r / n * (1 + 1e-9)
        m = hull_mesh(Hull(kind="cylinder", center=(0, 0, 0), axis=(1, 0, 0), radius=r,
                           length=L, mesh_size=h))  # fmt: skip
        v = _tm(m).volume
        prism = lambda k: 0.5 * k * r * r * math.sin(2 * math.pi / k) * L  # noqa: E731
        assert prism(n) < v < prism(2 * n)
        hs.append(h)
        errs.append(math.pi * r * r * L - v)
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 1.95 < slope < 2.05


def test_sphere_volume_converges_at_second_order():
    """V = 4/3 pi r^3; inscribed geodesic polyhedron: error O(h^2), fitted slope 2."""
    r = 0.5
    hs, errs = [], []
    for freq in (4, 8, 16, 32):
        h = 1.1 * r / freq * (1 + 1e-9)
        m = hull_mesh(Hull(kind="sphere", center=(0, 0, 0), radius=r, mesh_size=h))
        t = _closed_outward(m)
        hs.append(float(t.edges_unique_length.mean()))
        errs.append(4 / 3 * math.pi * r**3 - t.volume)
    assert min(errs) > 0  # inscribed
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 1.9 < slope < 2.1


def test_mesh_edge_lengths_follow_mesh_size():
    for kind in ("box", "cylinder", "sphere"):
        h = HULLS[kind].mesh_size
        e = _tm(hull_mesh(HULLS[kind])).edges_unique_length
        assert 0.6 * h < e.mean() < 1.3 * h, kind


def test_paper_bag_volume():
    """0.494 m x 0.25 m cylinder: pi 0.125^2 0.494 = 0.02425 m^3 (paper: 0.0242)."""
    v = _tm(bag_mesh(_bag())).volume
    assert v == pytest.approx(0.0242, rel=0.015)
    assert v < math.pi * 0.125**2 * 0.494  # inscribed


def test_impossible_parameters_raise():
    with pytest.raises(ValueError):
        hull_mesh(Hull(kind="sphere", center=(0, 0, 0), radius=-1.0, mesh_size=0.1))
    with pytest.raises(ValueError):
        hull_mesh(Hull(kind="cylinder", center=(0, 0, 0), axis=(0, 0, 0), radius=1.0,
                       length=1.0, mesh_size=0.1))  # fmt: skip
    with pytest.raises(ValueError):
        hull_mesh(Hull(kind="box", center=(0, 0, 0), size=(1.0, 0.0, 1.0), mesh_size=0.1))
    with pytest.raises(ValueError):
        bag_mesh(_bag(mesh_size=0.0))
    with pytest.raises(ValueError):
        FuselageParams(keel_z=0.5)  # keel above the roof
    with pytest.raises(ValueError):
        FuselageParams(body_blend=0.0)
    with pytest.raises(ValueError):
        FuselageParams(tip_fence=0.5)  # a switch: 0 or 1
    with pytest.raises(ValueError):
        FuselageParams(tip_fence=1.0, tip_fence_bottom_z=0.2)  # bottom above the top


# --- mesh files -------------------------------------------------------------------


def test_mesh_file_loaded_scaled_and_checked(tmp_path):
    ico = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    good = tmp_path / "good.stl"
    ico.export(good)
    m = hull_mesh(Hull(kind="mesh", file=good, scale=0.5))
    assert _closed_outward(m).volume == pytest.approx(ico.volume * 0.125, rel=1e-6)  # STL: float32
    assert hull_implicit(Hull(kind="mesh", file=good)) is None

    inward = tmp_path / "inward.ply"
    trimesh.Trimesh(ico.vertices, ico.faces[:, ::-1], process=False).export(inward)
    with pytest.raises(ValueError, match="inward"):
        hull_mesh(Hull(kind="mesh", file=inward))

    open_ = tmp_path / "open.ply"
    trimesh.Trimesh(ico.vertices, ico.faces[:-3], process=False).export(open_)
    with pytest.raises(ValueError, match="watertight"):
        hull_mesh(Hull(kind="mesh", file=open_))


# --- implicits ----------------------------------------------------------------------


def test_smooth_abs_is_c2_at_the_blend_edge():
    """Value, slope and curvature of the polynomial match |x| at |x| = k."""
    k, d = 0.3, 1e-4
    f = lambda x: float(smooth_abs(np.array(x), k))  # noqa: E731
    for x in (k, -k):
        s = 1 if x > 0 else -1
        assert f(x - s * d) == pytest.approx(abs(x) - d, abs=1e-7)  # value and slope
        curv_in = (f(x - s * d) - 2 * f(x - s * 2 * d) + f(x - s * 3 * d)) / d**2
        assert abs(curv_in) < 0.03  # curvature -> 0 at the edge: C2
    assert f(0.0) == pytest.approx(3 * k / 8)


@pytest.mark.parametrize("kind", ["box", "cylinder", "sphere", "fuselage"])
def test_implicit_numeric_symbolic_and_mapped(kind):
    hull = HULLS[kind]
    phi = hull_implicit(hull)
    rng = np.random.default_rng(1)
    lo, hi = hull_mesh(hull).vertices.min(0) - 0.2, hull_mesh(hull).vertices.max(0) + 0.2
    pts = rng.uniform(lo, hi, size=(500, 3))
    mapped = np.array(phi.map(len(pts))(pts.T)).ravel()
    one = np.array([float(phi(ca.DM(p))) for p in pts[:5]])
    assert np.allclose(mapped[:5], one)
    assert np.allclose(mapped, hull_phi_numpy(hull, pts), atol=1e-12)
    p = ca.SX.sym("p", 3)
    jac = ca.Function("j", [p], [ca.jacobian(phi(p), p)])
    hes = ca.Function("h", [p], [ca.hessian(phi(p), p)[0]])
    centre = np.asarray(hull.center if hull.center is not None else (1.3, 0.0, 0.15), float)
    test = np.vstack([pts, centre[None, :]])  # includes the centre / the axis
    g = np.array(jac.map(len(test))(test.T)).reshape(-1, 3)
    H = np.array(hes.map(len(test))(test.T))
    assert np.isfinite(g).all() and np.isfinite(H).all()
    assert float(phi(ca.DM(centre))) < 0  # inside


def test_sphere_implicit_is_the_signed_distance():
    """phi = |p - c| - r exactly, |grad| = 1."""
    h = HULLS["sphere"]
    rng = np.random.default_rng(2)
    pts = rng.normal(size=(200, 3))
    c = np.array(h.center)
    exact = np.linalg.norm(pts - c, axis=1) - h.radius
    assert np.allclose(hull_phi_numpy(h, pts), exact, atol=1e-12)
    assert np.abs(hull_phi_numpy(h, hull_mesh(h).vertices)).max() < 1e-12


def test_box_implicit_is_exact_on_faces_away_from_edges():
    h = HULLS["box"]
    k = blend_width(h.mesh_size, min(h.size))
    c, s = np.array(h.center), np.array(h.size)
    for d in (-0.05, 0.0, 0.03, 0.2):
        # outward from the middle of the +y face: distance d
        p = c + np.array([0.0, 0.5 * s[1] + d, 0.0])
        assert float(hull_phi_numpy(h, p[None])[0]) == pytest.approx(d, abs=1e-12)
    # the rounding: a sharp edge point sits 3k/16 outside the rounded box
    edge = c + 0.5 * np.array([s[0], s[1], 0.0])
    assert float(hull_phi_numpy(h, edge[None])[0]) == pytest.approx(3 * k / 16, rel=1e-9)
    # mesh vertices: on the face planes (phi = 0) except on edges (3k/16) and corners
    # (smax(3k/16, 0) = 0.294 k)
    ph = hull_phi_numpy(h, hull_mesh(h).vertices)
    assert ph.min() > -1e-12 and ph.max() < 0.3 * k
    assert np.count_nonzero(np.abs(ph) < 1e-12) > 0.5 * len(ph)


def test_cylinder_implicit_zero_on_mesh_and_unit_gradient():
    h = HULLS["cylinder"]
    k = blend_width(h.mesh_size, min(2 * h.radius, h.length))
    v = hull_mesh(h).vertices
    a = np.array(h.axis) / np.linalg.norm(h.axis)
    u = (v - np.array(h.center)) @ a
    ph = hull_phi_numpy(h, v)
    away = np.abs(np.abs(u) - 0.5 * h.length) > k  # barrel vertices away from the rims
    assert np.abs(ph[away]).max() < 1e-9
    assert np.abs(ph).max() <= 3 * k / 16 + 1e-12  # rim vertices: the documented rounding
    phi = hull_implicit(h)
    p = ca.SX.sym("p", 3)
    jac = ca.Function("j", [p], [ca.jacobian(phi(p), p)])
    # points 1 cm off the barrel, away from the rims: |grad| = 1, along the radius
    e1 = np.cross(a, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    q = np.array(h.center) + 0.3 * a + (h.radius + 0.01) * e1
    g = np.array(jac(q)).ravel()
    assert np.linalg.norm(g) == pytest.approx(1.0, abs=1e-9)
    assert g @ e1 == pytest.approx(1.0, abs=1e-9)
    assert float(phi(q)) == pytest.approx(0.01, abs=1e-12)


def test_fuselage_mesh_and_implicit_agree():
    hull = HULLS["fuselage"]
    fuselage._fuselage_mesh_cached.cache_clear()  # time the meshing, not the cache
    t0 = time.process_time()  # its cost, whatever else the machine runs
    m = hull_mesh(hull)
    cpu = time.process_time() - t0
    assert cpu < 3.0, f"meshing took {cpu:.1f} s of CPU"
    t = _closed_outward(m)
    lo, hi = t.bounds
    # paper: 3.74 m (x) by 0.92 m (span) by 0.56 m (z), nose at x = 0
    assert np.allclose(hi - lo, [3.74, 0.92, 0.56], atol=0.01)
    assert abs(lo[0]) < 0.01
    phi = hull_implicit(hull)
    ph = np.array(phi.map(len(m.vertices))(m.vertices.T)).ravel()
    assert np.abs(ph).max() < 1e-8  # vertices on the implicit's zero set
    p = ca.SX.sym("p", 3)
    jac = ca.Function("j", [p], [ca.jacobian(phi(p), p)])
    g = np.linalg.norm(np.array(jac.map(len(m.vertices))(m.vertices.T)).reshape(-1, 3), axis=1)
    assert g.max() < 1.0 + 1e-9 and g.min() > 0.5  # ~ a distance; no flat spots
    # normals of the mesh agree with the implicit gradient (outward)
    gv = np.array(jac.map(len(t.triangles_center))(t.triangles_center.T)).reshape(-1, 3)
    cosang = np.einsum("ij,ij->i", gv, t.face_normals) / np.linalg.norm(gv, axis=1)
    assert np.mean(cosang > 0.5) > 0.99
    # boat-like: wider at the keel than at the roof (paper)
    P = hull.fuselage
    assert P.keel_half_width > P.roof_half_width


def test_fuselage_params_are_floats_with_defaults():
    for f in dataclasses.fields(FuselageParams):
        assert isinstance(f.default, float), f.name


# --- straps ---------------------------------------------------------------------------


def test_strap_attach_nodes_is_the_nearest_vertex():
    m = bag_mesh(_bag())
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(25, 3)) * 0.2 + np.array([0.6, -0.34, 0.05])
    idx = strap_attach_nodes(m, pts)
    d = np.linalg.norm(m.vertices[None, :, :] - pts[:, None, :], axis=2)
    assert np.array_equal(idx, d.argmin(axis=1))
    assert strap_attach_nodes(m, m.vertices[[7, 3]]).tolist() == [7, 3]


# --- the bundled model --------------------------------------------------------------------


@pytest.fixture(scope="module")
def bundled():
    return load_problem(BUNDLED, check=False)


def test_bundled_package_copy_is_identical():
    pkg = REPO / "src" / "eqsolve" / "problems" / "ac313_1to5.toml"
    assert pkg.read_bytes() == BUNDLED.read_bytes()


def _assert_straps_fit(problem):
    """Every strap: anchor on the skin, attach point on the bag's design circle, rest
    length = the anchor-attach distance."""
    hull = problem.body.hull
    by_name = {b.name: b for b in problem.bags}
    for s in problem.straps:
        assert abs(float(hull_phi_numpy(hull, np.array([s.anchor]))[0])) < 1e-3
        bag = by_name[s.bag]
        rad = math.hypot(s.attach[1] - bag.center[1], s.attach[2] - bag.center[2])
        assert rad == pytest.approx(bag.radius, abs=1e-4)
        dist = float(np.linalg.norm(np.subtract(s.anchor, s.attach)))
        assert dist == pytest.approx(s.length, abs=2e-4)


def test_bundled_bags_clear_of_hull_and_straps_fit(bundled):
    hull = bundled.body.hull
    assert len(bundled.bags) == 4 and len(bundled.straps) == 16
    for bag in bundled.bags:
        m = bag_mesh(bag)
        assert 300 <= len(m.vertices) <= 500
        assert hull_phi_numpy(hull, m.vertices).min() > 0.01  # an initial gap, > 1 cm
        assert _tm(m).volume == pytest.approx(0.0242, rel=0.015)
    _assert_straps_fit(bundled)
    # lateral distances of the bag centres to the CG (paper: 0.3423 m and 0.5706 m)
    gy = bundled.body.center_of_gravity[1]
    lat = sorted({round(abs(b.center[1] - gy), 4) for b in bundled.bags if b.center[1] < 0})
    assert lat == [0.3423, 0.5706]


def _world(mesh_vertices, heel, trim, h, G):
    return body_to_world(mesh_vertices, heel, trim, h, G)


def _clipped_volume(tri):
    """Volume and first moment of the part of a closed surface's interior below z = 0.

    tri (m, 3, 3) world coordinates. Each triangle is clipped to z <= 0
    (Sutherland-Hodgman), fanned, and joined to an apex on the plane z = 0:
    the cap's tetrahedra have zero volume, so the wet triangles alone give
    the submerged volume exactly. Independent of eqsolve.hydrostatics.
    """
    m = len(tri)
    pts = np.zeros((m, 4, 3))
    cnt = np.zeros(m, int)
    for i in range(3):
        a, b = tri[:, i], tri[:, (i + 1) % 3]
        ina, inb = a[:, 2] <= 0, b[:, 2] <= 0
        rows = np.nonzero(ina)[0]
        pts[rows, cnt[rows]] = a[rows]
        cnt[rows] += 1
        cross = ina != inb
        rows = np.nonzero(cross)[0]
        t = a[rows, 2] / (a[rows, 2] - b[rows, 2])
        pts[rows, cnt[rows]] = a[rows] + t[:, None] * (b[rows] - a[rows])
        cnt[rows] += 1
    apex = np.array([tri[..., 0].mean(), tri[..., 1].mean(), 0.0])
    vol, mom = 0.0, np.zeros(3)
    for k in (1, 2):
        ok = cnt >= k + 2
        q0, q1, q2 = pts[ok, 0] - apex, pts[ok, k] - apex, pts[ok, k + 1] - apex
        v = np.einsum("ij,ij->i", q0, np.cross(q1, q2)) / 6.0
        vol += v.sum()
        centre = apex + (pts[ok, 0] + pts[ok, k] + pts[ok, k + 1] - 3 * apex) / 4
        mom += (v[:, None] * centre).sum(0)
    return vol, mom


def _float_rigid(problem, heel, x0):
    """Free heave and trim at fixed heel, every bag rigid (independent drainage)."""
    rho = problem.environment.water_density
    G = np.array(problem.body.center_of_gravity)
    meshes = [hull_mesh(problem.body.hull)] + [bag_mesh(b) for b in problem.bags]
    masses = [problem.body.mass] + [b.mass for b in problem.bags] + [s.mass for s in problem.straps]
    points = [G] + [np.array(b.center) for b in problem.bags] + [
        0.5 * (np.array(s.anchor) + np.array(s.attach)) for s in problem.straps
    ]
    M = sum(masses)
    cg = sum(m * p for m, p in zip(masses, points)) / M

    def sub(h, trim):
        vol, mom, parts = 0.0, np.zeros(3), []
        for m in meshes:
            v, mo = _clipped_volume(_world(m.vertices, heel, trim, h, G)[m.faces])
            parts.append(v)
            vol += v
            mom += mo
        return vol, mom / vol, parts

    def res(x):
        vol, cb, _ = sub(*x)
        cgw = _world(cg[None], heel, x[1], x[0], G)[0]
        return [rho * vol / M - 1.0, cb[0] - cgw[0]]

    x = fsolve(res, x0, xtol=1e-10)
    vol, cb, parts = sub(*x)
    cgw = _world(cg[None], heel, x[1], x[0], G)[0]
    return x, vol, cb, cgw, parts, M, meshes


def test_clipped_volume_agrees_with_trimesh_capped_slicing(no_fence):
    """The test's own clip (_clipped_volume) against trimesh's capped slicing, on the
    no-fence model (with the fence, the waterplane section of the hull has three loops
    and trimesh's cap needs networkx, which is not a dependency)."""
    (h, trim), vol, cb, cgw, parts, M, meshes = _float_rigid(no_fence, 0.0, [0.2, 0.0])
    G = np.array(no_fence.body.center_of_gravity)
    vt, mt = 0.0, np.zeros(3)
    for m in meshes:
        t = trimesh.Trimesh(_world(m.vertices, 0.0, trim, h, G), m.faces, process=False)
        s = t.slice_plane([0, 0, 0], [0, 0, -1], cap=True)
        vt += s.volume
        mt += s.volume * s.center_mass
    assert vt == pytest.approx(vol, rel=1e-9)
    assert np.allclose(mt / vt, cb, atol=1e-9)


def test_bundled_model_floats_nose_up_with_bags_partly_immersed(bundled):
    (h, trim), vol, cb, cgw, parts, M, meshes = _float_rigid(bundled, 0.0, [0.2, 0.0])
    assert vol * 1000.0 == pytest.approx(M, rel=1e-6)
    G = np.array(bundled.body.center_of_gravity)
    assert math.degrees(trim) > 0.5  # positive trim: CG aft of the centre of buoyancy
    for v, bag in zip(parts[1:], bundled.bags):
        frac = v / _tm(bag_mesh(bag)).volume
        assert 0.2 < frac < 0.8, bag.name  # partly immersed
    # waterline below the cabin floor (z = 0.06 m, docs/model.md) along the cabin
    for x in np.linspace(0.4, 1.9, 7):
        # the body point (x, 0, z) on the water plane: solve the world z = 0
        zs = np.linspace(-0.2, 0.4, 6001)
        pts = np.column_stack([np.full_like(zs, x), np.zeros_like(zs), zs])
        wz = _world(pts, 0.0, trim, h, G)[:, 2]
        z_water = zs[np.argmin(np.abs(wz))]
        assert z_water < 0.06, x


def test_bundled_rigid_curve_rises_and_vanishes_before_90(bundled):
    """Rigid bags: GZ > 0 at 20 deg, GZ < 0 at 80 deg (vanishing angle in between)."""
    W = None
    x = [0.2, 0.0]
    gz = {}
    for heel in (10, 20, 80):
        x, vol, cb, cgw, parts, M, _ = _float_rigid(bundled, math.radians(heel), x)
        gz[heel] = cgw[1] - cb[1]
        W = M
    assert W is not None
    assert gz[10] > 0.05 and gz[20] > gz[10] * 1.05 and gz[80] < 0


# --- the tip fence (docs/model.md, section 3) --------------------------------------------


@pytest.fixture(scope="module")
def no_fence():
    return load_problem(NO_FENCE)  # with the loader's checks


def test_bundled_tip_fence_keeps_the_paper_size(bundled):
    bundled_problem()  # the loader's checks pass (the test fixture skips them)
    hull = bundled.body.hull
    assert hull.fuselage.tip_fence == 1.0 and hull.fuselage.tip_fence_cut_radius > 0
    t = _closed_outward(hull_mesh(hull))
    lo, hi = t.bounds
    # paper: 3.74 m by 0.92 m by 0.56 m: the fence stays inside the wing-tip span and
    # above the keel line
    assert np.allclose(hi - lo, [3.74, 0.92, 0.56], atol=0.01)
    assert abs(lo[0]) < 0.01


def test_bundled_file_is_the_no_fence_file_with_the_tip_fence():
    """problems/ac313_1to5.toml is what scripts/tip_fence_layout.py writes from the
    no-fence file (and the package copy the same)."""
    r = subprocess.run([sys.executable, str(REPO / "scripts" / "tip_fence_layout.py"), "--check"],
                       capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stdout + r.stderr


def test_tip_fence_off_is_the_no_fence_fuselage(bundled, no_fence):
    """tip_fence = 0 ignores every other tip_fence_* key: the bundled fuselage with the
    fence off has exactly the no-fence fuselage's phi (and bounds, hence mesh)."""
    P = no_fence.body.hull.fuselage
    assert P == FuselageParams()  # the no-fence file writes the defaults
    off = dataclasses.replace(bundled.body.hull.fuselage, tip_fence=0.0)
    assert off != P  # the fence keys differ, but are unused
    lo, hi = P.bounds()
    assert off.bounds() == (lo, hi)
    pts = np.random.default_rng(5).uniform(lo, hi, size=(20000, 3))
    assert np.array_equal(fuselage_phi_numpy(pts, off), fuselage_phi_numpy(pts, P))
    on = fuselage_phi_numpy(pts, bundled.body.hull.fuselage)
    assert not np.array_equal(on, fuselage_phi_numpy(pts, P))  # and on, it is not
