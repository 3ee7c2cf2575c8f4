"""The console script `eqsolve`: the subcommands and the default one.

    eqsolve [run] [PROBLEM.toml] [options]    the stability curve (the default command)
    eqsolve study pressure ...               studies of many curves
    eqsolve design ...                       the least bag pressure meeting a requirement
    eqsolve check [PROBLEM.toml]             validate a problem file, solve nothing
    eqsolve example                          print the bundled problem file

When the first argument is not a subcommand the command is `run`, so that
`eqsolve box.toml --heel 0:10:90` works as it reads; a problem file named like a
subcommand is given with its directory (`eqsolve ./study`). A subcommand is one module
of this package with SUMMARY, DESCRIPTION, add_arguments(parser) and execute(args),
and one row of COMMANDS.
"""

from __future__ import annotations

import argparse
import sys

from eqsolve import __version__, interrupts
from eqsolve.cli import check, design, example, guard, run, study
from eqsolve.cli.common import UsageParser, interrupted, run_command

COMMANDS = {"run": run, "study": study, "design": design, "check": check, "example": example}
# Arguments that belong to `eqsolve` itself, not to the default command
TOP_LEVEL = ("-h", "--help", "--version")
DEBUG = "--debug"
QUIET = "--quiet"  # no progress, and no note on glyphs a figure lacks


def build_parser() -> argparse.ArgumentParser:
    p = UsageParser(
        prog="eqsolve",
        usage="eqsolve [run] [PROBLEM.toml] [options]\n       eqsolve COMMAND ...",
        description="Lateral static stability (righting moment and GZ against heel) of a "
        "rigid body floating on flexible flotation bags.",
        epilog="Without a COMMAND the command is run: `eqsolve --heel 0:10:90` is "
        "`eqsolve run --heel 0:10:90`; a problem file named like a command is given as "
        "./study. `eqsolve COMMAND --help` lists the options of each. --debug: the "
        "traceback of an internal error. Exit codes: 0 success, 1 a state did not "
        "converge, 2 bad input, 3 internal error (one line, details in a log file).",
    )
    p.add_argument("--version", action="version", version=f"eqsolve {__version__}")
    sub = p.add_subparsers(dest="command", title="commands", metavar="COMMAND", prog="eqsolve")
    for name, module in COMMANDS.items():
        sp = sub.add_parser(name, help=module.SUMMARY, description=module.DESCRIPTION,
                            epilog=getattr(module, "EPILOG", None))  # fmt: skip
        module.add_arguments(sp)
        sp.set_defaults(execute=module.execute)
    return p


def main(argv=None) -> int:
    """`eqsolve ARGS`: the exit code (0, 1, 2, 3, 130 or 143).

    --debug anywhere prints the traceback of an internal error instead of logging it
    (exit 3 either way, eqsolve.cli.guard)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = DEBUG in argv
    argv = [a for a in argv if a != DEBUG]
    if not argv or (argv[0] not in COMMANDS and argv[0] not in TOP_LEVEL):
        argv = ["run", *argv]
    # Ctrl-C and SIGTERM end the run within about a second, also inside a solve
    # (eqsolve.interrupts), and are reported by run_command as one line
    with interrupts.handling():
        try:
            return guard.run_guarded(
                lambda a: run_command(build_parser(), lambda args: args.execute(args), a),
                argv, debug=debug, quiet=QUIET in argv)  # fmt: skip
        except KeyboardInterrupt as err:  # one that arrived outside run_command
            return interrupted(err)
