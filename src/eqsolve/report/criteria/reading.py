"""Read a criteria file (docs/criteria.md) into a CriteriaSet.

    load_criteria(name_or_path)           a bundled set's name or a TOML file
    parse_criteria(text, file)            TOML text
    criteria_from_data(data, file)        the parsed tables
    bundled_sets()                        the names of the bundled sets
    bundled_limits(name)                  {criterion name: limit} of a bundled set

The file is read by the guarded reader (eqsolve.readers) and its tables by the shared
table reader (eqsolve.tables): the common keys of an entry here, the kind's own keys by
its row's reader (eqsolve.report.criteria.registry). InputError(file, field, ...) only.
"""

from __future__ import annotations

import functools
import importlib.resources
from pathlib import Path

from eqsolve import readers
from eqsolve.errors import InputError
from eqsolve.model.levers import read_levers
from eqsolve.report.criteria.model import COMPARISONS, CriteriaSet, Criterion
from eqsolve.report.criteria.registry import KINDS
from eqsolve.tables import Table, as_number, suggest

DEFAULT_SET = "imo-2008-is-2.2"
MAX_CRITERIA_BYTES = 1 << 20  # 1 MiB, as a problem file; the bundled sets are 2 kB
MAX_CRITERIA = 1000  # criteria in one set
MAX_NAME_CHARS = 256  # a name, source or opening, as a problem file's names
MAX_DESCRIPTION_CHARS = 10_000
MAX_LIMIT = 1.0e6  # |limit| in its kind's unit (m rad, m, deg, -): far beyond any rule
TOP_KEYS = ("name", "description", "source", "criterion", "heeling_lever")
COMMON_KEYS = ("name", "kind", "limit", "comparison", "description")


def bundled_sets() -> tuple[str, ...]:
    """The names of the bundled criteria sets (eqsolve/criteria/*.toml)."""
    root = importlib.resources.files("eqsolve").joinpath("criteria")
    return tuple(sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml")))


@functools.lru_cache(maxsize=None)
def bundled_limits(name: str = DEFAULT_SET) -> dict:
    """{criterion name: limit} of the bundled set `name`: the one place a figure or a
    table finds a bundled rule's numbers."""
    return load_criteria(name).limits()


def load_criteria(name_or_path) -> CriteriaSet:
    """The criteria set named (a bundled set) or in the TOML file at `name_or_path`.

    A string that names an existing file, or ends in .toml, or contains a path separator
    is a file (relative to the working directory); any other string a bundled set's name.
    Raises InputError(file, field, message) only.
    """
    text = str(name_or_path)
    is_path = isinstance(name_or_path, Path) or text.endswith(".toml") or "/" in text
    if not is_path and not Path(text).is_file():
        names = bundled_sets()
        if text not in names:
            raise InputError(text, "criteria", "not a criteria file and not a bundled set"
                             f"{suggest(text, names)} (bundled: {', '.join(names)})")
        ref = importlib.resources.files("eqsolve").joinpath("criteria", f"{text}.toml")
        data = readers.parse_toml(ref.read_bytes(), f"{text}.toml")
        return criteria_from_data(data, f"{text}.toml", set_id=text)
    # the problem file's guards: a regular file, the size cap, UTF-8, bounded nesting
    # and integers (a FIFO or /dev/zero is refused at once)
    path = readers.resolved(text, "criteria file")
    data, _ = readers.read_toml(path, "criteria file", MAX_CRITERIA_BYTES)
    return criteria_from_data(data, text, set_id=text)


def parse_criteria(text: str, file: str, set_id: str | None = None) -> CriteriaSet:
    """The criteria set in TOML `text`; `file` names it in errors (InputError only)."""
    data = readers.parse_toml(str(text).encode("utf-8", "surrogatepass"), file)
    return criteria_from_data(data, file, set_id)


def criteria_from_data(data: dict, file: str, set_id: str | None = None) -> CriteriaSet:
    """The criteria set of a parsed criteria file (InputError only)."""
    top = Table(file, "", data)
    top.check_keys(TOP_KEYS)
    title = top.string("name", max_chars=MAX_NAME_CHARS, printable=True)
    description = _optional(top, "description", printable=False)
    source = _optional(top, "source", printable=True)
    levers = read_levers(top)
    criteria, seen = [], set()
    for entry in _entries(top):
        c = _criterion(entry)
        if c.name in seen:
            raise entry.error("name", f"duplicate criterion name {c.name!r}")
        seen.add(c.name)
        criteria.append(c)
    return CriteriaSet(set_id or file, title, tuple(criteria), description, source, file,
                       levers)


def _optional(t, key, printable) -> str:
    """An optional free text of at most MAX_DESCRIPTION_CHARS, "" when absent."""
    return t.string(key, default="", nonempty=False, max_chars=MAX_DESCRIPTION_CHARS,
                    printable=printable)  # fmt: skip


def _entries(top):
    rows = top.data.get("criterion")
    if rows is None:
        raise top.error("criterion", "no [[criterion]] table: a set needs at least one")
    if not isinstance(rows, list) or not rows or not all(isinstance(r, dict) for r in rows):
        raise top.error("criterion", "must be an array of tables, written [[criterion]]")
    if len(rows) > MAX_CRITERIA:
        raise top.error("criterion", f"{len(rows)} criteria, more than the limit of "
                        f"{MAX_CRITERIA}")  # fmt: skip
    return top.tables("criterion")


def _kind(t):
    names = tuple(KINDS)
    kind = t.get("kind", missing=f"required key is missing (one of {', '.join(names)})")
    if not isinstance(kind, str) or kind not in KINDS:
        raise t.error("kind", f"unknown criterion kind {kind!r}{suggest(kind, names)} "
                      f"(one of {', '.join(names)})")  # fmt: skip
    return KINDS[kind]


def _criterion(t) -> Criterion:
    """One [[criterion]] entry: the common keys here, the kind's through its row."""
    kind = _kind(t)
    others = {k.name: k.keys for k in KINDS.values() if k.name != kind.name}
    t.check_keys(COMMON_KEYS + kind.keys, others, f"kind {kind.name}")
    name = t.string("name", max_chars=MAX_NAME_CHARS, printable=True)
    description = _optional(t, "description", printable=False)
    comparison = t.get("comparison", missing="required key is missing (\">=\" or \"<=\")")
    if comparison not in COMPARISONS:
        raise t.error("comparison", f"must be \">=\" or \"<=\", got {comparison!r}")
    limit = as_number(t.file, t.field("limit"), t.get("limit"))
    if not abs(limit) <= MAX_LIMIT:
        raise t.error("limit", f"must be within +-{MAX_LIMIT:g} (the documented bound), "
                      f"got {limit:g}")  # fmt: skip
    return Criterion(name, kind.name, limit, comparison, kind.read(t), description, t.path)
