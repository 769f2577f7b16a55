"""Speed against accuracy: the work-precision study and run-time checks of time integrators.

The closed form (exact in the gap variable, root finding to ~1e-13) is the
reference. Every time integrator (the ``solve_ivp`` methods and ``compiled_dopri5``, the compiled
Dormand-Prince 5(4) of cradle/solvers/ode/compiled.py) is run over a tolerance sweep on two-body
collisions of both films (1-2 and 2-3) of Table 2 cases, at Stokes numbers far
from and close to each pair's critical St (agglomerating and rebounding), and on
the three-body series. Error: |e_w(ode) - e_w(closed form)| (and the relative
error of the rebound gap); cost: the mean wall time of runs repeated until their
relative standard error meets the study's ``timing_precision``
(:mod:`cradle.analysis.timing`; the precision reached is stored beside each
timing), and the number of right-hand-side evaluations.

Time integration of eqs 2-3 can go wrong in ways that return a plausible
number; :func:`diagnose_ode` turns each into a status (and a logged warning):

``time_limit`` / ``solver_failed`` / ``not_converged``
    from the solver itself (an explicit method that never gets below the
    agglomeration threshold grinds on to ``t_max``; a slow separation near
    St_c that needs longer than ``t_max``).
``misclassified``
    agglomerated where the closed form separates, or the reverse.
``event_missed``
    the rebound began on another criterion than the closed form's: the
    integrator stepped over the short interval in which a non-monotone
    criterion (the glass-transition gap, which rises then falls along the
    approach) held, and found a later one.
``marginal`` (a flag, not a status; needs no reference)
    the agglomerate/separate decision is closer to the boundary than the
    integrator's error can resolve: |e_w| of a separating pair, or the speed
    the pair lacked to reach x_f (or a constant-gap criterion on the approach),
    is below ``MARGIN_FACTOR * max(rtol, v_threshold)``. Inside this band of St
    around each critical value the outcome of a time integrator at that
    tolerance cannot be trusted.

:func:`run_work_precision` returns :class:`cradle.cf.DatasetParts`;
:func:`cradle.io.analysis_datasets.dataset_from_parts` makes them a CF Dataset (attributes of
each variable from :mod:`cradle.io.variables`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from cradle.analysis.timing import Timing, TimingRule, time_call
from cradle.analysis.transitions import critical_stokes, pair_critical_stokes
from cradle.cf import DatasetParts, cf_attrs
from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import build_pairs, criteria_for, get_model
from cradle.physics.parameters import OUTCOME_NAMES, Pair
from cradle.progress import track
from cradle.solvers.base import STATUS_CODE, STATUS_NAMES, TwoBodyResult
from cradle.solvers.ode.solver import (
    MARGIN_FACTOR,
    ODE_METHODS,
    PEER_ODE_METHODS,
    ODEOptions,
    decision_margin,
    peer_installed,
)
from cradle.solvers.registry import solve_pair
from cradle.solvers.series import series

log = logging.getLogger("cradle.analysis.workprecision")

#: Status of one time-integrated run, as stored in the work-precision dataset.
RUN_STATUS_NAMES = STATUS_NAMES + ("misclassified", "event_missed", "exception")
RUN_STATUS_CODE = {n: i for i, n in enumerate(RUN_STATUS_NAMES)}


#: Tolerances of the full study (the default workflow run takes a subset).
RTOLS_FULL = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)


# ---------------------------------------------------------------------------- run-time checks


@dataclass
class Diagnosis:
    """Per-lane verdict on a batch of ODE collisions."""

    status: np.ndarray  # int8 into RUN_STATUS_NAMES
    marginal: np.ndarray  # bool: decision within the integrator's error of the boundary
    margin: np.ndarray  # signed decision margin, units of v0 (see decision_margin)
    messages: list[str] = field(default_factory=list)

    @property
    def failed(self) -> np.ndarray:
        return self.status != RUN_STATUS_CODE["ok"]


def diagnose_ode(
    pair: Pair,
    criteria,
    res: TwoBodyResult,
    options: ODEOptions,
    reference: TwoBodyResult | None = None,
    where: str = "",
) -> Diagnosis:
    """Check ODE collisions ``res``; log a warning for every lane that failed or is marginal.

    ``reference``: closed-form results for the same lanes (computed here when
    omitted: microseconds per lane).
    """
    if reference is None:
        reference = solve_pair(pair, criteria, res.v0, solver="closed_form")
    status = res.status.astype(np.int8).copy()
    ok = status == STATUS_CODE["ok"]
    mis = ok & (res.agglomerated != reference.agglomerated)
    status[mis] = RUN_STATUS_CODE["misclassified"]
    ev = ok & ~mis & (res.criterion != reference.criterion)
    status[ev] = RUN_STATUS_CODE["event_missed"]
    margin = decision_margin(pair, criteria, res, options)
    band = MARGIN_FACTOR * max(options.rtol, options.v_threshold)
    marginal = np.isfinite(margin) & (np.abs(margin) < band)
    msgs = []
    tag = f"{where}: " if where else ""
    for i in np.flatnonzero((status != 0) | marginal):
        what = RUN_STATUS_NAMES[status[i]] if status[i] else "marginal"
        extra = f" (decision margin {margin[i]:.2e} v0 < {band:.1e})" if marginal[i] else ""
        msg = (
            f"{tag}{res.solver} rtol={options.rtol:g} St={res.stokes[i]:.8g}: {what}{extra}; "
            f"ode e_w={res.e_w[i]:.6g} crit={res.criterion[i]}, closed form e_w={reference.e_w[i]:.6g} "
            f"crit={reference.criterion[i]}"
        )
        msgs.append(msg)
        log.warning(msg)
    return Diagnosis(status=status, marginal=marginal, margin=margin, messages=msgs)


def checked_ode(pair: Pair, criteria, v0, options: ODEOptions, where: str = "") -> tuple[TwoBodyResult, Diagnosis]:
    """``solve_pair(..., solver='ode')`` followed by :func:`diagnose_ode`."""
    res = solve_pair(pair, criteria, v0, solver="ode", options=options)
    return res, diagnose_ode(pair, criteria, res, options, where=where)


def misclassification_band(pair: Pair, criteria, st_c: float, options: ODEOptions, eps=None) -> dict[str, np.ndarray]:
    """ODE vs closed form at St = St_c (1 + eps) for each relative offset in ``eps``.

    Returns eps, misclassified (bool: agglomeration decision differs from the
    closed form), solver_status (the integrator's own), status (diagnosis) and
    marginal per offset.
    """
    eps = np.asarray([-1e-2, -1e-3, -1e-4, -1e-5, -1e-6, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2] if eps is None else eps)
    v0 = st_c * (1.0 + eps) * pair.stokes_velocity
    res = solve_pair(pair, criteria, v0, solver="ode", options=options)
    ref = solve_pair(pair, criteria, v0)
    d = diagnose_ode(pair, criteria, res, options, reference=ref, where="band")
    wrong = res.agglomerated != ref.agglomerated
    return {
        "eps": eps,
        "misclassified": wrong,
        "solver_status": res.status,
        "status": d.status,
        "marginal": d.marginal,
        "margin": d.margin,
    }


# ---------------------------------------------------------------------------- the study


@dataclass(frozen=True)
class WorkPrecisionSpec:
    """What the study runs. St of two-body problems: ``stokes_factors`` times each pair's St_c;
    of three-body problems: ``three_body_factors`` times the case's St_c,2-3 and St_c,1-2 (see
    :func:`_three_body_stokes`)."""

    cases: tuple[str, ...] = ("lmu_cs_tn", "hmu_cs_tk")
    model: str = "current"
    p_gt: float = P_GT_DEFAULT
    stokes_factors: tuple[float, ...] = (0.3, 0.999, 1.001, 3.0)
    three_body_cases: tuple[str, ...] = ("lmu_cs_tn",)
    three_body_stokes: tuple[str, ...] = ("below", "between", "above")
    methods: tuple[str, ...] = ODE_METHODS
    #: integrators of other packages (cradle.solvers.ode.solver.PEER_ODE_METHODS) run after ``methods``
    #: where their package is installed; the others are named in the dataset and the figure
    optional_methods: tuple[str, ...] = ()
    rtols: tuple[float, ...] = (1e-3, 1e-5, 1e-8)
    #: each timing: the mean of runs repeated until the relative standard error of that mean is at most
    #: ``timing_precision``; at least ``timing_min_runs`` and at most ``repeats`` runs, no more than the
    #: minimum once their total passes ``budget_s`` (:class:`cradle.analysis.timing.TimingRule`); ``repeats``
    #: below ``timing_min_runs`` lowers the minimum to it
    repeats: int = 5
    budget_s: float = 0.2
    timing_precision: float = 0.05
    timing_min_runs: int = 2
    v_threshold: float = ODEOptions.v_threshold
    t_max: float = ODEOptions.t_max

    def __post_init__(self) -> None:
        for m in self.methods:
            if m not in ODE_METHODS and m not in PEER_ODE_METHODS:
                raise CradleInputError(
                    "methods",
                    f"unknown ODE method {m!r}; allowed: {', '.join(ODE_METHODS)} "
                    f"(and, installed with the extra peers, {', '.join(PEER_ODE_METHODS)})",
                )
            if m in PEER_ODE_METHODS and not peer_installed(m):
                raise CradleInputError(
                    "methods",
                    f"ODE method {m!r} is not installed (pip install 'cradle[peers]'); "
                    "list it under optional_methods to run it only where it is",
                )
        for m in self.optional_methods:
            if m not in PEER_ODE_METHODS:
                raise CradleInputError(
                    "optional_methods", f"unknown optional ODE method {m!r}; allowed: {', '.join(PEER_ODE_METHODS)}"
                )
            if m in self.methods:
                raise CradleInputError("optional_methods", f"{m!r} is also in methods; name it once")
        for r in self.rtols:
            if not 0 < r < 1:
                raise CradleInputError("rtols", f"each rtol must lie in (0, 1), got {r!r}")
        for f in self.stokes_factors:
            if not f > 0:
                raise CradleInputError("stokes_factors", f"must be positive, got {f!r}")
        for s in self.three_body_stokes:
            if s not in THREE_BODY_POINTS:
                raise CradleInputError(
                    "three_body_stokes", f"unknown point {s!r}; allowed: {', '.join(THREE_BODY_POINTS)}"
                )
        try:
            self.timing_rule.check()
        except CradleInputError as exc:
            field_of = {"precision": "timing_precision", "min_runs": "timing_min_runs", "max_runs": "repeats"}
            setting = str(exc.key).split(".")[-1]
            raise CradleInputError(field_of.get(setting, setting), str(exc).split(": ", 1)[-1]) from None
        if not self.methods or not self.rtols:
            raise CradleInputError("methods", "the study needs at least one method and one rtol")

    @property
    def timing_rule(self) -> TimingRule:
        """When the repeated runs of each timing stop (``repeats`` 1: one run, its precision undecided)."""
        return TimingRule(self.timing_precision, min(self.timing_min_runs, self.repeats), self.repeats, self.budget_s)

    @classmethod
    def from_config(cls, cfg: dict) -> WorkPrecisionSpec:
        """From a config mapping (keys as the field names; unknown keys are an error)."""
        allowed = set(cls.__dataclass_fields__)
        for k in cfg:
            if k not in allowed:
                raise CradleInputError(k, f"unknown key; allowed: default, {', '.join(sorted(allowed))}")
        kw = {k: (tuple(v) if isinstance(v, list) else v) for k, v in cfg.items()}
        if "p_gt" in kw:
            kw["p_gt"] = float(kw["p_gt"])
        if "rtols" in kw:
            kw["rtols"] = tuple(float(r) for r in kw["rtols"])
        return cls(**kw)


#: Named three-body St points relative to the case's critical St (s_lo = min, s_hi = max of the two).
THREE_BODY_POINTS = {
    "below": lambda lo, hi: 0.5 * lo,  # fully agglomerated
    "near_low": lambda lo, hi: lo * 1.001,  # just above the first departure
    "between": lambda lo, hi: math.sqrt(lo * hi),  # one pair separated, one agglomerated
    "near_high": lambda lo, hi: hi * 1.001,
    "above": lambda lo, hi: 2.0 * hi,  # fully separated (if both pairs separate)
}


def _three_body_stokes(case, model, p_gt, names):
    c = critical_stokes(case, model, p_gt)
    vals = [v for v in (c["st_c12"], c["st_c23"]) if np.isfinite(v)]
    if not vals:
        return []
    lo, hi = min(vals), max(vals)
    return [(n, THREE_BODY_POINTS[n](lo, hi)) for n in names]


def run_work_precision(spec: WorkPrecisionSpec, library, progress=None):
    """Run the study; returns the :class:`cradle.cf.DatasetParts` of a dataset with dims
    (problem, method, rtol) (:func:`cradle.io.analysis_datasets.dataset_from_parts`)."""
    lib = library
    model = get_model(spec.model)
    methods = spec.methods + tuple(m for m in spec.optional_methods if peer_installed(m))
    not_installed = [m for m in spec.optional_methods if not peer_installed(m)]
    for m in not_installed:
        log.warning("work-precision: optional method %s is not installed (pip install 'cradle[peers]'); left out", m)
    problems = []  # dicts: kind, case, pair, stokes, label, callables
    for cname in spec.cases:
        case = lib.case(cname)
        p12, p23 = build_pairs(case, model)
        for pname, pair in (("12", p12), ("23", p23)):
            crit = criteria_for(pair, model, spec.p_gt)
            st_c = pair_critical_stokes(pair, crit)
            if not np.isfinite(st_c):
                log.warning("%s pair %s: no critical St in range; skipped", cname, pname)
                continue
            for f in spec.stokes_factors:
                problems.append(
                    dict(
                        kind=f"two_body_{pname}", case=cname, pair=pair, crit=crit, stokes=f * st_c, factor=f, st_c=st_c
                    )
                )
    for cname in spec.three_body_cases:
        case = lib.case(cname)
        p12, p23 = build_pairs(case, model)
        for name, st in _three_body_stokes(case, model, spec.p_gt, spec.three_body_stokes):
            problems.append(
                dict(
                    kind="three_body",
                    case=cname,
                    pairs=(p12, p23),
                    masses=case.particle_masses,
                    stokes=st,
                    point=name,
                    st_c=math.nan,
                    factor=math.nan,
                )
            )
    n_p, n_m, n_r = len(problems), len(methods), len(spec.rtols)
    shape = (n_p, n_m, n_r)
    err_ew = np.full(shape, np.nan)
    err_gap = np.full(shape, np.nan)
    wall = np.full(shape, np.nan)
    nfev = np.zeros(shape, np.int64)
    status = np.zeros(shape, np.int8)
    marginal = np.zeros(shape, np.int8)
    wall_rse = np.full(shape, np.nan)
    n_timed = np.zeros(shape, np.int16)
    ref_ew = np.full(n_p, np.nan)
    ref_ew23 = np.full(n_p, np.nan)
    ref_code = np.zeros(n_p, np.int8)
    cf_single = np.full(n_p, np.nan)
    cf_lane = np.full(n_p, np.nan)
    cf_single_rse = np.full(n_p, np.nan)
    cf_lane_rse = np.full(n_p, np.nan)
    cf_iters = np.zeros(n_p, np.int64)
    messages: list[str] = []
    rule = spec.timing_rule
    warmed: set[str] = set()

    def timed(fn, code: str) -> tuple[object, Timing]:
        """``fn`` timed under the study's rule; the first call of each code in the process is an
        untimed warm-up (loading compiled kernels or a peer's library is no part of a run's cost)."""
        warm = code not in warmed
        warmed.add(code)
        return time_call(fn, rule, warmup=warm)

    def time_closed_form(ip: int, fn, fn_lanes, lanes: int, code: str):
        ref, t = timed(fn, code)
        cf_single[ip], cf_single_rse[ip] = t.mean_s, t.relative_error
        # the kernel's first call over many lanes in the process starts numba's threads: warmed once
        _, t = timed(fn_lanes, f"{code} over {lanes} lanes")
        cf_lane[ip], cf_lane_rse[ip] = t.mean_s / lanes, t.relative_error
        return ref

    def store(ix, t: Timing) -> None:
        wall[ix], wall_rse[ix], n_timed[ix] = t.mean_s, t.relative_error, t.runs

    for ip, pb in enumerate(track(problems, "work-precision", "problems")):
        if pb["kind"] == "three_body":
            p12, p23 = pb["pairs"]
            v0 = np.array([pb["stokes"] * p12.stokes_velocity])

            def run(solver, opt=None, v=v0, p12=p12, p23=p23, masses=pb["masses"]):
                return series(p12, p23, model, v, p_gt=spec.p_gt, solver=solver, options=opt, masses=masses)

            vb = np.full(10_000, v0[0])
            ref = time_closed_form(
                ip, lambda: run("closed_form"), lambda: run("closed_form", v=vb), vb.size, "series closed_form"
            )
            ref_ew[ip], ref_ew23[ip], ref_code[ip] = ref.e_w12[0], ref.e_w23[0], ref.outcome[0]
            cf_iters[ip] = ref.nfev[0]
            for im, meth in enumerate(methods):
                for ir, rtol in enumerate(spec.rtols):
                    opt = ODEOptions(method=meth, rtol=rtol, v_threshold=spec.v_threshold, t_max=spec.t_max)
                    try:
                        res, t = timed(lambda: run("ode", opt), meth)
                        store((ip, im, ir), t)
                    except Exception as exc:  # noqa: BLE001 (a failing method is a result of the study)
                        status[ip, im, ir] = RUN_STATUS_CODE["exception"]
                        messages.append(f"{pb['case']} three-body St={pb['stokes']:.6g} {meth} rtol={rtol:g}: {exc!r}")
                        log.warning(messages[-1])
                        continue
                    nfev[ip, im, ir] = res.nfev[0]
                    err_ew[ip, im, ir] = max(abs(res.e_w12[0] - ref.e_w12[0]), abs(res.e_w23[0] - ref.e_w23[0]))
                    s = int(res.solver_status[0])
                    if s == 0 and res.capped[0]:
                        s = RUN_STATUS_CODE["not_converged"]
                    if s == 0 and res.outcome[0] != ref.outcome[0]:
                        s = RUN_STATUS_CODE["misclassified"]
                    status[ip, im, ir] = s
                    if s:
                        msg = (
                            f"{pb['case']} three-body St={pb['stokes']:.8g} {meth} rtol={rtol:g}: "
                            f"{RUN_STATUS_NAMES[s]}; ode outcome {OUTCOME_NAMES[res.outcome[0]]}, closed form "
                            f"{OUTCOME_NAMES[ref.outcome[0]]}" + (f"; {res.messages[0]}" if res.messages else "")
                        )
                        messages.append(msg)
                        log.warning(msg)
        else:
            pair, crit = pb["pair"], pb["crit"]
            v0 = np.array([pb["stokes"] * pair.stokes_velocity])
            vb = np.full(10_000, v0[0])
            ref = time_closed_form(
                ip, lambda: solve_pair(pair, crit, v0), lambda: solve_pair(pair, crit, vb), vb.size, "closed_form"
            )
            ref_ew[ip], ref_code[ip] = ref.e_w[0], int(ref.agglomerated[0])
            cf_iters[ip] = ref.nfev[0]
            for im, meth in enumerate(methods):
                for ir, rtol in enumerate(spec.rtols):
                    opt = ODEOptions(method=meth, rtol=rtol, v_threshold=spec.v_threshold, t_max=spec.t_max)
                    try:
                        res, t = timed(lambda: solve_pair(pair, crit, v0, solver="ode", options=opt), meth)
                        store((ip, im, ir), t)
                    except Exception as exc:  # noqa: BLE001
                        status[ip, im, ir] = RUN_STATUS_CODE["exception"]
                        messages.append(
                            f"{pb['case']} pair {pb['kind'][-2:]} St={pb['stokes']:.6g} {meth} rtol={rtol:g}: {exc!r}"
                        )
                        log.warning(messages[-1])
                        continue
                    where = f"{pb['case']} pair {pb['kind'][-2:]}"
                    d = diagnose_ode(pair, crit, res, opt, reference=ref, where=where)
                    messages.extend(d.messages)
                    nfev[ip, im, ir] = res.nfev[0]
                    err_ew[ip, im, ir] = abs(res.e_w[0] - ref.e_w[0])
                    if np.isfinite(ref.rebound_gap[0]) and np.isfinite(res.rebound_gap[0]):
                        err_gap[ip, im, ir] = abs(res.rebound_gap[0] / ref.rebound_gap[0] - 1.0)
                    status[ip, im, ir] = d.status[0]
                    marginal[ip, im, ir] = d.marginal[0]
        if progress:
            progress(ip + 1, n_p)
    kinds = [pb["kind"] for pb in problems]
    dims = ("problem", "method", "rtol")
    return DatasetParts(
        "work_precision",
        {
            "error_e_w": (dims, err_ew),
            "error_rebound_gap": (dims, err_gap),
            "wall_time": (dims, wall),
            "wall_time_relative_error": (dims, wall_rse),
            "nfev": (dims, nfev),
            "status": (dims, status),
            "marginal": (dims, marginal),
            "n_timed_runs": (dims, n_timed),
            "reference_e_w": (("problem",), ref_ew),
            "reference_e_w23": (("problem",), ref_ew23),
            "reference_code": (("problem",), ref_code),
            "closed_form_time_single": (("problem",), cf_single),
            "closed_form_time_per_lane": (("problem",), cf_lane),
            "closed_form_time_single_relative_error": (("problem",), cf_single_rse),
            "closed_form_time_per_lane_relative_error": (("problem",), cf_lane_rse),
            "closed_form_iterations": (("problem",), cf_iters),
        },
        {
            "problem": ("problem", np.arange(n_p)),
            "method": ("method", list(methods)),
            "rtol": ("rtol", np.asarray(spec.rtols, float)),
            "kind": ("problem", kinds),
            "case": ("problem", [pb["case"] for pb in problems]),
            "stokes": ("problem", np.array([pb["stokes"] for pb in problems])),
            "stokes_critical": ("problem", np.array([pb["st_c"] for pb in problems])),
            "stokes_factor": ("problem", np.array([pb["factor"] for pb in problems])),
        },
        {
            **cf_attrs(
                "work-precision study: closed form against time integrators",
                "cradle.analysis.workprecision.run_work_precision",
                "work_precision",
            ),
            "model": model.name,
            "reference_solver": "closed_form",
            "p_gt_Pa": float(spec.p_gt),
            "v_threshold": float(spec.v_threshold),
            "t_max": float(spec.t_max),
            "repeats": int(spec.repeats),
            "timing_precision": float(spec.timing_precision),
            "timing_min_runs": int(spec.timing_min_runs),
            "timing_budget_s": float(spec.budget_s),
            "margin_factor": MARGIN_FACTOR,
            "n_failed_runs": int((status != 0).sum()),
            "methods_not_installed": " ".join(not_installed),
            "messages": "\n".join(messages[:200]),
        },
    )


# ---------------------------------------------------------------------------- summary and figure


def summarise(ds, kinds=("two_body_12", "two_body_23")):
    """Per (method, rtol) over the problems of ``kinds``: worst error, mean time and nfev per
    collision, and the number of failed runs. Returns a dict of 2-D arrays (method, rtol)."""
    sel = np.isin(ds["kind"].values, list(kinds))
    err = ds["error_e_w"].values[sel]
    st = ds["status"].values[sel]
    ok = st == 0
    worst = np.where(ok, err, -np.inf).max(axis=0)
    worst_all = np.nanmax(np.where(np.isfinite(err), err, -np.inf), axis=0)
    return {
        "error": np.where(np.isfinite(worst), worst, np.nan),
        "error_including_failures": np.where(np.isfinite(worst_all), worst_all, np.nan),
        "time": np.nanmean(ds["wall_time"].values[sel], axis=0),
        "nfev": ds["nfev"].values[sel].mean(axis=0),
        "n_failed": (~ok).sum(axis=0),
        "n_problems": int(sel.sum()),
    }


def best_ode(ds, target: float = 1e-6, kinds=("two_body_12", "two_body_23")):
    """The fastest (method, rtol) with no failures and worst e_w error <= ``target``.

    Returns (method, rtol, mean time per collision in s, worst error) or None.
    """
    s = summarise(ds, kinds)
    good = (s["n_failed"] == 0) & (s["error"] <= target)
    if not np.any(good):
        return None
    t = np.where(good, s["time"], np.inf)
    im, ir = np.unravel_index(np.argmin(t), t.shape)
    return str(ds.method.values[im]), float(ds.rtol.values[ir]), float(t[im, ir]), float(s["error"][im, ir])


# ---------------------------------------------------------------------------- config
