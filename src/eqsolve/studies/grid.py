"""The study engine: every case of a study solved on dask.distributed, written below DIR.

    run_study(study, out_dir, jobs=1, scheduler=None, progress=None) -> StudyOutcome

One code path for a laptop and a cluster: `jobs` N starts a LocalCluster of N worker
processes with one thread each (IPOPT and the compiled kernels are not thread-safe to
share, and a process per core is what a curve can use); `scheduler` an address sends the
cases to a running dask.distributed scheduler instead, whose workers have eqsolve
installed. One task per case carries the case's parameters and the problem file's bytes
(and those of a mesh file it names); the worker rebuilds the problem from them, so no
file system is shared. Kernels compile once per worker into the kernel cache, whose
writes are atomic.

Below DIR (docs/studies.md):

    DIR/cases/<case id>/     the files of `eqsolve --out` for that case (curve.json, .csv,
                             .png) and inputs.json: the hash of what the results depend on
    DIR/summary.csv          one row per case: case_id, one column per axis, the scalar
    DIR/summary.json         summary fields, status (done | skipped | failed: <why>)
    DIR/overlay.png          the chosen cases' curves on one plot

Resumable: each case's directory is written whole into a hidden temporary directory and
moved into place with os.replace, with inputs.json inside it, so a case directory is
either absent or complete. A rerun skips every case whose stored inputs hash equals the
hash of its inputs now (status `skipped`) and solves the rest. A case that cannot be
solved (bad parameters, a solver error, its worker lost) gets `failed: <why>` and the
others go on; a case solved with a state that did not converge keeps its files and gets
`failed: k of n states did not converge` (stored, so a rerun reports it again rather
than solving it again).

Nothing here prints: progress goes to the `progress` callable, format_progress gives the
text of a progress bar for it.
"""

from __future__ import annotations

import atexit
import dataclasses
import hashlib
import json
import os
import shutil
import tempfile
import time
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

from dask.distributed import as_completed

from eqsolve import __version__, interrupts, readers
from eqsolve.errors import InputError
from eqsolve.notes import note
from eqsolve.methods.registry import solve_curve
from eqsolve.model.checks import check_physics, check_wave_fits
from eqsolve.model.loader import load_problem
from eqsolve.report.document import (
    build_document,
    dumps,
    is_number_or_null,
    states_shape_problem,
)
from eqsolve.report.criteria import (DEFAULT_SET, check_against_problem, evaluate,
                                     load_criteria)
from eqsolve.report.files import write_results
from eqsolve.studies.cluster import machine_workers, open_client, quiet_dask
from eqsolve.results import Summary, state_from_document
from eqsolve.studies.grid_summary import (  # noqa: F401  (re-exported for the failure study)
    CMDLINE,
    STATUS_DONE,
    STATUS_SKIPPED,
    flat_summary,
    summary_document,
    write_summary,
)
from eqsolve.studies.study_file import (
    Study,
    apply_parameters,
    load_study,
)

INPUTS_FILE = "inputs.json"
TMP_PREFIX = ".tmp-"  # a case directory being written
OLD_PREFIX = ".old-"  # a case directory being replaced


@dataclass
class CaseResult:
    """What the study knows of one case after the run.

    status  : "done", "skipped" or "failed: <why>"
    summary : the stability summary of its curve.json (eqsolve.results.Summary), None
              when it has no results
    curve   : its states (eqsolve.results states) with heel_deg, gz_m,
              righting_moment_Nm, converged and openings only (for the overlay and the
              failure study), [] without results
    wall_s  : the worker's time for this case (solve and files), s; the stored time
              for a skipped case; None when it failed before solving
    """

    case_id: str
    parameters: dict
    status: str
    summary: Optional[Summary] = None
    curve: list = field(default_factory=list)
    n_states: int = 0
    n_converged: int = 0
    wall_s: Optional[float] = None
    inputs_sha256: str = ""
    cpu_s: Optional[float] = None  # the worker process's CPU time for it, when solved here

    @property
    def failed(self) -> bool:
        return self.status.startswith("failed")


@dataclass
class StudyOutcome:
    """A finished study: each case's result in study order and the summary document."""

    out_dir: Path
    results: list
    summary: dict
    wall_s: float

    @property
    def n_done(self) -> int:
        return sum(r.status == STATUS_DONE for r in self.results)

    @property
    def n_skipped(self) -> int:
        return sum(r.status == STATUS_SKIPPED for r in self.results)

    @property
    def n_failed(self) -> int:
        return sum(r.failed for r in self.results)

    @property
    def exit_code(self) -> int:
        """0 every case done or skipped, 1 one failed (2, a bad study file, is raised)."""
        return 1 if self.n_failed else 0


# --------------------------------------------------------------------------- the worker side

_BASE_PROBLEMS: dict = {}  # per worker process: the base problem of each problem file
_WORKER_DIRS: list = []


def _cleanup_worker_dirs():
    for d in _WORKER_DIRS:
        shutil.rmtree(d, ignore_errors=True)


atexit.register(_cleanup_worker_dirs)


def _worker_problem(task):
    """The base problem rebuilt from the bytes in the task, once per worker and file."""
    key = task["problem_key"]
    if key in _BASE_PROBLEMS:
        return _BASE_PROBLEMS[key]
    # The directory lives as long as the worker: a mesh hull is read again when its
    # geometry is built, after load_problem returns.
    root = Path(tempfile.mkdtemp(prefix="eqsolve-study-"))
    _WORKER_DIRS.append(root)
    depth = max([Path(rel).parts.count("..") for rel in task["extra_files"]] + [0])
    home = root.joinpath(*[f"d{k}" for k in range(depth)])
    home.mkdir(parents=True, exist_ok=True)
    path = home / (task["problem_name"] or "problem.toml")
    path.write_bytes(task["problem_bytes"])
    for rel, data in task["extra_files"].items():
        p = (home / rel).resolve()
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)
    problem = load_problem(path, check=False)
    original = task["problem_file"]
    problem = dataclasses.replace(problem, file=None if original is None else Path(original))
    _BASE_PROBLEMS[key] = problem
    return problem


def solve_case(task: dict) -> dict:
    """One case, on a worker: {"ok": True, "files": {name: bytes}, "wall_s", "shared"} or
    {"ok": False, "error": why}.

    task: problem_key, problem_name, problem_file, problem_bytes, extra_files, case_id,
    parameters, method, settings, heels_deg, heel_spec, study, eqsolve_version (the
    driver's: a worker with another version refuses the case), criteria (the case's
    CriteriaSet, or None for the default set) and shared: the cases that differ from it
    only in their criteria ([{"case_id", "parameters", "criteria"}]), whose files come
    from the same curve, judged by their own set, in "shared" {case_id: files}. The
    files are those eqsolve.report.files.write_results writes, made in a temporary
    directory here and returned as bytes, so the driver can write them where no worker
    can reach.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    if task["eqsolve_version"] != __version__:  # the version is part of the inputs hash
        return {"ok": False, "error": f"worker runs eqsolve {__version__}, the driver "
                f"{task['eqsolve_version']}: install the same version on every worker"}
    judged = [(task["case_id"], task["parameters"], task.get("criteria"))]
    judged += [(c["case_id"], c["parameters"], c.get("criteria"))
               for c in task.get("shared") or ()]
    try:
        base = _worker_problem(task)
        problem, settings = apply_parameters(base, task["parameters"])
        check_physics(problem)
        check_wave_fits(problem, "study case", "wave", task["heels_deg"])
        sets = [(cid, params, cset if cset is not None else load_criteria(DEFAULT_SET))
                for cid, params, cset in judged]
        for _, _, cset in sets:  # the openings a set names are the problem's
            check_against_problem(cset, problem)
    except (InputError, ValueError) as err:
        return {"ok": False, "error": f"bad parameters: {err}"}
    try:
        curve = solve_curve(problem, task["heels_deg"], task["method"], dict(task["settings"]))
        made = {}
        for cid, params, cset in sets:
            own = {**settings, "criteria": cset.set_id}
            own.update(heel_spec=task["heel_spec"], study=task["study"], study_case=cid)
            own.update(task["settings"])
            doc = build_document(problem, task["method"], curve, own)
            # judged as a single run judges its curve (eqsolve.api)
            doc["summary"]["criteria"] = evaluate(cset, doc)
            with tempfile.TemporaryDirectory(prefix="eqsolve-case-") as tmp:
                write_results(tmp, doc, curve, problem=problem)
                made[cid] = {str(p.relative_to(tmp)): p.read_bytes()
                             for p in sorted(Path(tmp).rglob("*")) if p.is_file()}
    except Exception as err:  # noqa: BLE001 - any failure of one case is that case's row
        return {"ok": False, "error": f"solver error: {type(err).__name__}: {err}"}
    return {"ok": True, "files": made.pop(task["case_id"]), "shared": made,
            "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}


def _task(study: Study, case, shared=()) -> dict:
    """The worker's task of `case`; `shared`: the cases solved with it (solve_key)."""
    method, settings = study.case_method(case)
    problem_file = None if study.problem.file is None else str(study.problem.file)
    key = hashlib.sha256(study.problem_bytes + json.dumps(
        {"file": problem_file, "extra": study.inputs_record(case)["extra_files_sha256"]},
        sort_keys=True).encode()).hexdigest()  # fmt: skip
    return {
        "problem_key": key,
        "problem_name": None if problem_file is None else Path(problem_file).name,
        "problem_file": problem_file,
        "problem_bytes": study.problem_bytes,
        "extra_files": dict(study.extra_files),
        "case_id": case.case_id,
        "parameters": case.parameters,
        "method": method,
        "settings": settings,
        "heels_deg": list(study.heels_deg),
        "heel_spec": study.heel_spec,
        "study": study.name,
        "eqsolve_version": __version__,
        "criteria": _case_criteria(study, case),
        "shared": [{"case_id": c.case_id, "parameters": c.parameters,
                    "criteria": _case_criteria(study, c)} for c in shared],
    }


def _case_criteria(study: Study, case):
    """The CriteriaSet a case is judged by (None: the default set, read on the worker)."""
    text = study.case_criteria(case)
    if text is None:
        return None
    if text not in study.criteria_sets:  # a study built in code, not from a file
        from eqsolve.studies.axes import study_criteria

        study.criteria_sets[text] = study_criteria(study.source, "criteria", text)
    return study.criteria_sets[text]


# --------------------------------------------------------------------------- the driver


def run_study(study, out_dir, jobs=1, scheduler=None,
              progress: Optional[Callable] = None) -> StudyOutcome:  # fmt: skip
    """Solve every case of `study` not already below `out_dir`, write every file.

    study     : a Study (eqsolve.studies.study_file.load_study) or a study file's path
    out_dir   : DIR; created if missing
    jobs      : worker processes of the LocalCluster started when no scheduler is given
    scheduler : None, a scheduler address ("tcp://host:8786"), or a connected
                distributed.Client (left open)
    progress  : callable(done, running, failed, total, eta_s) after each case finished
                and once before the first; done counts done and skipped cases, eta_s is
                None until a case has been solved
    Raises InputError before writing anything (a bad study file, DIR a file, jobs < 1,
    a scheduler that cannot be reached).
    """
    t_start = time.perf_counter()
    if not isinstance(study, Study):
        study = load_study(study)
    ordered = run_cases(study, out_dir, jobs, scheduler, progress)
    out = Path(out_dir).expanduser()
    doc = summary_document(study, ordered)
    write_summary(study, out, ordered, doc)
    return StudyOutcome(out, ordered, doc, time.perf_counter() - t_start)


def run_cases(study: Study, out_dir, jobs=1, scheduler=None, progress=None) -> list:
    """The engine without the summary: every case solved or skipped, its directory
    written; the CaseResults in study order. Arguments and errors as run_study."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InputError(CMDLINE, "--jobs", f"must be a whole number >= 1, got {jobs!r}")
    out = check_out_dir(out_dir, (study.cases_dir,))

    cases_dir = case_root(study, out)
    planned = []  # (case, hash, stored result or None)
    for case in study.cases:
        h = study.inputs_sha256(case)
        planned.append((case, h, _stored_result(cases_dir / case.case_id, case, h)))
    todo = [(c, h) for c, h, r in planned if r is None]
    results = {c.case_id: r for c, _, r in planned if r is not None}

    with ExitStack() as stack:
        if todo:
            stack.enter_context(quiet_dask())
        # Reach the workers before writing anything: a scheduler that cannot be reached
        # is an error that leaves DIR as it was.
        # no idle workers: never more processes than cases to solve, nor than the
        # machine runs at once (the command line has said so in a note already)
        cap, why = machine_workers()
        if jobs > cap and scheduler is None:
            note(f"jobs={jobs} is more than this machine runs at once ({why}): {cap} "
                 f"worker{'s' * (cap != 1)}")
        workers = min(jobs, len(todo), cap)
        client = stack.enter_context(open_client(workers, scheduler)) if todo else None
        cases_dir.mkdir(parents=True, exist_ok=True)
        _remove_temporaries(cases_dir, [c.case_id for c in study.cases])
        tracker = _Progress(progress, len(study.cases))
        tracker.skipped(sum(not r.failed for r in results.values()),
                        sum(r.failed for r in results.values()))  # fmt: skip
        if client is not None:
            slots = max(1, sum(client.nthreads().values()))
            tracker.start(len(todo), slots)
            # cases that differ only in their criteria: one solve, judged per case
            groups: dict = {}
            for c, h in todo:
                groups.setdefault(study.solve_key(c), []).append((c, h))
            futures = {client.submit(solve_case, _task(study, g[0][0], [c for c, _ in g[1:]]),
                                     pure=False,
                                     key=f"eqsolve-case-{g[0][1][:16]}-{g[0][0].case_id[:40]}"): g
                       for g in groups.values()}  # fmt: skip
            for fut in as_completed(list(futures)):
                group = futures[fut]
                try:
                    res = fut.result()
                except Exception as err:  # noqa: BLE001 - KilledWorker, a lost connection
                    res = {"ok": False, "error": _task_error(err)}
                fut.release()
                for k, (case, h) in enumerate(group):
                    own = res
                    if k and res.get("ok"):
                        own = {**res, "files": res["shared"][case.case_id]}
                    results[case.case_id] = _finish_case(study, cases_dir, case, h, own)
                    tracker.finished(results[case.case_id].failed)
    return [results[c.case_id] for c in study.cases]


def case_root(study: Study, out: Path) -> Path:
    """The directory holding the study's case directories: DIR/cases, or DIR itself."""
    return out / study.cases_dir if study.cases_dir else out


def _task_error(err) -> str:
    """The row of a case whose task raised: its worker died or could not be reached, or
    (outside solve_case's own handling: the task's transfer, a worker out of memory) an
    error on the worker."""
    name = type(err).__name__
    if name == "KilledWorker":
        # dask's message names the worker's address and a web page; what the row needs
        # is what happened
        return ("worker lost: KilledWorker: the worker process died while solving this "
                "case (every attempt dask.distributed allows)")
    if isinstance(err, (OSError, TimeoutError)) or name in ("CommClosedError",
                                                             "CancelledError",
                                                             "FutureCancelledError"):
        return f"worker lost: {name}: {err}"
    return f"error on the worker: {name}: {err}"


#: The files a study writes in DIR itself (the summaries and figures of every kind).
STUDY_FILES = ("summary.csv", "summary.json", "overlay.png", "pressure_study.png",
               "limiting_cg.png", "solves.csv")


def check_out_dir(out_dir, cases_dirs=("cases",)) -> Path:
    """DIR may exist (a directory) or not yet (then its nearest existing parent must be a
    writable directory). Nothing is created here."""
    if not str(out_dir).strip():
        raise InputError(CMDLINE, "--out", f"must name a folder, got {str(out_dir)!r}")
    p = Path(out_dir).expanduser()
    if p.exists() and not p.is_dir():
        raise InputError(CMDLINE, "--out", f"{out_dir} exists and is not a directory")
    a = p.absolute()
    while not a.exists() and a != a.parent:
        a = a.parent
    if not a.is_dir():
        raise InputError(CMDLINE, "--out", f"{a} is not a directory, cannot create {out_dir}")
    if not os.access(a, os.W_OK | os.X_OK):
        raise InputError(CMDLINE, "--out", f"{a} is not writable")
    # what the studies write below DIR, checked before the first solve
    for name in STUDY_FILES:
        if (p / name).is_dir():
            raise InputError(CMDLINE, "--out", f"cannot write the study below {out_dir}: "
                             f"{name} is a folder")  # fmt: skip
    for name in cases_dirs:
        if name and os.path.lexists(p / name) and not (p / name).is_dir():
            raise InputError(CMDLINE, "--out", f"cannot write the study below {out_dir}: "
                             f"{name} is a file, not a folder")  # fmt: skip
    return p


class _Progress:
    """Counts for the progress callable; the estimate from the solved cases' rate."""

    def __init__(self, callback, total):
        self.callback = callback
        self.total = total
        self.done = self.failed = 0
        self.to_solve = self.solved = 0
        self.slots = 1
        self.t0 = time.perf_counter()

    def _emit(self):
        if self.callback is None:
            return
        left = self.to_solve - self.solved
        running = min(self.slots, left)
        eta = None
        if self.solved:
            eta = (time.perf_counter() - self.t0) / self.solved * left
        self.callback(self.done, running, self.failed, self.total, eta)

    def skipped(self, ok, failed):
        self.done += ok
        self.failed += failed
        self._emit()

    def start(self, to_solve, slots):
        self.to_solve, self.slots, self.t0 = to_solve, slots, time.perf_counter()
        self._emit()

    def finished(self, failed):
        self.solved += 1
        if failed:
            self.failed += 1
        else:
            self.done += 1
        self._emit()


def format_progress(done, running, failed, total, eta_s, width=24) -> str:
    """One line of progress: '[#########---------------]  9/24 cases, 2 running, 1 failed,
    about 3 min 10 s left' (no newline; the caller prints it)."""
    finished = done + failed
    filled = int(width * finished / total) if total else width
    bar = "#" * filled + "-" * (width - filled)
    text = f"[{bar}] {finished:>{len(str(total))}}/{total} cases"
    if running:
        text += f", {running} running"
    if failed:
        text += f", {failed} failed"
    if eta_s is not None and finished < total:
        text += f", about {_duration(eta_s)} left"
    return text


def _duration(s) -> str:
    s = max(0, int(round(s)))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


def criteria_count(criteria) -> str:
    """'4/6 pass' of a case's summary.criteria ('-' without), with ', 1 n/a' for the
    criteria that could not be judged (counted in the 6, not in the 4)."""
    results = (criteria or {}).get("results") if isinstance(criteria, dict) else None
    if not results:
        return "-"
    passed = sum(1 for r in results if r.get("pass") is True)
    na = sum(1 for r in results if r.get("pass") is None)
    return f"{passed}/{len(results)} pass" + (f", {na} n/a" if na else "")


def format_outcome(outcome: StudyOutcome, id_column="case_id") -> str:
    """The standard output of a study: one line per case (max GZ, its angle, the angle of
    vanishing stability, the criteria passed, states converged, status) and the counts."""
    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    width = max([len(id_column)] + [len(r.case_id) for r in outcome.results])
    lines = [f"{id_column:<{width}} {'max_GZ_m':>9} {'at_deg':>7} {'vanish_deg':>10} "
             f"{'criteria':>15} {'converged':>9}  status"]  # fmt: skip
    for r in outcome.results:
        s = r.summary or {}
        lines.append(f"{r.case_id:<{width}} {f(s.get('max_gz_m'), '9.5f'):>9} "
                     f"{f(s.get('angle_of_max_gz_deg'), '7.1f'):>7} "
                     f"{f(s.get('angle_of_vanishing_stability_deg'), '10.2f'):>10} "
                     f"{criteria_count(s.get('criteria')):>15} "
                     f"{r.n_converged:>4}/{r.n_states:<4}  {r.status}")  # fmt: skip
    lines.append(f"{len(outcome.results)} cases: {outcome.n_done} done, {outcome.n_skipped} "
                 f"skipped, {outcome.n_failed} failed; {outcome.out_dir}")  # fmt: skip
    verdict = outcome.summary.get("verdict")
    if verdict and verdict.get("worst_case") is not None:
        lines.append(f"worst case: {verdict['worst_case']}")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- case files


MAX_INPUTS_BYTES = 1 << 20  # a case's inputs.json (a few kB)
MAX_CURVE_BYTES = 64 << 20  # a case's curve.json (180 states with sensitivities: ~2 MB)
_UNIT_SUFFIXES = ("_m", "_deg", "_rad", "_Nm", "_N", "_kg", "_m3", "_J", "_Pa")


class Unreadable(Exception):
    """A case folder whose files cannot be trusted: why, in a few words."""


def _stored_result(case_dir: Path, case, inputs_sha256) -> Optional[CaseResult]:
    """The stored result of a case when its inputs hash matches, else None. A folder
    that is there but cannot be read back (a truncated or foreign curve.json, a FIFO, a
    directory in a file's place) is solved again, and a note says so: nothing read
    back is trusted before it has been checked."""
    try:
        return _read_stored(case_dir, case, inputs_sha256)
    except Unreadable as why:
        note(f"case {case.case_id}: its stored results cannot be read back ({why}); "
             "solving it again")
        return None


def _read_stored(case_dir: Path, case, inputs_sha256) -> Optional[CaseResult]:
    try:
        there = os.path.lexists(case_dir)
    except (OSError, ValueError):
        there = False
    if not there:
        return None
    if not case_dir.is_dir():
        raise Unreadable(f"{case_dir.name} is not a folder")
    try:
        inputs = readers.read_json(case_dir / INPUTS_FILE, INPUTS_FILE, MAX_INPUTS_BYTES)
    except InputError as err:
        raise Unreadable(f"{INPUTS_FILE}: {err.message}") from None
    if not isinstance(inputs, dict):
        raise Unreadable(f"{INPUTS_FILE} is not a JSON object")
    if inputs.get("inputs_sha256") != inputs_sha256:
        return None  # other inputs: solved again, as any changed case is
    try:
        raw = readers.read_regular(case_dir / "curve.json", "curve.json", MAX_CURVE_BYTES)
        doc = readers.parse_json(raw, case_dir / "curve.json")
    except InputError as err:
        raise Unreadable(f"curve.json: {err.field}: {err.message}") from None
    stored = inputs.get("curve_sha256")
    if stored is not None and stored != hashlib.sha256(raw).hexdigest():
        raise Unreadable("curve.json is not the file this case wrote")
    _check_document(doc)
    status = inputs.get("status", STATUS_DONE)
    if not isinstance(status, str) or not (status == STATUS_DONE or status.startswith("failed")):
        raise Unreadable(f"{INPUTS_FILE}: status is not a status")
    wall_s = inputs.get("wall_s")
    if not _is_number(wall_s, none=True):
        raise Unreadable(f"{INPUTS_FILE}: wall_s is not a number")
    status = STATUS_SKIPPED if status == STATUS_DONE else (
        f"{status} (stored result for the same inputs)")  # fmt: skip
    return _result_from_document(case, inputs_sha256, status, doc, wall_s)


def _is_number(v, none=False) -> bool:
    return (none or v is not None) and is_number_or_null(v)


def _check_document(doc) -> None:
    """Unreadable unless doc has the shape the study reads of a results document."""
    problem = states_shape_problem(doc, ("heel_deg", "gz_m", "righting_moment_Nm"))
    if problem is None and not all(isinstance(s.get("converged"), bool) for s in doc["states"]):
        problem = "a state's converged is missing"
    if problem is not None:
        raise Unreadable(f"curve.json: {problem}")
    for i, s in enumerate(doc["states"]):
        if s.get("openings") is not None and not isinstance(s["openings"], list):
            raise Unreadable(f"curve.json: states[{i}].openings is not a list")
    summary = doc.get("summary")
    if not isinstance(summary, dict):
        raise Unreadable("curve.json: summary is not an object")
    _check_summary(summary, "summary")


def _check_summary(value, where) -> None:
    """Every quantity with a unit a number or null; tables and lists as such."""
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, str):
                raise Unreadable(f"curve.json: {where} has a key that is not a string")
            if k.endswith(_UNIT_SUFFIXES) and not isinstance(v, (dict, list)) \
                    and not _is_number(v, none=True):
                raise Unreadable(f"curve.json: {where}.{k} is not a number")
            _check_summary(v, f"{where}.{k}")
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_summary(v, f"{where}[{i}]")


CURVE_FIELDS = ("heel_deg", "gz_m", "righting_moment_Nm", "converged", "openings")


def _result_from_document(case, h, status, doc, wall_s) -> CaseResult:
    states = doc.get("states") or []
    curve = [state_from_document({**{k: s.get(k) for k in CURVE_FIELDS},
                                  "converged": bool(s.get("converged"))})
             for s in states]  # fmt: skip
    summary = doc.get("summary")
    return CaseResult(case.case_id, case.parameters, status,
                      None if summary is None else Summary.from_document(summary), curve,
                      len(states), sum(c.converged for c in curve), wall_s, h)  # fmt: skip


def _finish_case(study, cases_dir, case, h, res) -> CaseResult:
    """Write a solved case's files (atomically, with inputs.json); its CaseResult."""
    if not res.get("ok"):
        return CaseResult(case.case_id, case.parameters, f"failed: {res.get('error')}",
                          inputs_sha256=h)  # fmt: skip
    doc = json.loads(res["files"]["curve.json"])
    states = doc.get("states") or []
    bad = [s for s in states if not s.get("converged")]
    status = STATUS_DONE
    if bad:
        heels = ", ".join(f"{s.get('heel_deg'):g}" for s in bad[:6]) + (
            ", ..." if len(bad) > 6 else "")  # fmt: skip
        status = (f"failed: {len(bad)} of {len(states)} states did not converge "
                  f"(heel {heels} deg)")  # fmt: skip
    inputs = {"inputs_sha256": h, "status": status, "wall_s": res.get("wall_s"),
              "curve_sha256": hashlib.sha256(res["files"]["curve.json"]).hexdigest(),
              "cpu_s": res.get("cpu_s"), "case_id": case.case_id,
              **study.inputs_record(case)}  # fmt: skip
    files = dict(res["files"])
    files[INPUTS_FILE] = dumps(inputs).encode()
    write_case_dir(cases_dir, case.case_id, files)
    out_result = _result_from_document(case, h, status, doc, res.get("wall_s"))
    out_result.cpu_s = res.get("cpu_s")
    return out_result


def write_case_dir(cases_dir: Path, case_id: str, files: dict) -> Path:
    """DIR/cases/<case_id>/ holding exactly `files` ({relative name: bytes}), atomically:
    written in a hidden temporary directory, then moved into place with os.replace (an
    older directory of that case is moved aside first and removed after)."""
    tmp = Path(tempfile.mkdtemp(prefix=f"{TMP_PREFIX}{case_id[:40]}-", dir=cases_dir))
    target = cases_dir / case_id
    try:
        for rel, data in files.items():
            p = tmp / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            with open(p, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
        os.chmod(tmp, 0o755)  # mkdtemp makes it private
        old = None
        with interrupts.deferred():  # the two moves together, or an interrupt after them
            if os.path.lexists(target):
                old = Path(tempfile.mkdtemp(prefix=f"{OLD_PREFIX}{case_id[:40]}-",
                                            dir=cases_dir))  # fmt: skip
                os.replace(target, old / "case")
            os.replace(tmp, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    interrupts.check()
    return target


def _remove_temporaries(cases_dir: Path, case_ids):
    """Left by a driver killed while writing a case: never a complete case. Only the
    names write_case_dir gives this study's cases (DIR may be a directory of the user's
    with other hidden entries, as for the pressure study's DIR itself)."""
    stems = {cid[:40] for cid in case_ids}
    for p in cases_dir.iterdir():
        for prefix in (TMP_PREFIX, OLD_PREFIX):
            if (p.is_dir() and p.name.startswith(prefix)
                    and p.name[len(prefix):].rpartition("-")[0] in stems):
                shutil.rmtree(p, ignore_errors=True)


__all__ = ["CaseResult", "StudyOutcome", "run_study", "run_cases", "format_progress",
           "format_outcome", "solve_case",
           "flat_summary", "summary_document", "write_summary", "check_out_dir", "write_case_dir"]  # fmt: skip
