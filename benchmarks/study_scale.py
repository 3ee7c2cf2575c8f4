"""The study engine at scale: jobs=2 against jobs=1, the engine's per-case cost, a projection.

    python benchmarks/study_scale.py [--bundled]   about 4 min on an idle 2-core machine
                                                   (5 with --bundled)
    python benchmarks/study_scale.py --quick       a reduced run (about 1 min idle) that
                                                   proves the script works: its figures go
                                                   to a temporary file and stdout only
    python benchmarks/study_scale.py --docs-only   docs/studies.md's block again from the
                                                   stored benchmarks/study_scale.json

Writes benchmarks/study_scale.json and the block between the study_scale markers of
docs/studies.md ("Measured"), and prints the same figures:

  1. speedup of jobs=2 over jobs=1, side by side:
       drainage, the bundled model, 8 cases (cg_z x 4, failed none / rear_port),
                 heels 0:10:90 (10 states a case)
       nlp,      the strapped barge (tests/data), 4 cases (bag pressure x 4),
                 heels 0:10:60 (7 states a case)
     Each is a fresh output directory, so every case is solved; the wall time of
     run_study includes starting and stopping the LocalCluster, which is also timed
     alone (cluster_start_stop_s) so the ratio of the case phases can be read too.
  2. the engine's per-case overhead: 50 drainage cases of one state each (the barge at
     0 deg, body_mass x 50) by run_study with jobs=1, against the same 50 cases in a
     loop in this process (apply_parameters, check_physics, solve_curve,
     build_document, write_results into one directory each). (engine - loop - cluster
     start/stop) / 50 is what a case costs beyond its own work: the task's round trip,
     the files' transfer and atomic write, the hashes.
  3. a projection of a 500-case nlp study on K workers from (1) and (2): see
     project() (--quick: 2 drainage cases of 4 states, 2 nlp cases of 2 states, 6
     overhead cases). The same
     projection for the bundled model's flexible curve 0:5:90 uses its time from
     benchmarks/bundled_nlp.py (docs/performance.md), or with --bundled one such case
     measured here through the engine.

The numbers depend on what else the machine runs: its load average at the start and
end is recorded beside them.
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"
BARGE = ROOT / "tests" / "data" / "barge_two_spheres.toml"
OUT = Path(__file__).with_suffix(".json")
DOCS = ROOT / "docs" / "studies.md"
BEGIN = "<!-- begin: written by benchmarks/study_scale.py -->"
END = "<!-- end: written by benchmarks/study_scale.py -->"
PROJECTED_CASES = 500
PROJECTED_WORKERS = (1, 2, 8, 32, 100)


def study_file(tmp, name, problem, text) -> Path:
    p = Path(tmp) / f"{name}.toml"
    p.write_text(f'problem = "{problem}"\n{text}')
    return p


def timed_study(study_path, jobs):
    from eqsolve.studies.grid import run_study

    with tempfile.TemporaryDirectory(prefix="eqsolve-bench-") as out:
        t0 = time.perf_counter()
        outcome = run_study(study_path, Path(out) / "study", jobs=jobs)
        wall = time.perf_counter() - t0
    bad = [r.status for r in outcome.results if r.status != "done"]
    if bad:
        raise SystemExit(f"benchmark study {study_path.name}: cases not done: {bad[:3]}")
    walls = [r.wall_s for r in outcome.results]
    cpus = [r.cpu_s for r in outcome.results]
    # cpu / wall of the cases: 1 on an otherwise idle core, less when other processes
    # take the cores (the machine's load average is recorded too).
    return {"wall_s": wall, "cases": len(walls), "case_wall_mean_s": sum(walls) / len(walls),
            "case_wall_sum_s": sum(walls), "case_cpu_sum_s": sum(cpus),
            "case_cpu_over_wall": sum(cpus) / sum(walls)}  # fmt: skip


def cluster_start_stop(jobs) -> float:
    from dask.distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                           dashboard_address=":0")  # fmt: skip
    client = Client(cluster)
    client.close()
    cluster.close()
    return time.perf_counter() - t0


def speedup(study_path):
    one = timed_study(study_path, 1)
    two = timed_study(study_path, 2)
    # The CPU a case takes with two workers against one: robust to the machine's other
    # load, it bounds the speedup two idle cores can give (2 / ratio, less the start).
    return {"jobs_1": one, "jobs_2": two, "speedup": one["wall_s"] / two["wall_s"],
            "case_cpu_ratio_jobs_2_over_jobs_1": two["case_cpu_sum_s"] / one["case_cpu_sum_s"]}


def overhead(tmp, n):
    """Engine (jobs=1) against the same cases in a loop in this process."""
    from eqsolve.methods.registry import solve_curve
    from eqsolve.model.checks import check_physics
    from eqsolve.report.document import build_document
    from eqsolve.report.files import write_results
    from eqsolve.studies.study_file import apply_parameters, load_study

    masses = [540.0 + k for k in range(n)]
    path = study_file(tmp, "overhead", BARGE,
                      f'method = "drainage"\nheel = "0"\n[axes]\nbody_mass = {masses}\n')
    study = load_study(path)
    engine = timed_study(path, 1)
    with tempfile.TemporaryDirectory(prefix="eqsolve-bench-loop-") as out:
        t0, c0 = time.perf_counter(), time.process_time()
        for case in study.cases:
            p, settings = apply_parameters(study.problem, case.parameters)
            check_physics(p)
            curve = solve_curve(p, list(study.heels_deg), "drainage")
            doc = build_document(p, "drainage", curve, settings)
            write_results(Path(out) / case.case_id, doc, curve)
        loop = time.perf_counter() - t0
        loop_cpu = time.process_time() - c0
    start = cluster_start_stop(1)
    per_case = (engine["wall_s"] - loop - start) / n
    return {"cases": n, "engine_jobs_1_s": engine["wall_s"], "loop_one_process_s": loop,
            "cluster_start_stop_jobs_1_s": start, "overhead_per_case_s": per_case,
            "engine_case_wall_mean_s": engine["case_wall_mean_s"],
            "loop_case_wall_mean_s": loop / n,
            "engine_case_cpu_mean_s": engine["case_cpu_sum_s"] / n,
            "loop_case_cpu_mean_s": loop_cpu / n}  # fmt: skip


def project(t_case, overhead_s, start, efficiency, n=PROJECTED_CASES):
    """Wall time of an n-case study on K workers:

        T(K) = start + ceil(n / K) * (t_case + overhead) / efficiency

    t_case the time of one case on one worker, overhead the engine's cost per case,
    start the cluster's start and stop, efficiency the measured speedup of jobs=2
    divided by 2 (cores that share memory bandwidth and a machine's other load; 1 on
    workers of their own). The cases are taken as equal: a study whose cases differ
    ends with the slowest worker's last case.
    """
    return {str(k): start + math.ceil(n / k) * (t_case + overhead_s) / efficiency
            for k in PROJECTED_WORKERS}  # fmt: skip


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if "--docs-only" in argv:
        write_docs(json.loads(OUT.read_text()))
        print(f"wrote {DOCS.relative_to(ROOT)} from {OUT.relative_to(ROOT)}")
        return
    quick = "--quick" in argv
    load0 = os.getloadavg()
    t_total = time.perf_counter()
    result = {"cpus": os.cpu_count(), "quick": quick}
    with tempfile.TemporaryDirectory(prefix="eqsolve-bench-studies-") as tmp:
        cg_z = "[0.2123]" if quick else "[0.2023, 0.2123, 0.2223, 0.2323]"
        drain_heels = "0:30:90" if quick else "0:10:90"
        drain = study_file(tmp, "drainage", BUNDLED,
                           f'method = "drainage"\nheel = "{drain_heels}"\n[axes]\n'
                           f'cg_z = {cg_z}\nfailed = [[], ["rear_port"]]\n')  # fmt: skip
        pressures = "[15000.0, 25000.0]" if quick else "[10000.0, 15000.0, 20000.0, 30000.0]"
        nlp_heels = "0,10" if quick else "0:10:60"
        nlp = study_file(tmp, "nlp", BARGE,
                         f'method = "nlp"\nheel = "{nlp_heels}"\n[axes]\n'
                         f'pressure = {pressures}\n')  # fmt: skip
        result["cluster_start_stop_s"] = {"jobs_1": cluster_start_stop(1),
                                          "jobs_2": cluster_start_stop(2)}  # fmt: skip
        result["drainage"] = speedup(drain)
        print(f"drainage, {result['drainage']['jobs_1']['cases']} cases: jobs=1 "
              f"{result['drainage']['jobs_1']['wall_s']:.1f} s, jobs=2 "
              f"{result['drainage']['jobs_2']['wall_s']:.1f} s, speedup "
              f"{result['drainage']['speedup']:.2f}", flush=True)  # fmt: skip
        result["nlp"] = speedup(nlp)
        print(f"nlp, {result['nlp']['jobs_1']['cases']} cases: jobs=1 "
              f"{result['nlp']['jobs_1']['wall_s']:.1f} s, jobs=2 "
              f"{result['nlp']['jobs_2']['wall_s']:.1f} s, speedup "
              f"{result['nlp']['speedup']:.2f}", flush=True)  # fmt: skip
        result["overhead"] = overhead(tmp, 6 if quick else 50)
        o = result["overhead"]
        print(f"overhead, {o['cases']} one-state drainage cases: engine "
              f"{o['engine_jobs_1_s']:.1f} s, loop {o['loop_one_process_s']:.1f} s, cluster "
              f"{o['cluster_start_stop_jobs_1_s']:.1f} s: {o['overhead_per_case_s'] * 1e3:.0f}"
              " ms a case", flush=True)  # fmt: skip

    t_case = result["nlp"]["jobs_1"]["case_wall_mean_s"]
    eff = min(1.0, result["nlp"]["speedup"] / 2.0)
    over = max(0.0, result["overhead"]["overhead_per_case_s"])
    start = result["cluster_start_stop_s"]["jobs_2"]
    result["projection"] = {
        "cases": PROJECTED_CASES,
        "case_s": t_case,
        "case": f"one nlp case of section 1 (the barge, {2 if quick else 7} states) on one "
                "worker",
        "overhead_per_case_s": over,
        "start_s": start,
        "efficiency_measured": eff,
        "wall_s_on_K_workers_measured_efficiency": project(t_case, over, start, eff),
        "wall_s_on_K_workers_own_cores": project(t_case, over, start, 1.0),
    }
    bundled_s, note = 40.3, ("the bundled model's nlp curve 0:5:90 (19 states) as "
                             "benchmarks/bundled_nlp.py measured it (docs/performance.md)")
    if "--bundled" in argv:
        with tempfile.TemporaryDirectory(prefix="eqsolve-bench-bundled-") as tmp:
            one = study_file(tmp, "bundled", BUNDLED, 'method = "nlp"\nheel = "0:5:90"\n')
            bundled_s = timed_study(one, 1)["case_wall_mean_s"]
        note = "one case, the bundled model's nlp curve 0:5:90, through the engine here"
    result["projection"].update({
        "bundled_nlp_curve_s": bundled_s,
        "bundled_note": note,
        "wall_s_bundled_on_K_workers_own_cores": project(bundled_s, over, start, 1.0),
    })  # fmt: skip
    result["load_average_1min"] = {"start": load0[0], "end": os.getloadavg()[0]}
    result["total_s"] = time.perf_counter() - t_total
    print(f"projection, {PROJECTED_CASES} nlp cases of {t_case:.1f} s + {over * 1e3:.0f} ms: "
          + ", ".join(f"K={k}: {v / 60:.1f} min" for k, v in
                      result["projection"]["wall_s_on_K_workers_own_cores"].items()))
    if quick:  # a check that the script works, not figures to keep
        path = Path(tempfile.gettempdir()) / "study_scale_quick.json"
        path.write_text(json.dumps(result, indent=2) + "\n")
        print(docs_block(result))
        print(f"quick run: wrote {path} (nothing in the repository), {result['total_s']:.0f} s")
        return
    OUT.write_text(json.dumps(result, indent=2) + "\n")
    write_docs(result)
    print(f"wrote {OUT.relative_to(ROOT)} and {DOCS.relative_to(ROOT)} "
          f"({result['total_s']:.0f} s)")


def _t(s) -> str:
    """A duration for the tables: s, min or h."""
    if s < 120:
        return f"{s:.1f} s"
    if s < 7200:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


def docs_block(r) -> str:
    """The markdown of docs/studies.md's measured figures, from a result of main()."""
    la = r["load_average_1min"]
    lines = [
        f"Figures of `python benchmarks/study_scale.py` (benchmarks/study_scale.json) on "
        f"{r['cpus']} cores; 1-minute load average {la['start']:.1f} at the start, "
        f"{la['end']:.1f} at the end"
        + (" (more runnable processes than cores: the wall-time ratios measure that "
           "contention as much as the engine). " if max(la.values()) > r["cpus"] else ". ")
        + "Quick run (reduced sizes), not figures to keep. " * bool(r.get("quick")) +
        "`cpu / wall` is the worker processes' CPU time for their cases over the cases' "
        "wall time: 1 on an idle core.",
        "",
        "| study | jobs=1 wall | jobs=2 wall | speedup | case CPU, jobs=1 / jobs=2 | "
        "cpu / wall, jobs=1 / jobs=2 |",
        "|---|---|---|---|---|---|",
    ]
    for key, what in (("drainage", "drainage, bundled model, {n} cases (cg_z x failed)"),
                      ("nlp", "nlp, two-sphere barge, {n} cases (bag pressure)")):
        d = r[key]
        one, two = d["jobs_1"], d["jobs_2"]
        lines.append(f"| {what.format(n=one['cases'])} | {one['wall_s']:.1f} s | "
                     f"{two['wall_s']:.1f} s | **{d['speedup']:.2f}** | "
                     f"{one['case_cpu_sum_s']:.1f} / {two['case_cpu_sum_s']:.1f} s | "
                     f"{one['case_cpu_over_wall']:.2f} / {two['case_cpu_over_wall']:.2f} |")
    c = r["cluster_start_stop_s"]
    o = r["overhead"]
    lines += [
        "",
        f"Starting and stopping the LocalCluster: {c['jobs_1']:.1f} s (1 worker), "
        f"{c['jobs_2']:.1f} s (2 workers).",
        "",
        f"**Per-case overhead.** {o['cases']} drainage cases of one state each (the barge "
        f"at 0 deg, body mass varied): the engine with jobs=1 {o['engine_jobs_1_s']:.1f} s, "
        f"the same cases in a loop in one process {o['loop_one_process_s']:.1f} s, the "
        f"cluster's start and stop {o['cluster_start_stop_jobs_1_s']:.1f} s: "
        f"**{o['overhead_per_case_s'] * 1e3:.0f} ms a case** beyond its own work (a case's "
        f"CPU {o['engine_case_cpu_mean_s']:.2f} s on the worker, "
        f"{o['loop_case_cpu_mean_s']:.2f} s in the loop).",
        "",
    ]
    pj = r["projection"]
    lines += [
        f"**Projection: {pj['cases']} nlp cases on K workers**, "
        "T(K) = start + ceil(cases / K) x (t_case + overhead) / efficiency, with the "
        f"cluster's start {pj['start_s']:.1f} s, the overhead "
        f"{pj['overhead_per_case_s'] * 1e3:.0f} ms a case, t_case {pj['case_s']:.1f} s "
        f"({pj['case']}) or {pj['bundled_nlp_curve_s']:.1f} s ({pj['bundled_note']}), "
        "and an efficiency of 1 (workers on cores of their own) or the "
        f"{pj['efficiency_measured']:.2f} measured here (the nlp speedup over 2). Equal "
        "cases are assumed: a study whose cases differ ends with the slowest worker's "
        "last case; each machine also compiles the kernels once.",
        "",
        "| K workers | barge nlp cases, own cores | barge nlp cases, efficiency "
        f"{pj['efficiency_measured']:.2f} | bundled nlp curves, own cores |",
        "|---|---|---|---|",
    ]
    for k in pj["wall_s_on_K_workers_own_cores"]:
        lines.append(f"| {k} | {_t(pj['wall_s_on_K_workers_own_cores'][k])} | "
                     f"{_t(pj['wall_s_on_K_workers_measured_efficiency'][k])} | "
                     f"{_t(pj['wall_s_bundled_on_K_workers_own_cores'][k])} |")
    return "\n".join(lines)


def write_docs(result, path=DOCS) -> None:
    """Replace the block between BEGIN and END in docs/studies.md."""
    text = path.read_text()
    head, sep, rest = text.partition(BEGIN)
    _, sep2, tail = rest.partition(END)
    if not sep or not sep2:
        raise SystemExit(f"{path}: no {BEGIN} ... {END} block to replace")
    path.write_text(f"{head}{BEGIN}\n{docs_block(result)}\n{END}{tail}")


if __name__ == "__main__":
    main()
