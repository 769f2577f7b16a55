"""Axis pressure, rebound gaps, the layer integral and the excess bridge.

Equation numbers are those of Donahue et al. (2010). SI units throughout;
all functions broadcast over numpy arrays.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from cradle.physics.constants import P_ATM, XR_PREFACTOR_EQ12


def reduced(q1: float, q2: float) -> float:
    """Reduced quantity q1 q2 / (q1 + q2) (reduced mass, reduced radius); a wall's infinite
    mass or radius gives its limit, the other body's own value."""
    if math.isinf(q2):
        return q1
    if math.isinf(q1):
        return q2
    return q1 * q2 / (q1 + q2)


def theta_pair(E1: float, nu1: float, E2: float, nu2: float) -> float:
    """Elastic constant of eq 13, 1/Pa, with the erratum corrected.

    theta = (1 - nu1^2)/(pi E1) + (1 - nu2^2)/(pi E2), i.e. 2(1 - nu^2)/(pi E)
    for like spheres. The paper prints pi E^2, which is not 1/pressure.
    """
    return (1.0 - nu1**2) / (math.pi * E1) + (1.0 - nu2**2) / (math.pi * E2)


def axis_pressure(
    x: npt.ArrayLike, v: npt.ArrayLike, viscosity: float, reduced_radius: float, x_max: float, p_atm: float = P_ATM
) -> npt.NDArray[np.float64]:
    """Eq 5 at r = 0: absolute pressure on the axis, Pa."""
    x = np.asarray(x, dtype=float)
    return 3.0 * viscosity * reduced_radius * np.asarray(v) / x**2 * (1.0 - (x / x_max) ** 2) + p_atm


def glass_transition_gap(
    v: npt.ArrayLike,
    viscosity: float,
    reduced_radius: float,
    x_max: float,
    p_gt: float | npt.NDArray[np.float64],
    p_atm: float = P_ATM,
) -> npt.NDArray[np.float64]:
    """Eq 11: the gap at which the axis pressure of eq 5 reaches p_gt, m."""
    q = 3.0 * viscosity * reduced_radius * np.maximum(np.asarray(v, dtype=float), 0.0)
    if math.isinf(x_max):
        return np.sqrt(q / (p_gt - p_atm))
    return np.sqrt(q * x_max**2 / ((p_gt - p_atm) * x_max**2 + q))


def elastohydrodynamic_coefficient(
    theta: float, viscosity: float, reduced_radius: float, prefactor: float = XR_PREFACTOR_EQ12
) -> float:
    """c of eq 12, x_r = (c v)^{2/5}: c = prefactor pi theta mu a~^{3/2} / sqrt 2, m^{5/2} s / m."""
    return prefactor * math.pi * theta * viscosity * reduced_radius**1.5 / math.sqrt(2.0)


def elastohydrodynamic_gap_of(
    coefficient: float, v: float | npt.NDArray[np.float64]
) -> float | npt.NDArray[np.float64]:
    """Eq 12 with its coefficient ``c`` (:func:`elastohydrodynamic_coefficient`) known: x_r = (c v)^{2/5}, m.

    ``v`` >= 0 (m/s); plain floats stay plain floats, so the solvers can call it per step.
    """
    return (coefficient * v) ** 0.4


def elastohydrodynamic_gap(
    v: npt.ArrayLike, theta: float, viscosity: float, reduced_radius: float, prefactor: float = XR_PREFACTOR_EQ12
) -> float | npt.NDArray[np.float64]:
    """Eq 12: x_r = (prefactor pi theta mu a~^{3/2} v / sqrt 2)^{2/5}, m (v < 0 counts as 0).

    ``prefactor`` is 3 in eq 12 (v the pair's initial relative speed) and 6 in
    the modified Davis-Rager-Good (2002) model (v instantaneous).
    """
    c = elastohydrodynamic_coefficient(theta, viscosity, reduced_radius, prefactor)
    return elastohydrodynamic_gap_of(c, np.maximum(np.asarray(v, dtype=float), 0.0))


def layer_integral(xa: npt.ArrayLike, xb: npt.ArrayLike, x_max: float) -> npt.NDArray[np.float64]:
    """I(a, b) = int_a^b (1 - s/x_max)^2 / s ds (physics-notes section 1).

    The velocity change across a gap interval in units of K = 6 pi mu a~^2/m~.
    """
    xa = np.asarray(xa, dtype=float)
    xb = np.asarray(xb, dtype=float)
    out = np.log(xb / xa)
    if not math.isinf(x_max):
        out = out - 2.0 * (xb - xa) / x_max + (xb**2 - xa**2) / (2.0 * x_max**2)
    return out


def layer_integral_log(ua: npt.ArrayLike, ub: npt.ArrayLike, x_max: float) -> npt.NDArray[np.float64]:
    """``layer_integral`` with the gaps given as logarithms (no underflow)."""
    out = np.asarray(ub, dtype=float) - np.asarray(ua, dtype=float)
    if not math.isinf(x_max):
        xa = np.exp(ua)
        xb = np.exp(ub)
        out = out - 2.0 * (xb - xa) / x_max + (xb**2 - xa**2) / (2.0 * x_max**2)
    return out


# ----------------------------------------------------------------- excess liquid in the bridge


def _cap_depth(h: npt.ArrayLike, a: float) -> npt.NDArray[np.float64]:
    """delta = a - sqrt(a^2 - h^2/4): depth of the spherical cap cut by the bridge."""
    h = np.asarray(h, dtype=float)
    return a - np.sqrt(a**2 - h**2 / 4.0)


def indented_cylinder_volume(h: npt.ArrayLike, a: float, x0: float) -> npt.NDArray[np.float64]:
    """Eq 6: V_cyl,ind = V_cyl - 2 V_cap, m^3 (bridge of height h between spheres of radius a)."""
    d = _cap_depth(h, a)
    v_cyl = np.asarray(h) ** 2 / 4.0 * math.pi * (2.0 * d + x0)
    v_cap = math.pi / 3.0 * (3.0 * a - d) * d**2
    return v_cyl - 2.0 * v_cap


def cap_area(h: npt.ArrayLike, a: float) -> npt.NDArray[np.float64]:
    """Eq 7: area of one spherical cap of the bridge, m^2."""
    return 2.0 * math.pi * a * _cap_depth(h, a)


def excess_thickness(h: npt.ArrayLike, a: float, x0: float) -> npt.NDArray[np.float64]:
    """Eq 8: x_excess = V_cyl,ind / A_cap, the final 2-3 film thickness, m."""
    h = np.asarray(h, dtype=float)
    root = np.sqrt(a**2 - h**2 / 4.0)
    return (h**2 - 2.0 * a * (a - root) + 3.0 * x0 * (a + root)) / (6.0 * a)
