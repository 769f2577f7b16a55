"""The radial grid and the half-space deformation operator of the EHD film, and the operators
every collision on one grid shares; the inversion of the reduced pressure of a viscosity law.

Derivation and quadrature in docs/ehd.md; used by :mod:`cradle.solvers.ehd.collision` (two
bodies) and :mod:`cradle.solvers.ehd.three_body` (both films at once).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.special import ellipkm1

from cradle.solvers.ehd import films as kf

__all__ = ["deformation_matrix", "film_operators", "half_space_deflection", "pressure_of_reduced", "radial_grid"]


_GL_N = 8
_GL_T, _GL_W = np.polynomial.legendre.leggauss(_GL_N)
_GL_T = 0.5 * (_GL_T + 1.0)  # nodes on [0, 1]
_GL_W = 0.5 * _GL_W


def _log_weights(t: np.ndarray) -> np.ndarray:
    """Weights w_q with sum_q w_q f(t_q) = int_0^1 f(t) ln(t) dt exactly for deg f < len(t)."""
    k = np.arange(len(t))
    vander = t[None, :] ** k[:, None]
    moments = -1.0 / (k + 1.0) ** 2
    return np.linalg.solve(vander, moments)


_GL_LOGW = _log_weights(_GL_T)

# K(m) = A(m1) + B(m1) ln(1/m1), m1 = 1 - m, with B(m1) = K(m1)/pi = 1/2 sum c_n m1^n.
# B truncated after m1^4 leaves O(m1^5 ln m1) in A: smooth enough for Gauss-Legendre.
_B_COEF = 0.5 * np.array([1.0, 1.0 / 4.0, 9.0 / 64.0, 25.0 / 256.0, 1225.0 / 16384.0])


def _kernel(r: np.ndarray, s: np.ndarray) -> np.ndarray:
    """g(r, s) = s/(r+s) K(k), k = 2 sqrt(r s)/(r+s); K via ellipkm1 (accurate near k = 1)."""
    m1 = ((r - s) / (r + s)) ** 2
    return s / (r + s) * ellipkm1(m1)


def _kernel_split(r: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """g = greg + gsing * ln|r - s|, both smooth in s near s = r (r > 0)."""
    m1 = ((r - s) / (r + s)) ** 2
    B = np.polyval(_B_COEF[::-1], m1)
    with np.errstate(divide="ignore"):
        A = ellipkm1(m1) - B * np.log(1.0 / m1)
    frac = s / (r + s)
    greg = frac * (A + 2.0 * B * np.log(r + s))
    gsing = -2.0 * frac * B
    return greg, gsing


@lru_cache(maxsize=32)
def radial_grid(n_radial: int, grid_stretch: float) -> np.ndarray:
    """Nodes xi_0 = 0 < ... < xi_n = 1, xi_j = sinh(beta j/n)/sinh(beta)."""
    eta = np.linspace(0.0, 1.0, int(n_radial) + 1)
    if grid_stretch > 0:
        xi = np.sinh(grid_stretch * eta) / math.sinh(grid_stretch)
    else:
        xi = eta.copy()
    xi[0], xi[-1] = 0.0, 1.0
    xi.setflags(write=False)
    return xi


def _build_deformation_matrix(xi: np.ndarray) -> np.ndarray:
    """M[i, j] = int phi_j(s) g(xi_i, s) ds for hat functions phi_j on the nodes xi (j = 0..n).

    Cell by cell: 8-point Gauss-Legendre where the kernel is smooth (the nearest log
    singularity is at least one cell away: error ~ (3 + sqrt 8)^-16), and on the two cells
    touching s = xi_i the split g = greg + gsing ln|xi_i - s| with product integration of the
    logarithm (weights exact for polynomials of degree 7 against ln t). The singularity is
    never sampled.
    """
    n = len(xi) - 1
    M = np.zeros((n + 1, n + 1))
    a, b = xi[:-1], xi[1:]
    h = b - a
    s = a[:, None] + h[:, None] * _GL_T[None, :]  # (n cells, Q)
    phiL = (b[:, None] - s) / h[:, None]  # hat of the left node of each cell
    phiR = 1.0 - phiL
    for i in range(n + 1):
        r = xi[i]
        if r == 0.0:
            # axis: s/(0+s) K(0) = pi/2 exactly
            cellL = 0.5 * np.pi * h * 0.5
            M[i, :-1] += cellL
            M[i, 1:] += cellL
            continue
        g = _kernel(r, s)  # (n, Q)
        wq = _GL_W[None, :] * h[:, None]
        contribL = (g * phiL * wq).sum(axis=1)
        contribR = (g * phiR * wq).sum(axis=1)
        # replace the (at most two) cells that touch s = r
        for c in (i - 1, i):
            if c < 0 or c >= n:
                continue
            hc = h[c]
            if c == i:  # singularity at the left end: s = r + hc t
                sc = r + hc * _GL_T
            else:  # singularity at the right end: s = r - hc t
                sc = r - hc * _GL_T
            greg, gsing = _kernel_split(r, sc)
            pL = (b[c] - sc) / hc
            pR = 1.0 - pL
            # int over cell of phi*(greg + gsing*(ln hc + ln t)) hc dt
            for p, col in ((pL, c), (pR, c + 1)):
                val = hc * (np.dot(_GL_W, p * (greg + gsing * math.log(hc))) + np.dot(_GL_LOGW, p * gsing))
                if col == c:
                    contribL[c] = val
                else:
                    contribR[c] = val
        M[i, :-1] += contribL
        M[i, 1:] += contribR
    return M


@lru_cache(maxsize=16)
def deformation_matrix(n_radial: int, grid_stretch: float) -> np.ndarray:
    """Cached (n+1) x (n+1) matrix on ``radial_grid``: w_i = sum_j M_ij p_j for piecewise-linear
    p on [0, 1] (zero beyond), w_i = int_0^1 p(s) s/(xi_i+s) K(...) ds. Read-only."""
    M = _build_deformation_matrix(radial_grid(n_radial, grid_stretch))
    M.setflags(write=False)
    return M


def half_space_deflection(r_m: np.ndarray, p_Pa: np.ndarray, theta_per_Pa: float) -> np.ndarray:
    """Sum of both surfaces' normal deflections w(r_i) = 4 theta int p(s) s/(r+s) K ds [m] for a
    piecewise-linear axisymmetric pressure given on the increasing nodes r_m (r_m[0] = 0,
    p = 0 beyond r_m[-1]). Uses the same cell-by-cell quadrature as the solver."""
    r_m = np.asarray(r_m, float)
    p_Pa = np.asarray(p_Pa, float)
    if r_m.ndim != 1 or r_m.shape != p_Pa.shape or r_m[0] != 0.0 or np.any(np.diff(r_m) <= 0):
        raise ValueError("r_m must be increasing from 0 and match p_Pa in shape")
    L = r_m[-1]
    M = _build_deformation_matrix(r_m / L)
    return 4.0 * theta_per_Pa * L * (M @ p_Pa)


@lru_cache(maxsize=16)
def film_operators(n_radial: int, grid_stretch: float):
    """Grid-only operators shared by every collision on this grid (cached)."""
    n = int(n_radial)
    xi = radial_grid(n, grid_stretch)
    M = deformation_matrix(n, grid_stretch)[:, :n]  # drop the boundary hat (p = 0 there)
    Mnn = np.ascontiguousarray(M[:n, :])
    Minv = np.linalg.inv(Mnn)
    dxi = np.diff(xi)  # n face spacings, face f between node f and f+1
    xif = 0.5 * (xi[:-1] + xi[1:])  # face positions
    # control volume of node i: [xif[i-1], xif[i]] (xif[-1] := 0); area = int xi dxi over it
    area = 0.5 * (xif**2 - np.concatenate(([0.0], xif[:-1])) ** 2)
    # force weights: int phi_j xi dxi (exact for piecewise-linear P), boundary hat dropped
    a, b = xi[:-1], xi[1:]
    h = b - a
    qw = np.zeros(n + 1)
    qw[:-1] += h * (2 * a + b) / 6.0
    qw[1:] += h * (a + 2 * b) / 6.0
    qw = qw[:n]
    for arr in (M, Mnn, Minv, dxi, xif, area, qw):
        arr.setflags(write=False)
    return xi, M, Mnn, Minv, dxi, xif, area, qw


def pressure_of_reduced(Q: np.ndarray, visc) -> np.ndarray:
    """Invert Q(P) of the viscosity law (monotone; bracketed Newton) for every node."""
    code = int(visc[0])
    if code == 0:
        return np.asarray(Q, float).copy()
    out = np.empty(len(Q))
    for i, q in enumerate(Q):
        lo, hi = min(q, 0.0) - 1.0, max(q, 0.0)
        # Q <= P for P >= 0 (fluidity <= 1): expand hi until Q(hi) >= q; fails if q >= sup Q
        k = 0
        while kf.reduced_pressure(hi, code, visc[1], visc[2], visc[3])[0] < q:
            hi = 2.0 * hi + 1.0
            k += 1
            if k > 200:
                raise ValueError(f"reduced pressure {q:g} beyond the law's limit (the film has solidified)")
        P = hi
        for _ in range(200):
            Qp, dQ = kf.reduced_pressure(P, code, visc[1], visc[2], visc[3])
            if Qp > q:
                hi = P
            else:
                lo = P
            step = (Qp - q) / dQ if dQ > 0 else math.inf
            Pn = P - step
            if not (lo < Pn < hi):
                Pn = 0.5 * (lo + hi)
            if abs(Pn - P) <= 1e-14 * (1.0 + abs(P)):
                P = Pn
                break
            P = Pn
        out[i] = P
    return out
