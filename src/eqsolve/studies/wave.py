"""The wave study: the curve at N crest positions over one wave length and in calm water.

    eqsolve study wave [PROBLEM] --wave H,L [--wave-heading DEG] [--crests N]
                       [--heel SPEC] --out DIR [--method M] [--criteria C]
                       [--jobs N | --scheduler ADDRESS]

is a study whose only axis is `wave`: the calm case (no wave, whatever the problem
file says) and one case per crest position crest_m = j lambda / N, j = 0 .. N-1, the
crest passing the CG at j = 0. run_wave_study solves them on eqsolve.studies.grid (the
same workers, resumability and case directories) and writes, below DIR:

    DIR/cases/<case>/     each case's files; <case> is `calm` or `crest_<j>` (two digits)
    DIR/summary.csv       one row per case: case, crest_m, the scalar summary fields,
    DIR/summary.json      status; summary.json also holds `calm` (the calm case's id),
                          `envelope`, `envelope_summary` and `criteria`
    DIR/overlay.png       every case's GZ curve
    DIR/envelope.png      the calm curve, the crest-amidships and trough-amidships curves
                          and the envelope

The envelope is, at each heel, the least GZ over the crest positions and the crest
position that gives it (null where a crest position has no converged state at that
heel, or only a swamped one: the minimum is then unknown). The criteria are judged on the envelope (as a curve
of its own) and on the calm curve. The crest positions are a sampling: between two the
minimum can be lower still (docs/waves.md says how to refine).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from eqsolve.errors import InputError
from eqsolve.model.checks import check_wave_fits
from eqsolve.model.problem import make_wave
from eqsolve.report.criteria import DEFAULT_SET, evaluate, load_criteria
from eqsolve.results import thaw
from eqsolve.report.files import atomic_write
from eqsolve.report.stability import summary as stability_summary
from eqsolve.studies import grid
from eqsolve.studies.study_file import (
    Study,
    load_base_problem,
    make_cases,
    parse_heel_value,
    resolve_method,
)

CMDLINE = "command line"
DEFAULT_HEELS = "0:5:90"
DEFAULT_METHOD = "nlp"
DEFAULT_CRESTS = 8
MAX_CRESTS = 360
CALM = "calm"


def crest_case(j: int) -> str:
    return f"crest_{j:02d}"


def wave_study(problem_path=None, wave=None, heading_deg=None, crests=DEFAULT_CRESTS,
               heels=None, method=DEFAULT_METHOD, settings=None, profile=None) -> Study:
    """The wave study as a Study (module doc); InputError for bad input.

    wave    : (height, length) m, or None for the problem file's [wave] (one is needed)
    heading_deg, profile : override the problem file's (defaults 0, "sine")
    crests  : the number N of crest positions over one wave length, 1 .. MAX_CRESTS
    """
    path = None if problem_path is None else Path(problem_path).expanduser().resolve()
    if path is not None and not path.is_file():
        raise InputError(CMDLINE, "PROBLEM", f"no problem file {problem_path}")
    problem, problem_bytes, extra = load_base_problem(path, CMDLINE)
    if isinstance(crests, bool) or not isinstance(crests, int) or not 1 <= crests <= MAX_CRESTS:
        raise InputError(CMDLINE, "--crests", f"must be a whole number from 1 to {MAX_CRESTS}, "
                         f"got {crests!r}")
    base = problem.wave
    H = wave[0] if wave is not None else (base.height if base is not None else None)
    L = wave[1] if wave is not None else (base.length if base is not None else None)
    if H is None:
        raise InputError(CMDLINE, "--wave", "a wave study needs a wave: --wave HEIGHT,LENGTH "
                         "(or [wave] in the problem file)")
    beta = heading_deg if heading_deg is not None else (base.heading_deg if base else 0.0)
    prof = profile if profile is not None else (base.profile if base else "sine")
    fields = {"height": "--wave", "length": "--wave", "heading_deg": "--wave-heading",
              "crest_m": "--wave-crest", "profile": "--profile"}
    w = make_wave(CMDLINE, fields, H, L, beta, 0.0, prof)
    spec, heel_list = parse_heel_value(CMDLINE, "--heel", DEFAULT_HEELS if heels is None
                                       else heels)  # fmt: skip
    check_wave_fits(problem.with_wave(w.height, w.length, w.heading_deg, 0.0, w.profile),
                    CMDLINE, "--wave", heel_list,
                    crests_m=[w.length * j / crests for j in range(crests)])
    try:
        method, resolved = resolve_method(CMDLINE, method, settings or {})
    except InputError as err:
        fld = "--method" if err.field == "method" else err.field
        raise InputError(CMDLINE, fld, err.message) from None
    from eqsolve.methods import registry

    registry.check_capabilities(problem.with_wave(w.height, w.length), registry.METHODS[method],
                                source=CMDLINE, fields={"method": "--method"})
    params = [{"wave": None}]
    ids = [CALM]
    for j in range(crests):
        params.append({"wave": {"height": w.height, "length": w.length,
                                "heading_deg": w.heading_deg,
                                "crest_m": w.length * j / crests, "profile": w.profile}})
        ids.append(crest_case(j))
    cases = make_cases(CMDLINE, params, ids)
    return Study(
        source=CMDLINE, name=f"wave study ({crests} crest positions)", problem=problem,
        problem_bytes=problem_bytes, extra_files=extra, method=method, settings=resolved,
        heels_deg=tuple(heel_list), heel_spec=spec, axes=("wave",), cases=tuple(cases),
        overlay=tuple(c.case_id for c in cases), kind="wave",
    )  # fmt: skip


def run_wave_study(problem_path, wave, heading_deg, crests, heels, method, out_dir,
                   criteria=None, jobs=1, scheduler=None, progress=None, settings=None,
                   profile=None) -> grid.StudyOutcome:
    """Solve the wave study (wave_study's arguments; criteria: a set's name, a file or
    None for the default set; out_dir, jobs, scheduler, progress as
    eqsolve.studies.grid.run_study) and write DIR (module doc)."""
    t0 = time.perf_counter()
    criteria_set = load_criteria(DEFAULT_SET if criteria is None else criteria)
    study = wave_study(problem_path, wave, heading_deg, crests, heels, method, settings,
                       profile)
    results = grid.run_cases(study, out_dir, jobs, scheduler, progress)
    out = Path(out_dir).expanduser()
    doc = grid.summary_document(study, results)
    for entry, r in zip(doc["cases"], results):
        entry["case"] = r.case_id
        w = r.parameters.get("wave")
        entry["crest_m"] = None if w is None else w["crest_m"]
    first = next(r for r in results if r.parameters.get("wave") is not None).parameters["wave"]
    doc["wave"] = {k: first[k] for k in ("height", "length", "heading_deg", "profile")}
    doc["crest_positions_m"] = [r.parameters["wave"]["crest_m"] for r in results
                                if r.parameters.get("wave") is not None]
    doc["calm"] = CALM
    env = envelope(study.heels_deg, results)
    doc["envelope"] = env
    calm = next(r for r in results if r.case_id == CALM)
    # the reserve buoyancy is the bags' (no wave changes it): the calm case's, in both
    calm_summary = calm.summary or {}
    reserve = {k: calm_summary.get(k) for k in ("reserve_buoyancy",
                                                "reserve_buoyancy_reference")}
    env_doc = curve_document(env, envelope_openings(study.heels_deg, results), reserve)
    calm_doc = curve_document([{"heel_deg": s["heel_deg"], "gz_m": s["gz_m"]}
                               for s in calm.curve if s["converged"]],
                              {s["heel_deg"]: s.get("openings") for s in calm.curve
                               if s["converged"]}, reserve)
    doc["envelope_summary"] = env_doc["summary"]
    doc["criteria"] = {"envelope": evaluate(criteria_set, env_doc),
                       "calm": evaluate(criteria_set, calm_doc)}
    grid.write_summary(study, out, results, doc, row=wave_row, first=("case", "crest_m"))
    atomic_write(out / "envelope.png", envelope_png(study, results, env, doc["wave"]))
    return grid.StudyOutcome(out, results, doc, time.perf_counter() - t0)


def wave_row(study, r) -> dict:
    w = r.parameters.get("wave")
    row = {"case": r.case_id, "crest_m": None if w is None else w["crest_m"]}
    row.update(grid.flat_summary(r.summary))
    row["status"] = r.status
    return row


def _converged(r) -> dict:
    """{heel: state} of a case's converged states that are not swamped (wave_swamped):
    a swamped state's GZ is no righting arm, so the envelope does not take it."""
    return {s["heel_deg"]: s for s in r.curve
            if s["converged"] and s.get("gz_m") is not None and s.get("heel_deg") is not None
            and not s.get("wave_swamped")}


def envelope(heels, results) -> list:
    """[{"heel_deg", "gz_m", "crest_m"}]: per heel the least GZ over the crest cases and
    its crest position; both null when a crest case has no converged state there that
    is not swamped."""
    crest = [(r.parameters["wave"]["crest_m"], _converged(r)) for r in results
             if r.parameters.get("wave") is not None]
    out = []
    for h in heels:
        vals = [(s[h]["gz_m"], c) for c, s in crest if h in s]
        if len(vals) < len(crest) or not vals:
            out.append({"heel_deg": float(h), "gz_m": None, "crest_m": None})
            continue
        gz, c = min(vals, key=lambda v: v[0])
        out.append({"heel_deg": float(h), "gz_m": float(gz), "crest_m": float(c)})
    return out


def envelope_openings(heels, results) -> dict:
    """{heel: [{"name", "freeboard_m"}]}: each opening's least freeboard over the crest
    positions at that heel (the envelope's downflooding), None where unknown."""
    crest = [_converged(r) for r in results if r.parameters.get("wave") is not None]
    out = {}
    for h in heels:
        if not crest or any(h not in s for s in crest) or not crest[0][h].get("openings"):
            out[h] = None
            continue
        names = [o["name"] for o in crest[0][h]["openings"]]
        ops = []
        for i, name in enumerate(names):
            vals = [s[h]["openings"][i].get("freeboard_m") for s in crest]
            ops.append({"name": name, "freeboard_m": None if any(v is None for v in vals)
                        else min(vals)})
        out[h] = ops
    return out


def curve_document(points, openings, extra_summary=None) -> dict:
    """A results document of a sampled curve (heel_deg, gz_m), enough for the stability
    summary and the criteria; extra_summary: summary fields the curve does not give
    (the reserve buoyancy)."""
    states = []
    for p in points:
        if p.get("gz_m") is None:
            continue
        st = {"heel_deg": p["heel_deg"], "gz_m": p["gz_m"], "converged": True,
              "heel_free": False}
        ops = (openings or {}).get(p["heel_deg"])
        if ops is not None:
            st["openings"] = ops
        states.append(st)
    summ = stability_summary([s["heel_deg"] for s in states], [s["gz_m"] for s in states],
                             [True] * len(states))
    summ.update(thaw(dict(extra_summary or {})))
    return {"states": states, "summary": summ}


def _nearest_case(results, crest_m, length):
    """The crest case whose crest position is nearest crest_m (modulo the length)."""
    best = None
    for r in results:
        w = r.parameters.get("wave")
        if w is None:
            continue
        d = abs((w["crest_m"] - crest_m + length / 2) % length - length / 2)
        if best is None or d < best[0]:
            best = (d, r)
    return None if best is None else best[1]


def envelope_png(study, results, env, wave) -> bytes:
    """DIR/envelope.png: calm, crest amidships (crest at the CG), trough amidships (the
    crest half a length away) and the envelope, GZ against heel."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.8), dpi=120)
    L = wave["length"]
    for r in results:
        if r.parameters.get("wave") is None:
            continue
        pts = sorted(_converged(r).items())
        if pts:
            ax.plot([h for h, _ in pts], [s["gz_m"] for _, s in pts], color="0.82", lw=0.8,
                    zorder=1)
    ax.plot([], [], color="0.82", lw=0.8, label="each crest position")

    def draw(r, **kw):
        if r is None:
            return
        pts = sorted(_converged(r).items())
        ax.plot([h for h, _ in pts], [s["gz_m"] for _, s in pts], **kw)

    calm = next((r for r in results if r.case_id == CALM), None)
    draw(calm, color="black", lw=1.6, label="calm water", zorder=3)
    crest = _nearest_case(results, 0.0, L)
    trough = _nearest_case(results, L / 2, L)
    draw(crest, color="tab:blue", lw=1.4, ls="--", zorder=3,
         label=f"crest at the CG (crest {crest.parameters['wave']['crest_m']:.3g} m)")
    if trough is not None and trough is not crest:
        draw(trough, color="tab:green", lw=1.4, ls="-.", zorder=3,
             label=f"trough at the CG (crest {trough.parameters['wave']['crest_m']:.3g} m)")
    ev = [(e["heel_deg"], e["gz_m"]) for e in env if e["gz_m"] is not None]
    if ev:
        ax.plot([h for h, _ in ev], [g for _, g in ev], color="tab:red", lw=2.4, zorder=4,
                marker="o", ms=3.5, label="envelope (least GZ over the crest positions)")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("heel (deg)")
    ax.set_ylabel("GZ (m)")
    n = len([r for r in results if r.parameters.get("wave") is not None])
    ax.set_title(f"{study.problem.name}\nregular {wave['profile']} wave: H = {wave['height']:g} m, "
                 f"\u03bb = {wave['length']:g} m, heading {wave['heading_deg']:g} deg; "
                 f"{n} crest positions ({study.method})", fontsize=9)
    ax.grid(True, color="0.92")
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def wave_exit_note(doc) -> str:
    """One line: the envelope's least GZ and where, for stdout."""
    pts = [e for e in doc["envelope"] if e["gz_m"] is not None]
    if not pts:
        return "envelope: no heel with every crest position converged"
    worst = max(pts, key=lambda e: e["gz_m"])
    return (f"envelope: max GZ {worst['gz_m']:.4f} m at {worst['heel_deg']:g} deg "
            f"(crest {worst['crest_m']:.3g} m); angle of vanishing stability "
            f"{_deg(doc['envelope_summary'].get('angle_of_vanishing_stability_deg'))}")


def _deg(v):
    return "-" if v is None or not math.isfinite(v) else f"{v:.2f} deg"
