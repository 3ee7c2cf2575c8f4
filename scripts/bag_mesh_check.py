"""The bundled model's flexible-minus-rigid moment at three bag mesh sizes.

    PYTHONPATH=src python scripts/bag_mesh_check.py

nlp (flexible) and drainage (rigid bags) on problems/ac313_1to5.toml (the tip-fence layout)
at the heels 0, 10, 20, 30, 40, 45, 50, 55, 60 deg, bag mesh 0.05, 0.04 (default) and
0.032 m (about 4 minutes). docs/model.md, section 3, quotes the output: at 55 deg the
flexible curve is above the rigid one at 0.05 and 0.032 m.
"""

import dataclasses
from pathlib import Path

import numpy as np

from eqsolve.methods import drainage
from eqsolve.methods.nlp import api as nlp
from eqsolve.model.loader import load_problem

BUNDLED = Path(__file__).resolve().parents[1] / "problems" / "ac313_1to5.toml"
HEELS = [0.0, 10.0, 20.0, 30.0, 40.0, 45.0, 50.0, 55.0, 60.0]


def main():
    base = load_problem(BUNDLED)
    for size in (0.05, 0.04, 0.032):
        p = dataclasses.replace(
            base, bags=tuple(dataclasses.replace(b, mesh_size=size) for b in base.bags))
        flex = nlp.solve_curve(p, HEELS, {})
        rigid = drainage.solve_curve(p, HEELS, {})
        print(f"bag mesh {size} m ({flex.settings['n_unknowns']} unknowns)")
        for heel, f, r in zip(HEELS, flex.states, rigid.states, strict=True):
            mf = f.record["righting_moment_Nm"] if f.record["converged"] else np.nan
            mr = r.record["righting_moment_Nm"] if r.record["converged"] else np.nan
            print(f"  {heel:4.0f} deg  flexible {mf:8.2f}  rigid {mr:8.2f}  "
                  f"flexible - rigid {mf - mr:7.2f} N m")


if __name__ == "__main__":
    main()
