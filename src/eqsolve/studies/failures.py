"""The failure study: the intact curve and each single-bag (and pair) failure, on the study engine.

    eqsolve study failures [PROBLEM] --heel SPEC --out DIR [--method M] [--pairs]

is a study whose only axis is `failed`: failure_study_cases gives its cases,
run_failure_study solves them with eqsolve.studies.grid (the same workers, resumability
and case directories) and writes, below DIR:

    DIR/cases/<case>/     each case's files; <case> is `intact` or the failed bags' names
                          joined by '+' (file order), e.g. `rear_port` or `front_port+rear_port`
    DIR/summary.csv       one row per case: case, failed_bags, the scalar summary fields,
    DIR/summary.json      lowest_opening, lowest_opening_freeboard_m, status; summary.json
                          also holds the verdict
    DIR/overlay.png       every case's GZ curve

The verdict names the worst case by this rule (VERDICT_RULE): for each case with
results, its weaker side is the side (positive or negative heel, measured from the
equilibrium heel) with the smaller range of positive stability, the smaller maximum GZ
breaking a tie; the worst case is the one whose weaker side has the smallest range,
then the smallest maximum GZ. A case with no equilibrium heel within the heels asked
ranks below every case that has one. A range the heels asked do not close (GZ still
positive at the last heel) counts as longer than any closed range. When a summary does
not carry the per-side figures, sides_from_curve computes them from the sampled curve
by the same definitions.
"""

from __future__ import annotations

import itertools
import math
import time
from pathlib import Path

from eqsolve.errors import InputError
from eqsolve.results import as_state, as_summary
from eqsolve.studies import grid
from eqsolve.studies.study_file import (
    Case,
    Study,
    load_base_problem,
    make_cases,
    parse_heel_value,
    resolve_method,
)

CMDLINE = "command line"
DEFAULT_HEELS = "-90:5:90"
DEFAULT_METHOD = "nlp"
VERDICT_RULE = (
    "the worst case is the one whose weaker side (positive or negative heel from the "
    "equilibrium heel; the side with the smaller range of positive stability, then the "
    "smaller maximum GZ) has the smallest range of positive stability, then the smallest "
    "maximum GZ; a case without an equilibrium heel within the heels asked ranks below "
    "every case with one; a range not closed within the heels asked counts as longer than "
    "any closed one"
)


def case_name(failed) -> str:
    """'intact', or the failed bags' names joined by '+'."""
    from eqsolve.report.files import safe_name

    name = "intact" if not failed else safe_name("+".join(failed))
    return "_" + name[1:] if name.startswith(".") else name


def failure_study_cases(problem, pairs=False) -> list:
    """Cases intact, each single bag failed, and with `pairs` each pair (file order)."""
    names = [b.name for b in problem.bags]
    combos = [[]] + [[n] for n in names]
    if pairs:
        combos += [list(p) for p in itertools.combinations(names, 2)]
    return [Case(case_name(c), {"failed": c}) for c in combos]


def failure_study(problem_path=None, heels=None, method=DEFAULT_METHOD, pairs=False,
                  settings=None) -> Study:  # fmt: skip
    """The failure study as a Study (see module doc). InputError for bad input.

    problem_path : a problem file, or None for the bundled model
    heels        : a SPEC string, a list of heels in degrees, or None (DEFAULT_HEELS)
    settings     : method settings ({name: value}), resolved by the method registry
    """
    path = None if problem_path is None else Path(problem_path).expanduser().resolve()
    if path is not None and not path.is_file():
        raise InputError(CMDLINE, "PROBLEM", f"no problem file {problem_path}")
    problem, problem_bytes, extra = load_base_problem(path, CMDLINE)
    if not problem.bags:
        raise InputError(problem.file or CMDLINE, "bag", "the problem has no bags: a failure "
                         "study needs at least one")  # fmt: skip
    try:
        method, resolved = resolve_method(CMDLINE, method, settings or {})
    except InputError as err:
        fld = "--method" if err.field == "method" else err.field
        raise InputError(CMDLINE, fld, err.message) from None
    spec, heel_list = parse_heel_value(CMDLINE, "--heel", DEFAULT_HEELS if heels is None
                                       else heels)  # fmt: skip
    cases = failure_study_cases(problem, pairs)
    cases = make_cases(CMDLINE, [c.parameters for c in cases], [c.case_id for c in cases])
    return Study(
        source=CMDLINE, name="failure study" + (" with pairs" if pairs else ""),
        problem=problem, problem_bytes=problem_bytes, extra_files=extra, method=method,
        settings=resolved, heels_deg=tuple(heel_list), heel_spec=spec, axes=("failed",),
        cases=tuple(cases), overlay=tuple(c.case_id for c in cases), kind="failures",
    )  # fmt: skip


def run_failure_study(problem_path, heels, method, out_dir, pairs=False, jobs=1,
                      scheduler=None, progress=None, settings=None) -> grid.StudyOutcome:
    """Solve the failure study (failure_study's arguments; out_dir, jobs, scheduler and
    progress as eqsolve.studies.grid.run_study) and write DIR (module doc)."""
    t0 = time.perf_counter()
    study = failure_study(problem_path, heels, method, pairs, settings)
    results = grid.run_cases(study, out_dir, jobs, scheduler, progress)
    out = Path(out_dir).expanduser()
    doc = grid.summary_document(study, results)
    for entry, r in zip(doc["cases"], results):
        entry["case"] = r.case_id
        entry["failed_bags"] = list(r.parameters.get("failed", []))
        entry["lowest_opening"] = lowest_opening(r)
    doc["verdict"] = verdict(results)
    grid.write_summary(study, out, results, doc, row=failure_row,
                       first=("case", "failed_bags"))  # fmt: skip
    return grid.StudyOutcome(out, results, doc, time.perf_counter() - t0)


def failure_row(study, r) -> dict:
    row = {"case": r.case_id, "failed_bags": "+".join(r.parameters.get("failed", []))}
    row.update(grid.flat_summary(r.summary))
    low = lowest_opening(r)
    row["lowest_opening"] = None if low is None else low["name"]
    row["lowest_opening_freeboard_m"] = None if low is None else low["freeboard_m"]
    row["status"] = r.status
    return row


def lowest_opening(r):
    """{"name", "freeboard_m"} of the opening lowest above the water at the equilibrium
    heel (each opening's freeboard linearly interpolated between the converged states
    around that heel), or None (no openings, no equilibrium heel, or not bracketed)."""
    eq = None if r.summary is None else as_summary(r.summary).equilibrium_heel_deg
    if eq is None:
        return None
    curve = [as_state(s) for s in r.curve]
    pts = sorted((s for s in curve if s.converged and s.openings), key=lambda s: s.heel_deg)
    below = [s for s in pts if s.heel_deg <= eq]
    above = [s for s in pts if s.heel_deg >= eq]
    if not below or not above:
        return None
    a, b = below[-1], above[0]
    t = 0.0 if b.heel_deg == a.heel_deg else (eq - a.heel_deg) / (b.heel_deg - a.heel_deg)
    fa = {o.name: o.freeboard_m for o in a.openings}
    fb = {o.name: o.freeboard_m for o in b.openings}
    best = None
    for name, va in fa.items():
        vb = fb.get(name)
        if va is None or vb is None:
            continue
        v = va + t * (vb - va)
        if best is None or v < best["freeboard_m"]:
            best = {"name": name, "freeboard_m": v}
    return best


def _weaker_side(summary):
    """(rank key, side name, range deg or None, max GZ m or None) of a case's weaker side."""
    inf = math.inf

    def key(rng, gz):
        return (inf if rng is None else rng, inf if gz is None else gz)

    if "equilibrium_heel_deg" in summary and summary.get("equilibrium_heel_deg") is None:
        return (0, -inf, -inf), None, None, None
    sides = summary.get("sides")
    if isinstance(sides, dict):
        cands = []
        for name in ("positive", "negative"):
            s = sides.get(name)
            if isinstance(s, dict):
                rng, gz = s.get("range_of_positive_stability_deg"), s.get("max_gz_m")
                cands.append((key(rng, gz), name, rng, gz))
        if cands:
            k, name, rng, gz = min(cands, key=lambda c: c[0])
            return (1, *k), name, rng, gz
    rng, gz = summary.get("angle_of_vanishing_stability_deg"), summary.get("max_gz_m")
    return (1, *key(rng, gz)), "positive", rng, gz


def sides_from_curve(curve) -> dict:
    """{"equilibrium_heel_deg", "sides": {"positive", "negative"}} from the sampled curve,
    for a summary that does not carry them: the equilibrium heel is the zero crossing of
    GZ with positive slope nearest 0 deg (linear interpolation); each side, from there,
    the restoring lever (GZ toward +heel, -GZ toward -heel), its sampled maximum, and the
    range to where it first falls to zero after that maximum (linear interpolation;
    None when the heels asked end first)."""
    states = [as_state(s) for s in curve]
    pts = sorted((s.heel_deg, s.gz_m) for s in states if s.converged and s.gz_m is not None)
    crossings = []
    for (h0, g0), (h1, g1) in zip(pts, pts[1:]):
        if g0 <= 0.0 < g1 or (g0 < 0.0 <= g1):
            crossings.append(h0 + (h1 - h0) * (-g0) / (g1 - g0))
    if not crossings:
        return {"equilibrium_heel_deg": None, "sides": None}
    eq = min(crossings, key=abs)
    sides = {}
    for name, sign in (("positive", 1.0), ("negative", -1.0)):
        arm = [(0.0, 0.0)] + sorted((sign * (h - eq), sign * g) for h, g in pts
                                    if sign * (h - eq) > 0.0)  # fmt: skip
        if len(arm) < 2:
            sides[name] = None
            continue
        i = max(range(len(arm)), key=lambda k: arm[k][1])
        rng = None
        for (a0, l0), (a1, l1) in zip(arm[i:], arm[i + 1:]):
            if l0 > 0.0 >= l1:
                rng = a0 + (a1 - a0) * l0 / (l0 - l1)
                break
        sides[name] = {"max_gz_m": arm[i][1], "range_of_positive_stability_deg": rng}
    return {"equilibrium_heel_deg": eq, "sides": sides}


def verdict(results) -> dict:
    """The worst case by VERDICT_RULE, the ranking (worst first), the unsolved cases."""
    ranked = []
    for r in results:
        if r.summary is None:
            continue
        summ = r.summary
        if "sides" not in summ:  # a summary without per-side figures: from the curve
            summ = {**summ, **sides_from_curve(r.curve)}
        k, side, rng, gz = _weaker_side(summ)
        ranked.append((k, {"case": r.case_id, "weaker_side": side,
                           "range_of_positive_stability_deg": rng, "max_gz_m": gz,
                           "status": r.status}))  # fmt: skip
    ranked.sort(key=lambda x: x[0])
    ranking = [entry for _, entry in ranked]
    return {
        "worst_case": ranking[0]["case"] if ranking else None,
        "rule": VERDICT_RULE,
        "ranking": ranking,
        "unsolved": [{"case": r.case_id, "status": r.status} for r in results
                     if r.summary is None],
    }  # fmt: skip


OPEN = "open"  # a range of positive stability the heels asked do not close


def format_failures(outcome) -> str:
    """The standard output of the failure study: per case the equilibrium heel and both
    sides (maximum restoring GZ, range of positive stability), measured from that heel,
    the side the verdict judges weaker, states converged and status; the counts and the
    worst case with its weaker side. outcome: grid.StudyOutcome of run_failure_study."""
    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    ranking = {e["case"]: e for e in (outcome.summary.get("verdict") or {}).get("ranking", [])}
    width = max([4] + [len(r.case_id) for r in outcome.results])
    lines = [f"{'':<{width}} {'':>9} {'positive side':^19} {'negative side':^19}",
             f"{'case':<{width}} {'equil_deg':>9} {'max_GZ_m':>9} {'range_deg':>9} "
             f"{'max_GZ_m':>9} {'range_deg':>9} {'weaker':>8} {'converged':>9}  status"]
    for r in outcome.results:
        s = as_summary(r.summary) if r.summary is not None else None
        sides = dict((s.sides if s is not None else None) or {})
        if s is not None and "sides" not in (r.summary or {}):
            sides = sides_from_curve(r.curve)["sides"] or {}
        cells = []
        for name in ("positive", "negative"):
            side = sides.get(name)
            if not side:  # no heels asked on that side
                cells += ["-", "-"]
                continue
            rng = side.get("range_of_positive_stability_deg")
            cells += [f(side.get("max_gz_m"), "9.5f"), OPEN if rng is None else f"{rng:9.2f}"]
        weaker = (ranking.get(r.case_id) or {}).get("weaker_side") or "-"
        lines.append(f"{r.case_id:<{width}} "
                     f"{f(None if s is None else s.equilibrium_heel_deg, '9.3f'):>9} "
                     + " ".join(f"{c:>9}" for c in cells)
                     + f" {weaker:>8} {r.n_converged:>4}/{r.n_states:<4}  {r.status}")
    lines.append(f"{len(outcome.results)} cases: {outcome.n_done} done, {outcome.n_skipped} "
                 f"skipped, {outcome.n_failed} failed; {outcome.out_dir}")
    verdict = outcome.summary.get("verdict") or {}
    worst = verdict.get("worst_case")
    if worst is not None:
        e = ranking.get(worst) or {}
        rng, gz = e.get("range_of_positive_stability_deg"), e.get("max_gz_m")
        lines.append(f"worst case: {worst}, its {e.get('weaker_side')} side (range of "
                     f"positive stability {f(rng, '.2f')} deg"
                     f"{'' if rng is not None else ' (not closed within the heels asked)'}"
                     f", max GZ {f(gz, '.5f')} m)")
    lines.append(f"range {OPEN!r}: GZ still positive at the last heel asked (counts longer "
                 "than any closed range); '-': no heels asked on that side")
    return "\n".join(lines) + "\n"
