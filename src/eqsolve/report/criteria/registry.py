"""The criterion-kind registry: one row per kind, all that depends on the kind.

A new kind is one module with a reader and an evaluation (eqsolve.report.criteria.kinds
shows the built-in ones) and one CriterionKind row in KINDS; the criteria file's reader,
the evaluation and the check of the openings a set names all go through the row.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from eqsolve.report.criteria import kinds as K


def _no_openings(crit) -> list:
    return []


@dataclass(frozen=True)
class CriterionKind:
    """One kind of criterion.

    name     : the `kind` string of a [[criterion]] entry
    label    : what the value is, in words
    unit     : the unit of its value and limit ("" for a ratio)
    keys     : the kind's own keys in the entry (beside the common ones)
    read     : the entry's table (eqsolve.tables.Table) -> the Criterion's params
    evaluate : (Criterion, Curve) -> Verdict (eqsolve.report.criteria.verdicts)
    openings : Criterion -> [(key, opening name)], the openings it names (checked
               against the problem before anything is solved)
    levers   : Criterion -> [(key, lever name)], the heeling levers it names (checked
               against the criteria's and the problem's levers likewise)
    """

    name: str
    label: str
    unit: str
    keys: tuple[str, ...]
    read: Callable
    evaluate: Callable
    openings: Callable = _no_openings
    levers: Callable = _no_openings


KINDS: dict[str, CriterionKind] = {
    k.name: k
    for k in (
        CriterionKind("area", "area under GZ between two ends", "m rad", ("from", "to"),
                      K.read_area, K.area, K.area_openings),
        CriterionKind("gz_at_or_beyond", "the largest GZ at heels >= angle", "m", ("angle",),
                      K.read_gz_at_or_beyond, K.gz_at_or_beyond),
        CriterionKind("angle_of_max_gz", "the heel of the largest GZ, from `from`", "deg",
                      ("from",), K.read_angle_of_max_gz, K.angle_of_max_gz),
        CriterionKind("gm0", "dGZ/dphi at 0", "m", (), K.read_nothing, K.gm0),
        CriterionKind("gm", "dGZ/dphi at `at` (default the equilibrium heel)", "m", ("at",),
                      K.read_gm, K.gm),
        CriterionKind("range_of_positive_stability",
                      "from the equilibrium heel to the vanishing angle on one side", "deg",
                      ("side",), K.read_side, K.range_of_positive_stability),
        CriterionKind("equilibrium_heel", "|equilibrium heel|", "deg", (), K.read_nothing,
                      K.equilibrium_heel),
        CriterionKind("opening_freeboard", "freeboard of an opening at the equilibrium heel",
                      "m", ("opening",), K.read_opening, K.opening_freeboard,
                      K.opening_openings),
        CriterionKind("reserve_buoyancy", "rho V_bags / m_total - 1 (intact bags)", "", (),
                      K.read_nothing, K.reserve_buoyancy),
        CriterionKind("intercept_angle", "heel of the first intercept of GZ and a heeling "
                      "lever, from `from`", "deg", ("lever", "from"), K.read_intercept_angle,
                      K.intercept_angle, K.area_openings_none, K.lever_names),
        CriterionKind("residual_area", "area between GZ and a heeling lever from the first "
                      "intercept to `to`", "m rad", ("lever", "to"), K.read_residual_area,
                      K.residual_area, K.area_openings, K.lever_names),
        CriterionKind("area_ratio", "the weather criterion's area ratio b / a", "",
                      ("lever", "roll_back_deg", "gust_factor", "to"), K.read_area_ratio,
                      K.area_ratio, K.area_openings, K.lever_names),
        CriterionKind("gz_margin_at_intercept", "the largest GZ minus the heeling lever "
                      "beyond the first intercept", "m", ("lever",), K.read_lever,
                      K.gz_margin_at_intercept, K.area_openings_none, K.lever_names),
    )
}  # fmt: skip
