"""The VTK files of --export-meshes: the fields of every state for ParaView (docs/cli.md).

DIR/meshes/curve.pvd                     a ParaView collection over heel, the heel (deg)
                                         as its time value, every part of every state
DIR/meshes/heel_+030.0/hull.vtu          the hull: water_pressure_Pa, wet_fraction
DIR/meshes/heel_+030.0/<bag>.vtu         every bag: the membrane, water and contact fields
DIR/meshes/heel_+030.0/straps.vtu        every strap as a line cell: strap_index (its
                                         number in the problem file, as in curve.json's
                                         straps), tension_N
DIR/meshes/heel_+030.0/waterplane.vtu    the still water z = 0 as a quad around the body

The fields are computed by eqsolve.physics.fields; this module only turns them into
bytes (VTK XML unstructured grids through meshio, binary and zlib-compressed) for the
staging writer of report/files.py, which writes them with the other results files.
"""

from __future__ import annotations

import functools
import os
import tempfile
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from eqsolve.physics.fields import HULL, STRAPS, WATERPLANE, Part, part_names, state_parts
from eqsolve.physics.system import build_system
from eqsolve.results import as_state

PVD = "curve.pvd"


def vtu_bytes(part: Part) -> bytes:
    """A VTK XML unstructured grid (.vtu) of one part, as bytes.

    meshio writes only to a named file, so it writes into a private temporary folder
    and the bytes are read back (the results folder itself is written by the caller).
    A part without cells is a valid empty grid (meshio 5.3 cannot read those back;
    VTK and ParaView do).
    """
    mesh = meshio.Mesh(
        np.asarray(part.points, float).reshape(-1, 3),
        [(part.cell_type, np.asarray(part.cells, np.int64))],
        point_data={k: np.asarray(v) for k, v in part.point_data.items()},
        cell_data={k: [np.asarray(v)] for k, v in part.cell_data.items()},
    )  # fmt: skip
    # An empty part (a problem without straps) is written uncompressed: a compressed
    # array of no blocks is valid VTK but not every reader takes it.
    compression = "zlib" if len(part.cells) else None
    with tempfile.TemporaryDirectory(prefix="eqsolve-vtu-") as tmp:
        path = os.path.join(tmp, "part.vtu")
        meshio.write(path, mesh, file_format="vtu", binary=True, compression=compression)
        with open(path, "rb") as f:
            return f.read()


def pvd_text(datasets) -> str:
    """The .pvd collection of datasets [(heel deg, part name, path relative to the .pvd)].

    Every part of one heel shares its timestep and has its own part number, so that
    ParaView shows the state as one multiblock and animates it over heel.
    """
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]  # fmt: skip
    for heel, part, (name, path) in datasets:
        lines.append(f'    <DataSet timestep="{float(heel)!r}" group="" part="{part}" '
                     f"name={quoteattr(name)} file={quoteattr(path)}/>")  # fmt: skip
    lines += ["  </Collection>", "</VTKFile>", ""]
    return "\n".join(lines)


def vtk_entries(document, states, labels, problem, safe) -> list:
    """(path below DIR, function returning bytes) of every VTK file of a run, curve.pvd last.

    document : the results document (its settings say whether every bag was rigid:
               drainage, --rigid)
    states   : StateOutcome in ascending heel (those without meshes, not converged, are
               left out); labels: their folder names (report.files heel labels);
    problem  : the Problem as solved; safe: the bag-name-to-file-name function.
    The fields of a state are computed when its first file is written, once.
    """
    rigid = bool(document.get("settings", {}).get("rigid", False))
    system = functools.lru_cache(maxsize=1)(lambda: build_system(problem))
    names = part_names([b.name for b in problem.bags], safe)
    shown = [HULL] + [b.name for b in problem.bags] + [STRAPS, WATERPLANE]  # block names

    numbers = np.asarray(problem.strap_number_list(), np.int64)

    @functools.lru_cache(maxsize=1)  # files are written state by state
    def parts(i):
        out = state_parts(system(), states[i], rigid=rigid)
        for name, part in out:
            if name == STRAPS:  # its cells are the problem's straps, in order
                part.cell_data = {"strap_index": numbers, **part.cell_data}
        return out

    entries, datasets = [], []
    for i, (state, label) in enumerate(zip(states, labels)):
        if not state.meshes:
            continue
        for k, file_name in enumerate(names):
            rel = f"{label}/{file_name}.vtu"
            entries.append((f"meshes/{rel}", lambda i=i, k=k: vtu_bytes(parts(i)[k][1])))
            datasets.append((as_state(state.record).heel_deg, k, (shown[k], rel)))
    if datasets:
        entries.append((f"meshes/{PVD}", lambda: pvd_text(datasets)))
    return entries

