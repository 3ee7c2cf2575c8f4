"""A regular wave held still: its surface, and the hydrostatics of closed surfaces beneath it.

The wave (docs/waves.md) travels along the world horizontal direction d = (cos beta,
sin beta, 0), beta the heading from the body's +x toward +y; xi = d . (X, Y) is the
distance along it from the CG's horizontal position (the world origin, held). Its
surface is Z = zeta(xi):

- sine:      zeta = a cos(k (xi - crest)),  a = H / 2, k = 2 pi / lambda;
- trochoid:  the Gerstner profile, xi - crest = theta / k - a sin(theta),
             zeta = a cos(theta) + k a^2 / 2: crest to trough H, the line of orbit
             centres raised k a^2 / 2 above the still water so that the wave holds as
             much water as the still water (its mean level is 0).

The water's pressure is the static Froude-Krylov pressure p = rho g D, D = zeta - Z
the depth below the surface, where D > 0. Its potential on a body is rho g times the
integral of D over the submerged volume (the calm-water potential when zeta = 0); its
first variation is p on the wetted surface. Every quantity here is a closed-surface
integral over the wet part of the surface of a field that vanishes on the free surface
inside the body (the cap), which is therefore never built:

    V                 = -integral_S D+ n_z dA
    integral X dV     = -integral_S D+ X n_z dA     (and Y)
    integral Z dV     = -integral_S D+ (Z + zeta) / 2 n_z dA
    integral D dV     = -integral_S D+^2 / 2 n_z dA (the potential over rho g)
    force, moment     = -rho g integral_S D+ n dA, -rho g integral_S D+ (r - c) x n dA

How a triangle is integrated against the curved surface: zeta depends on xi only, so
along a line of constant xi in the triangle's plane zeta is constant and D is linear.
The triangle is cut by the line of constant xi through its middle vertex into two
parts, each swept by such chords from an apex; on every chord the wet part is an
interval found in closed form, and the polynomials in D and position are integrated
over it exactly. Across the chords (one variable, s) the integrand is analytic but
where a chord's end crosses the surface, i.e. at the roots of D along the triangle's
edges; these are found (bisection to round-off) and the s-range of each part is split
there, then each piece is integrated by Gauss-Legendre. The answer is exact up to the
quadrature of an analytic function on pieces much shorter than the wave length
(N_GAUSS points: error far below the closed-form tests' 1e-9). A triangle whose edge
the surface crosses twice (an edge longer than about a quarter wave length) is
still integrated, less accurately: meshes are expected to resolve the wave.

The body's heading: the wave's heading is relative to the body, and the body is held
at it, as at its horizontal position. The pose of calm water, Rx(heel) Ry(trim), also
turns the body's x axis about the vertical, by alpha = heading_yaw(heel, trim), which
is small at small heel and grows to the trim itself at 90 deg, where trim is a turn
about the vertical (docs/theory.md, "Heel 90 deg"). In calm water that turn changes
nothing; beneath a wave it would turn the body toward another heading, and states at
high heel would find their equilibrium by turning end-on to the wave. The held body's
attitude is Rz(-alpha) Rx(heel) Ry(trim): its x axis stays in the vertical plane of its
heading, the trim is a pitch, the heel the calm water's. Rather than turn every
point, the wave is turned: in the pose's world coordinates it travels at heading
beta + alpha (Wave.in_pose), every integral here is then taken as before, and the
moments conjugate to heel and trim gain the yaw moment's work (held_heading_moments).

A triangle perpendicular to d (xi constant on it) has zeta constant on it; any chord
direction in it is then a line of constant xi and the split is taken at its middle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PROFILES = ("sine", "trochoid")
BREAKING_STEEPNESS = 1.0 / 7.0  # H / lambda of the steepest regular wave (Michell 1893)
N_GAUSS = 8  # Gauss-Legendre points per smooth piece of a part of a triangle
TROCHOID_NEWTON = 12  # Newton steps for theta (Kepler's equation, eccentricity <= pi/7)


@dataclass(frozen=True)
class Wave:
    """A regular wave: height H (m, crest to trough), length lambda (m), heading (deg,
    from the body's +x toward +y), crest (m: a crest's position along the travel
    direction from the CG's horizontal position), profile "sine" | "trochoid".

    A height of 0 is calm water (every computation takes the calm-water path)."""

    height: float
    length: float
    heading_deg: float = 0.0
    crest_m: float = 0.0
    profile: str = "sine"

    @property
    def amplitude(self) -> float:
        return 0.5 * self.height

    @property
    def wavenumber(self) -> float:
        return 2.0 * math.pi / self.length

    @property
    def direction(self) -> np.ndarray:
        b = math.radians(self.heading_deg)
        return np.array([math.cos(b), math.sin(b), 0.0])

    @property
    def crest_level(self) -> float:
        """Highest Z of the surface, m."""
        return self.amplitude + self._offset()

    @property
    def trough_level(self) -> float:
        """Lowest Z of the surface, m."""
        return -self.amplitude + self._offset()

    @property
    def calm(self) -> bool:
        return self.height == 0.0

    def _offset(self) -> float:
        if self.profile == "trochoid":
            return 0.5 * self.wavenumber * self.amplitude**2
        return 0.0

    def parameters(self) -> np.ndarray:
        """[a, k, cos beta, sin beta, k crest]: the numbers a kernel takes (energy.wave)."""
        d = self.direction
        return np.array([self.amplitude, self.wavenumber, d[0], d[1],
                         self.wavenumber * self.crest_m])

    def as_record(self) -> dict:
        """curve.json `environment.wave`."""
        return {"height_m": self.height, "length_m": self.length,
                "heading_deg": self.heading_deg, "crest_m": self.crest_m,
                "profile": self.profile, "steepness": self.height / self.length}

    def in_pose(self, heel, trim) -> "Wave":
        """The wave in the world coordinates of the pose Rx(heel) Ry(trim) (rad): that
        pose turns the body's x axis by heading_yaw about the vertical, and the body's
        heading relative to the wave is held, so in those coordinates the wave travels
        heading_yaw further round (module doc, "The body's heading")."""
        if self.calm:
            return self
        yaw = math.degrees(float(heading_yaw(heel, trim)))
        return Wave(self.height, self.length, self.heading_deg + yaw, self.crest_m,
                    self.profile)

    def elevation(self, X, Y):
        """zeta(X, Y), m, world horizontal coordinates from the CG's (arrays)."""
        d = self.direction
        return self.elevation_xi(np.asarray(X) * d[0] + np.asarray(Y) * d[1])

    def elevation_xi(self, xi):
        """zeta as a function of xi (array), m."""
        xi = np.asarray(xi, float)
        return zeta_of_xi(xi, *self.parameters()[[0, 1]], self.wavenumber * self.crest_m,
                          self.profile, np)


def zeta_of_xi(xi, a, k, phase, profile, lib):
    """The surface elevation at xi: numpy (lib=np, arrays) or casadi (lib=ca, SX)."""
    arg = k * xi - phase
    if profile == "sine":
        return a * lib.cos(arg)
    # Gerstner: arg = theta - e sin(theta), e = k a <= pi/7 (Kepler's equation); Newton
    # from theta = arg converges in a few steps for e < 0.66; a fixed count keeps the
    # casadi expression's derivatives those of the converged root to round-off.
    e = k * a
    theta = arg
    for _ in range(TROCHOID_NEWTON):
        theta = theta - (theta - e * lib.sin(theta) - arg) / (1.0 - e * lib.cos(theta))
    return a * lib.cos(theta) + 0.5 * k * a * a


# --- the body's heading ------------------------------------------------------------


def heading_yaw(heel, trim, lib=np):
    """alpha (rad): the angle about the vertical from the world x axis to the horizontal
    projection of the body's x axis under the pose Rx(heel) Ry(trim), whose first column
    is (cos trim, sin heel sin trim, -cos heel sin trim). 0 at trim 0; equal to the trim
    at heel +-90 deg, where trim turns the body about the vertical (numpy or casadi)."""
    atan2 = np.arctan2 if lib is np else lib.atan2
    return atan2(lib.sin(heel) * lib.sin(trim), lib.cos(trim))


def heading_yaw_rates(heel, trim):
    """(d alpha / d heel, d alpha / d trim) of heading_yaw (rad, numpy)."""
    ch, sh, ct, st = np.cos(heel), np.sin(heel), np.cos(trim), np.sin(trim)
    n2 = ct * ct + sh * sh * st * st
    return ch * st * ct / n2, sh / n2


def held_heading_moments(heel, trim, moment):
    """(dPi/dheel, dPi/dtrim), N m, of a body held at its heading, from the moment (3,)
    N m of the water and gravity about the CG point in the pose's world coordinates
    (Wave.in_pose). The held body's attitude is Rz(-alpha) Rx(heel) Ry(trim): a change
    of heel turns it about the world x axis and back by d alpha about the vertical, a
    change of trim about the heeled transverse axis Rx(heel) y and back by d alpha, so
    dPi = -T . (axis) + T_z d alpha: the calm-water moments plus the yaw moment's work
    (T_z vanishes in calm water, where nothing changes)."""
    T = np.asarray(moment, float).reshape(3)
    a_heel, a_trim = heading_yaw_rates(heel, trim)
    axis = np.array([0.0, np.cos(heel), np.sin(heel)])  # Rx(heel) y
    return float(-T[0] + a_heel * T[2]), float(-axis @ T + a_trim * T[2])


def heading_frame(heel, trim, vector):
    """A horizontal vector (x, y, ...) of the pose's world coordinates in the frame of
    the body's heading (x the horizontal projection of the body's x axis): turned by
    -heading_yaw about the vertical."""
    a = float(heading_yaw(heel, trim))
    c, s = math.cos(a), math.sin(a)
    x, y = float(vector[0]), float(vector[1])
    return [c * x + s * y, -s * x + c * y]


# --- per-triangle integrals ---------------------------------------------------------

_GL_X, _GL_W = np.polynomial.legendre.leggauss(N_GAUSS)
_GL_X = 0.5 * (_GL_X + 1.0)  # on [0, 1]
_GL_W = 0.5 * _GL_W


def _parts(tri, wave):
    """For each triangle: its vertices ordered by xi (lo, mid, hi), m, and xi's."""
    d = wave.direction
    xi = tri @ d
    order = np.argsort(xi, axis=1, kind="stable")
    t = np.take_along_axis(tri, order[:, :, None], axis=1)
    xs = np.take_along_axis(xi, order, axis=1)
    span = xs[:, 2] - xs[:, 0]
    scale = np.maximum(np.abs(xs).max(axis=1), 1.0)
    flat = span <= 1e-14 * scale
    m = np.where(flat, 0.5, (xs[:, 1] - xs[:, 0]) / np.where(flat, 1.0, span))
    return t, xs, np.clip(m, 0.0, 1.0), flat


def _edge_root(P, Q, xiP, xiQ, wave):
    """Fraction f in [0, 1] along P -> Q where D = zeta - Z changes sign (nan if D has
    the same sign, or is 0, at both ends). Bisection to round-off."""
    def D(f):
        return wave.elevation_xi(xiP + f * (xiQ - xiP)) - (P[:, 2] + f * (Q[:, 2] - P[:, 2]))

    d0, d1 = D(np.zeros(len(P))), D(np.ones(len(P)))
    ok = (d0 * d1) < 0
    lo, hi = np.zeros(len(P)), np.ones(len(P))
    s0 = np.sign(d0)
    if np.any(ok):
        for _ in range(56):
            mid = 0.5 * (lo + hi)
            same = np.sign(D(mid)) == s0
            lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    return np.where(ok, 0.5 * (lo + hi), np.nan)


def triangle_integrals(tri, wave):
    """Means over each triangle of the quantities the module's integrals need.

    tri : (m, 3, 3) world vertices, m. Returns (S, q): S (m, 3) the area vectors
    (b - a) x (c - a) / 2, m^2, and q a dict of (m,) or (m, 3) means over the triangle:
    'D' of D+, 'Dr' of D+ r (3), 'DD' of D+^2 / 2, 'Dzeta' of D+ zeta, 'W' of the wet
    indicator, 'Wr' of it times r (3), 'Wxx', 'Wyy', 'Wxy' of it times x^2, y^2, x y.
    """
    m = len(tri)
    S = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    keys3 = ("Dr", "Wr")
    q = {k: (np.zeros((m, 3)) if k in keys3 else np.zeros(m))
         for k in ("D", "Dr", "DD", "Dzeta", "W", "Wr", "Wxx", "Wyy", "Wxy")}
    if m == 0:
        return S, q
    # Surely dry: every vertex above the crest (the triangle is flat: its points lie
    # between its vertices' heights).
    live = np.flatnonzero(tri[:, :, 2].min(axis=1) < wave.crest_level)
    if len(live) == 0:
        return S, q
    t, xs, mpart, _ = _parts(tri[live], wave)
    Pl, Pm, Ph = t[:, 0], t[:, 1], t[:, 2]
    xl, xm, xh = xs[:, 0], xs[:, 1], xs[:, 2]
    # Roots of D along the three edges (fractions along lo->hi, lo->mid, mid->hi), only
    # where the triangle can be cut.
    cut = tri[live][:, :, 2].max(axis=1) > wave.trough_level
    r_long = np.full(len(live), np.nan)
    r_lm = np.full(len(live), np.nan)
    r_mh = np.full(len(live), np.nan)
    if np.any(cut):
        c = np.flatnonzero(cut)
        # A flat triangle (xi constant) has the same zeta at every xi sample: its edges'
        # roots are still the points where the plane Z = zeta crosses them.
        r_long[c] = _edge_root(Pl[c], Ph[c], xl[c], xh[c], wave)
        r_lm[c] = _edge_root(Pl[c], Pm[c], xl[c], xm[c], wave)
        r_mh[c] = _edge_root(Pm[c], Ph[c], xm[c], xh[c], wave)
    acc = {k: np.zeros_like(v[live]) for k, v in q.items()}
    mp = mpart
    for part in (0, 1):
        # Breakpoints in this part's s (in [0, 1]) from the long edge and its short edge.
        if part == 0:
            with np.errstate(invalid="ignore", divide="ignore"):
                b1 = np.where(mp > 0, r_long / np.where(mp > 0, mp, 1.0), np.nan)
            b2 = r_lm
            weight_part = mp
        else:
            with np.errstate(invalid="ignore", divide="ignore"):
                b1 = np.where(mp < 1, (r_long - mp) / np.where(mp < 1, 1 - mp, 1.0), np.nan)
            b2 = r_mh
            weight_part = 1.0 - mp
        b1 = np.where((b1 > 0) & (b1 < 1), b1, 1.0)
        b2 = np.where((b2 > 0) & (b2 < 1), b2, 1.0)
        bk = np.sort(np.stack([np.zeros_like(b1), b1, b2, np.ones_like(b1)], axis=1), axis=1)
        for piece in range(3):
            s0, s1 = bk[:, piece], bk[:, piece + 1]
            L = s1 - s0
            if not np.any(L > 0):
                continue
            for xg, wg in zip(_GL_X, _GL_W):
                s = s0 + L * xg
                if part == 0:
                    tl = mp * s
                    B = Pl + s[:, None] * (Pm - Pl)
                    w = 2.0 * mp * s
                else:
                    tl = mp + (1.0 - mp) * s
                    B = Pm + s[:, None] * (Ph - Pm)
                    w = 2.0 * (1.0 - mp) * (1.0 - s)
                A = Pl + tl[:, None] * (Ph - Pl)
                zeta = wave.elevation_xi(xl + tl * (xh - xl))
                _chord(acc, A, B, zeta, w * wg * L)
    for k in q:
        q[k][live] = acc[k]
    return S, q


def _chord(acc, A, B, zeta, weight):
    """Add weight times the integrals along the chord A -> B (lambda in [0, 1]) of the
    wet part, D = zeta - Z linear along it, to the accumulators."""
    Da = zeta - A[:, 2]
    delta = (zeta - B[:, 2]) - Da
    tiny = np.abs(delta) <= 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        lam0 = np.where(tiny, 0.0, -Da / np.where(tiny, 1.0, delta))
    lam0 = np.clip(lam0, 0.0, 1.0)
    l1 = np.where(tiny, 0.0, np.where(delta > 0, lam0, 0.0))
    l2 = np.where(tiny, np.where(Da > 0, 1.0, 0.0), np.where(delta > 0, 1.0, lam0))
    l2 = np.maximum(l2, l1)
    P0 = l2 - l1
    P1 = (l2**2 - l1**2) / 2.0
    P2 = (l2**3 - l1**3) / 3.0
    I0 = Da * P0 + delta * P1
    I1 = Da * P1 + delta * P2
    J = 0.5 * (Da * Da * P0 + 2 * Da * delta * P1 + delta * delta * P2)
    E = B - A
    w = weight
    acc["D"] += w * I0
    acc["Dr"] += w[:, None] * (A * I0[:, None] + E * I1[:, None])
    acc["DD"] += w * J
    acc["Dzeta"] += w * zeta * I0
    acc["W"] += w * P0
    acc["Wr"] += w[:, None] * (A * P0[:, None] + E * P1[:, None])
    ax, ay, ex, ey = A[:, 0], A[:, 1], E[:, 0], E[:, 1]
    acc["Wxx"] += w * (ax * ax * P0 + 2 * ax * ex * P1 + ex * ex * P2)
    acc["Wyy"] += w * (ay * ay * P0 + 2 * ay * ey * P1 + ey * ey * P2)
    acc["Wxy"] += w * (ax * ay * P0 + (ax * ey + ay * ex) * P1 + ex * ey * P2)


# --- sums over closed surfaces ------------------------------------------------------


def submerged_properties(tri, wave):
    """hydrostatics.Submerged of closed outward surface(s) beneath the wave.

    volume, centroid, potential_per_rho_g (integral of D over the submerged volume,
    m^4) as in calm water; the waterplane fields describe the horizontal projection
    of the free surface inside the body (the cap): its area is -dV/dh, as the
    waterplane's in calm water, and i_xx, i_yy, i_xy are its second moments about its
    centroid (the calm-water formulas for GM are not those of a wave: a diagnostic)."""
    from eqsolve.physics.hydrostatics import ZERO_MEASURE_RTOL, Submerged, _extent

    S, q = triangle_integrals(tri, wave)
    Sz = S[:, 2]
    vol = float(-np.sum(Sz * q["D"]))
    first = -np.sum(Sz[:, None] * q["Dr"], axis=0)
    mz = float(-np.sum(Sz * 0.5 * (q["Dr"][:, 2] + q["Dzeta"])))
    scale = _extent(tri) if len(tri) else 0.0
    if vol > ZERO_MEASURE_RTOL * scale**3:
        centroid = np.array([first[0] / vol, first[1] / vol, mz / vol])
    else:
        centroid = np.full(3, np.nan)
    area = float(-np.sum(Sz * q["W"]))
    if area > ZERO_MEASURE_RTOL * scale**2:
        sx = float(-np.sum(Sz * q["Wr"][:, 0]))
        sy = float(-np.sum(Sz * q["Wr"][:, 1]))
        sxx = float(-np.sum(Sz * q["Wxx"]))
        syy = float(-np.sum(Sz * q["Wyy"]))
        sxy = float(-np.sum(Sz * q["Wxy"]))
        xc, yc = sx / area, sy / area
        wp = np.array([xc, yc])
        i_xx, i_yy, i_xy = syy - sy * yc, sxx - sx * xc, sxy - sx * yc
    else:
        wp = np.full(2, np.nan)
        i_xx = i_yy = i_xy = 0.0
    pot = float(-np.sum(Sz * q["DD"]))
    return Submerged(vol, centroid, pot, area, wp, i_xx, i_yy, i_xy)


def force_and_moment(tri, wave, rho, g, about):
    """Resultant force (3,) N and moment (3,) N m about `about` (3,) of the pressure
    rho g D+ on closed surface(s) beneath the wave: -rho g integral D+ n dA and
    -rho g integral D+ (r - about) x n dA. Its vertical force is rho g V; its horizontal
    part is -rho g times the integral of grad zeta over the submerged volume."""
    S, q = triangle_integrals(tri, wave)
    about = np.asarray(about, float).reshape(3)
    force = -rho * g * np.sum(q["D"][:, None] * S, axis=0)
    lever = q["Dr"] - about * q["D"][:, None]
    moment = -rho * g * np.sum(np.cross(lever, S), axis=0)
    return force, moment


def pressure_loads_per_triangle(tri, wave, rho, g):
    """(m, 3) N: -rho g integral over each face of D+ n dA, the pressure's resultant on
    each face (pointing into the surface)."""
    S, q = triangle_integrals(tri, wave)
    return -rho * g * q["D"][:, None] * S


def submerged_volume_per_surface(tri, wave, face_counts):
    """(k,) m^3: the submerged volume of each of several concatenated closed surfaces."""
    S, q = triangle_integrals(tri, wave)
    counts = np.asarray(face_counts, dtype=np.intp).reshape(-1)
    surface = np.repeat(np.arange(len(counts)), counts)
    return np.bincount(surface, weights=-S[:, 2] * q["D"], minlength=len(counts)).astype(float)


def wet_surface_area(tri, wave):
    """Area of the part of the surface beneath the wave, m^2."""
    S, q = triangle_integrals(tri, wave)
    return float(np.sum(np.linalg.norm(S, axis=1) * q["W"]))


# --- a wave that swamps the system ----------------------------------------------


def swamping(hull_world, openings_world, wave) -> str | None:
    """Why a placement of the system is swamped beneath the wave, or None: the hull
    wholly beneath the local surface (the deck under water), or every opening beneath
    it. hull_world (n, 3), openings_world (k, 3): world points in the wave's coordinates
    (Wave.in_pose for a state), m."""
    if _below(hull_world, wave).all():
        return "the hull wholly beneath the local surface"
    if len(openings_world) and _below(openings_world, wave).all():
        return "every opening beneath the local surface"
    return None


def _below(points, wave) -> np.ndarray:
    X = np.asarray(points, float).reshape(-1, 3)
    zeta = 0.0 if wave is None or wave.calm else wave.elevation(X[:, 0], X[:, 1])
    return X[:, 2] < zeta


def swamped_heave(hull_rel, openings_rel, wave) -> float:
    """The heave (m) below which a placement of the system (points relative to the CG
    point at heave 0) is swamped (swamping): the hull wholly beneath the local surface
    below min over its points of (zeta - Z), every opening below the min over them."""
    def level(points):
        X = np.asarray(points, float).reshape(-1, 3)
        zeta = 0.0 if wave is None or wave.calm else wave.elevation(X[:, 0], X[:, 1])
        return float(np.min(zeta - X[:, 2]))

    h = level(hull_rel)
    return max(h, level(openings_rel)) if len(openings_rel) else h


def check_not_swamped(problem, source, field, heels_deg, crests_m=None) -> None:
    """InputError when the problem's wave swamps the floating system at one of the heels
    asked and one of the crest positions (crests_m; default the wave's own) where calm
    water does not: the system at its design shapes, trim 0, heaved to float
    (rho g V = W), has the hull wholly or every opening beneath the local surface
    (swamping). The submerged volume falls as the heave rises, so the system floats
    swamped exactly when its volume at swamped_heave is already below the weight's:
    one integration per heel and crest. With the heave free the system always
    displaces its weight, so it cannot leave the water as a whole; it can only be
    swamped (docs/waves.md)."""
    import dataclasses

    from eqsolve.errors import InputError
    from eqsolve.physics import hydrostatics as hs
    from eqsolve.physics.pose import rotation
    from eqsolve.physics.system import build_system

    wave = problem.wave
    if wave is None or wave.calm:
        return
    system = build_system(problem)
    surfaces = [system.hull] + [b.mesh for b in system.bags]
    tri = np.concatenate([m.triangles for m in surfaces]) - system.G
    hull = np.asarray(system.hull.vertices, float) - system.G
    ops = np.array([o.position for o in problem.openings], float).reshape(-1, 3) - system.G
    env = problem.environment
    v_req = system.total_mass / env.water_density
    crests = [wave.crest_m] if crests_m is None else list(crests_m)
    for heel in heels_deg:
        R = rotation(np.radians(float(heel)), 0.0)
        t, hv, ov = tri @ R.T, hull @ R.T, ops @ R.T

        def floats_swamped(w):
            h = swamped_heave(hv, ov, w)
            return hs.submerged_properties(t + [0.0, 0.0, h], w).volume < v_req, h

        if floats_swamped(None)[0]:
            continue  # swamped in calm water too: not the wave's doing
        for c in crests:
            w = dataclasses.replace(wave, crest_m=float(c))
            swamped, h = floats_swamped(w)
            if swamped:
                why = swamping(hv + [0.0, 0.0, h - 1e-9], ov + [0.0, 0.0, h - 1e-9], w)
                raise InputError(source, field,
                                 f"wave height {wave.height:g} m, length {wave.length:g} m "
                                 f"swamps the floating system at heel {float(heel):g} deg, "
                                 f"crest {float(c):.4g} m: at its design shapes, trim 0, it "
                                 f"floats with {why}")


def state_fields(problem, heel, trim, h, hull_world, force_heading) -> dict:
    """The wave's fields of a state record: the water's horizontal force in the frame of
    the body's heading (N) and `wave_swamped`, the reason the state is swamped
    (swamping) or None. heel, trim (rad), h (m): the pose; hull_world (n, 3): the
    hull's world vertices under it."""
    from eqsolve.physics.pose import body_to_world

    wave = problem.wave.in_pose(heel, trim)
    ops = np.array([o.position for o in problem.openings], float).reshape(-1, 3)
    ops = body_to_world(ops, heel, trim, h, problem.body.center_of_gravity)
    return {"wave_horizontal_force_N": [float(force_heading[0]), float(force_heading[1])],
            "wave_swamped": swamping(hull_world, ops, wave)}
