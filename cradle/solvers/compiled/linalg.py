"""Small dense LU factorisation with partial pivoting, compiled (plain loops compile far faster
than np.linalg / LAPACK inside numba and beat them on matrices of a few dozen rows).

One implementation for every compiled integrator: the Newton iterations of the EHD films' BDF
(:mod:`cradle.solvers.ehd.films.bdf`, real matrices) and of the simultaneous model's Radau IIA
(:mod:`cradle.solvers.simultaneous.integrator`, a real and a complex matrix), and the contact
matrices of the simultaneous model. Arithmetic as LAPACK's getrf/getrs: the pivot is the entry
of largest |re| + |im| (izamax; for real matrices the largest |a|), row swaps recorded in ``piv``.
"""

from __future__ import annotations

from numba import njit

from cradle.solvers.compiled.cache import cache_as_group

# cached in a folder named after this file's contents, before the decorators run; the modules
# that call these functions put this file in their own cache stamp
cache_as_group([__file__])

#: IEEE arithmetic (x/0 gives inf, as numpy) instead of Python's ZeroDivisionError checks: a
#: singular matrix shows up as non-finite values the callers already report. Never a C callback,
#: so numba builds no C-callable wrapper (``no_cfunc_wrapper``).
kernel = njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)
#: The same, inlined by LLVM into each caller (``alwaysinline``): the ``*_inlined`` entry points,
#: for an integrator that factors and solves systems of a few rows at every step, where the call
#: and the reference counting of its array arguments cost as much as the arithmetic
inlined_kernel = njit(cache=True, error_model="numpy", forceinline=True, no_cfunc_wrapper=True)


@inlined_kernel
def copy_into(dst, src):
    """dst[:] = src (1-D, the same size) as a loop: numba's slice assignment from an array compiles
    its shape-mismatch message, with string formatting, into every function that uses it."""
    for i in range(dst.size):
        dst[i] = src[i]


@inlined_kernel
def lu_factor_inlined(A, piv):
    """:func:`lu_factor`, inlined into its caller."""
    m = A.shape[0]
    for c in range(m):
        p = c
        best = abs(A[c, c].real) + abs(A[c, c].imag)
        for r in range(c + 1, m):
            a = abs(A[r, c].real) + abs(A[r, c].imag)
            if a > best:
                best, p = a, r
        piv[c] = p
        if p != c:
            for q in range(m):
                tmp = A[c, q]
                A[c, q] = A[p, q]
                A[p, q] = tmp
        d = A[c, c]
        if d == 0:
            continue
        for r in range(c + 1, m):
            A[r, c] = A[r, c] / d
            l = A[r, c]
            if l != 0:
                for q in range(c + 1, m):
                    A[r, q] -= l * A[c, q]


@inlined_kernel
def lu_solve_into_inlined(LU, piv, b):
    """:func:`lu_solve_into`, inlined into its caller."""
    m = LU.shape[0]
    for c in range(m):
        p = piv[c]
        if p != c:
            tmp = b[c]
            b[c] = b[p]
            b[p] = tmp
    for r in range(m):
        acc = b[r]
        for q in range(r):
            acc -= LU[r, q] * b[q]
        b[r] = acc
    for r in range(m - 1, -1, -1):
        acc = b[r]
        for q in range(r + 1, m):
            acc -= LU[r, q] * b[q]
        b[r] = acc / LU[r, r]


@kernel
def lu_factor(A, piv):
    """In-place LU with partial pivoting of a small square matrix (real or complex); ``piv``: row swaps."""
    lu_factor_inlined(A, piv)


@kernel
def lu_solve_into(LU, piv, b):
    """Solve LU x = b in place (``b`` overwritten with x), with the factors of :func:`lu_factor`."""
    lu_solve_into_inlined(LU, piv, b)


@kernel
def lu_solve(LU, piv, b):
    """x with LU x = b (``b`` left unchanged)."""
    x = b.copy()
    lu_solve_into(LU, piv, x)
    return x
