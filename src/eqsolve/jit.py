"""Compile small CasADi kernels to C once, cache the shared library, load it back.

The element Hessian kernels run on thousands of elements every IPOPT iteration; in
CasADi's SX virtual machine they cost ~8 ns an instruction, compiled C about a sixth
of that. The library is keyed by the hash of the generated source, so a second run
(and every later state) pays nothing. Without a C compiler, or with EQSOLVE_NO_JIT=1,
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

    Names must be valid C identifiers and unique.
    """
    cc = compiler()
    if cc is None or not functions:
        return dict(functions), False
    gen = ca.CodeGenerator("eqsolve_kernels.c", {"with_header": False})
    renamed = {}
    for name, f in functions.items():
        # Renamed copies (the C symbol is the name); MX functions (conditionals) as MX.
        args = f.sx_in() if f.is_a("SXFunction") else f.mx_in()
        g = ca.Function(name, args, f.call(args), f.name_in(), f.name_out())
        gen.add(g)
        renamed[name] = g
    source = gen.dump()
    key = hashlib.sha256((source + " ".join(CFLAGS) + ca.__version__).encode()).hexdigest()[:20]
    lib = cache_dir() / f"kernels_{key}.so"
    if not lib.exists():
        t0 = time.perf_counter()
        try:
            lib.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryDirectory() as tmp:
                c_file = Path(tmp) / "k.c"
                c_file.write_text(source)
                out = Path(tmp) / "k.so"
                subprocess.run([cc, *CFLAGS, str(c_file), "-o", str(out), "-lm"], check=True,
                               capture_output=True, timeout=600)
                tmp_lib = lib.with_suffix(f".{os.getpid()}.tmp")
                shutil.copyfile(out, tmp_lib)
                os.replace(tmp_lib, lib)  # atomic: a parallel run sees all or nothing
        except (OSError, subprocess.SubprocessError):
            return dict(functions), False
        finally:
            _COMPILE_S[0] += time.perf_counter() - t0
    return {name: ca.external(name, str(lib)) for name in functions}, True
