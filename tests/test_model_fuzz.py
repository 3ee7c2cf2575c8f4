"""Property-based fuzzing of the problem loader and the command line.

The promise (docs/cli.md): whatever the input, eqsolve exits 0, 1 or 2; on 2 it prints
exactly one stderr line starting `eqsolve: error:` and leaves DIR as it was; on 0 or 1
it prints strict JSON whose converged states have finite values and small residuals.
The mutations are those a user or a broken script makes: deleted keys, swapped types,
extreme numbers, odd names, truncated text. The loader runs in-process on a few hundred
cases, the command line on a few dozen (drainage, few heels), so the test stays within a
minute; `-m slow` runs a longer campaign.

Every case runs under an element cap of FUZZ_CAP triangles (--max-elements; the
estimate refuses more before anything is meshed), so a mutated mesh_size or radius
costs at most a small mesh: the memory of a case stays near that of the test problems
whatever the machine's load, and the cap itself (exit 2 naming the field) is one of
the behaviours under test.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eqsolve.cli import main as cli_main
from eqsolve.errors import InputError
from eqsolve.model.loader import load_problem
from eqsolve.physics.acceptance import FORCE_RTOL
from generic import DATA

SOURCES = {p.name: p.read_text() for p in (DATA / "barge_two_spheres.toml",
                                           DATA / "plate_on_cylinder_bag.toml")}  # fmt: skip

FUZZ_CAP = 20_000  # triangles of one case (the default cap is 10 times more)

EXTREMES = [0, -1, 1e-300, 1e300, -1e300, 1e-4, 1e6, float("nan"), float("inf"), 2**70,
            "", "x" * 300, "名前", True, [], {}, [1.0, 2.0], [[1.0] * 3] * 3]  # fmt: skip


def _paths(node, prefix=()):
    """Every (path, value) of a parsed TOML document, tables and arrays of tables walked."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,), v
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            if isinstance(v, (dict, list)):
                yield prefix + (i,), v
                yield from _paths(v, prefix + (i,))


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def _dump(doc) -> str:
    """A minimal TOML writer for the mutated documents (tables, arrays of tables, values)."""
    lines = []

    def table(node, name):
        scalars = {k: v for k, v in node.items()
                   if not isinstance(v, dict) and not _is_table_array(v)}  # fmt: skip
        if name:
            lines.append(f"[{name}]")
        for k, v in scalars.items():
            lines.append(f"{json.dumps(k)} = {_toml_value(v)}")
        for k, v in node.items():
            sub = f"{name}.{json.dumps(k)}" if name else json.dumps(k)
            if isinstance(v, dict):
                table(v, sub)
            elif _is_table_array(v):
                for item in v:
                    lines.append(f"[[{sub}]]")
                    for kk, vv in item.items():
                        lines.append(f"{json.dumps(kk)} = {_toml_value(vv)}")

    table(doc, "")
    return "\n".join(lines) + "\n"


def _is_table_array(v):
    return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)


@st.composite
def mutated_problem(draw):
    name = draw(st.sampled_from(sorted(SOURCES)))
    text = SOURCES[name]
    kind = draw(st.sampled_from(["delete", "replace", "truncate", "rename", "noop"]))
    if kind == "truncate":
        return text[: draw(st.integers(0, len(text)))]
    doc = tomllib.loads(text)
    paths = [p for p, _ in _paths(doc)]
    path = draw(st.sampled_from(paths))
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    last = path[-1]
    if kind == "delete":
        if isinstance(parent, dict):
            del parent[last]
        else:
            parent.pop(last)
    elif kind == "replace":
        parent[last] = draw(st.sampled_from(EXTREMES) | st.floats(allow_nan=False, width=32))
    elif kind == "rename" and isinstance(parent, dict):
        parent[draw(st.sampled_from(["colour", "", "name ", "x" * 200]))] = parent.pop(last)
    try:
        return _dump(doc)
    except TypeError:
        return text


def _one_error_line(err: str) -> str:
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("eqsolve: error: "), err
    return lines[0]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_problem())
def test_loader_gives_a_problem_or_one_input_error(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "problem.toml"
    path.write_text(text, encoding="utf-8")
    try:
        load_problem(path, max_elements=FUZZ_CAP)
    except InputError as err:
        assert "\n" not in str(err).strip()
        assert str(path) in str(err) or "<" in str(err)


def _tree(d: Path) -> dict:
    """Every path below d with its bytes (files) or None (folders)."""
    return {str(p.relative_to(d)): p.read_bytes() if p.is_file() else None
            for p in sorted(d.rglob("*"))}  # fmt: skip


def _check_document(doc):
    for s in doc["states"]:
        if not s.get("converged"):
            assert s.get("failure"), s
            continue
        for key in ("heel_deg", "righting_moment_Nm", "gz_m", "trim_deg", "cg_height_m",
                    "potential_J"):  # fmt: skip
            assert s[key] is not None and math.isfinite(s[key]), (key, s)
        assert all(math.isfinite(x) for x in s["cg_world_m"]), s
        weight = doc["weight_N"]
        assert abs(s["residuals"]["vertical_force_N"]) <= FORCE_RTOL * weight, s["residuals"]


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(mutated_problem())
def test_command_line_exits_cleanly(tmp_path_factory, capfd, text):
    base = tmp_path_factory.mktemp("fuzzcli")
    path = base / "problem.toml"
    path.write_text(text, encoding="utf-8")
    out = base / "out"
    (out / "meshes" / "heel_+020.0").mkdir(parents=True)
    (out / "curve.json").write_text("earlier results\n")
    (out / "meshes" / "heel_+020.0" / "hull.ply").write_bytes(b"earlier mesh\n")
    before = _tree(out)
    # capfd: what the libraries write to the file descriptors counts too
    rc = cli_main(["run", str(path), "--method", "drainage", "--heel", "0,20", "--json",
                   "--quiet", "--out", str(out), "--export-meshes",
                   "--max-elements", str(FUZZ_CAP)])  # fmt: skip
    captured = capfd.readouterr()
    assert rc in (0, 1, 2), (rc, captured.err)
    if rc == 2:
        _one_error_line(captured.err)
        assert captured.out == ""
        assert _tree(out) == before
    else:
        # only eqsolve's own lines (rc 1: the warning naming the heels not converged)
        assert all(ln.startswith("eqsolve: warning: ") for ln in captured.err.splitlines()), \
            captured.err  # fmt: skip
        doc = json.loads(captured.out)
        _check_document(doc)
        assert json.loads((out / "curve.json").read_text()) == doc


@pytest.mark.slow
@settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_problem())
def test_loader_campaign(tmp_path_factory, text):
    test_loader_gives_a_problem_or_one_input_error.hypothesis.inner_test(tmp_path_factory,
                                                                         text)  # fmt: skip
