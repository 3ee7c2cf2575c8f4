"""The floating attitude (`--heel free`) against one imposed-heel state, side by side.

    python benchmarks/free_heel.py [--quick] [--repeats N]

For each case, alternately in one process (so that both see the same machine load):
  free     registry.solve_free(problem, method, {}, M_h): build, upright state, then
           the state with heel free;
  imposed  registry.solve_curve(problem, [heel found], method, {}): build, upright
           start, one state at the heel the free solve found (what a user would run to
           check it);
and prints the smallest wall time of each over the repeats and their ratio, with the
heel found and the imposed solve's M - M_h. Cases: drainage and rigid nlp on the bundled
model (M_h = 0, the list from the CG offset, and 100 N m), nlp with flexible bags on the
bundled model (M_h = 0; skipped with --quick). Writes benchmarks/free_heel.json.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from eqsolve.methods import registry
from eqsolve.model.loader import load_problem

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def case(name, problem, method, moment, repeats):
    free_s, imposed_s = [], []
    for _ in range(repeats):
        c, w = timed(lambda: registry.solve_free(problem, method, {}, moment))
        free_s.append(w)
        rec = c.states[0].record
        heel = rec["heel_deg"]
        back, w = timed(lambda: registry.solve_curve(problem, [heel], method, {}))
        imposed_s.append(w)
    M = back.states[0].record["righting_moment_Nm"]
    row = {"case": name, "method": method, "heeling_moment_Nm": moment, "heel_deg": heel,
           "free_s": min(free_s), "imposed_s": min(imposed_s),
           "ratio": min(free_s) / min(imposed_s), "imposed_M_minus_M_h_Nm": M - moment,
           "free_iterations": rec["iterations"],
           "imposed_iterations": back.states[0].record["iterations"]}
    print(f"{name:28s} {method:8s} M_h {moment:7.1f} N m  heel {heel:+.6f} deg  "
          f"free {row['free_s']:7.2f} s  imposed {row['imposed_s']:7.2f} s  "
          f"ratio {row['ratio']:5.2f}  M - M_h {M - moment:+.1e} N m")
    return row


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    quick = "--quick" in argv
    repeats = int(argv[argv.index("--repeats") + 1]) if "--repeats" in argv else 3
    bundled = load_problem(BUNDLED)
    rigid = bundled.with_rigid_bags()
    rows = []
    for method in ("drainage", "nlp"):
        for moment in (0.0, 100.0):
            rows.append(case("bundled, rigid bags", rigid, method, moment, repeats))
    if not quick:
        rows.append(case("bundled, flexible bags", bundled, "nlp", 0.0, 1))
    (ROOT / "benchmarks" / "free_heel.json").write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
