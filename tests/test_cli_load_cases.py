"""The load cases through the command line: --failed, --pressure NAME=PA, --heel free,
--heeling-moment, and their usage errors (exit 2, one line naming the option)."""

from __future__ import annotations

import json
from pathlib import Path
import pytest

from eqsolve.cli import main
from generic import BARGE


@pytest.fixture
def run(capsys):
    def run_cli(*args):
        method = [] if "--method" in args else ["--method", "drainage"]  # given once
        rc = main([str(BARGE), *method, "--quiet", *args])
        out, err = capsys.readouterr()
        return rc, out, err

    return run_cli


def one_line(err):
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("eqsolve: error: command line: ")
    return lines[0]


@pytest.mark.parametrize("args, option", [
    (["--failed", "keel"], "--failed"),
    (["--failed", "port,"], "--failed"),
    (["--pressure", "keel=20000"], "--pressure"),
    (["--pressure", "port=-5"], "--pressure"),
    (["--pressure", "port=1e400"], "--pressure"),
    (["--failed", "port", "--pressure", "port=20000"], "--pressure"),
    (["--heeling-moment", "10"], "--heeling-moment"),
    (["--heel", "free", "--heeling-moment", "nan"], "--heeling-moment"),
    (["--heel", "free", "--method", "relax"], "--heel"),
])  # fmt: skip
def test_bad_load_case_is_one_line_naming_the_option(run, tmp_path, args, option):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "curve.json").write_text("earlier\n")
    heel = [] if "--heel" in args else ["--heel", "0,10"]  # --heel may be given once
    rc, _, err = run(*heel, *args, "--out", str(out_dir))
    assert rc == 2
    assert f"command line: {option}: " in one_line(err)
    assert (out_dir / "curve.json").read_text() == "earlier\n"


def test_failed_bag_records_and_settings(run):
    rc, out, _ = run("--heel", "-10:10:20", "--failed", "port", "--json")
    assert rc == 0
    doc = json.loads(out)
    assert doc["settings"]["failed_bags"] == ["port"]
    for s in doc["states"]:
        port = next(b for b in s["bags"] if b["name"] == "port")
        assert port["failed"] is True and port["volume_m3"] == 0
        assert port["submerged_volume_m3"] == 0 and port["pressure_gauge_Pa"] is None
        assert all(t == 0 for t in port["strap_tension_N"])
        assert next(b for b in s["bags"] if b["name"] == "starboard")["failed"] is False
    # one bag of two failed: the barge lists toward it (+heel lowers the port side)
    assert doc["summary"]["equilibrium_heel_deg"] > 0


def test_per_bag_pressure_is_stamped_as_an_object(run):
    rc, out, _ = run("--heel", "0", "--pressure", "port=25000,starboard=15000",
                     "--json")  # fmt: skip
    assert rc == 0
    doc = json.loads(out)
    assert doc["settings"]["pressure_override_Pa"] == {"port": 25000.0, "starboard": 15000.0}
    pressures = {b["name"]: b["design_pressure_Pa"] for b in doc["states"][0]["bags"]}
    assert pressures == {"port": 25000.0, "starboard": 15000.0}


def test_free_heel_under_a_heeling_moment_equals_the_imposed_heel_solve(run):
    """--heel free --heeling-moment NM finds the heel where the imposed-heel M is NM."""
    rc, out, _ = run("--heel", "free", "--heeling-moment", "300", "--json")
    assert rc == 0
    free = json.loads(out)["states"][0]
    assert free["heel_free"] is True and free["righting_moment_Nm"] == pytest.approx(300.0)
    rc, out, _ = run("--heel", repr(free["heel_deg"]), "--json")
    imposed = json.loads(out)["states"][0]
    assert imposed["heel_free"] is False
    assert imposed["righting_moment_Nm"] == pytest.approx(300.0, rel=1e-6)


def test_a_moment_above_the_largest_righting_moment_capsizes(run):
    rc, out, err = run("--heel", "free", "--heeling-moment", "5000", "--json")
    assert rc == 1
    s = json.loads(out)["states"][0]
    assert s["converged"] is False
    assert s["failure"] == "capsizes: heeling moment above the maximum righting moment"
    assert "did not converge (heel free: capsizes" in err


def test_an_out_path_component_too_long_is_a_usage_error(run, tmp_path):
    """A name over 255 bytes cannot exist on the file system: one line naming --out."""
    rc, _, err = run("--heel", "0", "--out", str(tmp_path / ("a" * 300) / "x"))
    assert rc == 2
    assert "command line: --out: " in one_line(err)


@pytest.mark.parametrize("method", ["drainage", "nlp"])
def test_a_cg_beyond_the_hull_end_is_a_state_not_converged(capsys, tmp_path, method):
    """The barge with its CG over the bow end (x = 0 of a 4 m box centred at x = 2): no
    trim balances it. Every state is reported not converged with the reason (exit 1),
    never a traceback."""
    text = (Path(__file__).parent / "data" / "barge_two_spheres.toml").read_text()
    bow = tmp_path / "bow.toml"
    bow.write_text(text.replace("center_of_gravity = [2.0, 0.0, 0.05]",
                                "center_of_gravity = [0.0, 0.0, 0.05]"))  # fmt: skip
    rc = main([str(bow), "--method", method, "--heel", "0,10", "--json", "--quiet"])
    out, err = capsys.readouterr()
    assert rc == 1
    states = json.loads(out)["states"]
    assert all(s["converged"] is False and "no equilibrium" in s["failure"] for s in states)
    assert all(s["righting_moment_Nm"] is None for s in states)
    assert "Traceback" not in err
