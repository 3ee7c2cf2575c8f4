"""The chordal refinement of an implicit surface's mesh (geometry/marching.py
refine_chordal) and the fuselage hull's `chordal_tolerance` key.

A flat facet whose corners lie on a sphere of radius R departs from it by its sagitta,
about l^2 / (8 R) for an edge l: a mesh of uniform edge h leaves h^2 / (8 R), and one
refined to a chord height tol has edges near sqrt(8 R tol) on curved parts, so its
triangle count grows like 1 / tol while its departure falls below tol.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.geometry.hulls.fuselage import fuselage_estimate, fuselage_mesh, fuselage_phi_numpy
from eqsolve.geometry.marching import contour, is_closed_manifold, refine_chordal
from eqsolve.model.loader import problem_from_data

R = 0.3
BUNDLED = Path(__file__).resolve().parents[1] / "src/eqsolve/problems/ac313_1to5.toml"


def sphere(p):
    return np.linalg.norm(np.asarray(p, float), axis=1) - R


def departures(mesh, fn):
    """|phi| at every face centroid and every edge midpoint: the facets' departure."""
    v, f = mesh.vertices, mesh.faces
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    mid = 0.5 * (v[e[:, 0]] + v[e[:, 1]])
    return np.abs(fn(np.vstack([v[f].mean(axis=1), mid])))


def volume(mesh):
    t = mesh.vertices[mesh.faces]
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)


@pytest.fixture(scope="module")
def coarse():
    return contour(sphere, [-R] * 3, [R] * 3, 0.12)


def test_uniform_mesh_departs_by_its_sagitta(coarse):
    # the premise: edges ~0.12 m on R = 0.3 m sag by up to ~l^2/(8R) = 6 mm
    assert departures(coarse, sphere).max() > 2e-3


@pytest.mark.parametrize("tol", [1e-3, 2.5e-4])
def test_refined_sphere_within_tolerance_closed_and_wound(coarse, tol):
    m = refine_chordal(sphere, coarse, tol, min_edge=1e-4, passes=12)
    assert is_closed_manifold(m.faces)
    assert departures(m, sphere).max() <= tol
    assert np.allclose(np.abs(sphere(m.vertices)), 0.0, atol=1e-9)  # vertices projected
    # outward winding kept (positive volume), and the polyhedron inscribed: its volume
    # deficit is at most area x tolerance
    exact = 4.0 / 3.0 * np.pi * R**3
    assert 0.0 < exact - volume(m) <= 4.0 * np.pi * R**2 * tol


def test_triangle_count_grows_like_one_over_tolerance(coarse):
    n1 = len(refine_chordal(sphere, coarse, 1e-3, 1e-4, passes=12).faces)
    n4 = len(refine_chordal(sphere, coarse, 2.5e-4, 1e-4, passes=12).faces)
    # a factor 4 in tolerance: 4x the triangles, within the factor 2 that bisection's
    # all-or-nothing splits allow
    assert 2.0 <= n4 / n1 <= 8.0


def test_a_split_that_would_fold_is_not_made():
    """Two spheres in a smooth union meet in a tight concave ring (blend width 1 cm
    against 6 cm edges): a midpoint projected there can land beyond its neighbours and
    fold a face over, which a mesh read back as a hull would refuse as a surface passing
    through itself. The refined mesh stays closed and free of that at every tolerance."""
    from eqsolve.geometry.surface_checks import self_intersection

    def two(p):
        p = np.asarray(p, float)
        a = np.linalg.norm(p - [0.2, 0, 0], axis=1) - 0.25
        b = np.linalg.norm(p + [0.2, 0, 0], axis=1) - 0.25
        k = 0.01
        h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
        return b + (a - b) * h - k * h * (1.0 - h)

    m0 = contour(two, [-0.5, -0.3, -0.3], [0.5, 0.3, 0.3], 0.06)
    for tol in (1e-3, 3e-4):
        m = refine_chordal(two, m0, tol, min_edge=1e-3, passes=10)
        assert is_closed_manifold(m.faces)
        assert self_intersection(m.vertices, m.faces) is None
        assert len(m.faces) > 2 * len(m0.faces)


def test_min_edge_bounds_the_work_at_a_crease():
    # a cube's edges are creases no bisection flattens: the refinement stops at min_edge
    cube = lambda p: np.max(np.abs(np.asarray(p, float)), axis=1) - 0.2  # noqa: E731
    m0 = contour(cube, [-0.2] * 3, [0.2] * 3, 0.05)
    m = refine_chordal(cube, m0, 1e-5, min_edge=0.01, passes=20)
    assert is_closed_manifold(m.faces)
    v, f = m.vertices, m.faces
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    split_limit = 2 * 0.01  # an edge is split only while longer than min_edge
    assert len(m.faces) < len(m0.faces) * (0.05 / split_limit) ** 2 * 8


def _bundled(hull_changes):
    data = tomllib.loads(BUNDLED.read_text())
    data["body"]["hull"].update(hull_changes)
    return problem_from_data(data, "p.toml", check=False)


def test_fuselage_key_meshes_within_tolerance_and_estimate_covers_it():
    p = _bundled({"mesh_size": 0.05, "chordal_tolerance": 1e-3})
    hull = p.body.hull
    assert hull.chordal_tolerance == 1e-3
    uniform = fuselage_mesh(hull.fuselage, 0.05)
    m = fuselage_mesh(hull.fuselage, 0.05, 1e-3)
    fn = lambda q: fuselage_phi_numpy(q, hull.fuselage)  # noqa: E731
    assert departures(uniform, fn).max() > 2e-3
    d = departures(m, fn)
    # within the tolerance but where a split would fold its faces over (tight concave
    # corners between parts, which a finer mesh_size resolves): there the uniform
    # mesh's departure stays, no worse
    assert np.mean(d > 1e-3) < 1e-2
    assert d.max() <= departures(uniform, fn).max()
    assert is_closed_manifold(m.faces)
    # the cap check's estimate must not fall below what the mesher makes
    assert fuselage_estimate(hull.fuselage, 0.05, 1e-3)[0] >= len(m.faces)
    # both meshes lie within their departures of one surface, so their volumes differ
    # by at most area x (the uniform mesh's departure + tol); the facets cut the
    # convex blends, so the refined mesh encloses more
    t = uniform.vertices[uniform.faces]
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum()
    dv = volume(m) - volume(uniform)
    assert 0.0 < dv <= area * (departures(uniform, fn).max() + 1e-3)


@pytest.mark.parametrize("value, words", [(0.06, "not below mesh_size"), (-1.0, ""),
                                          ("fine", "")])
def test_fuselage_key_bad_values_name_the_field(value, words):
    with pytest.raises(InputError) as err:
        _bundled({"chordal_tolerance": value})
    assert "body.hull.chordal_tolerance" in str(err.value)
    assert words in str(err.value)
