"""Lay out the bundled model's sixteen straps (prints the [[strap]] tables).

How problems/ac313_1to5.toml's strap anchors and attach points were computed
(docs/model.md, section 3). Each strap: the anchor seed is projected onto the
hull skin (phi = 0); the attach point is the point of the bag's design circle at
the strap's station that lies exactly one rest length (0.096 m, paper) from the
anchor, found by bisection on the azimuth between two given azimuths.

    python scripts/bundled_straps.py problems/ac313_1to5.toml
"""

import sys

import numpy as np

from eqsolve.geometry.implicit import hull_phi_numpy
from eqsolve.geometry.marching import project
from eqsolve.model.loader import load_problem

L0 = 0.096  # m, strap length (paper)
LEAN = 0.03  # m, anchor further from the bag's middle than the attach station (fore/aft hold)
STATION = 0.17  # m, attach stations at x_bag +- STATION

# (bag, [(anchor seed (y, z) on the starboard side, azimuth bracket (deg from the top,
# positive outboard) over which the attach point is searched), ...]). Port mirrored.
LAYOUT = {
    # front: in the nacelle pocket; anchors on the nacelle underside, near the fuselage
    # side and near the lip; attach points down the bag's flank (hangers: taut when the
    # bag hangs, slack when the water presses it into the pocket)
    "front": [((0.2377, 0.18), (-20.0, -90.0)), ((0.4325, 0.16), (20.0, 90.0))],
    # rear: below and outboard of the stub-wing tip. One hanger from the wing underside
    # to the bag's inboard flank, and one hold-down from the lower tip corner up and
    # outboard to the bag's top: the water lifts the bag, stretches the hold-down and
    # presses the bag inboard on the tip corner (nothing lies above the bag there).
    "rear": [((0.40, 0.11), (-70.0, -130.0)), ((0.47, 0.125), (-60.0, 0.0))],
}


def circle_point(c, r, x, theta, sign):
    """Point of the bag's design circle (axis x) at station x, azimuth theta from the top."""
    return np.array([x, c[1] + sign * r * np.sin(theta), c[2] + r * np.cos(theta)])


def attach_point(anchor, c, r, x, bracket, sign):
    a, b = np.radians(bracket)
    f = lambda t: np.linalg.norm(circle_point(c, r, x, t, sign) - anchor) - L0  # noqa: E731
    if f(a) * f(b) > 0:
        raise ValueError(f"no point at {L0} m on the bracket {bracket} (f = {f(a)}, {f(b)})")
    for _ in range(80):
        m = 0.5 * (a + b)
        a, b = (m, b) if f(a) * f(m) > 0 else (a, m)
    return circle_point(c, r, x, 0.5 * (a + b), sign)


def strap_tables(prob, layout=LAYOUT, log=None):
    """The [[strap]] tables of prob's bags, one string each, laid out by `layout` (keys
    "front" and "rear", values as in LAYOUT); |phi(anchor)| of each written to `log`."""
    hull = prob.body.hull
    phi = lambda p: hull_phi_numpy(hull, p)  # noqa: E731
    tables = []
    for bag in prob.bags:
        c = np.asarray(bag.center, float)
        sign = 1.0 if c[1] > 0 else -1.0
        kind = "front" if "front" in bag.name else "rear"
        for dx in (-STATION, STATION):
            for (ya, za), bracket in layout[kind]:
                seed = np.array([[c[0] + dx + np.sign(dx) * LEAN, sign * ya, za]])
                anchor = project(phi, seed, iters=20)[0]
                anchor[0] = seed[0, 0]  # keep the station; re-project in y, z only
                anchor = project(phi, anchor[None], iters=20)[0]
                att = attach_point(anchor, c, bag.radius, c[0] + dx, bracket, sign)
                tables.append("\n".join([
                    "[[strap]]",
                    f'bag = "{bag.name}"',
                    "anchor = [{:.4f}, {:.4f}, {:.4f}]".format(*anchor),
                    "attach = [{:.4f}, {:.4f}, {:.4f}]".format(*att),
                    "youngs_modulus = 3.0e9    # polyester webbing, docs/model.md",
                    "width = 0.075\nthickness = 0.002\nlength = 0.096\nmass = 0.003\n",
                ]))  # fmt: skip
                if log is not None:
                    print(f"# |phi(anchor)| = {abs(phi(anchor[None])[0]):.1e}", file=log)
    return tables


def main(path):
    prob = load_problem(path, check=False)
    for table in strap_tables(prob, LAYOUT, log=sys.stderr):
        print(table)


if __name__ == "__main__":
    main(sys.argv[1])
