"""The limiting CG (eqsolve.studies.limiting_cg, docs/criteria.md "limiting CG").

On the barge of tests/data/barge_two_spheres.toml (fore-and-aft symmetric: it never
trims), raising the rigid body's CG by dz changes the potential by m_b g dz cos(heel) at
every pose, so GZ(z) = GZ(z0) - (m_b / m_total) sin(heel) (z - z0) exactly, for rigid and
flexible bags (the added term depends on neither heave nor the bag nodes). The limit of a
GM0 criterion then has a closed form, and nlp's KKT derivative dM/dz must equal the
rigid-body relation.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from eqsolve.errors import InputError
from eqsolve.methods.registry import solve_curve
from eqsolve.report.criteria import evaluate_detailed, parse_criteria
from eqsolve.report.document import build_document
from eqsolve.studies.limiting_cg import (
    BRACKET_WIDTH_M,
    COLUMNS,
    limiting_cg,
    problem_at,
    write_limiting_cg,
)

HEELS = [float(h) for h in range(-5, 91, 5)]
REACHABLE = parse_criteria("""
name = "barge: limits the barge reaches"
[[criterion]]
name = "gm0"
kind = "gm0"
comparison = ">="
limit = 0.2
[[criterion]]
name = "area_0_30"
kind = "area"
from = 0.0
to = 30.0
comparison = ">="
limit = 0.03
[[criterion]]
name = "gz_at_30_or_more"
kind = "gz_at_or_beyond"
angle = 30.0
comparison = ">="
limit = 0.08
""", "barge.toml")  # fmt: skip
GM0_ONLY = parse_criteria("""
name = "gm0 only"
[[criterion]]
name = "gm0"
kind = "gm0"
comparison = ">="
limit = 0.2
""", "gm0.toml")  # fmt: skip


@pytest.fixture(scope="module")
def engine():
    """One cluster of the engine's own workers for the searches below: starting one per
    search (jobs=1) cost more than the drainage solves it ran. What a cluster of its own
    does (a rerun starts none, two workers give one's rows) is tested on the engine."""
    from eqsolve.studies import grid

    with grid.quiet_dask(), grid.open_client(2, None) as client:
        yield client


def _verdicts(problem, z, criteria, method="drainage", settings=None, heels=HEELS):
    p = problem_at(problem, cg_z_m=z)
    curve = solve_curve(p, heels, method, settings or {})
    doc = build_document(p, method, curve, settings or {})
    return {r.criterion.name: r.passed for r in evaluate_detailed(criteria, doc)}, doc


def test_bracket_two_mm_above_fails_two_mm_below_passes(barge, engine):
    rows = limiting_cg(BARGE, REACHABLE, heels=HEELS, method="drainage",
                       scheduler=engine)
    assert len(rows) == 1
    row = rows[0]
    assert list(row)[: len(COLUMNS)] == COLUMNS
    z = row["limiting_cg_z_m"]
    lo, hi = row["bracket_low_m"], row["bracket_high_m"]
    assert lo <= z <= hi
    assert 0.0 < hi - lo <= BRACKET_WIDTH_M + 1e-12
    assert z > barge.body.center_of_gravity[2]  # the loading as given passes
    below, _ = _verdicts(barge, z - 2e-3, REACHABLE)
    above, _ = _verdicts(barge, z + 2e-3, REACHABLE)
    assert all(v is True for v in below.values()), below
    failed = [name for name, v in above.items() if v is not True]
    assert failed and "+".join(failed) == row["binding_criterion"]


def test_gm0_limit_in_closed_form(barge, engine):
    """GM0 by the central difference over +-5 deg falls by share * sin(5 deg) / (5 deg) per
    metre of CG rise, so the limit of GM0 >= 0.2 m is known before any search."""
    z0 = barge.body.center_of_gravity[2]
    share = barge.body.mass / barge.total_mass
    _, doc0 = _verdicts(barge, z0, GM0_ONLY)
    chord = math.sin(math.radians(5.0)) / math.radians(5.0)
    z_exact = z0 + (doc0["summary"]["gm0_m"] - 0.2) / (share * chord)

    row = limiting_cg(BARGE, GM0_ONLY, heels=HEELS, method="drainage",
                      scheduler=engine)[0]
    assert row["binding_criterion"] == "gm0"
    assert row["limiting_cg_z_m"] == pytest.approx(z_exact, abs=2e-5)
    assert row["bracket_low_m"] <= z_exact <= row["bracket_high_m"]
    assert row["newton_steps"] == 1 and row["solves"] == 3  # the linear model is exact

    # the exactness the step relies on: every GZ moves by -share sin(heel) dz
    dz = row["limiting_cg_z_m"] - z0
    _, doc1 = _verdicts(barge, z0 + dz, GM0_ONLY)
    for s0, s1 in zip(doc0["states"], doc1["states"]):
        assert s1["trim_deg"] == pytest.approx(0.0, abs=1e-9)
        expected = s0["gz_m"] - share * math.sin(math.radians(s0["heel_deg"])) * dz
        assert s1["gz_m"] == pytest.approx(expected, abs=1e-9)
    assert doc1["summary"]["gm0_waterplane_m"] == pytest.approx(
        doc0["summary"]["gm0_waterplane_m"] - share * dz, abs=1e-9)


def test_one_row_per_mass_and_files(barge, tmp_path, engine):
    masses = [500.0, 620.0]
    rows = limiting_cg(BARGE, REACHABLE, masses=masses, heels=HEELS, method="drainage",
                       scheduler=engine)
    assert [r["total_mass_kg"] for r in rows] == masses
    bags = barge.total_mass - barge.body.mass
    for r in rows:
        assert r["body_mass_kg"] == pytest.approx(r["total_mass_kg"] - bags, abs=1e-9)
        assert r["bracket_high_m"] - r["bracket_low_m"] <= BRACKET_WIDTH_M + 1e-12
    # a heavier barge floats deeper on the same hull: a different limit
    assert abs(rows[0]["limiting_cg_z_m"] - rows[1]["limiting_cg_z_m"]) > 5e-3

    paths = write_limiting_cg(tmp_path, rows, problem=barge, criteria=REACHABLE,
                              method="drainage", heels=HEELS)  # fmt: skip
    assert sorted(p.name for p in paths) == ["limiting_cg.png", "summary.csv", "summary.json"]
    with open(tmp_path / "summary.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert list(table[0])[: len(COLUMNS)] == COLUMNS
    assert float(table[1]["limiting_cg_z_m"]) == rows[1]["limiting_cg_z_m"]
    meta = json.loads((tmp_path / "summary.json").read_text())
    assert meta["criteria"]["set"] == "barge.toml" and len(meta["rows"]) == 2
    assert (tmp_path / "limiting_cg.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_criterion_no_cg_meets(barge, engine):
    """Reserve buoyancy does not depend on the CG: failing, no height passes."""
    crit = parse_criteria(GM0_ONLY_TEXT + """
[[criterion]]
name = "reserve_buoyancy"
kind = "reserve_buoyancy"
comparison = ">="
limit = 0.6
""", "r.toml")  # fmt: skip
    row = limiting_cg(BARGE, crit, heels=HEELS, method="drainage", scheduler=engine)[0]
    assert row["limiting_cg_z_m"] is None and row["bracket_low_m"] is None
    assert row["binding_criterion"] == "reserve_buoyancy"


GM0_ONLY_TEXT = """
name = "gm0 only"
[[criterion]]
name = "gm0"
kind = "gm0"
comparison = ">="
limit = 0.2
"""


def test_bad_mass(barge):
    with pytest.raises(InputError) as info:
        limiting_cg(BARGE, GM0_ONLY, masses=[0.5], heels=HEELS, method="drainage")
    assert info.value.field == "--masses"
    with pytest.raises(InputError) as info:
        limiting_cg(BARGE, GM0_ONLY, heels="free", method="drainage")
    assert info.value.field == "--heel"


def test_nlp_cg_height_derivative_is_the_rigid_body_relation(barge):
    """Flexible bags: the KKT dM/dz equals -m_b g sin(heel) on a body that does not trim."""
    heels = [20.0, 40.0]
    curve = solve_curve(barge, heels, "nlp", {"sensitivity": True})
    for st in curve.states:
        r = st.record
        assert r["converged"]
        dM = r["sensitivity"]["d_righting_moment_d_cg_height_Nm_per_m"]
        rigid = -barge.body.mass * barge.environment.gravity * math.sin(
            math.radians(r["heel_deg"]))
        assert dM == pytest.approx(rigid, rel=1e-8)


@pytest.mark.slow
def test_limiting_cg_nlp_flexible_bracket(barge):
    """The same bracket with flexible bags (nlp, its KKT dM/dz as the Newton step)."""
    heels = [-10.0, 0.0, 10.0, 20.0, 30.0]
    crit = parse_criteria(GM0_ONLY_TEXT, "gm0.toml")
    row = limiting_cg(BARGE, crit, heels=heels, method="nlp")[0]
    assert row["bracket_high_m"] - row["bracket_low_m"] <= BRACKET_WIDTH_M + 1e-12
    for dz, ok in ((-2e-3, True), (2e-3, False)):
        p = problem_at(barge, cg_z_m=row["limiting_cg_z_m"] + dz)
        doc = build_document(p, "nlp", solve_curve(p, heels, "nlp", {}), {})
        assert (doc["summary"]["gm0_m"] >= 0.2) is ok
    assert np.isfinite(row["limiting_cg_z_m"])


@pytest.mark.parametrize("factor", [0.5, 3.0])
def test_bracket_holds_when_the_step_is_wrong(barge, monkeypatch, factor, engine):
    """A derivative off by a factor (0.5: every step overshoots twice the distance, so
    Newton alone cycles; 3: it creeps) still ends in a re-solved pass/fail bracket."""
    from eqsolve.studies import limiting_cg as mod

    exact = mod._dgz_dz
    monkeypatch.setattr(mod, "_dgz_dz", lambda *a: factor * exact(*a))
    # GM0 needs only the heels about the upright; the many rounds a wrong step takes
    # each solve a curve
    heels = [-5.0, 0.0, 5.0, 10.0]
    row = limiting_cg(BARGE, GM0_ONLY, heels=heels, method="drainage",
                      scheduler=engine)[0]
    assert row["bracket_high_m"] - row["bracket_low_m"] <= BRACKET_WIDTH_M + 1e-12
    below, _ = _verdicts(barge, row["bracket_low_m"], GM0_ONLY, heels=heels)
    above, _ = _verdicts(barge, row["bracket_high_m"], GM0_ONLY, heels=heels)
    assert below == {"gm0": True} and above == {"gm0": False}
    assert row["solves"] > 3


def test_an_undecided_criterion_is_not_a_pass(barge, engine):
    """A range of positive stability beyond the heels asked and above what they cover
    cannot be shown: no CG height passes, and the row says why."""
    crit = parse_criteria(GM0_ONLY_TEXT + """
[[criterion]]
name = "range"
kind = "range_of_positive_stability"
comparison = ">="
limit = 60.0
""", "r.toml")  # fmt: skip
    row = limiting_cg(BARGE, crit, heels=[-5.0, 0.0, 5.0, 10.0, 20.0, 30.0],
                      method="drainage", scheduler=engine)[0]  # fmt: skip
    assert row["limiting_cg_z_m"] is None
    assert row["binding_criterion"] == "range (null)"


# ------------------------------------------------------------- on the study engine

ENGINE_HEELS = "-5:5:40"


def _rows_without_times(rows):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


from eqsolve.studies.grid import open_client as _REAL_OPEN_CLIENT  # noqa: E402
from generic import BARGE


def test_on_the_engine_resumable_and_parallel(tmp_path, monkeypatch):
    """Every height is a case of the engine below DIR/cases: two workers give the rows of
    one; a rerun solves nothing and reaches the same rows; a study that lost some cases
    (an interrupted run) solves exactly those again."""
    from eqsolve.studies import grid
    from eqsolve.studies.limiting_cg import run_limiting_cg

    masses = [500.0, 620.0]
    one = run_limiting_cg(BARGE, REACHABLE, tmp_path / "one", masses=masses,
                          heels=ENGINE_HEELS, method="drainage", jobs=1)  # fmt: skip
    two = run_limiting_cg(BARGE, REACHABLE, tmp_path / "two", masses=masses,
                          heels=ENGINE_HEELS, method="drainage", jobs=2)  # fmt: skip
    assert one.exit_code == 0 and all(r["status"] == "done" for r in one.rows)
    assert _rows_without_times(one.rows) == _rows_without_times(two.rows)
    cases = sorted(p.name for p in (tmp_path / "one" / "cases").iterdir())
    assert len(cases) == sum(r["solves"] for r in one.rows) == len(one.solves)
    assert all(s["status"] == "done" for s in one.solves)
    for p in ("summary.csv", "summary.json", "solves.csv", "limiting_cg.png"):
        assert (tmp_path / "one" / p).is_file()

    # a rerun: every height stored for the same inputs, nothing solved, no cluster
    def no_cluster(*args):
        raise AssertionError("a cluster was started with nothing to solve")

    monkeypatch.setattr(grid, "open_client", no_cluster)
    solved = []
    real = grid.run_cases

    def counting(study, *a, **k):
        results = real(study, *a, **k)
        solved.extend(r.case_id for r in results if r.status == "done")
        return results

    monkeypatch.setattr(grid, "run_cases", counting)
    again = run_limiting_cg(BARGE, REACHABLE, tmp_path / "one", masses=masses,
                            heels=ENGINE_HEELS, method="drainage", jobs=1)  # fmt: skip
    assert solved == []
    monkeypatch.setattr(grid, "open_client", _REAL_OPEN_CLIENT)
    assert {s["status"] for s in again.solves} == {"skipped"}
    assert _rows_without_times(again.rows) == _rows_without_times(one.rows)

    # interrupted: the last two cases of the first run never written
    import shutil

    lost = [s["case_id"] for s in one.solves[-2:]]
    for cid in lost:
        shutil.rmtree(tmp_path / "one" / "cases" / cid)
    third = run_limiting_cg(BARGE, REACHABLE, tmp_path / "one", masses=masses,
                            heels=ENGINE_HEELS, method="drainage", jobs=1)  # fmt: skip
    assert sorted(solved) == sorted(lost)
    assert _rows_without_times(third.rows) == _rows_without_times(one.rows)


def test_a_failing_solve_ends_its_mass_only(tmp_path, monkeypatch):
    """A solve that fails (here every height of the heavier mass: a solver error on the
    worker) gives that mass a failed row; the other mass gets its limit; exit code 1."""
    from eqsolve.studies import grid
    from eqsolve.studies.limiting_cg import run_limiting_cg

    monkeypatch.setattr(grid, "solve_case", _fails_heavy_case)
    out = run_limiting_cg(BARGE, GM0_ONLY, tmp_path / "out", masses=[500.0, 620.0],
                          heels=ENGINE_HEELS, method="drainage", jobs=1)  # fmt: skip
    light, heavy = out.rows
    assert light["status"] == "done" and light["limiting_cg_z_m"] is not None
    assert heavy["limiting_cg_z_m"] is None and heavy["binding_criterion"] is None
    assert heavy["status"].startswith("failed: CG z ")
    assert "solver error: RuntimeError: injected" in heavy["status"]
    assert heavy["status"].count("failed") == 1
    assert out.exit_code == 1
    with open(tmp_path / "out" / "summary.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert list(table[0])[-1] == "status" and table[1]["status"] == heavy["status"]


def _fails_heavy_case(task):
    from eqsolve.studies.grid import solve_case

    if task["parameters"]["body_mass"] > 600.0:
        return {"ok": False, "error": "solver error: RuntimeError: injected"}
    return solve_case(task)


def test_cli_limiting_cg_on_workers_and_bad_masses(tmp_path, capsys):
    """`eqsolve study limiting-cg --jobs 2` writes the study; a mass below the bags' own
    is one line naming --masses, exit 2, nothing written."""
    from eqsolve.cli import main

    out = tmp_path / "out"
    rc = main(["study", "limiting-cg", str(BARGE), "--criteria",
               str(_criteria_file(tmp_path)), "--masses", "500,620", "--heel", ENGINE_HEELS,
               "--method", "drainage", "--jobs", "2", "--out", str(out), "--quiet"])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    with open(out / "summary.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert [float(r["total_mass_kg"]) for r in table] == [500.0, 620.0]
    assert all(r["status"] == "done" for r in table)
    assert "total_mass_kg" in captured.out

    bad = tmp_path / "bad"
    rc = main(["study", "limiting-cg", str(BARGE), "--criteria",
               str(_criteria_file(tmp_path)), "--masses", "1", "--heel", ENGINE_HEELS,
               "--method", "drainage", "--out", str(bad), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "--masses" in err
    assert not bad.exists()


def _criteria_file(tmp_path):
    p = tmp_path / "gm0.toml"
    p.write_text(GM0_ONLY_TEXT)
    return p


MAX_GZ = parse_criteria("""
name = "max GZ"
[[criterion]]
name = "max_gz"
kind = "gz_at_or_beyond"
angle = "equilibrium"
comparison = ">="
limit = 0.12
""", "max_gz.toml")  # fmt: skip


def test_the_limit_of_max_gz_does_not_move_with_the_heel_step(engine):
    """The barge's GZ has a kink at its deck edge (15 deg) and its top near 27 deg: the
    sampled maximum differs by 12.8 mm of limiting CG between 5 and 10 deg steps (0.1368
    against 0.1240 m), a spline through the states alone by 2.8 mm. With the three
    states the search solves at the refined peak (PEAK_DELTA_DEG apart) the two limits
    agree within 1 mm."""
    rows = [limiting_cg(BARGE, MAX_GZ, heels=[float(h) for h in range(-10, 91, step)],
                        method="drainage", scheduler=engine)[0] for step in (5, 10)]
    assert all(r["binding_criterion"] == "max_gz" for r in rows)
    z5, z10 = (r["limiting_cg_z_m"] for r in rows)
    assert abs(z5 - z10) < 1e-3


@pytest.mark.slow
def test_bundled_flexible_limit_does_not_move_with_the_heel_step():
    """The bundled aircraft, flexible bags (nlp), its default criteria at its own mass:
    5 and 10 deg steps give one limiting CG within 1 mm (the sampled maximum gave
    0.1374 against 0.1286 m)."""
    from eqsolve.report.criteria import load_criteria

    crit = load_criteria("imo-2008-is-2.2")
    z = [limiting_cg(None, crit, heels=f"0:{step}:90", method="nlp")[0]["limiting_cg_z_m"]
         for step in (5, 10)]
    assert abs(z[0] - z[1]) < 1e-3
