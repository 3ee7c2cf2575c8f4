"""The nlp method: each heel state a minimum of total potential under a heel constraint.

solver.py       the method (methods.skeleton hooks): start, states, records
ipopt.py        IPOPT on the NLP: cold and warm solves, halved steps that fail
api.py          solve_curve with partial settings completed from the registry
model.py        the NLP of one system: unknowns, element groups, constraints
assembly.py     element kernels summed into one CasADi NLP with an assembled Hessian
sensitivity.py  derivatives of a state with respect to the NLP parameters (KKT duals)
"""
