"""Tests of eqsolve.hydrostatics against hand formulas and independent codes.

Meshes are built here (not with eqsolve.geometry) so that these tests stand on
their own. References:
- Archimedes / elementary integrals over boxes and prisms;
- Principles of Naval Architecture (SNAME, 1988), Vol. I, ch. II: wall-sided
  body, BM = I_T / V with I_T = L B^3 / (12 cos^3 phi);
- polygon area, centroid and second moments by Green's theorem (C. Steger,
  "On the calculation of arbitrary moments of polygons", 1996);
- shapely (GEOS) polygon clipping, trimesh capped plane slicing and plane
  sections as
  independent implementations of the polyhedral cut;
- hydrostatic force on a plane vertical wall, F = rho g w d^2 / 2 acting at
  d / 3 above the bottom (any fluid mechanics text, e.g. White, Fluid
  Mechanics, section 2.5).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from shapely.geometry import LineString, Polygon, box
from shapely.geometry.polygon import orient

from eqsolve.physics import hydrostatics as hs

RHO, G = 1025.0, 9.80665
EXACT = 1e-12  # relative, for hand formulas on exact polyhedra
REF = 1e-9  # relative, against other codes (their own cut points round differently)


# --- meshes and poses -------------------------------------------------------


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def posed(tri, R=np.eye(3), shift=(0.0, 0.0, 0.0)):
    """World triangles R x + shift."""
    return tri @ np.asarray(R).T + np.asarray(shift, float)


def box_triangles(L, B, D, center=(0.0, 0.0, 0.0)):
    """12 outward triangles of the box [-L/2, L/2] x [-B/2, B/2] x [-D/2, D/2] + center."""
    v = np.array([[i, j, k] for i in (-0.5, 0.5) for j in (-0.5, 0.5) for k in (-0.5, 0.5)])
    v = v * [L, B, D] + center
    # vertex index = 4 i + 2 j + k, quads counter-clockwise seen from outside
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
    return v[np.array(faces)]


def prism_triangles(n, radius, length, phase=0.0):
    """Regular n-gon prism along x (faceted cylinder), centred at the origin.

    Polygon vertices (y, z) = radius (cos t, sin t), t = phase + 2 pi k / n;
    ends closed by fans from their centres. Returns (triangles, polygon (n, 2)).
    """
    t = phase + 2 * np.pi * np.arange(n) / n
    yz = radius * np.stack([np.cos(t), np.sin(t)], axis=1)
    x0, x1 = -length / 2, length / 2
    tris = []
    for k in range(n):
        a, b = yz[k], yz[(k + 1) % n]
        p0, p1 = np.r_[x0, a], np.r_[x0, b]
        q0, q1 = np.r_[x1, a], np.r_[x1, b]
        tris += [(p0, p1, q1), (p0, q1, q0)]  # side, normal outward
        tris += [(np.r_[x1, 0, 0], q0, q1)]  # +x end, normal +x
        tris += [(np.r_[x0, 0, 0], p1, p0)]  # -x end, normal -x
    return np.array(tris), yz


def octahedron_triangles(r=1.0):
    """The 8 faces of |x| + |y| + |z| <= r, one per octant, oriented outward."""
    tri = np.array(
        [
            [[sx * r, 0, 0], [0, sy * r, 0], [0, 0, sz * r]]
            for sx in (-1, 1)
            for sy in (-1, 1)
            for sz in (-1, 1)
        ],
        float,
    )
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", n, tri.mean(axis=1)) < 0
    tri[flip] = tri[flip][:, ::-1]
    return tri


def perturbed_icosphere(seed=0, subdivisions=3, radius=1.0, amplitude=0.08):
    """A bumpy closed surface: icosphere vertices moved radially by a seeded random field."""
    rng = np.random.default_rng(seed)
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    v = m.vertices * (1 + amplitude * rng.uniform(-1, 1, len(m.vertices)))[:, None]
    return trimesh.Trimesh(v, m.faces, process=False)


def convex_hull_mesh(seed=1):
    rng = np.random.default_rng(seed)
    return trimesh.convex.convex_hull(rng.normal(size=(60, 3)) * [1.5, 0.8, 0.6])


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


# --- independent references -------------------------------------------------


def polygon_moments(xy):
    """Area, centroid (2,), and central (i_xx, i_yy, i_xy) of a simple polygon (Green)."""
    poly = orient(Polygon(xy))  # counter-clockwise
    x, y = np.asarray(poly.exterior.coords)[:-1].T
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    c = x * y1 - x1 * y
    area = c.sum() / 2
    cx = ((x + x1) * c).sum() / (6 * area)
    cy = ((y + y1) * c).sum() / (6 * area)
    ixx = ((y**2 + y * y1 + y1**2) * c).sum() / 12 - area * cy**2
    iyy = ((x**2 + x * x1 + x1**2) * c).sum() / 12 - area * cx**2
    ixy = ((x * y1 + 2 * x * y + 2 * x1 * y1 + x1 * y) * c).sum() / 24 - area * cx * cy
    return area, np.array([cx, cy]), (ixx, iyy, ixy)


def trimesh_submerged(mesh):
    """Volume and centroid of mesh below z = 0 by trimesh's capped slice.

    The centroid sums signed tetrahedra from the origin here, because
    trimesh's mass_properties re-centres (docs/theory.md).
    """
    wet = mesh.slice_plane([0, 0, 0], [0, 0, -1], cap=True)
    t = wet.triangles
    det = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2]))
    vol = det.sum() / 6
    centroid = (det[:, None] * t.sum(axis=1) / 4).sum(axis=0) / det.sum()
    return vol, centroid


def trimesh_waterplane(mesh):
    """Waterplane polygon moments from trimesh's mesh/plane intersection segments,
    chained into one loop here by nearest endpoints (their copies of a shared
    point differ by rounding)."""
    seg = list(trimesh.intersections.mesh_plane(mesh, [0, 0, 1], [0, 0, 0])[:, :, :2])
    loop = [seg[0][0], seg[0][1]]
    seg.pop(0)
    while seg:
        ends = np.array([s for pair in seg for s in pair])
        k = int(np.argmin(np.linalg.norm(ends - loop[-1], axis=1)))
        assert np.linalg.norm(ends[k] - loop[-1]) < 1e-9
        pair = seg.pop(k // 2)
        loop.append(pair[1 - k % 2])
    assert np.linalg.norm(loop[-1] - loop[0]) < 1e-9  # closed, single loop
    return polygon_moments(np.array(loop[:-1]))


# --- closed volumes ---------------------------------------------------------


def test_box_enclosed_volume_and_centroid():
    """Archimedes / elementary: V = L B D, centroid at the centre."""
    tri = box_triangles(2.0, 3.0, 5.0, center=(10.0, -4.0, 7.0))
    assert hs.enclosed_volume(tri) == pytest.approx(30.0, rel=EXACT)
    assert rel(hs.enclosed_centroid(tri), [10.0, -4.0, 7.0]) < EXACT


def test_icosphere_enclosed_matches_trimesh():
    m = perturbed_icosphere(seed=3)
    m.apply_translation([0.3, -0.2, 0.5])
    assert hs.enclosed_volume(m.triangles) == pytest.approx(m.volume, rel=EXACT)
    assert rel(hs.enclosed_centroid(m.triangles), m.center_mass) < 1e-10


# --- box --------------------------------------------------------------------


def test_box_upright():
    """Upright box at draft T: V = L B T, KB = T/2, I_T = L B^3/12, I_L = B L^3/12."""
    L, B, D, T = 4.0, 2.0, 1.5, 0.6
    tri = box_triangles(L, B, D, center=(1.0, 0.5, D / 2 - T))
    s = hs.submerged_properties(tri)
    assert s.volume == pytest.approx(L * B * T, rel=EXACT)
    assert rel(s.centroid, [1.0, 0.5, -T / 2]) < EXACT
    assert s.potential_per_rho_g == pytest.approx(L * B * T**2 / 2, rel=EXACT)
    assert s.waterplane_area == pytest.approx(L * B, rel=EXACT)
    assert rel(s.waterplane_centroid, [1.0, 0.5]) < EXACT
    assert s.i_xx == pytest.approx(L * B**3 / 12, rel=EXACT)
    assert s.i_yy == pytest.approx(B * L**3 / 12, rel=EXACT)
    assert abs(s.i_xy) < EXACT * L * B**3
    assert hs.wet_surface_area(tri) == pytest.approx(L * B + 2 * (L + B) * T, rel=EXACT)
    assert hs.hydrostatic_potential(tri, RHO, G) == pytest.approx(
        RHO * G * L * B * T**2 / 2, rel=EXACT
    )


@pytest.mark.parametrize("heel_deg", [5.0, 20.0, 33.0, -25.0])
def test_box_heeled_wall_sided(heel_deg):
    """Heeled box before deck-edge immersion: the section is a trapezoid (PNA Vol. I).

    Trapezoid of width B, depths t1, t2 at its sides (body frame): area
    B (t1 + t2)/2, centroid y = B (t2 - t1) / (6 (t1 + t2)), height above the
    bottom (t1^2 + t1 t2 + t2^2) / (3 (t1 + t2)). Waterline width B / cos(phi),
    I_T = L B^3 / (12 cos^3 phi), BM = I_T / V.
    """
    L, B, D, h = 3.0, 2.0, 1.6, -0.1
    phi = np.radians(heel_deg)
    R = rot_x(phi)
    tri = posed(box_triangles(L, B, D), R, (0, 0, h))
    # body-frame waterline z_b(y) = -(h + sin(phi) y) / cos(phi); depths from the bottom
    t1, t2 = (-(h + np.sin(phi) * y) / np.cos(phi) + D / 2 for y in (-B / 2, B / 2))
    assert 0 < t1 < D and 0 < t2 < D  # wall-sided
    area = B * (t1 + t2) / 2
    yc = B * (t2 - t1) / (6 * (t1 + t2))
    zc = -D / 2 + (t1**2 + t1 * t2 + t2**2) / (3 * (t1 + t2))
    c_world = R @ [0.0, yc, zc] + [0, 0, h]
    s = hs.submerged_properties(tri)
    assert s.volume == pytest.approx(L * area, rel=EXACT)
    assert rel(s.centroid, c_world) < EXACT
    assert s.potential_per_rho_g == pytest.approx(-L * area * c_world[2], rel=EXACT)
    i_t = L * B**3 / (12 * np.cos(phi) ** 3)
    assert s.waterplane_area == pytest.approx(L * B / np.cos(phi), rel=EXACT)
    assert s.i_xx == pytest.approx(i_t, rel=EXACT)
    assert s.i_xx / s.volume == pytest.approx(i_t / (L * area), rel=EXACT)  # BM
    wl_mid = R @ [0.0, 0.0, -h / np.cos(phi)] + [0, 0, h]
    assert abs(wl_mid[2]) < 1e-15
    assert rel(s.waterplane_centroid, wl_mid[:2]) < EXACT


def box_plane_cut_reference(L, B, D, R, h):
    """Exact submerged properties of the box posed by R x + (0, 0, h), waterplane
    crossing all four vertical edges (body frame): the wet region is
    -D/2 <= z <= zeta(x, y) = zeta0 + zx x + zy y over the L x B rectangle.
    """
    r3 = R[2]
    z0, zx, zy = -h / r3[2], -r3[0] / r3[2], -r3[1] / r3[2]
    corners = [(sx * L / 2, sy * B / 2) for sx in (-1, 1) for sy in (-1, 1)]
    depth = [z0 + zx * x + zy * y + D / 2 for x, y in corners]
    assert 0 < min(depth) and max(depth) < D
    kx, ky = L**3 * B / 12, L * B**3 / 12  # int x^2, int y^2 over the rectangle
    vol = L * B * (z0 + D / 2)
    int_z = (L * B * z0**2 + zx**2 * kx + zy**2 * ky - L * B * D**2 / 4) / 2
    m = np.array([zx * kx, zy * ky, int_z])
    cb = R @ (m / vol) + [0, 0, h]
    jac = 1 / r3[2]  # dA_world / (dx dy)
    a1, b1 = R[0, 0] + R[0, 2] * zx, R[0, 1] + R[0, 2] * zy
    a2, b2 = R[1, 0] + R[1, 2] * zx, R[1, 1] + R[1, 2] * zy
    wpc = (R @ [0, 0, z0] + [0, 0, h])[:2]
    return dict(
        volume=vol,
        centroid=cb,
        potential=-vol * cb[2],
        area=L * B * jac,
        wp_centroid=wpc,
        i_xx=jac * (a2**2 * kx + b2**2 * ky),
        i_yy=jac * (a1**2 * kx + b1**2 * ky),
        i_xy=jac * (a1 * a2 * kx + b1 * b2 * ky),
    )


@pytest.mark.parametrize("seed", range(4))
def test_box_heel_trim_draft(seed):
    """Box at arbitrary heel, trim and draft against the exact plane-cut integrals."""
    rng = np.random.default_rng(seed)
    L, B, D = 5.0, 2.0, 2.0
    heel, trim = np.radians(rng.uniform(-20, 20)), np.radians(rng.uniform(-8, 8))
    h = rng.uniform(-0.25, 0.25)
    R = rot_x(heel) @ rot_y(trim)
    ref = box_plane_cut_reference(L, B, D, R, h)
    s = hs.submerged_properties(posed(box_triangles(L, B, D), R, (0, 0, h)))
    assert s.volume == pytest.approx(ref["volume"], rel=EXACT)
    assert rel(s.centroid, ref["centroid"]) < EXACT
    assert s.potential_per_rho_g == pytest.approx(ref["potential"], rel=EXACT)
    assert s.waterplane_area == pytest.approx(ref["area"], rel=EXACT)
    assert rel(s.waterplane_centroid, ref["wp_centroid"]) < EXACT
    scale = ref["i_xx"] + ref["i_yy"]
    for key in ("i_xx", "i_yy", "i_xy"):
        assert abs(getattr(s, key) - ref[key]) < EXACT * scale, key


# --- faceted cylinder and sphere ----------------------------------------------


@pytest.mark.parametrize("heel_deg, h", [(0.0, 0.1), (17.0, -0.3), (50.0, 0.55), (90.0, 0.0)])
def test_prism_against_shapely(heel_deg, h):
    """Regular 24-gon prism along x, heeled and shifted: the submerged section is the
    polygon clipped by the half plane z <= 0 (shapely); the waterplane is the
    L x chord rectangle: A = L c, I_T = L c^3 / 12, I_L = c L^3 / 12.
    """
    n, radius, length = 24, 0.8, 3.0
    tri, yz = prism_triangles(n, radius, length, phase=0.1)
    R = rot_x(np.radians(heel_deg))
    tri = posed(tri, R, (0.7, 0, h))
    yz_w = yz @ R[1:, 1:].T + [0, h]
    poly = Polygon(yz_w)
    wet = poly.intersection(box(-10, -10, 10, 0))
    chord = poly.intersection(LineString([(-10, 0), (10, 0)]))
    c = chord.length
    s = hs.submerged_properties(tri)
    assert s.volume == pytest.approx(length * wet.area, rel=EXACT)
    assert rel(s.centroid, [0.7, wet.centroid.x, wet.centroid.y]) < EXACT
    assert s.potential_per_rho_g == pytest.approx(-length * wet.area * wet.centroid.y, rel=EXACT)
    assert s.waterplane_area == pytest.approx(length * c, rel=EXACT)
    assert rel(s.waterplane_centroid, [0.7, chord.centroid.x]) < EXACT
    assert s.i_xx == pytest.approx(length * c**3 / 12, rel=EXACT)
    assert s.i_yy == pytest.approx(c * length**3 / 12, rel=EXACT)
    assert abs(s.i_xy) < EXACT * s.i_yy


def test_icosphere_against_trimesh_and_sphere():
    """Icosphere (vertices on the sphere): polyhedral values from trimesh's capped
    slice and plane section; and close to the smooth spherical cap
    V = pi d^2 (3 r - d) / 3 (faceting error only)."""
    radius, zc = 1.3, 0.4
    m = trimesh.creation.icosphere(subdivisions=3, radius=radius)
    m.apply_translation([0.2, -0.1, zc])
    s = hs.submerged_properties(m.triangles)
    vol, cen = trimesh_submerged(m)
    assert s.volume == pytest.approx(vol, rel=REF)
    assert rel(s.centroid, cen) < REF
    area, wpc, (ixx, iyy, ixy) = trimesh_waterplane(m)
    assert s.waterplane_area == pytest.approx(area, rel=REF)
    assert rel(s.waterplane_centroid, wpc) < REF
    assert rel([s.i_xx, s.i_yy, s.i_xy], [ixx, iyy, ixy]) < REF
    d = radius - zc
    assert s.volume == pytest.approx(np.pi * d**2 * (3 * radius - d) / 3, rel=2e-2)
    assert s.waterplane_area == pytest.approx(np.pi * (radius**2 - zc**2), rel=2e-2)


@pytest.mark.parametrize(
    "make",
    [
        lambda: perturbed_icosphere(seed=5),
        lambda: trimesh.creation.capsule(height=2.0, radius=0.5, count=[16, 16]),
        convex_hull_mesh,
    ],
    ids=["perturbed-icosphere", "capsule", "convex-hull"],
)
def test_agrees_with_trimesh_capped_slice(make):
    m = make()
    transform = np.eye(4)
    transform[:3, :3] = rot_x(np.radians(27)) @ rot_y(np.radians(-11))
    transform[:3, 3] = [0.3, 0.2, 0.15]
    m.apply_transform(transform)
    s = hs.submerged_properties(m.triangles)
    vol, cen = trimesh_submerged(m)
    assert s.volume == pytest.approx(vol, rel=REF)
    assert rel(s.centroid, cen) < REF
    if make is convex_hull_mesh:
        area, wpc, (ixx, iyy, ixy) = trimesh_waterplane(m)
        assert s.waterplane_area == pytest.approx(area, rel=REF)
        assert rel(s.waterplane_centroid, wpc) < REF
        assert rel([s.i_xx, s.i_yy, s.i_xy], [ixx, iyy, ixy]) < REF


# --- invariance and derivatives ---------------------------------------------


def test_invariance_under_yaw_and_horizontal_translation():
    """Rigid motions that keep the water plane: V, potential, A_wp, the polar
    second moment are unchanged; centroids move with the body; the waterplane
    tensor [[i_yy, i_xy], [i_xy, i_xx]] transforms as Q J Q^T."""
    m = perturbed_icosphere(seed=7)
    tri0 = posed(m.triangles, rot_x(0.4) @ rot_y(0.2), (0, 0, 0.1))
    s0 = hs.submerged_properties(tri0)
    yaw, shift = 1.1, np.array([123.4, -56.7, 0.0])
    Q = rot_z(yaw)
    s1 = hs.submerged_properties(posed(tri0, Q, shift))
    assert s1.volume == pytest.approx(s0.volume, rel=1e-12)
    assert s1.potential_per_rho_g == pytest.approx(s0.potential_per_rho_g, rel=1e-12)
    assert s1.waterplane_area == pytest.approx(s0.waterplane_area, rel=1e-12)
    assert rel(s1.centroid, Q @ s0.centroid + shift) < 1e-12
    assert rel(s1.waterplane_centroid, Q[:2, :2] @ s0.waterplane_centroid + shift[:2]) < 1e-12
    J0 = np.array([[s0.i_yy, s0.i_xy], [s0.i_xy, s0.i_xx]])
    J1 = np.array([[s1.i_yy, s1.i_xy], [s1.i_xy, s1.i_xx]])
    assert rel(J1, Q[:2, :2] @ J0 @ Q[:2, :2].T) < 1e-10
    assert s1.i_xx + s1.i_yy == pytest.approx(s0.i_xx + s0.i_yy, rel=1e-11)


@pytest.mark.parametrize("which", ["box", "bumpy"])
def test_potential_derivative_is_minus_rho_g_vsub(which):
    """d Pi_h / dh = -rho g V_sub and dV_sub / dh = -A_wp (central differences)."""
    if which == "box":
        tri = posed(box_triangles(3.0, 2.0, 1.5), rot_x(0.3) @ rot_y(0.1))
    else:
        tri = posed(perturbed_icosphere(seed=2).triangles, rot_x(-0.5))
    dh = 1e-4

    def at(h):
        t = tri + [0, 0, h]
        return hs.hydrostatic_potential(t, RHO, G), hs.submerged_properties(t)

    (pp, sp), (p0, s0), (pm, sm) = at(dh), at(0.0), at(-dh)
    assert (pp - pm) / (2 * dh) == pytest.approx(-RHO * G * s0.volume, rel=1e-8)
    assert (sp.volume - sm.volume) / (2 * dh) == pytest.approx(-s0.waterplane_area, rel=1e-7)


# --- degenerate positions ---------------------------------------------------


def test_octahedron_with_vertices_on_waterline():
    """Octahedron |x| + |y| + |z| <= 1: the four equatorial vertices lie exactly on
    z = 0. Lower half: square pyramid V = 2/3, centroid z = -1/4; waterplane the
    square of diagonal 2: A = 2, i_xx = i_yy = 1/3."""
    s = hs.submerged_properties(octahedron_triangles())
    assert s.volume == pytest.approx(2 / 3, rel=EXACT)
    assert rel(s.centroid, [0, 0, -0.25]) < EXACT
    assert s.waterplane_area == pytest.approx(2.0, rel=EXACT)
    assert s.i_xx == pytest.approx(1 / 3, rel=EXACT)
    assert s.i_yy == pytest.approx(1 / 3, rel=EXACT)
    wet = hs.clip_below(octahedron_triangles())
    assert len(wet) == 4 and np.all(wet[:, :, 2] <= 0)
    # resting on one vertex: touching, not floating
    touching = hs.submerged_properties(octahedron_triangles() + [0, 0, 1.0])
    assert touching.volume == 0.0 and touching.waterplane_area == 0.0
    assert len(hs.clip_below(octahedron_triangles() + [0, 0, 1.0])) == 0


@pytest.mark.parametrize("vertex", [0, 17, 101])
def test_vertex_exactly_on_waterline_is_continuous(vertex):
    """Put one vertex of a heeled bumpy body exactly on z = 0 (so faces with one
    vertex on, one below and one above the water occur): no NaN, and every
    result equals the limit from both sides."""
    m = perturbed_icosphere(seed=4, subdivisions=2)
    v = m.vertices @ rot_x(0.6).T
    v[:, 2] -= v[vertex, 2]
    assert v[vertex, 2] == 0.0
    tri = v[m.faces]
    z = tri[:, :, 2]
    mixed = (z == 0).any(1) & (z < 0).any(1) & (z > 0).any(1)
    assert mixed.any()
    wet = hs.clip_below(tri)
    assert np.isfinite(wet).all() and np.all(wet[:, :, 2] <= 0)
    assert np.all(np.linalg.norm(hs._area_vectors(wet), axis=1) > 0)
    s = hs.submerged_properties(tri)
    for eps in (1e-11, -1e-11):
        se = hs.submerged_properties(tri + [0, 0, eps])
        for key in ("volume", "potential_per_rho_g", "waterplane_area", "i_xx", "i_yy"):
            assert getattr(se, key) == pytest.approx(getattr(s, key), rel=1e-9), key
        assert rel(se.centroid, s.centroid) < 1e-9


def test_face_lying_in_the_waterplane():
    """Box bottom exactly at z = 0: no volume, waterplane = bottom (limit from below).
    Box deck exactly at z = 0: fully submerged, no waterplane."""
    L, B, D = 2.0, 1.0, 0.5
    on_bottom = box_triangles(L, B, D, center=(0, 0, D / 2))
    s = hs.submerged_properties(on_bottom)
    assert s.volume == 0.0 and np.isnan(s.centroid).all()
    assert s.waterplane_area == pytest.approx(L * B, rel=EXACT)
    assert s.i_xx == pytest.approx(L * B**3 / 12, rel=EXACT)
    wet = hs.clip_below(on_bottom)
    assert len(wet) == 2 and np.all(wet[:, :, 2] == 0)
    assert hs.wet_surface_area(on_bottom) == pytest.approx(L * B, rel=EXACT)
    deck = box_triangles(L, B, D, center=(0, 0, -D / 2))
    s = hs.submerged_properties(deck)
    assert s.volume == pytest.approx(L * B * D, rel=EXACT)
    assert rel(s.centroid, [0, 0, -D / 2]) < EXACT
    assert s.waterplane_area == 0.0 or abs(s.waterplane_area) < 1e-14
    assert np.isnan(s.waterplane_centroid).all() and s.i_xx == 0.0


def test_fully_submerged_equals_enclosed():
    m = perturbed_icosphere(seed=8)
    tri = posed(m.triangles, rot_x(0.3), (1.0, 2.0, -5.0))
    s = hs.submerged_properties(tri)
    vol, cen = hs.enclosed_volume(tri), hs.enclosed_centroid(tri)
    assert s.volume == pytest.approx(vol, rel=1e-12)
    assert rel(s.centroid, cen) < 1e-12
    assert s.potential_per_rho_g == pytest.approx(-vol * cen[2], rel=1e-12)
    assert np.isnan(s.waterplane_centroid).all() and s.i_xx == s.i_yy == s.i_xy == 0.0
    assert len(hs.clip_below(tri)) == len(tri)
    force, _ = hs.hydrostatic_force_and_moment(tri, RHO, G, [0, 0, 0])
    assert rel(force, [0, 0, RHO * G * vol]) < 1e-12


def test_fully_dry_is_all_zero():
    tri = box_triangles(1.0, 1.0, 1.0, center=(0, 0, 0.5 + 1e-9))
    s = hs.submerged_properties(tri)
    assert s.volume == s.potential_per_rho_g == s.waterplane_area == 0.0
    assert s.i_xx == s.i_yy == s.i_xy == 0.0
    assert np.isnan(s.centroid).all() and np.isnan(s.waterplane_centroid).all()
    assert hs.clip_below(tri).shape == (0, 3, 3)
    assert hs.wet_surface_area(tri) == 0.0
    assert hs.hydrostatic_potential(tri, RHO, G) == 0.0
    f, mom = hs.hydrostatic_force_and_moment(tri, RHO, G, [0, 0, 0])
    assert not f.any() and not mom.any()
    assert not hs.pressure_loads_per_triangle(tri, RHO, G).any()
    assert hs.submerged_properties(np.zeros((0, 3, 3))).volume == 0.0


# --- clipping, per-surface volumes, pressure loads ------------------------------


def test_clip_below_closes_with_the_cap():
    """The wet surface plus the cap is closed: the wet area vectors sum to
    (0, 0, -A_wp); every piece keeps its face's orientation and lies in z <= 0."""
    m = convex_hull_mesh(seed=9)
    tri = posed(m.triangles, rot_x(0.7) @ rot_y(0.3), (0, 0, 0.1))
    wet = hs.clip_below(tri)
    assert np.all(wet[:, :, 2] <= 0.0)
    total = hs._area_vectors(wet).sum(axis=0)
    s = hs.submerged_properties(tri)
    assert rel(total, [0, 0, -s.waterplane_area]) < 1e-12
    _, src = hs._clip(tri)
    assert np.all(np.diff(src) >= 0)  # input order kept
    n_wet, n_src = hs._area_vectors(wet), hs._area_vectors(tri)[src]
    cos = np.einsum("ij,ij->i", n_wet, n_src) / (
        np.linalg.norm(n_wet, axis=1) * np.linalg.norm(n_src, axis=1)
    )
    assert np.all(cos > 1 - 1e-9)
    area = np.linalg.norm(n_wet, axis=1).sum()
    assert hs.wet_surface_area(tri) == pytest.approx(area, rel=1e-15)


def test_submerged_volume_per_surface():
    a = box_triangles(2.0, 1.0, 1.0, center=(0, 0, 0.2))  # V_sub = 2 * 0.3
    b = box_triangles(1.0, 1.0, 1.0, center=(5, 0, -0.1))  # V_sub = 0.6
    c = box_triangles(1.0, 1.0, 1.0, center=(9, 0, 3.0))  # dry
    tri = np.concatenate([a, b, c])
    per = hs.submerged_volume_per_surface(tri, [12, 12, 12])
    assert rel(per, [0.6, 0.6, 0.0]) < EXACT
    assert per.sum() == pytest.approx(hs.submerged_properties(tri).volume, rel=EXACT)
    with pytest.raises(ValueError):
        hs.submerged_volume_per_surface(tri, [12, 12])


@pytest.mark.parametrize("seed", range(3))
def test_force_and_moment_on_closed_body(seed):
    """Archimedes: F = (0, 0, rho g V) and M = (r_B - a) x F about any point a."""
    rng = np.random.default_rng(seed)
    m = perturbed_icosphere(seed=10 + seed)
    R = rot_x(rng.uniform(-1, 1)) @ rot_y(rng.uniform(-1, 1))
    tri = posed(m.triangles, R, (rng.normal(), rng.normal(), rng.uniform(-0.5, 0.5)))
    about = rng.normal(size=3) * 3
    s = hs.submerged_properties(tri)
    force, moment = hs.hydrostatic_force_and_moment(tri, RHO, G, about)
    expected = np.array([0, 0, RHO * G * s.volume])
    assert np.max(np.abs(force - expected)) < 1e-12 * expected[2]
    arm = np.cross(s.centroid - about, expected)
    assert np.max(np.abs(moment - arm)) < 1e-11 * expected[2] * np.linalg.norm(s.centroid - about)
    per = hs.pressure_loads_per_triangle(tri, RHO, G)
    assert per.shape == (len(tri), 3)
    assert rel(per.sum(axis=0), force) < 1e-12


def test_force_on_vertical_wall():
    """Plane vertical wall (two triangles, normal +y) from z = -d to z = e, width w:
    F = rho g w d^2 / 2 pushing along -y, centre of pressure d / 3 above the bottom."""
    w, d, e = 2.0, 1.5, 0.7
    p = np.array([[0, 0, -d], [w, 0, -d], [w, 0, e], [0, 0, e]], float)
    tri = np.array([[p[0], p[2], p[1]], [p[0], p[3], p[2]]])
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert np.all(n[:, 1] > 0)
    f_ref = RHO * G * w * d**2 / 2
    force, moment = hs.hydrostatic_force_and_moment(tri, RHO, G, [0, 0, -d])
    assert rel(force, [0, -f_ref, 0]) < EXACT
    # arm (w/2, 0, d/3) x (0, -F, 0) = (F d / 3, 0, -F w / 2)
    assert rel(moment, [f_ref * d / 3, 0, -f_ref * w / 2]) < EXACT
    per = hs.pressure_loads_per_triangle(tri, RHO, G)
    assert rel(per.sum(axis=0), force) < EXACT
    # each triangle is cut by the waterline; check one against its exact wet piece:
    # triangle (p0, p3, p2) = (0,0,-d), (0,0,e), (w,0,e): wet part is the triangle
    # (0,0,-d), (0,0,0), (w d/(d+e), 0, 0); mean depth d/3, area (w d/(d+e)) d / 2
    a = w * d / (d + e) * d / 2
    assert per[1] == pytest.approx([0, -RHO * G * (d / 3) * a, 0], rel=EXACT, abs=1e-9)
