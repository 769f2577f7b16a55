"""Model ``ehd-pv``, three-body: the simultaneous collision of striker 1 with targets 2 and 3, both
films resolved elastohydrodynamically (docs/ehd_pv.md).

Each film f (1-2 and 2-3) is the kd2006 / ehd-pv film of :mod:`cradle.solvers.ehd.collision`: a finite wetted layer
of thickness L_f with its moving meniscus, its own half-space deflection field and mass-conserving
cavitation, and the pressure-viscosity law of the oil. Ball 2 feels both films at once. The
compiled system (:mod:`cradle.solvers.ehd.films`) holds both films and the three ball speeds;
time is in units of L_12/v0, speeds in v0, and film f runs on its own clock factor
lam_f = L_12/L_f.

Films (the current model's reading of eqs 6-8, :func:`cradle.physics.models.build_pairs` with the
bridge): film 1-2 has L = x0 = x_0,1-2 (the striker touches the layer surface at the start);
film 2-3 has L = x_excess,2-3 (the bridge liquid of eq 8 fills the gap out to the meniscus where
the undeformed gap equals x_excess) and starts at rest at the gap x_0,2-3 < L with no pressure.

Zones of a film (as in the two-body model): inside X < 1 - start_depth the film is resolved;
in the thin rim zone 1 - start_depth <= X <= 1 it exerts the rigid finite-layer force of eq 4
while approaching and nothing while separating; beyond X > 1 it is dry. Crossing
X = 1 - start_depth inwards starts the resolved film from the rigid quasi-steady pressure (as
the two-body model starts); crossing it outwards ends it. These crossings are terminal events
of the compiled BDF and the integration restarts after each.

End of the run and outcome, from energy and kinematics (no threshold on a decaying speed
alone): with no suction (cavitation at 0 gauge) the films only dissipate, so twice the kinetic
energy in the centre-of-mass frame plus the stored elastic energy, E, never rises; a pair's
relative speed can never exceed sqrt(M E / (m_i m_j)) afterwards. A film is *free* when it
separates with no force (its pressure fully cavitated or the film outside its layer).
* both free: FS, e_w from the ball speeds;
* 2-3 free, 1-2 bound by energy below e_w_min/2, and ball 2 unable to catch ball 3 with the
  energy left: NC (1-2 agglomerated), e_w,2-3 = v3 - v_cm,12;
* 1-2 free, 2-3 bound below e_w_min/2, ball 1 unable to catch ball 2: RNC, e_w,1-2 = v_cm,23 - v1;
* every pair bound below e_w_min/2 by the total energy: FA.
The checks run at the end of integration chunks (0.25 time units, growing x1.25): a decision is
final (the bounds only tighten), so checking often ends the run soon after the outcome is fixed,
before a bound film's pressure decays towards zero everywhere, where the cavitation
complementarity is degenerate at every node and the implicit steps collapse (checked once per
time unit, such runs exhausted ``max_nfev`` at the end of the run and were lost); a run that reaches
``max_time`` is reported as ``time_limit`` and counted as agglomerated in both pairs (flagged).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.models import build_pairs, get_model
from cradle.physics.piezoviscosity import ViscosityLaw, dimensionless_law
from cradle.solvers.base import STATUS_CODE
from cradle.solvers.ehd import films as kf
from cradle.solvers.ehd.collision import EHDSettings
from cradle.solvers.ehd.deformation import film_operators, pressure_of_reduced
from cradle.solvers.ehd.scales import ehd_epsilon, ehd_pressure_scale
from cradle.solvers.series import ThreeBodyResult, outcome_code


@dataclass(frozen=True)
class ThreeBodyEHDSettings:
    """Numerics of the three-body EHD run (EHD grid, tolerances and thresholds in ``ehd``; the
    grid is stretched harder than the two-body default because the 2-3 film starts at a gap far
    below its layer thickness; times in L_12/v0)."""

    ehd: EHDSettings = field(default_factory=lambda: EHDSettings(grid_stretch=5.0))
    max_time: float = 2000.0
    #: length of the first integration chunk; the end-of-run test runs after every chunk
    first_chunk: float = 0.25
    chunk_growth: float = 1.25

    def __post_init__(self) -> None:
        if not isinstance(self.ehd, EHDSettings):
            raise CradleInputError(
                "ehd", f"must be cradle.solvers.ehd.collision.EHDSettings, got {type(self.ehd).__name__}"
            )
        if self.ehd.layer != "finite":
            raise CradleInputError("ehd.layer", "the three-body model needs the finite wetted layer ('finite')")
        if self.ehd.cavitation_gauge_pressure_Pa != 0.0:
            raise CradleInputError(
                "ehd.cavitation_gauge_pressure_Pa", "the three-body end-of-run test assumes no suction (0 gauge)"
            )
        for name in ("max_time", "first_chunk"):
            if not getattr(self, name) > 0:
                raise CradleInputError(name, f"must be > 0, got {getattr(self, name)!r}")
        if not self.chunk_growth >= 1.0:
            raise CradleInputError("chunk_growth", f"must be >= 1, got {self.chunk_growth!r}")


@dataclass
class ThreeBodyEHDResult:
    """One three-body EHD collision (speeds in v0, SI otherwise)."""

    v0: float
    outcome: str
    e_w12: float
    e_w23: float
    status: str  # ok | time_limit | nfev_limit | solver_failed | lcp_failed | film_collapse
    message: str
    final_speeds: tuple[float, float, float]
    first_rebound_e12: float  # 1-2 separation speed when its film is first found free (nan: never)
    min_gap_m: tuple[float, float]
    peak_pressure_Pa: tuple[float, float]
    n_steps: int
    nfev: int
    wall_time_s: float
    energy: np.ndarray = field(repr=False)  # (T, E/E0) at chunk ends: never rises (test)
    history: dict | None = field(default=None, repr=False)


_BDF_STATUS = {-1: "solver_failed", -2: "nfev_limit", -3: "lcp_failed", -4: "solver_failed"}


def three_body_ehd_collision(
    v0: float,
    masses,
    radii,
    viscosity_Pa_s: float,
    theta_per_Pa: float,
    layers_m,
    gaps_m,
    law: ViscosityLaw | None = None,
    settings: ThreeBodyEHDSettings | None = None,
    keep_history: bool = False,
) -> ThreeBodyEHDResult:
    """Striker (ball 1) at v0 on balls 2 and 3 at rest.

    masses, radii: of balls 1, 2, 3; layers_m: (L_12, L_23) wetted-layer thicknesses; gaps_m: the
    initial gaps (x_0,1-2 = L_12, x_0,2-3 <= L_23). ``law`` None: isoviscous (three-body kd2006).
    """
    s = settings or ThreeBodyEHDSettings()
    es = s.ehd
    t_wall = time.perf_counter()
    m = np.asarray(masses, float)
    a = np.asarray(radii, float)
    L = np.asarray(layers_m, float)
    x0 = np.asarray(gaps_m, float)
    for name, arr, k in (("masses", m, 3), ("radii", a, 3), ("layers_m", L, 2), ("gaps_m", x0, 2)):
        if arr.shape != (k,) or not np.all(np.isfinite(arr) & (arr > 0)):
            raise CradleInputError(name, f"need {k} finite positive values, got {arr!r}")
    if not (v0 > 0 and math.isfinite(v0)):
        raise CradleInputError("velocity", f"must be positive and finite, got {v0!r}")
    if not np.all(x0 <= L):
        raise CradleInputError("gaps_m", f"initial gaps {x0} must not exceed the layers {L}")

    n = int(es.n_radial)
    ops = film_operators(n, float(es.grid_stretch))
    xi, Mnn = ops[0], ops[2]
    at = np.array([a[0] * a[1] / (a[0] + a[1]), a[1] * a[2] / (a[1] + a[2])])  # reduced radii
    mh = m / m[0]  # masses in units of the striker's
    eps = np.array([ehd_epsilon(v0, at[f], viscosity_Pa_s, theta_per_Pa, L[f]) for f in range(2)])
    pscale = np.array([ehd_pressure_scale(v0, at[f], viscosity_Pa_s, L[f]) for f in range(2)])
    visc = [(0, 0.0, 0.0, 0.0) if law is None else dimensionless_law(law, viscosity_Pa_s, pscale[f]) for f in range(2)]
    fpar = np.zeros((2, kf.N_FPAR))
    for f in range(2):
        fpar[f, kf.F_EPS], fpar[f, kf.F_LAM], fpar[f, kf.F_PC] = eps[f], L[0] / L[f], 0.0
        fpar[f, kf.F_VISC : kf.F_VC + 1] = visc[f]
        fpar[f, kf.F_FLOOR] = es.min_gap_floor
    A = np.array([[1.0, -1.0, 0.0], [0.0, 1.0, -1.0]])
    # dV_b/dT = -sum_f C[b, f] int P R dR: film force 2 pi mu v0 a~^2/L_f int P R dR, T in L_12/v0
    kap = 2.0 * math.pi * viscosity_Pa_s * at**2 * L[0] / (m[0] * v0 * L)
    C = np.array([[kap[0] / mh[0], 0.0], [-kap[0] / mh[1], kap[1] / mh[1]], [0.0, -kap[1] / mh[2]]])
    S = kf.make_system(ops, fpar, A, C, mh, True, es.max_nfev)
    modes = kf.modes(S)
    # twice the stored elastic energy of film f / (m1 v0^2) = wel_f * int P W R dR / eps
    wel = 2.0 * math.pi * viscosity_Pa_s * at**2 * eps / (m[0] * v0)
    X_in = 1.0 - es.start_depth

    y = np.zeros(2 * n + 2 + 3)
    y[2 * n + 0] = x0[0] / L[0]
    y[2 * n + 1] = x0[1] / L[1]
    y[2 * n + 2] = 1.0
    for f in range(2):
        modes[f] = 1 if y[2 * n + f] < X_in else 0

    def start_film(f, y):
        """Resolved film f from its rigid quasi-steady (reduced) pressure at the current speed."""
        X = y[2 * n + f]
        V = y[2 * n + 2 + f] - y[2 * n + 3 + f]
        Rw = math.sqrt(2.0 * (1.0 - X))
        H0 = X + 0.5 * Rw**2 * xi**2
        Q0 = 3.0 * max(V, 0.0) * (1.0 / H0[:n] ** 2 - 1.0)
        y[f * n : (f + 1) * n] = Rw * (Mnn @ pressure_of_reduced(Q0, visc[f]))
        kf.cavitation_sets(S)[f, :] = 0

    for f in range(2):
        if modes[f] == 1:
            start_film(f, y)

    def elastic(y):
        """int P W R dR / eps of each resolved film."""
        out = np.zeros(2)
        kin = float((mh * y[2 * n + 2 :] ** 2).sum())
        for f in range(2):
            if modes[f] == 1:
                aux = np.zeros(2)
                aux[f] = 1.0
                out[f] = kf.event_value(S, y, kf.EV_ENERGY, 0, 0.0, aux) - kin
        return out

    def pmax(f, y):
        if modes[f] == 0:
            return 0.0
        return (
            float(kf.event_value(S, y, kf.EV_FREE, f, 0.0, np.zeros(2)))
            if y[2 * n + 2 + f] - y[2 * n + 3 + f] < 0
            else math.inf
        )

    def energy_cm(y, bodies, el):
        V = y[2 * n + 2 :]
        mm = mh[list(bodies)]
        vv = V[list(bodies)]
        M = mm.sum()
        return float((mm * vv**2).sum() - (mm * vv).sum() ** 2 / M + el), M, float((mm * vv).sum() / M)

    T = 0.0
    chunk = s.first_chunk
    hist_parts = []
    energy = []
    n_steps = 0
    status, message = "ok", ""
    first_e12 = math.nan
    outcome = None
    e12 = e23 = 0.0
    E0 = None
    half = 0.5 * es.e_w_min
    while True:
        # events: entry into / exit from the resolved zone, film collapse
        kinds, films, levels, dirs = [], [], [], []
        for f in range(2):
            if modes[f] == 1:
                kinds += [kf.EV_GAP_UP, kf.EV_COLLAPSE]
                films += [f, f]
                levels += [X_in, es.min_gap_floor]
                dirs += [1.0, -1.0]
            else:
                kinds.append(kf.EV_GAP_DOWN)
                films.append(f)
                levels.append(X_in)
                dirs.append(-1.0)
        T_end = min(T + chunk, s.max_time)
        st, T_new, y_new, k, _nj, _nlu, nst, hist, nh = kf.bdf_integrate(
            S,
            T,
            y,
            T_end,
            float(es.rtol),
            float(es.atol),
            np.array(kinds, np.int64),
            np.array(films, np.int64),
            np.array(levels),
            np.array(dirs),
            np.zeros(2),
        )
        n_steps += int(nst)
        hist_parts.append(hist[:nh].copy())
        if st < 0:
            status = _BDF_STATUS[int(st)]
            message = f"compiled BDF stopped ({status}) at T = {T_new:.4g}"
            break
        T, y = float(T_new), y_new.copy()
        if st == 1:
            kind, f = kinds[k], films[k]
            if kind == kf.EV_COLLAPSE:
                status = "film_collapse"
                message = f"film {('1-2', '2-3')[f]} thinner than min_gap_floor at T = {T:.4g}; result not usable"
                break
            if kind == kf.EV_GAP_UP:
                modes[f] = 0
                if f == 0 and not math.isfinite(first_e12):
                    first_e12 = -(y[2 * n + 2] - y[2 * n + 3])
            else:
                modes[f] = 1
                start_film(f, y)
        else:
            chunk *= s.chunk_growth
        # ---- end-of-run test
        el = elastic(y)
        E_all, M_all, _ = energy_cm(y, (0, 1, 2), float((wel * el).sum()))
        if E0 is None:
            E0 = energy_cm(np.concatenate((y[: 2 * n + 2], [1.0, 0.0, 0.0])), (0, 1, 2), 0.0)[0]
        energy.append((T, E_all / E0))
        V = y[2 * n + 2 :]
        Vf = (V[0] - V[1], V[1] - V[2])
        free = [Vf[f] < 0 and (modes[f] == 0 or pmax(f, y) < 1e-8) for f in range(2)]
        if free[0] and not math.isfinite(first_e12):
            first_e12 = -Vf[0]
        if free[0] and free[1]:
            e12, e23 = -Vf[0], -Vf[1]
            outcome = "FS"
        elif free[1]:
            E12, M12, vcm = energy_cm(y, (0, 1), float(wel[0] * el[0]))
            bound = math.sqrt(max(M12 * E12 / (mh[0] * mh[1]), 0.0))
            if bound < half and V[2] > vcm + mh[0] / M12 * bound:
                e12, e23 = 0.0, V[2] - vcm
                outcome = "NC"
        elif free[0]:
            E23, M23, vcm = energy_cm(y, (1, 2), float(wel[1] * el[1]))
            bound = math.sqrt(max(M23 * E23 / (mh[1] * mh[2]), 0.0))
            if bound < half and V[0] < vcm - mh[2] / M23 * bound:
                e12, e23 = vcm - V[0], 0.0
                outcome = "RNC"
        else:
            b12 = math.sqrt(max(M_all * E_all / (mh[0] * mh[1]), 0.0))
            b23 = math.sqrt(max(M_all * E_all / (mh[1] * mh[2]), 0.0))
            if max(b12, b23) < half:
                e12 = e23 = 0.0
                outcome = "FA"
        if outcome is not None:
            break
        if T >= s.max_time:
            status = "time_limit"
            message = f"no final state by max_time = {s.max_time:g} L12/v0 (T = {T:.4g}); counted as FA"
            break
    # pairs separating slower than e_w_min count as agglomerated (as in the two-body model)
    if outcome is not None:
        if 0 < e12 <= es.e_w_min:
            e12 = 0.0
        if 0 < e23 <= es.e_w_min:
            e23 = 0.0
        # FA: both agglomerated; NC: 1-2 agglomerated, 2-3 separated; RNC: the reverse; FS: both separated
        outcome = {(False, False): "FA", (False, True): "NC", (True, False): "RNC", (True, True): "FS"}[
            (e12 > 0, e23 > 0)
        ]
        message = message or f"{outcome} at T = {T:.4g} L12/v0"
    else:
        outcome, e12, e23 = "FA", 0.0, 0.0
    H = np.concatenate(hist_parts) if hist_parts else np.zeros((0, 6 + 2 * kf.N_FILM_MEASURES))
    cols = 1 + 2 + 3
    with np.errstate(invalid="ignore"):
        hmin = tuple(
            float(np.nanmin(H[:, cols + kf.N_FILM_MEASURES * f + 2]) * L[f])
            if np.any(np.isfinite(H[:, cols + kf.N_FILM_MEASURES * f + 2]))
            else math.nan
            for f in range(2)
        )
        pk = tuple(
            float(np.nanmax(H[:, cols + kf.N_FILM_MEASURES * f + 1]) * pscale[f])
            if np.any(np.isfinite(H[:, cols + kf.N_FILM_MEASURES * f + 1]))
            else math.nan
            for f in range(2)
        )
    history = None
    if keep_history:
        history = dict(
            T=H[:, 0],
            X12=H[:, 1],
            X23=H[:, 2],
            V1=H[:, 3],
            V2=H[:, 4],
            V3=H[:, 5],
            force12=H[:, cols],
            force23=H[:, cols + kf.N_FILM_MEASURES],
        )
    ok = status == "ok"
    return ThreeBodyEHDResult(
        v0=float(v0),
        outcome=outcome if ok else "FA",
        e_w12=float(e12) if ok else 0.0,
        e_w23=float(e23) if ok else 0.0,
        status=status,
        message=message,
        final_speeds=tuple(float(v) for v in y[2 * n + 2 :]),
        first_rebound_e12=float(first_e12),
        min_gap_m=hmin,
        peak_pressure_Pa=pk,
        n_steps=n_steps,
        nfev=int(kf.counters(S)[kf.C_NFEV]),
        wall_time_s=time.perf_counter() - t_wall,
        energy=np.array(energy),
        history=history,
    )


def collide_case(
    case, velocities, law: ViscosityLaw | None, settings: ThreeBodyEHDSettings | None = None, x_f23: float | None = None
):
    """Model ehd-pv on a :class:`cradle.physics.parameters.ThreeBodyCase` at striker speeds ``velocities``:
    one :class:`ThreeBodyEHDResult` per speed. Films as the current model reads eqs 6-8."""

    p12, p23 = build_pairs(case, get_model("current"), x_f23=x_f23)
    masses = case.particle_masses
    radii = (case.material.radius,) * 3
    out = []
    for v in np.atleast_1d(np.asarray(velocities, float)):
        out.append(
            three_body_ehd_collision(
                float(v),
                masses,
                radii,
                p12.viscosity,
                p12.theta,
                (p12.film.x_max, p23.film.x_max),
                (p12.film.x0, p23.film.x0),
                law,
                settings,
            )
        )
    return out


def collide_three_body(
    case,
    velocities,
    law: ViscosityLaw | None,
    settings: ThreeBodyEHDSettings | None = None,
    x_f23: float | None = None,
    model_name: str = "ehd-pv",
):
    """:func:`collide_case` as a :class:`cradle.solvers.series.ThreeBodyResult` (the keys of the other
    three-body models); per-collision minimum gaps, peak pressures and steps in ``messages``."""

    v = np.atleast_1d(np.asarray(velocities, float))
    rows = collide_case(case, v, law, settings, x_f23=x_f23)
    p12, _ = build_pairs(case, get_model("current"), x_f23=x_f23)
    code = {"ok": STATUS_CODE["ok"], "time_limit": STATUS_CODE["time_limit"]}
    e12 = np.array([r.e_w12 for r in rows])
    e23 = np.array([r.e_w23 for r in rows])
    return ThreeBodyResult(
        velocity=v,
        stokes=v / p12.stokes_velocity,
        e_w12=e12,
        e_w23=e23,
        outcome=outcome_code(e12 <= 0, e23 <= 0),
        n_collisions=np.zeros(v.size, np.int64),
        capped=np.array([r.status == "time_limit" for r in rows]),
        shortcut=np.zeros(v.size, bool),
        first_criterion_12=np.zeros(v.size, np.int8),
        first_criterion_23=np.zeros(v.size, np.int8),
        final_velocities=np.array([r.final_speeds for r in rows]).reshape(v.size, 3) * v[:, None],
        solver_status=np.array([code.get(r.status, STATUS_CODE["solver_failed"]) for r in rows], np.int8),
        nfev=np.array([r.nfev for r in rows], np.int64),
        n_rebounds_12=np.zeros(v.size, np.int64),
        n_rebounds_23=np.zeros(v.size, np.int64),
        solver="ehd-pv",
        model=model_name,
        messages=[
            f"{r.status}: {r.message}; min gaps {r.min_gap_m[0]:.3g}, {r.min_gap_m[1]:.3g} m; peak "
            f"pressures {r.peak_pressure_Pa[0]:.3g}, {r.peak_pressure_Pa[1]:.3g} Pa; {r.n_steps} steps"
            for r in rows
        ],
    )
