"""The compiled lane of the simultaneous three-body model: a whole run on Radau IIA.

:func:`run_lane` is the lane driver of :mod:`cradle.solvers.simultaneous.events` (resolve the
initial state; then, segment after segment, arm the events, integrate to the first terminal
event, act on it) with the integration of each segment written out in it: a Radau IIA
integrator (order 5, third-order error estimate, collocation dense output) that follows scipy's
``Radau`` step by step, as :mod:`cradle.solvers.simultaneous.integrator` describes (its step
helpers and event location are there; the film equations are those of
:mod:`cradle.solvers.simultaneous.equations`).

Why one function: numba would otherwise compile a segment integrator on its own and then again
inside the lane (LLVM inlines it there), or splice its IR into the lane before type inference,
which copies the whole segment's IR block by block and cost about a tenth of the group's compile.
Written as one function it is typed, optimised and compiled once.
"""

from __future__ import annotations

import math

import numpy as np

from cradle.solvers.compiled import linalg as _shared_linalg
from cradle.solvers.compiled import roots as _shared_roots
from cradle.solvers.compiled.cache import cache_with_dependencies
from cradle.solvers.compiled.linalg import copy_into, lu_factor_inlined, lu_solve_into_inlined
from cradle.solvers.simultaneous import equations as _eq
from cradle.solvers.simultaneous import events as _events
from cradle.solvers.simultaneous import integrator as _integrator
from cradle.solvers.simultaneous.equations import (
    END_OFFSET_FRACTION,
    SLOT_REBOUND,
    SLOTS_PER_FILM,
    contact_matrices,
    event_value,
    is_pressure_peak,
    jacobian,
    kernel,
    n_slots,
    rhs,
)
from cradle.solvers.simultaneous.events import (
    AFTER_EVENT,
    AT_START,
    F_TAU,
    I_CAPPED,
    lane_finish,
    resolve,
    segment_end,
    segment_ready,
    segment_setup,
)
from cradle.solvers.simultaneous.integrator import (
    FAIL_MAX_STEPS,
    FAIL_NONE,
    FAIL_STEP_TOO_SMALL,
    NO_SLOT,
    SEG_EVENT,
    SEG_FAILED,
    SEG_T_BOUND,
    brent_on_dense,
    dense_into,
    event_on_dense,
    rms_norm,
    track,
)

cache_with_dependencies(
    __file__, _eq.__file__, _events.__file__, _integrator.__file__, _shared_linalg.__file__, _shared_roots.__file__
)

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


@kernel
def run_lane(
    y,
    film,
    M,
    Minv,
    mh,
    e_d,
    Wmax,
    contact,
    n_reb,
    n_contact,
    first_crit,
    first_gap,
    ist,
    fst,
    stats,
    rtol,
    atol,
    eps,
    zeno,
    max_events,
    t_max,
    max_steps,
):
    """A whole run of the simultaneous model on the compiled Radau engine (state arrays in/out).

    Each segment starts from the lane's state at its time ``fst[F_TAU]`` and integrates to the
    first terminal event of its armed slots (direction -1 each; pressure-peak slots are not
    terminal, they locate a rebound window inside a step) or to ``t_max``, at most ``max_steps``
    steps; ``stats`` (in/out: [energy_rise, ke_min, min_gap_0 .. min_gap_{n-1}]) is updated with
    the relative kinetic energy and the gaps at every step point. The segment's outcome (status
    as solve_ivp's: 0 at t_max, 1 at a terminal event, -1 failed; its end time, fired slot,
    right-hand-side evaluations and failure reason) goes to
    :func:`~cradle.solvers.simultaneous.events.segment_end`, and the impulses of its event to
    :func:`~cradle.solvers.simultaneous.events.resolve`.
    """
    n2 = y.size
    n = n2 // 2
    end_offset = END_OFFSET_FRACTION * eps
    rtol = max(rtol, 100.0 * _EPS)
    newton_tol = max(10.0 * _EPS / rtol, min(0.03, rtol**0.5))
    # the segment's work arrays, once per lane (each is written before it is read in a segment)
    y_out = np.empty(n2)
    ys = np.empty(n2)
    f = np.empty(n2)
    fbuf = np.empty(n)
    work_y = np.empty(n2)
    work_f = np.empty(n2)
    work_e = np.empty(3 * n)
    ybuf = np.empty(n2)
    f_new = np.empty(n2)
    J = np.empty((n2, n2))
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
    y_old = np.empty(n2)
    y_new = np.empty(n2)
    f_real = np.empty(n2)
    f_cplx = np.empty(n2, dtype=np.complex128)
    err = np.empty(n2)
    ZE = np.empty(n2)
    scale = np.empty(n2)
    ns = n_slots(n)
    g = np.empty(ns)
    g_new = np.empty(ns)
    # the initial state first: the striker may start inside a criterion
    if not resolve(
        y,
        film,
        M,
        Minv,
        mh,
        e_d,
        Wmax,
        contact,
        n_reb,
        n_contact,
        first_crit,
        first_gap,
        ist,
        stats,
        zeno,
        max_events,
        AT_START,
    ):
        ist[I_CAPPED] = 1
    while segment_ready(y, film, contact, ist, fst, eps, max_events, t_max):
        E, G, free_idx, contact_idx = contact_matrices(M, contact)
        free, contact_pos, active, wseg = segment_setup(film, contact, contact_idx, Wmax)
        # ---------------------------------------------------------------- the segment
        t0 = fst[F_TAU]
        copy_into(ys, y)
        rhs(ys, film, E, free, f, fbuf)
        nfev = 1
        # the initial step: scipy's select_initial_step for an error estimator of order 3 (one
        # right-hand side evaluation; written out here, its only caller)
        interval = abs(t_max - t0)
        if interval == 0.0:
            h_abs = 0.0
        else:
            d0 = 0.0
            d1 = 0.0
            for q in range(n2):
                sc = atol + abs(ys[q]) * rtol
                d0 += (ys[q] / sc) ** 2
                d1 += (f[q] / sc) ** 2
            d0 = math.sqrt(d0 / n2)
            d1 = math.sqrt(d1 / n2)
            if d0 < 1e-5 or d1 < 1e-5:
                h0 = 1e-6
            else:
                h0 = 0.01 * d0 / d1
            h0 = min(h0, interval)
            for q in range(n2):
                work_y[q] = ys[q] + h0 * f[q]
            rhs(work_y, film, E, free, work_f, fbuf)
            d2 = 0.0
            for q in range(n2):
                sc = atol + abs(ys[q]) * rtol
                d2 += ((work_f[q] - f[q]) / sc) ** 2
            d2 = math.sqrt(d2 / n2) / h0
            if d1 <= 1e-15 and d2 <= 1e-15:
                h1 = max(1e-6, h0 * 1e-3)
            else:
                h1 = (0.01 / max(d1, d2)) ** 0.25
            h_abs = min(100.0 * h0, h1, interval)
        nfev += 1
        jacobian(ys, film, E, free, J)
        h_abs_old = -1.0
        error_norm_old = -1.0
        current_jac = True
        lu_valid = False
        copy_into(y_old, ys)
        have_sol = False
        t = t0
        t_old = t0
        h_last = 1.0
        for s in range(ns):
            g_new[s] = 1.0  # unarmed slots
        n_steps = 0
        seg_status, t_end, fired, fail = SEG_T_BOUND, t, NO_SLOT, FAIL_NONE
        while True:
            # ---------------------------------------------------------------- events at the step point
            # (the segment's start first): the armed event functions, one place for all points; a
            # sign change since the last point ends the segment at the earliest root in that step
            t_first = math.inf
            first = NO_SLOT
            for s in range(ns):
                if active[s]:
                    g_new[s] = event_value(s, ys, f, film, contact, wseg, G, free_idx, contact_pos, eps, end_offset)
            if n_steps > 0:
                for s in range(ns):
                    if not active[s] or not (g[s] >= 0.0 and g_new[s] <= 0.0):
                        continue
                    root = brent_on_dense(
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
                        wseg,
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
                        e_pk = event_on_dense(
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
                            wseg,
                            G,
                            free_idx,
                            contact_pos,
                            eps,
                            end_offset,
                            work_e,
                        )
                        if e_pk > 0.0:
                            continue
                        root = brent_on_dense(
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
                            wseg,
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
                dense_into(t_first, t_old, h_last, y_old, Q, y_out)
                track(y_out, n, Minv, stats)
                seg_status, t_end, fired = SEG_EVENT, t_first, first
                break
            track(ys, n, Minv, stats)
            if t == t_max:
                copy_into(y_out, ys)
                seg_status, t_end = SEG_T_BOUND, t
                break
            if n_steps >= max_steps:
                copy_into(y_out, ys)
                seg_status, t_end, fail = SEG_FAILED, t, FAIL_MAX_STEPS
                break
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
            too_small = False
            n_iter = 0
            rate = -1.0
            error_norm = 0.0
            safety = 0.9
            t_new = t
            h = 0.0
            while not accepted:
                if h_abs < min_step:
                    too_small = True
                    break
                h = h_abs
                t_new = t + h
                if t_new - t_max > 0.0:
                    t_new = t_max
                h = t_new - t
                h_abs = abs(h)
                if have_sol:
                    for i in range(3):
                        dense_into(t + h * _C[i], t_old, h_last, y_old, Q, ybuf)
                        for q in range(n2):
                            Z0[i, q] = ybuf[q] - ys[q]
                else:
                    for i in range(3):
                        for q in range(n2):
                            Z0[i, q] = 0.0
                for q in range(n2):
                    scale[q] = atol + abs(ys[q]) * rtol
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
                                work_y[q] = ys[q] + Z[i, q]
                            rhs(work_y, film, E, free, work_f, fbuf)
                            nfev += 1
                            for q in range(n2):
                                F[i, q] = work_f[q]
                                if not math.isfinite(work_f[q]):
                                    finite = False
                        if not finite:
                            break
                        for q in range(n2):
                            f_real[q] = (
                                F[0, q] * _TI[0, 0] + F[1, q] * _TI[0, 1] + F[2, q] * _TI[0, 2] - M_real * Wn[0, q]
                            )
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
                        for q in range(n2):
                            for i in range(3):
                                Wn[i, q] += dW[i, q]
                            for i in range(3):
                                Z[i, q] = _T[i, 0] * Wn[0, q] + _T[i, 1] * Wn[1, q] + _T[i, 2] * Wn[2, q]
                        if dW_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dW_norm < newton_tol):
                            converged = True
                            break
                        dW_norm_old = dW_norm
                    n_iter = k_it + 1
                    if not converged:
                        if current_jac:
                            break
                        jacobian(ys, film, E, free, J)
                        current_jac = True
                        lu_valid = False
                if not converged:
                    h_abs *= 0.5
                    lu_valid = False
                    continue
                for q in range(n2):
                    y_new[q] = ys[q] + Z[2, q]
                    ZE[q] = (Z[0, q] * _E[0] + Z[1, q] * _E[1] + Z[2, q] * _E[2]) / h
                    err[q] = f[q] + ZE[q]
                    scale[q] = atol + max(abs(ys[q]), abs(y_new[q])) * rtol
                lu_solve_into_inlined(LU_real, piv_r, err)
                error_norm = rms_norm(err, scale)
                safety = 0.9 * (2 * _NEWTON_MAXITER + 1) / (2 * _NEWTON_MAXITER + n_iter)
                if rejected and error_norm > 1.0:
                    for q in range(n2):
                        work_y[q] = ys[q] + err[q]
                    rhs(work_y, film, E, free, work_f, fbuf)
                    nfev += 1
                    for q in range(n2):
                        err[q] = work_f[q] + ZE[q]
                    lu_solve_into_inlined(LU_real, piv_r, err)
                    error_norm = rms_norm(err, scale)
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
            if too_small:
                copy_into(y_out, ys)
                seg_status, t_end, fail = SEG_FAILED, t, FAIL_STEP_TOO_SMALL
                break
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
            # dense output of this step: ys(t_old + x h) = y_old + Q [x, x^2, x^3]
            for q in range(n2):
                y_old[q] = ys[q]
                for c in range(3):
                    Q[q, c] = Z[0, q] * _P[0, c] + Z[1, q] * _P[1, c] + Z[2, q] * _P[2, c]
                ys[q] = y_new[q]
                f[q] = f_new[q]
            t_old = t
            h_last = t_new - t
            h_abs = h_abs * factor
            t = t_new
            have_sol = True
            n_steps += 1
        # ---------------------------------------------------------------- the segment's event
        if not segment_end(seg_status, t_end, fired, nfev, fail, y_out, y, film, Wmax, contact, ist, fst):
            break
        if not resolve(
            y,
            film,
            M,
            Minv,
            mh,
            e_d,
            Wmax,
            contact,
            n_reb,
            n_contact,
            first_crit,
            first_gap,
            ist,
            stats,
            zeno,
            max_events,
            AFTER_EVENT,
        ):
            ist[I_CAPPED] = 1
    lane_finish(ist)
