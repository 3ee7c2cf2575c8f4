"""An option that changes nothing in the method asked says so in one `eqsolve: note:` line."""

import json

from generic import BARGE, run_eqsolve


def notes(stderr):
    return [ln for ln in stderr.splitlines() if ln.startswith("eqsolve: note:")]


def test_pressure_with_rigid_bags_is_a_note_and_changes_nothing():
    # drainage solves every bag rigid at its design shape: the gauge pressure does not
    # enter its hydrostatics, so the curve is the same bit for bit.
    plain = run_eqsolve(BARGE, "--heel", "0,10", "--method", "drainage", "--json")
    asked = run_eqsolve(BARGE, "--heel", "0,10", "--method", "drainage", "--json",
                        "--pressure", "30000")
    assert plain.returncode == asked.returncode == 0
    assert notes(plain.stderr) == []
    (line,) = notes(asked.stderr)
    assert "--pressure" in line and "drainage" in line
    m = lambda r: [s["righting_moment_Nm"] for s in json.loads(r.stdout)["states"]]
    assert m(asked) == m(plain)


def test_pressure_with_rigid_of_another_method_is_a_note_too():
    r = run_eqsolve(BARGE, "--heel", "0", "--method", "nlp", "--rigid", "--pressure",
                    "30000", "--quiet")
    assert r.returncode == 0, r.stderr
    (line,) = notes(r.stderr)
    assert "--pressure" in line and "rigid" in line
