"""`eqsolve design`: the least bag pressure whose curve meets a required righting moment.

    eqsolve design [PROBLEM.toml] --require FILE.csv [--per-pair] --out DIR
                   [--p-min PA] [--p-max PA] [--max-iter N] [--heel SPEC] [--quiet]

The loop itself is eqsolve.studies.design. Exit code 0 when the requirement is met on
the curve solved afresh at the design pressures, 1 when it is unreachable, not verified
or the iteration cap was hit, 2 for bad input.
"""

from __future__ import annotations

import math
import sys

from eqsolve.cli.common import (
    CMDLINE,
    add_problem_argument,
    add_quiet_option,
    check_out_dir,
    load,
    out,
    parse_heels,
)
from eqsolve.errors import InputError
from eqsolve.model import checks
from eqsolve.studies import design

SUMMARY = "the least bag pressure whose curve meets a required righting moment"
DESCRIPTION = ("Least bag pressure whose stability curve meets a required minimum righting "
               "moment (sequential convex programming).")  # fmt: skip


def add_arguments(p) -> None:
    add_problem_argument(p)
    p.add_argument("--require", metavar="FILE.csv", required=True,
                   help="columns heel_deg,min_righting_moment_Nm")
    p.add_argument("--per-pair", action="store_true",
                   help="one pressure per pair of mirrored bags instead of one for all")
    p.add_argument("--out", metavar="DIR", required=True, help="write the design below DIR")
    p.add_argument("--p-min", metavar="PA", default=str(design.P_MIN),
                   help=f"lowest gauge pressure allowed, Pa (default {design.P_MIN:g})")
    p.add_argument("--p-max", metavar="PA", default=str(design.P_MAX),
                   help=f"highest gauge pressure allowed, Pa (default {design.P_MAX:g})")
    p.add_argument("--max-iter", metavar="N", default=str(design.MAX_ITER),
                   help=f"iteration cap (default {design.MAX_ITER})")
    p.add_argument("--heel", metavar="SPEC", default=None,
                   help="heels of the verified curve in DIR/verified besides the required "
                   "ones and every 5 deg from 0 to them")
    add_quiet_option(p)


def _positive(text, field):
    try:
        v = float(text)
    except ValueError:
        raise InputError(CMDLINE, field, f"must be a number > 0, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise InputError(CMDLINE, field, f"must be a number > 0, got {text!r}")
    return v


def _max_iter(text) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise InputError(CMDLINE, "--max-iter", f"must be an integer >= 1, got {text!r}")
    return n


def log_iteration(stream=None):
    """The design loop's `log` callback: one stderr line per iteration."""
    stream = sys.stderr if stream is None else stream

    def log(row):
        qs = ", ".join(f"{v:.1f}" for v in row["q_Pa"])
        sf = row["shortfall_Nm"]
        stream.write(f"eqsolve design: iteration {row['iteration']}: q = [{qs}] Pa, "
                     f"shortfall {'-' if sf is None else format(sf, '.4g')} N m, "
                     f"{'accepted' if row['accepted'] else 'rejected'}"
                     f"{', ' + row['note'] if row['note'] else ''}\n")  # fmt: skip
        stream.flush()

    return log


def execute(args) -> int:
    lo, hi = _positive(args.p_min, "--p-min"), _positive(args.p_max, "--p-max")
    if not lo < hi:
        raise InputError(CMDLINE, "--p-min", f"must be below --p-max ({lo:g} >= {hi:g})")
    max_iter = _max_iter(args.max_iter)
    extra = parse_heels(args.heel) if args.heel is not None else []
    heels, R = design.read_requirement(args.require)
    out_dir = check_out_dir(args.out)
    problem = load(args.problem)
    groups = design.pressure_groups(problem, args.per_pair)
    if not groups or not groups[0].bags:
        raise InputError(problem.file or CMDLINE, "bag", "no flexible bag: the pressure does "
                         "not change the curve of rigid bags")  # fmt: skip
    checks.check_physics(problem.with_pressure(lo))
    result = design.run_design(problem, groups, heels, R, lo, hi, max_iter, out_dir, extra,
                               requirement_file=args.require,
                               log=None if args.quiet else log_iteration())  # fmt: skip
    out(format_report(result))
    return 0 if result["status"] == "met" else 1


def format_report(doc) -> str:
    lines = [f"eqsolve {doc['eqsolve_version']}: design of {doc['problem']['name']}: "
             f"{doc['status']} after {doc['n_iterations']} iterations"]  # fmt: skip
    lines.append("  " + doc["message"])
    lines.append("  pressures: " + ", ".join(f"{k} {v:.1f} Pa"
                                            for k, v in doc["pressures_Pa"].items()))
    lines.append(f"{'heel_deg':>9} {'required_Nm':>12} {'M_Nm':>12} {'margin_Nm':>11} {'met':>4}")
    for v in doc["verified"]:
        M = v["righting_moment_Nm"]
        lines.append(f"{v['heel_deg']:9.2f} {v['min_righting_moment_Nm']:12.4f} "
                     f"{'-' if M is None else format(M, '12.4f'):>12} "
                     f"{'-' if M is None else format(v['margin_Nm'], '11.4f'):>11} "
                     f"{'yes' if v['met'] else 'no':>4}")  # fmt: skip
    return "\n".join(lines) + "\n"
