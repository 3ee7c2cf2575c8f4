"""Method capabilities: declared in each row of eqsolve.methods.registry, checked by one
function, check_capabilities, with the same error wherever a problem meets a method."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from eqsolve import api
from eqsolve.cli import main
from eqsolve.errors import InputError
from eqsolve.methods import registry
from eqsolve.methods.registry import METHODS, check_capabilities
from eqsolve.model.loader import load_problem

BARGE = Path(__file__).parent / "data" / "barge_two_spheres.toml"


@pytest.fixture(scope="module")
def barge():
    return load_problem(BARGE)


def refusal(problem, m, **asked) -> InputError:
    with pytest.raises(InputError) as info:
        check_capabilities(problem, m, **asked)
    return info.value


def test_the_rows_declare_what_each_method_solves():
    table = {name: (m.free_heel, m.sensitivities, m.waves, m.membranes, m.rigid_only)
             for name, m in METHODS.items()}
    assert table == {
        "nlp": (True, True, True, ("svk", "tension-field"), False),
        "relax": (False, False, False, ("svk",), False),
        "drainage": (True, False, True, ("svk", "tension-field"), True),
    }


def test_each_undeclared_capability_is_refused_in_its_words(barge):
    relax, drainage = METHODS["relax"], METHODS["drainage"]
    err = refusal(barge, relax, free_heel=True)
    assert (err.field, err.message) == ("heel", "method relax has no free heel (methods "
                                                "with one: nlp, drainage)")
    err = refusal(barge, drainage, sensitivity=True)
    assert err.message == "method drainage gives no sensitivities (nlp does)"
    err = refusal(barge, METHODS["nlp"], free_heel=True, sensitivity=True)
    assert (err.field, err.message) == ("sensitivity", "not available with a free heel")
    err = refusal(barge.with_wave(0.1, 3.0), relax)
    assert (err.field, err.message) == ("method", "method relax cannot solve in a wave "
                                                  "(methods that can: nlp, drainage)")


def test_a_membrane_law_a_method_lacks_names_the_bags_field(barge):
    tf = dataclasses.replace(barge, bags=tuple(
        dataclasses.replace(b, membrane="tension-field") for b in barge.bags))
    err = refusal(tf, METHODS["relax"])
    assert (err.file, err.field) == (str(BARGE), "bag[0].membrane")
    assert err.message == ("'tension-field' is not available with --method relax (its "
                           "membrane is SVK): use --method nlp, or membrane = \"svk\"")
    check_capabilities(tf, METHODS["nlp"])
    check_capabilities(tf, METHODS["drainage"])  # rigid only: no membrane is solved
    check_capabilities(tf.with_rigid_bags(), METHODS["relax"])  # rigid bags: none either


def test_a_new_row_is_checked_by_what_it_declares(barge):
    """A method row is its declarations: one that lists only box hulls refuses flexible
    bags on a sphere hull, names the methods that can, and accepts rigid bags."""
    row = dataclasses.replace(METHODS["nlp"], name="boxonly", contact_hull_kinds=("box",))
    on_sphere = dataclasses.replace(barge, body=dataclasses.replace(
        barge.body, hull=dataclasses.replace(barge.body.hull, kind="sphere")))
    err = refusal(on_sphere, row)
    assert err.message == ("method boxonly cannot resolve the contact of flexible bags "
                           "against a sphere hull (methods that can: nlp, relax, drainage; "
                           "or make the bags rigid)")
    check_capabilities(barge, row)
    check_capabilities(on_sphere.with_rigid_bags(), row)


def test_the_api_and_the_registry_give_the_same_refusal(barge):
    with pytest.raises(InputError) as info:
        api.solve(barge, "free", "relax")
    assert (info.value.field, info.value.message) == (
        "heels", "method relax has no free heel (methods with one: nlp, drainage)")
    with pytest.raises(InputError) as info:
        registry.solve_free(barge, "relax", {}, 0.0)
    assert info.value.message == "method relax has no free heel (methods with one: nlp, " \
        "drainage)"


def test_the_command_line_reports_one_line_and_exits_2(capsys):
    code = main([str(BARGE), "--heel", "free", "--method", "relax", "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == ["eqsolve: error: command line: --heel: method relax has no free heel "
                   "(methods with one: nlp, drainage)"]
