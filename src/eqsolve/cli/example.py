"""`eqsolve example`: a short, commented problem file on stdout, the start of a user's own.

    eqsolve example > my_problem.toml             # a box fuselage on two strapped bags
    eqsolve example --bundled > helicopter.toml   # the bundled helicopter model

The bytes are the package file's exactly (problems/template.toml, or the bundled model),
so the copy loads as the original does (docs/file-format.md describes every field).
"""

from __future__ import annotations

import importlib.resources
import sys

from eqsolve.cli.common import DEFAULT_PROBLEM, bundled_problem_file
from eqsolve.errors import InputError

TEMPLATE = "template.toml"

SUMMARY = "print a short, commented problem file to start from (--bundled: the helicopter model)"
DESCRIPTION = (
    "Print a short, commented problem file to stdout, a box fuselage on two cylinder bags "
    "held by straps, with the keys to change for a CAD fuselage, CAD bags and a weight "
    f"list: `eqsolve example > my_problem.toml`. With --bundled, the bundled model "
    f"{DEFAULT_PROBLEM} instead, the default model of a run.")  # fmt: skip


def add_arguments(p) -> None:
    p.add_argument("--bundled", action="store_true",
                   help=f"print the bundled helicopter model ({DEFAULT_PROBLEM}) instead")


def template_file():
    """The Traversable of the template problem, or InputError when it is missing."""
    ref = importlib.resources.files("eqsolve").joinpath("problems", TEMPLATE)
    if not ref.is_file():
        raise InputError(f"<bundled>/{TEMPLATE}", "file",
                         "the template problem is missing from this installation")
    return ref


def execute(args) -> int:
    ref = bundled_problem_file() if args.bundled else template_file()
    data = ref.read_bytes()
    sys.stdout.flush()
    buffer = getattr(sys.stdout, "buffer", None)
    if buffer is not None:  # bytes as stored: no newline translation, no re-encoding
        buffer.write(data)
        buffer.flush()
    else:
        sys.stdout.write(data.decode("utf-8"))
        sys.stdout.flush()
    return 0
