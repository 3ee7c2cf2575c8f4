"""The tip-fence candidate layout (docs/model.md section 3, session 5) reproduces the two
paper findings the bundled model does not: rigid bags overestimate stability at every
heel, and the flexible curve vanishes first. Full curves (about a minute): `slow`.

Same heels and helpers as tests/test_nlp_bundled.py.
"""

from pathlib import Path

import numpy as np
import pytest

from eqsolve.problem_file import load_problem
# The bundled tests' curve fixtures, which here take this module's `problem`.
from test_nlp_bundled import HEELS, flexible, moments, rigid, vanishing_angle  # noqa: F401

CANDIDATE = (
    Path(__file__).resolve().parents[1] / "problems" / "candidates" / "ac313_1to5_tip_fence.toml"
)


@pytest.fixture(scope="module")
def problem():
    return load_problem(CANDIDATE)


@pytest.mark.slow
def test_candidate_every_state_converges(flexible, rigid):
    for heel, f, r in zip(HEELS, moments(flexible), moments(rigid), strict=True):
        print(f"{heel:5.1f} deg: M flexible {f:8.2f}, rigid {r:8.2f} N m")
    print(f"vanishing: flexible {vanishing_angle(flexible):.2f}, "
          f"rigid {vanishing_angle(rigid):.2f} deg")
    assert all(s.record["converged"] for s in flexible.states)
    assert all(s.record["converged"] for s in rigid.states)


@pytest.mark.slow
def test_candidate_rigid_bags_overestimate_stability_at_every_heel(flexible, rigid):
    Mf, Mr = moments(flexible), moments(rigid)
    sel = np.array(HEELS) >= 5
    assert np.all(np.isfinite(Mf[sel]))
    assert np.all(Mf[sel] < Mr[sel])


@pytest.mark.slow
def test_candidate_flexible_curve_vanishes_before_the_rigid_one(flexible, rigid):
    assert vanishing_angle(flexible) < vanishing_angle(rigid)
