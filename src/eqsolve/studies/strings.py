"""The small readers of a study file: its key checks and its strings (eqsolve.tables)."""

from __future__ import annotations

from eqsolve.errors import InputError
from eqsolve.model import bounds as B
from eqsolve.tables import Table, control_character, describe


def check_keys(src, path, table, allowed):
    """Every key of `table` (at dotted `path`) in `allowed` (eqsolve.tables wording)."""
    Table(src, path, table).check_keys(allowed)


def string(src, fld, v, nonempty=True):
    """A string value; names (every field but description) on one line, at most
    MAX_NAME_CHARS long (the problem's path excepted)."""
    if not isinstance(v, str):
        raise InputError(src, fld, f"must be a string, got {describe(v)}")
    if nonempty and not v.strip():
        raise InputError(src, fld, "must not be empty")
    if fld != "description":
        # names become case ids, summary columns and table rows: one line each
        bad = control_character(v)
        if bad is not None:
            raise InputError(src, fld, f"contains the control character {bad!r}")
        if len(v) > B.MAX_NAME_CHARS and fld != "problem":
            raise InputError(src, fld, f"is {len(v)} characters long, more than the limit "
                             f"of {B.MAX_NAME_CHARS}")  # fmt: skip
    elif len(v) > B.MAX_DESCRIPTION_CHARS:
        raise InputError(src, fld, f"is {len(v)} characters long, more than the limit of "
                         f"{B.MAX_DESCRIPTION_CHARS}")  # fmt: skip
    return v
