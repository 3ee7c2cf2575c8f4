"""A free heel under a heeling moment beyond the largest righting moment (a capsize):
exit 1 with the reason on stderr through every output, a progress callback always
handed a number, and the API's Curve.write; and only a real capsize: drainage's free
heel passes a local maximum of M on the way to the root.
"""

import json
import math

import pytest

import eqsolve
from eqsolve.cli import main as eqsolve_main
from eqsolve.methods import drainage, registry
from eqsolve.methods.skeleton import CAPSIZES
from generic import DATA


BARGE = str(DATA / "barge_two_spheres.toml")
BIG = "1e5"  # N m: about 100 times the barge's largest righting moment


@pytest.fixture(scope="module")
def all_failed():
    p = eqsolve.bundled_problem()
    return p, [b.name for b in p.bags]


@pytest.mark.parametrize("moment", [0.0, -1.0])
def test_all_bags_failed_free_heel_is_past_the_local_maximum(all_failed, moment):
    """The bundled model with every bag failed: M is 2.00 N m upright, grows to 2.09 at
    -4 deg and crosses 0 near -10.7 deg. Both methods find that root (not a capsize),
    within 0.05 deg of each other, and the imposed heel there balances the moment."""
    problem, names = all_failed
    found = {}
    for method in ("drainage", "nlp"):
        c = eqsolve.solve(problem, heels="free", method=method, failed=names,
                          heeling_moment=moment)
        s = c.states[0]
        assert s["converged"], s.get("failure")
        found[method] = s["heel_deg"]
    assert -14.0 < found["drainage"] < -9.5  # -10.71 at 0 N m, -12.13 at -1 N m
    assert abs(found["drainage"] - found["nlp"]) < 0.05
    back = eqsolve.solve(problem, heels=[found["drainage"]], method="drainage", failed=names)
    assert back.states[0]["righting_moment_Nm"] == pytest.approx(moment, abs=1e-6)


def test_drainage_march_does_not_stop_where_m_stops_growing(monkeypatch):
    """M(phi) = 2 - 3 phi - 40 phi^2 (N m, phi in rad) grows from 2 upright to a maximum
    of 2.056 at -0.0375 rad, on the side the body turns, and crosses 0 at
    phi = (-3 - sqrt(329)) / 80 = -0.26423 rad: free_equilibrium reaches that root. A
    moment of 10 N m, above every M toward +heel, is a capsize."""

    def M(phi):
        return 2.0 - 3.0 * phi - 40.0 * phi**2

    class State:
        def __init__(self, phi):
            self.heel, self.trim, self.h, self.sub, self.cg_world = phi, 0.0, 0.0, None, None

    class Float:
        weight = 1.0

        def equilibrium(self, phi, trim, h):
            return State(phi)

    monkeypatch.setattr(drainage, "righting_moment", lambda rf, st: M(st.heel))
    monkeypatch.setattr(drainage, "gm_waterplane", lambda sub, cg: 1.0)
    st = drainage.free_equilibrium(Float(), State(0.0), 0.0)
    assert st.heel == pytest.approx((-3.0 - math.sqrt(329.0)) / 80.0, abs=1e-10)
    with pytest.raises(drainage.Capsize):
        drainage.free_equilibrium(Float(), State(0.0), 10.0)


def _run(args, capsys):
    rc = eqsolve_main(args)
    out, err = capsys.readouterr()
    return rc, out, err


def _assert_capsize_stderr(err):
    assert "Traceback" not in err
    assert "internal error" not in err
    warn = [line for line in err.splitlines() if line.startswith("eqsolve: warning:")]
    assert len(warn) == 1 and CAPSIZES in warn[0]


@pytest.mark.parametrize("method", ["drainage", "nlp"])
def test_capsize_through_every_output(method, tmp_path, capsys):
    out_dir = tmp_path / "out"
    rc, out, err = _run([BARGE, "--heel", "free", "--heeling-moment", BIG, "--method", method,
                         "--out", str(out_dir), "--report", "--export-meshes",
                         "--compare", "rigid"], capsys)
    assert rc == 1
    _assert_capsize_stderr(err)
    assert "heel free (none found)" in err  # the progress line
    doc = json.loads((out_dir / "curve.json").read_text())
    (state,) = doc["states"]
    assert state["converged"] is False and state["heel_deg"] is None
    assert state["failure"] == CAPSIZES
    assert doc["comparison"]["states"][0]["failure"] == CAPSIZES
    for name in ("curve.csv", "curve.png", "report.pdf"):
        assert (out_dir / name).stat().st_size > 0
    assert not list(out_dir.glob(".eqsolve-staging-*"))


def test_capsize_json_and_console(capsys):
    rc, out, err = _run([BARGE, "--heel", "free", "--heeling-moment", BIG, "--method",
                         "drainage", "--json"], capsys)
    assert rc == 1
    _assert_capsize_stderr(err)
    assert json.loads(out)["states"][0]["failure"] == CAPSIZES
    rc, out, err = _run([BARGE, "--heel", "free", "--heeling-moment=-1e5", "--method",
                         "drainage"], capsys)
    assert rc == 1
    _assert_capsize_stderr(err)
    assert "converged" in out


def test_capsize_through_the_api(tmp_path):
    problem = eqsolve.load_problem(BARGE)
    seen = []
    curve = eqsolve.solve(problem, heels="free", method="drainage", heeling_moment=1e5,
                          progress=lambda done, total, heel: seen.append(heel))
    assert len(seen) == 1 and isinstance(seen[0], float) and math.isnan(seen[0])
    assert curve.states[0]["failure"] == CAPSIZES
    written = curve.write(tmp_path / "api")
    assert {p.name for p in written} >= {"curve.json", "curve.csv", "curve.png"}
    fig = curve.plot()
    assert fig is not None
    from eqsolve.report.pdf import report_pdf
    assert report_pdf(curve.to_dict(), problem=curve.problem)[:4] == b"%PDF"


def test_registry_progress_is_never_handed_none():
    problem = eqsolve.load_problem(BARGE).with_rigid_bags()
    seen = []
    registry.solve_free(problem, "drainage", {}, 1e5, lambda d, t, h: seen.append(h))
    assert seen and all(isinstance(h, float) for h in seen)
