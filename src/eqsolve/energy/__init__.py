"""Per-element energy kernels, one module per physical term (docs/theory-energy.md).

hydrostatic, gas, membrane, strap, gravity, bending (optional); the calling
convention (x, p) -> scalar and `with_derivatives` are in `common`.
"""
