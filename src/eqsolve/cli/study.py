"""`eqsolve study STUDY ...`: studies of many curves (eqsolve.studies).

    eqsolve study pressure [PROBLEM.toml] [--pressures LIST] [--heel SPEC] --out DIR
                           [--sensitivity-heels LIST] [--rigid-method drainage|nlp]
                           [--jobs N | --scheduler ADDRESS] [--quiet]
    eqsolve study limiting-cg [PROBLEM.toml] [--criteria C] [--masses LIST] ... --out DIR
    eqsolve study grid STUDY.toml --out DIR [--jobs N | --scheduler ADDRESS] [--quiet]
    eqsolve study failures [PROBLEM.toml] [--heel SPEC] [--pairs] --out DIR [--jobs N ...]
    eqsolve study wave [PROBLEM.toml] --wave H,L [--wave-heading DEG] [--crests N]
                       [--heel SPEC] --out DIR [--criteria C] [--jobs N ...]

A study is one sub-parser below `study` and one `execute_*` here; the algorithm and its
files are in eqsolve.studies, every curve solved by the engine of
eqsolve.studies.grid. Exit codes as the main command: 0 every state of every curve
converged, 1 a state did not (it is still written) or a case failed (its row says why),
2 bad input (one `eqsolve: error:` line, nothing written).
"""

from __future__ import annotations

import math
import sys

from eqsolve.cli.common import (
    CMDLINE,
    DEFAULT_HEELS,
    add_problem_argument,
    add_quiet_option,
    check_out_dir,
    out,
    parse_heels,
    warn,
)
from eqsolve.errors import InputError
from eqsolve.methods import registry
from eqsolve.report.criteria import DEFAULT_SET, load_criteria
from eqsolve.results import as_summary
from eqsolve.notes import note
from eqsolve.studies import cluster, failures, grid, limiting_cg, pressure, wave
from eqsolve.studies.study_file import MAX_CASES, load_study

SUMMARY = "studies of many curves: pressure, limiting-cg, grid, failures, wave"
FAILURES_HEELS = "-90:5:90"
DESCRIPTION = "Studies of many stability curves. `eqsolve study STUDY --help` for each."
DEFAULT_PRESSURES = "5e3,10e3,20e3,30e3,50e3"
DEFAULT_SENSITIVITY_HEELS = "10,30,60"


def add_arguments(p) -> None:
    studies = p.add_subparsers(dest="study", title="studies")
    sp = studies.add_parser(
        "pressure", help="the curve at several bag pressures, and with rigid bags",
        description="Stability curves at several bag pressures and with rigid bags, one "
        "overlay plot and a summary table.",
    )  # fmt: skip
    add_pressure_arguments(sp)
    sp.set_defaults(execute=execute_pressure)
    sp = studies.add_parser(
        "limiting-cg", help="the highest CG at which every criterion passes, per mass",
        description="The limiting CG (max VCG) curve: for each total mass the highest "
        "body-frame CG z of the rigid body at which every criterion passes, found by a "
        "Newton step on the CG-height derivative and confirmed by re-solving on both sides "
        "of the limit (docs/criteria.md).",
    )  # fmt: skip
    add_limiting_cg_arguments(sp)
    sp.set_defaults(execute=execute_limiting_cg)
    sp = studies.add_parser(
        "grid", help="any grid of load cases from a study file, in parallel on Dask",
        description="The cases of STUDY.toml (docs/studies.md), one curve each, in "
        "DIR/cases/<case id>/, with DIR/summary.csv, summary.json and overlay.png. A case "
        "already there for the same inputs is skipped; a failing case gets its row.",
    )  # fmt: skip
    sp.add_argument("study_file", metavar="STUDY.toml", help="the study file")
    sp.add_argument("--max-cases", metavar="N",
                    help=f"raise the cap on the cases of a study (default {MAX_CASES})")
    add_engine_arguments(sp)
    sp.set_defaults(execute=execute_grid)
    sp = studies.add_parser(
        "failures", help="the intact case and every single-bag failure (--pairs: pairs)",
        description="The curve of the intact case and of every single failed bag (with "
        "--pairs every pair too), a summary table, an overlay plot and a verdict naming the "
        "worst case (docs/load-cases.md).",
    )  # fmt: skip
    add_problem_argument(sp)
    sp.add_argument("--heel", default=FAILURES_HEELS, metavar="SPEC",
                    help=f"heels of every case (default {FAILURES_HEELS})")
    sp.add_argument("--method", choices=tuple(registry.METHODS), default="nlp",
                    help="default nlp")
    sp.add_argument("--pairs", action="store_true", help="also every pair of failed bags")
    add_engine_arguments(sp)
    sp.set_defaults(execute=execute_failures)
    sp = studies.add_parser(
        "wave", help="the curve at N crest positions of a regular wave, and the envelope",
        description="The curve in calm water and at N crest positions over one length "
        "of a regular wave (the wave held still), the envelope (per heel the least GZ "
        "over the crest positions and where), the criteria on the envelope and on the "
        "calm curve, and DIR/envelope.png (docs/waves.md).",
    )  # fmt: skip
    add_problem_argument(sp)
    sp.add_argument("--wave", metavar="HEIGHT,LENGTH",
                    help="wave height (crest to trough) and length, m (default: the "
                    "problem file's [wave])")
    sp.add_argument("--wave-heading", metavar="DEG",
                    help="travel direction from the body's +x toward +y, deg (default 0)")
    sp.add_argument("--profile", choices=("sine", "trochoid"), default=None,
                    help="wave profile (default: the file's, else sine)")
    sp.add_argument("--crests", default=str(wave.DEFAULT_CRESTS), metavar="N",
                    help=f"crest positions over one wave length (default "
                    f"{wave.DEFAULT_CRESTS})")
    sp.add_argument("--heel", default=DEFAULT_HEELS, metavar="SPEC",
                    help=f"heels of every case (default {DEFAULT_HEELS})")
    sp.add_argument("--method", choices=tuple(registry.METHODS), default="nlp",
                    help="default nlp")
    sp.add_argument("--criteria", default=None, metavar="FILE.toml|NAME",
                    help=f"criteria judged on the envelope and the calm curve (default "
                    f"{DEFAULT_SET})")
    add_engine_arguments(sp)
    sp.set_defaults(execute=execute_wave)


def execute(args) -> int:
    """`eqsolve study` without a study."""
    raise InputError(CMDLINE, "study", "which study? expected one of pressure, limiting-cg, "
                     "grid, failures, wave, got nothing")


# --------------------------------------------------------------------------- pressure


def add_pressure_arguments(p) -> None:
    add_problem_argument(p)
    p.add_argument("--pressures", default=DEFAULT_PRESSURES, metavar="LIST",
                   help=f"comma list of gauge pressures, Pa (default {DEFAULT_PRESSURES})")
    p.add_argument("--heel", default=DEFAULT_HEELS, metavar="SPEC",
                   help=f"heels as for eqsolve (default {DEFAULT_HEELS})")
    p.add_argument("--sensitivity-heels", default=None, metavar="LIST",
                   help="heels whose sensitivities go into the summary; each must be one "
                   f"of --heel (default: those of {DEFAULT_SENSITIVITY_HEELS} that are)")
    p.add_argument("--rigid-method", choices=("drainage", "nlp"), default="drainage",
                   help="method of the rigid-bag reference curve (default drainage)")
    add_engine_arguments(p)


def parse_pressures(text) -> list:
    """Sorted unique gauge pressures > 0 (Pa) from a comma list."""
    field = "--pressures"
    parts = [s.strip() for s in str(text).split(",")]
    if len(parts) > MAX_CASES:  # a curve each: bounded as a grid's cases are
        raise InputError(CMDLINE, field, f"{len(parts):,} pressures, more than the limit "
                         f"of {MAX_CASES:,}")  # fmt: skip
    if not parts or any(s == "" for s in parts):
        raise InputError(CMDLINE, field, f"{text!r}: give a comma list of pressures in Pa, "
                         "e.g. 5e3,10e3,20e3")  # fmt: skip
    values = set()
    for s in parts:
        try:
            v = float(s)
        except ValueError:
            raise InputError(CMDLINE, field, f"{text!r}: {s!r} is not a number") from None
        if not (math.isfinite(v) and v > 0):
            raise InputError(CMDLINE, field, f"{text!r}: every pressure must be a gauge "
                             f"pressure > 0 Pa, got {s!r}")  # fmt: skip
        values.add(v)
    return sorted(values)


def parse_sensitivity_heels(text, heels) -> list:
    field = "--sensitivity-heels"
    if text is None:
        wanted = [float(v) for v in DEFAULT_SENSITIVITY_HEELS.split(",")]
        return [h for h in wanted if any(abs(h - k) < 1e-9 for k in heels)]
    asked = parse_heels(text, field)
    for h in asked:
        if not any(abs(h - k) < 1e-9 for k in heels):
            raise InputError(CMDLINE, field, f"heel {h:g} deg is not one of --heel")
    return asked


def execute_pressure(args) -> int:
    pressures = parse_pressures(args.pressures)
    heels = parse_heels(args.heel)
    sens_heels = parse_sensitivity_heels(args.sensitivity_heels, heels)
    jobs = read_jobs(args)
    out_dir = check_out_dir(args.out)
    outcome, summary = pressure.run_pressure_study(
        args.problem, pressures, str(args.heel), sens_heels, out_dir,
        rigid_method=args.rigid_method, jobs=jobs, scheduler=args.scheduler,
        progress=CaseProgress(enabled=not args.quiet))  # fmt: skip
    out(format_summary(summary))
    failed = summary["n_failed_states"]
    if failed:
        warn(f"{failed} states did not converge")
    if outcome.n_failed:
        return _study_exit(outcome)
    return 0


def format_summary(summary) -> str:
    """stdout: one line per curve."""
    lines = [f"eqsolve {summary['eqsolve_version']}: pressure study of "
             f"{summary['problem']['name']}: {len(summary['curves'])} curves, "
             f"{len(summary['heels_deg'])} heels each"]  # fmt: skip
    lines.append(f"{'curve':>12} {'GM0_m':>9} {'max_GZ_m':>9} {'at_deg':>7} "
                 f"{'vanish_deg':>10} {'area0-30':>9} {'converged':>9}  status")  # fmt: skip

    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    for c in summary["curves"]:
        s = as_summary(c["summary"])
        lines.append(f"{c['label']:>12} {f(s.gm0_m, '9.5f'):>9} "
                     f"{f(s.max_gz_m, '9.5f'):>9} "
                     f"{f(s.angle_of_max_gz_deg, '7.1f'):>7} "
                     f"{f(s.angle_of_vanishing_stability_deg, '10.2f'):>10} "
                     f"{f(s.area_0_30_m_rad, '9.5f'):>9} "
                     f"{c['n_converged']:>4}/{c['n_states']:<4}  "
                     f"{c.get('status', '')}")  # fmt: skip
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- limiting-cg


def add_limiting_cg_arguments(p) -> None:
    add_problem_argument(p)
    p.add_argument("--criteria", default=DEFAULT_SET, metavar="FILE.toml|NAME",
                   help=f"criteria file or bundled set (default {DEFAULT_SET})")
    p.add_argument("--masses", default=None, metavar="LIST",
                   help="comma list of total masses, kg (default: the problem's own)")
    p.add_argument("--heel", default=DEFAULT_HEELS, metavar="SPEC",
                   help=f"heels solved at every CG height (default {DEFAULT_HEELS})")
    p.add_argument("--method", choices=tuple(registry.METHODS), default="nlp",
                   help="default nlp (its KKT sensitivities give the CG-height derivative)")
    add_engine_arguments(p)


def parse_masses(text):
    if text is None:
        return None
    parts = [s.strip() for s in str(text).split(",")]
    if len(parts) > MAX_CASES:  # a search each: bounded as a grid's cases are
        raise InputError(CMDLINE, "--masses", f"{len(parts):,} masses, more than the limit "
                         f"of {MAX_CASES:,}")  # fmt: skip
    values = []
    for s in parts:
        try:
            v = float(s)
        except ValueError:
            v = float("nan")
        if not (math.isfinite(v) and v > 0):
            raise InputError(CMDLINE, "--masses", f"{text!r}: every total mass must be a "
                             f"number > 0 kg, got {s!r}")  # fmt: skip
        values.append(v)
    return sorted(set(values))


def execute_limiting_cg(args) -> int:
    criteria = load_criteria(args.criteria)
    masses = parse_masses(args.masses)
    jobs = read_jobs(args)
    log = (lambda line: warn_progress(line)) if not args.quiet else None
    outcome = limiting_cg.run_limiting_cg(
        args.problem, criteria, args.out, masses=masses, heels=args.heel,
        method=args.method, jobs=jobs, scheduler=args.scheduler,
        progress=CaseProgress(enabled=not args.quiet), solve_progress=log)  # fmt: skip
    out(format_limiting_cg(outcome.rows))
    missing = [r for r in outcome.rows if r.get("limiting_cg_z_m") is None]
    if missing:
        failed = outcome.n_failed
        warn(f"{len(missing)} of {len(outcome.rows)} masses have no CG height at which every "
             f"criterion passes" + (f" ({failed} because a solve failed: see their status "
                                   "in summary.csv)" if failed else ""))  # fmt: skip
    return outcome.exit_code


def warn_progress(line) -> None:
    sys.stderr.write(f"eqsolve study: {line}\n")
    sys.stderr.flush()


def format_limiting_cg(rows) -> str:
    lines = [f"{'total_mass_kg':>14} {'limiting_cg_z_m':>16} {'bracket_low_m':>14} "
             f"{'bracket_high_m':>15}  binding criterion"]  # fmt: skip

    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    for r in rows:
        lines.append(f"{f(r['total_mass_kg'], '14.3f'):>14} {f(r['limiting_cg_z_m'], '16.5f'):>16} "
                     f"{f(r['bracket_low_m'], '14.5f'):>14} {f(r['bracket_high_m'], '15.5f'):>15}"
                     f"  {r.get('binding_criterion') or '-'}")  # fmt: skip
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- grid, failures


def add_engine_arguments(p) -> None:
    p.add_argument("--out", metavar="DIR", required=True, help="write the study below DIR")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--jobs", default="1", metavar="N",
                   help="local worker processes (a dask LocalCluster; default 1)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running dask.distributed scheduler, e.g. tcp://host:8786 "
                   "(its workers need eqsolve installed)")
    add_quiet_option(p)


def read_jobs(args) -> int:
    """--jobs as a whole number from 1 to 256, capped (with one note) at what this
    machine can run at once (eqsolve.studies.cluster.machine_workers); --scheduler's
    address checked for a scheme eqsolve can reach (cluster.check_scheduler_address)."""
    try:
        jobs = int(args.jobs)
    except ValueError:
        jobs = 0
    if not 1 <= jobs <= 256:
        raise InputError(CMDLINE, "--jobs", f"must be a whole number from 1 to 256, got "
                         f"{args.jobs!r}")  # fmt: skip
    if getattr(args, "scheduler", None) is not None:
        cluster.check_scheduler_address(args.scheduler)
    cap, why = cluster.machine_workers()
    if jobs > cap:
        note(f"--jobs {jobs} is more than this machine runs at once ({why}): {cap} "
             f"worker{'s' * (cap != 1)}")
        jobs = cap
    return jobs


def read_max_cases(args):
    if getattr(args, "max_cases", None) is None:
        return None
    try:
        v = int(args.max_cases)
    except ValueError:
        v = 0
    if v < 1:
        raise InputError(CMDLINE, "--max-cases", f"must be a whole number >= 1, got "
                         f"{args.max_cases!r}")  # fmt: skip
    return v


class CaseProgress:
    """The engine's progress callback: one bar over cases on stderr."""

    def __init__(self, enabled=True):
        self.enabled = enabled

    def __call__(self, done, running, failed, total, eta_s):
        if self.enabled:
            sys.stderr.write("eqsolve study: " + grid.format_progress(done, running, failed,
                                                                      total, eta_s) + "\n")
            sys.stderr.flush()


def execute_grid(args) -> int:
    study = load_study(args.study_file, max_cases=read_max_cases(args))
    jobs = read_jobs(args)
    grid.check_out_dir(args.out, (study.cases_dir,))
    outcome = grid.run_study(study, args.out, jobs=jobs, scheduler=args.scheduler,
                             progress=CaseProgress(enabled=not args.quiet))  # fmt: skip
    out(grid.format_outcome(outcome))
    return _study_exit(outcome)


def execute_failures(args) -> int:
    jobs = read_jobs(args)
    outcome = failures.run_failure_study(args.problem, args.heel, args.method, args.out,
                                         pairs=args.pairs, jobs=jobs,
                                         scheduler=args.scheduler,
                                         progress=CaseProgress(enabled=not args.quiet))
    out(failures.format_failures(outcome))
    return _study_exit(outcome)


def execute_wave(args) -> int:
    from eqsolve.cli.run import read_wave

    jobs = read_jobs(args)
    given = read_wave(args, with_crest=False) or {}
    pair = (given["height"], given["length"]) if "height" in given else None
    try:
        crests = int(args.crests)
    except ValueError:
        raise InputError(CMDLINE, "--crests", f"must be a whole number from 1 to "
                         f"{wave.MAX_CRESTS}, got {args.crests!r}") from None
    criteria = load_criteria(args.criteria) if args.criteria is not None else None
    outcome = wave.run_wave_study(args.problem, pair, given.get("heading_deg"), crests,
                                  args.heel, args.method, args.out, criteria=criteria,
                                  jobs=jobs, scheduler=args.scheduler,
                                  progress=CaseProgress(enabled=not args.quiet),
                                  profile=args.profile)
    out(grid.format_outcome(outcome, id_column="case") + wave.wave_exit_note(outcome.summary)
        + "\n")
    return _study_exit(outcome)


def _study_exit(outcome) -> int:
    if outcome.n_failed:
        warn(f"{outcome.n_failed} of {len(outcome.results)} cases failed (their rows in "
             "summary.csv say why)")  # fmt: skip
    return outcome.exit_code
