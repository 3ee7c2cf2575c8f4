"""`eqsolve study wave`, the wave options of a run, the [wave] table and the API's wave=."""

import json

import numpy as np
import pytest

import eqsolve
from eqsolve.errors import InputError
from eqsolve.model.loader import problem_from_data
from eqsolve.studies import wave as wave_study
from generic import BARGE
from generic import run_eqsolve as run


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("wave") / "study"
    r = run("study", "wave", BARGE, "--wave", "0.3,4", "--wave-heading", "90", "--crests",
            "3", "--heel", "0,20,40", "--method", "drainage", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    return out, r


def test_study_files_and_envelope_from_the_case_files(study_dir):
    """The envelope is, per heel, the least GZ over the crest cases' own curve.json and
    the crest position of that case; the calm case is in calm water."""
    out, r = study_dir
    for name in ("summary.json", "summary.csv", "envelope.png", "overlay.png"):
        assert (out / name).is_file()
    assert (out / "envelope.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads((out / "summary.json").read_text())
    assert doc["calm"] == "calm"
    calm = json.loads((out / "cases" / "calm" / "curve.json").read_text())
    assert calm["environment"]["wave"] is None
    curves = {}
    for j in range(3):
        c = json.loads((out / "cases" / f"crest_{j:02d}" / "curve.json").read_text())
        w = c["environment"]["wave"]
        assert (w["height_m"], w["length_m"], w["heading_deg"]) == (0.3, 4.0, 90.0)
        assert w["crest_m"] == pytest.approx(4.0 * j / 3)
        curves[w["crest_m"]] = {s["heel_deg"]: s["gz_m"] for s in c["states"]}
        for s in c["states"]:
            assert len(s["wave_horizontal_force_N"]) == 2
    assert doc["crest_positions_m"] == pytest.approx(sorted(curves))
    assert [e["heel_deg"] for e in doc["envelope"]] == [0.0, 20.0, 40.0]
    for e in doc["envelope"]:
        gz = {c: v[e["heel_deg"]] for c, v in curves.items()}
        worst = min(gz, key=gz.get)
        assert e["gz_m"] == gz[worst] and e["crest_m"] == pytest.approx(worst)
    # a beam sea heels the body at 0 deg on the slope: the envelope starts below zero
    assert doc["envelope"][0]["gz_m"] < 0 < max(v[0.0] for v in curves.values())
    # the criteria on the calm curve are those of the calm case's own results document
    from eqsolve.report.criteria import DEFAULT_SET, evaluate, load_criteria

    crit = doc["criteria"]
    assert crit["calm"] == evaluate(load_criteria(DEFAULT_SET), calm)
    assert [r["name"] for r in crit["envelope"]["results"]] == \
        [r["name"] for r in crit["calm"]["results"]]
    assert "envelope" in r.stdout
    # the bags' reserve buoyancy, which no wave changes, is in the envelope's summary too
    rb = calm["summary"]["reserve_buoyancy"]
    assert rb is not None and doc["envelope_summary"]["reserve_buoyancy"] == rb


def test_study_rerun_skips(study_dir):
    out, _ = study_dir
    r = run("study", "wave", BARGE, "--wave", "0.3,4", "--wave-heading", "90", "--crests",
            "3", "--heel", "0,20,40", "--method", "drainage", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "summary.json").read_text())
    assert doc["n_skipped"] == 4


@pytest.mark.parametrize("args, field", [
    (["--wave", "0.3,4", "--crests", "0"], "--crests"),
    (["--crests", "3"], "--wave"),
    (["--wave", "0.3,4", "--method", "relax"], "--method"),
    (["--wave", "1,4"], "--wave"),
    (["--wave", "inf,4"], "--wave"),
])
def test_study_bad_input(tmp_path, args, field):
    r = run("study", "wave", BARGE, *args, "--heel", "0", "--out", tmp_path / "s", "--quiet")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"eqsolve: error: command line: {field}:")
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("args, message", [
    (["--wave", "0,4"], "height must be > 0"),
    (["--wave", "0.2,0"], "length must be > 0"),
    (["--wave", "0.2,-1"], "length must be > 0"),
    (["--wave", "0.6,4"], "beyond breaking"),
    (["--wave", "nan,4"], "HEIGHT,LENGTH"),
    (["--wave", "0.2,3", "--wave-heading", "inf"], "--wave-heading"),
    (["--wave", "0.2,3", "--method", "relax"], "method relax cannot solve in a wave"),
    (["--wave-crest", "0.5"], "needs its height and its length"),
])
def test_run_bad_wave(tmp_path, args, message):
    """Bad waves: one `eqsolve: error:` line naming the option, exit 2, nothing written."""
    r = run(BARGE, "--heel", "0", *args, "--out", tmp_path / "o")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("eqsolve: error: command line: --")
    assert message in lines[0]
    assert not (tmp_path / "o").exists()


def test_run_in_a_wave_records_it(tmp_path):
    r = run(BARGE, "--heel", "0,30", "--method", "drainage", "--wave", "0.3,4",
            "--wave-heading", "45", "--wave-crest", "0.5", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["environment"]["wave"] == {"height_m": 0.3, "length_m": 4.0,
                                          "heading_deg": 45.0, "crest_m": 0.5,
                                          "profile": "sine", "steepness": 0.3 / 4}
    for s in doc["states"]:
        fx, fy = s["wave_horizontal_force_N"]
        assert np.isfinite(fx) and np.isfinite(fy) and abs(fx) + abs(fy) > 1.0
    calm = json.loads(run(BARGE, "--heel", "0", "--method", "drainage", "--json").stdout)
    assert calm["environment"]["wave"] is None
    assert "wave_horizontal_force_N" not in calm["states"][0]


def barge_tables(wave):
    import tomllib

    data = tomllib.loads(BARGE.read_text())
    data["wave"] = wave
    return data


def test_wave_table_and_api():
    """[wave] in the file, the API's wave= overriding it, and bad tables naming the field."""
    p = problem_from_data(barge_tables({"height": 0.2, "length": 3.0, "heading_deg": 90.0,
                                        "profile": "trochoid"}), BARGE)
    assert p.wave == eqsolve.Wave(0.2, 3.0, 90.0, 0.0, "trochoid")
    for bad, fld in (({"height": 0.2}, "wave.length"),
                     ({"height": 0.2, "length": 3.0, "crest": 1.0}, "wave.crest"),
                     ({"height": -0.2, "length": 3.0}, "wave.height"),
                     ({"height": 0.2, "length": 3.0, "profile": "cnoidal"}, "wave.profile")):
        with pytest.raises(InputError) as err:
            problem_from_data(barge_tables(bad), BARGE)
        assert err.value.field == fld
    c = eqsolve.solve(p, [10.0], method="drainage", wave={"crest_m": 0.75})
    assert c.document["environment"]["wave"]["crest_m"] == 0.75
    assert c.document["environment"]["wave"]["profile"] == "trochoid"
    c2 = eqsolve.solve(eqsolve.load_problem(BARGE), [10.0], method="drainage",
                       wave=eqsolve.Wave(0.2, 3.0, 90.0, 0.75, "trochoid"))
    assert c2.states[0]["gz_m"] == c.states[0]["gz_m"]
    with pytest.raises(InputError, match="wave"):
        eqsolve.solve(eqsolve.load_problem(BARGE), [10.0], method="drainage",
                      wave=(0.2, float("nan")))


def test_envelope_needs_every_crest():
    """A heel where one crest position did not converge has no envelope value."""
    from eqsolve.studies.grid import CaseResult

    def case(cid, crest, gz):
        w = None if crest is None else {"crest_m": crest}
        return CaseResult(cid, {"wave": w}, "done", curve=[
            {"heel_deg": h, "gz_m": g, "converged": g is not None} for h, g in gz.items()])

    res = [case("calm", None, {0.0: 0.0, 10.0: 0.1}),
           case("crest_00", 0.0, {0.0: 0.01, 10.0: 0.08}),
           case("crest_01", 1.5, {0.0: -0.02, 10.0: None})]
    env = wave_study.envelope([0.0, 10.0], res)
    assert env == [{"heel_deg": 0.0, "gz_m": -0.02, "crest_m": 1.5},
                   {"heel_deg": 10.0, "gz_m": None, "crest_m": None}]


def test_envelope_does_not_take_a_swamped_state():
    """A swamped state's GZ is no righting arm: the heel where one crest position is
    swamped has no envelope value, even when that GZ would be the least."""
    from eqsolve.studies.grid import CaseResult

    def case(cid, crest, states):
        return CaseResult(cid, {"wave": {"crest_m": crest}}, "done", curve=[
            {"heel_deg": h, "gz_m": g, "converged": True, "wave_swamped": why}
            for h, (g, why) in states.items()])

    res = [case("crest_00", 0.0, {0.0: (0.01, None), 10.0: (0.08, None)}),
           case("crest_01", 1.5, {0.0: (-0.02, None),
                                  10.0: (-0.5, "every opening beneath the local surface")})]
    env = wave_study.envelope([0.0, 10.0], res)
    assert env == [{"heel_deg": 0.0, "gz_m": -0.02, "crest_m": 1.5},
                   {"heel_deg": 10.0, "gz_m": None, "crest_m": None}]
