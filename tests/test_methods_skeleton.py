"""What the three methods share: the continuation order, the one record layout, the one
JIT path (eqsolve.jit, which EQSOLVE_NO_JIT turns off for nlp and relax alike)."""

from pathlib import Path

import numpy as np
import pytest

from eqsolve.geometry.primitives import sphere_mesh
from eqsolve.methods.relax.kernels import BagFaceForces
from eqsolve.methods.skeleton import StateRecord, continuation_order, failed_record
from eqsolve.model.loader import load_problem

STATE_KEYS = ["heel_deg", "heel_free", "righting_moment_Nm", "gz_m", "trim_deg",
              "pitch_deg", "cg_height_m", "cg_world_m", "potential_J", "converged", "iterations", "wall_s",
              "residuals", "bags"]


def test_continuation_runs_outwards_from_the_heel_nearest_upright():
    order, start = continuation_order([-20.0, -10.0, 5.0, 10.0, 20.0])
    assert start == 2
    assert order == [2, 3, 4, 1, 0]


def test_state_record_layout():
    rec = StateRecord(10.0, 50.0, 1000.0, np.radians(2.0), 0.3, np.zeros(3), -5.0, 7, 0.1,
                      {}, [], solver_status="ok", extra={"stop": {}}).as_record()
    assert list(rec) == STATE_KEYS[:-1] + ["solver_status", "bags", "stop"]
    assert rec["gz_m"] == 0.05 and rec["trim_deg"] == pytest.approx(2.0)
    problem = load_problem(Path(__file__).parent / "data" / "barge_two_spheres.toml")
    bad = failed_record(10.0, 0.1, "why", problem)
    assert list(bad) == STATE_KEYS + ["failure"]
    assert bad["converged"] is False and bad["righting_moment_Nm"] is None


def test_relax_kernels_follow_eqsolve_no_jit(monkeypatch):
    """The same forces compiled and interpreted; EQSOLVE_NO_JIT=1 gives the latter."""
    m = sphere_mesh((0.0, 0.0, 0.0), 0.5, 0.15)
    X = m.vertices * 1.01 + np.array([0.0, 0.0, -0.2])
    compiled = BagFaceForces(m.faces, len(m.vertices), 1e4)
    monkeypatch.setenv("EQSOLVE_NO_JIT", "1")
    interpreted = BagFaceForces(m.faces, len(m.vertices), 1e4)
    assert interpreted.jit is False
    for a, b in zip(compiled(X), interpreted(X)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(a).max())
