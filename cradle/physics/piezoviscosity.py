"""Pressure-dependent viscosity of the film liquid: Barus and Roelands laws (SI units).

p is the gauge pressure p_abs - p_atm [Pa]; mu0 the viscosity at atmospheric pressure [Pa s];
alpha the pressure-viscosity coefficient [1/Pa] (the initial slope d ln mu / dp).

* Barus: mu(p) = mu0 exp(alpha p).
* Roelands: mu(p) = mu0 exp{(ln(mu0 / 1 Pa s) + 9.67) [(1 + p/p_r)^Z - 1]}, p_r = 1.96e8 Pa,
  with the pressure-viscosity index Z = alpha p_r / (ln mu0 + 9.67), so that both laws have the
  same slope alpha at p = 0. Roelands grows more slowly than Barus at high pressure (Z < 1).
  The constants 9.67 and 1.96e8 Pa are Roelands' (1966) universal values.
* Reduced pressure: q(p) = int_0^p mu0/mu(s) ds. The Reynolds flux h^3 dp/dr / (12 mu) equals
  h^3 dq/dr / (12 mu0), so the film solver works with q. For Barus q = (1 - exp(-alpha p))/alpha,
  bounded by 1/alpha: as q -> 1/alpha the pressure diverges (the film "solidifies").

The solver evaluates the same formulas in compiled form
(:func:`cradle.solvers.ehd.films.reduced_pressure`) in the dimensionless variables that
:func:`dimensionless_law` returns; this module is the reference they are tested against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from cradle.errors import CradleInputError

ROELANDS_P_R_PA = 1.96e8  #: Roelands' reference pressure p_r [Pa]
ROELANDS_LN_MU_INF = 9.67  #: -ln(mu_inf / 1 Pa s), Roelands' asymptotic viscosity 6.31e-5 Pa s
LAWS = ("barus", "roelands")

# integer codes of the compiled kernel (cradle.solvers.ehd.films.VISC_*)
_CODE = {"isoviscous": 0, "barus": 1, "roelands": 2}


@dataclass(frozen=True)
class ViscosityLaw:
    """A pressure-viscosity law: ``law`` in LAWS, ``alpha_per_Pa`` >= 0 (0: isoviscous)."""

    law: str
    alpha_per_Pa: float

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise CradleInputError("viscosity_law", f"unknown law {self.law!r}; allowed: {', '.join(LAWS)}")
        a = self.alpha_per_Pa
        if not (isinstance(a, (int, float, np.floating)) and math.isfinite(a) and a >= 0):
            raise CradleInputError("pressure_viscosity_coefficient", f"must be a finite number >= 0 (1/Pa), got {a!r}")


def barus_viscosity(p_Pa: npt.ArrayLike, mu0_Pa_s: float, alpha_per_Pa: float) -> npt.NDArray[np.float64]:
    """mu0 exp(alpha p) [Pa s]."""
    return mu0_Pa_s * np.exp(alpha_per_Pa * np.asarray(p_Pa, float))


def roelands_index(mu0_Pa_s: float, alpha_per_Pa: float) -> float:
    """Z = alpha p_r / (ln mu0 + 9.67): the index that matches Barus' slope at p = 0."""
    c = math.log(mu0_Pa_s) + ROELANDS_LN_MU_INF
    if not c > 0:
        raise CradleInputError("viscosity_Pa_s", f"Roelands needs ln(mu0) + 9.67 > 0, got mu0 = {mu0_Pa_s!r} Pa s")
    return alpha_per_Pa * ROELANDS_P_R_PA / c


def roelands_viscosity(p_Pa: npt.ArrayLike, mu0_Pa_s: float, alpha_per_Pa: float) -> npt.NDArray[np.float64]:
    """mu0 exp{(ln mu0 + 9.67)[(1 + p/p_r)^Z - 1]} [Pa s] (p >= 0)."""
    c = math.log(mu0_Pa_s) + ROELANDS_LN_MU_INF
    z = roelands_index(mu0_Pa_s, alpha_per_Pa)
    p = np.asarray(p_Pa, float)
    return mu0_Pa_s * np.exp(c * ((1.0 + p / ROELANDS_P_R_PA) ** z - 1.0))


def viscosity(law: ViscosityLaw, p_Pa: npt.ArrayLike, mu0_Pa_s: float) -> npt.NDArray[np.float64]:
    """mu(p) of ``law`` [Pa s]."""
    if law.law == "barus":
        return barus_viscosity(p_Pa, mu0_Pa_s, law.alpha_per_Pa)
    return roelands_viscosity(p_Pa, mu0_Pa_s, law.alpha_per_Pa)


def log_viscosity_ratio(law: ViscosityLaw, p_Pa: npt.ArrayLike, mu0_Pa_s: float) -> np.ndarray:
    """ln(mu(p)/mu0), computed in log space: finite for every finite p, where mu itself
    overflows once the rise passes ~709 e-folds. Barus: alpha p; Roelands (p >= 0):
    (ln mu0 + 9.67)((1 + p/p_r)^Z - 1), with (1 + p/p_r)^Z - 1 = expm1(Z log1p(p/p_r))."""
    p = np.asarray(p_Pa, float)
    if law.law == "barus":
        return law.alpha_per_Pa * p
    if law.alpha_per_Pa == 0.0:
        return np.zeros_like(p)
    c = math.log(mu0_Pa_s) + ROELANDS_LN_MU_INF
    z = roelands_index(mu0_Pa_s, law.alpha_per_Pa)
    return c * np.expm1(z * np.log1p(p / ROELANDS_P_R_PA))


def reduced_pressure(law: ViscosityLaw, p_Pa: float, mu0_Pa_s: float) -> float:
    """q(p) = int_0^p mu0/mu(s) ds [Pa]: closed form for Barus, adaptive quadrature for Roelands."""
    a = law.alpha_per_Pa
    if a == 0.0:
        return float(p_Pa)
    if law.law == "barus":
        return float(-math.expm1(-a * p_Pa) / a)
    from scipy.integrate import quad  # here: importing cradle should not import scipy.integrate

    val, _ = quad(
        lambda s: mu0_Pa_s / float(roelands_viscosity(s, mu0_Pa_s, a)), 0.0, p_Pa, limit=400, epsabs=0.0, epsrel=1e-12
    )
    return float(val)


def dimensionless_law(law: ViscosityLaw, mu0_Pa_s: float, pressure_scale_Pa: float) -> tuple[int, float, float, float]:
    """(code, a, b, c) of the compiled kernel for pressures in units of ``pressure_scale_Pa``.

    Barus: a = alpha * scale (the group alpha* of physics-notes 5b). Roelands: a = ln mu0 + 9.67,
    b = Z, c = p_r / scale. alpha = 0 gives the isoviscous code for either law.
    """
    if law.alpha_per_Pa == 0.0:
        return (0, 0.0, 0.0, 0.0)
    if law.law == "barus":
        return (_CODE["barus"], law.alpha_per_Pa * pressure_scale_Pa, 0.0, 0.0)
    c = math.log(mu0_Pa_s) + ROELANDS_LN_MU_INF
    return (_CODE["roelands"], c, roelands_index(mu0_Pa_s, law.alpha_per_Pa), ROELANDS_P_R_PA / pressure_scale_Pa)
