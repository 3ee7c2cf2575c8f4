"""A criteria set's verdicts on a curve, each through its kind's row (registry.KINDS).

    evaluate(criteria, document) -> summary.criteria {"set", "results"}
    evaluate_detailed(criteria, document) -> [CriterionResult]
    evaluate_curve(criteria, curve) -> [CriterionResult]     on a Curve (curve.py)
    check_against_problem(criteria, problem)                 the openings it names exist
"""

from __future__ import annotations

import math

from eqsolve.errors import InputError
from eqsolve.report.criteria.curve import Curve, UnknownOpening, curve_from_document
from eqsolve.report.criteria.model import CriteriaSet, Criterion, CriterionResult
from eqsolve.report.criteria.registry import KINDS
from eqsolve.report.criteria.verdicts import COMPARE, compare


def evaluate(criteria: CriteriaSet, document: dict) -> dict:
    """summary.criteria of `document` (a results document dict) under `criteria`."""
    return {
        "set": criteria.set_id,
        "results": [r.as_dict() for r in evaluate_detailed(criteria, document)],
    }


def evaluate_detailed(criteria: CriteriaSet, document: dict) -> list[CriterionResult]:
    """One CriterionResult per criterion, in the file's order.

    Raises InputError(criteria file, field, ...) when a criterion names an opening the
    document's problem does not have.
    """
    return evaluate_curve(criteria, curve_from_document(document))


def evaluate_curve(criteria: CriteriaSet, curve: Curve) -> list[CriterionResult]:
    """evaluate_detailed on a Curve."""
    return [_evaluate_one(criteria, c, curve) for c in criteria.criteria]


def _evaluate_one(criteria, crit: Criterion, curve: Curve) -> CriterionResult:
    try:
        verdict = KINDS[crit.kind].evaluate(crit, curve)
    except UnknownOpening as err:
        raise InputError(criteria.file or criteria.set_id, f"{crit.field}.{err.where}",
                         err.message) from None  # fmt: skip
    if verdict.passed is not COMPARE:
        return CriterionResult(crit, verdict.value, verdict.passed, verdict.details)
    value = verdict.value
    value = None if value is None or not math.isfinite(value) else float(value)
    return CriterionResult(crit, value, compare(value, crit.limit, crit.comparison),
                           verdict.details)  # fmt: skip


def check_against_problem(criteria: CriteriaSet, problem) -> None:
    """Every opening the criteria name is one of the problem's (InputError naming the
    criterion's field otherwise): checked before anything is solved."""
    names = [o.name for o in getattr(problem, "openings", ()) or ()]
    known = ", ".join(names) or "none"
    for crit in criteria.criteria:
        for where, name in KINDS[crit.kind].openings(crit):
            if name not in names:
                raise InputError(criteria.file or criteria.set_id, f"{crit.field}.{where}",
                                 f"the problem has no opening named {name!r} (openings: "
                                 f"{known})")  # fmt: skip
