"""The pose of the rigid body (docs/reference.md, frames and signs), for numpy and CasADi alike.

X = Rx(heel) . Ry(trim) . (x - G) + (0, 0, h), angles in radians here.
"""

from __future__ import annotations

import numpy as np


def rotation(heel, trim, lib=np):
    """Rx(heel) @ Ry(trim), (3, 3). `lib` is numpy or casadi (then a 3x3 SX/MX)."""
    ch, sh = lib.cos(heel), lib.sin(heel)
    ct, st = lib.cos(trim), lib.sin(trim)
    rows = [
        [ct, 0.0, st],
        [sh * st, ch, -sh * ct],
        [-ch * st, sh, ch * ct],
    ]
    if lib is np:
        return np.array(rows, dtype=float)
    return lib.vertcat(*[lib.horzcat(*r) for r in rows])


def body_to_world(points, heel, trim, h, G):
    """World coordinates (n, 3) of body-frame points (n, 3), m; angles in rad."""
    R = rotation(heel, trim)
    return (np.asarray(points, float) - np.asarray(G, float)) @ R.T + np.array([0.0, 0.0, h])


def world_to_body(points, heel, trim, h, G):
    """Inverse of body_to_world."""
    R = rotation(heel, trim)
    return (np.asarray(points, float) - np.array([0.0, 0.0, h])) @ R + np.asarray(G, float)


def trim_is_yaw(heel) -> bool:
    """True at heel = +-90 deg (rad here): the body's transverse axis is vertical, so
    Ry(trim) turns the body about the vertical and the potential does not depend on
    trim. Every method then holds trim at 0: the body's x axis is level at any trim
    there, and at trim 0 the righting moment is the moment about the body's own
    longitudinal axis (docs/theory.md, "Heel 90 deg")."""
    return abs(abs(float(heel)) - np.pi / 2) < 1e-9
