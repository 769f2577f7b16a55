"""Brent's root finder, compiled, in reverse communication: the caller evaluates the function.

scipy's ``brentq`` (its C code, ``zeros.c``) step for step, so that a compiled integrator locates
an event where ``solve_ivp`` would. The function to bracket is the caller's (an event function
along an integrator's dense output, with arguments that differ between integrators), so this
module never calls it: :func:`brent_start` and :func:`brent_step` say where to evaluate next and
the caller writes the value into the state::

    state = np.empty(BRENT_STATE_SIZE)
    done, x = brent_start(state, xa, xb, fa, fb)
    steps = 1
    while not done and steps < max_steps:
        state[BRENT_F] = f(x)
        done, x = brent_step(state)
        steps += 1

``fa`` and ``fb`` must be of opposite sign or zero. Tolerances as ``solve_ivp``'s event location:
xtol = rtol = 4 eps.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from cradle.solvers.compiled.cache import cache_as_group

cache_as_group([__file__])

#: never a C callback: no C-callable wrapper
kernel = njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)

_EPS = float(np.finfo(float).eps)
XTOL = 4.0 * _EPS
RTOL = 4.0 * _EPS

#: slots of the state array: previous and current iterate, the bracketing point, their values,
#: the previous and the current step
_XPRE, _XCUR, _XBLK, _FPRE, BRENT_F, _FBLK, _SPRE, _SCUR = range(8)
BRENT_STATE_SIZE = 8


@kernel
def brent_start(state, xa, xb, fa, fb):
    """Begin on [xa, xb] with f(xa) = fa, f(xb) = fb; returns (done, x) as :func:`brent_step`."""
    for i in range(BRENT_STATE_SIZE):
        state[i] = 0.0
    state[_XPRE] = xa
    state[_XCUR] = xb
    state[_FPRE] = fa
    state[BRENT_F] = fb
    if fa == 0.0:
        return True, xa
    if fb == 0.0:
        return True, xb
    return brent_step(state)


@kernel
def brent_step(state):
    """One step from the value ``state[BRENT_F]`` at the current iterate: (True, root) when the
    bracket is within tolerance, else (False, the next point to evaluate)."""
    xpre, xcur, xblk = state[_XPRE], state[_XCUR], state[_XBLK]
    fpre, fcur, fblk = state[_FPRE], state[BRENT_F], state[_FBLK]
    spre, scur = state[_SPRE], state[_SCUR]
    if fpre != 0.0 and fcur != 0.0 and ((fpre < 0.0) != (fcur < 0.0)):
        xblk = xpre
        fblk = fpre
        spre = xcur - xpre
        scur = spre
    if abs(fblk) < abs(fcur):
        xpre = xcur
        xcur = xblk
        xblk = xpre
        fpre = fcur
        fcur = fblk
        fblk = fpre
    delta = (XTOL + RTOL * abs(xcur)) / 2.0
    sbis = (xblk - xcur) / 2.0
    if fcur == 0.0 or abs(sbis) < delta:
        return True, xcur
    if abs(spre) > delta and abs(fcur) < abs(fpre):
        if xpre == xblk:
            stry = -fcur * (xcur - xpre) / (fcur - fpre)
        else:
            dpre = (fpre - fcur) / (xpre - xcur)
            dblk = (fblk - fcur) / (xblk - xcur)
            stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
        if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
            spre = scur
            scur = stry
        else:
            spre = sbis
            scur = sbis
    else:
        spre = sbis
        scur = sbis
    xpre = xcur
    fpre = fcur
    if abs(scur) > delta:
        xcur += scur
    else:
        xcur += delta if sbis > 0.0 else -delta
    state[_XPRE], state[_XCUR], state[_XBLK] = xpre, xcur, xblk
    state[_FPRE], state[BRENT_F], state[_FBLK] = fpre, fcur, fblk
    state[_SPRE], state[_SCUR] = spre, scur
    return False, xcur
