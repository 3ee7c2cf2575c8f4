"""What the criteria are evaluated on: one curve's arrays, and the values derived from them.

CurveInput is narrow on purpose: the heels and GZ of the converged imposed-heel states,
the openings' freeboards at those heels, what the reserve buoyancy needs, and the values
the results already hold (`known`, by the names below) so that a verdict uses the very
number the summary reports. Only curve_from_document knows the layout of a results
document; the criterion kinds read a Curve.

    known key                           value
    equilibrium_heel_deg                deg or None
    angle_of_vanishing_stability_deg    deg or None
    gm0_m                               m or None
    gm_equilibrium_m                    m or None (the slope at the reference heel)
    max_gz                              (max GZ m, its heel deg, at the last heel) or Nones
    range_of_positive_stability_deg     {"positive" | "negative": deg or None}
    immersion_heel_positive_deg         {opening name: deg or None}
    reserve_buoyancy                    - or None
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Optional

import numpy as np

from eqsolve.report import stability
from eqsolve.report.maximum import maximum_from
from eqsolve.report.stability import HEEL_TOL_DEG


class UnknownOpening(Exception):
    """A criterion names an opening the curve's problem does not have; `where` is the
    key of the criterion at fault ("opening", "to[1]")."""

    def __init__(self, where: str, message: str):
        super().__init__(message)
        self.where = where
        self.message = message


class UnknownLever(Exception):
    """A criterion names a heeling lever neither its file nor the problem defines."""

    def __init__(self, message: str):
        super().__init__(message)
        self.where = "lever"
        self.message = message


@dataclass(frozen=True)
class CurveInput:
    """One curve (module doc).

    heels_deg, gz_m  : (n,) the converged imposed-heel states with a finite GZ, ascending,
                       one per heel
    freeboards       : {opening name: (n,) freeboard m at those heels}; an opening some
                       state has no freeboard for is left out
    opening_names    : the problem's openings, or None when the results say nothing of them
    water_density, total_mass_kg, intact_volume_m3 : the reserve buoyancy's inputs
                       (kg/m^3, kg, m^3: the intact bags' design volume), or None
    known            : the values the results already hold (module doc)
    levers           : {name: eqsolve.report.criteria.levers.RunLever}, the run's
                       heeling levers
    """

    heels_deg: np.ndarray
    gz_m: np.ndarray
    freeboards: Mapping[str, np.ndarray] = field(default_factory=dict)
    opening_names: Optional[tuple] = None
    water_density: Optional[float] = None
    total_mass_kg: Optional[float] = None
    intact_volume_m3: Optional[float] = None
    known: Mapping = field(default_factory=dict)
    levers: Mapping = field(default_factory=dict)


class Curve:
    """The values the criterion kinds read, each the known one or computed from the arrays
    with the stability summary's definitions (eqsolve.report.stability)."""

    def __init__(self, data: CurveInput):
        self.data = data
        self.heels = np.asarray(data.heels_deg, float)
        self.gz = np.asarray(data.gz_m, float)
        self.known = data.known
        self.opening_names = data.opening_names
        self.levers = dict(data.levers)

    def unknown_lever(self, name) -> UnknownLever:
        listed = ", ".join(self.levers) or "none"
        return UnknownLever(f"no heeling lever named {name!r} in the criteria file or the "
                            f"problem (levers: {listed})")

    @property
    def last_heel(self):
        return float(self.heels[-1]) if len(self.heels) else None

    def _known(self, key, compute):
        return self.known[key] if key in self.known else compute()

    def require_opening(self, name, where) -> None:
        """UnknownOpening unless `name` is one of the problem's openings (when known)."""
        if self.opening_names is not None and name not in self.opening_names:
            listed = ", ".join(n for n in self.opening_names if n) or "none"
            raise UnknownOpening(where, f"the problem has no opening named {name!r} "
                                 f"(openings: {listed})")  # fmt: skip

    def reference(self):
        """(reference heel deg, why): the equilibrium heel, or upright 0 when the heels
        asked bracket none (stability.reference_heel); (None, None) without either."""
        return stability.reference_heel(self.heels, self.gz, self.equilibrium())

    def _max_index(self):
        ref = self.reference()[0]
        if ref is None or not len(self.heels):
            return None
        pos = np.flatnonzero(self.heels >= ref - HEEL_TOL_DEG)
        return int(pos[np.argmax(self.gz[pos])]) if len(pos) else None

    def max_gz(self, start_deg="reference"):
        """(max GZ, its heel, at the end of the heels asked) over the heels from
        start_deg (default the reference heel), refined between the states
        (report.maximum), or Nones."""
        ref = self.reference()[0]
        if start_deg == "reference":
            start_deg = ref
            if "max_gz" in self.known:
                return self.known["max_gz"]
        if start_deg is None or not len(self.heels):
            return None, None, None
        value, heel, _, at_end = maximum_from(self.heels, self.gz, start_deg, HEEL_TOL_DEG)
        return value, heel, at_end

    def slope(self, at_deg):
        """dGZ/dphi (m per rad) at a heel (stability.slope_at), or None."""
        return stability.slope_at(self.heels, self.gz, at_deg)

    def vanishing(self):
        def compute():
            i = self._max_index()
            return None if i is None else stability.vanishing_angle(self.heels, self.gz, i)

        return self._known("angle_of_vanishing_stability_deg", compute)

    def gm0(self):
        return self._known("gm0_m", lambda: stability.slope_at_zero(self.heels, self.gz))

    def equilibrium(self):
        """The equilibrium heel (stability.equilibrium_heel), or None."""
        return self._known(
            "equilibrium_heel_deg", lambda: stability.equilibrium_heel(self.heels, self.gz)
        )

    def side(self, sign):
        """stability.side_summary of one side (sign +1 or -1) from the equilibrium heel, plus
        "reaches_deg": how far the heels asked go on that side while the restoring lever
        stays positive (a lower bound of the range when it does not vanish), or None."""
        e = self.equilibrium()
        if e is None or not len(self.heels):
            return None
        out = stability.side_summary(self.heels, self.gz, e, sign)
        if out is None:
            return None
        out = dict(out)
        far = float(np.max(sign * (self.heels - e)))
        positive = out["max_gz_m"] is not None and out["max_gz_m"] > 0.0
        out["reaches_deg"] = far if positive and out["range_of_positive_stability_deg"] is None \
            else None
        return out

    def range_of_positive_stability(self, side):
        """(range deg or None, how far positive stability is known to reach or None)."""
        computed = self.side(1 if side == "positive" else -1)
        reaches = None if computed is None else computed["reaches_deg"]
        ranges = self.known.get("range_of_positive_stability_deg") or {}
        if side in ranges:
            value = ranges[side]
        else:
            value = None if computed is None else computed["range_of_positive_stability_deg"]
        return value, (reaches if value is None else None)

    def freeboards(self, name):
        """(heels (n,), freeboard (n,)) of opening `name` over the converged states, or None."""
        fb = self.data.freeboards.get(name)
        if fb is None or not len(self.heels):
            return None
        return self.heels, np.asarray(fb, float)

    def immersion_positive(self, name):
        """The first heel from the equilibrium toward + where the opening's freeboard is 0.

        Returns (heel or None, known): known False when the curve cannot tell (no
        equilibrium heel, no freeboards), True when None means "beyond the heels asked".
        """
        if self.equilibrium() is None:
            return None, False
        immersions = self.known.get("immersion_heel_positive_deg") or {}
        if name in immersions:
            return immersions[name], True
        curve = self.freeboards(name)
        if curve is None:
            return None, False
        h, fb = curve
        pos, _ = stability.immersion_heels(h, fb, [True] * len(h), self.equilibrium())
        return pos, True

    def reserve_buoyancy(self):
        def compute():
            d = self.data
            if d.water_density is None or not d.total_mass_kg or d.intact_volume_m3 is None:
                return None
            return float(d.water_density * d.intact_volume_m3 / d.total_mass_kg - 1.0)

        return self._known("reserve_buoyancy", compute)


# --------------------------------------------------------------------------- a results document


def curve_from_document(document: dict) -> Curve:
    """The Curve of a results document (docs/reference.md): its converged imposed-heel
    states with a finite GZ, ascending, the first of any repeated heel (the stability
    summary's selection), and the summary's values where it has them."""
    states = _selected_states(document)
    heels = np.array([float(s["heel_deg"]) for s in states])
    return Curve(CurveInput(
        heels_deg=heels, gz_m=np.array([float(s["gz_m"]) for s in states]),
        freeboards=_freeboards(states), opening_names=_opening_names(document),
        water_density=(document.get("environment") or {}).get("water_density"),
        total_mass_kg=document.get("total_mass_kg"),
        intact_volume_m3=_intact_volume(document.get("states") or []),
        known=_known(document.get("summary") or {}),
    ))  # fmt: skip


def _selected_states(document):
    """The imposed-heel states the curve is made of; a free-heel run's converged state
    alone when it has no other (its heel is the equilibrium, its freeboards those)."""
    kept = _curve_states(document)
    if kept:
        return kept
    free = [s for s in document.get("states") or [] if s.get("heel_free")
            and s.get("converged") and s.get("heel_deg") is not None
            and s.get("gz_m") is not None]  # fmt: skip
    return free[:1]


def _curve_states(document):
    kept = []
    for s in document.get("states") or []:
        h, g = s.get("heel_deg"), s.get("gz_m")
        if s.get("heel_free") or not s.get("converged") or h is None or g is None:
            continue
        if math.isfinite(float(h)) and math.isfinite(float(g)):
            kept.append(s)
    kept.sort(key=lambda s: float(s["heel_deg"]))
    out = []
    for s in kept:
        if not out or float(s["heel_deg"]) - float(out[-1]["heel_deg"]) > HEEL_TOL_DEG:
            out.append(s)
    return out


def _freeboards(states) -> dict:
    """{opening name: freeboards over `states`} for the openings every state has one of."""
    names = {o.get("name") for s in states for o in s.get("openings") or []}
    out = {}
    for name in names:
        fb = []
        for s in states:
            rec = next((o for o in s.get("openings") or [] if o.get("name") == name), None)
            if rec is None or rec.get("freeboard_m") is None:
                break
            fb.append(float(rec["freeboard_m"]))
        else:
            out[name] = np.array(fb)
    return out


def _opening_names(document):
    """Names of the problem's openings, or None when the document says nothing of them."""
    summ = document.get("summary") or {}
    if isinstance(summ.get("openings"), list):
        return tuple(o.get("name") for o in summ["openings"])
    for s in document.get("states") or []:
        if isinstance(s.get("openings"), list):
            return tuple(o.get("name") for o in s["openings"])
    return None


def _intact_volume(states):
    """The design volume of the intact bags of the first state, or None."""
    if not states:
        return None
    volume = 0.0
    for b in states[0].get("bags") or []:
        if b.get("failed"):
            continue
        if b.get("design_volume_m3") is None:
            return None
        volume += float(b["design_volume_m3"])
    return volume


def _known(summ) -> dict:
    out = {k: summ[k] for k in ("equilibrium_heel_deg", "angle_of_vanishing_stability_deg",
                                "gm0_m", "gm_equilibrium_m", "reserve_buoyancy")
           if k in summ}  # fmt: skip
    if "angle_of_max_gz_deg" in summ and "max_gz_m" in summ:
        out["max_gz"] = (summ["max_gz_m"], summ["angle_of_max_gz_deg"],
                         summ.get("max_gz_at_end_of_range"))  # fmt: skip
    sides = summ.get("sides")
    if isinstance(sides, dict):
        out["range_of_positive_stability_deg"] = {
            side: None if rec is None else rec.get("range_of_positive_stability_deg")
            for side, rec in sides.items()
        }  # fmt: skip
    immersions = {}
    for o in summ.get("openings") or []:
        if "immersion_heel_positive_deg" in o:
            immersions.setdefault(o.get("name"), o["immersion_heel_positive_deg"])
    if immersions:
        out["immersion_heel_positive_deg"] = immersions
    return out
