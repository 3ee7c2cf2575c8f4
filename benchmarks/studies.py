"""Two studies on the bundled model, before and after issue 26, side by side in one run.

    python benchmarks/studies.py --before SRC [--rounds 2] [--jobs 2]
                                 [--masses 95,106.618,120] [--lcg-heel LIST]
                                 [--failures-heel SPEC] [--only lcg|failures]
    python benchmarks/studies.py --report     # the figures of benchmarks/studies.json

SRC is the `src` folder of a checkout of commit 512a6a6 (the code before issue 26), for
example `git worktree add --detach ../before 512a6a6` and `--before ../before/src`; the
code after is this checkout's `src`. Each run is a fresh subprocess

    python -m eqsolve study limiting-cg --criteria imo-2008-is-2.2 --masses M --heel H \
        --method nlp --jobs J --out TMP --quiet
    python -m eqsolve study failures --heel H --method nlp --jobs J --out TMP --quiet

with PYTHONPATH at the side's src, the same options on both sides, a fresh --out (so
nothing is found stored) and a kernel cache of its own per side (EQSOLVE_CACHE in a
temporary folder, kept for the whole benchmark). The order is

    warm-up: before, after     `python -m eqsolve --heel 0 --out TMP`, the bundled
                               model's kernels compiled into each side's empty cache
    round k: lcg before, lcg after, failures before, failures after   (--rounds)

so that load drift on a shared machine falls on both sides alike, and the studies find
the kernels of the bundled model cached. The code before issue 26 put the problem's
numbers in its kernels: a study that changed a number compiled in the kernels would
compile again; the kernels compiled during each run are counted (new libraries in the
side's cache), so a figure that includes compile time says so. For each run: the wall
time, the CPU time of the subprocess and everything it waited for
(resource.getrusage(RUSAGE_CHILDREN), the dask workers included as they are reaped),
the workers' CPU time on their cases (each case's inputs.json `cpu_s`), the IPOPT
iterations of every state of every case (re-solves included), the kernels compiled
during the run, os.getloadavg() before and after, and the answers: the
limiting CG per mass, and the failure study's verdict per bag (weaker side, range of
positive stability, maximum GZ, the worst case).

Each run is appended to benchmarks/studies.json as soon as it ends, so an interrupted
benchmark keeps what finished; `--report` prints the table of docs/performance.md
("Studies") from it: medians of the warm runs, the ratio before / after, the cold
runs, and the largest difference of the answers between the two sides.

Both studies are run on fewer heels than their defaults, the same on both sides, so
that a run of the code before stays within about 15 minutes on a 2-core machine that
other jobs load (1-minute load average above 20 when it was measured): the limiting-CG
study on 0,5,15,30,40,50,60 (default 0:5:90; 5 deg kept for GM0, 30 and 40 for the
areas), the failure study on -60:20:60 (default -90:5:90).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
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


def run_one(study, side, phase, args, src: Path, cache: Path, tmp: Path) -> dict:
    out_dir = tmp / f"{study}-{side}-{phase}-{time.time_ns()}"
    env = dict(os.environ, PYTHONPATH=str(src), EQSOLVE_CACHE=str(cache))
    cmd = [sys.executable, "-m", "eqsolve", *study_args(study, args, out_dir)]
    before_k = kernels(cache)
    load0 = os.getloadavg()
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=tmp)
    wall = time.perf_counter() - t0
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    load1 = os.getloadavg()
    rec = {
        "study": study, "side": side, "phase": phase,
        "command": "python -m eqsolve " + " ".join(
            a if a != str(out_dir) else "DIR" for a in study_args(study, args, out_dir)),
        "exit_code": proc.returncode, "wall_s": wall,
        "cpu_s": (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime),
        "kernels_compiled": len(kernels(cache) - before_k),
        "loadavg_start": list(load0), "loadavg_end": list(load1),
        "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(time.time() - wall)),
    }
    if study == "warmup" and (out_dir / "curve.json").exists():
        rec["ipopt_iterations"] = sum(int(s.get("iterations") or 0) for s in json.loads(
            (out_dir / "curve.json").read_text())["states"])
    elif (out_dir / "summary.json").exists():
        rec.update(case_figures(out_dir))
        rec["answers"] = answers(study, out_dir)
    else:
        rec["stderr_tail"] = proc.stderr[-2000:]
    return rec


def save(doc):
    OUT.write_text(json.dumps(doc, indent=2) + "\n")


def measure(args):
    before_src = Path(args.before).resolve()
    after_src = ROOT / "src"
    studies = ["lcg", "failures"] if args.only is None else [args.only]
    doc = {
        "what": "benchmarks/studies.py: the limiting-CG study and the failure study on the "
                "bundled model, the code before issue 26 (commit 512a6a6) and after "
                "(this checkout), each run a fresh subprocess, interleaved",
        "before_commit": BEFORE_COMMIT,
        "after_commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                       capture_output=True, text=True).stdout.strip(),
        "cores": os.cpu_count(), "jobs": args.jobs, "criteria": CRITERIA,
        "masses_kg": [float(m) for m in args.masses.split(",")],
        "lcg_heel": args.lcg_heel, "failures_heel": args.failures_heel,
        "runs": [],
    }
    plan = [("warmup", "warmup", side) for side in ("before", "after")]
    for r in range(args.rounds):
        plan += [(f"round{r + 1}", s, side) for s in studies for side in ("before", "after")]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        caches = {"before": tmp / "cache-before", "after": tmp / "cache-after"}
        srcs = {"before": before_src, "after": after_src}
        for phase, study, side in plan:
            print(f"{time.strftime('%H:%M:%S')} {study} {side} {phase} ...", flush=True)
            rec = run_one(study, side, phase, args, srcs[side], caches[side], tmp)
            print(f"  wall {rec['wall_s']:.1f} s, cpu {rec['cpu_s']:.1f} s, exit "
                  f"{rec['exit_code']}, {rec.get('ipopt_iterations')} iterations, "
                  f"{rec['kernels_compiled']} kernels compiled, load "
                  f"{rec['loadavg_start'][0]:.1f}", flush=True)
            doc["runs"].append(rec)
            save(doc)


def _med(xs):
    return statistics.median(xs) if xs else float("nan")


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
    runs = [r for r in doc["runs"] if "answers" in r]
    lines = []
    for study in ("lcg", "failures"):
        rs = [r for r in runs if r["study"] == study]
        if not rs:
            continue
        warm = {s: [r for r in rs if r["side"] == s and r["phase"] != "cold"]
                for s in ("before", "after")}
        cold = {s: [r for r in rs if r["side"] == s and r["phase"] == "cold"]
                for s in ("before", "after")}
        lines.append(f"## {study}: {rs[0]['command']}")
        for s in ("before", "after"):
            for r in cold[s] + warm[s]:
                lines.append(
                    f"  {s:6} {r['phase']:5} wall {r['wall_s']:7.1f} s  cpu {r['cpu_s']:7.1f} s"
                    f"  cases cpu {r['workers_case_cpu_s']:7.1f} s  iters "
                    f"{r['ipopt_iterations']:5d}  states {r['converged']}/{r['states']}  "
                    f"compiled {r['kernels_compiled']:3d}  load {r['loadavg_start'][0]:.1f}"
                    f"-{r['loadavg_end'][0]:.1f}")
        for key in ("wall_s", "cpu_s", "workers_case_cpu_s", "ipopt_iterations"):
            b = _med([r[key] for r in warm["before"]])
            a = _med([r[key] for r in warm["after"]])
            lines.append(f"  warm median {key}: before {b:.1f}, after {a:.1f}, "
                         f"before / after {b / a:.2f}")
        for key in ("wall_s", "cpu_s"):
            if cold["before"] and cold["after"]:
                b, a = cold["before"][0][key], cold["after"][0][key]
                lines.append(f"  cold {key}: before {b:.1f}, after {a:.1f}, "
                             f"before / after {b / a:.2f}")
        ref = (warm["before"] + cold["before"])[0]["answers"]
        for r in rs:
            lines.append(f"  answers {r['side']} {r['phase']} vs before "
                         f"{(warm['before'] + cold['before'])[0]['phase']}: "
                         f"{_answer_diffs(study, ref, r['answers'])}")
        if study == "lcg":
            for s in ("before", "after"):
                r0 = (warm[s] + cold[s])[0]
                for row in r0["answers"]["rows"]:
                    lines.append(f"  {s} {row['total_mass_kg']} kg: limiting CG z "
                                 f"{row['limiting_cg_z_m']} m, {row['binding_criterion']}, "
                                 f"{row['solves']} solves")
        else:
            for s in ("before", "after"):
                r0 = (warm[s] + cold[s])[0]
                for row in r0["answers"]["ranking"]:
                    lines.append(f"  {s} {row['case']}: {row['weaker_side']}, range "
                                 f"{row['range_of_positive_stability_deg']:.4f} deg, max GZ "
                                 f"{row['max_gz_m']:.6f} m")
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", help="src folder of a checkout of commit 512a6a6")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--masses", default="95,106.618,120")
    ap.add_argument("--lcg-heel", default="0,5,15,30,40,50,60")
    ap.add_argument("--failures-heel", default="-60:20:60")
    ap.add_argument("--only", choices=["lcg", "failures"])
    ap.add_argument("--report", action="store_true")
    args = ap.parse_args()
    if args.report:
        report()
        return
    if not args.before:
        ap.error("--before SRC is needed to measure")
    measure(args)


if __name__ == "__main__":
    main()
