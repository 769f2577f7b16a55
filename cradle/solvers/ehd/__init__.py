"""Formal elastohydrodynamics: scales, the half-space deformation operator, the two-body collision, its two-body adapter, the piezoviscous model, three bodies, and the compiled films."""
