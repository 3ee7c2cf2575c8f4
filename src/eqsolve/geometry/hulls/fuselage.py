"""Hull kind "fuselage": the parametric fuselage of the bundled helicopter model.

A 1:5 AC313 reconstruction; the keys of its [body.hull] table are `mesh_size`
and the fields of FuselageParams.

The fuselage is one smooth implicit function phi(x, y, z) (body frame: origin
at the nose, x aft, y starboard, z up; m): the smooth union (smin, blend
`union_blend`) of five convex parts (six with the optional tip fence), each
the smooth intersection (smax) of planes, cones or boxes, mirrored about y = 0
through a smoothed |y|:

  body     boat-like hull and cabin: V bottom (deadrise), sides that lean in
           (wider at the keel than at the roof), a small flat nose face with
           the raked bow below it and the windscreen above, tapered in plan
           at the nose and the tail,
           keel swept up aft, roof dropping aft into the boom
  boom     tail boom, a cone frustum with flat ends
  fairing  engine / rotor-pylon fairing on the roof (sets the overall height)
  nacelle  front nacelles on the fuselage sides, a fairing whose underside
           slopes down outboard: the front bags sit in the pocket between
           that underside and the fuselage side
  wing     stub wings (sponsons) aft of the cabin floor: the rear bags hang
           below and outboard of their tips (the wing tips set the span)
  fence    optional (tip_fence = 1; on in the bundled model): a
           plate under each wing tip, its outboard face optionally a concave
           cradle that the rear bag rests in

The same code builds the numpy function (meshing) and the CasADi SX
expression (contact constraints), so mesh and implicit agree. Every field of
FuselageParams is a float in m (angles in degrees) with the bundled
reconstruction as default; docs/model.md gives the reason for each value.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from dataclasses import dataclass

import numpy as np

from eqsolve.geometry.kinds import HullKind, ParameterError
from eqsolve.geometry.marching import contour, refine_chordal
from eqsolve.geometry.mesh import TriMesh
from eqsolve.geometry.primitives import positive
from eqsolve.geometry.sdf import NUMPY, smax, smax_all, smin_all, smooth_abs


@dataclass(frozen=True)
class FuselageParams:
    """Dimensions of the fuselage, m (angles in degrees). Defaults: the bundled model."""

    # body: boat hull and cabin
    keel_z: float = -0.081  # lowest point of the keel
    roof_z: float = 0.34  # cabin roof
    keel_half_width: float = 0.20  # half-width of the side planes at keel height
    roof_half_width: float = 0.14  # half-width of the side planes at roof height
    deadrise_deg: float = 8.0  # V-bottom angle from the horizontal
    nose_x: float = 0.0  # the flat nose face (forward-most plane of the model)
    nose_z: float = 0.0  # centre height of the nose face
    nose_face_half_height: float = 0.05  # the bow rake and the windscreen end there
    nose_half_width: float = 0.07  # plan half-width at nose_x
    forefoot_x: float = 0.50  # the keel starts rising towards the nose here
    windscreen_x: float = 0.45  # the roof starts dropping towards the nose here
    nose_taper_x: float = 0.65  # full width reached here (plan view)
    upsweep_x: float = 1.95  # the keel starts sweeping up towards the tail here
    upsweep_deg: float = 17.0  # angle of the swept-up aft bottom
    aft_taper_x: float = 1.95  # the plan starts narrowing towards the tail here
    body_aft_x: float = 2.55  # aft end of the cabin body
    body_aft_half_width: float = 0.11  # plan half-width at body_aft_x
    roof_drop_x: float = 2.05  # the roof starts dropping towards the boom here
    roof_aft_z: float = 0.30  # roof height at body_aft_x
    body_blend: float = 0.06  # blend width of the body's edges (bilge, chines, nose)
    centerline_blend: float = 0.02  # smoothing of |y| at the centre plane
    # tail boom (cone frustum)
    boom_x0: float = 2.25
    boom_x1: float = 3.74  # aft end of the model
    boom_axis_z: float = 0.22
    boom_radius_fwd: float = 0.10
    boom_radius_aft: float = 0.05
    boom_blend: float = 0.02
    # engine / rotor-pylon fairing on the roof
    fairing_x0: float = 0.80
    fairing_x1: float = 1.90
    fairing_half_width: float = 0.13
    fairing_top_z: float = 0.48  # top of the model: overall height = fairing_top_z - keel_z
    fairing_blend: float = 0.04
    # front nacelles (port and starboard)
    nacelle_x0: float = 0.32
    nacelle_x1: float = 0.92
    nacelle_half_span: float = 0.44  # outboard face, |y|
    nacelle_inner_half_span: float = 0.10  # inboard face, |y| (inside the body)
    nacelle_underside_z: float = 0.16  # underside height at |y| = nacelle_underside_y
    nacelle_underside_y: float = 0.34
    nacelle_underside_slope_deg: float = 8.0  # underside slopes down outboard
    nacelle_top_z: float = 0.24
    nacelle_blend: float = 0.03
    # stub wings / sponsons (port and starboard)
    wing_x0: float = 1.65
    wing_x1: float = 2.15
    wing_tip_half_span: float = 0.46  # wing tip |y|: overall span = 2 x this
    wing_bottom_z: float = 0.12
    wing_top_z: float = 0.20
    wing_blend: float = 0.03
    # Off by default (tip_fence = 0: the fuselage is unchanged). A plate under each wing
    # tip, inboard of the rear bag: a face for the bag to rest on and hold-down anchors
    # below its axis (docs/model.md section 3, the candidate layout).
    # stub-wing tip fence (optional)
    tip_fence: float = 0.0  # 1: the fence is part of the fuselage; 0: no fence
    tip_fence_outer_y: float = 0.46  # outboard face, |y| (the face the rear bag meets)
    tip_fence_thickness: float = 0.06  # in y: inboard face at outer_y - thickness
    tip_fence_bottom_z: float = -0.06  # lower edge of the fence
    tip_fence_top_z: float = 0.16  # upper edge (inside the wing when above wing_bottom_z)
    tip_fence_x0: float = 1.65  # fore and aft ends (the wing's chord by default)
    tip_fence_x1: float = 2.15
    tip_fence_blend: float = 0.02  # edge rounding
    # A cylinder (axis along x) cut out of the fence makes its outboard face a concave
    # cradle round the rear bag.
    # tip fence cradle (optional)
    tip_fence_cut_radius: float = 0.0  # 0: no cut (flat face)
    tip_fence_cut_y: float = 0.6  # |y| of the cut's axis
    tip_fence_cut_z: float = 0.0  # z of the cut's axis
    # fillets where the parts meet
    union_blend: float = 0.03

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"{f.name} must be a finite number, got {v!r}")
        positive = [
            "keel_half_width", "roof_half_width", "nose_half_width", "nose_face_half_height",
            "body_aft_half_width",
            "boom_radius_fwd", "boom_radius_aft", "fairing_half_width", "nacelle_half_span",
            "wing_tip_half_span", "body_blend", "centerline_blend", "boom_blend",
            "fairing_blend", "nacelle_blend", "wing_blend", "union_blend",
            "tip_fence_thickness", "tip_fence_blend",
        ]  # fmt: skip
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        order = [
            ("keel_z", "roof_z"),
            ("nose_x", "forefoot_x"), ("nose_x", "windscreen_x"), ("nose_x", "nose_taper_x"),
            ("upsweep_x", "body_aft_x"), ("aft_taper_x", "body_aft_x"),
            ("roof_drop_x", "body_aft_x"), ("boom_x0", "boom_x1"), ("fairing_x0", "fairing_x1"),
            ("roof_z", "fairing_top_z"), ("nacelle_x0", "nacelle_x1"),
            ("nacelle_inner_half_span", "nacelle_half_span"),
            ("nacelle_underside_z", "nacelle_top_z"), ("wing_x0", "wing_x1"),
            ("wing_bottom_z", "wing_top_z"), ("roof_half_width", "keel_half_width"),
            ("tip_fence_x0", "tip_fence_x1"), ("tip_fence_bottom_z", "tip_fence_top_z"),
        ]  # fmt: skip
        for a, b in order:
            if not getattr(self, a) < getattr(self, b):
                raise ValueError(f"{a} ({getattr(self, a)!r}) must be < {b} ({getattr(self, b)!r})")
        if not self.keel_z < self.nose_z - self.nose_face_half_height:
            raise ValueError("nose_z - nose_face_half_height must be > keel_z (nose face above the keel)")
        if not self.nose_z + self.nose_face_half_height < self.roof_z:
            raise ValueError("nose_z + nose_face_half_height must be < roof_z (nose face below the roof)")
        if not 0 <= self.deadrise_deg < 45 or not 0 < self.upsweep_deg < 80:
            raise ValueError("deadrise_deg must be in [0, 45) and upsweep_deg in (0, 80)")
        if self.tip_fence not in (0, 1):
            raise ValueError(f"tip_fence must be 0 (no fence) or 1, got {self.tip_fence!r}")
        if self.tip_fence_cut_radius < 0:
            raise ValueError("tip_fence_cut_radius must be >= 0 (0: a flat fence face)")
        if not -45 < self.nacelle_underside_slope_deg < 45:
            raise ValueError("nacelle_underside_slope_deg must be in (-45, 45)")
        if not self.boom_radius_aft <= self.boom_radius_fwd:
            raise ValueError("boom_radius_aft must be <= boom_radius_fwd")
        # nose_x is the forward-most plane of the model and boom_x1 its aft end: every
        # part lies between them (a part beyond them is a typo, and would leave the
        # meshing box).
        starts = ["boom_x0", "fairing_x0", "nacelle_x0", "wing_x0"]
        ends = ["body_aft_x", "fairing_x1", "nacelle_x1", "wing_x1"]
        if self.tip_fence:
            starts.append("tip_fence_x0")
            ends.append("tip_fence_x1")
        for name in starts:
            if not self.nose_x <= getattr(self, name):
                raise ValueError(
                    f"{name} ({getattr(self, name)!r}) must be >= nose_x ({self.nose_x!r}): "
                    "nose_x is the forward-most plane of the fuselage"
                )
        for name in ends:
            if not getattr(self, name) <= self.boom_x1:
                raise ValueError(
                    f"{name} ({getattr(self, name)!r}) must be <= boom_x1 ({self.boom_x1!r}): "
                    "boom_x1 is the aft end of the fuselage"
                )

    def smallest_feature(self):
        """(m, what): the thinnest part the mesh must resolve (the not-coarser rule)."""
        sizes = [
            (self.boom_radius_aft, "the tail boom's aft radius boom_radius_aft"),
            (self.wing_top_z - self.wing_bottom_z, "the wing thickness wing_top_z - wing_bottom_z"),
            (self.nacelle_top_z - self.nacelle_underside_z,
             "the nacelle thickness nacelle_top_z - nacelle_underside_z"),
        ]  # fmt: skip
        if self.tip_fence:
            sizes.append((self.tip_fence_thickness, "the tip fence thickness tip_fence_thickness"))
        return min(sizes)

    def bounds(self):
        """A box (lo, hi), m, that contains the fuselage with a margin.

        Every part's own extent counts (the parts of the bundled model all lie
        within the keel, the fairing top, the nose, the boom end and the wing tips,
        but other parameters may place a part beyond them).
        """
        span = max(
            self.wing_tip_half_span, self.nacelle_half_span, self.keel_half_width,
            self.roof_half_width, self.fairing_half_width, self.boom_radius_fwd,
        )  # fmt: skip
        if self.tip_fence:
            span = max(span, self.tip_fence_outer_y)
        slope = math.tan(math.radians(self.nacelle_underside_slope_deg))
        nacelle_low = self.nacelle_underside_z - max(
            0.0, (self.nacelle_half_span - self.nacelle_underside_y) * slope
        )
        zlo = min(
            self.keel_z, self.wing_bottom_z, nacelle_low, self.boom_axis_z - self.boom_radius_fwd
        )
        zhi = max(
            self.fairing_top_z, self.roof_z, self.wing_top_z, self.nacelle_top_z,
            self.boom_axis_z + self.boom_radius_fwd,
        )  # fmt: skip
        if self.tip_fence:
            zlo, zhi = min(zlo, self.tip_fence_bottom_z), max(zhi, self.tip_fence_top_z)
        xlo = min(self.nose_x, 0.0, self.boom_x0, self.fairing_x0, self.nacelle_x0, self.wing_x0)
        xhi = max(self.boom_x1, self.body_aft_x, self.fairing_x1, self.nacelle_x1, self.wing_x1)
        lo = (xlo - 0.05, -span - 0.05, zlo - 0.05)
        hi = (xhi + 0.05, span + 0.05, zhi + 0.05)
        return lo, hi

    def grid_shape(self, h):
        """The number of nodes along x, y, z of the meshing grid at edge h (floats)."""
        lo, hi = self.bounds()
        return tuple(max(2.0, _fceil((b - a + 2 * h) / h) + 1.0) for a, b in zip(lo, hi))


def _fceil(x):
    return float(math.ceil(x)) if x < 1e15 else float(x)


def _line(p1, p2, inside):
    """Plane through two points of a 2-D section, as (a, b, c): a u + b v - c,
    unit normal, negative at `inside`."""
    (u1, v1), (u2, v2) = p1, p2
    tu, tv = u2 - u1, v2 - v1
    n = math.hypot(tu, tv)
    a, b = tv / n, -tu / n
    c = a * u1 + b * v1
    if a * inside[0] + b * inside[1] - c > 0:
        a, b, c = -a, -b, -c
    return a, b, c


def _body(x, ay, z, P, B):
    k = P.body_blend
    H = P.roof_z - P.keel_z
    lean = (P.keel_half_width - P.roof_half_width) / H
    cl, sl = 1.0 / math.hypot(1.0, lean), lean / math.hypot(1.0, lean)
    side = (ay - P.keel_half_width) * cl + (z - P.keel_z) * sl
    dr = math.radians(P.deadrise_deg)
    bottom = ay * math.sin(dr) - (z - P.keel_z) * math.cos(dr)
    roof = z - P.roof_z
    mid = (0.5 * (P.forefoot_x + P.upsweep_x), 0.5 * (P.keel_z + P.roof_z))
    zlo, zhi = P.nose_z - P.nose_face_half_height, P.nose_z + P.nose_face_half_height
    a, b, c = _line((P.nose_x, zlo), (P.forefoot_x, P.keel_z), mid)
    rake = a * x + b * z - c
    a, b, c = _line((P.nose_x, zhi), (P.windscreen_x, P.roof_z), mid)
    windscreen = a * x + b * z - c
    nose = P.nose_x - x
    a, b, c = _line((P.nose_x, P.nose_half_width), (P.nose_taper_x, P.keel_half_width), (1.0, 0))
    plan_nose = a * x + b * ay - c
    e = math.radians(P.upsweep_deg)
    upsweep = (x - P.upsweep_x) * math.sin(e) - (z - P.keel_z) * math.cos(e)
    a, b, c = _line(
        (P.aft_taper_x, P.keel_half_width), (P.body_aft_x, P.body_aft_half_width), (1.0, 0.0)
    )
    plan_aft = a * x + b * ay - c
    a, b, c = _line((P.roof_drop_x, P.roof_z), (P.body_aft_x, P.roof_aft_z), mid)
    roof_aft = a * x + b * z - c
    aft = x - P.body_aft_x
    terms = [
        bottom, side, roof, nose, rake, windscreen, plan_nose, upsweep, plan_aft, roof_aft, aft
    ]  # fmt: skip
    return smax_all(terms, k, B)


def _boom(x, y, z, P, B):
    k = P.boom_blend
    L = P.boom_x1 - P.boom_x0
    s = (P.boom_radius_fwd - P.boom_radius_aft) / L
    rho = B.sqrt(y * y + (z - P.boom_axis_z) ** 2 + 1e-18)
    r = P.boom_radius_fwd - s * (x - P.boom_x0)
    radial = (rho - r) / math.hypot(1.0, s)
    return smax(smax(radial, x - P.boom_x1, k, B), P.boom_x0 - x, k, B)


def _box(x, ay, z, x0, x1, y1, z0, z1, k, B):
    return smax_all([ay - y1, x0 - x, x - x1, z0 - z, z - z1], k, B)


def _nacelle(x, ay, z, P, B):
    k = P.nacelle_blend
    sg = math.radians(P.nacelle_underside_slope_deg)
    under = -(ay - P.nacelle_underside_y) * math.sin(sg) - (z - P.nacelle_underside_z) * math.cos(
        sg
    )
    terms = [
        under, z - P.nacelle_top_z, P.nacelle_x0 - x, x - P.nacelle_x1,
        ay - P.nacelle_half_span, P.nacelle_inner_half_span - ay,
    ]  # fmt: skip
    return smax_all(terms, k, B)


def fuselage_phi(p, P: FuselageParams, B=NUMPY):
    """phi at p = (x, y, z) (numpy arrays or SX), m; negative inside."""
    x, y, z = p
    ay = smooth_abs(y, P.centerline_blend, B)
    parts = [
        _body(x, ay, z, P, B),
        _boom(x, y, z, P, B),
        _box(
            x, ay, z, P.fairing_x0, P.fairing_x1, P.fairing_half_width,
            P.roof_z - 0.1, P.fairing_top_z, P.fairing_blend, B,
        ),  # fmt: skip
        _nacelle(x, ay, z, P, B),
        _box(
            x, ay, z, P.wing_x0, P.wing_x1, P.wing_tip_half_span,
            P.wing_bottom_z, P.wing_top_z, P.wing_blend, B,
        ),  # fmt: skip
    ]
    if P.tip_fence:
        # a box from the fence's lower edge up to tip_fence_top_z (into the wing)
        zt = P.tip_fence_top_z
        terms = [
            ay - P.tip_fence_outer_y, P.tip_fence_outer_y - P.tip_fence_thickness - ay,
            P.tip_fence_x0 - x, x - P.tip_fence_x1, P.tip_fence_bottom_z - z, z - zt,
        ]  # fmt: skip
        if P.tip_fence_cut_radius > 0:
            rho = B.sqrt((ay - P.tip_fence_cut_y) ** 2 + (z - P.tip_fence_cut_z) ** 2 + 1e-18)
            terms.append(P.tip_fence_cut_radius - rho)
        parts.append(smax_all(terms, P.tip_fence_blend, B))
    return smin_all(parts, P.union_blend, B)


def fuselage_phi_numpy(points, P: FuselageParams) -> np.ndarray:
    """phi at points (n, 3), m -> (n,), m."""
    pts = np.asarray(points, float).reshape(-1, 3)
    return np.asarray(fuselage_phi((pts[:, 0], pts[:, 1], pts[:, 2]), P, NUMPY), float)


def fuselage_mesh(P: FuselageParams, h: float, chordal_tolerance=None) -> TriMesh:
    """Closed outward mesh of the fuselage's zero set, edge ~ h (m); with a
    chordal_tolerance (m), edges bisected until no facet departs from the surface by
    more (marching.refine_chordal): the blends then get the short edges their
    curvature needs and the flat sides keep h.

    Meshing is deterministic, so the last few results are cached (by the
    frozen parameters, h and the tolerance); each call returns fresh copies of the arrays.
    """
    tol = None if chordal_tolerance is None else float(chordal_tolerance)
    m = _fuselage_mesh_cached(P, float(h), tol)
    return TriMesh(m.vertices.copy(), m.faces.copy())


# Bisection stops at edges this fraction of h: at a crease sharper than the blends
# resolve, no split removes the sagitta, and the work must stay bounded.
CHORDAL_MIN_EDGE_FRACTION = 1.0 / 32.0


@functools.lru_cache(maxsize=4)
def _fuselage_mesh_cached(P: FuselageParams, h: float, tol) -> TriMesh:
    lo, hi = P.bounds()
    fn = lambda q: fuselage_phi_numpy(q, P)  # noqa: E731
    try:
        m = contour(fn, lo, hi, h)
        if tol is not None:
            m = refine_chordal(fn, m, tol, CHORDAL_MIN_EDGE_FRACTION * h, passes=8)
        return m
    except RuntimeError as err:
        # Parameters that pass their own checks can still describe parts that touch
        # in a knife edge the grid cannot resolve: bad input, not a defect.
        raise ParameterError(
            None,
            f"the fuselage could not be meshed at mesh_size {h:g} m ({err}): its parts "
            "meet in features finer than the mesh; try a smaller mesh_size or check the "
            "fuselage parameters",
        ) from None


# Triangles per (m^2 of the meshing box's surface / h^2): measured 1.7-1.8 on the
# bundled fuselage from h = 0.05 to 0.01 m; 2 keeps the estimate on the safe side.
TRIANGLES_PER_BOX_AREA = 2.0
# The chordal refinement multiplies them by about 1 + CHORDAL_GROWTH s, s = h^2 / (8 r
# tol) the sagitta of an h-long chord on the smallest blend (width r) over the
# tolerance: (ratio - 1) / s measured 0.03-0.10 on the bundled fuselage for h from
# 0.025 to 0.05 m and s from 2 to 62 (2.41x at h = 0.025, tol = 0.25 mm); 0.12 stays
# above every one.
CHORDAL_GROWTH = 0.12


def fuselage_estimate(P: FuselageParams, h: float, chordal_tolerance=None):
    """(triangles, grid cells) of fuselage_mesh(P, h, chordal_tolerance), estimated
    without meshing."""
    lo, hi = P.bounds()
    a, b, c = (y - x for x, y in zip(lo, hi))
    triangles = TRIANGLES_PER_BOX_AREA * 2.0 * (a * b + b * c + a * c) / (h * h)
    if chordal_tolerance is not None:
        r = min(getattr(P, f.name) for f in dataclasses.fields(P) if f.name.endswith("_blend"))
        triangles *= 1.0 + CHORDAL_GROWTH * max(h * h / (8.0 * r * chordal_tolerance), 0.0)
    nx, ny, nz = P.grid_shape(h)
    return triangles, (nx - 1.0) * (ny - 1.0) * (nz - 1.0)


# --------------------------------------------------------------------------- the kind's row


def _params(hull) -> FuselageParams:
    return hull.fuselage if hull.fuselage is not None else FuselageParams()


def read(t) -> dict:
    mesh_size = t.length("mesh_size")
    given = {
        f.name: t.like(f.name, f.default)
        for f in dataclasses.fields(FuselageParams)
        if f.name in t.data
    }
    try:
        params = FuselageParams(**given)
    except (ValueError, TypeError) as err:
        # Blame the first key the message names among those the file gives.
        text = str(err)
        named = [(m.start(), k) for k in given if (m := re.search(rf"\b{k}\b", text))]
        raise ParameterError(min(named)[1] if named else None, f"invalid fuselage parameters: {text}")
    feature, what = params.smallest_feature()
    t.mesh_not_coarser(mesh_size, feature, f"{what} of the fuselage")
    tol = t.length("chordal_tolerance", default=None)
    if tol is not None and tol >= mesh_size:
        raise t.error("chordal_tolerance", f"{tol:g} m is not below mesh_size "
                      f"{mesh_size:g} m: it bounds the facets' departure from the surface, "
                      "a fraction of their size (0.25e-3 for mesh_size 0.025)")
    return dict(mesh_size=mesh_size, fuselage=params, chordal_tolerance=tol)


def validate(hull) -> None:
    positive("mesh_size", hull.mesh_size)


def mesh(hull):
    return fuselage_mesh(_params(hull), hull.mesh_size, hull.chordal_tolerance)


def estimate(hull):
    return fuselage_estimate(_params(hull), hull.mesh_size, hull.chordal_tolerance)


def phi(hull, p, B):
    return fuselage_phi(p, _params(hull), B)


def depth(hull, hmesh):
    # The very function the contact constraints use: a signed distance near the skin.
    params = _params(hull)
    return lambda p: -fuselage_phi_numpy(p, params)


KIND = HullKind(
    name="fuselage",
    keys=("kind", "mesh_size", "chordal_tolerance") + tuple(f.name for f in dataclasses.fields(FuselageParams)),
    read=read, validate=validate, mesh=mesh, phi=phi, depth=depth, estimate=estimate,
)  # fmt: skip
