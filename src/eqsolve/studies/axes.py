"""The values of a study file's [axes], [[case]] and [overlay] tables (docs/studies.md).

    grid(src, axes, bags, items, max_cases, n_listed) -> (axis names, parameter dicts)
    listed_cases(src, raw, bags, items) -> [parameter dicts] or None
    overlay(src, raw, cases) -> (case ids, quantity)

Every value is held to the bound of the problem-file field it replaces, every error is
InputError(study file, field, message) in the wording of the shared table reader
(eqsolve.tables).
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math

from eqsolve.errors import InputError
from eqsolve.model import bounds as B
from eqsolve.model.problem import make_wave
from eqsolve.model.schema import WAVE_KEYS
from eqsolve.studies.cases import AXES
from eqsolve.studies.strings import check_keys, string
from eqsolve.tables import as_number as _number
from eqsolve.tables import describe as _describe
from eqsolve.tables import suggest as _suggest

CASE_KEYS = ("name",) + AXES[1:]
OVERLAY_KEYS = ("cases", "quantity")
OVERLAY_QUANTITIES = {"gz_m": "GZ (m)", "righting_moment_Nm": "righting moment (N m)"}
MAX_OVERLAY_DEFAULT = 20  # curves drawn when [overlay] cases is not given
#: The most cases a study may have unless --max-cases raises it (docs/studies.md): at
#: seconds to minutes a case, 10 000 is days of work on a laptop.
MAX_CASES = 10_000


def grid(src, axes, bags, items=(), max_cases=MAX_CASES, n_listed=1):
    """([axis names], [parameter dicts]) of the full grid; [{}] without [axes]. The
    number of cases (n_listed [[case]] entries times the product of the axes' lengths)
    is checked against max_cases before the grid is made."""
    if axes is None:
        if n_listed > max_cases:
            raise InputError(src, "case", _too_many(n_listed, max_cases))
        return [], [{}]
    if not isinstance(axes, dict):
        raise InputError(src, "axes", f"must be a table [axes], got {_describe(axes)}")
    check_keys(src, "axes", axes, AXES[1:])
    lists = []  # (axis name, [values])
    for key in AXES[1:]:
        if key not in axes:
            continue
        raw = axes[key]
        fld = f"axes.{key}"
        _check_axis_lengths(src, fld, raw, max_cases)
        if key == "pressure" and isinstance(raw, dict):
            if not raw:
                raise InputError(src, fld, "an empty table: name at least one bag")
            for bag in [b for b in bags if b in raw] + [b for b in raw if b not in bags]:
                _bag_name(src, f"{fld}.{bag}", bag, bags)
                _check_axis_lengths(src, f"{fld}.{bag}", raw[bag], max_cases)
                lists.append((f"pressure.{bag}",
                              _axis_values(src, f"{fld}.{bag}", raw[bag], _pressure_value)))
            continue
        if key == "item":
            for name, values in _item_table(src, fld, raw, items):
                _check_axis_lengths(src, f"{fld}.{name}", values, max_cases)
                lists.append((f"item.{name}", _axis_values(src, f"{fld}.{name}", values,
                                                           _item_mass_value)))
            continue
        if key == "failed":
            def parse(s, f, v):
                return _failed_value(s, f, v, bags)
        else:
            parse = _AXIS_VALUE[key]
        lists.append((key, _axis_values(src, fld, raw, parse)))
    names = [n for n, _ in lists]
    count = n_listed * math.prod(len(v) for _, v in lists)
    if count > max_cases:
        raise InputError(src, "axes", _too_many(count, max_cases))
    combos = [dict(zip(names, values)) for values in itertools.product(*(v for _, v in lists))]
    return names, combos


def _too_many(count, cap) -> str:
    return (f"the study has {count:,} cases, more than the limit of {cap:,} (--max-cases N "
            "raises it)")


def _check_axis_lengths(src, fld, raw, max_cases):
    """An axis longer than the cap is refused before its values are read."""
    if isinstance(raw, list) and len(raw) > max_cases:
        raise InputError(src, fld, _too_many(len(raw), max_cases))


def _axis_values(src, fld, raw, parse):
    if not isinstance(raw, list) or not raw:
        raise InputError(src, fld, f"must be a non-empty array of values, got {_describe(raw)}")
    values = [parse(src, f"{fld}[{i}]", v) for i, v in enumerate(raw)]
    seen = {}
    for i, v in enumerate(values):
        key = json.dumps(v, sort_keys=True)
        if key in seen:
            raise InputError(src, f"{fld}[{i}]", f"repeats {fld}[{seen[key]}]: each value of an "
                             "axis once")  # fmt: skip
        seen[key] = i
    return values


def listed_cases(src, raw, bags, items=()):
    """The [[case]] entries as parameter dicts, or None without [[case]]."""
    if raw is None:
        return None
    if not isinstance(raw, list) or not raw or not all(isinstance(c, dict) for c in raw):
        raise InputError(src, "case", f"must be an array of tables, written [[case]], got "
                         f"{_describe(raw)}")  # fmt: skip
    out = []
    names = {}
    for i, entry in enumerate(raw):
        base = f"case[{i}]"
        check_keys(src, base, entry, CASE_KEYS)
        params = {}
        if "name" in entry:
            nm = string(src, f"{base}.name", entry["name"])
            if nm in names:
                raise InputError(src, f"{base}.name", f"{nm!r} is already the name of "
                                 f"case[{names[nm]}]")  # fmt: skip
            names[nm] = i
            params["case"] = nm
        for key in AXES[1:]:
            if key not in entry:
                continue
            fld = f"{base}.{key}"
            v = entry[key]
            if key == "pressure" and isinstance(v, dict):
                if not v:
                    raise InputError(src, fld, "an empty table: name at least one bag")
                for bag in [b for b in bags if b in v] + [b for b in v if b not in bags]:
                    _bag_name(src, f"{fld}.{bag}", bag, bags)
                    params[f"pressure.{bag}"] = _pressure_value(src, f"{fld}.{bag}", v[bag])
            elif key == "item":
                for name, value in _item_table(src, fld, v, items):
                    params[f"item.{name}"] = _item_mass_value(src, f"{fld}.{name}", value)
            elif key == "failed":
                params[key] = _failed_value(src, fld, v, bags)
            else:
                params[key] = _AXIS_VALUE[key](src, fld, v)
        out.append(params)
    return out


# An axis value is held to the bound of the problem-file field it replaces
# (model.bounds, docs/robustness.md): cg_z = 1e300 is bad input, not a solver error.
def _bounded(src, fld, x, bound, unit):
    if not abs(x) <= bound:
        raise InputError(src, fld, f"must be <= {bound:g} {unit} in size (the documented "
                         f"bound of the problem file), got {x:g}")  # fmt: skip
    return x


def _pressure_value(src, fld, v):
    x = _number(src, fld, v)
    if not x > 0:
        raise InputError(src, fld, f"must be a gauge pressure > 0 Pa, got {x:g}")
    return _bounded(src, fld, x, B.MAX_PRESSURE, "Pa")


def _mass_value(src, fld, v):
    x = _number(src, fld, v)
    if not x > 0:
        raise InputError(src, fld, f"must be a mass > 0 kg, got {x:g}")
    return _bounded(src, fld, x, B.MAX_MASS, "kg")


def _item_mass_value(src, fld, v):
    x = _number(src, fld, v)
    if not x >= 0:
        raise InputError(src, fld, f"must be a weight item's mass >= 0 kg, got {x:g}")
    return x


def _item_table(src, fld, raw, items):
    """[(item name, its value)] of an `item` table ({fuel = ...}), in the problem's
    item order, every name an item of the problem's body."""
    if not isinstance(raw, dict) or not raw:
        raise InputError(src, fld, "must be a table of weight items, written item.NAME = "
                         f"..., got {_describe(raw)}")  # fmt: skip
    for name in raw:
        if name not in items:
            known = ", ".join(items) if items else ("none: its body is one mass, not "
                                                    "[[body.item]] rows")  # fmt: skip
            raise InputError(src, f"{fld}.{name}", f"no weight item named {name!r} in the "
                             f"problem (its items: {known}){_suggest(name, items)}")
    return [(n, raw[n]) for n in items if n in raw]


def _cg_z_value(src, fld, v):
    return _bounded(src, fld, _number(src, fld, v), B.MAX_COORDINATE, "m")


def _cg_value(src, fld, v):
    if not isinstance(v, list) or len(v) != 3:
        raise InputError(src, fld, f"must be a point [x, y, z] in m, got {_describe(v)}")
    return [_cg_z_value(src, f"{fld}[{i}]", c) for i, c in enumerate(v)]


def _rigid_value(src, fld, v):
    if not isinstance(v, bool):
        raise InputError(src, fld, f"must be true or false, got {_describe(v)}")
    return v


def _criteria_value(src, fld, v):
    text = string(src, fld, v)
    study_criteria(src, fld, text)  # read now: a misspelt set is an error before any solve
    return text


def study_criteria(src, fld, text):
    """The CriteriaSet that `text` names in the study file `src` (field `fld`): a bundled
    set's name, or a criteria file relative to the study file. Any error in it is one
    InputError naming the study file and the field (and what is wrong inside)."""
    from pathlib import Path

    from eqsolve.report.criteria import load_criteria

    is_file = text.endswith(".toml") or "/" in text or "\\" in text
    target = text
    if is_file:
        base = Path(src).parent if src not in ("", "command line") else Path.cwd()
        target = str(base / text)
    try:
        cset = load_criteria(target)
    except InputError as err:
        where = "" if err.file in (text, target) else f" ({err.file}: {err.field})"
        if err.file == target and err.field not in ("criteria", "file", "<toml>"):
            where = f" (its field {err.field})"
        raise InputError(src, fld, f"criteria {text!r}: {err.message}{where}") from None
    return dataclasses.replace(cset, set_id=text)  # named as the study file names it


def _failed_value(src, fld, v, bags):
    if not isinstance(v, list):
        raise InputError(src, fld, f"must be an array of bag names (empty for none), got "
                         f"{_describe(v)}")  # fmt: skip
    names = [_bag_name(src, f"{fld}[{i}]", n, bags) for i, n in enumerate(v)]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise InputError(src, f"{fld}[{i}]", f"bag {n!r} named twice")
    return [b for b in bags if b in names]  # file order: the same set, the same case


def _wave_value(src, fld, v):
    """A regular wave as a table of the problem file's [wave] keys (height and length
    required), checked by make_wave; or "calm" (None): calm water, even when the problem
    file has a [wave]."""
    if v == "calm":
        return None
    if not isinstance(v, dict):
        raise InputError(src, fld, f"must be a table of the [wave] keys or \"calm\", got "
                         f"{_describe(v)}")
    check_keys(src, fld, v, WAVE_KEYS)
    for key in ("height", "length"):
        if key not in v:
            raise InputError(src, f"{fld}.{key}", "required key is missing")
    w = make_wave(src, {k: f"{fld}.{k}" for k in WAVE_KEYS}, **v)
    return {k: getattr(w, k) for k in WAVE_KEYS}


_AXIS_VALUE = {"pressure": _pressure_value, "body_mass": _mass_value, "cg": _cg_value,
               "cg_z": _cg_z_value, "rigid": _rigid_value, "failed": _failed_value,
               "wave": _wave_value, "criteria": _criteria_value}  # fmt: skip


def _bag_name(src, fld, name, bags):
    if not isinstance(name, str):
        raise InputError(src, fld, f"must be a bag name (a string), got {_describe(name)}")
    if name not in bags:
        known = ", ".join(bags) or "none"
        raise InputError(src, fld, f"no bag named {name!r} in the problem (its bags: "
                         f"{known}){_suggest(name, bags)}")  # fmt: skip
    return name


def overlay(src, raw, cases):
    ids = [c.case_id for c in cases]
    names = {c.parameters["case"]: c.case_id for c in cases if "case" in c.parameters
             and sum(1 for d in cases if d.parameters.get("case") == c.parameters["case"]) == 1}
    if raw is None:
        return ids[:MAX_OVERLAY_DEFAULT], "gz_m"
    if not isinstance(raw, dict):
        raise InputError(src, "overlay", f"must be a table [overlay], got {_describe(raw)}")
    check_keys(src, "overlay", raw, OVERLAY_KEYS)
    quantity = string(src, "overlay.quantity", raw.get("quantity", "gz_m"))
    if quantity not in OVERLAY_QUANTITIES:
        raise InputError(src, "overlay.quantity", f"must be one of "
                         f"{', '.join(OVERLAY_QUANTITIES)}, got {quantity!r}")  # fmt: skip
    chosen = raw.get("cases", "first")
    if isinstance(chosen, str):
        if chosen == "all":
            return ids, quantity
        if chosen == "first":
            return ids[:MAX_OVERLAY_DEFAULT], quantity
        raise InputError(src, "overlay.cases", f"must be \"all\", \"first\" or an array of "
                         f"case ids or [[case]] names, got {chosen!r}")  # fmt: skip
    if not isinstance(chosen, list) or not chosen:
        raise InputError(src, "overlay.cases", f"must be \"all\", \"first\" or a non-empty "
                         f"array of case ids or [[case]] names, got {_describe(chosen)}")
    out = []
    for i, c in enumerate(chosen):
        if not isinstance(c, str):
            raise InputError(src, f"overlay.cases[{i}]", f"must be a case id or a [[case]] "
                             f"name, got {_describe(c)}")  # fmt: skip
        cid = c if c in ids else names.get(c)
        if cid is None:
            raise InputError(src, f"overlay.cases[{i}]", f"no case {c!r} in the study"
                             f"{_suggest(c, ids + list(names))}")  # fmt: skip
        if cid not in out:
            out.append(cid)
    return out, quantity
