"""Compiled integration of the simultaneous three-body model (:mod:`cradle.solvers.simultaneous.model`).

What is here
------------
* The compiled helpers of a Radau IIA integrator (order 5, third-order error estimate,
  collocation dense output): dense output, error norm, event location on the dense output,
  energy and gap tracking. The integrator itself, which runs every segment of a lane to its
  first event (its initial step and the armed event functions included), is written out in the
  compiled lane,
  :func:`cradle.solvers.simultaneous.lane.run_lane`. The film equations and event functions it
  integrates are those of :mod:`cradle.solvers.simultaneous.equations`.
* :func:`scipy_segment`: the same segment contract on ``scipy.integrate.solve_ivp`` (any of its
  methods), calling the same compiled functions.

What an event *does* (rebounds, impulses, contact, running maxima, the end of a run) is the
compiled event logic of :mod:`cradle.solvers.simultaneous.events`, the same for both engines.

Why numba, why Radau
--------------------
The state has 2 n components (n films, 4 for three balls): the cost of an interpreted
integrator is per-step overhead, not arithmetic. numba compiles plain Python loops to machine
code with no build step of the package's own (a wheel from PyPI; functions are compiled on
first use and cached on disk). The problem is stiff (film relaxation rates 1/(St X) up to ~1e4 near contact at low St;
an explicit method is stability-limited there and can overflow), so an L-stable implicit
method is used. Radau IIA is the method of the reference (``REFERENCE_OPTIONS``); its
implementation here follows scipy's ``Radau`` step by step (same step-size controller,
Newton iteration, error estimate and dense output), so the two can be compared at equal
settings. The linear algebra is written out for the small dense systems (partial pivoting).

Event location
--------------
After every accepted step each armed event function is evaluated at the step end; a sign
change in the event's direction is located on the dense output by Brent's method to 4 eps
(as ``solve_ivp`` does), and the earliest terminal root ends the segment.

A sign change at step ends cannot reveal a criterion window that opens and closes inside one
step: near the onset of the x_gt criterion (eq 11) the axis pressure of a film exceeds p_gt
only briefly. The pressure along an approach rises, peaks and falls (unimodal, the property
the closed form uses), so a rebound criterion that depends on the instantaneous speed (x_gt,
and x_r in its instantaneous form) has a *peak* function, the time derivative of ln(pressure /
p_gt) times W. Its sign change from + to - locates the pressure peak inside a step; if the
film's criterion holds at the peak but did not at the step start, the crossing lies between
the two and is located there. Both engines do this (solve_ivp: a non-terminal event, checked
after the segment).
"""

from __future__ import annotations

import math

import numpy as np

from cradle.solvers.compiled import linalg as _shared_linalg
from cradle.solvers.compiled import roots as _shared_roots
from cradle.solvers.compiled.cache import cache_with_dependencies
from cradle.solvers.compiled.roots import BRENT_F, BRENT_STATE_SIZE, brent_start, brent_step
from cradle.solvers.simultaneous import equations as _eq
from cradle.solvers.simultaneous.equations import (
    SLOT_PRESSURE_PEAK_GT,
    SLOT_REBOUND,
    SLOT_SPEED_PEAK,
    SLOTS_PER_FILM,
    event_value,
    is_pressure_peak,
    jacobian,
    kernel,
    rhs,
    step_kernel,
)

cache_with_dependencies(__file__, _eq.__file__, _shared_linalg.__file__, _shared_roots.__file__)


# ------------------------------------------------------------------------------ Radau IIA helpers

_EPS = float(np.finfo(float).eps)

#: Segment status (as solve_ivp): 0 reached t_bound, 1 terminal event, -1 failed.
SEG_T_BOUND, SEG_EVENT, SEG_FAILED = 0, 1, -1
#: The fired slot of a segment that no event ended (typed int64, not as the literal -1, so that
#: the lane's callees compile once).
NO_SLOT = np.int64(-1)
#: Failure reasons of the compiled engine.
FAIL_NONE, FAIL_STEP_TOO_SMALL, FAIL_MAX_STEPS = 0, 1, 2
FAIL_MESSAGES = {
    FAIL_STEP_TOO_SMALL: "Required step size is less than spacing between numbers.",
    FAIL_MAX_STEPS: "step limit of one segment reached",
}


@step_kernel
def rms_norm(x, scale):
    acc = 0.0
    for i in range(x.size):
        v = x[i] / scale[i]
        acc += v * v
    return math.sqrt(acc / x.size)


@step_kernel
def dense_into(t, t_old, h, y_old, Q, out):
    """Radau collocation polynomial of the last step at t (Q: n x 3, not multiplied by h)."""
    x = (t - t_old) / h
    x2 = x * x
    x3 = x2 * x
    for i in range(y_old.size):
        out[i] = y_old[i] + Q[i, 0] * x + Q[i, 1] * x2 + Q[i, 2] * x3


@kernel
def event_on_dense(
    slot, t, t_old, h, y_old, Q, ybuf, film, E, free, contact, wmax, G, free_idx, contact_pos, eps, end_offset, work
):
    """Event ``slot`` on the dense output at t (``work``: scratch of size 3n)."""
    n = film.shape[0]
    dense_into(t, t_old, h, y_old, Q, ybuf)
    j = slot % SLOTS_PER_FILM
    if slot < n * SLOTS_PER_FILM and (j == SLOT_SPEED_PEAK or j >= SLOT_PRESSURE_PEAK_GT):
        rhs(ybuf, film, E, free, work, work[2 * n :])
    return event_value(slot, ybuf, work, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset)


@kernel
def brent_on_dense(
    slot,
    xa,
    xb,
    fa,
    fb,
    t_old,
    h,
    y_old,
    Q,
    ybuf,
    film,
    E,
    free,
    contact,
    wmax,
    G,
    free_idx,
    contact_pos,
    eps,
    end_offset,
    work,
):
    """Root of event ``slot`` on the dense output in [xa, xb] (fa, fb of opposite sign or zero):
    scipy's brentq as in solve_ivp (:mod:`cradle.solvers.compiled.roots`), at most 100 steps."""
    state = np.empty(BRENT_STATE_SIZE)
    done, x = brent_start(state, xa, xb, fa, fb)
    steps = 1
    while not done and steps < 100:
        state[BRENT_F] = event_on_dense(
            slot,
            x,
            t_old,
            h,
            y_old,
            Q,
            ybuf,
            film,
            E,
            free,
            contact,
            wmax,
            G,
            free_idx,
            contact_pos,
            eps,
            end_offset,
            work,
        )
        done, x = brent_step(state)
        steps += 1
    return x


@step_kernel
def track(yv, n, Minv, stats):
    """Relative kinetic energy and gaps at a step point (dissipation only: a rise is round-off)."""
    ke = 0.0
    for i in range(n):
        for j in range(n):
            ke += yv[n + i] * Minv[i, j] * yv[n + j]
    ke *= 0.5
    rise = ke - stats[1]
    if rise > stats[0]:
        stats[0] = rise
    if ke < stats[1]:
        stats[1] = ke
    for i in range(n):
        X = math.exp(yv[i])
        if X < stats[2 + i]:
            stats[2 + i] = X


# ------------------------------------------------------------------------------ scipy engine


def scipy_segment(
    method,
    t0,
    y0,
    t_bound,
    rtol,
    atol,
    film,
    E,
    free,
    contact,
    wmax,
    G,
    free_idx,
    contact_pos,
    active,
    eps,
    end_offset,
    Minv,
    stats,
    use_jac=True,
):
    """A segment of the compiled lane (:func:`cradle.solvers.simultaneous.lane.run_lane`) on
    ``scipy.integrate.solve_ivp``.

    Same compiled right-hand side, Jacobian and event functions. Pressure-peak slots are
    non-terminal events; after the run, the first peak at which the film's criterion holds
    (before the terminal event) marks a rebound window inside one step, whose crossing is
    located on the dense output. Returns (status, t, y, fired_slot, nfev, message).
    """
    from scipy.integrate import solve_ivp  # only this engine needs scipy
    from scipy.optimize import brentq

    n2 = y0.size
    n = n2 // 2
    work = np.empty(3 * n)
    fbuf = np.empty(n)

    def fun(t, y):
        out = np.empty(n2)
        rhs(y, film, E, free, out, fbuf)
        return out

    def jac(t, y):
        J = np.empty((n2, n2))
        jacobian(y, film, E, free, J)
        return J

    def ev_at(s, y):
        rhs(y, film, E, free, work, fbuf)
        return event_value(s, y, work, film, contact, wmax, G, free_idx, contact_pos, eps, end_offset)

    slots = [int(s) for s in np.flatnonzero(active)]
    events = []
    for s in slots:

        def ev(t, y, s=s):
            return ev_at(s, y)

        ev.terminal = not bool(is_pressure_peak(s))
        ev.direction = -1
        events.append(ev)
    kw = dict(method=method, rtol=rtol, atol=atol, events=events, dense_output=True)
    if use_jac and method in ("Radau", "BDF", "LSODA"):
        kw["jac"] = jac
    sol = solve_ivp(fun, (t0, t_bound), y0, **kw)
    t_end = float(sol.t[-1])
    fired = -1
    if sol.status == 1:
        for i, s in enumerate(slots):
            if events[i].terminal and sol.t_events[i].size and sol.t_events[i][-1] == sol.t[-1]:
                fired = s
    # a rebound window inside one step, revealed by the pressure maximum
    best_t = math.inf
    best = None
    for i, s in enumerate(slots):
        if events[i].terminal or sol.t_events[i].size == 0:
            continue
        sr = (s // SLOTS_PER_FILM) * SLOTS_PER_FILM + SLOT_REBOUND
        if not active[sr]:
            continue
        for tp, yp in zip(sol.t_events[i], sol.y_events[i]):
            if tp >= best_t or tp > t_end:
                break
            e_pk = ev_at(sr, yp)
            if e_pk > 0.0:
                continue
            ia = max(int(np.searchsorted(sol.t, tp, side="left")) - 1, 0)
            ta = float(sol.t[ia])
            ea = ev_at(sr, sol.y[:, ia])
            if ea <= 0.0:
                continue
            tc = brentq(lambda tt, sr=sr: ev_at(sr, sol.sol(tt)), ta, tp, xtol=4 * _EPS, rtol=4 * _EPS)
            if tc < best_t:
                best_t, best = tc, (sr, ia)
            break
    ys = sol.y
    status = int(sol.status)
    if best is not None and best_t <= t_end:
        sr, ia = best
        y_c = sol.sol(best_t)
        ys = np.concatenate((sol.y[:, : ia + 1], y_c[:, None]), axis=1)
        t_end, fired, status = float(best_t), sr, 1
    if ys.shape[1]:
        Ws = ys[n:, :]
        kes = 0.5 * np.einsum("it,ij,jt->t", Ws, Minv, Ws)
        low = np.minimum.accumulate(np.concatenate(([stats[1]], kes)))
        stats[0] = max(stats[0], float(np.max(kes - low[:-1])))
        stats[1] = float(low[-1])
        stats[2:] = np.minimum(stats[2:], np.exp(ys[:n, :]).min(axis=1))
    return status, t_end, ys[:, -1].copy(), fired, int(sol.nfev), sol.message
