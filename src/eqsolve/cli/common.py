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
import sys
from pathlib import Path

from eqsolve.errors import InputError
from eqsolve.model.loader import load_problem

CMDLINE = "command line"
DEFAULT_HEELS = "0:5:90"
DEFAULT_PROBLEM = "ac313_1to5.toml"  # in the package data, eqsolve/problems/
HEEL_LIMIT_DEG = 180.0
HEEL_TOL_DEG = 1e-9  # STOP counts as reached within this (in units of STEP, relative)
MAX_STATES = 100_000  # a typo like 0:1e-9:90 is an error, not a hung run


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


def join_heel_value(argv):
    """`--heel -90:10:90` as `--heel=-90:10:90`: argparse would read -90:10:90 as an option."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a == "--heel" and i + 1 < len(argv) and not argv[i + 1].startswith("--"):
            out.append(f"--heel={argv[i + 1]}")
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


def parse_heels(spec, field="--heel") -> list:
    """Heels in degrees, ascending, from START:STEP:STOP or a comma list.

    START:STEP:STOP : STEP > 0, START <= STOP, START, START+STEP, ... up to STOP
                      inclusive (STOP counts as reached within 1e-9 STEP).
    a,b,c           : sorted ascending, duplicates removed (one value is a list too).
    Every heel in [-180, 180]. Raises InputError("command line", field, ...).
    """
    text = "" if spec is None else str(spec).strip()
    if not text:
        raise InputError(CMDLINE, field, "empty heel specification: give START:STEP:STOP "
                         "(e.g. 0:5:90) or a comma list (e.g. 0,10,35)")  # fmt: skip
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(CMDLINE, field, f"{text!r}: a range is START:STEP:STOP, "
                             "three numbers (e.g. 0:5:90)")  # fmt: skip
        start, step, stop = (number(s.strip(), field, f"{text!r}: {name} must be a number")
                             for s, name in zip(parts, ("START", "STEP", "STOP")))  # fmt: skip
        if not step > 0:
            raise InputError(CMDLINE, field, f"{text!r}: STEP must be > 0, got {step:g}")
        if not start <= stop:
            raise InputError(CMDLINE, field, f"{text!r}: START must be <= STOP, "
                             f"got {start:g} > {stop:g}")  # fmt: skip
        count = math.floor((stop - start) / step + HEEL_TOL_DEG) + 1
        if count > MAX_STATES:
            raise InputError(CMDLINE, field, f"{text!r}: {count} states, more than "
                             f"{MAX_STATES}: is STEP a typo?")  # fmt: skip
        heels = [start + k * step for k in range(count)]
        # k * step in binary floating point: 0.1 * 3 is 0.30000000000000004
        heels = [round(h, 9) + 0.0 for h in heels]
        if abs(heels[-1] - stop) <= HEEL_TOL_DEG * step:
            heels[-1] = stop + 0.0
    else:
        parts = [s.strip() for s in text.split(",")]
        if any(s == "" for s in parts):
            raise InputError(CMDLINE, field, f"{text!r}: empty entry in the comma list")
        heels = sorted({number(s, field, f"{text!r}: every heel must be a number") + 0.0
                        for s in parts})  # fmt: skip
    bad = [h for h in heels if abs(h) > HEEL_LIMIT_DEG]
    if bad:
        raise InputError(CMDLINE, field, f"{text!r}: heel {bad[0]:g} deg is outside "
                         f"[-{HEEL_LIMIT_DEG:g}, {HEEL_LIMIT_DEG:g}]")  # fmt: skip
    return heels


def check_out_dir(out, field="--out") -> Path:
    """DIR may exist (a directory) or not yet (then its nearest existing parent must be a
    writable directory). Nothing is created here."""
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
    return p


# --------------------------------------------------------------------------- problem


def bundled_problem_file():
    """The Traversable of the bundled default problem, or InputError when it is missing."""
    ref = importlib.resources.files("eqsolve").joinpath("problems", DEFAULT_PROBLEM)
    if not ref.is_file():
        raise InputError(f"<bundled>/{DEFAULT_PROBLEM}", "file",
                         "the bundled default problem is missing from this installation; "
                         "give a PROBLEM.toml")  # fmt: skip
    return ref


def load(path):
    """The problem at `path`, or the bundled default. The physical checks are left to the
    caller, which runs them on the problem after its overrides (--rigid, --pressure)."""
    if path is not None:
        return load_problem(path, check=False)
    with importlib.resources.as_file(bundled_problem_file()) as real:
        return load_problem(real, check=False)


# --------------------------------------------------------------------------- reporting


def fail(err: InputError, stream=None) -> int:
    """The one stderr line of bad input; returns exit code 2."""
    stream = sys.stderr if stream is None else stream
    text = " ".join(str(err).split())  # exactly one line
    stream.write(f"eqsolve: error: {text}\n")
    stream.flush()
    return 2


def warn(text: str) -> None:
    sys.stderr.write(f"eqsolve: warning: {text}\n")
    sys.stderr.flush()


def out(text) -> None:
    """Write to stdout and flush: the result of a subcommand."""
    sys.stdout.write(text)
    sys.stdout.flush()


def guarded(command, args) -> int:
    """command(args) -> exit code, with InputError reported as one line (exit 2) and
    Ctrl-C as exit 130."""
    try:
        return int(command(args) or 0)
    except InputError as err:
        return fail(err)
    except KeyboardInterrupt:
        sys.stderr.write("\neqsolve: interrupted\n")
        return 130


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
