"""The capsize curve figure of docs/theory.md (docs/figures/capsize_curve.png).

    PYTHONPATH=src python scripts/capsize_figure.py [--from DIR/curve.json]

The bundled model with flexible bags (nlp) from 0 to 180 deg every 5 deg beside its
rigid-bag curve (drainage, same heels): GZ and pitch against heel, the vanishing
angles, the states the adaptive continuation refined and any with two branches.
--from reads an nlp results document instead of solving (`eqsolve --heel 0:5:180
--out DIR` writes one; about 37 states at 2-4 s each on an idle machine). Prints the
states and both summaries' sides.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import eqsolve  # noqa: E402

HEELS = "0:5:180"
OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "capsize_curve.png"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="source", help="an nlp curve.json of the bundled model")
    parser.add_argument("--out", default=str(OUT))
    args = parser.parse_args()
    problem = eqsolve.bundled_problem()
    if args.source:
        flex = json.loads(Path(args.source).read_text())
    else:
        flex = eqsolve.solve(problem, HEELS, "nlp").to_dict()
    heels = [s["heel_deg"] for s in flex["states"]]
    rigid = eqsolve.solve(problem, heels, "drainage").to_dict()

    fig, (ax, axp) = plt.subplots(2, 1, figsize=(8.0, 6.6), sharex=True,
                                  gridspec_kw={"height_ratios": [2.2, 1.0]})
    for doc, label, style in [(flex, "flexible bags (nlp)", "-o"),
                              (rigid, "rigid bags (drainage)", "--s")]:
        ok = [s for s in doc["states"] if s["converged"]]
        h = np.array([s["heel_deg"] for s in ok])
        ax.plot(h, [s["gz_m"] for s in ok], style, ms=3.5, lw=1.3, label=label)
        axp.plot(h, [s["pitch_deg"] for s in ok], style, ms=3.0, lw=1.1, label=label)
        pos = (doc["summary"].get("sides") or {}).get("positive") or {}
        v = pos.get("angle_of_vanishing_stability_deg") or doc["summary"].get(
            "angle_of_vanishing_stability_deg")
        if v is not None:
            ax.axvline(v, color=ax.lines[-1].get_color(), lw=0.8, ls=":")
    refined = [s for s in flex["states"] if s["converged"]
               and (s.get("refinement") or {}).get("reason")]
    if refined:
        ax.plot([s["heel_deg"] for s in refined], [s["gz_m"] for s in refined], "o",
                mfc="none", mec="k", ms=8, label="re-solved through intermediate heels")
    for s in flex["states"]:
        for b in s.get("branches") or []:
            if not b["curve"]:
                ax.plot(s["heel_deg"], b["gz_m"], "x", color="crimson", ms=8)
    if any(s.get("branches") for s in flex["states"]):
        ax.plot([], [], "x", color="crimson", label="another branch at that heel")
    ax.axhline(0.0, color="0.4", lw=0.6)
    ax.set_ylabel("GZ (m)")
    ax.set_title("Bundled model, 0 to 180 deg: flexible against rigid bags")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    axp.axhline(0.0, color="0.4", lw=0.6)
    axp.set_ylabel("pitch (deg)")
    axp.set_xlabel("heel (deg)")
    axp.set_xticks(np.arange(0, 181, 30))
    axp.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(args.out)
    for s, r in zip(flex["states"], rigid["states"]):
        ref = (s.get("refinement") or {}).get("reason")
        print(f"{s['heel_deg']:6.1f}  M flex {s['righting_moment_Nm']!s:>22}  rigid "
              f"{r['righting_moment_Nm']:10.3f}  pitch {s['pitch_deg']!s:>8}  "
              f"stable {s.get('stable')}  refined {ref}  branches {len(s.get('branches') or [])}")
    for name, doc in [("flexible", flex), ("rigid", rigid)]:
        print(name, json.dumps(doc["summary"].get("sides")))


if __name__ == "__main__":
    main()
