"""The one guarded way in for every file a user hands eqsolve (docs/robustness.md).

The problem file, a criteria file, a study file and the case files a study reads back
when it resumes all come through here, so that each has the same guarantees and the
same one-line error:

    read_regular(path, what, max_bytes)     the bytes of a regular file, at most
                                            max_bytes: a directory, FIFO, device or
                                            socket is refused before it is opened (a
                                            FIFO never blocks), /dev/zero never read
    parse_toml(raw, path)                   UTF-8 TOML, nesting depth checked on the text
                                            before the parser sees it, every integer
                                            within TOML's 64 bits
    read_toml(path, what, max_bytes)        both: (data, raw)
    parse_json(raw, path) / read_json(...)  the same for JSON; NaN and Infinity refused

Every failure is InputError(path, FIELD, message) with FIELD `file` (the file itself),
`<toml>` / `<json>` (its text) or the dotted path of an integer out of range.
"""

from __future__ import annotations

import json
import os
import re
import stat
import tomllib
from pathlib import Path

from eqsolve.errors import InputError

#: Arrays and tables (inline or headers) nested deeper than this are refused before
#: parsing: no file of eqsolve's needs more than 4, and the parsers recurse per level.
MAX_NESTING = 32
#: TOML 1.0 integers are 64-bit signed; JSON's are held to the same range.
INT_MIN, INT_MAX = -(2**63), 2**63 - 1
MAX_INT_TEXT = 25  # characters of a JSON integer literal (2**63 has 19 digits)


def _one_line(text, limit=500) -> str:
    out = " ".join(str(text).split()) or "unknown error"
    return out if len(out) <= limit else out[: limit - 3] + "..."


def _why(err) -> str:
    return _one_line(getattr(err, "strerror", None) or err)


def _size_text(n: int) -> str:
    if n >= 1 << 20 and n % (1 << 20) == 0:
        return f" ({n >> 20} MiB)"
    if n >= 1 << 10 and n % (1 << 10) == 0:
        return f" ({n >> 10} kiB)"
    return ""


def too_big(what: str, size: int, max_bytes: int) -> str:
    return (f"the {what} is {size}{'+' if size > max_bytes else ''} bytes, more than the "
            f"limit of {max_bytes} bytes{_size_text(max_bytes)}")  # fmt: skip


def check_regular(path, info, what: str, max_bytes: int) -> None:
    """InputError(path, "file", ...) unless `info` (an os.stat result) is a regular file
    of at most max_bytes."""
    mode = info.st_mode
    if stat.S_ISDIR(mode):
        raise InputError(path, "file", f"is a directory, not a {what}")
    if not stat.S_ISREG(mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(mode) else
                "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else
                "a socket" if stat.S_ISSOCK(mode) else "not a regular file")  # fmt: skip
        raise InputError(path, "file", f"is {kind}: the {what} must be a regular file")
    if info.st_size > max_bytes:
        raise InputError(path, "file", too_big(what, info.st_size, max_bytes))


def read_regular(path, what: str, max_bytes: int) -> bytes:
    """The bytes of the regular file at `path` (module doc). stat first, so that a
    directory, a FIFO (which would block) or a device such as /dev/zero (which never
    ends) is refused before it is opened; opened non-blocking and checked again on the
    descriptor, in case the name changed in between; at most max_bytes + 1 are read."""
    try:
        info = os.stat(path)
    except (OSError, ValueError) as err:  # ValueError: a NUL in the name
        raise InputError(path, "file", f"cannot read the {what}: {_why(err)}")
    check_regular(path, info, what, max_bytes)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as err:
        raise InputError(path, "file", f"cannot read the {what}: {_why(err)}")
    try:
        check_regular(path, os.fstat(fd), what, max_bytes)
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, max_bytes + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as err:
        raise InputError(path, "file", f"cannot read the {what}: {_why(err)}")
    finally:
        os.close(fd)
    if size > max_bytes:
        raise InputError(path, "file", too_big(what, size, max_bytes))
    return b"".join(chunks)


# --------------------------------------------------------------------------- nesting


def toml_depth(text: str, stop: int = MAX_NESTING) -> int:
    """The deepest nesting of [ and { outside strings and comments (a table header counts
    its own brackets), or the first depth above `stop`. A linear scan that recurses
    nowhere; where the text is not valid TOML the parser reports it afterwards."""
    depth = deepest = 0
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j + 1
            continue
        if c in "\"'":
            triple = text.startswith(c * 3, i)
            i = _string_end(text, i, c, triple)
            continue
        if c in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > stop:
                    return deepest
        elif c in "]}":
            depth = max(0, depth - 1)
        i += 1
    return deepest


def _string_end(text, i, quote, triple) -> int:
    """The index just after the string that starts at i."""
    n = len(text)
    if triple:
        j = i + 3
        while j < n:
            if quote == '"' and text[j] == "\\":
                j += 2
                continue
            if text.startswith(quote * 3, j):
                j += 3
                while j < n and text[j] == quote:  # up to two quotes before the end
                    j += 1
                return j
            j += 1
        return n
    j = i + 1
    while j < n and text[j] != "\n":
        if quote == '"' and text[j] == "\\":
            j += 2
            continue
        if text[j] == quote:
            return j + 1
        j += 1
    return j


_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"?', re.DOTALL)
_BRACKETS = re.compile(r"[\[\]{}]")


def json_depth(text: str, stop: int = MAX_NESTING) -> int:
    """The deepest nesting of [ and { outside JSON strings, or the first above `stop`.
    The strings are cut out by one regular expression and only the brackets left are
    walked, so a results document of megabytes of numbers is scanned in milliseconds."""
    depth = deepest = 0
    for m in _BRACKETS.finditer(_JSON_STRING.sub("", text)):
        if m.group() in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > stop:
                    return deepest
        else:
            depth = max(0, depth - 1)
    return deepest


def _field(parts) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "<toml>"


def _check_ints(path, data, parts=()) -> None:
    """Every integer of parsed data within TOML's 64 bits (the nesting is known to be
    shallow, so this recursion is too)."""
    if isinstance(data, bool):
        return
    if isinstance(data, int):
        if not INT_MIN <= data <= INT_MAX:
            digits = len(str(abs(data)))
            raise InputError(path, _field(parts), f"an integer of {digits} digits, beyond "
                             "the 64-bit range of TOML 1.0 integers")  # fmt: skip
    elif isinstance(data, dict):
        for k, v in data.items():
            _check_ints(path, v, (*parts, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            _check_ints(path, v, (*parts, i))


# --------------------------------------------------------------------------- TOML


def _text(raw: bytes, path, field, depth, too_deep) -> str:
    """The UTF-8 text of a file's bytes, its nesting (`depth` of the text) checked before
    any parser goes deep; InputError(path, field, ...) otherwise."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(path, field, f"not UTF-8 text: {_one_line(err)}")
    if depth(text) > MAX_NESTING:
        raise InputError(path, field, too_deep)
    return text


def parse_toml(raw: bytes, path) -> dict:
    """The tables of a TOML file's bytes (module doc); InputError naming `path`."""
    text = _text(raw, path, "<toml>", toml_depth,
                 f"malformed TOML: arrays or tables nested more than {MAX_NESTING} deep")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(path, "<toml>", f"malformed TOML: {_one_line(err)}")
    except RecursionError:
        raise InputError(path, "<toml>", "malformed TOML: arrays or tables nested too deeply")
    except Exception as err:  # noqa: BLE001 - e.g. ValueError: an integer of 5 000 digits
        raise InputError(path, "<toml>", f"cannot parse the TOML: {_one_line(err)}")
    _check_ints(path, data)
    return data


def read_toml(path, what: str, max_bytes: int) -> tuple[dict, bytes]:
    """(the tables, the bytes) of the TOML file at path (read_regular, parse_toml)."""
    raw = read_regular(path, what, max_bytes)
    return parse_toml(raw, path), raw


# --------------------------------------------------------------------------- JSON


def _json_int(text):
    if len(text) > MAX_INT_TEXT:
        raise ValueError(f"an integer of {len(text)} characters")
    v = int(text)
    if not INT_MIN <= v <= INT_MAX:
        raise ValueError("an integer beyond 64 bits")
    return v


def _json_constant(name):
    raise ValueError(f"{name} is not a finite number")


def _json_float(text):
    v = float(text)
    if v != v or v in (float("inf"), float("-inf")):
        raise ValueError(f"{text} is not a finite number")
    return v


def parse_json(raw: bytes, path):
    """The value of a JSON file's bytes (module doc); InputError(path, "<json>", ...)."""
    text = _text(raw, path, "<json>", json_depth,
                 f"arrays or objects nested more than {MAX_NESTING} deep")
    try:
        return json.loads(text, parse_int=_json_int, parse_constant=_json_constant,
                          parse_float=_json_float)  # fmt: skip
    except RecursionError:
        raise InputError(path, "<json>", "nested too deeply")
    except ValueError as err:  # json.JSONDecodeError is one
        raise InputError(path, "<json>", f"malformed JSON: {_one_line(err)}")


def read_json(path, what: str, max_bytes: int):
    """The value of the JSON file at path (read_regular, parse_json)."""
    return parse_json(read_regular(path, what, max_bytes), path)


def resolved(path, what: str) -> Path:
    """`path` expanded and made absolute, symbolic links resolved; a symlink loop or a
    name the file system refuses is InputError(path, "file", ...)."""
    p = Path(path).expanduser()
    try:
        return p.resolve()
    except (OSError, RuntimeError, ValueError) as err:  # RuntimeError: a loop (3.11)
        raise InputError(p.absolute(), "file", f"cannot read the {what}: {_why(err)}")
