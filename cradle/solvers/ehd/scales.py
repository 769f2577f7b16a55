"""Dimensionless groups and rigid-film reference values of the EHD model (SI inputs).

The scalings are derived in docs/ehd.md; :mod:`cradle.solvers.ehd.collision` and
:mod:`cradle.solvers.ehd.three_body` build their scaled systems from them.
"""

from __future__ import annotations

import math

__all__ = [
    "ehd_epsilon",
    "ehd_pressure_scale",
    "ehd_stokes",
    "ehd_theta",
    "rigid_layer_integral",
    "rigid_lubrication_force",
]


def ehd_theta(E1: float, nu1: float, E2: float | None = None, nu2: float | None = None) -> float:
    """theta = (1-nu1^2)/(pi E1) + (1-nu2^2)/(pi E2) [1/Pa] (like spheres: 2(1-nu^2)/(pi E))."""
    if E2 is None:
        E2, nu2 = E1, nu1
    for name, val in (("E1", E1), ("E2", E2)):
        if not val > 0:
            raise ValueError(f"{name} = {val!r}: Young's modulus must be > 0")
    return (1.0 - nu1**2) / (math.pi * E1) + (1.0 - nu2**2) / (math.pi * E2)


def ehd_stokes(v0: float, reduced_mass_kg: float, reduced_radius_m: float, viscosity_Pa_s: float) -> float:
    """St = m v0 / (6 pi mu a^2) with the reduced mass and reduced radius."""
    return reduced_mass_kg * v0 / (6.0 * math.pi * viscosity_Pa_s * reduced_radius_m**2)


def ehd_epsilon(v0: float, reduced_radius_m: float, viscosity_Pa_s: float, theta_per_Pa: float, x0_m: float) -> float:
    """eps = 4 theta mu v0 a^(3/2) / x0^(5/2) (elasticity parameter)."""
    return 4.0 * theta_per_Pa * viscosity_Pa_s * v0 * reduced_radius_m**1.5 / x0_m**2.5


def ehd_pressure_scale(v0: float, reduced_radius_m: float, viscosity_Pa_s: float, x0_m: float) -> float:
    """Pressure scale mu v0 a / x0^2 [Pa]."""
    return viscosity_Pa_s * v0 * reduced_radius_m / x0_m**2


def rigid_lubrication_force(
    v: float, x: float, reduced_radius_m: float, viscosity_Pa_s: float, x_max: float | None = None
) -> float:
    """6 pi mu a^2 v / x, times (1 - x/x_max)^2 for a finite layer (paper eq. 4)."""
    f = 6.0 * math.pi * viscosity_Pa_s * reduced_radius_m**2 * v / x
    if x_max is not None:
        f *= (1.0 - x / x_max) ** 2
    return f


def rigid_layer_integral(x: float, x0: float = 1.0) -> float:
    """I(x, x0) = int_x^x0 (1 - s/x0)^2 / s ds (physics-notes section 1)."""
    return math.log(x0 / x) - 2.0 * (x0 - x) / x0 + (x0**2 - x**2) / (2.0 * x0**2)
