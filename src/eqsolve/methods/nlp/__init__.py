"""The nlp method: each heel state a minimum of total potential under a heel constraint.

solver.py       the continuation over heel, retries, the state record
model.py        the NLP of one system: unknowns, element groups, constraints
assembly.py     element kernels summed into one CasADi NLP with an assembled Hessian
sensitivity.py  derivatives of a state with respect to the NLP parameters (KKT duals)
"""
