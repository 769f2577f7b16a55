"""The bordered LU of the multi-film EHD systems (cradle.solvers.ehd.films.linalg) to the last bit.

The compiled kernels visit the entries in a vectorisable order (four rows per pass, blocks side
by side, multipliers read from a transposed copy), but each entry must still receive its
operations in the order of the textbook stage-by-stage elimination and substitutions, so that
the integrator's results do not move by a rounding. The reference here is those textbook loops
in plain Python floats (one IEEE rounding per operation, no fused multiply-add), compared with
exact equality, the sign of zeros included.
"""

from __future__ import annotations

import numpy as np
import pytest
from stored_environment import same_environment

from cradle.solvers.ehd import films as kf


def _textbook_factor(A, nblk, n):
    """Row-by-row elimination with partial pivoting, stage by stage (blocks, then the border)."""
    A = [list(map(float, row)) for row in A]
    N = len(A)
    b0 = nblk * n
    piv = [0] * N
    for b in range(nblk + 1):
        o = b * n
        film = b < nblk
        e = o + n if film else N
        cols = list(range(o, e)) + (list(range(b0, N)) if film else [])
        for k in range(o, e):
            p = max(range(k, e), key=lambda i: (abs(A[i][k]), -i))
            piv[k] = p
            if p != k:
                for j in cols:
                    A[k][j], A[p][j] = A[p][j], A[k][j]
            akk = A[k][k]
            if akk == 0.0:
                continue
            for i in list(range(k + 1, e)) + (list(range(b0, N)) if film else []):
                lik = A[i][k] / akk
                A[i][k] = lik
                if lik != 0.0:
                    for j in [j for j in cols if j > k]:
                        A[i][j] = A[i][j] - lik * A[k][j]
    return A, piv


def _textbook_solve(A, piv, nblk, n, rhs):
    N = len(A)
    b0 = nblk * n
    x = list(map(float, rhs))
    for b in range(nblk + 1):
        o = b * n
        film = b < nblk
        e = o + n if film else N
        for k in range(o, e):
            x[k], x[piv[k]] = x[piv[k]], x[k]
        for k in range(o, e):
            if x[k] != 0.0:
                for i in list(range(k + 1, e)) + (list(range(b0, N)) if film else []):
                    x[i] = x[i] - A[i][k] * x[k]
    for i in range(N - 1, b0 - 1, -1):
        acc = x[i]
        for j in range(i + 1, N):
            acc = acc - A[i][j] * x[j]
        x[i] = acc / A[i][i]
    for b in range(nblk - 1, -1, -1):
        o = b * n
        for i in range(o + n - 1, o - 1, -1):
            acc = x[i]
            for j in list(range(i + 1, o + n)) + list(range(b0, N)):
                acc = acc - A[i][j] * x[j]
            x[i] = acc / A[i][i]
    return x


def _bordered_matrix(rng, nblk, n, m, zero_fraction):
    """Random block-bordered matrix, rows scaled over 12 decades, some entries zeroed (as the
    cavitated nodes of a film zero rows and columns of its Jacobian)."""
    N = nblk * n + m
    b0 = nblk * n
    A = np.zeros((N, N))
    for b in range(nblk):
        blk = slice(b * n, (b + 1) * n)
        A[blk, blk] = rng.normal(size=(n, n)) * 0.3 + np.eye(n) * rng.uniform(0.2, 2.0)
        A[blk, b0:] = rng.normal(size=(n, m))
        A[b0:, blk] = rng.normal(size=(m, n))
    A[b0:, b0:] = rng.normal(size=(m, m)) + np.eye(m)
    A[rng.random((N, N)) < zero_fraction] = 0.0
    np.fill_diagonal(A, np.where(np.diag(A) == 0.0, 1.0, np.diag(A)))
    return A * 10.0 ** rng.uniform(-6, 6, size=N)[:, None]


@pytest.mark.parametrize("zero_column", [0, 1, 5, 47])
def test_bordered_factor_with_zero_pivots_equals_the_textbook_loops(zero_column):
    """A column that is zero in its stage's rows gives a zero pivot (the elimination skips it),
    alone or as the second of a pair of pivots."""
    rng = np.random.default_rng(zero_column)
    nblk, n, m = 2, 48, 5
    A = _bordered_matrix(rng, nblk, n, m, 0.0)
    A[n : 2 * n, n + zero_column] = 0.0
    A[: zero_column + 1, zero_column] = 0.0
    A[zero_column + 1 : n, zero_column] = 0.0
    F = A.copy()
    piv = np.empty(A.shape[0], np.int64)
    kf.bordered_factor(F, piv, nblk, n, np.zeros_like(A))
    F_ref, piv_ref = _textbook_factor(A, nblk, n)
    assert list(piv) == piv_ref
    assert _same_bits(F, F_ref)


def test_a_singular_matrix_solves_to_non_finite_values_not_an_exception():
    """A zero pivot (a zero column) gives inf/nan from the solve (IEEE division), which the
    integrator reports as a non-finite step, instead of raising inside the compiled loop."""
    rng = np.random.default_rng(7)
    nblk, n, m = 2, 9, 5
    A = _bordered_matrix(rng, nblk, n, m, 0.0)
    A[:, 3] = 0.0  # singular: column 3 is zero in every row
    N = A.shape[0]
    piv = np.empty(N, np.int64)
    LT = np.zeros((N, N))
    kf.bordered_factor(A, piv, nblk, n, LT)
    x = kf.bordered_solve(A, LT, piv, nblk, n, np.ones(N))
    assert not np.all(np.isfinite(x))


def _same_bits(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.array_equal(a, b) and np.array_equal(np.signbit(a), np.signbit(b))


@pytest.mark.parametrize("nblk,n,m", [(2, 48, 5), (2, 9, 5), (3, 7, 4), (1, 6, 2), (2, 5, 1)])
@pytest.mark.parametrize("zero_fraction", [0.0, 0.4])
def test_bordered_factor_and_solve_equal_the_textbook_loops_bit_for_bit(nblk, n, m, zero_fraction):
    rng = np.random.default_rng(1000 * nblk + 10 * n + m + int(10 * zero_fraction))
    N = nblk * n + m
    for _trial in range(3):
        A = _bordered_matrix(rng, nblk, n, m, zero_fraction)
        F = A.copy()
        piv = np.empty(N, np.int64)
        LT = np.zeros((N, N))
        kf.bordered_factor(F, piv, nblk, n, LT)
        F_ref, piv_ref = _textbook_factor(A, nblk, n)
        assert list(piv) == piv_ref
        assert _same_bits(F, F_ref)
        rhs = rng.normal(size=N) * 10.0 ** rng.uniform(-3, 3, size=N)
        rhs[rng.random(N) < 0.3] = 0.0  # zero entries: the substitutions skip their terms
        x = kf.bordered_solve(F, LT, piv, nblk, n, rhs)
        assert _same_bits(x, _textbook_solve(F_ref, piv_ref, nblk, n, rhs))


#: Three-body ehd-pv collisions (nominal alpha, default numerics) as computed before the bordered
#: loops were reordered for speed (the textbook loops): every float to the bit, as float.hex
_STORED_THREE_BODY = {
    ("hmu_cs_tk", 2.45): {
        "outcome": "NC",
        "e_w23": "0x1.0c578833fce98p-3",
        "min_gap_m": ("0x1.049c51b531a95p-16", "0x1.a7faa417c1962p-18"),
        "peak_pressure_Pa": ("0x1.2a3c8d5ff2e54p+39", "0x1.4fa02e0b5aed4p+34"),
        "final_speeds": ("0x1.289c6da5b3635p-2", "0x1.289bba48f84e9p-2", "0x1.aec7d811544dbp-2"),
        "n_steps": 2341,
        "nfev": 9774,
    },
    ("lmu_ss_tk", 1.0): {
        "outcome": "FA",
        "e_w23": "0x0.0p+0",
        "min_gap_m": ("0x1.4dacb7dac26ebp-16", "0x1.56ea897aff872p-18"),
        "peak_pressure_Pa": ("0x1.7b3d0f8e49d29p+21", "0x1.a4bee3106f0fcp+22"),
        "final_speeds": ("0x1.55616337880c8p-2", "0x1.55506992ca362p-2", "0x1.554e3335adbdap-2"),
        "n_steps": 327,
        "nfev": 1161,
    },
}


#: the libraries that computed _STORED_THREE_BODY (to the bit only with these)
_STORED_WITH = {"numpy": "2.4.6", "scipy": "1.17.1", "numba": "0.68.1", "llvmlite": "0.50.0"}


@pytest.mark.parametrize("name,st", sorted(_STORED_THREE_BODY))
def test_three_body_collisions_reproduce_the_stored_results_to_the_bit(name, st):
    from cradle.io.library import load_library
    from cradle.physics.models import build_pairs, get_model
    from cradle.physics.piezoviscosity import ViscosityLaw
    from cradle.solvers.ehd.three_body import collide_case

    case = load_library().case(name)
    v0 = st * build_pairs(case, get_model("ehd-pv"))[0].stokes_velocity
    r = collide_case(case, [v0], ViscosityLaw("barus", case.oil.pressure_viscosity))[0]
    ref = _STORED_THREE_BODY[(name, st)]
    if not same_environment(_STORED_WITH):
        # other libraries round differently and the adaptive steps differ (the lowest allowed
        # versions: 2376 steps against 2341, e_w23 within 5e-7): the outcome and the physics hold
        # to the integrator's accuracy, the peak pressure (sampled at the steps) to 1e-3
        assert (r.status, r.outcome) == ("ok", ref["outcome"])
        np.testing.assert_allclose(r.e_w23, float.fromhex(ref["e_w23"]), rtol=1e-5, atol=1e-9)
        for key, rtol in (("min_gap_m", 1e-5), ("peak_pressure_Pa", 1e-3), ("final_speeds", 1e-5)):
            np.testing.assert_allclose(getattr(r, key), list(map(float.fromhex, ref[key])), rtol=rtol, err_msg=key)
        return
    assert (r.status, r.outcome, r.n_steps, r.nfev) == ("ok", ref["outcome"], ref["n_steps"], ref["nfev"])
    assert r.e_w23 == float.fromhex(ref["e_w23"])
    for key in ("min_gap_m", "peak_pressure_Pa", "final_speeds"):
        assert tuple(getattr(r, key)) == tuple(map(float.fromhex, ref[key])), key
