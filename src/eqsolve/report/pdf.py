"""DIR/report.pdf (`--report`): the run on paper, with matplotlib only (docs/report.md).

    report_pdf(document, command_line=None, comparison=None, problem=None) -> bytes

Pages, in order:
  1      inputs: problem file and sha256, masses and CG, bags with their pressures,
         failed bags, openings, method and settings, eqsolve version, the command line
  2      the engineering GZ figure (eqsolve.report.figures.curve_figure)
  3..    the table of states (heel, M, GZ, trim, cg height, converged), STATE_ROWS a page
  last   the summary (both sides), the rigid-bag comparison when given, and every
         criterion with value, limit and verdict

Everything is read from the results document (and the Problem, for masses and CG);
nothing is solved here. The PDF carries no creation date, so the same document gives
the same bytes.
"""

from __future__ import annotations

import io
import math
import textwrap

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from eqsolve.report.figures import (
    FAIL_COLOR,
    NA_COLOR,
    PASS_COLOR,
    criteria_rows,
    curve_figure,
    verdict_text,
)
from eqsolve.report.document import checked_result
from eqsolve.results import Comparison, Record, as_result
from eqsolve.report.table import NO_HEELS, NOT_REACHED, SIDE_ROWS

PAGE_IN = (8.27, 11.69)  # A4 portrait
STATE_ROWS = 44  # rows of the table of states on one page
MARGIN_IN = 0.7
LINE_IN = 0.205  # one line of 9 pt text with its spacing
FONT = {"font.size": 9.0}


def _n(v, fmt, none="n/a"):
    if v is None:
        return none
    if isinstance(v, float) and not math.isfinite(v):
        return none
    return format(v, fmt)


class _Page:
    """One text page: lines placed from the top, in inches."""

    def __init__(self, pages, title, page_no):
        self.pages = pages
        self.fig = Figure(figsize=PAGE_IN)
        FigureCanvasAgg(self.fig)
        self.y = MARGIN_IN
        self.fig.text(MARGIN_IN / PAGE_IN[0], 1.0 - 0.4 / PAGE_IN[1],
                      f"eqsolve report  ·  {title}", fontsize=8, color="0.4", va="top")
        self.fig.text(1.0 - MARGIN_IN / PAGE_IN[0], 0.35 / PAGE_IN[1], f"page {page_no}",
                      fontsize=8, color="0.4", ha="right")  # fmt: skip

    def text(self, x_in, s, dy=LINE_IN, **kw):
        kw.setdefault("fontsize", 9)
        self.fig.text(x_in / PAGE_IN[0], 1.0 - self.y / PAGE_IN[1], s, va="top", **kw)
        self.y += dy

    def heading(self, s):
        self.y += 0.12
        self.text(MARGIN_IN, s, dy=LINE_IN + 0.06, fontsize=11, weight="bold")

    def row(self, cells, xs, dy=LINE_IN, color="black", fontsize=9, **kw):
        """Cells at x positions (inches, or (inches, "right") to right-align); a
        (text, color) cell is drawn in that color."""
        for cell, x in zip(cells, xs):
            x, ha = x if isinstance(x, tuple) else (x, "left")
            cell, c = cell if isinstance(cell, tuple) else (cell, color)
            self.fig.text(x / PAGE_IN[0], 1.0 - self.y / PAGE_IN[1], str(cell), va="top",
                          ha=ha, color=c, fontsize=fontsize, **kw)  # fmt: skip
        self.y += dy

    def pair(self, key, value):
        self.row([key, value], [MARGIN_IN + 0.15, MARGIN_IN + 2.45])

    def wrapped(self, s, width=100, **kw):
        words, line = str(s).split(), ""
        for w in words:
            if line and len(line) + 1 + len(w) > width:
                self.text(MARGIN_IN + 0.15, line, **kw)
                line = w
            else:
                line = w if not line else f"{line} {w}"
        if line:
            self.text(MARGIN_IN + 0.15, line, **kw)

    def save(self):
        self.pages.append(self.fig)


def _verdict_cell(passed):
    return (verdict_text(passed),
            NA_COLOR if passed is None else PASS_COLOR if passed else FAIL_COLOR)  # fmt: skip


# --------------------------------------------------------------------------- pages


def _inputs_page(pages, result, command_line, page_no):
    pg = _Page(pages, "inputs", page_no)
    problem = result.solved
    prob = result.problem or {}
    settings = result.settings or {}
    env = result.environment or {}
    pg.text(MARGIN_IN, str(prob.get("name")), dy=0.34, fontsize=14, weight="bold")
    pg.heading("Run")
    pg.pair("problem file", str(prob.get("file")))
    pg.pair("sha256", str(prob.get("sha256")))
    pg.pair("eqsolve version", str(result.eqsolve_version))
    pg.pair("method", f"{result.method} ({settings.get('bag_model')} bags)")
    pg.pair("heels", str(settings.get("heel_spec") or f"{len(result.states)} states"))
    if command_line:
        text = command_line if isinstance(command_line, str) else " ".join(command_line)
        pg.row(["command line"], [MARGIN_IN + 0.15], dy=0.0)
        for line in textwrap.wrap(text, 72, break_on_hyphens=False, break_long_words=True):
            pg.row([line], [MARGIN_IN + 2.45], family="monospace", fontsize=8)
    other = {k: v for k, v in settings.items()
             if k not in ("bag_model", "heel_spec", "failed_bags", "pressure_override_Pa",
                          "heeling_moment_Nm", "item_masses_kg")}  # fmt: skip
    if other:
        pg.pair("solver settings", ", ".join(f"{k} = {v}" for k, v in other.items()))

    pg.heading("Load condition")
    pg.pair("total mass", f"{_n(result.total_mass_kg, '.3f')} kg "
                          f"(weight {_n(result.weight_N, '.2f')} N)")  # fmt: skip
    if problem is not None:
        b = problem.body
        pg.pair("rigid body mass", f"{b.mass:.3f} kg (failed bags' masses included)"
                if problem.failed else f"{b.mass:.3f} kg")  # fmt: skip
        cg = b.center_of_gravity
        pg.pair("rigid body CG (body frame)", f"x {cg[0]:.4f}, y {cg[1]:.4f}, z {cg[2]:.4f} m")
    else:
        pg.pair("rigid body mass, CG", "n/a (the Problem solved was not given)")
    items = result.items or ()
    if items:
        changed = set((settings.get("item_masses_kg") or {}))
        pg.pair("weight items", f"{len(items)}, summed into the rigid body"
                + (f" (set for this run: {', '.join(sorted(changed))})" if changed else ""))
        for it in items:
            x, y, z = it["center_of_gravity_m"]
            pg.pair(f"  {it['name']}", f"{_n(it['mass_kg'], '.3f')} kg at x {x:.4f}, "
                                       f"y {y:.4f}, z {z:.4f} m")  # fmt: skip
    override = settings.get("pressure_override_Pa")
    pg.pair("pressure override", "none" if override is None else
            (f"{override:.1f} Pa, every bag" if isinstance(override, (int, float))
             else ", ".join(f"{k} {v:.1f} Pa" for k, v in override.items())))  # fmt: skip
    failed = settings.get("failed_bags") or []
    pg.pair("failed bags", ", ".join(failed) if failed else "none")
    mh = settings.get("heeling_moment_Nm")
    if mh is not None:
        pg.pair("heeling moment", f"{mh:.4g} N m")
    pg.pair("environment", f"water density {_n(env.get('water_density'), '.1f')} kg/m³, "
                           f"g {_n(env.get('gravity'), '.5f')} m/s², "
                           f"p_atm {_n(env.get('atmospheric_pressure'), '.0f')} Pa")  # fmt: skip

    pg.heading("Bags")
    states = result.states
    bags = states[0].bags if states else ()
    masses = {}
    if problem is not None:
        masses = {x.name: x.mass for x in problem.bags}
        masses.update({f.name: f.bag.mass for f in problem.failed})
        kinds = {x.name: ("rigid" if x.rigid else "flexible") for x in problem.bags}
    else:
        kinds = {}
    xs = [MARGIN_IN + 0.15, (MARGIN_IN + 3.1, "right"), (MARGIN_IN + 4.6, "right"),
          (MARGIN_IN + 5.45, "right"), MARGIN_IN + 5.7]  # fmt: skip
    pg.row(["bag", "design volume (L)", "pressure (kPa g)", "mass (kg)", "model"], xs,
           weight="bold")  # fmt: skip
    if settings.get("bag_model") in ("rigid", "flexible"):
        kinds = {b.name: settings["bag_model"] for b in bags}
    for b in bags:
        state = "FAILED (no gas)" if b.failed else kinds.get(b.name, "intact")
        pg.row([b.name, _n(1000.0 * b.design_volume_m3, ".2f")
                if b.design_volume_m3 is not None else "n/a",
                _n(None if b.design_pressure_Pa is None
                   else b.design_pressure_Pa / 1000.0, ".2f"),
                _n(masses.get(b.name), ".3f"),
                (state, FAIL_COLOR) if b.failed else state], xs)  # fmt: skip
    if result.method == "drainage":
        pg.wrapped("drainage treats every bag as rigid at its design shape.", fontsize=8,
                   color="0.3")  # fmt: skip
    if problem is not None and problem.openings:
        pg.heading("Openings (body frame)")
        for o in problem.openings:
            p = o.position
            pg.pair(o.name, f"x {p[0]:.4f}, y {p[1]:.4f}, z {p[2]:.4f} m")
    pg.save()


def _figure_page(pages, result, comparison):
    pages.append(curve_figure(result, comparison))


STATE_COLUMNS = [
    ("heel (deg)", "heel_deg", ".2f", 1.0),
    ("M (N m)", "righting_moment_Nm", ".4f", 2.2),
    ("GZ (m)", "gz_m", ".5f", 3.2),
    ("trim (deg)", "trim_deg", ".3f", 4.2),
    ("cg height (m)", "cg_height_m", ".5f", 5.35),
]


def _state_pages(pages, result, first_page_no):
    states = result.states
    chunks = [states[k : k + STATE_ROWS] for k in range(0, len(states), STATE_ROWS)] or [[]]
    for n, chunk in enumerate(chunks):
        pg = _Page(pages, f"states ({n + 1} of {len(chunks)})", first_page_no + n)
        pg.heading("States" + (" (continued)" if n else ""))
        xs = [(MARGIN_IN + x, "right") for *_, x in STATE_COLUMNS] + [MARGIN_IN + 5.6]
        pg.row([c[0] for c in STATE_COLUMNS] + ["converged"], xs, weight="bold")
        for s in chunk:
            ok = bool(s.converged)
            cells = [_n(getattr(s, key), fmt, "-") for _, key, fmt, _ in STATE_COLUMNS]
            cells.append("yes" if ok else ("no: " + str(s.failure or "not converged"))[:48])
            pg.row(cells, xs, color="black" if ok else FAIL_COLOR, family="monospace",
                   fontsize=8.5)  # fmt: skip
        if not states:
            pg.text(MARGIN_IN + 0.15, "no states")
        pg.save()
    return len(chunks)


SUMMARY_ROWS = [
    ("GM0, slope of GZ at 0", "gm0_m", ".4f", "m"),
    ("GM0, upright waterplane", "gm0_waterplane_m", ".4f", "m"),
    ("max GZ (sampled)", "max_gz_m", ".4f", "m"),
    ("angle of max GZ", "angle_of_max_gz_deg", ".2f", "deg"),
    ("angle of vanishing stability", "angle_of_vanishing_stability_deg", ".2f", "deg"),
    ("area 0-30 deg", "area_0_30_m_rad", ".5f", "m rad"),
    ("area 0-40 deg", "area_0_40_m_rad", ".5f", "m rad"),
    ("area 30-40 deg", "area_30_40_m_rad", ".5f", "m rad"),
    ("equilibrium heel", "equilibrium_heel_deg", ".3f", "deg"),
]


def _bad_state_text(state) -> str:
    """'35 deg', or for a free heel that found no attitude its reason (a capsize)."""
    heel = state.heel_deg
    if heel is None:
        return f"free heel ({state.failure or 'no attitude found'})"
    return f"{heel:g} deg"


def _comparison(comparison):
    """The overlaid curve typed (a Comparison or a CurveResult), or None."""
    if not comparison:
        return None
    return comparison if isinstance(comparison, Record) else Comparison.from_document(comparison)


def _summary_page(pages, result, comparison, page_no):
    pg = _Page(pages, "summary and criteria", page_no)
    summ = result.summary
    comp = _comparison(comparison)
    csum = None if comp is None else comp.summary
    pg.heading("Stability summary (converged states only; n/a: not reached by the heels asked)")
    xs = [MARGIN_IN + 0.15, (MARGIN_IN + 4.1, "right"), (MARGIN_IN + 5.9, "right")]
    head = ["", f"this run ({result.method})"]
    if csum is not None:
        method = getattr(comp, "method", None) or comp.get("method", "drainage")
        head.append(f"rigid bags ({method})")
    pg.row(head, xs, weight="bold")
    for label, key, fmt, unit in SUMMARY_ROWS:
        value = getattr(summ, key)
        cells = [label, f"{_n(value, fmt)} {unit}" if value is not None else "n/a"]
        if csum is not None:
            other = getattr(csum, key)
            cells.append(f"{_n(other, fmt)} {unit}" if other is not None else "n/a")
        pg.row(cells, xs)
    sides = summ.sides or {}
    pg.heading("Both sides, from the equilibrium heel (lever GZ toward +heel, -GZ toward -heel)")
    pg.row(["", "positive side", "negative side"], xs, weight="bold")
    # without an equilibrium heel there is nothing to measure from; otherwise a side
    # without states is one no heel was asked on
    e = summ.equilibrium_heel_deg
    none_side = "n/a" if e is None else NO_HEELS
    for label, key, fmt, unit in SIDE_ROWS:
        cells = [label]
        for name in ("positive", "negative"):
            side = sides.get(name)
            v = None if side is None else side.get(key)
            cells.append(none_side if side is None else
                         NOT_REACHED if v is None else f"{v:{fmt}} {unit}")  # fmt: skip
        pg.row(cells, xs)
    if e is None:
        pg.wrapped("n/a: the heels asked bracket no equilibrium heel (no upward crossing of "
                   "GZ = 0).", fontsize=8, color="0.3")  # fmt: skip
    openings = summ.openings or ()
    if openings:
        pg.heading("Openings: first immersed at heel (from the equilibrium heel)")
        pg.row(["", "toward +heel", "toward -heel"], xs, weight="bold")
        for o in openings:
            cells = [o.get("name")]
            for name in ("positive", "negative"):
                v = o.get(f"immersion_heel_{name}_deg")
                none = "n/a" if e is None else none_side if sides.get(name) is None \
                    else "not reached"
                cells.append(none if v is None else f"{v:.2f} deg")
            pg.row(cells, xs)
    rb = summ.reserve_buoyancy
    pg.heading("Reserve buoyancy of the bags")
    pg.pair("reserve buoyancy", "n/a" if rb is None else f"{100.0 * rb:.1f} %")
    note = (summ.reserve_buoyancy_reference or {}).get("note")
    if note:
        pg.wrapped(note, 110, fontsize=7.5, color="0.3", dy=0.17)

    title, rows = criteria_rows(result)
    pg.heading(f"Criteria: {title}")
    cx = [MARGIN_IN + 0.15, (MARGIN_IN + 3.9, "right"), MARGIN_IN + 4.15, MARGIN_IN + 5.4]
    pg.row(["criterion", "value", "limit", "verdict"], cx, weight="bold")
    for r in rows:
        pg.row([r["name"], r["value"], r["limit"], _verdict_cell(r["pass"])], cx)
    crit_note = (summ.ship_criteria or {}).get("note")
    if crit_note and not (summ.criteria or {}).get("results"):
        pg.wrapped(crit_note, 110, fontsize=7.5, color="0.3", dy=0.17)
    bad = [s for s in result.states if not s.converged]
    if bad:
        pg.heading("States that did not converge")
        pg.wrapped(", ".join(_bad_state_text(s) for s in bad)
                   + ": left out of every value above.", color=FAIL_COLOR)  # fmt: skip
    pg.save()


def page_count(document) -> int:
    """The number of pages report_pdf writes for this document (a CurveResult or a
    results document)."""
    n = len(as_result(document).states)
    return 3 + max(1, math.ceil(n / STATE_ROWS))


def report_pages(document, command_line=None, comparison=None, problem=None) -> list:
    """The pages of report.pdf as matplotlib Figures, in order (module doc); arguments
    as report_pdf."""
    result = checked_result(document, problem)
    if comparison is None:
        comparison = result.comparison
    pages = []
    with matplotlib.rc_context(FONT):
        _inputs_page(pages, result, command_line, 1)
        _figure_page(pages, result, comparison)
        n = _state_pages(pages, result, 3)
        _summary_page(pages, result, comparison, 3 + n)
    return pages


def report_pdf(document, command_line=None, comparison=None, problem=None) -> bytes:
    """The PDF bytes of report.pdf (module doc).

    document     : a CurveResult (eqsolve.results) or a results document
    command_line : the command as typed (a string or the argv list), or None
    comparison   : the rigid-bag {"states", "summary"} (default the document's own)
    problem      : the Problem as solved (default: the one the CurveResult carries; a
                   document read from a file carries none, and the inputs page says
                   n/a where it would give the rigid body's mass and CG)
    """
    result = checked_result(document, problem)
    pages = report_pages(result, command_line, comparison)
    buf = io.BytesIO()
    metadata = {
        "Title": f"eqsolve report: {(result.problem or {}).get('name')}",
        "Creator": f"eqsolve {result.eqsolve_version}",
        "CreationDate": None,
    }
    with PdfPages(buf, metadata=metadata) as pdf:
        for fig in pages:
            pdf.savefig(fig)
    return buf.getvalue()
