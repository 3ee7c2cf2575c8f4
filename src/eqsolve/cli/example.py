"""`eqsolve example`: the bundled problem file on stdout, the start of a user's own.

    eqsolve example > my_problem.toml

The bytes are the bundled file's exactly, so the copy loads as the bundled model does
(docs/file-format.md describes every field).
"""

from __future__ import annotations

import sys

from eqsolve.cli.common import DEFAULT_PROBLEM, bundled_problem_file

SUMMARY = f"print the bundled problem file ({DEFAULT_PROBLEM}) to stdout"
DESCRIPTION = (f"Print the bundled problem file {DEFAULT_PROBLEM}, the default model of a "
               "run, to stdout: `eqsolve example > my_problem.toml` starts a problem of "
               "your own.")  # fmt: skip


def add_arguments(p) -> None:
    pass


def execute(args) -> int:
    data = bundled_problem_file().read_bytes()
    sys.stdout.flush()
    buffer = getattr(sys.stdout, "buffer", None)
    if buffer is not None:  # bytes as stored: no newline translation, no re-encoding
        buffer.write(data)
        buffer.flush()
    else:
        sys.stdout.write(data.decode("utf-8"))
        sys.stdout.flush()
    return 0
