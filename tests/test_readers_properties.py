"""Property-based tests (Hypothesis) of the input contract: mutated criteria and study
files, option lists and API arguments give a clean refusal (InputError; on the command
line exit 2 with one `eqsolve: error:` line) or a valid result, never an internal error
(exit 3) and never a hang. A small example budget in the default suite; the same
properties with a large one are marked slow."""

import contextlib
import io
import math
import signal
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import eqsolve
from eqsolve.cli import main as eqsolve_main
from eqsolve.errors import InputError
from eqsolve.report.criteria import CriteriaSet, load_criteria
from eqsolve.studies.study_file import Study, load_study
from generic import BARGE, REPO


CRITERIA = (REPO / "src" / "eqsolve" / "criteria" / "imo-2008-is-2.2.toml").read_text()
STUDY = f"""\
name = "grid"
problem = "{BARGE}"
method = "drainage"
heel = "0:10:20"
[axes]
pressure = [10000.0, 20000.0]
body_mass = [500.0, 560.0]
cg_z = [0.2]
failed = [[], ["port"]]
[overlay]
cases = "all"
"""
TIME_LIMIT_S = 20.0  # one example: reading a file, or one drainage state of the barge

SMALL = settings(max_examples=15, deadline=None, derandomize=True,
                 suppress_health_check=[HealthCheck.function_scoped_fixture,
                                        HealthCheck.too_slow])  # fmt: skip
LARGE = settings(max_examples=400, deadline=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture,
                                        HealthCheck.too_slow])  # fmt: skip

# --------------------------------------------------------------------------- mutations

NASTY_VALUES = ["1" + "0" * 200, "-1" + "0" * 30, "nan", "inf", "-inf", "1e300", "-0.0",
                '"x"', '""', "true", "[]", "[[[[1]]]]", "{}", "1979-05-27", '"\\u0000"',
                '"a\\nb"', "[" * 40 + "]" * 40, '"' + "y" * 300 + '"']  # fmt: skip


@st.composite
def mutated(draw, text):
    """A text mutated a few times: a value replaced, a line deleted, repeated or cut,
    a random character or bytes put in."""
    lines = text.splitlines()
    for _ in range(draw(st.integers(1, 3))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["value", "delete", "repeat", "cut", "insert", "key"]))
        line = lines[i]
        if op == "value" and "=" in line:
            key = line.split("=", 1)[0]
            lines[i] = f"{key}= {draw(st.sampled_from(NASTY_VALUES))}"
        elif op == "delete":
            del lines[i]
        elif op == "repeat":
            lines.insert(i, line)
        elif op == "cut":
            lines[i] = line[: draw(st.integers(0, len(line)))]
        elif op == "insert":
            ch = draw(st.text(min_size=1, max_size=3))
            j = draw(st.integers(0, len(line)))
            lines[i] = line[:j] + ch + line[j:]
        elif op == "key" and "=" in line:
            lines[i] = draw(st.sampled_from(["bogus", "name", "kind", "limit"])) + " =" + \
                line.split("=", 1)[1]
    return "\n".join(lines) + "\n"


class Hang(Exception):
    pass


def _timed(fn, *args):
    """fn(*args), failing (not hanging) when it takes longer than the bound."""

    def alarm(signum, frame):
        raise Hang(f"no answer within {2 * TIME_LIMIT_S:g} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, 2 * TIME_LIMIT_S)
    t0 = time.perf_counter()
    try:
        out = fn(*args)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    assert time.perf_counter() - t0 < TIME_LIMIT_S
    return out


def _reader_property(tmp_path, text, read, kind):
    f = tmp_path / "f.toml"
    f.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        got = _timed(read, f)
    except InputError as err:
        assert "\n" not in " ".join(str(err).split()), err
        return
    assert isinstance(got, kind)


def check_criteria(tmp_path, text):
    _reader_property(tmp_path, text, lambda f: load_criteria(str(f)), CriteriaSet)


def check_study(tmp_path, text):
    _reader_property(tmp_path, text, load_study, Study)


# --------------------------------------------------------------------------- option lists

OPTION_WORDS = ["--heel", "0", "0,10", "free", "-5:5:5", "0:0:0", "x", "1e400", "-1e6",
                "--heeling-moment", "-1", "1e300", "nan", "--pressure", "2e4", "port=2e4",
                "port=-1", "nope=1", "--failed", "port", "starboard", "port,port", "",
                "--rigid", "--json", "--sensitivity", "--compare", "rigid", "--report",
                "--export-meshes", "--criteria", "imo-2008-is-2.2", "rotorcraft-example",
                "/dev/zero", "--max-elements", "10", "0", "--quiet", "--out", "OUT",
                "--debug", "\n", "--unknown"]  # fmt: skip


def check_options(tmp_path, words):
    args = [str(BARGE), "--method", "drainage"]
    args += [str(tmp_path / "out") if w == "OUT" else w for w in words]
    err = io.StringIO()
    # any word may follow --out: a relative DIR lands in the example's folder
    with contextlib.chdir(tmp_path), contextlib.redirect_stderr(err), \
            contextlib.redirect_stdout(io.StringIO()):
        rc = _timed(eqsolve_main, args)
    text = err.getvalue()
    assert rc in (0, 1, 2), text
    assert "internal error" not in text and "Traceback" not in text
    if rc == 2:
        errors = [line for line in text.splitlines() if line.startswith("eqsolve: error: ")]
        assert len(errors) == 1, text
        assert text.strip().splitlines()[-1] == errors[0]


# --------------------------------------------------------------------------- API arguments

ODD = [None, True, 0, -1, 1.5, float("nan"), float("inf"), 10**45, 10**400, "", "x", "false",
       "port", [], ["port"], [["port"]], {}, {"port": 1e4}, {"port": "1"}, (1,), b"x",
       object(), Path("x"), lambda *a: None]  # fmt: skip
ARGUMENTS = {"heels": ["0", [0.0, 10.0], "free", "0:45:45"], "rigid": [True, False],
             "pressure": [None, 2e4, {"port": 3e4}], "failed": [(), ["port"]],
             "heeling_moment": [None], "sensitivity": [False], "progress": [None],
             "settings": [None, {}], "criteria": [None, "rotorcraft-example"]}  # fmt: skip


@st.composite
def api_arguments(draw):
    kw = {}
    for name, good in ARGUMENTS.items():
        if draw(st.booleans()):
            kw[name] = draw(st.sampled_from(good + ODD))
    return kw


_BARGE_PROBLEM = []


def check_api(kw):
    if not _BARGE_PROBLEM:
        _BARGE_PROBLEM.append(eqsolve.load_problem(BARGE))
    try:
        curve = _timed(lambda: eqsolve.solve(_BARGE_PROBLEM[0], method="drainage", **kw))
    except InputError as err:
        assert err.field and "--" not in err.field, err
        return
    assert curve.states
    for s in curve.states:
        if s["converged"]:
            assert math.isfinite(s["righting_moment_Nm"])


# --------------------------------------------------------------------------- the tests


@SMALL
@given(text=mutated(CRITERIA))
def test_mutated_criteria_files(tmp_path, text):
    check_criteria(tmp_path, text)


@SMALL
@given(text=mutated(STUDY))
def test_mutated_study_files(tmp_path, text):
    check_study(tmp_path, text)


@SMALL
@given(words=st.lists(st.sampled_from(OPTION_WORDS), max_size=6))
def test_option_lists(tmp_path, words):
    check_options(tmp_path, words)


@SMALL
@given(kw=api_arguments())
def test_api_arguments(kw):
    check_api(kw)


@pytest.mark.slow
@LARGE
@given(text=mutated(CRITERIA))
def test_mutated_criteria_files_large(tmp_path, text):
    check_criteria(tmp_path, text)


@pytest.mark.slow
@LARGE
@given(text=mutated(STUDY))
def test_mutated_study_files_large(tmp_path, text):
    check_study(tmp_path, text)


@pytest.mark.slow
@LARGE
@given(words=st.lists(st.sampled_from(OPTION_WORDS), max_size=8))
def test_option_lists_large(tmp_path, words):
    check_options(tmp_path, words)


@pytest.mark.slow
@LARGE
@given(kw=api_arguments())
def test_api_arguments_large(kw):
    check_api(kw)
