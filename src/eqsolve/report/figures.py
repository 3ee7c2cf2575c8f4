"""The engineering GZ figure (DIR/curve.png, page 2 of report.pdf): docs/report.md.

    curve_figure(document, comparison=None, problem=None) -> matplotlib Figure

Top panel: GZ against heel with the GM0 tangent to 1 rad, the areas the criteria use
shaded, the criteria limits, the equilibrium heel, the vanishing angles of both sides,
the opening immersion heels and a heeling lever when the run has them, and a rigid-bag
curve overlaid when a comparison is given. A box beside it gives the verdict of every
criterion. Below, what the bags do: per-bag submerged volume and (flexible bags) the
bag-hull contact force against heel, on the same heel axis.

Everything is read from the typed results (eqsolve.results: a CurveResult, or a results
document read into one) and the Problem they carry; nothing is solved or read from disk
here. The Agg canvas is
attached to the figure directly, so no pyplot state and no global backend switch.
Artists the tests look for carry a gid: "gz", "gm0_tangent", "area_0_30", "area_30_40",
"not_converged", "comparison", and each criterion's verdict text "verdict".
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from eqsolve.report import stability
from eqsolve.report.document import checked_result
from eqsolve.report.stability import HEEL_TOL_DEG
from eqsolve.results import Comparison, Record, as_result, thaw

ONE_RAD_DEG = math.degrees(1.0)  # 57.2958: the GM0 tangent reaches GM0 there
FONT = {"font.size": 9.0, "axes.titlesize": 9.5, "axes.labelsize": 9.5,
        "xtick.labelsize": 8.5, "ytick.labelsize": 8.5, "legend.fontsize": 8.0}  # fmt: skip
PASS_COLOR, FAIL_COLOR, NA_COLOR = "#1a7f37", "#c62828", "0.45"
AREA_COLORS = {"area_0_30": "#f4a261", "area_30_40": "#2a9d8f"}
OPENING_COLORS = ["#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f", "#ff7f0e"]
TANGENT_COLOR = "#6a3d9a"
WIDTH_IN = 10.0
IMO_SET = stability.SHIP_SET  # the bundled criteria set the summary's ship_criteria equal
LINE_IN = 0.16  # one line of the verdict box, 8.5 pt text
NAME_CHARS = 20  # a criterion's name in the verdict box, before its value column

# The IMO 2008 IS Code Part A 2.2 set as the summary's ship_criteria holds it (its
# limits: stability.ship_limits()): (key, label, summary value key or None, unit, format)
SHIP_ROWS = [
    ("area_0_30", "area 0-30°", "area_0_30_m_rad", "m rad", ".4f"),
    ("area_0_40", "area 0-40°", "area_0_40_m_rad", "m rad", ".4f"),
    ("area_30_40", "area 30-40°", "area_30_40_m_rad", "m rad", ".4f"),
    ("gz_at_30_or_more", "GZ at ≥ 30°", None, "m", ".3f"),
    ("angle_of_max_gz", "angle of max GZ", "angle_of_max_gz_deg", "°", ".1f"),
    ("gm0", "GM0", "gm0_m", "m", ".3f"),
]  # fmt: skip


# --------------------------------------------------------------------------- data


def converged_curve(states, key="gz_m"):
    """(heel_deg, value) arrays of the converged states with a finite value, ascending
    heel, one value per heel: the samples every summary value is computed from."""
    return stability._converged_curve(
        [s.heel_deg for s in states], [getattr(s, key) for s in states],
        [bool(s.converged) for s in states],
    )  # fmt: skip


def area_polygon(heels_deg, gz_m, lo_deg, hi_deg):
    """The closed polygon (x deg, y m) under GZ from lo to hi, or None when the
    converged heels do not cover [lo, hi].

    Its upper edge is exactly the trapezoid rule's path of the summary's areas
    (eqsolve.report.stability.area): the range ends, interpolated linearly when not
    sampled, and the samples between them; the lower edge runs back along GZ = 0.
    """
    h, g = np.asarray(heels_deg, float), np.asarray(gz_m, float)
    if len(h) == 0 or h[0] > lo_deg + HEEL_TOL_DEG or h[-1] < hi_deg - HEEL_TOL_DEG:
        return None
    inside = (h > lo_deg + HEEL_TOL_DEG) & (h < hi_deg - HEEL_TOL_DEG)
    x = np.concatenate([[lo_deg], h[inside], [hi_deg]])
    y = np.interp(x, h, g)
    return np.column_stack([np.concatenate([[lo_deg], x, [hi_deg]]),
                            np.concatenate([[0.0], y, [0.0]])])  # fmt: skip


def polygon_integral(xy_deg_m) -> float:
    """The area (m rad) of a closed polygon given in (deg, m), by the shoelace formula,
    counted positive clockwise (area_polygon's orientation: up the first end, along GZ,
    down the last end, back along GZ = 0). For area_polygon it is the integral of
    GZ d(phi) over its range, a part below GZ = 0 counting negative."""
    x = np.radians(np.asarray(xy_deg_m, float)[:, 0])
    y = np.asarray(xy_deg_m, float)[:, 1]
    return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) * -1.0


def gz_at_zero(heels_deg, gz_m):
    """GZ at heel 0 (m), linear between the converged states around it, or None."""
    if len(heels_deg) == 0 or heels_deg[0] > HEEL_TOL_DEG or heels_deg[-1] < -HEEL_TOL_DEG:
        return None
    return float(np.interp(0.0, heels_deg, gz_m))


def reference_heel(document):
    """The heel the summary's areas, maximum and GM are measured from: the equilibrium
    heel, or 0 (upright) when the heels asked bracket none; None without either."""
    result = as_result(document)
    h, g = converged_curve([s for s in result.states if not s.heel_free])
    return stability.reference_heel(h, g, result.summary.equilibrium_heel_deg)[0]


def tangent_points(document):
    """((e, GZ(e)), (e + 57.3, GZ(e) + GM)) in (deg, m): the GM tangent to 1 rad from the
    reference heel e (the equilibrium's gm_equilibrium_m; gm0_m at 0 when the heels
    bracket no equilibrium), or None. document: a CurveResult or a results document."""
    result = as_result(document)
    summ = result.summary
    h, g = converged_curve([s for s in result.states if not s.heel_free])
    e, gm = summ.equilibrium_heel_deg, summ.gm_equilibrium_m
    if e is None or gm is None:
        e, gm = 0.0, summ.gm0_m
    if gm is None or not len(h) or not h[0] - HEEL_TOL_DEG <= e <= h[-1] + HEEL_TOL_DEG:
        return None
    g0 = float(np.interp(e, h, g))
    return (float(e), g0), (float(e) + ONE_RAD_DEG, g0 + float(gm))


def imo_limits(document) -> bool:
    """Whether the GZ panel marks the IMO 2008 IS Code 2.2 limits (GZ >= 0.20 m at
    >= 30 deg, angle of max GZ >= 25 deg): when the verdicts listed are that set's,
    i.e. without summary.criteria or with the bundled set of that name."""
    crit = as_result(document).summary.criteria
    return not isinstance(crit, Mapping) or crit.get("set") == IMO_SET


def _fmt(v, fmt, unit=""):
    if v is None:
        return "n/a"
    return f"{v:{fmt}}{'' if unit in ('', '°') else ' '}{unit}"


def verdict_text(passed) -> str:
    return "n/a" if passed is None else "PASS" if passed else "FAIL"


def criteria_rows(document) -> tuple[str, list]:
    """(title, rows) of the criteria of a results document, rows of
    {"name", "value", "limit", "pass"} as text ready for a box or a table.

    summary.criteria ({"set", "results"}) when the document has it, else the summary's
    ship_criteria (IMO 2008 IS Code Part A 2.2) with the values they were decided on.
    """
    result = as_result(document)
    summ = result.summary
    crit = summ.criteria
    if isinstance(crit, Mapping) and isinstance(crit.get("results"), (list, tuple)):
        rows = []
        for r in crit["results"]:
            value, limit = r.get("value"), r.get("limit")
            rows.append({
                "name": str(r.get("name")),
                "value": "n/a" if value is None else f"{value:.4g}",
                "limit": "n/a" if limit is None else f"{limit:.4g} {r.get('unit') or ''}".strip(),
                "pass": r.get("pass"),
            })  # fmt: skip
        return f"criteria: {crit.get('set')}", rows
    ship = summ.ship_criteria or {}
    h, g = converged_curve(result.states)
    beyond = h >= 30.0 - HEEL_TOL_DEG
    gz30 = float(g[beyond].max()) if beyond.any() else None
    rows, limits = [], stability.ship_limits()
    for key, label, vkey, unit, fmt in SHIP_ROWS:
        value = gz30 if vkey is None else getattr(summ, vkey)
        limit = limits[key]
        rows.append({"name": label, "value": _fmt(value, fmt, unit),
                     "limit": f"≥ {limit:{fmt.replace('4', '3')}}",
                     "pass": ship.get(key)})  # fmt: skip
    return "IMO 2008 IS Code A 2.2 (ships; reference only)", rows


# --------------------------------------------------------------------------- text


def _pressures_text(bags, override):
    intact = [b for b in bags if not b.failed]
    ps = [b.design_pressure_Pa for b in intact]
    if not ps or any(p is None for p in ps):
        return None
    tag = " (override)" if override is not None else ""
    if max(ps) - min(ps) <= 1e-9 * max(ps):
        return f"bags {ps[0] / 1000.0:.1f} kPa gauge{tag}"
    each = ", ".join(f"{b.name} {b.design_pressure_Pa / 1000.0:.1f}" for b in intact)
    return f"bags (kPa gauge{tag}) {each}"


def load_condition(document, problem=None) -> list:
    """Text parts of the load condition: method and bags, mass, CG, pressures, failed bags,
    heeling moment, the wave. The CG is the rigid body's as solved (failed bags' masses in it),
    from `problem` (default the one the result carries); without one the line leaves the
    CG out. document: a CurveResult or a results document."""
    result = as_result(document, problem)
    problem = result.solved
    settings = result.settings or {}
    states = result.states
    bags = states[0].bags if states else ()
    mode = settings.get("bag_model")
    parts = [f"method {result.method}, "
             + {"none": "no bags", "mixed": "flexible and rigid bags"}.get(
                 mode, f"{mode} bags")]  # fmt: skip
    mass = result.total_mass_kg if "total_mass_kg" in result else float("nan")
    parts.append(f"total mass {mass:.2f} kg")
    if problem is not None:
        cg = problem.body.center_of_gravity
        parts.append(f"body CG ({cg[0]:.4f}, {cg[1]:.4f}, {cg[2]:.4f}) m")
    p = _pressures_text(bags, settings.get("pressure_override_Pa"))
    if p:
        parts.append(p)
    failed = settings.get("failed_bags") or []
    parts.append("failed: " + ", ".join(failed) if failed else "all bags intact")
    mh = settings.get("heeling_moment_Nm")
    if mh:
        parts.append(f"heeling moment {mh:.4g} N m")
    w = (result.environment or {}).get("wave")
    if w:  # a curve in a wave must say so where it is read
        parts.append(f"{w['profile']} wave H {w['height_m']:g} m, length {w['length_m']:g} m, "
                     f"heading {w['heading_deg']:g} deg, crest at {w['crest_m']:g} m")
    return parts


LEGEND_CHARS = 44  # a legend line of the side column, 8 pt: wider ones are wrapped


def _legend_label(text):
    """A legend entry wrapped to the side column (continuation lines indented)."""
    import textwrap

    return "\n".join(textwrap.wrap(text, LEGEND_CHARS, subsequent_indent="  ",
                                    break_on_hyphens=False)) or text


def _fitted_text(fig, x, y, parts, width_in, fontsize=9):
    """The parts wrapped into lines that fit `width_in` inches at this font, measured on
    the figure's renderer (a character count alone lets a line of wide glyphs run off
    the figure)."""
    renderer = fig.canvas.get_renderer()
    for chars in range(150, 40, -5):
        t = fig.text(x, y, "\n".join(_wrap(parts, chars)), fontsize=fontsize, va="top",
                     ha="left", linespacing=1.35)  # fmt: skip
        if t.get_window_extent(renderer).width / fig.dpi <= width_in:
            return t
        t.remove()
    return fig.text(x, y, "\n".join(_wrap(parts, 40)), fontsize=fontsize, va="top",
                    ha="left", linespacing=1.35)  # fmt: skip


def _wrap(parts, width=110):
    lines, cur = [], ""
    for p in parts:
        if cur and len(cur) + 3 + len(p) > width:
            lines.append(cur)
            cur = p
        else:
            cur = p if not cur else f"{cur} · {p}"
    return lines + [cur] if cur else lines


# --------------------------------------------------------------------------- figure


def _comparison(comparison):
    """(states, method) of the curve to overlay: a CurveResult, a results document or
    its {"states", "summary"}; None for none."""
    if comparison is None:
        return None
    if not isinstance(comparison, Record):
        comparison = Comparison.from_document(comparison)
    method = getattr(comparison, "method", None) or comparison.get("method", "drainage")
    return comparison.states or (), method


def _heel_ticks(ax, lo, hi):
    span = max(hi - lo, 1e-9)
    step = next(s for s in (1, 2, 5, 10, 15, 30, 45) if span / s <= 13)
    ax.set_xticks(np.arange(math.ceil(lo / step) * step, hi + 1e-9, step))


def _gz_panel(ax, result, comparison, handles):
    summ = result.summary
    settings = result.settings or {}
    states = result.states
    h, g = converged_curve(states)
    bad = [s for s in states if not (s.converged and s.gz_m is not None)]
    ax.axhline(0.0, color="0.35", lw=0.8, zorder=1)
    ax.axvline(0.0, color="0.75", lw=0.6, zorder=1)

    ref = reference_heel(result)
    for key, lo, hi, label in (("area_0_30", 0.0, 30.0, "area 0-30°"),
                               ("area_30_40", 30.0, 40.0, "area 30-40°")):  # fmt: skip
        poly = None if ref is None else area_polygon(h, g, ref + lo, ref + hi)
        if ref is not None and abs(ref) > 0.005:
            label = f"{label} from {ref:+.2f}°"
        if poly is not None:
            (patch,) = ax.fill(poly[:, 0], poly[:, 1], color=AREA_COLORS[key], alpha=0.35,
                               lw=0, zorder=2, gid=key)  # fmt: skip
            value = getattr(summ, f"{key}_m_rad")
            handles.append((patch, f"{label} = {_fmt(value, '.4f', 'm rad')}"))

    mode = settings.get("bag_model")
    bags = {"none": "no bags", "mixed": "mixed bags"}.get(mode, f"{mode} bags")
    (line,) = ax.plot(h, g, "o-", ms=3.2, lw=1.6, color="C0", zorder=5, gid="gz")
    handles.append((line, f"GZ, {result.method}, {bags}"))

    overlay = _comparison(comparison)
    if overlay and overlay[0]:
        ch, cg = converged_curve(overlay[0])
        (cl,) = ax.plot(ch, cg, "s--", ms=2.5, lw=1.2, color="0.3", zorder=4,
                        gid="comparison")  # fmt: skip
        handles.append((cl, f"GZ, rigid bags ({overlay[1]})"))

    tan = tangent_points(result)
    if tan is not None:
        (x0, y0), (x1, y1) = tan
        (tl,) = ax.plot([x0, x1], [y0, y1], ":", color=TANGENT_COLOR, lw=1.5, zorder=3,
                        gid="gm0_tangent")  # fmt: skip
        ax.plot([x1], [y1], "_", color=TANGENT_COLOR, ms=10, mew=1.5, zorder=3)
        at = "GM0" if summ.gm_equilibrium_m is None else f"GM at {x0:+.2f}°"
        handles.append((tl, f"{at} tangent to 1 rad: {y1 - y0:.3f} m"))

    hi = float(h[-1]) if len(h) else None
    hi_for_limits = hi if imo_limits(result) and ref is not None else None
    gz_min, angle_min = (stability.ship_limits()[k] for k in ("gz_at_30_or_more",
                                                               "angle_of_max_gz"))
    beyond = "" if ref is None or abs(ref) <= 0.005 else f" from {ref:+.2f}°"
    if hi_for_limits is not None and hi >= ref + 30.0 - HEEL_TOL_DEG:
        (gl,) = ax.plot([ref + 30.0, hi], [gz_min] * 2, color=FAIL_COLOR, lw=1.0,
                        ls=(0, (5, 3)), zorder=3)  # fmt: skip
        handles.append((gl, f"limit GZ ≥ {gz_min:.2f} m at ≥ 30°{beyond}"))
    if hi_for_limits is not None and h[0] <= ref + angle_min <= h[-1]:
        al = ax.axvline(ref + angle_min, color=FAIL_COLOR, lw=0.9,
                        ls=(0, (1, 2)), zorder=3)  # fmt: skip
        handles.append((al, f"limit angle of max GZ ≥ {angle_min:.0f}°{beyond}"))

    if summ.max_gz_m is not None:
        (mk,) = ax.plot([summ.angle_of_max_gz_deg], [summ.max_gz_m], "^", ms=8,
                        color="C2", mec="k", mew=0.6, zorder=6)  # fmt: skip
        handles.append((mk, f"max GZ {summ.max_gz_m:.3f} m at "
                            f"{summ.angle_of_max_gz_deg:.1f}°"))  # fmt: skip

    e = summ.equilibrium_heel_deg
    free = [s for s in states if s.heel_free and s.converged and s.gz_m is not None]
    if e is not None and not free:  # a free-heel state marks its own equilibrium
        (em,) = ax.plot([e], [0.0], "o", ms=8, mfc="white", mec="k", mew=1.4, zorder=7)
        handles.append((em, f"equilibrium heel {e:+.2f}°"))
    sides = summ.sides or {}
    vans = [(n, (sides.get(n) or {}).get("angle_of_vanishing_stability_deg"))
            for n in ("positive", "negative")]  # fmt: skip
    vans = [(n, v) for n, v in vans if v is not None]
    if not vans and summ.angle_of_vanishing_stability_deg is not None:
        vans = [("positive", summ.angle_of_vanishing_stability_deg)]
    if vans:
        (vm,) = ax.plot([v for _, v in vans], [0.0] * len(vans), "D", ms=6, color="C3",
                        mec="k", mew=0.6, zorder=7)  # fmt: skip
        handles.append((vm, "vanishing stability " + ", ".join(f"{v:+.1f}°" for _, v in vans)))

    for j, o in enumerate(summ.openings or ()):
        angles = [o.get("immersion_heel_positive_deg"), o.get("immersion_heel_negative_deg")]
        angles = [a for a in angles if a is not None]
        if not angles:
            continue
        color = OPENING_COLORS[j % len(OPENING_COLORS)]
        for a in angles:
            ol = ax.axvline(a, color=color, lw=1.1, ls="-.", zorder=3)
        handles.append((ol, f"{o.get('name')} immersed at "
                            + ", ".join(f"{a:+.1f}°" for a in angles)))  # fmt: skip

    lever_y = _levers(ax, result, h, g, handles)

    mh, weight = settings.get("heeling_moment_Nm"), result.weight_N
    if mh and weight:
        lever = float(mh) / float(weight)
        hl = ax.axhline(lever, color="C1", lw=1.3, ls="--", zorder=3)
        handles.append((hl, f"heeling lever M_h / W = {lever:.4f} m"))

    if free:
        (fm,) = ax.plot([s.heel_deg for s in free], [s.gz_m for s in free], "*", ms=13,
                        color="C1", mec="k", mew=0.6, zorder=7)  # fmt: skip
        handles.append((fm, "free-heel state (the equilibrium) "
                            + ", ".join(f"{s.heel_deg:+.2f}°" for s in free)))  # fmt: skip
    if bad:
        (bx,) = ax.plot([s.heel_deg for s in bad], [0.0] * len(bad), "x", color="red",
                        ms=9, mew=2.2, zorder=8, gid="not_converged")  # fmt: skip
        handles.append((bx, f"not converged ({len(bad)} states, no value)"))

    # the levers are seen whole: a lever above the curve (a capsize) is the answer
    _gz_limits(ax, h, np.concatenate([g, lever_y]) if lever_y else g, summ, tan,
               hi_for_limits)
    ax.set_ylabel("GZ, righting lever (m)")
    ax.grid(True, alpha=0.3)


LEVER_COLORS = ["#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d"]


def _lever_text(entry):
    d = entry.get("definition") or {}
    if entry.get("kind") == "wind":
        n = d.get("cos_power", 0.0)
        fall = "" if not n else f" cos^{n:g}"
        return (f"{d['lever_upright_m']:.4f} m{fall} ({d['pressure_Pa']:g} Pa, "
                f"{d['area_m2']:.3f} m², {d['lever_arm_m']:.3f} m)")
    if entry.get("kind") == "constant":
        return f"{d['lever_m']:.4f} m"
    return "table"


def _levers(ax, result, h, g, handles):
    """Each heeling lever of the summary: its curve over the heels solved, its first and
    second intercepts marked, the residual area between them shaded."""
    entries = [e for e in (result.summary.heeling_levers or ()) if e.get("definition")]
    ys = []
    if not entries or not len(h):
        return ys
    from eqsolve.model.levers import lever_from_definition

    x = np.linspace(float(h[0]), float(h[-1]), 361)
    for j, entry in enumerate(entries):
        color = LEVER_COLORS[j % len(LEVER_COLORS)]
        lever = lever_from_definition(entry["name"], entry["kind"], thaw(entry["definition"]))
        ys.extend(lever(x))
        (ll,) = ax.plot(x, lever(x), "-", color=color, lw=1.3, zorder=4, gid="heeling_lever")
        handles.append((ll, f"heeling lever {entry['name']}: {_lever_text(entry)}"))
        a, b = entry.get("first_intercept_deg"), entry.get("residual_area_to_deg")
        if a is not None and b is not None and b > a:
            xs = np.linspace(a, b, 200)
            ax.fill_between(xs, lever(xs), np.interp(xs, h, g), facecolor="none",
                            edgecolor=color, hatch="////", alpha=0.45, lw=0, zorder=2,
                            gid="residual_area")  # fmt: skip
        marks = [(v, w) for v, w in ((a, "1st"), (entry.get("second_intercept_deg"), "2nd"))
                 if v is not None]
        if marks:
            (im,) = ax.plot([v for v, _ in marks], [float(lever(v)) for v, _ in marks], "v",
                            ms=7, color=color, mec="k", mew=0.6, zorder=7,
                            gid="lever_intercept")  # fmt: skip
            for v, w in marks:
                ax.annotate(f"{v:.1f}°", xy=(v, float(lever(v))), xytext=(0, 7),
                            textcoords="offset points", ha="center", va="bottom",
                            fontsize=7.5, color=color)  # fmt: skip
            area = entry.get("residual_area_m_rad")
            text = ", ".join(f"{w} {v:+.1f}°" for v, w in marks)
            if area is not None:
                text += f"; residual area {area:.4f} m rad to {b:.1f}°"
            handles.append((im, f"  intercepts {text}"))
        else:
            handles.append((Patch(visible=False), f"  no intercept: {entry.get('reason')}"))
    return ys


def _gz_limits(ax, h, g, summ, tan, hi):
    """y range of the GZ panel: the curve and the GZ limit line, and the tangent's end
    when it is not far above them; otherwise the tangent leaves the panel and a note at
    its exit gives the value it reaches at 1 rad."""
    if len(g) == 0:
        return
    lo_x = float(h[0])
    lo_y, hi_y = float(min(g.min(), 0.0)), float(max(g.max(), 0.0))
    if hi is not None and hi >= 30.0 - HEEL_TOL_DEG:
        hi_y = max(hi_y, stability.ship_limits()["gz_at_30_or_more"])
    # a lone free-heel state at GZ ~ 1e-11 m: a readable range (two-decimal ticks that
    # leave the axis label room), not round-off's scale
    if hi_y - lo_y < 0.01:
        lo_y, hi_y = lo_y - 0.05, hi_y + 0.05
    span = hi_y - lo_y
    top, bottom = hi_y + 0.12 * span, lo_y - 0.06 * span
    if tan is not None:
        (x0, y0), (x1, y1) = tan
        if y1 <= hi_y + 0.6 * span:
            top = max(top, y1 + 0.06 * span)
        elif y1 > y0:
            x_exit = x0 + (top - y0) * (x1 - x0) / (y1 - y0)
            # the note goes on the side of the exit with more room, inside the panel
            right = x_exit > 0.5 * (min(lo_x, 0.0) + max(hi or 0.0, x1))
            ax.annotate(f"tangent off scale: {y1:.3f} m at 57.3°", xy=(x_exit, top),
                        xytext=(-4 if right else 4, -4), textcoords="offset points",
                        ha="right" if right else "left", va="top", fontsize=7.5,
                        color=TANGENT_COLOR, bbox={"fc": "white", "ec": "none", "alpha": 0.85,
                                                   "pad": 1.0})  # fmt: skip
    ax.set_ylim(bottom, top)


def _criteria_extra(document) -> list:
    summ = as_result(document).summary
    extra = []
    rb = summ.reserve_buoyancy
    if rb is not None:
        extra.append(f"reserve buoyancy of the bags {100.0 * rb:.1f} %")
    sides = summ.sides or {}
    for name in ("positive", "negative"):
        r = (sides.get(name) or {}).get("range_of_positive_stability_deg")
        if sides.get(name) is not None:
            extra.append(f"range of positive stability, {name} side: "
                         + ("not reached" if r is None else f"{r:.1f}°"))  # fmt: skip
    return extra


def criteria_box_lines(document) -> int:
    """The number of text lines of the verdict box (its height is this times LINE_IN).
    document: a CurveResult or a results document."""
    document = as_result(document)
    return 1 + len(criteria_rows(document)[1]) + len(_criteria_extra(document))


def _criteria_box(ax, document):
    """The verdicts, one line each, in the (axis-less) side panel below the legend; the
    panel is criteria_box_lines(document) lines high."""
    title, rows = criteria_rows(document)
    ax.set_axis_off()
    step = 1.0 / criteria_box_lines(document)
    y = 1.0
    ax.text(0.0, y, title, transform=ax.transAxes, va="top", ha="left",
            fontsize=8.5, weight="bold")  # fmt: skip
    for r in rows:
        y -= step
        color = NA_COLOR if r["pass"] is None else PASS_COLOR if r["pass"] else FAIL_COLOR
        ax.text(0.0, y, verdict_text(r["pass"]), transform=ax.transAxes, va="top",
                ha="left", fontsize=8.5, weight="bold", color=color, family="monospace",
                gid="verdict")  # fmt: skip
        name = r["name"] if len(r["name"]) <= NAME_CHARS else r["name"][:NAME_CHARS - 1] + "…"
        ax.text(0.15, y, name, transform=ax.transAxes, va="top", ha="left", fontsize=8.5)
        ax.text(0.75, y, r["value"], transform=ax.transAxes, va="top", ha="right",
                fontsize=8.5)  # fmt: skip
        ax.text(0.78, y, r["limit"], transform=ax.transAxes, va="top", ha="left",
                fontsize=8.0, color="0.3")  # fmt: skip
    for t in _criteria_extra(document):
        y -= step
        ax.text(0.0, y, t, transform=ax.transAxes, va="top", ha="left", fontsize=8.0,
                color="0.2")  # fmt: skip


def _bag_panels(axes, result, bag_colors):
    """Per-bag submerged volume (L) and, when the run has any, contact force (N)."""
    states = result.states
    names = list(bag_colors)
    bad = [s.heel_deg for s in states if not s.converged]
    for ax, key, scale, label in zip(
        axes, ("submerged_volume_m3", "contact_force_N"), (1000.0, 1.0),
        ("bag submerged volume (L)", "bag–hull contact force (N)"),
    ):  # fmt: skip
        for name in names:
            xs, ys = [], []
            for s in states:
                if not s.converged:
                    continue
                rec = s.bag(name)
                if rec is None or getattr(rec, key) is None:
                    continue
                xs.append(s.heel_deg)
                ys.append(scale * getattr(rec, key))
            if _is_failed(states, name):
                continue  # no gas: zero by definition, listed in the legend only
            ax.plot(xs, ys, "-", marker="o", ms=2.2, lw=1.3, color=bag_colors[name])
        if key == "submerged_volume_m3":
            designs = sorted({round(1000.0 * b.design_volume_m3, 3)
                              for b in states[0].bags if not b.failed
                              and b.design_volume_m3}) if states else []  # fmt: skip
            for d in designs:
                ax.axhline(d, color="0.45", lw=0.9, ls=":", zorder=1)
            ax.set_ylim(bottom=0.0, top=max(ax.get_ylim()[1],
                                            (designs[-1] if designs else 0.0) * 1.15))
        else:
            ax.set_ylim(bottom=0.0)
        if bad:
            ax.plot(bad, [0.0] * len(bad), "x", color="red", ms=8, mew=2.0, clip_on=False,
                    zorder=8)  # fmt: skip
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)


def _is_failed(states, name):
    first = states[0].bag(name) if states else None
    return bool(first.failed) if first is not None else False


def _has_contact(states):
    return any(b.contact_force_N is not None and not b.failed
               for s in states if s.converged for b in s.bags)  # fmt: skip


def curve_figure(document, comparison=None, problem=None) -> Figure:
    """The engineering GZ figure of a results document (module doc).

    document   : a CurveResult (eqsolve.results) or a results document
                 (eqsolve.report.document.build_document)
    comparison : None, a second results document or its {"states", "summary"}: the
                 rigid-bag curve to overlay; default the document's own "comparison"
    problem    : the Problem as solved, for the body CG in the title; default the one
                 the CurveResult carries (a document read from a file carries none: the
                 title then leaves the CG out)
    """
    result = checked_result(document, problem)
    if comparison is None:
        comparison = result.comparison
    states = result.states
    bag_names = result.bag_names
    contact = _has_contact(states)
    n_bag = (1 + int(contact)) if bag_names else 0

    with matplotlib.rc_context(FONT):  # this figure's sizes only, restored after
        # fixed layout in inches: the GZ panel and the bag panels share one heel axis
        # on the left, the legends and the verdicts sit in a column on the right
        top, gap, bag_h, bottom = 1.05, 0.22, 1.75, 0.62
        left, plot_w, side_x = 0.78, 5.7, 6.78
        side_w = WIDTH_IN - side_x - 0.1
        fig = Figure(figsize=(WIDTH_IN, 8.0), dpi=150)
        FigureCanvasAgg(fig)
        ax_gz = fig.add_axes([0.0, 0.0, 1.0, 1.0])
        handles = []
        _gz_panel(ax_gz, result, comparison, handles)
        ax_leg = fig.add_axes([0.0, 0.0, 1.0, 1.0])
        ax_leg.set_axis_off()
        legend = ax_leg.legend([a for a, _ in handles], [_legend_label(t) for _, t in handles],
                               loc="upper left", frameon=False, borderaxespad=0.0,
                               handlelength=2.2)  # fmt: skip
        # the side column holds the legend, then the verdicts: the GZ panel is at least
        # as tall as both, so that neither runs into the bag legend below
        leg_h = legend.get_window_extent(fig.canvas.get_renderer()).height / fig.dpi
        crit_h = LINE_IN * criteria_box_lines(result)
        gz_h = max(4.3, leg_h + 0.25 + crit_h)
        height = top + gz_h + n_bag * (gap + bag_h) + bottom
        fig.set_size_inches(WIDTH_IN, height)

        def box(x, y_top, w, h):  # inches from the top left -> figure fractions
            return [x / WIDTH_IN, 1.0 - (y_top + h) / height, w / WIDTH_IN, h / height]

        ax_gz.set_position(box(left, top, plot_w, gz_h))
        ax_leg.set_position(box(side_x, top, side_w, leg_h))
        ax_crit = fig.add_axes(box(side_x, top + gz_h - crit_h, side_w, crit_h))
        _criteria_box(ax_crit, result)

        axes = [ax_gz]
        if n_bag:
            y0 = top + gz_h + gap
            bag_axes = [fig.add_axes(box(left, y0 + k * (gap + bag_h), plot_w, bag_h),
                                     sharex=ax_gz) for k in range(n_bag)]  # fmt: skip
            colors = {n: f"C{k % 10}" for k, n in enumerate(bag_names)}
            _bag_panels(bag_axes, result, colors)
            axes += bag_axes
            ax_bl = fig.add_axes(box(side_x, y0, WIDTH_IN - side_x - 0.1, bag_h))
            ax_bl.set_axis_off()
            bh = [Line2D([], [], color=colors[n], lw=1.6, marker="o", ms=3,
                         ls="--" if _is_failed(states, n) else "-") for n in bag_names]
            bl = [f"{n} (failed: no gas, 0)" if _is_failed(states, n) else n
                  for n in bag_names]
            designs = sorted({round(1000.0 * b.design_volume_m3, 1) for b in states[0].bags
                              if not b.failed and b.design_volume_m3})
            if designs:
                bh.append(Line2D([], [], color="0.45", lw=0.9, ls=":"))
                bl.append("design volume " + ", ".join(f"{d:.1f}" for d in designs) + " L")
            if not contact:
                bh.append(Patch(visible=False))
                bl.append("no contact forces: rigid bags\ncarry none")
            ax_bl.legend(bh, bl, loc="upper left", frameon=False, title="bags",
                         borderaxespad=0.0, alignment="left")  # fmt: skip

        heels = [s.heel_deg for s in states if s.heel_deg is not None]
        if heels:
            lo, hi = min(heels), max(heels)
            tan = tangent_points(result)
            right = max(hi, tan[1][0] if tan else hi)
            if right - lo < 20.0:  # a free-heel state or a few close heels: show 0 too
                lo, right = min(lo, 0.0) - 5.0, max(right, 0.0) + 5.0
            pad = max(1.0, 0.02 * (right - lo))
            ax_gz.set_xlim(lo - pad, right + pad)
            _heel_ticks(ax_gz, lo, right)
        for ax in axes[:-1]:
            ax.tick_params(labelbottom=False)
        axes[-1].set_xlabel("heel (deg), + port side down")
        axes[-1].tick_params(labelbottom=True)

        prob = result.problem or {}
        fig.text(left / WIDTH_IN, 1.0 - 0.18 / height, str(prob.get("name")), fontsize=12,
                 weight="bold", va="top", ha="left")  # fmt: skip
        _fitted_text(fig, left / WIDTH_IN, 1.0 - 0.48 / height, load_condition(result),
                     WIDTH_IN - left - 0.15)
    return fig
