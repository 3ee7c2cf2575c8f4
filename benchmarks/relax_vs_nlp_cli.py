"""relax against nlp through the command line: cost per state and the moments, side by side.

    python benchmarks/relax_vs_nlp_cli.py [--heel 30] [--out benchmarks/relax_vs_nlp_cli.json]
        [-- extra eqsolve options, given to both methods]

runs, from the repository root, `eqsolve --method relax --heel H --out DIR` and
`eqsolve --method nlp --heel H --out DIR` on the bundled model with the defaults (a
user's commands), each in its own process, and reports per state: M of each, relax -
nlp in % of nlp's max |M|, the wall time of each state (`wall_s` of the record: for
relax with its intermediate heels, for nlp its solve), their ratio, and the wall time
of each whole command (build, upright solve and writing included). docs/relax.md,
"Speed", has the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_cli(method: str, heel: str, out: Path, extra) -> tuple:
    """(exit code, the curve document, wall s of the whole command)."""
    cmd = [sys.executable, "-m", "eqsolve", "--method", method, "--heel", heel, "--quiet",
           "--out", str(out), *extra]
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "src"),
                                                      env.get("PYTHONPATH")]))
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    doc = json.loads((out / "curve.json").read_text()) if (out / "curve.json").exists() else None
    if doc is None:
        sys.stderr.write(proc.stderr)
    return proc.returncode, doc, wall


def compare(heel: str, extra=()) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        rc_r, relax, wall_r = run_cli("relax", heel, Path(tmp) / "relax", list(extra))
        rc_n, nlp, wall_n = run_cli("nlp", heel, Path(tmp) / "nlp", list(extra))
    max_M = max(abs(s["righting_moment_Nm"]) for s in nlp["states"] if s["converged"])
    rows = []
    for r, n in zip(relax["states"], nlp["states"]):
        Mr, Mn = r["righting_moment_Nm"], n["righting_moment_Nm"]
        rows.append({
            "heel_deg": r["heel_deg"],
            "M_relax_Nm": Mr, "M_nlp_Nm": Mn,
            "diff_pct_of_max_M": None if Mr is None or Mn is None else 100 * (Mr - Mn) / max_M,
            "relax_converged": r["converged"],
            "relax_reason": (r.get("stop") or {}).get("reason"),
            "relax_floor": (r.get("stop") or {}).get("floor"),
            "relax_stop": r.get("stop"),
            "trim_relax_deg": r.get("trim_deg"), "trim_nlp_deg": n.get("trim_deg"),
            "relax_steps": r["iterations"],
            "relax_continuation_deg": [c["heel_deg"] for c in (r.get("stop") or {})
                                       .get("continuation", [])],
            "relax_state_s": r["wall_s"], "nlp_state_s": n["wall_s"],
            "ratio_state": r["wall_s"] / n["wall_s"],
        })
    return {"heel": heel, "extra": list(extra), "exit_relax": rc_r, "exit_nlp": rc_n,
            "relax_command_s": wall_r, "nlp_command_s": wall_n,
            "ratio_command": wall_r / wall_n, "max_abs_M_nlp_Nm": max_M,
            "relax_settings": {k: relax["settings"].get(k) for k in
                               ("mass_scaling", "time_step_s", "heave_period_s", "max_time_s",
                                "max_steps", "stall_window_s", "rest_window_s",
                                "rest_moment_rule", "continuation_step_deg", "ke_tol_J",
                                "force_tol_N", "moment_tol_Nm")},
            "problem_sha256": relax["problem"]["sha256"],
            "states": rows}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--heel", default="30")
    ap.add_argument("--out", help="write the comparison here (JSON)")
    ap.add_argument("extra", nargs="*", help="further eqsolve options for both methods")
    args = ap.parse_args(argv)
    res = compare(args.heel, args.extra)
    print(f"relax {res['relax_command_s']:.1f} s, nlp {res['nlp_command_s']:.1f} s per command "
          f"(ratio {res['ratio_command']:.1f}); exit codes {res['exit_relax']} / {res['exit_nlp']}")
    print("heel  M relax    M nlp    diff %max|M|  relax s   nlp s  ratio  steps  reason")
    for r in res["states"]:
        d = "-" if r["diff_pct_of_max_M"] is None else f"{r['diff_pct_of_max_M']:+.3f}"
        Mr = "-" if r["M_relax_Nm"] is None else f"{r['M_relax_Nm']:.3f}"
        print(f"{r['heel_deg']:4.0f}  {Mr:>8}  {r['M_nlp_Nm']:8.3f}  {d:>10}  "
              f"{r['relax_state_s']:8.1f}  {r['nlp_state_s']:6.2f}  {r['ratio_state']:5.0f}  "
              f"{r['relax_steps']}  {r['relax_reason']}")
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=1, default=float) + "\n")
    return 0 if res["exit_relax"] == 0 and res["exit_nlp"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
