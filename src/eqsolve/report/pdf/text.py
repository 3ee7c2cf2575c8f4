"""The text of a PDF this package writes, read back page by page with where it stands.

    page_texts(data) -> [str]            each page's text, one line per text line drawn
    page_runs(data) -> [Page]            each page's box and its text runs (Run: the
                                         string, its font, size and bounding box, pt)

What report.pdf says is checked by reading what it draws rather than by trusting the
layout: a text run outside the page box is a clipped line. The reader is small because it
reads only what reportlab writes: classic cross-reference objects, content streams plain
or Flate/ASCII85 coded, Type 1 standard fonts (their encodings through reportlab's own
codecs), text placed by Tm/Td/T* (with Tw/Tc spacing) under translations and scalings of
cm. It is not a general PDF parser.
"""

from __future__ import annotations

import base64
import re
import zlib
from dataclasses import dataclass

from reportlab.pdfbase import pdfmetrics
from reportlab.pdfbase.rl_codecs import RL_Codecs

RL_Codecs.register()  # the "winansi", "symbol" and "zapfdingbats" codecs of the fonts

_OBJ = re.compile(rb"(\d+)\s+0\s+obj\b(.*?)\bendobj", re.S)
_STREAM = re.compile(rb"stream\r?\n(.*?)\r?\n?endstream", re.S)
_TOKEN = re.compile(rb"\s*(?:(%[^\r\n]*)|(\()|(<<|>>|\[|\]|<[0-9A-Fa-f\s]*>)|(/[^\s/\[\]()<>{}%]*)"
                    rb"|([-+]?(?:\d+\.?\d*|\.\d+))|([^\s/\[\]()<>{}%]+))")
_ENCODINGS = {"Symbol": "symbol", "ZapfDingbats": "zapfdingbats"}


@dataclass(frozen=True)
class Run:
    """One string shown: its text and font, and its box in page coordinates (pt)."""

    text: str
    font: str
    size: float
    x0: float
    y0: float
    x1: float
    y1: float


@dataclass(frozen=True)
class Page:
    box: tuple  # the MediaBox (x0, y0, x1, y1), pt
    runs: tuple  # Run, in drawing order

    def lines(self) -> list:
        """The runs joined into lines: runs drawn one after the other on one baseline
        are one line (a paragraph's line in several fonts)."""
        out, last = [], None
        for r in self.runs:
            if last is not None and abs(r.y0 - last.y0) < 0.5 and abs(r.x0 - last.x1) < 1.0:
                out[-1] += r.text
            else:
                out.append(r.text)
            last = r
        return out

    @property
    def text(self) -> str:
        return "\n".join(self.lines())


def _objects(data: bytes) -> dict:
    return {int(m.group(1)): m.group(2) for m in _OBJ.finditer(data)}


def _ref(body: bytes, key: bytes):
    m = re.search(rb"/" + key + rb"\s+(\d+)\s+0\s+R", body)
    return None if m is None else int(m.group(1))


def _stream(body: bytes) -> bytes:
    m = _STREAM.search(body)
    if m is None:
        return b""
    raw = m.group(1)
    head = body[: m.start()]
    filters = re.findall(rb"/(ASCII85Decode|FlateDecode)", head)
    for f in filters:
        if f == b"ASCII85Decode":
            raw = base64.a85decode(raw.strip().removesuffix(b"~>"), adobe=False)
        else:
            raw = zlib.decompress(raw)
    return raw


def _string(data: bytes, i: int):
    """The literal string starting after the '(' at data[i-1]: (bytes, index after it)."""
    out, depth = bytearray(), 1
    while i < len(data):
        c = data[i]
        if c == 0x5C:  # backslash
            n = data[i + 1 : i + 2]
            if n and n in b"01234567":
                m = re.match(rb"[0-7]{1,3}", data[i + 1 : i + 4])
                out.append(int(m.group(0), 8) & 0xFF)
                i += 1 + len(m.group(0))
                continue
            out += {b"n": b"\n", b"r": b"\r", b"t": b"\t", b"b": b"\b", b"f": b"\f"}.get(n, n)
            i += 2
            continue
        if c == 0x28:
            depth += 1
        elif c == 0x29:
            depth -= 1
            if depth == 0:
                return bytes(out), i + 1
        out.append(c)
        i += 1
    return bytes(out), i


def _tokens(data: bytes):
    """(kind, value) of a content stream: 'str' bytes, 'num' float, 'name', 'op', '[' ']'."""
    i = 0
    while i < len(data):
        m = _TOKEN.match(data, i)
        if m is None or m.end() == i:
            i += 1
            continue
        i = m.end()
        if m.group(1):
            continue
        if m.group(2):
            s, i = _string(data, i)
            yield "str", s
        elif m.group(3):
            t = m.group(3)
            if t in (b"[", b"]"):
                yield t.decode(), None
            elif t.startswith(b"<") and t not in (b"<<", b">>"):
                yield "str", bytes.fromhex(t[1:-1].decode())
        elif m.group(4):
            yield "name", m.group(4)[1:].decode("latin-1")
        elif m.group(5):
            yield "num", float(m.group(5))
        elif m.group(6):
            yield "op", m.group(6).decode("latin-1")


def _mul(a, b):
    """The affine product a then b, each (a, b, c, d, e, f) as PDF writes matrices."""
    return (a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3],
            a[2] * b[0] + a[3] * b[2], a[2] * b[1] + a[3] * b[3],
            a[4] * b[0] + a[5] * b[2] + b[4], a[4] * b[1] + a[5] * b[3] + b[5])  # fmt: skip


def _runs(content: bytes, fonts: dict) -> list:
    ident = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    ctm, stack, runs, operands = ident, [], [], []
    tm = tlm = ident
    font, size, leading = "Helvetica", 12.0, 0.0
    word_spacing = char_spacing = 0.0  # Tw, Tc: what a space, every glyph, adds (text units)

    def show(raw: bytes):
        nonlocal tm
        base = fonts.get(font, font)
        text = raw.decode(_ENCODINGS.get(base, "winansi"), errors="replace")
        if base in _KNOWN:
            width = pdfmetrics.stringWidth(text, base, size)
        else:  # not a font reportlab writes for the report: a rough width
            width = 0.5 * size * len(text)
        # reportlab fits a line to its width by the spacing of its words (Tw)
        width += word_spacing * raw.count(b" ") + char_spacing * len(raw)
        m = _mul(tm, ctm)
        x0, y0 = m[4], m[5]
        x1 = x0 + width * m[0]
        top = y0 + size * m[3] * 0.75  # the cap height of the standard fonts, about
        runs.append(Run(text, base, size * m[3], min(x0, x1), min(y0, top), max(x0, x1),
                        max(y0, top)))  # fmt: skip
        tm = _mul((1.0, 0.0, 0.0, 1.0, width, 0.0), tm)

    def next_line(tx, ty):
        nonlocal tm, tlm
        tlm = _mul((1.0, 0.0, 0.0, 1.0, tx, ty), tlm)
        tm = tlm

    array = None
    for kind, value in _tokens(content):
        if kind == "[":
            array = []
            continue
        if kind == "]":
            operands.append(array or [])
            array = None
            continue
        if array is not None:
            array.append(value)
            continue
        if kind != "op":
            operands.append(value)
            continue
        op, args = value, operands
        operands = []
        nums = [a for a in args if isinstance(a, float)]
        if op == "q":
            stack.append(ctm)
        elif op == "Q":
            ctm = stack.pop() if stack else ident
        elif op == "cm" and len(nums) == 6:
            ctm = _mul(tuple(nums), ctm)
        elif op == "BT":
            tm = tlm = ident
        elif op == "Tm" and len(nums) == 6:
            tm = tlm = tuple(nums)
        elif op == "Td" and len(nums) == 2:
            next_line(*nums)
        elif op == "TD" and len(nums) == 2:
            leading = -nums[1]
            next_line(*nums)
        elif op == "TL" and nums:
            leading = nums[0]
        elif op == "Tw" and nums:
            word_spacing = nums[0]
        elif op == "Tc" and nums:
            char_spacing = nums[0]
        elif op == "T*":
            next_line(0.0, -leading)
        elif op == "Tf" and args:
            font = args[0] if isinstance(args[0], str) else font
            size = nums[-1] if nums else size
        elif op == "Tj" and args and isinstance(args[-1], bytes):
            show(args[-1])
        elif op == "'" and args and isinstance(args[-1], bytes):
            next_line(0.0, -leading)
            show(args[-1])
        elif op == "TJ" and args and isinstance(args[-1], list):
            for item in args[-1]:
                if isinstance(item, bytes):
                    show(item)
                elif isinstance(item, float):
                    tm = _mul((1.0, 0.0, 0.0, 1.0, -item / 1000.0 * size, 0.0), tm)
    return runs


_KNOWN = set(pdfmetrics.standardFonts)


def page_runs(data: bytes) -> list:
    """The pages of a PDF reportlab wrote, in order (module doc)."""
    objects = _objects(data)
    fonts = {}
    for body in objects.values():
        name = re.search(rb"/Name\s*/(\S+)", body)
        base = re.search(rb"/BaseFont\s*/([^\s/>]+)", body)
        if name and base and b"/Font" in body:
            fonts[name.group(1).decode()] = base.group(1).decode()
    root = _ref(data[data.rfind(b"trailer"):], b"Root")
    pages = _ref(objects.get(root, b""), b"Pages")
    out = []

    def walk(num):
        body = objects.get(num, b"")
        kids = re.search(rb"/Kids\s*\[([^\]]*)\]", body)
        if kids is not None and re.search(rb"/Type\s*/Pages\b", body):
            for k in re.findall(rb"(\d+)\s+0\s+R", kids.group(1)):
                walk(int(k))
            return
        box = re.search(rb"/MediaBox\s*\[([^\]]*)\]", body)
        content = _ref(body, b"Contents")
        runs = _runs(_stream(objects.get(content, b"")), fonts) if content else []
        out.append(Page(tuple(float(v) for v in box.group(1).split()) if box else (),
                        tuple(runs)))  # fmt: skip

    if pages is not None:
        walk(pages)
    return out


def page_texts(data: bytes) -> list:
    """Each page's text, one line per line drawn (module doc)."""
    return [p.text for p in page_runs(data)]
