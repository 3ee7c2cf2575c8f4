"""The typed results model and the one converter to and from the results document.

A run's results are frozen records (docs/reference.md names every field):

    BagState       one bag in one state (its design state, volume, pressure, contact,
                   strap tensions)
    StrapState     one strap in one state: its number, bag, tension and anchor force
    ConvergedState a state the method reached; FailedState one it did not
    Summary        the curve's stability summary
    CurveResult    the whole document, and the Problem it was solved for
    StudyCase      one case of a study's summary.json

Each record keeps the document's key order and any key it does not name (`extra`),
so that a document read with `curve_from_document` and written with `to_document`
is the same document, byte for byte once dumped (a document written by another
version of eqsolve included). Code inside eqsolve reads attributes
(`state.righting_moment_Nm`); a record is also a read-only dict of the document's JSON
object (`state["righting_moment_Nm"]`, `state.get(...)`, `in`, `==`, json.dumps),
which is what the Python API has always handed out.

A field the document does not hold reads None as an attribute and is absent as a key
(`"sensitivity" in state` is false for a state solved without sensitivities).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Optional

_EMPTY = MappingProxyType({})


def freeze(value):
    """A document value as the records hold it: lists as tuples, objects as read-only
    mappings, all the way down (records as they are)."""
    if isinstance(value, Record):
        return value
    if isinstance(value, list):
        return tuple(freeze(v) for v in value)
    if isinstance(value, dict):
        return MappingProxyType({k: freeze(v) for k, v in value.items()})
    return value


def thaw(value):
    """The document value of a record's field: records and mappings as dicts, tuples as
    lists (a fresh copy each time)."""
    if isinstance(value, Record):
        return value.to_document()
    if isinstance(value, (tuple, list)):
        return [thaw(v) for v in value]
    if isinstance(value, Mapping):
        return {k: thaw(v) for k, v in value.items()}
    return value


class Record(dict):
    """What every results record shares: the document layout it came with (`layout`,
    its keys in order), the keys it does not name (`extra`), the read-only mapping
    interface, and to_document / from_document.

    Subclasses are frozen dataclasses whose fields are the document keys they name,
    plus `layout` and `extra`; NESTED maps a key to the function that reads its value
    (a record, or a tuple of records) from the document.

    A record is also a read-only dict of its document object (json.dumps, ==, dict()
    and isinstance(x, dict) treat it as the document's object): indexing hands out a
    fresh copy of the value, and every way of changing it raises TypeError.
    """

    NESTED: Mapping = _EMPTY
    #: attributes that are not document keys (the result's Problem)
    NOT_KEYS: frozenset = frozenset({"layout", "extra"})

    @classmethod
    def keys_named(cls) -> tuple:
        return tuple(f.name for f in dataclasses.fields(cls) if f.name not in cls.NOT_KEYS)

    @classmethod
    def from_document(cls, doc: Mapping, **attributes):
        """The record of one JSON object of the document (a dict as json.load gives)."""
        named = set(cls.keys_named())
        values, extra = {}, {}
        for key, value in doc.items():
            (values if key in named else extra)[key] = cls._typed(key, value)
        return cls(**values, layout=tuple(doc), extra=MappingProxyType(extra), **attributes)

    @classmethod
    def _typed(cls, key, value):
        """A document value as this record holds it under `key` (records already
        typed are kept as they are)."""
        reader = cls.NESTED.get(key)
        if reader is None or value is None or _is_typed(value):
            return freeze(value)
        return reader(value)

    @classmethod
    def of(cls, **fields):
        """A record of these named fields, in the record's field order (the document's
        order); a name the record does not have is a TypeError, so that a key is spelt
        once, here, for every place that builds one."""
        named = cls.keys_named()
        unknown = [k for k in fields if k not in named]
        if unknown:
            raise TypeError(f"{cls.__name__} has no field {unknown[0]!r}")
        return cls.from_document({k: fields[k] for k in named if k in fields})

    def to_document(self) -> dict:
        """The JSON object of this record: its keys in the order it was made with."""
        return {key: thaw(self._raw(key)) for key in self.layout}

    def with_fields(self, **changes):
        """A copy with these document keys set (appended to the layout when new)."""
        named = set(self.keys_named())
        extra = dict(self.extra)
        known = {}
        for key, value in changes.items():
            (known if key in named else extra)[key] = self._typed(key, value)
        layout = self.layout + tuple(k for k in changes if k not in self.layout)
        return dataclasses.replace(self, **known, layout=layout,
                                   extra=MappingProxyType(extra))

    def _raw(self, key):
        if key in self.extra:
            return self.extra[key]
        return getattr(self, key)

    # ---- the read-only dict of the document's object
    def __post_init__(self):
        dict.update(self, self.to_document())

    def __getitem__(self, key):
        if key not in self.layout:
            raise KeyError(key)
        return thaw(self._raw(key))

    def get(self, key, default=None):
        return self[key] if key in self.layout else default

    def _read_only(self, *args, **kwargs):
        raise TypeError(f"{type(self).__name__} is read-only: results records do not change")

    __setitem__ = __delitem__ = __ior__ = _read_only
    update = pop = popitem = clear = setdefault = _read_only

    def __reduce__(self):
        # rebuilt from its document (copy, deepcopy, pickle): the layout comes back too
        attributes = {k: getattr(self, k) for k in self.NOT_KEYS - {"layout", "extra"}}
        return (_rebuild, (type(self), self.to_document(), attributes))

    def __copy__(self):
        return self

    __hash__ = None


def _rebuild(cls, document, attributes):
    return cls.from_document(document, **attributes)


def _is_typed(value) -> bool:
    if isinstance(value, Record):
        return True
    return isinstance(value, (tuple, list)) and len(value) > 0 and all(
        isinstance(v, Record) for v in value)


def _records(cls):
    """The reader of a list of objects as a tuple of cls records."""
    return lambda items: tuple(cls.from_document(x) for x in items)


@dataclass(frozen=True, eq=False)
class StrapState(Record):
    """One strap in one state (docs/reference.md, "straps"): its number in the problem
    file, its bag, its tension (N) and its anchor's force on the body (N, body frame);
    tension and force None where they are not defined (a rigid bag's straps, a state
    not reached)."""

    index: Optional[int] = None
    bag: Optional[str] = None
    tension_N: Optional[float] = None
    anchor_force_N: Optional[tuple] = None
    layout: tuple = ()
    extra: Mapping = field(default_factory=lambda: _EMPTY)


@dataclass(frozen=True, eq=False)
class BagState(Record):
    """One bag in one state (docs/reference.md, "bags"); SI units."""

    name: Optional[str] = None
    failed: Optional[bool] = None
    design_volume_m3: Optional[float] = None
    design_pressure_Pa: Optional[float] = None
    volume_m3: Optional[float] = None
    pressure_gauge_Pa: Optional[float] = None
    submerged_volume_m3: Optional[float] = None
    contact_force_N: Optional[float] = None
    contact_force_vector_N: Optional[tuple] = None
    strap_tension_N: Optional[tuple] = None
    gas_pressure_multiplier_Pa: Optional[float] = None
    layout: tuple = ()
    extra: Mapping = field(default_factory=lambda: _EMPTY)

    @property
    def straps(self) -> tuple:
        """The bag's strap tensions as StrapStates (bag and tension_N), in the bag's
        order (none for a failed state's bag record, which lists only its name); the
        state's `straps` also number them and give their anchor forces."""
        tensions = self.strap_tension_N
        if tensions is None:
            return ()
        return tuple(StrapState.of(bag=self.name, tension_N=t) for t in tensions)


@dataclass(frozen=True, eq=False)
class OpeningState(Record):
    """One opening's freeboard (m) in one state; None in a state not reached."""

    name: Optional[str] = None
    freeboard_m: Optional[float] = None
    layout: tuple = ()
    extra: Mapping = field(default_factory=lambda: _EMPTY)


@dataclass(frozen=True, eq=False)
class State(Record):
    """The fields of one heel state (docs/reference.md, "states"); SI units, angles deg.

    ConvergedState and FailedState are its two kinds; `converged` says which.
    """

    NESTED = MappingProxyType({"bags": _records(BagState),
                               "openings": _records(OpeningState),
                               "straps": _records(StrapState)})

    heel_deg: Optional[float] = None
    heel_free: Optional[bool] = None
    righting_moment_Nm: Optional[float] = None
    gz_m: Optional[float] = None
    trim_deg: Optional[float] = None
    pitch_deg: Optional[float] = None
    cg_height_m: Optional[float] = None
    cg_world_m: Optional[tuple] = None
    potential_J: Optional[float] = None
    converged: bool = False
    iterations: Optional[int] = None
    wall_s: Optional[float] = None
    residuals: Optional[Mapping] = None
    solver_status: Optional[str] = None
    bags: tuple = ()
    whole_system_moment_Nm: Optional[float] = None
    stop: Optional[Any] = None
    sensitivity: Optional[Mapping] = None
    stable: Optional[bool] = None
    min_curvature: Optional[float] = None
    soft_mode: Optional[Mapping] = None
    refinement: Optional[Mapping] = None
    branches: Optional[tuple] = None
    timing_s: Optional[Mapping] = None
    openings: tuple = ()
    #: every strap of the problem file by number (StrapState): the results document's
    #: states list each one; a method's own record lists those it solved
    straps: tuple = ()
    failure: Optional[str] = None
    added: Optional[str] = None  # why a state not asked was solved (methods.skeleton)
    wave_horizontal_force_N: Optional[tuple] = None
    layout: tuple = ()
    extra: Mapping = field(default_factory=lambda: _EMPTY)

    def bag(self, name) -> Optional[BagState]:
        """This state's record of the bag named `name`, or None."""
        return next((b for b in self.bags if b.name == name), None)

    def strap(self, index) -> Optional[StrapState]:
        """This state's record of the strap numbered `index`, or None."""
        return next((s for s in self.straps if s.index == index), None)


@dataclass(frozen=True, eq=False)
class ConvergedState(State):
    """A state the method reached: every number set (docs/reference.md)."""


@dataclass(frozen=True, eq=False)
class FailedState(State):
    """A state the method did not reach: its numbers None, `failure` says why."""


def state_from_document(doc: Mapping) -> State:
    """ConvergedState or FailedState, as the object's `converged` says."""
    cls = ConvergedState if doc.get("converged") is True else FailedState
    return cls.from_document(doc)


def as_state(record) -> State:
    """A state's record typed: a State as it is, a dict of its fields read into one."""
    return record if isinstance(record, State) else state_from_document(record)


def _states(items) -> tuple:
    return tuple(state_from_document(x) for x in items)


@dataclass(frozen=True, eq=False)
class Summary(Record):
    """The curve's stability summary (docs/reference.md, "summary")."""

    gm0_m: Optional[float] = None
    gm0_waterplane_m: Optional[float] = None
    max_gz_m: Optional[float] = None
    max_gz_sampled_m: Optional[float] = None
    angle_of_max_gz_deg: Optional[float] = None
    max_gz_at_end_of_range: Optional[bool] = None
    angle_of_vanishing_stability_deg: Optional[float] = None
    area_0_30_m_rad: Optional[float] = None
    area_0_40_m_rad: Optional[float] = None
    area_30_40_m_rad: Optional[float] = None
    ship_criteria: Optional[Mapping] = None
    equilibrium_heel_deg: Optional[float] = None
    gm_equilibrium_m: Optional[float] = None
    sides: Optional[Mapping] = None
    openings: Optional[tuple] = None
    reserve_buoyancy: Optional[float] = None
    reserve_buoyancy_reference: Optional[Mapping] = None
    floating_attitude: Optional[Mapping] = None
    criteria: Optional[Mapping] = None
    heeling_levers: Optional[tuple] = None
    straps: Optional[tuple] = None
    layout: tuple = ()
    extra: Mapping = field(default_factory=lambda: _EMPTY)


def as_summary(summary) -> Summary:
    """A Summary as it is, a results document's summary (a dict) read into one."""
    return summary if isinstance(summary, Summary) else Summary.from_document(summary or {})


@dataclass(frozen=True, eq=False)
class Comparison(Record):
    """The overlaid rigid-bag curve of `--compare rigid`: its states and summary."""

    NESTED = MappingProxyType({"states": _states, "summary": Summary.from_document})

    states: tuple = ()
    summary: Optional[Summary] = None
    layout: tuple = ()
    extra: Mapping = field(default_factory=lambda: _EMPTY)


@dataclass(frozen=True, eq=False)
class CurveResult(Record):
    """One run's results document, typed, and the Problem it was solved for.

    problem is the document's {"name", "file", "sha256"}; solved is the Problem as
    solved (after the load case), or None for a document read from a file, which
    names its problem file but does not carry it.
    """

    NESTED = MappingProxyType({"states": _states, "summary": Summary.from_document,
                               "comparison": Comparison.from_document})
    NOT_KEYS = frozenset({"layout", "extra", "solved"})

    eqsolve_version: Optional[str] = None
    problem: Optional[Mapping] = None
    method: Optional[str] = None
    settings: Optional[Mapping] = None
    environment: Optional[Mapping] = None
    total_mass_kg: Optional[float] = None
    items: Optional[tuple] = None
    weight_N: Optional[float] = None
    timing_s: Optional[Mapping] = None
    states: tuple = ()
    summary: Optional[Summary] = None
    comparison: Optional[Comparison] = None
    layout: tuple = ()
    extra: Mapping = field(default_factory=lambda: _EMPTY)
    solved: Any = None

    @property
    def bag_names(self) -> list:
        """The bags' names in the states' order (the problem file's)."""
        return [b.name for b in self.states[0].bags] if self.states else []

    def converged_states(self) -> tuple:
        return tuple(s for s in self.states if s.converged)


@dataclass(frozen=True, eq=False)
class StudyCase(Record):
    """One case of a study's summary.json (docs/studies.md): its id, the parameters
    that set it, its summary and status, and the fields a study kind adds."""

    NESTED = MappingProxyType({"summary": Summary.from_document})

    case_id: Optional[str] = None
    parameters: Optional[Mapping] = None
    summary: Optional[Summary] = None
    status: Optional[str] = None
    dir: Optional[str] = None
    n_states: Optional[int] = None
    n_converged: Optional[int] = None
    wall_s: Optional[float] = None
    inputs_sha256: Optional[str] = None
    layout: tuple = ()
    extra: Mapping = field(default_factory=lambda: _EMPTY)


# ---------------------------------------------------------------- the converter


def curve_from_document(document: Mapping, problem=None) -> CurveResult:
    """The typed results of a results document (a dict: json.load of curve.json, or
    --json's output); `problem` the Problem it was solved for, when known. A document
    without a summary reads an empty one (not written back)."""
    result = CurveResult.from_document(document, solved=problem)
    if result.summary is None:
        result = dataclasses.replace(result, summary=Summary())
    return result


def as_result(document, problem=None) -> CurveResult:
    """`document` typed: a CurveResult as it is (carrying `problem` when given), a
    results document (dict) through curve_from_document."""
    if isinstance(document, CurveResult):
        return document if problem is None else dataclasses.replace(document, solved=problem)
    return curve_from_document(document, problem)


def to_document(record) -> dict:
    """The results document (or the JSON object) of a typed record."""
    return record.to_document()


def study_cases(summary_document: Mapping) -> tuple:
    """The StudyCases of a study's summary.json (a dict)."""
    return tuple(StudyCase.from_document(c) for c in summary_document.get("cases") or [])
