"""The Python API: load a problem, solve a curve, take the results away.

    import eqsolve
    problem = eqsolve.load_problem("file.toml")      # or eqsolve.bundled_problem()
    curve = eqsolve.solve(problem, heels="0:5:90", method="nlp")
    curve.states, curve.summary, curve.to_dict(), curve.to_dataframe(), curve.plot(),
    curve.write("DIR")

The command line runs through the same `solve`, so a curve from Python and one from
`eqsolve ... --json` are the same document. Bad arguments raise eqsolve.InputError with
the argument named (source "argument"); the command line names its own options instead.
docs/api.md has a worked example.
"""

from __future__ import annotations

import copy
import io
import importlib.resources
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Optional

from eqsolve.errors import InputError
from eqsolve.heels import FREE, parse_heels
from eqsolve.methods import registry
from eqsolve.methods.records import CurveOutcome
from eqsolve.model import loader
from eqsolve.model.checks import check_physics
from eqsolve.model.problem import Problem
from eqsolve.report import files
from eqsolve.report.criteria import DEFAULT_SET, CriteriaSet, evaluate, load_criteria
from eqsolve.report.document import build_document

BUNDLED_PROBLEM = "ac313_1to5.toml"  # package data, eqsolve/problems/
API = "argument"


def load_problem(path) -> Problem:
    """The problem in the TOML file at `path`, validated (fields and physical checks)."""
    return loader.load_problem(path, check=True)


def bundled_problem() -> Problem:
    """The bundled model: the documented 1:5 AC313 reconstruction (docs/model.md)."""
    ref = importlib.resources.files("eqsolve").joinpath("problems", BUNDLED_PROBLEM)
    if not ref.is_file():
        raise InputError(f"<bundled>/{BUNDLED_PROBLEM}", "file",
                         "the bundled problem is missing from this installation")  # fmt: skip
    with importlib.resources.as_file(ref) as real:
        return loader.load_problem(real, check=True)


@dataclass(frozen=True)
class LoadCase:
    """What a run changes on the file's problem, as the command line and studies give it.

    pressure  : None, a gauge pressure for every bag (Pa), or {bag name: Pa}
    failed    : names of failed bags
    rigid     : every bag rigid at its design shape
    """

    pressure: object = None
    failed: tuple = ()
    rigid: bool = False

    def apply(self, problem: Problem, method: str, source: str = API,
              fields: Mapping[str, str] | None = None, max_elements=None) -> Problem:
        """The problem of this load case, physically checked; errors name `fields`."""
        fields = {"pressure": "pressure", "failed": "failed", **(fields or {})}
        # failed first: a pressure given for a failed bag is then refused (it holds no gas)
        if self.failed:
            problem = problem.with_failed(self.failed, source=source, field=fields["failed"])
        if self.pressure is not None:
            problem = problem.with_pressure(self.pressure, source=source,
                                            field=fields["pressure"])
        if self.rigid:
            problem = problem.with_rigid_bags()
        check_physics(problem, max_elements=max_elements)
        return problem

    def settings(self, method: str) -> dict:
        """The load-case part of the stamped settings."""
        p = self.pressure
        return {
            "rigid": bool(self.rigid or method == "drainage"),
            "pressure_override_Pa": dict(p) if isinstance(p, Mapping) else p,
            "failed_bags": list(self.failed),
        }


@dataclass
class Curve:
    """A solved stability curve: the results document and what is needed to write it.

    document : the results document (what curve.json holds), states in ascending heel
    outcome  : the methods' CurveOutcome (world meshes, relax histories) for write()
    problem  : the problem as solved (after the load case)
    """

    document: dict
    outcome: CurveOutcome
    problem: Problem

    @property
    def states(self) -> list:
        return self.document["states"]

    @property
    def summary(self) -> dict:
        return self.document["summary"]

    @property
    def method(self) -> str:
        return self.document["method"]

    def to_dict(self) -> dict:
        """The results document, equal to DIR/curve.json (a copy)."""
        return copy.deepcopy(self.document)

    def to_dataframe(self):
        """One row per state, the columns of curve.csv (needs pandas: eqsolve[dataframe])."""
        try:
            import pandas as pd  # optional dependency
        except ImportError as err:
            raise ImportError("Curve.to_dataframe needs pandas: pip install "
                              "'eqsolve[dataframe]'") from err  # fmt: skip
        text = files.curve_csv(self.states)
        return pd.read_csv(io.StringIO(text), true_values=["true"], false_values=["false"])

    def plot(self):
        """The curve figure (curve.png) as a matplotlib Figure."""
        return files.curve_figure(self.document)

    def write(self, out_dir, export_meshes: bool = False) -> list:
        """The files of --out DIR; returns the paths written."""
        return files.write_results(Path(out_dir), self.document, self.outcome,
                                   export_meshes=export_meshes)  # fmt: skip


def solve(
    problem: Problem,
    heels="0:5:90",
    method: str = "nlp",
    rigid: bool = False,
    pressure=None,
    failed=(),
    heeling_moment: Optional[float] = None,
    sensitivity: bool = False,
    progress: Optional[Callable] = None,
    settings: Optional[dict] = None,
    criteria=None,
    *,
    max_elements: Optional[int] = None,
    source: str = API,
    fields: Optional[Mapping[str, str]] = None,
    heel_spec: Optional[str] = None,
) -> Curve:
    """Solve the stability curve of `problem` and return it as a Curve.

    heels          : a SPEC string ("0:5:90", "0,10,35"), a list of degrees, or "free"
    method         : a name of eqsolve.methods.registry.METHODS
    rigid          : every bag rigid
    pressure       : None, Pa for every bag, or {bag name: Pa}
    failed         : names of failed bags (no gas; their mass stays on the body)
    heeling_moment : N m about the world +x axis, only with heels="free"
    sensitivity    : the pressure derivatives of every state (methods that give them)
    progress       : callable(done, total, heel_deg) or None
    settings       : further method settings by name (the registry's table)
    criteria       : a bundled criteria set's name, a criteria file, or a loaded
                     CriteriaSet; None is the default set (docs/criteria.md)
    max_elements   : the cap on mesh triangles (None: the documented default)
    source, fields : how errors name the input (the command line passes its options)
    """
    fields = {"heels": "heels", "method": "method", "heeling_moment": "heeling_moment",
              "sensitivity": "sensitivity", **(fields or {})}  # fmt: skip
    if not isinstance(problem, Problem):
        raise InputError(source, "problem", "must be an eqsolve Problem (eqsolve.load_problem)")
    if method not in registry.METHODS:
        raise InputError(source, fields["method"], f"unknown method {method!r} "
                         f"(one of {', '.join(registry.METHODS)})")  # fmt: skip
    m = registry.METHODS[method]
    heel_list = parse_heels(heels, source, fields["heels"], allow_free=True)
    if heeling_moment is not None and heel_list != FREE:
        raise InputError(source, fields["heeling_moment"], "needs heels 'free' (the heel is "
                         "then the unknown that the moment sets)")  # fmt: skip
    given = dict(settings or {})
    if sensitivity:
        if m.setting("sensitivity") is None:
            raise InputError(source, fields["sensitivity"],
                             f"method {method} gives no sensitivities (nlp does)")
        given["sensitivity"] = True
    criteria_set = criteria if isinstance(criteria, CriteriaSet) else load_criteria(
        DEFAULT_SET if criteria is None else criteria)  # fmt: skip
    case = LoadCase(pressure, tuple(failed or ()), bool(rigid))
    solved = case.apply(problem, method, source, fields, max_elements)
    resolved = m.resolve(given, source)
    if heel_list == FREE:
        solve_free = getattr(m, "solve_free", None)
        if solve_free is None:
            raise InputError(source, fields["heels"], f"method {method} cannot solve a free "
                             "heel (nlp and drainage can)")  # fmt: skip
        moment = 0.0 if heeling_moment is None else _finite(heeling_moment, source,
                                                            fields["heeling_moment"])
        outcome = registry.solve_free(solved, method, resolved, moment, progress)
    else:
        outcome = registry.solve_curve(solved, heel_list, method, resolved, progress)
    stamped = {
        **case.settings(method),
        "heel_spec": heel_spec if heel_spec is not None else _spec_text(heels),
        "heeling_moment_Nm": None if heeling_moment is None else float(heeling_moment),
        **resolved,
    }
    document = build_document(solved, method, outcome, stamped)
    document["summary"]["criteria"] = evaluate(criteria_set, document)
    return Curve(document, outcome, solved)


def _finite(value, source, field) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if isinstance(value, bool) or not abs(v) < float("inf"):
        raise InputError(source, field, f"must be a finite number (N m), got {value!r}")
    return v


def _spec_text(heels) -> str:
    if isinstance(heels, (list, tuple)):
        return ",".join(f"{float(h):g}" for h in heels)
    return str(heels)
