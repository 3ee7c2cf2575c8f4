"""What a solver hands back for one heel state, before it is written anywhere."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional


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
