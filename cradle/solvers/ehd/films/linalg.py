"""Small dense linear algebra as plain compiled loops (compiles much faster than np.linalg / BLAS):
products, the inverse, and the bordered block-diagonal systems of several coupled films. The
dense LU is the shared one of :mod:`cradle.solvers.compiled.linalg`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from cradle.solvers.compiled.linalg import lu_factor, lu_solve


@njit(cache=True)
def matvec(A, x):
    m, k = A.shape
    out = np.zeros(m)
    for i in range(m):
        acc = 0.0
        for j in range(k):
            acc += A[i, j] * x[j]
        out[i] = acc
    return out


@njit(cache=True)
def vecmat(x, A):
    m, k = A.shape
    out = np.zeros(k)
    for i in range(m):
        xi = x[i]
        if xi != 0.0:
            for j in range(k):
                out[j] += xi * A[i, j]
    return out


@njit(cache=True)
def matmat(A, B):
    m, k = A.shape
    p = B.shape[1]
    out = np.zeros((m, p))
    for i in range(m):
        for l in range(k):
            a = A[i, l]
            if a != 0.0:
                for j in range(p):
                    out[i, j] += a * B[l, j]
    return out


@njit(cache=True)
def dot(x, y):
    acc = 0.0
    for i in range(x.size):
        acc += x[i] * y[i]
    return acc


@njit(cache=True)
def inverse(A):
    n = A.shape[0]
    LU = A.copy()
    piv = np.empty(n, np.int64)
    lu_factor(LU, piv)
    out = np.empty((n, n))
    e = np.zeros(n)
    for j in range(n):
        e[:] = 0.0
        e[j] = 1.0
        col = lu_solve(LU, piv, e)
        for i in range(n):
            out[i, j] = col[i]
    return out


# --------------------------------------------------------------------------------------------
# bordered block-diagonal systems (several films coupled only through a few shared unknowns)
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def bordered_factor(A, piv, nblk, n):
    """LU factorisation, in place, of a matrix whose leading nblk*n rows and columns are block
    diagonal (nblk dense n x n blocks D_b, no coupling between blocks) and whose last
    m = N - nblk*n rows and columns (the border) are dense:

        A = [[D, E], [F, G]],  D = diag(D_1 .. D_nblk).

    Gaussian elimination with partial pivoting as :func:`lu_factor`, stage by stage: a column
    of block b takes its pivot from the rows of block b (border rows are eliminated, never
    chosen as pivots) and the update skips the rows and columns of the other blocks, which
    stay zero, so the factors keep the structure and cost about nblk (n + m)^3 / 3 instead of
    N^3 / 3; the border (then the Schur complement G - F D^-1 E) is factorised last, pivoting
    among its rows. ``piv`` holds the row swaps (LAPACK convention) for :func:`bordered_solve`.
    """
    N = A.shape[0]
    b0 = nblk * n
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
            for i in range(k + 1, e):
                _eliminate(A, i, k, akk, e, film, b0, N)
            if film:
                for i in range(b0, N):
                    _eliminate(A, i, k, akk, e, film, b0, N)


@njit(cache=True)
def _eliminate(A, i, k, akk, e, film, b0, N):
    """Row i -= (A[i, k] / akk) row k over the stage's columns k+1 .. e-1 (and, for a film
    stage, the border columns); the multiplier is stored in A[i, k]."""
    lik = A[i, k] / akk
    A[i, k] = lik
    if lik != 0.0:
        for j in range(k + 1, e):
            A[i, j] -= lik * A[k, j]
        if film:
            for j in range(b0, N):
                A[i, j] -= lik * A[k, j]


@njit(cache=True)
def bordered_solve(A, piv, nblk, n, rhs):
    """Solve A x = rhs with the factors of :func:`bordered_factor`; returns x."""
    N = A.shape[0]
    b0 = nblk * n
    x = rhs.copy()
    for b in range(nblk + 1):  # forward substitution, stage by stage
        o = b * n
        film = b < nblk
        e = o + n if film else N
        for k in range(o, e):
            p = piv[k]
            if p != k:
                tmp = x[k]
                x[k] = x[p]
                x[p] = tmp
        for k in range(o, e):
            xk = x[k]
            if xk != 0.0:
                for i in range(k + 1, e):
                    x[i] -= A[i, k] * xk
                if film:
                    for i in range(b0, N):
                        x[i] -= A[i, k] * xk
    for i in range(N - 1, b0 - 1, -1):  # back substitution: the border, then each block
        acc = x[i]
        for j in range(i + 1, N):
            acc -= A[i, j] * x[j]
        x[i] = acc / A[i, i]
    for b in range(nblk - 1, -1, -1):
        o = b * n
        for i in range(o + n - 1, o - 1, -1):
            acc = x[i]
            for j in range(i + 1, o + n):
                acc -= A[i, j] * x[j]
            for j in range(b0, N):
                acc -= A[i, j] * x[j]
            x[i] = acc / A[i, i]
    return x
