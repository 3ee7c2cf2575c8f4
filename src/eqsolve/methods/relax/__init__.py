"""The relax method: the source paper's damped pressure method, run to rest.

solver.py    the method (methods.skeleton hooks): step plan, states, records
api.py       solve_curve with partial settings completed from the registry
model.py     the forces of the damped pressure method (numpy)
kernels.py   the CasADi evaluations of one time step
dynamics.py  explicit central-difference time stepping with element damping
"""
