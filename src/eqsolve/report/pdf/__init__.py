"""DIR/report.pdf (`--report`): the run on paper, laid out by reportlab (docs/report.md).

    report_pdf(document, command_line=None, comparison=None, problem=None, *,
               title=None, author=None, revision=None, criteria=None) -> bytes
    report_pages(document, ...) -> [str]     the text of each page, as the PDF draws it
    page_count(document, ...) -> int         the number of pages

Sections, in order (each starts a page; text wraps, tables run over as many pages as
they need, their header row repeated): the run (title, problem and its sha256, method,
solver settings, command line, eqsolve version, load condition, bags, openings); the
GZ figure; the table of states; the stability summary; the criteria, the heeling levers
and the strap loads; the states without an answer, when there are any. Every page has a
running header (title, problem name, revision) and "page i of n".

pdf/layout.py    the page, styles, tables, figures as images, the header and footer
pdf/inputs.py    the first section: the run, the load condition, the bags, the openings
pdf/sections.py  the other sections' flowables, read from the typed results
pdf/criteria.py  the criteria table: units, comparisons and margins of each criterion
pdf/text.py      the text of a PDF written here read back (report_pages, the tests)

Everything is read from the results document (and the Problem, for masses and CG);
nothing is solved here. The PDF carries no creation date and a fixed identifier, so the
same document gives the same bytes.
"""

from __future__ import annotations

import io

import matplotlib
from reportlab.platypus import BaseDocTemplate, Frame, PageTemplate

from eqsolve.errors import InputError
from eqsolve.report.document import checked_result
from eqsolve.report.pdf import inputs, sections
from eqsolve.report.pdf.layout import (
    FRAME_H, FRAME_W, MARGIN_BOTTOM, MARGIN_TOP, MARGIN_X, PAGE, Running, numbered_canvas,
)  # fmt: skip
from eqsolve.report.pdf.text import page_runs, page_texts

FIELD = "report"  # what an error in report_pdf's own arguments names as its source


def _optional_text(value, name):
    """A title, author or revision: a string (stripped), or None when not given."""
    if value is None:
        return None
    if not isinstance(value, str):
        raise InputError(FIELD, name, f"must be a string, got {type(value).__name__}")
    value = " ".join(value.split())
    if len(value) > 500:
        raise InputError(FIELD, name, f"must be at most 500 characters, got {len(value)}")
    return value or None


def _story(result, command_line, comparison, title, author, revision, criteria) -> list:
    story = inputs.run_section(result, command_line, title, author, revision)
    with matplotlib.rc_context():
        story += sections.figure_section(result, comparison)
    story += sections.states_section(result, comparison)
    story += sections.summary_section(result, comparison)
    story += sections.criteria_section(result, criteria)
    story += sections.levers_section(result)
    story += sections.straps_section(result)
    story += sections.unanswered_section(result)
    return story


def _running(result, title, revision) -> Running:
    name = str((result.problem or {}).get("name"))
    left = f"{title}: {name}" if title else f"eqsolve report: {name}"
    right = "  ".join(x for x in (f"revision {revision}" if revision else None,
                                  inputs.run_date(result)) if x)  # fmt: skip
    sha = (result.problem or {}).get("sha256")
    foot = f"eqsolve {result.eqsolve_version}, {result.method}" + (
        f", problem sha256 {str(sha)[:12]}" if sha else "")
    return Running(left, right, foot)


def report_pdf(document, command_line=None, comparison=None, problem=None, *, title=None,
               author=None, revision=None, criteria=None) -> bytes:
    """The PDF bytes of report.pdf (module doc).

    document     : a CurveResult (eqsolve.results) or a results document
    command_line : the command as typed (a string or the argv list), or None
    comparison   : the rigid-bag {"states", "summary"} (default the document's own)
    problem      : the Problem as solved (default: the one the CurveResult carries; a
                   document read from a file carries none, and the run section says
                   n/a where it would give the rigid body's mass and CG)
    title, author, revision : printed on the first page (the title also in the running
                   header, the revision beside it) when given; strings
    criteria     : the CriteriaSet the run evaluated, for the criteria's units and
                   comparisons (default: the set the document names, read again)
    """
    result = checked_result(document, problem)
    title = _optional_text(title, "title")
    author = _optional_text(author, "author")
    revision = _optional_text(revision, "revision")
    if comparison is None:
        comparison = result.comparison
    name = str((result.problem or {}).get("name"))
    buf = io.BytesIO()
    doc = BaseDocTemplate(buf, pagesize=PAGE, leftMargin=MARGIN_X, rightMargin=MARGIN_X,
                          topMargin=MARGIN_TOP, bottomMargin=MARGIN_BOTTOM,
                          title=title or f"eqsolve report: {name}", author=author or "",
                          subject=f"lateral static stability of {name}",
                          creator=f"eqsolve {result.eqsolve_version}",
                          invariant=1, pageCompression=1)  # fmt: skip
    # no padding inside the frame: its width is the text's, FRAME_W, margin to margin
    frame = Frame(MARGIN_X, MARGIN_BOTTOM, FRAME_W, FRAME_H, id="body", leftPadding=0,
                  rightPadding=0, topPadding=0, bottomPadding=0)  # fmt: skip
    doc.addPageTemplates([PageTemplate(id="page", frames=[frame])])
    doc.build(_story(result, command_line, comparison, title, author, revision, criteria),
              canvasmaker=numbered_canvas(_running(result, title, revision)))
    return buf.getvalue()


def report_pages(document, command_line=None, comparison=None, problem=None, **kwargs) -> list:
    """The text of each page of report.pdf, one string a page, read back from the PDF
    (arguments as report_pdf)."""
    return page_texts(report_pdf(document, command_line, comparison, problem, **kwargs))


def page_count(document, command_line=None, comparison=None, problem=None, **kwargs) -> int:
    """The number of pages report_pdf writes for this document (arguments as report_pdf)."""
    return len(page_runs(report_pdf(document, command_line, comparison, problem, **kwargs)))


__all__ = ["page_count", "report_pages", "report_pdf"]
