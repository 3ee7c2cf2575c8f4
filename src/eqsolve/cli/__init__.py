"""The command line: parse and validate what the user typed, call the library, report.

run.py       `eqsolve [run] ...`, the entry point and the subcommand dispatch
progress.py  progress of a run on stderr
"""

from eqsolve.cli.run import main

__all__ = ["main"]
