"""A study file's `wave` axis (docs/studies.md): its values, its cases' problems, the
cases solved on the engine against the curve in the same wave solved directly."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.methods import registry
from eqsolve.physics.wave import Wave
from eqsolve.studies import grid
from eqsolve.studies.study_file import apply_parameters, load_study

ROOT = Path(__file__).resolve().parents[1]

# A wall-sided box 1 m x 0.5 m x 0.3 m at a draft of 0.15 m, its CG 0.1 m above the
# keel (GM = T/2 + B^2/(12 T) - KG = 0.114 m), with a [wave] of its own that every case
# of the studies below replaces.
BOX = """name = "box"
[environment]
water_density = 1025.0
[body]
mass = 76.875
center_of_gravity = [0.0, 0.0, 0.1]
[body.hull]
kind = "box"
center = [0.0, 0.0, 0.15]
size = [1.0, 0.5, 0.3]
mesh_size = 0.05
[wave]
height = 0.1
length = 2.0
"""
HEAD = 'problem = "box.toml"\nmethod = "drainage"\n'
# A beam sea 2,000 beams long, the CG where the surface is steepest: over the box the
# surface is a plane tilted by alpha = atan(pi H / lambda) (tests/test_wave_hydrostatics.py,
# test b): GZ(phi) = GZ_calm(phi - alpha) / cos(alpha).
LAM = 1000.0
H = LAM / 10
ALPHA = np.degrees(np.arctan(np.pi * H / LAM))
SLOPE = f"{{height = {H!r}, length = {LAM!r}, heading_deg = 90.0, crest_m = {LAM / 4!r}}}"


def study_file(tmp_path, body):
    (tmp_path / "box.toml").write_text(BOX)
    path = tmp_path / "study.toml"
    path.write_text(HEAD + body)
    return path


def test_axis_values_ids_and_problems(tmp_path):
    """"calm" is calm water whatever the problem file says; a table is the [wave] of
    that case, with the [wave] defaults (heading 0, crest 0, sine) filled in."""
    st = load_study(study_file(tmp_path, '[axes]\nwave = ["calm", {height = 0.12, '
                               'length = 2.0, heading_deg = 90.0, crest_m = 0.5}]\n'))
    assert st.axes == ("wave",)
    assert [c.case_id for c in st.cases] == ["wave=calm", "wave=H0.12xL2@90deg+0.5m"]
    calm, beam = (apply_parameters(st.problem, c.parameters)[0] for c in st.cases)
    assert st.problem.wave == Wave(0.1, 2.0)
    assert calm.wave is None
    assert beam.wave == Wave(0.12, 2.0, 90.0, 0.5, "sine")


def test_listed_cases_take_a_wave(tmp_path):
    st = load_study(study_file(tmp_path, '[[case]]\nname = "beam"\nwave = {height = 0.12, '
                               'length = 2.0, heading_deg = 90.0, profile = "trochoid"}\n'
                               '[[case]]\nname = "still"\nwave = "calm"\n'))
    assert [c.case_id for c in st.cases] == ["beam_wave=H0.12xL2@90deg+0m-trochoid",
                                             "still_wave=calm"]
    beam = apply_parameters(st.problem, st.cases[0].parameters)[0]
    assert beam.wave == Wave(0.12, 2.0, 90.0, 0.0, "trochoid")


@pytest.mark.parametrize("value, field, message", [
    ("[{height = 0.12}]", "axes.wave[0].length", "required key is missing"),
    ("[{height = 0.12, length = 2.0, hight = 1}]", "axes.wave[0].hight", "did you mean 'height'"),
    ("[{height = 0.5, length = 2.0}]", "axes.wave[0].height", "beyond breaking"),
    ("[{height = -0.1, length = 2.0}]", "axes.wave[0].height", "must be > 0"),
    ('["still"]', "axes.wave[0]", 'or "calm"'),
    ('[{height = 0.12, length = 2.0, profile = "cnoidal"}]', "axes.wave[0].profile",
     "must be one of sine, trochoid"),
    ('["calm", "calm"]', "axes.wave[1]", "repeats axes.wave[0]"),
])
def test_bad_values_name_their_field(tmp_path, value, field, message):
    with pytest.raises(InputError) as err:
        load_study(study_file(tmp_path, f"[axes]\nwave = {value}\n"))
    assert err.value.field == field and message in err.value.message


def test_bad_value_on_the_command_line_is_one_line(tmp_path):
    path = study_file(tmp_path, "[axes]\nwave = [{height = 0.12}]\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    r = subprocess.run([sys.executable, "-m", "eqsolve", "study", "grid", str(path), "--out",
                        str(tmp_path / "o"), "--quiet"], capture_output=True, text=True,
                       env=env, timeout=900)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert lines == [f"eqsolve: error: {path}: axes.wave[0].length: required key is missing"]
    assert not (tmp_path / "o").exists()


def test_cases_solved_on_the_engine_are_the_curves_in_their_waves(tmp_path):
    """The calm case and a long beam sea's case of one study: each case's curve.json is
    the direct solve in its own water, bit for bit, records its wave, and the two obey
    the tilted plane's closed form: on the slope (heel alpha) the symmetric box has no
    GZ, and upright its GZ is GZ_calm(-alpha) / cos(alpha) = -GZ_calm(alpha) / cos(alpha)."""
    heels = [0.0, round(float(ALPHA), 6)]
    path = study_file(tmp_path, f"heel = {heels!r}\n[axes]\nwave = [\"calm\", {SLOPE}]\n")
    st = load_study(path)
    out = tmp_path / "out"
    results = grid.run_cases(st, out, 1, None, None)
    assert [r.status for r in results] == ["done", "done"]
    docs = {r.case_id: json.loads((out / "cases" / r.case_id / "curve.json").read_text())
            for r in results}
    calm = docs["wave=calm"]
    wavy = next(d for k, d in docs.items() if k != "wave=calm")
    assert calm["environment"]["wave"] is None
    assert wavy["environment"]["wave"]["height_m"] == H
    assert wavy["environment"]["wave"]["crest_m"] == LAM / 4
    for doc, case in zip((calm, wavy), st.cases):
        problem = apply_parameters(st.problem, case.parameters)[0]
        direct = registry.solve_curve(problem, heels, "drainage").states
        assert [s["gz_m"] for s in doc["states"]] == [s.record["gz_m"] for s in direct]
    gz_calm = [s["gz_m"] for s in calm["states"]]
    gz_wave = [s["gz_m"] for s in wavy["states"]]
    tol = 2e-6 * abs(gz_calm[1])  # the surface's curvature over the box, as in test b
    assert gz_wave[1] == pytest.approx(0.0, abs=tol)
    assert gz_wave[0] == pytest.approx(-gz_calm[1] / np.cos(np.radians(ALPHA)), abs=tol)
    assert all("wave_horizontal_force_N" in s for s in wavy["states"])
