"""The files of a limiting-CG study: DIR/summary.csv (one row per mass), summary.json
(the rows with the problem, criteria, method and heels they were found for),
limiting_cg.png (the limit against total mass) and, when the solves are kept, solves.csv.

No search here (studies/limiting_cg.py finds the rows); every file written atomically.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from eqsolve import __version__
from eqsolve.report.criteria import CriteriaSet, load_criteria
from eqsolve.report.document import dumps, problem_file_text
from eqsolve.report.files import atomic_write, table_csv

COLUMNS = ["total_mass_kg", "limiting_cg_z_m", "bracket_low_m", "bracket_high_m",
           "binding_criterion"]  # fmt: skip
SOLVE_COLUMNS = ["total_mass_kg", "cg_z_m", "verdict", "status", "case_id"]


def summary_csv(rows) -> str:
    return table_csv(rows, COLUMNS)


def limiting_cg_png(rows, title="", criteria_label="", nominal=None) -> bytes:
    """PNG bytes: the limiting CG height against total mass, the bracket, what binds.

    nominal : (total_mass_kg, cg_z_m) of the loading condition as given, or None
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 5.6), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ok = [r for r in rows if r.get("limiting_cg_z_m") is not None]
    ok.sort(key=lambda r: r["total_mass_kg"])
    none = [r for r in rows if r.get("limiting_cg_z_m") is None]
    if ok:
        m = np.array([r["total_mass_kg"] for r in ok])
        z = np.array([r["limiting_cg_z_m"] for r in ok])
        lo = np.array([r["bracket_low_m"] for r in ok])
        hi = np.array([r["bracket_high_m"] for r in ok])
        ax.plot(m, z, "-", color="C0", lw=1.6, label="limiting CG height (max VCG)")
        width_mm = 1e3 * float(np.max(hi - lo))
        ax.errorbar(m, z, yerr=[z - lo, hi - z], fmt="none", ecolor="k", elinewidth=1.0,
                    capsize=4, label=f"re-solved bracket, pass below / fail above "
                    f"({width_mm:.1f} mm wide)")  # fmt: skip
        for mi, zi in zip(m, z):
            ax.annotate(f"{zi:.4f}", (mi, zi), textcoords="offset points", xytext=(0, 7),
                        ha="center", fontsize="x-small")
        binds = list(dict.fromkeys(r["binding_criterion"] for r in ok))
        markers = "osD^vP*X"
        for j, b in enumerate(binds):
            sel = [i for i, r in enumerate(ok) if r["binding_criterion"] == b]
            ax.plot(m[sel], z[sel], markers[j % len(markers)], color=f"C{(j + 1) % 10}", ms=6,
                    label=f"binding: {b}")
    if nominal is not None:
        ax.plot([nominal[0]], [nominal[1]], "*", color="C3", ms=12, mec="k", mew=0.6,
                label=f"loading as given ({nominal[0]:g} kg, z = {nominal[1]:.3f} m)")
    for r in none:
        ax.axvline(r["total_mass_kg"], color="C3", ls=":", lw=1.0)
        ax.annotate(f"no CG passes\n({r.get('binding_criterion')})", (r["total_mass_kg"], 0.5),
                    xycoords=("data", "axes fraction"), rotation=90, fontsize="x-small",
                    ha="right", va="center", color="C3")
    if ok:
        ax.margins(y=0.12)
        bottom, top = ax.get_ylim()
        ax.fill_between(m, np.full_like(z, bottom), z, color="C2", alpha=0.12, lw=0,
                        label="every criterion passes", zorder=0)
        ax.set_ylim(bottom, top)
    ax.set_xlabel("total mass (kg)")
    ax.set_ylabel("rigid body CG height z, body frame (m)")
    ax.grid(True, alpha=0.3)
    if ok and len(ok) == 1:
        ax.margins(x=0.5)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2,
               fontsize="small", frameon=False)
    head = f"Limiting CG: {title}" if title else "Limiting CG"
    fig.suptitle(head, fontsize="medium")
    if criteria_label:
        ax.set_title(f"criteria: {criteria_label}", fontsize="small")
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def write_limiting_cg(out_dir, rows, problem=None, criteria=None, method=None, heels=None,
                      settings=None, solves=None) -> list:  # fmt: skip
    """Write DIR/summary.csv, DIR/summary.json and DIR/limiting_cg.png (atomic each),
    and DIR/solves.csv with `solves` (every CG height solved, LimitingCgOutcome.solves).

    problem, criteria, method, heels, settings: stamped into summary.json and the plot
    when given (the problem's own mass and CG z is marked as the loading as given).
    Returns the paths written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if criteria is not None and not isinstance(criteria, CriteriaSet):
        criteria = load_criteria(criteria)
    meta = {
        "eqsolve_version": __version__,
        "problem": None if problem is None else {
            "name": problem.name,
            "file": problem_file_text(problem.file),
            "sha256": problem.sha256,
            "total_mass_kg": problem.total_mass,
            "cg_z_m": problem.body.center_of_gravity[2],
        },
        "criteria": None if criteria is None else {
            "set": criteria.set_id, "name": criteria.title, "source": criteria.source,
            "criteria": [{"name": c.name, "kind": c.kind, "comparison": c.comparison,
                          "limit": c.limit, **_plain(c.params)} for c in criteria.criteria],
        },
        "method": method,
        "heels_deg": None if heels is None else [float(h) for h in heels],
        "settings": settings,
        "bracket_width_m": bracket_width_m(),
        "rows": rows,
        "solves": solves,
    }  # fmt: skip
    nominal = None if problem is None else (problem.total_mass, problem.body.center_of_gravity[2])
    title = "" if problem is None else problem.name
    if method:
        title = f"{title}, method {method}" if title else f"method {method}"
    png = limiting_cg_png(rows, title=title,
                          criteria_label="" if criteria is None else
                          f"{criteria.title} ({Path(criteria.set_id).name})",
                          nominal=nominal)  # fmt: skip
    written = []
    if solves is not None:
        written.append(atomic_write(out / "solves.csv", table_csv(solves, SOLVE_COLUMNS)))
    return written + [
        atomic_write(out / "summary.csv", summary_csv(rows)),
        atomic_write(out / "summary.json", dumps(meta)),
        atomic_write(out / "limiting_cg.png", png),
    ]


def bracket_width_m() -> float:
    """The search's confirmed bracket width (studies/limiting_cg.py imports this module,
    so the constant is read when a file is written)."""
    from eqsolve.studies.limiting_cg import BRACKET_WIDTH_M

    return BRACKET_WIDTH_M


def _plain(params):
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in params.items()}
