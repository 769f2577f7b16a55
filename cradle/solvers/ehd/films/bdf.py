"""Compiled variable-order BDF integrator with event location for the EHD film systems.

A line-by-line port (numba) of scipy's ``solve_ivp(method="BDF")`` (scipy 1.17: Shampine &
Reichelt's quasi-constant-step NDF/BDF of orders 1-5, simplified Newton iterations with a
reused LU factorisation, Jacobian refreshed only when Newton fails to converge) and of its
event handling (sign change between accepted steps, root of the event function on the dense
output by Brent's method with xtol = rtol = 4 eps). The same algorithm therefore reproduces
the scipy path to rounding; what changes is that the whole loop, the right-hand side, the
Jacobian and the event functions of :mod:`cradle.solvers.ehd.films` run compiled, without
the interpreter's cost per step (the profile of the scipy path: ~75 % Python overhead).

Entry point: :func:`bdf_integrate`. Every event is terminal; the caller restarts after a mode
change. Status: 0 reached t_end, 1 terminal event, -1 step size underflow, -2 right-hand-side
budget exhausted, -3 complementarity solve failed, -4 non-finite state.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.solvers.compiled.linalg import copy_into, lu_factor_inlined, lu_solve_into_inlined
from cradle.solvers.compiled.roots import BRENT_F, BRENT_STATE_SIZE, brent_start, brent_step
from cradle.solvers.ehd.films.equations import (
    jac_into,
    rhs_into,
)
from cradle.solvers.ehd.films.events import (
    event_at_point,
    film_measures,
)
from cradle.solvers.ehd.films.layout import (
    C_LCP_FAIL,
    C_NFEV,
    C_NONFINITE,
    N_FILM_MEASURES,
    O_CAV,
    O_CNT,
    O_MODE,
    mat_u8,
    vec_i,
)
from cradle.solvers.ehd.films.linalg import (
    bordered_factor,
    bordered_solve,
)

EPS = np.finfo(float).eps
MAX_ORDER = 5
NEWTON_MAXITER = 4
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0

ST_DONE, ST_EVENT, ST_SMALL_STEP, ST_NFEV, ST_LCP, ST_NONFINITE = 0, 1, -1, -2, -3, -4

_KAPPA = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
_GAMMA = np.concatenate((np.zeros(1), np.cumsum(1.0 / np.arange(1, MAX_ORDER + 1))))
_ALPHA = (1.0 - _KAPPA) * _GAMMA
_ERRC = _KAPPA * _GAMMA + 1.0 / np.arange(1, MAX_ORDER + 2)


@njit(cache=True, no_cfunc_wrapper=True)
def _rms_scaled(x, scale, factor):
    """RMS of factor * x / scale (factor 1.0 leaves x exact: the same norm as without it)."""
    s = 0.0
    for i in range(x.size):
        v = factor * x[i] / scale[i]
        s += v * v
    return math.sqrt(s / x.size)


@njit(cache=True, no_cfunc_wrapper=True)
def _error_scale(scale, y, atol, rtol):
    """scale = atol + rtol |y| (the array expression as a loop)."""
    for i in range(y.size):
        scale[i] = atol + rtol * abs(y[i])


# -------------------------------------------------------------------------------- BDF pieces


@njit(cache=True, no_cfunc_wrapper=True)
def _compute_R(order, factor):
    M = np.zeros((order + 1, order + 1))
    M[0, :] = 1.0
    for i in range(1, order + 1):
        for j in range(1, order + 1):
            M[i, j] = (i - 1 - factor * j) / i
    for i in range(1, order + 1):
        for j in range(order + 1):
            M[i, j] *= M[i - 1, j]
    return M


@njit(cache=True, no_cfunc_wrapper=True)
def _change_D(D, order, factor):
    R = _compute_R(order, factor)
    U = _compute_R(order, 1.0)
    # RU = R U, then D[:order+1] <- RU^T D[:order+1], each entry's products summed in
    # increasing order of the inner index, zero factors skipped (as scipy's dense products)
    m = order + 1
    RU = np.zeros((m, m))
    for i in range(m):
        for q in range(m):
            a = R[i, q]
            if a != 0.0:
                for j in range(m):
                    RU[i, j] += a * U[q, j]
    N = D.shape[1]
    newD = np.zeros((m, N))
    for i in range(m):
        for q in range(m):
            a = RU[q, i]
            if a != 0.0:
                for j in range(N):
                    newD[i, j] += a * D[q, j]
    for j in range(order + 1):
        copy_into(D[j], newD[j])


@njit(cache=True, no_cfunc_wrapper=True)
def _dense_eval(t, t_new, h, order, Dd, out):
    """BdfDenseOutput: y(t) = D0 + sum_j D_j prod_{k<j} (t - (t_new - h k)) / (h (k + 1))."""
    copy_into(out, Dd[0])
    p = 1.0
    for j in range(order):
        p *= (t - (t_new - h * j)) / (h * (1.0 + j))
        out += Dd[j + 1] * p


# The event root search and the Newton iteration have one call site each in bdf_integrate and
# are inlined there at numba's level (typed once, inside it): as functions of their own, each
# was a module that carried the film's whole compiled tree, optimised and emitted once more.
@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _brentq_event(S, xa, xb, t_new, h, order, Dd, ybuf, kind, f, level, aux, meas, have):
    """Root of the event function along the dense output in [xa, xb]: scipy.optimize.brentq
    (:mod:`cradle.solvers.compiled.roots`), at most 101 steps (``meas``, ``have``: scratch for
    the film measures at each point)."""
    _dense_eval(xa, t_new, h, order, Dd, ybuf)
    have[:] = 0
    fa = event_at_point(S, ybuf, kind, f, level, aux, meas, have)
    _dense_eval(xb, t_new, h, order, Dd, ybuf)
    have[:] = 0
    fb = event_at_point(S, ybuf, kind, f, level, aux, meas, have)
    state = np.empty(BRENT_STATE_SIZE)
    done, x = brent_start(state, xa, xb, fa, fb)
    steps = 1
    while not done and steps < 101:
        _dense_eval(x, t_new, h, order, Dd, ybuf)
        have[:] = 0
        state[BRENT_F] = event_at_point(S, ybuf, kind, f, level, aux, meas, have)
        done, x = brent_step(state)
        steps += 1
    return x


@njit(cache=True, no_cfunc_wrapper=True)
def _fail_status(S):
    cnt_ = vec_i(S, np.int64(O_CNT))
    if cnt_[C_NONFINITE] != 0:
        return ST_NONFINITE
    if cnt_[C_LCP_FAIL] != 0:
        return ST_LCP
    return ST_NFEV


@njit(cache=True, no_cfunc_wrapper=True)
def _record(S, hist, nh, t, y, meas, have):
    """Append one point: t, every X_f, every V_b, then per film its N_FILM_MEASURES measures
    (int P R dR, max P, min H, max deflection, int P W R dR / eps, ...; see ehd_films.film_measures)
    in ``meas``, first measuring every resolved film the events have not measured yet (``have``:
    see event_at_point); NaN for a film in its rigid zone."""
    ipar_ = S[1]
    mode_ = vec_i(S, np.int64(O_MODE))
    n, nf, nb = ipar_[0], ipar_[1], ipar_[2]
    for f in range(nf):
        if mode_[f] == 1 and have[f] == 0:
            have[f] = 1 if film_measures(S, f, y, meas[f]) else 2
    if nh >= hist.shape[0]:
        new = np.empty((2 * hist.shape[0], hist.shape[1]))
        for i in range(nh):
            copy_into(new[i], hist[i])
        hist = new
    hist[nh, 0] = t
    for f in range(nf):
        hist[nh, 1 + f] = y[nf * n + f]
    for b in range(nb):
        hist[nh, 1 + nf + b] = y[nf * n + nf + b]
    c = 1 + nf + nb
    for f in range(nf):
        if mode_[f] == 1:
            for q in range(N_FILM_MEASURES):  # NaN where the pressure solve failed
                hist[nh, c + N_FILM_MEASURES * f + q] = meas[f, q]
        else:
            for q in range(N_FILM_MEASURES):
                hist[nh, c + N_FILM_MEASURES * f + q] = np.nan
    return hist, nh + 1


@njit(cache=True, no_cfunc_wrapper=True)
def _iteration_matrix(LU, J, c):
    """LU <- I - c J (in place, no temporaries)."""
    N = J.shape[0]
    for i in range(N):
        for j in range(N):
            LU[i, j] = -c * J[i, j]
        LU[i, i] += 1.0


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _newton(S, t_new, y_predict, c, psi, LU, LT, piv, scale, tol, fbuf):
    """solve_bdf_system: returns (converged, n_iter, y, d, rhs_failed)."""
    cav_ = mat_u8(S, np.int64(O_CAV))
    cnt_ = vec_i(S, np.int64(O_CNT))
    ipar_ = S[1]
    N = y_predict.size
    d = np.zeros(N)
    y = np.empty(N)
    copy_into(y, y_predict)
    dy = np.empty(N)
    dy_norm_old = -1.0
    converged = False
    k = 0
    failed = False
    for k in range(NEWTON_MAXITER):
        ok = rhs_into(S, y, fbuf, np.bool_(False), cav_)
        if not ok:
            if cnt_[C_NFEV] > ipar_[4]:
                failed = True
            break
        finite = True
        for i in range(fbuf.size):
            if not math.isfinite(fbuf[i]):
                finite = False
                break
        if not finite:
            break
        for i in range(N):
            dy[i] = c * fbuf[i] - psi[i] - d[i]
        if ipar_[1] > 1:
            dy = bordered_solve(LU, LT, piv, ipar_[1], ipar_[0], dy)
        else:
            lu_solve_into_inlined(LU, piv, dy)
        dy_norm = _rms_scaled(dy, scale, 1.0)
        rate = -1.0
        if dy_norm_old >= 0.0:
            rate = dy_norm / dy_norm_old
        if rate >= 0.0 and (rate >= 1.0 or rate ** (NEWTON_MAXITER - k) / (1.0 - rate) * dy_norm > tol):
            break
        for i in range(N):
            y[i] += dy[i]
            d[i] += dy[i]
        if dy_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dy_norm < tol):
            converged = True
            break
        dy_norm_old = dy_norm
    return converged, k + 1, y, d, failed


@njit(cache=True, no_cfunc_wrapper=True)
def bdf_integrate(S, t0, y0, t_end, rtol, atol, ev_kind, ev_film, ev_level, ev_dir, aux):
    """Integrate from (t0, y0) until t_end or the first event (all events terminal).

    Returns (status, t, y, event index or -1, njev, nlu, n_steps, history, n_history).
    """
    cav_ = mat_u8(S, np.int64(O_CAV))
    cnt_ = vec_i(S, np.int64(O_CNT))
    ipar_ = S[1]
    N = y0.size
    nev = ev_kind.size
    y = y0.copy()
    t = t0
    njev = 0
    nlu = 0
    n_steps = 0
    hist = np.empty((256, 1 + ipar_[1] + ipar_[2] + N_FILM_MEASURES * ipar_[1]))
    # the film measures of the current point, shared by its events and its history row
    meas = np.empty((ipar_[1], N_FILM_MEASURES))
    have = np.zeros(ipar_[1], np.int64)
    meas_root = np.empty((ipar_[1], N_FILM_MEASURES))
    have_root = np.zeros(ipar_[1], np.int64)
    hist, nh = _record(S, hist, np.int64(0), t, y, meas, have)
    f0 = np.empty(N)
    fbuf = np.empty(N)
    if not rhs_into(S, y, f0, np.bool_(False), cav_):
        return _fail_status(S), t, y, -1, njev, nlu, n_steps, hist, nh
    # select_initial_step (order 1)
    interval = abs(t_end - t0)
    scale = np.empty(N)
    _error_scale(scale, y, atol, rtol)
    d0 = _rms_scaled(y, scale, 1.0)
    d1 = _rms_scaled(f0, scale, 1.0)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    ybuf = np.empty(N)
    for i in range(N):
        ybuf[i] = y[i] + h0 * f0[i]
    if not rhs_into(S, ybuf, fbuf, np.bool_(False), cav_):
        return _fail_status(S), t, y, -1, njev, nlu, n_steps, hist, nh
    for i in range(N):
        ybuf[i] = fbuf[i] - f0[i]
    d2 = _rms_scaled(ybuf, scale, 1.0) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.5
    h_abs = min(100.0 * h0, h1, interval)
    newton_tol = max(10.0 * EPS / rtol, min(0.03, rtol**0.5))
    J = np.empty((N, N))
    if not jac_into(S, y, J):
        return _fail_status(S), t, y, -1, njev, nlu, n_steps, hist, nh
    njev += 1
    D = np.zeros((MAX_ORDER + 3, N))
    copy_into(D[0], y)
    for i in range(N):
        D[1, i] = f0[i] * h_abs
    order = np.int64(1)
    n_equal_steps = 0
    LU = np.empty((N, N))
    # the multipliers by columns, for the bordered factors of several films
    LT = np.empty((N, N)) if ipar_[1] > 1 else np.empty((1, 1))
    piv = np.empty(N, np.int64)
    have_LU = False
    g = np.empty(nev)
    for k in range(nev):
        g[k] = event_at_point(S, y, ev_kind[k], ev_film[k], ev_level[k], aux, meas, have)
    g_new = np.empty(nev)
    y_predict = np.empty(N)
    psi = np.empty(N)
    norms = np.empty(3)
    Dd = np.empty((MAX_ORDER + 1, N))
    while True:
        # ------------------------------------------------------------ one BDF step (_step_impl)
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            _change_D(D, order, min_step / h_abs)
            h_abs = min_step
            n_equal_steps = 0
        current_jac = False
        step_accepted = False
        n_iter = 0
        error_norm = 0.0
        y_new = y
        d = y
        t_new = t
        _error_scale(scale, y, atol, rtol)
        while not step_accepted:
            if h_abs < min_step:
                return ST_SMALL_STEP, t, y, -1, njev, nlu, n_steps, hist, nh
            h = h_abs
            t_new = t + h
            if t_new - t_end > 0:
                t_new = t_end
                _change_D(D, order, abs(t_new - t) / h_abs)
                n_equal_steps = 0
                have_LU = False
            h = t_new - t
            h_abs = abs(h)
            for i in range(N):
                acc = 0.0
                for j in range(order + 1):
                    acc += D[j, i]
                y_predict[i] = acc
                acc = 0.0
                for j in range(1, order + 1):
                    acc += D[j, i] * _GAMMA[j]
                psi[i] = acc / _ALPHA[order]
            _error_scale(scale, y_predict, atol, rtol)
            converged = False
            c = h / _ALPHA[order]
            while not converged:
                if not have_LU:
                    _iteration_matrix(LU, J, c)
                    if ipar_[1] > 1:
                        # several films: I - cJ is block diagonal in the films' Z, bordered
                        # by the gaps and body speeds (films couple only through those)
                        bordered_factor(LU, piv, ipar_[1], ipar_[0], LT)
                    else:
                        lu_factor_inlined(LU, piv)
                    nlu += 1
                    have_LU = True
                converged, n_iter, y_new, d, failed = _newton(
                    S, t_new, y_predict, c, psi, LU, LT, piv, scale, newton_tol, fbuf
                )
                if failed or cnt_[C_NFEV] > ipar_[4] or cnt_[C_LCP_FAIL] != 0:
                    return _fail_status(S), t, y, -1, njev, nlu, n_steps, hist, nh
                if not converged:
                    if current_jac:
                        break
                    if not jac_into(S, y_predict, J):
                        return _fail_status(S), t, y, -1, njev, nlu, n_steps, hist, nh
                    njev += 1
                    have_LU = False
                    current_jac = True
            if not converged:
                factor = 0.5
                h_abs *= factor
                _change_D(D, order, factor)
                n_equal_steps = 0
                have_LU = False
                continue
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            _error_scale(scale, y_new, atol, rtol)
            error_norm = _rms_scaled(d, scale, _ERRC[order])
            if error_norm > 1.0:
                factor = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
                h_abs *= factor
                _change_D(D, order, factor)
                n_equal_steps = 0
            else:
                step_accepted = True
        n_equal_steps += 1
        t_old = t
        t = t_new
        y = y_new
        n_steps += 1
        for i in range(N):
            D[order + 2, i] = d[i] - D[order + 1, i]
        copy_into(D[order + 1], d)
        for i in range(order, -1, -1):
            for q in range(N):
                D[i, q] += D[i + 1, q]
        if n_equal_steps >= order + 1:
            if order > 1:
                error_m_norm = _rms_scaled(D[order], scale, _ERRC[order - 1])
            else:
                error_m_norm = np.inf
            if order < MAX_ORDER:
                error_p_norm = _rms_scaled(D[order + 2], scale, _ERRC[order + 1])
            else:
                error_p_norm = np.inf
            norms[0], norms[1], norms[2] = error_m_norm, error_norm, error_p_norm
            best = 0
            fmax = -1.0
            for q in range(3):
                if norms[q] == 0.0:
                    fq = np.inf
                else:
                    fq = norms[q] ** (-1.0 / (order + q))
                if fq > fmax:
                    fmax = fq
                    best = q
            order += best - 1
            factor = min(MAX_FACTOR, safety * fmax)
            h_abs *= factor
            _change_D(D, order, factor)
            n_equal_steps = 0
            have_LU = False
        # ------------------------------------------------------------ events
        # dense output as scipy builds it: after the order and step-size update of this step
        for j in range(order + 1):
            copy_into(Dd[j], D[j])
        h_step = h_abs
        order_step = order
        have[:] = 0
        for k in range(nev):
            g_new[k] = event_at_point(S, y, ev_kind[k], ev_film[k], ev_level[k], aux, meas, have)
        first = -1
        t_first = 0.0
        for k in range(nev):
            up = g[k] <= 0.0 and g_new[k] >= 0.0
            down = g[k] >= 0.0 and g_new[k] <= 0.0
            if (up and ev_dir[k] > 0) or (down and ev_dir[k] < 0) or ((up or down) and ev_dir[k] == 0):
                root = _brentq_event(
                    S,
                    t_old,
                    t,
                    t,
                    h_step,
                    order_step,
                    Dd,
                    ybuf,
                    ev_kind[k],
                    ev_film[k],
                    ev_level[k],
                    aux,
                    meas_root,
                    have_root,
                )
                if first < 0 or root < t_first:
                    first = k
                    t_first = root
        if first >= 0:
            yev = np.empty(N)
            _dense_eval(t_first, t, h_step, order_step, Dd, yev)
            have[:] = 0
            hist, nh = _record(S, hist, nh, t_first, yev, meas, have)
            return ST_EVENT, t_first, yev, first, njev, nlu, n_steps, hist, nh
        copy_into(g, g_new)
        hist, nh = _record(S, hist, nh, t, y, meas, have)
        if t == t_end:
            return ST_DONE, t, y, -1, njev, nlu, n_steps, hist, nh
