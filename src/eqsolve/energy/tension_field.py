"""Tension-field (wrinkling) membrane: the relaxed St Venant-Kirchhoff energy, smoothed.

Fabric does not carry compression: where SVK would compress it, it wrinkles. The
relaxed energy (Pipkin, "The relaxed energy density for isotropic elastic
membranes", IMA J. Appl. Math. 36, 1986; Steigmann, "Tension-field theory",
Proc. R. Soc. Lond. A 429, 1990) of the plane-stress SVK law of
eqsolve.energy.membrane, with e1 >= e2 the principal Green strains of a
constant-strain triangle (docs/tension-field.md), is

    taut      S2 >= 0, i.e. e2 + nu e1 >= 0:  w = SVK
    wrinkled  e1 > 0 > e2 + nu e1:             w = E e1^2 / 2 (uniaxial tension along e1)
    slack     e1 <= 0:                         w = 0

(S2 = E/(1 - nu^2) (e2 + nu e1) is SVK's second principal stress). Because
SVK = E e1^2/2 + E/(2 (1 - nu^2)) (e2 + nu e1)^2, all three are one formula,

    w = E/2 <e1>^2 + E/(2 (1 - nu^2)) <e2 + nu e1>^2,      <z> = max(z, 0),

which is C1 with a Hessian that jumps at the switches and, through the square
root in e1, e2, a cone at equal principal strains (the reference state itself).

Regularisation, one width eps in strain (the kernel's 13th parameter):

    <z>  ->  sp(z) = eps ln(1 + exp(z / eps))                 (softplus)
    e1,2 = m +- sqrt(r^2 + eps^2),  m = tr E / 2,  r^2 = ((E11 - E22)/2)^2 + E12^2

The kernel is then C-infinity (no guard needed: the square root's argument is
>= eps^2), and its Hessian stays of the size of SVK's, whatever eps: the second
derivative of sp(z)^2 is at most 2.09 (2 for z^2) and the square root's
curvature 1/rho is multiplied by a stress of order E rho. What it costs, in
strain units (derived in docs/tension-field.md and tested):

- taut (both arguments > ~10 eps): the stress is SVK's to within eps e^(-z/eps)
  in strain: the rounded r^2 + eps^2 enters SVK's quadratic form in (m, r^2)
  affinely, so it shifts the energy by the constant E eps^2/(1 + nu) per unit
  volume and not the stress;
- wrinkled: e1 is over-estimated by (sqrt(r^2 + eps^2) - r) <= eps^2 / (2 r),
  r >= (1 + nu) e1 / 2, i.e. a relative stress error <= (eps/e1)^2 / (1 + nu);
- slack and compression: stress below E eps e^(-|e1|/eps);
- at rest (E = 0) a residual isotropic 2nd Piola-Kirchhoff stress of 0.58 E eps
  (nu = 0.3, `rest_tension`), the price of the rounded cone.

Pick eps well below the service strains (the design hoop strain p R / (E t)):
one per cent of it makes every error above below a per cent of the stress.

Kernel (cached, calling convention of eqsolve.energy.common):

tension_field_kernel()   x (9, 1) [x1; x2; x3] current, m;
                         p (13, 1) [X1; X2; X3 reference m; E Pa; nu -; t m; eps -]
                         -> energy, J

Over a mesh: `tension_field_energy_and_forces(X, faces, X0, E, nu, t, eps)` -> (J,
(n, 3) N), the kernel mapped over the faces; numpy: `principal_strains(X, faces, X0,
eps=0)` -> (e1, e2) per face, `wrinkle_state(X, faces, X0, nu)` -> per face 0 taut,
1 wrinkled, 2 slack (the exact, unsmoothed classification).
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from eqsolve.energy.common import make_kernel
from eqsolve.energy.membrane import mesh_energy_and_forces, reference_frame

TAUT, WRINKLED, SLACK = 0, 1, 2


def softplus(z, eps, lib=ca):
    """eps ln(1 + exp(z/eps)), overflow-free: max(z, 0) + eps ln(1 + exp(-|z|/eps)).

    The exponent is written with an if_else of two finite branches (never exp of a
    large positive number, which would be inf in the unused branch and NaN in
    reverse mode); at z = 0 the derivative is 1/2 from either side.
    """
    if lib is np:
        z = np.asarray(z, float)
        return np.maximum(z, 0.0) + eps * np.log1p(np.exp(-np.abs(z) / eps))
    neg_abs = ca.if_else(z > 0, -z, z)
    return ca.if_else(z > 0, z, 0.0) + eps * ca.log1p(ca.exp(neg_abs / eps))


def sigmoid(z, eps):
    """d softplus / dz = 1/(1 + exp(-z/eps)), numpy, overflow-free."""
    z = np.asarray(z, float)
    e = np.exp(-np.abs(z) / eps)
    return np.where(z > 0, 1.0 / (1.0 + e), e / (1.0 + e))


def _density(m, rho, E, nu, eps, lib=ca):
    """Smoothed relaxed energy per unit reference volume, Pa, of e1,2 = m +- rho."""
    z1 = m + rho
    z2 = (1 + nu) * m - (1 - nu) * rho  # e2 + nu e1
    s1, s2 = softplus(z1, eps, lib), softplus(z2, eps, lib)
    return E / 2 * s1**2 + E / (2 * (1 - nu * nu)) * s2**2


@functools.lru_cache(maxsize=None)
def tension_field_kernel() -> ca.Function:
    """(x (9, 1) current m, p = [X0 (9) m; E Pa; nu; t m; eps]) -> relaxed energy, J."""
    x = ca.SX.sym("x", 9)
    p = ca.SX.sym("p", 13)
    Dinv, A0 = reference_frame(p[0:3], p[3:6], p[6:9])
    Ds = ca.horzcat(x[3:6] - x[0:3], x[6:9] - x[0:3])
    F = ca.mtimes(Ds, Dinv)
    Eg = (ca.mtimes(F.T, F) - ca.SX.eye(2)) / 2
    E_Y, nu, t, eps = p[9], p[10], p[11], p[12]
    m = (Eg[0, 0] + Eg[1, 1]) / 2
    rho = ca.sqrt(((Eg[0, 0] - Eg[1, 1]) / 2) ** 2 + Eg[0, 1] ** 2 + eps**2)
    return make_kernel("tension_field_smooth_triangle", x, p,
                       A0 * t * _density(m, rho, E_Y, nu, eps))


def rest_tension(nu: float) -> float:
    """Residual isotropic 2nd Piola-Kirchhoff stress at E = 0, in units of E eps.

    From dw/dm / 2 at m = 0, rho = eps (docs/tension-field.md).
    """
    ln2 = np.log1p(np.exp(-1.0))
    sp1 = 1.0 + ln2  # softplus(eps) / eps
    s2 = float(softplus(-(1 - nu), 1.0, np))
    sig1 = float(sigmoid(1.0, 1.0))
    sig2 = float(sigmoid(-(1 - nu), 1.0))
    return 0.5 * (sp1 * sig1 + (1 + nu) / (1 - nu * nu) * s2 * sig2)


# ---- numpy ------------------------------------------------------------------


def _frames(X0, faces):
    """(Dinv (m, 2, 2), A0 (m,)) of the reference triangles, as membrane.reference_frame."""
    P = np.asarray(X0, float)[np.asarray(faces, int)]
    d1, d2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    l1 = np.linalg.norm(d1, axis=1)
    two_A0 = np.linalg.norm(np.cross(d1, d2), axis=1)
    b12 = np.einsum("ij,ij->i", d1, d2) / l1
    Dinv = np.zeros((len(P), 2, 2))
    Dinv[:, 0, 0] = 1 / l1
    Dinv[:, 0, 1] = -b12 / two_A0
    Dinv[:, 1, 1] = l1 / two_A0
    return Dinv, two_A0 / 2


def _kinematics(X, faces, X0):
    """(F (m, 3, 2), Green strain (m, 2, 2), Dinv, A0)."""
    Dinv, A0 = _frames(X0, faces)
    P = np.asarray(X, float)[np.asarray(faces, int)]
    Ds = np.stack([P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]], axis=2)  # (m, 3, 2)
    F = Ds @ Dinv
    Eg = (np.swapaxes(F, 1, 2) @ F - np.eye(2)) / 2
    return F, Eg, Dinv, A0


def principal_strains(X, faces, X0, eps: float = 0.0):
    """(e1, e2), (m,) each: principal Green strains per face, e1 >= e2 (eps rounds them
    as the kernel does; 0 gives the exact ones)."""
    _, Eg, _, _ = _kinematics(X, faces, X0)
    m = (Eg[:, 0, 0] + Eg[:, 1, 1]) / 2
    rho = np.sqrt(((Eg[:, 0, 0] - Eg[:, 1, 1]) / 2) ** 2 + Eg[:, 0, 1] ** 2 + eps**2)
    return m + rho, m - rho


def wrinkle_state(X, faces, X0, nu):
    """Per face TAUT (0), WRINKLED (1) or SLACK (2), by the exact (unsmoothed) criteria."""
    e1, e2 = principal_strains(X, faces, X0)
    nu = np.broadcast_to(np.asarray(nu, float), e1.shape)
    return np.where(e1 <= 0, SLACK, np.where(e2 + nu * e1 < 0, WRINKLED, TAUT))


def tension_field_energy_and_forces(X, faces, X0, E, nu, t, eps):
    """(total relaxed energy J, nodal forces (n, 3) N = -dW/dX) of a triangle mesh.

    X, X0: (n, 3) current and reference vertices, m; faces (m, 3) int; E (Pa), nu,
    t (m), eps (strain): scalars or (m,) per face. The kernel mapped over the faces.
    """
    return mesh_energy_and_forces(tension_field_kernel(), X, faces, X0, (E, nu, t, eps))
