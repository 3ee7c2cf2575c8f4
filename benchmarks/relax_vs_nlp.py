"""Wall time of relax against nlp for one state of the bundled model, side by side.

    python benchmarks/relax_vs_nlp.py [--heel 30] [--rigid]

Both methods solve the same heel on the default mesh in this one process, one after
the other; the script prints each method's wall time for the state (`wall_s` of its
record: nlp's IPOPT solves, relax's time steps) and for the whole call (build, the
upright start, compilation), the ratios relax / nlp, and the two moments.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from eqsolve.methods.nlp import api as nlp
from eqsolve.methods.relax import api as relax
from eqsolve.model.loader import load_problem

ROOT = Path(__file__).resolve().parents[1]


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--heel", type=float, default=30.0)
    ap.add_argument("--rigid", action="store_true")
    args = ap.parse_args(argv)
    problem = load_problem(ROOT / "problems" / "ac313_1to5.toml")
    if args.rigid:
        problem = problem.with_rigid_bags()
    heels = [args.heel]
    n, n_total = timed(nlp.solve_curve, problem, heels, {})
    r, r_total = timed(relax.solve_curve, problem, heels, {})
    rn, rr = n.states[0].record, r.states[0].record
    print(f"bundled model, {'rigid' if args.rigid else 'flexible'} bags, heel {args.heel:g} deg, "
          f"default mesh")
    print(f"{'':>8} {'state wall (s)':>15} {'call wall (s)':>14} {'iterations':>11} "
          f"{'M (N m)':>10}")
    for name, rec, total in (("nlp", rn, n_total), ("relax", rr, r_total)):
        M = rec["righting_moment_Nm"]
        print(f"{name:>8} {rec['wall_s']:15.2f} {total:14.2f} {rec['iterations']:>11} "
              f"{'-' if M is None else f'{M:.3f}':>10}")
    print(f"ratio relax / nlp: state {rr['wall_s'] / rn['wall_s']:.1f}, "
          f"call {r_total / n_total:.1f}")
    if rr.get("stop"):
        s = rr["stop"]
        print(f"relax: {s['steps']} steps of {r.settings['time_step_s']:.3g} s "
              f"({s['time_s']:.2f} s simulated), "
              f"{1e3 * rr['wall_s'] / max(s['steps'], 1):.2f} ms a step; {s['reason']}")
    if rn["righting_moment_Nm"] is not None and rr["righting_moment_Nm"] is not None:
        d = rr["righting_moment_Nm"] - rn["righting_moment_Nm"]
        print(f"M relax - nlp = {d:+.3f} N m ({100 * d / abs(rn['righting_moment_Nm']):+.2f} %)")


if __name__ == "__main__":
    main()
