"""Compile small CasADi kernels to C once, cache the shared library, load it back.

The element Hessian kernels run on thousands of elements every IPOPT iteration; in
CasADi's SX virtual machine they cost ~8 ns an instruction, compiled C about a sixth
of that. Each kernel's library is keyed by the hash of its generated source, so a
second run (and every later state, and every problem whose kernels are the same) pays
nothing. Without a C compiler, or with EQSOLVE_NO_JIT=1,
the kernels run interpreted: same numbers, slower.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca

CFLAGS = ["-O2", "-shared", "-fPIC", "-fno-math-errno"]

_COMPILE_S = [0.0]  # seconds this process spent in the C compiler (compile_seconds)


def compile_seconds() -> float:
    """Seconds this process has spent compiling kernels so far; a run's share is the
    difference across it (the curve's timing_s.compile)."""
    return _COMPILE_S[0]


def cache_dir() -> Path:
    base = os.environ.get("EQSOLVE_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "eqsolve"
    )
    return Path(base)


def compiler():
    if os.environ.get("EQSOLVE_NO_JIT"):
        return None
    return shutil.which(os.environ.get("CC", "gcc")) or shutil.which("cc")


def compile_kernels(functions: dict) -> tuple[dict, bool]:
    """{name: casadi.Function} -> ({name: compiled or original Function}, compiled?).

    Names must be valid C identifiers and unique. Each function is its own library,
    keyed by the hash of its generated source: a kernel that holds no number of the
    problem (methods/nlp/model.py) is compiled once per install and found again by every
    later problem that uses it, whatever else that problem needs. The missing ones are
    compiled side by side, as many at a time as there are cores.
    """
    cc = compiler()
    if cc is None or not functions:
        return dict(functions), False
    libs, todo = {}, []
    for name, f in functions.items():
        # Renamed copies (the C symbol is the name); MX functions (conditionals) as MX.
        args = f.sx_in() if f.is_a("SXFunction") else f.mx_in()
        g = ca.Function(name, args, f.call(args), f.name_in(), f.name_out())
        gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        gen.add(g)
        source = gen.dump()
        key = hashlib.sha256((source + " ".join(CFLAGS) + ca.__version__).encode()).hexdigest()[:20]
        lib = cache_dir() / f"kernel_{key}.so"
        libs[name] = lib
        if not lib.exists():
            todo.append((source, lib))
    if todo:
        t0 = time.perf_counter()
        try:
            _compile_all(cc, todo)
        except (OSError, subprocess.SubprocessError):
            return dict(functions), False
        finally:
            _COMPILE_S[0] += time.perf_counter() - t0
    return {name: ca.external(name, str(lib)) for name, lib in libs.items()}, True


def _compile_all(cc, todo):
    """Compile (source, library path) pairs, os.cpu_count() at a time; each library is
    written under a temporary name and moved into place (atomic: a parallel run sees all
    or nothing)."""
    cache_dir().mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        jobs = []
        for i, (source, lib) in enumerate(todo):
            c_file = Path(tmp) / f"k{i}.c"
            c_file.write_text(source)
            jobs.append((c_file, Path(tmp) / f"k{i}.so", lib))
        width = max(1, os.cpu_count() or 1)
        for start in range(0, len(jobs), width):
            batch = jobs[start : start + width]
            procs = [subprocess.Popen([cc, *CFLAGS, str(c), "-o", str(o), "-lm"],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE)
                     for c, o, _ in batch]
            for p in procs:
                p.communicate(timeout=600)
            for p in procs:
                if p.returncode != 0:
                    raise subprocess.CalledProcessError(p.returncode, cc)
            for _, o, lib in batch:
                tmp_lib = lib.with_suffix(f".{os.getpid()}.tmp")
                shutil.copyfile(o, tmp_lib)
                os.replace(tmp_lib, lib)
