"""Results files below `--out DIR` (docs/cli.md and docs/reference.md). Every file is atomic.

DIR/curve.json                       the results document (eqsolve.report.document)
DIR/curve.csv                        one row per state, the scalar fields (csv_columns)
DIR/curve.png                        the engineering GZ figure (report/figures.py)
DIR/meshes/heel_+030.0/hull.ply      --export-meshes: world-frame equilibrium geometry,
DIR/meshes/heel_+030.0/<bag>.ply     one directory per state (heel_label)
DIR/history_heel_+030.0.csv          relax: the time history of each state

Atomic: each file is written to a hidden temporary file in its own directory and
moved over the target with os.replace, so a reader sees the old file or the whole
new one, never a part; a failed write leaves no temporary file behind.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
from collections import Counter
from pathlib import Path

from eqsolve.report.document import dumps, jsonable, sorted_states
from eqsolve.report.figures import curve_figure  # noqa: F401  (also eqsolve.api's plot)


def atomic_write(path, data) -> Path:
    """Write str (UTF-8) or bytes to path atomically; returns the path."""
    path = Path(path)
    if isinstance(data, str):
        data = data.encode("utf-8")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def heel_label(heel_deg) -> str:
    """'heel_+030.0' for 30, 'heel_-010.0' for -10 (f"{heel:+06.1f}"; -0 is +000.0)."""
    return f"heel_{float(heel_deg) + 0.0:+06.1f}"


def _unique_labels(heels):
    """heel_label of each heel; heels that round to the same label get more digits."""
    labels = [heel_label(h) for h in heels]
    counts = Counter(labels)
    return [
        f"heel_{float(h) + 0.0:+.6f}" if counts[lab] > 1 else lab for h, lab in zip(heels, labels)
    ]


def safe_name(name) -> str:
    """A bag name usable as a file name (path separators and NUL replaced by _)."""
    s = "".join("_" if c in "/\\\0" else c for c in str(name))
    return "_" if s in ("", ".", "..") else s


# ---------------------------------------------------------------- curve.csv

FIXED_COLUMNS = [
    "heel_deg",
    "righting_moment_Nm",
    "gz_m",
    "trim_deg",
    "cg_height_m",
    "cg_world_x_m",
    "cg_world_y_m",
    "cg_world_z_m",
    "potential_J",
    "converged",
    "iterations",
    "wall_s",
]
BAG_FIRST = ["volume_m3", "pressure_gauge_Pa", "submerged_volume_m3", "contact_force_N"]
BAG_LISTS = {"strap_tension_N"}  # lists (or null): in curve.json only


def _is_scalar(v):
    return v is None or isinstance(v, (bool, int, float, str))


def flatten_record(rec: dict) -> dict:
    """The CSV row of one state record: scalar fields, flattened column names.

    cg_world_m -> cg_world_x_m/_y_m/_z_m; residuals.K -> residual_K;
    bags[i].K -> <bag>_K (scalars only: strap_tension_N lists stay in curve.json);
    openings[i].freeboard_m -> freeboard_<opening>_m;
    sensitivity.K -> sensitivity_K, sensitivity.per_bag.B -> sensitivity_per_bag_B;
    any other scalar field keeps its name.
    """
    rec = jsonable(rec)
    row = {}
    for key, value in rec.items():
        if key == "cg_world_m":
            xyz = value if isinstance(value, list) and len(value) == 3 else [None] * 3
            for axis, v in zip("xyz", xyz):
                row[f"cg_world_{axis}_m"] = v
        elif key == "residuals":
            for k, v in (value or {}).items():
                if _is_scalar(v):
                    row[f"residual_{k}"] = v
        elif key == "bags":
            for bag in value or []:
                name = bag.get("name")
                keys = [k for k in BAG_FIRST] + [k for k in bag if k not in BAG_FIRST]
                for k in keys:
                    if k != "name" and k not in BAG_LISTS and _is_scalar(bag.get(k)):
                        row[f"{name}_{k}"] = bag.get(k)
        elif key == "openings":
            for o in value or []:
                if _is_scalar(o.get("freeboard_m")):
                    row[f"freeboard_{o.get('name')}_m"] = o.get("freeboard_m")
        elif key == "sensitivity":
            for k, v in (value or {}).items():
                if isinstance(v, dict):
                    for kk, vv in v.items():
                        if _is_scalar(vv):
                            row[f"sensitivity_{k}_{kk}"] = vv
                elif _is_scalar(v):
                    row[f"sensitivity_{k}"] = v
        elif _is_scalar(value):
            row[key] = value
    return row


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def table_csv(rows, first_columns) -> str:
    """CSV text: first_columns, then every other key in order of first appearance."""
    columns = list(first_columns)
    for row in rows:
        columns += [k for k in row if k not in columns]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([_cell(row.get(c)) for c in columns])
    return buf.getvalue()


def curve_csv(records) -> str:
    """DIR/curve.csv text for state records in ascending heel."""
    return table_csv([flatten_record(r) for r in records], FIXED_COLUMNS)


HISTORY_COLUMNS = ["time_s", "cg_height_m", "trim_deg", "moment_Nm", "kinetic_energy_J"]


def history_csv(history, bag_names) -> str:
    """DIR/history_heel_*.csv text: the fixed columns, <bag>_contact_force_N per bag."""
    first = HISTORY_COLUMNS + [f"{b}_contact_force_N" for b in bag_names]
    return table_csv([jsonable(dict(r)) for r in history], first)


# ---------------------------------------------------------------- curve.png


def curve_png(document, comparison=None, problem=None) -> bytes:
    """PNG bytes of the engineering GZ figure (eqsolve.report.figures.curve_figure).

    comparison : the rigid-bag curve to overlay (default the document's "comparison")
    problem    : the Problem as solved, for the body CG in the title (optional)
    """
    fig = curve_figure(document, comparison, problem)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


# ---------------------------------------------------------------- meshes


def ply_bytes(mesh) -> bytes:
    """Binary little-endian PLY of a TriMesh, vertices as doubles, faces as given.

    mesh : TriMesh, vertices (n, 3) float m, faces (m, 3) int (outward, as the solver
           gives them). Written here rather than by trimesh's exporter, which stores
           vertices as float32: 7 digits would spoil volumes recomputed from the file.
    """
    import numpy as np

    v = np.ascontiguousarray(mesh.vertices, dtype="<f8").reshape(-1, 3)
    f = np.asarray(mesh.faces).reshape(-1, 3)
    faces = np.empty(len(f), dtype=[("n", "u1"), ("idx", "<i4", (3,))])
    faces["n"] = 3
    faces["idx"] = f
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment eqsolve equilibrium geometry, "
        "world frame, m\n"
        f"element vertex {len(v)}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    return header.encode("ascii") + v.tobytes() + faces.tobytes()


# ---------------------------------------------------------------- all of it


def write_results(out_dir, document, curve, export_meshes=False) -> list:
    """Write every results file of one run below out_dir; returns the paths written.

    out_dir       : directory (created with its parents if missing)
    document      : eqsolve.report.document.build_document(...)
    curve         : the CurveOutcome the document was built from (meshes, histories)
    export_meshes : also write DIR/meshes/heel_*/{hull,<bag>}.ply

    curve.json is written last, so its presence means every other file is complete.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    states = sorted_states(curve)
    labels = _unique_labels([s.record["heel_deg"] for s in states])

    written.append(atomic_write(out / "curve.csv", curve_csv(document["states"])))
    written.append(atomic_write(out / "curve.png", curve_png(document)))

    for state, label in zip(states, labels):
        if state.history:
            names = [b.get("name") for b in (state.record.get("bags") or [])]
            path = out / f"history_{label}.csv"
            written.append(atomic_write(path, history_csv(state.history, names)))
        if export_meshes and state.meshes:
            d = out / "meshes" / label
            d.mkdir(parents=True, exist_ok=True)
            for name, mesh in state.meshes.items():
                written.append(atomic_write(d / f"{safe_name(name)}.ply", ply_bytes(mesh)))

    written.append(atomic_write(out / "curve.json", dumps(document)))
    return written
