"""Strap loads in the results document and DIR/straps.csv (docs/reference.md, "straps").

    state_straps(problem, solved) -> list      one state's `straps`: every strap of the file
    strap_summary(states, problem) -> list     the summary's `straps`: each one's maximum
    heaviest_strap(cases) -> dict | None       the study's most loaded strap
    straps_csv(states) -> str                  DIR/straps.csv

A strap is numbered by its place in the problem file's [[strap]] list, from 0 (the
loader's `strap[0]`), failed bags' straps included, so that a strap keeps its number in
every load case and in the ParaView files (report/vtk.py, `strap_index`).

What a state's strap carries:

- a strap a method solved (a flexible bag's, nlp and relax): its tension and its
  anchor's force on the body, as the method reports them;
- a failed bag's strap: 0 and [0, 0, 0] (the bag holds no gas: its straps carry nothing);
- any other (a rigid bag's strap, every strap under drainage, every strap of a state not
  reached): null, since the tension of a strap of a rigid bag is not defined by the
  model (the bag is part of the body).
"""

from __future__ import annotations

import csv
import io
import math

from eqsolve.results import as_state

#: DIR/straps.csv's columns
STRAPS_CSV_COLUMNS = ("heel_deg", "strap", "bag", "tension_N", "anchor_fx_N", "anchor_fy_N",
                      "anchor_fz_N")  # fmt: skip


def state_straps(problem, solved) -> list:
    """One state's `straps` in the results document: every strap of the problem file by
    number (module doc), from the method's own entries `solved` (a list of
    {"index", "bag", "tension_N", "anchor_force_N"}, or None)."""
    given = {int(s["index"]): s for s in (solved or [])}
    out = []
    for number, strap, failed in problem.numbered_straps():
        entry = given.get(number)
        if failed:
            tension, force = 0.0, [0.0, 0.0, 0.0]
        elif entry is not None:
            tension, force = entry.get("tension_N"), entry.get("anchor_force_N")
        else:
            tension, force = None, None
        out.append({"index": number, "bag": strap.bag, "tension_N": tension,
                    "anchor_force_N": None if force is None else [float(v) for v in force]})
    return out


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


#: anchors closer than this (m, body frame) are one attachment point
SAME_ANCHOR_M = 1e-3


def attachment_groups(problem) -> dict:
    """{strap number: the numbers of every strap anchored at the same body point (within
    SAME_ANCHOR_M), itself included}: the straps whose pulls one attachment carries."""
    straps = [(n, s.anchor) for n, s, _ in problem.numbered_straps()]
    return {n: tuple(m for m, b in straps
                     if math.dist(a, b) <= SAME_ANCHOR_M) for n, a in straps}  # fmt: skip


def strap_summary(states, problem=None) -> list:
    """The summary's `straps`: per strap (by number), over the converged states,

    max_tension_N, at_heel_deg   its largest tension and the heel of the state where it
                                 occurs (the lowest heel when several share it: a strap
                                 slack throughout is 0 at the lowest heel)
    anchor_force_at_max_N        its anchor force (body frame) in that state: the
                                 direction of the design load of its fitting
    max_anchor_force_N           the largest magnitude of the force on the body at its
                                 anchor point: the sum of the anchor forces of every
                                 strap anchored there (attachment_groups; without
                                 `problem`, or for a strap with an anchor of its own,
                                 its own pull, whose magnitude is its tension)

    all null when no converged state gives the strap a tension (drainage, rigid bags).
    """
    out = {}
    groups = attachment_groups(problem) if problem is not None else {}
    for state in map(as_state, states):
        forces = {s.index: s.anchor_force_N for s in state.straps}
        for s in state.straps:
            if s.index not in out:
                out[s.index] = {"index": s.index, "bag": s.bag, "max_tension_N": None,
                                "at_heel_deg": None, "anchor_force_at_max_N": None,
                                "max_anchor_force_N": None}
            if not state.converged or not _finite(s.tension_N) or not _finite(state.heel_deg):
                continue
            row = out[s.index]
            best = row["max_tension_N"]
            heel = float(state.heel_deg)
            force = s.anchor_force_N
            if best is None or s.tension_N > best or (s.tension_N == best
                                                      and heel < row["at_heel_deg"]):
                row["max_tension_N"], row["at_heel_deg"] = float(s.tension_N), heel
                row["anchor_force_at_max_N"] = None if force is None else [
                    float(v) for v in force]
            shared = [forces.get(k) for k in groups.get(s.index, (s.index,))]
            if any(f is None or not all(_finite(v) for v in f) for f in shared):
                continue
            size = math.sqrt(sum(sum(float(f[a]) for f in shared) ** 2 for a in range(3)))
            if row["max_anchor_force_N"] is None or size > row["max_anchor_force_N"]:
                row["max_anchor_force_N"] = size
    return [out[i] for i in sorted(out)]


def heaviest_strap(cases) -> dict | None:
    """{"case", "index", "bag", "max_tension_N", "at_heel_deg"} of the largest strap
    tension over the cases [(case id, summary)], the first case on a tie; None when no
    case has a strap tension (drainage, no straps)."""
    best = None
    for case_id, summary in cases:
        for s in (summary or {}).get("straps") or []:
            t = s.get("max_tension_N")
            if _finite(t) and (best is None or t > best["max_tension_N"]):
                best = {"case": case_id, "index": s.get("index"), "bag": s.get("bag"),
                        "max_tension_N": float(t), "at_heel_deg": s.get("at_heel_deg")}
    return best


def _cell(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v) if isinstance(v, float) else str(v)


def straps_csv(states) -> str:
    """DIR/straps.csv text: one row per state (ascending heel, as the document lists them)
    and strap (by number); an empty cell where the document holds null. A free-heel
    state's heel is the attitude found (empty when none was: a capsize); curve.csv's
    heel_free column tells which state that is."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(STRAPS_CSV_COLUMNS)
    for state in map(as_state, states):
        for s in state.straps:
            force = list(s.anchor_force_N) if s.anchor_force_N is not None else [None] * 3
            w.writerow([_cell(v) for v in (state.heel_deg, s.index, s.bag, s.tension_N,
                                           *force)])
    return buf.getvalue()
