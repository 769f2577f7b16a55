"""Diagnostics of a film and the event functions of the integrator, compiled."""

from __future__ import annotations

import numpy as np
from numba import njit

from cradle.solvers.ehd.films.film import (
    film_speed,
    film_state,
)
from cradle.solvers.ehd.films.layout import (
    EV_COLLAPSE,
    EV_ENERGY,
    EV_FREE,
    EV_GAP_DOWN,
    EV_GAP_UP,
    EV_SPEED_DOWN,
    EV_SPEED_UP,
    EV_SPENT2,
    F_EPS,
    F_VA,
    F_VB,
    F_VC,
    F_VISC,
    I_NF,
    LN_FROZEN_VISCOSITY_RATIO,
    N_FILM_MEASURES,
    O_CAV,
    O_FPAR,
    O_MASS,
    O_MODE,
    O_QW,
    O_XI,
    mat_f,
    mat_u8,
    vec_f,
    vec_i,
)
from cradle.solvers.ehd.films.linalg import (
    array_max,
    array_min,
    dot,
)
from cradle.solvers.ehd.films.viscosity import log_viscosity_ratio


# inlined (numba IR) into its two compiled callers, event_at_point and the integrator's history
# record (it measures the films first): they are then the only compiled functions that carry the film tree
@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def film_measures(S, f, y, out):
    """out = (int P R dR, max P, min H, max eps*Wd, int P W R dR / eps, H on the axis, frozen
    radius, int P R^3 dR) of film f in resolved mode (N_FILM_MEASURES values; the fifth is twice
    the stored elastic energy / eps, >= 0 for P >= 0; the frozen radius is the outermost R at which
    ln(mu/mu0) falls through LN_FROZEN_VISCOSITY_RATIO, linear between nodes, 0 where the film
    is nowhere frozen). False if the pressure solve failed (out is then NaN)."""
    ipar_ = S[1]
    cav_ = mat_u8(S, np.int64(O_CAV))
    fpar_ = mat_f(S, np.int64(O_FPAR))
    qw_ = vec_f(S, np.int64(O_QW))
    xi_ = vec_f(S, np.int64(O_XI))
    n = ipar_[0]
    ok, X, Rw, P, Wd, H = film_state(S, f, y, np.bool_(False), cav_[f])
    if not ok:
        for q in range(N_FILM_MEASURES):
            out[q] = np.nan
        return False
    out[0] = Rw * Rw * dot(qw_, P)
    out[1] = array_max(P)
    out[2] = array_min(H)
    out[3] = fpar_[f, F_EPS] * array_max(Wd)
    acc = 0.0
    acc3 = 0.0
    for i in range(n):
        acc += qw_[i] * P[i] * Wd[i]
        acc3 += qw_[i] * xi_[i] * xi_[i] * P[i]
    out[4] = Rw * Rw * acc
    out[5] = H[0]
    code = int(fpar_[f, F_VISC])
    va, vb, vc = fpar_[f, F_VA], fpar_[f, F_VB], fpar_[f, F_VC]
    rf = 0.0
    lr_out = 0.0  # the meniscus node: no gauge pressure
    for i in range(n - 1, -1, -1):
        lr = log_viscosity_ratio(P[i], code, va, vb, vc)
        if lr >= LN_FROZEN_VISCOSITY_RATIO:
            w = (lr - LN_FROZEN_VISCOSITY_RATIO) / (lr - lr_out)
            rf = xi_[i] + w * (xi_[i + 1] - xi_[i])
            break
        lr_out = lr
    out[6] = Rw * rf
    out[7] = Rw * Rw * Rw * Rw * acc3
    return True


def event_value(S, y, kind, f, level, aux):
    """Value of one event function at state y (see the EV_* kinds), for callers in Python:
    :func:`event_at_point` with measures of its own. Not compiled itself: with the argument types
    the integrator passes (arrays, int64 kind and film, a float level) the call runs the machine
    code compiled for the integrator, instead of another function that carries the film's tree."""
    nf = int(S[1][I_NF])
    return float(event_at_point(S, y, kind, f, level, aux, np.empty((nf, N_FILM_MEASURES)), np.zeros(nf, np.int64)))


@njit(cache=True, no_cfunc_wrapper=True)
def event_at_point(S, y, kind, f, level, aux, meas, have):
    """Value of one event function at state y. The film measures of this point are computed on
    their first use and kept in row g of ``meas`` (``have[g]``: 0 not yet, 1 done, 2 the pressure
    solve failed; reset it for a new y), so that the events and the history row of one accepted
    step share them. A repeated solve at the same y would start from the set the first one stored
    and return the same values: sharing changes nothing but the cost.

    EV_SPENT2 (two-body, aux[0] = St): V^2 + (eps/(3 St)) int P W R dR, the bound on the
    final separation speed squared. EV_ENERGY: sum_b mass_b V_b^2 + sum_f aux[f] int P W R dR
    (twice the kinetic plus stored elastic energy in the caller's units).
    """
    ipar_ = S[1]
    mode_ = vec_i(S, np.int64(O_MODE))
    mass_ = vec_f(S, np.int64(O_MASS))
    fpar_ = mat_f(S, np.int64(O_FPAR))
    n, nf, nb = ipar_[0], ipar_[1], ipar_[2]
    if kind == EV_GAP_UP or kind == EV_GAP_DOWN:
        return y[nf * n + f] - level
    if kind == EV_SPEED_UP or kind == EV_SPEED_DOWN:
        return film_speed(S, f, y) - level
    if kind < 0:
        return 1.0
    if kind == EV_FREE and film_speed(S, f, y) >= 0.0:
        return 1.0
    # kinds that need the film state: one pass over the films concerned
    f_lo, f_hi = (0, nf) if kind == EV_ENERGY else (f, f + 1)
    E = 0.0
    for g in range(f_lo, f_hi):
        if mode_[g] == 0:
            if kind != EV_ENERGY:
                return 1.0
            continue
        if have[g] == 0:  # the first use of this film's measures at this point
            have[g] = 1 if film_measures(S, g, y, meas[g]) else 2
        if have[g] != 1:
            return 1.0
        m = meas[g]
        if kind == EV_COLLAPSE:
            return m[2] - level
        if kind == EV_FREE:
            return m[1] - level
        if kind == EV_SPENT2:
            V = y[nf * n + nf]
            return V * V + fpar_[0, F_EPS] / (3.0 * aux[0]) * m[4] - level
        E += aux[g] * m[4]
    if kind == EV_ENERGY:
        for b in range(nb):
            V = y[nf * n + nf + b]
            E += mass_[b] * V * V
        return E - level
    return 1.0


# ============================================================================================
# The compiled integrator
