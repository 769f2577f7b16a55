"""One phase of the two-body collision by numbalsoda's LSODA, compiled (see
:mod:`cradle.solvers.ode.peers` for the problem and how the events are found).

numbalsoda calls a C right-hand side (a numba ``cfunc``) from a numba-compiled wrapper of its
LSODA library; the wrapper holds the library's address, so the phase below cannot be cached on
disk (numba compiles it once per process). What it calls (event location, interpolation) is
cached, keyed on the sources whose compiled functions it calls, so that compile stays small.
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys

import numpy as np
from numba import carray, cfunc, njit

from cradle.physics import constants as _constants
from cradle.solvers import base as _base
from cradle.solvers.base import STATUS_CODE
from cradle.solvers.closed_form import kernel as _closed_form_kernel
from cradle.solvers.compiled.cache import cache_with_dependencies
from cradle.solvers.ode import compiled as _compiled
from cradle.solvers.ode import peers as _peers
from cradle.solvers.ode.compiled import Q_A
from cradle.solvers.ode.peers import event_values


def _lsoda_driver():
    """numbalsoda's LSODA driver module by itself. Importing the package runs its ``__init__``,
    which also imports its DOP853 and solve_ivp drivers; the latter compiles a numba function
    eagerly at import, about 10 s of CPU in every process, for a driver not used here."""
    if "numbalsoda.driver" in sys.modules:
        return sys.modules["numbalsoda.driver"]
    spec = importlib.util.find_spec("numbalsoda")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError("No module named 'numbalsoda'", name="numbalsoda")
    path = os.path.join(list(spec.submodule_search_locations)[0], "driver.py")
    driver_spec = importlib.util.spec_from_file_location("numbalsoda.driver", path)
    module = importlib.util.module_from_spec(driver_spec)
    sys.modules["numbalsoda.driver"] = module  # what `import numbalsoda` would reuse
    try:
        driver_spec.loader.exec_module(module)
    except BaseException:
        del sys.modules["numbalsoda.driver"]
        raise
    return module


_driver = _lsoda_driver()
lsoda, lsoda_sig = _driver.lsoda, _driver.lsoda_sig


# cached keyed also on the files whose compiled functions these call; before the decorators run
cache_with_dependencies(
    __file__, _peers.__file__, _compiled.__file__, _closed_form_kernel.__file__, _base.__file__, _constants.__file__
)
_CACHED = dict(cache=True)

_OK, _TIME_LIMIT, _FAILED = STATUS_CODE["ok"], STATUS_CODE["time_limit"], STATUS_CODE["solver_failed"]

#: Output times of a phase: 0, then FIRST_OUTPUT * GROWTH**k up to t_max (in x0/v0), integrated
#: CHUNK outputs per LSODA call; an interval in which an event changes sign is integrated again
#: with FINE outputs.
FIRST_OUTPUT, GROWTH, CHUNK, FINE = 1e-8, 1.2, 40, 64
#: LSODA's limit on steps per call.
MAX_STEPS = 1_000_000


@cfunc(lsoda_sig, cache=True)
def _rhs(t, u, du, p):
    """dX/dT = -V, dV/dT = -(1/St) V (1 - a X)^2 / X; p = (1/St, a, evaluation count)."""
    y = carray(u, (2,))
    dy = carray(du, (2,))
    par = carray(p, (3,))
    w = 1.0 - par[1] * y[0]
    dy[0] = -y[1]
    dy[1] = -par[0] * y[1] * w * w / y[0]
    par[2] += 1.0


RHS_ADDRESS = _rhs.address


@njit(**_CACHED)
def _crossed(g_old, g_new, direction):
    if direction > 0:
        return g_old <= 0.0 and g_new >= 0.0
    return g_old >= 0.0 and g_new <= 0.0


@njit(**_CACHED)
def _hermite(s, h, xa, va, xb, vb, inv_st, a):
    """Cubic Hermite state at ta + s h between (xa, va) and (xb, vb), slopes from the right-hand side."""
    wa, wb = 1.0 - a * xa, 1.0 - a * xb
    fxa, fva = -va, -inv_st * va * wa * wa / xa
    fxb, fvb = -vb, -inv_st * vb * wb * wb / xb
    s2, s3 = s * s, s * s * s
    h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1.0, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
    return (h00 * xa + h10 * h * fxa + h01 * xb + h11 * h * fxb, h00 * va + h10 * h * fva + h01 * vb + h11 * h * fvb)


@njit(**_CACHED)
def _locate(which, phase, h, xa, va, xb, vb, inv_st, a, q, v0, p_gt, xr, v_threshold, direction):
    """Bisection to rounding for the crossing of event ``which`` on the Hermite interpolant."""
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        X, V = _hermite(mid, h, xa, va, xb, vb, inv_st, a)
        g = event_values(phase, X, V, q, v0, p_gt, xr, v_threshold)[which]
        if (g >= 0.0) == (direction < 0):  # not yet crossed
            lo = mid
        else:
            hi = mid
    return hi


@njit(**_CACHED)
def _first_crossing(phase, sol, times, g_old0, g_old1, q, v0, p_gt, xr, v_threshold, d0, d1):
    """Index k of the first output whose event values crossed from those at k - 1 (0: none),
    and the event values at the last output scanned."""
    for k in range(1, times.size):
        g0, g1 = event_values(phase, sol[k, 0], sol[k, 1], q, v0, p_gt, xr, v_threshold)
        if _crossed(g_old0, g0, d0) or _crossed(g_old1, g1, d1):
            return k, g_old0, g_old1
        g_old0, g_old1 = g0, g1
    return 0, g_old0, g_old1


@njit
def _phase(funcptr, phase, X, V, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max):
    a = q[Q_A]
    data = np.array([inv_st, a, 0.0])
    d0, d1 = (-1, -1) if phase == 0 else (1, -1)
    n_out = 2 + max(0, int(math.ceil(math.log(max(t_max / FIRST_OUTPUT, 1.0)) / math.log(GROWTH))))
    grid = np.empty(n_out)
    grid[0] = 0.0
    m = 1
    for k in range(n_out - 1):
        tk = FIRST_OUTPUT * GROWTH**k
        if tk >= t_max:
            break
        grid[m] = tk
        m += 1
    grid[m] = t_max
    grid = grid[: m + 1]
    y = np.array([X, V])
    g_old0, g_old1 = event_values(phase, X, V, q, v0, p_gt, xr, v_threshold)
    i0 = 0
    while i0 < grid.size - 1:
        times = grid[i0 : min(i0 + CHUNK, grid.size - 1) + 1].copy()
        sol, ok = lsoda(funcptr, y, times, data, rtol, atol, MAX_STEPS)
        if not ok:
            return _FAILED, -1, y[0], y[1], int(data[2])
        k, ga0, ga1 = _first_crossing(phase, sol, times, g_old0, g_old1, q, v0, p_gt, xr, v_threshold, d0, d1)
        if k == 0:
            y = sol[-1].copy()
            g_old0, g_old1 = event_values(phase, y[0], y[1], q, v0, p_gt, xr, v_threshold)
            i0 += times.size - 1
            continue
        # the crossing interval again, on a fine output grid (from the state at its start)
        fine = np.linspace(times[k - 1], times[k], FINE + 1)
        ya = sol[k - 1].copy()
        sol_f, ok = lsoda(funcptr, ya, fine, data, rtol, atol, MAX_STEPS)
        j = 0
        if ok:
            j, ga0, ga1 = _first_crossing(phase, sol_f, fine, ga0, ga1, q, v0, p_gt, xr, v_threshold, d0, d1)
        if j == 0:  # the coarse interval itself
            xa, va, xb, vb, h = sol[k - 1, 0], sol[k - 1, 1], sol[k, 0], sol[k, 1], times[k] - times[k - 1]
        else:
            xa, va, xb, vb, h = sol_f[j - 1, 0], sol_f[j - 1, 1], sol_f[j, 0], sol_f[j, 1], fine[j] - fine[j - 1]
        gb0, gb1 = event_values(phase, xb, vb, q, v0, p_gt, xr, v_threshold)
        hit, theta = -1, 2.0
        if _crossed(ga0, gb0, d0):
            theta, hit = _locate(0, phase, h, xa, va, xb, vb, inv_st, a, q, v0, p_gt, xr, v_threshold, d0), 0
        if _crossed(ga1, gb1, d1):
            th = _locate(1, phase, h, xa, va, xb, vb, inv_st, a, q, v0, p_gt, xr, v_threshold, d1)
            if th < theta:
                theta, hit = th, 1
        Xe, Ve = _hermite(theta, h, xa, va, xb, vb, inv_st, a)
        return _OK, hit, Xe, Ve, int(data[2])
    return _TIME_LIMIT, -1, y[0], y[1], int(data[2])


def lsoda_phase(phase, X, V, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max):
    """One phase from (X, V) at T = 0: (status, event 0/1 or -1, X_e, V_e, nfev)."""
    return _phase(RHS_ADDRESS, phase, X, V, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max)
