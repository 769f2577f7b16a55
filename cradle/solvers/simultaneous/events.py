"""What happens at an event of the simultaneous three-body model, compiled (the model:
:mod:`cradle.solvers.simultaneous.model`).

The event logic, shared by both integration engines: rebounds with e_d and sustained contact
below the Zeno threshold (:func:`resolve`: sequential impulses until no film meets its
criterion, then contact release while a held film would pull), running maxima of the approach
speed, the armed event functions of a segment (:func:`segment_setup`), what the event that
ended a segment does (:func:`segment_end`) and when a run ends (:func:`segment_ready`: every
film separated or decayed or held, the event cap, the time limit).
:func:`cradle.solvers.simultaneous.lane.run_lane` is a whole run on the compiled Radau engine;
:func:`cradle.solvers.simultaneous.model._scipy_lane` is the same loop with ``solve_ivp``
integrating each segment.
"""

from __future__ import annotations

import math

import numpy as np

from cradle.solvers.compiled import linalg as _shared_linalg
from cradle.solvers.compiled import roots as _shared_roots
from cradle.solvers.compiled.cache import cache_with_dependencies
from cradle.solvers.simultaneous import equations as _eq
from cradle.solvers.simultaneous import integrator as _integrator
from cradle.solvers.simultaneous.equations import (
    COL_GT_ON,
    COL_XR_MODE,
    SETTLE_TOL,
    SLOT_APPROACH_END,
    SLOT_PRESSURE_PEAK_GT,
    SLOT_PRESSURE_PEAK_R,
    SLOT_REBOUND,
    SLOT_RELEASE,
    SLOT_SPEED_PEAK,
    SLOTS_PER_FILM,
    XR_INITIAL,
    XR_INSTANTANEOUS,
    contact_force,
    contact_matrices,
    crit_gap,
    kernel,
    n_slots,
    relative_energy,
    settled_margin,
)
from cradle.solvers.simultaneous.integrator import SEG_FAILED, SEG_T_BOUND

cache_with_dependencies(__file__, _eq.__file__, _integrator.__file__, _shared_linalg.__file__, _shared_roots.__file__)


# ------------------------------------------------------------------------------ the lane driver
# The event logic of the simultaneous model, compiled, shared by both engines: what happens at
# an event (rebound with e_d, sustained contact below the Zeno threshold, impulse cascades,
# running maxima, contact release) and when a run ends. See cradle.solvers.simultaneous.model for the model.

#: Status codes (as cradle.solvers.base.STATUS_CODE).
STATUS_OK, STATUS_TIME_LIMIT, STATUS_SOLVER_FAILED, STATUS_NOT_CONVERGED = 0, 1, 2, 3
#: Integer state of a lane.
I_EVENTS, I_NFEV, I_STATUS, I_CAPPED, I_END, I_FAIL = 0, 1, 2, 3, 4, 5
N_ISTATE = 6
#: Float state of a lane.
F_TAU, F_FAIL_T = 0, 1
N_FSTATE = 2
#: How a run ended.
END_RUNNING, END_SETTLED, END_CAPPED, END_TIME_LIMIT, END_T_BOUND, END_FAILED = 0, 1, 2, 3, 4, 5
#: Where :func:`resolve` is called: on the initial state, or after the event that ended a segment
#: (then the energy its impulses change is recorded). numpy booleans, not literals, so that both
#: calls run one compiled specialisation.
AT_START, AFTER_EVENT = np.bool_(False), np.bool_(True)


@kernel
def _impulse(k, dWk, W, Wmax, mh):
    """Change film k's approach speed by dWk, conserving the pair's momentum."""
    n = W.size
    mk, mk1 = mh[k], mh[k + 1]
    W[k] += dWk
    if k - 1 >= 0:
        W[k - 1] -= dWk * mk1 / (mk + mk1)
    if k + 1 < n:
        W[k + 1] += -dWk * mk / (mk + mk1)
    for j in range(k - 1, k + 2):
        if 0 <= j < n:
            Wmax[j] = max(Wmax[j], W[j]) if W[j] > 0 else 0.0


@kernel
def resolve(
    y,
    film,
    M,
    Minv,
    mh,
    e_d,
    Wmax,
    contact,
    n_reb,
    n_contact,
    first_crit,
    first_gap,
    ist,
    stats,
    zeno,
    max_events,
    where,
):
    """Immediate rebounds and contact changes at the current state (sequential impulses, resolved
    until no film meets its criterion); False if the event cap is hit. ``where``: ``AT_START`` or
    ``AFTER_EVENT``; after an event, ``stats`` records the rise of the kinetic energy (impulses
    dissipate: <= 0 up to round-off) and its new minimum.

    Both engines call it after :func:`segment_end` rather than that function calling it, so that
    its compiled code (with the contact matrices) is not compiled again inside segment_end's."""
    n = film.shape[0]
    W = y[n:]
    ke_before = relative_energy(W, Minv) if where else 0.0
    done = False
    for _ in range(10 * max_events):
        # A held film moved by an impulse: re-close tiny approaches, free everything else.
        for k in range(n):
            if contact[k]:
                if W[k] > 0.0 and W[k] < zeno:
                    _impulse(k, -W[k], W, Wmax, mh)
                elif W[k] != 0.0:
                    contact[k] = False
        best_k, best_w, best_code = np.int64(-1), 0.0, np.int64(0)
        for k in range(n):
            if contact[k] or not W[k] > 0.0:
                continue
            g, code = crit_gap(film, k, W[k], Wmax[k])
            if math.exp(y[k]) <= g * (1.0 + 1e-12) and W[k] > best_w:
                best_k, best_w, best_code = k, W[k], code
        if best_k < 0:
            done = True
            break
        k = best_k
        ist[I_EVENTS] += 1
        if first_crit[k] == 0:
            first_crit[k] = best_code
            first_gap[k] = math.exp(y[k])
        if best_w < zeno:
            _impulse(k, -best_w, W, Wmax, mh)
            contact[k] = True
            n_contact[k] += 1
        else:
            _impulse(k, -(1.0 + e_d[k]) * best_w, W, Wmax, mh)
            n_reb[k] += 1
        Wmax[k] = 0.0
        if ist[I_EVENTS] >= max_events:
            break
    # Contacts hold only while compressive: release the most tensile one, recompute.
    while done:
        any_c = False
        for k in range(n):
            any_c = any_c or contact[k]
        if not any_c:
            break
        E, G, F, C = contact_matrices(M, contact)
        worst, kw = 0.0, np.int64(-1)
        for j in range(C.size):
            nC = contact_force(y, film, G, F, j)
            if nC < worst:
                worst, kw = nC, C[j]
        if kw < 0:
            break
        contact[kw] = False
        Wmax[kw] = 0.0
    if where:
        ke_after = relative_energy(W, Minv)
        stats[0] = max(stats[0], ke_after - ke_before)
        stats[1] = min(stats[1], ke_after)
    return done


@kernel
def segment_ready(y, film, contact, ist, fst, eps, max_events, t_max):
    """Whether another segment is to be integrated; records why the run ends if not.

    The run ends when every film is separated or decayed (or held), at the event cap or at
    the time limit.
    """
    if ist[I_CAPPED]:
        ist[I_END] = END_CAPPED
        return False
    if settled_margin(y, film, contact, eps) <= SETTLE_TOL:
        ist[I_END] = END_SETTLED
        return False
    if ist[I_EVENTS] >= max_events:
        ist[I_CAPPED] = 1
        ist[I_END] = END_CAPPED
        return False
    if fst[F_TAU] >= t_max:
        ist[I_STATUS] = STATUS_TIME_LIMIT
        ist[I_END] = END_TIME_LIMIT
        return False
    return True


@kernel
def segment_setup(film, contact, contact_idx, Wmax):
    """Armed event functions of the next segment, whose equations are
    ``E, G, free_idx, contact_idx = contact_matrices(M, contact)`` (both engines compute them
    first, so that the contact matrices are not compiled again inside this function's code).

    Returns (free, contact_pos, active, wmax_seg). A held film arms its
    release; a free film its rebound criterion, its pressure peaks (criteria that depend on the
    instantaneous speed) and, with the running-maximum x_r, the speed peak and (once an
    approach has begun) the end of the approach; the end of the run is always armed.
    """
    n = film.shape[0]
    C = contact_idx
    free = np.empty(n, np.bool_)
    contact_pos = np.full(n, -1, np.int64)
    for k in range(n):
        free[k] = not contact[k]
    for j in range(C.size):
        contact_pos[C[j]] = j
    active = np.zeros(n_slots(n), np.bool_)
    for k in range(n):
        b = k * SLOTS_PER_FILM
        if contact[k]:
            active[b + SLOT_RELEASE] = True
            continue
        active[b + SLOT_REBOUND] = True
        active[b + SLOT_PRESSURE_PEAK_GT] = film[k, COL_GT_ON] != 0.0
        mode = int(film[k, COL_XR_MODE])
        active[b + SLOT_PRESSURE_PEAK_R] = mode == XR_INSTANTANEOUS
        if mode == XR_INITIAL:
            active[b + SLOT_SPEED_PEAK] = True
            active[b + SLOT_APPROACH_END] = Wmax[k] > 0.0
    active[n * SLOTS_PER_FILM] = True
    return free, contact_pos, active, Wmax.copy()


@kernel
def segment_end(seg_status, t_end, fired, seg_nfev, fail, y_end, y, film, Wmax, contact, ist, fst):
    """Take the state at the end of a segment and act on the event that ended it; True when the
    run goes on, and then the caller resolves the event's impulses (:func:`resolve`, ``AFTER_EVENT``)."""
    n = film.shape[0]
    ist[I_NFEV] += seg_nfev
    for q in range(2 * n):
        y[q] = y_end[q]
    if seg_status == SEG_FAILED:
        ist[I_STATUS] = STATUS_SOLVER_FAILED
        ist[I_FAIL] = fail
        fst[F_FAIL_T] = fst[F_TAU]
        ist[I_END] = END_FAILED
        return False
    fst[F_TAU] = t_end
    if seg_status == SEG_T_BOUND:
        ist[I_STATUS] = STATUS_TIME_LIMIT
        ist[I_END] = END_T_BOUND
        return False
    ist[I_EVENTS] += 1
    W = y[n:]
    if 0 <= fired < n * SLOTS_PER_FILM:
        k = fired // SLOTS_PER_FILM
        j = fired % SLOTS_PER_FILM
        if j == SLOT_RELEASE:
            contact[k] = False
            W[k] = 0.0
            Wmax[k] = 0.0
        elif j == SLOT_SPEED_PEAK:
            Wmax[k] = max(Wmax[k], W[k])
        elif j == SLOT_APPROACH_END:
            Wmax[k] = 0.0
    for k in range(n):
        if contact[k]:
            W[k] = 0.0
    return True


@kernel
def lane_finish(ist):
    if ist[I_CAPPED]:
        ist[I_STATUS] = max(ist[I_STATUS], STATUS_NOT_CONVERGED)
        ist[I_END] = END_CAPPED
