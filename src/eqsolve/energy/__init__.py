"""Per-element energy kernels, one module per physical term (docs/theory-energy.md).

hydrostatic, rigid_hydrostatics, wave (the water); gas (with its laws, GAS_LAWS);
membrane and tension_field (the membrane laws' kernels, registered in membrane_laws);
bending (optional); strap; gravity. terms registers the terms of a bag's nodes that
nlp sums and relax differentiates (membrane, bending, gravity). The calling convention
(x, p) -> scalar and `with_derivatives` are in `common`.

contact.py  contact of a flexible bag's nodes with the hull: the gap and its penalty
"""
