"""Membrane strain energy: St Venant-Kirchhoff constant-strain triangles, plane stress.

For one triangle with reference (design, stress-free) vertices X1, X2, X3 and
current vertices x1, x2, x3 (m, any frame, the same for both sets is not
required):

    D0 = [X2 - X1, X3 - X1] written in an orthonormal basis (e1, e2) of the
         reference triangle's own plane, e1 along X2 - X1:
         D0 = [[|X2 - X1|, e1 . (X3 - X1)], [0, 2 A0 / |X2 - X1|]]     (2, 2), m
    F  = [x2 - x1, x3 - x1] D0^-1                                      (3, 2), -
    C  = F^T F,  E = (C - I) / 2                                       (2, 2), -
    W  = A0 t (mu tr(E^2) + lam/2 (tr E)^2)                            J
    mu = E_Y / (2 (1 + nu)),  lam = E_Y nu / (1 - nu^2)   (plane-stress Lame constants)

with A0 the reference area (m^2), t the thickness (m), E_Y Young's modulus (Pa)
and nu Poisson's ratio. The 2nd Piola-Kirchhoff stress is S = lam tr(E) I + 2 mu E
and the nodal forces are f_a = -A0 t F S grad N_a (grad N_a the reference
shape-function gradients, the rows of D0^-1 with grad N_1 = -(grad N_2 + grad N_3)).
W depends on the current vertices only through C, hence is invariant under
rigid motions of the current triangle by construction.

SVK carries compression, real fabric wrinkles instead (see docs/theory-energy.md).
The tension-field (relaxed) variant replaces W by its relaxation (Pipkin, "The
relaxed energy density for isotropic elastic membranes", IMA J. Appl. Math. 36,
1986) written with the principal Green strains e1 >= e2 of E:

    taut      e2 > -nu e1:          W = SVK above (both principal stresses >= 0)
    wrinkled  e1 > 0 >= e2 + nu e1: W = A0 t E_Y e1^2 / 2 (uniaxial tension along e1)
    slack     e1 <= 0:              W = 0

(S2 = lam (e1 + e2) + 2 mu e2 changes sign at e2 = -nu e1 in plane stress, where
the two expressions agree with their first derivatives.)

Kernel (cached, calling convention of eqsolve.energy.common):

svk_triangle_kernel()             x (9, 1) [x1; x2; x3] current, m;
                                  p (12, 1) [X1; X2; X3 reference m; E_Y Pa; nu -; t m]
                                  -> energy, J
tension_field_triangle_kernel()   same layout, the relaxed (wrinkling) energy, J

numpy helpers over a whole mesh (X, X0: (n, 3) m; faces: (m, 3) int; E_Y, nu, t
scalars or (m,) arrays): `svk_energy` -> float J, `svk_forces` -> (n, 3) N
(= -gradient of the summed energy), `svk_energy_and_forces` -> both, through the
kernel mapped over the faces; `relaxed=True` uses the tension-field kernel.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from eqsolve.energy.common import make_kernel


def reference_frame(X1, X2, X3):
    """(D0^-1 (2, 2), A0) of a reference triangle, SX or DM 3-vectors in m.

    D0 is the reference edge matrix in the triangle's own orthonormal basis.
    """
    d1 = X2 - X1
    d2 = X3 - X1
    l1 = ca.norm_2(d1)
    two_A0 = ca.norm_2(ca.cross(d1, d2))
    b11 = l1
    b12 = ca.dot(d1, d2) / l1
    b22 = two_A0 / l1
    # inverse of [[b11, b12], [0, b22]], det = b11 b22 = 2 A0
    Dinv = ca.vertcat(ca.horzcat(1 / b11, -b12 / two_A0), ca.horzcat(0, 1 / b22))
    return Dinv, two_A0 / 2


def lame_plane_stress(E, nu):
    """(mu, lam) in Pa of the plane-stress St Venant-Kirchhoff law."""
    return E / (2 * (1 + nu)), E * nu / (1 - nu * nu)


def _green_strain(x, p):
    """(Green strain E (2, 2) SX, A0, E_Y, nu, t) of the kernel inputs x (9,), p (12,)."""
    Dinv, A0 = reference_frame(p[0:3], p[3:6], p[6:9])
    Ds = ca.horzcat(x[3:6] - x[0:3], x[6:9] - x[0:3])
    F = ca.mtimes(Ds, Dinv)
    return (ca.mtimes(F.T, F) - ca.SX.eye(2)) / 2, A0, p[9], p[10], p[11]


def _svk_density(Eg, E_Y, nu):
    """mu tr(E^2) + lam/2 (tr E)^2, Pa (energy per unit reference volume)."""
    mu, lam = lame_plane_stress(E_Y, nu)
    trE = Eg[0, 0] + Eg[1, 1]
    trE2 = Eg[0, 0] ** 2 + Eg[1, 1] ** 2 + 2 * Eg[0, 1] * Eg[1, 0]
    return mu * trE2 + lam / 2 * trE**2


@functools.lru_cache(maxsize=None)
def svk_triangle_kernel() -> ca.Function:
    """(x (9, 1) current m, p = [X0 (9) m; E Pa; nu; t m]) -> strain energy, J."""
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 12)
    Eg, A0, E_Y, nu, t = _green_strain(x, p)
    return make_kernel("svk_triangle", x, p, A0 * t * _svk_density(Eg, E_Y, nu))


@functools.lru_cache(maxsize=None)
def tension_field_triangle_kernel() -> ca.Function:
    """Relaxed (wrinkling) SVK energy, J; inputs as `svk_triangle_kernel`."""
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 12)
    Eg, A0, E_Y, nu, t = _green_strain(x, p)
    half_tr = (Eg[0, 0] + Eg[1, 1]) / 2
    disc = ((Eg[0, 0] - Eg[1, 1]) / 2) ** 2 + Eg[0, 1] ** 2
    # disc = 0 (equal principal strains, e.g. the reference) is always taut or
    # slack, never wrinkled: guard the sqrt there, whose derivative would be
    # infinite in the unused wrinkled branch and turn reverse mode NaN.
    r = ca.sqrt(ca.if_else(disc > 0, disc, 1.0))
    e1, e2 = half_tr + r, half_tr - r
    taut = ca.logic_or(disc <= 0, e2 + nu * e1 > 0)
    W = ca.if_else(
        e1 <= 0, 0.0, ca.if_else(taut, _svk_density(Eg, E_Y, nu), E_Y * e1**2 / 2)
    )
    return make_kernel("tension_field_triangle", x, p, A0 * t * W)


@functools.lru_cache(maxsize=None)
def _energy_grad_map(kernel: ca.Function, n_faces: int) -> ca.Function:
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", kernel.size1_in(1))
    W = kernel(x, p)
    f = ca.Function(kernel.name() + "_energy_grad", [x, p], [W, ca.gradient(W, x)])
    return f.map(n_faces)


def mesh_energy_and_forces(kernel: ca.Function, X, faces, X0, numbers):
    """(summed energy J, nodal forces (n, 3) N = -dW/dX) of a triangle kernel of this
    module's layout (x current (9), p = [X0 (9); numbers]) over a mesh.

    X, X0 : (n, 3) current and reference vertices, m; faces : (m, 3) int; numbers: the
    kernel's numbers after X0 (e.g. E Pa, nu, t m), each a scalar or (m,) per face.
    """
    X = np.asarray(X, float)
    faces = np.asarray(faces, int)
    m = len(faces)
    xs = X[faces].reshape(m, 9).T
    mat = np.array([np.broadcast_to(np.asarray(v, float), (m,)) for v in numbers])
    ps = np.vstack([np.asarray(X0, float)[faces].reshape(m, 9).T, mat])
    W, g = _energy_grad_map(kernel, m)(xs, ps)
    g = np.asarray(g).T.reshape(-1, 3)  # (3 m, 3), row 3e + a: vertex a of face e
    forces = np.zeros((len(X), 3))
    np.add.at(forces, faces.ravel(), -g)
    return float(np.sum(np.asarray(W))), forces


def svk_energy_and_forces(X, faces, X0, E, nu, t, relaxed: bool = False):
    """(total strain energy J, nodal forces (n, 3) N = -dW/dX) of a triangle mesh.

    X, X0 : (n, 3) current and reference vertices, m; faces : (m, 3) int;
    E (Pa), nu, t (m): scalars or (m,) per face. relaxed: tension-field energy.
    """
    k = tension_field_triangle_kernel() if relaxed else svk_triangle_kernel()
    return mesh_energy_and_forces(k, X, faces, X0, (E, nu, t))


def svk_forces(X, faces, X0, E, nu, t, relaxed: bool = False):
    """Nodal forces (n, 3), N: minus the gradient of the summed SVK energy."""
    return svk_energy_and_forces(X, faces, X0, E, nu, t, relaxed)[1]


def svk_energy(X, faces, X0, E, nu, t, relaxed: bool = False):
    """Summed SVK strain energy of a triangle mesh, J."""
    return svk_energy_and_forces(X, faces, X0, E, nu, t, relaxed)[0]
