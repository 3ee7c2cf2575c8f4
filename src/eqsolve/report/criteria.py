"""Stability criteria as data (docs/criteria.md): a criteria file, and its verdicts on a curve.

Pure: the only I/O is reading a criteria TOML file in `load_criteria`; nothing prints.

    load_criteria(name_or_path) -> CriteriaSet      a bundled set's name or a TOML file
    evaluate(criteria, document) -> dict             summary.criteria of the results document:
        {"set": name or file, "results": [{"name", "value", "limit", "pass"}]}
    evaluate_detailed(criteria, document) -> list[CriterionResult]   the same with the
        resolved angles of each criterion (what a plot shades and marks)

A criterion compares one value of the curve with a limit (`>=` or `<=`). The kinds, their
parameters and units (angles in deg on the outside, areas in m rad):

    area                         integral of GZ d(phi) between `from` and `to`   m rad
    gz_at_or_beyond              the largest GZ at the heels >= `angle`          m
    angle_of_max_gz              the heel of the largest GZ                      deg
    gm0                          dGZ/dphi at 0 (the summary's gm0_m)             m
    range_of_positive_stability  from the equilibrium heel to the vanishing
                                 angle on `side` (positive, default, or negative) deg
    equilibrium_heel             |equilibrium heel|                               deg
    opening_freeboard            freeboard of `opening` at the equilibrium heel   m
    reserve_buoyancy             rho V_bags / m_total - 1 (intact bags' design
                                 volumes)                                         -

An end of an area (`from`, `to`) is an angle in deg, "vanishing" (the angle of vanishing
stability), "opening:NAME" (the heel at which that opening immerses on the positive side),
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

from __future__ import annotations

import difflib
import importlib.resources
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from eqsolve import readers
from eqsolve.errors import InputError
from eqsolve.report import stability
from eqsolve.report.stability import HEEL_TOL_DEG

DEFAULT_SET = "imo-2008-is-2.2"
MAX_CRITERIA_BYTES = 1 << 20  # 1 MiB, as a problem file; the bundled sets are 2 kB
MAX_CRITERIA = 1000  # criteria in one set
MAX_NAME_CHARS = 256  # a name, source or opening, as a problem file's names
MAX_DESCRIPTION_CHARS = 10_000
MAX_LIMIT = 1.0e6  # |limit| in its kind's unit (m rad, m, deg, -): far beyond any rule
COMPARISONS = (">=", "<=")
TOP_KEYS = ("name", "description", "source", "criterion")
COMMON_KEYS = ("name", "kind", "limit", "comparison", "description")
KIND_KEYS = {
    "area": ("from", "to"),
    "gz_at_or_beyond": ("angle",),
    "angle_of_max_gz": (),
    "gm0": (),
    "range_of_positive_stability": ("side",),
    "equilibrium_heel": (),
    "opening_freeboard": ("opening",),
    "reserve_buoyancy": (),
}
KINDS = tuple(KIND_KEYS)
UNITS = {
    "area": "m rad",
    "gz_at_or_beyond": "m",
    "angle_of_max_gz": "deg",
    "gm0": "m",
    "range_of_positive_stability": "deg",
    "equilibrium_heel": "deg",
    "opening_freeboard": "m",
    "reserve_buoyancy": "",
}
SIDES = ("positive", "negative")
VANISHING = "vanishing"
OPENING_PREFIX = "opening:"


# --------------------------------------------------------------------------- model


@dataclass(frozen=True)
class Criterion:
    """One criterion of a set.

    name       : unique in the set; the `name` of its result
    kind       : one of KINDS
    limit      : in the kind's unit (UNITS)
    comparison : ">=" (value must be at least limit) or "<="
    params     : the kind's parameters: area {"from": End, "to": End} (an End is a tuple
                 of float angles, "vanishing" and "opening:NAME" strings, its value the
                 smallest), gz_at_or_beyond {"angle": deg}, range_of_positive_stability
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
    """

    set_id: str
    title: str
    criteria: tuple[Criterion, ...]
    description: str = ""
    source: str = ""
    file: str = ""


@dataclass(frozen=True)
class CriterionResult:
    """One verdict. value None: not computable; passed None: not decided (module doc).

    details: the resolved inputs, e.g. {"from_deg", "to_deg"} for an area, {"heel_deg"}
             for the heel a value was read at; angles in deg.
    """

    criterion: Criterion
    value: float | None
    passed: bool | None
    details: dict = field(default_factory=dict)

    @property
    def margin(self) -> float | None:
        """value - limit for >=, limit - value for <=; >= 0 passes; None without a value."""
        if self.value is None:
            return None
        c = self.criterion
        return self.value - c.limit if c.comparison == ">=" else c.limit - self.value

    def as_dict(self) -> dict:
        return {
            "name": self.criterion.name,
            "value": self.value,
            "limit": self.criterion.limit,
            "pass": self.passed,
        }


# --------------------------------------------------------------------------- loading


def bundled_sets() -> tuple[str, ...]:
    """The names of the bundled criteria sets (eqsolve/criteria/*.toml)."""
    root = importlib.resources.files("eqsolve").joinpath("criteria")
    return tuple(sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml")))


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
            raise InputError(text, "criteria", "not a criteria file and not a bundled set "
                             f"{_suggest(text, names)}(bundled: {', '.join(names)})")  # fmt: skip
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
    _check_keys(file, "", data, TOP_KEYS)
    title = _string(file, "name", data, required=True)
    description = _string(file, "description", data, required=False)
    source = _string(file, "source", data, required=False)
    rows = data.get("criterion")
    if rows is None:
        raise InputError(file, "criterion", "no [[criterion]] table: a set needs at least one")
    if not isinstance(rows, list) or not rows or not all(isinstance(r, dict) for r in rows):
        raise InputError(file, "criterion", "must be an array of tables, written [[criterion]]")
    if len(rows) > MAX_CRITERIA:
        raise InputError(file, "criterion", f"{len(rows)} criteria, more than the limit of "
                         f"{MAX_CRITERIA}")  # fmt: skip
    criteria = []
    seen = set()
    for i, row in enumerate(rows):
        c = _criterion(file, f"criterion[{i}]", row)
        if c.name in seen:
            raise InputError(file, f"criterion[{i}].name", f"duplicate criterion name {c.name!r}")
        seen.add(c.name)
        criteria.append(c)
    return CriteriaSet(set_id or file, title, tuple(criteria), description, source, file)


def _criterion(file, path, row) -> Criterion:
    kind = row.get("kind")
    if not isinstance(kind, str) or kind not in KINDS:
        if "kind" not in row:
            raise InputError(file, f"{path}.kind", f"required key is missing (one of "
                             f"{', '.join(KINDS)})")  # fmt: skip
        raise InputError(file, f"{path}.kind", f"unknown criterion kind {kind!r} "
                         f"{_suggest(str(kind), KINDS)}(one of {', '.join(KINDS)})")  # fmt: skip
    allowed = COMMON_KEYS + KIND_KEYS[kind]
    others = {k: keys for k, keys in KIND_KEYS.items() if k != kind}
    _check_keys(file, path, row, allowed, others, kind)
    name = _string(file, f"{path}.name", row, key="name", required=True)
    description = _string(file, f"{path}.description", row, key="description", required=False)
    comparison = row.get("comparison")
    if comparison is None:
        raise InputError(file, f"{path}.comparison", "required key is missing (\">=\" or \"<=\")")
    if comparison not in COMPARISONS:
        raise InputError(file, f"{path}.comparison",
                         f"must be \">=\" or \"<=\", got {comparison!r}")  # fmt: skip
    if "limit" not in row:
        raise InputError(file, f"{path}.limit", "required key is missing")
    limit = _number(file, f"{path}.limit", row["limit"])
    if not abs(limit) <= MAX_LIMIT:
        raise InputError(file, f"{path}.limit", f"must be within +-{MAX_LIMIT:g} (the "
                         f"documented bound), got {limit:g}")  # fmt: skip
    params = {}
    if kind == "area":
        for key in ("from", "to"):
            if key not in row:
                raise InputError(file, f"{path}.{key}", "required key is missing (an angle in "
                                 "deg, \"vanishing\", \"opening:NAME\" or an array of them)")
            params[key] = _end(file, f"{path}.{key}", row[key])
    elif kind == "gz_at_or_beyond":
        if "angle" not in row:
            raise InputError(file, f"{path}.angle", "required key is missing (deg)")
        params["angle"] = _angle(file, f"{path}.angle", row["angle"])
    elif kind == "range_of_positive_stability":
        side = row.get("side", "positive")
        if side not in SIDES:
            raise InputError(file, f"{path}.side", f"must be \"positive\" or \"negative\", "
                             f"got {side!r}")  # fmt: skip
        params["side"] = side
    elif kind == "opening_freeboard":
        params["opening"] = _string(file, f"{path}.opening", row, key="opening", required=True)
    return Criterion(name, kind, limit, comparison, params, description, path)


def _end(file, path, value) -> tuple:
    items = value if isinstance(value, list) else [value]
    if not items:
        raise InputError(file, path, "must not be an empty array")
    out = []
    for j, v in enumerate(items):
        where = f"{path}[{j}]" if isinstance(value, list) else path
        if isinstance(v, str):
            if v == VANISHING:
                out.append(v)
            elif v.startswith(OPENING_PREFIX) and v[len(OPENING_PREFIX):].strip():
                out.append(OPENING_PREFIX + v[len(OPENING_PREFIX):].strip())
            else:
                raise InputError(file, where, f"must be an angle in deg, \"vanishing\" or "
                                 f"\"opening:NAME\", got {v!r}")  # fmt: skip
        else:
            out.append(_angle(file, where, v))
    return tuple(out)


def _angle(file, path, value) -> float:
    v = _number(file, path, value)
    if not -180.0 <= v <= 180.0:
        raise InputError(file, path, f"must be an angle in [-180, 180] deg, got {v:g}")
    return v


def _number(file, path, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(file, path, f"must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(file, path, f"must be a finite number, got {value!r}")
    return v


def _string(file, path, data, key=None, required=True) -> str:
    key = key or path
    if key not in data:
        if required:
            raise InputError(file, path, "required key is missing")
        return ""
    value = data[key]
    if not isinstance(value, str):
        raise InputError(file, path, f"must be a string, got {value!r}")
    if required and not value.strip():
        raise InputError(file, path, "must not be empty")
    if key != "description" and path != "description":
        # names print in tables and reports: one line each, of a bounded length
        bad = next((c for c in value if ord(c) < 32 or ord(c) == 127), None)
        if bad is not None:
            raise InputError(file, path, f"contains the control character {bad!r}")
        cap = MAX_DESCRIPTION_CHARS if path == "source" else MAX_NAME_CHARS
        if len(value) > cap:
            raise InputError(file, path, f"is {len(value)} characters long, more than the "
                             f"limit of {cap}")  # fmt: skip
    elif len(value) > MAX_DESCRIPTION_CHARS:
        raise InputError(file, path, f"is {len(value)} characters long, more than the limit "
                         f"of {MAX_DESCRIPTION_CHARS}")  # fmt: skip
    return value


def _check_keys(file, path, data, allowed, others=None, kind=None) -> None:
    for key in data:
        if key in allowed:
            continue
        where = f"{path}.{key}" if path else key
        owners = [k for k, keys in (others or {}).items() if key in keys]
        if owners:
            raise InputError(file, where, f"not a key of kind {kind} (it belongs to kind "
                             f"{', '.join(owners)})")  # fmt: skip
        raise InputError(file, where, f"unknown key {key!r} {_suggest(key, allowed)}"
                         f"(allowed: {', '.join(allowed)})")  # fmt: skip


def _suggest(word, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f"(did you mean {close[0]!r}?) " if close else ""


# --------------------------------------------------------------------------- the curve


class _Curve:
    """The converged states of one results document and the values derived from them."""

    def __init__(self, document: dict):
        self.doc = document
        self.summary = document.get("summary") or {}
        # converged imposed-heel states with a finite GZ, ascending, the first of any
        # repeated heel: the same selection as the stability summary's
        kept = []
        for s in document.get("states") or []:
            h, g = s.get("heel_deg"), s.get("gz_m")
            if s.get("heel_free") or not s.get("converged") or h is None or g is None:
                continue
            if math.isfinite(float(h)) and math.isfinite(float(g)):
                kept.append(s)
        kept.sort(key=lambda s: float(s["heel_deg"]))
        self.states = []
        for s in kept:
            if not self.states or float(s["heel_deg"]) - float(
                self.states[-1]["heel_deg"]
            ) > HEEL_TOL_DEG:
                self.states.append(s)
        self.heels = np.array([float(s["heel_deg"]) for s in self.states])
        self.gz = np.array([float(s["gz_m"]) for s in self.states])
        self.opening_names = self._opening_names(document)

    @staticmethod
    def _opening_names(document):
        """Names of the problem's openings, or None when the document says nothing of them."""
        summ = document.get("summary") or {}
        if isinstance(summ.get("openings"), list):
            return [o.get("name") for o in summ["openings"]]
        for s in document.get("states") or []:
            if isinstance(s.get("openings"), list):
                return [o.get("name") for o in s["openings"]]
        return None

    @property
    def last_heel(self):
        return float(self.heels[-1]) if len(self.heels) else None

    def _summary(self, key, compute):
        return self.summary[key] if key in self.summary else compute()

    def max_gz(self):
        """(max GZ, its heel, at the end of the heels asked) over heels >= 0, or Nones."""
        if "angle_of_max_gz_deg" in self.summary and "max_gz_m" in self.summary:
            return (self.summary["max_gz_m"], self.summary["angle_of_max_gz_deg"],
                    self.summary.get("max_gz_at_end_of_range"))  # fmt: skip
        pos = np.flatnonzero(self.heels >= -HEEL_TOL_DEG)
        if not len(pos):
            return None, None, None
        i = int(pos[np.argmax(self.gz[pos])])
        return float(self.gz[i]), float(self.heels[i]), bool(i == len(self.heels) - 1)

    def vanishing(self):
        def compute():
            pos = np.flatnonzero(self.heels >= -HEEL_TOL_DEG)
            if not len(pos):
                return None
            i = int(pos[np.argmax(self.gz[pos])])
            return stability.vanishing_angle(self.heels, self.gz, i)

        return self._summary("angle_of_vanishing_stability_deg", compute)

    def gm0(self):
        return self._summary("gm0_m", lambda: stability.slope_at_zero(self.heels, self.gz))

    def equilibrium(self):
        """The summary's equilibrium heel (stability.equilibrium_heel), or None."""
        return self._summary(
            "equilibrium_heel_deg", lambda: stability.equilibrium_heel(self.heels, self.gz)
        )

    def side(self, sign):
        """stability.side_summary of one side (sign +1 or -1) from the equilibrium heel, plus
        "reaches_deg": how far the heels asked go on that side while the restoring lever
        stays positive (a lower bound of the range when it does not vanish), or None."""
        e = self.equilibrium()
        if e is None or not len(self.heels):
            return None
        out = stability.side_summary(self.heels, self.gz, e, sign)
        if out is None:
            return None
        out = dict(out)
        far = float(np.max(sign * (self.heels - e)))
        positive = out["max_gz_m"] is not None and out["max_gz_m"] > 0.0
        out["reaches_deg"] = far if positive and out["range_of_positive_stability_deg"] is None \
            else None
        return out

    def range_of_positive_stability(self, side):
        """(range deg or None, how far positive stability is known to reach or None)."""
        computed = self.side(1 if side == "positive" else -1)
        reaches = None if computed is None else computed["reaches_deg"]
        sides = self.summary.get("sides")
        if isinstance(sides, dict) and side in sides:
            rec = sides[side]
            value = None if rec is None else rec.get("range_of_positive_stability_deg")
        else:
            value = None if computed is None else computed["range_of_positive_stability_deg"]
        return value, (reaches if value is None else None)

    def freeboards(self, name):
        """(heels (n,), freeboard (n,)) of opening `name` over the converged states, or None."""
        if not self.states:
            return None
        hs, fb = [], []
        for s in self.states:
            rec = next((o for o in s.get("openings") or [] if o.get("name") == name), None)
            if rec is None or rec.get("freeboard_m") is None:
                return None
            hs.append(float(s["heel_deg"]))
            fb.append(float(rec["freeboard_m"]))
        return np.array(hs), np.array(fb)

    def immersion_positive(self, name):
        """The first heel from the equilibrium toward + where the opening's freeboard is 0.

        Returns (heel or None, known): known False when the document cannot tell (no
        equilibrium heel, no freeboards), True when None means "beyond the heels asked".
        """
        if self.equilibrium() is None:
            return None, False
        for o in self.summary.get("openings") or []:
            if o.get("name") == name and "immersion_heel_positive_deg" in o:
                return o["immersion_heel_positive_deg"], True
        curve = self.freeboards(name)
        if curve is None:
            return None, False
        h, fb = curve
        pos, _ = stability.immersion_heels(h, fb, [True] * len(h), self.equilibrium())
        return pos, True

    def reserve_buoyancy(self):
        def compute():
            rho = (self.doc.get("environment") or {}).get("water_density")
            mass = self.doc.get("total_mass_kg")
            states = self.doc.get("states") or []
            if rho is None or not mass or not states:
                return None
            volume = 0.0
            for b in states[0].get("bags") or []:
                if b.get("failed"):
                    continue
                if b.get("design_volume_m3") is None:
                    return None
                volume += float(b["design_volume_m3"])
            return float(rho * volume / mass - 1.0)

        return self._summary("reserve_buoyancy", compute)


# --------------------------------------------------------------------------- evaluating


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
    curve = _Curve(document)
    return [_evaluate_one(criteria, c, curve) for c in criteria.criteria]


def _compare(value, limit, comparison):
    if value is None:
        return None
    return bool(value >= limit) if comparison == ">=" else bool(value <= limit)


def check_against_problem(criteria: CriteriaSet, problem) -> None:
    """Every opening the criteria name is one of the problem's (InputError naming the
    criterion's field otherwise): checked before anything is solved."""
    names = [o.name for o in getattr(problem, "openings", ()) or ()]
    known = ", ".join(names) or "none"
    for crit in criteria.criteria:
        wanted = []
        if crit.kind == "opening_freeboard":
            wanted.append(("opening", crit.params["opening"]))
        for key in ("from", "to"):
            end = crit.params.get(key) if crit.kind == "area" else None
            for j, item in enumerate(end or ()):
                if isinstance(item, str) and item.startswith(OPENING_PREFIX):
                    where = f"{key}[{j}]" if len(end) > 1 else key
                    wanted.append((where, item[len(OPENING_PREFIX):]))
        for where, name in wanted:
            if name not in names:
                raise InputError(criteria.file or criteria.set_id, f"{crit.field}.{where}",
                                 f"the problem has no opening named {name!r} (openings: "
                                 f"{known})")  # fmt: skip


def _check_opening(criteria, crit, curve, name, where):
    if curve.opening_names is not None and name not in curve.opening_names:
        known = ", ".join(n for n in curve.opening_names if n) or "none"
        raise InputError(
            criteria.file or criteria.set_id, f"{crit.field}.{where}",
            f"the problem has no opening named {name!r} (openings: {known})",
        )  # fmt: skip


def _resolve_end(criteria, crit, curve, end, key):
    """The angle (deg) of an area end: the smallest of its items, or None (module doc)."""
    known, beyond = [], False
    for j, item in enumerate(end):
        if isinstance(item, float):
            known.append(item)
        elif item == VANISHING:
            v = curve.vanishing()
            if v is not None:
                known.append(float(v))
            else:
                mx = curve.max_gz()[0]
                if mx is None or mx <= 0.0:
                    return None  # no positive stability: no vanishing angle to speak of
                beyond = True
        else:
            name = item[len(OPENING_PREFIX):]
            _check_opening(criteria, crit, curve, name, key if len(end) == 1 else f"{key}[{j}]")
            v, ok = curve.immersion_positive(name)
            if v is not None:
                known.append(float(v))
            elif ok:
                beyond = True
            else:
                return None
    if not known:
        return None
    lowest = min(known)
    if beyond and (curve.last_heel is None or lowest > curve.last_heel + HEEL_TOL_DEG):
        return None  # an item beyond the last heel might still be the smallest
    return lowest


def _evaluate_one(criteria, crit: Criterion, curve: _Curve) -> CriterionResult:
    kind, limit, cmp = crit.kind, crit.limit, crit.comparison
    value, details, decided = None, {}, None
    if kind == "area":
        lo = _resolve_end(criteria, crit, curve, crit.params["from"], "from")
        hi = _resolve_end(criteria, crit, curve, crit.params["to"], "to")
        details = {"from_deg": lo, "to_deg": hi}
        if lo is not None and hi is not None:
            value = 0.0 if hi <= lo else stability.area(curve.heels, curve.gz, lo, hi)
    elif kind == "gz_at_or_beyond":
        beyond = curve.heels >= crit.params["angle"] - HEEL_TOL_DEG
        if beyond.any():
            i = int(np.flatnonzero(beyond)[np.argmax(curve.gz[beyond])])
            value = float(curve.gz[i])
            details = {"heel_deg": float(curve.heels[i])}
    elif kind == "angle_of_max_gz":
        _, angle, at_end = curve.max_gz()
        value = angle
        if angle is not None and at_end:
            # GZ still rising at the last heel asked: the true angle is at least this one
            ok = _compare(angle, limit, cmp)
            decided = (True if ok else None) if cmp == ">=" else (None if ok else False)
            return CriterionResult(crit, value, decided, {"at_end_of_range": True})
    elif kind == "gm0":
        value = curve.gm0()
    elif kind == "range_of_positive_stability":
        value, reaches = curve.range_of_positive_stability(crit.params["side"])
        details = {"start_deg": curve.equilibrium()}
        if value is None and reaches is not None:
            details["reaches_beyond_deg"] = reaches
            decided = True if cmp == ">=" and reaches >= limit else None
            if cmp == "<=" and reaches > limit:
                decided = False
            return CriterionResult(crit, None, decided, details)
    elif kind == "equilibrium_heel":
        eq = curve.equilibrium()
        value = None if eq is None else abs(float(eq))
        details = {"heel_deg": eq}
    elif kind == "opening_freeboard":
        name = crit.params["opening"]
        _check_opening(criteria, crit, curve, name, "opening")
        eq = curve.equilibrium()
        fb = curve.freeboards(name)
        details = {"heel_deg": eq}
        if eq is not None and fb is not None:
            h, f = fb
            if h[0] - HEEL_TOL_DEG <= eq <= h[-1] + HEEL_TOL_DEG:
                value = float(np.interp(eq, h, f))
    elif kind == "reserve_buoyancy":
        value = curve.reserve_buoyancy()
    value = None if value is None or not math.isfinite(value) else float(value)
    return CriterionResult(crit, value, _compare(value, limit, cmp), details)
