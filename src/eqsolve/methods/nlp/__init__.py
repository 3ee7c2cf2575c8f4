"""The nlp method: each heel state a minimum of total potential under a heel constraint.

solver.py       the method (methods.skeleton hooks): start, states, records
ipopt.py        IPOPT on the NLP: cold and warm solves, halved steps that fail
api.py          solve_curve with partial settings completed from the registry
model.py        the NLP of one system: unknowns, element groups, constraints
assembly.py     element kernels summed into one CasADi NLP with an assembled Hessian
sensitivity.py  derivatives of a state with respect to the NLP parameters (KKT duals)

grid_contact.py  contact rows phi(y(x)) >= 0 against a sampled hull implicit (a mesh
                 hull)
heel_slope.py    dM/dheel of a converged nlp state, the slope the adaptive continuation
                 predicts with
ldl.py           symmetric indefinite factorisations with exact inertia: MUMPS, as IPOPT
                 uses it
stability.py     which equilibrium: the second-order check of an nlp heel state
stop.py          IPOPT's intermediate callback: stop the solve when the run has been
                 interrupted
"""
