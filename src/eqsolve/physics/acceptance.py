"""When a solved state may be reported converged: the solver's word is not enough.

accept_state(record, weight_N, length_m) -> (converged, failure) is true only when

1. the solver said so (record["converged"] is true);
2. every reported number is a finite number: heel_deg, righting_moment_Nm, gz_m,
   trim_deg, cg_height_m, potential_J and the three entries of cg_world_m (a null
   righting moment is a state the solver did not reach, whatever it says);
3. the independent residuals (eqsolve.physics.residuals, from the state's final
   geometry, not from the method's own equations) are finite and small:
       |residuals.vertical_force_N| <= FORCE_RTOL  x W
       |residuals.trim_moment_Nm|   <= MOMENT_RTOL x W x L
   W the total weight (N), L the hull's length (m, reference_length).

FORCE_RTOL and MOMENT_RTOL are 1e-2. The independent residuals measure a state
against the exact clipped volumes of its final meshes, so besides the solver's
stopping error they hold the difference between a method's own discretisation of
the water load and that exact one. Measured: drainage and nlp below 3e-9 W on the
test problems and the bundled model; relax, whose nodal water load differs most,
1.7e-3 W on tests/data/plate_on_cylinder_bag.toml at 10 deg (its own stopping test,
1e-4 W on its own forces, passed). 1e-2 leaves a margin of 6 over that, so a state a
method has really solved passes, while a "solution" that balances nothing (4e269 N
on a 5.5 kN weight, a NaN) never does. docs/robustness.md states the rule. Pure: no
solver, no printing.
"""

from __future__ import annotations

import math

import numpy as np

FORCE_RTOL = 1e-2  # of the weight
MOMENT_RTOL = 1e-2  # of weight x hull length
REPORTED = ("heel_deg", "righting_moment_Nm", "gz_m", "trim_deg", "cg_height_m", "potential_J")
REPORTED_VECTORS = ("cg_world_m",)
RESIDUALS = ("vertical_force_N", "trim_moment_Nm")


def _finite(v) -> bool:
    if hasattr(v, "item") and getattr(v, "shape", None) == ():
        v = v.item()  # a numpy scalar
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def accept_state(record, weight_N, length_m, *, force_rtol=FORCE_RTOL,
                 moment_rtol=MOMENT_RTOL) -> tuple:  # fmt: skip
    """(converged, failure): whether `record` may be reported converged, and why not.

    record   : a state record (mapping) as the methods produce it
    weight_N : the total weight W > 0, N
    length_m : the hull's reference length L > 0, m (reference_length)
    Returns (True, None), or (False, a one-line reason). A state the solver did not
    claim keeps its own failure text (or "the solver did not converge").
    """
    if not (_finite(weight_N) and weight_N > 0.0):
        raise ValueError(f"weight_N must be a finite number > 0, got {weight_N!r}")
    if not (_finite(length_m) and length_m > 0.0):
        raise ValueError(f"length_m must be a finite number > 0, got {length_m!r}")
    if not record.get("converged"):
        return False, record.get("failure") or "the solver did not converge"
    for key in REPORTED:
        if not _finite(record.get(key)):
            return False, f"the solver reported convergence but {key} is {_show(record.get(key))}"
    for key in REPORTED_VECTORS:
        v = record.get(key)
        if hasattr(v, "tolist"):  # a numpy vector, as a solver may hand it
            v = v.tolist()
        if not (isinstance(v, (list, tuple)) and len(v) == 3 and all(_finite(c) for c in v)):
            return False, f"the solver reported convergence but {key} is {_show(v)}"
    residuals = record.get("residuals") or {}
    limits = {"vertical_force_N": (force_rtol * weight_N, "N", f"{force_rtol:g} W"),
              "trim_moment_Nm": (moment_rtol * weight_N * length_m, "N m",
                                 f"{moment_rtol:g} W L")}  # fmt: skip
    for key in RESIDUALS:
        r = residuals.get(key)
        if not _finite(r):
            return False, f"the residual {key} of the final geometry is {_show(r)}"
        limit, unit, rule = limits[key]
        if not abs(r) <= limit:
            return False, (
                f"the residual {key} of the final geometry is {r:.3g} {unit}, more than "
                f"{rule} = {limit:.3g} {unit}: the state does not balance"
            )
    return True, None


def apply_acceptance(record, weight_N, length_m, **tolerances) -> dict:
    """A copy of `record` with `converged` and `failure` set by accept_state.

    A state that is not accepted also gets null in every reported number (REPORTED,
    REPORTED_VECTORS): a value the solver did not reach is not reported. Its
    residuals stay, as the evidence.
    """
    ok, why = accept_state(record, weight_N, length_m, **tolerances)
    out = dict(record)
    out["converged"] = ok
    if ok:
        return out
    out["failure"] = why
    for key in REPORTED:
        if key == "heel_deg":  # an imposed heel is the input: it stays when finite
            out[key] = out.get(key) if _finite(out.get(key)) else None
        else:
            out[key] = None
    for key in REPORTED_VECTORS:
        out[key] = None
    return out


def reference_length(vertices) -> float:
    """L for the moment tolerance: the hull's extent along body x (m), from its mesh
    vertices (n, 3); the largest extent if that is 0 (a hull with no length)."""
    v = np.asarray(vertices, float).reshape(-1, 3)
    extent = v.max(axis=0) - v.min(axis=0)
    length = float(extent[0]) if extent[0] > 0 else float(extent.max())
    if not (math.isfinite(length) and length > 0.0):
        raise ValueError("the hull mesh has no extent")
    return length


def _show(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, float):
        return repr(v)
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."
