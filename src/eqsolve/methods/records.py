"""What a solver hands back for one heel state, before it is written anywhere.

StateOutcome and CurveOutcome, and strap_records: the `straps` of a state's record
(each strap a method solved, by its number in the problem file; the results document
lists every strap of the file, eqsolve.report.straps).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass
class StateOutcome:
    """One solved (or failed) heel state.

    record  : the docs/reference.md fields of this state: the methods give a typed,
              read-only eqsolve.results.ConvergedState or FailedState (heel_deg,
              righting_moment_Nm, gz_m, trim_deg, cg_height_m, cg_world_m, potential_J,
              converged, iterations, wall_s, residuals, bags, ...); a plain dict of the
              same fields is read the same way
    meshes  : equilibrium geometry in the world frame, "hull" and one entry per bag
              name, each an eqsolve.geometry.mesh.TriMesh (for --export-meshes)
    history : relax only: rows of the time history (dicts with the CSV columns)
    contact_forces : per flexible bag name with a contact model, (n, 3) N, world frame:
              the hull's force on each node (nlp: its contact multipliers; relax: its
              penalty), which the final geometry alone does not give (for the
              --export-meshes fields, physics/fields.py)
    """

    record: dict
    meshes: dict = field(default_factory=dict)
    history: Optional[list] = None
    contact_forces: dict = field(default_factory=dict)


@dataclass
class CurveOutcome:
    """A whole run of one method over the heels asked for.

    states            : StateOutcome per heel, ascending heel
    settings          : solver settings to stamp into the results (JSON-ready dict;
                        the CLI adds rigid, pressure_override_Pa, method options)
    gm0_waterplane_m  : GM0 = Z_B + I_T / V - Z_G from the upright (0 deg)
                        equilibrium's waterplane, or None when 0 deg was not solved
    timing_s          : {"build", "compile", "states", "total"} (s) of the run, set by
                        methods.registry (docs/reference.md)
    """

    states: list
    settings: dict = field(default_factory=dict)
    gm0_waterplane_m: Optional[float] = None
    timing_s: Optional[dict] = None


def strap_records(numbers, bags, anchors, ends, tensions) -> list:
    """The `straps` entries of a state's record (eqsolve.results.StrapState fields).

    numbers  : (k,) the straps' numbers in the problem file (Problem.strap_number_list)
    bags     : (k,) their bags' names
    anchors  : (k, 3) m, each strap's anchor on the body, body frame
    ends     : (k, 3) m, its other end (the attach node) at the state, body frame
    tensions : (k,) N, >= 0
    anchor_force_N is the strap's pull on the body at its anchor: the tension along the
    unit vector from the anchor toward the other end (a strap of zero length, slack by
    its law, pulls nothing).
    """
    d = np.asarray(ends, float).reshape(-1, 3) - np.asarray(anchors, float).reshape(-1, 3)
    L = np.linalg.norm(d, axis=1)
    T = np.asarray(tensions, float).reshape(-1)
    unit = np.divide(d, L[:, None], out=np.zeros_like(d), where=L[:, None] > 0)
    force = T[:, None] * unit
    return [{"index": int(n), "bag": str(b), "tension_N": float(t),
             "anchor_force_N": [float(v) + 0.0 for v in f]}  # no -0.0
            for n, b, t, f in zip(numbers, bags, T, force)]  # fmt: skip
