"""Heeling levers of a run: the criteria's and the problem's levers made numbers, and
what they do on the curve (the summary's heeling_levers).

    run_levers(specs, document, problem=None) -> {name: RunLever}
    lever_summary(run_levers, curve) -> [{"name", "kind", "first_intercept_deg", ...}]
    hull_lateral_projection(problem, document) -> (area m^2, height m) or None
    joined_specs(criteria, problem) -> (LeverSpec, ...)

A lever is a heeling moment over W, W the weight of the run (the document's weight_N).
A "hull" area or arm (eqsolve.model.levers) is the hull's lateral projection above the
upright waterline and the height of its centroid above that waterline:

    the pose     the converged imposed-heel state nearest heel 0 (the upright state when
                 0 was asked; the free-heel state of a --heel free run), taken at heel 0
                 with its trim and CG height, so that the waterline is the world z = 0
    projection   onto the body's x-z plane (at heel 0 the world x-z plane, turned by the
                 trim within it): half the sum over the hull's triangles of their
                 projected area above z = 0, each clipped at the waterline. A closed hull
                 covers each projected point twice (its port and starboard skins), so
                 this is the projected area of any hull that a transverse line meets at
                 most twice, and an upper bound otherwise
    height       the area-weighted mean world z of the clipped projections: the
                 centroid's height above the waterline

Z of IS Code 2.3 is measured from the centroid of the windage area down to the centre of
the underwater lateral area, "or approximately half the draught". The "hull" arm here
stops at the waterline: add half the draught (give lever_arm_m as a number) to follow
the code to the letter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from eqsolve.model.levers import HeelingLever, LeverSpec, lever_definition, lever_from_definition
from eqsolve.report import levers as L
from eqsolve.report.stability import HEEL_TOL_DEG

NO_HULL = ("needs the hull (area or arm \"hull\"): the results alone carry no hull; "
           "evaluate with the problem")  # fmt: skip
NO_UPRIGHT = "needs the hull's upright waterline: no converged state to take it from"


@dataclass(frozen=True)
class RunLever:
    """A lever of this run: its spec, its definition in numbers (None when it cannot be
    made, `reason` says why) and the HeelingLever."""

    spec: LeverSpec
    definition: Optional[dict]
    lever: Optional[HeelingLever]
    reason: Optional[str] = None


def joined_specs(criteria, problem=None) -> tuple:
    """The criteria file's levers and the problem's; a problem lever replaces the
    criteria's of the same name (the problem knows its own aircraft)."""
    own = {s.name: s for s in getattr(problem, "heeling_levers", ()) or ()}
    out = [own.pop(s.name, s) for s in getattr(criteria, "levers", ()) or ()]
    return tuple(out) + tuple(own.values())


def _upright_pose(document):
    """(trim deg, cg height m) of the state the waterline is taken from, or None."""
    states = [s for s in document.get("states") or [] if s.get("converged")
              and s.get("heel_deg") is not None and s.get("cg_height_m") is not None]
    if not states:
        return None
    s = min(states, key=lambda s: (bool(s.get("heel_free")), abs(float(s["heel_deg"]))))
    return float(s.get("trim_deg") or 0.0), float(s["cg_height_m"])


def _clip_area(P):
    """(area, area * mean z) of the 2D polygon P (k, 2) (x, z) clipped to z >= 0."""
    out = []
    n = len(P)
    for i in range(n):
        a, b = P[i], P[(i + 1) % n]
        if a[1] >= 0.0:
            out.append(a)
        if (a[1] >= 0.0) != (b[1] >= 0.0):
            t = a[1] / (a[1] - b[1])
            out.append(a + t * (b - a))
    if len(out) < 3:
        return 0.0, 0.0
    Q = np.array(out)
    x, z = Q[:, 0], Q[:, 1]
    xn, zn = np.roll(x, -1), np.roll(z, -1)
    cross = x * zn - xn * z
    area = 0.5 * cross.sum()
    cz = (z + zn) @ cross / 6.0  # area * centroid z, signed like area
    return abs(area), (cz if area >= 0 else -cz)


def hull_lateral_projection(problem, document):
    """(area m^2, centroid height above the waterline m) of the hull (module doc), or
    None without a converged state."""
    from eqsolve.geometry import hull_mesh
    from eqsolve.physics.pose import body_to_world

    pose = _upright_pose(document)
    if pose is None:
        return None
    trim, h = pose
    mesh = hull_mesh(problem.body.hull)
    X = body_to_world(mesh.vertices, 0.0, math.radians(trim), h,
                      problem.body.center_of_gravity)  # fmt: skip
    tri = X[np.asarray(mesh.faces)][:, :, [0, 2]]  # (m, 3, 2): world x, z
    above = (tri[:, :, 1] >= 0.0).sum(axis=1)
    total = moment = 0.0
    whole = tri[above == 3]
    if len(whole):
        x, z = whole[:, :, 0], whole[:, :, 1]
        a = 0.5 * np.abs((x[:, 1] - x[:, 0]) * (z[:, 2] - z[:, 0])
                         - (x[:, 2] - x[:, 0]) * (z[:, 1] - z[:, 0]))
        total += a.sum()
        moment += (a * z.mean(axis=1)).sum()
    for P in tri[(above > 0) & (above < 3)]:
        a, m = _clip_area(P)
        total += a
        moment += m
    if total <= 0.0:
        return 0.0, 0.0
    return 0.5 * total, moment / total


def run_levers(specs, document, problem=None) -> dict:
    """{name: RunLever} of these specs in this run (module doc)."""
    weight = document.get("weight_N")
    hull, hull_reason = None, None
    if any(s.needs_hull for s in specs):
        if problem is None:
            hull_reason = NO_HULL
        else:
            hull = hull_lateral_projection(problem, document)
            hull_reason = NO_UPRIGHT if hull is None else None
    out = {}
    for s in specs:
        if not weight:
            out[s.name] = RunLever(s, None, None, "the results give no weight_N")
            continue
        d = lever_definition(s, weight, hull)
        if d is None:
            out[s.name] = RunLever(s, None, None, hull_reason)
        else:
            out[s.name] = RunLever(s, d, lever_from_definition(s.name, s.kind, d))
    return out


# --------------------------------------------------------------------------- on the curve


def first_opening_immersion(curve):
    """The first heel toward + at which one of the problem's openings immerses, or None."""
    heels = []
    for name in curve.opening_names or ():
        v, _ = curve.immersion_positive(name)
        if v is not None:
            heels.append(float(v))
    return min(heels) if heels else None


def lever_answer(run_lever: RunLever, curve) -> dict:
    """One entry of the summary's heeling_levers (docs/criteria.md, "heeling levers")."""
    out = {"name": run_lever.spec.name, "kind": run_lever.spec.kind,
           "first_intercept_deg": None, "second_intercept_deg": None,
           "residual_area_m_rad": None, "residual_area_to_deg": None,
           "lever_at_first_intercept_m": None, "reason": run_lever.reason,
           "definition": run_lever.definition}  # fmt: skip
    lever = run_lever.lever
    if lever is None:
        return out
    h, g = curve.heels, curve.gz
    ref = curve.reference()[0]
    if ref is None or len(h) < 2:
        out["reason"] = "the curve has no reference heel (equilibrium) to measure from"
        return out
    phi1 = L.first_intercept(h, g, lever, ref)
    if phi1 is None:
        out["reason"] = ("GZ stays below the lever over the heels asked: no static heel "
                         "under it within them")  # fmt: skip
        return out
    phi2 = L.second_intercept(h, g, lever, phi1)
    flood = first_opening_immersion(curve)
    ends = [v for v in (phi2, flood) if v is not None and v >= phi1 - HEEL_TOL_DEG]
    out["first_intercept_deg"] = phi1
    out["second_intercept_deg"] = phi2
    out["lever_at_first_intercept_m"] = float(lever(phi1))
    if ends:
        end = min(ends)
        out["residual_area_to_deg"] = end
        out["residual_area_m_rad"] = L.area_between(h, g, lever, phi1, end)
    else:
        out["reason"] = ("GZ stays above the lever up to the last heel asked: the second "
                         "intercept, where the residual area ends, lies beyond")  # fmt: skip
    return out


def lever_summary(levers: dict, curve) -> list:
    return [lever_answer(r, curve) for r in levers.values()]
