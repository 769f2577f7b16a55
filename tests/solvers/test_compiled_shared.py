"""The compiled LU and Brent root finder shared by the simultaneous and EHD integrators, against
numpy's solver and scipy's brentq."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from cradle.solvers.compiled.linalg import lu_factor, lu_factor_inlined, lu_solve, lu_solve_into, lu_solve_into_inlined
from cradle.solvers.compiled.roots import BRENT_F, BRENT_STATE_SIZE, RTOL, XTOL, brent_start, brent_step


@pytest.mark.parametrize("dtype", [np.float64, np.complex128])
def test_lu_solves_as_numpy_does(dtype):
    rng = np.random.default_rng(7)
    for n in (1, 2, 5, 12):
        A = rng.normal(size=(n, n)).astype(dtype)
        if dtype is np.complex128:
            A = A + 1j * rng.normal(size=(n, n))
        b = rng.normal(size=n).astype(dtype)
        LU, piv = A.copy(), np.empty(n, np.int64)
        lu_factor(LU, piv)
        x = lu_solve(LU, piv, b)
        np.testing.assert_allclose(A @ x, b, rtol=0, atol=1e-12 * np.abs(A).sum())
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-10)
        y = b.copy()
        lu_solve_into(LU, piv, y)
        assert np.array_equal(x, y)


@pytest.mark.parametrize("dtype", [np.float64, np.complex128])
def test_the_inlined_entry_points_give_the_same_bits(dtype):
    """The per-step integrator calls the inlined LU; EHD calls lu_factor / lu_solve_into: one
    arithmetic, so the factors, pivots and solutions agree bit for bit."""
    rng = np.random.default_rng(11)
    for n in (1, 4, 9):
        A = rng.normal(size=(n, n)).astype(dtype)
        b = rng.normal(size=n).astype(dtype)
        if dtype is np.complex128:
            A = A + 1j * rng.normal(size=(n, n))
            b = b - 0.5j * rng.normal(size=n)
        if n > 1:
            A[0, 0] = 0.0  # a row swap at the first column
        LU1, piv1, LU2, piv2 = A.copy(), np.empty(n, np.int64), A.copy(), np.empty(n, np.int64)
        lu_factor(LU1, piv1)
        lu_factor_inlined(LU2, piv2)
        assert np.array_equal(LU1, LU2) and np.array_equal(piv1, piv2)
        x1, x2 = b.copy(), b.copy()
        lu_solve_into(LU1, piv1, x1)
        lu_solve_into_inlined(LU2, piv2, x2)
        assert np.array_equal(x1, x2)
        np.testing.assert_allclose(x1, np.linalg.solve(A, b), rtol=1e-10)


def test_lu_pivots_on_the_largest_entry():
    A = np.array([[1e-20, 1.0], [1.0, 1.0]])  # without pivoting the elimination loses x[0]
    piv = np.empty(2, np.int64)
    LU = A.copy()
    lu_factor(LU, piv)
    assert list(piv) == [1, 1]
    np.testing.assert_allclose(lu_solve(LU, piv, np.array([1.0, 2.0])), [1.0, 1.0], rtol=1e-15)


def _brent(f, a, b, max_steps=100):
    state = np.empty(BRENT_STATE_SIZE)
    done, x = brent_start(state, a, b, f(a), f(b))
    steps, calls = 1, 2
    while not done and steps < max_steps:
        state[BRENT_F] = f(x)
        calls += 1
        done, x = brent_step(state)
        steps += 1
    return x, calls


@pytest.mark.parametrize(
    ("f", "a", "b"),
    [
        (lambda x: math.cos(x) - x, 0.0, 1.0),
        (lambda x: x**3 - 2.0 * x - 5.0, 2.0, 3.0),
        (lambda x: math.exp(x) - 1e3, 0.0, 20.0),
        (lambda x: math.tanh(50.0 * (x - 0.3)), -1.0, 2.0),  # flat far from the root: bisection steps
    ],
)
def test_brent_takes_scipy_brentqs_steps(f, a, b):
    """Step for step scipy's C brentq with solve_ivp's tolerances: the same root and call count."""
    calls = 0

    def counted(x):
        nonlocal calls
        calls += 1
        return f(x)

    expected = brentq(counted, a, b, xtol=XTOL, rtol=RTOL)
    root, ours = _brent(f, a, b)
    assert root == expected
    assert ours == calls


def test_brent_returns_an_end_that_is_a_root():
    assert _brent(lambda x: x - 1.0, 1.0, 2.0) == (1.0, 2)
    assert _brent(lambda x: x - 2.0, 1.0, 2.0) == (2.0, 2)
