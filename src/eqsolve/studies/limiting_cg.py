"""The limiting CG (the max-VCG curve): the highest CG at which every criterion passes.

For each total mass (the rigid body's mass scaled so the system weighs that much; bags
and straps keep theirs), the highest body-frame z of the rigid body's centre of gravity
at which every criterion of a set passes (docs/criteria.md, "limiting CG").

    limiting_cg(problem, criteria, masses, heels, method, settings, progress) -> rows
    write_limiting_cg(out_dir, rows, ...) -> [paths]     DIR/summary.csv, summary.json,
                                                         limiting_cg.png

No printing, no argument parsing: the command line wires it.

The step. Raising the rigid body's CG by dz in the body frame changes the total potential
at a fixed geometry by m_b g dz cos(heel) cos(trim) (m_b the rigid body's mass): nothing
else in the potential depends on where the body's mass sits. By the envelope theorem the
minimised potential Pi*(heel) changes to first order by the same amount, so

    dM/dz = -m_b g (sin(heel) cos(trim) + cos(heel) sin(trim) dtrim/dheel),
    dGZ/dz = (dM/dz) / W.

With the nlp method and the `sensitivity` setting, each state carries dM/dz from the
KKT sensitivities (d_righting_moment_d_cg_height_Nm_per_m), the exact derivative, used
as given. Otherwise (drainage, relax) the step uses -m_b g sin(heel) cos(trim), which
drops the dtrim/dheel term: exact when the body does not trim (a fore-and-aft symmetric
problem: then M is even linear in z, for rigid and flexible bags alike, because the added
potential does not depend on heave or on the bag nodes), and the first-order step of a
Newton iteration otherwise.

The Newton iteration. At a solved height z_k every state's GZ is extended linearly,
GZ(z) = GZ_k + dGZ/dz (z - z_k) (M and the GM0 of the waterplane likewise); the results
document of that linear curve is rebuilt with the same summary code and the criteria
evaluated on it, and the height z* where the linear model stops passing every criterion
is found by bisection (to BISECT_TOL_M). This is the Newton step on the margin of the
binding criterion (the one that fails first just above z*), taken on every criterion at
once so that a change of binding criterion within the step is seen.

The bracket. z* is confirmed by re-solving the real problem at z* - BRACKET_WIDTH_M / 2
(every criterion must pass) and z* + BRACKET_WIDTH_M / 2 (one must fail). When a re-solve
disagrees with the model, the model is linearised again at that re-solve and the step
repeated (at most MAX_NEWTON times); exact models (above) need one step, so three solves
in all. Should the steps not settle, the bracket is walked by doubling steps until it
holds and bisected down to BRACKET_WIDTH_M with re-solves only. A verdict that is None
(not computable from the heels asked) counts as not passing: the limit is where the
criteria are shown to pass. Reported: limiting_cg_z_m (the model's limit, inside the
bracket; the bracket's middle when the model's limit is outside it), bracket_low_m,
bracket_high_m and binding_criterion (the criteria failing at bracket_high_m, joined by
"+", one whose verdict is None marked " (null)").

When no height within SEARCH_SPAN_M of the start passes (a criterion that does not
depend on the CG, such as reserve buoyancy, fails) the row has None heights and
binding_criterion names the criteria that fail at the lowest height tried.
"""

from __future__ import annotations

import dataclasses
import io
import math
import time

import numpy as np

from eqsolve.errors import InputError
from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.methods.registry import solve_curve
from eqsolve.report.criteria import CriteriaSet, evaluate_detailed, load_criteria
from eqsolve.report.document import build_document

BRACKET_WIDTH_M = 2e-3  # the confirmed bracket's width
BISECT_TOL_M = 1e-5  # bisection on the linear model
FIRST_STEP_M = 0.01  # first step of the search for a change of verdict on the model
SEARCH_SPAN_M = 5.0  # no limit searched further than this from the start
MAX_NEWTON = 4
MAX_BRACKET_SOLVES = 30
COLUMNS = ["total_mass_kg", "limiting_cg_z_m", "bracket_low_m", "bracket_high_m",
           "binding_criterion"]  # fmt: skip
CMDLINE = "command line"


@dataclasses.dataclass
class _Solved:
    """One real solve at CG height z."""

    z: float
    problem: object
    curve: CurveOutcome
    document: dict
    results: list
    ok: bool  # every criterion passes (None counts as not passing)


def problem_at(problem, total_mass_kg=None, cg_z_m=None):
    """`problem` with the rigid body's mass set so the total is total_mass_kg and its CG z.

    Bags and straps keep their masses. InputError when the body's mass would be <= 0.
    """
    body = problem.body
    mass = body.mass
    if total_mass_kg is not None:
        mass = float(total_mass_kg) - (problem.total_mass - body.mass)
        if not mass > 0.0:
            raise InputError(CMDLINE, "--masses", f"total mass {total_mass_kg:g} kg leaves "
                             f"the body {mass:g} kg: the bags and straps alone weigh "
                             f"{problem.total_mass - body.mass:g} kg")  # fmt: skip
    cg = list(body.center_of_gravity)
    if cg_z_m is not None:
        cg[2] = float(cg_z_m)
    body = dataclasses.replace(body, mass=mass, center_of_gravity=tuple(cg))
    return dataclasses.replace(problem, body=body)


def _all_pass(results) -> bool:
    return all(r.passed is True for r in results)


def _failing(results) -> str:
    """The criteria that do not pass, joined by "+"; " (null)" marks one not computable."""
    return "+".join(r.criterion.name + ("" if r.passed is False else " (null)")
                    for r in results if r.passed is not True)  # fmt: skip


def _dgz_dz(problem, document, records) -> np.ndarray:
    """dGZ/dz (m/m) per state record (module doc): nlp's KKT value, else the rigid step."""
    W = problem.weight
    share = problem.body.mass / problem.total_mass
    out = []
    for r in records:
        sens = r.get("sensitivity") or {}
        dM = sens.get("d_righting_moment_d_cg_height_Nm_per_m")
        if dM is not None and math.isfinite(dM):
            out.append(dM / W)
            continue
        heel = math.radians(float(r["heel_deg"]))
        trim = math.radians(float(r.get("trim_deg") or 0.0))
        out.append(-share * math.sin(heel) * math.cos(trim))
    return np.array(out)


class _LinearModel:
    """The curve solved at z0 extended linearly in the CG height (module doc)."""

    def __init__(self, solved: _Solved, method, settings, criteria):
        self.s = solved
        self.method, self.settings, self.criteria = method, settings, criteria
        self.states = sorted(solved.curve.states, key=lambda st: float(st.record["heel_deg"]))
        self.k = _dgz_dz(solved.problem, solved.document, [st.record for st in self.states])
        self.share = solved.problem.body.mass / solved.problem.total_mass

    def results(self, dz):
        W = self.s.problem.weight
        states = []
        for st, k in zip(self.states, self.k):
            rec = dict(st.record)  # build_document copies what it keeps
            if rec.get("gz_m") is not None and rec.get("converged"):
                rec["gz_m"] = float(rec["gz_m"]) + k * dz
                rec["righting_moment_Nm"] = rec["gz_m"] * W
                # the body stays where it is; its CG point moves up the body z axis, so
                # the pose's h (the CG's world height) rises by dz cos(heel) cos(trim)
                # and every body point (an opening) keeps its world position
                up = math.cos(math.radians(float(rec["heel_deg"]))) * math.cos(
                    math.radians(float(rec.get("trim_deg") or 0.0)))
                if rec.get("cg_height_m") is not None:
                    rec["cg_height_m"] = float(rec["cg_height_m"]) + up * dz
            states.append(StateOutcome(record=rec))
        gm0_wp = self.s.curve.gm0_waterplane_m
        if gm0_wp is not None:
            gm0_wp = gm0_wp - self.share * dz
        curve = CurveOutcome(states, dict(self.s.curve.settings or {}), gm0_wp)
        problem = problem_at(self.s.problem, cg_z_m=self.s.z + dz)
        doc = build_document(problem, self.method, curve, self.settings)
        return evaluate_detailed(self.criteria, doc)

    def limit(self):
        """(dz of the model's limit or None, the criteria failing just above it or the
        criteria failing at the lowest height tried)."""
        passes = _all_pass(self.results(0.0))
        step, a = FIRST_STEP_M, 0.0
        direction = 1.0 if passes else -1.0
        while True:
            b = direction * step
            res_b = self.results(b)
            if _all_pass(res_b) != passes:
                break
            a = b
            if step >= SEARCH_SPAN_M:
                return None, _failing(res_b)
            step *= 2.0
        lo, hi = (a, b) if passes else (b, a)  # lo passes, hi fails
        res_hi = self.results(hi)
        while hi - lo > BISECT_TOL_M:
            mid = 0.5 * (lo + hi)
            res = self.results(mid)
            if _all_pass(res):
                lo = mid
            else:
                hi, res_hi = mid, res
        return lo, _failing(res_hi)


def limiting_cg(problem, criteria, masses=None, heels=None, method="nlp", settings=None,
                progress=None) -> list[dict]:  # fmt: skip
    """One row per total mass: the limiting CG and its confirmed bracket (module doc).

    problem  : eqsolve.model.Problem (overrides such as failed bags already applied); its
               rigid body's CG z is where the search starts
    criteria : a CriteriaSet, or a bundled set's name or a criteria file (load_criteria)
    masses   : total masses, kg (default: the problem's own)
    heels    : heels solved at every CG height, deg (the criteria are read on them)
    method   : "nlp" | "relax" | "drainage"; nlp gets sensitivity = True (its dM/dz)
    settings : the method's settings (eqsolve.methods.registry)
    progress : callable(str) or None, told of every solve

    Each row: total_mass_kg, limiting_cg_z_m, bracket_low_m (every criterion passes
    there, re-solved), bracket_high_m (one fails there, re-solved), binding_criterion,
    then body_mass_kg, start_cg_z_m, newton_steps, solves, wall_s.
    """
    if not isinstance(criteria, CriteriaSet):
        criteria = load_criteria(criteria)
    try:
        heels = sorted(float(h) for h in (heels if heels is not None else ()))
    except (TypeError, ValueError):
        raise InputError(CMDLINE, "--heel", "the limiting CG needs imposed heels (numbers, "
                         f"deg), got {heels!r}") from None  # fmt: skip
    if not heels:
        raise InputError(CMDLINE, "--heel", "no heels to solve")
    settings = dict(settings or {})
    if method == "nlp":
        settings.setdefault("sensitivity", True)
    masses = [problem.total_mass] if masses is None else [float(m) for m in masses]
    rows = []
    for total in masses:
        rows.append(_one_mass(problem_at(problem, total_mass_kg=total), criteria, heels,
                              method, settings, progress))  # fmt: skip
    return rows


def _one_mass(base, criteria, heels, method, settings, progress) -> dict:
    t0 = time.perf_counter()
    cache: dict[float, _Solved] = {}

    def solve_at(z) -> _Solved:
        key = round(z, 9)
        if key not in cache:
            p = problem_at(base, cg_z_m=z)
            curve = solve_curve(p, heels, method, settings)
            doc = build_document(p, method, curve, settings)
            res = evaluate_detailed(criteria, doc)
            cache[key] = _Solved(z, p, curve, doc, res, _all_pass(res))
            if progress is not None:
                verdict = "all pass" if cache[key].ok else f"fails {_failing(res)}"
                progress(f"total mass {base.total_mass:g} kg, CG z {z:.6f} m: {verdict}")
        return cache[key]

    z0 = float(base.body.center_of_gravity[2])
    row = {"total_mass_kg": base.total_mass, "limiting_cg_z_m": None, "bracket_low_m": None,
           "bracket_high_m": None, "binding_criterion": None,
           "body_mass_kg": base.body.mass, "start_cg_z_m": z0}  # fmt: skip

    # Newton: linearise at the latest solve, bracket the model's limit by two re-solves;
    # where a re-solve disagrees with the model, linearise again there.
    half = 0.5 * BRACKET_WIDTH_M
    solved, steps = solve_at(z0), 0
    while True:
        steps += 1
        dz, failing = _LinearModel(solved, method, settings, criteria).limit()
        if dz is None:
            row.update(binding_criterion=failing, newton_steps=steps, solves=len(cache),
                       wall_s=time.perf_counter() - t0)  # fmt: skip
            return row
        z_model = solved.z + dz
        lo, hi = z_model - half, z_model + half
        low_ok, high_ok = solve_at(lo).ok, solve_at(hi).ok
        if (low_ok and not high_ok) or steps >= MAX_NEWTON:
            break
        solved = solve_at(hi if low_ok else lo)

    if not (low_ok and not high_ok):
        lo, hi = _bracket_from(cache, solve_at, z_model)
    while hi - lo > BRACKET_WIDTH_M * (1.0 + 1e-9):
        mid = 0.5 * (lo + hi)
        if solve_at(mid).ok:
            lo = mid
        else:
            hi = mid
    limit = z_model if lo <= z_model <= hi else 0.5 * (lo + hi)
    row.update(limiting_cg_z_m=limit, bracket_low_m=lo, bracket_high_m=hi,
               binding_criterion=_failing(solve_at(hi).results), newton_steps=steps,
               solves=len(cache), wall_s=time.perf_counter() - t0)  # fmt: skip
    return row


def _bracket_from(cache, solve_at, z_model):
    """(lo, hi): a passing and a failing height, lo < hi, from the solves so far (cache),
    walking by doubling steps from the nearest one when they hold no such pair."""
    solves = sorted(cache.values(), key=lambda s: s.z)
    passing = [s.z for s in solves if s.ok]
    failing = [s.z for s in solves if not s.ok]
    pairs = [(a.z, b.z) for a, b in zip(solves, solves[1:]) if a.ok and not b.ok]
    if pairs:  # a pass just below a fail: the pair nearest the model's limit
        return min(pairs, key=lambda pf: abs(0.5 * (pf[0] + pf[1]) - z_model))
    step = BRACKET_WIDTH_M
    if passing:  # everything solved passes: walk up from the highest
        lo = passing[-1]
        while True:
            hi = lo + step
            if not solve_at(hi).ok:
                return lo, hi
            lo, step = hi, 2.0 * step
            _check_budget(cache)
    hi = failing[0]  # everything solved fails: walk down from the lowest
    while True:
        lo = hi - step
        if solve_at(lo).ok:
            return lo, hi
        hi, step = lo, 2.0 * step
        _check_budget(cache)


def _check_budget(cache):
    if len(cache) > MAX_BRACKET_SOLVES:
        raise RuntimeError(f"limiting CG: no change of verdict within {MAX_BRACKET_SOLVES} "
                           "solves")  # fmt: skip


# --------------------------------------------------------------------------- files


def summary_csv(rows) -> str:
    from eqsolve.report.files import table_csv

    return table_csv(rows, COLUMNS)


def limiting_cg_png(rows, title="", criteria_label="", nominal=None) -> bytes:
    """PNG bytes: the limiting CG height against total mass, the bracket, what binds.

    nominal : (total_mass_kg, cg_z_m) of the loading condition as given, or None
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 5.6), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ok = [r for r in rows if r.get("limiting_cg_z_m") is not None]
    ok.sort(key=lambda r: r["total_mass_kg"])
    none = [r for r in rows if r.get("limiting_cg_z_m") is None]
    if ok:
        m = np.array([r["total_mass_kg"] for r in ok])
        z = np.array([r["limiting_cg_z_m"] for r in ok])
        lo = np.array([r["bracket_low_m"] for r in ok])
        hi = np.array([r["bracket_high_m"] for r in ok])
        ax.plot(m, z, "-", color="C0", lw=1.6, label="limiting CG height (max VCG)")
        width_mm = 1e3 * float(np.max(hi - lo))
        ax.errorbar(m, z, yerr=[z - lo, hi - z], fmt="none", ecolor="k", elinewidth=1.0,
                    capsize=4, label=f"re-solved bracket, pass below / fail above "
                    f"({width_mm:.1f} mm wide)")  # fmt: skip
        for mi, zi in zip(m, z):
            ax.annotate(f"{zi:.4f}", (mi, zi), textcoords="offset points", xytext=(0, 7),
                        ha="center", fontsize="x-small")
        binds = list(dict.fromkeys(r["binding_criterion"] for r in ok))
        markers = "osD^vP*X"
        for j, b in enumerate(binds):
            sel = [i for i, r in enumerate(ok) if r["binding_criterion"] == b]
            ax.plot(m[sel], z[sel], markers[j % len(markers)], color=f"C{(j + 1) % 10}", ms=6,
                    label=f"binding: {b}")
    if nominal is not None:
        ax.plot([nominal[0]], [nominal[1]], "*", color="C3", ms=12, mec="k", mew=0.6,
                label=f"loading as given ({nominal[0]:g} kg, z = {nominal[1]:.3f} m)")
    for r in none:
        ax.axvline(r["total_mass_kg"], color="C3", ls=":", lw=1.0)
        ax.annotate(f"no CG passes\n({r.get('binding_criterion')})", (r["total_mass_kg"], 0.5),
                    xycoords=("data", "axes fraction"), rotation=90, fontsize="x-small",
                    ha="right", va="center", color="C3")
    if ok:
        ax.margins(y=0.12)
        bottom, top = ax.get_ylim()
        ax.fill_between(m, np.full_like(z, bottom), z, color="C2", alpha=0.12, lw=0,
                        label="every criterion passes", zorder=0)
        ax.set_ylim(bottom, top)
    ax.set_xlabel("total mass (kg)")
    ax.set_ylabel("rigid body CG height z, body frame (m)")
    ax.grid(True, alpha=0.3)
    if ok and len(ok) == 1:
        ax.margins(x=0.5)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2,
               fontsize="small", frameon=False)
    head = f"Limiting CG: {title}" if title else "Limiting CG"
    fig.suptitle(head, fontsize="medium")
    if criteria_label:
        ax.set_title(f"criteria: {criteria_label}", fontsize="small")
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def write_limiting_cg(out_dir, rows, problem=None, criteria=None, method=None, heels=None,
                      settings=None) -> list:  # fmt: skip
    """Write DIR/summary.csv, DIR/summary.json and DIR/limiting_cg.png (atomic each).

    problem, criteria, method, heels, settings: stamped into summary.json and the plot
    when given (the problem's own mass and CG z is marked as the loading as given).
    Returns the paths written.
    """
    from pathlib import Path

    from eqsolve import __version__
    from eqsolve.report.document import dumps, problem_file_text
    from eqsolve.report.files import atomic_write

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if criteria is not None and not isinstance(criteria, CriteriaSet):
        criteria = load_criteria(criteria)
    meta = {
        "eqsolve_version": __version__,
        "problem": None if problem is None else {
            "name": problem.name,
            "file": problem_file_text(problem.file),
            "sha256": problem.sha256,
            "total_mass_kg": problem.total_mass,
            "cg_z_m": problem.body.center_of_gravity[2],
        },
        "criteria": None if criteria is None else {
            "set": criteria.set_id, "name": criteria.title, "source": criteria.source,
            "criteria": [{"name": c.name, "kind": c.kind, "comparison": c.comparison,
                          "limit": c.limit, **_plain(c.params)} for c in criteria.criteria],
        },
        "method": method,
        "heels_deg": None if heels is None else [float(h) for h in heels],
        "settings": settings,
        "bracket_width_m": BRACKET_WIDTH_M,
        "rows": rows,
    }  # fmt: skip
    nominal = None if problem is None else (problem.total_mass, problem.body.center_of_gravity[2])
    title = "" if problem is None else problem.name
    if method:
        title = f"{title}, method {method}" if title else f"method {method}"
    png = limiting_cg_png(rows, title=title,
                          criteria_label="" if criteria is None else
                          f"{criteria.title} ({Path(criteria.set_id).name})",
                          nominal=nominal)  # fmt: skip
    return [
        atomic_write(out / "summary.csv", summary_csv(rows)),
        atomic_write(out / "summary.json", dumps(meta)),
        atomic_write(out / "limiting_cg.png", png),
    ]


def _plain(params):
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in params.items()}
