"""The study engine's summary files and overlay figure (eqsolve.studies.grid writes them).

    summary_document(study, results) -> dict    DIR/summary.json
    summary_csv(study, results, ...) -> str     DIR/summary.csv
    write_summary(study, out, results, doc)     both, and DIR/overlay.png
    overlay_png(study, results) -> bytes        the GZ of the chosen cases against heel

results are eqsolve.studies.grid.CaseResult in study order. No solving here.
"""

from __future__ import annotations

import io
import json

from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from eqsolve import __version__
from eqsolve.report.document import dumps, jsonable, problem_file_text
from eqsolve.report.files import atomic_write, table_csv
from eqsolve.report.stability import SIDE_FIELDS
from eqsolve.report.straps import heaviest_strap
from eqsolve.results import StudyCase, as_state
from eqsolve.studies.study_file import OVERLAY_QUANTITIES, value_text

CMDLINE = "command line"
STATUS_DONE = "done"
STATUS_SKIPPED = "skipped"


# --------------------------------------------------------------------------- summary


def flat_summary(summ, prefix="") -> dict:
    """The scalar fields of a stability summary, nested names joined by '_'.

    sides.positive.max_gz_m -> sides_positive_max_gz_m, ship_criteria.gm0 ->
    ship_criteria_gm0, a list of named records (openings) -> openings_<name>_<field>;
    the criteria's explanatory note is left to summary.json. A side without heels (null)
    gives its fields as empty cells, so that every row has the same side columns.
    """
    out = {}
    for k, v in (summ or {}).items():
        name = f"{prefix}{k}"
        if k == "note":
            continue
        if k == "criteria" and not prefix:
            out.update(criteria_columns(v))
            continue
        if k == "sides" and not prefix:
            v = {side: (v or {}).get(side) or dict.fromkeys(SIDE_FIELDS)
                 for side in ("positive", "negative")}  # fmt: skip
        if isinstance(v, dict):
            out.update(flat_summary(v, f"{name}_"))
        elif isinstance(v, list):
            for item in v:
                if isinstance(item, dict) and "name" in item:
                    rest = {kk: vv for kk, vv in item.items() if kk != "name"}
                    out.update(flat_summary(rest, f"{name}_{item['name']}_"))
        else:
            out[name] = v
    return out


def criteria_columns(criteria) -> dict:
    """summary.criteria as summary.csv columns: criteria_set, then per criterion
    criteria_<set>_<criterion>_pass (true, false, or empty when not computable) and
    criteria_<set>_<criterion>_value; <set> is the set as the study names it (a file by
    its stem). Cases judged by other sets have other columns (empty in this row)."""
    if not isinstance(criteria, dict):
        return {}
    text = str(criteria.get("set") or "")
    label = text[:-5].rsplit("/", 1)[-1] if text.endswith(".toml") else text
    out = {"criteria_set": text}
    for r in criteria.get("results") or []:
        if isinstance(r, dict) and r.get("name") is not None:
            out[f"criteria_{label}_{r['name']}_pass"] = r.get("pass")
            out[f"criteria_{label}_{r['name']}_value"] = r.get("value")
    return out


def case_row(study, r) -> dict:
    """One summary.csv row: case_id, the axes, the scalar summary fields, status."""
    row = {"case_id": r.case_id}
    for a in study.axes:
        v = r.parameters.get(a)
        row[a] = None if v is None else value_text(a, v)
    row.update(flat_summary(r.summary))
    row["status"] = r.status
    return row


def summary_document(study, results) -> dict:
    """DIR/summary.json."""
    return jsonable({
        "eqsolve_version": __version__,
        "study": {"name": study.name, "kind": study.kind,
                  "file": study.source if study.source == CMDLINE
                  else problem_file_text(study.source),
                  "description": study.description},
        "problem": {"name": study.problem.name,
                    "file": problem_file_text(study.problem.file),
                    "sha256": study.problem_sha256},
        "method": study.method,
        "settings": study.settings,
        "heel_spec": study.heel_spec,
        "heels_deg": list(study.heels_deg),
        "axes": list(study.axes),
        "overlay": {"cases": list(study.overlay), "quantity": study.overlay_quantity},
        "n_cases": len(results),
        "n_done": sum(r.status == STATUS_DONE for r in results),
        "n_skipped": sum(r.status == STATUS_SKIPPED for r in results),
        "n_failed": sum(r.failed for r in results),
        # the attachment load that sizes the straps' fittings over the whole study
        "heaviest_strap": heaviest_strap([(r.case_id, r.summary) for r in results]),
        "cases": [study_case(r) for r in results],
    })  # fmt: skip


def study_case(r) -> StudyCase:
    """The summary.json entry of one case (a CaseResult), typed."""
    return StudyCase.of(case_id=r.case_id, parameters=r.parameters, summary=r.summary,
                        status=r.status, dir=f"cases/{r.case_id}", n_states=r.n_states,
                        n_converged=r.n_converged, wall_s=r.wall_s,
                        inputs_sha256=r.inputs_sha256)  # fmt: skip


def summary_csv(study, results, row=case_row, first=None) -> str:
    """DIR/summary.csv: `first` columns (default case_id and the axes), every other field
    of the rows in order of first appearance, status last."""
    rows = [row(study, r) for r in results]
    columns = list(first) if first is not None else ["case_id", *study.axes]
    for rw in rows:
        columns += [k for k in rw if k not in columns and k != "status"]
    columns.append("status")
    ordered = [{c: rw.get(c) for c in columns} for rw in rows]
    return table_csv(ordered, columns)


def write_summary(study, out, results, doc, row=case_row, first=None):
    atomic_write(out / "summary.csv", summary_csv(study, results, row, first))
    atomic_write(out / "summary.json", dumps(doc))
    atomic_write(out / "overlay.png", overlay_png(study, results))


# --------------------------------------------------------------------------- overlay

# name, unit, scale of each axis in legends and titles
_AXIS_LABELS = {"pressure": ("bag pressure", "kPa", 1e-3), "body_mass": ("body mass", "kg", 1.0),
                "cg_z": ("CG z", "m", 1.0), "cg": ("CG (x, y, z)", "m", 1.0)}  # fmt: skip


def _label(key, v) -> str:
    if key == "failed":
        return "intact" if not v else "failed " + "+".join(v)
    if key == "case":
        return str(v)
    if key == "rigid":
        return "rigid bags" if v else "flexible bags"
    if key == "criteria":
        return f"criteria {v}"
    if key == "wave":
        from eqsolve.studies.study_file import wave_text

        return wave_text(v)
    if key.startswith("pressure."):
        name, unit, scale = f"{key.split('.', 1)[1]} pressure", "kPa", 1e-3
    elif key.startswith("item."):
        name, unit, scale = key.split(".", 1)[1], "kg", 1.0
    else:
        name, unit, scale = _AXIS_LABELS.get(key, (key, "", 1.0))
    if isinstance(v, list):
        text = "(" + ", ".join(f"{c * scale:g}" for c in v) + ")"
    elif isinstance(v, (int, float)):
        text = f"{v * scale:g}"
    else:
        text = str(v)
    return f"{name} {text} {unit}".rstrip()


def overlay_labels(results) -> list:
    """A legend label per case from the parameters that differ among them."""
    keys = []
    for r in results:
        keys += [k for k in r.parameters if k not in keys]
    varying = [k for k in keys
               if len({json.dumps(r.parameters.get(k), sort_keys=True) for r in results}) > 1]
    if not varying:
        return [r.case_id for r in results]
    return [", ".join(_label(k, r.parameters[k]) for k in varying if k in r.parameters)
            or r.case_id for r in results]  # fmt: skip


def overlay_png(study, results) -> bytes:
    """PNG: the overlay quantity against heel for the cases chosen, one line each.

    Converged states only; a case without results is named in the legend as failed.
    The parameters that all chosen cases share go into the title, the others into the
    legend.
    """
    by_id = {r.case_id: r for r in results}
    chosen = [by_id[c] for c in study.overlay if c in by_id]
    q = study.overlay_quantity
    outside = len(chosen) > 4  # a long legend beside the axes, not over the curves
    fig = Figure(figsize=(11.0 if outside else 8.0, 5.6), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.axhline(0.0, color="0.55", lw=0.8)
    cmap = colormaps["tab10" if len(chosen) <= 10 else "tab20"]
    labels = overlay_labels(chosen)
    # Curves that coincide (drainage ignores the bag pressure) stay visible: each case
    # its own dash pattern and marker besides its colour.
    styles = ["-", "--", "-.", ":"]
    markers = ["o", "s", "^", "v", "D", "P"]
    for k, (r, lab) in enumerate(zip(chosen, labels)):
        pts = [s for s in map(as_state, r.curve) if s.converged and getattr(s, q) is not None]
        colour = cmap(k % cmap.N)
        if not pts:
            ax.plot([], [], "x", color=colour, label=f"{lab}: {r.status[:40]}")
            continue
        pts.sort(key=lambda s: s.heel_deg)
        ax.plot([s.heel_deg for s in pts], [getattr(s, q) for s in pts], styles[k % 4],
                marker=markers[k % 6], ms=3.5, lw=1.4, color=colour, label=lab,
                mfc="none" if k % 2 else colour)  # fmt: skip
    ax.set_xlabel("heel (deg)")
    ax.set_ylabel(OVERLAY_QUANTITIES[q])
    ax.grid(True, alpha=0.3)
    if chosen and outside:
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small",
                  ncol=1 if len(chosen) <= 14 else 2, borderaxespad=0.0)  # fmt: skip
    elif chosen:
        ax.legend(loc="best", fontsize="small", framealpha=0.85)
    shared = []
    if chosen:
        for k, v in chosen[0].parameters.items():
            if all(r.parameters.get(k, object()) == v for r in chosen) and k != "case":
                shared.append(_label(k, v))
    shown = f"{len(chosen)} of {len(results)} cases" if len(chosen) < len(results) else (
        f"{len(chosen)} cases")  # fmt: skip
    title = f"{study.problem.name}\n{study.name}: {shown}, method {study.method}"
    if shared:
        title += f" ({', '.join(shared)})"
    ax.set_title(title, fontsize="medium")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()

