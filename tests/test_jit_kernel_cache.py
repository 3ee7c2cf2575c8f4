"""Kernels compiled once per install: the compiled nlp kernels hold no number of the
problem (its numbers are their inputs), so after one problem has filled the cache,
another with other pressures, stiffnesses, thicknesses, masses, gravity, water density
and mesh sizes, built in a fresh process, compiles nothing (eqsolve.jit)."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from generic import DATA, REPO


CHILD = """
import sys
from eqsolve import jit
from eqsolve.methods.nlp.solver import NLP
from eqsolve.model.loader import load_problem
NLP(load_problem(sys.argv[1]), {"sensitivity": False})
print(jit.compile_seconds())
"""


def _variant(text: str) -> str:
    for a, b in [("pressure = 20000.0", "pressure = 14000.0"),
                 ("youngs_modulus = 1.0e9", "youngs_modulus = 2.5e9"),
                 ("thickness = 0.001", "thickness = 0.0017"),
                 ("mesh_size = 0.08", "mesh_size = 0.07"),
                 ("water_density = 1025.0", "water_density = 1000.0\ngravity = 9.81"),
                 ("mass = 560.0", "mass = 610.0")]:
        assert a in text
        text = text.replace(a, b)
    return text


def _build(problem, env):
    r = subprocess.run([sys.executable, "-c", CHILD, str(problem)], env=env,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return float(r.stdout.strip().splitlines()[-1])


def test_a_second_problem_compiles_no_kernel(tmp_path):
    text = (DATA / "barge_two_spheres.toml").read_text()
    variant = tmp_path / "variant.toml"
    variant.write_text(_variant(text))
    cache = tmp_path / "cache"
    # A compiler at -O0: the same C sources and cache keys, compiled faster.
    cc = tmp_path / "cc"
    cc.write_text('#!/bin/sh\nargs=""\nfor a in "$@"; do [ "$a" = "-O2" ] && a="-O0"; '
                  'args="$args \\"$a\\""; done\neval exec gcc $args\n')
    cc.chmod(cc.stat().st_mode | stat.S_IEXEC)
    env = {**os.environ, "EQSOLVE_CACHE": str(cache), "CC": str(cc),
           "PYTHONPATH": os.pathsep.join([str(REPO / "src"), os.environ.get("PYTHONPATH", "")])}
    env.pop("EQSOLVE_NO_JIT", None)
    first = _build(DATA / "barge_two_spheres.toml", env)
    libs = sorted(p.name for p in cache.glob("kernel_*.so"))
    assert first > 0 and len(libs) > 10
    assert _build(variant, env) == 0.0
    assert sorted(p.name for p in cache.glob("kernel_*.so")) == libs
