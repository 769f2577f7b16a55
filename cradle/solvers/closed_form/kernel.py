"""Compiled closed form of the two-body collision (the three-body series model on it:
:mod:`cradle.solvers.closed_form.series_kernel`).

This module is the one implementation of the closed form (physics-notes
section 1): ``solve_pair(..., solver="closed_form")`` (through
:mod:`cradle.solvers.closed_form.solver`) and ``series(..., solver="closed_form")`` both run it.

Physics (exact in the gap variable). Eqs 2-4 give dv/dx = K (1 - x/x_max)^2 / x,
so v(x) = v0 - K I(x, x0) with I the layer integral. Every event
(agglomeration on the approach, each rebound criterion, the final gap of an
agglomeration on the rebound) is the root of a function that is monotone on a
known bracket; roots are found in u = ln x by safeguarded Newton iteration to
1e-13 (1 + |u|) in u. The speed-based rebound criteria (x_gt of eq 11, the
modified-DRG x_r) are unimodal along the approach: their first crossing from
above is found by locating the peak first, then the crossing between the peak
and x0, and only at or above the gap-valued criteria (x_r of eq 12, x_b), which
would rebound the pair first otherwise. Rebound starts at the largest gap at which any criterion holds (ties:
gt, r, b); the pair separates if the speed after the dry restitution, less the
outbound resistance I(x_reb, x_f), is positive.

Numerics. One lane (one impact speed) is computed start to finish by scalar
code: no temporaries, so memory is linear in the output only. Lanes run in
parallel in blocks of ``BLOCK`` lanes, one serial ``nogil`` call per thread
(:mod:`cradle.solvers.compiled.pool`); blocks are dealt to the threads
interleaved over the whole batch, so lanes of very different cost (a long
series of collisions next to an immediate agglomeration cascade) are shared
evenly. The kernels are compiled once per argument type: the drivers pass
caller-supplied arrays read-only whatever their flags (``frozen``), so a
writable and a read-only input do not compile the kernel twice.

Compilation is cached on disk (``cache=True``): the first process compiles
(seconds), every later process loads the machine code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cradle.errors import CradleInputError
from cradle.physics import constants as _constants
from cradle.physics.constants import P_ATM
from cradle.solvers import base as _base
from cradle.solvers.base import CRITERION_CODE, PHASE_NAMES, STATUS_CODE
from cradle.solvers.compiled.cache import cache_with_dependencies
from cradle.solvers.compiled.pool import run_tasks, thread_count
from cradle.solvers.compiled.threads import configure

# cached in a folder named after the sources (shared by every checkout), keyed also on the files whose
# globals are compiled in as constants; before the decorators run
cache_with_dependencies(__file__, _base.__file__, _constants.__file__)

configure()  # threading layer and thread count, before any parallel call

#: Relative tolerance of every root in u = ln x, and the iteration cap per root.
NEWTON_TOL = 1e-13
NEWTON_MAXITER = 200
#: A Newton step is final where the next one, predicted from quadratic convergence, would be below
#: this times (1 + |u|): rounding level, a thousandth of the tolerance.
NEWTON_SETTLED = 1e-16

#: Lanes per block (blocks are the unit dealt to threads).
BLOCK = 256
#: Smaller batches run on the calling thread: waking the thread pool costs more than they do.
PARALLEL_MIN_LANES = 2 * BLOCK


def batch_tasks(n: int) -> int:
    """Threads a batch of ``n`` lanes runs on: one below ``PARALLEL_MIN_LANES`` lanes, else the
    threads allowed (``cradle.solvers.compiled.threads.threads``), at most one per block."""
    if n < PARALLEL_MIN_LANES:
        return 1
    return max(1, min(thread_count(), (n + BLOCK - 1) // BLOCK))


def frozen(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a``: numba compiles a kernel once per argument type, and an array's
    writability is part of its type; every caller-supplied array reaches the kernels read-only."""
    v = a.view()
    v.flags.writeable = False
    return v


_GT = CRITERION_CODE["gt"]
_R = CRITERION_CODE["r"]
_B = CRITERION_CODE["b"]
_OK = STATUS_CODE["ok"]
_NOT_CONVERGED = STATUS_CODE["not_converged"]
_SEPARATED, _APPROACH, _REBOUND = (PHASE_NAMES.index(n) for n in ("separated", "approach", "rebound"))

# Rebound-criterion modes of x_r.
XR_NONE, XR_INITIAL, XR_INSTANTANEOUS = 0, 1, 2
_XR_MODES = {"none": XR_NONE, "initial": XR_INITIAL, "instantaneous": XR_INSTANTANEOUS}

# Layout of the parameter vector of one pair under one set of criteria.
(
    P_X0,
    P_XF,
    P_XM,
    P_INV_XM,
    P_FINITE,
    P_U0,
    P_UF,
    P_EXP_U0,
    P_S0,
    P_EXP_UF,
    P_TWO_X0_XM,
    P_K,
    P_ED,
    P_GT_SCALE,
    P_HAS_GT,
    P_XR_MODE,
    P_XR_COEF,
    P_LOG_CK,
    P_HAS_XB,
    P_XB,
    P_LOG_XB,
    P_OUTBOUND,
    P_INV_X0,
) = range(23)
N_PARAMS = 23

# Functions whose roots the Newton iteration finds. Call sites pass them as elements of KIND:
# a literal int argument would make numba compile one root finder per function (compile time).
# For the same reason compiled call sites pass flags as np.bool_(True) / np.bool_(False), never
# as literals (one specialisation per flag value, each with its callees inlined).
F_AGGLOMERATION, F_PEAK_GT, F_GT, F_PEAK_R, F_R, F_FINAL_GAP = range(6)
KIND = np.arange(6)

JIT_OPTIONS = dict(cache=True, error_model="numpy", nogil=True)


def pair_parameters(pair, criteria) -> np.ndarray:
    """The parameter vector of ``pair`` under ``criteria`` (scalars only; p_gt is per lane)."""
    if criteria.xr_mode not in _XR_MODES:
        raise CradleInputError(
            "xr_mode", f"unknown x_r mode {criteria.xr_mode!r}; allowed: none, initial, instantaneous"
        )
    film = pair.film
    K = pair.stokes_velocity
    finite = not math.isinf(film.x_max)
    p = np.zeros(N_PARAMS)
    p[P_X0], p[P_XF], p[P_XM] = film.x0, film.x_f, film.x_max
    p[P_FINITE] = 1.0 if finite else 0.0
    p[P_U0], p[P_UF] = math.log(film.x0), math.log(film.x_f)
    # x0 and x_f as the layer integral sees them (exp of their logarithms)
    p[P_EXP_U0], p[P_EXP_UF] = math.exp(p[P_U0]), math.exp(p[P_UF])
    p[P_INV_XM] = 1.0 / film.x_max  # 0 for an infinite layer
    p[P_INV_X0] = 1.0 / p[P_EXP_U0]  # x / x0 as a product (a division is several times slower)
    p[P_S0] = p[P_EXP_U0] * p[P_INV_XM]
    p[P_TWO_X0_XM] = 2.0 * film.x0 / film.x_max
    p[P_K] = K
    p[P_ED] = pair.dry_restitution
    p[P_GT_SCALE] = 3.0 * pair.viscosity * pair.reduced_radius * K
    p[P_HAS_GT] = 0.0 if criteria.p_gt is None else 1.0
    p[P_XR_MODE] = _XR_MODES[criteria.xr_mode]
    p[P_XR_COEF] = criteria.xr_coefficient
    p[P_LOG_CK] = math.log(criteria.xr_coefficient * K) if criteria.xr_coefficient > 0 else -math.inf
    p[P_HAS_XB] = 0.0 if criteria.x_b is None else 1.0
    p[P_XB] = math.nan if criteria.x_b is None else criteria.x_b
    p[P_LOG_XB] = math.nan if criteria.x_b is None else math.log(criteria.x_b)
    p[P_OUTBOUND] = 1.0 if criteria.outbound_resistance else 0.0
    return p


def lane_p_gt(p_gt, n: int) -> tuple[np.ndarray, int]:
    """(array, stride) such that lane i's p_gt is array[i * stride] (no copy of a scalar to n lanes)."""
    if p_gt is None:
        return np.full(1, math.nan), 0
    a = np.asarray(p_gt, dtype=float)
    if a.ndim == 0:
        return a.reshape(1), 0
    a = np.ascontiguousarray(np.broadcast_to(a, (n,)))
    return a, 1


# ---------------------------------------------------------------------------- scalar physics


#: Below this |r| the tail of -log(1 - r) is summed as a series (no cancellation).
_SERIES_R = 0.05


@njit(**JIT_OPTIONS)
def _log_tail(r, log_ratio):
    """-log(1 - r) - r - r^2/2 = sum_{k>=3} r^k / k, accurate also where r -> 0; ``log_ratio`` is
    -log(1 - r) as the caller knows it exactly (the difference of two logarithms)."""
    if abs(r) >= _SERIES_R:
        return log_ratio - r - 0.5 * r * r
    term = r * r * r
    out = 0.0
    for k in range(3, 40):
        out += term / k
        if abs(term) <= 1e-17 * abs(out):
            break
        term *= r
    return out


@njit(**JIT_OPTIONS)
def _layer_integral_stable(ua, ub, ratio, sb):
    """I(x_a, x_b) of a finite layer: the gaps as logarithms, ratio = x_a / x_b, sb = x_b / x_max.

    With r = 1 - x_a/x_b: I = tail(r) + r (1 - sb)^2 + r^2 (1 - sb)(1 + sb)/2, a sum of terms of
    one sign for 0 <= r < 1. The textbook form ln(x_b/x_a) - 2 (x_b - x_a)/x_max + ... cancels
    to an absolute error of ~eps (|ln x| + 3) where x_a -> x_b (I of order 1e-17 at St ~ 1e-17);
    here r carries an absolute error of ~eps and I a relative one of ~eps / r."""
    r = 1.0 - ratio
    d = 1.0 - sb
    return _log_tail(r, ub - ua) + r * d * d + 0.5 * r * r * d * (1.0 + sb)


@njit(**JIT_OPTIONS)
def layer_integral_exp(ua, xa, ub, xb, xm, finite):
    """I(x_a, x_b) of the layer (physics-notes section 1), the gaps as logarithms ua, ub and as
    xa = e^ua, xb = e^ub."""
    if finite:
        return _layer_integral_stable(ua, ub, xa / xb, xb / xm)
    return ub - ua


@njit(**JIT_OPTIONS)
def approach_integral(u, x, P):
    """I(x, x0) with x = e^u (0 for an infinite layer); x0 / x_max is a parameter."""
    if P[P_FINITE] != 0.0:
        return _layer_integral_stable(u, P[P_U0], x * P[P_INV_X0], P[P_S0])
    return P[P_U0] - u


@njit(**JIT_OPTIONS)
def peak_function(kind, vh, s):
    """The function whose sign is that of the speed-based criterion's slope along the approach
    (its root is the criterion's peak); vh = v(x)/K, s = x/x_max."""
    if kind == F_PEAK_GT:
        return (1.0 - s) ** 3 * (1.0 + s) - 2.0 * vh
    return (1.0 - s) ** 2 - 2.5 * vh


@njit(**JIT_OPTIONS)
def _peak_derivative(kind, s):
    """d/du of ``peak_function`` (dvh/du = (1 - s)^2)."""
    if kind == F_PEAK_GT:
        return -((1.0 - s) ** 2) * (2.0 + 2.0 * s + 4.0 * s * s)
    return -2.0 * s * (1.0 - s) - 2.5 * (1.0 - s) ** 2


@njit(**JIT_OPTIONS)
def criterion_holds(kind, u, x, s, vh, P, c, thr):
    """Whether speed-based criterion ``kind`` holds at u (x = e^u, s = x/x_max, vh = v(x)/K):
    the sign of its root function, which is all a bracket test needs. The glass transition's is
    tested without its logarithm, as vh (1 - s^2) >= thr x^2 with thr = e^c (both sides exact
    to rounding: the two forms can differ only where the criterion is met to the last digit)."""
    if not vh > 0.0:
        return False  # the pair has stopped: below every speed-based criterion
    if kind == F_GT:
        x2 = x * x if P[P_FINITE] != 0.0 else math.exp(2.0 * u)
        return vh * ((1.0 - s) * (1.0 + s)) >= thr * x2
    return math.log(vh) + c - 2.5 * u >= 0.0


@njit(**JIT_OPTIONS)
def _eval(kind, u, x, P, st, c, ua):
    """(f, a, b) of root function ``kind`` at u, with df/du = a / b and b > 0 (the Newton step
    f b / a takes one division), x = e^u (0 for an infinite layer). ``c``: log threshold of the
    criterion; ``ua``/``c`` of the final-gap function: the rebound gap and the target speed."""
    s = x * P[P_INV_XM]  # x / x_max
    if kind == F_FINAL_GAP:
        # I(x_reb, x) with x = e^u as the caller computed it (the exponential is not taken twice)
        if P[P_FINITE] != 0.0:
            i_reb = _layer_integral_stable(ua, u, math.exp(ua - u), x / P[P_XM])
        else:
            i_reb = u - ua
        return i_reb - c, (1.0 - s) ** 2, 1.0
    approach = approach_integral(u, x, P)
    if kind == F_AGGLOMERATION:
        return approach - st, -((1.0 - s) ** 2), 1.0
    vh = st - approach  # v(x)/K on the approach
    if kind == F_PEAK_GT or kind == F_PEAK_R:
        return peak_function(kind, vh, s), _peak_derivative(kind, s), 1.0
    if not vh > 0.0:
        return -math.inf, 1.0, 1.0  # the pair has stopped: below every speed-based criterion
    if kind == F_GT:
        # ln(vh) + ln(1 - s^2) in one logarithm ((1 - s)(1 + s) is exact-ish where s -> 1)
        f = math.log(vh * ((1.0 - s) * (1.0 + s))) - 2.0 * u - c
        return f, (1.0 - s) ** 3 * (1.0 + s) - 2.0 * vh, vh * (1.0 - s * s)
    # F_R
    return math.log(vh) + c - 2.5 * u, (1.0 - s) ** 2 - 2.5 * vh, vh


@njit(**JIT_OPTIONS)
def exp_gap(u, P):
    """x = e^u where the layer is finite (the closed form needs x / x_max only there)."""
    return math.exp(u) if P[P_FINITE] != 0.0 else 0.0


@njit(**JIT_OPTIONS)
def newton_in_log_gap(kind, lo, hi, decreasing, P, st, c, ua):
    """Safeguarded Newton on a monotone function with a root in [lo, hi].

    A converged step (|f/f'| <= tol (1 + |u|)) is accepted before the bracket
    test: it may round onto the bracket end, and bisecting then would cost
    ~30 needless iterations. So is a step after which quadratic convergence
    predicts a next step (|step|^3 / |previous step|^2) below ``NEWTON_SETTLED``
    (1 + |u|): that step already lands at rounding level, and the evaluation
    that would only confirm it is saved. Other steps that leave the bracket are
    replaced by bisection. Returns (root, iterations, converged).
    """
    if not hi > lo:
        if hi <= lo:
            return lo, 0, True
        return math.nan, 0, False  # NaN bracket
    u = 0.5 * (lo + hi)
    prev = math.inf  # size of the last Newton step (inf: none yet, or a bisection)
    for it in range(1, NEWTON_MAXITER + 1):
        f, a, b = _eval(kind, u, exp_gap(u, P), P, st, c, ua)
        pos = f > 0.0
        if pos == decreasing:  # the root lies above u
            lo = u
        else:
            hi = u
        if f == 0.0:
            return u, it, True
        step = f * b / a  # f / (df/du); b = 1 but for the speed-based criteria
        un = u - step
        size = abs(step)
        scale = 1.0 + abs(u)
        small = size <= NEWTON_TOL * scale
        inside = un > lo and un < hi
        settled = (
            inside
            and prev < math.inf
            and size < 0.1 * prev
            and size * size * size <= NEWTON_SETTLED * scale * prev * prev
        )
        if not small and not inside:
            un = 0.5 * (lo + hi)
            prev = math.inf
        else:
            prev = size
        if small or settled or hi - lo <= NEWTON_TOL * (1.0 + abs(lo)):
            return un, it, True
        u = un
    return u, NEWTON_MAXITER, False


@njit(**JIT_OPTIONS)
def _first_crossing(peak_kind, phi_kind, P, st, ustar, c, thr, ufloor):
    """First crossing from above of {phi >= 0}, phi unimodal on (u*, u0]: the peak first
    (root of D = sign-of-phi', decreasing), then the crossing between the peak and u0.

    Only a crossing at or above ``ufloor`` is sought (a criterion already met there rebounds the
    pair first; -inf: none). Where D(ufloor) < 0 the floor lies above the peak, phi is monotone
    on [ufloor, u0] and phi(ufloor) decides alone, with no peak to find; otherwise the peak is
    sought on [ufloor, u0]. ``c``: the criterion's log threshold, ``thr``: e^c (the bracket
    tests use it, the root its logarithm). Returns (u_c or NaN, immediate, iterations, max
    iterations of one root, converged)."""
    u0 = P[P_U0]
    x0 = P[P_EXP_U0] if P[P_FINITE] != 0.0 else 0.0
    s0 = x0 * P[P_INV_XM]
    iters, worst, conv = 0, 0, True
    vh0 = st  # I(x0, x0) = 0
    if criterion_holds(phi_kind, u0, x0, s0, vh0, P, c, thr):
        return u0, True, iters, worst, conv
    if not ufloor < u0:
        return math.nan, False, iters, worst, conv
    if not peak_function(peak_kind, vh0, s0) < 0.0:  # phi falls from u0 downwards: never met below u0
        return math.nan, False, iters, worst, conv
    ulo = ustar
    if ufloor > ustar:
        ulo = ufloor
        xlo = exp_gap(ulo, P)
        slo = xlo * P[P_INV_XM]
        vhlo = st - approach_integral(ulo, xlo, P)
        if peak_function(peak_kind, vhlo, slo) < 0.0:  # the floor lies above the peak: phi monotone on [ufloor, u0]
            if not criterion_holds(phi_kind, ulo, xlo, slo, vhlo, P, c, thr):
                return math.nan, False, iters, worst, conv
            uc, it, cv = newton_in_log_gap(phi_kind, ulo, u0, np.bool_(True), P, st, c, 0.0)
            return uc, False, it, it, cv
    upeak, it, cv = newton_in_log_gap(peak_kind, ulo, u0, np.bool_(True), P, st, c, 0.0)
    iters += it
    worst = max(worst, it)
    conv = conv and cv
    xp = exp_gap(upeak, P)
    sp = xp * P[P_INV_XM]
    if criterion_holds(phi_kind, upeak, xp, sp, st - approach_integral(upeak, xp, P), P, c, thr):
        uc, it, cv = newton_in_log_gap(phi_kind, upeak, u0, np.bool_(True), P, st, c, 0.0)
        return uc, False, iters + it, max(worst, it), conv and cv
    return math.nan, False, iters, worst, conv


@njit(**JIT_OPTIONS)
def log_threshold(P, p_gt):
    """log((p_gt - p_atm) / (3 mu a K)): eq 11's criterion in the closed form's variables."""
    if P[P_HAS_GT] == 0.0:
        return 0.0
    return math.log((p_gt - P_ATM) / P[P_GT_SCALE])


@njit(**JIT_OPTIONS)
def thresholds(P, p_gt):
    """(log_threshold, its exponential): the root of the glass-transition criterion takes the
    logarithm, its bracket tests the exponential (0, 0 without the criterion)."""
    if P[P_HAS_GT] == 0.0:
        return 0.0, 0.0
    c = log_threshold(P, p_gt)
    return c, math.exp(c)


@njit(**JIT_OPTIONS)
def reached(u, x, P, st):
    """Whether the approach at St ``st`` reaches the gap x = e^u < x0 before it stops: I(x, x0) < St
    (for a finite layer this decides it without the root u* of I(x*, x0) = St)."""
    if P[P_FINITE] != 0.0:
        return approach_integral(u, x, P) < st
    return u > P[P_U0] - st


@njit(**JIT_OPTIONS)
def collide(P, v0, log_thr, final_gap):
    """One two-body collision at relative approach speed v0 (m/s); ``log_thr``: the log of the
    glass-transition criterion's threshold (see ``log_threshold``; ignored without it).

    Returns (sep_hat = separating speed / K, agglomerated, u_reb (log rebound gap,
    -inf: no rebound), criterion code, immediate, final gap (m, NaN if not computed),
    phase code, converged, iterations, max iterations of one root).
    """
    thr = math.exp(log_thr) if P[P_HAS_GT] != 0.0 else 0.0
    r = collide_lane(P, v0, log_thr, thr, final_gap)
    return r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9]


@njit(**JIT_OPTIONS)
def collide_lane(P, v0, log_thr, thr, final_gap):
    """``collide`` with the threshold also as ``thr`` = e^log_thr (``thresholds``: a batch with
    one p_gt takes both once); returns ``collide``'s values and the rebound gap (m, NaN: no
    rebound)."""
    K = P[P_K]
    st = v0 / K
    u0 = P[P_U0]
    finite = P[P_FINITE] != 0.0
    xm = P[P_XM]
    iters, worst, conv = 0, 0, True
    # u*, where the approach stops if nothing rebounds it (I(x*, x0) = St): free for an infinite
    # layer, else a root, sought below only where it is needed
    ustar = -math.inf if finite else u0 - st
    # the gap-valued criteria first (no root): the speed-based ones need be sought only above them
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
        iters += it
        worst = max(worst, it)
        conv = conv and cv
    ureb = -math.inf
    code = 0
    immediate = False
    if P[P_HAS_GT] != 0.0:  # gt wins ties: sought down to ufix itself
        uc, imm, it, wt, cv = _first_crossing(KIND[F_PEAK_GT], KIND[F_GT], P, st, ustar, log_thr, thr, ufix)
        iters += it
        worst = max(worst, wt)
        conv = conv and cv
        if uc > ureb:
            ureb, code, immediate = uc, _GT, imm
    if mode == XR_INSTANTANEOUS:  # ties: gt before r before b
        floor = ufix if ufix > ureb else ureb
        uc, imm, it, wt, cv = _first_crossing(KIND[F_PEAK_R], KIND[F_R], P, st, ustar, P[P_LOG_CK], 0.0, floor)
        iters += it
        worst = max(worst, wt)
        conv = conv and cv
        if uc > ureb:
            ureb, code, immediate = uc, _R, imm
    if ufix > ureb:
        ureb, code, immediate = ufix, cfix, ifix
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
    return sep_hat, agglomerated, ureb, code, immediate, fgap, phase, conv, iters, worst, rgap


# ---------------------------------------------------------------------------- batches


@njit(**JIT_OPTIONS)
def _pair_blocks(
    task,
    tasks,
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
    """The lanes of blocks task, task + tasks, task + 2 tasks, ... (``BLOCK`` lanes each)."""
    n = v0.size
    # taken again only where a lane's p_gt differs from the last one's (never with one p_gt for
    # all lanes, stride 0): a pure function of p_gt
    p_last = p_gt[0]
    log_thr, thr = thresholds(P, p_last)
    for b in range(task, (n + BLOCK - 1) // BLOCK, tasks):
        for i in range(b * BLOCK, min((b + 1) * BLOCK, n)):
            p = p_gt[i * p_stride]
            if p_stride != 0 and p != p_last:
                log_thr, thr = thresholds(P, p)
                p_last = p
            sh, agg, ureb, code, imm, fg, ph, cv, it, wt, rgap = collide_lane(P, v0[i], log_thr, thr, final_gap)
            st = v0[i] / P[P_K]
            sep_speed[i] = sh * P[P_K]
            e_w[i] = 0.0 if agg else sh / st
            agglomerated[i] = agg
            rebound_gap[i] = rgap
            criterion[i] = code
            immediate[i] = imm and ureb > -math.inf
            fgap[i] = fg
            phase[i] = ph
            status[i] = _OK if cv else _NOT_CONVERGED
            nfev[i] = it
            worst_root[i] = wt


@njit(**JIT_OPTIONS)
def block_grid(n):
    """Blocks of a parallel loop (the chain kernel's) as a rows x width grid: position t of the
    loop handles block (t % rows) * width + t // rows. The loop's static split hands each thread
    a run of consecutive t, which this transpose spreads over the whole batch (load balance)."""
    nblocks = (n + BLOCK - 1) // BLOCK
    width = int(math.sqrt(nblocks)) + 1
    rows = (nblocks + width - 1) // width
    return rows, width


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
    if n:
        run_tasks(_pair_blocks, batch_tasks(n), P, frozen(v0), frozen(p_gt), stride, bool(final_gap), *out.values())
    return out


__all__ = [
    "BLOCK",
    "NEWTON_MAXITER",
    "NEWTON_TOL",
    "PARALLEL_MIN_LANES",
    "batch_tasks",
    "closed_form_arrays",
    "collide",
    "collide_lane",
    "frozen",
    "pair_parameters",
]
