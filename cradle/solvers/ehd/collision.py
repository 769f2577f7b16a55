"""# The formal EHD two-body solver (`cradle.solvers.ehd.collision`, model `kd2006`)

Head-on collision of two elastic spheres through a thin viscous film, with the lubrication flow
and the elastic deformation fully coupled. This is the "formal" coupling of the paper's Table 1,
the Kantak & Davis (2006) theory, which builds on Davis, Serayssol & Hinch (1986, DSH). KD's
own paper was not available to check against. Every factor below was derived here and checked
against a limit that a test covers.
Entry point: `ehd_collision(v0, reduced_mass_kg, reduced_radius_m, viscosity_Pa_s, theta_per_Pa,
x0_m, settings=EHDSettings(...)) -> EHDResult`. All inputs and outputs are in SI units.

The equations with every factor, the modelling assumptions (cavitation, finite wetted layer,
initial state, end of a collision, failures), the numerics (grid, deformation quadrature,
scaled state, compiled BDF), the convergence study with Richardson estimates and the cost are
in docs/ehd.md. The semi-discrete system is compiled in :mod:`cradle.solvers.ehd.films`; this
module builds it, picks the integrator and turns the run into an :class:`EHDResult`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.integrate import solve_ivp

from cradle.solvers.ehd import films as kf
from cradle.solvers.ehd.deformation import film_operators, pressure_of_reduced
from cradle.solvers.ehd.scales import ehd_epsilon, ehd_pressure_scale, ehd_stokes, rigid_layer_integral

__all__ = ["EHDSettings", "EHDResult", "ehd_collision", "collide_with_law"]


# --------------------------------------------------------------------------------------------
# settings and result
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class EHDSettings:
    """Numerical and modelling settings of the EHD solver (dimensionless unless named _Pa/_m).

    n_radial
        Number of radial cells between the axis and the outer boundary (the unknown pressures sit
        on the n_radial nodes xi_0 = 0 .. xi_{n-1}; node xi_n = 1 is the Dirichlet boundary).
    domain_radius
        Outer radius in units of sqrt(a x0), used only for ``layer="immersed"``. For the default
        ``layer="finite"`` the outer radius is physical, the meniscus radius sqrt(2 (1 - X)) at
        which the undeformed gap equals the layer thickness x0, and this value is ignored.
    rtol, atol
        Tolerances handed to ``scipy.integrate.solve_ivp``. atol applies to the scaled state
        (Z = elastic deflection / (eps x0), X = gap / x0, V = speed / v0).
    method
        ``compiled_bdf`` (the default): the compiled port of scipy's BDF
        (:func:`cradle.solvers.ehd.films.bdf_integrate`); or a ``solve_ivp`` method by scipy's
        name (``BDF`` is scipy's own). Implicit ones (BDF, Radau, LSODA) get the analytic
        Jacobian; explicit ones (RK45, ...) are accepted for comparison and are expected to hit
        ``max_nfev``. BDF is the default: on this problem it needs about a third of Radau's
        right-hand-side evaluations for the same e_w (agreement to 1e-6 measured).
    cavitation_gauge_pressure_Pa
        The film cannot hold a gauge pressure below this (0: no suction at all, Kantak & Davis'
        "no outbound resistance"). Negative values allow that much tension before cavitating.
    max_time
        Integration limit in units of x0/v0 (measured from the first touch of the layer).
        Reaching it without leaving the layer gives status "time_limit" (pair counted as
        agglomerated, e_w = 0).
    layer
        "finite" (default, Kantak & Davis): wetted layer of thickness x0, p = 0 at the meniscus
        r_w(t) where x + r_w^2/(2a) = x0; the domain moves with r_w (coordinate xi = r/r_w).
        "immersed" (Davis, Serayssol & Hinch 1986): fixed domain R <= domain_radius, p = 0 there,
        the collision starting at X = 1 with the rigid pressure of that truncated domain.
    grid_stretch
        beta of the radial grid xi_j = sinh(beta j/n)/sinh(beta): nodes concentrated near the
        axis (the spacing grows by cosh(beta) from the axis to the rim). 0 gives a uniform grid.
    start_depth
        ``layer="finite"`` only: the first start_depth x0 of penetration (X from 1 to
        1 - start_depth) is done in closed form with the rigid finite-layer force (eq. 4; the
        deflection there is < 1e-6 x0) because the meniscus radius is zero at X = 1. The pair
        is counted as separated when X climbs back to 1 - start_depth.
    e_w_min
        Rebound speeds (/v0) below this are reported as agglomeration (e_w = 0) with the raw
        value kept in ``EHDResult.e_w_raw``. With no suction (cavitation at 0 gauge) the
        half-space spring always pushes the pair apart eventually, at a vanishing speed for
        low St; this threshold (and max_time) is what turns that into "agglomerated".
    max_nfev
        Right-hand-side evaluations allowed before the run is stopped with status "nfev_limit".
    analytic_jacobian
        Hand the analytic Jacobian to implicit methods (False: solve_ivp finite differences).
    min_gap_floor
        Stop with status "film_collapse" if the film thickness anywhere falls below this
        (in units of x0): the smooth-surface theory never touches, so this flags a numerical
        failure or a state beyond the model (roughness, glass transition are not in kd2006).
    keep_history
        Attach the accepted-step history (dimensionless T, X, V, force, peak P, min H, max
        deflection) to ``EHDResult.history``.
    """

    n_radial: int = 48
    domain_radius: float = 8.0
    rtol: float = 1e-6
    atol: float = 1e-8
    method: str = "compiled_bdf"
    cavitation_gauge_pressure_Pa: float = 0.0
    max_time: float = 400.0
    layer: str = "finite"
    grid_stretch: float = 3.0
    start_depth: float = 0.01
    e_w_min: float = 1e-3
    max_nfev: int = 200_000
    analytic_jacobian: bool = True
    min_gap_floor: float = 1e-7
    keep_history: bool = False

    @property
    def radial_cells(self) -> int:
        """Cells of the radial grid (the grid-refinement studies vary it)."""
        return int(self.n_radial)

    def with_radial_cells(self, n: int) -> EHDSettings:
        """These settings on a radial grid of ``n`` cells."""
        return replace(self, n_radial=int(n))

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> None:
            raise ValueError(f"EHDSettings.{name} = {getattr(self, name)!r}: {why}")

        if int(self.n_radial) != self.n_radial or self.n_radial < 4:
            bad("n_radial", "must be an integer >= 4")
        if not self.domain_radius > 0:
            bad("domain_radius", "must be > 0")
        if not self.rtol > 0:
            bad("rtol", "must be > 0")
        if not self.atol > 0:
            bad("atol", "must be > 0")
        if not self.max_time > 0:
            bad("max_time", "must be > 0")
        if self.layer not in ("finite", "immersed"):
            bad("layer", "must be 'finite' or 'immersed'")
        if not self.grid_stretch >= 0:
            bad("grid_stretch", "must be >= 0")
        if not 0 < self.start_depth < 0.5:
            bad("start_depth", "must be in (0, 0.5)")
        if not self.e_w_min >= 0:
            bad("e_w_min", "must be >= 0")
        if self.max_nfev < 10:
            bad("max_nfev", "must be >= 10")
        if not self.cavitation_gauge_pressure_Pa <= 0:
            bad("cavitation_gauge_pressure_Pa", "must be <= 0 (a gauge pressure the film can hold)")
        if not self.min_gap_floor > 0:
            bad("min_gap_floor", "must be > 0")
        if self.method in RENAMED_METHODS:
            bad(
                "method",
                f"is now spelled {RENAMED_METHODS[self.method]!r} (scipy's names mean scipy's "
                "integrators; the compiled BDF is 'compiled_bdf')",
            )
        if self.method not in EHD_METHODS:
            bad("method", f"must be one of {', '.join(EHD_METHODS)}")


@dataclass(frozen=True)
class EHDResult:
    """Outcome of one EHD collision (SI units unless stated)."""

    v0: float  #: initial approach speed [m/s]
    stokes: float  #: St = m v0 / (6 pi mu a^2)
    epsilon: float  #: eps = 4 theta mu v0 a^1.5 / x0^2.5
    e_w: float  #: separating relative speed / v0 (0 when agglomerated or not converged)
    agglomerated: bool
    min_gap_m: float  #: smallest film thickness anywhere, over the accepted steps
    #: largest gauge pressure at any node over the accepted steps: a grid diagnostic, not a
    #: physical result, where the film freezes (a one-cell spike on the axis that grows with the
    #: grid); use mean_contact_pressure_Pa
    peak_pressure_Pa: float
    max_deformation_m: float  #: largest sum of the two surface deflections
    status: str  #: ok | time_limit | nfev_limit | solver_failed | film_collapse | lcp_failed | film_solidified
    message: str
    nfev: int  #: right-hand-side evaluations (incl. those inside the Jacobian)
    njev: int
    n_steps: int
    wall_time_s: float
    e_w_raw: float = float("nan")  #: rebound speed / v0 before the e_w_min threshold
    t_contact: float = float("nan")  #: dimensionless time (x0/v0) at which the approach stopped
    x_turn_m: float = float("nan")  #: rigid-body gap x at the turning point (can be < 0)
    n_radial: int = 0
    method: str = ""
    history: dict | None = field(default=None, repr=False, compare=False)
    #: quantities that converge under grid refinement (NaN when the film carried no force):
    peak_force_N: float = float("nan")  #: largest film force 2 pi int p r dr over the accepted steps
    #: largest mean pressure over the contact, F / (pi a_c^2), a_c^2 = (5/2) int p r^3 dr / int p r dr
    mean_contact_pressure_Pa: float = float("nan")
    central_gap_m: float = float("nan")  #: smallest film thickness on the axis over the accepted steps
    #: largest radius out to which the viscosity exceeds 1000 mu0 (0: never; kd2006: always 0)
    frozen_radius_m: float = float("nan")

    @property
    def ok(self) -> bool:
        return self.status == "ok"


# --------------------------------------------------------------------------------------------
# the semi-discrete system (compiled kernels in cradle.solvers.ehd.films)
# --------------------------------------------------------------------------------------------


#: the integrator run compiled (cradle.solvers.ehd.films.bdf_integrate); the others go through solve_ivp
COMPILED_METHOD = "compiled_bdf"
#: solve_ivp methods accepted, by scipy's names (``BDF`` is scipy's BDF on the same compiled system)
SOLVE_IVP_METHODS = ("BDF", "Radau", "LSODA", "RK45", "RK23", "DOP853")
#: former spellings -> the names of the one method vocabulary (compiled methods named compiled_*)
RENAMED_METHODS = {"scipy_BDF": "BDF"}
#: every method EHDSettings accepts
EHD_METHODS = (COMPILED_METHOD, *SOLVE_IVP_METHODS)
_P_FREE = 1e-8  # dimensionless pressure below which the film is taken to be unloaded


class _NfevLimit(Exception):
    pass


class _LCPFailure(Exception):
    pass


class FilmSystem:
    """Method of lines on xi in [0, 1]; state y = (Z_0..Z_{n-1}, X, V).

    Z = (Phi - H0)/eps, Phi the liquid content of the gap per unit area (= film thickness where
    the film is full), H0 = X + R^2/2 the undeformed gap. Where the film is full, Z is the
    elastic deflection W/eps = Rw (M P); where it has cavitated, P = Pc and Z < Rw (M P).
    This scaling keeps P = (Rw M)^-1 Z well conditioned for any eps (no cancellation in
    Phi - H0), and the error control acts on the deflection itself.

    The physics lives once, in the compiled kernels (:mod:`cradle.solvers.ehd.films`); this
    class packs the parameters and offers the right-hand side, Jacobian and diagnostics to
    Python callers (solve_ivp methods, tests). ``viscosity`` = (code, a, b, c) is the
    dimensionless pressure-viscosity law of :func:`cradle.solvers.ehd.films.reduced_pressure`
    (isoviscous for kd2006).
    """

    def __init__(self, St: float, eps: float, Pc: float, settings: EHDSettings, viscosity=(0, 0.0, 0.0, 0.0)):
        self.kf = kf
        self.St, self.eps, self.Pc, self.s = St, eps, Pc, settings
        self.n = n = int(settings.n_radial)
        ops = film_operators(n, float(settings.grid_stretch))
        (self.xi, self.M, self.Mnn, self.Minv, self.dxi, self.xif, self.area, self.qw) = ops
        self.xin = self.xi[:n]
        self.finite = settings.layer == "finite"
        fpar = np.zeros((1, kf.N_FPAR))
        fpar[0, kf.F_EPS], fpar[0, kf.F_LAM], fpar[0, kf.F_PC] = eps, 1.0, Pc
        fpar[0, kf.F_RDOM] = settings.domain_radius
        code, va, vb, vc = viscosity
        fpar[0, kf.F_VISC], fpar[0, kf.F_VA], fpar[0, kf.F_VB], fpar[0, kf.F_VC] = code, va, vb, vc
        fpar[0, kf.F_FLOOR] = settings.min_gap_floor
        self.sys = kf.make_system(ops, fpar, [[1.0]], [[1.0 / (3.0 * St)]], [1.0], self.finite, settings.max_nfev)
        self.max_nfev = settings.max_nfev
        self._cav0 = np.zeros((1, n), np.uint8)

    @property
    def nfev(self) -> int:
        return int(self.kf.counters(self.sys)[self.kf.C_NFEV])

    def rw(self, X: float) -> float:
        if self.finite:
            return math.sqrt(max(2.0 * (1.0 - X), 1e-300))
        return float(self.s.domain_radius)

    def H0(self, X: float, Rw: float) -> np.ndarray:
        return X + 0.5 * Rw**2 * self.xi**2  # n+1 nodes incl. the boundary

    def _parts(self, y: np.ndarray):
        """(Rw, P, Wd, H) at state y; raises _LCPFailure."""
        ok, X, Rw, P, Wd, H = self.kf.film_state(self.sys, 0, np.ascontiguousarray(y, float), False, self._cav0[0])
        if not ok:
            raise _LCPFailure("cavitation complementarity solve did not converge")
        return Rw, P, Wd, H

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        if self.nfev >= self.max_nfev:
            raise _NfevLimit(f"more than max_nfev = {self.max_nfev} right-hand-side evaluations")
        dy = np.empty(self.n + 2)
        if not self.kf.rhs_into(self.sys, np.ascontiguousarray(y, float), dy, False, self._cav0):
            if self.kf.counters(self.sys)[self.kf.C_LCP_FAIL]:
                raise _LCPFailure("cavitation complementarity solve did not converge")
        return dy

    def jac(self, t: float, y: np.ndarray) -> np.ndarray:
        J = np.empty((self.n + 2, self.n + 2))
        if (
            not self.kf.jac_into(self.sys, np.ascontiguousarray(y, float), J)
            and self.kf.counters(self.sys)[self.kf.C_LCP_FAIL]
        ):
            raise _LCPFailure("cavitation complementarity solve did not converge")
        return J

    def energy_bound(self, y: np.ndarray) -> float:
        """V^2 + (eps/(3 St)) int P W R dR: (3 St/2) x this is the kinetic + elastic energy."""
        return float(
            self.kf.event_value(
                self.sys, np.ascontiguousarray(y, float), self.kf.EV_SPENT2, 0, 0.0, np.array([self.St])
            )
        )

    def events(self, X_exit: float, e_w_min: float, nocav_suction: bool):
        """(kind, film, level, direction) of the four terminal events: leaving the layer, film
        collapse, free separation with the film cavitated, spent energy (the last two only
        without suction)."""
        kf = self.kf
        off = -1
        kinds = np.array(
            [
                kf.EV_GAP_UP,
                kf.EV_COLLAPSE,
                kf.EV_FREE if nocav_suction else off,
                kf.EV_SPENT2 if nocav_suction else off,
            ],
            np.int64,
        )
        levels = np.array([X_exit, self.s.min_gap_floor, _P_FREE, (0.5 * e_w_min) ** 2])
        dirs = np.array([1.0, -1.0, -1.0, -1.0])
        return kinds, np.zeros(4, np.int64), levels, dirs, np.array([self.St])


# --------------------------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------------------------


def _nan_result(v0, St, eps, status, message, t0, settings, **kw) -> EHDResult:
    return EHDResult(
        v0=v0,
        stokes=St,
        epsilon=eps,
        e_w=0.0,
        agglomerated=True,
        min_gap_m=float("nan"),
        peak_pressure_Pa=float("nan"),
        max_deformation_m=float("nan"),
        status=status,
        message=message,
        nfev=kw.get("nfev", 0),
        njev=kw.get("njev", 0),
        n_steps=0,
        wall_time_s=time.perf_counter() - t0,
        n_radial=settings.n_radial,
        method=settings.method,
    )


_BDF_STATUS = {
    -1: ("solver_failed", "step size fell below the floating-point resolution"),
    -2: ("nfev_limit", "more than max_nfev right-hand-side evaluations"),
    -3: ("lcp_failed", "cavitation complementarity solve did not converge"),
    -4: ("solver_failed", "non-finite state"),
}


_NO_HISTORY = np.zeros((0, 3 + kf.N_FILM_MEASURES))


def _integrate(sysm: FilmSystem, y0: np.ndarray, T_end: float, s: EHDSettings, ev):
    """Run the chosen integrator to the first terminal event.

    Returns (status, message, T, y, event index or -1, history rows (T, X, V and the film's
    measures of ``ehd_films.film_measures``), njev, n_steps).
    """
    kinds, films, levels, dirs, aux = ev
    if s.method == COMPILED_METHOD:
        st, T, y, k, njev, _nlu, nsteps, hist, nh = kf.bdf_integrate(
            sysm.sys,
            0.0,
            np.ascontiguousarray(y0, float),
            float(T_end),
            float(s.rtol),
            float(s.atol),
            kinds,
            films,
            levels,
            dirs,
            aux,
        )
        hist = hist[:nh]
        if st < 0:
            status, why = _BDF_STATUS[int(st)]
            return status, f"{s.method}: {why} at T = {T:.4g}", T, y, -1, hist, int(njev), int(nsteps)
        return "ok", "", T, y, int(k) if st == 1 else -1, hist, int(njev), int(nsteps)

    def make(k):
        def fn(t, y):
            try:
                return float(
                    kf.event_value(sysm.sys, np.ascontiguousarray(y, float), kinds[k], films[k], levels[k], aux)
                )
            except Exception:  # noqa: BLE001 (an event must never abort the run)
                return 1.0

        fn.terminal, fn.direction = True, float(dirs[k])
        return fn

    method = s.method
    kw = {}
    if method in ("Radau", "BDF", "LSODA") and s.analytic_jacobian:
        kw["jac"] = sysm.jac
    try:
        sol = solve_ivp(
            sysm.rhs,
            (0.0, T_end),
            y0,
            method=method,
            rtol=s.rtol,
            atol=s.atol,
            events=[make(k) for k in range(len(kinds))],
            **kw,
        )
    except _NfevLimit as exc:
        return "nfev_limit", f"{s.method}: {exc}", math.nan, y0, -1, _NO_HISTORY, 0, 0
    except _LCPFailure as exc:
        return "lcp_failed", str(exc), math.nan, y0, -1, _NO_HISTORY, 0, 0
    except (FloatingPointError, np.linalg.LinAlgError, ValueError) as exc:
        return "solver_failed", f"{type(exc).__name__}: {exc}", math.nan, y0, -1, _NO_HISTORY, 0, 0
    n = sysm.n
    rows = []
    m = np.empty(kf.N_FILM_MEASURES)
    for k in range(sol.t.size):  # the compiled integrator's measures, one implementation
        kf.film_measures(sysm.sys, 0, np.ascontiguousarray(sol.y[:, k], float), m)
        rows.append((sol.t[k], sol.y[n, k], sol.y[n + 1, k], *m))
    hist = np.array(rows)
    if sol.status == -1:
        return (
            "solver_failed",
            f"{s.method}: {sol.message}",
            sol.t[-1],
            sol.y[:, -1],
            -1,
            hist,
            sol.njev,
            sol.t.size - 1,
        )
    k_ev = -1
    for k in range(len(kinds)):
        if sol.t_events[k].size:
            k_ev = k
    return "ok", "", sol.t[-1], sol.y[:, -1], k_ev, hist, int(sol.njev), int(sol.t.size - 1)


def ehd_collision(
    v0: float,
    reduced_mass_kg: float,
    reduced_radius_m: float,
    viscosity_Pa_s: float,
    theta_per_Pa: float,
    x0_m: float,
    settings: EHDSettings | None = None,
) -> EHDResult:
    """Head-on collision of two elastic spheres through a viscous film (model kd2006).

    v0 initial approach speed [m/s]; reduced mass m1 m2/(m1+m2); reduced radius a1 a2/(a1+a2);
    theta = (1-nu1^2)/(pi E1) + (1-nu2^2)/(pi E2); x0 the layer thickness = initial gap.
    Returns an :class:`EHDResult`; numerical trouble is reported in ``status``/``message``
    (e_w is then 0 and must not be used).
    """
    return collide_with_law(v0, reduced_mass_kg, reduced_radius_m, viscosity_Pa_s, theta_per_Pa, x0_m, settings)


def collide_with_law(
    v0, reduced_mass_kg, reduced_radius_m, viscosity_Pa_s, theta_per_Pa, x0_m, settings, viscosity_law=None
) -> EHDResult:
    """ehd_collision with an optional pressure-viscosity law: a callable of the pressure scale
    [Pa] returning the dimensionless (code, a, b, c) of :func:`cradle.solvers.ehd.films.reduced_pressure`."""
    s = settings or EHDSettings()
    t0 = time.perf_counter()
    for name, val in (
        ("v0", v0),
        ("reduced_mass_kg", reduced_mass_kg),
        ("reduced_radius_m", reduced_radius_m),
        ("viscosity_Pa_s", viscosity_Pa_s),
        ("theta_per_Pa", theta_per_Pa),
        ("x0_m", x0_m),
    ):
        if not (isinstance(val, (int, float, np.floating)) and math.isfinite(val) and val > 0):
            raise ValueError(f"ehd_collision: {name} = {val!r} must be a finite number > 0")
    St = ehd_stokes(v0, reduced_mass_kg, reduced_radius_m, viscosity_Pa_s)
    eps = ehd_epsilon(v0, reduced_radius_m, viscosity_Pa_s, theta_per_Pa, x0_m)
    pscale = ehd_pressure_scale(v0, reduced_radius_m, viscosity_Pa_s, x0_m)
    Pc = s.cavitation_gauge_pressure_Pa / pscale
    visc = (0, 0.0, 0.0, 0.0) if viscosity_law is None else viscosity_law(pscale)
    sysm = FilmSystem(St, eps, Pc, s, visc)
    n = sysm.n

    # ---- initial state ------------------------------------------------------------------
    if s.layer == "finite":
        X_s = 1.0 - s.start_depth
        V_s = 1.0 - rigid_layer_integral(X_s) / St  # closed-form rigid phase, eq. 4
        T_s = s.start_depth  # time of the rigid phase to O(start_depth^4/St)
        if V_s <= 0:
            return _nan_result(v0, St, eps, "ok", "stopped in the rigid entry phase", t0, s)
        Rw = sysm.rw(X_s)
        H0 = sysm.H0(X_s, Rw)
        Q0 = 3.0 * V_s * (1.0 / H0[:n] ** 2 - 1.0)  # eq. 5, zero at the meniscus
    else:
        X_s, V_s, T_s = 1.0, 1.0, 0.0
        Rw = sysm.rw(X_s)
        H0 = sysm.H0(X_s, Rw)
        Q0 = 3.0 * V_s * (1.0 / H0[:n] ** 2 - 1.0 / H0[n] ** 2)
    # the rigid quasi-steady solution fixes the reduced pressure Q; P = Q^-1 (isoviscous: P = Q)
    try:
        P0 = pressure_of_reduced(Q0, visc)
    except ValueError as exc:
        # the rigid entry pressure needs a reduced pressure no finite pressure gives (Barus: Q < 1/alpha):
        # the film would be solid before the resolved phase starts, outside the model
        return _nan_result(v0, St, eps, "film_solidified", f"rigid entry phase: {exc}", t0, s)
    Z0 = Rw * (sysm.Mnn @ P0)
    y0 = np.concatenate((Z0, [X_s, V_s]))
    nocav_suction = s.cavitation_gauge_pressure_Pa == 0.0
    ev = sysm.events(X_s, s.e_w_min, nocav_suction)
    status, message, T_end, y_end, k_ev, hist, njev, nsteps = _integrate(sysm, y0, s.max_time - T_s, s, ev)
    if status != "ok":
        return _nan_result(v0, St, eps, status, message, t0, s, nfev=sysm.nfev, njev=njev)

    # ---- diagnostics over the accepted steps -----------------------------------------
    Tk, Xk, Vk = hist[:, 0], hist[:, 1], hist[:, 2]
    with np.errstate(invalid="ignore"):
        hmin, pmax, wmax = np.nanmin(hist[:, 5]), np.nanmax(hist[:, 4]), np.nanmax(hist[:, 6])
    conv = _converged_measures(hist, pscale, reduced_radius_m, x0_m)
    history = None
    if s.keep_history:
        history = dict(
            T=Tk + T_s,
            X=Xk.copy(),
            V=Vk.copy(),
            force=hist[:, 3].copy(),
            p_max=hist[:, 4].copy(),
            h_min=hist[:, 5].copy(),
            w_max=hist[:, 6].copy(),
            energy_bound=Vk**2 + eps / (3.0 * St) * hist[:, 7],
            h_axis=hist[:, 8].copy(),
            frozen_radius=hist[:, 9].copy(),
            pressure_moment3=hist[:, 10].copy(),
        )
    turn = np.nonzero(Vk <= 0)[0]
    if turn.size:
        t_contact = float(T_s + Tk[turn[0]])
        x_turn = float(Xk[turn[0]] * x0_m)
    else:
        t_contact, x_turn = float("nan"), float("nan")
    e_raw = float("nan")
    agg = True
    if not np.all(np.isfinite(y_end)):
        status, message = "solver_failed", f"{s.method}: non-finite state at T = {T_end + T_s:.4g}"
    elif k_ev == 1:
        status = "film_collapse"
        message = (
            f"film thinner than min_gap_floor = {s.min_gap_floor:g} x0 at T = {T_end + T_s:.4g}; result not usable"
        )
    elif k_ev == 3:
        e_raw = math.sqrt(max(sysm.energy_bound(y_end), 0.0))
        agg, status = True, "ok"
        message = (
            f"approach stalled at X = {y_end[n]:.4g} (T = {T_end + T_s:.4g}) with "
            f"kinetic + elastic energy bounding the rebound speed by {e_raw:.3g} v0 "
            f"< e_w_min/2 = {0.5 * s.e_w_min:g}: agglomerated"
        )
    elif k_ev in (0, 2):
        e_raw = float(-y_end[n + 1])
        agg = not (e_raw > s.e_w_min)
        status = "ok"
        how = "left the layer" if k_ev == 0 else "film fully cavitated, separating freely"
        message = f"{how} at T = {T_end + T_s:.4g} with speed {e_raw:.6g} v0" + (
            f" (< e_w_min = {s.e_w_min:g}: agglomerated)" if agg else ""
        )
    else:
        status = "time_limit"
        e_raw = float(-y_end[n + 1])
        message = (
            f"still in the layer at max_time = {s.max_time:g} x0/v0 (X = {y_end[n]:.4g}, "
            f"V = {y_end[n + 1]:.3g}); counted as agglomerated"
        )
    e_w = 0.0 if (agg or status != "ok") else e_raw
    return EHDResult(
        v0=float(v0),
        stokes=St,
        epsilon=eps,
        e_w=e_w,
        agglomerated=bool(agg or status != "ok"),
        min_gap_m=float(hmin * x0_m),
        peak_pressure_Pa=float(pmax * pscale),
        max_deformation_m=float(wmax * x0_m),
        status=status,
        message=message,
        nfev=int(sysm.nfev),
        njev=int(njev),
        n_steps=int(nsteps),
        wall_time_s=time.perf_counter() - t0,
        e_w_raw=e_raw,
        t_contact=t_contact,
        x_turn_m=x_turn,
        n_radial=n,
        method=s.method,
        history=history,
        **conv,
    )


def _converged_measures(hist: np.ndarray, pscale: float, reduced_radius_m: float, x0_m: float) -> dict:
    """The film quantities that converge under grid refinement (integrals and level crossings of
    the pressure field, unlike its axis-cell peak), each the extreme over the accepted steps (at an
    extreme the sampling of the steps errs only to second order in the step): the largest film
    force, the largest mean pressure over the contact, the smallest film thickness on the axis
    and the largest frozen-film radius. Radii scale with sqrt(a x0), the force with
    2 pi p_scale a x0 (F = 2 pi int p r dr)."""
    force = hist[:, 3]
    if not np.any(np.isfinite(force)) or not np.nanmax(force) > 0:
        return {}
    rscale = math.sqrt(reduced_radius_m * x0_m)
    fscale = 2.0 * math.pi * pscale * rscale**2
    with np.errstate(invalid="ignore", divide="ignore"):
        a2 = np.where(force > 0, 2.5 * hist[:, 10] / force, np.nan)  # contact_radius_squared, per step
        # F / (pi a_c^2) = 2 pi p_scale rscale^2 F~ / (pi a2 rscale^2): 2 F~ / a2 in units of p_scale
        mean = np.where(a2 > 0, 2.0 * force / a2, np.nan)
    frozen, axis = hist[:, 9], hist[:, 8]
    return dict(
        peak_force_N=fscale * float(np.nanmax(force)),
        mean_contact_pressure_Pa=pscale * float(np.nanmax(mean)) if np.any(np.isfinite(mean)) else math.nan,
        central_gap_m=float(np.nanmin(axis)) * x0_m if np.any(np.isfinite(axis)) else math.nan,
        frozen_radius_m=float(np.nanmax(frozen)) * rscale if np.any(np.isfinite(frozen)) else math.nan,
    )


def contact_radius_squared(first_moment: float, third_moment: float) -> float:
    """a_c^2 = (5/2) int p r^3 dr / int p r dr: the radius of the pressurised contact from two
    moments of the pressure, exact (a_c = a) for Hertz's p = p0 sqrt(1 - r^2/a^2) and defined
    for any profile, so it converges where the profile does (a one-cell spike barely moves it)."""
    if not first_moment > 0:
        return math.nan
    return 2.5 * third_moment / first_moment
