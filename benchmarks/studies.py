"""Two studies on the bundled model, before and after issue 26, side by side in one run.

    python benchmarks/studies.py --before SRC [--rounds 1] [--jobs 2] [--masses LIST]
                                 [--lcg-heel LIST] [--failures-heel SPEC]
                                 [--only lcg|failures] [--append]
    python benchmarks/studies.py --report     # the figures of benchmarks/studies.json

SRC is the `src` folder of a checkout of commit 512a6a6 (the code before issue 26), for
example `git worktree add --detach ../before 512a6a6` and `--before ../before/src`; the
code after is this checkout's `src`. Each run is a fresh subprocess

    python -m eqsolve study limiting-cg --criteria imo-2008-is-2.2 --masses M --heel H \
        --method nlp --jobs J --out TMP --quiet
    python -m eqsolve study failures --heel H --method nlp --jobs J --out TMP --quiet

with PYTHONPATH at the side's src, the same options on both sides, a fresh --out (so
nothing is found stored) and a kernel cache of its own per side and study
(EQSOLVE_CACHE in a temporary folder, kept for the whole benchmark). The phases:

    warm-up   `python -m eqsolve --heel 0 --out TMP` into each of the four empty caches:
              the bundled model's kernels compiled
    round k   (--rounds) the two studies, before and after, all four at once

Before and after run at the same time, not one after the other: on a machine that other
jobs load (a 1-minute load average of 20-30 on 2 cores when this was measured) the load
then falls on both sides alike, and the four runs take the time of one. The code before
issue 26 put the problem's numbers in its kernels: a study whose cases change such a
number compiles again during the study. The kernels compiled during each run are
counted (new libraries in its cache), so a figure that includes compile time says so.

For each run: the wall time; the CPU time of the subprocess and every process it waited
for (os.wait4's rusage, the RUSAGE_CHILDREN share of that one child: its dask workers
included); the workers' CPU time on their cases (each case's inputs.json `cpu_s`); the
IPOPT iterations of every state of every case (re-solves included); the kernels
compiled during the run; os.getloadavg() at its start and end; and the answers: the
limiting CG per mass, and the failure study's verdict per bag (weaker side, range of
positive stability, maximum GZ, the worst case).

Each run is written to benchmarks/studies.json as soon as it ends (--append adds to the
runs stored), so an interrupted benchmark keeps what finished; `--report` prints the
figures of docs/performance.md ("Studies"): each run, the ratio before / after, and the
largest difference of the answers between the two sides.

Reduced to fit the loaded machine, the same on both sides. At the studies' default sizes
(3 masses on 0:5:90; -90:5:90) a run of the code before would have taken hours at the
load measured (a 1-minute load average of 20-45 on the 2 cores, the workers getting
2-10 % of a core each): the limiting-CG study is run for one total mass, 106.618 kg (the
bundled model's own; one Newton step is three solves), on the heels 0,5,30,40 (5 deg for
GM0, 30 and 40 for the areas and GZ at 30 deg or more); the failure study (intact and
each of the 4 bags failed) on -30,0,30. The answers are then those of so coarse a curve
(the criteria and the ranges of positive stability sampled at these heels only), the
same on both sides: they compare the two codes, not the model.

`--caches DIR` uses the four caches (DIR/cache-SIDE-STUDY) an earlier warm-up filled
instead of a warm-up of its own.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "studies.json"
BEFORE_COMMIT = "512a6a6"
CRITERIA = "imo-2008-is-2.2"


def study_args(study, args, out_dir):
    if study == "warmup":
        return ["--heel", "0", "--out", str(out_dir)]
    if study == "lcg":
        return ["study", "limiting-cg", "--criteria", CRITERIA, "--masses", args.masses,
                "--heel", args.lcg_heel, "--method", "nlp", "--jobs", str(args.jobs),
                "--out", str(out_dir), "--quiet"]
    return ["study", "failures", "--heel", args.failures_heel, "--method", "nlp",
            "--jobs", str(args.jobs), "--out", str(out_dir), "--quiet"]


def kernels(cache: Path) -> set:
    return {p.name for p in cache.glob("*.so")} if cache.exists() else set()


def case_figures(out_dir: Path) -> dict:
    """Iterations, states, converged states and the workers' CPU seconds over the cases."""
    iters = states = conv = 0
    cpu = 0.0
    n_cases = 0
    for case in sorted((out_dir / "cases").glob("*/")):
        n_cases += 1
        inputs = case / "inputs.json"
        if inputs.exists():
            cpu += float(json.loads(inputs.read_text()).get("cpu_s") or 0.0)
        curve = case / "curve.json"
        if curve.exists():
            for s in json.loads(curve.read_text())["states"]:
                states += 1
                conv += bool(s.get("converged"))
                iters += int(s.get("iterations") or 0)
    return {"cases": n_cases, "states": states, "converged": conv,
            "ipopt_iterations": iters, "workers_case_cpu_s": cpu}


def answers(study, out_dir: Path) -> dict:
    summary = json.loads((out_dir / "summary.json").read_text())
    if study == "lcg":
        return {"rows": [{k: r.get(k) for k in (
            "total_mass_kg", "limiting_cg_z_m", "bracket_low_m", "bracket_high_m",
            "binding_criterion", "newton_steps", "solves", "status")}
            for r in summary["rows"]]}
    v = summary["verdict"]
    return {"worst_case": v.get("worst_case"),
            "ranking": [{k: r.get(k) for k in ("case", "weaker_side",
                         "range_of_positive_stability_deg", "max_gz_m", "status")}
                        for r in v["ranking"]],
            "unsolved": v.get("unsolved")}


def launch(study, side, phase, args, src: Path, cache: Path, tmp: Path) -> dict:
    out_dir = tmp / f"{study}-{side}-{phase}-{time.time_ns()}"
    env = dict(os.environ, PYTHONPATH=str(src), EQSOLVE_CACHE=str(cache))
    cmd = [sys.executable, "-m", "eqsolve", *study_args(study, args, out_dir)]
    log = open(tmp / f"{out_dir.name}.stderr", "w+")
    job = {"study": study, "side": side, "phase": phase, "out_dir": out_dir, "cache": cache,
           "log": log, "kernels_before": kernels(cache), "loadavg_start": os.getloadavg(),
           "start": time.perf_counter(), "started_utc": time.strftime(
               "%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    job["proc"] = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=log,
                                   cwd=tmp)
    job["command"] = "python -m eqsolve " + " ".join(
        a if a != str(out_dir) else "DIR" for a in study_args(study, args, out_dir))
    return job


def finish(job, status, rusage) -> dict:
    """The record of a finished run; rusage is os.wait4's: the subprocess and every
    process it waited for (its dask workers)."""
    wall = time.perf_counter() - job["start"]
    out_dir, study = job["out_dir"], job["study"]
    rec = {
        "study": study, "side": job["side"], "phase": job["phase"],
        "command": job["command"], "exit_code": os.waitstatus_to_exitcode(status),
        "wall_s": wall, "cpu_s": rusage.ru_utime + rusage.ru_stime,
        "kernels_compiled": len(kernels(job["cache"]) - job["kernels_before"]),
        "loadavg_start": list(job["loadavg_start"]), "loadavg_end": list(os.getloadavg()),
        "started_utc": job["started_utc"],
    }
    if study == "warmup" and (out_dir / "curve.json").exists():
        rec["ipopt_iterations"] = sum(int(s.get("iterations") or 0) for s in json.loads(
            (out_dir / "curve.json").read_text())["states"])
    elif (out_dir / "summary.json").exists():
        rec.update(case_figures(out_dir))
        rec["answers"] = answers(study, out_dir)
        rec["cases_solved"] = case_rows(out_dir)
    else:
        job["log"].seek(0)
        rec["stderr_tail"] = job["log"].read()[-2000:]
    job["log"].close()
    return rec


def case_rows(out_dir: Path) -> list:
    """Each case solved so far: its wall and CPU time on its worker, its iterations and
    its curve (heel, righting moment, GZ) for the comparison of the two sides."""
    rows = []
    for case in sorted((out_dir / "cases").glob("*/")):
        inputs, curve = case / "inputs.json", case / "curve.json"
        if not (inputs.exists() and curve.exists()):
            continue
        i, c = json.loads(inputs.read_text()), json.loads(curve.read_text())
        rows.append({
            "case": case.name, "status": i.get("status"), "wall_s": i.get("wall_s"),
            "cpu_s": i.get("cpu_s"),
            "ipopt_iterations": sum(int(x.get("iterations") or 0) for x in c["states"]),
            "converged": sum(bool(x.get("converged")) for x in c["states"]),
            "states": len(c["states"]),
            "curve": [[x.get("heel_deg"), x.get("righting_moment_Nm"), x.get("gz_m")]
                      for x in c["states"]]})
    return rows


def harvest(args):
    """The runs a stopped benchmark left unfinished (DIR its temporary folder): the
    cases each had solved, added to benchmarks/studies.json as unfinished runs."""
    doc = json.loads(OUT.read_text())
    doc.update({"jobs": args.jobs, "masses_kg": [float(m) for m in args.masses.split(",")],
                "lcg_heel": args.lcg_heel, "failures_heel": args.failures_heel})
    for out_dir in sorted(Path(args.harvest).glob("*-round*-*")):
        if not out_dir.is_dir():
            continue
        study, side, phase = out_dir.name.split("-")[:3]
        if any(r["study"] == study and r["side"] == side and r["phase"] == phase
               for r in doc["runs"]):
            continue
        doc["runs"].append({"study": study, "side": side, "phase": phase,
                            "command": "python -m eqsolve " + " ".join(
                                study_args(study, args, "DIR")),
                            "finished": False, "cases_solved": case_rows(out_dir),
                            "loadavg_at_harvest": list(os.getloadavg()),
                            "harvested_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                           time.gmtime())})
    save(doc)


def save(doc):
    OUT.write_text(json.dumps(doc, indent=2) + "\n")


def measure(args):
    before_src = Path(args.before).resolve()
    after_src = ROOT / "src"
    studies = ["lcg", "failures"] if args.only is None else [args.only]
    doc = {
        "what": "benchmarks/studies.py: the limiting-CG study and the failure study on the "
                "bundled model, the code before issue 26 (commit 512a6a6) and after "
                "(this checkout), each run a fresh subprocess, before and after side by "
                "side at the same time",
        "before_commit": BEFORE_COMMIT,
        "after_commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                       capture_output=True, text=True).stdout.strip(),
        "cores": os.cpu_count(), "jobs": args.jobs, "criteria": CRITERIA,
        "masses_kg": [float(m) for m in args.masses.split(",")],
        "lcg_heel": args.lcg_heel, "failures_heel": args.failures_heel,
        "runs": [],
    }
    first = 1
    if args.append and OUT.exists():
        doc["runs"] = json.loads(OUT.read_text())["runs"]
        first += len({r["phase"] for r in doc["runs"] if r["phase"].startswith("round")})
    sides = ("before", "after")
    phases = [] if args.caches else [
        ("warmup", [("warmup", s, side) for s in studies for side in sides])]
    phases += [(f"round{r}", [(s, s, side) for s in studies for side in sides])
               for r in range(first, first + args.rounds)]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        srcs = {"before": before_src, "after": after_src}
        for phase, runs in phases:
            jobs = {}
            for study, cache_of, side in runs:
                cache = Path(args.caches or tmp) / f"cache-{side}-{cache_of}"
                job = launch(study, side, phase, args, srcs[side], cache, tmp)
                job["cache_of"] = cache_of
                jobs[job["proc"].pid] = job
                print(f"{time.strftime('%H:%M:%S')} {phase}: {study} {side} "
                      f"({cache_of} cache) started", flush=True)
            while jobs:
                pid, status, rusage = os.wait4(-1, 0)
                job = jobs.pop(pid, None)
                if job is None:
                    continue
                job["proc"].returncode = os.waitstatus_to_exitcode(status)
                rec = finish(job, status, rusage)
                rec["cache_of"] = job["cache_of"]
                rec["side_by_side_with"] = len(runs) - 1
                print(f"{time.strftime('%H:%M:%S')} {phase}: {rec['study']} {rec['side']}: "
                      f"wall {rec['wall_s']:.1f} s, cpu {rec['cpu_s']:.1f} s, exit "
                      f"{rec['exit_code']}, {rec.get('ipopt_iterations')} iterations, "
                      f"{rec['kernels_compiled']} kernels compiled, load "
                      f"{rec['loadavg_start'][0]:.1f}-{rec['loadavg_end'][0]:.1f}", flush=True)
                doc["runs"].append(rec)
                save(doc)


def _answer_diffs(study, a, b):
    """The largest differences of the answers between two runs."""
    if study == "lcg":
        ra = {r["total_mass_kg"]: r for r in a["rows"]}
        d = {"limiting_cg_z_m": 0.0, "binding_same": True, "masses": []}
        for r in b["rows"]:
            o = ra[r["total_mass_kg"]]
            if r["limiting_cg_z_m"] is None or o["limiting_cg_z_m"] is None:
                d["limiting_cg_z_m"] = float("nan") if r["limiting_cg_z_m"] != o[
                    "limiting_cg_z_m"] else d["limiting_cg_z_m"]
            else:
                d["limiting_cg_z_m"] = max(d["limiting_cg_z_m"],
                                           abs(r["limiting_cg_z_m"] - o["limiting_cg_z_m"]))
            d["binding_same"] &= r["binding_criterion"] == o["binding_criterion"]
        return d
    ra = {r["case"]: r for r in a["ranking"]}
    d = {"worst_same": a["worst_case"] == b["worst_case"],
         "order_same": [r["case"] for r in a["ranking"]] == [r["case"] for r in b["ranking"]],
         "sides_same": True, "range_deg": 0.0, "max_gz_m": 0.0}
    for r in b["ranking"]:
        o = ra.get(r["case"])
        if o is None:
            d["sides_same"] = False
            continue
        d["sides_same"] &= r["weaker_side"] == o["weaker_side"]
        for k, key in (("range_deg", "range_of_positive_stability_deg"), ("max_gz_m", "max_gz_m")):
            if r[key] is not None and o[key] is not None:
                d[k] = max(d[k], abs(r[key] - o[key]))
    return d


def report():
    doc = json.loads(OUT.read_text())
    lines = [f"jobs {doc['jobs']}, masses {doc['masses_kg']} kg, limiting-CG heels "
             f"{doc['lcg_heel']}, failure-study heels {doc['failures_heel']}"]
    for r in doc["runs"]:
        if r["study"] == "warmup":
            lines.append(f"warm-up {r['side']:6} ({r['cache_of']} cache): wall "
                         f"{r['wall_s']:.1f} s, cpu {r['cpu_s']:.1f} s, "
                         f"{r['kernels_compiled']} libraries compiled, load "
                         f"{r['loadavg_start'][0]:.1f}-{r['loadavg_end'][0]:.1f}")
    for study in ("lcg", "failures"):
        rs = [r for r in doc["runs"] if r["study"] == study and "answers" in r]
        if not rs:
            continue
        lines.append(f"## {study}: {rs[0]['command']}")
        for r in rs:
            lines.append(
                f"  {r['phase']} {r['side']:6} wall {r['wall_s']:7.1f} s  cpu {r['cpu_s']:7.1f} s"
                f"  cases' cpu {r['workers_case_cpu_s']:7.1f} s  iterations "
                f"{r['ipopt_iterations']:5d}  states {r['converged']}/{r['states']} in "
                f"{r['cases']} cases  compiled {r['kernels_compiled']:3d}  load "
                f"{r['loadavg_start'][0]:.1f}-{r['loadavg_end'][0]:.1f}")
        for phase in sorted({r["phase"] for r in rs}):
            pair = {r["side"]: r for r in rs if r["phase"] == phase}
            if len(pair) < 2:
                continue
            b, a = pair["before"], pair["after"]
            lines.append(f"  {phase} before / after: " + ", ".join(
                f"{k} {b[k] / a[k]:.2f}" for k in
                ("wall_s", "cpu_s", "workers_case_cpu_s", "ipopt_iterations") if a[k]))
            lines.append(f"  {phase} answers, after against before: "
                         f"{_answer_diffs(study, b['answers'], a['answers'])}")
        for r in rs:
            if study == "lcg":
                for row in r["answers"]["rows"]:
                    lines.append(f"  {r['phase']} {r['side']} {row['total_mass_kg']} kg: "
                                 f"limiting CG z {row['limiting_cg_z_m']} m (bracket "
                                 f"{row['bracket_low_m']}-{row['bracket_high_m']}), "
                                 f"{row['binding_criterion']}, {row['solves']} solves, "
                                 f"{row['status']}")
            else:
                lines.append(f"  {r['phase']} {r['side']} worst case "
                             f"{r['answers']['worst_case']}")
                for row in r["answers"]["ranking"]:
                    rng = row["range_of_positive_stability_deg"]
                    gz = row["max_gz_m"]
                    lines.append(f"    {row['case']}: {row['weaker_side']}, range "
                                 f"{rng if rng is None else round(rng, 4)} deg, max GZ "
                                 f"{gz if gz is None else round(gz, 6)} m, {row['status']}")
    for study in ("lcg", "failures"):
        for phase in sorted({r["phase"] for r in doc["runs"] if r["study"] == study}):
            pair = {r["side"]: r for r in doc["runs"]
                    if r["study"] == study and r["phase"] == phase and "cases_solved" in r}
            if len(pair) < 2:
                continue
            lines.append(f"## {study} {phase}: the cases both sides solved "
                         f"(finished: before {pair['before'].get('finished', True)}, "
                         f"after {pair['after'].get('finished', True)})")
            after = {c["case"]: c for c in pair["after"]["cases_solved"]}
            for b in pair["before"]["cases_solved"]:
                a = after.get(b["case"])
                if a is None:
                    lines.append(f"  {b['case']}: before only, cpu {b['cpu_s']:.1f} s, "
                                 f"{b['ipopt_iterations']} iterations")
                    continue
                scale = max(abs(m) for _, m, _ in b["curve"] if m is not None)
                dm = max(abs(x[1] - y[1]) for x, y in zip(b["curve"], a["curve"])
                         if x[1] is not None and y[1] is not None)
                lines.append(
                    f"  {b['case']}: cpu {b['cpu_s']:.1f} / {a['cpu_s']:.1f} s = "
                    f"{b['cpu_s'] / a['cpu_s']:.2f}, wall {b['wall_s']:.1f} / "
                    f"{a['wall_s']:.1f} s, iterations {b['ipopt_iterations']} / "
                    f"{a['ipopt_iterations']}, converged {b['converged']}/{b['states']} / "
                    f"{a['converged']}/{a['states']}, max |dM| {dm:.3g} N m = "
                    f"{dm / scale:.2e} of max |M|")
            for c in pair["after"]["cases_solved"]:
                if c["case"] not in {b["case"] for b in pair["before"]["cases_solved"]}:
                    lines.append(f"  {c['case']}: after only, cpu {c['cpu_s']:.1f} s, "
                                 f"{c['ipopt_iterations']} iterations")
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", help="src folder of a checkout of commit 512a6a6")
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--masses", default="106.618")
    ap.add_argument("--lcg-heel", default="0,5,30,40")
    ap.add_argument("--failures-heel", default="-30,0,30")
    ap.add_argument("--only", choices=["lcg", "failures"])
    ap.add_argument("--append", action="store_true", help="add to the runs stored")
    ap.add_argument("--caches", help="a folder of the four caches an earlier warm-up "
                    "filled (cache-SIDE-STUDY): no warm-up")
    ap.add_argument("--harvest", help="the temporary folder of a stopped benchmark: "
                    "record the cases its unfinished runs solved")
    ap.add_argument("--report", action="store_true")
    args = ap.parse_args()
    if args.report:
        report()
        return
    if args.harvest:
        harvest(args)
        return
    if not args.before:
        ap.error("--before SRC is needed to measure")
    measure(args)


if __name__ == "__main__":
    main()
