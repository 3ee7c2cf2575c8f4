"""eqsolve: lateral static stability of a rigid body floating on flexible flotation bags.

    import eqsolve
    problem = eqsolve.load_problem("file.toml")      # or eqsolve.bundled_problem()
    curve = eqsolve.solve(problem, heels="0:5:90", method="nlp")

docs/api.md documents the API; docs/architecture.md the packages behind it.
"""

__version__ = "0.1.0"

from eqsolve.errors import InputError  # noqa: E402
from eqsolve.api import Curve, bundled_problem, load_problem, solve  # noqa: E402
from eqsolve.physics.wave import Wave  # noqa: E402

__all__ = ["Curve", "InputError", "Wave", "__version__", "bundled_problem", "load_problem",
           "solve"]
