"""Compiled closed form of the three-body series model: the whole alternating 1-2 / 2-3 series
of one lane in one loop (fused), on the two-body collision of :mod:`cradle.solvers.closed_form.kernel`.

The bookkeeping is that of :mod:`cradle.solvers.series` (the agglomeration-cascade shortcut, the
collision cap, the ``continuous_gaps`` option: each repeat of a pair starts at the gap where its
last collision left it). Lanes run in parallel in blocks, as the two-body kernel's (one serial
``nogil`` kernel called once per thread, :mod:`cradle.solvers.compiled.pool`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.physics import constants as _constants
from cradle.solvers import base as _base
from cradle.solvers.base import STATUS_CODE
from cradle.solvers.closed_form import kernel as _kernel
from cradle.solvers.closed_form import reusing as _reusing
from cradle.solvers.closed_form.kernel import (
    BLOCK,
    F_AGGLOMERATION,
    JIT_OPTIONS,
    KIND,
    P_EXP_U0,
    P_FINITE,
    P_HAS_GT,
    P_HAS_XB,
    P_INV_X0,
    P_INV_XM,
    P_K,
    P_LOG_XB,
    P_S0,
    P_TWO_X0_XM,
    P_U0,
    P_UF,
    P_X0,
    P_XF,
    P_XR_COEF,
    P_XR_MODE,
    XR_NONE,
    batch_tasks,
    collide_lane,
    exp_gap,
    frozen,
    lane_p_gt,
    newton_in_log_gap,
    pair_parameters,
    thresholds,
)
from cradle.solvers.closed_form.reusing import NO_ROOTS, collide_reusing
from cradle.solvers.compiled.cache import cache_with_dependencies
from cradle.solvers.compiled.pool import run_tasks

# cached beside the two-body kernel, keyed also on the files whose globals are compiled in
cache_with_dependencies(__file__, _kernel.__file__, _reusing.__file__, _base.__file__, _constants.__file__)

_OK = STATUS_CODE["ok"]
_NOT_CONVERGED = STATUS_CODE["not_converged"]

#: Collisions of a lane (the first ones) whose threshold-free roots the next lane of a grid row may
#: reuse (a lane has about two collisions on average; a regime map's rows share their speed).
REUSED_COLLISIONS = 4


@njit(**JIT_OPTIONS)
def _start_at_gap(P, u, x):
    """Make the approach of parameter vector ``P`` start at the gap x = e^u (m)."""
    P[P_X0] = x
    P[P_U0] = u
    P[P_EXP_U0] = x
    P[P_INV_X0] = 1.0 / x
    P[P_S0] = x * P[P_INV_XM]
    P[P_TWO_X0_XM] = 2.0 * x * P[P_INV_XM]


@njit(**JIT_OPTIONS)
def _cascade_cannot_rebound(P, speed, penetration, log_thr):
    """Whether a pair whose approaches start at ``P``'s start gap, none faster than ``speed``
    (m/s), that penetrate the layer integral ``penetration`` in all, meets no rebound criterion.

    The deepest gap is the root of I(x, x_start) = penetration. The glass-transition pressure
    grows with the speed and falls with the gap, x_r grows with the speed and x_b is fixed: if
    none holds at the deepest gap with the largest speed, none holds anywhere on the way.
    Returns (holds, iterations, converged)."""
    u0 = P[P_U0]
    it, cv = 0, True
    if P[P_FINITE] != 0.0:
        u, it, cv = newton_in_log_gap(
            KIND[F_AGGLOMERATION],
            u0 - penetration - P[P_TWO_X0_XM],
            u0 - penetration,
            np.bool_(True),
            P,
            penetration,
            0.0,
            0.0,
        )
    else:
        u = u0 - penetration
    if not cv:
        return False, it, cv
    if P[P_HAS_XB] != 0.0 and not u > P[P_LOG_XB]:
        return False, it, cv
    if int(P[P_XR_MODE]) != XR_NONE and not 0.4 * math.log(P[P_XR_COEF] * speed) < u:
        return False, it, cv
    if P[P_HAS_GT] != 0.0:
        s = exp_gap(u, P) * P[P_INV_XM]
        if not math.log(speed / P[P_K] * ((1.0 - s) * (1.0 + s))) - 2.0 * u - log_thr < 0.0:
            return False, it, cv
    return True, it, cv


@njit(**JIT_OPTIONS)
def _series_lane(P2, v0, thr2, m, max_collisions, cascade_shortcut, continuous_gaps, Pw, vel, reuse, roots):
    """The series model of one lane (see cradle.solvers.series). ``thr2`` (4,): each pair's
    glass-transition threshold as (log, value) (``thresholds``); ``vel`` (3,) holds the final
    velocities on return; ``Pw`` (2, N_PARAMS) is work space for the start gaps of
    ``continuous_gaps``. ``roots`` (``REUSED_COLLISIONS``, len(NO_ROOTS)): row j, what collision
    j of the lane before found that does not depend on the threshold (``collide_reusing``: the
    gap-valued criteria, u*, the glass-transition crossing's bracket and peak); collision j is
    always of pair j % 2, so where it comes at the same speed it takes them as they are; each
    row is replaced by this lane's (not used with ``continuous_gaps``, where the pairs' start
    gaps change). Returns (agglomerated 1-2, agglomerated 2-3, collisions, capped,
    shortcut, first criterion 1-2, first criterion 2-3, status, iterations, rebounds 1-2,
    rebounds 2-3)."""
    vel[0] = v0
    vel[1] = 0.0
    vel[2] = 0.0
    if continuous_gaps:
        # element by element: an array assignment would compile numba's shape-mismatch error
        # path (string formatting, a few seconds of compile) for shapes that always agree
        for a in range(P2.shape[0]):
            for q in range(P2.shape[1]):
                Pw[a, q] = P2[a, q]
    agg0, agg1 = False, False
    last0, last1 = -math.inf, -math.inf  # speed of each pair's last collision if it agglomerated
    first0, first1 = -1, -1
    n_coll = 0
    reb0, reb1 = 0, 0
    status = _OK
    nfev = 0
    capped = False
    shortcut = False
    msum = m[0] + m[1] + m[2]
    log_thr0, thr0, log_thr1, thr1 = thr2[0], thr2[1], thr2[2], thr2[3]
    k = 0  # which pair collides: 0 -> 1-2, 1 -> 2-3
    while True:
        i, j = k, k + 1
        rel = vel[i] - vel[j]
        if not rel > 0.0:
            break
        if cascade_shortcut:
            frac = m[i] / (m[i] + m[j]) if k == 0 else m[j] / (m[i] + m[j])
            agg_other = agg1 if k == 0 else agg0
            last_k = last0 if k == 0 else last1
            last_other = last1 if k == 0 else last0
            if continuous_gaps:
                # The gaps do not reset, so an agglomeration cascade goes deeper at every collision
                # and the speed argument below does not hold. If the other pair is agglomerated (at
                # rest relative to each other) and every later collision agglomerates, pair k
                # approaches at rel, rel q, rel q^2, ... and the other pair at frac times that, with
                # q = frac_12 frac_23: end the lane when neither pair can rebound on the way.
                settles = False
                if agg_other:
                    q = (m[0] / (m[0] + m[1])) * (m[2] / (m[1] + m[2]))
                    other = 1 - k
                    ok_k, it_k, _cv = _cascade_cannot_rebound(
                        Pw[k], rel, rel / P2[k, P_K] / (1.0 - q), log_thr0 if k == 0 else log_thr1
                    )
                    nfev += it_k
                    settles = ok_k
                    if ok_k:
                        ok_j, it_j, _cv = _cascade_cannot_rebound(
                            Pw[other],
                            frac * rel,
                            frac * rel / P2[other, P_K] / (1.0 - q),
                            log_thr1 if k == 0 else log_thr0,
                        )
                        nfev += it_j
                        settles = ok_j
            else:
                settles = agg_other and rel <= last_k and frac * rel <= last_other
            if settles:
                vcommon = (vel[0] * m[0] + vel[1] * m[1] + vel[2] * m[2]) / msum
                vel[0] = vcommon
                vel[1] = vcommon
                vel[2] = vcommon
                agg0, agg1 = True, True
                shortcut = True
                break
        if n_coll >= max_collisions:
            capped = True
            break
        lt, th = (log_thr0, thr0) if k == 0 else (log_thr1, thr1)
        if continuous_gaps:
            sh, agg, ureb, code, _imm, fg, _ph, cv, it, _wt, _rg = collide_lane(Pw[k], rel, lt, th, np.bool_(True))
        elif reuse and n_coll < REUSED_COLLISIONS:  # a grid row: what the lane before found, where it serves
            c = n_coll  # (the row indexed in place: a view of it would count references at every collision)
            known = (roots[c, 0], roots[c, 1], roots[c, 2], roots[c, 3], roots[c, 4], roots[c, 5]) + (
                roots[c, 6],
                roots[c, 7],
                roots[c, 8],
                roots[c, 9],
                roots[c, 10],
                roots[c, 11],
            )
            sh, agg, ureb, code, _imm, fg, _ph, cv, it, _wt, _rg, kn = collide_reusing(
                P2[k], rel, lt, th, np.bool_(False), known
            )
            for q in range(len(NO_ROOTS)):
                roots[c, q] = kn[q]
        else:  # the series bookkeeping: every approach from x0, no final gap needed
            sh, agg, ureb, code, _imm, fg, _ph, cv, it, _wt, _rg = collide_lane(P2[k], rel, lt, th, np.bool_(False))
        if continuous_gaps:
            # the pair's next approach starts where this collision left it: the gap at which it
            # came to rest, or its film's edge x_f after separating (no force acts outside it)
            if agg:
                _start_at_gap(Pw[k], math.log(fg), fg)
            else:
                _start_at_gap(Pw[k], P2[k, P_UF], P2[k, P_XF])
        u = sh * P2[k, P_K]
        mi, mj = m[i], m[j]
        vcm = (mi * vel[i] + mj * vel[j]) / (mi + mj)
        vel[i] = vcm - u * mj / (mi + mj)
        vel[j] = vcm + u * mi / (mi + mj)
        rebounded = 1 if ureb > -math.inf else 0
        if k == 0:
            agg0 = agg
            last0 = rel if agg else -math.inf
            if first0 < 0:
                first0 = code
            reb0 += rebounded
        else:
            agg1 = agg
            last1 = rel if agg else -math.inf
            if first1 < 0:
                first1 = code
            reb1 += rebounded
        n_coll += 1
        status = max(status, _OK if cv else _NOT_CONVERGED)
        nfev += it
        k = 1 - k
    return agg0, agg1, n_coll, capped, shortcut, max(first0, 0), max(first1, 0), status, nfev, reb0, reb1


@njit(**JIT_OPTIONS)
def _series_blocks(
    task,
    tasks,
    P2,
    first,
    v0,
    v_div,
    p_gt,
    p_period,
    m,
    max_collisions,
    cascade_shortcut,
    continuous_gaps,
    e_w12,
    e_w23,
    outcome,
    n_coll,
    capped,
    shortcut,
    first12,
    first23,
    vel,
    status,
    nfev,
    reb12,
    reb23,
):
    """The lanes of blocks task, task + tasks, task + 2 tasks, ... (``BLOCK`` lanes each) of a
    batch of ``e_w12.size`` lanes. Lane i is point g = first + i of a grid: speed v0[g // v_div],
    p_gt p_gt[g % p_period] (a batch of its own speeds: first 0, v_div 1; one p_gt for all
    lanes: p_period 1; one per lane: p_period the lanes)."""
    n = e_w12.size
    Pw = np.empty_like(P2)
    thr2 = np.empty(4)
    roots = np.empty((REUSED_COLLISIONS, len(NO_ROOTS)))
    # a lane's velocities in the task's own array, copied out at its end: a view of the lane's
    # row of ``vel`` would count references on the array every task shares (atomic operations on
    # one cache line from every core)
    v3 = np.empty(3)
    # the lanes of a grid row (v_div > 1) share their speed: each may take the threshold-free roots
    # of the lane before it in its block (a block starts afresh: results independent of the task
    # count, and bit for bit those of lanes computed alone)
    reuse = v_div > 1 and not continuous_gaps
    # the glass-transition thresholds (a log and an exp per pair, a pure function of p_gt): a table
    # over the p_gt values where lanes repeat them (one p_gt, or one per column of a grid), else
    # taken per lane, again only where its p_gt differs from the last lane's
    tabled = p_period < n or p_period == 1
    table = np.empty((p_period if tabled else 1, 4))
    if tabled:
        for j in range(p_period):
            table[j, 0], table[j, 1] = thresholds(P2[0], p_gt[j])
            table[j, 2], table[j, 3] = thresholds(P2[1], p_gt[j])
    p_last = p_gt[0]
    thr2[0], thr2[1] = thresholds(P2[0], p_last)
    thr2[2], thr2[3] = thresholds(P2[1], p_last)
    for b in range(task, (n + BLOCK - 1) // BLOCK, tasks):
        lo = b * BLOCK
        vi = (first + lo) // v_div  # this lane's speed and the lanes left to it in its row
        vr = (first + lo) - vi * v_div
        pj = (first + lo) % p_period
        for j in range(REUSED_COLLISIONS):
            roots[j, 0] = math.nan
        for i in range(lo, min(lo + BLOCK, n)):
            if tabled:
                for q in range(4):
                    thr2[q] = table[pj, q]
            elif p_gt[pj] != p_last:
                p_last = p_gt[pj]
                thr2[0], thr2[1] = thresholds(P2[0], p_last)
                thr2[2], thr2[3] = thresholds(P2[1], p_last)
            v = v0[vi]
            a12, a23, nc, cp, sc, f12, f23, stt, nf, r12, r23 = _series_lane(
                P2, v, thr2, m, max_collisions, cascade_shortcut, continuous_gaps, Pw, v3, reuse, roots
            )
            vel[i, 0], vel[i, 1], vel[i, 2] = v3[0], v3[1], v3[2]
            # an agglomerated pair moves as one: its e_w is 0 by definition (section 3.3)
            e_w12[i] = 0.0 if a12 else (v3[1] - v3[0]) / v
            e_w23[i] = 0.0 if a23 else (v3[2] - v3[1]) / v
            outcome[i] = (0 if a23 else 1) if a12 else (2 if a23 else 3)  # FA, NC, RNC, FS
            n_coll[i] = nc
            capped[i] = cp
            shortcut[i] = sc
            first12[i] = f12
            first23[i] = f23
            status[i] = stt
            nfev[i] = nf
            reb12[i] = r12
            reb23[i] = r23
            pj += 1
            if pj == p_period:
                pj = 0
            vr += 1
            if vr == v_div:
                vr = 0
                vi += 1


#: The per-lane arrays of the series kernel: name -> (dtype, values per lane).
SERIES_FIELDS = {
    "e_w12": (np.float64, 1),
    "e_w23": (np.float64, 1),
    "outcome": (np.int8, 1),
    "n_collisions": (np.int32, 1),
    "capped": (np.bool_, 1),
    "shortcut": (np.bool_, 1),
    "first_criterion_12": (np.int8, 1),
    "first_criterion_23": (np.int8, 1),
    "final_velocities": (np.float64, 3),
    "solver_status": (np.int8, 1),
    "nfev": (np.int64, 1),
    "n_rebounds_12": (np.int32, 1),
    "n_rebounds_23": (np.int32, 1),
}


def _field(name: str, n: int) -> np.ndarray:
    """An empty per-lane array of field ``name`` for ``n`` lanes."""
    dtype, width = SERIES_FIELDS[name]
    return np.empty((n, width) if width > 1 else n, dtype)


def series_out(n: int) -> dict[str, np.ndarray]:
    """Empty per-lane arrays for ``n`` lanes of the series kernel, by name (``SERIES_FIELDS``)."""
    return {name: _field(name, n) for name in SERIES_FIELDS}


def _p_gt_values(criteria12, criteria23) -> np.ndarray | float | None:
    """Both pairs' p_gt (they carry the same; None: no glass transition)."""
    return criteria12.p_gt if criteria12.p_gt is not None else criteria23.p_gt


def _run(pairs, criteria, first, v0, v_div, p, p_period, masses, max_collisions, cascade_shortcut, cg, out):
    """Fill ``out`` (``series_out``) with the series kernel's lanes on the thread pool."""
    n = out["e_w12"].size
    P2 = np.stack([pair_parameters(pair, c) for pair, c in zip(pairs, criteria)])
    args = (
        P2,
        int(first),
        frozen(np.ascontiguousarray(v0, dtype=float)),
        int(v_div),
        frozen(p),
        int(p_period),
        frozen(np.ascontiguousarray(masses, dtype=float)),
        int(max_collisions),
        bool(cascade_shortcut),
        bool(cg),
    )
    if n:
        run_tasks(_series_blocks, batch_tasks(n), *args, *out.values())
    return out


def series_arrays(
    pair12,
    pair23,
    criteria12,
    criteria23,
    v0: np.ndarray,
    masses,
    max_collisions: int,
    cascade_shortcut: bool = True,
    continuous_gaps: bool = False,
) -> dict[str, np.ndarray]:
    """The series model (closed form) at striker speeds ``v0`` (m/s, 1-D). Both pairs' criteria
    carry the same p_gt (a scalar or one per lane). ``continuous_gaps``: see
    :func:`cradle.solvers.series.series`. Returns the per-lane arrays of
    :class:`cradle.solvers.series.ThreeBodyResult` (by field name)."""
    v0 = np.ascontiguousarray(v0, dtype=float)
    n = v0.size
    p, stride = lane_p_gt(_p_gt_values(criteria12, criteria23), n)
    period = n if stride else 1  # one p_gt per lane, or one for all
    return _run(
        (pair12, pair23),
        (criteria12, criteria23),
        0,
        v0,
        1,
        p,
        period,
        masses,
        max_collisions,
        cascade_shortcut,
        continuous_gaps,
        series_out(n),
    )


def series_grid(
    pair12,
    pair23,
    criteria12,
    criteria23,
    v_rows,
    columns: int,
    first: int,
    count: int,
    masses,
    max_collisions: int,
    out: dict[str, np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """The series model (closed form, the cascade shortcut, every approach from x0) at ``count``
    points first, first + 1, ... of a grid of ``len(v_rows)`` rows (striker speeds, m/s) by
    ``columns`` columns (the criteria's p_gt, Pa: one per column, or one for all), St-major:
    point g is speed v_rows[g // columns] at p_gt[g % columns]. ``out``: arrays to fill, one lane
    per point, by the names and dtypes of ``SERIES_FIELDS`` (C-contiguous, e.g. slices of a map's
    own arrays); the fields it lacks are made. Returns every field."""
    p_gt = _p_gt_values(criteria12, criteria23)
    p = np.full(1, math.nan) if p_gt is None else np.ascontiguousarray(p_gt, dtype=float).reshape(-1)
    if p.size not in (1, columns):
        raise ValueError(f"{p.size} p_gt values for a grid of {columns} columns")
    given = out or {}
    for name, a in given.items():
        dtype, width = SERIES_FIELDS[name]
        if a.dtype != dtype or a.shape != ((count, width) if width > 1 else (count,)) or not a.flags.c_contiguous:
            raise ValueError(f"{name}: needs a C-contiguous {np.dtype(dtype)} array for {count} lanes")
    full = {name: given[name] if name in given else _field(name, count) for name in SERIES_FIELDS}
    return _run(
        (pair12, pair23),
        (criteria12, criteria23),
        first,
        v_rows,
        columns,
        p,
        p.size,
        masses,
        max_collisions,
        True,
        False,
        full,
    )


__all__ = ["SERIES_FIELDS", "series_arrays", "series_grid", "series_out"]
