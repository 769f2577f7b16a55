"""Small dense linear algebra as plain compiled loops (compiles much faster than np.linalg / BLAS):
products, maxima and minima, and the bordered block-diagonal systems of several coupled films.
The dense LU of the one-film systems (and of the wetted-set inverse) is the shared one of
:mod:`cradle.solvers.compiled.linalg`; the factorisations here do the same arithmetic entry by entry.

The factorisations and solves use IEEE arithmetic (``error_model="numpy"``, as the shared LU):
a singular matrix gives non-finite values, which the integrator reports, instead of raising
ZeroDivisionError inside a compiled loop.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, no_cfunc_wrapper=True)
def vecmat(x, A):
    m, k = A.shape
    out = np.zeros(k)
    for i in range(m):
        xi = x[i]
        if xi != 0.0:
            for j in range(k):
                out[j] += xi * A[i, j]
    return out


@njit(cache=True, no_cfunc_wrapper=True)
def dot(x, y):
    acc = 0.0
    for i in range(x.size):
        acc += x[i] * y[i]
    return acc


# --------------------------------------------------------------------------------------------
# bordered block-diagonal systems (several films coupled only through a few shared unknowns)
# --------------------------------------------------------------------------------------------


#: LLVM inlines these into their callers; their loops index 1-D views from 0, so numba emits no
#: negative-index wraparound and LLVM vectorises them (the arithmetic of each entry is unchanged)
_inlined = njit(cache=True, no_cfunc_wrapper=True, forceinline=True)


@_inlined
def array_max(x):
    """np.max of a non-empty 1-D array as a loop: its first NaN, else the first of its largest values
    (numba's np.max compiles an n-dimensional iterator and an error path for the empty array)."""
    m = x[0]
    if m != m:
        return m
    for i in range(1, x.size):
        v = x[i]
        if v != v:
            return v
        if v > m:
            m = v
    return m


@_inlined
def array_min(x):
    """np.min as :func:`array_max`: the first NaN, else the first of the smallest values."""
    m = x[0]
    if m != m:
        return m
    for i in range(1, x.size):
        v = x[i]
        if v != v:
            return v
        if v < m:
            m = v
    return m


@_inlined
def _sub_scaled(dst, src, s):
    """dst -= s src, entry by entry."""
    for j in range(dst.size):
        dst[j] -= s * src[j]


@_inlined
def _sub_scaled4(d0, d1, d2, d3, src, s0, s1, s2, s3):
    """d_r -= s_r src for four rows at once (each row as :func:`_sub_scaled`; src read once)."""
    for j in range(src.size):
        v = src[j]
        d0[j] -= s0 * v
        d1[j] -= s1 * v
        d2[j] -= s2 * v
        d3[j] -= s3 * v


@_inlined
def _sub_dot(acc, a, x):
    """acc - a[0] x[0] - a[1] x[1] - ..., subtracted in this order."""
    for j in range(a.size):
        acc -= a[j] * x[j]
    return acc


@_inlined
def _sub_dot_nonzero(acc, a, x):
    """:func:`_sub_dot` without the terms whose x is zero."""
    for j in range(a.size):
        xj = x[j]
        if xj != 0.0:
            acc -= a[j] * xj
    return acc


@_inlined
def _eliminate_rows(A, rows, nr, k, e, film, b0, N):
    """Rows ``rows[:nr]`` -= A[i, k] row k over the columns k+1 .. e-1 and, for a film stage, the
    border columns; four rows per pass over row k (every entry gets the same single update)."""
    uk = A[k, k + 1 : e]
    bk = A[k, b0:N]
    q = 0
    while q + 4 <= nr:
        i0, i1, i2, i3 = rows[q], rows[q + 1], rows[q + 2], rows[q + 3]
        l0, l1, l2, l3 = A[i0, k], A[i1, k], A[i2, k], A[i3, k]
        _sub_scaled4(A[i0, k + 1 : e], A[i1, k + 1 : e], A[i2, k + 1 : e], A[i3, k + 1 : e], uk, l0, l1, l2, l3)
        if film:
            _sub_scaled4(A[i0, b0:N], A[i1, b0:N], A[i2, b0:N], A[i3, b0:N], bk, l0, l1, l2, l3)
        q += 4
    while q < nr:
        i = rows[q]
        _sub_scaled(A[i, k + 1 : e], uk, A[i, k])
        if film:
            _sub_scaled(A[i, b0:N], bk, A[i, k])
        q += 1


@njit(cache=True, no_cfunc_wrapper=True, error_model="numpy")
def bordered_factor(A, piv, nblk, n, LT):
    """LU factorisation, in place, of a matrix whose leading nblk*n rows and columns are block
    diagonal (nblk dense n x n blocks D_b, no coupling between blocks) and whose last
    m = N - nblk*n rows and columns (the border) are dense:

        A = [[D, E], [F, G]],  D = diag(D_1 .. D_nblk).

    Gaussian elimination with partial pivoting as :func:`cradle.solvers.compiled.linalg.lu_factor`, stage by stage: a column
    of block b takes its pivot from the rows of block b (border rows are eliminated, never
    chosen as pivots) and the update skips the rows and columns of the other blocks, which
    stay zero, so the factors keep the structure and cost about nblk (n + m)^3 / 3 instead of
    N^3 / 3; the border (then the Schur complement G - F D^-1 E) is factorised last, pivoting
    among its rows. ``piv`` holds the row swaps (LAPACK convention) and ``LT`` (N x N) receives
    each stage's multipliers by columns, LT[k, i] = A[i, k] for the rows i > k of the stage of
    pivot k, so that the forward substitution of :func:`bordered_solve` reads contiguous memory.

    Each entry receives the updates of the pivots in increasing order, one rounding each, as
    in the textbook row-by-row elimination; only the order in which entries are visited differs.
    """
    N = A.shape[0]
    b0 = nblk * n
    rows = np.empty(N, np.int64)
    for b in range(nblk + 1):
        o = b * n
        film = b < nblk
        e = o + n if film else N  # this stage's pivot rows and columns are o .. e-1
        for k in range(o, e):
            p = k
            amax = abs(A[k, k])
            for i in range(k + 1, e):
                v = abs(A[i, k])
                if v > amax:
                    amax = v
                    p = i
            piv[k] = p
            if p != k:
                for j in range(o, e):
                    tmp = A[k, j]
                    A[k, j] = A[p, j]
                    A[p, j] = tmp
                if film:
                    for j in range(b0, N):
                        tmp = A[k, j]
                        A[k, j] = A[p, j]
                        A[p, j] = tmp
            akk = A[k, k]
            if akk == 0.0:
                continue
            # the multipliers (stored in A[i, k]); rows whose multiplier is zero stay unchanged
            nr = np.int64(0)  # not the literal 0: numba would compile _eliminate_rows for it too
            for i in range(k + 1, e):
                lik = A[i, k] / akk
                A[i, k] = lik
                if lik != 0.0:
                    rows[nr] = i
                    nr += 1
            if film:
                for i in range(b0, N):
                    lik = A[i, k] / akk
                    A[i, k] = lik
                    if lik != 0.0:
                        rows[nr] = i
                        nr += 1
            _eliminate_rows(A, rows, nr, k, e, film, b0, N)
    # later stages neither swap nor update the multipliers of earlier ones
    for b in range(nblk + 1):
        o = b * n
        e = o + n if b < nblk else N
        for k in range(o, e):
            for i in range(k + 1, e):
                LT[k, i] = A[i, k]


@njit(cache=True, no_cfunc_wrapper=True, error_model="numpy")
def bordered_solve(A, LT, piv, nblk, n, rhs):
    """Solve A x = rhs with the factors of :func:`bordered_factor` (``A``, ``LT``, ``piv``);
    returns x. Each x[i] subtracts its terms in the same order as the textbook stage-by-stage
    substitutions; the blocks, independent of each other, advance side by side (their chains
    of dependent operations overlap), the border rows take the blocks' terms row by row."""
    N = A.shape[0]
    b0 = nblk * n
    x = rhs.copy()
    for k in range(b0):  # a block's swaps stay within its rows
        p = piv[k]
        if p != k:
            tmp = x[k]
            x[k] = x[p]
            x[p] = tmp
    for t in range(n):  # forward substitution in the blocks, column by column over LT
        for b in range(nblk):
            k = b * n + t
            xk = x[k]
            if xk != 0.0:
                _sub_scaled(x[k + 1 : (b + 1) * n], LT[k, k + 1 : (b + 1) * n], xk)
    xd = x[0:b0]
    for i in range(b0, N):  # the border rows: the blocks' pivots in order
        x[i] = _sub_dot_nonzero(x[i], A[i, 0:b0], xd)
    for k in range(b0, N):  # the border's own stage (its swaps leave the blocks' multipliers)
        p = piv[k]
        if p != k:
            tmp = x[k]
            x[k] = x[p]
            x[p] = tmp
    for k in range(b0, N):
        xk = x[k]
        if xk != 0.0:
            _sub_scaled(x[k + 1 : N], LT[k, k + 1 : N], xk)
    for i in range(N - 1, b0 - 1, -1):  # back substitution: the border, then the blocks
        x[i] = _sub_dot(x[i], A[i, i + 1 : N], x[i + 1 : N]) / A[i, i]
    xb = x[b0:N]
    for t in range(n - 1, -1, -1):
        for b in range(nblk - 1, -1, -1):
            i = b * n + t
            e = (b + 1) * n
            acc = _sub_dot(x[i], A[i, i + 1 : e], x[i + 1 : e])
            x[i] = _sub_dot(acc, A[i, b0:N], xb) / A[i, i]
    return x
