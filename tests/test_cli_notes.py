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


# --------------------------------------------------------------------------- every option


def notes_of(problem, method, **asked):
    """The notes eqsolve.api.no_effect_notes gives for `asked` on `method` (no solve):
    each option of `run` against each method, as the command line names them."""
    from eqsolve.api import no_effect_notes
    from eqsolve.methods.registry import METHODS
    from eqsolve.notes import notes_to

    if asked.get("rigid"):  # the load case has made them rigid before the notes are said
        problem = problem.with_rigid_bags()
    got = []
    with notes_to(got.append):
        no_effect_notes(problem, METHODS[method], source="command line",
                        fields={"pressure": "--pressure", "sensitivity": "--sensitivity"},
                        **asked)
    return got


def barge(rigid_bags=()):
    import dataclasses

    from eqsolve.api import load_problem

    p = load_problem(BARGE)
    return dataclasses.replace(p, bags=tuple(
        dataclasses.replace(b, rigid=b.name in rigid_bags) for b in p.bags))


def test_rigid_with_drainage_is_a_note():
    (line,) = notes_of(barge(), "drainage", rigid=True)
    assert line.startswith("--rigid has no effect here") and "drainage" in line
    assert notes_of(barge(), "nlp", rigid=True) == []


def test_pressure_of_a_bag_rigid_in_the_file_is_a_note():
    """--pressure port=... where the file makes port rigid: its pressure enters nothing;
    a pressure for a flexible bag, or for every bag while one is flexible, does."""
    (line,) = notes_of(barge(("port",)), "nlp", pressure={"port": 3.0e4})
    assert line.startswith("--pressure has no effect here: port is rigid")
    assert notes_of(barge(("port",)), "nlp", pressure={"starboard": 3.0e4}) == []
    assert notes_of(barge(("port",)), "nlp", pressure=3.0e4) == []
    (line,) = notes_of(barge(("port", "starboard")), "relax", pressure=3.0e4)
    assert "every bag of the problem is rigid" in line


def test_sensitivity_with_rigid_bags_is_a_note():
    (line,) = notes_of(barge(), "nlp", rigid=True, sensitivity=True)
    assert line.startswith("--sensitivity has no effect here") and "every derivative is 0" in line
    assert notes_of(barge(), "nlp", sensitivity=True) == []


def test_relax_flexible_node_settings_with_rigid_bags_are_notes():
    """Mass scaling, its time step and the contact stiffness act on flexible nodes only;
    at their defaults nothing was asked, so nothing is said."""
    (line,) = notes_of(barge(), "relax", rigid=True, settings={"mass_scaling": False})
    assert line.startswith("--mass-scaling has no effect here")
    (line,) = notes_of(barge(), "relax", rigid=True,
                       settings={"contact_stiffness_N_per_m": 1.0e6})
    assert line.startswith("contact_stiffness_N_per_m has no effect here")
    assert notes_of(barge(), "relax", rigid=True, settings={"mass_scaling": True}) == []
    assert notes_of(barge(), "relax", settings={"mass_scaling": False}) == []


def test_criteria_with_a_free_heel_is_a_note():
    (line,) = notes_of(barge(), "drainage", free=True, criteria_given=True)
    assert line.startswith("--criteria has no effect here: a free heel is one state")
    assert notes_of(barge(), "drainage", criteria_given=True) == []


def test_compare_rigid_of_a_rigid_curve_is_a_note():
    (line,) = notes_of(barge(), "drainage", compare="rigid")
    assert line.startswith("--compare rigid repeats the curve")
    (line,) = notes_of(barge(), "nlp", rigid=True, compare="rigid")
    assert "--rigid makes every bag rigid" in line
    assert notes_of(barge(), "nlp", compare="rigid") == []


def test_a_note_reaches_the_console_once():
    r = run_eqsolve(BARGE, "--heel", "0", "--method", "drainage", "--rigid", "--quiet")
    assert r.returncode == 0, r.stderr
    (line,) = notes(r.stderr)
    assert line == ("eqsolve: note: --rigid has no effect here: method drainage solves "
                    "every bag rigid already")
