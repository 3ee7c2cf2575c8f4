"""A wave that swamps the floating system: refused before the solve where the system at
its design shapes floats swamped, flagged in the state where the solve finds it.

The closed form: a wall-sided box, length L, beam B, depth D, calm draft T, in a head
sea of length lambda = 2 L with a crest at its middle: zeta = a cos(2 pi x / lambda)
over x in [-L/2, L/2] = [-lambda/4, lambda/4]. Upright and level (trim 0 by the
symmetry), with its keel a depth d below the still water, it displaces
B (integral of zeta dx + L d) = B L (2 a / pi + d) (the integral of a cos over a half
wave length is a lambda / pi = 2 a L / pi), so floating (B L T) puts d = T - 2 a / pi.
Its deck at the middle is then D - d above the still water and the crest a above it:
the openings on the deck edges amidships are under the local surface exactly when
a (1 - 2 / pi) > D - T. With D - T = 0.03 m: H = 2 a > 0.16512 m.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.methods import drainage
from eqsolve.model.loader import load_problem
from eqsolve.physics.wave import Wave, check_not_swamped, swamping

ROOT = Path(__file__).resolve().parents[1]
L, B, D, T = 1.0, 0.5, 0.3, 0.27
H_SWAMP = 2 * (D - T) / (1 - 2 / np.pi)

BOX = f"""name = "open box"
[environment]
water_density = 1025.0
[body]
mass = {1025.0 * L * B * T!r}
center_of_gravity = [0.0, 0.0, 0.1]
[body.hull]
kind = "box"
center = [0.0, 0.0, {D / 2!r}]
size = [{L!r}, {B!r}, {D!r}]
mesh_size = 0.05
[[opening]]
name = "port"
position = [0.0, {-B / 2!r}, @OPENING_Z@]
[[opening]]
name = "starboard"
position = [0.0, {B / 2!r}, @OPENING_Z@]
"""


def _box_text(opening_z):
    return BOX.replace("@OPENING_Z@", repr(opening_z))


@pytest.fixture
def box_file(tmp_path):
    path = tmp_path / "box.toml"
    path.write_text(_box_text(D))
    return path


def test_refused_exactly_beyond_the_closed_form(box_file):
    """1 % below the closed-form height the check passes, 1 % above it refuses, naming
    the heel, the crest and the reason."""
    prob = load_problem(box_file)
    check_not_swamped(prob.with_wave(0.99 * H_SWAMP, 2 * L), "command line", "--wave", [0.0])
    with pytest.raises(InputError, match="every opening beneath the local surface") as err:
        check_not_swamped(prob.with_wave(1.01 * H_SWAMP, 2 * L), "command line", "--wave",
                          [0.0])
    assert err.value.field == "--wave" and "heel 0 deg, crest 0 m" in str(err.value)


def test_every_crest_position_of_a_study_is_checked(box_file):
    """A trough amidships lifts the openings: only the crest position swamps it."""
    prob = load_problem(box_file).with_wave(1.01 * H_SWAMP, 2 * L)
    check_not_swamped(prob, "command line", "--wave", [0.0], crests_m=[L])
    with pytest.raises(InputError, match="crest 0 m"):
        check_not_swamped(prob, "command line", "--wave", [0.0], crests_m=[L, 0.0])


def test_swamped_in_calm_water_is_not_the_waves_doing(tmp_path):
    """Openings below the calm waterline: calm water swamps it already; the wave is not
    refused for it (the states say so)."""
    path = tmp_path / "low.toml"
    path.write_text(_box_text(0.1))
    check_not_swamped(load_problem(path).with_wave(1.5 * H_SWAMP, 2 * L), "command line",
                      "--wave", [0.0])


def test_the_state_found_swamped_says_so(box_file):
    """Solved without the check (drainage on the problem itself), the state beyond the
    closed-form height carries the reason, the one below it none."""
    prob = load_problem(box_file)
    for H, why in ((0.99 * H_SWAMP, None), (1.01 * H_SWAMP, "every opening beneath the "
                                                              "local surface")):
        rec = drainage.solve_curve(prob.with_wave(H, 2 * L), [0.0], {}).states[0].record
        assert rec["converged"] and rec["trim_deg"] == pytest.approx(0.0, abs=1e-9)
        assert rec["wave_swamped"] == why


def test_swamping_of_points():
    """The hull wholly beneath the surface comes first; one opening above it is enough
    not to be swamped through the openings."""
    w = Wave(0.2, 3.0, 0.0, 0.0)  # zeta = 0.1 at x = 0
    hull = np.array([[0.0, 0.0, 0.05], [0.0, 0.1, 0.09]])
    assert swamping(hull, np.zeros((0, 3)), w) == "the hull wholly beneath the local surface"
    ops = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 0.11]])
    assert swamping(hull + [0, 0, 0.05], ops, w) is None
    assert swamping(hull + [0, 0, 0.05], ops[:1], w) == "every opening beneath the local surface"


def test_command_line_refuses_in_one_line(box_file, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    r = subprocess.run([sys.executable, "-m", "eqsolve", str(box_file), "--method", "drainage",
                        "--heel", "0,10", "--wave", f"{1.01 * H_SWAMP:.4f},{2 * L}",
                        "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("eqsolve: error: command line: --wave: ")
    assert "swamps the floating system at heel 0 deg" in lines[0]
    assert not (tmp_path / "o").exists()
