"""The nlp's speed on the bundled model, and relax against nlp, side by side.

    python benchmarks/bundled_nlp.py [--skip-scaling] [--before SRC]

Prints (and writes benchmarks/bundled_nlp.json):
  1. the flexible curve 0:5:90 at the default mesh: total wall time including the
     model build, build time, time and IPOPT iterations of every state, status;
  2. time per IPOPT iteration against the number of unknowns at three bag mesh sizes
     (0.06, 0.05, 0.04 m; states 0, 5, 10 deg), with the fitted exponent (per
     iteration: whether the adaptive continuation re-solves a step through
     intermediate heels depends on the mesh, and its iterations count in the state's);
  3. with --before SRC: the same curve by the code in SRC (a checkout's src directory,
     e.g. of the commit before a change) in a process of its own, run right after this
     one, and the largest difference in M between the two over max |M|.
Every curve row carries the load average of the machine (os.getloadavg) before and after
it: wall times depend on the load, the iterations do not.
The targets: the whole curve within 30 s including the build, at most 300 IPOPT
iterations in all (the adaptive continuation's re-solves included). docs/performance.md
records the figures. The relax / nlp wall-time ratio for one state is
benchmarks/relax_vs_nlp.py.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from eqsolve.methods.nlp import api as nlp
from eqsolve.model.loader import load_problem

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def states(curve):
    return [{"heel_deg": s.record["heel_deg"], "wall_s": s.record["wall_s"],
             "iterations": s.record["iterations"], "converged": s.record["converged"],
             "M_Nm": s.record.get("righting_moment_Nm")} for s in curve.states]


def with_bag_mesh(prob, size):
    return dataclasses.replace(
        prob, bags=tuple(dataclasses.replace(b, mesh_size=size) for b in prob.bags))


def curve_figures(prob) -> dict:
    """The flexible curve 0:5:90: totals, iterations (solves and re-solves), timings,
    load average before and after, every state's row."""
    heels = [float(h) for h in np.arange(0.0, 90.1, 5.0)]
    load_before = os.getloadavg()
    curve, wall = timed(lambda: nlp.solve_curve(prob, heels, {}))
    rows = states(curve)
    after = [r["wall_s"] for r in rows[1:]]
    in_states = sum(r["wall_s"] for r in rows)
    refined = [s.record.get("refinement") or {} for s in curve.states]
    iterations = sum(r["iterations"] for r in rows)
    refinement = sum(r.get("iterations") or 0 for r in refined)
    return {"total_s": wall, "build_s": curve.settings["build_s"],
            "load_average_before": list(load_before), "load_average_after": list(os.getloadavg()),
            # the upright solve and every state's checks (dM/dheel, the second-order
            # check), which a state's wall_s leaves out
            "outside_states_s": wall - in_states - curve.settings["build_s"],
            "iterations": iterations,
            "solve_iterations": iterations - refinement,
            "refinement_iterations": refinement,
            "refined_heels_deg": [r["heel_deg"] for r, f in zip(rows, refined)
                                  if f.get("reason")],
            "n_unknowns": curve.settings["n_unknowns"],
            "check_s": sum(s.record["timing_s"]["check"] for s in curve.states
                           if s.record.get("converged")),
            "compile_s": curve.timing_s["compile"] if curve.timing_s else None,
            "null_verdicts": sum(s.record.get("stable") is None for s in curve.states),
            "mean_s_per_state_after_first": float(np.mean(after)),
            "max_s_per_state_after_first": float(np.max(after)),
            "states": rows}


def print_curve(c, label):
    print(f"{label}: nlp flexible, bundled, 0:5:90: total {c['total_s']:.1f} s (build "
          f"{c['build_s']:.1f} s, load average {c['load_average_before'][0]:.1f} -> "
          f"{c['load_average_after'][0]:.1f}), after the first state mean "
          f"{c['mean_s_per_state_after_first']:.1f} s, max "
          f"{c['max_s_per_state_after_first']:.1f} s; "
          f"{sum(r['converged'] for r in c['states'])}/{len(c['states'])} converged; "
          f"{c['iterations']} IPOPT iterations, {c['refinement_iterations']} of them "
          f"re-solving the steps at {c['refined_heels_deg']} through intermediate heels; "
          f"{c['outside_states_s']:.1f} s outside the states")
    for r in c["states"]:
        print(f"  {r['heel_deg']:5.1f} deg  {r['wall_s']:7.2f} s  {r['iterations']:4d} it  "
              f"M {r['M_Nm']}")


def before_figures(src) -> dict:
    """curve_figures by the code in src (a process of its own)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "before.json"
        env = {**os.environ, "PYTHONPATH": str(Path(src).resolve())}
        subprocess.run([sys.executable, __file__, "--curve-only", str(out)], env=env,
                       check=True)
        return json.loads(out.read_text())



def before_label(src) -> str:
    """What the before side was, without this machine's path: the git commit of the
    tree it came from when it is a checkout, else the folder's name."""
    r = subprocess.run(["git", "-C", str(src), "rev-parse", "--short", "HEAD"],
                       capture_output=True, text=True)  # fmt: skip
    return f"commit {r.stdout.strip()}" if r.returncode == 0 else Path(src).name


def main(argv=None):
    argv = list(argv if argv is not None else sys.argv[1:])
    if argv[:1] == ["--curve-only"]:  # the --before side's process
        Path(argv[1]).write_text(json.dumps(curve_figures(load_problem(BUNDLED))))
        return
    before_src = argv[argv.index("--before") + 1] if "--before" in argv else None
    args = set(argv)
    prob = load_problem(BUNDLED)
    out = {}

    out["curve_0_5_90"] = curve_figures(prob)
    print_curve(out["curve_0_5_90"], "this code")
    if before_src is not None:
        before = before_figures(before_src)
        print_curve(before, f"the code in {before_src}")
        M_now = np.array([r["M_Nm"] for r in out["curve_0_5_90"]["states"]], float)
        M_before = np.array([r["M_Nm"] for r in before["states"]], float)
        out["before"] = {"src": before_label(before_src), "curve_0_5_90": before,
                         "max_abs_dM_over_max_abs_M": float(
                             np.max(np.abs(M_now - M_before)) / np.max(np.abs(M_before)))}
        print(f"largest |dM| / max |M| against it: "
              f"{out['before']['max_abs_dM_over_max_abs_M']:.2e}")

    path = ROOT / "benchmarks" / "bundled_nlp.json"
    if "--skip-scaling" in args and path.exists():  # keep the last scaling rows
        old = json.loads(path.read_text()).get("mesh_scaling")
        if old is not None:
            out["mesh_scaling"] = old
    if "--skip-scaling" not in args:
        scal = []
        for size in (0.06, 0.05, 0.04):
            c, w = timed(lambda p=with_bag_mesh(prob, size): nlp.solve_curve(p, [0.0, 5.0, 10.0], {}))
            r = states(c)
            its = [s["iterations"] for s in r]
            scal.append({"bag_mesh_size_m": size, "n_unknowns": c.settings["n_unknowns"],
                         "per_state_s": float(np.mean([s["wall_s"] for s in r])),
                         "per_iteration_s": float(sum(s["wall_s"] for s in r) / sum(its)),
                         "iterations": its,
                         "M_Nm": [s["M_Nm"] for s in r]})
            print(f"  bag mesh {size}: {c.settings['n_unknowns']} unknowns, "
                  f"{scal[-1]['per_state_s']:.2f} s/state, "
                  f"{1e3 * scal[-1]['per_iteration_s']:.1f} ms/iteration, iterations {its}")
        n = np.array([s["n_unknowns"] for s in scal], float)
        t = np.array([s["per_iteration_s"] for s in scal])
        slope = float(np.polyfit(np.log(n), np.log(t), 1)[0])
        out["mesh_scaling"] = {"rows": scal, "fitted_exponent": slope}
        print(f"time per iteration ~ n_unknowns^{slope:.2f}")

    path.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
