"""What a solver hands back for one heel state, before it is written anywhere."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional


@dataclass
class StateOutcome:
    """One solved (or failed) heel state.

    record  : the CONTRACT section 4 fields of this state (JSON-ready dict:
              heel_deg, righting_moment_Nm, gz_m, trim_deg, cg_height_m, cg_world_m,
              potential_J, converged, iterations, wall_s, residuals, bags, ...)
    meshes  : equilibrium geometry in the world frame, "hull" and one entry per bag
              name, each an eqsolve.geometry.mesh.TriMesh (for --export-meshes)
    history : relax only: rows of the time history (dicts with the CSV columns)
    """

    record: dict
    meshes: dict = field(default_factory=dict)
    history: Optional[list] = None
