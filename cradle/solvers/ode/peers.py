"""The two-body collision by the integrators a researcher would pick instead: SUNDIALS CVODE
(BDF and Adams, through ``scikit-sundae``) and LSODA compiled and called from numba
(``numbalsoda``).

The problem, the events and the decisions are those of the compiled Dormand-Prince 5(4)
(:mod:`cradle.solvers.ode.compiled`, whose event functions and criterion gap are used here): the
approach from (X, V) = (1, 1) ends at the largest active rebound gap reached from above
(rebound) or when V falls below ``v_threshold`` (agglomeration); the rebound from
(X_reb, -e_d V_reb) ends at X = x_f / x0 (separation) or when the outward speed falls below
``v_threshold``; each phase stops at ``t_max`` (status ``time_limit``).

CVODE locates the events itself (its rootfinding on the interpolant). numbalsoda's LSODA has no
events: a phase is integrated in chunks of output times (geometric in time), the events are
evaluated at every output, and the first interval in which one changes sign in its direction is
integrated again on a finer output grid; the crossing is then located on the cubic Hermite
interpolant of that sub-interval (states and right-hand sides at its ends), by bisection to
rounding. LSODA's outputs between its steps come from its own interpolation, so the output grid
costs no extra steps. The right-hand side of both is the analytic one; CVODE also gets the
analytic Jacobian (as the implicit ``solve_ivp`` methods of the ``ode`` solver do).

Method names in :class:`cradle.solvers.ode.solver.ODEOptions`: ``cvode_bdf``, ``cvode_adams`` and
``numbalsoda_lsoda`` (cradle.solvers.ode.solver.PEER_ODE_METHODS); the packages are optional (extra ``peers``). CVODE calls the Python
right-hand side (scikit-sundae's interface); the LSODA phases run compiled, one Python call per
phase.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.solvers.base import STATUS_CODE
from cradle.solvers.closed_form.kernel import lane_p_gt
from cradle.solvers.ode.compiled import (
    Q_A,
    Q_ED,
    Q_K,
    Q_OUTBOUND,
    Q_X0,
    Q_XF_X0,
    Q_XR_COEF,
    Q_XR_MODE,
    criterion_gap,
    pair_parameters,
)
from cradle.solvers.registry import resolve

_OK, _TIME_LIMIT, _FAILED = STATUS_CODE["ok"], STATUS_CODE["time_limit"], STATUS_CODE["solver_failed"]
_APPROACH, _REBOUND = 0, 1


@njit(cache=True, error_model="numpy", nogil=True)
def event_values(phase, X, V, q, v0, p_gt, xr, v_threshold):
    """The two terminal event functions of the phase (as the compiled DOPRI5's): approach: the
    rebound gap and the agglomeration speed, both crossed from above; rebound: x_f from below,
    the outward agglomeration speed from above."""
    if phase == _APPROACH:
        return X - criterion_gap(X, V, q, v0, p_gt, xr)[0], V - v_threshold
    return X - q[Q_XF_X0], -V - v_threshold


_DIRECTIONS = {_APPROACH: (-1, -1), _REBOUND: (1, -1)}


def _collision(integrate, q, v0, p_gt, rtol, atol, v_threshold, t_max):
    """One collision with the phase integrator ``integrate(phase, X, V, inv_st, q, v0, p_gt, xr,
    rtol, atol, v_threshold, t_max) -> (status, event 0/1 or -1, X_e, V_e, nfev)``; returns the
    tuple of :func:`cradle.solvers.ode.compiled.collision`."""
    x0 = q[Q_X0]
    inv_st = q[Q_K] / v0
    sep, agg, reb_gap, code, immediate = 0.0, True, math.nan, 0, False
    final_gap, phase, status, nfev = math.nan, 1, _OK, 0
    xr = (q[Q_XR_COEF] * v0) ** 0.4 if int(q[Q_XR_MODE]) == 1 else math.nan
    g0, c0 = criterion_gap(1.0, 1.0, q, v0, p_gt, xr)
    rebound, Xr, Vr = False, 1.0, 1.0
    if c0 != 0 and g0 >= 1.0:
        rebound, immediate, code = True, True, int(c0)
    else:
        stt, ev, Xe, Ve, nf = integrate(_APPROACH, 1.0, 1.0, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max)
        nfev += nf
        if stt != _OK:
            status, final_gap = stt, Xe * x0
        elif ev == 0:
            rebound, Xr, Vr = True, Xe, Ve
            code = int(criterion_gap(Xr, Vr, q, v0, p_gt, xr)[1])
        else:
            final_gap = Xe * x0
    if rebound:
        reb_gap = Xr * x0
        U0 = q[Q_ED] * Vr
        if q[Q_OUTBOUND] == 0.0:
            sep, agg, phase, final_gap = U0 * v0, False, 0, q[Q_XF_X0] * x0
        else:
            stt, ev, Xe, Ve, nf = integrate(_REBOUND, Xr, -U0, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max)
            nfev += nf
            if stt != _OK:
                status, phase, final_gap = stt, 2, Xe * x0
            elif ev == 0:
                sep, agg, phase, final_gap = -Ve * v0, False, 0, q[Q_XF_X0] * x0
            else:
                phase, final_gap = 2, Xe * x0
    return sep, agg, reb_gap, code, immediate, final_gap, phase, status, nfev


def _lanes(integrate, pair, criteria, v0, rtol, atol, v_threshold, t_max) -> dict:
    """Collisions at speeds ``v0`` as the per-lane arrays of
    :func:`cradle.solvers.ode.compiled.collisions`."""
    v0 = np.ascontiguousarray(v0, dtype=float)
    n = v0.size
    p, stride = lane_p_gt(criteria.p_gt, n)
    q = pair_parameters(pair, criteria)
    out = dict(
        separating_speed=np.empty(n),
        agglomerated=np.empty(n, bool),
        rebound_gap=np.empty(n),
        criterion=np.empty(n, np.int8),
        immediate=np.empty(n, bool),
        final_gap=np.empty(n),
        phase=np.empty(n, np.int8),
        status=np.empty(n, np.int8),
        nfev=np.empty(n, np.int64),
    )
    cols = list(out.values())
    for i in range(n):
        row = _collision(
            integrate, q, float(v0[i]), float(p[i * stride]), float(rtol), float(atol), float(v_threshold), float(t_max)
        )
        for col, value in zip(cols, row):
            col[i] = value
    return out


# ---------------------------------------------------------------------------- CVODE (scikit-sundae)


def _cvode_phase(method):
    from sksundae.cvode import CVODE

    def integrate(phase, X, V, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max):
        a = q[Q_A]

        def rhs(t, y, yp):
            w = 1.0 - a * y[0]
            yp[0] = -y[1]
            yp[1] = -inv_st * y[1] * w * w / y[0]

        def jac(t, y, yp, J):
            Xj, Vj = y[0], y[1]
            w = 1.0 - a * Xj
            J[0, 0], J[0, 1] = 0.0, -1.0
            J[1, 0] = inv_st * Vj * w * (1.0 + a * Xj) / (Xj * Xj)
            J[1, 1] = -inv_st * w * w / Xj

        def events(t, y, g):
            g[0], g[1] = event_values(phase, y[0], y[1], q, v0, p_gt, xr, v_threshold)

        events.terminal = [True, True]
        events.direction = list(_DIRECTIONS[phase])
        solver = CVODE(
            rhs, method=method, rtol=rtol, atol=atol, jacfn=jac, eventsfn=events, num_events=2, max_num_steps=1_000_000
        )
        r = solver.solve(np.array([0.0, t_max]), np.array([X, V]))
        nfev = int(r.nfev)
        if not r.success:
            return _FAILED, -1, float(r.y[-1, 0]), float(r.y[-1, 1]), nfev
        if r.t_events is not None and len(r.t_events):
            hit = np.flatnonzero(np.asarray(r.i_events)[0])
            ye = np.asarray(r.y_events)[0]
            return _OK, int(hit[0]), float(ye[0]), float(ye[1]), nfev
        return _TIME_LIMIT, -1, float(r.y[-1, 0]), float(r.y[-1, 1]), nfev

    return integrate


def cvode_bdf_collisions(pair, criteria, v0, rtol: float, atol: float, v_threshold: float, t_max: float) -> dict:
    """Collisions by CVODE's BDF (ODE method ``cvode_bdf``); arrays as ode.compiled.collisions."""
    return _lanes(_cvode_phase("BDF"), pair, criteria, v0, rtol, atol, v_threshold, t_max)


def cvode_adams_collisions(pair, criteria, v0, rtol: float, atol: float, v_threshold: float, t_max: float) -> dict:
    """Collisions by CVODE's Adams-Moulton (ODE method ``cvode_adams``); arrays as ode.compiled.collisions."""
    return _lanes(_cvode_phase("Adams"), pair, criteria, v0, rtol, atol, v_threshold, t_max)


def lsoda_compiled_collisions(pair, criteria, v0, rtol: float, atol: float, v_threshold: float, t_max: float) -> dict:
    """Collisions by numbalsoda's LSODA (ODE method ``numbalsoda_lsoda``); arrays as ode.compiled.collisions."""
    # numbalsoda loads only when this method runs
    return _lanes(
        resolve("cradle.solvers.ode.peer_lsoda:lsoda_phase"), pair, criteria, v0, rtol, atol, v_threshold, t_max
    )


__all__ = ["cvode_adams_collisions", "cvode_bdf_collisions", "event_values", "lsoda_compiled_collisions"]
