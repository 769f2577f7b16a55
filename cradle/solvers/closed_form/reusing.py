"""The two-body collision of the closed form for lanes that share their speed (the rows of a
regime map, :func:`cradle.solvers.closed_form.series_kernel.series_grid`).

Much of a collision does not depend on the glass-transition threshold: the gap-valued criteria
(x_r of eq 12, x_b), the approach stop u* and the bracket of the glass-transition crossing (the
criterion's peak, or the floor above it) are functions of the pair and the impact speed alone.
Along a row of a St x p_gt grid the speed is the same at every point, and so, collision by
collision, are those: ``collide_reusing`` takes them from the collision before at the same speed
and performs only what the threshold decides (whether the criterion is met, and the crossing).
Its results are those of :func:`cradle.solvers.closed_form.kernel.collide_lane` to the bit; only
the iterations counted fall, since they count the roots this call performed.

It is a function of its own, beside ``collide_lane`` rather than in it: the same steps split into
the parts it passes on (tuples carried through the collision) made every other lane, which never
reuses anything, about a fifth slower (measured), so the lanes without a row keep ``collide_lane``.
Tests hold the two equal on every kind of lane.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.physics import constants as _constants
from cradle.solvers import base as _base
from cradle.solvers.base import CRITERION_CODE, PHASE_NAMES
from cradle.solvers.closed_form import kernel as _kernel
from cradle.solvers.closed_form.kernel import (
    F_AGGLOMERATION,
    F_FINAL_GAP,
    F_GT,
    F_PEAK_GT,
    F_PEAK_R,
    F_R,
    JIT_OPTIONS,
    KIND,
    P_ED,
    P_EXP_U0,
    P_EXP_UF,
    P_FINITE,
    P_HAS_GT,
    P_HAS_XB,
    P_INV_XM,
    P_K,
    P_LOG_CK,
    P_LOG_XB,
    P_OUTBOUND,
    P_TWO_X0_XM,
    P_U0,
    P_UF,
    P_X0,
    P_XB,
    P_XF,
    P_XM,
    P_XR_COEF,
    P_XR_MODE,
    XR_INITIAL,
    XR_INSTANTANEOUS,
    approach_integral,
    criterion_holds,
    exp_gap,
    layer_integral_exp,
    newton_in_log_gap,
    peak_function,
    reached,
)
from cradle.solvers.compiled.cache import cache_with_dependencies

# cached beside the two-body kernel, keyed also on the files whose globals are compiled in
cache_with_dependencies(__file__, _kernel.__file__, _base.__file__, _constants.__file__)

_GT, _R, _B = (CRITERION_CODE[n] for n in ("gt", "r", "b"))
_SEPARATED, _APPROACH, _REBOUND = (PHASE_NAMES.index(n) for n in ("separated", "approach", "rebound"))


#: A crossing's bracket not yet found (``_crossing_reusing``'s ``bracket``).
NO_BRACKET = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@njit(**JIT_OPTIONS)
def _crossing_bracket(peak_kind, P, st, ustar, ufloor):
    """Where the first crossing of ``_crossing_reusing`` can lie, short of its threshold: (mode, u_lo,
    x_lo = e^u_lo, v(x_lo)/K, iterations, converged). Mode 0: no crossing at or above ``ufloor``
    (phi never rises above its value at u0, or no room above the floor); 1: phi is monotone on
    [u_lo, u0], u_lo the floor (the floor lies above the peak); 2: u_lo is the peak (root of
    D = sign-of-phi', decreasing). None of it depends on the criterion's threshold."""
    u0 = P[P_U0]
    s0 = (P[P_EXP_U0] if P[P_FINITE] != 0.0 else 0.0) * P[P_INV_XM]
    if not ufloor < u0 or not peak_function(peak_kind, st, s0) < 0.0:  # v(x0)/K = St
        return 0.0, 0.0, 0.0, 0.0, 0, True  # (phi falls from u0 downwards: never met below u0)
    ulo = ustar
    if ufloor > ustar:
        ulo = ufloor
        xlo = exp_gap(ulo, P)
        vhlo = st - approach_integral(ulo, xlo, P)
        if peak_function(peak_kind, vhlo, xlo * P[P_INV_XM]) < 0.0:  # the floor lies above the peak
            return 1.0, ulo, xlo, vhlo, 0, True
    upeak, it, cv = newton_in_log_gap(peak_kind, ulo, u0, np.bool_(True), P, st, 0.0, 0.0)
    xp = exp_gap(upeak, P)
    return 2.0, upeak, xp, st - approach_integral(upeak, xp, P), it, cv


@njit(**JIT_OPTIONS)
def _crossing_reusing(peak_kind, phi_kind, P, st, ustar, c, thr, ufloor, bracket):
    """First crossing from above of {phi >= 0}, phi unimodal on (u*, u0]: the peak first
    (root of D = sign-of-phi', decreasing), then the crossing between the peak and u0.

    Only a crossing at or above ``ufloor`` is sought (a criterion already met there rebounds the
    pair first; -inf: none). Where D(ufloor) < 0 the floor lies above the peak, phi is monotone
    on [ufloor, u0] and phi(ufloor) decides alone, with no peak to find; otherwise the peak is
    sought on [ufloor, u0] (``_crossing_bracket``). ``c``: the criterion's log threshold,
    ``thr``: e^c (the bracket tests use it, the root its logarithm). ``bracket``: (found, then
    ``_crossing_bracket``'s mode, u_lo, x_lo, v/K, converged as 0.0 / 1.0), ``NO_BRACKET`` if
    not found: one found by an earlier call with the same ``P``, St, u* and floor is taken as it
    is (it does not depend on the threshold). Returns (u_c or NaN, immediate, iterations, max
    iterations of one root, converged, the bracket as known after the call)."""
    u0 = P[P_U0]
    x0 = P[P_EXP_U0] if P[P_FINITE] != 0.0 else 0.0
    if criterion_holds(phi_kind, u0, x0, x0 * P[P_INV_XM], st, P, c, thr):  # v(x0)/K = St
        return u0, True, 0, 0, True, bracket
    if bracket[0] != 0.0:
        mode, ulo, xlo, vhlo, it, bcv = bracket[1], bracket[2], bracket[3], bracket[4], 0, bracket[5] != 0.0
    else:
        mode, ulo, xlo, vhlo, it, bcv = _crossing_bracket(peak_kind, P, st, ustar, ufloor)
        bracket = (1.0, mode, ulo, xlo, vhlo, 1.0 if bcv else 0.0)
    if mode == 0.0 or not criterion_holds(phi_kind, ulo, xlo, xlo * P[P_INV_XM], vhlo, P, c, thr):
        return math.nan, False, it, it, bcv, bracket
    uc, itc, cv = newton_in_log_gap(phi_kind, ulo, u0, np.bool_(True), P, st, c, 0.0)
    return uc, False, it + itc, max(it, itc), bcv and cv, bracket


@njit(**JIT_OPTIONS)
def _gap_criteria(P, v0, st, final_gap):
    """What precedes the speed-based criteria, none of it depending on their thresholds: the
    gap-valued criteria (x_r of eq 12, x_b; no root) as (u_fix, criterion code, immediate;
    -inf, 0, False: none reached), and u*, where the approach stops if nothing rebounds it
    (I(x*, x0) = St: free for an infinite layer, else a root, sought only where it is needed).
    Returns those, u* converged and u*'s iterations."""
    u0 = P[P_U0]
    finite = P[P_FINITE] != 0.0
    ustar = -math.inf if finite else u0 - st
    ufix, cfix, ifix = -math.inf, 0, False
    mode = int(P[P_XR_MODE])
    if mode == XR_INITIAL:
        lx = 0.4 * math.log(P[P_XR_COEF] * v0)  # ln x_r, x_r = (c v0)^0.4 (one logarithm, no power)
        if lx >= u0:
            ufix, cfix, ifix = u0, _R, True
        elif reached(lx, exp_gap(lx, P), P, st):
            ufix, cfix, ifix = lx, _R, False
    if P[P_HAS_XB] != 0.0:
        lx = P[P_LOG_XB]
        if lx >= u0:
            if u0 > ufix:
                ufix, cfix, ifix = u0, _B, True
        elif lx > ufix and reached(lx, P[P_XB], P, st):
            ufix, cfix, ifix = lx, _B, False
    # u* bounds the search for a speed-based criterion where no gap-valued one is reached (a
    # reached one is the floor of that search instead), and is the final gap of an agglomeration
    # on the approach (no criterion reached)
    if finite and ufix == -math.inf and (P[P_HAS_GT] != 0.0 or mode == XR_INSTANTANEOUS or final_gap):
        ustar, it, cv = newton_in_log_gap(
            KIND[F_AGGLOMERATION], u0 - st - P[P_TWO_X0_XM], u0 - st, np.bool_(True), P, st, 0.0, 0.0
        )
        return ufix, cfix, ifix, ustar, cv, it
    return ufix, cfix, ifix, ustar, True, 0


#: What one collision passes on to the next collision of the same pair (same parameter vector) at
#: the same speed (``collide_reusing``): (v0, then the gap-valued criteria's u_fix, criterion and
#: immediacy, u*, u* converged, then the glass-transition crossing's bracket as
#: ``_crossing_reusing`` keeps it); v0 NaN: nothing.
NO_ROOTS = (math.nan, 0.0, 0.0, 0.0, 0.0, 0.0) + NO_BRACKET


@njit(**JIT_OPTIONS)
def collide_reusing(P, v0, log_thr, thr, final_gap, known):
    """``collide_lane`` taking what does not depend on the glass-transition threshold (the
    gap-valued criteria, the approach stop u* and the glass-transition crossing's bracket with
    its peak: functions of ``P`` and v0 alone) from ``known`` (``NO_ROOTS``' layout) where it holds
    them for this v0, as they are (``known`` must come from a call with the same ``P`` and
    ``final_gap``: whether u* is sought depends on it): the results are those of ``collide_lane``
    to the bit, and the iterations counted are those this call performed. Returns
    ``collide_lane``'s values and what is known after the call (for the next collision of ``P``
    at this v0)."""
    K = P[P_K]
    st = v0 / K
    u0 = P[P_U0]
    finite = P[P_FINITE] != 0.0
    xm = P[P_XM]
    iters, worst, conv = 0, 0, True
    mode = int(P[P_XR_MODE])
    if known[0] == v0:
        ufix, cfix, ifix, ustar, star_cv = known[1], int(known[2]), known[3] != 0.0, known[4], known[5] != 0.0
        conv = star_cv
        gt_bracket = (known[6], known[7], known[8], known[9], known[10], known[11])
    else:
        ufix, cfix, ifix, ustar, star_cv, it = _gap_criteria(P, v0, st, final_gap)
        iters, worst, conv = it, it, star_cv
        gt_bracket = NO_BRACKET
    ureb = -math.inf
    code = 0
    immediate = False
    if P[P_HAS_GT] != 0.0:  # gt wins ties: sought down to ufix itself
        uc, imm, it, wt, cv, gt_bracket = _crossing_reusing(
            KIND[F_PEAK_GT], KIND[F_GT], P, st, ustar, log_thr, thr, ufix, gt_bracket
        )
        iters += it
        worst = max(worst, wt)
        conv = conv and cv
        if uc > ureb:
            ureb, code, immediate = uc, _GT, imm
    if mode == XR_INSTANTANEOUS:  # ties: gt before r before b
        floor = ufix if ufix > ureb else ureb
        uc, imm, it, wt, cv, _br = _crossing_reusing(
            KIND[F_PEAK_R], KIND[F_R], P, st, ustar, P[P_LOG_CK], 0.0, floor, NO_BRACKET
        )
        iters += it
        worst = max(worst, wt)
        conv = conv and cv
        if uc > ureb:
            ureb, code, immediate = uc, _R, imm
    if ufix > ureb:
        ureb, code, immediate = ufix, cfix, ifix
    # from here on collide_lane's rebound outcome, written out again: the same lines as one
    # shared compiled function made the three-body series lanes 25-35 % slower (not inlined)
    sep_hat = 0.0
    agglomerated = True
    phase = _APPROACH
    fgap = math.nan
    rgap = math.nan
    if ureb > -math.inf:
        xreb = math.exp(ureb) if finite else 0.0
        if immediate:
            rgap = P[P_X0]
        else:
            rgap = xreb if finite else math.exp(ureb)
        vreb = st if immediate else st - layer_integral_exp(ureb, xreb, u0, P[P_EXP_U0], xm, finite)
        u0hat = P[P_ED] * vreb
        if P[P_OUTBOUND] != 0.0:
            uf_hat = u0hat - layer_integral_exp(ureb, xreb, P[P_UF], P[P_EXP_UF], xm, finite)
        else:
            uf_hat = u0hat
        if uf_hat > 0.0:
            sep_hat = uf_hat
            agglomerated = False
            phase = _SEPARATED
            fgap = P[P_XF]
        else:
            phase = _REBOUND
            if final_gap:
                ug, it, cv = newton_in_log_gap(KIND[F_FINAL_GAP], ureb, P[P_UF], np.bool_(False), P, st, u0hat, ureb)
                fgap = math.exp(ug)
                iters += it
                worst = max(worst, it)
                conv = conv and cv
    elif final_gap:
        fgap = math.exp(ustar)
    roots = (v0, ufix, float(cfix), 1.0 if ifix else 0.0, ustar, 1.0 if star_cv else 0.0) + gt_bracket
    return sep_hat, agglomerated, ureb, code, immediate, fgap, phase, conv, iters, worst, rgap, roots


__all__ = ["NO_ROOTS", "collide_reusing"]
