"""Pressure-viscosity law of the films, compiled: the reduced pressure Q(P) = int_0^P mu0/mu(s) ds
and the fluidity dQ/dP (isoviscous, Barus, Roelands; formulas of :mod:`cradle.physics.piezoviscosity`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, no_cfunc_wrapper=True)
def _gammaincc_scaled(a, x):
    """Upper incomplete gamma Gamma(a, x) * exp(x) * x^(-a) for x > a + 1 (Lentz continued fraction)."""
    b = x + 1.0 - a
    c = 1.0 / 1e-300
    d = 1.0 / b
    h = d
    for i in range(1, 300):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        if abs(d) < 1e-300:
            d = 1e-300
        c = b + an / c
        if abs(c) < 1e-300:
            c = 1e-300
        d = 1.0 / d
        de = d * c
        h *= de
        if abs(de - 1.0) < 1e-15:
            break
    return h  # Gamma(a,x) = exp(-x) x^a h


@njit(cache=True, no_cfunc_wrapper=True)
def _roelands_tail(Cr, Zr, y):
    """int_y^inf exp(-Cr (s - 1)) s^(1/Zr - 1) ds for y >= 1 (upper incomplete gamma, scaled)."""
    a = 1.0 / Zr
    x = Cr * y
    if x > a + 1.0:
        # Gamma(a, x) exp(Cr) Cr^-a = exp(-x) x^a h exp(Cr) Cr^-a = exp(-Cr (y-1)) y^a h
        return math.exp(-Cr * (y - 1.0) + a * math.log(y)) * _gammaincc_scaled(a, x)
    # x <= a + 1: Gamma(a, x) = Gamma(a) - gamma(a, x), series for the lower part
    s = 1.0 / a
    term = s
    ap = a
    for _ in range(500):
        ap += 1.0
        term *= x / ap
        s += term
        if abs(term) < abs(s) * 1e-16:
            break
    lower = math.exp(-x + a * math.log(x)) * s  # gamma(a, x)
    full = math.exp(math.lgamma(a))
    return (full - lower) * math.exp(Cr - a * math.log(Cr))


_GL8_T = np.array(
    [
        0.019855071751231856,
        0.10166676129318664,
        0.2372337950418355,
        0.4082826787521751,
        0.5917173212478249,
        0.7627662049581645,
        0.8983332387068134,
        0.9801449282487681,
    ]
)
_GL8_W = np.array(
    [
        0.05061426814518813,
        0.11119051722668724,
        0.15685332293894363,
        0.18134189168918100,
        0.18134189168918100,
        0.15685332293894363,
        0.11119051722668724,
        0.05061426814518813,
    ]
)


@njit(cache=True, no_cfunc_wrapper=True)
def reduced_pressure(P, code, va, vb, vc):
    """(Q, dQ/dP) of the dimensionless gauge pressure P.

    code 0: isoviscous, Q = P. code 1: Barus mu/mu0 = exp(va P), Q = (1 - exp(-va P))/va.
    code 2: Roelands mu/mu0 = exp(va ((1 + P/vc)^vb - 1)) with va = ln(mu0/Pa s) + 9.67,
    vb = Z, vc = p_r / pressure scale; Q = vc/Z int_1^Y exp(-va (s-1)) s^(1/Z-1) ds,
    Y = (1 + P/vc)^Z. Negative P (tension below cavitation) uses the same law continued
    (Barus) or the isoviscous value (Roelands, whose base (1 + P/vc) would turn negative).
    """
    if code == 0:
        return P, 1.0
    if code == 1:
        ap = va * P
        if abs(ap) < 1e-8:
            return P * (1.0 - 0.5 * ap), 1.0 - ap
        e = math.exp(-ap)
        return -math.expm1(-ap) / va, e
    # Roelands
    if P <= 0.0:
        return P, 1.0
    Cr, Zr, pr = va, vb, vc
    L = math.expm1(Zr * math.log1p(P / pr))  # Y - 1 without cancellation (Z can be tiny)
    Y = 1.0 + L
    fl = math.exp(-Cr * L)  # mu0/mu
    if Cr * L < 2.0:
        # smooth integrand over [1, Y]: 8-point Gauss-Legendre in s
        acc = 0.0
        e1 = 1.0 / Zr - 1.0
        for q in range(8):
            u = L * _GL8_T[q]
            acc += _GL8_W[q] * math.exp(-Cr * u + e1 * math.log1p(u))
        return pr / Zr * L * acc, fl
    return pr / Zr * (_roelands_tail(Cr, Zr, 1.0) - _roelands_tail(Cr, Zr, Y)), fl


@njit(cache=True, no_cfunc_wrapper=True)
def log_viscosity_ratio(P, code, va, vb, vc):
    """ln(mu/mu0) at the dimensionless gauge pressure P, computed in log space (finite for every
    finite P: no exp of the rise is taken). Same laws and continuations as ``reduced_pressure``."""
    if code == 0:
        return 0.0
    if code == 1:
        return va * P
    if P <= 0.0:
        return 0.0
    return va * math.expm1(vb * math.log1p(P / vc))
