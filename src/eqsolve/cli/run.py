"""The command line (docs/cli.md): parse, validate, call solve_curve, report.

    eqsolve [PROBLEM.toml] --heel SPEC [--method nlp|relax|drainage] [--rigid]
            [--pressure PA] [--out DIR] [--export-meshes] [--sensitivity] [--json]
            [--quiet] [--damping C|critical] [--mass-scaling]
    eqsolve study ...    eqsolve design ...     (subcommands, dispatched lazily)

Everything the user typed is validated before the problem is solved and before DIR is
created or touched, so bad input never costs a run and never damages DIR. Every
InputError becomes one stderr line `eqsolve: error: FILE: FIELD: message`, exit 2.
The reference of every option, file and column is docs/cli.md.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.resources
import importlib.util
import math
import os
import sys
from pathlib import Path

from eqsolve import __version__
from eqsolve.errors import InputError
from eqsolve.methods import registry

CMDLINE = "command line"
DEFAULT_HEELS = "0:5:90"
DEFAULT_PROBLEM = "ac313_1to5.toml"  # in the package data, eqsolve/problems/
METHODS = ("nlp", "relax", "drainage")
SUBCOMMANDS = ("study", "design")
SUBCOMMAND_MODULES = {"study": "eqsolve.studies.pressure", "design": "eqsolve.studies.design"}
METHOD_MODULES = {"nlp": "eqsolve.methods.nlp.solver", "relax": "eqsolve.methods.relax.solver",
                  "drainage": "eqsolve.methods.drainage"}
HEEL_LIMIT_DEG = 180.0
HEEL_TOL_DEG = 1e-9  # STOP counts as reached within this (in units of STEP, relative)
MAX_STATES = 100_000  # a typo like 0:1e-9:90 is an error, not a hung run


# --------------------------------------------------------------------------- parsing


class UsageParser(argparse.ArgumentParser):
    """argparse that raises InputError("command line", FIELD, message) instead of exiting."""

    def error(self, message):
        raise usage_error(message)


def usage_error(message: str) -> InputError:
    """An argparse message turned into InputError with the option at fault as FIELD."""
    message = " ".join(str(message).split())
    if message.startswith("argument "):
        head, _, rest = message[len("argument ") :].partition(": ")
        return InputError(CMDLINE, head.split("/")[0], rest or "invalid")
    if message.startswith("unrecognized arguments: "):
        args = message[len("unrecognized arguments: ") :]
        return InputError(CMDLINE, args.split(" ")[0], f"unrecognized argument(s): {args}")
    return InputError(CMDLINE, "usage", message)


def build_parser() -> argparse.ArgumentParser:
    p = UsageParser(
        prog="eqsolve",
        allow_abbrev=False,  # later options and subcommands must not change meanings
        description="Lateral static stability (righting moment and GZ against heel) of a "
        "rigid body floating on flexible flotation bags.",
        epilog="Subcommands: eqsolve study ..., eqsolve design ... (when installed). "
        "Exit codes: 0 every state converged, 1 some state did not, 2 bad input.",
    )
    p.add_argument(
        "problem", nargs="?", metavar="PROBLEM.toml",
        help=f"problem file (default: the bundled {DEFAULT_PROBLEM})",
    )  # fmt: skip
    p.add_argument(
        "--heel", default=DEFAULT_HEELS, metavar="SPEC",
        help="START:STEP:STOP (inclusive) or a comma list, degrees in [-180, 180] "
        f"(default {DEFAULT_HEELS})",
    )  # fmt: skip
    p.add_argument("--method", choices=METHODS, default="nlp", help="default nlp")
    p.add_argument("--rigid", action="store_true", help="treat every bag as rigid")
    p.add_argument("--pressure", metavar="PA", help="design gauge pressure of every bag, Pa")
    p.add_argument("--out", metavar="DIR", help="write the results files below DIR")
    p.add_argument("--export-meshes", action="store_true",
                   help="with --out: equilibrium meshes of every state as PLY")
    p.add_argument("--sensitivity", action="store_true",
                   help="add the pressure derivatives to every state")
    p.add_argument("--json", action="store_true",
                   help="print the results document instead of the table")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--damping", metavar="C|critical",
                   help="relax: damping coefficient >= 0, or 'critical' (the default)")
    p.add_argument("--mass-scaling", action="store_true", help="relax: mass scaling")
    p.add_argument("--version", action="version", version=f"eqsolve {__version__}")
    return p


def join_heel_value(argv):
    """`--heel -90:10:90` as `--heel=-90:10:90`: argparse would read -90:10:90 as an option."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a == "--heel" and i + 1 < len(argv) and not argv[i + 1].startswith("--"):
            out.append(f"--heel={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _number(text, field, what):
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise InputError(CMDLINE, field, f"{what}, got {text!r}") from None
    if not math.isfinite(v):
        raise InputError(CMDLINE, field, f"{what}, got {text!r}")
    return v


def parse_heels(spec) -> list:
    """Heels in degrees, ascending, from START:STEP:STOP or a comma list.

    START:STEP:STOP : STEP > 0, START <= STOP, START, START+STEP, ... up to STOP
                      inclusive (STOP counts as reached within 1e-9 STEP).
    a,b,c           : sorted ascending, duplicates removed (one value is a list too).
    Every heel in [-180, 180]. Raises InputError("command line", "--heel", ...).
    """
    field = "--heel"
    text = "" if spec is None else str(spec).strip()
    if not text:
        raise InputError(CMDLINE, field, "empty heel specification: give START:STEP:STOP "
                         "(e.g. 0:5:90) or a comma list (e.g. 0,10,35)")  # fmt: skip
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(CMDLINE, field, f"{text!r}: a range is START:STEP:STOP, "
                             "three numbers (e.g. 0:5:90)")  # fmt: skip
        start, step, stop = (_number(s.strip(), field, f"{text!r}: {name} must be a number")
                             for s, name in zip(parts, ("START", "STEP", "STOP")))  # fmt: skip
        if not step > 0:
            raise InputError(CMDLINE, field, f"{text!r}: STEP must be > 0, got {step:g}")
        if not start <= stop:
            raise InputError(CMDLINE, field, f"{text!r}: START must be <= STOP, "
                             f"got {start:g} > {stop:g}")  # fmt: skip
        count = math.floor((stop - start) / step + HEEL_TOL_DEG) + 1
        if count > MAX_STATES:
            raise InputError(CMDLINE, field, f"{text!r}: {count} states, more than "
                             f"{MAX_STATES}: is STEP a typo?")  # fmt: skip
        heels = [start + k * step for k in range(count)]
        # k * step in binary floating point: 0.1 * 3 is 0.30000000000000004
        heels = [round(h, 9) + 0.0 for h in heels]
        if abs(heels[-1] - stop) <= HEEL_TOL_DEG * step:
            heels[-1] = stop + 0.0
    else:
        parts = [s.strip() for s in text.split(",")]
        if any(s == "" for s in parts):
            raise InputError(CMDLINE, field, f"{text!r}: empty entry in the comma list")
        heels = sorted({_number(s, field, f"{text!r}: every heel must be a number") + 0.0
                        for s in parts})  # fmt: skip
    bad = [h for h in heels if abs(h) > HEEL_LIMIT_DEG]
    if bad:
        raise InputError(CMDLINE, field, f"{text!r}: heel {bad[0]:g} deg is outside "
                         f"[-{HEEL_LIMIT_DEG:g}, {HEEL_LIMIT_DEG:g}]")  # fmt: skip
    return heels


def parse_pressure(text):
    if text is None:
        return None
    v = _number(text, "--pressure", "must be a gauge pressure > 0 Pa")
    if not v > 0:
        raise InputError(CMDLINE, "--pressure", f"must be a gauge pressure > 0 Pa, got {text!r}")
    return v


def parse_damping(text):
    """'critical' or a float >= 0 (s^-1 as the relax solver defines it)."""
    if text is None or str(text).strip().lower() == "critical":
        return "critical"
    v = _number(text, "--damping", "must be a number >= 0 or 'critical'")
    if v < 0:
        raise InputError(CMDLINE, "--damping", f"must be a number >= 0 or 'critical', got {text!r}")
    return v


def check_out_dir(out):
    """DIR may exist (a directory) or not yet (then its nearest existing parent must be a
    writable directory). Nothing is created here."""
    p = Path(out).expanduser()
    if p.exists() and not p.is_dir():
        raise InputError(CMDLINE, "--out", f"{out} exists and is not a directory")
    a = p.absolute()
    while not a.exists() and a != a.parent:
        a = a.parent
    if not a.is_dir():
        raise InputError(CMDLINE, "--out", f"{a} is not a directory, cannot create {out} in it")
    if not os.access(a, os.W_OK | os.X_OK):
        raise InputError(CMDLINE, "--out", f"{a} is not writable")
    return p


def check_method_available(method):
    if importlib.util.find_spec(METHOD_MODULES[method]) is None:
        raise InputError(CMDLINE, "--method",
                         f"method {method} is not available in this installation")  # fmt: skip


def load(path):
    """The problem at `path`, or the bundled default; geometry checks are left to the caller."""
    from eqsolve.model.loader import load_problem

    if path is not None:
        return load_problem(path, check=False)
    ref = importlib.resources.files("eqsolve").joinpath("problems", DEFAULT_PROBLEM)
    if not ref.is_file():
        raise InputError(f"<bundled>/{DEFAULT_PROBLEM}", "file",
                         "the bundled default problem is missing from this installation; "
                         "give a PROBLEM.toml")  # fmt: skip
    with importlib.resources.as_file(ref) as real:
        return load_problem(real, check=False)


# --------------------------------------------------------------------------- reporting


def _f(v, fmt, none="-"):
    if v is None:
        return none
    text = format(v, fmt)
    if "e" not in text and float(text) == 0.0:
        text = text.replace("-", " ")  # -0.00000 is noise around zero
    return text


def format_table(document, bags_text) -> str:
    """The default stdout: header, one row per state, the stability summary."""
    prob = document["problem"]
    lines = [
        f"eqsolve {document['eqsolve_version']}: {prob['name']} ({prob['file']}): "
        f"method {document['method']}, {bags_text}, {len(document['states'])} states"
    ]
    lines.append(f"{'heel_deg':>9} {'righting_moment_Nm':>19} {'gz_m':>10} {'trim_deg':>9} "
                 f"{'cg_height_m':>12} {'converged':>9}")  # fmt: skip
    for s in document["states"]:
        lines.append(
            f"{_f(s.get('heel_deg'), '9.2f'):>9} {_f(s.get('righting_moment_Nm'), '19.6g'):>19} "
            f"{_f(s.get('gz_m'), '10.5f'):>10} {_f(s.get('trim_deg'), '9.3f'):>9} "
            f"{_f(s.get('cg_height_m'), '12.5f'):>12} "
            f"{'yes' if s.get('converged') else 'no':>9}"
        )
    lines += format_summary(document["summary"])
    return "\n".join(lines) + "\n"


def format_summary(s) -> list:
    na = "n/a (not covered by the heels asked)"
    mx = "n/a"
    if s.get("max_gz_m") is not None:
        mx = f"{s['max_gz_m']:.5f} m at {s['angle_of_max_gz_deg']:.2f} deg (sampled maximum)"
        if s.get("max_gz_at_end_of_range"):
            mx += ", at the last heel: GZ may rise further"
    vanish = s.get("angle_of_vanishing_stability_deg")
    rows = [
        ("GM0, slope of GZ at 0 deg", _val(s.get("gm0_m"), ".5f", "m", na)),
        ("GM0, upright waterplane", _val(s.get("gm0_waterplane_m"), ".5f", "m", "n/a")),
        ("max GZ", mx),
        ("angle of vanishing stability",
         _val(vanish, ".2f", "deg", "not reached within the heels asked")),
        ("area under GZ, 0-30 deg", _val(s.get("area_0_30_m_rad"), ".5f", "m rad", na)),
        ("area under GZ, 0-40 deg", _val(s.get("area_0_40_m_rad"), ".5f", "m rad", na)),
        ("area under GZ, 30-40 deg", _val(s.get("area_30_40_m_rad"), ".5f", "m rad", na)),
    ]  # fmt: skip
    out = ["stability summary (converged states only):"]
    out += [f"  {k:<30} {v}" for k, v in rows]
    c = s.get("ship_criteria") or {}
    out.append("ship criteria, for reference only (IMO 2008 IS Code, MSC.267(85) Part A 2.2; "
               "rotorcraft flotation rules set none):")  # fmt: skip
    names = [
        ("area_0_30", "area 0-30 deg >= 0.055 m rad"),
        ("area_0_40", "area 0-40 deg >= 0.090 m rad"),
        ("area_30_40", "area 30-40 deg >= 0.030 m rad"),
        ("gz_at_30_or_more", "GZ >= 0.20 m at a heel >= 30 deg"),
        ("angle_of_max_gz", "angle of max GZ >= 25 deg"),
        ("gm0", "GM0 >= 0.15 m"),
    ]
    for key, label in names:
        v = c.get(key)
        out.append(f"  {label:<34} {'n/a' if v is None else 'pass' if v else 'fail'}")
    return out


def _val(v, fmt, unit, na):
    return na if v is None else f"{v:{fmt}} {unit}"


# --------------------------------------------------------------------------- main


def fail(err: InputError, stream=None) -> int:
    stream = sys.stderr if stream is None else stream
    text = " ".join(str(err).split())  # exactly one line
    stream.write(f"eqsolve: error: {text}\n")
    stream.flush()
    return 2


def run_subcommand(name, argv) -> int:
    """`eqsolve study ...` -> eqsolve.study.main(argv), imported only when asked for."""
    try:
        module = importlib.import_module(SUBCOMMAND_MODULES[name])
    except ModuleNotFoundError as err:
        if err.name != SUBCOMMAND_MODULES[name]:
            raise
        return fail(InputError(CMDLINE, name,
                               f"subcommand {name!r} is not available in this version of "
                               f"eqsolve ({__version__})"))  # fmt: skip
    entry = getattr(module, "main", None)
    if entry is None:
        return fail(InputError(CMDLINE, name, f"subcommand {name!r} has no entry point"))
    try:
        return int(entry(list(argv)) or 0)
    except InputError as err:
        return fail(err)


def main(argv=None) -> int:
    """The console script `eqsolve`. Returns the exit code (0, 1 or 2)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        return run_subcommand(argv[0], argv[1:])
    try:
        return run(argv)
    except InputError as err:
        return fail(err)
    except KeyboardInterrupt:
        sys.stderr.write("\neqsolve: interrupted\n")
        return 130


def run(argv) -> int:
    try:
        args = build_parser().parse_args(join_heel_value(argv))
    except SystemExit as done:  # --help, --version
        return int(done.code or 0)

    # Everything the user typed, before any work and before DIR is touched.
    heels = parse_heels(args.heel)
    pressure = parse_pressure(args.pressure)
    if args.export_meshes and not args.out:
        raise InputError(CMDLINE, "--export-meshes", "needs --out DIR to write the meshes into")
    if args.method != "relax" and (args.damping is not None or args.mass_scaling):
        option = "--damping" if args.damping is not None else "--mass-scaling"
        raise InputError(CMDLINE, option, f"applies to --method relax only, "
                         f"not {args.method}")  # fmt: skip
    damping = parse_damping(args.damping)
    out_dir = check_out_dir(args.out) if args.out else None
    check_method_available(args.method)
    if args.sensitivity and registry.METHODS[args.method].setting("sensitivity") is None:
        raise InputError(CMDLINE, "--sensitivity", f"method {args.method} gives no "
                         "sensitivities (nlp does)")

    problem = load(args.problem)
    if pressure is not None:
        problem = problem.with_pressure(pressure)
    if args.rigid:
        problem = problem.with_rigid_bags()
    from eqsolve.model.checks import check_physics

    check_physics(problem)

    from eqsolve.report.document import build_document, describe_bags, dumps
    from eqsolve.cli.progress import Progress
    from eqsolve.methods.registry import solve_curve

    solver_settings = {"sensitivity": True} if args.sensitivity else {}
    if args.method == "nlp":
        solver_settings = {"sensitivity": bool(args.sensitivity)}
    if args.method == "relax":
        solver_settings.update(damping=damping, mass_scaling=bool(args.mass_scaling))
    progress = Progress(sys.stderr, enabled=not args.quiet)
    try:
        curve = solve_curve(problem, heels, args.method, dict(solver_settings), progress)
    finally:
        progress.close()

    settings = {
        "rigid": bool(args.rigid or args.method == "drainage"),
        "pressure_override_Pa": pressure,
        "heel_spec": str(args.heel),
        **solver_settings,
    }
    document = build_document(problem, args.method, curve, settings)

    if out_dir is not None:
        from eqsolve.report.files import write_results

        try:
            write_results(out_dir, document, curve, export_meshes=args.export_meshes)
        except OSError as err:
            raise InputError(CMDLINE, "--out", f"cannot write the results below {out_dir}: "
                             f"{err.strerror or err}")  # fmt: skip

    if args.json:
        sys.stdout.write(dumps(document))
    else:
        sys.stdout.write(format_table(document, describe_bags(problem, args.method)))
    sys.stdout.flush()

    failed = [s["heel_deg"] for s in document["states"] if not s.get("converged")]
    if failed:
        heels_txt = ", ".join(f"{h:g}" for h in failed)
        sys.stderr.write(f"eqsolve: warning: {len(failed)} of {len(document['states'])} "
                         f"states did not converge (heel {heels_txt} deg)\n")  # fmt: skip
        return 1
    return 0
