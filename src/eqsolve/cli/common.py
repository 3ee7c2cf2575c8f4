"""What every subcommand shares: the argparse that reports instead of exiting, the heel
specification, the output directory, the problem file, and the one-line error report.

Every InputError a subcommand raises becomes one stderr line
`eqsolve: error: FILE: FIELD: message` and exit code 2 (docs/cli.md).
"""

from __future__ import annotations

import argparse
import importlib.resources
import math
import os
import re
import sys
from pathlib import Path

from eqsolve import heels
from eqsolve.api import BUNDLED_PROBLEM
from eqsolve.errors import InputError
from eqsolve.model.loader import load_problem
from eqsolve.notes import notes_to
from eqsolve.report.files import CURVE_FILES, MESHES, NAME_MAX, check_targets

CMDLINE = "command line"
DEFAULT_HEELS = "0:5:90"
DEFAULT_PROBLEM = BUNDLED_PROBLEM  # in the package data, eqsolve/problems/


# --------------------------------------------------------------------------- argparse


class UsageParser(argparse.ArgumentParser):
    """argparse that raises InputError("command line", FIELD, message) instead of exiting.

    Options are never abbreviated (`--meth` is an error), so that options added later
    cannot change the meaning of a command that works today.
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):
        raise usage_error(message)

    def parse_known_args(self, args=None, namespace=None):
        if args is not None:
            self._refuse_repeats(list(args))
        return super().parse_known_args(args, namespace)

    def _refuse_repeats(self, args) -> None:
        """An option that takes one value given twice is an error: argparse would keep
        the last silently (`--pressure 1e4 --pressure 2e4`). Options that accumulate
        (`--failed`, action append) may repeat."""
        end = args.index("--") if "--" in args else len(args)
        for action in self._actions:
            if not isinstance(action, argparse._StoreAction):
                continue
            for opt in action.option_strings:
                n = sum(1 for a in args[:end] if a == opt or a.startswith(opt + "="))
                if n > 1:
                    raise InputError(CMDLINE, opt, f"given {n} times; give it once")


def usage_error(message: str) -> InputError:
    """An argparse message turned into InputError with the option at fault as FIELD."""
    message = " ".join(str(message).split())
    if message.startswith("argument "):
        head, _, rest = message[len("argument ") :].partition(": ")
        return InputError(CMDLINE, head.split("/")[0], rest or "invalid")
    if message.startswith("unrecognized arguments: "):
        args = message[len("unrecognized arguments: ") :]
        return InputError(CMDLINE, args.split(" ")[0], f"unrecognized argument(s): {args}")
    return InputError(CMDLINE, "usage", message)


NEGATIVE_VALUE = re.compile(r"-(\d|\.\d|inf|nan)", re.IGNORECASE)


def join_heel_value(argv):
    """`--heel -90:10:90` as `--heel=-90:10:90`, and any option followed by a negative
    number (`--heeling-moment -1e6`) as `--option=-1e6`: argparse would read the value
    as an option (it knows only plain negative integers and decimals as numbers)."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if a == "--heel" and nxt is not None and not nxt.startswith("--"):
            out.append(f"--heel={nxt}")
            i += 2
            continue
        if (a.startswith("--") and "=" not in a and a != "--" and nxt is not None
                and NEGATIVE_VALUE.match(nxt)):
            out.append(f"{a}={nxt}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def add_problem_argument(p) -> None:
    p.add_argument(
        "problem", nargs="?", metavar="PROBLEM.toml",
        help=f"problem file (default: the bundled {DEFAULT_PROBLEM})",
    )  # fmt: skip


def add_quiet_option(p) -> None:
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


# --------------------------------------------------------------------------- values


def number(text, field, what) -> float:
    """A finite float from the command line, else InputError(field, "what, got ...")."""
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise InputError(CMDLINE, field, f"{what}, got {text!r}") from None
    if not math.isfinite(v):
        raise InputError(CMDLINE, field, f"{what}, got {text!r}")
    return v


def parse_heels(spec, field="--heel", allow_free=False):
    """Heels in degrees, ascending, from START:STEP:STOP or a comma list (eqsolve.heels);
    errors name the option `field` of the command line."""
    return heels.parse_heels(spec, CMDLINE, field, allow_free=allow_free)


PATH_MAX = 4096  # bytes of a whole path (Linux); NAME_MAX (255) those of one name in it


def check_out_dir(out, field="--out", *, files=(), folders=()) -> Path:
    """DIR may exist (a directory) or not yet (then its nearest existing parent must be a
    writable directory). `files` and `folders` (paths relative to DIR) are what the run
    will write: nothing may be in their way (report.files.check_targets). Nothing is
    created here: these are the checks that can be made before solving."""
    if not str(out).strip():
        raise InputError(CMDLINE, field, f"must name a folder, got {str(out)!r}")
    for part in Path(str(out)).parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise InputError(CMDLINE, field, f"a name in the path is {len(os.fsencode(part))} "
                             f"bytes, more than the file system's {NAME_MAX}")  # fmt: skip
    if len(os.fsencode(str(out))) > PATH_MAX:
        raise InputError(CMDLINE, field, f"the path is longer than {PATH_MAX} bytes")
    p = Path(out).expanduser()
    if p.exists() and not p.is_dir():
        raise InputError(CMDLINE, field, f"{out} exists and is not a directory")
    a = p.absolute()
    while not a.exists() and a != a.parent:
        a = a.parent
    if not a.is_dir():
        raise InputError(CMDLINE, field, f"{a} is not a directory, cannot create {out} in it")
    if not os.access(a, os.W_OK | os.X_OK):
        raise InputError(CMDLINE, field, f"{a} is not writable")
    try:
        check_targets(p, files, folders)
    except OSError as err:
        raise InputError(CMDLINE, field, f"cannot write the results below {out}: "
                         f"{err.strerror or err}") from None  # fmt: skip
    return p


def check_results_out_dir(out, export_meshes=False, extra_names=(), field="--out") -> Path:
    """check_out_dir for the results of one curve (DIR/curve.json, curve.csv, curve.png,
    extra_names such as report.pdf, and with export_meshes the folder DIR/meshes)."""
    folders = (MESHES,) if export_meshes else ()
    return check_out_dir(out, field, files=(*CURVE_FILES, *extra_names), folders=folders)


# --------------------------------------------------------------------------- problem


def bundled_problem_file():
    """The Traversable of the bundled default problem, or InputError when it is missing."""
    ref = importlib.resources.files("eqsolve").joinpath("problems", DEFAULT_PROBLEM)
    if not ref.is_file():
        raise InputError(f"<bundled>/{DEFAULT_PROBLEM}", "file",
                         "the bundled default problem is missing from this installation; "
                         "give a PROBLEM.toml")  # fmt: skip
    return ref


def load(path, max_elements=None):
    """The problem at `path`, or the bundled default. The physical checks are left to the
    caller, which runs them on the problem after its overrides (--rigid, --pressure)."""
    if path is not None:
        return load_problem(path, check=False, max_elements=max_elements)
    with importlib.resources.as_file(bundled_problem_file()) as real:
        return load_problem(real, check=False, max_elements=max_elements)


# --------------------------------------------------------------------------- reporting


def fail(err: InputError, stream=None) -> int:
    """The one stderr line of bad input; returns exit code 2."""
    stream = sys.stderr if stream is None else stream
    text = " ".join(str(err).split())  # exactly one line
    stream.write(f"eqsolve: error: {text}\n")
    stream.flush()
    return 2


def _print_note(text: str) -> None:
    sys.stderr.write(f"eqsolve: note: {text}\n")
    sys.stderr.flush()


def warn(text: str) -> None:
    sys.stderr.write(f"eqsolve: warning: {text}\n")
    sys.stderr.flush()


def out(text) -> None:
    """Write to stdout and flush: the result of a subcommand."""
    sys.stdout.write(text)
    sys.stdout.flush()


def guarded(command, args) -> int:
    """command(args) -> exit code, with InputError reported as one line (exit 2) and
    Ctrl-C as exit 130 (SIGTERM 143)."""
    try:
        with notes_to(_print_note):
            return int(command(args) or 0)
    except InputError as err:
        return fail(err)
    except KeyboardInterrupt as err:
        return interrupted(err)


def interrupted(err) -> int:
    """The one line of an interrupted run; its exit code (130 SIGINT, 143 SIGTERM)."""
    try:
        sys.stderr.write("eqsolve: interrupted\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass
    return getattr(err, "exit_code", 130)


def run_command(parser, execute, argv) -> int:
    """Parse argv with `parser` and call execute(args): the exit code. --help and
    --version print and return 0; bad input is one line and 2."""

    def parse_and_execute(argv):
        try:
            args = parser.parse_args(join_heel_value(list(argv)))
        except SystemExit as done:  # --help, --version
            return int(done.code or 0)
        return execute(args)

    return guarded(parse_and_execute, argv)
