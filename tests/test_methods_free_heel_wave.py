"""The floating attitude (`--heel free`) beneath a regular wave.

Closed form: in a beam sea much longer than the body, with the CG where the surface is
steepest (zeta = a sin(k Y)), the surface over the body is the plane Z = sigma Y,
sigma = a k, tilted by alpha = atan(sigma) about the world x axis. Beneath it the
pressure rho g (sigma Y - Z) is the calm pressure of a gravity g / cos(alpha) normal to
the plane, and the body's horizontal position is held, so in the plane's frame the
problem is the calm one: GZ(phi) = GZ_calm(phi - alpha) / cos(alpha)
(tests/test_wave_hydrostatics.py, test b). The floating attitude without a heeling
moment, GZ = 0, is therefore the calm one turned with the plane: phi = phi_calm + alpha,
whatever the calm attitude is; a CG off the centre line makes phi_calm itself nonzero.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eqsolve.geometry.primitives import box_mesh
from eqsolve.methods import drainage, registry
from eqsolve.model.loader import load_problem
from eqsolve.model.problem import Body, Environment, Hull, Problem
from eqsolve.physics.system import System
from eqsolve.physics.wave import Wave

ROOT = Path(__file__).resolve().parents[1]
RHO, G_ACC = 1025.0, 9.80665
L, B, D, TM, KG, YG = 3.0, 1.0, 0.8, 0.35, 0.3, 0.02
LAM = 1000.0
SLOPE = Wave(LAM / 10, LAM, 90.0, LAM / 4, "sine")
ALPHA_DEG = np.degrees(np.arctan(np.pi / 10))


def box(wave):
    mesh = box_mesh((0.0, 0.0, D / 2), (L, B, D), 0.1)
    cg = np.array([0.0, YG, KG])
    mass = RHO * L * B * TM
    prob = Problem(name="box", environment=Environment(RHO, G_ACC, 101325.0),
                   body=Body(mass=mass, center_of_gravity=tuple(cg), hull=Hull(kind="mesh")),
                   wave=wave)
    return prob, System(prob, mesh, (), mass, cg, cg)


def free_heel(wave):
    prob, system = box(wave)
    rec = drainage.solve_free(prob, {}, 0.0, system=system).states[0].record
    assert rec["converged"] and rec["heel_free"]
    return rec


def test_free_heel_on_the_slope_is_the_calm_one_plus_the_slope():
    """The box with its CG 2 cm to starboard: calm water heels it (-9.7 deg), the
    long beam sea's slope adds alpha = atan(pi / 10) = 17.44 deg to that; the
    tolerance is the surface's curvature over the box (test b)."""
    calm = free_heel(None)["heel_deg"]
    assert abs(calm) > 5.0  # -9.7 deg: positive heel lowers port (docs/reference.md)
    rec = free_heel(SLOPE)
    assert rec["heel_deg"] == pytest.approx(calm + ALPHA_DEG, abs=2e-3)
    assert rec["righting_moment_Nm"] == 0.0
    W = RHO * G_ACC * L * B * TM
    fy = rec["wave_horizontal_force_N"][1]
    assert fy == pytest.approx(-W * np.tan(np.radians(ALPHA_DEG)), rel=1e-4)


def test_free_heel_is_where_the_imposed_curve_crosses_zero():
    """In a short oblique wave (no closed form) the free state is the imposed-heel
    curve's zero: drainage at the free heel has M = 0 to the free solve's tolerance."""
    wave = Wave(0.3, 6.0, 60.0, 1.0, "sine")
    rec = free_heel(wave)
    prob, system = box(wave)
    imposed = drainage.solve_curve(prob, [rec["heel_deg"]], {}, system=system).states[0].record
    W = RHO * G_ACC * L * B * TM
    assert abs(imposed["righting_moment_Nm"]) < 1e-7 * W
    assert imposed["trim_deg"] == pytest.approx(rec["trim_deg"], abs=1e-6)


BARGE = ROOT / "tests" / "data" / "barge_two_spheres.toml"


def test_command_line_free_heel_in_a_wave(tmp_path):
    """`--heel free --wave ...`: one state, heel free, its wave recorded, the same
    attitude as the API's solve_free."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-m", "eqsolve", str(BARGE), "--method", "drainage",
                        "--heel", "free", "--wave", "0.3,4", "--wave-heading", "90",
                        "--wave-crest", "1", "--out", str(out), "--quiet"],
                       capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "curve.json").read_text())
    assert doc["environment"]["wave"]["crest_m"] == 1.0
    (st,) = doc["states"]
    assert st["heel_free"] and st["converged"]
    prob = load_problem(BARGE).with_wave(0.3, 4.0, 90.0, 1.0)
    api = registry.solve_free(prob, "drainage").states[0].record
    assert st["heel_deg"] == pytest.approx(api["heel_deg"], abs=1e-9)
    assert abs(st["heel_deg"]) > 1.0  # the slope heels the barge
    assert st["wave_swamped"] is None


@pytest.mark.slow
def test_nlp_free_heel_in_a_wave_on_flexible_bags():
    """nlp's floating attitude on flexible bags in an oblique wave: the imposed-heel nlp
    state at that heel has M = 0 within IPOPT's tolerance on the moment (the curve's
    slope there times 0.01 deg)."""
    prob = load_problem(BARGE).with_wave(0.3, 4.0, 60.0, 0.5)
    free = registry.solve_free(prob, "nlp").states[0].record
    assert free["converged"] and free["heel_free"]
    phi = free["heel_deg"]
    states = registry.solve_curve(prob, [phi - 0.5, phi, phi + 0.5], "nlp").states
    M = [s.record["righting_moment_Nm"] for s in states]
    slope = (M[2] - M[0]) / 1.0  # N m per deg
    assert slope > 0
    assert abs(M[1]) < 0.01 * slope
