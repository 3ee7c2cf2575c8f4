"""Contact forces of the nlp method: a bag pressed on a flat plate carries a contact
force equal to gauge pressure x contact area.

Physics. A membrane without bending stiffness is in normal equilibrium when
p_in - p_out = T1 k1 + T2 k2 (Laplace; T the membrane tensions, k the curvatures).
Where the skin lies flat on a rigid, frictionless plate, k1 = k2 = 0, so the plate's
contact pressure balances the gas gauge pressure alone, whatever the tensions are. The
footprint pressure of an inflated membrane is its inflation pressure, and the load
is p x footprint area. This is the pneumatic (membrane) part of the classical
footprint analysis of tyres and inflated rings pressed between flat plates (S. K.
Clark (ed.), Mechanics of Pneumatic Tires, NBS Monograph 122, 1971, section 5: the
contact pressure is the inflation pressure plus structural terms, which vanish for a
membrane without bending stiffness).

Set-up (tests/data/plate_on_cylinder_bag.toml). A box's flat bottom face (1300 kg)
rests along the top generator of one long cylinder bag (R 0.5 m, L 4 m, 10 kPa,
E t = 1 MN/m, bending_stiffness = 0, weightless skin) floating in water; four soft
cords hold the bag under the plate. Why a cylinder: it flattens without strain (it is
developable, and so is the staggered-ring cylinder mesh: every vertex's angle sum is
2 pi), so the contact is a flat band in in-plane tension. A sphere does not flatten
that way (a cap compresses in plane), and an earlier try with one put its contact on
5-12 nodes. The plate (2.5 m) is shorter than the bag so that the flat end caps stay
off it: their closed rims cannot flatten without in-plane compression. A first try
with the ends under the plate put ~90 % of the load on four end-rim nodes.

What is measured. The contact force on each node comes from the multiplier of its
contact row phi_hull(node) >= 0, computed as nlp.state_outcome does; the bag's total F
is checked against the record's contact_force_N. The contact area comes from the final
geometry alone. Nodes with phi < 10 um are on the plate, and every node with a contact
force is one of them. Then
  A_node  = sum over on-plate nodes of their lumped area (1/3 of each adjacent triangle)
  A_inner = area of the triangles with all three nodes on the plate
  A_outer = area of the triangles with at least one node on the plate
and p is the solved gauge pressure from the record. The band's edge is known only to
about one element. The last node on the plate is pulled down by the tilted first free
triangles, so it carries only about the contact-side half of its lumped area, and the
true edge lies between it and the first free node. Hence the checks:
  - every node inside the band (itself and all its neighbours on the flat face) carries
    exactly p x its lumped area, the discrete form of the result. Measured to 1e-8,
    2e-6, 7e-7 and 1e-5 at the four mesh sizes below: the IPOPT tolerance.
  - p A_inner <= F <= p A_outer (one element either side of the node-lumped band), and
    |F - p A_node| <= p (A_outer - A_inner) / 2 (half the edge strip);
  - F / (p A_node) - 1 shrinks as the mesh is refined (test_contact_error_shrinks_with_mesh).

Measured, F/(p A_node) - 1 as rel. err. (2 shared cores; wall = build + solve):

  h (m)  h/R   nodes  iters    F (N)   p (Pa)  A_node  A_inner A_outer  rel. err.  wall
  0.15   0.30    738     52  12594.4  10195.7  1.4444  1.0010  1.9073   -14.5 %     5 s
  0.10   0.20   1700     96  12597.4   9966.1  1.3699  1.0523  1.7126    -7.7 %    17 s
  0.075  0.15   2944    152  12599.2   9947.5  1.2840  1.0547  1.5279    -1.4 %    51 s
  0.05   0.10   6618    732  12596.7   9678.2  1.3115  1.1322  1.4952    -0.8 %   477 s

(0.05 m needs more than the default 300 IPOPT iterations and is not run by the tests.)
With membrane = "tension-field" (the same argument holds: the flat band's tensions
are in its plane whatever they are), solved from the SVK state (plate_contact):

  h (m)  nodes  iters    F (N)   p (Pa)  A_node  A_inner A_outer  rel. err.  band nodes
  0.15     738     11  12576.2   9957.2  1.4532  1.0138  1.9119   -13.1 %   f/(p a) to 1e-7
  0.10    1700     13  12579.7   9786.6  1.4437  1.1417  1.7541   -11.0 %   8e-7
  0.075   2944     20  12585.6   9711.6  1.3835  1.1564  1.6154    -6.3 %   3e-6

The gauge pressure is 2-2.4 % lower. At h = 0.15 the SVK state holds 23 % of the skin
in compression (second principal stress S2 < 0 on 341 of 1472 faces: 172 of the 198
faces touching the plate, 74 of the 170 end-cap faces, 95 others), S2 down to -3 times
the design hoop stress. The tension-field skin gives that up by wrinkling (535 faces
wrinkled, 27 slack), its potential is 390 J lower, and the bag takes more volume.
The edge nodes make up the error, so it is negative: they carry 40-99 % of p x their
lumped area. The nodes at the plate's rounded ends, where the bag's axial tension turns
over the edge, carry up to 1.7 x p x their lumped area. F itself is the box's weight
(12748.6 N) less the cords' pull (154 N up at h = 0.15), to 1e-9 relative
(test_contact_force_holds_the_box_up).
"""

from __future__ import annotations


import numpy as np
import pytest

from eqsolve.model.loader import load_problem
from generic import PLATE, plate_contact, with_bag_mesh, with_membrane

def relative_error(m) -> float:
    return m["F_normal"] / (m["p"] * m["A_node"]) - 1.0


def summary(m) -> str:
    r = -m["f"][m["interior"], 2] / (m["p"] * m["node_area"][m["interior"]]) - 1.0
    return (
        f"nodes {m['nodes']} iters {m['iterations']} {m['status']} F {m['F']:.1f} N "
        f"p {m['p']:.1f} Pa A_node {m['A_node']:.4f} A_inner {m['A_inner']:.4f} "
        f"A_outer {m['A_outer']:.4f} m2 F/(p A_node)-1 {relative_error(m):+.4f} "
        f"band nodes {m['on'].sum()} interior {m['interior'].sum()} "
        f"(f/(p a)-1 {r.min():+.1e}..{r.max():+.1e}) wall {m['wall_s']:.1f} s"
    )


def check_pressure_times_area(m):
    p, F = m["p"], m["F_normal"]
    assert p * m["A_inner"] <= F <= p * m["A_outer"], summary(m)
    assert abs(F - p * m["A_node"]) <= 0.5 * p * (m["A_outer"] - m["A_inner"]), summary(m)


# The Laplace argument holds whatever the membrane's in-plane tensions, so for both
# membrane laws (Bag.membrane); only the edge of the band differs.
LAWS = ("svk", "tension-field")


@pytest.fixture(scope="module", params=LAWS)
def plate(request):
    return plate_contact(with_membrane(load_problem(PLATE), request.param))


def test_contact_force_holds_the_box_up(plate):
    """The multipliers are forces: they sum to the record's contact_force_N, press along
    the plate's normal, act only on nodes that lie on the plate, and, the box being clear
    of the water, balance its weight together with the cords' pull."""
    m = plate
    assert m["F"] == pytest.approx(m["bag"]["contact_force_N"], rel=1e-9)
    assert np.allclose(m["F_world"], m["bag"]["contact_force_vector_N"], rtol=0, atol=1e-6 * m["F"])
    assert m["F_normal"] > 0.999 * m["F"]
    assert m["F_world"][2] < -0.99 * m["F"]  # downward on the bag, up on the box
    f = np.linalg.norm(m["f"], axis=1)
    assert f[~m["on"]].sum() < 1e-6 * m["F"]  # complementarity: no force off the plate
    assert m["hull_min_z"] > 0.0
    # The box: weight down, contact reaction up (-F_world), cords pulling it towards the bag.
    net = -m["F_world"] + m["cord_pull_world"] + np.array([0.0, 0.0, -m["box_weight"]])
    assert np.linalg.norm(net) < 1e-6 * m["box_weight"]
    assert np.linalg.norm(m["cord_pull_world"]) < 0.02 * m["F"]  # the cords only position


def test_band_nodes_carry_gauge_pressure_times_their_area(plate):
    """Inside the flat band each node's contact force is p x its lumped area: the membrane
    pulls only in the plate's plane there (Laplace with zero curvature)."""
    m = plate
    inner = m["interior"]
    assert inner.sum() >= 20, summary(m)
    fn = -m["f"][inner, 2]
    np.testing.assert_allclose(fn, m["p"] * m["node_area"][inner], rtol=1e-4)


def test_total_contact_force_is_pressure_times_area(plate):
    """F = p x contact area to within the band's one-element edge (h/R = 0.3 here):
    p A_inner <= F <= p A_outer, and |F - p A_node| <= p (A_outer - A_inner) / 2.
    Measured F/(p A_node) - 1 = -14.5 % (SVK), -13.1 % (tension-field), a bound of
    31 %."""
    m = plate
    check_pressure_times_area(m)
    assert -0.20 < relative_error(m) < 0.0, summary(m)


# |F/(p A_node) - 1| at h = 0.075 m, measured 1.4 % (SVK) and 6.3 % (tension-field):
# the bound of the finest mesh, the measured value with a margin.
FINEST_ERROR = {"svk": 0.03, "tension-field": 0.08}


@pytest.mark.slow
def test_contact_error_shrinks_with_mesh(plate):
    """F/(p A_node) - 1 at h = 0.15, 0.10, 0.075 m (h/R = 0.3, 0.2, 0.15): measured
    -14.5 %, -7.7 %, -1.4 % for SVK (and -0.8 % at 0.05 m, not run: 732 iterations,
    8 min), -13.1 %, -11.0 %, -6.3 % for the tension-field membrane. The error is of the
    order of the edge strip's share of the band, and it shrinks with that strip; each
    mesh also satisfies the one-element bracket. About 75 s (SVK), 150 s (tension-field)."""
    law = plate["law"]
    base = with_membrane(load_problem(PLATE), law)
    runs = [plate] + [
        plate_contact(with_bag_mesh(base, h), {"ipopt.max_iter": 1000}) for h in (0.10, 0.075)
    ]
    errors = [relative_error(m) for m in runs]
    strips = [(m["A_outer"] - m["A_inner"]) / m["A_node"] for m in runs]
    for m in runs:
        check_pressure_times_area(m)
        inner = m["interior"]
        np.testing.assert_allclose(-m["f"][inner, 2], m["p"] * m["node_area"][inner], rtol=1e-4)
    assert all(abs(b) < abs(a) for a, b in zip(errors, errors[1:], strict=False)), errors
    assert all(b < a for a, b in zip(strips, strips[1:], strict=False)), strips
    assert abs(errors[-1]) < FINEST_ERROR[law], errors


if __name__ == "__main__":  # python tests/test_methods_nlp_contact_plate.py [mesh sizes, m]
    import sys

    base = load_problem(PLATE)
    for h in [float(a) for a in sys.argv[1:]] or [0.15]:
        print(
            f"h {h}: {summary(plate_contact(with_bag_mesh(base, h), {'ipopt.max_iter': 1500}))}",
            flush=True,
        )
