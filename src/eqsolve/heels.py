"""The heel specification shared by the command line, the Python API and study files.

    START:STEP:STOP   STEP > 0, START <= STOP: START, START + STEP, ... up to STOP
                      inclusive (STOP counts as reached within 1e-9 STEP)
    a,b,c             a comma list (one value is a list too), sorted, duplicates removed
    [a, b, c]         the same as a list of numbers (API, study files); a range or a
                      one-dimensional numpy array of numbers is such a list too
    "free"            one state with heel an unknown (the floating attitude)

Every heel lies in [-180, 180] deg and a specification gives at most MAX_STATES states:
the count is bounded before any list is built, so a typo like 0:1e-300:90 is an error,
not an exhausted memory. Errors are InputError(source, field, message).
"""

from __future__ import annotations

import math

from eqsolve.errors import InputError

HEEL_LIMIT_DEG = 180.0
HEEL_TOL_DEG = 1e-9  # STOP counts as reached within this (in units of STEP, relative)
MAX_STATES = 100_000  # a typo like 0:1e-9:90 is an error, not a hung run
FREE = "free"


def _number(text, source, field, what):
    if isinstance(text, bool):
        raise InputError(source, field, f"{what}, got {text!r}")
    try:
        v = float(text)
    except (TypeError, ValueError, OverflowError):
        raise InputError(source, field, f"{what}, got {text!r}") from None
    if not math.isfinite(v):
        raise InputError(source, field, f"{what}, got {text!r}")
    return v


def _check_range(heels, text, source, field):
    bad = [h for h in heels if abs(h) > HEEL_LIMIT_DEG]
    if bad:
        raise InputError(source, field, f"{text!r}: heel {bad[0]:g} deg is outside "
                         f"[-{HEEL_LIMIT_DEG:g}, {HEEL_LIMIT_DEG:g}]")  # fmt: skip
    return heels


def as_heel_list(spec, source, field):
    """A range or a numpy array as the list of its numbers; anything else as it is. An
    array of more than one dimension would read as a list of rows: refused by name."""
    if isinstance(spec, range):
        return list(spec)
    if hasattr(spec, "ndim") and hasattr(spec, "tolist"):  # numpy, without importing it
        if spec.ndim != 1:
            raise InputError(source, field, f"an array of heels must be one-dimensional, "
                             f"got shape {tuple(spec.shape)}")  # fmt: skip
        return spec.tolist()
    return spec


def parse_heels(spec, source="command line", field="--heel", allow_free=False):
    """Heels in degrees, ascending (list of float), or FREE when allowed and asked for."""
    spec = as_heel_list(spec, source, field)
    if isinstance(spec, (list, tuple)):
        if not spec:
            raise InputError(source, field, "empty list of heels")
        if len(spec) > MAX_STATES:
            raise InputError(source, field, f"{len(spec)} heels, more than {MAX_STATES}")
        heels = sorted({_number(h, source, field, "every heel must be a number") + 0.0
                        for h in spec})  # fmt: skip
        return _check_range(heels, list(spec), source, field)
    text = "" if spec is None else str(spec).strip()
    if not text:
        raise InputError(source, field, "empty heel specification: give START:STEP:STOP "
                         "(e.g. 0:5:90) or a comma list (e.g. 0,10,35)")  # fmt: skip
    if text.lower() == FREE:
        if not allow_free:
            raise InputError(source, field, "'free' is not accepted here")
        return FREE
    if len(text) > 10_000:
        raise InputError(source, field, f"heel specification of {len(text)} characters")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(source, field, f"{text!r}: a range is START:STEP:STOP, "
                             "three numbers (e.g. 0:5:90)")  # fmt: skip
        start, step, stop = (_number(s.strip(), source, field,
                                     f"{text!r}: {name} must be a number")
                             for s, name in zip(parts, ("START", "STEP", "STOP")))  # fmt: skip
        if not step > 0:
            raise InputError(source, field, f"{text!r}: STEP must be > 0, got {step:g}")
        if not start <= stop:
            raise InputError(source, field, f"{text!r}: START must be <= STOP, "
                             f"got {start:g} > {stop:g}")  # fmt: skip
        _check_range([start, stop], text, source, field)
        span = (stop - start) / step  # finite: |start|, |stop| <= 180 and step > 0
        if not span < MAX_STATES:
            raise InputError(source, field, f"{text!r}: more than {MAX_STATES} states: "
                             "is STEP a typo?")  # fmt: skip
        count = math.floor(span + HEEL_TOL_DEG) + 1
        heels = [start + k * step for k in range(count)]
        # k * step in binary floating point: 0.1 * 3 is 0.30000000000000004
        heels = [round(h, 9) + 0.0 for h in heels]
        if abs(heels[-1] - stop) <= HEEL_TOL_DEG * step:
            heels[-1] = stop + 0.0
        return _check_range(heels, text, source, field)
    parts = [s.strip() for s in text.split(",")]
    if any(s == "" for s in parts):
        raise InputError(source, field, f"{text!r}: empty entry in the comma list")
    if len(parts) > MAX_STATES:
        raise InputError(source, field, f"{len(parts)} heels, more than {MAX_STATES}")
    heels = sorted({_number(s, source, field, f"{text!r}: every heel must be a number") + 0.0
                    for s in parts})  # fmt: skip
    return _check_range(heels, text, source, field)
