"""The sampled contact implicit of a triangle mesh (geometry/grid_implicit.py).

Reference values:
- the exact signed distance of a sphere |p - c| - R, of a box and of a closed cylinder
  (geometry/sdf.py: box_distance, cylinder_distance, the sharp shapes' closed forms);
- a mesh with its vertices on a sphere of radius R lies inside it by at most the height
  of the spherical cap over a facet's circumcircle, s = R - sqrt(R^2 - r_c^2) ~ r_c^2 /
  (2 R), r_c the facet's circumradius; on a cylinder's round side, by the sagitta of
  the chord l across it, l^2 / (8 R) (the height of a circular segment);
- the spline's derivatives are those of its basis: central differences of phi and of
  grad phi converge to them as the step^2.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from eqsolve.geometry.grid_implicit import (
    GridImplicit,
    build_grid_implicit,
    saturate,
    signed_distance,
)
from eqsolve.geometry.primitives import box_mesh, cylinder_mesh
from eqsolve.geometry.sdf import box_distance, cylinder_distance

RNG = np.random.default_rng(7)


def unit_vectors(n):
    v = RNG.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None]


@pytest.fixture(scope="module")
def sphere():
    R = 0.3
    m = trimesh.creation.icosphere(subdivisions=4, radius=R)  # 5120 triangles
    h = 0.5 * float(np.median(m.edges_unique_length))
    return R, m, build_grid_implicit(m.vertices, m.faces, h)


def test_sphere_zero_level_within_the_sagitta(sphere):
    R, m, g = sphere
    tri = m.triangles
    a, b, c = (np.linalg.norm(tri[:, i] - tri[:, j], axis=1) for i, j in ((1, 2), (2, 0), (0, 1)))
    r_c = a * b * c / (4 * m.area_faces)
    sagitta = float(R - np.sqrt(R**2 - r_c.max() ** 2))
    P = R * unit_vectors(4000)  # on the analytic sphere
    phi, grad = g.evaluate(P, order=1)
    # |grad| ~ 1, so |phi| is the distance to the zero level to first order
    assert np.abs(phi).max() < sagitta
    assert np.abs(np.linalg.norm(grad, axis=1) - 1).max() < 0.02
    # the normal is the sphere's
    assert np.min(np.einsum("ij,ij->i", grad / np.linalg.norm(grad, axis=1)[:, None],
                            P / R)) > 0.999


def test_sphere_sign_and_distance_off_the_surface(sphere):
    R, m, g = sphere
    u = unit_vectors(2000)
    for offset in (-2 * g.h, -0.5 * g.h, 0.5 * g.h, 2 * g.h):
        phi = g.evaluate((R + offset) * u, order=0)
        assert np.all(np.sign(phi) == np.sign(offset))
        # against the saturated exact distance (the spline reproduces f = D q(d / D))
        assert np.abs(phi - saturate(offset, g.band)).max() < 1.5e-3 * R
    # far outside (beyond the band) and deep inside: the saturated constants
    assert np.allclose(g.evaluate(3 * R * u, order=0), 32 / 45 * g.band)
    assert np.allclose(g.evaluate(np.zeros((1, 3)), order=0), -32 / 45 * g.band)


def test_gradient_and_hessian_against_central_differences(sphere):
    R, m, g = sphere
    P = (R + RNG.uniform(-0.02, 0.02, size=(50, 1))) * unit_vectors(50)
    # at cell centres: the spline is a polynomial within a cell, so central differences
    # with steps below h / 2 converge as step^2 (across a knot the Hessian's slope jumps)
    P = g.origin + (np.floor((P - g.origin) / g.h) + 0.5) * g.h
    assert 1e-3 < 0.5 * g.h
    _, grad, hess = g.evaluate(P, order=2)
    errs = []
    for step in (1e-3, 5e-4):
        fd_g = np.empty_like(grad)
        fd_h = np.empty_like(hess)
        for k in range(3):
            e = np.zeros(3)
            e[k] = step
            fd_g[:, k] = (g.evaluate(P + e, 0) - g.evaluate(P - e, 0)) / (2 * step)
            fd_h[:, :, k] = (g.evaluate(P + e, 1)[1] - g.evaluate(P - e, 1)[1]) / (2 * step)
        errs.append((np.abs(fd_g - grad).max(), np.abs(fd_h - hess).max()))
    (g1, h1), (g2, h2) = errs
    # second order: halving the step divides the error by about 4
    assert g2 < g1 / 3 and h2 < h1 / 3
    assert g2 < 1e-4 and h2 < 1e-2 * np.abs(hess).max()
    assert np.allclose(hess, np.swapaxes(hess, 1, 2))


def test_box_and_cylinder_against_their_exact_distances():
    c, size = np.array([0.1, -0.2, 0.05]), np.array([1.0, 0.6, 0.4])
    box = box_mesh(c, size, 0.05)
    g = build_grid_implicit(box.vertices, box.faces, 0.01)
    # points at 3 h from the flat faces, away from the edges (where the spline rounds
    # the sharp edge over about h)
    P = c + RNG.uniform(-0.5, 0.5, size=(3000, 3)) * (size + 0.1)
    d = box_distance(P, c, size)
    q = np.abs(P - c) - size / 2
    # one face nearest by 3 h (away from the medial surfaces inside and the edges)
    qs = np.sort(q, axis=1)
    flat = (qs[:, -2] < -3 * g.h) & (qs[:, -1] - qs[:, -2] > 3 * g.h)
    assert flat.sum() > 300
    phi = g.evaluate(P[flat], 0)
    # the cubic interpolation of the saturated distance: within half the band (where
    # f = D q(d / D) is nearly d), to 1 % of h; nearer the saturation, where q bends, 5 %
    err = np.abs(phi - saturate(d[flat], g.band))
    assert err[np.abs(d[flat]) < 0.5 * g.band].max() < 0.01 * g.h
    assert err.max() < 0.05 * g.h
    assert np.all(np.sign(phi[np.abs(d[flat]) > g.h]) == np.sign(d[flat][np.abs(d[flat]) > g.h]))

    axis, R, L = np.array([1.0, 0.0, 0.0]), 0.2, 0.8
    cyl = cylinder_mesh(np.zeros(3), axis, R, L, 0.02)
    h = 0.5 * float(np.median(trimesh.Trimesh(cyl.vertices, cyl.faces).edges_unique_length))
    g = build_grid_implicit(cyl.vertices, cyl.faces, h)
    sagitta = 0.02**2 / (8 * R)
    x = RNG.uniform(-0.3, 0.3, 2000)
    t = RNG.uniform(0, 2 * np.pi, 2000)
    P = np.stack([x, R * np.cos(t), R * np.sin(t)], 1)  # on the round side
    assert np.abs(g.evaluate(P, 0)).max() < 2 * sagitta
    for off in (-3 * h, 3 * h):
        Q = np.stack([x, (R + off) * np.cos(t), (R + off) * np.sin(t)], 1)
        phi = g.evaluate(Q, 0)
        assert np.all(np.sign(phi) == np.sign(off))
        d = cylinder_distance(Q, np.zeros(3), axis, R, L)
        assert np.abs(phi - saturate(d, g.band)).max() < 2 * sagitta


def _u_block(slot_width, depth=0.3, width=0.5, thickness=0.4):
    """A block with a slot cut from its top: a pocket (non-convex)."""
    from shapely.geometry import Polygon

    w, s = width / 2, slot_width / 2
    poly = Polygon([(-w, 0), (w, 0), (w, depth + 0.1), (s, depth + 0.1), (s, 0.1),
                    (-s, 0.1), (-s, depth + 0.1), (-w, depth + 0.1)])
    return trimesh.creation.extrude_polygon(poly, thickness)


def test_a_pocket_is_outside_and_the_walls_inside():
    m = _u_block(0.1)
    assert m.is_watertight and m.volume > 0
    g = build_grid_implicit(m.vertices, m.faces, 0.01)
    # in the slot (outside the solid, 5 cm from either wall), in each wall, below the slot
    pts = np.array([[0.0, 0.3, 0.2], [0.0, 0.15, 0.2], [0.15, 0.3, 0.2], [-0.15, 0.3, 0.2],
                    [0.0, 0.05, 0.2]])
    d = signed_distance(m.vertices, m.faces, pts)
    phi = g.evaluate(pts, 0)
    assert list(np.sign(phi)) == [1, 1, -1, -1, -1] == list(np.sign(d))
    assert np.abs(phi - saturate(d, g.band)).max() < 0.05 * g.h  # near the saturation


def test_a_thin_plate_is_resolved_at_a_third_of_its_thickness():
    t = 0.012
    plate = trimesh.creation.box(extents=[0.6, 0.4, t])
    g = build_grid_implicit(plate.vertices, plate.faces, t / 3)
    xy = RNG.uniform(-0.25, 0.25, size=(500, 2)) * [1, 0.6]
    mid = np.column_stack([xy, np.zeros(500)])
    assert np.all(g.evaluate(mid, 0) < -0.3 * t)  # the plate's midplane is inside
    for z in (0.6 * t, -0.6 * t):
        phi = g.evaluate(np.column_stack([xy, np.full(500, z)]), 0)
        assert np.all(phi > 0) and np.abs(phi - 0.1 * t).max() < 0.05 * t


def test_arrays_round_trip(sphere):
    _, _, g = sphere
    back = GridImplicit.from_arrays(g.arrays())
    P = RNG.normal(size=(100, 3)) * 0.3
    assert np.array_equal(back.evaluate(P, 2)[2], g.evaluate(P, 2)[2])


def test_non_finite_points_give_nan_not_an_index_error(sphere):
    _, _, g = sphere
    phi, grad, hess = g.evaluate(np.array([[np.nan, 0, 0], [0.3, 0, 0], [np.inf, 1, 1]]))
    assert np.isnan(phi[[0, 2]]).all() and np.isfinite(phi[1])
    assert np.isnan(grad[0]).all() and np.isnan(hess[2]).all()
