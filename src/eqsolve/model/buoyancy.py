"""Reserve buoyancy of the flotation system (CS 27.751 / 29.751 (a)), from the model alone.

The regulation asks that the buoyancy of the floats exceed the buoyancy needed to
support the maximum weight by 50 % (a single float) or 60 % (several floats). The
figure here is

    reserve = rho * (sum of the design volumes of the intact bags) / total mass - 1

with rho the problem's water density (the rule's fresh water is rho = 1000: a file
for it says so), the design volume of a bag the volume its mesh encloses at the
design shape (what the results report as design_volume_m3) and the total mass
that of body, bags and straps (failed bags' masses included, their volume not).
The hull's own buoyancy is not counted: the rule is about the floats.
"""

from __future__ import annotations

from eqsolve.geometry import bag_mesh

# CS 27.751 / 29.751 (a): the margin by which the floats' buoyancy must exceed the
# buoyancy that supports the maximum weight, for reference beside the figure above.
CS_751A_RESERVE_SINGLE_FLOAT = 0.5
CS_751A_RESERVE_MULTIPLE_FLOATS = 0.6


def design_volumes(problem) -> dict[str, float]:
    """{bag name: m^3}, the enclosed volume of each intact bag's meshed design shape."""
    return {b.name: bag_mesh(b).enclosed_volume for b in problem.bags}


def reserve_buoyancy(problem) -> float:
    """rho * (total design volume of the intact bags) / total mass - 1 (dimensionless)."""
    volume = sum(design_volumes(problem).values())
    return problem.environment.water_density * volume / problem.total_mass - 1.0
