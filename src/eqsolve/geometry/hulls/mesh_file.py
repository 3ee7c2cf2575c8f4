"""Hull kind "mesh": a closed triangle mesh read from `file` (any format trimesh reads), times `scale`.

Its contact implicit is sampled from the mesh (geometry/grid_implicit.py): the
saturated signed distance on a narrow band of a grid of spacing `contact_resolution`
(default: half the median edge length, within [DEFAULT_RESOLUTION_RANGE]),
interpolated by cubic B-splines. It is built once per mesh content and spacing and
kept in the cache folder beside the compiled kernels (implicit_<hash>.npz).
Nothing is repaired: a mesh that is not watertight, not consistently wound, or
wound inwards is refused with the reason.
"""

from __future__ import annotations

import functools
import hashlib
import os
import stat
from pathlib import Path

import numpy as np
import trimesh

from eqsolve.geometry.grid_implicit import (
    BAND_SPACINGS,
    BRICK,
    GridImplicit,
    build_grid_implicit,
)
from eqsolve.geometry.inside import mesh_depth_function
from eqsolve.geometry.surface_checks import self_intersection, surface_problem
from eqsolve.geometry.kinds import HullKind, ParameterError
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.primitives import positive


# A mesh file is read whole into memory by trimesh: 64 MiB is about 1.3 million
# triangles of binary STL, beyond the default element cap anyway.
MAX_MESH_FILE_BYTES = 64 << 20
# The factor from the file's units to metres: from micrometres to thousands of km.
MESH_SCALE = (1.0e-6, 1.0e6)
# The default grid spacing of the contact implicit is half the median edge length
# (the implicit then resolves every facet), clamped to this range relative to the
# mesh's largest dimension: not finer than 1/2000 of it (memory), not coarser than 1/100.
DEFAULT_RESOLUTION_RANGE = (1.0 / 2000.0, 1.0 / 100.0)
# Bump when the construction of the implicit changes: cached grids of older versions
# are then rebuilt, not read.
IMPLICIT_VERSION = 3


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
    resolution = t.number("contact_resolution", default=None, gt=0.0)
    if resolution is not None:
        extent = float(np.max(np.ptp(np.asarray(mesh.vertices, float), axis=0))) * scale
        lo = DEFAULT_RESOLUTION_RANGE[0] * extent
        if not lo <= resolution <= 0.25 * extent:
            raise ParameterError(
                "contact_resolution",
                f"{resolution:g} m is outside [{lo:.3g}, {0.25 * extent:.3g}] m "
                f"(1/2000 to 1/4 of the mesh's largest dimension, {extent:.3g} m)",
            )
    return dict(file=path, scale=scale, contact_resolution=resolution)


def validate(hull) -> None:
    if hull.file is None:
        raise ParameterError("file", "a mesh hull needs a file")
    try:
        positive("scale", hull.scale)
    except ValueError as err:
        raise ParameterError("scale", str(err)) from None


def check(hull) -> None:
    """The user's mesh is closed, consistently wound, outward and does not pass through
    itself: what is wrong, where, and the fix (geometry.surface_checks); trimesh's own
    tests as a second opinion."""
    mesh = _trimesh(hull.file)
    problem = surface_problem(mesh.vertices, mesh.faces, scale=hull.scale, elements=False)
    if problem is None:
        problem = self_intersection(mesh.vertices, mesh.faces, scale=hull.scale)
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
    """(triangles, grid nodes of the contact implicit's narrow band): the band is about
    2 (D + 2 h + brick diagonal) thick over the surface's area."""
    tm = _trimesh(hull.file)
    h = contact_resolution(hull)
    thickness = 2.0 * (BAND_SPACINGS + 2.0 + np.sqrt(3.0) * BRICK) * h
    area = float(tm.area) * hull.scale**2
    return float(len(tm.faces)), area * thickness / h**3


def contact_resolution(hull) -> float:
    """The grid spacing of the contact implicit, m: `contact_resolution`, or half the
    median edge length clamped to DEFAULT_RESOLUTION_RANGE of the largest dimension."""
    if getattr(hull, "contact_resolution", None) is not None:
        return float(hull.contact_resolution)
    tm = _trimesh(hull.file)
    v = np.asarray(tm.vertices, float) * hull.scale
    extent = float(np.max(np.ptp(v, axis=0)))
    edges = np.asarray(tm.edges_unique_length, float) * hull.scale
    h = 0.5 * float(np.median(edges))
    lo, hi = DEFAULT_RESOLUTION_RANGE
    return float(np.clip(h, lo * extent, hi * extent))


@functools.lru_cache(maxsize=4)
def _implicit(key: str, path: Path, scale: float, h: float) -> GridImplicit:
    from eqsolve.jit import cache_dir

    file = cache_dir() / f"implicit_{key}.npz"
    try:
        with np.load(file) as data:
            return GridImplicit.from_arrays(data)
    except (OSError, ValueError, KeyError):
        pass  # not cached yet, or unreadable: build it again
    tm = mesh(_Scaled(path, scale))
    implicit = build_grid_implicit(tm.vertices, tm.faces, h)
    try:
        file.parent.mkdir(parents=True, exist_ok=True)
        tmp = file.with_suffix(f".{os.getpid()}.tmp.npz")
        np.savez(tmp, **implicit.arrays())
        os.replace(tmp, file)  # atomic: a parallel run sees all or nothing
    except OSError:
        pass  # a read-only cache costs a rebuild next time, nothing else
    return implicit


class _Scaled:
    def __init__(self, file, scale):
        self.file, self.scale = file, scale


def implicit(hull) -> GridImplicit:
    """The contact implicit of the mesh hull (module docstring), from the disk cache when
    this mesh content has been sampled at this spacing before."""
    tm = load_mesh_file(hull.file, hull.scale)
    h = contact_resolution(hull)
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(tm.vertices, np.float64).tobytes())
    digest.update(np.ascontiguousarray(tm.faces, np.int64).tobytes())
    digest.update(f"{h!r} {IMPLICIT_VERSION}".encode())
    return _implicit(digest.hexdigest()[:24], Path(hull.file), float(hull.scale), h)


def depth(hull, hmesh):
    return mesh_depth_function(hmesh)


KIND = HullKind(
    name="mesh", keys=("kind", "file", "scale", "contact_resolution"),
    read=read, validate=validate, mesh=mesh, phi=None, depth=depth, check=check,
    estimate=estimate, implicit=implicit,
)  # fmt: skip
