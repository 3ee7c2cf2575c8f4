"""The fixtures of the test suite, each defined once and built once per test run.

Paths and the standard problems themselves are in generic.py.
"""

from __future__ import annotations

import pytest

from generic import barge_problem, bundled_problem


@pytest.fixture(scope="session")
def barge():
    """The box barge on two sphere bags (generic.BARGE): the small flexible test problem."""
    return barge_problem()


@pytest.fixture(scope="session")
def bundled():
    """The bundled helicopter model (generic.BUNDLED)."""
    return bundled_problem()
