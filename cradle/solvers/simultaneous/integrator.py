"""Compiled integration of the simultaneous three-body model (:mod:`cradle.solvers.simultaneous.model`).

What is here
------------
* :func:`radau_segment`: a Radau IIA integrator (order 5, third-order error estimate,
  collocation dense output), compiled with numba, that runs one segment of a lane to its first
  event. The film equations and event functions it integrates are those of
  :mod:`cradle.solvers.simultaneous.equations`.
* :func:`scipy_segment`: the same segment contract on ``scipy.integrate.solve_ivp`` (any of its
  methods), calling the same compiled functions.

What an event *does* (rebounds, impulses, contact, running maxima, the end of a run) is the
compiled event logic of :mod:`cradle.solvers.simultaneous.events`, the same for both engines.

Why numba, why Radau
--------------------
The state has 2 n components (n films, 4 for three balls): the cost of an interpreted
integrator is per-step overhead, not arithmetic. numba compiles plain Python loops to machine
code with no build step of the package's own (a wheel from PyPI; functions are compiled on
first use and cached on disk). The problem is stiff (film relaxation rates 1/(St X) up to ~1e4 near contact at low St;
an explicit method is stability-limited there and can overflow), so an L-stable implicit
method is used. Radau IIA is the method of the reference (``REFERENCE_OPTIONS``); its
implementation here follows scipy's ``Radau`` step by step (same step-size controller,
Newton iteration, error estimate and dense output), so the two can be compared at equal
settings. The linear algebra is written out for the small dense systems (partial pivoting).

Event location
--------------
After every accepted step each armed event function is evaluated at the step end; a sign
change in the event's direction is located on the dense output by Brent's method to 4 eps
(as ``solve_ivp`` does), and the earliest terminal root ends the segment.

A sign change at step ends cannot reveal a criterion window that opens and closes inside one
step: near the onset of the x_gt criterion (eq 11) the axis pressure of a film exceeds p_gt
only briefly. The pressure along an approach rises, peaks and falls (unimodal, the property
the closed form uses), so a rebound criterion that depends on the instantaneous speed (x_gt,
and x_r in its instantaneous form) has a *peak* function, the time derivative of ln(pressure /
p_gt) times W. Its sign change from + to - locates the pressure peak inside a step; if the
film's criterion holds at the peak but did not at the step start, the crossing lies between
the two and is located there. Both engines do this (solve_ivp: a non-terminal event, checked
after the segment).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.solvers.compiled import linalg as _shared_linalg
from cradle.solvers.compiled import roots as _shared_roots
from cradle.solvers.compiled.cache import cache_with_dependencies
from cradle.solvers.compiled.linalg import lu_factor_inlined, lu_solve_into_inlined
from cradle.solvers.compiled.roots import BRENT_F, BRENT_STATE_SIZE, brent_start, brent_step
from cradle.solvers.simultaneous import equations as _eq
from cradle.solvers.simultaneous.equations import (
    SLOT_PRESSURE_PEAK_GT,
    SLOT_REBOUND,
    SLOT_SPEED_PEAK,
    SLOTS_PER_FILM,
    event_value,
    is_pressure_peak,
    jacobian,
    kernel,
    rhs,
    step_kernel,
)

cache_with_dependencies(__file__, _eq.__file__, _shared_linalg.__file__, _shared_roots.__file__)


# ------------------------------------------------------------------------------ Radau IIA (5)

_S6 = 6.0**0.5
_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
_E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
_MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
_MU_COMPLEX = (3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0))) - 0.5j * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0))
_T = np.array(
    [
        [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
        [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
        [1.0, 1.0, 0.0],
    ]
)
_TI = np.array(
    [
        [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
        [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
        [0.50287263494578682, -2.57192694985560522, 0.59603920482822492],
    ]
)
_P = np.array(
    [
        [13.0 / 3.0 + 7.0 * _S6 / 3.0, -23.0 / 3.0 - 22.0 * _S6 / 3.0, 10.0 / 3.0 + 5.0 * _S6],
        [13.0 / 3.0 - 7.0 * _S6 / 3.0, -23.0 / 3.0 + 22.0 * _S6 / 3.0, 10.0 / 3.0 - 5.0 * _S6],
        [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0],
    ]
)
_NEWTON_MAXITER = 6
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_EPS = float(np.finfo(float).eps)

#: Segment status (as solve_ivp): 0 reached t_bound, 1 terminal event, -1 failed.
SEG_T_BOUND, SEG_EVENT, SEG_FAILED = 0, 1, -1
#: The fired slot of a segment that no event ended (typed int64, not as the literal -1, so that
#: the lane's callees compile once).
NO_SLOT = np.int64(-1)
#: Failure reasons of the compiled engine.
FAIL_NONE, FAIL_STEP_TOO_SMALL, FAIL_MAX_STEPS = 0, 1, 2
FAIL_MESSAGES = {
    FAIL_STEP_TOO_SMALL: "Required step size is less than spacing between numbers.",
    FAIL_MAX_STEPS: "step limit of one segment reached",
}


@step_kernel
def _copy_into(dst, src):
    """dst[:] = src as a loop: a slice assignment compiles numba's shape-mismatch error message."""
    for i in range(src.size):
        dst[i] = src[i]


@step_kernel
def _rms(x, scale):
    acc = 0.0
    for i in range(x.size):
        v = x[i] / scale[i]
        acc += v * v
    return math.sqrt(acc / x.size)


@step_kernel
def _dense(t, t_old, h, y_old, Q, out):
    """Radau collocation polynomial of the last step at t (Q: n x 3, not multiplied by h)."""
    x = (t - t_old) / h
    x2 = x * x
    x3 = x2 * x
    for i in range(y_old.size):
        out[i] = y_old[i] + Q[i, 0] * x + Q[i, 1] * x2 + Q[i, 2] * x3


@kernel
def _event_dense(
    slot, t, t_old, h, y_old, Q, ybuf, film, E, free, contact, wmax, G, free_idx, contact_pos, eps, end_offset, work
):
    """Event ``slot`` on the dense output at t (``work``: scratch of size 3n)."""
    n = film.shape[0]
    _dense(t, t_old, h, y_old, Q, ybuf)
    j = slot % SLOTS_PER_FILM
    if slot < n * SLOTS_PER_FILM and (j == SLOT_SPEED_PEAK or j >= SLOT_PRESSURE_PEAK_GT):
        rhs(ybuf, film, E, free, work, work[2 * n :])
    return event_value(slot, ybuf, work, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset)


@kernel
def _brent_dense(
    slot,
    xa,
    xb,
    fa,
    fb,
    t_old,
    h,
    y_old,
    Q,
    ybuf,
    film,
    E,
    free,
    contact,
    wmax,
    G,
    free_idx,
    contact_pos,
    eps,
    end_offset,
    work,
):
    """Root of event ``slot`` on the dense output in [xa, xb] (fa, fb of opposite sign or zero):
    scipy's brentq as in solve_ivp (:mod:`cradle.solvers.compiled.roots`), at most 100 steps."""
    state = np.empty(BRENT_STATE_SIZE)
    done, x = brent_start(state, xa, xb, fa, fb)
    steps = 1
    while not done and steps < 100:
        state[BRENT_F] = _event_dense(
            slot,
            x,
            t_old,
            h,
            y_old,
            Q,
            ybuf,
            film,
            E,
            free,
            contact,
            wmax,
            G,
            free_idx,
            contact_pos,
            eps,
            end_offset,
            work,
        )
        done, x = brent_step(state)
        steps += 1
    return x


@kernel
def _select_initial_step(t0, y0, f0, t_bound, rtol, atol, film, E, free, work_y, work_f, fbuf):
    """scipy's select_initial_step for an error estimator of order 3 (one rhs evaluation)."""
    n2 = y0.size
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    d0 = 0.0
    d1 = 0.0
    for i in range(n2):
        sc = atol + abs(y0[i]) * rtol
        d0 += (y0[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n2)
    d1 = math.sqrt(d1 / n2)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n2):
        work_y[i] = y0[i] + h0 * f0[i]
    rhs(work_y, film, E, free, work_f, fbuf)
    d2 = 0.0
    for i in range(n2):
        sc = atol + abs(y0[i]) * rtol
        d2 += ((work_f[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n2) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.25
    return min(100.0 * h0, h1, interval)


@step_kernel
def _armed_events_into(g, active, y, dy, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset):
    """g[s] = event function s at state y (time derivative dy) for every armed slot s."""
    for s in range(active.size):
        if active[s]:
            g[s] = event_value(s, y, dy, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset)


@kernel
def _armed_events_at_start(g, active, y, dy, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset):
    """:func:`_armed_events_into` as a call: once per segment, so the event functions are inlined
    into the lane at one place only (the step's), not twice."""
    _armed_events_into(g, active, y, dy, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset)


@step_kernel
def _track(yv, n, Minv, stats):
    """Relative kinetic energy and gaps at a step point (dissipation only: a rise is round-off)."""
    ke = 0.0
    for i in range(n):
        for j in range(n):
            ke += yv[n + i] * Minv[i, j] * yv[n + j]
    ke *= 0.5
    rise = ke - stats[1]
    if rise > stats[0]:
        stats[0] = rise
    if ke < stats[1]:
        stats[1] = ke
    for i in range(n):
        X = math.exp(yv[i])
        if X < stats[2 + i]:
            stats[2 + i] = X


#: radau_segment has one caller, the compiled lane (cradle.solvers.simultaneous.events.run_lane):
#: spliced into it before type inference, it is typed, optimised and compiled once, not once on
#: its own and again inside the lane
_spliced = njit(cache=True, error_model="numpy", inline="always")


@_spliced
def radau_segment(
    t0,
    y0,
    t_bound,
    rtol,
    atol,
    film,
    E,
    free,
    contact,
    wmax,
    G,
    free_idx,
    contact_pos,
    active,
    eps,
    end_offset,
    Minv,
    max_steps,
    y_out,
    stats,
):
    """Integrate the chain from (t0, y0) with Radau IIA to the first terminal event or t_bound.

    ``active``: which event slots are armed (direction -1 each; pressure-peak slots are not
    terminal, they locate a rebound window inside a step). On return ``y_out`` holds the final
    state. ``stats`` (in/out): [energy_rise, ke_min, min_gap_0 .. min_gap_{n-1}] updated with
    the relative kinetic energy and the gaps at every step point, as the driver keeps them.

    Returns (status, t, fired_slot, nfev, n_steps, fail_reason): status 0 at t_bound, 1 at a
    terminal event (``fired_slot``), -1 failed.
    """
    n2 = y0.size
    n = n2 // 2
    ns = active.size
    rtol = max(rtol, 100.0 * _EPS)
    y = y0.copy()
    f = np.empty(n2)
    fbuf = np.empty(n)
    rhs(y, film, E, free, f, fbuf)
    nfev = 1
    work_y = np.empty(n2)
    work_f = np.empty(n2)
    work_e = np.empty(3 * n)
    ybuf = np.empty(n2)
    f_new = np.empty(n2)
    h_abs = _select_initial_step(t0, y, f, t_bound, rtol, atol, film, E, free, work_y, work_f, fbuf)
    nfev += 1
    J = np.empty((n2, n2))
    jacobian(y, film, E, free, J)
    newton_tol = max(10.0 * _EPS / rtol, min(0.03, rtol**0.5))
    h_abs_old = -1.0
    error_norm_old = -1.0
    current_jac = True
    lu_valid = False
    LU_real = np.empty((n2, n2))
    LU_complex = np.empty((n2, n2), dtype=np.complex128)
    piv_r = np.empty(n2, dtype=np.int64)
    piv_c = np.empty(n2, dtype=np.int64)
    Z = np.zeros((3, n2))
    Z0 = np.zeros((3, n2))
    Wn = np.zeros((3, n2))
    dW = np.zeros((3, n2))
    F = np.zeros((3, n2))
    Q = np.zeros((n2, 3))
    y_old = y.copy()
    y_new = np.empty(n2)
    f_real = np.empty(n2)
    f_cplx = np.empty(n2, dtype=np.complex128)
    err = np.empty(n2)
    ZE = np.empty(n2)
    scale = np.empty(n2)
    have_sol = False
    t = t0
    t_old = t0
    h_last = 1.0

    g = np.full(ns, 1.0)
    g_new = np.full(ns, 1.0)
    _armed_events_at_start(g, active, y, f, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset)

    _track(y, n, Minv, stats)
    n_steps = 0
    while True:
        if t == t_bound:
            _copy_into(y_out, y)
            return SEG_T_BOUND, t, NO_SLOT, nfev, n_steps, FAIL_NONE
        if n_steps >= max_steps:
            _copy_into(y_out, y)
            return SEG_FAILED, t, NO_SLOT, nfev, n_steps, FAIL_MAX_STEPS
        # ---------------------------------------------------------------- one Radau step
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_entry = h_abs  # scipy keeps the step size this step started from as the 'old' one
        if h_abs < min_step:
            h_abs = min_step
            h_abs_o = -1.0
            err_o = -1.0
        else:
            h_abs_o = h_abs_old
            err_o = error_norm_old
        rejected = False
        accepted = False
        n_iter = 0
        rate = -1.0
        error_norm = 0.0
        safety = 0.9
        t_new = t
        h = 0.0
        while not accepted:
            if h_abs < min_step:
                _copy_into(y_out, y)
                return SEG_FAILED, t, NO_SLOT, nfev, n_steps, FAIL_STEP_TOO_SMALL
            h = h_abs
            t_new = t + h
            if t_new - t_bound > 0.0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            if have_sol:
                for i in range(3):
                    _dense(t + h * _C[i], t_old, h_last, y_old, Q, ybuf)
                    for q in range(n2):
                        Z0[i, q] = ybuf[q] - y[q]
            else:
                for i in range(3):
                    for q in range(n2):
                        Z0[i, q] = 0.0
            for q in range(n2):
                scale[q] = atol + abs(y[q]) * rtol
            converged = False
            while not converged:
                if not lu_valid:
                    mr = _MU_REAL / h
                    mc = _MU_COMPLEX / h
                    for a in range(n2):
                        for b in range(n2):
                            LU_real[a, b] = -J[a, b]
                            LU_complex[a, b] = -J[a, b]
                        LU_real[a, a] += mr
                        LU_complex[a, a] += mc
                    lu_factor_inlined(LU_real, piv_r)
                    lu_factor_inlined(LU_complex, piv_c)
                    lu_valid = True
                # ---- solve the collocation system (simplified Newton, transformed variables)
                M_real = _MU_REAL / h
                M_complex = _MU_COMPLEX / h
                for i in range(3):
                    for q in range(n2):
                        acc = 0.0
                        for m in range(3):
                            acc += _TI[i, m] * Z0[m, q]
                        Wn[i, q] = acc
                        Z[i, q] = Z0[i, q]
                dW_norm_old = -1.0
                rate = -1.0
                converged = False
                k_it = 0
                for k_it in range(_NEWTON_MAXITER):
                    finite = True
                    for i in range(3):
                        for q in range(n2):
                            work_y[q] = y[q] + Z[i, q]
                        rhs(work_y, film, E, free, work_f, fbuf)
                        nfev += 1
                        for q in range(n2):
                            F[i, q] = work_f[q]
                            if not math.isfinite(work_f[q]):
                                finite = False
                    if not finite:
                        break
                    for q in range(n2):
                        f_real[q] = F[0, q] * _TI[0, 0] + F[1, q] * _TI[0, 1] + F[2, q] * _TI[0, 2] - M_real * Wn[0, q]
                        fc = (
                            F[0, q] * (_TI[1, 0] + 1j * _TI[2, 0])
                            + F[1, q] * (_TI[1, 1] + 1j * _TI[2, 1])
                            + F[2, q] * (_TI[1, 2] + 1j * _TI[2, 2])
                        )
                        f_cplx[q] = fc - M_complex * (Wn[1, q] + 1j * Wn[2, q])
                    lu_solve_into_inlined(LU_real, piv_r, f_real)
                    lu_solve_into_inlined(LU_complex, piv_c, f_cplx)
                    acc = 0.0
                    for q in range(n2):
                        dW[0, q] = f_real[q]
                        dW[1, q] = f_cplx[q].real
                        dW[2, q] = f_cplx[q].imag
                        for i in range(3):
                            v = dW[i, q] / scale[q]
                            acc += v * v
                    dW_norm = math.sqrt(acc / (3 * n2))
                    if dW_norm_old >= 0.0:
                        rate = dW_norm / dW_norm_old
                    if rate >= 0.0 and (
                        rate >= 1.0 or rate ** (_NEWTON_MAXITER - k_it) / (1.0 - rate) * dW_norm > newton_tol
                    ):
                        break
                    for i in range(3):
                        for q in range(n2):
                            Wn[i, q] += dW[i, q]
                    for i in range(3):
                        for q in range(n2):
                            Z[i, q] = _T[i, 0] * Wn[0, q] + _T[i, 1] * Wn[1, q] + _T[i, 2] * Wn[2, q]
                    if dW_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dW_norm < newton_tol):
                        converged = True
                        break
                    dW_norm_old = dW_norm
                n_iter = k_it + 1
                if not converged:
                    if current_jac:
                        break
                    jacobian(y, film, E, free, J)
                    current_jac = True
                    lu_valid = False
            if not converged:
                h_abs *= 0.5
                lu_valid = False
                continue
            for q in range(n2):
                y_new[q] = y[q] + Z[2, q]
                ZE[q] = (Z[0, q] * _E[0] + Z[1, q] * _E[1] + Z[2, q] * _E[2]) / h
                err[q] = f[q] + ZE[q]
            lu_solve_into_inlined(LU_real, piv_r, err)
            for q in range(n2):
                scale[q] = atol + max(abs(y[q]), abs(y_new[q])) * rtol
            error_norm = _rms(err, scale)
            safety = 0.9 * (2 * _NEWTON_MAXITER + 1) / (2 * _NEWTON_MAXITER + n_iter)
            if rejected and error_norm > 1.0:
                for q in range(n2):
                    work_y[q] = y[q] + err[q]
                rhs(work_y, film, E, free, work_f, fbuf)
                nfev += 1
                for q in range(n2):
                    err[q] = work_f[q] + ZE[q]
                lu_solve_into_inlined(LU_real, piv_r, err)
                error_norm = _rms(err, scale)
            if error_norm > 1.0:
                if err_o < 0.0 or h_abs_o < 0.0 or error_norm == 0.0:
                    mult = 1.0
                else:
                    mult = h_abs / h_abs_o * (err_o / error_norm) ** 0.25
                factor = min(1.0, mult) * error_norm**-0.25
                h_abs *= max(_MIN_FACTOR, safety * factor)
                lu_valid = False
                rejected = True
            else:
                accepted = True
        recompute_jac = n_iter > 2 and rate > 1e-3
        if err_o < 0.0 or h_abs_o < 0.0 or error_norm == 0.0:
            mult = 1.0
        else:
            mult = h_abs / h_abs_o * (err_o / error_norm) ** 0.25
        factor = min(1.0, mult) * (error_norm**-0.25 if error_norm > 0.0 else math.inf)
        factor = min(_MAX_FACTOR, safety * factor)
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        else:
            lu_valid = False
        rhs(y_new, film, E, free, f_new, fbuf)
        nfev += 1
        if recompute_jac:
            jacobian(y_new, film, E, free, J)
            current_jac = True
        else:
            current_jac = False
        h_abs_old = h_entry
        error_norm_old = error_norm
        # dense output of this step: y(t_old + x h) = y_old + Q [x, x^2, x^3]
        for q in range(n2):
            y_old[q] = y[q]
            for c in range(3):
                Q[q, c] = Z[0, q] * _P[0, c] + Z[1, q] * _P[1, c] + Z[2, q] * _P[2, c]
        t_old = t
        h_last = t_new - t
        h_abs = h_abs * factor
        t = t_new
        for q in range(n2):
            y[q] = y_new[q]
            f[q] = f_new[q]
        have_sol = True
        n_steps += 1
        # ---------------------------------------------------------------- events of this step
        t_first = math.inf
        first = NO_SLOT
        _armed_events_into(g_new, active, y, f, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset)
        for s in range(ns):
            if not active[s] or not (g[s] >= 0.0 and g_new[s] <= 0.0):
                continue
            root = _brent_dense(
                s,
                t_old,
                t,
                g[s],
                g_new[s],
                t_old,
                h_last,
                y_old,
                Q,
                ybuf,
                film,
                E,
                free,
                contact,
                wmax,
                G,
                free_idx,
                contact_pos,
                eps,
                end_offset,
                work_e,
            )
            slot = s
            if is_pressure_peak(s):
                # a pressure maximum inside the step: if the film's criterion holds there but did
                # not at the step start, the rebound window opened (and maybe closed) in the step;
                # a criterion still holding at the step end is seen by its own sign change
                sr = (s // SLOTS_PER_FILM) * SLOTS_PER_FILM + SLOT_REBOUND
                if not active[sr] or g_new[sr] <= 0.0 or not g[sr] > 0.0:
                    continue
                e_pk = _event_dense(
                    sr,
                    root,
                    t_old,
                    h_last,
                    y_old,
                    Q,
                    ybuf,
                    film,
                    E,
                    free,
                    contact,
                    wmax,
                    G,
                    free_idx,
                    contact_pos,
                    eps,
                    end_offset,
                    work_e,
                )
                if e_pk > 0.0:
                    continue
                root = _brent_dense(
                    sr,
                    t_old,
                    root,
                    g[sr],
                    e_pk,
                    t_old,
                    h_last,
                    y_old,
                    Q,
                    ybuf,
                    film,
                    E,
                    free,
                    contact,
                    wmax,
                    G,
                    free_idx,
                    contact_pos,
                    eps,
                    end_offset,
                    work_e,
                )
                slot = sr
            if root < t_first:
                t_first = root
                first = slot
        for s in range(ns):
            g[s] = g_new[s]
        if first >= 0:
            _dense(t_first, t_old, h_last, y_old, Q, y_out)
            _track(y_out, n, Minv, stats)
            return SEG_EVENT, t_first, first, nfev, n_steps, FAIL_NONE
        _track(y, n, Minv, stats)


# ------------------------------------------------------------------------------ scipy engine


def scipy_segment(
    method,
    t0,
    y0,
    t_bound,
    rtol,
    atol,
    film,
    E,
    free,
    contact,
    wmax,
    G,
    free_idx,
    contact_pos,
    active,
    eps,
    end_offset,
    Minv,
    stats,
    use_jac=True,
):
    """The segment contract of :func:`radau_segment` on ``scipy.integrate.solve_ivp``.

    Same compiled right-hand side, Jacobian and event functions. Pressure-peak slots are
    non-terminal events; after the run, the first peak at which the film's criterion holds
    (before the terminal event) marks a rebound window inside one step, whose crossing is
    located on the dense output. Returns (status, t, y, fired_slot, nfev, message).
    """
    from scipy.integrate import solve_ivp  # only this engine needs scipy
    from scipy.optimize import brentq

    n2 = y0.size
    n = n2 // 2
    work = np.empty(3 * n)
    fbuf = np.empty(n)

    def fun(t, y):
        out = np.empty(n2)
        rhs(y, film, E, free, out, fbuf)
        return out

    def jac(t, y):
        J = np.empty((n2, n2))
        jacobian(y, film, E, free, J)
        return J

    def ev_at(s, y):
        rhs(y, film, E, free, work, fbuf)
        return event_value(s, y, work, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset)

    slots = [int(s) for s in np.flatnonzero(active)]
    events = []
    for s in slots:

        def ev(t, y, s=s):
            return ev_at(s, y)

        ev.terminal = not bool(is_pressure_peak(s))
        ev.direction = -1
        events.append(ev)
    kw = dict(method=method, rtol=rtol, atol=atol, events=events, dense_output=True)
    if use_jac and method in ("Radau", "BDF", "LSODA"):
        kw["jac"] = jac
    sol = solve_ivp(fun, (t0, t_bound), y0, **kw)
    t_end = float(sol.t[-1])
    fired = -1
    if sol.status == 1:
        for i, s in enumerate(slots):
            if events[i].terminal and sol.t_events[i].size and sol.t_events[i][-1] == sol.t[-1]:
                fired = s
    # a rebound window inside one step, revealed by the pressure maximum
    best_t = math.inf
    best = None
    for i, s in enumerate(slots):
        if events[i].terminal or sol.t_events[i].size == 0:
            continue
        sr = (s // SLOTS_PER_FILM) * SLOTS_PER_FILM + SLOT_REBOUND
        if not active[sr]:
            continue
        for tp, yp in zip(sol.t_events[i], sol.y_events[i]):
            if tp >= best_t or tp > t_end:
                break
            e_pk = ev_at(sr, yp)
            if e_pk > 0.0:
                continue
            ia = max(int(np.searchsorted(sol.t, tp, side="left")) - 1, 0)
            ta = float(sol.t[ia])
            ea = ev_at(sr, sol.y[:, ia])
            if ea <= 0.0:
                continue
            tc = brentq(lambda tt, sr=sr: ev_at(sr, sol.sol(tt)), ta, tp, xtol=4 * _EPS, rtol=4 * _EPS)
            if tc < best_t:
                best_t, best = tc, (sr, ia)
            break
    ys = sol.y
    status = int(sol.status)
    if best is not None and best_t <= t_end:
        sr, ia = best
        y_c = sol.sol(best_t)
        ys = np.concatenate((sol.y[:, : ia + 1], y_c[:, None]), axis=1)
        t_end, fired, status = float(best_t), sr, 1
    if ys.shape[1]:
        Ws = ys[n:, :]
        kes = 0.5 * np.einsum("it,ij,jt->t", Ws, Minv, Ws)
        low = np.minimum.accumulate(np.concatenate(([stats[1]], kes)))
        stats[0] = max(stats[0], float(np.max(kes - low[:-1])))
        stats[1] = float(low[-1])
        stats[2:] = np.minimum(stats[2:], np.exp(ys[:n, :]).min(axis=1))
    return status, t_end, ys[:, -1].copy(), fired, int(sol.nfev), sol.message
