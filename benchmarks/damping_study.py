"""The paper's damping study (section 5.1, its Figure 11) with relax: four runs at 50 deg.

The paper compares c = 0, 6000, 22,574 (its critical value) and 100,000 on the rigid
model. Its absolute numbers belong to its own units and mesh; what carries over is
their ratio to the critical damping: zeta = 0, 0.266, 1 and 4.43. This script runs,
with eqsolve's own critical value c_cr (Pa s/m, docs/relax.md, "Damping"),

    eqsolve --method relax --rigid --heel 50 --continuation-step 90 --damping 0            --out DIR/c0
    eqsolve --method relax --rigid --heel 50 --continuation-step 90 --damping <0.266 c_cr> --out DIR/under
    eqsolve --method relax --rigid --heel 50 --continuation-step 90 --damping critical     --out DIR/critical
    eqsolve --method relax --rigid --heel 50 --continuation-step 90 --damping <4.43 c_cr>  --out DIR/over

overlays the four histories (CG height and righting moment against time) in
docs/figures/damping_study.png, prints how long each takes to settle and checks that
the three damped runs end in the same rest state. `--literal` runs the paper's
numbers as given (6000 and 100000 Pa s/m), which here are 19 and 317 times critical.

    python benchmarks/damping_study.py [--work DIR] [--literal] [--flexible] [--figure PNG]
    (the literal figure: --literal --figure docs/figures/damping_study_literal.png)
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FIGURE = ROOT / "docs" / "figures" / "damping_study.png"
PAPER_CRITICAL = 22574.0
PAPER = {"c0": 0.0, "under": 6000.0, "critical": PAPER_CRITICAL, "over": 100000.0}
#: settled: from then on |M - M_rest| <= SETTLE_M |M_rest| (M is the result), and the
#: same for the CG height with |h - h_rest| <= SETTLE_H (printed too)
SETTLE_H = 1e-4  # m
SETTLE_M = 1e-3


def run(args_extra, out: Path) -> dict:
    # the paper imposes the heel at once on the upright: no continuation through 10-40 deg
    cmd = [sys.executable, "-m", "eqsolve", "--method", "relax", "--heel", "50",
           "--continuation-step", "90", "--quiet",
           "--out", str(out), *args_extra]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode not in (0, 1):  # 1: a state did not settle (the undamped run)
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stderr}")
    doc = json.loads((out / "curve.json").read_text())
    with open(out / "history_heel_+050.0.csv") as fh:
        rows = list(csv.DictReader(fh))
    hist = {k: np.array([float(r[k]) if r[k] != "" else np.nan for r in rows]) for k in rows[0]}
    return {"doc": doc, "history": hist, "command": " ".join(cmd[1:])}


def settle_time(t, x, x_rest, tol):
    """Time after which |x - x_rest| <= tol for good; None if x_rest is None or never."""
    if x_rest is None:
        return None
    bad = np.flatnonzero(np.abs(x - x_rest) > tol)
    if not len(bad):
        return 0.0
    return float(t[bad[-1] + 1]) if bad[-1] + 1 < len(t) else None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", help="directory for the four runs (default: a temporary one)")
    ap.add_argument("--literal", action="store_true",
                    help="the paper's numbers 6000 and 100000 Pa s/m as given")
    ap.add_argument("--flexible", action="store_true", help="flexible bags (slow: minutes)")
    ap.add_argument("--figure", default=str(FIGURE))
    args = ap.parse_args(argv)
    work = Path(args.work or tempfile.mkdtemp(prefix="eqsolve_damping_"))
    base = [] if args.flexible else ["--rigid"]
    if args.flexible:
        base.append("--mass-scaling")

    runs = {"critical": run(base + ["--damping", "critical"], work / "critical")}
    c_cr = runs["critical"]["doc"]["settings"]["critical_damping_Pa_s_per_m"]
    for key in ("c0", "under", "over"):
        c = PAPER[key] if args.literal else PAPER[key] / PAPER_CRITICAL * c_cr
        runs[key] = run(base + ["--damping", repr(float(c))], work / key)

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 6.5), dpi=120)
    FigureCanvasAgg(fig)
    ax_h, ax_m = fig.subplots(2, 1, sharex=True)
    print(f"critical damping c_cr = {c_cr:.1f} Pa s/m "
          f"(paper: {PAPER_CRITICAL:.0f} in its units)")
    print(f"{'run':>9} {'c (Pa s/m)':>11} {'zeta':>7} {'settled':>8} {'t_M (s)':>8} "
          f"{'t_h (s)':>8} {'M_rest (N m)':>13} {'h_rest (m)':>11}")
    rest = {}
    for key, style in (("c0", "C3"), ("under", "C1"), ("critical", "C0"), ("over", "C2")):
        r = runs[key]
        st = r["doc"]["states"][0]
        h = r["history"]
        c = r["doc"]["settings"]["damping_Pa_s_per_m"]
        zeta = c / c_cr
        M_rest = st["righting_moment_Nm"]
        ts = settle_time(h["time_s"], h["moment_Nm"], M_rest,
                         None if M_rest is None else SETTLE_M * abs(M_rest))
        th = settle_time(h["time_s"], h["cg_height_m"], st["cg_height_m"], SETTLE_H)
        label = f"c = {c:.4g} Pa s/m (zeta {zeta:.3g})"
        ax_h.plot(h["time_s"], h["cg_height_m"], color=style, lw=1.0, label=label)
        ax_m.plot(h["time_s"], h["moment_Nm"], color=style, lw=1.0, label=label)
        if st["converged"]:
            rest[key] = (st["cg_height_m"], st["trim_deg"], M_rest)
        t_txt = "never" if ts is None else f"{ts:.2f}"
        th_txt = "never" if th is None else f"{th:.2f}"
        m_txt = "-" if M_rest is None else f"{M_rest:.4f}"
        h_txt = "-" if st["cg_height_m"] is None else f"{st['cg_height_m']:.6f}"
        print(f"{key:>9} {c:11.4g} {zeta:7.3g} {str(st['converged']):>8} {t_txt:>8} "
              f"{th_txt:>8} {m_txt:>13} {h_txt:>11}")
    ax_h.set_ylabel("CG height h (m)")
    ax_m.set_ylabel("righting moment (N m)")
    ax_m.set_xlabel("time (s)")
    tmax = max(float(runs[k]["history"]["time_s"][-1]) for k in ("under", "critical", "over"))
    for ax in (ax_h, ax_m):
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0, tmax * 1.05)
    ax_m.legend(loc="best", fontsize="small")
    bags = "flexible" if args.flexible else "rigid"
    fig.suptitle(f"relax, bundled model, {bags} bags, heel 50 deg: damping study")
    fig.tight_layout()
    Path(args.figure).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.figure)
    print(f"figure: {args.figure}")
    if len(rest) >= 2:
        vals = np.array(list(rest.values()))
        spread = np.ptp(vals, axis=0)
        print(f"rest states of the damped runs: spread of h {spread[0]:.2e} m, "
              f"trim {spread[1]:.2e} deg, M {spread[2]:.2e} N m")
    print(f"runs in {work}")


if __name__ == "__main__":
    main()
