"""Physics shared by every method: the pose, the discretised system, exact hydrostatics.

pose.py          the rigid body's pose (world from body frame), numpy and CasADi alike
system.py        the discretised system: meshes, lumped masses, strap nodes
hydrostatics.py  exact hydrostatics of closed triangulated surfaces (numpy)
wave.py          a regular wave held still, and the hydrostatics beneath it
residuals.py     the independent checks of a solved state from its final geometry alone,
                 its waterplane GM and trim residual
rigid.py         the rigid system's equilibrium at a heel (free heave and trim): the
                 drainage method, and the upright start of nlp and relax

acceptance.py  when a solved state may be reported converged: the solver's word is not
               enough
fields.py      the fields of a solved state on its surfaces, straps and waterplane
               (numpy; no I/O)
"""
