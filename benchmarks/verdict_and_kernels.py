"""The second-order check and the kernel cache, against the code before them, side by
side in one run.

    python benchmarks/verdict_and_kernels.py [--bundled] [--base REV]

1. The check (stable, min_curvature): on the same converged states (barge 0:10:40 and,
   with --bundled, the bundled model 0:5:90 warm one from the other), the check of the
   code at REV (default: the commit before the exact-inertia check, loaded from git into
   a temporary folder) and the present one, each timed right after the state's solve,
   as a ratio to that solve; their verdicts, how many are null, and whether a second
   call gives the same bits.
2. The kernels: a problem built with an empty cache, then a variant of it (other
   pressures, stiffnesses, thicknesses, mass, water density, gravity, bag mesh size)
   with that cache, each in a fresh process, for the code at REV and the present code:
   the build's wall time and the libraries the variant added.

Writes benchmarks/verdict_and_kernels.json.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BASE = "c37fffc"
BARGE = ROOT / "tests" / "data" / "barge_two_spheres.toml"
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"


def base_tree(rev, where: Path) -> Path:
    """src/ of the repository at rev, extracted below where."""
    data = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "src"], check=True,
                          capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(data)) as t:
        t.extractall(where, filter="data")
    return where / "src"


def old_check_module(src: Path):
    """The stability module at the base revision, run against the present package (its
    imports, active-set rules and sensitivity helpers are the same)."""
    spec = importlib.util.spec_from_file_location(
        "old_stability", src / "eqsolve" / "methods" / "nlp" / "stability.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def same_bits(a, b) -> bool:
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def checks(path, heels, old):
    from eqsolve.methods.nlp.solver import NLP
    from eqsolve.methods.nlp.stability import state_stability
    from eqsolve.model.loader import load_problem

    m = NLP(load_problem(path), {"sensitivity": False})
    start, rows = m.upright(), []
    for heel in heels:
        t0 = time.perf_counter()
        a = m.solve_state(np.radians(heel), start) if heel else None
        sol = a.result if a else start
        solve_s = time.perf_counter() - t0
        if a and not a.converged:
            rows.append({"heel_deg": heel, "converged": False})
            continue
        start = sol
        row = {"heel_deg": heel, "converged": True, "iterations": sol.iterations,
               "solve_s": solve_s}
        for name, fn in (("old", old.state_stability), ("new", state_stability)):
            t0 = time.perf_counter()
            out = fn(m.solver, sol)
            dt = time.perf_counter() - t0
            again = fn(m.solver, sol)
            row[name] = {"check_s": dt, "ratio": dt / solve_s if heel else None,
                         "stable": out["stable"], "min_curvature": out["min_curvature"],
                         "soft_mode": out.get("soft_mode"),
                         "same_bits_twice": same_bits(out, again)}
        rows.append(row)
        print(f"  {heel:5.1f} deg: solve {solve_s:6.2f} s, check old {row['old']['check_s']:.3f} s"
              f" ({row['old']['stable']}), new {row['new']['check_s']:.3f} s"
              f" ({row['new']['stable']}, {row['new']['min_curvature']:.3e})", flush=True)
    summary = {}
    for name in ("old", "new"):
        ok = [r[name] for r in rows if r.get("converged") and r["heel_deg"]]
        ratios = [c["ratio"] for c in ok]
        summary[name] = {"median_ratio": float(np.median(ratios)),
                         "max_ratio": float(max(ratios)),
                         "null": sum(c["stable"] is None for c in ok),
                         "all_same_bits_twice": all(c["same_bits_twice"] for c in ok)}
    return {"states": rows, "summary": summary}


CHILD = """
import sys, time
t0 = time.perf_counter()
from eqsolve.methods.nlp.solver import NLP
from eqsolve.model.loader import load_problem
NLP(load_problem(sys.argv[1]), {"sensitivity": False})
print(time.perf_counter() - t0)
"""


def variant_text(text):
    for a, b in [("pressure = 20000.0", "pressure = 14000.0"),
                 ("youngs_modulus = 1.0e9", "youngs_modulus = 2.5e9"),
                 ("thickness = 0.001", "thickness = 0.0017"),
                 ("mesh_size = 0.08", "mesh_size = 0.07"),
                 ("water_density = 1025.0", "water_density = 1000.0\ngravity = 9.81"),
                 ("mass = 560.0", "mass = 610.0")]:
        text = text.replace(a, b)
    return text


def kernels(src_dirs):
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        variant = Path(tmp) / "variant.toml"
        variant.write_text(variant_text(BARGE.read_text()))
        for name, src in src_dirs.items():
            cache = Path(tmp) / f"cache_{name}"
            env = {**os.environ, "EQSOLVE_CACHE": str(cache), "PYTHONPATH": str(src)}
            env.pop("EQSOLVE_NO_JIT", None)
            res = {}
            for label, path in (("first", BARGE), ("variant", variant)):
                before = set(cache.glob("*.so")) if cache.exists() else set()
                r = subprocess.run([sys.executable, "-c", CHILD, str(path)], env=env,
                                   capture_output=True, text=True, check=True)
                added = len(set(cache.glob("*.so")) - before)
                res[label] = {"build_s": float(r.stdout.split()[-1]), "libraries_added": added}
            out[name] = res
            print(f"  {name}: first build {res['first']['build_s']:.1f} s, variant "
                  f"{res['variant']['build_s']:.1f} s adding {res['variant']['libraries_added']}"
                  " libraries", flush=True)
    return out


def main(argv):
    base = argv[argv.index("--base") + 1] if "--base" in argv else BASE
    result = {"base": base, "load_average_1min_before": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as tmp:
        src_old = base_tree(base, Path(tmp))
        old = old_check_module(src_old)
        print("check, barge 0:10:40")
        result["check_barge"] = checks(BARGE, [0.0, 10.0, 20.0, 30.0, 40.0], old)
        if "--bundled" in argv:
            print("check, bundled 0:5:90")
            result["check_bundled"] = checks(BUNDLED, list(np.arange(0.0, 91.0, 5.0)), old)
        print("kernels, barge and a variant")
        result["kernels"] = kernels({"old": src_old, "new": ROOT / "src"})
    result["load_average_1min_after"] = os.getloadavg()[0]
    (ROOT / "benchmarks" / "verdict_and_kernels.json").write_text(
        json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
