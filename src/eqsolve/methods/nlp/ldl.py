"""Symmetric indefinite factorisations with exact inertia: MUMPS, as IPOPT uses it.

The second-order check (stability.py) needs the inertia of KKT matrices
[[H - sigma I, J'], [J, 0]] and solves with them. A symmetric elimination with diagonal
pivots only cannot take the zero block and loses signs where pivots are small; MUMPS
(multifrontal LDL' with 1x1 and 2x2 threshold pivots, sym = 2) gives a backward-stable
factorisation whose negative pivots count the negative eigenvalues exactly unless an
eigenvalue is within rounding of 0, and it flags null pivots (ICNTL(24)).

The MUMPS library is the one CasADi ships for IPOPT (libcoinmumps, sequential). Its C
structure is read from the header CasADi ships beside it (include/coin-or/mumps), so
the layout always matches the library actually loaded; no compiler is needed. Where
either is missing, DenseLDL (LAPACK's Bunch-Kaufman, scipy.linalg.ldl) gives the same
inertia at dense cost.

Both are deterministic: the same matrix gives the same bits (sequential MUMPS with a
fixed ordering; the dense path is LAPACK).
"""

from __future__ import annotations

import ctypes
import re
from pathlib import Path

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sps

USE_COMM_WORLD = -987654  # MUMPS' code for "the default communicator" (sequential)


def _casadi_dir() -> Path:
    import casadi

    return Path(casadi.__file__).parent


_CTYPES = {"int": ctypes.c_int, "int64_t": ctypes.c_int64, "double": ctypes.c_double,
           "float": ctypes.c_float, "char": ctypes.c_char}


def _mumps_structure(include: Path):
    """ctypes.Structure of DMUMPS_STRUC_C as the shipped header declares it."""
    types = {"MUMPS_INT8": "int64_t", "DMUMPS_COMPLEX": "double", "DMUMPS_REAL": "double"}
    idef = (include / "mumps_int_def.h").read_text()
    types["MUMPS_INT"] = ("int64_t" if re.search(r"^\s*#define\s+MUMPS_INTSIZE64", idef, re.M)
                          else "int")
    text = (include / "dmumps_c.h").read_text()
    macros = dict(re.findall(r"#define\s+(\w+)\s+(\d+)\s*$", text, re.M))
    body = re.search(r"typedef struct\s*\{(.*?)\}\s*DMUMPS_STRUC_C;", text, re.S).group(1)
    body = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
    fields = []
    for decl in body.split(";"):
        decl = " ".join(decl.split())
        if not decl:
            continue
        m = re.match(r"(\w+) (.*)", decl)
        base = types.get(m.group(1), m.group(1))
        for item in m.group(2).split(","):
            item = item.strip()
            ptr = item.startswith("*")
            item = item.lstrip("*").strip()
            name, _, dim = item.partition("[")
            ct = _CTYPES[base]
            if ptr:
                ct = ctypes.c_void_p
            if dim:
                expr = dim.rstrip("]")
                for k, v in macros.items():
                    expr = re.sub(rf"\b{k}\b", v, expr)
                if not re.fullmatch(r"[\d\s+*]+", expr):
                    raise ValueError(f"unexpected array size {dim!r}")
                ct = ct * int(eval(expr))  # digits, + and * only (checked above)
            fields.append((name.strip(), ct))
    return type("DMUMPS_STRUC_C", (ctypes.Structure,), {"_fields_": fields}), types["MUMPS_INT"]


_LIB = None


def mumps_library():
    """(dmumps_c, structure type, index dtype), or None where MUMPS cannot be loaded."""
    global _LIB
    if _LIB is None:
        try:
            d = _casadi_dir()
            lib = ctypes.CDLL(str(d / "libcoinmumps.so"))
            struct, itype = _mumps_structure(d / "include" / "coin-or" / "mumps")
            fn = lib.dmumps_c
            fn.argtypes = [ctypes.POINTER(struct)]
            fn.restype = None
            _LIB = (fn, struct, np.int64 if itype == "int64_t" else np.int32)
        except (OSError, AttributeError, ValueError, KeyError):
            _LIB = False
    return _LIB or None


class MumpsLDL:
    """MUMPS LDL' of a symmetric matrix (scipy sparse, both triangles or one):
    `negative` (negative pivots), `null` (null pivots), solve(b)."""

    def __init__(self, A):
        fn, struct, itype = mumps_library()
        self._fn = fn
        A = sps.triu(sps.csr_matrix(A), format="coo")  # one triangle: MUMPS sums duplicates
        self.n = A.shape[0]
        # kept on self: MUMPS reads them through pointers until it is freed
        self._irn = np.ascontiguousarray(A.row + 1, dtype=itype)
        self._jcn = np.ascontiguousarray(A.col + 1, dtype=itype)
        self._a = np.ascontiguousarray(A.data, dtype=float)
        self.id = struct()
        self.id.sym, self.id.par, self.id.job = 2, 1, -1
        self.id.comm_fortran = USE_COMM_WORLD
        self._call()
        icntl = self.id.icntl
        icntl[0] = icntl[1] = icntl[2] = -1  # no messages
        icntl[3] = 0
        icntl[6] = 0  # AMD ordering, as IPOPT is set up (ipopt.py): fixed, deterministic
        icntl[13] = 50  # workspace relaxation (%), raised below when short
        icntl[23] = 1  # null pivot detection: a singular matrix says so
        self.id.n = self.n
        self.id.nz = len(self._a) if len(self._a) < 2**31 else 0
        self.id.nnz = len(self._a)
        self.id.irn = self._irn.ctypes.data
        self.id.jcn = self._jcn.ctypes.data
        self.id.a = self._a.ctypes.data
        for _ in range(4):
            self.id.job = 4  # analysis and factorisation
            self._call()
            if self.id.infog[0] not in (-8, -9):  # workspace too small: more, again
                break
            icntl[13] *= 2
        if self.id.infog[0] < 0:
            err = int(self.id.infog[0])
            self.free()
            raise RuntimeError(f"MUMPS factorisation failed (INFOG(1) = {err})")
        self.negative = int(self.id.infog[11])
        self.null = int(self.id.infog[27])

    def _call(self):
        self._fn(ctypes.byref(self.id))

    def solve(self, b) -> np.ndarray:
        rhs = np.array(b, dtype=float, order="F", copy=True)
        nrhs = 1 if rhs.ndim == 1 else rhs.shape[1]
        self.id.rhs = rhs.ctypes.data
        self.id.nrhs, self.id.lrhs = nrhs, self.n
        self.id.job = 3
        self._call()
        if self.id.infog[0] < 0:
            raise RuntimeError(f"MUMPS solve failed (INFOG(1) = {int(self.id.infog[0])})")
        return rhs

    def free(self):
        if getattr(self, "id", None) is not None:
            self.id.job = -2
            self._call()
            self.id = None

    def __del__(self):
        try:
            self.free()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass


class DenseLDL:
    """The same interface by LAPACK's Bunch-Kaufman (scipy.linalg.ldl): exact inertia from
    D's 1x1 and 2x2 blocks; dense, for small matrices and where MUMPS is missing."""

    def __init__(self, A):
        A = sps.csr_matrix(A)
        Ad = A.toarray()
        Ad = np.triu(Ad) + np.triu(Ad, 1).T
        self.n = Ad.shape[0]
        self._lu = sla.lu_factor(Ad) if self.n else None
        _, D, _ = sla.ldl(Ad, lower=False)
        ev = np.linalg.eigvalsh(D) if self.n else np.zeros(0)  # block diagonal: exact signs
        tol = self.n * np.finfo(float).eps * max(np.abs(Ad).max(initial=0.0), 1e-300)
        self.null = int(np.sum(np.abs(ev) <= tol))
        self.negative = int(np.sum(ev < -tol))

    def solve(self, b) -> np.ndarray:
        return sla.lu_solve(self._lu, np.asarray(b, float))

    def free(self):
        pass


#: below this order the dense factorisation is as fast as MUMPS' set-up
DENSE_MAX = 400


def factorise(A):
    """MumpsLDL of a symmetric sparse matrix, or DenseLDL when it is small or MUMPS is
    not available."""
    if A.shape[0] > DENSE_MAX and mumps_library() is not None:
        return MumpsLDL(A)
    return DenseLDL(A)
