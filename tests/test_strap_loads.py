"""Strap loads (eqsolve.report.straps): each strap's tension and its anchor's force on
the body, per state, in curve.json, DIR/straps.csv, the summary and the ParaView files.

The physics is checked on the barge (generic.BARGE) solved by nlp at 0 and 20 deg: the
tensions against the straps' elongations and against the force the NLP's strap rows
carry, the forces and moments on the rigid body summing to zero, and relax's tensions
against nlp's on the same state. Then the files, the numbering with a failed bag, and
the summary's and a study's maxima on hand-made states.
"""

from __future__ import annotations

import csv
import dataclasses
import io
from types import SimpleNamespace

import meshio
import numpy as np
import pytest

from eqsolve.methods import registry
from eqsolve.methods.nlp.solver import state_outcome
from eqsolve.physics.hydrostatics import submerged_properties
from eqsolve.physics.pose import body_to_world, rotation
from eqsolve.physics.system import build_system
from eqsolve.report.document import build_document
from eqsolve.report.files import heel_label, write_results
from eqsolve.report.straps import (STRAPS_CSV_COLUMNS, heaviest_strap, strap_summary,
                                  straps_csv)
from eqsolve.results import StrapState, curve_from_document
from eqsolve.studies.grid_summary import summary_document
from generic import barge_nlp_states

HEELS = [0.0, 20.0]
#: every strap of the barge: E = 1e9 Pa, w = 0.05 m, t = 0.002 m, so EA = 1e5 N
BARGE_EA_N = 1.0e9 * 0.05 * 0.002


@pytest.fixture(scope="module")
def solved(barge, tmp_path_factory):
    """The barge by nlp at HEELS, its document and its files (with the meshes)."""
    curve = registry.solve_curve(barge, HEELS, "nlp")
    doc = build_document(barge, "nlp", curve, {})
    out = tmp_path_factory.mktemp("straps")
    write_results(out, doc, curve, export_meshes=True, problem=barge)
    return SimpleNamespace(curve=curve, doc=doc, out=out, system=build_system(barge))


def _pose(record):
    return np.radians(record["heel_deg"]), np.radians(record["trim_deg"]), record["cg_height_m"]


def test_tension_is_ea_times_elongation_over_rest_length(barge, solved):
    """T = EA e / L0, e = max(L - L0, 0): L from the strap's anchor (body point carried by
    the state's pose) to its attach node in the state's world mesh, L0 the rest length as
    meshed (the file's length, here |anchor - attach|, plus the snap to the node), EA =
    1e5 N from the file. A slack strap carries exactly 0. The anchor force is T along
    the unit vector from the anchor to the node, in the body frame: R^T (T u_world)."""
    system = solved.system
    taut = slack = 0
    for outcome, state in zip(solved.curve.states, solved.doc["states"]):
        heel, trim, h = _pose(state)
        R = rotation(heel, trim)
        for bag, bs in zip(barge.bags, system.bags):
            nodes = outcome.meshes[bag.name].vertices
            for j, node, L0 in zip(bs.strap_index, bs.strap_nodes, bs.strap_rest):
                strap = barge.straps[j]
                anchor = body_to_world(np.asarray(strap.anchor)[None], heel, trim, h,
                                       system.G)[0]  # fmt: skip
                d = nodes[node] - anchor
                L = np.linalg.norm(d)
                e = max(L - L0, 0.0)
                got = state["straps"][j]
                assert got["index"] == j and got["bag"] == bag.name
                want = BARGE_EA_N * e / L0
                if e == 0.0:
                    slack += 1
                    assert got["tension_N"] == 0.0
                else:
                    taut += 1
                    assert got["tension_N"] == pytest.approx(want, rel=1e-9)
                np.testing.assert_allclose(R @ np.array(got["anchor_force_N"]), want * d / L,
                                           rtol=0, atol=1e-9 * max(want, 1.0))  # fmt: skip
                k = list(bs.strap_index).index(j)
                assert state["bags"][barge.bags.index(bag)]["strap_tension_N"][k] == \
                    got["tension_N"]
    # both branches of the law are exercised: slack upright, four straps taut at 20 deg
    assert taut >= 4 and slack >= 8
    assert solved.doc["states"][1]["straps"][0]["tension_N"] > 100.0


def test_tension_is_the_force_the_equilibrium_carries():
    """The reported tension, from the final geometry, is the force of the strap in the
    solved equilibrium: the NLP carries each strap's elongation as an unknown e with the
    row L - L0 - e <= 0 and the energy EA e^2 / (2 L0) in Pi / W, so stationarity in e
    makes the row's multiplier lambda = EA e / (L0 W), i.e. T = lambda W. Equal to
    IPOPT's tolerance on the row (measured: 0.012 N of 137 N and 0.007 N of 3.5 N,
    elongations 6e-9 and 3e-9 m apart); a slack strap's multiplier is the barrier's few
    uN."""
    m, (_, sol) = barge_nlp_states([20.0])
    model = m.solver.model
    record = state_outcome(m.solver, sol, 0.0)[0].record
    system = model.system
    for lay in model.layout:
        lam_W = sol.lam_g[lay.strap_row0 : lay.strap_row0 + lay.n_straps] * model.W
        numbers = system.bags[lay.bag].strap_index
        tensions = np.array([record.strap(int(n)).tension_N for n in numbers])
        # an elongation within 1e-8 m: EA / L0 x 1e-8 m, 0.02 N on these 5 cm straps
        atol = BARGE_EA_N / system.bags[lay.bag].strap_rest * 1e-8
        assert np.all(np.abs(lam_W - tensions) <= atol)
        assert tensions.max() > 3.0


def test_forces_and_moments_on_the_body_balance(barge, solved):
    """The rigid body (hull, its mass) at an nlp equilibrium: its weight m g at its CG,
    the hull's buoyancy rho g V_hull at the centre of the hull's submerged volume (from
    the hull's mesh at the state's pose), each strap's anchor force at its anchor and
    the bags' contact forces on the hull (minus the hull's force on each node) sum to
    zero force; their moment about the CG is (-M, 0, 0): the heel is held by a torque
    about world x, which is the righting moment M, and trim and yaw are free (the body
    moment along the heeled transverse axis (0, cos heel, sin heel) and about z vanish,
    so both components do). Measured: 6e-6 W and 1e-5 M at 20 deg."""
    env = barge.environment
    rho, g = env.water_density, env.gravity
    system = solved.system
    W = barge.weight
    assert system.body_mass == barge.body.mass  # the barge's straps weigh nothing
    for outcome, state in zip(solved.curve.states, solved.doc["states"]):
        heel, trim, h = _pose(state)
        R = rotation(heel, trim)
        c = np.array([0.0, 0.0, h])  # the CG's world position
        sub = submerged_properties(outcome.meshes["hull"].triangles)
        buoyancy = np.array([0.0, 0.0, rho * g * sub.volume])
        F = np.array([0.0, 0.0, -barge.body.mass * g]) + buoyancy
        M = np.cross(sub.centroid - c, buoyancy)
        straps = np.zeros(3)
        for s in state["straps"]:
            anchor = body_to_world(np.asarray(barge.straps[s["index"]].anchor)[None], heel,
                                   trim, h, system.G)[0]  # fmt: skip
            f = R @ np.array(s["anchor_force_N"])
            straps += f
            M += np.cross(anchor - c, f)
        contact = np.zeros(3)
        for bag in state["bags"]:
            nodes = outcome.contact_forces[bag["name"]]  # the hull's force on each node
            np.testing.assert_allclose(nodes.sum(axis=0), bag["contact_force_vector_N"],
                                       rtol=1e-12, atol=1e-9)  # fmt: skip
            contact -= np.array(bag["contact_force_vector_N"])
            M -= np.cross(outcome.meshes[bag["name"]].vertices - c, nodes).sum(axis=0)
        F += straps + contact
        np.testing.assert_allclose(F, 0.0, rtol=0, atol=5e-5 * W)
        righting = state["righting_moment_Nm"]
        np.testing.assert_allclose(M, [-righting, 0.0, 0.0], rtol=0,
                                   atol=1e-4 * abs(righting) + 1e-5 * W * 1.0)  # fmt: skip
    # the terms that balance at 20 deg are each far above the tolerance
    assert np.linalg.norm(straps) > 0.04 * W and np.linalg.norm(contact) > 0.04 * W
    assert righting > 700.0


@pytest.fixture(scope="module")
def coarse_barge(barge):
    """The barge with its bags meshed at 14 cm (about 60 nodes a bag): relax in seconds."""
    bags = tuple(dataclasses.replace(b, mesh_size=0.14) for b in barge.bags)
    return dataclasses.replace(barge, bags=bags)


def test_relax_tensions_equal_nlp_tensions(coarse_barge):
    """relax (time stepping to rest) and nlp (a minimum of the potential) solve the same
    straps: at 10 deg the same straps are slack, every tension agrees to 5 % of the
    largest one and every strap pulls along the same line. relax's water is a uniform
    pressure per face, which errs on the faces the waterline cuts (14 cm ones here),
    and its rest state is found to its force tolerance: measured, its M is 2.1 % below
    nlp's and its largest tension 4.0 %."""
    states = {m: registry.solve_curve(coarse_barge, [10.0], m).states[0].record
              for m in ("nlp", "relax")}  # fmt: skip
    assert all(s.converged for s in states.values())
    t_nlp = np.array([s.tension_N for s in states["nlp"].straps])
    t_relax = np.array([s.tension_N for s in states["relax"].straps])
    assert [s.index for s in states["relax"].straps] == list(range(8))
    assert t_nlp.max() > 50.0
    np.testing.assert_array_equal(t_nlp == 0.0, t_relax == 0.0)
    np.testing.assert_allclose(t_relax, t_nlp, rtol=0, atol=0.05 * t_nlp.max())
    taut = t_nlp > 0
    f_nlp = np.array([s.anchor_force_N for s in states["nlp"].straps])[taut]
    f_relax = np.array([s.anchor_force_N for s in states["relax"].straps])[taut]
    np.testing.assert_allclose(f_relax / t_relax[taut, None], f_nlp / t_nlp[taut, None],
                               rtol=0, atol=0.01)  # fmt: skip


def test_straps_csv_and_vtu_read_back(solved):
    """DIR/straps.csv has one row per state and strap with the document's numbers (repr:
    exact), and each state's straps.vtu its strap_index and tension_N."""
    with open(solved.out / "straps.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == STRAPS_CSV_COLUMNS == ("heel_deg", "strap", "bag", "tension_N",
                                                 "anchor_fx_N", "anchor_fy_N", "anchor_fz_N")
    states = solved.doc["states"]
    assert len(rows) == sum(len(s["straps"]) for s in states) == 16
    it = iter(rows)
    for state in states:
        for s in state["straps"]:
            row = next(it)
            assert float(row["heel_deg"]) == state["heel_deg"]
            assert (int(row["strap"]), row["bag"]) == (s["index"], s["bag"])
            assert float(row["tension_N"]) == s["tension_N"]
            got = [float(row[f"anchor_f{a}_N"]) for a in "xyz"]
            assert got == s["anchor_force_N"]
            assert set(row) == set(STRAPS_CSV_COLUMNS)
        m = meshio.read(solved.out / "meshes" / heel_label(state["heel_deg"]) / "straps.vtu")
        np.testing.assert_array_equal(m.cell_data["strap_index"][0], np.arange(8))
        np.testing.assert_allclose(m.cell_data["tension_N"][0],
                                   [s["tension_N"] for s in state["straps"]], rtol=1e-9,
                                   atol=1e-9)  # fmt: skip


def test_summary_names_each_straps_maximum(solved):
    summ = solved.doc["summary"]["straps"]
    assert [s["index"] for s in summ] == list(range(8))
    first = summ[0]
    assert first["at_heel_deg"] == 20.0
    assert first["max_tension_N"] == solved.doc["states"][1]["straps"][0]["tension_N"]
    # its own anchor: the attachment's load is the strap's pull, of magnitude T
    assert first["max_anchor_force_N"] == pytest.approx(first["max_tension_N"], rel=1e-12)
    assert first["anchor_force_at_max_N"] == solved.doc["states"][1]["straps"][0][
        "anchor_force_N"]
    # a strap slack at both heels: 0, at the lowest heel
    assert summ[2]["max_tension_N"] == 0.0 and summ[2]["at_heel_deg"] == 0.0
    # the typed records read them
    result = curve_from_document(solved.doc)
    s = result.states[1].strap(0)
    assert isinstance(s, StrapState) and s.tension_N == first["max_tension_N"]
    assert result.summary["straps"] == summ


def _state(heel, tensions, converged=True):
    return {"heel_deg": heel, "converged": converged,
            "straps": [{"index": i, "bag": "b", "tension_N": t,
                        "anchor_force_N": None if t is None else [0.0, 3.0 * t, 4.0 * t]}
                       for i, t in enumerate(tensions)]}  # fmt: skip


def test_strap_summary_by_hand():
    """Strap 0 peaks at 20 deg (30 N; the 99 N of a state not reached does not count);
    strap 1 reaches its 5 N at -10 and 20 deg (the lowest heel is named); strap 2 has no
    tension anywhere (null, as under drainage). Every anchor force is (0, 3T, 4T), of
    magnitude 5T. With straps 0 and 1 on one anchor point, that attachment carries
    5 (T0 + T1): 75 N at -10 deg, 175 N at 20 deg."""
    states = [_state(-10.0, [10.0, 5.0, None]), _state(0.0, [99.0, 1.0, None], False),
              _state(20.0, [30.0, 5.0, None])]
    alone = [
        {"index": 0, "bag": "b", "max_tension_N": 30.0, "at_heel_deg": 20.0,
         "anchor_force_at_max_N": [0.0, 90.0, 120.0], "max_anchor_force_N": 150.0},
        {"index": 1, "bag": "b", "max_tension_N": 5.0, "at_heel_deg": -10.0,
         "anchor_force_at_max_N": [0.0, 15.0, 20.0], "max_anchor_force_N": 25.0},
        {"index": 2, "bag": "b", "max_tension_N": None, "at_heel_deg": None,
         "anchor_force_at_max_N": None, "max_anchor_force_N": None}]  # fmt: skip
    assert strap_summary(states) == alone
    anchors = [(0.0, 0.0, 0.0), (0.0, 0.0005, 0.0), (1.0, 0.0, 0.0)]
    problem = SimpleNamespace(numbered_straps=lambda: [
        (i, SimpleNamespace(anchor=a, bag="b"), False) for i, a in enumerate(anchors)])
    shared = strap_summary(states, problem)
    assert [r["max_anchor_force_N"] for r in shared] == [175.0, 175.0, None]
    assert [r["max_tension_N"] for r in shared] == [30.0, 5.0, None]


def test_failed_bag_keeps_the_numbers_and_carries_nothing(tmp_path, barge):
    """With the port bag failed, the starboard straps keep their file numbers 4-7 (in the
    document, straps.csv and the VTU) and the port ones, 0-3, carry 0 (a failed bag's
    straps carry nothing); drainage's rigid bags leave the intact ones null."""
    failed = barge.with_failed(["port"])
    assert failed.strap_number_list() == [4, 5, 6, 7]
    curve = registry.solve_curve(failed, [0.0, 20.0], "drainage")
    doc = build_document(failed, "drainage", curve, {"rigid": True})
    write_results(tmp_path, doc, curve, export_meshes=True, problem=failed)
    for state in doc["states"]:
        assert [s["index"] for s in state["straps"]] == list(range(8))
        for s in state["straps"]:
            if s["index"] < 4:
                assert (s["bag"], s["tension_N"], s["anchor_force_N"]) == (
                    "port", 0.0, [0.0, 0.0, 0.0])
            else:
                assert (s["bag"], s["tension_N"], s["anchor_force_N"]) == (
                    "starboard", None, None)
        m = meshio.read(tmp_path / "meshes" / heel_label(state["heel_deg"]) / "straps.vtu")
        np.testing.assert_array_equal(m.cell_data["strap_index"][0], [4, 5, 6, 7])
        assert np.isnan(m.cell_data["tension_N"][0]).all()
    rows = list(csv.DictReader(io.StringIO((tmp_path / "straps.csv").read_text())))
    assert [r["tension_N"] for r in rows[:8]] == ["0.0"] * 4 + [""] * 4
    summ = doc["summary"]["straps"]
    assert summ[0]["max_tension_N"] == 0.0 and summ[4]["max_tension_N"] is None


def test_a_study_names_its_heaviest_strap():
    """The largest maximum over the cases, the first case on a tie; None without any."""
    cases = [("a", {"straps": [{"index": 0, "bag": "p", "max_tension_N": 10.0,
                                "at_heel_deg": 5.0}]}),
             ("b", {"straps": [{"index": 3, "bag": "s", "max_tension_N": 12.5,
                                "at_heel_deg": 40.0},
                               {"index": 4, "bag": "s", "max_tension_N": None,
                                "at_heel_deg": None}]}),
             ("c", {"straps": [{"index": 1, "bag": "p", "max_tension_N": 12.5,
                                "at_heel_deg": 0.0}]}),
             ("d", None)]  # fmt: skip
    want = {"case": "b", "index": 3, "bag": "s", "max_tension_N": 12.5, "at_heel_deg": 40.0}
    assert heaviest_strap(cases) == want
    assert heaviest_strap([("a", {"straps": []}), ("b", None)]) is None
    study = SimpleNamespace(name="s", kind="grid", source="command line", description="",
                            problem=SimpleNamespace(name="p", file=None), problem_sha256="0",
                            method="nlp", settings={}, heel_spec="0", heels_deg=[0.0],
                            axes=["pressure"], overlay=[], overlay_quantity="gz_m")
    results = [SimpleNamespace(case_id=c, parameters={}, summary=s, status="done",
                               failed=False, n_states=1, n_converged=1, wall_s=1.0,
                               inputs_sha256="0") for c, s in cases[:3]]  # fmt: skip
    assert summary_document(study, results)["heaviest_strap"] == want


def test_straps_csv_of_a_capsize_is_empty_cells():
    """A free-heel run that found no attitude: its state has no heel and no tension
    (null: empty cells, never a number)."""
    state = {"heel_deg": None, "heel_free": True, "converged": False,
             "straps": [{"index": 0, "bag": "port", "tension_N": None,
                         "anchor_force_N": None}]}  # fmt: skip
    assert straps_csv([state]).splitlines() == [",".join(STRAPS_CSV_COLUMNS),
                                                ",0,port,,,,"]


def test_nlp_numbers_a_failed_bags_neighbours_as_the_file_does(barge):
    """nlp on the barge with its port bag failed: the starboard straps it solves are
    numbers 4-7 of the file (not 0-3 of the problem as solved), and the document's
    straps 4-7 carry the starboard bag's strap_tension_N, 0-3 zero."""
    failed = barge.with_failed(["port"])
    curve = registry.solve_curve(failed, [10.0], "nlp")
    record = curve.states[0].record
    assert record.converged and [s.index for s in record.straps] == [4, 5, 6, 7]
    state = build_document(failed, "nlp", curve, {})["states"][0]
    bags = {b["name"]: b for b in state["bags"]}
    assert [s["tension_N"] for s in state["straps"][4:]] == \
        bags["starboard"]["strap_tension_N"]
    assert [s["tension_N"] for s in state["straps"][:4]] == [0.0] * 4
    assert max(bags["starboard"]["strap_tension_N"]) > 0.0
