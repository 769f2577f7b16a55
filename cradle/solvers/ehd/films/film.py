"""One film, compiled: the cavitation complementarity problem for the pressure, then geometry,
pressure, deflection and film thickness from the state.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.solvers.compiled.linalg import copy_into, lu_factor_inlined, lu_solve_into_inlined
from cradle.solvers.ehd.films.layout import (
    CACHE_SLOTS,
    F_EPS,
    F_PC,
    F_RDOM,
    O_A,
    O_CAV,
    O_CCPL,
    O_CINV,
    O_CKEY,
    O_CNEXT,
    O_CNW,
    O_FPAR,
    O_MINVT,
    O_MNN,
    O_MNNT,
    O_MT,
    O_XI,
    arr3_f,
    arr3_u8,
    arr4_f,
    mat_f,
    mat_i,
    mat_u8,
    vec_f,
    vec_i,
)


@njit(cache=True, no_cfunc_wrapper=True)
def _sweep(AT, x, out, m):
    """out[:m] += A x for A = AT.T, column by column: each out[i] adds A[i, j] x[j] for j = 0, 1, ..
    as a row dot product would (same rounding), while the inner loop runs over contiguous
    memory and vectorises."""
    for j in range(x.size):
        xj = x[j]
        for i in range(m):
            out[i] += AT[j, i] * xj


@njit(cache=True, no_cfunc_wrapper=True)
def film_block(S, f, cav):
    """Cache slot with the inverse of Mnn on the wetted set of ``cav`` (computed when missing),
    stored transposed (``cinv[f, k, b, a]`` = inverse[a, b]) for the column sweeps of film_state."""
    Mnn_ = mat_f(S, np.int64(O_MNN))
    ccpl_ = arr3_f(S, np.int64(O_CCPL))
    cinv_ = arr4_f(S, np.int64(O_CINV))
    ckey_ = arr3_u8(S, np.int64(O_CKEY))
    cnext_ = vec_i(S, np.int64(O_CNEXT))
    cnw_ = mat_i(S, np.int64(O_CNW))
    n = cav.size
    for k in range(CACHE_SLOTS):
        if cnw_[f, k] < 0:
            continue
        same = True
        for i in range(n):
            if ckey_[f, k, i] != cav[i]:
                same = False
                break
        if same:
            return k
    k = cnext_[f]
    cnext_[f] = (k + 1) % CACHE_SLOTS
    nw = 0
    iw = np.empty(n, np.int64)
    for i in range(n):
        if cav[i] == 0:
            iw[nw] = i
            nw += 1
    sub = np.empty((nw, nw))
    for a in range(nw):
        for b in range(nw):
            sub[a, b] = Mnn_[iw[a], iw[b]]
    if nw > 0:
        # the inverse column by column from one LU factorisation (sub is factored in place)
        piv = np.empty(nw, np.int64)
        lu_factor_inlined(sub, piv)
        col = np.empty(nw)
        for b in range(nw):
            for a in range(nw):
                col[a] = 0.0
            col[b] = 1.0
            lu_solve_into_inlined(sub, piv, col)
            for a in range(nw):
                cinv_[f, k, b, a] = col[a]
    for a in range(nw):
        acc = 0.0
        for i in range(n):
            if cav[i] != 0:
                acc += Mnn_[iw[a], i]
        ccpl_[f, k, a] = acc
    for i in range(n):
        ckey_[f, k, i] = cav[i]
    cnw_[f, k] = nw
    return k


# --------------------------------------------------------------------------------------------
# one film: geometry, pressure, deflection, film thickness
# --------------------------------------------------------------------------------------------


# one call site: typed inside film_state, no library of its own
@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def film_rw(S, f, X):
    fpar_ = mat_f(S, np.int64(O_FPAR))
    ipar_ = S[1]
    if ipar_[3] == 1:
        return math.sqrt(max(2.0 * (1.0 - X), 1e-300))
    return fpar_[f, F_RDOM]


@njit(cache=True, no_cfunc_wrapper=True)
def film_state(S, f, y, frozen, cav_use):
    """(ok, X, Rw, P, Wd, H) of film f; Wd = deflection/eps on the n+1 nodes, H the film thickness.

    The pressure solves the complementarity problem P >= Pc, G = Mnn P - Z/Rw >= 0,
    (P - Pc) G = 0 by block pivoting, warm-started from the film's last set, which it updates;
    with ``frozen`` the set ``cav_use`` is taken as given (no pivoting). ok is False when the
    pivoting did not converge.
    """
    MT_ = mat_f(S, np.int64(O_MT))
    MnnT_ = mat_f(S, np.int64(O_MNNT))
    MinvT_ = mat_f(S, np.int64(O_MINVT))
    cav_ = mat_u8(S, np.int64(O_CAV))
    ccpl_ = arr3_f(S, np.int64(O_CCPL))
    cinv_ = arr4_f(S, np.int64(O_CINV))
    cnw_ = mat_i(S, np.int64(O_CNW))
    fpar_ = mat_f(S, np.int64(O_FPAR))
    ipar_ = S[1]
    xi_ = vec_f(S, np.int64(O_XI))
    n = ipar_[0]
    nf = ipar_[1]
    X = y[nf * n + f]
    Rw = film_rw(S, f, X)
    P = np.empty(n)
    Pc = fpar_[f, F_PC]
    # Z / Rw and 1 + max |Z / Rw| as loops (NaN if any entry is: zmax only enters comparisons)
    zr = np.empty(n)
    zmax = 0.0
    for i in range(n):
        zr[i] = y[f * n + i] / Rw
        a = abs(zr[i])
        if a > zmax or a != a:
            zmax = a
    zmax = 1.0 + zmax
    cav = np.empty(n, np.uint8)
    copy_into(cav, cav_use if frozen else cav_[f])
    ok = False
    rhs = np.empty(n)
    pw = np.empty(n)
    G = np.empty(n)
    for _ in range(4 * n + 10):
        # pressure on the current set
        ncav = 0
        for i in range(n):
            ncav += cav[i]
        if ncav == 0:
            for i in range(n):
                P[i] = 0.0
            _sweep(MinvT_, zr, P, n)
        else:
            kslot = film_block(S, f, cav)
            nw = cnw_[f, kslot]
            a = 0
            for i in range(n):
                if cav[i] == 0:
                    rhs[a] = zr[i] - Pc * ccpl_[f, kslot, a]
                    a += 1
            for a in range(nw):
                pw[a] = 0.0
            _sweep(cinv_[f, kslot], rhs[:nw], pw, nw)
            a = 0
            for i in range(n):
                if cav[i] == 0:
                    P[i] = pw[a]
                    a += 1
                else:
                    P[i] = Pc
        if frozen:
            ok = True
            break
        anyW = False
        anyC = False
        best = -1
        gbest = 0.0
        if ncav > 0:
            # the gap function G = Mnn P - Z/Rw, needed on the cavitated nodes
            for i in range(n):
                G[i] = -zr[i]
            _sweep(MnnT_, P, G, n)
        for i in range(n):
            if cav[i] == 0:
                if P[i] < Pc - 1e-12 * zmax:
                    anyW = True
            else:
                if G[i] < -1e-12 * zmax:
                    anyC = True
                    if best < 0 or -G[i] > gbest:
                        best = i
                        gbest = -G[i]
        if not anyW and not anyC:
            ok = True
            copy_into(cav_[f], cav)
            break
        if anyW:
            for i in range(n):
                if cav[i] == 0 and P[i] < Pc - 1e-12 * zmax:
                    cav[i] = 1
            if anyC:
                cav[best] = 0
        else:
            for i in range(n):
                if cav[i] != 0 and G[i] < -1e-12 * zmax:
                    cav[i] = 0
    Wd = np.zeros(n + 1)
    _sweep(MT_, P, Wd, n + 1)
    for i in range(n + 1):
        Wd[i] *= Rw
    eps = fpar_[f, F_EPS]
    H = np.empty(n + 1)
    for i in range(n + 1):
        H[i] = X + 0.5 * Rw * Rw * xi_[i] * xi_[i] + eps * Wd[i]
    return ok, X, Rw, P, Wd, H


@njit(cache=True, no_cfunc_wrapper=True)
def film_speed(S, f, y):
    A_ = mat_f(S, np.int64(O_A))
    ipar_ = S[1]
    n, nf, nb = ipar_[0], ipar_[1], ipar_[2]
    v = 0.0
    for b in range(nb):
        v += A_[f, b] * y[nf * n + nf + b]
    return v


# one call site (rhs_into): typed there, no library of its own
@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def rigid_force(X, V):
    """int P R dR of the rigid finite-layer film, 3 V (1 - X)^2 / X, while approaching (else 0)."""
    if V <= 0.0 or X >= 1.0:
        return 0.0
    return 3.0 * V * (1.0 - X) ** 2 / X
