"""Regenerate the relaxation curves in results/relax/ (the regression data of relax).

    python scripts/regenerate_relax_results.py [--only rigid|flexible]

runs, from the repository root, exactly

    eqsolve --method relax --rigid --heel 0:10:90 --out results/relax/rigid
    eqsolve --method relax --heel 0:10:90 --out results/relax/flexible

(the bundled model, the default settings, pressure and meshes; curve.json, curve.csv, curve.png and
one history_heel_*.csv per state). The rigid curve takes seconds, the flexible one
about an hour on a 2-core machine. tests/test_methods_relax.py compares nlp against both
(1 % of max |M|, slow) and re-runs part of the rigid one (default suite).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUNS = {
    "rigid": ["--method", "relax", "--rigid", "--heel", "0:10:90",
              "--out", "results/relax/rigid"],
    "flexible": ["--method", "relax", "--heel", "0:10:90",
                 "--out", "results/relax/flexible"],
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=sorted(RUNS))
    args = ap.parse_args(argv)
    code = 0
    for name, cli_args in RUNS.items():
        if args.only and name != args.only:
            continue
        cmd = [sys.executable, "-m", "eqsolve", *cli_args]
        print("$ eqsolve " + " ".join(cli_args), flush=True)
        code = max(code, subprocess.run(cmd, cwd=ROOT).returncode)
    return code


if __name__ == "__main__":
    sys.exit(main())
