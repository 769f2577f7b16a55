"""Compiled series model of a chain of N bodies (docs/chains.md), lanes in parallel.

The bookkeeping of the series (which contact collides next, the collision cap, the exact
agglomeration-cascade shortcut, the velocities after a pair collision) is written once here as
small compiled functions on a lane's state; :func:`chain_lanes` runs them with the closed-form
pair collision (:func:`cradle.solvers.closed_form.kernel.collide`), fused in one loop per lane,
and :mod:`cradle.solvers.chain_series` runs the same functions with any other two-body solver.

Order of collisions: sweeps from the striker's end; each sweep collides, in turn, every
neighbour pair that approaches (v_i > v_{i+1}); sweeps repeat until one collides nothing. For
three bodies this is the paper's 1-2, 2-3, then whichever pair approaches.

Cascade shortcut (exact). Every two-body model here has a separation speed non-decreasing in the
impact speed, so a contact that agglomerated at speed s agglomerates at every lower speed:
``known[c]`` is the largest speed at which contact c has agglomerated. When an agglomerated
contact k is about to collide at rel <= known[k] (an agglomeration for certain), apply it and
bound every later approach speed assuming only agglomerations follow: those are mass-weighted
averages of two neighbours, so the largest velocity among bodies 1..c never rises and the
smallest among c+1..N never falls, and contact c can never approach faster than
B_c = max(v_1..v_c) - min(v_{c+1}..v_N). If every agglomerated contact has B_c <= known[c] and
every other has B_c <= 0, every later collision is an agglomeration and the separated contacts
never collide again: each cluster ends at its common velocity (its momentum over its mass; a
cluster holding the wall at rest). For three bodies this is the condition of
:mod:`cradle.solvers.series`.

The same monotonicity decides, without solving it, a collision of a contact at a speed at or
below one at which it agglomerated before: an agglomeration (``n_rebounds`` counts the rebounds
of the collisions solved).

Quiet speeds. Every rebound criterion gap grows with the impact speed (x_gt, x_r) or is fixed
(x_b) while the gap at which the approach stops falls, so whether a collision rebounds at all is
monotone too: below a contact's *quiet speed* a collision ends on its approach, agglomerated,
without a rebound -- exactly what the closed form returns there, criterion code and rebound count
included. :func:`quiet_speed` brackets it by bisection on the closed form (to 1e-10, less a
margin of ``QUIET_MARGIN``) once per contact and p_gt, kept between calls (with one p_gt for every
lane); a lane starts
with ``known`` at the quiet speeds, so such collisions are decided without a solve and the
cascade shortcut applies from the first collision on.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from cradle.solvers.base import STATUS_CODE
from cradle.solvers.closed_form import kernel as _cfk
from cradle.solvers.closed_form.kernel import (
    BLOCK,
    N_PARAMS,
    P_K,
    PARALLEL_MIN_LANES,
    block_grid,
    collide,
    log_threshold,
    pair_parameters,
)
from cradle.solvers.compiled.cache import cache_with_dependencies

cache_with_dependencies(__file__, _cfk.__file__)

_OK = STATUS_CODE["ok"]
_NOT_CONVERGED = STATUS_CODE["not_converged"]
_JIT = dict(cache=True, error_model="numpy", nogil=True)

# Integer state of a lane: next contact of the sweep, whether the sweep collided, collisions, capped
# (a CAP_* code), shortcut, collisions decided as agglomerations without a solve.
I_POS, I_SWEPT, I_NCOLL, I_CAPPED, I_SHORTCUT, I_DECIDED = range(6)
N_ISTATE = 6
#: Why a lane stopped at a cap: its solved collisions (rebounds without end: an inelastic collapse)
#: or its decided agglomerations (a cluster whose velocities equalise only geometrically).
CAP_NONE, CAP_COLLISIONS, CAP_AGGLOMERATIONS = 0, 1, 2
#: Decided agglomerations cost no solve: a lane may make this many times ``max_collisions`` of them.
DECIDED_CAP_FACTOR = 20


@njit(**_JIT)
def start_lane(v0, vel, agg, known, ist):
    """Striker at v0, the others at rest, no contact agglomerated."""
    vel[:] = 0.0
    vel[0] = v0
    agg[:] = False
    known[:] = -math.inf
    ist[:] = 0


@njit(**_JIT)
def _average(vel, m, wall_last, k):
    """Contact k's bodies after an agglomeration (common velocity; at rest against the wall)."""
    if wall_last and k == vel.size - 2:
        vel[k] = 0.0
        return
    vcm = (m[k] * vel[k] + m[k + 1] * vel[k + 1]) / (m[k] + m[k + 1])
    vel[k] = vcm
    vel[k + 1] = vcm


@njit(**_JIT)
def _settles(vel, m, wall_last, agg, known, k, work, suffix):
    """Whether every collision after contact k's (an agglomeration for certain) agglomerates and
    the separated contacts never collide (module docstring); if so, the final velocities in ``vel``."""
    n = vel.size
    work[:] = vel
    _average(work, m, wall_last, k)
    # B_c = max(work[:c+1]) - min(work[c+1:]): suffix minima first, then one pass with the prefix maximum
    suffix[n - 1] = work[n - 1]
    for i in range(n - 2, -1, -1):
        suffix[i] = min(suffix[i + 1], work[i])
    prefix = -math.inf
    for c in range(n - 1):
        prefix = max(prefix, work[c])
        bound = prefix - suffix[c + 1]
        suffix[c] = bound  # read no more: B_c, left for bound_after_shortcut
        if c == k or agg[c]:
            if not bound <= known[c]:
                return False
        elif not bound <= 0.0:
            return False
    suffix[n - 1] = vel[k] - vel[k + 1]  # contact k's collision, decided here (bound_after_shortcut)
    # each cluster (a run of agglomerated contacts, contact k included) at its common velocity
    start = 0
    for c in range(n):
        if c == n - 1 or not (c == k or agg[c]):
            if c > start:
                if wall_last and c == n - 1:
                    vc = 0.0
                else:
                    p = 0.0
                    ms = 0.0
                    for i in range(start, c + 1):
                        p += vel[i] * m[i]
                        ms += m[i]
                    vc = p / ms
                for i in range(start, c + 1):
                    vel[i] = vc
            start = c + 1
    agg[k] = True
    return True


@njit(**_JIT)
def next_contact(m, wall_last, max_collisions, cascade_shortcut, vel, agg, known, ist, work):
    """The contact to collide next (its relative speed is vel[k] - vel[k+1] > 0), or -1 when the
    series has ended (no pair approaches, the cascade shortcut settled it, or a cap was hit:
    ``max_collisions`` solved collisions, or ``DECIDED_CAP_FACTOR`` times as many agglomerations
    decided without a solve). ``work``: scratch of shape (2, N)."""
    nc = agg.size
    while True:
        k = ist[I_POS]
        if k == nc:
            if ist[I_SWEPT] == 0:
                return -1
            ist[I_POS] = 0
            ist[I_SWEPT] = 0
            continue
        ist[I_POS] = k + 1
        rel = vel[k] - vel[k + 1]
        if not rel > 0.0:
            continue
        if cascade_shortcut and agg[k] and rel <= known[k]:
            if _settles(vel, m, wall_last, agg, known, k, work[0], work[1]):
                ist[I_SHORTCUT] = 1
                return -1
        if rel <= known[k]:  # decided: an agglomeration (a mass average), no solve
            if ist[I_DECIDED] >= DECIDED_CAP_FACTOR * max_collisions:
                ist[I_CAPPED] = CAP_AGGLOMERATIONS
                return -1
            ist[I_DECIDED] += 1
        elif ist[I_NCOLL] - ist[I_DECIDED] >= max_collisions:
            ist[I_CAPPED] = CAP_COLLISIONS
            return -1
        ist[I_SWEPT] = 1
        return k


@njit(**_JIT)
def apply_collision(k, rel, sep, agglomerated, m, wall_last, vel, agg, known, ist):
    """Contact k collided at relative speed ``rel`` and leaves with separating speed ``sep`` (m/s)."""
    if wall_last and k == vel.size - 2:
        vel[k] = -sep  # the wall absorbs the impulse and stays at rest
    else:
        mi, mj = m[k], m[k + 1]
        vcm = (mi * vel[k] + mj * vel[k + 1]) / (mi + mj)
        vel[k] = vcm - sep * mj / (mi + mj)
        vel[k + 1] = vcm + sep * mi / (mi + mj)
    agg[k] = agglomerated
    if agglomerated and rel > known[k]:
        known[k] = rel
    ist[I_NCOLL] += 1


@njit(inline="always", **_JIT)  # per collision: no call
def record_approach(k, rel, first_speed, max_speed):
    """Contact k is about to collide at relative approach speed ``rel``: its first and largest
    approach speeds so far (NaN: never approached)."""
    if math.isnan(first_speed[k]):
        first_speed[k] = rel
    if not max_speed[k] >= rel:
        max_speed[k] = rel


@njit(inline="always", **_JIT)  # per collision: no call
def bound_after_shortcut(agg, ist, bounds, max_speed):
    """After the cascade shortcut (``bounds``: the scratch row it left, :func:`_settles`) every
    later collision of an agglomerated contact c is an agglomeration at a speed <= B_c (module
    docstring) and the separated contacts never collide again: ``max_speed`` then bounds, not
    records, the largest approach speed, contact k's decided collision included."""
    if ist[I_SHORTCUT] != 0:
        k = ist[I_POS] - 1
        max_speed[k] = max(max_speed[k], bounds[bounds.size - 1])
        for c in range(agg.size):
            if agg[c] and not max_speed[c] >= bounds[c]:
                max_speed[c] = bounds[c]


#: A collision is decided as quiet (module docstring) this far below the bracketed quiet speed.
QUIET_MARGIN = 1e-9
#: Relative width of the bracket of a quiet speed, and the St range searched for it.
QUIET_RTOL = 1e-10
QUIET_ST_MIN, QUIET_ST_MAX = 1e-6, 1e9


@njit(**_JIT)
def _rebounds(P, v, log_thr):
    """Whether a collision at speed v rebounds (or does not converge: then it is never decided)."""
    _sh, a, ureb, _code, _imm, _fg, _ph, cv, _it, _wt = collide(P, v, log_thr, np.bool_(False))
    return ureb > -math.inf or not a or not cv


@njit(**_JIT)
def quiet_speed(P, log_thr):
    """A speed (m/s) at and below which a collision of the pair ends agglomerated on its approach,
    with no rebound (module docstring); -inf if it rebounds even at St = QUIET_ST_MIN."""
    lo = P[P_K] * QUIET_ST_MIN
    if _rebounds(P, lo, log_thr):
        return -math.inf
    hi = lo
    while True:
        hi = lo * 10.0
        if hi > P[P_K] * QUIET_ST_MAX:
            return lo * (1.0 - QUIET_MARGIN)
        if _rebounds(P, hi, log_thr):
            break
        lo = hi
    while hi > lo * (1.0 + QUIET_RTOL):
        mid = math.sqrt(lo * hi)
        if _rebounds(P, mid, log_thr):
            hi = mid
        else:
            lo = mid
    return lo * (1.0 - QUIET_MARGIN)


@njit(**_JIT)
def quiet_speeds(P, dry, p_gt):
    """:func:`quiet_speed` of every wetted contact at one p_gt (-inf for a dry one); contacts with
    the parameters of an earlier one (a chain of like spheres and films) share its bisection."""
    out = np.full(dry.size, -math.inf)
    for c in range(dry.size):
        if dry[c]:
            continue
        same = -1
        for b in range(c):
            if not dry[b] and np.all(P[b] == P[c]):
                same = b
                break
        out[c] = out[same] if same >= 0 else quiet_speed(P[c], log_threshold(P[c], p_gt))
    return out


@njit(**_JIT)
def _lane(
    P,
    dry,
    e_d,
    m,
    wall_last,
    v0,
    p_gt,
    quiet,
    max_collisions,
    cascade_shortcut,
    vel,
    agg,
    first,
    reb,
    work,
    known,
    ist,
    log_thr,
    first_speed,
    max_speed,
):
    """One lane of the chain series with the closed form; returns (status, iterations, collisions,
    capped, shortcut). ``quiet`` (C,): the contacts' quiet speeds (-inf: none known). ``work``
    (2, N), ``known``, ``log_thr`` (C,), ``ist`` (N_ISTATE,): scratch."""
    nc = agg.size
    for c in range(nc):
        log_thr[c] = 0.0 if dry[c] else log_threshold(P[c], p_gt)
        first[c] = -1
        reb[c] = 0
        first_speed[c] = math.nan  # out (C,): each contact's approach speeds (record_approach)
        max_speed[c] = math.nan
    start_lane(v0, vel, agg, known, ist)
    for c in range(nc):
        known[c] = quiet[c]
    status = _OK
    nfev = 0
    while True:
        k = next_contact(m, wall_last, max_collisions, cascade_shortcut, vel, agg, known, ist, work)
        if k < 0:
            break
        rel = vel[k] - vel[k + 1]
        record_approach(k, rel, first_speed, max_speed)
        if dry[k]:
            sep, a, code, rebounded = e_d[k] * rel, False, 0, 1
        elif rel <= known[k]:
            # below the quiet speed, or it agglomerated at a speed >= rel before: it agglomerates
            # now (monotone separation speed)
            sep, a, code, rebounded = 0.0, True, 0, 0
        else:
            sh, a, ureb, code, _imm, _fg, _ph, cv, it, _wt = collide(P[k], rel, log_thr[k], np.bool_(False))
            sep = sh * P[k, P_K]
            rebounded = 1 if ureb > -math.inf else 0
            nfev += it
            if not cv:
                status = _NOT_CONVERGED
        if first[k] < 0:
            first[k] = code
        reb[k] += rebounded
        apply_collision(k, rel, sep, a, m, wall_last, vel, agg, known, ist)
    for c in range(nc):
        first[c] = max(first[c], 0)
    bound_after_shortcut(agg, ist, work[work.shape[0] - 1], max_speed)
    return status, nfev, ist[I_NCOLL], ist[I_CAPPED], ist[I_SHORTCUT] != 0


@njit(**_JIT)
def _range(
    lo,
    hi,
    P,
    dry,
    e_d,
    m,
    wall_last,
    v0,
    p_gt,
    p_stride,
    quiet,
    max_collisions,
    cascade_shortcut,
    vel,
    agg,
    first,
    reb,
    n_coll,
    capped,
    shortcut,
    status,
    nfev,
    first_speed,
    max_speed,
):
    work = np.empty((2, m.size))
    known = np.empty(m.size - 1)
    log_thr = np.empty(m.size - 1)
    ist = np.zeros(N_ISTATE, np.int64)
    for i in range(lo, hi):
        st, nf, ncl, cp, sc = _lane(
            P,
            dry,
            e_d,
            m,
            wall_last,
            v0[i],
            p_gt[i * p_stride],
            quiet,
            max_collisions,
            cascade_shortcut,
            vel[i],
            agg[i],
            first[i],
            reb[i],
            work,
            known,
            ist,
            log_thr,
            first_speed[i],
            max_speed[i],
        )
        status[i] = st
        nfev[i] = nf
        n_coll[i] = ncl
        capped[i] = cp
        shortcut[i] = sc


@njit(parallel=True, **_JIT)
def _parallel(
    P,
    dry,
    e_d,
    m,
    wall_last,
    v0,
    p_gt,
    p_stride,
    quiet,
    max_collisions,
    cascade_shortcut,
    vel,
    agg,
    first,
    reb,
    n_coll,
    capped,
    shortcut,
    status,
    nfev,
    first_speed,
    max_speed,
):
    n = v0.size
    rows, width = block_grid(n)
    for t in prange(rows * width):
        b = (t % rows) * width + t // rows
        _range(
            min(b * BLOCK, n),
            min((b + 1) * BLOCK, n),
            P,
            dry,
            e_d,
            m,
            wall_last,
            v0,
            p_gt,
            p_stride,
            quiet,
            max_collisions,
            cascade_shortcut,
            vel,
            agg,
            first,
            reb,
            n_coll,
            capped,
            shortcut,
            status,
            nfev,
            first_speed,
            max_speed,
        )


def contact_parameters(pairs, criteria) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, dry, e_d): the closed form's parameter vector of each wetted contact (zeros for a dry
    one), whether each contact is dry, and each contact's e_d. ``pairs[c]`` is None for a dry
    contact; then ``criteria[c]`` is its e_d."""
    nc = len(pairs)
    P = np.zeros((nc, N_PARAMS))
    dry = np.zeros(nc, np.bool_)
    e_d = np.zeros(nc)
    for c, (pair, crit) in enumerate(zip(pairs, criteria)):
        if pair is None:
            dry[c] = True
            e_d[c] = float(crit)
        else:
            P[c] = pair_parameters(pair, crit)
            e_d[c] = pair.dry_restitution
    return P, dry, e_d


#: Quiet speeds already bracketed, by contact parameters and p_gt (a search calls the kernel with
#: a few lanes at a time, always on the same chain): oldest dropped beyond ``_QUIET_CACHE_SIZE``.
_QUIET_CACHE: dict[bytes, np.ndarray] = {}
_QUIET_CACHE_SIZE = 256


def _cached_quiet_speeds(P: np.ndarray, dry: np.ndarray, p_gt: float) -> np.ndarray:
    key = P.tobytes() + dry.tobytes() + np.float64(p_gt).tobytes()
    quiet = _QUIET_CACHE.get(key)
    if quiet is None:
        quiet = quiet_speeds(P, dry, p_gt)
        if len(_QUIET_CACHE) >= _QUIET_CACHE_SIZE:
            _QUIET_CACHE.pop(next(iter(_QUIET_CACHE)))
        _QUIET_CACHE[key] = quiet
    return quiet


def chain_lanes(
    pairs, criteria, v0: np.ndarray, masses, wall_last: bool, p_gt, max_collisions: int, cascade_shortcut: bool = True
) -> dict[str, np.ndarray]:
    """The chain series with the closed form at striker speeds ``v0`` (m/s, 1-D); ``p_gt`` a
    scalar (Pa), an array per lane, or None (no glass transition). Per-lane arrays by name."""
    v0 = np.ascontiguousarray(v0, dtype=float)
    n = v0.size
    m = np.asarray(masses, dtype=float)
    nc = m.size - 1
    P, dry, e_d = contact_parameters(pairs, criteria)
    p, stride = _cfk.lane_p_gt(p_gt, n)
    out = dict(
        final_velocities=np.empty((n, nc + 1)),
        agglomerated=np.empty((n, nc), np.bool_),
        first_criterion=np.empty((n, nc), np.int8),
        n_rebounds=np.empty((n, nc), np.int32),
        n_collisions=np.empty(n, np.int64),
        capped=np.empty(n, np.int8),  # a CAP_* code until the end
        shortcut=np.empty(n, np.bool_),
        solver_status=np.empty(n, np.int8),
        nfev=np.empty(n, np.int64),
        approach_first=np.empty((n, nc)),
        approach_max=np.empty((n, nc)),
    )
    # quiet speeds need one p_gt for every lane (none needed without a glass transition)
    quiet = _cached_quiet_speeds(P, dry, float(p[0])) if stride == 0 and n else np.full(nc, -math.inf)
    args = (P, dry, e_d, m, bool(wall_last), v0, p, stride, quiet, int(max_collisions), bool(cascade_shortcut))
    if n >= PARALLEL_MIN_LANES:
        _parallel(*args, *out.values())
    elif n:
        _range(0, n, *args, *out.values())
    out["cap_reason"] = out["capped"]
    out["capped"] = out["cap_reason"] != CAP_NONE
    return out


__all__ = [
    "CAP_AGGLOMERATIONS",
    "CAP_COLLISIONS",
    "CAP_NONE",
    "N_ISTATE",
    "apply_collision",
    "bound_after_shortcut",
    "chain_lanes",
    "contact_parameters",
    "next_contact",
    "quiet_speed",
    "quiet_speeds",
    "record_approach",
    "start_lane",
]
