"""The capsize curve figure of docs/theory.md (docs/figures/capsize_curve.png).

    PYTHONPATH=src python scripts/capsize_figure.py [--from DIR/curve.json]

The bundled model with flexible bags (nlp) over the whole turn, -180 to 180 deg every
5 deg, beside its rigid-bag curve (drainage, same heels): GZ and pitch against heel,
the upright equilibrium, the vanishing angles and the capsized equilibria of both sides
of the two-sided summary, the area under the restoring lever to the vanishing angle and
the lobe from there to the capsized equilibrium (shaded, flexible curve), the states the
adaptive continuation re-solved and any heel with a second branch. Heel is periodic:
the curve is drawn a little past +-180 deg with the states of the other end (h -+ 360),
as the summary continues it, so that a capsized equilibrium just beyond 180 deg shows
where the summary reports it.

--from reads an nlp results document instead of solving (`eqsolve --heel -180:5:180
--out DIR` writes one: 73 states, about 8 min on a loaded two-core machine). The
summaries are recomputed from the states (eqsolve.report.stability.summary), so an
older document is read with the current summary. Prints the states, both summaries'
sides and the states whose second-order check is not `stable: true`.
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
from eqsolve.report.stability import summary  # noqa: E402

HEELS = "-180:5:180"
OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "capsize_curve.png"
WRAP_DEG = 12.0  # how far past +-180 deg the periodic continuation is drawn


def _summary(doc):
    s = doc["states"]
    return summary([x["heel_deg"] for x in s], [x["gz_m"] for x in s],
                   [x["converged"] for x in s])


def _curve(doc):
    """(heel, gz, pitch) of the converged states, with the periodic continuation past
    +-180 deg (the other end's states shifted by 360 deg) when the heels span the turn."""
    ok = sorted((s for s in doc["states"] if s["converged"]), key=lambda s: s["heel_deg"])
    h = np.array([s["heel_deg"] for s in ok])
    gz = np.array([s["gz_m"] for s in ok])
    pitch = np.array([s["pitch_deg"] for s in ok])
    if len(h) and h[-1] - h[0] >= 360.0 - 1e-9:
        lo = (h + 360.0 > h[-1] + 1e-9) & (h + 360.0 <= h[-1] + WRAP_DEG)
        hi = (h - 360.0 < h[0] - 1e-9) & (h - 360.0 >= h[0] - WRAP_DEG)
        h = np.concatenate([h[hi] - 360.0, h, h[lo] + 360.0])
        gz = np.concatenate([gz[hi], gz, gz[lo]])
        pitch = np.concatenate([pitch[hi], pitch, pitch[lo]])
    return h, gz, pitch


def _shade(ax, h, gz, a, b, color, hatch=None):
    """Fill between GZ and 0 from heel a to b (the curve linearly interpolated)."""
    lo, hi = min(a, b), max(a, b)
    x = np.concatenate([[lo], h[(h > lo) & (h < hi)], [hi]])
    y = np.interp(x, h, gz)
    ax.fill_between(x, y, 0.0, color=color, alpha=0.25, lw=0, hatch=hatch)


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
    sums = {"flex": _summary(flex), "rigid": _summary(rigid)}

    fig, (ax, axp) = plt.subplots(2, 1, figsize=(9.0, 7.2), sharex=True,
                                  gridspec_kw={"height_ratios": [2.4, 1.0]})
    colors = {}
    for key, doc, label, style in [("flex", flex, "flexible bags (nlp)", "-o"),
                                   ("rigid", rigid, "rigid bags (drainage)", "--s")]:
        h, gz, pitch = _curve(doc)
        line, = ax.plot(h, gz, style, ms=3.0, lw=1.2, label=label)
        colors[key] = line.get_color()
        axp.plot(h, pitch, style, ms=2.5, lw=1.0, color=line.get_color(), label=label)
        s = sums[key]
        for side in ("positive", "negative"):
            v = (s["sides"][side] or {}).get("angle_of_vanishing_stability_deg")
            if v is not None:
                ax.axvline(v, color=line.get_color(), lw=0.8, ls=":")

    # the flexible curve's summary: equilibria and the two areas of each side
    s = sums["flex"]
    h, gz, _ = _curve(flex)
    e = s["equilibrium_heel_deg"]
    ax.plot([e], [0.0], "D", color="k", ms=6, zorder=5,
            label=f"upright equilibrium {e:.2f} deg")
    text = []
    for side, mark in (("positive", "v"), ("negative", "^")):
        sd = s["sides"][side]
        if not sd:
            continue
        v, c = sd["angle_of_vanishing_stability_deg"], sd["capsized_equilibrium_heel_deg"]
        if v is not None:
            _shade(ax, h, gz, e, v, "tab:green")
        if c is not None:
            _shade(ax, h, gz, v, c, "tab:red")
            shown = c if abs(c) <= 180.0 + WRAP_DEG else c - np.sign(c) * 360.0
            same = f" (pose {c - np.sign(c) * 360.0:.2f})" if abs(c) > 180.0 else ""
            ax.plot([shown], [0.0], mark, color="tab:red", mec="k", ms=8, zorder=5,
                    label=f"capsized equilibrium, {side} side: {c:.2f} deg{same}")
        area = sd["area_m_rad"]
        lobe = sd["area_vanishing_to_capsized_m_rad"]
        text.append(f"flexible, {side} side: vanishing {v:.1f} deg, area to it {area:.4f} m rad; "
                    + (f"lobe to the capsized equilibrium {lobe:.4f} m rad"
                       if lobe is not None else "capsized equilibrium not reached"))
    for side in ("positive", "negative"):
        sd = sums["rigid"]["sides"][side] or {}
        if sd.get("capsized_equilibrium_heel_deg") is not None:
            text.append(f"rigid, {side} side: vanishing "
                        f"{sd['angle_of_vanishing_stability_deg']:.1f} deg, area to it "
                        f"{sd['area_m_rad']:.4f} m rad; capsized equilibrium "
                        f"{sd['capsized_equilibrium_heel_deg']:.2f} deg, lobe "
                        f"{sd['area_vanishing_to_capsized_m_rad']:.4f} m rad")
    ax.fill_between([], [], color="tab:green", alpha=0.25, lw=0,
                    label="area under the restoring lever (flexible)")
    ax.fill_between([], [], color="tab:red", alpha=0.25, lw=0,
                    label="lobe from vanishing to capsized equilibrium (flexible)")
    refined = [x for x in flex["states"] if x["converged"]
               and (x.get("refinement") or {}).get("reason")]
    if refined:
        ax.plot([x["heel_deg"] for x in refined], [x["gz_m"] for x in refined], "o",
                mfc="none", mec="k", ms=7, label="re-solved through intermediate heels")
    undecided = [x for x in flex["states"] if x["converged"] and x.get("stable") is None]
    if undecided:
        ax.plot([x["heel_deg"] for x in undecided], [x["gz_m"] for x in undecided], "P",
                color="0.35", ms=5, zorder=4,
                label=f"second-order check undecided, stable: null ({len(undecided)})")
    unstable = [x for x in flex["states"] if x["converged"] and x.get("stable") is False]
    if unstable:
        ax.plot([x["heel_deg"] for x in unstable], [x["gz_m"] for x in unstable], "X",
                color="crimson", ms=7, zorder=4,
                label=f"not a strict minimum, stable: false ({len(unstable)})")
    for x in flex["states"]:
        for b in x.get("branches") or []:
            if not b["curve"]:
                ax.plot(x["heel_deg"], b["gz_m"], "x", color="crimson", ms=8)
    if any(x.get("branches") for x in flex["states"]):
        ax.plot([], [], "x", color="crimson", label="another branch at that heel")
    ax.axhline(0.0, color="0.4", lw=0.6)
    for edge in (-180.0, 180.0):
        ax.axvline(edge, color="0.6", lw=0.6, ls="-.")
        axp.axvline(edge, color="0.6", lw=0.6, ls="-.")
    n_ok = sum(1 for x in flex["states"] if x["converged"])
    ax.set_ylabel("GZ (m)")
    ax.set_title(f"Bundled model, heel -180 to 180 deg every 5 deg "
                 f"({n_ok}/{len(flex['states'])} flexible states converged)", fontsize=10)
    ax.text(0.01, 0.02, "\n".join(text), transform=ax.transAxes, fontsize=7,
            va="bottom", ha="left", bbox=dict(fc="white", ec="0.7", alpha=0.9))
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    ax.set_ylim(-0.36, 0.44)
    ax.grid(alpha=0.3)
    axp.axhline(0.0, color="0.4", lw=0.6)
    axp.set_ylabel("pitch (deg)")
    axp.set_xlabel("heel (deg); past the dash-dot lines at \u00b1180 deg the curve goes on "
                   "with the states of the other end (heel \u2213 360 deg)")
    axp.set_xticks(np.arange(-180, 181, 30))
    axp.set_xlim(-180.0 - WRAP_DEG, 180.0 + WRAP_DEG)
    axp.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(args.out)
    for x, r in zip(flex["states"], rigid["states"]):
        ref = (x.get("refinement") or {}).get("reason")
        print(f"{x['heel_deg']:6.1f}  M flex {x['righting_moment_Nm']!s:>22}  rigid "
              f"{r['righting_moment_Nm']:10.3f}  pitch {x['pitch_deg']!s:>8}  "
              f"stable {x.get('stable')}  refined {ref}  branches {len(x.get('branches') or [])}")
    for name in ("flex", "rigid"):
        print(name, sums[name]["equilibrium_heel_deg"], json.dumps(sums[name]["sides"]))
    odd = [(x["heel_deg"], x.get("stable"), x.get("min_curvature")) for x in flex["states"]
           if x.get("stable") is not True]
    print("not stable: true:", odd)
    print("converged", n_ok, "of", len(flex["states"]),
          "iterations", sum(x.get("iterations") or 0 for x in flex["states"]))


if __name__ == "__main__":
    main()
