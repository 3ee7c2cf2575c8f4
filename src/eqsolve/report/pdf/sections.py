"""The report's sections after the first (eqsolve.report.pdf.inputs), each a list of
platypus flowables read from the typed results.

    figure_section     the engineering GZ figure (eqsolve.report.figures.curve_figure)
    states_section     the table of states, with the rigid-bag curve's column when compared
    summary_section    the stability summary, both sides, openings, reserve buoyancy
    criteria_section   every criterion: value, limit and margin with units, verdict, the
                       angle it is measured from (eqsolve.report.pdf.criteria)
    levers_section     the heeling levers' intercepts and residual areas, when present
    straps_section     each strap's largest tension over the curve, when present
    unanswered_section the states without an answer (not converged) or without a
                       second-order verdict, and why

Nothing is solved or computed here beyond formatting: a value the document does not hold
prints "n/a" (or why it is missing), never a number the solver did not reach.
"""

from __future__ import annotations

from reportlab.platypus import PageBreak

from eqsolve.report.figures import curve_figure
from eqsolve.report.pdf import criteria as crit
from eqsolve.report.pdf.layout import (
    BODY, FAIL, FRAME_W, H1, H2, NOTE, Cell, figure_image, fmt, para, table,
)  # fmt: skip
from eqsolve.report.table import NO_HEELS, NOT_REACHED, SIDE_ROWS
from eqsolve.results import Comparison, Record

HEEL_TOL_DEG = 1e-6  # two heels this close are the same heel (a state and its rigid twin)


def comparison_of(comparison):
    """The overlaid curve typed (a Comparison or a CurveResult), or None."""
    if not comparison:
        return None
    return comparison if isinstance(comparison, Record) else Comparison.from_document(comparison)


def heel_text(state) -> str:
    """'35 deg', or for a free-heel state the attitude it found (or that it found none)."""
    if state.heel_free:
        return "free heel" if state.heel_deg is None else f"free heel, {state.heel_deg:.3f} deg"
    return fmt(state.heel_deg, "g", "deg")


# --------------------------------------------------------------------------- figure


def figure_section(result, comparison) -> list:
    comp = comparison_of(comparison)
    what = ("GZ against heel, with the rigid-bag curve of the same load case (grey dashed)"
            if comp is not None else "GZ against heel")
    fig = curve_figure(result, comparison)
    return [PageBreak(), para("Righting lever curve", H1), figure_image(fig),
            para(f"Figure 1: {what}; below it the bags' submerged volumes (and their contact "
                 "forces on the fuselage, flexible bags). On the right the legend and every "
                 "criterion's verdict. Positive heel lowers the port side.", NOTE)]


# --------------------------------------------------------------------------- states


def _rigid_twin(state, comp_states):
    """The comparison's state at the same heel (or its free-heel state), or None."""
    if state.heel_free:
        return next((s for s in comp_states if s.heel_free), None)
    if state.heel_deg is None:
        return None
    return next((s for s in comp_states if not s.heel_free and s.heel_deg is not None
                 and abs(s.heel_deg - state.heel_deg) <= HEEL_TOL_DEG), None)


def _yes_no(v):
    return "-" if v is None else "yes" if v else Cell("no", FAIL, bold=True)


def states_section(result, comparison) -> list:
    states = result.states
    comp = comparison_of(comparison)
    checked = any(s.stable is not None or s.min_curvature is not None for s in states)
    header = ["heel (deg)", "M (N m)", "GZ (m)", "trim (deg)", "pitch (deg)", "converged"]
    widths = [52.0, 62.0, 56.0, 50.0, 50.0, 52.0]
    if checked:
        header += ["stable", "min curvature"]
        widths += [40.0, 62.0]
    if comp is not None:
        header += ["rigid M (N m)", "rigid GZ (m)"]
        widths += [62.0, 56.0]
    spare = FRAME_W - sum(widths)
    widths = [w + spare / len(widths) for w in widths]
    rows, shade = [], []
    for k, s in enumerate(states):
        ok = bool(s.converged)
        heel = f"{s.heel_deg:.2f}" if s.heel_deg is not None else "free"
        if s.heel_free and s.heel_deg is not None:
            heel = f"{s.heel_deg:.3f} (free)"
        row = [heel, fmt(s.righting_moment_Nm, ".4f", none="-"), fmt(s.gz_m, ".5f", none="-"),
               fmt(s.trim_deg, ".3f", none="-"), fmt(s.pitch_deg, ".3f", none="-"),
               "yes" if ok else Cell("no *", FAIL, bold=True)]
        if checked:
            row += [_yes_no(s.stable), fmt(s.min_curvature, ".3g", none="-")]
        if comp is not None:
            twin = _rigid_twin(s, comp.states)
            if twin is None or not twin.converged:
                row += ["-", "-"]
            elif s.heel_free:
                row += [f"{fmt(twin.righting_moment_Nm, '.4f')}",
                        f"{fmt(twin.gz_m, '.5f')} at {fmt(twin.heel_deg, '.3f', 'deg')}"]
            else:
                row += [fmt(twin.righting_moment_Nm, ".4f"), fmt(twin.gz_m, ".5f")]
        if not ok:
            shade.append(k)
        rows.append(row)
    out = [PageBreak(), para("States", H1)]
    if not states:
        return out + [para("The run has no states.")]
    out.append(table(header, rows, widths, right=tuple(range(len(header))), shade=shade))
    notes = ["M: the righting moment, dPi*/d(heel), positive where it resists an increase "
             "of heel; GZ = M / W; trim: the rotation about the body's y axis, pitch: the "
             "angle of the body's x axis to the water plane, both nose up positive."]
    if checked:
        notes.append("stable: a strict local minimum of the potential at its imposed heel; "
                     "min curvature: the smallest eigenvalue of the reduced Hessian, in the "
                     "NLP's scaled units (potential / W per unit² of its unknowns); "
                     "- : not checked.")
    else:
        notes.append(f"{result.method} makes no second-order check: there is no stability "
                     "verdict or curvature per state.")
    if comp is not None:
        notes.append("rigid M, rigid GZ: the same load case with every bag rigid at its "
                     "design shape (drainage), at the same heel.")
    if shade:
        notes.append("* did not converge: no values; the state is left out of every summary "
                     "value (see 'States without an answer').")
    out += [para(" ".join(notes), NOTE)]
    return out


# --------------------------------------------------------------------------- summary


def _gm_rows(summ):
    rows = []
    e = summ.equilibrium_heel_deg
    if summ.gm_equilibrium_m is not None:
        where = f"at {e:.3f} deg" if e is not None else "at the equilibrium heel"
        rows.append(("GM, slope of GZ at the equilibrium heel",
                     lambda s: fmt(s.gm_equilibrium_m, ".4f", "m") + (
                         f" ({where})" if s is summ else "")))
    rows.append(("GM0, slope of GZ at 0 deg", lambda s: fmt(s.gm0_m, ".4f", "m")))
    rows.append(("GM0, upright waterplane", lambda s: fmt(s.gm0_waterplane_m, ".4f", "m")))
    return rows


def _max_gz(s):
    value = fmt(s.max_gz_m, ".4f", "m")
    if s.max_gz_m is not None and s.max_gz_sampled_m is not None:
        value += f" (sampled {s.max_gz_sampled_m:.4f} m)"
    if s.max_gz_at_end_of_range:
        value += ", at the last heel: GZ may rise further"
    return value


def _reserve(s):
    rb = s.reserve_buoyancy
    return "n/a" if rb is None else f"{100.0 * rb:.1f} %"


def summary_section(result, comparison) -> list:
    summ = result.summary
    comp = comparison_of(comparison)
    csum = None if comp is None else comp.summary
    refined = summ.max_gz_sampled_m is not None
    free = next((s for s in result.states if s.heel_free and s.converged), None)
    none_e = ("n/a: the heels asked bracket none" if free is None else
              f"n/a in the summary; the free-heel state floats at {free.heel_deg:.3f} deg")
    rows = [("equilibrium heel", lambda s: fmt(s.equilibrium_heel_deg, ".3f", "deg",
                                               none_e if s is summ else "n/a"))]
    rows += _gm_rows(summ)
    rows += [("max GZ (refined between states)" if refined else "max GZ (sampled)", _max_gz),
             ("angle of max GZ", lambda s: fmt(s.angle_of_max_gz_deg, ".2f", "deg")),
             ("angle of vanishing stability",
              lambda s: fmt(s.angle_of_vanishing_stability_deg, ".2f", "deg", NOT_REACHED)),
             ("area 0-30 deg", lambda s: fmt(s.area_0_30_m_rad, ".5f", "m rad")),
             ("area 0-40 deg", lambda s: fmt(s.area_0_40_m_rad, ".5f", "m rad")),
             ("area 30-40 deg", lambda s: fmt(s.area_30_40_m_rad, ".5f", "m rad")),
             ("reserve buoyancy of the bags", _reserve)]
    header = ["", f"this run ({result.method})"]
    widths = [190.0, FRAME_W - 190.0]
    if csum is not None:
        header.append("rigid bags (drainage)")
        widths = [170.0, (FRAME_W - 170.0) * 0.58, (FRAME_W - 170.0) * 0.42]
    body = [[label, value(summ)] + ([value(csum)] if csum is not None else [])
            for label, value in rows]
    out = [PageBreak(), para("Stability summary", H1),
           table(header, body, widths, right=tuple(range(1, len(header))))]
    notes = ["From the converged states only; n/a: not reached by the heels asked."]
    if summ.gm_equilibrium_m is not None:
        notes.append("The equilibrium heel and the GM there are what the criteria measured "
                     "from the equilibrium use.")
    if refined:
        notes.append("The refined maximum lies on the curve through the states, between "
                     "them; the sampled one is the largest state's GZ.")
    ref = summ.reserve_buoyancy_reference or {}
    if ref.get("note"):
        notes.append(str(ref["note"]))
    out.append(para(" ".join(notes), NOTE))
    out += _sides(summ)
    out += _openings(result)
    return out


def _sides(summ) -> list:
    sides = summ.sides or {}
    e = summ.equilibrium_heel_deg
    none_side = "n/a" if e is None else NO_HEELS
    rows = []
    for label, key, spec, unit in SIDE_ROWS:
        cells = [label]
        for name in ("positive", "negative"):
            side = sides.get(name)
            v = None if side is None else side.get(key)
            cells.append(none_side if side is None else fmt(v, spec, unit, NOT_REACHED))
        rows.append(cells)
    w = (FRAME_W - 190.0) / 2
    out = [para("Both sides, from the equilibrium heel", H2),
           table(["", "toward +heel", "toward -heel"], rows, [190.0, w, w], right=(1, 2)),
           para("GZ taken as the restoring lever on each side (GZ toward +heel, -GZ toward "
                "-heel), so positive on both." + (
                    " n/a: the heels asked bracket no equilibrium heel (no upward crossing "
                    "of GZ = 0)." if e is None else ""), NOTE)]  # fmt: skip
    return out


def _openings(result) -> list:
    summ = result.summary
    openings = summ.openings or ()
    sides = summ.sides or {}
    e = summ.equilibrium_heel_deg
    out = []
    if openings:
        rows = []
        for o in openings:
            cells = [str(o.get("name"))]
            for name in ("positive", "negative"):
                none = "n/a" if e is None else NO_HEELS if sides.get(name) is None \
                    else NOT_REACHED
                cells.append(fmt(o.get(f"immersion_heel_{name}_deg"), ".2f", "deg", none))
            rows.append(cells)
        w = (FRAME_W - 190.0) / 2
        out += [para("Openings: first immersed at heel, from the equilibrium heel", H2),
                table(["opening", "toward +heel", "toward -heel"], rows, [190.0, w, w],
                      right=(1, 2))]  # fmt: skip
    free = [s for s in result.states if s.heel_free and s.converged and s.openings]
    for s in free:
        out += [para(f"Openings' freeboard at the floating attitude ({heel_text(s)})", H2),
                table(["opening", "freeboard (m)"],
                      [[o.name, fmt(o.freeboard_m, ".4f", "m")] for o in s.openings],
                      [190.0, FRAME_W - 190.0], right=(1,)),
                para("Freeboard: the opening's height above the water, negative when "
                     "immersed.", NOTE)]  # fmt: skip
    return out


# --------------------------------------------------------------------------- criteria


def criteria_section(result, criteria_set) -> list:
    title, note, header, rows = crit.criteria_table(result, criteria_set)
    out = [para(title, H1)]
    if note:
        out.append(para(note, NOTE))
    if not rows:
        return out + [para("No criteria were evaluated on this run.")]
    widths = [crit.WIDTHS.get(h, 0.0) for h in header]
    widths[0] = FRAME_W - sum(widths)
    out.append(table(header, rows, widths,
                     right=tuple(j for j, h in enumerate(header) if h in crit.RIGHT)))
    out.append(para("Margin: value - limit for a lower limit (≥), limit - value for an upper "
                    "one (≤); positive passes. n/a: not computable from the heels asked "
                    "(nothing is extrapolated).", NOTE))
    return out


# --------------------------------------------------------------------------- levers, straps


def levers_section(result) -> list:
    levers = result.summary.get("heeling_levers")
    if not levers:
        return []
    rows = []
    for lv in levers:
        rows.append([str(lv.get("name")),
                     fmt(lv.get("first_intercept_deg"), ".2f", "deg", "none"),
                     fmt(lv.get("second_intercept_deg"), ".2f", "deg", NOT_REACHED),
                     fmt(lv.get("residual_area_m_rad"), ".5f", "m rad")])
    w = (FRAME_W - 150.0) / 3
    return [para("Heeling levers", H2),
            table(["lever", "first intercept", "second intercept", "residual area"], rows,
                  [150.0, w, w, w], right=(1, 2, 3)),
            para("Intercepts of GZ with each heeling lever from the equilibrium heel toward "
                 "+heel: the first is the static heel under the lever, the second where GZ "
                 "falls back below it; the residual area is the area between GZ and the "
                 "lever beyond the first. none: GZ does not reach the lever within the heels "
                 "asked.", NOTE)]  # fmt: skip


def straps_section(result) -> list:
    straps = result.summary.get("straps")
    if not straps:
        return []
    if all(s.get("max_tension_N") is None for s in straps):
        # rigid bags (drainage, --rigid) carry no defined strap tension: a table of
        # n/a would look like a missing answer
        return [para("Strap loads", H2),
                para(f"The {len(straps)} straps carry no computed tension in this run: "
                     "rigid bags (or no converged state of a flexible one) leave the strap "
                     "loads undefined. A flexible run (method nlp or relax) gives each "
                     "strap's largest tension and the heel where it occurs.", BODY)]
    order = sorted(range(len(straps)), key=lambda k: (
        straps[k].get("max_tension_N") is None, -(straps[k].get("max_tension_N") or 0.0), k))
    top = order[0] if straps[order[0]].get("max_tension_N") is not None else None
    rows = []
    for k in order:
        s = straps[k]
        heavy = k == top
        rows.append([Cell(s.get("index"), bold=heavy), Cell(s.get("bag"), bold=heavy),
                     Cell(fmt(s.get("max_tension_N"), ".1f", "N"), bold=heavy),
                     Cell(fmt(s.get("at_heel_deg"), ".2f", "deg"), bold=heavy),
                     Cell("heaviest" if heavy else "", bold=heavy)])
    return [para("Strap loads", H2),
            table(["strap", "bag", "max tension", "at heel", ""], rows,
                  [50.0, FRAME_W - 310.0, 95.0, 85.0, 80.0], right=(0, 2, 3)),
            para("Each strap's largest tension over the converged states and the heel where "
                 "it occurs, the heaviest first: the load that sizes its attachment.", NOTE)]


# --------------------------------------------------------------------------- unanswered


def _why(state) -> str:
    parts = []
    if state.failure:
        parts.append(str(state.failure))
    status = state.solver_status
    if status and status not in (state.failure or ""):
        parts.append(f"solver status {status}")
    stop = state.stop
    if isinstance(stop, str):
        parts.append(f"stop: {stop}")
    elif stop is not None and hasattr(stop, "get") and stop.get("reason"):
        parts.append(f"stop: {stop.get('reason')}")
    return "; ".join(parts)


def unanswered_section(result) -> list:
    states = result.states
    failed = [s for s in states if not s.converged]
    checked = any(s.stable is not None for s in states)
    unchecked = [s for s in states if s.converged and s.stable is None] if checked else []
    if not failed and not unchecked:
        return []
    rows = []
    for s in failed:
        rows.append([heel_text(s), Cell("did not converge", FAIL, bold=True),
                     _why(s) or "no reason recorded"])
    for s in unchecked:
        why = _why(s)
        rows.append([heel_text(s), "no second-order verdict",
                     "the stability check was not made" + (f" ({why})" if why else "")])
    out = [PageBreak(), para("States without an answer", H1),
           table(["heel", "what", "why"], rows, [95.0, 110.0, FRAME_W - 205.0])]
    notes = []
    if failed:
        notes.append("A state that did not converge has no values: it is left out of the "
                     "table's numbers and of every summary value and criterion.")
    if unchecked:
        notes.append("A state without a second-order verdict converged, but whether it is a "
                     "strict local minimum was not checked.")
    out.append(para(" ".join(notes), NOTE))
    return out

