"""`eqsolve study pressure`: the stability curve at several bag pressures, and rigid bags.

    eqsolve study pressure [PROBLEM.toml] [--pressures LIST] [--heel SPEC] --out DIR
                           [--sensitivity-heels LIST] [--rigid-method drainage|nlp]
                           [--quiet]

For every pressure (every bag's design gauge pressure set to it, as `--pressure`
does) the nlp curve with `--sensitivity`, then the rigid-bag curve (`--rigid-method`,
default drainage: rigid nlp reproduces it). Below DIR:

    DIR/pressure_005000Pa/...   one results folder per pressure (curve.json, .csv, .png:
    DIR/rigid/...               exactly what `eqsolve --pressure P --sensitivity` writes)
    DIR/pressure_study.png      GZ against heel of every curve, and dM/dp against heel
    DIR/summary.csv             one row per curve: the stability summary, the maximum
    DIR/summary.json            righting moment and its heel, the sensitivities at the
                                --sensitivity-heels (summary.json also has every setting)

Exit codes as the main command: 0 every state of every curve converged, 1 a state did
not (it is still written), 2 bad input (one `eqsolve: error:` line, nothing written).
"""

from __future__ import annotations

import io
import math
import sys
import time
from pathlib import Path

import numpy as np

from eqsolve import __version__
from eqsolve.errors import InputError

CMDLINE = "command line"
DEFAULT_PRESSURES = "5e3,10e3,20e3,30e3,50e3"
DEFAULT_SENSITIVITY_HEELS = "10,30,60"
STUDIES = ("pressure",)


def build_parser():
    from eqsolve.cli.run import DEFAULT_HEELS, UsageParser

    p = UsageParser(prog="eqsolve study pressure", allow_abbrev=False,
                    description="Stability curves at several bag pressures and with rigid "
                    "bags, one overlay plot and a summary table.")  # fmt: skip
    p.add_argument("problem", nargs="?", metavar="PROBLEM.toml",
                   help="problem file (default: the bundled model)")
    p.add_argument("--pressures", default=DEFAULT_PRESSURES, metavar="LIST",
                   help=f"comma list of gauge pressures, Pa (default {DEFAULT_PRESSURES})")
    p.add_argument("--heel", default=DEFAULT_HEELS, metavar="SPEC",
                   help=f"heels as for eqsolve (default {DEFAULT_HEELS})")
    p.add_argument("--sensitivity-heels", default=None, metavar="LIST",
                   help="heels whose sensitivities go into the summary; each must be one "
                   f"of --heel (default: those of {DEFAULT_SENSITIVITY_HEELS} that are)")
    p.add_argument("--rigid-method", choices=("drainage", "nlp"), default="drainage",
                   help="method of the rigid-bag reference curve (default drainage)")
    p.add_argument("--out", metavar="DIR", required=True, help="write the study below DIR")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def parse_pressures(text) -> list:
    """Sorted unique gauge pressures > 0 (Pa) from a comma list."""
    field = "--pressures"
    parts = [s.strip() for s in str(text).split(",")]
    if not parts or any(s == "" for s in parts):
        raise InputError(CMDLINE, field, f"{text!r}: give a comma list of pressures in Pa, "
                         "e.g. 5e3,10e3,20e3")  # fmt: skip
    out = set()
    for s in parts:
        try:
            v = float(s)
        except ValueError:
            raise InputError(CMDLINE, field, f"{text!r}: {s!r} is not a number") from None
        if not (math.isfinite(v) and v > 0):
            raise InputError(CMDLINE, field, f"{text!r}: every pressure must be a gauge "
                             f"pressure > 0 Pa, got {s!r}")  # fmt: skip
        out.add(v)
    return sorted(out)


def parse_sensitivity_heels(text, heels) -> list:
    field = "--sensitivity-heels"
    if text is None:
        wanted = [float(v) for v in DEFAULT_SENSITIVITY_HEELS.split(",")]
        return [h for h in wanted if any(abs(h - k) < 1e-9 for k in heels)]
    from eqsolve.cli.run import parse_heels

    try:
        asked = parse_heels(text)
    except InputError as err:
        raise InputError(CMDLINE, field, err.message) from None
    for h in asked:
        if not any(abs(h - k) < 1e-9 for k in heels):
            raise InputError(CMDLINE, field, f"heel {h:g} deg is not one of --heel")
    return asked


def label_dir(pressure) -> str:
    """'pressure_005000Pa' for 5e3 (whole pascals; finer values keep their decimals)."""
    if float(pressure).is_integer():
        return f"pressure_{int(pressure):06d}Pa"
    return f"pressure_{pressure:013.6f}Pa"


def main(argv) -> int:
    argv = list(argv)
    if not argv or argv[0] not in STUDIES:
        got = repr(argv[0]) if argv else "nothing"
        raise InputError(CMDLINE, "study", f"which study? expected one of "
                         f"{', '.join(STUDIES)}, got {got}")  # fmt: skip
    from eqsolve.cli.run import check_out_dir, join_heel_value, load, parse_heels

    try:
        args = build_parser().parse_args(join_heel_value(argv[1:]))
    except SystemExit as done:  # --help
        return int(done.code or 0)
    pressures = parse_pressures(args.pressures)
    heels = parse_heels(args.heel)
    sens_heels = parse_sensitivity_heels(args.sensitivity_heels, heels)
    out = check_out_dir(args.out)
    problem = load(args.problem)
    if not problem.bags:
        raise InputError(problem.file or CMDLINE, "bag", "the problem has no bags: a "
                         "pressure study needs at least one")  # fmt: skip
    from eqsolve.model.checks import check_physics

    variants = [(p, problem.with_pressure(p)) for p in pressures]
    for _, v in variants:
        check_physics(v)
    rigid = problem.with_rigid_bags()
    check_physics(rigid)
    outcome = run_study(problem, variants, rigid, heels, sens_heels, args.rigid_method, out,
                        quiet=args.quiet, heel_spec=str(args.heel))
    sys.stdout.write(format_summary(outcome))
    sys.stdout.flush()
    failed = outcome["n_failed_states"]
    if failed:
        sys.stderr.write(f"eqsolve: warning: {failed} states did not converge\n")
        return 1
    return 0


def run_study(problem, variants, rigid, heels, sens_heels, rigid_method, out, quiet=False,
              stream=None, heel_spec=None) -> dict:
    """Solve every curve, write every file; returns the summary document."""
    from eqsolve.report.document import build_document
    from eqsolve.report.files import atomic_write, write_results
    from eqsolve.cli.progress import Progress
    from eqsolve.methods.registry import solve_curve

    stream = sys.stderr if stream is None else stream
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [(f"{p:g} Pa", p, label_dir(p), v, "nlp") for p, v in variants]
    runs.append(("rigid", None, "rigid", rigid, rigid_method))
    curves = []
    for k, (label, p, sub, prob, method) in enumerate(runs):
        if not quiet:
            stream.write(f"eqsolve study: curve {k + 1}/{len(runs)}: {label}, method "
                         f"{method}\n")  # fmt: skip
            stream.flush()
        settings = {"sensitivity": True} if method == "nlp" else {}
        progress = Progress(stream, enabled=not quiet)
        t0 = time.perf_counter()
        try:
            curve = solve_curve(prob, heels, method, dict(settings), progress)
        finally:
            progress.close()
        wall = time.perf_counter() - t0
        doc = build_document(prob, method, curve, {
            "rigid": p is None, "pressure_override_Pa": p, "heel_spec": heel_spec,
            "study": "pressure", **settings})  # fmt: skip
        write_results(out / sub, doc, curve)
        curves.append(curve_entry(label, p, sub, method, doc, sens_heels, wall))
    summary = {
        "eqsolve_version": __version__,
        "study": "pressure",
        "problem": {"name": problem.name,
                    "file": None if problem.file is None else str(problem.file),
                    "sha256": problem.sha256},
        "heel_spec": heel_spec,
        "heels_deg": list(heels),
        "pressures_Pa": [p for p, _ in variants],
        "sensitivity_heels_deg": list(sens_heels),
        "rigid_method": rigid_method,
        "weight_N": problem.weight,
        "curves": curves,
        "n_failed_states": sum(c["n_states"] - c["n_converged"] for c in curves),
    }
    from eqsolve.report.document import dumps

    atomic_write(out / "pressure_study.png", overlay_png(summary, out))
    atomic_write(out / "summary.csv", summary_csv(summary))
    atomic_write(out / "summary.json", dumps(summary))
    return summary


def curve_entry(label, pressure, sub, method, doc, sens_heels, wall) -> dict:
    """One curve of the summary: its stability summary, max moment, sensitivities."""
    states = doc["states"]
    ok = [s for s in states if s.get("converged") and s.get("righting_moment_Nm") is not None]
    pos = [s for s in ok if s["heel_deg"] >= 0.0]
    best = max(pos, key=lambda s: s["righting_moment_Nm"]) if pos else None
    sens = {}
    for h in sens_heels:
        s = next((s for s in states if abs(s["heel_deg"] - h) < 1e-9), None)
        if s is None or not s.get("converged"):
            sens[f"{h:g}"] = None
            continue
        entry = {"righting_moment_Nm": s["righting_moment_Nm"]}
        se = s.get("sensitivity")
        if se is not None:
            entry.update({k: v for k, v in se.items() if k != "kkt"})
        elif method != "nlp":  # rigid bags: the pressure does not enter (exactly 0)
            entry["d_righting_moment_d_pressure_Nm_per_Pa"] = 0.0
        sens[f"{h:g}"] = entry
    peak = parabolic_peak(ok)
    return {
        "label": label,
        "pressure_Pa": pressure,
        "method": method,
        "bag_model": doc["settings"].get("bag_model"),
        "dir": sub,
        "n_states": len(states),
        "n_converged": len(ok),
        "wall_s": wall,
        "max_righting_moment_Nm": None if best is None else best["righting_moment_Nm"],
        "angle_of_max_moment_deg": None if best is None else best["heel_deg"],
        **peak,
        "summary": doc["summary"],
        "curve": [{"heel_deg": s["heel_deg"], "gz_m": s.get("gz_m"),
                   "righting_moment_Nm": s.get("righting_moment_Nm"),
                   "converged": s.get("converged"),
                   "d_righting_moment_d_pressure_Nm_per_Pa":
                       (s.get("sensitivity") or {}).get("d_righting_moment_d_pressure_Nm_per_Pa")}
                  for s in states],
        "sensitivity": sens,
    }  # fmt: skip


def parabolic_peak(states) -> dict:
    """The maximum of M by the parabola through the sampled maximum and its two
    neighbours (converged states, heel >= 0), and how its heel moves with pressure.

    With M(t) ~ a t^2 + b t + c about the sampled maximum, the peak is at t* = -b / 2a;
    the same fit of the states' dM/dp (all bags together) gives a_p, b_p and
    dt*/dp = -(b_p a - b a_p) / (2 a^2). All None when the maximum is at an end of the
    range, or (the derivative) when a neighbour has no sensitivity.
    """
    none = {"max_righting_moment_parabolic_Nm": None, "angle_of_max_moment_parabolic_deg": None,
            "d_angle_of_max_moment_d_pressure_deg_per_kPa": None}
    pos = sorted((s for s in states if s["heel_deg"] >= 0.0), key=lambda s: s["heel_deg"])
    if len(pos) < 3:
        return none
    i = max(range(len(pos)), key=lambda k: pos[k]["righting_moment_Nm"])
    if i == 0 or i == len(pos) - 1:
        return none
    trio = pos[i - 1 : i + 2]
    t = np.array([s["heel_deg"] for s in trio]) - trio[1]["heel_deg"]
    V = np.vander(t, 3)  # columns t^2, t, 1
    a, b, c = np.linalg.solve(V, [s["righting_moment_Nm"] for s in trio])
    if not a < 0:
        return none
    ts = -b / (2 * a)
    out = dict(none)
    out["max_righting_moment_parabolic_Nm"] = float(c - b * b / (4 * a))
    out["angle_of_max_moment_parabolic_deg"] = float(trio[1]["heel_deg"] + ts)
    sp = [(s.get("sensitivity") or {}).get("d_righting_moment_d_pressure_Nm_per_Pa")
          for s in trio]  # fmt: skip
    if all(v is not None for v in sp):
        ap, bp, _ = np.linalg.solve(V, sp)
        out["d_angle_of_max_moment_d_pressure_deg_per_kPa"] = float(
            -(bp * a - b * ap) / (2 * a * a) * 1e3)
    return out


SUMMARY_KEYS = ["gm0_m", "gm0_waterplane_m", "max_gz_m", "angle_of_max_gz_deg",
                "angle_of_vanishing_stability_deg", "area_0_30_m_rad", "area_0_40_m_rad",
                "area_30_40_m_rad"]  # fmt: skip


def summary_csv(summary) -> str:
    """One row per curve: label, pressure, the stability summary, max moment, sensitivities
    (sens_<heel>deg_<field>, per bag sens_<heel>deg_per_bag_<bag>)."""
    from eqsolve.report.files import table_csv

    rows = []
    for c in summary["curves"]:
        row = {"label": c["label"], "pressure_Pa": c["pressure_Pa"], "method": c["method"],
               "n_converged": c["n_converged"], "n_states": c["n_states"]}
        row.update({k: c["summary"].get(k) for k in SUMMARY_KEYS})
        row["max_righting_moment_Nm"] = c["max_righting_moment_Nm"]
        row["angle_of_max_moment_deg"] = c["angle_of_max_moment_deg"]
        for k in ("max_righting_moment_parabolic_Nm", "angle_of_max_moment_parabolic_deg",
                  "d_angle_of_max_moment_d_pressure_deg_per_kPa"):
            row[k] = c[k]
        for h, entry in c["sensitivity"].items():
            for k, v in (entry or {}).items():
                if isinstance(v, dict):
                    for b, vb in v.items():
                        row[f"sens_{h}deg_{k}_{b}"] = vb
                else:
                    row[f"sens_{h}deg_{k}"] = v
        row["wall_s"] = c["wall_s"]
        rows.append(row)
    return table_csv(rows, ["label", "pressure_Pa", "method"])


def overlay_png(summary, out=None) -> bytes:
    """GZ against heel of every curve (top) and dM/dp against heel (bottom)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 7.0), dpi=120)
    FigureCanvasAgg(fig)
    ax, ax_s = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    flex = [c for c in summary["curves"] if c["pressure_Pa"] is not None]
    cmap = _colours(len(flex))
    for c in summary["curves"]:
        pts = [s for s in c["curve"] if s["converged"] and s["gz_m"] is not None]
        xs, ys = [s["heel_deg"] for s in pts], [s["gz_m"] for s in pts]
        if c["pressure_Pa"] is None:
            ax.plot(xs, ys, "k--", lw=1.5, label=f"rigid bags ({c['method']})")
            continue
        col = cmap[flex.index(c)]
        ax.plot(xs, ys, "o-", ms=2.5, color=col, label=f"{c['pressure_Pa'] / 1e3:g} kPa")
        sp = [s for s in pts if s["d_righting_moment_d_pressure_Nm_per_Pa"] is not None]
        ax_s.plot([s["heel_deg"] for s in sp],
                  [s["d_righting_moment_d_pressure_Nm_per_Pa"] * 1e3 for s in sp],
                  "o-", ms=2.5, color=col)  # fmt: skip
        if c["angle_of_max_moment_deg"] is not None:
            ax.plot([c["angle_of_max_moment_deg"]], [c["summary"]["max_gz_m"]], "^",
                    color=col, ms=6)
    for a in (ax, ax_s):
        a.axhline(0.0, color="0.6", lw=0.8)
        a.grid(True, alpha=0.3)
    ax.set_ylabel("GZ (m)")
    ax.legend(loc="best", fontsize="small", title="bag pressure (gauge)")
    ax_s.set_ylabel("dM/dp (N m per kPa)")
    ax_s.set_xlabel("heel (deg)")
    fig.suptitle(f"{summary['problem']['name']}: pressure study (nlp; triangles: max M)",
                 fontsize="medium")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def _colours(n):
    from matplotlib import colormaps

    cm = colormaps["viridis"]
    return [cm(0.9 * k / max(n - 1, 1)) for k in range(n)]


def format_summary(summary) -> str:
    """stdout: one line per curve."""
    lines = [f"eqsolve {summary['eqsolve_version']}: pressure study of "
             f"{summary['problem']['name']}: {len(summary['curves'])} curves, "
             f"{len(summary['heels_deg'])} heels each"]  # fmt: skip
    lines.append(f"{'curve':>12} {'GM0_m':>9} {'max_GZ_m':>9} {'at_deg':>7} "
                 f"{'vanish_deg':>10} {'area0-30':>9} {'converged':>9}")  # fmt: skip

    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    for c in summary["curves"]:
        s = c["summary"]
        lines.append(f"{c['label']:>12} {f(s['gm0_m'], '9.5f'):>9} {f(s['max_gz_m'], '9.5f'):>9} "
                     f"{f(s['angle_of_max_gz_deg'], '7.1f'):>7} "
                     f"{f(s['angle_of_vanishing_stability_deg'], '10.2f'):>10} "
                     f"{f(s['area_0_30_m_rad'], '9.5f'):>9} "
                     f"{c['n_converged']:>4}/{c['n_states']:<4}")  # fmt: skip
    return "\n".join(lines) + "\n"
