"""eqsolve: lateral static stability of a rigid body floating on flexible flotation bags."""

__version__ = "0.1.0"
