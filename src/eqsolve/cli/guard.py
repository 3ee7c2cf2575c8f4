"""The command line's last line of defence: internal errors and console noise.

run_guarded(fn, argv, debug=False) -> int runs fn(argv) (a main returning an exit
code) and keeps the promise of docs/cli.md whatever escapes it:

  InputError         one line `eqsolve: error: FILE: FIELD: message`, exit 2 (fn
                     normally reports these itself; this is the safety net)
  KeyboardInterrupt, SystemExit
                     passed on unchanged (Ctrl-C, --help, --version)
  anything else      a defect of eqsolve, not of the input: one line
                     `eqsolve: internal error: <type>: <message> (details in <log>)`
                     on stderr, exit 3; the traceback, the arguments and the versions
                     go to the log file, LOG_DIR/eqsolve-<UTC time>-<pid>.log below
                     the cache folder ($EQSOLVE_CACHE, else $XDG_CACHE_HOME/eqsolve,
                     else ~/.cache/eqsolve). debug=True (--debug) prints the
                     traceback on stderr instead and writes no log.

quiet_noise() is the context in which fn runs: numpy floating-point warnings,
warnings from the libraries (matplotlib's "Glyph ... missing from font", numpy,
scipy, CasADi, trimesh) and CasADi's evaluation printouts ("CasADi - ... WARNING(
... NaN detected ...)") are kept off stderr: they describe a failing solve that is
reported anyway as a state that did not converge, or a figure detail. Any other
warning (one that eqsolve itself raises for the user) is printed once, on one line,
`eqsolve: warning: <message>`, when the context ends; so is, unless --quiet, one line
listing the characters the figures' font had no glyph for. With debug=True nothing is
filtered. docs/robustness.md describes both.
"""

from __future__ import annotations

import contextlib
import datetime
import os
import platform
import re
import sys
import traceback
import warnings
from pathlib import Path

from eqsolve.errors import InputError

EXIT_INTERNAL = 3
EXIT_INPUT = 2
# Libraries whose warnings are noise to an eqsolve user (the package folder names).
NOISY_PACKAGES = ("numpy", "scipy", "matplotlib", "casadi", "trimesh", "PIL")
NOISY_CATEGORIES = (RuntimeWarning, DeprecationWarning, PendingDeprecationWarning,
                    FutureWarning, ResourceWarning, ImportWarning)  # fmt: skip
# CasADi prints its evaluation warnings through sys.stderr, one line each.
CASADI_PREFIX = "CasADi - "
MAX_MESSAGE = 300  # characters of an exception message on the internal-error line


def cache_dir() -> Path:
    """The user's eqsolve cache folder (the same as the compiled kernels')."""
    base = os.environ.get("EQSOLVE_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "eqsolve"
    )
    return Path(base)


def log_dir() -> Path:
    return cache_dir() / "logs"


def one_line(text, limit=MAX_MESSAGE) -> str:
    """text with every run of whitespace (newlines too) as one space, cut at limit."""
    out = " ".join(str(text).split())
    return out if len(out) <= limit else out[: limit - 3] + "..."


def run_guarded(fn, argv, debug=False, *, filter_noise=True, stderr=None, quiet=False) -> int:
    """fn(argv)'s exit code; an escaped exception as exit 2 (InputError) or 3 (see above).

    fn           : callable(argv) -> int (None counts as 0)
    argv         : passed to fn as it is
    debug        : print tracebacks instead of logging them; do not filter noise
    filter_noise : run fn inside quiet_noise (default)
    stderr       : where the lines go (default sys.stderr at the time of the error)
    quiet        : --quiet: no line about glyphs the figures lacked (quiet_noise)
    """
    try:
        if filter_noise and not debug:
            with quiet_noise(stream=stderr, quiet=quiet):
                rc = fn(argv)
        else:
            rc = fn(argv)
        return 0 if rc is None else int(rc)
    except (KeyboardInterrupt, SystemExit):
        raise
    except InputError as err:
        _print(stderr, f"eqsolve: error: {one_line(err, 2000)}")
        return EXIT_INPUT
    except BaseException as err:  # noqa: BLE001 - the last resort, by design
        head = f"eqsolve: internal error: {type(err).__name__}: {one_line(err) or '(no message)'}"
        if debug:
            stream = stderr if stderr is not None else sys.stderr
            traceback.print_exception(type(err), err, err.__traceback__, file=stream)
            _print(stderr, head)
            return EXIT_INTERNAL
        try:
            log = write_log(err, argv)
        except Exception as log_err:  # noqa: BLE001 - no log must not hide the error
            _print(stderr, f"{head} (no log file: {one_line(log_err, 200)}; run with --debug "
                           "for the traceback)")  # fmt: skip
        else:
            _print(stderr, f"{head} (details in {log})")
        return EXIT_INTERNAL


def write_log(err: BaseException, argv) -> Path:
    """Write the traceback of err, the arguments and the versions to a new log file."""
    from eqsolve import __version__

    now = datetime.datetime.now(datetime.timezone.utc)
    folder = log_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"eqsolve-{now:%Y%m%dT%H%M%S}-{os.getpid()}.log"
    n = 1
    while path.exists():  # two errors in the same second of one process
        path = folder / f"eqsolve-{now:%Y%m%dT%H%M%S}-{os.getpid()}-{n}.log"
        n += 1
    text = (
        f"eqsolve {__version__} internal error, {now.isoformat()}\n"
        f"arguments: {list(argv) if argv is not None else sys.argv[1:]!r}\n"
        f"python {platform.python_version()} on {platform.platform()}\n\n"
        + "".join(traceback.format_exception(type(err), err, err.__traceback__))
    )
    with open(path, "x", encoding="utf-8", errors="backslashreplace") as f:
        f.write(text)
    return path


def _print(stream, line: str) -> None:
    stream = stream if stream is not None else sys.stderr
    try:
        stream.write(line + "\n")
        stream.flush()
    except (OSError, ValueError):  # a closed or broken stderr: nothing left to tell
        pass


# --------------------------------------------------------------------------- noise


GLYPH = re.compile(r"Glyph (\d+) .*missing from (?:current )?font(?:\(s\))?\s*(.*?)\.?$")


class Noise:
    """What quiet_noise kept off stderr (counts by message) and what it let through."""

    def __init__(self):
        self.suppressed: dict[str, int] = {}
        self.actionable: list[str] = []
        self.glyphs: dict[str, None] = {}  # characters the figure font lacks, in order
        self.fonts: dict[str, None] = {}

    def _glyph(self, text) -> None:
        m = GLYPH.search(str(text))
        if m:
            try:
                self.glyphs.setdefault(chr(int(m.group(1))))
            except (ValueError, OverflowError):
                pass
            if m.group(2):
                self.fonts.setdefault(m.group(2))

    def glyph_warning(self) -> str | None:
        """The one line for the characters the figures could not draw (None: none)."""
        if not self.glyphs:
            return None
        chars = "".join(list(self.glyphs)[:40]) + ("..." if len(self.glyphs) > 40 else "")
        font = f" ({', '.join(self.fonts)})" if self.fonts else ""
        n = len(self.glyphs)
        return (f"the figures' font{font} has no glyph for {n} character{'s' * (n != 1)} of "
                f"the names, drawn as empty boxes: {chars}")

    def _count(self, text):
        text = one_line(text, 200)
        if text in self.suppressed or len(self.suppressed) < 100:
            self.suppressed[text] = self.suppressed.get(text, 0) + 1


def is_noise(message, category, filename) -> bool:
    """A warning the user need not act on (see the module docstring)."""
    if issubclass(category, NOISY_CATEGORIES):
        return True
    parts = set(Path(str(filename or "")).parts)
    if any(p in parts for p in NOISY_PACKAGES):
        return True
    return bool(re.search(r"Glyph \d+ .*missing from", str(message)))


@contextlib.contextmanager
def quiet_noise(stream=None, debug=False, quiet=False):
    """Keep library warnings and CasADi printouts off stderr (yields a Noise).

    numpy floating-point errors are ignored (np.errstate), warnings are routed
    through is_noise, and sys.stderr is wrapped so that CasADi's evaluation warning
    lines are dropped while everything else (progress, eqsolve's own lines) passes
    at once. On exit the actionable warnings are printed, one line each, to stream
    (default: sys.stderr as it was on entry), and, unless quiet, one line naming the
    characters matplotlib's "Glyph ... missing" warnings were about (a name in a
    script the figure font lacks: the figure is written, with boxes for them).
    """
    noise = Noise()
    if debug:
        yield noise
        return
    import numpy as np

    original = sys.stderr
    out = stream if stream is not None else original
    seen = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = one_line(message, 500)
        if is_noise(message, category, filename):
            noise._count(text)
            noise._glyph(message)
        elif text not in seen:
            seen.add(text)
            noise.actionable.append(text)

    filtered = _FilteredStream(original, noise)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("default")
        warnings.showwarning = show
        sys.stderr = filtered
        try:
            yield noise
        finally:
            filtered.close_pending()
            if sys.stderr is filtered:
                sys.stderr = original
    for text in noise.actionable:
        _print(out, f"eqsolve: warning: {text}")
    glyphs = noise.glyph_warning()
    if glyphs and not quiet:
        _print(out, f"eqsolve: warning: {glyphs}")


class _FilteredStream:
    """A text stream that drops whole lines starting with CASADI_PREFIX and passes the
    rest through at once (a progress bar redrawn with \\r is not delayed)."""

    def __init__(self, stream, noise):
        self._stream = stream
        self._noise = noise
        self._pending = ""
        self._line_start = True

    def write(self, text):
        self._pending += str(text)
        while self._pending:
            p = self._pending
            if self._line_start:
                if p.startswith(CASADI_PREFIX):
                    end = p.find("\n")
                    if end < 0:
                        break  # wait for the rest of the CasADi line
                    self._noise._count(p[:end])
                    self._pending = p[end + 1 :]
                    continue
                if CASADI_PREFIX.startswith(p):
                    break  # may become a CasADi line
            cut = min((i for i in (p.find("\n"), p.find("\r")) if i >= 0), default=-1)
            if cut < 0:
                self._stream.write(p)
                self._pending = ""
                self._line_start = False
                break
            self._stream.write(p[: cut + 1])
            self._pending = p[cut + 1 :]
            self._line_start = True
        return len(text)

    def flush(self):
        try:
            self._stream.flush()
        except (OSError, ValueError):
            pass

    def close_pending(self):
        """Pass on what is held back, unless it is the start of a CasADi line."""
        if self._pending and not self._pending.startswith(CASADI_PREFIX):
            self._stream.write(self._pending)
        self._pending = ""
        self.flush()

    def __getattr__(self, name):  # isatty, fileno, encoding, ... of the real stream
        return getattr(self._stream, name)
