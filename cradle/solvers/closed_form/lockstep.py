"""The two-body collision of :mod:`cradle.solvers.closed_form.kernel` for a few lanes at once,
in lockstep.

One lane is a chain of Newton iterations, each waiting on the last one's exp and log: the
core's arithmetic units idle on that latency. Here ``LANES`` lanes take each step together
(every root finder runs one iteration for each lane still iterating, the lane loop innermost),
so the core overlaps the independent chains of several lanes. Every lane runs the same
arithmetic in the same order as :func:`~cradle.solvers.closed_form.kernel.collide` (the same
``newton_step``, ``merge_criterion``, ``fixed_gap_criterion``, ``rebound``): the results are
bit for bit those of the one-lane code, iteration counts included.

A block is described by ``PB`` (LANES, N_PARAMS), lane j's parameter vector in row j (all
rows alike for one pair; the series model mixes its two pairs), a float work array ``W``
(N_W, LANES) and an integer one ``IW`` (N_I, LANES), whose rows are named below; results are
left in their rows.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from cradle.physics import constants as _constants
from cradle.solvers import base as _base
from cradle.solvers.closed_form import kernel as _kernel
from cradle.solvers.closed_form.kernel import (
    _B,
    _F_FINAL_GAP,
    _F_GT,
    _F_PEAK_GT,
    _F_PEAK_R,
    _F_R,
    _GT,
    _NOT_CONVERGED,
    _OK,
    _R,
    BLOCK,
    F_AGGLOMERATION,
    JIT_OPTIONS,
    KIND,
    NEWTON_MAXITER,
    P_EXP_U0,
    P_FINITE,
    P_HAS_GT,
    P_HAS_XB,
    P_K,
    P_LOG_CK,
    P_LOG_XB,
    P_TWO_X0_XM,
    P_U0,
    P_UF,
    P_X0,
    P_XR_COEF,
    P_XR_MODE,
    PARALLEL_MIN_LANES,
    XR_INITIAL,
    XR_INSTANTANEOUS,
    _eval,
    block_grid,
    fixed_gap_criterion,
    lane_p_gt,
    log_threshold,
    merge_criterion,
    newton_step,
    pair_parameters,
    rebound,
)
from cradle.solvers.compiled.cache import cache_with_dependencies

# cached beside the one-lane kernel, keyed also on the files whose globals are compiled in
cache_with_dependencies(__file__, _kernel.__file__, _base.__file__, _constants.__file__)

#: Lanes per lockstep block: enough independent chains to fill the core's out-of-order window.
LANES = 8

# rows of W: inputs (V0, LOG_THR), results (SEP, UREB, FGAP), work
W_V0, W_LOG_THR, W_SEP, W_UREB, W_FGAP, W_ST, W_USTAR, W_LO, W_HI, W_U, W_ROOT, W_C, W_UA, W_PEAK = range(14)
N_W = 14
# rows of IW: results (AGG, CODE, IMM, PHASE, CONV, ITERS, WORST), work (TODO: the root finder's
# lanes, cleared by it; WANT: the same lanes, kept for the caller to collect the roots;
# USE: the lane applies the criterion at hand)
I_AGG, I_CODE, I_IMM, I_PHASE, I_CONV, I_ITERS, I_WORST, I_TODO, I_WANT, I_USE = range(10)
N_I = 10


def work_arrays() -> tuple[np.ndarray, np.ndarray]:
    """(W, IW) for one block."""
    return np.zeros((N_W, LANES)), np.zeros((N_I, LANES), np.int64)


@njit(**JIT_OPTIONS)
def _want(j, lo, hi, W, IW):
    """Lane j asks the next root finder for a root in [lo, hi]."""
    W[W_LO, j], W[W_HI, j] = lo, hi
    IW[I_TODO, j] = 1
    IW[I_WANT, j] = 1


@njit(**JIT_OPTIONS)
def newton_block(kind, n, decreasing, PB, W, IW):
    """``newton_in_log_gap`` for the lanes j < n with IW[TODO, j] set, bracket W[LO..HI, j],
    arguments st = W[ST], c = W[C], ua = W[UA]: the root into W[ROOT, j], its iterations added to
    IW[ITERS, j] and maxed into IW[WORST, j], a failure cleared from IW[CONV, j]; TODO cleared."""
    left = 0
    for j in range(n):
        if IW[I_TODO, j] == 0:
            continue
        lo, hi = W[W_LO, j], W[W_HI, j]
        if not hi > lo:
            IW[I_TODO, j] = 0
            if hi <= lo:
                W[W_ROOT, j] = lo
            else:  # NaN bracket
                W[W_ROOT, j] = math.nan
                IW[I_CONV, j] = 0
        else:
            W[W_U, j] = 0.5 * (lo + hi)
            left += 1
    it = 0
    while left > 0 and it < NEWTON_MAXITER:
        it += 1
        for j in range(n):
            if IW[I_TODO, j] == 0:
                continue
            u, lo, hi, done = newton_step(
                kind, W[W_U, j], W[W_LO, j], W[W_HI, j], decreasing, PB[j], W[W_ST, j], W[W_C, j], W[W_UA, j]
            )
            W[W_U, j], W[W_LO, j], W[W_HI, j] = u, lo, hi
            if done:
                W[W_ROOT, j] = u
                IW[I_TODO, j] = 0
                IW[I_ITERS, j] += it
                IW[I_WORST, j] = max(IW[I_WORST, j], it)
                left -= 1
    for j in range(n):  # not converged in NEWTON_MAXITER iterations
        if IW[I_TODO, j] != 0:
            W[W_ROOT, j] = W[W_U, j]
            IW[I_TODO, j] = 0
            IW[I_ITERS, j] += NEWTON_MAXITER
            IW[I_WORST, j] = max(IW[I_WORST, j], NEWTON_MAXITER)
            IW[I_CONV, j] = 0


@njit(**JIT_OPTIONS)
def _x0(P):
    return P[P_EXP_U0] if P[P_FINITE] != 0.0 else 0.0


@njit(**JIT_OPTIONS)
def _merge(j, uc, imm, cd, W, IW):
    ureb, code, imm_out = merge_criterion(uc, imm, cd, W[W_UREB, j], IW[I_CODE, j], IW[I_IMM, j] != 0)
    W[W_UREB, j], IW[I_CODE, j], IW[I_IMM, j] = ureb, code, 1 if imm_out else 0


@njit(**JIT_OPTIONS)
def _first_crossing_block(peak_kind, phi_kind, cd, n, PB, W, IW):
    """``_first_crossing`` with threshold W[C] for the lanes j < n with IW[USE, j] set, its gap
    merged into W[UREB], IW[CODE], IW[IMM] by ``merge_criterion`` with criterion code ``cd``."""
    for j in range(n):
        IW[I_WANT, j] = 0
        if IW[I_USE, j] == 0:
            continue
        P = PB[j]
        u0 = P[P_U0]
        W[W_UA, j] = 0.0
        W[W_PEAK, j] = u0
        d0, _ = _eval(peak_kind, u0, _x0(P), P, W[W_ST, j], W[W_C, j], 0.0)
        if d0 < 0.0:
            _want(j, W[W_USTAR, j], u0, W, IW)
    newton_block(peak_kind, n, True, PB, W, IW)
    for j in range(n):
        if IW[I_USE, j] == 0:
            continue
        P = PB[j]
        u0 = P[P_U0]
        if IW[I_WANT, j] != 0:
            W[W_PEAK, j] = W[W_ROOT, j]
            IW[I_WANT, j] = 0
        st, c = W[W_ST, j], W[W_C, j]
        f0, _ = _eval(phi_kind, u0, _x0(P), P, st, c, 0.0)
        if f0 >= 0.0:
            _merge(j, u0, True, cd, W, IW)
            continue
        upeak = W[W_PEAK, j]
        fp, _ = _eval(phi_kind, upeak, _x0(P) if upeak == u0 else _exp_gap(upeak, P), P, st, c, 0.0)
        if fp >= 0.0:
            _want(j, upeak, u0, W, IW)
        else:
            _merge(j, math.nan, False, cd, W, IW)
    newton_block(phi_kind, n, True, PB, W, IW)
    for j in range(n):
        if IW[I_WANT, j] != 0:
            _merge(j, W[W_ROOT, j], False, cd, W, IW)
            IW[I_WANT, j] = 0


@njit(**JIT_OPTIONS)
def _exp_gap(u, P):
    return math.exp(u) if P[P_FINITE] != 0.0 else 0.0


@njit(**JIT_OPTIONS)
def collide_block(n, PB, final_gap, W, IW):
    """``collide`` for the lanes j < n of speed W[V0, j] and log threshold W[LOG_THR, j]: sep_hat
    into W[SEP], u_reb W[UREB], final gap W[FGAP], and agglomerated, criterion code, immediate,
    phase, converged, iterations and max iterations of one root into their rows of IW."""
    for j in range(n):
        P = PB[j]
        st = W[W_V0, j] / P[P_K]
        u0 = P[P_U0]
        W[W_ST, j] = st
        W[W_C, j] = 0.0
        W[W_UA, j] = 0.0
        W[W_UREB, j] = -math.inf
        IW[I_CODE, j] = 0
        IW[I_IMM, j] = 0
        IW[I_CONV, j] = 1
        IW[I_ITERS, j] = 0
        IW[I_WORST, j] = 0
        IW[I_WANT, j] = 0
        IW[I_TODO, j] = 0
        # where the approach stops if nothing rebounds it: I(x*, x0) = St
        if P[P_FINITE] != 0.0:
            _want(j, u0 - st - P[P_TWO_X0_XM], u0 - st, W, IW)
        else:
            W[W_USTAR, j] = u0 - st
    newton_block(KIND[F_AGGLOMERATION], n, True, PB, W, IW)
    gt, xr_instantaneous = False, False
    for j in range(n):
        if IW[I_WANT, j] != 0:
            W[W_USTAR, j] = W[W_ROOT, j]
            IW[I_WANT, j] = 0
        gt = gt or PB[j, P_HAS_GT] != 0.0
        xr_instantaneous = xr_instantaneous or int(PB[j, P_XR_MODE]) == XR_INSTANTANEOUS
    if gt:
        for j in range(n):
            W[W_C, j] = W[W_LOG_THR, j]
            IW[I_USE, j] = 1 if PB[j, P_HAS_GT] != 0.0 else 0
        _first_crossing_block(KIND[_F_PEAK_GT], KIND[_F_GT], _GT, n, PB, W, IW)
    for j in range(n):
        P = PB[j]
        if int(P[P_XR_MODE]) == XR_INITIAL:
            # ln x_r, x_r = (c v0)^0.4 (one logarithm, no power)
            lx = 0.4 * math.log(P[P_XR_COEF] * W[W_V0, j])
            ureb, code, imm = fixed_gap_criterion(
                lx, P[P_U0], W[W_USTAR, j], _R, W[W_UREB, j], IW[I_CODE, j], IW[I_IMM, j] != 0
            )
            W[W_UREB, j], IW[I_CODE, j], IW[I_IMM, j] = ureb, code, 1 if imm else 0
    if xr_instantaneous:
        for j in range(n):
            W[W_C, j] = PB[j, P_LOG_CK]
            IW[I_USE, j] = 1 if int(PB[j, P_XR_MODE]) == XR_INSTANTANEOUS else 0
        _first_crossing_block(KIND[_F_PEAK_R], KIND[_F_R], _R, n, PB, W, IW)
    for j in range(n):
        P = PB[j]
        if P[P_HAS_XB] != 0.0:
            ureb, code, imm = fixed_gap_criterion(
                P[P_LOG_XB], P[P_U0], W[W_USTAR, j], _B, W[W_UREB, j], IW[I_CODE, j], IW[I_IMM, j] != 0
            )
            W[W_UREB, j], IW[I_CODE, j], IW[I_IMM, j] = ureb, code, 1 if imm else 0
        sep, agg, phase, fgap, u0hat, pending = rebound(
            P, W[W_ST, j], W[W_USTAR, j], W[W_UREB, j], IW[I_IMM, j] != 0, final_gap
        )
        W[W_SEP, j], W[W_FGAP, j] = sep, fgap
        IW[I_AGG, j], IW[I_PHASE, j] = 1 if agg else 0, phase
        if pending:
            W[W_C, j], W[W_UA, j] = u0hat, W[W_UREB, j]
            _want(j, W[W_UREB, j], P[P_UF], W, IW)
    newton_block(KIND[_F_FINAL_GAP], n, False, PB, W, IW)
    for j in range(n):
        if IW[I_WANT, j] != 0:
            W[W_FGAP, j] = math.exp(W[W_ROOT, j])
            IW[I_WANT, j] = 0


# ---------------------------------------------------------------------------- two-body batches


@njit(**JIT_OPTIONS)
def _pair_range(
    lo,
    hi,
    P,
    v0,
    p_gt,
    p_stride,
    final_gap,
    sep_speed,
    e_w,
    agglomerated,
    rebound_gap,
    criterion,
    immediate,
    fgap,
    phase,
    status,
    nfev,
    worst_root,
):
    PB = np.empty((LANES, P.size))
    for j in range(LANES):
        PB[j, :] = P
    W = np.empty((N_W, LANES))
    IW = np.zeros((N_I, LANES), np.int64)
    for b0 in range(lo, hi, LANES):
        n = min(LANES, hi - b0)
        for j in range(n):
            i = b0 + j
            W[W_V0, j] = v0[i]
            W[W_LOG_THR, j] = log_threshold(P, p_gt[i * p_stride])
        collide_block(n, PB, final_gap, W, IW)
        for j in range(n):
            i = b0 + j
            sh, agg, ureb, imm = W[W_SEP, j], IW[I_AGG, j] != 0, W[W_UREB, j], IW[I_IMM, j] != 0
            st = v0[i] / P[P_K]
            sep_speed[i] = sh * P[P_K]
            e_w[i] = 0.0 if agg else sh / st
            agglomerated[i] = agg
            if ureb > -math.inf:
                rebound_gap[i] = P[P_X0] if imm else math.exp(ureb)
            else:
                rebound_gap[i] = math.nan
            criterion[i] = IW[I_CODE, j]
            immediate[i] = imm and ureb > -math.inf
            fgap[i] = W[W_FGAP, j]
            phase[i] = IW[I_PHASE, j]
            status[i] = _OK if IW[I_CONV, j] != 0 else _NOT_CONVERGED
            nfev[i] = IW[I_ITERS, j]
            worst_root[i] = IW[I_WORST, j]


@njit(parallel=True, **JIT_OPTIONS)
def _pair_parallel(
    P,
    v0,
    p_gt,
    p_stride,
    final_gap,
    sep_speed,
    e_w,
    agglomerated,
    rebound_gap,
    criterion,
    immediate,
    fgap,
    phase,
    status,
    nfev,
    worst_root,
):
    n = v0.size
    rows, width = block_grid(n)
    for t in prange(rows * width):
        b = (t % rows) * width + t // rows
        _pair_range(
            min(b * BLOCK, n),
            min((b + 1) * BLOCK, n),
            P,
            v0,
            p_gt,
            p_stride,
            final_gap,
            sep_speed,
            e_w,
            agglomerated,
            rebound_gap,
            criterion,
            immediate,
            fgap,
            phase,
            status,
            nfev,
            worst_root,
        )


def closed_form_arrays(pair, criteria, v0: np.ndarray, final_gap: bool = True) -> dict[str, np.ndarray]:
    """Closed-form collisions of ``pair`` at relative approach speeds ``v0`` (m/s, 1-D).

    Returns the per-lane arrays of :class:`cradle.solvers.base.TwoBodyResult` (by field name) and
    ``newton_max_iterations`` (the most iterations any single root of the lane took)."""
    v0 = np.ascontiguousarray(v0, dtype=float)
    n = v0.size
    P = pair_parameters(pair, criteria)
    p_gt, stride = lane_p_gt(criteria.p_gt, n)
    out = dict(
        separating_speed=np.empty(n),
        e_w=np.empty(n),
        agglomerated=np.empty(n, bool),
        rebound_gap=np.empty(n),
        criterion=np.empty(n, np.int8),
        immediate=np.empty(n, bool),
        final_gap=np.empty(n),
        phase=np.empty(n, np.int8),
        status=np.empty(n, np.int8),
        nfev=np.empty(n, np.int32),
        newton_max_iterations=np.empty(n, np.int32),
    )
    if n >= PARALLEL_MIN_LANES:
        _pair_parallel(P, v0, p_gt, stride, bool(final_gap), *out.values())
    elif n:
        _pair_range(0, n, P, v0, p_gt, stride, bool(final_gap), *out.values())
    return out


__all__ = ["LANES", "closed_form_arrays", "collide_block", "newton_block"]
