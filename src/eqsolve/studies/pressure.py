"""The pressure study: the stability curve at several bag pressures, and with rigid bags.

A study on the engine of eqsolve.studies.grid whose one axis is the bag pressure: for
every pressure (every bag's design gauge pressure set to it, as `--pressure` does) the
nlp curve with sensitivities, then one more case, every bag rigid, solved by the rigid
method (drainage by default: rigid nlp reproduces it). The engine gives it its workers
(--jobs, --scheduler), its resumability and its failed rows. Below DIR:

    DIR/pressure_005000Pa/...   one results folder per pressure (curve.json, .csv, .png:
    DIR/rigid/...               exactly what `eqsolve --pressure P --sensitivity` writes,
                                and the engine's inputs.json)
    DIR/pressure_study.png      GZ against heel of every curve, and dM/dp against heel
    DIR/summary.csv             one row per curve: the stability summary, the maximum
    DIR/summary.json            righting moment and its heel, the sensitivities at the
                                sensitivity heels, the status (summary.json also has
                                every setting)

    pressure_study(problem_path, pressures, heels, rigid_method) -> Study
    run_pressure_study(..., out_dir, jobs, scheduler, progress) -> (StudyOutcome, summary)

The command line `eqsolve study pressure` (eqsolve.cli.study) parses and reports; this
module builds the study and its summary files.
"""

from __future__ import annotations

import io
import json
import time
from pathlib import Path

import numpy as np

from eqsolve import __version__
from eqsolve.errors import InputError
from eqsolve.methods import registry
from eqsolve.model.checks import check_physics
from eqsolve.report.document import dumps
from eqsolve.report.files import atomic_write, table_csv
from eqsolve.results import as_state, curve_from_document
from eqsolve.studies import grid
from eqsolve.studies.study_file import (
    Case,
    Study,
    load_base_problem,
    parse_heel_value,
)

CMDLINE = "command line"
STUDY_NAME = "pressure"  # the `study` of every curve's settings
RIGID_ID = "rigid"


def label_dir(pressure) -> str:
    """'pressure_005000Pa' for 5e3 (whole pascals; finer values keep their decimals)."""
    if float(pressure).is_integer():
        return f"pressure_{int(pressure):06d}Pa"
    return f"pressure_{pressure:013.6f}Pa"


def curve_settings(method) -> dict:
    """A curve's method settings: the sensitivities where the method has them (the nlp
    curves'), every other setting at its default."""
    m = registry.method(method)
    return m.resolve({"sensitivity": True} if m.setting("sensitivity") else {})


def pressure_study(problem_path, pressures, heels, rigid_method="drainage") -> Study:
    """The pressure study as a Study of the engine (module doc). InputError for bad input
    (no bags, a pressure or the rigid bags making a problem that fails its checks), before
    anything is solved.

    problem_path : a problem file, or None for the bundled model
    pressures    : gauge pressures, Pa, > 0 (the cases in ascending order, rigid last)
    heels        : a SPEC string or a list of heels, deg
    """
    path = None if problem_path is None else Path(problem_path).expanduser().resolve()
    problem, problem_bytes, extra = load_base_problem(path, CMDLINE)
    if not problem.bags:
        raise InputError(problem.file or CMDLINE, "bag", "the problem has no bags: a "
                         "pressure study needs at least one")  # fmt: skip
    for p in sorted(pressures):
        check_physics(problem.with_pressure(p))
    check_physics(problem.with_rigid_bags())
    spec, heel_list = parse_heel_value(CMDLINE, "--heel", heels)
    nlp = curve_settings("nlp")
    cases = [Case(label_dir(p), {"pressure": float(p)}, "nlp", nlp) for p in sorted(pressures)]
    cases.append(Case(RIGID_ID, {"rigid": True}, rigid_method, curve_settings(rigid_method)))
    return Study(
        source=CMDLINE, name=STUDY_NAME, problem=problem, problem_bytes=problem_bytes,
        extra_files=extra, method="nlp", settings=nlp, heels_deg=tuple(heel_list),
        heel_spec=spec, axes=("pressure", "rigid"), cases=tuple(cases),
        overlay=tuple(c.case_id for c in cases), kind="pressure", cases_dir="",
    )  # fmt: skip


def run_pressure_study(problem_path, pressures, heels, sens_heels, out_dir,
                       rigid_method="drainage", jobs=1, scheduler=None, progress=None):
    """Solve the pressure study (pressure_study's arguments) on the engine and write DIR
    (module doc); returns (the engine's StudyOutcome, the summary document).

    sens_heels : heels (of `heels`) whose sensitivities go into the summary
    jobs, scheduler, progress : as eqsolve.studies.grid.run_study
    """
    t0 = time.perf_counter()
    study = pressure_study(problem_path, pressures, heels, rigid_method)
    results = grid.run_cases(study, out_dir, jobs, scheduler, progress)
    out = Path(out_dir).expanduser()
    summary = summary_document(study, results, out, sens_heels, rigid_method)
    atomic_write(out / "pressure_study.png", overlay_png(summary, out))
    atomic_write(out / "summary.csv", summary_csv(summary))
    atomic_write(out / "summary.json", dumps(summary))
    outcome = grid.StudyOutcome(out, results, summary, time.perf_counter() - t0)
    return outcome, summary


def summary_document(study, results, out, sens_heels, rigid_method) -> dict:
    """DIR/summary.json of the solved (or stored) cases, in study order."""
    problem = study.problem
    curves = []
    for case, r in zip(study.cases, results, strict=True):
        pressure = case.parameters.get("pressure")
        label = RIGID_ID if pressure is None else f"{pressure:g} Pa"
        method = study.case_method(case)[0]
        doc = None
        if r.summary is not None:  # the case has its files (done, skipped, not converged)
            doc = json.loads((grid.case_root(study, out) / case.case_id / "curve.json")
                             .read_text())  # fmt: skip
        entry = (failed_entry(label, pressure, case.case_id, method, sens_heels) if doc is None
                 else curve_entry(label, pressure, case.case_id, method, doc, sens_heels,
                                  r.wall_s))  # fmt: skip
        entry["status"] = r.status
        curves.append(entry)
    return {
        "eqsolve_version": __version__,
        "study": STUDY_NAME,
        "problem": {"name": problem.name,
                    "file": None if problem.file is None else str(problem.file),
                    "sha256": problem.sha256},
        "heel_spec": study.heel_spec,
        "heels_deg": list(study.heels_deg),
        "pressures_Pa": [c.parameters["pressure"] for c in study.cases
                         if "pressure" in c.parameters],
        "sensitivity_heels_deg": list(sens_heels),
        "rigid_method": rigid_method,
        "weight_N": problem.weight,
        "curves": curves,
        "n_failed_states": sum(c["n_states"] - c["n_converged"] for c in curves),
        "n_failed_cases": sum(r.failed for r in results),
    }  # fmt: skip


def failed_entry(label, pressure, sub, method, sens_heels) -> dict:
    """The summary entry of a curve without results (its status says why)."""
    return {
        "label": label, "pressure_Pa": pressure, "method": method, "bag_model": None,
        "dir": sub, "n_states": 0, "n_converged": 0, "wall_s": None,
        "max_righting_moment_Nm": None, "angle_of_max_moment_deg": None,
        **parabolic_peak([]), "summary": {}, "curve": [],
        "sensitivity": {f"{h:g}": None for h in sens_heels},
    }  # fmt: skip


def curve_entry(label, pressure, sub, method, doc, sens_heels, wall) -> dict:
    """One curve of the summary: its stability summary, max moment, sensitivities.
    doc: the case's results document (curve.json)."""
    result = curve_from_document(doc)
    states = result.states
    ok = [s for s in states if s.converged and s.righting_moment_Nm is not None]
    pos = [s for s in ok if s.heel_deg >= 0.0]
    best = max(pos, key=lambda s: s.righting_moment_Nm) if pos else None
    sens = {}
    for h in sens_heels:
        s = next((s for s in states if abs(s.heel_deg - h) < 1e-9), None)
        if s is None or not s.converged:
            sens[f"{h:g}"] = None
            continue
        entry = {"righting_moment_Nm": s.righting_moment_Nm}
        se = s.sensitivity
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
        "bag_model": result.settings.get("bag_model"),
        "dir": sub,
        "n_states": len(states),
        "n_converged": len(ok),
        "wall_s": wall,
        "max_righting_moment_Nm": None if best is None else best.righting_moment_Nm,
        "angle_of_max_moment_deg": None if best is None else best.heel_deg,
        **peak,
        "summary": result.summary,
        "curve": [{"heel_deg": s.heel_deg, "gz_m": s.gz_m,
                   "righting_moment_Nm": s.righting_moment_Nm,
                   "converged": s.converged,
                   "d_righting_moment_d_pressure_Nm_per_Pa": _dm_dp(s)}
                  for s in states],
        "sensitivity": sens,
    }  # fmt: skip


def _dm_dp(state):
    """dM/dp of a state (all bags together), None without sensitivities."""
    return (state.sensitivity or {}).get("d_righting_moment_d_pressure_Nm_per_Pa")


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
    states = [as_state(s) for s in states]
    pos = sorted((s for s in states if s.heel_deg >= 0.0), key=lambda s: s.heel_deg)
    if len(pos) < 3:
        return none
    i = max(range(len(pos)), key=lambda k: pos[k].righting_moment_Nm)
    if i == 0 or i == len(pos) - 1:
        return none
    trio = pos[i - 1 : i + 2]
    t = np.array([s.heel_deg for s in trio]) - trio[1].heel_deg
    V = np.vander(t, 3)  # columns t^2, t, 1
    a, b, c = np.linalg.solve(V, [s.righting_moment_Nm for s in trio])
    if not a < 0:
        return none
    ts = -b / (2 * a)
    out = dict(none)
    out["max_righting_moment_parabolic_Nm"] = float(c - b * b / (4 * a))
    out["angle_of_max_moment_parabolic_deg"] = float(trio[1].heel_deg + ts)
    sp = [_dm_dp(s) for s in trio]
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
    rows = []
    for c in summary["curves"]:
        row = {"label": c["label"], "pressure_Pa": c["pressure_Pa"], "method": c["method"],
               "n_converged": c["n_converged"], "n_states": c["n_states"]}
        row.update({k: (c["summary"] or {}).get(k) for k in SUMMARY_KEYS})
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
    columns = ["label", "pressure_Pa", "method"]
    for row in rows:
        columns += [k for k in row if k not in columns]
    columns.append("status")  # last, as in every study's summary.csv
    for row, c in zip(rows, summary["curves"], strict=True):
        row["status"] = c.get("status")
    return table_csv([{k: row.get(k) for k in columns} for row in rows], columns)


def overlay_png(summary, out=None) -> bytes:
    """GZ against heel of every curve (top) and dM/dp against heel (bottom)."""
    # matplotlib (0.6 s to import) only when a figure is drawn, as report.files does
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
