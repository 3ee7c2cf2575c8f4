"""Results files below `--out DIR` (docs/cli.md and docs/reference.md). Every file is atomic.

DIR/curve.json                       the results document (eqsolve.report.document)
DIR/curve.csv                        one row per state, the scalar fields (csv_columns)
DIR/curve.png                        the engineering GZ figure (report/figures.py)
DIR/straps.csv                       one row per state and strap (report/straps.py)
DIR/meshes/heel_+030.0/hull.ply      --export-meshes: world-frame equilibrium geometry,
DIR/meshes/heel_+030.0/<bag>.ply     one directory per state (heel_label)
DIR/meshes/curve.pvd, heel_*/*.vtu   --export-meshes: the fields for ParaView (report/vtk.py)
DIR/history_heel_+030.0.csv          relax: the time history of each state

Each of these is an output format, a row of FORMATS (name -> writer): write_results
writes what every row's writer gives for the run.

All or nothing (write_results, write_files): every file of a run is first written
to a staging folder inside DIR (DIR/.eqsolve-staging-XXXXXXXX), and only when all
are written are they moved into place, each with os.replace (so a reader sees the
old file or the whole new one, never a part), curve.json last. A failure before
that leaves DIR exactly as it was; a failure while moving (a read-only meshes/
folder) puts back the files already replaced, from hard links to the old ones kept
in the staging folder. The staging folder is removed either way. Files get the
user's umask (0666 & ~umask), not mkstemp's 0600.

Single files (atomic_write): written to a hidden temporary file in the target's own
directory and moved over it with os.replace; a failed write leaves nothing behind.

File names derived from bag names (safe_name) are valid on every common file
system: no separator or NUL, at most NAME_BYTES bytes of UTF-8 (a longer name is
cut and given a hash of the whole, so two long names stay distinct).
"""

from __future__ import annotations

import csv
import errno
import hashlib
import io
import math
import os
import shutil
import tempfile
import time
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from eqsolve import interrupts
from eqsolve.report.document import dumps, jsonable, sorted_states
from eqsolve.report.figures import curve_figure  # noqa: F401  (also eqsolve.api's plot)
from eqsolve.report.straps import straps_csv
from eqsolve.report.vtk import vtk_entries
from eqsolve.results import as_state


STAGING_PREFIX = ".eqsolve-staging-"
# Bytes of a file name made from a bag name, before its extension: room is left for
# ".ply" / ".vtu" and for atomic_write's ".<name>.XXXXXXXX.tmp" within the 255 bytes
# that ext4, APFS, NTFS and most others allow.
NAME_BYTES = 200
NAME_MAX = 255  # bytes of one file name (ext4, APFS, NTFS, ...)
# every run's files, curve.json last
CURVE_FILES = ("curve.csv", "curve.png", "straps.csv", "curve.json")
MESHES = "meshes"  # --export-meshes: the folder of the meshes


def file_mode() -> int:
    """0o666 with the user's umask applied: the mode open() would give a new file."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _write_new(path: Path, data: bytes, mode: int) -> None:
    """Write bytes to a temporary file next to `path`, chmod it, move it over `path`."""
    head = path.name.encode("utf-8", "surrogateescape")[:NAME_BYTES].decode("utf-8", "ignore")
    fd, tmp = tempfile.mkstemp(prefix=f".{head}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fchmod(f.fileno(), mode)
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _as_bytes(data) -> bytes:
    if callable(data):
        data = data()
    return data.encode("utf-8") if isinstance(data, str) else bytes(data)


def atomic_write(path, data) -> Path:
    """Write str (UTF-8) or bytes to path atomically, with the user's umask; returns it."""
    path = Path(path)
    _write_new(path, _as_bytes(data), file_mode())
    return path


def write_files(out_dir, entries) -> list:
    """Write files below out_dir all together, or none; returns their paths.

    entries : (relative path, data) in the order to write and move them, the last
              one moved last (the file whose presence says the others are complete);
              data is str (UTF-8), bytes, or a function returning either (called
              while staging, so a figure that fails to draw changes nothing).
    out_dir is created with its parents if missing (and removed again on failure).
    Raises the error that stopped it (OSError for the file system), after putting
    DIR back as it was.
    """
    out = Path(out_dir)
    mode = file_mode()
    created = []  # folders this call made
    staging = None
    moved = []  # (target, backup or None): what to undo
    interrupts.check()  # a run interrupted before its files writes none
    try:
        _make_dirs(out, created)
        remove_stale_staging(out)
        staging = Path(tempfile.mkdtemp(prefix=f"{STAGING_PREFIX}{os.getpid()}-", dir=out))
        staged = []
        for i, (rel, data) in enumerate(entries):
            rel = Path(rel)
            if rel.is_absolute() or ".." in rel.parts:
                raise ValueError(f"results file {rel} is not below the results folder")
            tmp = staging / f"{i:06d}.new"
            _write_new(tmp, _as_bytes(data), mode)
            staged.append((tmp, out / rel))
        # Every target checked, and every folder made, before anything is replaced.
        check_targets(out, [target.relative_to(out) for _, target in staged])
        for _, target in staged:
            created = _make_dirs(target.parent, created)
        # A signal may not break into the moves (nor into their undoing below): it is
        # held back, and a run interrupted here is put back as it was.
        with interrupts.deferred():
            for n, (tmp, target) in enumerate(staged):
                backup = None
                if os.path.lexists(target):
                    backup = staging / f"{n:06d}.old"
                    try:
                        os.link(target, backup, follow_symlinks=False)
                    except (OSError, NotImplementedError):  # no hard links here
                        shutil.copy2(target, backup, follow_symlinks=False)
                os.replace(tmp, target)
                moved.append((target, backup))
                if interrupts.requested() is not None:
                    raise interrupts.Interrupted(interrupts.requested())
    except BaseException:
        with interrupts.deferred():
            _undo(moved, staging, created)
        raise
    shutil.rmtree(staging, ignore_errors=True)
    return [target for target, _ in moved]


def _undo(moved, staging, created) -> None:
    """Put back what write_files replaced, remove its staging folder and the folders it
    made."""
    for target, backup in reversed(moved):
        try:
            if backup is not None:
                os.replace(backup, target)
            else:
                os.unlink(target)
        except OSError:
            pass  # nothing more can be done; the original error is what matters
    if staging is not None:
        shutil.rmtree(staging, ignore_errors=True)
    for d in reversed(created):
        try:
            d.rmdir()
        except OSError:
            pass


STALE_STAGING_S = 600  # a staging folder whose name holds no process id, this old, is stale


def remove_stale_staging(out: Path) -> None:
    """Remove the staging folders a killed run left in out (only SIGKILL or a power cut
    can): those named for a process that no longer runs, and unnamed ones older than
    STALE_STAGING_S. A staging folder holds nothing but copies, never a result."""
    try:
        entries = list(os.scandir(out))
    except OSError:
        return
    now = time.time()
    for e in entries:
        if not e.name.startswith(STAGING_PREFIX):
            continue
        pid_text = e.name[len(STAGING_PREFIX):].partition("-")[0]
        try:
            if not e.is_dir(follow_symlinks=False):
                continue
            if pid_text.isdigit() and int(pid_text) > 0:
                if int(pid_text) == os.getpid() or _alive(int(pid_text)):
                    continue
            elif now - e.stat(follow_symlinks=False).st_mtime < STALE_STAGING_S:
                continue
        except OSError:
            continue
        shutil.rmtree(e.path, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True  # someone else's process, or not a pid: leave its folder alone
    return True


def check_targets(out_dir, files=(), folders=()) -> None:
    """Raise OSError when a results file could not be put in place below out_dir.

    files   : relative paths of files to be written (curve.json, meshes/heel_+000.0/hull.ply)
    folders : relative paths of folders to be written into (meshes)

    Refused: a name of more than NAME_MAX bytes, a part of a path that exists and is
    not a folder (DIR/meshes a file), a file target that is a folder (DIR/curve.json a
    folder), a folder target that is a file, and a folder that exists where something
    would be created or replaced but is not writable (os.access: a user who may write
    anyway, such as root, passes). The error's strerror names the path relative to
    out_dir. Nothing is created; a part of the path that does not exist yet is fine.
    """
    out = Path(out_dir)
    targets = [(Path(f), False) for f in files] + [(Path(f), True) for f in folders]
    for rel, is_folder in targets:
        if rel.is_absolute() or ".." in rel.parts:
            raise ValueError(f"results file {rel} is not below the results folder")
        for part in rel.parts:
            size = len(os.fsencode(part))
            if size > NAME_MAX:
                raise OSError(errno.ENAMETOOLONG, f"the name {part[:40]}... in {rel} is {size} "
                              f"bytes, more than the {NAME_MAX} file systems allow")  # fmt: skip
        writable = out if out.is_dir() else None  # the deepest existing folder
        if writable is None:
            continue  # nothing below a folder still to be made can be in the way
        for depth in range(1, len(rel.parts) + 1):
            sub = Path(*rel.parts[:depth])
            path = out / sub
            last = depth == len(rel.parts)
            if not os.path.lexists(path):
                break
            if path.is_dir():
                if last and not is_folder and not path.is_symlink():
                    raise IsADirectoryError(errno.EISDIR, f"{sub} is a folder, not a results "
                                            "file", str(path))  # fmt: skip
                if not last or is_folder:
                    writable = path
            elif not last or is_folder:
                raise NotADirectoryError(errno.ENOTDIR, f"{sub} is a file, not a folder",
                                         str(path))  # fmt: skip
        if not os.access(writable, os.W_OK | os.X_OK):
            where = writable.relative_to(out)
            name = "the results folder" if where == Path(".") else str(where)
            raise PermissionError(errno.EACCES, f"{name} is not writable", str(writable))


def _make_dirs(path: Path, created: list) -> list:
    """mkdir -p, recording each folder it made (to remove them again on failure)."""
    missing = []
    p = Path(path)
    while not os.path.lexists(p):
        missing.append(p)
        if p.parent == p:
            break
        p = p.parent
    for d in reversed(missing):
        d.mkdir()
        created.append(d)
    if not Path(path).is_dir():
        raise NotADirectoryError(20, "not a directory", str(path))
    return created


FREE_LABEL = "heel_free"  # a free-heel state that found no attitude (a capsize)


def heel_label(heel_deg) -> str:
    """'heel_+030.0' for 30, 'heel_-010.0' for -10 (f"{heel:+06.1f}"; -0 is +000.0);
    FREE_LABEL for a state without a heel (None or NaN: a capsize under a heeling
    moment, which still has its files)."""
    if heel_deg is None or not math.isfinite(float(heel_deg)):
        return FREE_LABEL
    return f"heel_{float(heel_deg) + 0.0:+06.1f}"


def _unique_labels(heels):
    """heel_label of each heel; heels that round to the same label get more digits."""
    labels = [heel_label(h) for h in heels]
    counts = Counter(labels)
    return [
        f"heel_{float(h) + 0.0:+.6f}" if counts[lab] > 1 and lab != FREE_LABEL else lab
        for h, lab in zip(heels, labels)
    ]


def safe_name(name) -> str:
    """A bag name usable as a file name (before its extension).

    Path separators, NUL and other control characters become _; "", "." and ".."
    become _; a name longer than NAME_BYTES bytes of UTF-8 is cut on a character
    boundary and ends in "~" and 10 hex digits of its SHA-256, so distinct long
    names stay distinct.
    """
    s = "".join("_" if c in "/\\" or ord(c) < 32 or ord(c) == 127 else c for c in str(name))
    if s in ("", ".", ".."):
        return "_"
    raw = s.encode("utf-8")
    if len(raw) <= NAME_BYTES:
        return s
    tag = "~" + hashlib.sha256(raw).hexdigest()[:10]
    head = raw[: NAME_BYTES - len(tag)].decode("utf-8", errors="ignore")
    return head + tag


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


# ---------------------------------------------------------------- the formats


@dataclass(frozen=True)
class RunFiles:
    """What an output format's writer is given: one run, ready to be written.

    document      : the results document (eqsolve.report.document.build_document)
    states        : the methods' StateOutcomes in ascending heel (meshes, histories)
    labels        : their folder and file labels (heel_label, unique)
    problem       : the Problem as solved, or None
    export_meshes : --export-meshes
    extra_files   : {name: bytes or str} the caller adds (report.pdf from the command line)
    """

    document: dict
    states: list
    labels: list
    problem: object = None
    export_meshes: bool = False
    extra_files: Mapping = field(default_factory=dict)


def _curve_csv_files(run):
    return [("curve.csv", lambda: curve_csv(run.document["states"]))]


def _curve_png_files(run):
    return [("curve.png", lambda: curve_png(run.document, problem=run.problem))]


def _straps_csv_files(run):
    return [("straps.csv", lambda: straps_csv(run.document["states"]))]


def _history_files(run):
    out = []
    for state, label in zip(run.states, run.labels):
        if state.history:
            names = [b.name for b in as_state(state.record).bags]
            out.append((f"history_{label}.csv",
                        lambda h=state.history, n=names: history_csv(h, n)))  # fmt: skip
    return out


def _ply_files(run):
    if not run.export_meshes:
        return []
    return [(Path(MESHES) / label / f"{safe_name(name)}.ply", lambda m=mesh: ply_bytes(m))
            for state, label in zip(run.states, run.labels)
            for name, mesh in (state.meshes or {}).items()]  # fmt: skip


def _vtk_files(run):
    if not run.export_meshes or run.problem is None:
        return []
    return vtk_entries(run.document, run.states, run.labels, run.problem, safe_name)


def _extra_files(run):
    return [(name, lambda d=data: d) for name, data in run.extra_files.items()]


def _curve_json_files(run):
    return [("curve.json", lambda: dumps(run.document))]


#: The output formats of a run, in the order they are staged: name -> writer. A writer
#: takes a RunFiles and returns [(path below DIR, data or a function giving it)], empty
#: when the run does not ask for it. curve.json is moved into place last whatever its
#: row's place (its presence says the others are complete). A new format is a writer
#: (in its own module) and a row here.
FORMATS = {
    "curve.csv": _curve_csv_files,
    "curve.png": _curve_png_files,
    "straps.csv": _straps_csv_files,
    "history.csv": _history_files,
    "meshes.ply": _ply_files,
    "meshes.vtu": _vtk_files,
    "extra": _extra_files,  # report.pdf and whatever else the caller hands in
    "curve.json": _curve_json_files,
}
LAST = "curve.json"


def run_entries(run: RunFiles) -> list:
    """Every (path, data) the registered formats write for one run, curve.json last."""
    names = [n for n in FORMATS if n != LAST] + ([LAST] if LAST in FORMATS else [])
    return [entry for name in names for entry in FORMATS[name](run)]


# ---------------------------------------------------------------- all of it


def write_results(out_dir, document, curve, export_meshes=False, extra_files=None,
                  problem=None) -> list:  # fmt: skip
    """Write every results file of one run below out_dir, all or none; returns the paths.

    out_dir       : directory (created with its parents if missing)
    document      : eqsolve.report.document.build_document(...)
    curve         : the CurveOutcome the document was built from (meshes, histories)
    export_meshes : also write DIR/meshes/heel_*/{hull,<bag>}.ply, and with `problem`
                    the VTK files (report/vtk.py)
    extra_files   : {name: bytes} written with the rest (e.g. report.pdf)
    problem       : the Problem as solved, for the figure's title (optional)

    The files are those of the registered formats (FORMATS), staged, then moved into
    place together (write_files), curve.json last, so its presence means every other
    file is complete; a failure leaves DIR as it was.
    """
    states = sorted_states(curve)
    labels = _unique_labels([as_state(s.record).heel_deg for s in states])
    run = RunFiles(document, states, labels, problem, bool(export_meshes),
                   dict(extra_files or {}))
    return write_files(out_dir, run_entries(run))
