"""Compiled film equations and event functions of the simultaneous three-body model.

Used by both integration engines of :mod:`cradle.solvers.simultaneous.integrator` and by the
event logic of :mod:`cradle.solvers.simultaneous.events` (the model: :mod:`cradle.solvers.simultaneous.model`).
Variables are the model's scaled ones: U_k = ln(x_k / x_0,1-2), W_k = w_k / v0, time in
x_0,1-2 / v0. A lane's films are one table (:func:`film_table`, columns ``COL_*``).

Event functions (``event_value``) are numbered by slot: film k's at k * SLOTS_PER_FILM + one
of ``SLOT_*``, the end of the run last; every one is located in the direction -1 (falling
through zero). Pressure-peak slots mark the maximum of the axis pressure along an approach
(see :func:`pressure_peak`): they are not terminal, they let an integrator find a rebound
window narrower than one step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.solvers.compiled import linalg as _shared_linalg
from cradle.solvers.compiled.cache import cache_as_group
from cradle.solvers.compiled.linalg import lu_factor_inlined, lu_solve_into_inlined

# cached in a folder named after this file's contents (shared by every checkout) and the shared
# LU it calls, before the decorators run
cache_as_group([__file__], depends_on=[_shared_linalg.__file__])

#: Compiled, cached on disk; IEEE arithmetic (x/0 gives inf, as in numpy) instead of Python's
#: ZeroDivisionError checks, which block optimisation of the inner loops (6x slower). Called from
#: Python and from compiled code only, never as a C callback: numba does not generate (and
#: optimise and compile) the C-callable wrapper of each function (``no_cfunc_wrapper``).
kernel = njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)
#: The same, for small functions called at every step of the integrator: LLVM inlines them into
#: each caller (``alwaysinline``), which saves the call and the reference counting of every
#: array argument at each call (about a quarter of a step's time when they were calls)
step_kernel = njit(cache=True, error_model="numpy", forceinline=True, no_cfunc_wrapper=True)


# ------------------------------------------------------------------------------ film table
#: Columns of the film table (one row per film, scaled units).
COL_C = 0  # 6 pi mu a~^2 / (m_striker v0): the scaled film coefficient
COL_XF = 1  # x_f / x_0,1-2: the film acts for X < XF
COL_XM = 2  # x_max / x_0,1-2 (inf: no finite-layer terms)
COL_FINITE = 3  # 1 when x_max is finite
COL_OUTBOUND = 4  # 1 when the film resists separation too
COL_GT_ON = 5  # 1 when the x_gt criterion (eq 11) applies
COL_GT_A = 6  # 3 mu a~ v0 / ((p_gt - p_atm) x_0,1-2^2): X_gt^2 = A W (1 - X^2/XM^2) at the criterion
COL_XR_MODE = 7  # 0 none, 1 initial (running maximum speed), 2 instantaneous
COL_XR_B = 8  # c_r v0 / x_0,1-2^(5/2): X_r = (B W)^(2/5)
COL_XB_ON = 9  # 1 when the roughness criterion x_b applies
COL_XB = 10  # x_b / x_0,1-2
N_COLS = 11

XR_NONE, XR_INITIAL, XR_INSTANTANEOUS = 0, 1, 2
XR_MODES = {"none": XR_NONE, "initial": XR_INITIAL, "instantaneous": XR_INSTANTANEOUS}
#: Criterion codes (as cradle.solvers.base.CRITERION_CODE).
CODE_NONE, CODE_GT, CODE_R, CODE_B = 0, 1, 2, 3

# ------------------------------------------------------------------------------ event slots
#: Event functions of film k sit at k * SLOTS_PER_FILM + one of these; the end of the run last.
SLOT_REBOUND = 0  # X_k - largest criterion gap (down: rebound)
SLOT_SPEED_PEAK = 1  # dW_k/dt while W_k exceeds its running maximum (down: new maximum)
SLOT_APPROACH_END = 2  # W_k + offset (down: the approach is over)
SLOT_RELEASE = 3  # contact force of a held film (down: it would become tensile)
SLOT_PRESSURE_PEAK_GT = 4  # x_gt peak function (down: pressure maximum; not terminal)
SLOT_PRESSURE_PEAK_R = 5  # instantaneous x_r peak function (down: maximum; not terminal)
SLOTS_PER_FILM = 6
SLOT_NAMES = ("rebound", "peak", "approach_end", "release", "pressure_peak_gt", "pressure_peak_r")


#: a segment ends this fraction of the event tolerance short of a terminal event's root (both engines)
END_OFFSET_FRACTION = 1e-3


@step_kernel
def n_slots(n):
    """Event slots of a lane of ``n`` films: ``SLOTS_PER_FILM`` per film and the settling slot last."""
    return n * SLOTS_PER_FILM + 1


@step_kernel
def is_pressure_peak(slot):
    j = slot % SLOTS_PER_FILM
    return j == SLOT_PRESSURE_PEAK_GT or j == SLOT_PRESSURE_PEAK_R


def film_table(c, x_f, x_max, outbound, gt_a, xr_mode, xr_b, x_b) -> np.ndarray:
    """The film table of one lane (sequences of length n; ``gt_a``/``x_b`` entries None where off)."""
    n = len(c)
    t = np.zeros((n, N_COLS))
    for k in range(n):
        t[k, COL_C] = c[k]
        t[k, COL_XF] = x_f[k]
        t[k, COL_XM] = x_max[k]
        t[k, COL_FINITE] = 1.0 if math.isfinite(x_max[k]) else 0.0
        t[k, COL_OUTBOUND] = 1.0 if outbound[k] else 0.0
        if gt_a[k] is not None:
            t[k, COL_GT_ON] = 1.0
            t[k, COL_GT_A] = gt_a[k]
        t[k, COL_XR_MODE] = XR_MODES[xr_mode[k]]
        t[k, COL_XR_B] = xr_b[k]
        if x_b[k] is not None:
            t[k, COL_XB_ON] = 1.0
            t[k, COL_XB] = x_b[k]
    return t


# ------------------------------------------------------------------------------ film equations


@kernel
def film_h(film, k, u, w):
    """(X, s, acts, h) of film k at U = u, W = w: gap, X/x_max, whether it exerts a force,
    and h = (1 - s)^2 / X (eq 4 divided by the speed)."""
    X = math.exp(u)
    if X >= film[k, COL_XF] or (w <= 0.0 and film[k, COL_OUTBOUND] == 0.0):
        return X, 0.0, False, 0.0
    s = X / film[k, COL_XM] if film[k, COL_FINITE] != 0.0 else 0.0
    return X, s, True, (1.0 - s) * (1.0 - s) / X


@step_kernel
def rhs(y, film, E, free, out, f):
    """dy/dtau into ``out``: dU_k = -W_k/X_k for free films (0 when held), dW = -E f
    (``f``: scratch of size n for the film forces)."""
    n = film.shape[0]
    for k in range(n):
        w = y[n + k]
        X, s, acts, h = film_h(film, k, y[k], w)
        out[k] = -w / X if free[k] else 0.0
        f[k] = film[k, COL_C] * w * h
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += E[i, j] * f[j]
        out[n + i] = -acc


@kernel
def jacobian(y, film, E, free, J):
    """Analytic Jacobian of :func:`rhs` into ``J`` (2n x 2n)."""
    n = film.shape[0]
    for i in range(2 * n):
        for j in range(2 * n):
            J[i, j] = 0.0
    for k in range(n):
        if not free[k]:
            continue
        w = y[n + k]
        X, s, acts, h = film_h(film, k, y[k], w)
        J[k, k] = w / X
        J[k, n + k] = -1.0 / X
        dh_du = -(1.0 - s) * (1.0 + s) / X if acts else 0.0
        ck = film[k, COL_C]
        for i in range(n):
            J[n + i, k] = -E[i, k] * ck * w * dh_du
            J[n + i, n + k] = -E[i, k] * ck * h


@step_kernel
def film_force(y, film, k):
    """Scaled lubrication force of film k (eq 4), units m_striker v0^2 / x_0,1-2."""
    n = film.shape[0]
    w = y[n + k]
    X, s, acts, h = film_h(film, k, y[k], w)
    return film[k, COL_C] * w * h


@step_kernel
def contact_force(y, film, G, free_idx, j):
    """Compressive force transmitted by the j-th held film: n_C = -G f_F (>= 0 while it holds)."""
    acc = 0.0
    for m in range(free_idx.size):
        acc += G[j, m] * film_force(y, film, free_idx[m])
    return -acc


# ------------------------------------------------------------------------------ criteria


@step_kernel
def gt_gap(film, k, W):
    """Scaled x_gt of eq 11 at approach speed W (> 0)."""
    q = film[k, COL_GT_A] * W
    if film[k, COL_FINITE] != 0.0:
        xm2 = film[k, COL_XM] * film[k, COL_XM]
        return math.sqrt(q * xm2 / (xm2 + q))
    return math.sqrt(q)


@step_kernel
def crit_gap(film, k, W, Wmax):
    """Largest rebound gap of film k's criteria (scaled) at approach speed W with running maximum
    Wmax, and its criterion code (ties: gt, r, b)."""
    best = -math.inf
    code = CODE_NONE
    if film[k, COL_GT_ON] != 0.0 and W > 0.0:
        g = gt_gap(film, k, W)
        if g > best:
            best, code = g, CODE_GT
    mode = int(film[k, COL_XR_MODE])
    if mode == XR_INITIAL:
        wr = max(Wmax, W)
        if wr > 0.0:
            g = (film[k, COL_XR_B] * wr) ** 0.4
            if g > best:
                best, code = g, CODE_R
    elif mode == XR_INSTANTANEOUS and W > 0.0:
        g = (film[k, COL_XR_B] * W) ** 0.4
        if g > best:
            best, code = g, CODE_R
    if film[k, COL_XB_ON] != 0.0 and film[k, COL_XB] > best:
        best, code = film[k, COL_XB], CODE_B
    return best, code


@step_kernel
def pressure_peak(film, k, X, W, dW, which):
    """Peak function of a speed-dependent criterion along an approach: W d/dtau ln(p / p_c).

    ``which`` 0: x_gt, p = 3 mu a~ w (1 - s^2) / x^2 (eq 5 on the axis, the form eq 11 inverts):
    W dln p/dtau = dW + 2 W^2 / (X (1 - s^2)). ``which`` 1: instantaneous x_r, (x_r / x)^(5/2):
    dW + 2.5 W^2 / X. Positive before the maximum, negative after; +1 outside the film
    (s >= 1: still coming in), -1 when not approaching (W <= 0).
    """
    if W <= 0.0:
        return -1.0
    if which == 0:
        s = X / film[k, COL_XM] if film[k, COL_FINITE] != 0.0 else 0.0
        if s >= 1.0:
            return 1.0
        return dW + 2.0 * W * W / (X * (1.0 - s * s))
    return dW + 2.5 * W * W / X


@step_kernel
def settled_margin(y, film, contact, eps):
    """<= 0 when every film is separated (X >= XF, W <= 0), decayed (|W| <= eps) or held.

    Continuous in the state, so that its terminal event is located by root finding.
    """
    n = film.shape[0]
    out = -math.inf
    for k in range(n):
        if contact[k]:
            s = -eps
        else:
            X = math.exp(y[k])
            w = y[n + k]
            sep = max(1.0 - X / film[k, COL_XF], w)
            s = min(sep, abs(w) - eps)
        if s > out:
            out = s
    return out


@step_kernel
def event_value(slot, y, dy, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset):
    """Value of event function ``slot`` at state y with time derivative dy (:func:`rhs` at y)."""
    n = film.shape[0]
    if slot == n * SLOTS_PER_FILM:
        return settled_margin(y, film, contact, eps)
    k = slot // SLOTS_PER_FILM
    j = slot % SLOTS_PER_FILM
    W = y[n + k]
    if j == SLOT_REBOUND:
        return math.exp(y[k]) - crit_gap(film, k, W, wmax[k])[0]
    if j == SLOT_SPEED_PEAK:
        # local maximum of w_k above the running maximum: the x_r speed grows
        return dy[n + k] if W > wmax[k] else 1.0
    if j == SLOT_APPROACH_END:
        # the approach is over once w_k is clearly negative; the offset keeps the root away
        # from the round-off of an asymptotic decay w -> 0 (never crossed)
        return W + end_offset
    if j == SLOT_RELEASE:
        return contact_force(y, film, G, free_idx, contact_pos[k])
    return pressure_peak(film, k, math.exp(y[k]), W, dy[n + k], 0 if j == SLOT_PRESSURE_PEAK_GT else 1)


#: Slack of the end-of-run test: the terminal event is located by root finding to ~1e-15,
#: so the state it returns may sit a rounding error on the unsettled side.
SETTLE_TOL = 1e-10


@kernel
def relative_energy(W, Minv):
    """Relative kinetic energy 1/2 W.Minv.W (units m_striker v0^2)."""
    n = W.size
    ke = 0.0
    for i in range(n):
        for j in range(n):
            ke += W[i] * Minv[i, j] * W[j]
    return 0.5 * ke


@kernel
def contact_matrices(M, contact):
    """Effective mass matrix E (dW/dtau = -E f) and G (contact forces n_C = -G f_F) for a contact
    set; returns (E, G, free_idx, contact_idx)."""
    n = M.shape[0]
    nc = 0
    for k in range(n):
        if contact[k]:
            nc += 1
    nf = n - nc
    C = np.empty(nc, np.int64)
    F = np.empty(nf, np.int64)
    ic = 0
    jf = 0
    for k in range(n):
        if contact[k]:
            C[ic] = k
            ic += 1
        else:
            F[jf] = k
            jf += 1
    G = np.zeros((nc, nf))
    if nc == 0:
        return M.copy(), G, F, C
    E = np.zeros((n, n))
    if nf == 0:
        return E, G, F, C
    A = np.empty((nc, nc))
    for a in range(nc):
        for b in range(nc):
            A[a, b] = M[C[a], C[b]]
    piv = np.empty(nc, np.int64)
    lu_factor_inlined(A, piv)
    col = np.empty(nc)
    for m in range(nf):
        for a in range(nc):
            col[a] = M[C[a], F[m]]
        lu_solve_into_inlined(A, piv, col)
        for a in range(nc):
            G[a, m] = col[a]
    for i in range(nf):
        for j in range(nf):
            acc = M[F[i], F[j]]
            for c in range(nc):
                acc -= M[F[i], C[c]] * G[c, j]
            E[F[i], F[j]] = acc
    return E, G, F, C
