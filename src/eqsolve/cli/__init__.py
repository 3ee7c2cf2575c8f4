"""The command line: parse and validate what the user typed, call the library, report.

Only this package prints or parses arguments. One module per subcommand:

commands.py  the console script `eqsolve`: the table of subcommands and the default one
run.py       `eqsolve [run] ...`, the stability curve of one problem
study.py     `eqsolve study pressure ...`
design.py    `eqsolve design ...`
check.py     `eqsolve check PROBLEM.toml`, validation only
example.py   `eqsolve example`, the bundled problem file on stdout
common.py    what they share: the argparse that reports, --heel, --out, the problem file,
             the one-line error
progress.py  progress of a run on stderr

guard.py  the command line's last line of defence: internal errors and console noise
"""

from eqsolve.cli.commands import main

__all__ = ["main"]
