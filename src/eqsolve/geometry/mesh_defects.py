"""What is wrong with a surface mesh from CAD, where, and how to repair it.

Each finder returns None for a sound mesh or one sentence: the defect, how many, where
(body-frame coordinates of the first few, in the file's units), and the repair. The
mesh readers (geometry/hulls/mesh_file.py, the mesh bags) raise the first one as the
error of the `file` key, so `eqsolve check` and a run say the same thing.
"""

from __future__ import annotations

import numpy as np
import trimesh

#: Places listed in a message.
SHOWN = 3


def _where(points) -> str:
    pts = np.asarray(points, float).reshape(-1, 3)[:SHOWN]
    return ", ".join("(" + ", ".join(f"{v:.4g}" for v in p) + ")" for p in pts)


def _directed_edge_counts(mesh):
    """(unique undirected edges (k, 2), faces using each, uses in the (a < b) direction)."""
    e = mesh.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    forward = e[:, 0] < e[:, 1]
    key = np.sort(e, axis=1)
    uniq, inv, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    fwd = np.bincount(inv.reshape(-1), weights=forward, minlength=len(uniq))
    return uniq, count, fwd


def holes(mesh) -> str | None:
    """Boundary edges (used by one triangle): the holes, as closed loops."""
    uniq, count, _ = _directed_edge_counts(mesh)
    open_edges = uniq[count == 1]
    if not len(open_edges):
        return None
    # loops: connected components of the boundary edges
    comps = trimesh.graph.connected_components(open_edges, min_len=1)
    centres = [mesh.vertices[c].mean(axis=0) for c in comps]
    sizes = sorted((len(c) for c in comps), reverse=True)
    return (f"is not closed: {len(comps)} hole{'s' if len(comps) != 1 else ''} "
            f"({len(open_edges)} edges that belong to one triangle only; loops of "
            f"{', '.join(map(str, sizes[:SHOWN]))} vertices) near {_where(centres)}: export "
            "the surface as a closed (watertight) solid, or fill the holes with trimesh: "
            "m = trimesh.load(FILE); trimesh.repair.fill_holes(m); m.export(FILE)")


def non_manifold(mesh) -> str | None:
    """Edges shared by more than two triangles."""
    uniq, count, _ = _directed_edge_counts(mesh)
    bad = uniq[count > 2]
    if not len(bad):
        return None
    mid = mesh.vertices[bad].mean(axis=1)
    return (f"is not manifold: {len(bad)} edges are shared by more than two triangles, "
            f"near {_where(mid)}: export each solid as a separate closed shell, or split "
            "touching parts apart")


def flipped_faces(mesh) -> str | None:
    """Neighbouring triangles that disagree on which side is outside (an edge used twice
    in the same direction)."""
    uniq, count, fwd = _directed_edge_counts(mesh)
    two = count == 2
    bad = uniq[two & (fwd != 1)]
    if not len(bad):
        return None
    mid = mesh.vertices[bad].mean(axis=1)
    return (f"is not consistently oriented: {len(bad)} edges join triangles whose normals "
            f"disagree (flipped faces) near {_where(mid)}: re-orient them with trimesh: "
            "m = trimesh.load(FILE); trimesh.repair.fix_winding(m); m.export(FILE)")


def inverted(mesh) -> str | None:
    """A closed, consistent mesh whose normals point inwards (negative volume)."""
    vol = float(mesh.volume)
    if vol > 0.0:
        return None
    return (f"has inward normals (enclosed volume {vol:.4g} in the file's units^3): "
            "flip its faces so that they face the water, e.g. with trimesh: "
            "m = trimesh.load(FILE); m.invert(); m.export(FILE)")


def worst_triangle(mesh):
    """(aspect ratio, centre) of the worst triangle: its longest edge over its shortest
    altitude (2 / sqrt(3) = 1.155 for an equilateral one; inf for a degenerate one)."""
    tri = mesh.triangles
    edges = np.linalg.norm(tri[:, [1, 2, 0]] - tri, axis=2)
    longest = edges.max(axis=1)
    area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(area > 0, longest**2 / (2 * area), np.inf)
    i = int(np.argmax(ratio))
    return float(ratio[i]), tri[i].mean(axis=0)


def self_intersections(mesh) -> str | None:
    """Where detectable: just outside a face of a sound closed mesh the winding number is
    0 and just inside 1; where the surface passes through itself, a point beside some
    face sees 2 or -1 (two nested or crossing layers)."""
    import igl

    c = mesh.triangles_center
    n = mesh.face_normals
    eps = 1e-4 * float(np.max(mesh.extents))
    V = np.ascontiguousarray(mesh.vertices, float)
    F = np.ascontiguousarray(mesh.faces, np.int64)
    w_out = igl.fast_winding_number(V, F, np.ascontiguousarray(c + eps * n))
    w_in = igl.fast_winding_number(V, F, np.ascontiguousarray(c - eps * n))
    bad = (np.abs(w_out) > 0.5) | (np.abs(w_in - 1) > 0.5)
    if not bad.any():
        return None
    return (f"intersects itself: beside {int(bad.sum())} triangles the surface encloses "
            f"the space twice or not at all, near {_where(c[bad])}: merge the overlapping "
            "parts into one solid (a boolean union) before exporting")


def defects(mesh) -> list[str]:
    """Every defect found in a trimesh.Trimesh, the topological ones first."""
    found = [f(mesh) for f in (holes, non_manifold, flipped_faces)]
    found = [x for x in found if x]
    if not found:
        flipped = inverted(mesh)  # (the winding test below assumes outward normals)
        found += [flipped] if flipped else [x for x in (self_intersections(mesh),) if x]
    return found
