"""Hull kind "mesh": a closed triangle mesh read from `file` (any format trimesh reads), times `scale`.

It has no implicit description, so flexible bags cannot touch it (contact needs phi).
Nothing is repaired: a mesh that is not watertight, not consistently wound, or
wound inwards is refused with the reason.
"""

from __future__ import annotations

import numpy as np
import trimesh

from eqsolve.geometry.inside import mesh_depth_function
from eqsolve.geometry.kinds import HullKind, ParameterError
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.primitives import positive


def read(t) -> dict:
    name = t.string("file")
    path = (t.file.parent / name).resolve()
    if not path.is_file():
        raise ParameterError("file", f"mesh file {name!r} not found (looked for {path})")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as err:  # noqa: BLE001 - any reader failure is bad input
        raise ParameterError("file", f"cannot read mesh file {path}: {err}")
    if len(getattr(mesh, "faces", ())) == 0:
        raise ParameterError("file", f"mesh file {path} holds no triangles")
    return dict(file=path, scale=t.number("scale", default=1.0, gt=0.0))


def validate(hull) -> None:
    if hull.file is None:
        raise ParameterError("file", "a mesh hull needs a file")
    try:
        positive("scale", hull.scale)
    except ValueError as err:
        raise ParameterError("scale", str(err)) from None


def check(hull) -> None:
    """The user's mesh is closed, consistently wound and outward (trimesh's own tests)."""
    mesh = trimesh.load(hull.file, force="mesh")
    if not mesh.is_watertight:
        edges = trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1)
        raise ParameterError(
            "file",
            f"mesh {hull.file} is not closed: {len(edges)} edges belong to one triangle only "
            "(the hull must be watertight to enclose a volume)",
        )
    if not mesh.is_winding_consistent:
        raise ParameterError(
            "file",
            f"mesh {hull.file} is not consistently oriented: neighbouring triangles disagree "
            "on which side is outside",
        )
    if not mesh.volume > 0.0:
        raise ParameterError(
            "file",
            f"mesh {hull.file} has inward normals (enclosed volume {mesh.volume:.4g} m^3 "
            "before scaling): flip its faces so that they face the water",
        )


def load_mesh_file(path, scale) -> TriMesh:
    """A closed, outward mesh read by trimesh and scaled; ParameterError("file") otherwise."""
    try:
        tm = trimesh.load(str(path), force="mesh", process=True)
    except Exception as err:  # noqa: BLE001 - any reader failure is bad input
        raise ParameterError("file", f"cannot read mesh file {path}: {err}") from err
    if len(getattr(tm, "faces", ())) == 0:
        raise ParameterError("file", f"mesh file {path} holds no triangles")
    if not tm.is_watertight:
        raise ParameterError(
            "file", f"mesh file {path} is not watertight (closed): it cannot enclose a volume"
        )
    if not tm.is_winding_consistent:
        raise ParameterError(
            "file", f"mesh file {path} is not consistently wound (mixed face orientations)"
        )
    v = np.asarray(tm.vertices, float) * float(scale)
    f = np.asarray(tm.faces, np.int64)
    vol = float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6)
    if not vol > 0.0:
        raise ParameterError(
            "file",
            f"mesh file {path} encloses a volume of {vol:g} m^3 (after scaling): its normals "
            "point inwards; reverse the face winding",
        )
    return TriMesh(v, f)


def mesh(hull):
    return load_mesh_file(hull.file, hull.scale)


def depth(hull, hmesh):
    return mesh_depth_function(hmesh)


KIND = HullKind(
    name="mesh", keys=("kind", "file", "scale"),
    read=read, validate=validate, mesh=mesh, phi=None, depth=depth, check=check,
)  # fmt: skip
