"""The nlp second-order verdict (stable, min_curvature, soft_mode): exact inertia from a
symmetric indefinite factorisation, the smallest eigenvalue of the reduced Hessian, the
same bits on every run, and a verdict on every converged state (docs/theory.md,
section 7)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import scipy.sparse as sps

from eqsolve.methods.nlp import ldl
from eqsolve.methods.nlp.stability import (STABLE_TOL, active_system, negative_curvatures,
                                           reduced_hessian_dense, state_stability, verdict)
from generic import REPO, barge_nlp_states, bundled_problem, rigid_box

N = 600  # above ldl.DENSE_MAX: these go through MUMPS


def _reduced(eigenvalues, m=40, seed=0, rotate=True):
    """(H, J_A) whose reduced Hessian has exactly the given spectrum: J_A fixes the first
    m unknowns, H's lower block is Q diag(eigenvalues) Q' (Q orthogonal), the first rows
    couple to everything at random (they do not enter the reduced Hessian)."""
    rng = np.random.default_rng(seed)
    k = len(eigenvalues)
    Q = np.linalg.qr(rng.standard_normal((k, k)))[0] if rotate else np.eye(k)
    n = m + k
    H = np.zeros((n, n))
    H[m:, m:] = Q @ np.diag(eigenvalues) @ Q.T
    C = np.zeros((m, n))
    C[:, : m if not rotate else n] = rng.standard_normal((m, m if not rotate else n))
    H[:m, :] += C
    H[:, :m] += C.T
    JA = sps.hstack([sps.identity(m), sps.csr_matrix((m, k))]).tocsr()
    return sps.csc_matrix(H), JA


def test_mumps_is_loaded_from_casadi_and_counts_the_inertia_exactly():
    """MUMPS' negative pivots of symmetric indefinite KKT matrices are the number of
    negative eigenvalues (numpy's dense spectrum), with no null pivot on a regular one."""
    assert ldl.mumps_library() is not None
    rng = np.random.default_rng(3)
    for seed in range(3):
        B = sps.random(N, N, density=0.01, random_state=seed)
        A = B + B.T + sps.diags(rng.standard_normal(N))
        J = sps.random(30, N, density=0.05, random_state=seed + 10)
        K = sps.bmat([[A, J.T], [J, None]]).tocsr()
        f = ldl.MumpsLDL(K)
        ev = np.linalg.eigvalsh(K.toarray())
        assert np.abs(ev).min() > 1e-8  # regular: the count is exact
        assert f.negative == int(np.sum(ev < 0)) and f.null == 0
        b = rng.standard_normal(K.shape[0])
        assert np.linalg.norm(K @ f.solve(b) - b) < 1e-8 * np.linalg.norm(b)
        d = ldl.DenseLDL(K)
        assert d.negative == f.negative and d.null == 0
        f.free()


def test_an_exactly_singular_matrix_shows_null_pivots():
    """A free unknown with an all-zero row and column: a null pivot, counted apart from
    the negative ones."""
    H, JA = _reduced(np.r_[0.0, np.linspace(1.0, 2.0, N - 1)], rotate=False)
    K = sps.bmat([[H, JA.T], [JA, None]]).tocsr()
    f = ldl.MumpsLDL(K)
    assert f.null == 1 and f.negative == JA.shape[0]
    f.free()


@pytest.mark.parametrize("case", ["positive", "singular", "negative"])
def test_verdict_on_a_known_reduced_spectrum(case):
    """The smallest eigenvalue of a reduced Hessian of known spectrum, and the verdict:
    a strict minimum; a singular one (stable false, min_curvature its eigenvalue nearest
    0); one with two negative eigenvalues far apart (min_curvature the most negative,
    not the one nearest 0)."""
    rest = list(np.geomspace(1e-2, 10.0, N - 3))
    spectrum = {"positive": [1e-3, 2e-3, 5e-3], "singular": [0.0, 1e-3, 2e-3],
                "negative": [-5.0, -1e-3, 1e-4]}[case]
    H, JA = _reduced(spectrum + rest)
    stable, lam, v = verdict(H, JA)
    assert stable is (case == "positive")
    if case == "singular":
        assert abs(lam) < 1e-12
    else:
        assert lam == pytest.approx(min(spectrum), rel=1e-8)
    # the eigenvector: in the null space of J_A, and H's Rayleigh quotient there is lam
    assert np.abs(JA @ v).max() < 1e-12
    assert float(v @ (H @ v)) == pytest.approx(lam, rel=1e-6, abs=1e-12)
    assert negative_curvatures(H, JA) == (2 if case == "negative" else 0)


@pytest.fixture(scope="module")
def barge_states():
    return barge_nlp_states([10.0, 20.0])


def test_barge_verdicts_agree_with_the_dense_spectrum_and_repeat_bit_for_bit(barge_states):
    """Upright (a bag-spin pair of the faceted spheres, -4.7e-6), 10 and 20 deg (strict
    minima): min_curvature is the dense reduced spectrum's smallest, stable says whether
    it is above STABLE_TOL, and a second check of the same state gives the same bits."""
    m, sols = barge_states
    for sol in sols:
        out = state_stability(m.solver, sol)
        H, JA = active_system(m.solver, sol)
        full = reduced_hessian_dense(H, JA)
        assert out["min_curvature"] == pytest.approx(full[0], rel=1e-6)
        assert out["stable"] is bool(full[0] > STABLE_TOL)
        assert json.dumps(state_stability(m.solver, sol)) == json.dumps(out)
        sm = out["soft_mode"]
        assert sm["part"] in {"body", "port", "starboard"}
        assert sm["motion"] in {"translation", "rotation"}
        assert np.linalg.norm(sm["axis"]) == pytest.approx(1.0, abs=1e-12)
        assert 0.0 <= sm["share"] <= 1.0


def test_the_upright_barge_soft_mode_is_a_bag_turning_about_y(barge_states):
    """The negative pair upright is each bag turning about the body's y axis on slack
    straps (tests/test_methods_capsize.py): soft_mode names a bag, a rotation, axis y."""
    m, sols = barge_states
    out = state_stability(m.solver, sols[0])
    assert out["stable"] is False and out["min_curvature"] < -1e-6
    sm = out["soft_mode"]
    assert sm["part"] in {"port", "starboard"} and sm["motion"] == "rotation"
    assert abs(sm["axis"][1]) > 0.999
    # the pair is degenerate (one bag each): the two bags' spins share the eigenvector,
    # and nothing else takes part in it
    assert sm["share"] > 0.45


def test_a_heave_mode_is_the_body_translating_vertically():
    """A rigid box 20 m long upright: its reduced Hessian has two eigenvalues, heave
    1 / T and trim GM_L / 2 (tests/test_methods_nlp_pitch_stability.py), and with GM_L = 66.6 m the
    softer is heave: the body translating along the world vertical, upright the body's
    z, and nothing else moving."""
    from eqsolve.methods.nlp.ipopt import NLPSolver

    L, B, T, KG = 20.0, 4.0, 0.5, 0.3  # GM_L = T/2 + L^2/(12 T) - KG = 66.6 > 1/T = 2
    prob, system = rigid_box(L, B, T, KG)
    h0 = KG - T
    solver = NLPSolver(system, (h0, 0.0, 0.0))
    sol = solver.solve(0.0, None, x0=solver.model.initial_guess((h0, 0.0, 0.0)))
    out = state_stability(solver, sol)
    assert out["stable"] is True
    assert out["min_curvature"] == pytest.approx(1 / T, rel=1e-6)
    assert out["soft_mode"]["part"] == "body" and out["soft_mode"]["motion"] == "translation"
    np.testing.assert_allclose(out["soft_mode"]["axis"], [0.0, 0.0, 1.0], atol=1e-9)
    assert out["soft_mode"]["share"] == pytest.approx(1.0, abs=1e-9)


_CHILD = """
import json, sys
import numpy as np
sys.path.insert(0, {tests!r})
from generic import barge_nlp_states
from eqsolve.methods.nlp.stability import state_stability
m, sols = barge_nlp_states([10.0])
print(json.dumps([state_stability(m.solver, s) for s in sols]))
"""


def test_the_verdict_is_the_same_in_fresh_processes_and_with_another_blas_kernel():
    """Two fresh processes give the same bits; one with OpenBLAS forced to another
    kernel and cache size (OPENBLAS_CORETYPE=Haswell, OPENBLAS_L2_SIZE=512, as some
    processors of the machines this runs on set) the same verdicts, min_curvature to
    1e-6 (the solve itself rounds differently there)."""
    code = _CHILD.format(tests=str(REPO / "tests"))
    base = {k: v for k, v in os.environ.items() if not k.startswith("OPENBLAS_")}
    envs = [base, base, {**base, "OPENBLAS_CORETYPE": "Haswell", "OPENBLAS_L2_SIZE": "512"}]
    procs = [subprocess.Popen([sys.executable, "-c", code], env=e, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for e in envs]
    outs = []
    for p in procs:
        so, se = p.communicate(timeout=600)
        assert p.returncode == 0, se
        outs.append(so.strip().splitlines()[-1])
    assert outs[0] == outs[1]
    a, c = json.loads(outs[0]), json.loads(outs[2])
    for x, y in zip(a, c):
        assert x["stable"] is y["stable"] is not None
        assert y["min_curvature"] == pytest.approx(x["min_curvature"], rel=1e-6)
        assert x["soft_mode"]["part"] == y["soft_mode"]["part"]


def _certify(m, sol, rel=1e-3):
    """The inertia brackets min_curvature: no eigenvalue below lam - rel |lam|, at least
    one below lam + rel |lam| (spectrum slicing, two more factorisations)."""
    out = state_stability(m.solver, sol)
    H, JA = active_system(m.solver, sol)
    lam = out["min_curvature"]
    d = rel * abs(lam)
    assert negative_curvatures(H, JA, lam - d) == 0
    assert negative_curvatures(H, JA, lam + d) >= 1
    return out


@pytest.mark.slow
def test_bundled_0_5_90_has_a_verdict_at_every_state():
    """The bundled 0:5:90 as `eqsolve` runs it (adaptive continuation on): every state
    converged has stable true or false, never null; at 10, 15, 40 and 90 deg (null before
    the exact inertia) the inertia of two shifted KKT matrices brackets min_curvature as
    the smallest eigenvalue."""
    from eqsolve.methods.nlp.solver import NLP

    m = NLP(bundled_problem(), {"sensitivity": False})
    heels = list(np.arange(0.0, 91.0, 5.0))
    curve = m.solve_curve(heels)
    recs = [o.record for o in curve.states]
    assert all(r["converged"] for r in recs)
    assert all(r["stable"] in (True, False) and np.isfinite(r["min_curvature"])
               and r["soft_mode"] is not None for r in recs)
    start = m.upright()
    for heel in heels[1:]:
        a = m.solve_state(np.radians(heel), start)
        assert a.converged
        start = a.result
        if heel in (10.0, 15.0, 40.0, 90.0):
            assert _certify(m, a.result)["stable"] in (True, False)
