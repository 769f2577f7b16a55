"""The semi-discrete system's right-hand side and its Jacobian (analytic in Z and V, one
frozen-set difference per gap X), compiled.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.solvers.compiled.linalg import copy_into
from cradle.solvers.ehd.films.film import (
    film_block,
    film_speed,
    film_state,
    rigid_force,
)
from cradle.solvers.ehd.films.layout import (
    C_LCP_FAIL,
    C_NFEV,
    C_NONFINITE,
    F_EPS,
    F_LAM,
    F_VA,
    F_VB,
    F_VC,
    F_VISC,
    O_A,
    O_AREA,
    O_C,
    O_CAV,
    O_CINV,
    O_CNT,
    O_CNW,
    O_DXI,
    O_FPAR,
    O_M,
    O_MINV,
    O_MODE,
    O_QW,
    O_XI,
    O_XIF,
    arr4_f,
    mat_f,
    mat_i,
    mat_u8,
    vec_f,
    vec_i,
)
from cradle.solvers.ehd.films.linalg import (
    dot,
    vecmat,
)
from cradle.solvers.ehd.films.viscosity import (
    reduced_pressure,
)


@njit(cache=True, no_cfunc_wrapper=True)
def rhs_into(S, y, dy, frozen, cav_frozen):
    """dy = f(y); returns False on a failed complementarity solve or a non-finite state."""
    C_ = mat_f(S, np.int64(O_C))
    cnt_ = vec_i(S, np.int64(O_CNT))
    ipar_ = S[1]
    area_ = vec_f(S, np.int64(O_AREA))
    dxi_ = vec_f(S, np.int64(O_DXI))
    fpar_ = mat_f(S, np.int64(O_FPAR))
    mode_ = vec_i(S, np.int64(O_MODE))
    qw_ = vec_f(S, np.int64(O_QW))
    xi_ = vec_f(S, np.int64(O_XI))
    xif_ = vec_f(S, np.int64(O_XIF))
    n, nf, nb = ipar_[0], ipar_[1], ipar_[2]
    finite = ipar_[3] == 1
    cnt_[C_NFEV] += 1
    for k in range(y.size):
        if not math.isfinite(y[k]):
            cnt_[C_NONFINITE] = 1
            dy[:] = np.nan
            return False
    Ff = np.empty(nf)
    Q = np.zeros(n + 1)
    flux = np.empty(n)
    for f in range(nf):
        V = film_speed(S, f, y)
        lam = fpar_[f, F_LAM]
        base = f * n
        if mode_[f] == 0:
            for i in range(n):
                dy[base + i] = 0.0
            dy[nf * n + f] = -lam * V
            Ff[f] = rigid_force(y[nf * n + f], V)
            continue
        ok, X, Rw, P, Wd, H = film_state(S, f, y, frozen, cav_frozen[f])
        if not ok:
            cnt_[C_LCP_FAIL] = 1
            dy[:] = np.nan
            return False
        eps = fpar_[f, F_EPS]
        code = int(fpar_[f, F_VISC])
        va, vb, vc = fpar_[f, F_VA], fpar_[f, F_VB], fpar_[f, F_VC]
        for i in range(n):
            Q[i] = reduced_pressure(P[i], code, va, vb, vc)[0]
        Q[n] = 0.0
        for j in range(n):
            Hm = max(0.5 * (H[j] + H[j + 1]), 1e-12)
            flux[j] = xif_[j] * Hm * Hm * Hm / dxi_[j] * (Q[j + 1] - Q[j])
        inv12 = 1.0 / (12.0 * Rw * Rw)
        c = V / (Rw * Rw) if finite else 0.0
        for i in range(n):
            fl = flux[i] - (flux[i - 1] if i > 0 else 0.0)
            d = (fl * inv12 / area_[i] + V) / eps
            if c > 0.0:
                znext = y[base + i + 1] if i + 1 < n else Wd[n]
                d += c * xi_[i] * (znext - y[base + i]) / dxi_[i]
            elif c < 0.0 and i > 0:
                d += c * xi_[i] * (y[base + i] - y[base + i - 1]) / dxi_[i - 1]
            dy[base + i] = lam * d
        dy[nf * n + f] = -lam * V
        Ff[f] = Rw * Rw * dot(qw_, P)
    for b in range(nb):
        acc = 0.0
        for f in range(nf):
            acc += C_[b, f] * Ff[f]
        dy[nf * n + nf + b] = -acc
    return True


# --------------------------------------------------------------------------------------------
# Jacobian (analytic in Z and V, one frozen-set difference per gap X)
# --------------------------------------------------------------------------------------------


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def jac_into(S, y, J):
    """J = df/dy: analytic in Z and V (:func:`jac_films`), one frozen-set difference of
    :func:`rhs_into` per gap X; False if a film's pressure solve failed. Inlined (numba IR) into
    the integrator, so that neither jac_films nor rhs_into carries the other's compiled code."""
    ipar_ = S[1]
    mode_ = vec_i(S, np.int64(O_MODE))
    n, nf = ipar_[0], ipar_[1]
    N = y.size
    finite = ipar_[3] == 1
    cavs = np.zeros((nf, n), np.uint8)
    ok_all = jac_films(S, y, J, cavs)
    # gap columns by one-sided differences with the cavitation sets frozen
    f1 = np.empty(N)
    f2 = np.empty(N)
    y2 = y.copy()
    for f in range(nf):
        ix = nf * n + f
        if mode_[f] == 0:
            continue
        X = y[ix]
        dX = 1e-7 * max(abs(X), 1e-2)
        if finite and X + dX >= 1.0:
            dX = -dX
        ok1 = rhs_into(S, y, f1, np.bool_(True), cavs)
        y2[ix] = X + dX
        ok2 = rhs_into(S, y2, f2, np.bool_(True), cavs)
        y2[ix] = X
        if not (ok1 and ok2):
            ok_all = False
            continue
        for k in range(N):
            # only rows this film's X influences: its own Z, X rows and the bodies
            if k < nf * n and (k < f * n or k >= (f + 1) * n):
                continue
            if nf * n <= k < nf * n + nf and k != ix:
                continue
            J[k, ix] = (f2[k] - f1[k]) / dX
    return ok_all


@njit(cache=True, no_cfunc_wrapper=True)
def jac_films(S, y, J, cavs):
    """The films' blocks of J (Z and V columns, analytic; J zeroed first) at the cavitation sets
    their pressure solves find, which are copied into ``cavs``; False if a solve failed."""
    A_ = mat_f(S, np.int64(O_A))
    C_ = mat_f(S, np.int64(O_C))
    M_ = mat_f(S, np.int64(O_M))
    Minv_ = mat_f(S, np.int64(O_MINV))
    area_ = vec_f(S, np.int64(O_AREA))
    cav_ = mat_u8(S, np.int64(O_CAV))
    cinv_ = arr4_f(S, np.int64(O_CINV))
    cnw_ = mat_i(S, np.int64(O_CNW))
    dxi_ = vec_f(S, np.int64(O_DXI))
    fpar_ = mat_f(S, np.int64(O_FPAR))
    ipar_ = S[1]
    mode_ = vec_i(S, np.int64(O_MODE))
    qw_ = vec_f(S, np.int64(O_QW))
    xi_ = vec_f(S, np.int64(O_XI))
    xif_ = vec_f(S, np.int64(O_XIF))
    n, nf, nb = ipar_[0], ipar_[1], ipar_[2]
    J[:, :] = 0.0
    finite = ipar_[3] == 1
    ok_all = True
    for f in range(nf):
        lam = fpar_[f, F_LAM]
        base = f * n
        ix = nf * n + f
        V = film_speed(S, f, y)
        if mode_[f] == 0:
            X = y[ix]
            for b in range(nb):
                J[ix, nf * n + nf + b] = -lam * A_[f, b]
            # rigid force 3 V (1-X)^2/X while approaching: dF/dV, dF/dX
            if V > 0.0 and X < 1.0:
                dFdV = 3.0 * (1.0 - X) ** 2 / X
                dFdX = 3.0 * V * (-(1.0 - X) * 2.0 / X - (1.0 - X) ** 2 / (X * X))
                for b in range(nb):
                    J[nf * n + nf + b, ix] -= C_[b, f] * dFdX
                    for b2 in range(nb):
                        J[nf * n + nf + b, nf * n + nf + b2] -= C_[b, f] * dFdV * A_[f, b2]
            continue
        ok, X, Rw, P, Wd, H = film_state(S, f, y, np.bool_(False), cav_[f])
        if not ok:
            ok_all = False
            continue
        cav = cav_[f].copy()
        copy_into(cavs[f], cav)
        eps = fpar_[f, F_EPS]
        code = int(fpar_[f, F_VISC])
        va, vb, vc = fpar_[f, F_VA], fpar_[f, F_VB], fpar_[f, F_VC]
        # S = dP/dZ
        Smat = np.zeros((n, n))
        ncav = 0
        for i in range(n):
            ncav += cav[i]
        if ncav == 0:
            for i in range(n):
                for j in range(n):
                    Smat[i, j] = Minv_[i, j] / Rw
        else:
            k = film_block(S, f, cav)
            nw = cnw_[f, k]
            iw = np.empty(nw, np.int64)
            a = 0
            for i in range(n):
                if cav[i] == 0:
                    iw[a] = i
                    a += 1
            for a in range(nw):
                for b in range(nw):
                    Smat[iw[a], iw[b]] = cinv_[f, k, b, a] / Rw  # stored transposed
        Q = np.zeros(n + 1)
        phi = np.zeros(n)
        for i in range(n):
            q, fl = reduced_pressure(P[i], code, va, vb, vc)
            Q[i] = q
            phi[i] = fl
        g = np.empty(n)
        e = np.empty(n)
        for j in range(n):
            Hm = max(0.5 * (H[j] + H[j + 1]), 1e-12)
            g[j] = xif_[j] * Hm * Hm * Hm / dxi_[j]
            e[j] = 1.5 * xif_[j] * Hm * Hm / dxi_[j] * (Q[j + 1] - Q[j])
        inv = np.empty(n)
        for i in range(n):
            inv[i] = 1.0 / (12.0 * Rw * Rw * area_[i])
        # DPhi = dD/dQ diag(phi), tridiagonal: rows i, columns i-1, i, i+1
        # MS = M Smat (n+1, n); the rows and columns of Smat at cavitated nodes are zero, and
        # skipping them adds no term but +-0 (a dense product's terms in the same order otherwise)
        MS = np.zeros((n + 1, n))
        for i in range(n + 1):
            for q in range(n):
                a_iq = M_[i, q]
                if cav[q] == 0 and a_iq != 0.0:
                    for j in range(n):
                        MS[i, j] += a_iq * Smat[q, j]
        JZ = np.zeros((n, n))
        for i in range(n):
            # dD/dQ entries
            dm = g[i - 1] * inv[i] if i > 0 else 0.0
            d0 = (-g[i] - (g[i - 1] if i > 0 else 0.0)) * inv[i]
            dp = g[i] * inv[i] if i < n - 1 else 0.0
            # dD/dH entries (columns i-1, i, i+1 of H)
            hm = -e[i - 1] * inv[i] if i > 0 else 0.0
            h0 = e[i] * inv[i] - (e[i - 1] * inv[i] if i > 0 else 0.0)
            hp = e[i] * inv[i]
            for j in range(n):
                if cav[j] != 0:
                    continue  # a zero column of Smat and MS
                acc = d0 * phi[i] * Smat[i, j]
                if i > 0:
                    acc += dm * phi[i - 1] * Smat[i - 1, j]
                if i < n - 1:
                    acc += dp * phi[i + 1] * Smat[i + 1, j]
                acc2 = h0 * MS[i, j] + hp * MS[i + 1, j]
                if i > 0:
                    acc2 += hm * MS[i - 1, j]
                JZ[i, j] = acc / eps + Rw * acc2
        c = V / (Rw * Rw) if finite else 0.0
        dVcol = np.empty(n)
        if c > 0.0:
            for i in range(n):
                w = c * xi_[i] / dxi_[i]
                JZ[i, i] -= w
                if i + 1 < n:
                    JZ[i, i + 1] += w
                    znext = y[base + i + 1]
                else:
                    for j in range(n):
                        JZ[i, j] += w * Rw * MS[n, j]
                    znext = Wd[n]
                dVcol[i] = 1.0 / eps + xi_[i] * (znext - y[base + i]) / dxi_[i] / (Rw * Rw)
        elif c < 0.0:
            for i in range(n):
                if i > 0:
                    w = c * xi_[i] / dxi_[i - 1]
                    JZ[i, i] += w
                    JZ[i, i - 1] -= w
                    dVcol[i] = 1.0 / eps + xi_[i] * (y[base + i] - y[base + i - 1]) / dxi_[i - 1] / (Rw * Rw)
                else:
                    dVcol[i] = 1.0 / eps
        else:
            for i in range(n):
                dVcol[i] = 1.0 / eps
        for i in range(n):
            for j in range(n):
                J[base + i, base + j] = lam * JZ[i, j]
            for b in range(nb):
                J[base + i, nf * n + nf + b] = lam * dVcol[i] * A_[f, b]
        for b in range(nb):
            J[ix, nf * n + nf + b] = -lam * A_[f, b]
        qS = vecmat(qw_, Smat)
        w2 = Rw * Rw
        for b in range(nb):
            for j in range(n):
                J[nf * n + nf + b, base + j] = -C_[b, f] * (w2 * qS[j])
    return ok_all
