"""Inflated cylinder in bending: tension-field membrane against SVK and the classical levels.

A thin cylindrical membrane tube of radius R and length L, closed by two rigid
end plates, at gauge pressure p (held constant: the work of the gas is -p V, V
the enclosed volume including the plates), is bent by turning the plates by
-theta/2 and +theta/2 about the y axis. Beam theory (Stein and Hedgepeth, "Analysis
of partly wrinkled membranes", NASA TN D-813, 1961; Comer and Levy, "Deflections
of an inflated circular-cylindrical cantilever beam", AIAA J. 1, 1963): the axial
force per unit circumference is p R/2 + M cos(phi)/(pi R^2), so the compressed side
goes slack at M = p pi R^3 / 2 (wrinkling onset); past it the taut arc |phi| < alpha
carries N = E t kappa R (cos phi - cos alpha) and

    kappa = p pi / (2 E t (sin a - a cos a)),
    M / (p pi R^3) = (a - sin a cos a) / (2 (sin a - a cos a)),

which tends to M = p pi R^3 (collapse) as alpha -> 0 and the curvature kappa -> inf.
A membrane that carries compression (SVK) keeps the linear M = E t pi R^3 kappa.

Model (standalone CasADi/IPOPT, the membrane kernels of eqsolve.energy):
unknowns are the displacements of the interior ring nodes (3 each), the in-plane
displacements of the end-ring nodes (2 each: an end ring stays in its rigid plate's
plane, free to expand and ovalise in it) and the offset of the right plate along its
normal (free axial shortening); three linear rows fix the left ring's in-plane
centroid and mean twist. The plates' rotation theta is a parameter; the moment is
the envelope derivative M = d Pi*/d theta = partial Pi / partial theta at the
minimiser.

`PYTHONPATH=src python scripts/inflated_beam.py [out.png]` writes
docs/figures/inflated_beam.png (moment against end rotation) and prints the mesh
study and the curves.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from eqsolve.energy.hydrostatic import enclosed_volume_triangle_kernel
from eqsolve.energy.membrane import svk_triangle_kernel
from eqsolve.energy.tension_field import principal_strains, tension_field_kernel


def ry(b):
    """Rotation by b about y (SX or float)."""
    c, s = ca.cos(b), ca.sin(b)
    return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))


def cylinder_mesh(R, L, n_c, n_a):
    """(X0 (n_a + 1, n_c, 3) reference ring nodes, tube faces (m, 3) outward, into the
    flattened nodes j n_c + i). Node (j, i) at x = j L/n_a, (y, z) = R (sin, cos) of
    2 pi i / n_c; every quad split along the same diagonal. (Alternating diagonals
    make a union-jack mesh whose nodes of four edges are nearly free to move
    radially; the gas pressure then pushes them into a checkerboard of +2.3 and
    -0.8 times the uniform hoop expansion, found lower in energy than the uniform
    state, and the principal strains no longer read hoop and axial.)"""
    x = np.linspace(0.0, L, n_a + 1)
    ph = 2 * np.pi * np.arange(n_c) / n_c
    X0 = np.stack(np.broadcast_arrays(x[:, None], R * np.sin(ph)[None], R * np.cos(ph)[None]),
                  axis=2)
    faces = []
    for j in range(n_a):
        for i in range(n_c):
            a, b = j * n_c + i, (j + 1) * n_c + i
            c, d = j * n_c + (i + 1) % n_c, (j + 1) * n_c + (i + 1) % n_c
            faces += [(a, b, d), (a, d, c)]
    return X0, np.asarray(faces, int)


@dataclass
class BeamState:
    theta: float  # rad, relative rotation of the end plates
    moment: float  # N m, d Pi / d theta
    x: np.ndarray  # the unknowns
    nodes: np.ndarray  # (n, 3) current positions, m
    iterations: int
    success: bool
    wrinkled_fraction: float  # of the faces, exact criterion e2 + nu e1 < 0


class InflatedBeam:
    """The NLP of the bent tube at imposed end rotation theta (a parameter)."""

    def __init__(self, R=1.0, L=3.0, n_c=32, n_a=12, E=1e10, nu=0.3, t=1e-3, p=1e4,
                 membrane="tension-field", eps=1e-5):
        self.R, self.L, self.E, self.nu, self.t, self.p = R, L, E, nu, t, p
        self.n_c, self.n_a, self.membrane, self.eps = n_c, n_a, membrane, eps
        X0, faces = cylinder_mesh(R, L, n_c, n_a)
        self.X0, self.faces = X0.reshape(-1, 3), faces
        s = self.scale = 1e-3 * R  # m per unit of a displacement unknown
        n_mid = (n_a - 1) * n_c
        self.n_x = 3 * n_mid + 4 * n_c + 1
        w = ca.SX.sym("w", self.n_x)
        th = ca.SX.sym("theta")
        Rl, Rr = ry(-th / 2), ry(th / 2)
        rings = [X0[j] for j in range(n_a + 1)]
        pos = []
        for i in range(n_c):  # left ring, in the plane through 0 of normal Rl e_x
            k = 3 * n_mid + 2 * i
            pos.append(ca.mtimes(Rl, ca.vertcat(0, rings[0][i, 1] + s * w[k],
                                                rings[0][i, 2] + s * w[k + 1])))
        for j in range(1, n_a):
            for i in range(n_c):
                k = 3 * ((j - 1) * n_c + i)
                pos.append(ca.DM(rings[j][i]) + s * w[k:k + 3])
        d = w[self.n_x - 1]
        cr = ca.DM([L, 0, 0])
        for i in range(n_c):
            k = 3 * n_mid + 2 * n_c + 2 * i
            pos.append(cr + ca.mtimes(Rr, ca.vertcat(s * d, rings[-1][i, 1] + s * w[k],
                                                     rings[-1][i, 2] + s * w[k + 1])))
        P = ca.horzcat(*pos).T  # (n, 3)
        apex_l, apex_r = ca.DM.zeros(3), cr + ca.mtimes(Rr, ca.vertcat(s * d, 0, 0))
        if membrane == "tension-field":
            kern, par = tension_field_kernel(), [E, nu, t, eps]
        elif membrane == "svk":
            kern, par = svk_triangle_kernel(), [E, nu, t]
        else:
            raise ValueError(membrane)
        W = 0
        vol = enclosed_volume_triangle_kernel()
        V = 0
        for f in faces:
            xt = ca.vertcat(*[P[a, :].T for a in f])
            W += kern(xt, ca.DM(np.r_[self.X0[f].ravel(), par]))
            V += vol(xt, ca.DM(0, 1))
        last = n_a * n_c
        for i in range(n_c):
            i1 = (i + 1) % n_c
            V += vol(ca.vertcat(apex_l, P[i, :].T, P[i1, :].T), ca.DM(0, 1))
            V += vol(ca.vertcat(apex_r, P[last + i1, :].T, P[last + i, :].T), ca.DM(0, 1))
        Pi = W - p * V
        self.energy_scale = p * R**3
        # left ring: no in-plane translation, no mean twist (linear rows)
        ph = 2 * np.pi * np.arange(n_c) / n_c
        a = w[3 * n_mid: 3 * n_mid + 2 * n_c: 2]
        b = w[3 * n_mid + 1: 3 * n_mid + 2 * n_c: 2]
        g = ca.vertcat(ca.sum1(a), ca.sum1(b), ca.dot(ca.DM(np.cos(ph)), a)
                       - ca.dot(ca.DM(np.sin(ph)), b))
        self._nodes = ca.Function("nodes", [w, th], [P])
        self._moment = ca.Function("moment", [w, th], [ca.gradient(Pi, th)])
        self._volume = ca.Function("volume", [w, th], [V])
        self._energy = ca.Function("energy", [w, th], [Pi])
        opts = {"ipopt.print_level": 0, "print_time": 0, "ipopt.tol": 1e-10,
                "ipopt.max_iter": 500, "ipopt.sb": "yes"}
        self.solver = ca.nlpsol("beam", "ipopt",
                                {"x": w, "p": th, "f": Pi / self.energy_scale, "g": g}, opts)

    def solve(self, theta, x0=None) -> BeamState:
        x0 = np.zeros(self.n_x) if x0 is None else x0
        sol = self.solver(x0=x0, p=theta, lbg=0, ubg=0)
        st = self.solver.stats()
        x = np.asarray(sol["x"]).ravel()
        nodes = np.asarray(self._nodes(x, theta))
        e1, e2 = principal_strains(nodes, self.faces, self.X0)
        wr = float(np.mean((e1 > 0) & (e2 + self.nu * e1 < 0)))
        return BeamState(float(theta), float(self._moment(x, theta)), x, nodes,
                         int(st["iter_count"]), bool(st["success"]), wr)

    def curve(self, thetas):
        """States along increasing theta, each started from the previous one."""
        out, x = [], None
        for th in thetas:
            s = self.solve(th, x)
            out.append(s)
            x = s.x
        return out

    # analytic references
    @property
    def wrinkling_moment(self):
        return self.p * np.pi * self.R**3 / 2

    @property
    def collapse_moment(self):
        return self.p * np.pi * self.R**3

    def linear_moment(self, theta):
        """M = E t pi R^3 kappa with kappa = theta / L (uniform curvature)."""
        return self.E * self.t * np.pi * self.R**3 * np.asarray(theta) / self.L


def comer_levy(E, t, p, R, L, alpha):
    """(theta = kappa L, M) of the partly wrinkled tube, taut arc |phi| < alpha."""
    a = np.asarray(alpha, float)
    kappa = p * np.pi / (2 * E * t * (np.sin(a) - a * np.cos(a)))
    M = p * np.pi * R**3 * (a - np.sin(a) * np.cos(a)) / (2 * (np.sin(a) - a * np.cos(a)))
    return kappa * L, M


def comer_levy_moment(kappa_over_kappa_w):
    """M / (p pi R^3) past onset (kappa > kappa_w), solving sin a - a cos a = pi kappa_w/kappa."""
    from scipy.optimize import brentq

    a = brentq(lambda a: np.sin(a) - a * np.cos(a) - np.pi / kappa_over_kappa_w, 1e-12, np.pi)
    return float((a - np.sin(a) * np.cos(a)) / (2 * (np.sin(a) - a * np.cos(a))))


def onset(beam, lo=0.8, hi=1.2, steps=10):
    """(theta, M) of the last state without a wrinkled face, bisecting theta/theta_w."""
    th_w = beam.L * beam.p / (2 * beam.E * beam.t)
    s = beam.solve(lo * th_w)
    for _ in range(steps):
        mid = (lo + hi) / 2
        trial = beam.solve(mid * th_w, s.x)
        if trial.wrinkled_fraction > 0:
            hi = mid
        else:
            lo, s = mid, trial
    return s.theta, s.moment


def main(argv):
    root = Path(__file__).resolve().parents[1]
    out = Path(argv[1]) if len(argv) > 1 else root / "docs" / "figures" / "inflated_beam.png"
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kw = dict(R=1.0, L=3.0, E=1e10, nu=0.3, t=1e-3, p=1e4)
    print("mesh      linear M/(E t pi R^3 theta/L)   onset M/(p pi R^3/2)   build + solves")
    for n_c, n_a in ((24, 8), (32, 12), (48, 16)):
        t0 = time.perf_counter()
        b = InflatedBeam(**kw, n_c=n_c, n_a=n_a)
        th_w = b.L * b.p / (2 * b.E * b.t)
        lin = b.solve(0.5 * th_w)
        _, m_on = onset(b)
        print(f"{n_c:3d} x {n_a:2d}   {lin.moment / b.linear_moment(lin.theta):.4f}"
              f"                         {m_on / b.wrinkling_moment:.4f}"
              f"                 {time.perf_counter() - t0:.1f} s")
    tf = InflatedBeam(**kw, n_c=32, n_a=12, membrane="tension-field", eps=1e-5)
    sv = InflatedBeam(**kw, n_c=32, n_a=12, membrane="svk")
    th_w = tf.L * tf.p / (2 * tf.E * tf.t)  # beam-theory rotation at wrinkling onset
    ks = np.r_[np.linspace(0.1, 4.0, 40), np.geomspace(4.0, 50.0, 21)[1:]]
    t0 = time.perf_counter()
    c_tf = tf.curve(ks * th_w)
    t1 = time.perf_counter()
    c_sv = sv.curve(ks[ks <= 10.0] * th_w)
    t2 = time.perf_counter()
    print(f"32 x 12 curves: tension-field {len(c_tf)} states {t1 - t0:.1f} s, "
          f"SVK {len(c_sv)} states {t2 - t1:.1f} s")
    Mc = tf.collapse_moment
    for s in c_tf:
        k = s.theta / th_w
        ref = comer_levy_moment(k) if k > 1 else 0.5 * k
        print(f"theta/theta_w {k:6.2f}  M/(p pi R^3) {s.moment / Mc:.4f}  beam theory {ref:.4f}"
              f"  wrinkled {s.wrinkled_fraction:.3f}  it {s.iterations}"
              f"{'' if s.success else '  NOT CONVERGED'}")
    for s in c_sv:
        print(f"SVK theta/theta_w {s.theta / th_w:6.2f}  M/(p pi R^3) {s.moment / Mc:.4f}"
              f"  it {s.iterations}{'' if s.success else '  NOT CONVERGED'}")
    ok_tf = [s for s in c_tf if s.success]
    ok_sv = [s for s in c_sv if s.success]
    al = np.linspace(np.pi, 0.25, 300)
    th_cl, M_cl = comer_levy(tf.E, tf.t, tf.p, tf.R, tf.L, al)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    for ax, log in zip(axes, (False, True)):
        ax.plot([s.theta / th_w for s in ok_sv], [s.moment / Mc for s in ok_sv], "s",
                ms=3, color="C3", label="SVK membrane (carries compression)")
        ax.plot([s.theta / th_w for s in ok_tf], [s.moment / Mc for s in ok_tf], "o",
                ms=3, color="C0", label="tension-field membrane")
        lin = np.linspace(0.1 if log else 0.0, 1.0, 50)
        ax.plot(lin, lin / 2, "k-", lw=0.8, label="beam theory: linear, then")
        ax.plot(th_cl / th_w, M_cl / Mc, "k--", lw=0.8, label="partly wrinkled (Comer and Levy)")
        ax.axhline(0.5, color="0.6", lw=0.8, ls=":")
        ax.axhline(1.0, color="0.6", lw=0.8, ls=":")
        ax.set_xlabel("end rotation theta / theta_w,  theta_w = p L / (2 E t)")
        ax.set_ylabel("moment M / (p pi R^3)")
        if log:
            ax.set_xscale("log")
            ax.set_xlim(0.1, 50)
            ax.set_ylim(0, 1.6)
            xt, ha = 0.115, "left"
        else:
            ax.set_xlim(0, 4)
            ax.set_ylim(0, 2.1)
            ax.legend(loc="upper left", fontsize=8)
            xt, ha = 3.95, "right"
        ax.text(xt, 0.45, "wrinkling onset p pi R^3 / 2", fontsize=8, color="0.3", ha=ha)
        ax.text(xt, 1.02, "collapse p pi R^3", fontsize=8, color="0.3", ha=ha)
    fig.suptitle(f"Inflated cylinder in bending: L/R = {tf.L / tf.R:g}, mesh {tf.n_c} x {tf.n_a}, "
                 f"pR/(Et) = {tf.p * tf.R / (tf.E * tf.t):g}, blend width {tf.eps:g}", fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130)
    print("wrote", out)


if __name__ == "__main__":
    main(sys.argv)
