"""A compiled time integrator of the two-body collision: Dormand-Prince 5(4) with event location.

The same problem as the ``ode`` solver of :mod:`cradle.solvers.ode.solver` (eqs 2-3 with the lubrication
force of eq 4, dimensionless: gap X in x0, speed V in v0, time T in x0/v0):

    dX/dT = -V,    dV/dT = -(1/St) V (1 - X x0/x_max)^2 / X,

with the same events and the same decisions: the approach from (1, 1) ends when the largest
active rebound gap (x_gt of eq 11 at the instantaneous speed, x_r, x_b) is reached from above
(rebound) or when V falls below ``v_threshold`` (agglomeration: V never reaches 0 in finite
time); the rebound from (X_reb, -e_d V_reb) ends at X = x_f / x0 (separation) or when the
outward speed falls below ``v_threshold`` (agglomeration on the rebound); each phase stops at
``t_max`` with status ``time_limit``. Method name in :class:`cradle.solvers.ode.solver.ODEOptions`: ``compiled_dopri5``.

Numerics: the explicit Runge-Kutta pair of Dormand & Prince (1980) with the coefficients,
error norm (RMS of err / (atol + rtol max(|y|, |y_new|))), step-size controller (safety 0.9,
factor in [0.2, 10], no growth after a rejection), initial step (Hairer, Norsett & Wanner,
section II.4) and 4th-order dense output of scipy's ``RK45``; an event is a sign change of its
function between two accepted steps in its direction, located on the dense output by Brent's
method. Unlike ``solve_ivp`` there is no Python in the loop: one collision costs microseconds.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.physics import constants as _constants
from cradle.physics.constants import P_ATM
from cradle.solvers import base as _base
from cradle.solvers.base import CRITERION_CODE, STATUS_CODE
from cradle.solvers.closed_form.kernel import lane_p_gt
from cradle.solvers.compiled.cache import cache_with_dependencies

# cached in a folder named after the sources (shared by every checkout), keyed also on the files whose
# globals are compiled in as constants; before the decorators run
cache_with_dependencies(__file__, _base.__file__, _constants.__file__)

#: never a C callback, so numba builds no C-callable wrapper of any of them
_JIT = dict(cache=True, error_model="numpy", nogil=True, no_cfunc_wrapper=True)

METHOD = "compiled_dopri5"

_GT, _R, _B = CRITERION_CODE["gt"], CRITERION_CODE["r"], CRITERION_CODE["b"]
_OK, _TIME_LIMIT, _FAILED = STATUS_CODE["ok"], STATUS_CODE["time_limit"], STATUS_CODE["solver_failed"]

# Dormand-Prince 5(4): nodes, stage weights, 5th-order weights, error weights, dense output.
C2, C3, C4, C5 = 1 / 5, 3 / 10, 4 / 5, 8 / 9
A21 = 1 / 5
A31, A32 = 3 / 40, 9 / 40
A41, A42, A43 = 44 / 45, -56 / 15, 32 / 9
A51, A52, A53, A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
A61, A62, A63, A64, A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
B1, B3, B4, B5, B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
E1, E3, E4, E5, E6, E7 = -71 / 57600, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40
DENSE = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
ERROR_EXPONENT = -1.0 / 5.0
EPS = np.finfo(float).eps

# Parameter vector of one pair under one set of criteria (p_gt is per lane).
(Q_X0, Q_XF_X0, Q_A, Q_K, Q_ED, Q_MU_A3, Q_XM, Q_FINITE, Q_HAS_GT, Q_XR_MODE, Q_XR_COEF, Q_HAS_XB, Q_XB, Q_OUTBOUND) = (
    range(14)
)
N_PARAMS = 14
_XR_MODES = {"none": 0, "initial": 1, "instantaneous": 2}

# Integration phases and the two events of a phase. Call sites pass them as elements of _CODE:
# literal int arguments would make numba compile the integrator once per value (compile time).
_APPROACH, _REBOUND = 0, 1
_CODE = np.arange(2)
#: the crossing direction of each phase's two events (+1 from below, -1 from above), read from an
#: array for the same reason: a tuple literal would type the rebound's -1 as a literal value
_DIRECTIONS = np.array([[-1, -1], [1, -1]])


def pair_parameters(pair, criteria) -> np.ndarray:
    film = pair.film
    q = np.zeros(N_PARAMS)
    q[Q_X0] = film.x0
    q[Q_XF_X0] = film.x_f / film.x0
    q[Q_A] = 0.0 if math.isinf(film.x_max) else film.x0 / film.x_max
    q[Q_K] = pair.stokes_velocity
    q[Q_ED] = pair.dry_restitution
    q[Q_MU_A3] = 3.0 * pair.viscosity * pair.reduced_radius
    q[Q_XM] = film.x_max
    q[Q_FINITE] = 0.0 if math.isinf(film.x_max) else 1.0
    q[Q_HAS_GT] = 0.0 if criteria.p_gt is None else 1.0
    q[Q_XR_MODE] = _XR_MODES[criteria.xr_mode]
    q[Q_XR_COEF] = criteria.xr_coefficient
    q[Q_HAS_XB] = 0.0 if criteria.x_b is None else 1.0
    q[Q_XB] = math.nan if criteria.x_b is None else criteria.x_b
    q[Q_OUTBOUND] = 1.0 if criteria.outbound_resistance else 0.0
    return q


@njit(**_JIT)
def _rhs(X, V, inv_st, a):
    w = 1.0 - a * X
    return -V, -inv_st * V * w * w / X


@njit(**_JIT)
def criterion_gap(X, V, q, v0, p_gt, xr_initial):
    """Largest rebound gap of the active criteria at (X, V), in units of x0, and its code.
    ``xr_initial``: x_r of eq 12 at the pair's v0 (m; computed once per collision)."""
    x0 = q[Q_X0]
    best, code = -math.inf, 0
    if q[Q_HAS_GT] != 0.0:
        qq = q[Q_MU_A3] * max(V * v0, 0.0)
        if q[Q_FINITE] != 0.0:
            xm = q[Q_XM]
            g = math.sqrt(qq * xm * xm / ((p_gt - P_ATM) * xm * xm + qq)) / x0
        else:
            g = math.sqrt(qq / (p_gt - P_ATM)) / x0
        if g > best:
            best, code = g, _GT
    mode = int(q[Q_XR_MODE])
    if mode == 1:
        g = xr_initial / x0
        if g > best:
            best, code = g, _R
    elif mode == 2:
        g = (q[Q_XR_COEF] * max(V, 0.0) * v0) ** 0.4 / x0
        if g > best:
            best, code = g, _R
    if q[Q_HAS_XB] != 0.0 and q[Q_XB] / x0 > best:
        best, code = q[Q_XB] / x0, _B
    return best, code


@njit(**_JIT)
def _events(phase, X, V, q, v0, p_gt, xr, v_threshold):
    """The two terminal event functions of the phase."""
    if phase == _APPROACH:
        return X - criterion_gap(X, V, q, v0, p_gt, xr)[0], V - v_threshold  # both from above
    return X - q[Q_XF_X0], -V - v_threshold  # separation from below, agglomeration from above


@njit(**_JIT)
def _dense(theta, h, X, V, kx, kv):
    """4th-order continuous extension at t_old + theta h."""
    t1, t2, t3, t4 = theta, theta * theta, theta * theta * theta, theta * theta * theta * theta
    dx, dv = 0.0, 0.0
    for i in range(7):
        w = DENSE[i, 0] * t1 + DENSE[i, 1] * t2 + DENSE[i, 2] * t3 + DENSE[i, 3] * t4
        dx += kx[i] * w
        dv += kv[i] * w
    return X + h * dx, V + h * dv


@njit(**_JIT)
def _locate(which, phase, h, X, V, kx, kv, q, v0, p_gt, xr, v_threshold, ga, gb):
    """Brent's method for the root in theta of event ``which`` on [0, 1] (ga, gb: its values)."""
    a, b, fa, fb = 0.0, 1.0, ga, gb
    c, fc = a, fa
    d = e = b - a
    tol_t = 4.0 * EPS
    for _ in range(100):
        if fb * fc > 0.0:
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * EPS * abs(b) + 0.5 * tol_t
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p, qq = 2.0 * m * s, 1.0 - s
            else:
                qa, r = fa / fc, fb / fc
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0))
                qq = (qa - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                qq = -qq
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * qq - abs(tol * qq), abs(e * qq)):
                e, d = d, p / qq
            else:
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b = b + (d if abs(d) > tol else (tol if m > 0 else -tol))
        Xd, Vd = _dense(b, h, X, V, kx, kv)
        g0, g1 = _events(phase, Xd, Vd, q, v0, p_gt, xr, v_threshold)
        fb = g0 if which == 0 else g1
    return b


@njit(**_JIT)
def _crossed(g_old, g_new, direction):
    if direction > 0:
        return g_old <= 0.0 and g_new >= 0.0
    return g_old >= 0.0 and g_new <= 0.0


@njit(**_JIT)
def integrate(phase, X, V, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max):
    """One phase from (X, V) at T = 0. Returns (status, event 0/1 or -1, X_e, V_e, nfev)."""
    a = q[Q_A]
    kx = np.empty(7)
    kv = np.empty(7)
    t = 0.0
    fx, fv = _rhs(X, V, inv_st, a)
    nfev = 1
    # initial step (Hairer, Norsett & Wanner II.4, as scipy's select_initial_step)
    sx, sv = atol + abs(X) * rtol, atol + abs(V) * rtol
    d0 = math.sqrt(((X / sx) ** 2 + (V / sv) ** 2) / 2.0)
    d1 = math.sqrt(((fx / sx) ** 2 + (fv / sv) ** 2) / 2.0)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, t_max)
    gx, gv = _rhs(X + h0 * fx, V + h0 * fv, inv_st, a)
    nfev += 1
    d2 = math.sqrt((((gx - fx) / sx) ** 2 + ((gv - fv) / sv) ** 2) / 2.0) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.2
    h_abs = min(100.0 * h0, h1, t_max)
    g_old0, g_old1 = _events(phase, X, V, q, v0, p_gt, xr, v_threshold)
    while True:
        if t >= t_max:
            return _TIME_LIMIT, -1, X, V, nfev
        # 10 units in the last place of t, as solve_ivp (eps |t| bounds the spacing within 2x;
        # nextafter is a slow call in this loop)
        min_step = max(10.0 * EPS * t, 5e-323)
        h_abs = max(h_abs, min_step)
        rejected = False
        while True:
            if h_abs < min_step:
                return _FAILED, -1, X, V, nfev
            t_new = min(t + h_abs, t_max)
            h = t_new - t
            kx[0], kv[0] = fx, fv
            kx[1], kv[1] = _rhs(X + h * A21 * kx[0], V + h * A21 * kv[0], inv_st, a)
            kx[2], kv[2] = _rhs(X + h * (A31 * kx[0] + A32 * kx[1]), V + h * (A31 * kv[0] + A32 * kv[1]), inv_st, a)
            kx[3], kv[3] = _rhs(
                X + h * (A41 * kx[0] + A42 * kx[1] + A43 * kx[2]),
                V + h * (A41 * kv[0] + A42 * kv[1] + A43 * kv[2]),
                inv_st,
                a,
            )
            kx[4], kv[4] = _rhs(
                X + h * (A51 * kx[0] + A52 * kx[1] + A53 * kx[2] + A54 * kx[3]),
                V + h * (A51 * kv[0] + A52 * kv[1] + A53 * kv[2] + A54 * kv[3]),
                inv_st,
                a,
            )
            kx[5], kv[5] = _rhs(
                X + h * (A61 * kx[0] + A62 * kx[1] + A63 * kx[2] + A64 * kx[3] + A65 * kx[4]),
                V + h * (A61 * kv[0] + A62 * kv[1] + A63 * kv[2] + A64 * kv[3] + A65 * kv[4]),
                inv_st,
                a,
            )
            Xn = X + h * (B1 * kx[0] + B3 * kx[2] + B4 * kx[3] + B5 * kx[4] + B6 * kx[5])
            Vn = V + h * (B1 * kv[0] + B3 * kv[2] + B4 * kv[3] + B5 * kv[4] + B6 * kv[5])
            kx[6], kv[6] = _rhs(Xn, Vn, inv_st, a)
            nfev += 6
            ex = h * (E1 * kx[0] + E3 * kx[2] + E4 * kx[3] + E5 * kx[4] + E6 * kx[5] + E7 * kx[6])
            ev = h * (E1 * kv[0] + E3 * kv[2] + E4 * kv[3] + E5 * kv[4] + E6 * kv[5] + E7 * kv[6])
            sx = atol + max(abs(X), abs(Xn)) * rtol
            sv = atol + max(abs(V), abs(Vn)) * rtol
            err = math.sqrt(((ex / sx) ** 2 + (ev / sv) ** 2) / 2.0)
            if err < 1.0:
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            h_abs *= max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT)
            rejected = True
        # events between the accepted steps: the earliest crossing in its direction wins
        g0, g1 = _events(phase, Xn, Vn, q, v0, p_gt, xr, v_threshold)
        hit, theta = -1, 2.0
        if _crossed(g_old0, g0, _DIRECTIONS[phase, 0]):
            theta = _locate(_CODE[0], phase, h, X, V, kx, kv, q, v0, p_gt, xr, v_threshold, g_old0, g0)
            hit = 0
        if _crossed(g_old1, g1, _DIRECTIONS[phase, 1]):
            th = _locate(_CODE[1], phase, h, X, V, kx, kv, q, v0, p_gt, xr, v_threshold, g_old1, g1)
            if th < theta:
                theta, hit = th, 1
        if hit >= 0:
            Xe, Ve = _dense(theta, h, X, V, kx, kv)
            return _OK, hit, Xe, Ve, nfev
        t = t_new
        X, V = Xn, Vn
        fx, fv = kx[6], kv[6]
        g_old0, g_old1 = g0, g1


@njit(**_JIT)
def collision(q, v0, p_gt, rtol, atol, v_threshold, t_max):
    """One collision. Returns (separating speed m/s, agglomerated, rebound gap m (NaN: none),
    criterion code, immediate, final gap m, phase code, status code, nfev)."""
    x0 = q[Q_X0]
    st = v0 / q[Q_K]
    inv_st = 1.0 / st
    sep, agg, reb_gap, code, immediate = 0.0, True, math.nan, 0, False
    final_gap, phase, status, nfev = math.nan, 1, _OK, 0
    xr = (q[Q_XR_COEF] * v0) ** 0.4 if int(q[Q_XR_MODE]) == 1 else math.nan
    g0, c0 = criterion_gap(1.0, 1.0, q, v0, p_gt, xr)
    rebound = False
    Xr, Vr = 1.0, 1.0
    if c0 != 0 and g0 >= 1.0:
        rebound, immediate, code = True, True, c0
    else:
        stt, ev, Xe, Ve, nf = integrate(
            _CODE[_APPROACH], 1.0, 1.0, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max
        )
        nfev += nf
        if stt != _OK:
            status = stt
            final_gap = Xe * x0
        elif ev == 0:
            rebound = True
            Xr, Vr = Xe, Ve
            code = criterion_gap(Xr, Vr, q, v0, p_gt, xr)[1]
        else:
            final_gap = Xe * x0
    if rebound:
        reb_gap = Xr * x0
        U0 = q[Q_ED] * Vr
        if q[Q_OUTBOUND] == 0.0:
            sep, agg, phase, final_gap = U0 * v0, False, 0, q[Q_XF_X0] * x0
        else:
            stt, ev, Xe, Ve, nf = integrate(
                _CODE[_REBOUND], Xr, -U0, inv_st, q, v0, p_gt, xr, rtol, atol, v_threshold, t_max
            )
            nfev += nf
            if stt != _OK:
                status, phase, final_gap = stt, 2, Xe * x0
            elif ev == 0:
                sep, agg, phase, final_gap = -Ve * v0, False, 0, q[Q_XF_X0] * x0
            else:
                phase, final_gap = 2, Xe * x0
    return sep, agg, reb_gap, code, immediate, final_gap, phase, status, nfev


@njit(**_JIT)
def _lanes(
    q,
    v0,
    p_gt,
    p_stride,
    rtol,
    atol,
    v_threshold,
    t_max,
    sep,
    agg,
    reb_gap,
    code,
    immediate,
    final_gap,
    phase,
    status,
    nfev,
):
    for i in range(v0.size):
        (sep[i], agg[i], reb_gap[i], code[i], immediate[i], final_gap[i], phase[i], status[i], nfev[i]) = collision(
            q, v0[i], p_gt[i * p_stride], rtol, atol, v_threshold, t_max
        )


def collisions(pair, criteria, v0, rtol: float, atol: float, v_threshold: float, t_max: float) -> dict:
    """Collisions of ``pair`` at approach speeds ``v0`` (m/s); per-lane arrays by
    :class:`cradle.solvers.base.TwoBodyResult` field name (``separating_speed`` ... ``nfev``)."""
    v0 = np.ascontiguousarray(v0, dtype=float)
    n = v0.size
    p, stride = lane_p_gt(criteria.p_gt, n)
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
    if n:
        _lanes(
            pair_parameters(pair, criteria),
            v0,
            p,
            stride,
            float(rtol),
            float(atol),
            float(v_threshold),
            float(t_max),
            *out.values(),
        )
    return out


__all__ = ["METHOD", "collision", "collisions", "criterion_gap", "integrate", "pair_parameters"]
