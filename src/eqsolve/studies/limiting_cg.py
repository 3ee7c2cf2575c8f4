"""The limiting CG (the max-VCG curve): the highest CG at which every criterion passes.

For each total mass (the rigid body's mass scaled so the system weighs that much; bags
and straps keep theirs), the highest body-frame z of the rigid body's centre of gravity
at which every criterion of a set passes (docs/criteria.md, "limiting CG").

    limiting_cg(problem, criteria, masses, heels, method, settings, progress) -> rows
    write_limiting_cg(out_dir, rows, ...) -> [paths]     DIR/summary.csv, summary.json,
                                                         limiting_cg.png (its files, in
                                                         studies/limiting_cg_files.py)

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
import json
import math
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from eqsolve.errors import InputError
from eqsolve.methods import registry
from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.model.checks import check_physics
from eqsolve.report.criteria import (CriteriaSet, check_against_problem, evaluate_detailed,
                                     load_criteria)
from eqsolve.report.document import build_document
from eqsolve.results import as_state, curve_from_document
from eqsolve.studies import grid
from eqsolve.studies.limiting_cg_files import COLUMNS, write_limiting_cg  # noqa: F401
from eqsolve.studies.study_file import (
    Case,
    Study,
    apply_parameters,
    case_id,
    load_base_problem,
    parse_heel_value,
)

BRACKET_WIDTH_M = 2e-3  # the confirmed bracket's width
BISECT_TOL_M = 1e-5  # bisection on the linear model
FIRST_STEP_M = 0.01  # first step of the search for a change of verdict on the model
SEARCH_SPAN_M = 5.0  # no limit searched further than this from the start
MAX_NEWTON = 4
# the states solved beside the refined angle of max GZ (_Search._peak_states), deg
PEAK_DELTA_DEG = 1.0
PEAK_KINDS = ("angle_of_max_gz", "gz_at_or_beyond")  # the kinds that read the maximum
MAX_BRACKET_SOLVES = 30
CMDLINE = "command line"
STUDY_NAME = "limiting-cg"  # the `study` of every solve's settings
STATUS_OK = "done"  # a row whose search ran to its end (a limit, or none that passes)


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
    # the body is set directly: a weight list no longer describes it
    body = dataclasses.replace(body, mass=mass, center_of_gravity=tuple(cg), items=())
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
    for r in map(as_state, records):
        dM = (r.sensitivity or {}).get("d_righting_moment_d_cg_height_Nm_per_m")
        if dM is not None and math.isfinite(dM):
            out.append(dM / W)
            continue
        heel = math.radians(float(r.heel_deg))
        trim = math.radians(float(r.trim_deg or 0.0))
        out.append(-share * math.sin(heel) * math.cos(trim))
    return np.array(out)


class _LinearModel:
    """The curve solved at z0 extended linearly in the CG height (module doc)."""

    def __init__(self, solved: _Solved, method, settings, criteria):
        self.s = solved
        self.method, self.settings, self.criteria = method, settings, criteria
        self.states = sorted(solved.curve.states,
                             key=lambda st: float(as_state(st.record).heel_deg))
        self.k = _dgz_dz(solved.problem, solved.document, [st.record for st in self.states])
        self.share = solved.problem.body.mass / solved.problem.total_mass

    def results(self, dz):
        W = self.s.problem.weight
        states = []
        for st, k in zip(self.states, self.k):
            rec = as_state(st.record)
            if rec.gz_m is not None and rec.converged:
                gz = float(rec.gz_m) + k * dz
                moved = {"gz_m": gz, "righting_moment_Nm": gz * W}
                # the body stays where it is; its CG point moves up the body z axis, so
                # the pose's h (the CG's world height) rises by dz cos(heel) cos(trim)
                # and every body point (an opening) keeps its world position
                up = math.cos(math.radians(float(rec.heel_deg))) * math.cos(
                    math.radians(float(rec.trim_deg or 0.0)))
                if rec.cg_height_m is not None:
                    moved["cg_height_m"] = float(rec.cg_height_m) + up * dz
                rec = rec.with_fields(**moved)
            states.append(StateOutcome(record=rec))
        gm0_wp = self.s.curve.gm0_waterplane_m
        if gm0_wp is not None:
            gm0_wp = gm0_wp - self.share * dz
        curve = CurveOutcome(states, dict(self.s.curve.settings or {}), gm0_wp)
        problem = problem_at(self.s.problem, cg_z_m=self.s.z + dz)
        doc = build_document(problem, self.method, curve, self.settings)
        return evaluate_detailed(self.criteria, doc, problem)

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


@dataclasses.dataclass
class LimitingCgOutcome:
    """A finished limiting-CG study.

    rows   : one per total mass (limiting_cg's rows), ascending mass
    solves : one per CG height solved, in the order asked: total_mass_kg, cg_z_m,
             case_id, status (the engine's: done, skipped, failed: why), verdict
             ("all pass", "fails <criteria>", or None without results)
    """

    out_dir: object
    rows: list
    solves: list
    wall_s: float

    @property
    def n_failed(self) -> int:
        return sum(r["status"] != STATUS_OK for r in self.rows)

    @property
    def exit_code(self) -> int:
        """0 every mass has its limit, 1 one has none (no height passes, or a solve
        failed); a bad input (2) is raised."""
        return 1 if any(r.get("limiting_cg_z_m") is None for r in self.rows) else 0


class _SolveFailed(Exception):
    """A CG height whose case has no usable results: the mass's search stops there."""


def limiting_cg_study(problem_path, masses=None, heels=None, method="nlp",
                      settings=None) -> tuple:  # fmt: skip
    """(base Study without cases, masses, the method's resolved settings) for the
    limiting-CG study: InputError for bad input, before anything is solved.

    problem_path : a problem file, or None for the bundled model
    masses       : total masses, kg (default: the problem's own)
    heels        : a SPEC string or a list of heels, deg
    method       : a method of eqsolve.methods.registry; nlp gets sensitivity = True
    settings     : the method's settings
    """
    path = None if problem_path is None else Path(problem_path).expanduser().resolve()
    problem, problem_bytes, extra = load_base_problem(path, CMDLINE)
    check_physics(problem)
    if heels is None or (not isinstance(heels, str) and not list(heels)):
        raise InputError(CMDLINE, "--heel", "no heels to solve: the limiting CG needs "
                         "imposed heels (deg)")  # fmt: skip
    if isinstance(heels, (list, tuple)):
        try:
            heels = [float(h) for h in heels]
        except (TypeError, ValueError):
            raise InputError(CMDLINE, "--heel", "the limiting CG needs imposed heels "
                             f"(numbers, deg), got {heels!r}") from None  # fmt: skip
    spec, heel_list = parse_heel_value(CMDLINE, "--heel", heels)
    m = registry.method(method, CMDLINE)
    given = dict(settings or {})
    if m.setting("sensitivity") is not None:
        given.setdefault("sensitivity", True)  # dM/dz from the KKT sensitivities
    resolved = m.resolve(given, CMDLINE)
    rest = problem.total_mass - problem.body.mass  # bags and straps
    totals = [problem.total_mass] if masses is None else sorted({float(x) for x in masses})
    for total in totals:
        if not (math.isfinite(total) and total > rest):
            raise InputError(CMDLINE, "--masses", f"total mass {total:g} kg is not more "
                             f"than the bags' and straps' own {rest:g} kg")  # fmt: skip
    study = Study(
        source=CMDLINE, name=STUDY_NAME, problem=problem, problem_bytes=problem_bytes,
        extra_files=extra, method=method, settings=resolved, heels_deg=tuple(heel_list),
        heel_spec=spec, axes=("body_mass", "cg_z"), cases=(), overlay=(),
        kind=STUDY_NAME,
    )  # fmt: skip
    return study, totals, resolved


def run_limiting_cg(problem_path, criteria, out_dir, masses=None, heels=None,
                    method="nlp", settings=None, jobs=1, scheduler=None, progress=None,
                    solve_progress=None) -> LimitingCgOutcome:  # fmt: skip
    """The limiting CG of every total mass, solved on the study engine (module doc), and
    DIR/summary.csv, summary.json, solves.csv and limiting_cg.png written.

    criteria       : a CriteriaSet, or a bundled set's name or a criteria file
    out_dir        : DIR; the solves go to DIR/cases/<case id>/ (resumable: a rerun
                     solves only the heights not stored for the same inputs)
    jobs, scheduler, progress : as eqsolve.studies.grid.run_study (progress per round)
    solve_progress : callable(str) or None, told the verdict at every height
    Other arguments as limiting_cg_study. InputError before anything is written.
    """
    t0 = time.perf_counter()
    if not isinstance(criteria, CriteriaSet):
        criteria = load_criteria(criteria)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InputError("argument", "jobs", f"must be a whole number >= 1, got {jobs!r}")
    study, totals, settings = limiting_cg_study(problem_path, masses, heels, method, settings)
    # before DIR is made: a criterion naming an opening the problem lacks
    check_against_problem(criteria, study.problem)
    out = grid.check_out_dir(out_dir)
    base = study.problem
    searches = {}
    for total in totals:
        # to 1e-9 kg, so that the case ids read as the masses do
        body_mass = round(total - (base.total_mass - base.body.mass), 9)
        searches[total] = _Search(total, body_mass, float(base.body.center_of_gravity[2]),
                                  study, criteria)  # fmt: skip
    solves = []
    with ExitStack() as stack:
        # one cluster for every round, started when a round first has a case to solve
        # (a rerun that finds every height stored starts none)
        clients = []

        def client():
            if not clients:
                stack.enter_context(grid.quiet_dask())
                clients.append(stack.enter_context(grid.open_client(jobs, scheduler)))
            return clients[0]

        while True:
            asked = {}  # case id -> (search, z)
            for s in searches.values():
                for z in s.wanted():
                    asked.setdefault(case_id(s.parameters(z)), []).append((s, z))
            if not asked:
                break
            cases = tuple(Case(cid, pairs[0][0].parameters(pairs[0][1]))
                          for cid, pairs in asked.items())  # fmt: skip
            round_study = dataclasses.replace(study, cases=cases)
            results = grid.run_cases(round_study, out, scheduler=client, progress=progress)
            root = grid.case_root(round_study, out)
            for case, res in zip(cases, results, strict=True):
                for s, z in asked[case.case_id]:
                    solved = s.receive(z, res, root / case.case_id)
                    verdict = None if solved is None else (
                        "all pass" if solved.ok else f"fails {_failing(solved.results)}")
                    solves.append({"total_mass_kg": s.total, "cg_z_m": z,
                                   "case_id": case.case_id, "status": res.status,
                                   "verdict": verdict})  # fmt: skip
                    if solve_progress is not None:
                        solve_progress(f"total mass {s.total:g} kg, CG z {z:.6f} m: "
                                       f"{verdict or res.status}")  # fmt: skip
    rows = [searches[t].row() for t in totals]
    write_limiting_cg(out, rows, problem=base, criteria=criteria, method=method,
                      heels=list(study.heels_deg), settings=settings, solves=solves)  # fmt: skip
    return LimitingCgOutcome(out, rows, solves, time.perf_counter() - t0)


def limiting_cg(problem_path, criteria, masses=None, heels=None, method="nlp",
                settings=None, out_dir=None, jobs=1, scheduler=None) -> list[dict]:  # fmt: skip
    """The rows of run_limiting_cg (one per total mass); with out_dir None the study is
    solved in a temporary directory that is removed after."""
    if out_dir is not None:
        return run_limiting_cg(problem_path, criteria, out_dir, masses, heels, method,
                               settings, jobs, scheduler).rows  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="eqsolve-limiting-cg-") as tmp:
        return run_limiting_cg(problem_path, criteria, tmp, masses, heels, method, settings,
                               jobs, scheduler).rows  # fmt: skip


class _Search:
    """The search of one total mass as a sequence of rounds: wanted() names the CG
    heights it needs solved next, receive() takes each one's result; row() is its row
    once wanted() is empty. The Newton steps, the bracket walk and the bisection are
    the generator _steps, which yields the heights it needs and is sent their solves."""

    def __init__(self, total, body_mass, z0, study, criteria):
        self.total, self.body_mass, self.z0 = total, body_mass, z0
        self.study, self.criteria = study, criteria
        self.cache: dict[float, _Solved] = {}
        self.failure = None
        self.solve_s = 0.0  # the workers' time on this mass's solves
        self._row = None
        self._gen = self._steps()
        self._asked = self._advance(None)

    def parameters(self, z) -> dict:
        return {"body_mass": self.body_mass, "cg_z": z}

    def wanted(self) -> list:
        return [] if self._row is not None else [z for z in self._asked
                                                 if z not in self.cache]  # fmt: skip

    def receive(self, z, result, case_dir):
        """Take the engine's result at height z; the _Solved, or None without results."""
        if z in self.cache or self._row is not None:
            return self.cache.get(z)
        solved = None
        self.solve_s += result.wall_s or 0.0
        if result.failed:
            # the case's status reads "failed: <why>"; the row says "failed:" once
            why = result.status.removeprefix("failed: ")
            self.failure = f"CG z {z:.6f} m: {why}"
        else:
            solved = self._solved(z, case_dir)
            self.cache[z] = solved
        if self.failure is not None:
            self._finish(self._failed_row())
        elif not self.wanted():
            self._asked = self._advance(True)
        return solved

    def row(self) -> dict:
        assert self._row is not None, "the search has not finished"
        return self._row

    # the generator's plumbing
    def _advance(self, value):
        try:
            asked = self._gen.send(value)
        except StopIteration as stop:
            self._finish(stop.value)
            return []
        except _SolveFailed as err:
            self.failure = str(err)
            self._finish(self._failed_row())
            return []
        return [round(float(z), 9) for z in asked]

    def _finish(self, row):
        status = row.pop("status", STATUS_OK)
        row["solves"] = len(self.cache)
        row["wall_s"] = self.solve_s
        row["status"] = status  # last, as in every study's summary.csv
        self._row = row

    def _failed_row(self) -> dict:
        row = self._base_row()
        row.update(newton_steps=None, status=f"failed: {self.failure}")
        return row

    def _base_row(self) -> dict:
        return {"total_mass_kg": self.total, "limiting_cg_z_m": None, "bracket_low_m": None,
                "bracket_high_m": None, "binding_criterion": None,
                "body_mass_kg": self.body_mass, "start_cg_z_m": self.z0}  # fmt: skip

    def _solved(self, z, case_dir) -> _Solved:
        """The stored results at z (curve.json, read back: a rerun that skips the solve
        sees exactly what the first run saw), with the peak's states (_peak_states)."""
        doc = json.loads((Path(case_dir) / "curve.json").read_text())
        problem, _ = apply_parameters(self.study.problem, self.parameters(z))
        result = curve_from_document(doc, problem)
        states = [StateOutcome(record=s) for s in result.states]
        curve = CurveOutcome(states, {}, result.summary.gm0_waterplane_m)
        peak = self._peak_states(problem, doc)
        if peak:
            curve = CurveOutcome(states + peak, dict(curve.settings),
                                 curve.gm0_waterplane_m)  # fmt: skip
            doc = build_document(problem, self.study.method, curve, _plain_settings(doc))
        # the criteria read the document (and the problem: its heeling levers, the hull)
        res = evaluate_detailed(self.criteria, doc, problem)
        return _Solved(z, problem, curve, doc, res, _all_pass(res))

    def _peak_states(self, problem, doc) -> list:
        """The converged states solved at the refined angle of max GZ and PEAK_DELTA_DEG
        either side of it, when a criterion reads the maximum of GZ and the heels asked
        bracket it; [] otherwise.

        The maximum between coarse states is an interpolation, and where the curve has
        a kink near its top (a deck edge or a bag leaving the water) no interpolant
        gets its angle right from steps of 10 deg: the limit of an angle-of-max-GZ
        criterion then moves with the step. Three states at the peak make the
        refinement local (report.maximum), so that 5 and 10 deg steps give one limit."""
        if not any(c.kind in PEAK_KINDS for c in self.criteria.criteria):
            return []
        summ = doc.get("summary") or {}
        a = summ.get("angle_of_max_gz_deg")
        if a is None or summ.get("max_gz_at_end_of_range"):
            return []
        have = [float(s["heel_deg"]) for s in doc.get("states") or []
                if s.get("heel_deg") is not None]  # fmt: skip
        heels = [round(a + d, 6) for d in (-PEAK_DELTA_DEG, 0.0, PEAK_DELTA_DEG)]
        heels = [h for h in heels if all(abs(h - x) > 1e-6 for x in have)]
        if not heels:
            return []
        extra = registry.solve_curve(problem, heels, self.study.method, self.study.settings)
        return [st for st in extra.states if as_state(st.record).converged]

    def _get(self, *zs):
        """Yield the heights not solved yet; the _Solved of each (generator helper)."""
        keys = [round(float(z), 9) for z in zs]
        if any(k not in self.cache for k in keys):
            yield keys
        return [self.cache[k] for k in keys]

    def _steps(self):
        """Newton: linearise at the latest solve, bracket the model's limit by two
        re-solves solved together; where a re-solve disagrees with the model, linearise
        again there. Returns the row."""
        row = self._base_row()
        z0 = round(self.z0, 9)
        half = 0.5 * BRACKET_WIDTH_M
        (solved,) = yield from self._get(z0)
        steps = 0
        method, settings = self.study.method, self.study.settings
        while True:
            steps += 1
            dz, failing = _LinearModel(solved, method, settings, self.criteria).limit()
            if dz is None:
                row.update(binding_criterion=failing, newton_steps=steps)
                return row
            z_model = solved.z + dz
            s_lo, s_hi = yield from self._get(z_model - half, z_model + half)
            lo, hi = s_lo.z, s_hi.z
            low_ok, high_ok = s_lo.ok, s_hi.ok
            if (low_ok and not high_ok) or steps >= MAX_NEWTON:
                break
            solved = s_hi if low_ok else s_lo

        if not (low_ok and not high_ok):
            lo, hi = yield from self._bracket_from(z_model)
        while hi - lo > BRACKET_WIDTH_M * (1.0 + 1e-9):
            mid = 0.5 * (lo + hi)
            (s_mid,) = yield from self._get(mid)
            if s_mid.ok:
                lo = s_mid.z
            else:
                hi = s_mid.z
        limit = z_model if lo <= z_model <= hi else 0.5 * (lo + hi)
        (s_hi,) = yield from self._get(hi)
        row.update(limiting_cg_z_m=limit, bracket_low_m=lo, bracket_high_m=hi,
                   binding_criterion=_failing(s_hi.results), newton_steps=steps)  # fmt: skip
        return row

    def _bracket_from(self, z_model):
        """(lo, hi): a passing and a failing height, lo < hi, from the solves so far,
        walking by doubling steps from the nearest one when they hold no such pair."""
        solves = sorted(self.cache.values(), key=lambda s: s.z)
        passing = [s.z for s in solves if s.ok]
        failing = [s.z for s in solves if not s.ok]
        pairs = [(a.z, b.z) for a, b in zip(solves, solves[1:]) if a.ok and not b.ok]
        if pairs:  # a pass just below a fail: the pair nearest the model's limit
            return min(pairs, key=lambda pf: abs(0.5 * (pf[0] + pf[1]) - z_model))
        step = BRACKET_WIDTH_M
        if passing:  # everything solved passes: walk up from the highest
            lo = passing[-1]
            while True:
                (s,) = yield from self._get(lo + step)
                if not s.ok:
                    return lo, s.z
                lo, step = s.z, 2.0 * step
                self._check_budget()
        hi = failing[0]  # everything solved fails: walk down from the lowest
        while True:
            (s,) = yield from self._get(hi - step)
            if s.ok:
                return s.z, hi
            hi, step = s.z, 2.0 * step
            self._check_budget()

    def _check_budget(self):
        if len(self.cache) > MAX_BRACKET_SOLVES:
            raise _SolveFailed(f"limiting CG: no change of verdict within "
                               f"{MAX_BRACKET_SOLVES} solves")  # fmt: skip


def _plain_settings(doc) -> dict:
    """The run's settings as the solve stamped them (the document's)."""
    return dict(doc.get("settings") or {})
