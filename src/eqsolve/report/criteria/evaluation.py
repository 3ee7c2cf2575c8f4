"""A criteria set's verdicts on a curve, each through its kind's row (registry.KINDS).

    evaluate(criteria, document, problem=None) -> summary.criteria {"set", "results"}
    evaluate_detailed(criteria, document, problem=None) -> [CriterionResult]
    evaluate_curve(criteria, curve) -> [CriterionResult]     on a Curve (curve.py)
    apply_criteria(document, criteria, problem=None)         summary.criteria and
                                                             summary.heeling_levers set
    check_against_problem(criteria, problem)                 the openings and heeling
                                                             levers it names exist

problem: the Problem as solved, when at hand: its [[heeling_lever]] rows join the
criteria file's, and a "hull" lever area or arm is worked out from its hull
(eqsolve.report.criteria.levers); without it a document's own levers are those of the
criteria file, and a "hull" one is not computable (its verdicts None).
"""

from __future__ import annotations

import math

from eqsolve.errors import InputError
from eqsolve.tables import suggest
from eqsolve.report.criteria.curve import Curve, UnknownLever, UnknownOpening, curve_from_document
from eqsolve.report.criteria.levers import joined_specs, lever_summary, run_levers
from eqsolve.report.criteria.model import CriteriaSet, Criterion, CriterionResult
from eqsolve.report.criteria.registry import KINDS
from eqsolve.report.criteria.verdicts import COMPARE, compare


def evaluate(criteria: CriteriaSet, document: dict, problem=None) -> dict:
    """summary.criteria of `document` (a results document dict) under `criteria`."""
    return {
        "set": criteria.set_id,
        "results": [r.as_dict() for r in evaluate_detailed(criteria, document, problem)],
    }


def curve_with_levers(criteria, document, problem=None) -> Curve:
    """The document's Curve with the run's heeling levers (module doc)."""
    curve = curve_from_document(document)
    curve.levers = run_levers(joined_specs(criteria, problem), document, problem)
    return curve


def evaluate_detailed(criteria: CriteriaSet, document: dict, problem=None
                      ) -> list[CriterionResult]:
    """One CriterionResult per criterion, in the file's order.

    Raises InputError(criteria file, field, ...) when a criterion names an opening the
    document's problem does not have, or a heeling lever the run does not have.
    """
    return evaluate_curve(criteria, curve_with_levers(criteria, document, problem))


def apply_criteria(document: dict, criteria: CriteriaSet, problem=None) -> dict:
    """`document` with summary.criteria and summary.heeling_levers (the criteria's and
    the problem's levers on this curve) set; the same dict, changed in place."""
    curve = curve_with_levers(criteria, document, problem)
    summ = document.setdefault("summary", {})
    summ["criteria"] = {"set": criteria.set_id,
                        "results": [r.as_dict() for r in evaluate_curve(criteria, curve)]}
    summ["heeling_levers"] = lever_summary(curve.levers, curve)
    return document


def evaluate_curve(criteria: CriteriaSet, curve: Curve) -> list[CriterionResult]:
    """evaluate_detailed on a Curve."""
    return [_evaluate_one(criteria, c, curve) for c in criteria.criteria]


def _evaluate_one(criteria, crit: Criterion, curve: Curve) -> CriterionResult:
    try:
        verdict = KINDS[crit.kind].evaluate(crit, curve)
    except (UnknownOpening, UnknownLever) as err:
        raise InputError(criteria.file or criteria.set_id, f"{crit.field}.{err.where}",
                         err.message) from None  # fmt: skip
    ref = verdict.reference_deg
    ref = None if ref is None or not math.isfinite(ref) else float(ref)
    if verdict.passed is not COMPARE:
        return CriterionResult(crit, verdict.value, verdict.passed, verdict.details, ref)
    value = verdict.value
    value = None if value is None or not math.isfinite(value) else float(value)
    return CriterionResult(crit, value, compare(value, crit.limit, crit.comparison),
                           verdict.details, ref)  # fmt: skip


def check_against_problem(criteria: CriteriaSet, problem) -> None:
    """Every opening the criteria name is one of the problem's, and every heeling lever
    one of the criteria file's or the problem's (InputError naming the criterion's field
    otherwise): checked before anything is solved."""
    names = [o.name for o in getattr(problem, "openings", ()) or ()]
    known = ", ".join(names) or "none"
    levers = [s.name for s in joined_specs(criteria, problem)]
    for crit in criteria.criteria:
        for where, name in KINDS[crit.kind].levers(crit):
            if name not in levers:
                raise InputError(criteria.file or criteria.set_id, f"{crit.field}.{where}",
                                 f"no heeling lever named {name!r} in the criteria file or "
                                 f"the problem (levers: {', '.join(levers) or 'none'})"
                                 f"{suggest(name, levers)}")  # fmt: skip
        for where, name in KINDS[crit.kind].openings(crit):
            if name not in names:
                raise InputError(criteria.file or criteria.set_id, f"{crit.field}.{where}",
                                 f"the problem has no opening named {name!r} (openings: "
                                 f"{known})")  # fmt: skip
