"""A criteria set, its criteria and their verdicts: the data, nothing computed."""

from __future__ import annotations

from dataclasses import dataclass, field

COMPARISONS = (">=", "<=")


@dataclass(frozen=True)
class Criterion:
    """One criterion of a set.

    name       : unique in the set; the `name` of its result
    kind       : a name in eqsolve.report.criteria.registry.KINDS
    limit      : in the kind's unit (its row's `unit`)
    comparison : ">=" (value must be at least limit) or "<="
    params     : the kind's parameters, as its row's reader gives them: area
                 {"from": End, "to": End} (an End is a tuple of float angles,
                 "vanishing" and "opening:NAME" strings, its value the smallest),
                 gz_at_or_beyond {"angle": deg}, range_of_positive_stability
                 {"side": "positive" | "negative"}, opening_freeboard {"opening": NAME}
    field      : where it sits in its file, "criterion[2]", for error messages
    """

    name: str
    kind: str
    limit: float
    comparison: str
    params: dict = field(default_factory=dict)
    description: str = ""
    field: str = ""


@dataclass(frozen=True)
class CriteriaSet:
    """A criteria file, read and validated.

    set_id   : what summary.criteria.set says: the bundled set's name, or the file as given
    title    : the file's `name`
    source   : the file's `source` (the rule it transcribes), "" when not given
    file     : the file read (a Path), for errors found when evaluating
    levers   : its [[heeling_lever]] rows (eqsolve.model.levers.LeverSpec)
    """

    set_id: str
    title: str
    criteria: tuple[Criterion, ...]
    description: str = ""
    source: str = ""
    file: str = ""
    levers: tuple = ()

    def limits(self) -> dict:
        """{criterion name: limit}."""
        return {c.name: c.limit for c in self.criteria}


@dataclass(frozen=True)
class CriterionResult:
    """One verdict. value None: not computable; passed None: not decided (package doc).

    details: the resolved inputs, e.g. {"from_deg", "to_deg"} for an area, {"heel_deg"}
             for the heel a value was read at; angles in deg.
    """

    criterion: Criterion
    value: float | None
    passed: bool | None
    details: dict = field(default_factory=dict)
    reference_deg: float | None = None  # the heel the value is measured from

    @property
    def margin(self) -> float | None:
        """value - limit for >=, limit - value for <=; >= 0 passes; None without a value."""
        if self.value is None:
            return None
        c = self.criterion
        return self.value - c.limit if c.comparison == ">=" else c.limit - self.value

    @property
    def unit(self) -> str | None:
        """The unit of the value and the limit (the kind's row; "" for a ratio)."""
        from eqsolve.report.criteria.registry import KINDS  # the registry imports kinds

        row = KINDS.get(self.criterion.kind)
        return None if row is None else row.unit

    def as_dict(self) -> dict:
        return {
            "name": self.criterion.name,
            "value": self.value,
            "limit": self.criterion.limit,
            "unit": self.unit,
            "pass": self.passed,
            "reference_deg": self.reference_deg,
        }
