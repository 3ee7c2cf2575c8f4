"""Stability criteria as data (docs/criteria.md): a criteria file, and its verdicts on a curve.

Pure: the only I/O is reading a criteria TOML file in `load_criteria`; nothing prints.

model.py       Criterion, CriteriaSet, CriterionResult: the data
reading.py     the criteria file -> CriteriaSet (the shared table reader, eqsolve.tables)
registry.py    KINDS: one row per criterion kind (its keys, reader, evaluation, label, unit)
kinds.py       the built-in kinds' readers and evaluations
curve.py       CurveInput / Curve, what a kind is evaluated on; curve_from_document
verdicts.py    Verdict, what an evaluation returns; compare
evaluation.py  evaluate, evaluate_detailed, evaluate_curve, apply_criteria,
               check_against_problem
levers.py      the run's heeling levers (the criteria file's and the problem's) and the
               summary's heeling_levers

    load_criteria(name_or_path) -> CriteriaSet      a bundled set's name or a TOML file
    evaluate(criteria, document, problem=None) -> dict   summary.criteria of a results
        document: {"set": name or file, "results": [{"name", "value", "limit", "pass",
        "reference_deg"}]}
    apply_criteria(document, criteria, problem=None)     summary.criteria and
        summary.heeling_levers set in the document
    evaluate_detailed(criteria, document) -> list[CriterionResult]   the same with the
        resolved angles of each criterion (what a plot shades and marks)

A criterion compares one value of the curve with a limit (`>=` or `<=`). The bundled
kinds (registry.KINDS), their parameters and units (angles in deg on the outside, areas
in m rad):

    area                         integral of GZ d(phi) between `from` and `to`   m rad
    gz_at_or_beyond              the largest GZ at the heels >= `angle`          m
    angle_of_max_gz              the heel of the largest GZ, from `from`         deg
    gm                           dGZ/dphi at `at` (default the equilibrium)      m
    gm0                          dGZ/dphi at 0 (the summary's gm0_m)             m
    range_of_positive_stability  from the equilibrium heel to the vanishing
                                 angle on `side` (positive, default, or negative) deg
    equilibrium_heel             |equilibrium heel|                               deg
    opening_freeboard            freeboard of `opening` at the equilibrium heel   m
    reserve_buoyancy             rho V_bags / m_total - 1 (intact bags' design
                                 volumes)                                         -
    intercept_angle              first intercept of GZ and `lever`, from `from`   deg
    residual_area                integral of GZ - l from the first intercept to
                                 `to` (default the second intercept)              m rad
    area_ratio                   the weather criterion's b / a (IS Code 2.3.1)    -
    gz_margin_at_intercept       max (GZ - l) beyond the first intercept          m

Every value is measured from the curve's reference heel, its equilibrium (0 when the
heels asked bracket none), where its keys say "equilibrium"; each result reports it as
reference_deg (docs/criteria.md).

An end of an area (`from`, `to`) is an angle in deg, "equilibrium" or "equilibrium+N"
(N deg beyond the reference heel), "vanishing" (the angle of vanishing stability), "opening:NAME" (the heel at which that opening immerses on the positive side),
or an array of those meaning the smallest, as the IMO code's "40 deg or the angle of
flooding if less": to = [40.0, "opening:door"].

Values come from the document's summary where it has them (equilibrium_heel_deg, sides,
openings, reserve_buoyancy, ...) and are computed from its converged states where it does
not, with the same definitions. A value the heels asked do not reach is None and so is
its verdict (pass None): nothing is extrapolated. Two bounds are used, being certain:
a vanishing angle or an opening immersion not reached within the heels asked lies beyond
the last heel (so min(40, "vanishing") is 40 when the curve reaches 40 and stays positive),
and a range of positive stability that reaches past the last heel passes a `>=` limit the
heels asked already cover (its value stays None).
"""

from eqsolve.report.criteria.curve import Curve, CurveInput, curve_from_document
from eqsolve.report.criteria.evaluation import (
    apply_criteria, check_against_problem, evaluate, evaluate_curve, evaluate_detailed,
)  # fmt: skip
from eqsolve.report.criteria.model import COMPARISONS, CriteriaSet, Criterion, CriterionResult
from eqsolve.report.criteria.reading import (
    DEFAULT_SET, MAX_CRITERIA, MAX_CRITERIA_BYTES, MAX_LIMIT, bundled_limits, bundled_sets,
    criteria_from_data, load_criteria, parse_criteria,
)  # fmt: skip
from eqsolve.report.criteria.registry import KINDS, CriterionKind

__all__ = [
    "COMPARISONS", "DEFAULT_SET", "KINDS", "MAX_CRITERIA", "MAX_CRITERIA_BYTES", "MAX_LIMIT",
    "CriteriaSet", "Criterion", "CriterionKind", "CriterionResult", "Curve", "CurveInput",
    "apply_criteria", "bundled_limits", "bundled_sets", "check_against_problem", "criteria_from_data",
    "curve_from_document", "evaluate", "evaluate_curve", "evaluate_detailed",
    "load_criteria", "parse_criteria",
]
