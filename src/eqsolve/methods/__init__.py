"""The solution methods: one continuation skeleton, one module or package per method.

registry.py  the table of methods (name, solver, accepted settings) and solve_curve
records.py   what a method hands back per state and per curve
skeleton.py  what every method shares: the continuation in heel (ContinuationMethod,
             whose hooks a method implements), the typed state record, the failed
             state, the rigid-bag record, the world meshes
drainage.py  rigid bags, classical hydrostatics with free heave and trim
nlp/         minimum of total potential at fixed heel, CasADi/IPOPT
relax/       the source paper's damped pressure method (explicit pseudo-dynamics)
"""
