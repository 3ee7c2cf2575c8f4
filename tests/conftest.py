"""Shared paths and fixtures of the test suite.

REPO is the repository root; the bundled model's file is problems/ac313_1to5.toml (the
package ships an identical copy); tests/data holds the small test problems.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from eqsolve.model.loader import load_problem

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"


@pytest.fixture(scope="module")
def repo_root() -> Path:
    return REPO


@pytest.fixture(scope="module")
def bundled_path() -> Path:
    """The bundled helicopter model's problem file."""
    return REPO / "problems" / "ac313_1to5.toml"


@pytest.fixture(scope="module")
def barge_path() -> Path:
    """The box barge with two sphere bags: the small flexible test problem."""
    return DATA / "barge_two_spheres.toml"


@pytest.fixture(scope="module")
def barge(barge_path):
    return load_problem(barge_path)
