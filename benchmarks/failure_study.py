"""Wall time of the failure study: the engine run against the same cases in one loop.

    python benchmarks/failure_study.py [--method drainage|nlp] [--heel SPEC]

Runs `eqsolve study failures` on the barge test problem (intact + each bag) with
--jobs 1 and --jobs 2, and the same curves one after another through eqsolve.solve in
this process, side by side; prints the wall times and their ratios and writes
benchmarks/failure_study.json. It also reports the stored bundled-model study's per-case
wall and CPU times (results/failures/cases/*/inputs.json), as it was measured.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import eqsolve
from eqsolve.studies.failures import run_failure_study

ROOT = Path(__file__).resolve().parents[1]
BARGE = ROOT / "tests" / "data" / "barge_two_spheres.toml"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--method", default="drainage")
    ap.add_argument("--heel", default="-60:10:60")
    args = ap.parse_args()
    problem = eqsolve.load_problem(BARGE)
    cases = [()] + [(b.name,) for b in problem.bags]
    t0 = time.perf_counter()
    for failed in cases:
        eqsolve.solve(problem, heels=args.heel, method=args.method, failed=failed)
    loop = time.perf_counter() - t0
    engine = {}
    for jobs in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_failure_study(BARGE, args.heel, args.method, Path(tmp) / "study", jobs=jobs)
            engine[jobs] = time.perf_counter() - t0
    stored = []
    for f in sorted((ROOT / "results" / "failures" / "cases").glob("*/inputs.json")):
        d = json.loads(f.read_text())
        stored.append({"case": f.parent.name, "wall_s": d.get("wall_s"), "cpu_s": d.get("cpu_s")})
    out = {
        "problem": "tests/data/barge_two_spheres.toml", "method": args.method,
        "heel": args.heel, "cases": len(cases),
        "loop_in_process_s": loop, "engine_jobs1_s": engine[1], "engine_jobs2_s": engine[2],
        "engine_jobs1_over_loop": engine[1] / loop, "engine_jobs2_over_jobs1": engine[2] / engine[1],
        "stored_bundled_nlp_study": stored,
    }
    print(json.dumps(out, indent=2))
    (ROOT / "benchmarks" / "failure_study.json").write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
