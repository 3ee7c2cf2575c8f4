"""The pressure study: the stability curve at several bag pressures, and with rigid bags.

For every pressure (every bag's design gauge pressure set to it, as `--pressure`
does) the nlp curve with sensitivities, then the rigid-bag curve (drainage by default:
rigid nlp reproduces it). Below DIR:

    DIR/pressure_005000Pa/...   one results folder per pressure (curve.json, .csv, .png:
    DIR/rigid/...               exactly what `eqsolve --pressure P --sensitivity` writes)
    DIR/pressure_study.png      GZ against heel of every curve, and dM/dp against heel
    DIR/summary.csv             one row per curve: the stability summary, the maximum
    DIR/summary.json            righting moment and its heel, the sensitivities at the
                                sensitivity heels (summary.json also has every setting)

The command line `eqsolve study pressure` (eqsolve.cli.study) validates the input and
reports; this module solves and writes.
"""

from __future__ import annotations

import io
import time
from pathlib import Path

import numpy as np

from eqsolve import __version__
from eqsolve.methods import registry
from eqsolve.report.document import build_document, dumps
from eqsolve.report.files import atomic_write, table_csv, write_results


def label_dir(pressure) -> str:
    """'pressure_005000Pa' for 5e3 (whole pascals; finer values keep their decimals)."""
    if float(pressure).is_integer():
        return f"pressure_{int(pressure):06d}Pa"
    return f"pressure_{pressure:013.6f}Pa"


def run_study(problem, variants, rigid, heels, sens_heels, rigid_method, out, heel_spec=None,
              progress=None) -> dict:
    """Solve every curve, write every file below `out`; returns the summary document.

    variants   : [(pressure Pa, problem at that pressure)], ascending pressure
    rigid      : the problem with every bag rigid, solved by `rigid_method`
    sens_heels : heels (of `heels`) whose sensitivities go into the summary
    progress   : None or callable(curve, n_curves, label, method, done, total, heel_deg),
                 called with done = 0 (heel_deg None) when a curve starts and after
                 every state of it
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [(f"{p:g} Pa", p, label_dir(p), v, "nlp") for p, v in variants]
    runs.append(("rigid", None, "rigid", rigid, rigid_method))
    curves = []
    for k, (label, p, sub, prob, method) in enumerate(runs):
        step = None
        if progress is not None:
            progress(k + 1, len(runs), label, method, 0, len(heels), None)

            def step(done, total, heel_deg, k=k, label=label, method=method):
                progress(k + 1, len(runs), label, method, done, total, heel_deg)

        # the nlp curves carry the sensitivities; every other setting at its default
        m = registry.method(method)
        settings = m.resolve({"sensitivity": True} if m.setting("sensitivity") else {})
        t0 = time.perf_counter()
        curve = registry.solve_curve(prob, heels, method, dict(settings), step)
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
