"""Text lines of the console summary: the two-sided summary, openings, reserve buoyancy,
the floating attitude of a free-heel run and the rigid-bag comparison.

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


def format_reserve_buoyancy(summary) -> str:
    """The reserve buoyancy line, with the CS 27/29.751 (a) figures beside it."""
    summary = as_summary(summary)
    rb = summary.reserve_buoyancy
    ref = summary.reserve_buoyancy_reference or {}
    text = "n/a" if rb is None else f"{100.0 * rb:.1f} %"
    if ref.get("single_float") is not None and ref.get("multiple_floats") is not None:
        text += (f" (CS 27/29.751 (a), fresh water: {100.0 * ref['single_float']:.0f} % single "
                 f"float, {100.0 * ref['multiple_floats']:.0f} % multiple floats)")
    return f"  {'reserve buoyancy of the bags':<30} {text}"


def format_load_case_summary(summary, reserve=True) -> list:
    """Lines (no newlines) for the equilibrium heel, both sides, reserve buoyancy (unless
    `reserve` is false: the caller prints it), openings.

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
    if reserve:
        out.append(format_reserve_buoyancy(summary))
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


def format_floating_attitude(summary) -> list:
    """Lines for the summary of a free-heel run (summary.floating_attitude): the heel
    found (the equilibrium itself), trim and pitch, the heeling moment, every opening's
    freeboard and the margin to the maximum righting moment, or what it needs."""
    summary = as_summary(summary)
    fa = summary.floating_attitude or {}
    out = ["floating attitude (heel free: the equilibrium under the heeling moment):"]
    moment = fa.get("heeling_moment_Nm")
    out.append(f"  {'heeling moment':<30} {_num(moment, '.6g', 'N m', 'n/a')}")
    if fa.get("heel_deg") is None:
        why = fa.get("failure") or "no attitude found"
        out.append(f"  {'equilibrium heel':<30} none: {why}")
    else:
        out.append(f"  {'equilibrium heel':<30} {fa['heel_deg']:.3f} deg (the state itself)")
        out.append(f"  {'pitch (nose up)':<30} {_num(fa.get('pitch_deg'), '.3f', 'deg', 'n/a')}"
                   f" (trim {_num(fa.get('trim_deg'), '.3f', 'deg', 'n/a')})")
    margin = fa.get("margin_Nm")
    if margin is not None:
        text = (f"{margin:.6g} N m (max righting moment "
                f"{fa.get('max_righting_moment_Nm'):.6g} N m)")
    elif fa.get("heel_deg") is None:
        text = "none: the heeling moment exceeds the maximum righting moment"
    else:
        text = "n/a: needs " + str(fa.get("margin_needs") or "the righting-moment curve")
    out.append(f"  {'margin to max righting moment':<30} {text}")
    out.append(format_reserve_buoyancy(summary))
    openings = fa.get("openings") or []
    if openings:
        out.append("openings, freeboard at this attitude (negative: immersed):")
        for o in openings:
            fb = _num(o.get("freeboard_m"), ".4f", "m", "n/a (no attitude)")
            out.append(f"  {str(o.get('name')):<30} {fb}")
    return out


COMPARISON_ROWS = [
    ("max GZ", "max_gz_m", ".5f", "m"),
    ("angle of max GZ", "angle_of_max_gz_deg", ".2f", "deg"),
    ("angle of vanishing stability", "angle_of_vanishing_stability_deg", ".2f", "deg"),
    ("GM0, slope of GZ at 0 deg", "gm0_m", ".5f", "m"),
    ("equilibrium heel", "equilibrium_heel_deg", ".3f", "deg"),
    ("area under GZ, 0-30 deg", "area_0_30_m_rad", ".5f", "m rad"),
    ("area under GZ, 0-40 deg", "area_0_40_m_rad", ".5f", "m rad"),
]


def format_comparison(result) -> list:
    """Lines for the rigid-bag comparison of `--compare rigid` (result.comparison): GZ
    of both curves at each heel, then their summaries side by side; of a free-heel run,
    the two attitudes. result: a CurveResult. [] without a comparison."""
    cmp = result.comparison
    if cmp is None:
        return []
    title = ("rigid-bag comparison (drainage, every bag rigid at its design shape, same "
             "load case):")
    out = [title]
    rigid = {s.heel_deg: s for s in cmp.states if s.heel_deg is not None}
    if any(s.heel_free for s in result.states):
        own, other = result.states[0], (cmp.states[0] if cmp.states else None)
        out.append(f"  {'':<30} {result.method:>16} {'rigid':>16}")
        for label, key, fmt, unit in (("equilibrium heel", "heel_deg", ".3f", "deg"),
                                      ("trim", "trim_deg", ".3f", "deg"),
                                      ("pitch", "pitch_deg", ".3f", "deg")):
            a = _num(own.get(key), fmt, unit, "none")
            b = "none" if other is None else _num(other.get(key), fmt, unit, "none")
            out.append(f"  {label:<30} {a:>16} {b:>16}")
        return out
    out.append(f"  {'heel_deg':>9} {'gz_m':>10} {'gz_rigid_m':>10} {'difference_m':>12}")
    for s in result.states:
        if s.heel_deg is None:
            continue
        r = rigid.get(s.heel_deg)
        a = s.gz_m if s.converged else None
        b = r.gz_m if r is not None and r.converged else None
        d = None if a is None or b is None else a - b
        out.append(f"  {s.heel_deg:9.2f} {_num(a, '10.5f', '', '-').strip():>10} "
                   f"{_num(b, '10.5f', '', '-').strip():>10} "
                   f"{_num(d, '12.5f', '', '-').strip():>12}")
    summ, rsumm = result.summary or {}, cmp.summary or {}
    out.append(f"  {'':<30} {result.method:>16} {'rigid':>16}")
    for label, key, fmt, unit in COMPARISON_ROWS:
        out.append(f"  {label:<30} {_num(summ.get(key), fmt, unit, 'n/a'):>16} "
                   f"{_num(rsumm.get(key), fmt, unit, 'n/a'):>16}")
    return out
