"""The paper's route for two bodies: time integration of eqs 2-3 with terminal events.

The integrator is a ``scipy.integrate.solve_ivp`` method by name, or ``compiled_dopri5``: the same
Dormand-Prince 5(4) as solve_ivp's RK45, compiled (cradle/solvers/ode/compiled.py).

A ``v = 0`` event never fires (v decays exponentially in time), so agglomeration is declared
when |v| < ``v_threshold`` * v0, and every run has a time limit; a run that stops on the limit
is flagged, not hidden. Each decision is checked at run time against the exact speed-gap
relation (:func:`decision_margin`), and every lane is re-checked against the closed form
(the same equations, solved exactly): a lane whose decision, or whose e_w beyond the
integrator's error band, disagrees with it is flagged ``marginal`` (misclassified or
inaccurate). Tolerances a method cannot honour are refused (:data:`RTOL_FLOOR`, atol at most
rtol); the ones used are recorded in ``diagnostics`` (``rtol``, ``atol``).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.lubrication import elastohydrodynamic_gap_of, glass_transition_gap, layer_integral
from cradle.physics.models import Criteria
from cradle.physics.parameters import Pair
from cradle.solvers.base import CRITERION_CODE, STATUS_CODE, STATUS_NAMES, TwoBodyResult
from cradle.solvers.registry import resolve

_log = logging.getLogger("cradle.ode")


#: Compiled integrators by method name, as "module:function" resolved on first use (numba loads
#: only when one runs): ``collisions(pair, criteria, v0, rtol, atol, v_threshold, t_max) -> dict``.
COMPILED_ODE_METHODS = {"compiled_dopri5": "cradle.solvers.ode.compiled:collisions"}
#: former spellings -> the names of the one method vocabulary (compiled methods named compiled_*)
RENAMED_ODE_METHODS = {"DOPRI5": "compiled_dopri5"}
#: solve_ivp methods, then the compiled ones: always available
ODE_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA", *COMPILED_ODE_METHODS)
#: Integrators of other packages (extra ``peers``), same interface as COMPILED_ODE_METHODS: SUNDIALS
#: CVODE through scikit-sundae, LSODA compiled through numbalsoda (cradle/solvers/ode/peers.py).
PEER_ODE_METHODS = {
    "cvode_bdf": "cradle.solvers.ode.peers:cvode_bdf_collisions",
    "cvode_adams": "cradle.solvers.ode.peers:cvode_adams_collisions",
    "numbalsoda_lsoda": "cradle.solvers.ode.peers:lsoda_compiled_collisions",
}
#: the import name and the distribution of each peer's package
PEER_PACKAGES = {
    "cvode_bdf": ("sksundae", "scikit-sundae"),
    "cvode_adams": ("sksundae", "scikit-sundae"),
    "numbalsoda_lsoda": ("numbalsoda", "numbalsoda"),
}
#: every method name an ODEOptions accepts
ALL_ODE_METHODS = ODE_METHODS + tuple(PEER_ODE_METHODS)


def peer_installed(method: str) -> bool:
    """Whether the package of the peer integrator ``method`` can be imported here."""
    from importlib.util import find_spec

    return find_spec(PEER_PACKAGES[method][0]) is not None


#: The tolerances a method can honour (every method alike: scipy's solve_ivp raises rtol below 100 eps to
#: 100 eps, the compiled DOPRI5 has the same error norm, and below it a step's error estimate is roundoff;
#: an explicit method near the floor on the stiff approach takes ~1e9 evaluations per collision).
RTOL_FLOOR = 100.0 * float(np.finfo(float).eps)
RTOL_MAX = 0.1
ATOL_FLOOR = 1e-300


def compiled_integrator(method: str):
    """The batch integrator ``method`` (a key of COMPILED_ODE_METHODS or PEER_ODE_METHODS)."""
    if method in PEER_ODE_METHODS:
        if not peer_installed(method):
            raise CradleInputError(
                "method",
                f"ODE method {method!r} needs the package {PEER_PACKAGES[method][1]!r}, "
                "which is not installed (pip install 'cradle[peers]')",
            )
        return resolve(PEER_ODE_METHODS[method])
    return resolve(COMPILED_ODE_METHODS[method])


@dataclass(frozen=True)
class ODEOptions:
    """Settings of the ``ode`` solver. Times and speeds are dimensionless:
    time in x0/v0, speed in v0."""

    method: str = "Radau"
    rtol: float = 1e-8
    atol: float | None = None  # default rtol * 1e-6 (gaps reach x_b/x0 ~ 1e-3)
    v_threshold: float = 1e-9  # agglomeration when |v| < v_threshold * v0
    t_max: float = 1e6  # time limit per phase, in x0/v0
    jacobian: bool = True  # pass the analytic Jacobian to implicit methods

    def __post_init__(self) -> None:
        if self.method in RENAMED_ODE_METHODS:
            raise CradleInputError(
                "method",
                f"{self.method!r} is now spelled {RENAMED_ODE_METHODS[self.method]!r} "
                "(compiled methods are named compiled_*; scipy's names mean scipy's)",
            )
        if self.method not in ALL_ODE_METHODS:
            raise CradleInputError(
                "method", f"unknown ODE method {self.method!r}; allowed: {', '.join(ALL_ODE_METHODS)}"
            )
        if self.method in PEER_ODE_METHODS and not peer_installed(self.method):
            raise CradleInputError(
                "method",
                f"ODE method {self.method!r} needs the package "
                f"{PEER_PACKAGES[self.method][1]!r}, which is not installed (pip install 'cradle[peers]')",
            )
        for name in ("rtol", "v_threshold", "t_max") + (("atol",) if self.atol is not None else ()):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise CradleInputError(name, f"must be a finite number, got {value!r}")
        if not isinstance(self.jacobian, bool):
            raise CradleInputError("jacobian", f"must be true or false, got {self.jacobian!r}")
        if not RTOL_FLOOR <= self.rtol <= RTOL_MAX:
            raise CradleInputError(
                "ode.rtol",
                f"must lie in [{RTOL_FLOOR:.3g}, {RTOL_MAX:g}] (100 eps, below which "
                f"{self.method}'s error estimate is roundoff), got {self.rtol!r}",
            )
        if self.atol is not None and not ATOL_FLOOR <= self.atol <= self.rtol:
            raise CradleInputError(
                "ode.atol",
                f"must lie in [{ATOL_FLOOR:g}, rtol = {self.rtol:g}] (the state is "
                f"dimensionless, gap in x0 and speed in v0, both at most 1: an atol above rtol "
                f"overrides the relative tolerance everywhere), got {self.atol!r}",
            )

    @property
    def atol_used(self) -> float:
        """The absolute tolerance the integrator runs with (the default: rtol * 1e-6)."""
        return self.atol if self.atol is not None else self.rtol * 1e-6
        if not 0 < self.v_threshold < 1:
            raise CradleInputError("v_threshold", f"must lie in (0, 1), got {self.v_threshold!r}")
        if not self.t_max > 0:
            raise CradleInputError("t_max", f"must be positive, got {self.t_max!r}")


def _ode_single(pair: Pair, crit: Criteria, v0: float, opt: ODEOptions):
    from scipy.integrate import solve_ivp  # lazy: a heavy import only the ODE route needs

    """One collision by time integration. Returns a dict of scalars."""
    film = pair.film
    x0, xf, xm = film.x0, film.x_f, film.x_max
    K = pair.stokes_velocity
    st = v0 / K
    a = 0.0 if math.isinf(xm) else x0 / xm
    inv_st = 1.0 / st
    atol = opt.atol_used
    mu, rad = pair.viscosity, pair.reduced_radius
    xr_const = elastohydrodynamic_gap_of(crit.xr_coefficient, v0) if crit.xr_mode == "initial" else None

    def crit_gap(X, V):
        """Largest rebound gap of the active criteria, in units of x0, and its code."""
        best, code = -np.inf, 0
        if crit.p_gt is not None:
            g = float(glass_transition_gap(V * v0, mu, rad, xm, crit.p_gt)) / x0
            if g > best:
                best, code = g, CRITERION_CODE["gt"]
        if crit.xr_mode == "initial":
            if xr_const / x0 > best:
                best, code = xr_const / x0, CRITERION_CODE["r"]
        elif crit.xr_mode == "instantaneous":
            g = elastohydrodynamic_gap_of(crit.xr_coefficient, max(V, 0.0) * v0) / x0
            if g > best:
                best, code = g, CRITERION_CODE["r"]
        if crit.x_b is not None and crit.x_b / x0 > best:
            best, code = crit.x_b / x0, CRITERION_CODE["b"]
        return best, code

    def rhs(T, y):
        X, V = y
        return [-V, -inv_st * V * (1.0 - a * X) ** 2 / X]

    def jac(T, y):
        X, V = y
        return [[0.0, -1.0], [inv_st * V * (1.0 - a * X) * (1.0 + a * X) / X**2, -inv_st * (1.0 - a * X) ** 2 / X]]

    def ev_rebound(T, y):
        return y[0] - crit_gap(y[0], y[1])[0]

    ev_rebound.terminal = True
    ev_rebound.direction = -1

    def ev_agg_in(T, y):
        return y[1] - opt.v_threshold

    ev_agg_in.terminal = True
    ev_agg_in.direction = -1

    def ev_sep(T, y):
        return y[0] - xf / x0

    ev_sep.terminal = True
    ev_sep.direction = 1

    def ev_agg_out(T, y):
        return -y[1] - opt.v_threshold

    ev_agg_out.terminal = True
    ev_agg_out.direction = -1

    kw = dict(method=opt.method, rtol=opt.rtol, atol=atol)
    if opt.jacobian and opt.method in ("Radau", "BDF", "LSODA"):
        kw["jac"] = jac
    out = dict(
        v0=v0,
        stokes=st,
        sep=0.0,
        agglomerated=True,
        reb_gap=math.nan,
        criterion=0,
        immediate=False,
        final_gap=math.nan,
        phase=1,
        status=STATUS_CODE["ok"],
        nfev=0,
        message="",
    )
    msgs = []
    X_reb = None
    g0, c0 = crit_gap(1.0, 1.0)
    if c0 and g0 >= 1.0:
        X_reb, V_reb, out["immediate"], out["criterion"] = 1.0, 1.0, True, c0
    else:
        sol = solve_ivp(rhs, (0.0, opt.t_max), [1.0, 1.0], events=[ev_rebound, ev_agg_in], **kw)
        out["nfev"] += sol.nfev
        msgs.append(f"approach: {sol.message}")
        if sol.status == -1:
            out["status"] = STATUS_CODE["solver_failed"]
            out["final_gap"] = sol.y[0, -1] * x0
        elif sol.status == 1 and sol.t_events[0].size:
            X_reb, V_reb = sol.y_events[0][0]
            out["criterion"] = crit_gap(X_reb, V_reb)[1]
        elif sol.status == 1:
            out["final_gap"] = sol.y_events[1][0][0] * x0
        else:
            out["status"] = STATUS_CODE["time_limit"]
            out["final_gap"] = sol.y[0, -1] * x0
    if X_reb is not None:
        out["reb_gap"] = X_reb * x0
        U0 = pair.dry_restitution * V_reb
        if not crit.outbound_resistance:
            out.update(sep=U0 * v0, agglomerated=False, phase=0, final_gap=xf)
        else:
            sol = solve_ivp(rhs, (0.0, opt.t_max), [X_reb, -U0], events=[ev_sep, ev_agg_out], **kw)
            out["nfev"] += sol.nfev
            msgs.append(f"rebound: {sol.message}")
            if sol.status == -1:
                out["status"] = STATUS_CODE["solver_failed"]
                out["phase"] = 2
            elif sol.status == 1 and sol.t_events[0].size:
                out.update(sep=-sol.y_events[0][0][1] * v0, agglomerated=False, phase=0, final_gap=xf)
            elif sol.status == 1:
                out.update(phase=2, final_gap=sol.y_events[1][0][0] * x0)
            else:
                out.update(phase=2, status=STATUS_CODE["time_limit"], final_gap=sol.y[0, -1] * x0)
    out["message"] = "; ".join(msgs)
    return out


def _ode(pair: Pair, crit: Criteria, v0: np.ndarray, options: ODEOptions | None) -> TwoBodyResult:
    opt = options or ODEOptions()
    K = pair.stokes_velocity
    if opt.method in COMPILED_ODE_METHODS or opt.method in PEER_ODE_METHODS:
        atol = opt.atol_used
        out = compiled_integrator(opt.method)(pair, crit, v0, opt.rtol, atol, opt.v_threshold, opt.t_max)
        res = TwoBodyResult(
            v0=v0,
            stokes=v0 / K,
            e_w=np.where(out["agglomerated"], 0.0, out["separating_speed"] / v0),
            **out,
            solver=f"ode:{opt.method}",
            messages=[f"{opt.method}: {STATUS_NAMES[s]}" if s else "" for s in out["status"]],
        )
    else:
        if crit.p_gt is not None and np.ndim(crit.p_gt):
            p_lane = np.broadcast_to(np.asarray(crit.p_gt, dtype=float), v0.shape)
            rows = [_ode_single(pair, replace(crit, p_gt=float(p)), float(v), opt) for v, p in zip(v0, p_lane)]
        else:
            rows = [_ode_single(pair, crit, float(v), opt) for v in v0]
        sep = np.array([r["sep"] for r in rows])
        agg = np.array([r["agglomerated"] for r in rows], bool)
        res = TwoBodyResult(
            v0=v0,
            stokes=v0 / K,
            separating_speed=sep,
            e_w=np.where(agg, 0.0, sep / v0),
            agglomerated=agg,
            rebound_gap=np.array([r["reb_gap"] for r in rows]),
            criterion=np.array([r["criterion"] for r in rows], np.int8),
            immediate=np.array([r["immediate"] for r in rows], bool),
            final_gap=np.array([r["final_gap"] for r in rows]),
            phase=np.array([r["phase"] for r in rows], np.int8),
            status=np.array([r["status"] for r in rows], np.int8),
            nfev=np.array([r["nfev"] for r in rows], np.int64),
            solver=f"ode:{opt.method}",
            messages=[r["message"] for r in rows],
        )
    # A time integrator decides agglomerate/separate with a threshold and a tolerance: flag,
    # without any reference solution, the lanes whose decision lies within that error of the
    # boundary (they may be misclassified; see cradle.analysis.workprecision and README).

    margin = decision_margin(pair, crit, res, opt)
    band = MARGIN_FACTOR * max(opt.rtol, opt.v_threshold)
    near = np.isfinite(margin) & (np.abs(margin) < band)
    # Every lane is re-checked against the closed form, which solves the same equations exactly
    # (microseconds a lane): a lane is marginal where the decision or e_w disagrees with it beyond
    # the band. The margin test alone missed wrong decisions and flagged right ones.
    exact = _closed_form_reference(pair, crit, v0)
    disagrees = (
        (res.status == STATUS_CODE["ok"])
        & (exact.status == STATUS_CODE["ok"])
        & ((res.agglomerated != exact.agglomerated) | ~(np.abs(res.e_w - exact.e_w) <= band))
    )
    marginal = disagrees
    res.diagnostics.update(
        decision_margin=margin,
        near_boundary=near,
        closed_form_e_w=exact.e_w,
        closed_form_disagrees=disagrees,
        marginal=marginal,
        rtol=opt.rtol,
        atol=opt.atol_used,
    )
    for i in np.flatnonzero(marginal):
        msg = (
            f"ode {opt.method} rtol={opt.rtol:g} atol={opt.atol_used:g}: St={res.stokes[i]:.8g} "
            f"{'agglomerated' if res.agglomerated[i] else 'separated'} with e_w={res.e_w[i]:.6g}, the closed form "
            f"{'agglomerated' if exact.agglomerated[i] else 'separated'} with e_w={exact.e_w[i]:.6g} (decision "
            f"margin {margin[i]:.2e} v0, band {band:.1e}): misclassified or inaccurate, flagged"
        )
        res.messages[i] += "; " + msg
        _log.warning(msg)
    return res


def _closed_form_reference(pair: Pair, crit: Criteria, v0: np.ndarray) -> TwoBodyResult:
    """The exact answer to the problem the integrator solved (same pair, criteria and speeds)."""
    return resolve("cradle.solvers.closed_form.solver:solve_closed_form")(pair, crit, v0)


#: A decision margin below MARGIN_FACTOR * max(rtol, v_threshold) is flagged marginal.
#: Measured e_w errors of all six methods stay below ~15 rtol over the study.
MARGIN_FACTOR = 100.0


def decision_margin(pair: Pair, criteria, res: TwoBodyResult, options: ODEOptions) -> np.ndarray:
    """Signed distance of each ODE decision from the agglomerate/separate boundary, in units of v0.

    Separated: e_w (> 0). Agglomerated on the rebound at gap X moving apart at
    v_threshold: the speed it lacked to reach x_f, I(X, x_f)/St - v_threshold
    (the exact speed-gap relation of eq 4's force, physics-notes section 1).
    Agglomerated on the approach: the speed it lacked to reach the nearest
    constant-gap criterion (x_b, x_r of eq 12) below X, or +inf if none.
    NaN where the run ended on the time limit or failed.
    """
    film = pair.film
    st = res.stokes
    vt = options.v_threshold
    out = np.full(st.size, np.nan)
    ok = res.status == STATUS_CODE["ok"]
    sep = ok & ~res.agglomerated
    out[sep] = res.e_w[sep]
    reb = ok & res.agglomerated & (res.phase == 2)
    if np.any(reb):
        X = np.minimum(res.final_gap[reb], film.x_f)
        out[reb] = layer_integral(X, film.x_f, film.x_max) / st[reb] - vt
    app = ok & res.agglomerated & (res.phase == 1)
    if np.any(app):
        X = res.final_gap[app]
        gaps = []
        if criteria.x_b is not None:
            gaps.append(np.full(X.size, criteria.x_b))
        if criteria.xr_mode == "initial":
            gaps.append(elastohydrodynamic_gap_of(criteria.xr_coefficient, res.v0[app]))
        m = np.full(X.size, np.inf)
        for g in gaps:
            below = g < X
            m = np.where(below, np.minimum(m, layer_integral(np.where(below, g, X), X, film.x_max) / st[app] - vt), m)
        out[app] = m
    return out


def solve_ode(
    pair: Pair, criteria: Criteria, v0, options: ODEOptions | None = None, final_gap: bool = True
) -> TwoBodyResult:
    """The ``solve_ivp`` two-body solver (registry entry ``ode``); the final gap comes for free."""
    return _ode(pair, criteria, np.atleast_1d(np.asarray(v0, dtype=float)), options)
