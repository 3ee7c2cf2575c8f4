"""`eqsolve [run] [PROBLEM.toml] [options]`: the stability curve of one problem.

Everything the user typed is validated before the problem is solved and before DIR is
created or touched, so bad input never costs a run and never damages DIR. The options
come in groups, each one function that adds it to the parser and one that reads it
back (add_*_options / read_*): a new option is a line in its group. The method options
(--sensitivity, --damping, --mass-scaling, ...) are not listed here: they are built
from the method registry, so that an option the chosen method does not take is a usage
error naming it. docs/cli.md is the reference of every option, file and column.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from eqsolve import __version__, api
from eqsolve.cli.common import (
    CMDLINE,
    DEFAULT_HEELS,
    UsageParser,
    add_problem_argument,
    add_quiet_option,
    check_results_out_dir,
    load,
    number,
    out,
    parse_heels,
    run_command,
    warn,
)
from eqsolve.cli.progress import Progress
from eqsolve.errors import InputError
from eqsolve.heels import FREE
from eqsolve.methods import registry
from eqsolve.report.criteria import DEFAULT_SET, load_criteria
from eqsolve.report.pdf import report_pdf
from eqsolve.report.stability import ship_limits
from eqsolve.report.table import (format_comparison, format_floating_attitude,
                                  format_load_case_summary, format_reserve_buoyancy)
from eqsolve.results import as_result, as_summary
from eqsolve.report.document import describe_bags, dumps

SUMMARY = "the stability curve of one problem (the default command)"
DESCRIPTION = (
    "Lateral static stability of a rigid body floating on flexible flotation bags: one "
    "static equilibrium per heel angle, the righting moment and GZ against heel, and the "
    "stability summary. `eqsolve run ...` and `eqsolve ...` are the same command; a "
    "problem file named like a subcommand is given with its directory: ./study."
)
EPILOG = (
    "Exit codes: 0 every state converged, 1 a state did not (it is still written), "
    "2 bad input (one `eqsolve: error:` line, nothing written)."
)
DEFAULT_METHOD = "nlp"


# --------------------------------------------------------------------------- option groups


def add_arguments(p) -> None:
    """Every argument of a run, group by group."""
    add_problem_argument(p)
    add_heel_options(p)
    add_method_options(p)
    add_load_options(p)
    add_wave_options(p)
    add_output_options(p)
    p.add_argument("--version", action="version", version=f"eqsolve {__version__}")


def add_heel_options(p) -> None:
    g = p.add_argument_group("heels")
    g.add_argument(
        "--heel", default=DEFAULT_HEELS, metavar="SPEC",
        help="START:STEP:STOP (inclusive) or a comma list, degrees in [-180, 180] "
        f"(default {DEFAULT_HEELS}), or 'free': one state with heel an unknown, the "
        "floating attitude (nlp, drainage)",
    )  # fmt: skip
    g.add_argument("--heeling-moment", metavar="NM",
                   help="with --heel free: a constant moment about the world +x axis, N m, "
                   "that turns the body toward +heel (wind, a towing load)")


def read_heels(args):
    """A list of heels (deg, ascending) or heels.FREE."""
    return parse_heels(args.heel, "--heel", allow_free=True)


def read_heeling_moment(args, heels):
    if args.heeling_moment is None:
        return None
    if heels != FREE:
        raise InputError(CMDLINE, "--heeling-moment", "applies to --heel free only (the "
                         "heel is then the unknown that the moment sets)")  # fmt: skip
    return number(args.heeling_moment, "--heeling-moment", "must be a number, N m")


def add_load_options(p) -> None:
    g = p.add_argument_group("load case")
    g.add_argument("--rigid", action="store_true", help="treat every bag as rigid")
    g.add_argument("--pressure", metavar="PA|NAME=PA[,NAME=PA...]",
                   help="design gauge pressure of every bag, Pa, or of the bags named")
    g.add_argument("--failed", metavar="NAME[,NAME...]", action="append",
                   help="those bags have failed (lost their gas); their mass stays on the "
                   "body at the bag's center; may be given more than once")
    g.add_argument("--item", metavar="NAME=KG[,NAME=KG...]",
                   help="those weight items' masses for this run, kg (a fuel state, no "
                   "crew); the problem's body must be [[body.item]] rows")
    g.add_argument("--max-elements", metavar="N",
                   help="raise the cap on the mesh triangles a problem may ask for "
                   "(docs/robustness.md)")
    g.add_argument("--criteria", metavar="FILE.toml|NAME",
                   help="the stability criteria to evaluate: a criteria file or a bundled "
                   "set (imo-2008-is-2.2, the default; rotorcraft-example)")


def add_wave_options(p) -> None:
    g = p.add_argument_group("wave", "A regular wave held still (docs/waves.md); each "
                             "option overrides the problem file's [wave].")
    g.add_argument("--wave", metavar="HEIGHT,LENGTH",
                   help="wave height (crest to trough) and length, m")
    g.add_argument("--wave-heading", metavar="DEG",
                   help="travel direction from the body's +x toward +y, deg (default 0: "
                        "head sea, travelling aft; 90: beam sea from port)")
    g.add_argument("--wave-crest", metavar="M",
                   help="a crest's position along the travel direction from the CG, m "
                        "(default 0: crest at the CG)")


def read_wave(args, with_crest=True):
    """The wave options as Problem.with_wave's overrides, or None when none was given."""
    out = {}
    if args.wave is not None:
        parts = str(args.wave).split(",")
        what = "must be HEIGHT,LENGTH in m, two numbers (e.g. 0.2,3.0)"
        if len(parts) != 2:
            raise InputError(CMDLINE, "--wave", f"{what}, got {args.wave!r}")
        out["height"] = number(parts[0].strip(), "--wave", what)
        out["length"] = number(parts[1].strip(), "--wave", what)
    if args.wave_heading is not None:
        out["heading_deg"] = number(args.wave_heading, "--wave-heading", "must be a number "
                                    "of degrees")
    if with_crest and getattr(args, "wave_crest", None) is not None:
        out["crest_m"] = number(args.wave_crest, "--wave-crest", "must be a number of m")
    return out or None


def read_pressure(args):
    """None, a number (every bag) or {bag name: Pa}; the names are checked against the
    problem when it is loaded."""
    text = args.pressure
    if text is None:
        return None
    what = "must be a gauge pressure > 0 Pa, or NAME=PA[,NAME=PA...]"
    if "=" not in text:
        v = number(text, "--pressure", what)
        if not v > 0:
            raise InputError(CMDLINE, "--pressure", f"{what}, got {text!r}")
        return v
    return _named_numbers(text, "--pressure", "bag", what, lambda v: v > 0, repr)


def read_items(args):
    """None or {item name: kg}; the names are checked against the problem when it is
    loaded (Problem.with_items)."""
    text = getattr(args, "item", None)
    if text is None:
        return None
    what = "must be NAME=KG[,NAME=KG...], masses in kg >= 0"
    return _named_numbers(text, "--item", "item", what, lambda v: v >= 0,
                          lambda value: repr(value.strip()))


def _named_numbers(text, option, noun, what, valid, shown) -> dict:
    """{name: number} of `NAME=VALUE[,NAME=VALUE...]` typed for `option`: each name once,
    each value a number that `valid` accepts (else one error naming the option)."""
    out = {}
    for part in text.split(","):
        name, sep, value = part.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(CMDLINE, option, f"{what}, got {text!r}")
        if name in out:
            raise InputError(CMDLINE, option, f"{noun} {name!r} given twice")
        v = number(value.strip(), option, f"{name}: {what}")
        if not valid(v):
            raise InputError(CMDLINE, option, f"{name}: {what}, got {shown(value)}")
        out[name] = v
    return out


def read_failed(args) -> tuple:
    """The bags of every --failed (it accumulates: `--failed A --failed B` is A,B)."""
    if args.failed is None:
        return ()
    names = []
    for text in args.failed:
        parts = [n.strip() for n in text.split(",")]
        if not all(parts):
            raise InputError(CMDLINE, "--failed", f"a comma list of bag names, got {text!r}")
        for n in parts:
            if n in names:
                raise InputError(CMDLINE, "--failed", f"bag {n!r} named twice")
            names.append(n)
    return tuple(names)


def add_output_options(p) -> None:
    g = p.add_argument_group("output")
    g.add_argument("--out", metavar="DIR", help="write the results files below DIR")
    g.add_argument("--export-meshes", action="store_true",
                   help="with --out: the equilibrium geometry of every state below "
                   "DIR/meshes/: PLY surfaces (hull, each bag) and the ParaView files "
                   "(curve.pvd over heel; per state hull, bag, straps and waterplane .vtu "
                   "with their fields)")
    g.add_argument("--compare", choices=("rigid",),
                   help="rigid: overlay the rigid-bag drainage curve on curve.png and add it "
                   "to the results document as `comparison`")
    g.add_argument("--report", action="store_true",
                   help="with --out: also DIR/report.pdf (inputs, figures, states, summary, "
                   "criteria)")
    for flag, what in (("--title", "the report's title (default: from the problem's name)"),
                       ("--author", "the report's author"),
                       ("--revision", "the report's revision (e.g. 'B', '2026-12-25')")):
        g.add_argument(flag, metavar="TEXT", help=f"with --report: {what}")
    g.add_argument("--json", action="store_true",
                   help="print the results document instead of the table")
    add_quiet_option(g)


def read_report_fields(args) -> dict:
    """{title, author, revision: text} of the ones given (each needs --report)."""
    out = {}
    for key in REPORT_FIELDS:
        value = getattr(args, key, None)
        if value is None:
            continue
        if not args.report:
            raise InputError(CMDLINE, f"--{key}", "applies to the report: give --report "
                             "(and --out DIR) too")
        if not value.strip() or len(value) > 200 or any(ord(c) < 32 for c in value):
            raise InputError(CMDLINE, f"--{key}", f"must be one line of 1 to 200 "
                             f"characters, got {value[:40]!r}")
        out[key] = value.strip()
    return out


REPORT_FIELDS = ("title", "author", "revision")


def read_out_dir(args):
    if args.report and args.out is None:
        raise InputError(CMDLINE, "--report", "needs --out DIR to write report.pdf into")
    if args.export_meshes and args.out is None:
        raise InputError(CMDLINE, "--export-meshes", "needs --out DIR to write the meshes into")
    extra = ("report.pdf",) if args.report else ()
    if args.out is None:
        return None
    return check_results_out_dir(args.out, args.export_meshes, extra)


# --------------------------------------------------------------------------- method options


def method_flags() -> dict:
    """{flag: [(Method, Setting), ...]}: every command-line option of the registry, with
    the methods that take it, in the registry's order."""
    flags: dict = {}
    for m in registry.METHODS.values():
        for s in m.settings:
            if s.flag:
                flags.setdefault(s.flag, []).append((m, s))
    return flags


def _dest(flag: str) -> str:
    return "method_option_" + flag.lstrip("-").replace("-", "_")


def _default_text(s) -> str:
    if s.is_switch:
        return "on" if s.default else "off"
    return "derived from the problem" if s.default is None else f"{s.default}"


def add_method_options(p) -> None:
    """--method and one option per flag of the registry. A given option is recorded only
    when typed (default SUPPRESS), so that the registry's default applies otherwise."""
    g = p.add_argument_group("method", "Each method takes only its own options below; "
                             "another one is a usage error.")  # fmt: skip
    g.add_argument("--method", choices=tuple(registry.METHODS), default=DEFAULT_METHOD,
                   help=f"default {DEFAULT_METHOD}; drainage treats every bag as rigid")
    for flag, users in method_flags().items():
        names = ", ".join(m.name for m, _ in users)
        s = users[0][1]
        text = f"{names}: {s.help} (default {_default_text(s)})"
        common = dict(dest=_dest(flag), default=argparse.SUPPRESS, help=text)
        if s.is_switch and any(x.default for _, x in users):
            g.add_argument(flag, action=argparse.BooleanOptionalAction, **common)
        elif s.is_switch:
            g.add_argument(flag, action="store_true", **common)
        else:
            metavar = s.metavar or flag.lstrip("-").replace("-", "_").upper()
            g.add_argument(flag, metavar=metavar, **common)


def read_method(args) -> tuple[str, dict]:
    """(method name, its settings resolved by the registry: the typed ones validated, every
    other one at the registry's default)."""
    m = registry.METHODS[args.method]
    given = {}
    for flag, users in method_flags().items():
        dest = _dest(flag)
        if not hasattr(args, dest):
            continue
        s = next((x for x in m.settings if x.flag == flag), None)
        if s is None:
            takers = ", ".join(x.name for x, _ in users)
            own = ", ".join(x.flag for x in m.settings if x.flag)
            own = f"its options: {own}" if own else "it takes no method options"
            raise InputError(CMDLINE, flag, f"is an option of --method {takers}, not of "
                             f"{m.name} ({own})")  # fmt: skip
        try:
            given[s.name] = s.parse(getattr(args, dest))
        except ValueError as err:
            raise InputError(CMDLINE, flag, str(err)) from None
    return m.name, m.resolve(given, CMDLINE)


# --------------------------------------------------------------------------- the run


@dataclass(frozen=True)
class RunRequest:
    """What the user asked for, validated; nothing solved or written yet."""

    problem_file: str | None
    heel_spec: str
    heels: list
    method: str
    method_settings: dict  # registry-resolved
    rigid: bool
    pressure: object  # None, Pa for every bag, or {bag name: Pa}
    failed: tuple
    wave: object  # None, or Problem.with_wave's overrides (read_wave)
    heeling_moment: float | None
    criteria: object
    max_elements: int | None
    out_dir: Path | None
    export_meshes: bool
    compare: str | None
    report: bool
    json: bool
    quiet: bool
    items: object = None  # None or {weight item name: kg}
    report_fields: object = None  # {title, author, revision: text} given for the report


def read_request(args) -> RunRequest:
    heels = read_heels(args)
    heeling_moment = read_heeling_moment(args, heels)
    pressure = read_pressure(args)
    failed = read_failed(args)
    wave = read_wave(args)
    criteria = read_criteria(args)
    max_elements = read_max_elements(args)
    out_dir = read_out_dir(args)
    method, settings = read_method(args)
    return RunRequest(args.problem, str(args.heel), heels, method, settings,
                      bool(args.rigid), pressure, failed, wave, heeling_moment, criteria,
                      max_elements, out_dir, bool(args.export_meshes), args.compare,
                      bool(args.report), bool(args.json), bool(args.quiet),
                      items=read_items(args),
                      report_fields=read_report_fields(args))  # fmt: skip


def read_max_elements(args):
    if args.max_elements is None:
        return None
    v = number(args.max_elements, "--max-elements", "must be a whole number >= 1")
    if not (v >= 1 and v == int(v)):
        raise InputError(CMDLINE, "--max-elements", f"must be a whole number >= 1, got "
                         f"{args.max_elements!r}")  # fmt: skip
    return int(v)


def read_criteria(args):
    """The criteria set, loaded now so that a bad file is an error before any solve."""
    if args.criteria is None:
        return None
    return load_criteria(args.criteria)


#: The options that stand for eqsolve.solve's arguments, so that its errors name them.
FIELDS = {"heels": "--heel", "method": "--method", "pressure": "--pressure",
          "failed": "--failed", "heeling_moment": "--heeling-moment",
          "sensitivity": "--sensitivity", "items": "--item", "wave": "--wave",
          "wave_heading": "--wave-heading", "wave_crest": "--wave-crest"}  # fmt: skip


def execute(args) -> int:
    t_start = time.perf_counter()
    req = read_request(args)
    problem = load(req.problem_file, req.max_elements)
    progress = Progress(enabled=not req.quiet)
    try:
        # the Python API's own path: the same load case, settings and stamped document
        curve = api.solve(problem, req.heels, req.method, rigid=req.rigid,
                          pressure=req.pressure, failed=req.failed, wave=req.wave,
                          heeling_moment=req.heeling_moment, criteria=req.criteria,
                          items=req.items, max_elements=req.max_elements,
                          settings=req.method_settings,
                          progress=progress, source=CMDLINE, fields=FIELDS,
                          heel_spec=req.heel_spec, compare=req.compare)  # fmt: skip
    finally:
        progress.close()
    document = curve.document
    extra = {}
    if req.report:
        extra["report.pdf"] = report_pdf(document, command_line=" ".join(["eqsolve", *argv_of(args)]),
                                         comparison=document.get("comparison"),
                                         problem=curve.problem,
                                         **(req.report_fields or {}))  # fmt: skip

    if req.out_dir is not None:
        try:
            curve.write(req.out_dir, export_meshes=req.export_meshes, extra_files=extra)
        except OSError as err:
            raise InputError(CMDLINE, "--out", f"cannot write the results below "
                             f"{req.out_dir}: {err.strerror or err}")  # fmt: skip
        except InputError as err:
            if err.field != "out_dir":
                raise
            raise InputError(CMDLINE, "--out", err.message) from None  # the option, here

    result = curve.result
    closing = closing_line(result, time.perf_counter() - t_start)
    if req.json:
        out(dumps(document))
        if not req.quiet:  # stdout is the document alone
            sys.stderr.write(f"eqsolve: {closing}\n")
    else:
        out(format_table(result, describe_bags(curve.problem, req.method)) + closing + "\n")

    failed = [s for s in result.states if not s.converged]
    if failed:
        # a free heel without an attitude says why (a capsize): there is no heel to name
        heels_txt = ", ".join(
            f"free: {s.failure or 'no attitude found'}" if s.heel_deg is None
            else f"{s.heel_deg:g} deg" for s in failed)
        warn(f"{len(failed)} of {len(result.states)} states did not converge "
             f"(heel {heels_txt})")  # fmt: skip
        return 1
    return 0


def argv_of(args) -> list:
    """The command line as typed (for the report), when the parser kept it."""
    return list(getattr(args, "argv", None) or sys.argv[1:])


def build_parser(prog="eqsolve run") -> argparse.ArgumentParser:
    p = UsageParser(prog=prog, description=DESCRIPTION, epilog=EPILOG)
    add_arguments(p)
    return p


def main(argv) -> int:
    """`eqsolve run ARGS`: the exit code (0, 1, 2, 130 or 143)."""
    return run_command(build_parser(), execute, argv)


# --------------------------------------------------------------------------- reporting


def _f(v, fmt, none="-"):
    if v is None:
        return none
    text = format(v, fmt)
    if "e" not in text and float(text) == 0.0:
        text = text.replace("-", " ")  # -0.00000 is noise around zero
    return text


def closing_line(document, total_s) -> str:
    """The run in one line: states converged, solver iterations (re-solves included)
    and the command's wall time. document: a CurveResult or a results document."""
    result = as_result(document)
    states = result.states
    n_conv = sum(1 for s in states if s.converged)
    iters = sum(int(s.iterations or 0) for s in states)
    what = "IPOPT iterations" if result.method == "nlp" else "iterations"
    return (f"{n_conv} of {len(states)} states converged, {iters} {what}, "
            f"{total_s:.1f} s in all")


def format_table(document, bags_text) -> str:
    """The default stdout: header, one row per state, the stability summary (of a
    free-heel run its floating attitude), reserve buoyancy, the criteria and the rigid
    comparison when asked. document: a CurveResult or a results document."""
    result = as_result(document)
    prob = result.problem
    n_added = sum(1 for s in result.states if s.added)
    count = f"{len(result.states)} states" + (
        f" ({len(result.states) - n_added} asked, {n_added} added)" if n_added else "")
    lines = [
        f"eqsolve {result.eqsolve_version}: {prob['name']} ({prob['file']}): "
        f"method {result.method}, {bags_text}, {count}"
    ]
    lines += format_items(result)
    # pitch beside trim: near 90 deg a large trim is a small pitch (docs/reference.md)
    lines.append(f"{'heel_deg':>9} {'righting_moment_Nm':>19} {'gz_m':>10} {'trim_deg':>9} "
                 f"{'pitch_deg':>9} {'cg_height_m':>12} {'converged':>9}")  # fmt: skip
    added = []
    for s in result.states:
        mark = " *" if s.added else ""
        if mark:
            added.append(s)
        lines.append(
            f"{_f(s.heel_deg, '9.2f'):>9} {_f(s.righting_moment_Nm, '19.6g'):>19} "
            f"{_f(s.gz_m, '10.5f'):>10} {_f(s.trim_deg, '9.3f'):>9} "
            f"{_f(s.pitch_deg, '9.3f'):>9} {_f(s.cg_height_m, '12.5f'):>12} "
            f"{'yes' if s.converged else 'no':>9}{mark}"
        )
    for s in added:
        lines.append(f"  * heel {s.heel_deg:.3f} deg not asked: added, {s.added}")
    free = any(st.heel_free for st in result.states)
    if free:
        lines += format_floating_attitude(result.summary)
    else:
        lines += format_summary(result.summary)
        lines.append(format_reserve_buoyancy(result.summary))
        if _has_load_case(result):
            lines += format_load_case_summary(result.summary, reserve=False)
    lines += format_criteria(result.summary, free)
    lines += format_comparison(result)
    return "\n".join(lines) + "\n"


def format_items(document) -> list:
    """The weight items as run (curve.json "items"): one line, none for a single mass."""
    result = as_result(document)
    if not result.items:
        return []
    parts = []
    for it in result.items:
        x, y, z = it["center_of_gravity_m"]
        parts.append(f"{it['name']} {it['mass_kg']:.6g} kg at ({x:.4g}, {y:.4g}, {z:.4g}) m")
    return [f"weight items: {'; '.join(parts)}; total mass {result.total_mass_kg:.6g} kg"]


def _has_load_case(document) -> bool:
    """The two-sided lines (equilibrium heel, both sides, openings) matter when the curve
    may be asymmetric, the heels reach both sides, or they go past 90 deg (the capsized
    equilibrium is a two-sided value), or the problem has openings and the curve found
    its equilibrium heel (their immersion heels are measured from it); from 0 on a
    symmetric curve without openings they would read n/a."""
    result = as_result(document)
    s = result.settings
    heels = [st.heel_deg for st in result.states]
    summary = result.summary
    return bool(s.get("failed_bags")
                or (summary.openings and summary.equilibrium_heel_deg is not None) or isinstance(s.get("pressure_override_Pa"), Mapping)
                or s.get("heeling_moment_Nm")
                or any(st.heel_free for st in result.states)
                or any(h is not None and (h < 0 or h > 90.0) for h in heels))  # fmt: skip


def format_criteria(summary, free=False) -> list:
    """The criteria of summary.criteria: value, limit, verdict (n/a when not computable).
    free: of a free-heel run, whose one state is no curve: when no criterion could be
    judged, one line saying what they need instead of a column of n/a."""
    c = as_summary(summary).criteria
    if not c:
        return []
    if free and all(r.get("pass") is None for r in c["results"]):
        return [f"criteria {c['set']}: not judged: they need the righting-moment curve "
                "of this load case (an imposed-heel run, e.g. --heel 0:5:90)"]
    title = f"criteria {c['set']}"
    if c["set"] == DEFAULT_SET:
        title += (" (IMO 2008 IS Code, MSC.267(85) Part A 2.2, for reference only: rotorcraft "
                  "flotation rules set none)")
    lines = [f"{title}:"]
    for r in c["results"]:
        verdict = "n/a" if r["pass"] is None else "pass" if r["pass"] else "fail"
        value = "-" if r["value"] is None else f"{r['value']:.5g}"
        unit = f" {r['unit']}" if r.get("unit") else ""
        ref = r.get("reference_deg")
        frm = "" if ref is None else f", from {ref:.2f} deg"
        lines.append(f"  {r['name']:<34} {value:>12} (limit {r['limit']:g}{unit}{frm})"
                     f"  {verdict}")
    return lines


def format_summary(s) -> list:
    """The stability summary's lines; s: a Summary or a results document's summary."""
    s = as_summary(s)
    na = "n/a (not covered by the heels asked)"
    mx = "n/a"
    if s.max_gz_m is not None:
        mx = f"{s.max_gz_m:.5f} m at {s.angle_of_max_gz_deg:.2f} deg (refined between states"
        mx += "" if s.max_gz_sampled_m is None else f"; sampled {s.max_gz_sampled_m:.5f} m"
        mx += ")"
        if s.max_gz_at_end_of_range:
            mx += ", at the last heel: GZ may rise further"
    vanish = s.angle_of_vanishing_stability_deg
    e = s.equilibrium_heel_deg
    # the areas and the maximum are measured from the equilibrium heel when the curve
    # brackets one (report.stability.reference_heel), else from the upright

    def span(lo, hi):
        if e is None:
            return f"area under GZ, {lo}-{hi} deg"
        return f"area under GZ, {e + lo:.2f} to {e + hi:.2f}"

    rows = [
        ("GM0, slope of GZ at 0 deg", _val(s.gm0_m, ".5f", "m", na)),
        ("GM0, upright waterplane", _val(s.gm0_waterplane_m, ".5f", "m", "n/a")),
    ]
    if e is not None:
        rows.append((f"GM, slope of GZ at {e:.3f} deg",
                     _val(s.gm_equilibrium_m, ".5f", "m", na)))
    rows += [
        ("max GZ", mx),
        ("angle of vanishing stability",
         _val(vanish, ".2f", "deg", "not reached within the heels asked")),
        (span(0, 30), _val(s.area_0_30_m_rad, ".5f", "m rad", na)),
        (span(0, 40), _val(s.area_0_40_m_rad, ".5f", "m rad", na)),
        (span(30, 40), _val(s.area_30_40_m_rad, ".5f", "m rad", na)),
    ]  # fmt: skip
    lines = ["stability summary (converged states only):"]
    lines += [f"  {k:<30} {v}" for k, v in rows]
    if s.criteria:
        return lines  # format_criteria lists them, with values and limits
    c = s.ship_criteria or {}
    lines.append("ship criteria, for reference only (IMO 2008 IS Code, MSC.267(85) Part A "
                 "2.2; rotorcraft flotation rules set none):")  # fmt: skip
    L = ship_limits()  # the bundled set's limits
    names = [
        ("area_0_30", f"area 0-30 deg >= {L['area_0_30']:.3f} m rad"),
        ("area_0_40", f"area 0-40 deg >= {L['area_0_40']:.3f} m rad"),
        ("area_30_40", f"area 30-40 deg >= {L['area_30_40']:.3f} m rad"),
        ("gz_at_30_or_more", f"GZ >= {L['gz_at_30_or_more']:.2f} m at a heel >= 30 deg"),
        ("angle_of_max_gz", f"angle of max GZ >= {L['angle_of_max_gz']:g} deg"),
        ("gm0", f"GM0 >= {L['gm0']:.2f} m"),
    ]
    for key, label in names:
        v = c.get(key)
        lines.append(f"  {label:<34} {'n/a' if v is None else 'pass' if v else 'fail'}")
    return lines


def _val(v, fmt, unit, na):
    return na if v is None else f"{v:{fmt}} {unit}"


def method_settings_table() -> str:
    """The markdown table of every method's settings, as docs/cli.md shows it."""
    rows = ["| method | setting | option | default | meaning |", "|---|---|---|---|---|"]
    for m in registry.METHODS.values():
        if not m.settings:
            rows.append(f"| {m.name} | (none) | | | |")
        for s in m.settings:
            if s.flag is None:
                option = "(Python only)"
            elif s.is_switch and s.default:
                option = f"`{s.flag}` / `--no-{s.flag[2:]}`"
            elif s.is_switch:
                option = f"`{s.flag}`"
            else:
                option = f"`{s.flag} {s.metavar or s.flag[2:].replace('-', '_').upper()}`"
            default = f"`{json.dumps(s.default)}`"
            meaning = s.help.replace("|", "\\|")
            rows.append(f"| {m.name} | `{s.name}` | {option.replace('|', chr(92) + '|')} | "
                        f"{default} | {meaning} |")
    return "\n".join(rows) + "\n"
