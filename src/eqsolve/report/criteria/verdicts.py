"""What a criterion kind's evaluation returns, and the comparison most kinds leave to it."""

from __future__ import annotations

from dataclasses import dataclass, field

#: Verdict.passed when the kind leaves the verdict to the comparison of value and limit.
COMPARE = "compare"


@dataclass(frozen=True)
class Verdict:
    """value (in the kind's unit, None: not computable), details (the resolved inputs,
    angles in deg), passed: True, False, None (not decided) or COMPARE, and
    reference_deg: the heel the value is measured from (None: no angle enters it, or
    the curve has no reference heel)."""

    value: float | None
    details: dict = field(default_factory=dict)
    passed: object = COMPARE
    reference_deg: float | None = None


def compare(value, limit, comparison):
    """value against limit by ">=" or "<="; None without a value."""
    if value is None:
        return None
    return bool(value >= limit) if comparison == ">=" else bool(value <= limit)
