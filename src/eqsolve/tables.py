"""The one reader of TOML tables: the values of a parsed file, checked, in one wording.

The problem file (eqsolve.model), a criteria file (eqsolve.report.criteria) and a study
file (eqsolve.studies.study_file) read their tables through Table, so that an unknown
key, a missing key, a wrong type or a value out of range reads the same in each:

    unknown key 'radus'; did you mean 'radius'?
    unknown key 'colour' (keys here: name, kind, limit, comparison, description)
    required key is missing
    must be a number, got string 'ten'
    must be > 0, got -1

Every failure is InputError(file, FIELD, message), FIELD the dotted path of the value
in the file (`bag[2].radius`, `criterion[0].limit`, `axes.pressure[1]`). The guarded
reading of the file itself (a regular file, UTF-8, bounded nesting) is eqsolve.readers.

    Table(file, path, data)     one table: field(key), error(key, message),
                                check_keys(allowed), number, string, boolean, table,
                                tables, get
    as_number(file, field, v)   a finite float, else InputError
    check_range(...)            a finite float within bounds, else InputError
    describe(v)                 a TOML user's name for a value's type, with the value
    suggest(word, choices)      "; did you mean 'x'?" or ""
"""

from __future__ import annotations

import difflib
import json
import math
import re
from pathlib import Path

from eqsolve.errors import InputError

#: The default of a key that must be given.
MISSING = object()
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def suggest(word, choices) -> str:
    """The one wording of a suggestion: "; did you mean 'x'?" for the closest of
    `choices`, or "" when none is close."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def describe(value) -> str:
    """A TOML user's name for a value's type, with the value when short."""
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, int):
        return f"integer {value}"
    if isinstance(value, float):
        return f"float {value}"
    if isinstance(value, str):
        return f"string {value!r}" if len(value) <= 60 else f"a string of {len(value)} characters"
    if isinstance(value, list):
        return f"an array of {len(value)} value{'s' if len(value) != 1 else ''}"
    if isinstance(value, dict):
        return "a table"
    return f"{type(value).__name__} {value}"  # TOML dates and times


def as_number(file, field, value) -> float:
    """`value` as a finite float, else InputError(file, field, ...)."""
    # bool is an int in Python; `true` for a length is a mistake, not 1.0.
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(file, field, f"must be a number, got {describe(value)}")
    try:
        out = float(value)
    except OverflowError:
        raise InputError(file, field, f"integer {value} is too large")
    if not math.isfinite(out):
        raise InputError(file, field, f"must be a finite number, got {value}")
    return out


def check_range(file, field, value, gt=None, ge=None, lt=None, le=None, why=None):
    """`value` as a finite float within the bounds given (the first broken one is
    reported; `why` explains a lower bound), else InputError naming field. An upper
    bound `le` is a documented physical bound."""
    value = as_number(file, field, value)
    bad = (
        (gt is not None and not value > gt and f"> {gt:g}")
        or (ge is not None and not value >= ge and f">= {ge:g}")
        or (lt is not None and not value < lt and f"< {lt:g}")
    )
    if bad:
        if gt is not None and lt is not None:
            bad = f"in ({gt:g}, {lt:g})"
        tail = f": {why}" if why else ""
        raise InputError(file, field, f"must be {bad}, got {value:g}{tail}")
    if le is not None and not value <= le:
        raise InputError(file, field, f"must be <= {le:g} (the documented bound), got {value:g}")
    return value


def control_character(text: str):
    """The first control character of `text`, or None: names print on one line."""
    return next((c for c in text if ord(c) < 32 or ord(c) == 127), None)


def unknown_key(key, allowed) -> str:
    """The message of a key that is not one of `allowed`: the closest key when one is
    close, else the keys that are."""
    hint = suggest(key, allowed)
    if hint:
        return f"unknown key {key!r}{hint}"
    return f"unknown key {key!r} (keys here: {', '.join(allowed) or 'none'})"


class Table:
    """One TOML table being read: the file, its dotted path in the file, its data."""

    def __init__(self, file, path: str, data):
        self.file = file if isinstance(file, (str, Path)) else str(file)
        self.path = path
        self.data = data

    def child(self, path: str, data) -> "Table":
        """A table below this one, of this table's class."""
        return type(self)(self.file, path, data)

    def field(self, key) -> str:
        """The dotted path of `key`; an int key is an index, `[i]`."""
        if isinstance(key, int):
            return f"{self.path}[{key}]"
        # A key that is not a bare TOML key (spaces, dots, control characters) is shown
        # quoted, as TOML writes it, so the field stays unambiguous and on one line.
        if not _BARE_KEY.fullmatch(key):
            key = json.dumps(key)
        return f"{self.path}.{key}" if self.path else key

    def error(self, key, message: str) -> InputError:
        return InputError(self.file, self.field(key), message)

    def check_keys(self, allowed, others=None, what=None) -> None:
        """Every key of the table is in `allowed`; else an error naming the first stray key.

        others : {kind: keys} so that a key valid only for another kind says so;
                 `what` names this table's kind then ("a sphere bag", "kind area").
        """
        for key in self.data:
            if key in allowed:
                continue
            owners = [k for k, keys in (others or {}).items() if key in keys]
            if owners:
                raise self.error(key, f"not a key of {what} (it belongs to kind"
                                 f"{'s' if len(owners) > 1 else ''} {', '.join(owners)})")
            raise self.error(key, unknown_key(key, allowed))

    def get(self, key, default=MISSING, missing="required key is missing"):
        """The raw value of `key`; `default` when absent, an error `missing` when the
        key is required (default MISSING)."""
        if key in self.data:
            return self.data[key]
        if default is MISSING:
            raise self.error(key, missing)
        return default

    def number(self, key, default=MISSING, gt=None, ge=None, lt=None, le=None, why=None):
        """A finite number within the bounds given (check_range); `default` when absent."""
        value = self.get(key, default)
        if key not in self.data:
            return value
        return check_range(self.file, self.field(key), value, gt, ge, lt, le, why)

    def string(self, key, default=MISSING, nonempty=True, choices=None, max_chars=None,
               printable=False):
        """A string of at most max_chars characters (None: no limit); nonempty: not
        blank; choices: one of them; printable: no control characters."""
        value = self.get(key, default)
        if key not in self.data:
            return value
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {describe(value)}")
        if max_chars is not None and len(value) > max_chars:
            raise self.error(
                key, f"is {len(value)} characters long, more than the limit of {max_chars}"
            )
        if nonempty and not value.strip():
            raise self.error(key, "must not be empty")
        if printable and control_character(value) is not None:
            raise self.error(key, f"contains the control character {control_character(value)!r}")
        if choices is not None and value not in choices:
            raise self.error(
                key, f"must be one of {', '.join(choices)}, got {value!r}{suggest(value, choices)}"
            )
        return value

    def boolean(self, key, default=MISSING):
        value = self.get(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {describe(value)}")
        return value

    def table(self, key, required):
        """The table at `key` (a Table of this class), None when absent and not required."""
        if key not in self.data:
            if required:
                raise self.error(key, f"required table [{self.field(key)}] is missing")
            return None
        value = self.data[key]
        if not isinstance(value, dict):
            raise self.error(key, f"must be a table [{self.field(key)}], got {describe(value)}")
        return self.child(self.field(key), value)

    def tables(self, key):
        """The array of tables at `key` ([[key]]), [] when absent."""
        value = self.data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(
                key, f"must be an array of tables, written [[{key}]], got {describe(value)}"
            )
        return [self.child(f"{self.field(key)}[{i}]", v) for i, v in enumerate(value)]
