"""Text lines of the two-sided summary, openings and reserve buoyancy, for a terminal table.

Pure formatting of a results document's "summary" (eqsolve.report.stability and
eqsolve.report.document): no printing here; the command line prints the lines.
"""

from __future__ import annotations

from eqsolve.results import as_summary

NOT_REACHED = "not reached"  # within the heels asked
NO_HEELS = "no heels"  # none asked on that side

SIDE_ROWS = [
    ("max GZ (restoring lever)", "max_gz_m", ".5f", "m"),
    ("angle of max GZ", "angle_of_max_gz_deg", ".2f", "deg"),
    ("angle of vanishing stability", "angle_of_vanishing_stability_deg", ".2f", "deg"),
    ("range of positive stability", "range_of_positive_stability_deg", ".2f", "deg"),
    ("area under the restoring lever", "area_m_rad", ".5f", "m rad"),
    ("capsized equilibrium", "capsized_equilibrium_heel_deg", ".2f", "deg"),
    ("area vanishing to capsized", "area_vanishing_to_capsized_m_rad", ".5f", "m rad"),
]


def _num(v, fmt, unit, none):
    return none if v is None else f"{v:{fmt}} {unit}"


def format_load_case_summary(summary) -> list:
    """Lines (no newlines) for the equilibrium heel, both sides, reserve buoyancy, openings.

    summary : a Summary (eqsolve.results) or the "summary" dict of a results document.
              Missing keys read as null, so the lines of an older document say "n/a"
              rather than fail.
    """
    summary = as_summary(summary)
    e = summary.equilibrium_heel_deg
    sides = summary.sides or {}
    out = ["two-sided summary (from the equilibrium heel; lever GZ to +heel, -GZ to -heel):"]
    if e is None:
        out.append(f"  {'equilibrium heel':<30} n/a (the heels asked bracket no upward "
                   "crossing of M = 0)")  # fmt: skip
    else:
        out.append(f"  {'equilibrium heel':<30} {e:.3f} deg")
        out.append(f"  {'':<30} {'positive side':>16} {'negative side':>16}")
        for label, key, fmt, unit in SIDE_ROWS:
            cells = []
            for name in ("positive", "negative"):
                side = sides.get(name)
                cells.append(NO_HEELS if side is None else
                             _num(side.get(key), fmt, unit, NOT_REACHED))  # fmt: skip
            out.append(f"  {label:<30} {cells[0]:>16} {cells[1]:>16}")
    rb = summary.reserve_buoyancy
    ref = summary.reserve_buoyancy_reference or {}
    text = "n/a" if rb is None else f"{100.0 * rb:.1f} %"
    if ref.get("single_float") is not None and ref.get("multiple_floats") is not None:
        text += (f" (CS 27/29.751 (a), fresh water: {100.0 * ref['single_float']:.0f} % single "
                 f"float, {100.0 * ref['multiple_floats']:.0f} % multiple floats)")
    out.append(f"  {'reserve buoyancy of the bags':<30} {text}")
    openings = summary.openings or ()
    if openings:
        out.append("openings, first immersed at heel (from the equilibrium heel):")
        out.append(f"  {'':<30} {'toward +heel':>16} {'toward -heel':>16}")
        none = {name: "n/a" if e is None else NO_HEELS if sides.get(name) is None
                else NOT_REACHED for name in ("positive", "negative")}  # fmt: skip
        for o in openings:
            pos = _num(o.get("immersion_heel_positive_deg"), ".2f", "deg", none["positive"])
            neg = _num(o.get("immersion_heel_negative_deg"), ".2f", "deg", none["negative"])
            out.append(f"  {str(o.get('name')):<30} {pos:>16} {neg:>16}")
    return out
