"""Beyond the paper: the simultaneous three-body lubrication model.

The paper treats a three-body collision as a series of two-body collisions and
names the simultaneous treatment as its first needed refinement, "particularly
important for wet collisions since lubrication forces act simultaneously on
both sides of the middle ball". This module integrates that treatment.

Model
-----
A chain of balls 0..n (n films; the three-body case has balls 1, 2, 3 and the
films 1-2 and 2-3). State: every gap x_k and every relative approach speed
w_k = v_k - v_{k+1} (> 0 approaching). The striker starts at v0, the targets
at rest, every gap at its x0. Every film exerts the lubrication force of eq 4
at once,

    F_k = 6 pi mu a~_k^2 w_k / x_k (1 - x_k/x_max,k)^2   for x_k < x_f,k, else 0,

which pushes ball k back and ball k+1 forward, so
dw/dt = -M F with the tridiagonal inverse-mass matrix M (M_kk = 1/m_k +
1/m_{k+1}, M_k,k+1 = M_k+1,k = -1/m_{k+1}). The centre-of-mass velocity is
fixed, so momentum is conserved exactly by construction; the ball velocities
are rebuilt from the w_k and the momentum. For the Table 2 cases x_f = x_max,
so the force vanishes smoothly where the film ends.

Each film has its own rebound criteria, the ones of the current model
(:func:`cradle.physics.models.criteria_for`): rebound when, while approaching,
x_k <= max(x_gt(w_k), x_r, x_b), with x_gt of eq 11
(:func:`cradle.physics.lubrication.glass_transition_gap`) at the instantaneous
relative speed, and x_r of eq 12 at the pair's relative speed at the start of
its approach. In the simultaneous model an approach need not start with a
jump: the middle ball is accelerated smoothly by the other film, so the speed
"at the start" of the 2-3 approach is 0 and the literal reading switches x_r
off. We therefore use the largest relative approach speed reached since this
film's approach began (a running maximum, reset by a rebound or when w_k falls
to 0). For an approach that starts impulsively -- the two-body problem, the
series model, an approach started by a rebound in the other film -- that is
exactly eq 12's initial relative speed. A rebound reverses the pair's
relative velocity times e_d and conserves the pair's momentum; an impulse
on the middle ball changes the other film's w instantly, and if that film then
meets its own criterion while approaching it rebounds at once (sequential
impulses, resolved until no film does).

End of a run and outcome
------------------------
A film is *separated* when it is wider than x_f with the pair moving apart
(w_k <= 0): it then exerts no force. A film is *decayed* (agglomerated) when
it is inside its film with |w_k| <= ``agglomeration_threshold`` * v0 (or held
in sustained contact, below). The run ends when every film is separated or
decayed at the same time. That end is final up to O(threshold): no external
force acts, the films only dissipate, so the relative kinetic energy -- of
order threshold^2 -- never grows again, and a separated film can only be
re-entered if the other film pushes the middle ball back, which a decayed film
cannot do by more than O(threshold). Outcome: FA (both agglomerated), NC (1-2
only), RNC (2-3 only), FS (neither); e_w,1-2 = (v2 - v1)/v0 and e_w,2-3 =
(v3 - v2)/v0 (eqs 9-10), zero for an agglomerated pair. The outcome converges
as the threshold goes to 0 (tests and :func:`cradle.analysis.simultaneous.threshold_scan`).

Inelastic collapse
------------------
When the middle ball is pushed into a film by the other film, that film can
rebound, be driven back, rebound again at a smaller speed, and so on: a Zeno
sequence of infinitely many rebounds in finite time, which stalls an
event-driven integrator. A rebound whose incoming speed is below
``zeno_threshold`` * v0 is therefore not resolved: the pair's relative
velocity is set to zero (pair momentum conserved; energy lost, of order
threshold^2) and the film enters *sustained contact*: it is held at that gap,
w_k = 0, and transmits the compressive force N_k that keeps it closed (the
constraint dw_C/dt = 0 gives M_CC N_C = -(M F)_C). It releases when N_k would
become tensile (a terminal event on N_k = 0) or when an impulse from the other
film moves it. The outcome converges as the threshold goes to 0
(:func:`cradle.analysis.simultaneous.threshold_scan`). A run that reaches ``max_events`` (or
``t_max``) stops there and is flagged (``capped`` / ``solver_status``), never
silently.

Numerics
--------
Between events the system is a smooth ODE in the scaled variables
U_k = ln(x_k / x_0,1-2) (the gaps span 1 um to 1.5 mm), W_k = w_k / v0, time
in x_0,1-2 / v0. It is stiff: the relaxation rate of film k is
K_k x0/(x_k v0) = x0/(St_k x_k), up to ~1e3 near x_b, while a collision takes
O(1) to O(10) time units and a slow outbound phase much longer. An implicit
method with an analytic Jacobian is therefore used. The default,
``compiled_radau``, is Radau IIA (L-stable, 5th order, collocation dense output)
compiled with numba, step for step scipy's ``Radau``
(:mod:`cradle.solvers.simultaneous.integrator`); the film equations and event
functions (:mod:`~cradle.solvers.simultaneous.equations`) and the event logic
above (:mod:`~cradle.solvers.simultaneous.events`) are compiled too, so a whole run
costs no interpreter time per step. scipy's ``Radau``, ``BDF``, ``LSODA`` (and
the explicit ``RK45``, ``DOP853``, for the work-precision chart) are options
of the same equations and events, integrating each segment with ``solve_ivp``.
Every rebound criterion, every running-maximum update, every contact release
and the end of the run is a terminal event; the integrator is restarted after
each. A criterion that depends on the instantaneous speed (x_gt) can hold only
briefly near its onset, inside one step: its pressure peak is located within
each step and a crossing before it is found there, so the first criterion
agrees with the closed form at onset.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.constants import P_ATM, P_GT_DEFAULT
from cradle.physics.models import Criteria, Model, build_pairs, criteria_for, get_model
from cradle.physics.parameters import Pair, ThreeBodyCase
from cradle.solvers.base import TwoBodyResult
from cradle.solvers.series import ThreeBodyResult, outcome_code
from cradle.solvers.simultaneous import equations as SQ
from cradle.solvers.simultaneous import events as SE
from cradle.solvers.simultaneous import integrator as SI
from cradle.solvers.simultaneous import lane as SL

SOLVER_NAME = "simultaneous"
#: Integrators of the simultaneous model: the compiled Radau IIA of
#: cradle.solvers.simultaneous.integrator, and scipy's solve_ivp methods (same compiled equations and events).
COMPILED_METHODS = ("compiled_radau",)
SCIPY_METHODS = ("Radau", "BDF", "LSODA", "RK45", "DOP853")
SIM_METHODS = COMPILED_METHODS + SCIPY_METHODS


@dataclass(frozen=True)
class SimultaneousOptions:
    """Settings of the simultaneous integrator (speeds in v0, times in x_0,1-2 / v0)."""

    method: str = "compiled_radau"  # compiled, the cheapest at equal accuracy (work-precision chart)
    rtol: float = 1e-8
    atol: float | None = None  # default rtol * 1e-3 on U = ln(x/x0) and W = w/v0
    agglomeration_threshold: float = 1e-6  # a film is decayed when |w| <= this * v0 inside it
    zeno_threshold: float = 1e-4  # a rebound slower than this * v0 becomes sustained contact
    t_max: float = 1e7  # time limit of a run, in x_0,1-2 / v0
    max_events: int = 5000  # terminal events (rebounds, contacts, releases, updates) per run
    jacobian: bool = True  # pass the analytic Jacobian to solve_ivp's implicit methods (compiled: always)
    max_steps: int = 1_000_000  # steps of the compiled integrator per segment (between two events)

    def __post_init__(self) -> None:
        if self.method not in SIM_METHODS:
            raise CradleInputError("method", f"unknown method {self.method!r}; allowed: {', '.join(SIM_METHODS)}")
        if not 0 < self.rtol < 1:
            raise CradleInputError("rtol", f"must lie in (0, 1), got {self.rtol!r}")
        if self.atol is not None and not self.atol > 0:
            raise CradleInputError("atol", f"must be positive, got {self.atol!r}")
        if not 0 < self.agglomeration_threshold < 1:
            raise CradleInputError(
                "agglomeration_threshold", f"must lie in (0, 1) (units of v0), got {self.agglomeration_threshold!r}"
            )
        if not 0 <= self.zeno_threshold < 1:
            raise CradleInputError("zeno_threshold", f"must lie in [0, 1) (units of v0), got {self.zeno_threshold!r}")
        if not self.t_max > 0:
            raise CradleInputError("t_max", f"must be positive, got {self.t_max!r}")
        if int(self.max_events) < 1:
            raise CradleInputError("max_events", f"must be >= 1, got {self.max_events!r}")
        if int(self.max_steps) < 1:
            raise CradleInputError("max_steps", f"must be >= 1, got {self.max_steps!r}")


# ------------------------------------------------------------------------------------ the chain


class _Chain:
    """Balls 0..n joined by n films; constants in SI and in the scaled units."""

    def __init__(self, pairs: list[Pair], crits: list[Criteria], masses):
        self.pairs = pairs
        self.crits = crits
        self.n = len(pairs)
        self.m = np.asarray(masses, dtype=float)
        if self.m.size != self.n + 1:
            raise CradleInputError("masses", f"need {self.n + 1} masses for {self.n} films, got {self.m.size}")
        self.L = pairs[0].film.x0  # length unit
        mh = self.m / self.m[0]  # masses in units of the striker's
        self.mh = mh
        M = np.zeros((self.n, self.n))
        for k in range(self.n):
            M[k, k] = 1.0 / mh[k] + 1.0 / mh[k + 1]
            if k + 1 < self.n:
                M[k, k + 1] = M[k + 1, k] = -1.0 / mh[k + 1]
        self.M = M  # inverse-mass matrix in units of 1/m_striker
        self.Minv = np.linalg.inv(M)
        # 6 pi mu a~^2 / m_striker (m/s): divided by v0 it is the scaled film coefficient.
        self.c0 = np.array([6.0 * math.pi * p.viscosity * p.reduced_radius**2 / self.m[0] for p in pairs])
        self.Xf = np.array([p.film.x_f for p in pairs]) / self.L
        self.Xm = np.array([p.film.x_max for p in pairs]) / self.L
        self.X0 = np.array([p.film.x0 for p in pairs]) / self.L
        self.e_d = np.array([p.dry_restitution for p in pairs])
        self.outbound = np.array([c.outbound_resistance for c in crits])


def _matrices(chain: _Chain, contact: np.ndarray):
    """Effective mass matrix E (dW/dtau = -E f) and G (contact forces n_C = -G f) for a contact set."""
    E, G, F, C = SQ.contact_matrices(chain.M, np.asarray(contact, bool))
    return E, ((G, F) if C.size else None), C


@dataclass
class _Lanes:
    """Outcomes of a set of runs, one row per striker speed (scaled speeds, SI gaps)."""

    W: np.ndarray  # (lanes, n) final w_k / v0
    X: np.ndarray  # (lanes, n) final gaps, m
    agglomerated: np.ndarray  # (lanes, n)
    n_reb: np.ndarray  # (lanes, n) int64
    n_contact: np.ndarray  # (lanes, n) int64
    first_crit: np.ndarray  # (lanes, n) int8
    first_reb_gap: np.ndarray  # (lanes, n) m, NaN: no rebound
    status: np.ndarray  # (lanes,) int64
    capped: np.ndarray  # (lanes,) bool
    nfev: np.ndarray  # (lanes,) int64
    n_events: np.ndarray  # (lanes,) int64
    t_end: np.ndarray  # (lanes,) x_0,1-2 / v0
    energy_rise: np.ndarray  # (lanes,) largest KE rise / initial KE
    min_gap: np.ndarray  # (lanes, n) m
    messages: list[str]  # per lane ("" when nothing to report)
    cpu: np.ndarray  # (lanes,) CPU s


def _film_tables(chain: _Chain, v0: np.ndarray, p_lane: np.ndarray | None) -> np.ndarray:
    """The film table of every lane, (lanes, n, N_COLS) (scaled units, see
    cradle.solvers.simultaneous.equations); ``p_lane``: p_gt per lane, None for each film's own."""
    L = chain.L
    n_lanes = v0.size
    gt_on = [cr.p_gt is not None for cr in chain.crits]
    base = SQ.film_table(
        np.zeros(chain.n),
        chain.Xf,
        chain.Xm,
        chain.outbound,
        [0.0 if on else None for on in gt_on],
        [c.xr_mode for c in chain.crits],
        np.zeros(chain.n),
        [None if c.x_b is None else c.x_b / L for c in chain.crits],
    )
    tables = np.empty((n_lanes, chain.n, SQ.N_COLS))
    tables[:] = base
    for k, (pr, cr) in enumerate(zip(chain.pairs, chain.crits)):
        tables[:, k, SQ.COL_C] = chain.c0[k] / v0
        if gt_on[k]:
            # eq 11 in the scaled variables: X_gt^2 = A W X_max^2 / (X_max^2 + A W)
            pg = p_lane if p_lane is not None else float(cr.p_gt)
            tables[:, k, SQ.COL_GT_A] = 3.0 * pr.viscosity * pr.reduced_radius * v0 / ((pg - P_ATM) * L * L)
        tables[:, k, SQ.COL_XR_B] = cr.xr_coefficient * v0 / L**2.5
    return tables


def _lanes(chain: _Chain, v0: np.ndarray, p_gt, opt: SimultaneousOptions) -> _Lanes:
    """Runs of the simultaneous model at striker speeds ``v0`` (m/s); ``p_gt``: None (each film's
    own criteria), a scalar (the same) or one value per lane.

    Every lane's state is a row of one array per quantity, set up and read back for all lanes at
    once. The event logic (:func:`cradle.solvers.simultaneous.events.resolve`,
    ``segment_setup``, ``segment_end``) and the film equations are compiled and shared by both
    engines: ``compiled_radau`` runs a whole lane in compiled code
    (:func:`~cradle.solvers.simultaneous.lane.run_lane`, one call per lane, timed); a scipy
    method runs the same steps with ``solve_ivp`` integrating each segment. ``cpu``: each lane's
    CPU seconds, its own call plus an equal share of the set-up and read-back of all lanes.
    """
    t_start = time.process_time()
    n, L = chain.n, chain.L
    n_lanes = v0.size
    p_lane = np.broadcast_to(np.asarray(p_gt, dtype=float), v0.shape) if np.ndim(p_gt) else None
    films = _film_tables(chain, v0, p_lane)
    eps = opt.agglomeration_threshold
    atol = opt.atol if opt.atol is not None else opt.rtol * 1e-3
    y0 = np.concatenate((np.log(chain.X0), np.zeros(n)))
    y0[n] = 1.0  # the striker approaches at v0, the targets rest
    ke0 = float(SQ.relative_energy(y0[n:], chain.Minv))  # units m_striker v0^2
    Y = np.empty((n_lanes, 2 * n))
    Y[:] = y0
    Wmax = np.empty((n_lanes, n))
    Wmax[:] = np.maximum(y0[n:], 0.0)
    contact = np.zeros((n_lanes, n), bool)
    n_reb = np.zeros((n_lanes, n), np.int64)
    n_contact = np.zeros((n_lanes, n), np.int64)
    first_crit = np.zeros((n_lanes, n), np.int64)
    first_gap = np.full((n_lanes, n), np.nan)
    ist = np.zeros((n_lanes, SE.N_ISTATE), np.int64)
    fst = np.zeros((n_lanes, SE.N_FSTATE))
    # trajectory diagnostics kept by the integrator: [largest energy rise, lowest energy, min gaps]
    stats = np.empty((n_lanes, 2 + n))
    stats[:] = np.concatenate(([0.0, ke0], np.exp(y0[:n])))
    msgs: list[list[str]] = [[] for _ in range(n_lanes)]
    cpu = np.empty(n_lanes)
    M, Minv, mh, e_d = chain.M, chain.Minv, chain.mh, chain.e_d
    compiled = opt.method in COMPILED_METHODS
    run_lane, clock = SL.run_lane, time.process_time
    rtol, zeno, max_events, t_max, max_steps = (
        opt.rtol,
        opt.zeno_threshold,
        int(opt.max_events),
        opt.t_max,
        int(opt.max_steps),
    )
    t_lanes = clock()
    for i in range(n_lanes):
        t0 = clock()
        if compiled:
            run_lane(
                Y[i],
                films[i],
                M,
                Minv,
                mh,
                e_d,
                Wmax[i],
                contact[i],
                n_reb[i],
                n_contact[i],
                first_crit[i],
                first_gap[i],
                ist[i],
                fst[i],
                stats[i],
                rtol,
                atol,
                eps,
                zeno,
                max_events,
                t_max,
                max_steps,
            )
        else:
            state = (Y[i], films[i], M, Minv, mh, e_d, Wmax[i], contact[i], n_reb[i], n_contact[i])
            msgs[i] += _scipy_lane(state + (first_crit[i], first_gap[i], ist[i], fst[i], stats[i]), opt, atol)
        cpu[i] = clock() - t0
    t_read = clock()
    end = ist[:, SE.I_END]
    failed = (end == SE.END_FAILED) & (ist[:, SE.I_FAIL] > 0)
    t_bound = end == SE.END_T_BOUND
    capped = ist[:, SE.I_CAPPED] != 0
    for i in np.flatnonzero(failed | t_bound | capped):
        if failed[i]:
            msgs[i].append(f"t={fst[i, SE.F_FAIL_T]:.6g}: {SI.FAIL_MESSAGES[int(ist[i, SE.I_FAIL])]}")
        elif t_bound[i]:
            msgs[i].append(f"time limit t_max={opt.t_max:g} x0/v0 reached")
        if capped[i]:
            msgs[i].append(
                f"stopped at the event cap max_events={opt.max_events} (t={float(fst[i, SE.F_TAU]):.6g} x0/v0)"
            )
    X = np.exp(Y[:, :n])
    W = Y[:, n:].copy()
    lanes = _Lanes(
        W=W,
        X=X * L,
        agglomerated=~((X >= chain.Xf * (1.0 - SQ.SETTLE_TOL)) & (W <= 0.0)),
        n_reb=n_reb,
        n_contact=n_contact,
        first_crit=first_crit.astype(np.int8),
        first_reb_gap=first_gap * L,
        status=ist[:, SE.I_STATUS].copy(),
        capped=capped,
        nfev=ist[:, SE.I_NFEV].copy(),
        n_events=ist[:, SE.I_EVENTS].copy(),
        t_end=fst[:, SE.F_TAU].copy(),
        energy_rise=stats[:, 0] / ke0,
        min_gap=stats[:, 2:] * L,
        messages=["; ".join(m) for m in msgs],
        cpu=cpu,
    )
    if n_lanes:
        lanes.cpu += ((t_lanes - t_start) + (clock() - t_read)) / n_lanes
    return lanes


def _scipy_lane(state, opt: SimultaneousOptions, atol: float) -> list[str]:
    """The lane of :func:`_lane` with each segment integrated by ``solve_ivp`` (``opt.method``)."""
    (y, film, M, Minv, mh, e_d, Wmax, contact, n_reb, n_contact, first_crit, first_gap, ist, fst, stats) = state
    eps, zeno, max_events = opt.agglomeration_threshold, opt.zeno_threshold, int(opt.max_events)
    msgs = []
    # the initial state first: the striker may start inside a criterion
    if not SE.resolve(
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
        SE.AT_START,
    ):
        ist[SE.I_CAPPED] = 1
    while SE.segment_ready(y, film, contact, ist, fst, eps, max_events, opt.t_max):
        E, G, F, C = SQ.contact_matrices(M, contact)
        free, contact_pos, active, wseg = SE.segment_setup(film, contact, C, Wmax)
        tau = float(fst[SE.F_TAU])
        seg = None
        rtol_try, atol_try = opt.rtol, atol
        for _ in range(3):
            try:
                seg = SI.scipy_segment(
                    opt.method,
                    tau,
                    y.copy(),
                    opt.t_max,
                    rtol_try,
                    atol_try,
                    film,
                    E,
                    free,
                    contact,
                    wseg,
                    G,
                    F,
                    contact_pos,
                    active,
                    eps,
                    SQ.END_OFFSET_FRACTION * eps,
                    Minv,
                    stats,
                    use_jac=opt.jacobian,
                )
                break
            except ValueError as exc:
                # solve_ivp's event root finder (brentq) can see an event sign from the step that the
                # dense output does not reproduce at round-off level; other steps avoid the coincidence.
                msgs.append(f"t={tau:.6g}: event location retried ({exc})")
                rtol_try, atol_try = rtol_try * 0.1, atol_try * 0.1
        if seg is None:
            ist[SE.I_STATUS] = SE.STATUS_SOLVER_FAILED
            ist[SE.I_END] = SE.END_FAILED
            break
        seg_status, t_end, y_end, fired, seg_nfev, message = seg
        if seg_status == SI.SEG_FAILED:
            msgs.append(f"t={tau:.6g}: {message}")
        if not SE.segment_end(
            seg_status, t_end, fired, seg_nfev, SI.FAIL_NONE, y_end, y, film, Wmax, contact, ist, fst
        ):
            break
        if not SE.resolve(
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
            SE.AFTER_EVENT,
        ):
            ist[SE.I_CAPPED] = 1
    SE.lane_finish(ist)
    return msgs


# ------------------------------------------------------------------------------------ results


@dataclass
class SimultaneousResult(ThreeBodyResult):
    """A :class:`cradle.solvers.series.ThreeBodyResult` with the simultaneous model's own diagnostics.

    ``n_collisions`` counts impacts: rebounds plus entries into sustained contact, both films.
    """

    n_contacts_12: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # sustained-contact entries
    n_contacts_23: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    n_events: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # integrator restarts
    end_time: np.ndarray = field(default_factory=lambda: np.zeros(0))  # s
    energy_rise: np.ndarray = field(default_factory=lambda: np.zeros(0))  # max KE rise / initial KE
    min_gap_12: np.ndarray = field(default_factory=lambda: np.zeros(0))  # m
    min_gap_23: np.ndarray = field(default_factory=lambda: np.zeros(0))  # m
    rebound_gap_12: np.ndarray = field(default_factory=lambda: np.zeros(0))  # first rebound gap, m (NaN: none)
    rebound_gap_23: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cpu_time: np.ndarray = field(default_factory=lambda: np.zeros(0))  # s per lane
    options: SimultaneousOptions | None = None


def _check_velocities(v0) -> np.ndarray:
    v0 = np.atleast_1d(np.asarray(v0, dtype=float))
    if v0.size and not (np.all(np.isfinite(v0)) and np.all(v0 > 0)):
        bad = v0[~(np.isfinite(v0) & (v0 > 0))][0]
        raise CradleInputError("velocity", f"impact velocities must be positive and finite, got {bad!r} m/s")
    return v0


def simultaneous_options(options) -> SimultaneousOptions:
    """``options`` checked to be :class:`SimultaneousOptions` (None: the defaults)."""
    if options is None:
        return SimultaneousOptions()
    if not isinstance(options, SimultaneousOptions):
        raise CradleInputError(
            "options", f"the simultaneous model takes SimultaneousOptions, got {type(options).__name__}"
        )
    return options


def simultaneous(
    pair12: Pair,
    pair23: Pair,
    model: Model,
    velocities,
    p_gt=P_GT_DEFAULT,
    options: SimultaneousOptions | None = None,
    masses: tuple[float, float, float] | None = None,
) -> SimultaneousResult:
    """The simultaneous three-body model on given films, for striker speeds ``velocities`` (m/s).

    ``model`` supplies the rebound criteria (:func:`cradle.physics.models.criteria_for`); ``p_gt``
    (Pa) is a scalar or one value per lane.
    """
    opt = simultaneous_options(options)
    v0 = _check_velocities(velocities)
    if masses is None:
        masses = (pair12.mass1, pair12.mass2, pair23.mass2)
    crits = [criteria_for(pair12, model, p_gt), criteria_for(pair23, model, p_gt)]
    chain = _Chain([pair12, pair23], crits, masses)
    lanes = _lanes(chain, v0, p_gt if model.glass_transition else None, opt)
    m = chain.m
    W = lanes.W * v0[:, None]  # m/s
    agg = lanes.agglomerated
    # Ball velocities from the relative speeds and the momentum m1 v0.
    v2 = (m[0] * v0 - m[0] * W[:, 0] + m[2] * W[:, 1]) / m.sum()
    vel = np.stack((v2 + W[:, 0], v2, v2 - W[:, 1]), axis=1)
    e12 = np.where(agg[:, 0], 0.0, -W[:, 0] / v0)
    e23 = np.where(agg[:, 1], 0.0, -W[:, 1] / v0)
    n_reb, n_con = lanes.n_reb, lanes.n_contact
    msgs = [f"v0={v:.6g} m/s: {text}" for v, text in zip(v0, lanes.messages) if text]
    return SimultaneousResult(
        velocity=v0,
        stokes=v0 / pair12.stokes_velocity,
        e_w12=e12,
        e_w23=e23,
        outcome=outcome_code(agg[:, 0], agg[:, 1]),
        n_collisions=(n_reb.sum(axis=1) + n_con.sum(axis=1)).astype(np.int32),
        capped=lanes.capped,
        shortcut=np.zeros(v0.size, bool),
        first_criterion_12=lanes.first_crit[:, 0].copy(),
        first_criterion_23=lanes.first_crit[:, 1].copy(),
        final_velocities=vel,
        solver_status=lanes.status.astype(np.int8),
        nfev=lanes.nfev,
        n_rebounds_12=n_reb[:, 0].astype(np.int32),
        n_rebounds_23=n_reb[:, 1].astype(np.int32),
        solver=f"{SOLVER_NAME}:{opt.method}",
        model=model.name,
        messages=msgs,
        n_contacts_12=n_con[:, 0].copy(),
        n_contacts_23=n_con[:, 1].copy(),
        n_events=lanes.n_events,
        end_time=lanes.t_end * chain.L / v0,
        energy_rise=lanes.energy_rise,
        min_gap_12=lanes.min_gap[:, 0].copy(),
        min_gap_23=lanes.min_gap[:, 1].copy(),
        rebound_gap_12=lanes.first_reb_gap[:, 0].copy(),
        rebound_gap_23=lanes.first_reb_gap[:, 1].copy(),
        cpu_time=lanes.cpu,
        options=opt,
    )


def simultaneous_pair(
    pair: Pair, criteria: Criteria, v0, options: SimultaneousOptions | None = None, final_gap: bool = True
) -> TwoBodyResult:
    """Two-body reduction: the same integrator on a chain of two balls and one film.

    The check against what is exact: it must reproduce the closed form of
    :func:`cradle.solvers.registry.solve_pair` (``solver='closed_form'``).
    """
    opt = simultaneous_options(options)
    v0 = _check_velocities(v0)
    chain = _Chain([pair], [criteria], (pair.mass1, pair.mass2))
    p_gt = criteria.p_gt if criteria.p_gt is not None else None
    lanes = _lanes(chain, v0, p_gt, opt)
    agg = lanes.agglomerated[:, 0].copy()
    sep = np.where(agg, 0.0, -(lanes.W[:, 0] * v0))
    gap = lanes.first_reb_gap[:, 0].copy()
    return TwoBodyResult(
        v0=v0,
        stokes=v0 / pair.stokes_velocity,
        separating_speed=sep,
        e_w=sep / v0,
        agglomerated=agg,
        rebound_gap=gap,
        criterion=lanes.first_crit[:, 0].copy(),
        immediate=gap >= pair.film.x0,
        final_gap=lanes.X[:, 0].copy(),
        phase=np.where(agg, np.where(lanes.n_reb[:, 0] == 0, 1, 2), 0).astype(np.int8),
        status=lanes.status.astype(np.int8),
        nfev=lanes.nfev,
        solver=f"{SOLVER_NAME}:{opt.method}",
        messages=lanes.messages,
    )


def simultaneous_three_body(
    case: ThreeBodyCase,
    model: Model | str = "simultaneous",
    velocities=None,
    p_gt=P_GT_DEFAULT,
    solver: str | None = None,
    options: SimultaneousOptions | None = None,
    x_f23: float | None = None,
    max_collisions: int | None = None,
    cascade_shortcut: bool | None = None,
    **unknown,
) -> SimultaneousResult:
    """The simultaneous model for a Table 2 case at striker speeds ``velocities`` (m/s).

    ``max_collisions`` and ``cascade_shortcut`` are knobs of the series driver that generic
    callers pass for every three-body model; they mean nothing here (the cap of a
    simultaneous run is ``options.max_events``) and are ignored.
    """
    if unknown:
        raise CradleInputError(
            sorted(unknown)[0], "not an option of the simultaneous model (it takes x_f23 and options)"
        )
    model = get_model(model) if isinstance(model, str) else model
    p12, p23 = build_pairs(case, model, x_f23=x_f23)
    return simultaneous(p12, p23, model, velocities, p_gt=p_gt, options=options, masses=case.particle_masses)


def chain_runs(
    pairs: list[Pair], criteria: list[Criteria], masses, velocities, p_gt, options: SimultaneousOptions | None
):
    """Runs of the simultaneous model on a chain of ``len(pairs)`` films and ``masses`` (kg, finite),
    one per striker speed: the per-lane outcomes (one row per lane: scaled ``W``, ``agglomerated``,
    ``n_reb``, ``n_contact``, ``first_crit``, ``status``, ``capped``, ``nfev``, ``n_events``,
    ``energy_rise``, ``messages``, CPU seconds ``cpu``). ``p_gt``: None, a scalar or one per lane,
    as for :func:`simultaneous`."""
    opt = simultaneous_options(options)
    v0 = _check_velocities(velocities)
    return _lanes(_Chain(list(pairs), list(criteria), masses), v0, p_gt, opt)


# ------------------------------------------------------------------------------------ regime tracing


def simultaneous_evaluator(
    case: ThreeBodyCase,
    model: Model | str = "simultaneous",
    p_gt: float = P_GT_DEFAULT,
    x_f23: float | None = None,
    options: SimultaneousOptions | None = None,
    flagged: list | None = None,
    timing: list | None = None,
):
    """St -> outcome code of the simultaneous model (for :func:`cradle.analysis.transitions.transitions`).

    Lanes that end flagged (event cap, time limit, solver failure) are appended to ``flagged``
    as (St, status, capped) so that a caller can report them.
    """
    model = get_model(model) if isinstance(model, str) else model
    p12, p23 = build_pairs(case, model, x_f23=x_f23)
    K = p12.stokes_velocity

    def evaluate(st):
        st = np.atleast_1d(np.asarray(st, dtype=float))
        res = simultaneous(p12, p23, model, st * K, p_gt=p_gt, options=options, masses=case.particle_masses)
        if timing is not None:
            timing.extend(res.cpu_time.tolist())
        if flagged is not None:
            bad = (res.solver_status != 0) | res.capped
            flagged.extend(
                (float(s), int(c), bool(k)) for s, c, k in zip(st[bad], res.solver_status[bad], res.capped[bad])
            )
        return res.outcome

    return evaluate


# ------------------------------------------------------------------------------------ numerics checks


# ------------------------------------------------------------------------------------ workflow glue
