"""The criteria table of the report: each criterion's value, limit and margin with units.

A criterion's result in the document names its value, limit and verdict; its unit and
its comparison (>= or <=) belong to its kind, which the criteria set defines. They are
read, first found first, from the result itself (a `unit`, `comparison`, `kind`, when the
document records them), from the CriteriaSet the run evaluated (report_pdf's `criteria`),
or from the set the document names (a bundled set, or the criteria file when it can still
be read). A limit whose unit none of them gives says so rather than guess one.
"""

from __future__ import annotations

from eqsolve.errors import InputError
from eqsolve.report.criteria import DEFAULT_SET, KINDS, load_criteria
from eqsolve.report.figures import SHIP_ROWS, criteria_rows
from eqsolve.report.pdf.layout import FAIL, GREY, PASS, Cell, fmt

#: what a kind's limit says its unit is, where the registry's unit alone would leave the
#: reader asking "m of what" (its value and margin print the registry's unit)
KIND_UNITS = {"opening_freeboard": "m of freeboard"}
RATIO = "(ratio)"  # a kind whose registry unit is "" (a ratio of two quantities)
SPECS = {"m rad": ".4f", "m": ".3f", "m of freeboard": ".3f", "deg": ".2f", RATIO: ".3f"}
UNKNOWN_UNIT = "(unit not recorded)"
#: the columns' widths (pt); the criterion's own column takes the rest of the line
WIDTHS = {"value": 70.0, "limit": 92.0, "margin": 70.0, "verdict": 40.0, "measured from": 66.0}
RIGHT = ("value", "limit", "margin", "measured from")


def kind_unit(kind, limit=True) -> str | None:
    """The printed unit of a criterion kind's limit (limit=False: of its value and
    margin); None for a kind eqsolve does not know."""
    row = KINDS.get(kind)
    if row is None:
        return None
    return (KIND_UNITS.get(kind) if limit else None) or row.unit or RATIO


def _set_of(set_id, given):
    """The CriteriaSet that defines the document's criteria, or None."""
    if given is not None and getattr(given, "set_id", None) == set_id:
        return given
    if not isinstance(set_id, str) or not set_id:
        return None
    try:  # a bundled set's name, or the file named when it is still there to read
        return load_criteria(set_id)
    except (InputError, OSError):
        return None


def verdict_cell(passed) -> Cell:
    if passed is None:
        return Cell("n/a", GREY)
    return Cell("PASS", PASS, bold=True) if passed else Cell("FAIL", FAIL, bold=True)


def _limit_text(limit, comparison, unit, spec) -> str:
    sign = {">=": "≥ ", "<=": "≤ "}.get(comparison, "")
    return sign + fmt(limit, spec, unit if unit else UNKNOWN_UNIT)


def _margin(value, limit, comparison, unit, spec) -> str:
    if value is None or limit is None or comparison not in (">=", "<="):
        return "n/a"
    m = value - limit if comparison == ">=" else limit - value
    return f"{m:+{spec}}" + (f" {unit}" if unit else "")


def criteria_table(result, given=None):
    """(title, note, header, rows) of the criteria section (module doc)."""
    summ = result.summary
    c = summ.get("criteria")
    if c and isinstance(c.get("results"), list):
        return _evaluated(c, _set_of(c.get("set"), given))
    return _ship_reference(result)


def _evaluated(c, cset):
    set_id = c.get("set")
    defs = {x.name: x for x in cset.criteria} if cset is not None else {}
    results = c["results"]
    measured = any("reference_deg" in r for r in results)
    header = ["criterion", "value", "limit", "margin", "verdict"]
    if measured:
        header.append("measured from")
    rows = []
    for r in results:
        d = defs.get(r.get("name"))
        kind = r.get("kind") or (d.kind if d is not None else None)
        unit = r.get("unit")
        if unit is not None:
            unit = value_unit = unit or RATIO
        else:
            unit, value_unit = kind_unit(kind), kind_unit(kind, limit=False)
        comparison = r.get("comparison") or (d.comparison if d is not None else None)
        spec = SPECS.get(unit, ".4g")
        value, limit = r.get("value"), r.get("limit")
        name = str(r.get("name"))
        description = d.description if d is not None and d.description else ""
        label = Cell(name + (f": {description}" if description else ""))
        row = [label, fmt(value, spec, value_unit or "", "n/a"),
               _limit_text(limit, comparison, unit, spec),
               _margin(value, limit, comparison, value_unit or "", spec),
               verdict_cell(r.get("pass"))]
        if measured:
            row.append(fmt(r.get("reference_deg"), ".2f", "deg"))
        rows.append(row)
    note_parts = []
    if cset is not None:
        if cset.title:
            note_parts.append(cset.title + ".")
        if cset.source:
            note_parts.append(f"Source: {cset.source}.")
        if cset.description:
            note_parts.append(cset.description)
    if measured:
        note_parts.append("Measured from: the heel each criterion's areas, ranges and slopes "
                          "start from (the equilibrium heel where the set says so).")
    return f"Criteria: {set_id}", " ".join(note_parts), header, rows


def _ship_reference(result):
    """The summary's ship_criteria (IMO 2008 IS Code Part A 2.2) when the document has no
    summary.criteria: the bundled default set's limits, the summary's verdicts."""
    _, ship_rows = criteria_rows(result)
    cset = _set_of(DEFAULT_SET, None)
    defs = {x.name: x for x in cset.criteria} if cset is not None else {}
    rows = []
    for (key, label, _vkey, _unit, _spec), r in zip(SHIP_ROWS, ship_rows):
        d = defs.get(key)
        unit = kind_unit(d.kind) if d is not None else None
        spec = SPECS.get(unit, ".4g")
        rows.append([Cell(f"{key}: {d.description}" if d is not None else label),
                     r["value"],
                     _limit_text(d.limit if d else None, d.comparison if d else None, unit,
                                 spec),
                     verdict_cell(r["pass"])])  # fmt: skip
    note = ("The document has no criteria evaluated: the summary's ship criteria of the IMO "
            "2008 IS Code, Part A 2.2, for reference only (rotorcraft flotation rules set "
            "none).")
    return "Criteria: IMO 2008 IS Code, Part A 2.2 (ship criteria, reference only)", note, \
        ["criterion", "value", "limit", "verdict"], rows
