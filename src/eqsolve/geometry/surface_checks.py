"""What is wrong with a triangle surface from a file, where, and how to fix it.

A surface that becomes a bag's membrane must be closed (every edge joins exactly two
triangles), one piece, consistently wound with its normals outward, and made of
triangles that are neither degenerate nor needles: its triangles are the finite
elements as given, and a needle's constant-strain element is stiff in one direction and
ill-conditioned in the other. surface_problem(vertices, faces) returns the first problem
found as one line of text (what, how many, where, the fix), or None for a good surface.
Nothing is repaired: a silent repair would change the user's design shape.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

# The aspect ratio of a triangle: sqrt(3)/4 * (longest edge)^2 / area, 1 for an
# equilateral triangle, sqrt(3) = 1.73 for a right isosceles one, growing without bound
# for a needle. The generated bag meshes stay at or below 3 (a cylinder's end caps; the
# sphere below 1.3). Far above that a constant-strain element is stiff across its
# short side and poorly conditioned, and it samples the membrane's strain along one
# direction only; a remesher with near-equilateral triangles fixes it. 20 leaves CAD
# exports that are merely uneven alone.
MAX_ASPECT_RATIO = 20.0
# A triangle whose area is below this fraction of its longest edge squared has no
# plane of its own (collinear or repeated vertices).
DEGENERATE_AREA = 1e-12
# Places listed in a message (holes, flipped faces).
MAX_PLACES = 3


def _where(p) -> str:
    return "(" + ", ".join(f"{c:.4g}" for c in p) + ")"


def _places(points) -> str:
    points = list(points)
    text = ", ".join(_where(p) for p in points[:MAX_PLACES])
    return text + (", ..." if len(points) > MAX_PLACES else "")


def triangle_quality(vertices, faces):
    """(aspect ratio (m,), area (m,), longest edge (m,)) of every triangle; aspect is
    inf for a degenerate triangle."""
    t = np.asarray(vertices, float)[np.asarray(faces, np.int64)]
    e = np.stack([t[:, 1] - t[:, 0], t[:, 2] - t[:, 1], t[:, 0] - t[:, 2]], axis=1)
    longest = np.sqrt((e * e).sum(axis=2).max(axis=1))
    area = 0.5 * np.linalg.norm(np.cross(e[:, 0], -e[:, 2]), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        aspect = np.where(area > DEGENERATE_AREA * longest**2,
                          np.sqrt(3.0) / 4.0 * longest**2 / area, np.inf)  # fmt: skip
    return aspect, area, longest


def surface_problem(vertices, faces, scale=1.0, units="m", elements=True) -> str | None:
    """The first problem of a surface meant to be a closed, outward membrane, or None.

    vertices : (n, 3) float, faces : (m, 3) int (as read, before any repair)
    scale    : the factor to metres the coordinates in the message are multiplied by
    units    : their unit in the message
    elements : its triangles are finite elements (a bag): also refuse degenerate and
               needle triangles and a surface in several pieces. False (a hull: a
               boundary only, often in several closed parts) checks the topology only
    Checks, in order: triangles at all; degenerate triangles; holes (edges of one
    triangle); non-manifold edges (of three or more); separate pieces; faces wound
    against their neighbours; inward normals; needle triangles (MAX_ASPECT_RATIO).
    """
    v = np.asarray(vertices, float) * float(scale)
    f = np.asarray(faces, np.int64).reshape(-1, 3)
    m = len(f)
    if m == 0:
        return "holds no triangles"
    aspect, _, _ = triangle_quality(v, f)
    centroid = v[f].mean(axis=1)

    bad = np.flatnonzero(~np.isfinite(aspect))
    if len(bad) and elements:
        return (f"has degenerate triangles: {len(bad)} of its {m} have zero area (repeated "
                f"or collinear vertices), the first at {_where(centroid[bad[0]])} {units}: "
                "remove them (trimesh: mesh.update_faces(mesh.nondegenerate_faces()); "
                "mesh.remove_unreferenced_vertices()) or remesh")  # fmt: skip

    # every undirected edge and the triangles that hold it
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    owner = np.tile(np.arange(m), 3)
    undirected = np.sort(directed, axis=1)
    keys, inverse, counts = np.unique(undirected, axis=0, return_inverse=True,
                                      return_counts=True)  # fmt: skip
    inverse = inverse.reshape(-1)
    open_edges = keys[counts == 1]
    if len(open_edges):
        holes = _loops(open_edges, len(v))
        where = [v[np.unique(loop)].mean(axis=0) for loop in holes]
        sizes = ", ".join(str(len(loop)) for loop in holes[:MAX_PLACES])
        return (f"is not closed: {len(holes)} hole{'s' if len(holes) != 1 else ''} "
                f"({len(open_edges)} edges that belong to one triangle only; "
                f"{'the first ' if len(holes) > MAX_PLACES else ''}edges per hole: {sizes}) "
                f"around {_places(where)} {units}: close them in the CAD export (a solid, "
                "not a surface body), or with trimesh: mesh.fill_holes() for small ones "
                "(trimesh's repairs need networkx)")
    many = np.flatnonzero(counts > 2)
    if len(many):
        first = v[keys[many[0]]].mean(axis=0)
        return (f"is not a manifold surface: {len(many)} edges belong to three or more "
                f"triangles (the first at {_where(first)} {units}): remove duplicate, "
                "internal or touching faces (trimesh: mesh.update_faces("
                "mesh.unique_faces())) so that each edge joins exactly two triangles")

    # every edge joins two faces: pair them; the pair agrees on the outside when it runs
    # the edge in opposite directions
    order = np.argsort(inverse, kind="stable")
    a, b = order[0::2], order[1::2]
    fa, fb = owner[a], owner[b]
    agree = directed[a, 0] != directed[b, 0]
    n_parts, part = connected_components(
        coo_matrix((np.ones(len(fa)), (fa, fb)), shape=(m, m)), directed=False)
    if n_parts > 1 and elements:
        sizes = np.bincount(part)
        where = [centroid[part == k].mean(axis=0) for k in np.argsort(-sizes)]
        listed = ", ".join(str(s) for s in sorted(sizes, reverse=True)[:MAX_PLACES])
        return (f"holds {n_parts} separate closed surfaces ({listed}"
                f"{', ...' if n_parts > MAX_PLACES else ''} triangles) around "
                f"{_places(where)} {units}: one bag per file")
    if not agree.all():
        flip = _orientation(m, fa, fb, agree, part)
        if flip is None:
            return ("is not orientable (a Moebius-like surface): no winding of its faces "
                    "makes every neighbour agree on which side is outside; re-export it")
        # in each piece, the winding that encloses a positive volume is the outward one
        fixed = f.copy()
        fixed[flip] = fixed[flip][:, [0, 2, 1]]
        flipped = flip.copy()
        for k in range(n_parts):
            if not _volume(v, fixed[part == k]) > 0:
                flipped[part == k] = ~flip[part == k]
        idx = np.flatnonzero(flipped)
        return (f"is not consistently oriented: {len(idx)} of its {m} triangles are wound "
                f"against their neighbours (flipped faces, around "
                f"{_places(centroid[idx])} {units}): re-export with consistent normals, or "
                "with trimesh: trimesh.repair.fix_normals(mesh) (needs networkx)")
    for k in range(n_parts):
        vol = _volume(v, f[part == k])
        if not vol > 0.0:
            what = "it encloses" if n_parts == 1 else (
                f"its part of {np.count_nonzero(part == k)} triangles around "
                f"{_where(centroid[part == k].mean(axis=0))} {units} encloses")
            return (f"has inward normals ({what} {vol:.4g} m^3, negative: every face is "
                    "wound clockwise seen from outside): reverse the winding (trimesh: "
                    "mesh.invert()) so that the normals face the water")
    over = np.flatnonzero(aspect > MAX_ASPECT_RATIO)
    if len(over) and elements:
        k = int(np.argmax(aspect))
        return (f"has needle triangles: {len(over)} of its {m} triangles have an aspect "
                f"ratio above {MAX_ASPECT_RATIO:g}, the worst {aspect[k]:.3g} at "
                f"{_where(centroid[k])} {units} (1 is equilateral): its triangles are the "
                "membrane's elements, so remesh it with near-equilateral triangles (an "
                "isotropic remesher: MeshLab, gmsh, or the CAD tool's FE mesher)")
    return None


def _volume(v, f) -> float:
    t = v[f]
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)


def _loops(edges, n_vertices) -> list:
    """The boundary edges (k, 2) grouped into connected loops, largest first."""
    e = np.asarray(edges, np.int64)
    g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n_vertices, n_vertices))
    _, label = connected_components(g, directed=False)
    groups = {}
    for i, lab in enumerate(label[e[:, 0]]):
        groups.setdefault(int(lab), []).append(e[i])
    return sorted((np.array(x) for x in groups.values()), key=len, reverse=True)


def _orientation(m, fa, fb, agree, part):
    """(m,) bool: the faces to flip so that every neighbouring pair agrees, relative to
    the first face of each piece (`part`: the piece of each face), or None when no such
    choice exists."""
    g = coo_matrix((np.ones(len(fa)), (fa, fb)), shape=(m, m)).tocsr()
    g = g + g.T
    # flip[child] = flip[parent] xor (the pair disagrees)
    disagree = {}
    for x, y, ok in zip(fa.tolist(), fb.tolist(), agree.tolist()):
        disagree[(x, y)] = disagree[(y, x)] = not ok
    flip = np.zeros(m, bool)
    for root in np.unique(part, return_index=True)[1]:
        order, parent = breadth_first_order(g, int(root), directed=False,
                                            return_predecessors=True)  # fmt: skip
        for node in order[1:]:
            p = parent[node]
            flip[node] = flip[p] ^ disagree[(p, node)]
    if np.any((flip[fa] ^ flip[fb]) != ~agree):
        return None
    return flip


def self_intersection(vertices, faces, scale=1.0) -> str | None:
    """Where detectable, a surface that passes through itself: just outside a face of a
    sound closed surface the winding number is 0 and just inside 1; a face that lies
    inside another part of the surface (two shells overlap, or the skin crosses itself)
    sees 1 and 2 (or -1 and 0). A face is flagged only when both sides are off, so that
    a point pushed across a tight crease of a sound surface is not. None when no face is
    flagged; for a closed, consistently wound, outward surface only."""
    import igl

    V = np.ascontiguousarray(vertices, float)
    F = np.ascontiguousarray(faces, np.int64)
    tri = V[F]
    c = tri.mean(axis=1)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1)
    n = n / np.where(length > 0, length, 1.0)[:, None]
    # a hundredth of each face's own size: off the face, but not across a neighbour
    eps = (1e-2 * np.sqrt(0.5 * length))[:, None]
    w_out = igl.fast_winding_number(V, F, np.ascontiguousarray(c + eps * n))
    w_in = igl.fast_winding_number(V, F, np.ascontiguousarray(c - eps * n))
    bad = (np.abs(w_out) > 0.5) & (np.abs(w_in - 1.0) > 0.5)
    if not bad.any():
        return None
    return (f"passes through itself: beside {int(bad.sum())} triangles the surface "
            f"encloses the space twice or not at all, near {_places(c[bad] * scale)}: merge "
            "the overlapping parts into one solid (a boolean union) before exporting")
