"""report.pdf (docs/report.md): its pages, the text of each section, where the text stands.

The PDF is read back by eqsolve.report.pdf.text (itself checked first against a page
drawn at known positions, and against poppler's pdftotext where it is installed), so the
checks are on what the pages draw: the headings and values of each section, the units of
every limit, the criteria set's name once, every run of text inside the page's margins
(a long settings line wraps), the rigid-bag column when compared, the page of states
without an answer when one failed. Documents come from drainage runs of the two-sphere
barge (a fraction of a second) and are given by hand the fields other parts of eqsolve
add (heeling levers, strap loads, the equilibrium GM, each criterion's reference angle),
so that each section is checked with and without them.
"""

from __future__ import annotations

import copy
import io
import re
import shutil
import subprocess

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from reportlab.lib.pagesizes import A4
from reportlab.pdfbase.pdfmetrics import stringWidth
from reportlab.pdfgen import canvas

from eqsolve.errors import InputError
from eqsolve.methods.registry import solve_curve
from eqsolve.report.criteria import DEFAULT_SET, evaluate, load_criteria
from eqsolve.report.document import build_document
from eqsolve.report.pdf import page_count, report_pages, report_pdf, sections
from eqsolve.report.pdf.criteria import kind_unit
from eqsolve.report.pdf.layout import MARGIN_X
from eqsolve.report.pdf.text import page_runs
from eqsolve.studies.comparison import rigid_document

HEELS = [-30.0, -20.0, -10.0, 0.0, 5.0, 10.0, 20.0, 30.0, 35.0, 40.0, 50.0, 60.0]
FAILURE = "IPOPT: Maximum_Iterations_Exceeded"


#: the tests that draw the real GZ figure; the others place a small stand-in (drawing
#: and encoding the figure is most of a report's time, and they read only the text)
REAL_FIGURE = {"test_the_pages_of_a_full_report", "test_the_reader_agrees_with_pdftotext",
               "test_every_run_of_text_is_inside_the_margins"}


@pytest.fixture(autouse=True)
def small_figure(request, monkeypatch):
    if request.function.__name__ in REAL_FIGURE:
        return

    def stand_in(result, comparison=None, problem=None):
        fig = Figure(figsize=(2.0, 1.5), dpi=40)
        FigureCanvasAgg(fig)
        return fig

    monkeypatch.setattr(sections, "curve_figure", stand_in)


@pytest.fixture(scope="module")
def plain(barge):
    """The barge's drainage document as build_document makes it, with the default
    criteria evaluated as a run does."""
    curve = solve_curve(barge, HEELS, "drainage", {})
    doc = build_document(barge, "drainage", curve, {"rigid": True, "heel_spec": "list"})
    doc["summary"]["criteria"] = evaluate(load_criteria(DEFAULT_SET), doc)
    return doc


def rich(doc):
    """`doc` with the fields the other sections read, set by hand: a refined maximum
    beside the sampled one, the GM at the equilibrium heel, each criterion's reference
    angle, two heeling levers and three straps."""
    doc = copy.deepcopy(doc)
    s = doc["summary"]
    s["max_gz_sampled_m"] = s["max_gz_m"]
    s["max_gz_m"] = s["max_gz_m"] + 0.0021
    s["gm_equilibrium_m"] = 0.4321
    for r in s["criteria"]["results"]:
        r["reference_deg"] = 0.0
    s["heeling_levers"] = [
        {"name": "wind", "first_intercept_deg": 4.25, "second_intercept_deg": 47.5,
         "residual_area_m_rad": 0.04321},
        {"name": "crowding", "first_intercept_deg": 7.75, "second_intercept_deg": None,
         "residual_area_m_rad": None}]  # fmt: skip
    s["straps"] = [{"index": 0, "bag": "port", "max_tension_N": 120.5, "at_heel_deg": 20.0},
                   {"index": 1, "bag": "port", "max_tension_N": 310.25, "at_heel_deg": 35.0},
                   {"index": 2, "bag": "starboard", "max_tension_N": 95.0,
                    "at_heel_deg": -10.0}]  # fmt: skip
    return doc


def with_failed_state(doc, heel=35.0, failure=FAILURE):
    doc = copy.deepcopy(doc)
    for st in doc["states"]:
        if st["heel_deg"] == heel:
            for k in ("righting_moment_Nm", "gz_m", "trim_deg", "pitch_deg", "cg_height_m"):
                st[k] = None
            st["converged"] = False
            st["failure"] = failure
    return doc


def all_text(data) -> str:
    return "\n".join(p.text for p in page_runs(data))


def pdf_page_objects(data: bytes) -> int:
    """The page count from the PDF's own /Type /Page objects (not the text reader)."""
    return len(re.findall(rb"/Type\s*/Page[^s]", data))


def page_of(pages, heading) -> int:
    """The index of the page a line equal to `heading` is on."""
    found = [k for k, p in enumerate(pages) if heading in p.lines()]
    assert len(found) == 1, (heading, found)
    return found[0]


# --------------------------------------------------------------------------- the reader


def test_the_reader_gives_what_a_page_drew_and_where():
    """Strings drawn at known points in known fonts come back with their text, and a box
    from the point to the point plus the font's width of the string."""
    buf = io.BytesIO()
    c = canvas.Canvas(buf, pagesize=A4, pageCompression=1, invariant=1)
    c.setFont("Helvetica", 10)
    c.drawString(100, 700, "GZ 0.1234 m at 30° (m³)")
    c.saveState()
    c.translate(50, 20)
    c.setFont("Courier", 8)
    c.drawString(10, 30, "--heel 0:5:90")
    c.restoreState()
    c.setFont("Helvetica-Bold", 12)
    c.drawRightString(500, 400, "≥ 0.055 m rad")
    t = c.beginText(100, 300)
    t.setFont("Helvetica", 10)
    t.setWordSpace(2.0)  # as reportlab fits a line: each of the 3 spaces 2 pt wider
    t.textLine("a b c d")
    c.drawText(t)
    c.showPage()
    c.drawString(72, 72, "second page")
    c.save()
    pages = page_runs(buf.getvalue())
    assert len(pages) == 2 and pages[0].box == pytest.approx((0, 0, A4[0], A4[1]))
    first = {r.text: r for r in pages[0].runs}
    r = first["GZ 0.1234 m at 30° (m³)"]
    assert (r.x0, r.y0, r.font, r.size) == (pytest.approx(100), pytest.approx(700),
                                            "Helvetica", 10)  # fmt: skip
    assert r.x1 - r.x0 == pytest.approx(stringWidth(r.text, "Helvetica", 10))
    r = first["--heel 0:5:90"]
    assert (r.x0, r.y0, r.font) == (pytest.approx(60), pytest.approx(50), "Courier")
    assert "≥ 0.055 m rad" in pages[0].lines()  # a Symbol glyph joined with its line
    assert max(r.x1 for r in pages[0].runs if r.y0 == pytest.approx(400)) == pytest.approx(500)
    r = first["a b c d"]
    assert r.x1 - r.x0 == pytest.approx(stringWidth("a b c d", "Helvetica", 10) + 3 * 2.0)
    assert pages[1].lines() == ["second page"]


@pytest.mark.skipif(shutil.which("pdftotext") is None, reason="poppler's pdftotext absent")
def test_the_reader_agrees_with_pdftotext(plain, tmp_path):
    data = report_pdf(rich(with_failed_state(plain)))
    path = tmp_path / "report.pdf"
    path.write_bytes(data)
    theirs = subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True,
                            check=True, text=True).stdout.split("\f")  # fmt: skip
    ours = page_runs(data)
    assert len([p for p in theirs if p.strip()]) == len(ours)
    for mine, other in zip(ours, theirs):
        words = lambda s: re.findall(r"[A-Za-z0-9.+-]{3,}", s)  # noqa: E731
        assert sorted(words(mine.text)) == sorted(words(other))


# --------------------------------------------------------------------------- pages


def test_the_pages_of_a_full_report(plain):
    """Run, figure, states, summary with criteria, levers and straps, and the page of
    states without an answer: each starts its page, and every page is numbered."""
    doc = rich(with_failed_state(plain))
    data = report_pdf(doc, command_line=["eqsolve", "barge.toml", "--report"])
    assert data.startswith(b"%PDF")
    pages = page_runs(data)
    n = len(pages)
    assert n == pdf_page_objects(data) == page_count(doc)
    assert [page_of(pages, h) for h in ("Run", "Righting lever curve", "States",
                                        "Stability summary")] == [0, 1, 2, 3]  # fmt: skip
    assert page_of(pages, "States without an answer") == n - 1
    for h in ("Load condition", "Bags"):
        assert page_of(pages, h) == 0
    for h in ("Both sides, from the equilibrium heel", "Criteria: imo-2008-is-2.2",
              "Heeling levers", "Strap loads"):
        assert page_of(pages, h) >= 3
    assert b"/Subtype /Image" in data  # the figure is on its page as an image
    for k, p in enumerate(pages):
        assert f"page {k + 1} of {n}" in p.lines()
        assert "eqsolve report: barge with two sphere bags" in p.lines()


def test_every_run_of_text_is_inside_the_margins(plain):
    """A long solver-settings line and a long command line (one token longer than the
    page is wide) wrap: no text beyond the margins, on any page, and none of it lost.
    The table of states has all its columns (nlp's verdicts, the rigid curve's)."""
    doc = rich(with_failed_state(plain))
    for st in doc["states"]:
        st["stable"], st["min_curvature"] = st["converged"] or None, -1.234567e-5
    doc["comparison"] = {"states": copy.deepcopy(doc["states"]), "summary": doc["summary"]}
    long_value = " ".join(f"option_{k}=value_{k}" for k in range(60))
    doc["settings"]["extra_options"] = long_value
    token = "results/" + "x" * 240
    line = "eqsolve barge.toml --method drainage --out " + token + " --report" * 20
    data = report_pdf(doc, command_line=line)
    pages = page_runs(data)
    x0, x1 = MARGIN_X - 0.5, A4[0] - MARGIN_X + 0.5
    for p in pages:
        for r in p.runs:
            assert x0 <= r.x0 and r.x1 <= x1, (r.text, r.x0, r.x1)
            assert 0.0 <= r.y0 and r.y1 <= A4[1]
    flat = re.sub(r"\s+", "", pages[0].text)
    assert re.sub(r"\s+", "", long_value) in flat
    assert re.sub(r"\s+", "", line) in flat
    settings_lines = [ln for ln in pages[0].lines() if "option_" in ln]
    assert len(settings_lines) >= 5  # wrapped, not one line running off the page
    assert {"stable", "curvature", "rigid GZ (m)"} <= set(all_text(data).splitlines())


def test_title_author_revision_when_given(plain):
    data = report_pdf(plain, title="Flotation substantiation: AC313 model", author="J. Smith",
                      revision="C.2")
    pages = page_runs(data)
    first = pages[0].lines()
    assert first[first.index("author") + 1] == "J. Smith"
    assert first[first.index("revision") + 1] == "C.2"
    assert "Flotation substantiation: AC313 model" in first
    for p in pages:  # the running header carries the title and the revision
        assert "Flotation substantiation: AC313 model: barge with two sphere bags" in p.lines()
        assert "revision C.2" in p.lines()
    bare = page_runs(report_pdf(plain))[0].lines()
    assert "author" not in bare and "revision" not in bare
    assert not any("revision" in ln for p in page_runs(report_pdf(plain)) for ln in p.lines())
    with pytest.raises(InputError) as e:
        report_pdf(plain, title=3)
    assert e.value.field == "title"
    # text is text, never markup: what a user types prints as typed
    first = page_runs(report_pdf(plain, title="GZ <b>A</b> & <i>", author="x"))[0].lines()
    assert "GZ <b>A</b> & <i>" in first


def test_a_date_is_printed_only_when_the_document_has_one(plain):
    assert "date of the run" not in all_text(report_pdf(plain))
    doc = copy.deepcopy(plain)
    doc["date"] = "2026-12-25T14:00:00Z"
    pages = page_runs(report_pdf(doc))
    for p in pages:
        assert "2026-12-25T14:00:00Z" in p.lines()


def test_same_document_same_bytes(plain):
    doc = rich(plain)
    assert report_pdf(doc) == report_pdf(doc)


def test_a_long_table_of_states_runs_over_pages_with_its_header(plain):
    doc = copy.deepcopy(plain)
    st = doc["states"][3]
    doc["states"] = [{**st, "heel_deg": -90.0 + 0.5 * k} for k in range(181)]
    pages = page_runs(report_pdf(doc))
    state_pages = [p for p in pages if "heel (deg)" in p.lines()]
    assert len(state_pages) >= 3  # 181 rows do not fit on two pages
    heels = [ln for p in state_pages for ln in p.lines() if re.fullmatch(r"-?\d+\.\d\d", ln)]
    assert heels == [f"{-90.0 + 0.5 * k:.2f}" for k in range(181)]


# --------------------------------------------------------------------------- states


def state_rows(pages, ncols):
    """The state table's rows: the cells after the header, ncols a row, while the first
    cell is a heel."""
    rows = []
    for p in pages:
        lines = p.lines()
        if "heel (deg)" not in lines or "States" not in lines and rows == []:
            continue
        i = lines.index("heel (deg)") + ncols
        while i + ncols <= len(lines) and re.fullmatch(r"-?\d+\.\d\d", lines[i]):
            rows.append(lines[i: i + ncols])
            i += ncols
    return rows


def test_the_rigid_column_is_the_comparison_at_the_same_heel(barge, plain):
    """The comparison's M and GZ beside the run's at each heel. A rigid curve at every
    other heel (its GZ scaled by 1.5) tells which value each column reads: a heel the
    comparison lacks shows '-'."""
    comp = rigid_document(barge, HEELS)
    comp = {"states": comp["states"][::2], "summary": comp["summary"]}
    for s in comp["states"]:
        s["gz_m"] *= 1.5
        s["righting_moment_Nm"] *= 1.5
    header = ["heel (deg)", "M (N m)", "GZ (m)", "trim (deg)", "pitch (deg)", "converged",
              "rigid M (N m)", "rigid GZ (m)"]
    pages = page_runs(report_pdf(plain, comparison=comp))
    lines = pages[page_of(pages, "States")].lines()
    start = lines.index("heel (deg)")
    assert lines[start: start + len(header)] == header
    rows = state_rows(pages, len(header))
    assert len(rows) == len(HEELS)
    by_heel = {s["heel_deg"]: s for s in comp["states"]}
    for row, st in zip(rows, plain["states"]):
        assert row[0] == f"{st['heel_deg']:.2f}" and row[2] == f"{st['gz_m']:.5f}"
        twin = by_heel.get(st["heel_deg"])
        if twin is None:
            assert row[6:] == ["-", "-"]
        else:
            assert row[6:] == [f"{twin['righting_moment_Nm']:.4f}", f"{twin['gz_m']:.5f}"]
    summary = pages[page_of(pages, "Stability summary")].lines()
    assert "rigid bags (drainage)" in summary
    assert not any("rigid" in ln for ln in page_runs(report_pdf(plain))[2].lines())


def test_a_failed_state_has_its_page_with_the_reason(plain):
    doc = with_failed_state(plain, 35.0)
    pages = page_runs(report_pdf(doc))
    last = pages[page_of(pages, "States without an answer")]
    lines = last.lines()
    assert "35 deg" in lines and "did not converge" in lines and FAILURE in lines
    rows = state_rows(pages, 6)
    assert [r for r in rows if r[0] == "35.00"] == [["35.00", "-", "-", "-", "-", "no *"]]
    assert len(page_runs(report_pdf(plain))) == len(pages) - 1  # no such page otherwise
    assert "States without an answer" not in all_text(report_pdf(plain))


def test_converged_states_without_a_verdict_are_listed_when_the_method_checks(plain):
    """nlp checks every converged state; one it did not check (stable null) is listed,
    the others are not. A method that checks none (drainage) lists none."""
    doc = copy.deepcopy(plain)
    for st in doc["states"]:
        st["stable"], st["min_curvature"] = True, 0.25
    doc["states"][4]["stable"] = doc["states"][4]["min_curvature"] = None
    doc["states"][4]["solver_status"] = "Solved_To_Acceptable_Level"
    pages = page_runs(report_pdf(doc))
    lines = pages[page_of(pages, "States without an answer")].lines()
    assert "5 deg" in lines and "no second-order verdict" in lines
    assert "the stability check was not made (solver status Solved_To_Acceptable_Level)" \
        in lines
    assert "10 deg" not in lines
    rows = state_rows(pages, 8)
    assert rows[4][6:] == ["-", "-"] and rows[5][6:] == ["yes", "0.25"]


# --------------------------------------------------------------------------- summary


def summary_value(lines, label, col=1):
    return lines[lines.index(label) + col]


def test_summary_gm_from_the_equilibrium_and_the_refined_maximum(plain):
    doc = rich(plain)
    s = doc["summary"]
    pages = page_runs(report_pdf(doc))
    lines = pages[page_of(pages, "Stability summary")].lines()
    e = s["equilibrium_heel_deg"]
    assert summary_value(lines, "GM, slope of GZ at the equilibrium heel") == \
        f"0.4321 m (at {e:.3f} deg)"
    assert summary_value(lines, "GM0, slope of GZ at 0 deg") == f"{s['gm0_m']:.4f} m"
    assert summary_value(lines, "max GZ (refined between states)") == \
        f"{s['max_gz_m']:.4f} m (sampled {s['max_gz_sampled_m']:.4f} m)"
    assert summary_value(lines, "reserve buoyancy of the bags") == \
        f"{100 * s['reserve_buoyancy']:.1f} %"
    assert summary_value(lines, "area 0-30 deg") == f"{s['area_0_30_m_rad']:.5f} m rad"


def older(doc):
    """`doc` as an older eqsolve wrote it: no equilibrium GM, no refined maximum, no
    levers, no straps, no reference angles."""
    doc = copy.deepcopy(doc)
    s = doc["summary"]
    for key in ("gm_equilibrium_m", "max_gz_sampled_m", "heeling_levers", "straps"):
        s.pop(key, None)
    for r in s["criteria"]["results"]:
        r.pop("reference_deg", None)
    for st in doc["states"]:
        st.pop("straps", None)
    return doc


def test_summary_of_a_document_without_the_new_fields(plain):
    """A document of an older eqsolve: the report says what the document holds and
    leaves the rest out."""
    plain = older(plain)
    pages = page_runs(report_pdf(plain))
    text = all_text(report_pdf(plain))
    lines = pages[page_of(pages, "Stability summary")].lines()
    assert "GM, slope of GZ at the equilibrium heel" not in lines
    assert summary_value(lines, "max GZ (sampled)") == f"{plain['summary']['max_gz_m']:.4f} m"
    for absent in ("Heeling levers", "Strap loads", "measured from", "sampled "):
        assert absent not in text


def test_heeling_levers_and_strap_loads(plain):
    pages = page_runs(report_pdf(rich(plain)))
    text = [ln for p in pages for ln in p.lines()]
    i = text.index("Heeling levers")
    assert text[i + 1: i + 5] == ["lever", "first intercept", "second intercept",
                                  "residual area"]
    assert text[i + 5: i + 13] == ["wind", "4.25 deg", "47.50 deg", "0.04321 m rad",
                                   "crowding", "7.75 deg", "not reached", "n/a"]
    i = text.index("Strap loads")
    rows = text[i + 5: i + 5 + 3 * 5 - 2]  # the heaviest row has 5 cells, the others 4
    assert rows == ["1", "port", "310.2 N", "35.00 deg", "heaviest",
                    "0", "port", "120.5 N", "20.00 deg",
                    "2", "starboard", "95.0 N", "-10.00 deg"]


def test_a_free_heel_state_gives_its_openings_freeboard(plain):
    doc = copy.deepcopy(plain)
    st = doc["states"][4]
    doc["states"] = [{**st, "heel_free": True, "heel_deg": 7.8234,
                      "openings": [{"name": "door", "freeboard_m": 0.12345},
                                   {"name": "hatch", "freeboard_m": -0.0102}]}]
    lines = all_text(report_pdf(doc)).splitlines()
    i = lines.index("Openings' freeboard at the floating attitude (free heel, 7.823 deg)")
    assert lines[i + 3: i + 7] == ["door", "0.1235 m", "hatch", "-0.0102 m"]


# --------------------------------------------------------------------------- criteria


def criteria_lines(data):
    return [ln for p in page_runs(data) for ln in p.lines()]


def row_cells(data, first):
    """The first line of every cell of the table row whose first cell starts with
    `first`: the runs on its baseline, left to right, runs drawn end to end joined."""
    for p in page_runs(data):
        start = next((r for r in p.runs if r.text.startswith(first)), None)
        if start is None:
            continue
        on_line = sorted((r for r in p.runs if abs(r.y0 - start.y0) < 0.5), key=lambda r: r.x0)
        cells, last = [], None
        for r in on_line:
            if last is not None and abs(r.x0 - last.x1) < 1.0:
                cells[-1] += r.text
            else:
                cells.append(r.text)
            last = r
        return cells
    raise AssertionError(f"no row starts with {first!r}")


def test_criteria_limits_carry_their_units_and_the_set_is_named_once(plain):
    """Each limit prints its comparison and unit; the margin is value - limit for >=
    (area_0_30: the area minus 0.055 m rad)."""
    doc = rich(plain)
    data = report_pdf(doc)
    text = criteria_lines(data)
    assert sum(ln.count("imo-2008-is-2.2") for ln in text) == 1
    assert "Criteria: imo-2008-is-2.2" in text
    assert not any("criteria: criteria" in ln.lower() for ln in text)
    cset = load_criteria(DEFAULT_SET)
    spec = {"m rad": ".4f", "m": ".3f", "deg": ".2f"}
    results = {r["name"]: r for r in doc["summary"]["criteria"]["results"]}
    for c in cset.criteria:
        unit = kind_unit(c.kind)
        assert unit in ("m rad", "m", "deg")
        r = results[c.name]
        cells = row_cells(data, f"{c.name}: ")
        assert cells[1:] == [f"{r['value']:{spec[unit]}} {unit}",
                             f"≥ {c.limit:{spec[unit]}} {unit}",
                             f"{r['value'] - c.limit:+{spec[unit]}} {unit}",
                             "PASS" if r["pass"] else "FAIL",
                             "0.00 deg"]  # the reference angle  # fmt: skip
        assert cells[0] == f"{c.name}: {c.description}"[: len(cells[0])]
    assert "measured from" in text


def test_criteria_of_another_set_ratio_range_and_freeboard(plain):
    """reserve_buoyancy is a ratio; a range of positive stability is in deg; an opening's
    freeboard is in m of freeboard; a criterion whose set cannot be read again says its
    unit was not recorded rather than guess one."""
    doc = copy.deepcopy(plain)
    doc["summary"]["criteria"] = evaluate(load_criteria("rotorcraft-example"), doc)
    data = report_pdf(doc)
    assert "Criteria: rotorcraft-example" in criteria_lines(data)
    rb = doc["summary"]["criteria"]["results"][0]
    assert row_cells(data, "reserve_buoyancy: ")[1:4] == [
        f"{rb['value']:.3f} (ratio)", "≥ 0.600 (ratio)", f"{rb['value'] - 0.6:+.3f} (ratio)"]
    assert row_cells(data, "positive_range: ")[2] == "≥ 30.00 deg"
    assert kind_unit("opening_freeboard") == "m of freeboard"
    doc["summary"]["criteria"] = {"set": "gone/criteria.toml", "results": [
        {"name": "door", "value": 0.12, "limit": 0.05, "pass": True, "kind": "opening_freeboard",
         "comparison": ">="},
        {"name": "mystery", "value": 1.0, "limit": 2.0, "pass": False}]}  # fmt: skip
    data = report_pdf(doc)
    assert row_cells(data, "door") == ["door", "0.120 m", "≥ 0.050 m of freeboard",
                                       "+0.070 m", "PASS"]
    assert row_cells(data, "mystery") == ["mystery", "1", "2 (unit not recorded)", "n/a",
                                          "FAIL"]


def test_the_ship_criteria_when_no_set_was_evaluated(plain):
    doc = copy.deepcopy(plain)
    del doc["summary"]["criteria"]
    data = report_pdf(doc)
    assert "Criteria: IMO 2008 IS Code, Part A 2.2 (ship criteria, reference only)" \
        in criteria_lines(data)
    cells = row_cells(data, "gm0: ")
    assert cells[1:] == [f"{plain['summary']['gm0_m']:.3f} m", "≥ 0.150 m", "PASS"]


def test_report_pages_are_the_pages_text(plain):
    texts = report_pages(plain, command_line="eqsolve --report")
    assert len(texts) == page_count(plain, command_line="eqsolve --report")
    assert "eqsolve --report" in texts[0].splitlines()


def test_rigid_bags_strap_loads_say_why_instead_of_a_table_of_na(plain):
    """Drainage's rigid bags carry no defined strap tension: one sentence, no n/a rows."""
    doc = copy.deepcopy(plain)
    doc["summary"]["straps"] = [{"index": i, "bag": "port", "max_tension_N": None,
                                 "at_heel_deg": None} for i in range(4)]
    text = [ln for p in page_runs(report_pdf(doc)) for ln in p.lines()]
    i = text.index("Strap loads")
    assert "max tension" not in text[i:]
    assert any("carry no computed tension" in ln for ln in text[i:i + 3])
