"""Regenerate the example figures of docs/report.md (docs/figures/curve_*.png).

    PYTHONPATH=src python scripts/report_figures.py          # the two drainage figures
    PYTHONPATH=src python scripts/report_figures.py --nlp    # also nlp flexible 0:5:90
                                                              # with the rigid comparison

Drainage -90:5:90 takes about 30 s a curve; nlp 0:5:90 on the bundled model a few
minutes. The figures are curve.png as a run with --out writes it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import eqsolve
from eqsolve.report.files import curve_png
from eqsolve.studies.comparison import rigid_comparison

OUT = Path(__file__).resolve().parents[1] / "docs" / "figures"


def write(name, curve, comparison=None):
    path = OUT / name
    path.write_bytes(curve_png(curve.to_dict(), comparison, curve.problem))
    print(path.relative_to(OUT.parents[1]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nlp", action="store_true", help="also the nlp flexible figure")
    args = parser.parse_args()
    problem = eqsolve.bundled_problem()
    write("curve_bundled_drainage.png", eqsolve.solve(problem, "-90:5:90", "drainage"))
    write("curve_failed_rear_port.png",
          eqsolve.solve(problem, "-90:5:90", "drainage", failed=("rear_port",)))
    if args.nlp:
        curve = eqsolve.solve(problem, "0:5:90", "nlp")
        comparison = rigid_comparison(curve.problem, [s["heel_deg"] for s in curve.states],
                                      curve.document["settings"])
        write("curve_bundled_nlp_vs_rigid.png", curve, comparison)


if __name__ == "__main__":
    main()
