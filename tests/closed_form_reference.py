"""Test oracle: the vectorised numpy closed form, as it was before the compiled kernel
(cradle/solvers/closed_form/kernel.py) replaced it, with the corrected Newton stop test, and
a series driver of its own. Not used by the package; the tests compare every compiled path
with it.

The two-body part is the numpy implementation of physics-notes section 1 (roots in u = ln x
by vectorised safeguarded Newton). The series driver is written apart from the package's
(cradle/solvers/series.py runs arrays of lanes with a mask of lanes still going): it runs one
striker speed at a time, collision by collision, as tests/independent_model.py does, so a slip
in the package's lane bookkeeping (a lane dropped or updated twice, a cap or shortcut applied
to the wrong lanes) cannot hide behind a copy of it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.lubrication import layer_integral_log
from cradle.physics.models import Criteria, Model, criteria_for
from cradle.physics.parameters import Pair
from cradle.solvers.base import CRITERION_CODE, STATUS_CODE, TwoBodyResult
from cradle.solvers.series import ThreeBodyResult, outcome_code

# ---------------------------------------------------------------------------- root finding


def _newton_bracketed(
    fun, lo, hi, decreasing: bool, tol: float = 1e-13, maxiter: int = 200, record=None, settled_tol: float = 1e-16
):
    """Vectorised safeguarded Newton on monotone ``fun`` with a root in [lo, hi].

    ``fun(u, idx)`` returns (f, df/du) at points ``u`` of lanes ``idx``.
    Newton steps that leave the bracket are replaced by bisection, so every
    lane converges. Returns (root, iterations, converged).
    """
    lo = np.array(lo, dtype=float, copy=True)
    hi = np.array(hi, dtype=float, copy=True)
    n = lo.size
    u = 0.5 * (lo + hi)
    converged = np.zeros(n, dtype=bool)
    iters = np.zeros(n, dtype=np.int32)
    prev = np.full(n, np.inf)  # size of each lane's last Newton step (inf: none yet, or a bisection)
    active = np.flatnonzero(hi > lo)
    converged[hi <= lo] = True
    u[hi <= lo] = lo[hi <= lo]
    for _ in range(maxiter):
        if active.size == 0:
            break
        ua = u[active]
        f, df = fun(ua, active)
        iters[active] += 1
        pos = f > 0
        left = pos if decreasing else ~pos  # root lies to the right of ua
        la = np.where(left, ua, lo[active])
        ha = np.where(left, hi[active], ua)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f / df
        un = ua - step
        # Converged Newton steps are accepted before the safeguard: such a step can round onto
        # the bracket end, and bisecting then would cost ~30 needless iterations.
        size = np.abs(step)
        scale = 1.0 + np.abs(ua)
        small = size <= tol * scale
        inside = (un > la) & (un < ha)
        # the step is final too where quadratic convergence predicts a next step
        # (size^3 / previous^2) at rounding level
        pa = prev[active]
        with np.errstate(invalid="ignore", over="ignore"):
            settled = inside & np.isfinite(pa) & (size < 0.1 * pa) & (size**3 <= settled_tol * scale * pa**2)
        bad = ~small & ~inside
        un = np.where(bad, 0.5 * (la + ha), un)
        prev[active] = np.where(bad, np.inf, size)
        lo[active] = la
        hi[active] = ha
        u[active] = un
        done = small | settled | (ha - la <= tol * (1.0 + np.abs(la))) | (f == 0)
        u[active[f == 0]] = ua[f == 0]
        converged[active[done]] = True
        active = active[~done]
    if record is not None:
        record.append(iters.copy())
    return u, iters, converged


# ---------------------------------------------------------------------------- closed form


class _Lanes:
    """Closed-form approach/rebound geometry of one pair for many lanes (St array)."""

    def __init__(self, pair: Pair, stokes: np.ndarray):
        film = pair.film
        self.x0, self.xf, self.xm = film.x0, film.x_f, film.x_max
        self.finite = not math.isinf(self.xm)
        self.u0 = math.log(self.x0)
        self.uf = math.log(self.xf)
        self.st = stokes

    def s(self, u):
        return np.exp(u) / self.xm if self.finite else np.zeros_like(u)

    def I(self, ua, ub):
        return layer_integral_log(ua, ub, self.xm)

    def vhat(self, u, idx):
        """v(x)/K on the approach from x0."""
        return self.st[idx] - self.I(u, self.u0)


def _agglomeration_on_approach(L: _Lanes):
    """u* with I(x*, x0) = St: where the approach stops if nothing rebounds it."""
    st = L.st
    if not L.finite:
        return L.u0 - st, np.zeros(st.size, np.int32), np.ones(st.size, bool)
    lo = L.u0 - st - 2.0 * L.x0 / L.xm
    hi = L.u0 - st

    def fun(u, idx):
        s = L.s(u)
        return L.I(u, L.u0) - st[idx], -((1.0 - s) ** 2)

    return _newton(fun, lo, hi, decreasing=True)


def _unimodal_first_crossing(L: _Lanes, ustar, phi, peak, ufloor):
    """First crossing from above of {phi(u) >= 0}, phi unimodal in u on (u*, u0], sought only at
    or above ``ufloor`` (a gap at which another criterion already holds; -inf: none).

    ``peak(u, idx)`` -> (D, dD/du), D decreasing in u with sign(phi') = sign(D).
    Returns (u_c or NaN, immediate bool, iterations, converged).
    """
    n = L.st.size
    all_idx = np.arange(n)
    u0 = np.full(n, L.u0)
    f0, _ = phi(u0, all_idx)
    d0, _ = peak(u0, all_idx)
    iters = np.zeros(n, np.int32)
    conv = np.ones(n, bool)
    uc = np.full(n, np.nan)
    immediate = f0 >= 0
    uc[immediate] = L.u0
    # lanes whose crossing, if any, lies below u0 and above the floor: phi must rise below u0
    # (D(u0) < 0) and the floor must lie below u0
    open_ = ~immediate & (d0 < 0) & (ufloor < L.u0)
    floored = open_ & (ufloor > ustar)
    ulo = np.where(floored, ufloor, ustar)
    dlo, _ = peak(ulo, all_idx)
    flo, _ = phi(ulo, all_idx)
    # a floor above the peak: phi is monotone on [floor, u0], its value at the floor decides
    above = floored & (dlo < 0)
    need_peak = np.flatnonzero(open_ & ~above)
    lower = np.full(n, np.nan)
    lower[above & (flo >= 0)] = ulo[above & (flo >= 0)]
    if need_peak.size:
        up, it, cv = _newton(lambda u, i: peak(u, need_peak[i]), ulo[need_peak], u0[need_peak], decreasing=True)
        iters[need_peak] += it
        conv[need_peak] &= cv
        fp, _ = phi(up, need_peak)
        lower[need_peak[fp >= 0]] = up[fp >= 0]
    cross = np.flatnonzero(np.isfinite(lower))
    if cross.size:
        ur, it, cv = _newton(lambda u, i: phi(u, cross[i]), lower[cross], u0[cross], decreasing=True)
        uc[cross] = ur
        iters[cross] += it
        conv[cross] &= cv
    return uc, immediate, iters, conv


def _closed_form(pair: Pair, crit: Criteria, v0: np.ndarray, final_gap: bool = True) -> TwoBodyResult:
    K = pair.stokes_velocity
    st = v0 / K
    n = st.size
    L = _Lanes(pair, st)
    ustar, iters, conv = _agglomeration_on_approach(L)
    iters = iters.copy()

    candidates = []  # (code, u_c, immediate)

    def const_gap(xc):
        uc_ = np.full(n, np.nan)
        lx = np.log(xc)
        imm = lx >= L.u0
        # the approach reaches x_c if I(x_c, x0) < St (this decides it without u*)
        with np.errstate(invalid="ignore"):
            reach = ~imm & ((L.I(np.minimum(lx, L.u0), L.u0) < st) if L.finite else (lx > ustar))
        uc_[imm] = L.u0
        uc_[reach] = lx[reach] if np.ndim(lx) else lx
        return uc_, imm

    # the gap-valued criteria (x_r of eq 12, x_b) need no root: a speed-based criterion is sought
    # only at or above the largest of them (gt wins ties, then r, then b)
    fixed = []
    if crit.xr_mode == "initial":
        fixed.append((CRITERION_CODE["r"],) + const_gap((crit.xr_coefficient * v0) ** 0.4))
    if crit.x_b is not None:
        fixed.append((CRITERION_CODE["b"],) + const_gap(np.full(n, crit.x_b)))
    ufix = np.full(n, -np.inf)
    for _, uc, _ in fixed:
        ufix = np.maximum(ufix, np.nan_to_num(uc, nan=-np.inf))
    # u* is sought only where no gap-valued criterion is reached: it bounds the search for a
    # speed-based one (a reached gap criterion is its floor instead) and is the final gap of an
    # agglomeration on the approach
    if L.finite:
        speed_based = crit.p_gt is not None or crit.xr_mode == "instantaneous"
        need_stop = (ufix == -np.inf) & (speed_based or final_gap)
        iters = np.where(need_stop, iters, 0).astype(np.int32)
        conv = np.where(need_stop, conv, True)

    if crit.p_gt is not None:
        mu, a = pair.viscosity, pair.reduced_radius
        # p_gt may be a scalar or one value per lane (regime maps over p_gt in one call).
        log_thr = np.broadcast_to(np.log(np.asarray(crit.gt_threshold) / (3.0 * mu * a * K)), (n,))

        def phi_gt(u, idx):
            s = L.s(u)
            vh = L.vhat(u, idx)
            with np.errstate(divide="ignore", invalid="ignore"):
                f = np.log(vh) - 2.0 * u + np.log1p(-(s**2)) - log_thr[idx]
                df = ((1.0 - s) ** 3 * (1.0 + s) - 2.0 * vh) / (vh * (1.0 - s**2))
            return np.where(vh > 0, f, -np.inf), df

        def peak_gt(u, idx):
            s = L.s(u)
            vh = L.vhat(u, idx)
            return (1.0 - s) ** 3 * (1.0 + s) - 2.0 * vh, -((1.0 - s) ** 2) * (2.0 + 2.0 * s + 4.0 * s**2)

        uc, imm, it, cv = _unimodal_first_crossing(L, ustar, phi_gt, peak_gt, ufix)
        iters += it
        conv &= cv
        candidates.append((CRITERION_CODE["gt"], uc, imm))

    if crit.xr_mode == "instantaneous":
        log_cK = math.log(crit.xr_coefficient * K)

        def phi_r(u, idx):
            vh = L.vhat(u, idx)
            s = L.s(u)
            with np.errstate(divide="ignore", invalid="ignore"):
                f = np.log(vh) + log_cK - 2.5 * u
                df = ((1.0 - s) ** 2 - 2.5 * vh) / vh
            return np.where(vh > 0, f, -np.inf), df

        def peak_r(u, idx):
            s = L.s(u)
            vh = L.vhat(u, idx)
            return (1.0 - s) ** 2 - 2.5 * vh, -2.0 * s * (1.0 - s) - 2.5 * (1.0 - s) ** 2

        floor = ufix.copy()
        for _, u_, _ in candidates:
            floor = np.maximum(floor, np.nan_to_num(u_, nan=-np.inf))
        uc, imm, it, cv = _unimodal_first_crossing(L, ustar, phi_r, peak_r, floor)
        iters += it
        conv &= cv
        candidates.append((CRITERION_CODE["r"], uc, imm))
    elif crit.xr_mode not in ("none", "initial"):
        raise CradleInputError("xr_mode", f"unknown x_r mode {crit.xr_mode!r}; allowed: none, initial, instantaneous")

    # Rebound starts at the largest gap at which any criterion holds (ties: gt, r, b).
    candidates += fixed
    ureb = np.full(n, -np.inf)
    code = np.zeros(n, np.int8)
    immediate = np.zeros(n, bool)
    for c, uc, imm in candidates:
        better = np.nan_to_num(uc, nan=-np.inf) > ureb
        ureb = np.where(better, uc, ureb)
        code = np.where(better, c, code).astype(np.int8)
        immediate = np.where(better, imm, immediate)
    rebounds = np.isfinite(ureb)

    e_d = pair.dry_restitution
    sep_hat = np.zeros(n)
    agglomerated = np.ones(n, bool)
    phase = np.ones(n, np.int8)  # approach, until shown otherwise
    fgap = np.full(n, np.nan)
    if final_gap:
        fgap = np.exp(ustar)
    r = np.flatnonzero(rebounds)
    if r.size:
        vreb = np.where(immediate[r], st[r], st[r] - L.I(ureb[r], L.u0))
        u0hat = e_d * vreb
        if crit.outbound_resistance:
            uf_hat = u0hat - L.I(ureb[r], L.uf)
        else:
            uf_hat = u0hat
        ok = uf_hat > 0
        sep_hat[r[ok]] = uf_hat[ok]
        agglomerated[r[ok]] = False
        phase[r[ok]] = 0
        phase[r[~ok]] = 2
        fgap[r[ok]] = L.xf
        if final_gap and np.any(~ok):
            ra = r[~ok]
            target = u0hat[~ok]

            def g(u, idx):
                s = L.s(u)
                return L.I(ureb[ra[idx]], u) - target[idx], (1.0 - s) ** 2

            ug, it, cv = _newton(g, ureb[ra], np.full(ra.size, L.uf), decreasing=False)
            fgap[ra] = np.exp(ug)
            iters[ra] += it
            conv[ra] &= cv
    status = np.where(conv, STATUS_CODE["ok"], STATUS_CODE["not_converged"]).astype(np.int8)
    return TwoBodyResult(
        v0=v0,
        stokes=st,
        separating_speed=sep_hat * K,
        e_w=np.where(agglomerated, 0.0, sep_hat / st),
        agglomerated=agglomerated,
        rebound_gap=np.where(rebounds, np.where(immediate, L.x0, np.exp(ureb)), np.nan),
        criterion=code,
        immediate=immediate & rebounds,
        final_gap=fgap,
        phase=phase,
        status=status,
        nfev=iters,
        solver="closed_form",
    )


#: per-root iteration arrays (one per root-finding call) of the last closed_form call
ROOT_ITERATIONS: list[np.ndarray] = []


def _newton(fun, lo, hi, decreasing, **kw):
    return _newton_bracketed(fun, lo, hi, decreasing, record=ROOT_ITERATIONS, **kw)


def closed_form(pair: Pair, crit: Criteria, v0, final_gap: bool = True) -> TwoBodyResult:
    """Reference two-body closed form; ROOT_ITERATIONS holds each root's per-lane iterations."""
    ROOT_ITERATIONS.clear()
    return _closed_form(pair, crit, np.atleast_1d(np.asarray(v0, dtype=float)), final_gap=final_gap)


def _post_collision(vi, vj, mi, mj, u):
    """Velocities after a pair collision with separating speed u (momentum conserved)."""
    vcm = (mi * vi + mj * vj) / (mi + mj)
    return vcm - u * mj / (mi + mj), vcm + u * mi / (mi + mj)


def _lane_criteria(crit: Criteria, lane: int | None) -> Criteria:
    """The criteria of one lane (a per-lane p_gt picked out; a scalar one kept)."""
    if lane is None or crit.p_gt is None:
        return crit
    return replace(crit, p_gt=crit.p_gt[lane : lane + 1])


def _series_lane(pairs, crits, v0: float, m: np.ndarray, lane, max_collisions: int, cascade_shortcut: bool) -> dict:
    """One striker speed through the series model, collision by collision (physics-notes
    section 3; the loop of tests/independent_model.py): pair 1-2, then 2-3, then whichever pair
    still approaches, each collision the two-body closed form at the pair's relative speed;
    momentum is conserved, and a pair is agglomerated when its last collision agglomerated.

    Cascade shortcut (``cascade_shortcut``): when the other pair is agglomerated and this pair
    approaches no faster than at its own last agglomerating collision, while the share of its
    speed the other pair would see is no more than the other's last agglomerating speed, every
    further collision agglomerates: the three move at the common velocity."""
    v = [float(v0), 0.0, 0.0]
    agg = [False, False]
    last_agg_speed = [-math.inf, -math.inf]
    first_criterion = [-1, -1]
    rebounds = [0, 0]
    out = dict(n_collisions=0, status=0, nfev=0, capped=False, shortcut=False)
    k = 0  # 0: pair 1-2 collides next, 1: pair 2-3
    while v[k] - v[k + 1] > 0:
        i, j = k, k + 1
        rel = v[i] - v[j]
        if cascade_shortcut and agg[1 - k]:
            share = (m[i] if k == 0 else m[j]) / (m[i] + m[j])
            if rel <= last_agg_speed[k] and share * rel <= last_agg_speed[1 - k]:
                common = float(np.asarray(v) @ m) / m.sum()
                v = [common, common, common]
                agg = [True, True]
                out["shortcut"] = True
                break
        if out["n_collisions"] >= max_collisions:
            out["capped"] = True
            break
        res = closed_form(pairs[k], _lane_criteria(crits[k], lane), np.array([rel]), final_gap=False)
        v[i], v[j] = _post_collision(v[i], v[j], m[i], m[j], float(res.separating_speed[0]))
        agg[k] = bool(res.agglomerated[0])
        last_agg_speed[k] = rel if agg[k] else -math.inf
        if first_criterion[k] < 0:
            first_criterion[k] = int(res.criterion[0])
        rebounds[k] += bool(np.isfinite(res.rebound_gap[0]))
        out["n_collisions"] += 1
        out["status"] = max(out["status"], int(res.status[0]))
        out["nfev"] += int(res.nfev[0])
        k = 1 - k
    return dict(out, velocities=v, agglomerated=agg, first_criterion=first_criterion, rebounds=rebounds)


def series(
    pair12: Pair,
    pair23: Pair,
    model: Model,
    velocities,
    p_gt=P_GT_DEFAULT,
    masses: tuple[float, float, float] | None = None,
    max_collisions: int = 500,
    cascade_shortcut: bool = True,
) -> ThreeBodyResult:
    """Run the series model on given pairs for an array of striker speeds (m/s), one lane at a
    time (:func:`_series_lane`; written apart from the package's lane-array driver).

    ``p_gt`` (Pa) is a scalar or an array broadcastable to ``velocities`` (one per lane).
    """
    v0 = np.atleast_1d(np.asarray(velocities, dtype=float))
    if v0.size and not (np.all(np.isfinite(v0)) and np.all(v0 > 0)):
        bad = v0[~(np.isfinite(v0) & (v0 > 0))][0]
        raise CradleInputError("velocity", f"impact velocities must be positive and finite, got {bad!r} m/s")
    if int(max_collisions) < 2:
        raise CradleInputError("max_collisions", f"must be >= 2, got {max_collisions!r}")
    if masses is None:
        masses = (pair12.mass1, pair12.mass2, pair23.mass2)
    m = np.asarray(masses, dtype=float)
    per_lane = np.ndim(p_gt) > 0
    if per_lane:
        p_gt = np.broadcast_to(np.asarray(p_gt, dtype=float), v0.shape)
    crits = (criteria_for(pair12, model, p_gt), criteria_for(pair23, model, p_gt))
    lanes = [
        _series_lane((pair12, pair23), crits, x, m, i if per_lane else None, int(max_collisions), cascade_shortcut)
        for i, x in enumerate(v0)
    ]
    vel = np.array([r["velocities"] for r in lanes], dtype=float).reshape(v0.size, 3)
    agg = np.array([r["agglomerated"] for r in lanes], dtype=bool).reshape(v0.size, 2)
    first = np.array([r["first_criterion"] for r in lanes], dtype=np.int8).reshape(v0.size, 2)
    reb = np.array([r["rebounds"] for r in lanes], dtype=np.int32).reshape(v0.size, 2)
    e12 = (vel[:, 1] - vel[:, 0]) / v0
    e23 = (vel[:, 2] - vel[:, 1]) / v0
    # An agglomerated pair moves as one: its e_w is 0 by definition (section 3.3).
    e12 = np.where(agg[:, 0], 0.0, e12)
    e23 = np.where(agg[:, 1], 0.0, e23)
    return ThreeBodyResult(
        velocity=v0,
        stokes=v0 / pair12.stokes_velocity,
        e_w12=e12,
        e_w23=e23,
        outcome=outcome_code(agg[:, 0], agg[:, 1]),
        n_collisions=np.array([r["n_collisions"] for r in lanes], dtype=np.int32),
        capped=np.array([r["capped"] for r in lanes], dtype=bool),
        shortcut=np.array([r["shortcut"] for r in lanes], dtype=bool),
        first_criterion_12=np.maximum(first[:, 0], 0).astype(np.int8),
        first_criterion_23=np.maximum(first[:, 1], 0).astype(np.int8),
        final_velocities=vel,
        solver_status=np.array([r["status"] for r in lanes], dtype=np.int8),
        nfev=np.array([r["nfev"] for r in lanes], dtype=np.int64),
        n_rebounds_12=reb[:, 0],
        n_rebounds_23=reb[:, 1],
        solver="closed_form",
        model=model.name,
    )
