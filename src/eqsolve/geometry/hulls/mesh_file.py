"""Hull kind "mesh": a closed triangle mesh read from `file` (any format trimesh reads), times `scale`.

It has no implicit description, so flexible bags cannot touch it (contact needs phi).
Nothing is repaired: a mesh that is not watertight, not consistently wound, or
wound inwards is refused with the reason.
"""

from __future__ import annotations

import functools
import os
import stat
from pathlib import Path

import numpy as np
import trimesh

from eqsolve.geometry.inside import mesh_depth_function
from eqsolve.geometry.kinds import HullKind, ParameterError
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.primitives import positive


# A mesh file is read whole into memory by trimesh: 64 MiB is about 1.3 million
# triangles of binary STL, beyond the default element cap anyway.
MAX_MESH_FILE_BYTES = 64 << 20
# The factor from the file's units to metres: from micrometres to thousands of km.
MESH_SCALE = (1.0e-6, 1.0e6)


def _regular_file(name, path) -> Path:
    """`path` resolved, checked to be a regular file below the size cap, without opening it.

    A FIFO or a device would block or never end, a directory is no mesh; a symlink
    loop, a name too long for the file system and every other OSError are bad input.
    """
    try:
        path = Path(path).resolve()
        info = os.stat(path)
    except FileNotFoundError:
        raise ParameterError("file", f"mesh file {name!r} not found (looked for {path})") from None
    except (OSError, RuntimeError) as err:  # RuntimeError: a symlink loop in resolve()
        why = getattr(err, "strerror", None) or str(err)
        raise ParameterError("file", f"cannot open mesh file {name!r}: {why}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ParameterError("file", f"mesh file {name!r} is not a regular file ({path})")
    if info.st_size > MAX_MESH_FILE_BYTES:
        raise ParameterError(
            "file",
            f"mesh file {path} is {info.st_size} bytes, more than the limit of "
            f"{MAX_MESH_FILE_BYTES} ({MAX_MESH_FILE_BYTES >> 20} MiB)",
        )
    return path


@functools.lru_cache(maxsize=8)
def _load(path: Path, mtime_ns: int, size: int):
    """The trimesh of a regular file (cached by path, mtime and size)."""
    try:
        return trimesh.load(str(path), force="mesh", process=True)
    except Exception as err:  # noqa: BLE001 - any reader failure is bad input
        raise ParameterError("file", f"cannot read mesh file {path}: {_one_line(err)}") from None


def _trimesh(path):
    path = _regular_file(str(path), path)
    info = os.stat(path)
    return _load(path, info.st_mtime_ns, info.st_size)


def _one_line(err) -> str:
    return " ".join(str(err).split()) or type(err).__name__


def read(t) -> dict:
    name = t.string("file", max_chars=4096)  # a path; the file system has its own limits
    path = _regular_file(name, t.file.parent / name)
    mesh = _trimesh(path)
    if len(getattr(mesh, "faces", ())) == 0:
        raise ParameterError("file", f"mesh file {path} holds no triangles")
    scale = t.number("scale", default=1.0, gt=0.0, ge=MESH_SCALE[0], le=MESH_SCALE[1])
    t.check_extent("scale", np.asarray(mesh.bounds, float) * scale, f"mesh file {path} scaled")
    return dict(file=path, scale=scale)


def validate(hull) -> None:
    if hull.file is None:
        raise ParameterError("file", "a mesh hull needs a file")
    try:
        positive("scale", hull.scale)
    except ValueError as err:
        raise ParameterError("scale", str(err)) from None


def check(hull) -> None:
    """The user's mesh is closed, consistently wound and outward: what is wrong, where,
    and the fix (geometry.surface_checks); trimesh's own tests as a second opinion."""
    mesh = _trimesh(hull.file)
    from eqsolve.geometry.surface_checks import surface_problem

    problem = surface_problem(mesh.vertices, mesh.faces, scale=hull.scale, elements=False)
    if problem is not None:
        raise ParameterError("file", f"mesh {hull.file} {problem}")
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
    tm = _trimesh(path)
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


def estimate(hull):
    return float(len(_trimesh(hull.file).faces)), 0.0


def depth(hull, hmesh):
    return mesh_depth_function(hmesh)


KIND = HullKind(
    name="mesh", keys=("kind", "file", "scale"),
    read=read, validate=validate, mesh=mesh, phi=None, depth=depth, check=check,
    estimate=estimate,
)  # fmt: skip
