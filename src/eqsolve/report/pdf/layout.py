"""The report's page, type and table conventions, on reportlab's platypus.

Everything the sections share: the A4 page with its running header and footer ("page i
of n" needs the page count, so pages are kept until the document is complete and
numbered then), the paragraph styles, a table whose text cells wrap and whose rows
repeat their header across a page break, and a matplotlib figure placed as a PNG image.
Text is set in the PDF standard fonts (Helvetica, Courier): nothing to embed, and the
characters they lack (>=, <=) come from reportlab's Symbol substitution.
"""

from __future__ import annotations

import io
import math
import textwrap
from xml.sax.saxutils import escape

from reportlab.lib import colors
from reportlab.lib.enums import TA_RIGHT
from reportlab.lib.pagesizes import A4
from reportlab.lib.styles import ParagraphStyle
from reportlab.lib.units import mm
from reportlab.pdfbase.pdfmetrics import stringWidth
from reportlab.pdfgen import canvas
from reportlab.platypus import Flowable, Image, Paragraph, Table, TableStyle

PAGE = A4  # portrait, pt
MARGIN_X = 18 * mm
MARGIN_TOP = 20 * mm
MARGIN_BOTTOM = 18 * mm
FRAME_W = PAGE[0] - 2 * MARGIN_X
FRAME_H = PAGE[1] - MARGIN_TOP - MARGIN_BOTTOM
FIGURE_DPI = 170  # the PNG of a figure: sharp in print at the width it is placed

PASS = colors.HexColor("#1a7f37")
FAIL = colors.HexColor("#c62828")
GREY = colors.HexColor("#5f5f5f")
RULE = colors.HexColor("#9a9a9a")
HEAD_BG = colors.HexColor("#e8ecf0")

BODY = ParagraphStyle("body", fontName="Helvetica", fontSize=9, leading=11.5, spaceAfter=3)
TITLE = ParagraphStyle("title", parent=BODY, fontName="Helvetica-Bold", fontSize=17,
                       leading=21, spaceAfter=4)  # fmt: skip
SUBTITLE = ParagraphStyle("subtitle", parent=BODY, fontSize=10.5, leading=13, textColor=GREY,
                          spaceAfter=10)  # fmt: skip
H1 = ParagraphStyle("h1", parent=BODY, fontName="Helvetica-Bold", fontSize=13, leading=16,
                    spaceBefore=14, spaceAfter=5, keepWithNext=1)  # fmt: skip
H2 = ParagraphStyle("h2", parent=BODY, fontName="Helvetica-Bold", fontSize=10.5, leading=13,
                    spaceBefore=9, spaceAfter=4, keepWithNext=1)  # fmt: skip
NOTE = ParagraphStyle("note", parent=BODY, fontSize=7.5, leading=9.5, textColor=GREY,
                      spaceBefore=2, spaceAfter=4)  # fmt: skip
CELL = ParagraphStyle("cell", parent=BODY, fontSize=8, leading=10, spaceAfter=0)
CELL_R = ParagraphStyle("cell_r", parent=CELL, alignment=TA_RIGHT)
CELL_HEAD = ParagraphStyle("cell_head", parent=CELL, fontName="Helvetica-Bold")
CELL_HEAD_R = ParagraphStyle("cell_head_r", parent=CELL_HEAD, alignment=TA_RIGHT)
MONO = ParagraphStyle("mono", parent=CELL, fontName="Courier", fontSize=7.5, leading=9.5)

HEADER_FONT = ("Helvetica", 7.5)
CELL_PAD = 3.0  # pt, left and right of a table cell's text


def text(s) -> str:
    """A plain string as paragraph markup (reportlab parses <, > and & as markup)."""
    return escape(str(s))


def para(s, style=BODY, color=None, bold=False) -> Paragraph:
    """A paragraph of plain text (escaped), optionally coloured or bold."""
    body = text(s)
    if bold:
        body = f"<b>{body}</b>"
    if color is not None:
        body = f'<font color="#{color.hexval()[2:]}">{body}</font>'
    return Paragraph(body, style)


def markup(s, style=BODY) -> Paragraph:
    """A paragraph of markup the sections wrote themselves (their values escaped)."""
    return Paragraph(s, style)


class Cell:
    """A table cell's text with how to draw it: colour, bold, a monospace font."""

    def __init__(self, value, color=None, bold=False, mono=False):
        self.value, self.color, self.bold, self.mono = value, color, bold, mono


def mono_lines(s, width) -> list:
    """s broken into lines of Courier at MONO's size that fit `width` pt: at spaces, and
    inside a token longer than a line (a path), since Courier's every glyph is 0.6 em."""
    per_line = max(8, int(width / (0.6 * MONO.fontSize)))
    return textwrap.wrap(str(s), per_line, break_long_words=True, break_on_hyphens=False,
                         drop_whitespace=True) or [""]


def _cell(value, right, head, width):
    if isinstance(value, Flowable):
        return value
    cell = value if isinstance(value, Cell) else Cell(value)
    if cell.mono:
        lines = mono_lines("" if cell.value is None else cell.value, width - 2 * CELL_PAD)
        return Paragraph("<br/>".join(text(x) for x in lines), MONO)
    if head:
        style = CELL_HEAD_R if right else CELL_HEAD
    else:
        style = CELL_R if right else CELL
    return para("" if cell.value is None else cell.value, style, cell.color, cell.bold)


def table(header, rows, widths, right=(), shade=None) -> Table:
    """A table of text cells that wrap within their column (widths in pt, summing to at
    most the frame's width); the header row repeats on every page the table runs over.

    header : the column titles (None: no header row)
    rows   : lists of cells: a string, a Cell, or a Flowable
    right  : the indices of the columns aligned right (numbers)
    shade  : indices of rows (in `rows`) drawn on a tinted background
    """
    assert sum(widths) <= FRAME_W + 0.5, (sum(widths), FRAME_W)
    data = []
    if header is not None:
        data.append([_cell(h, j in right, True, widths[j]) for j, h in enumerate(header)])
    data += [[_cell(c, j in right, False, widths[j]) for j, c in enumerate(row)]
             for row in rows]
    style = [
        ("VALIGN", (0, 0), (-1, -1), "TOP"),
        ("LEFTPADDING", (0, 0), (-1, -1), CELL_PAD),
        ("RIGHTPADDING", (0, 0), (-1, -1), CELL_PAD),
        ("TOPPADDING", (0, 0), (-1, -1), 1.6),
        ("BOTTOMPADDING", (0, 0), (-1, -1), 1.6),
        ("LINEBELOW", (0, -1), (-1, -1), 0.5, RULE),
    ]
    first = 0
    if header is not None:
        first = 1
        style += [("BACKGROUND", (0, 0), (-1, 0), HEAD_BG),
                  ("LINEABOVE", (0, 0), (-1, 0), 0.5, RULE),
                  ("LINEBELOW", (0, 0), (-1, 0), 0.5, RULE)]  # fmt: skip
    for k in shade or ():
        style.append(("BACKGROUND", (0, first + k), (-1, first + k), colors.HexColor("#fdecea")))
    if rows:
        style.append(("LINEBELOW", (0, first), (-1, -2), 0.25, colors.HexColor("#dddddd")))
    t = Table(data, colWidths=list(widths), repeatRows=first, hAlign="LEFT")
    t.setStyle(TableStyle(style))
    return t


def pairs(rows, key_w=130.0) -> Table:
    """A two-column table of (what, value) lines, no header; values wrap. A value that
    is a Cell keeps its drawing (a command line in monospace)."""
    return table(None, [[Cell(k, color=GREY), v] for k, v in rows], [key_w, FRAME_W - key_w])


def figure_image(fig, max_height=None) -> Image:
    """A matplotlib Figure as a PNG image the width of the frame (smaller when taller
    than max_height, default the frame's height less room for a caption)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIGURE_DPI, metadata={"Software": None})
    w_in, h_in = fig.get_size_inches()
    width = FRAME_W
    height = width * h_in / w_in
    limit = max_height if max_height is not None else FRAME_H - 90.0
    if height > limit:
        width, height = width * limit / height, limit
    buf.seek(0)
    img = Image(buf, width=width, height=height)
    img.hAlign = "CENTER"
    return img


def _elide(s, font, size, width) -> str:
    """s cut with an ellipsis to fit `width` pt."""
    if stringWidth(s, font, size) <= width:
        return s
    while s and stringWidth(s + "...", font, size) > width:
        s = s[:-1]
    return s + "..."


class Running:
    """The running header and footer: left and right texts at the top, left text and
    "page i of n" at the bottom."""

    def __init__(self, head_left, head_right, foot_left):
        self.head_left, self.head_right, self.foot_left = head_left, head_right, foot_left

    def draw(self, c, page, pages):
        font, size = HEADER_FONT
        w, h = PAGE
        c.saveState()
        c.setFont(font, size)
        c.setFillColor(GREY)
        c.setStrokeColor(RULE)
        c.setLineWidth(0.4)
        y_head = h - MARGIN_TOP + 7 * mm
        right = self.head_right
        right_w = stringWidth(right, font, size) if right else 0.0
        c.drawString(MARGIN_X, y_head, _elide(self.head_left, font, size,
                                              FRAME_W - right_w - 12.0))  # fmt: skip
        if right:
            c.drawRightString(w - MARGIN_X, y_head, right)
        c.line(MARGIN_X, y_head - 2.5, w - MARGIN_X, y_head - 2.5)
        y_foot = MARGIN_BOTTOM - 9 * mm
        c.line(MARGIN_X, y_foot + 8.5, w - MARGIN_X, y_foot + 8.5)
        number = f"page {page} of {pages}"
        c.drawString(MARGIN_X, y_foot, _elide(self.foot_left, font, size,
                                              FRAME_W - stringWidth(number, font, size) - 12.0))
        c.drawRightString(w - MARGIN_X, y_foot, number)
        c.restoreState()


def numbered_canvas(running: Running):
    """A canvas class that holds its pages until the document is complete, then draws
    the running header and footer with the page count on each."""

    class NumberedCanvas(canvas.Canvas):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self._held = []

        def showPage(self):
            self._held.append(dict(self.__dict__))
            self._startPage()

        def save(self):
            n = len(self._held)
            for k, state in enumerate(self._held):
                self.__dict__.update(state)
                running.draw(self, k + 1, n)
                super().showPage()
            super().save()

    return NumberedCanvas


def fmt(v, spec, unit="", none="n/a") -> str:
    """v formatted with its unit; `none` for a missing or non-finite value (never a
    number the solver did not reach)."""
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)):
        return none
    if not math.isfinite(v):
        return none
    return f"{v:{spec}}" + (f" {unit}" if unit else "")
