"""The simultaneous model against the series model: traced sequences and St_c, threshold scans, work-precision.

The two models differ in two ways: the simultaneous one lets both films act at once, and it
tracks every gap through the whole run (a pair's next approach starts where its last one
left it). The series model with that gap bookkeeping (``continuous_gaps``,
:func:`cradle.solvers.series.series`) lies between them, so each St_c shift splits into a
bookkeeping part (series -> series with continuous gaps) and a simultaneity part (series
with continuous gaps -> simultaneous): :func:`attribute_shift`.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import replace

import numpy as np

from cradle.analysis.timing import TimingRule, repeat_until_precise
from cradle.analysis.transitions import critical_stokes, sequence_over, series_evaluator, trace_outcomes
from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT, P_GT_RANGE
from cradle.physics.models import Model, build_pairs, get_model
from cradle.physics.parameters import OUTCOME_NAMES, Pair, ThreeBodyCase
from cradle.progress import Progress, counting
from cradle.solvers.series import series, stokes_number
from cradle.solvers.simultaneous.model import (
    SimultaneousOptions,
    simultaneous,
    simultaneous_evaluator,
    simultaneous_options,
)

#: The three models of the attribution, in order: series (closed form), series with the
#: simultaneous model's gap bookkeeping, simultaneous. Keys of :func:`compare_with_series` rows.
ATTRIBUTION_MODELS = ("series", "continuous", "simultaneous")


def attribute_shift(series_st: float, continuous_st: float, simultaneous_st: float) -> dict:
    """Split a St_c shift from the series to the simultaneous model into its two parts.

    ``bookkeeping`` = St_c(series with continuous gaps) - St_c(series), ``simultaneity`` =
    St_c(simultaneous) - St_c(series with continuous gaps); they add up to ``total`` =
    St_c(simultaneous) - St_c(series). A part whose ends are not both finite (the pair never
    separates in the traced range under one of the models) is NaN, and so is the total then.
    """

    def diff(a, b):
        return float(b - a) if math.isfinite(a) and math.isfinite(b) else math.nan

    return {
        "total": diff(series_st, simultaneous_st),
        "bookkeeping": diff(series_st, continuous_st),
        "simultaneity": diff(continuous_st, simultaneous_st),
    }


def continuous_gaps_effect(
    case: ThreeBodyCase, model: str = "current", p_gt: float = P_GT_DEFAULT, st_range=(0.1, 1000.0), n_grid: int = 400
) -> dict:
    """What the continuous-gap bookkeeping changes in the series model, lane by lane on a log St grid.

    ``lanes``: grid points; ``repeat_lanes``: lanes in which some pair collides more than once
    under either bookkeeping (elsewhere the two are the same computation); ``outcome_changes``,
    ``rebound_count_changes``: lanes whose outcome, or number of rebounds of either pair,
    differs; ``max_ew_difference``: largest |e_w| difference over both pairs.
    """
    m = get_model(model)
    p12, p23 = build_pairs(case, m)
    v0 = np.geomspace(st_range[0], st_range[1], int(n_grid)) * p12.stokes_velocity
    a, b = (series(p12, p23, m, v0, p_gt=p_gt, masses=case.particle_masses, continuous_gaps=cg) for cg in (False, True))
    dew = np.maximum(np.abs(a.e_w12 - b.e_w12), np.abs(a.e_w23 - b.e_w23))
    return {
        "lanes": int(v0.size),
        "repeat_lanes": int(np.sum((a.n_collisions > 2) | (b.n_collisions > 2))),
        "outcome_changes": int(np.sum(a.outcome != b.outcome)),
        "rebound_count_changes": int(
            np.sum((a.n_rebounds_12 != b.n_rebounds_12) | (a.n_rebounds_23 != b.n_rebounds_23))
        ),
        "max_ew_difference": float(np.max(dew)) if dew.size else 0.0,
        "capped": int(np.sum(b.capped)),
    }


def compare_with_series(
    case: ThreeBodyCase,
    p_gt: float = P_GT_DEFAULT,
    st_range=(0.1, 1000.0),
    n_grid: int = 400,
    rtol: float = 1e-6,
    options: SimultaneousOptions | None = None,
    series_model: str = "current",
) -> dict:
    """One Table 2 row: series (closed form), series with continuous gaps and simultaneous
    sequences and St_c, and the experiment.

    The three models are traced on the same St grid with the same tolerance, so that their
    sequences and windows are comparable. ``cpu_continuous_s``: the CPU time of the
    continuous-gap variant's part of the row (its trace, its p_gt spread and
    :func:`continuous_gaps_effect`), the cost the attribution adds to the comparison.
    """

    flagged: list = []
    timing: list = []
    ser = trace_outcomes(series_evaluator(case, series_model, p_gt), st_range, n_grid, rtol)
    sim_eval = simultaneous_evaluator(case, "simultaneous", p_gt, options=options, flagged=flagged, timing=timing)
    # the bisection decides how many speeds it needs: the lines give the count and rate so far
    with Progress(f"simultaneous {case.name}: St trace", None, "speeds") as progress:
        sim = trace_outcomes(counting(sim_eval, progress), st_range, n_grid, rtol)
    st_lo, st_hi = (float(s) for s in stokes_number(case, np.asarray(case.velocity_range)))

    def in_range(tr):
        return sequence_over(tr["first"], [(t.stokes, t.after) for t in tr["transitions"]], st_lo, st_hi)

    def p_gt_spread(**variant):
        # a series model's own St_c spread over the literature's p_gt range: the yardstick of "modest"
        out = {}
        for pair in ("12", "23"):
            vals = [
                critical_stokes(case, series_model, p, st_range=st_range, n_grid=n_grid, rtol=rtol, **variant)[
                    f"st_c{pair}"
                ]
                for p in P_GT_RANGE
            ]
            out[pair] = tuple(float(v) for v in vals)
        return out

    def p_gt_traces(**variant):
        # the outcome changes at the ends of that p_gt range: the yardstick of a window edge's move
        return [
            [
                (t.stokes, OUTCOME_NAMES[t.after])
                for t in trace_outcomes(series_evaluator(case, series_model, p, **variant), st_range, n_grid, rtol)[
                    "transitions"
                ]
            ]
            for p in P_GT_RANGE
        ]

    spread = p_gt_spread()
    series_traces = p_gt_traces()
    t0 = time.process_time()
    cont = trace_outcomes(series_evaluator(case, series_model, p_gt, continuous_gaps=True), st_range, n_grid, rtol)
    cont_spread = p_gt_spread(continuous_gaps=True)
    cont_traces = p_gt_traces(continuous_gaps=True)
    effect = continuous_gaps_effect(case, series_model, p_gt, st_range, n_grid)
    cpu_continuous = time.process_time() - t0
    return {
        "case": case.name,
        "label": case.label,
        "viscosity_cP": case.viscosity_cP,
        "st_exp_min": st_lo,
        "st_exp_max": st_hi,
        "experimental": tuple(case.experimental_outcomes),
        "paper_predicted": tuple(case.paper_predicted_outcomes),
        "series_full": ser["sequence"],
        "series_in_range": in_range(ser),
        "series_st_c12": ser["st_c12"],
        "series_st_c23": ser["st_c23"],
        "continuous_full": cont["sequence"],
        "continuous_in_range": in_range(cont),
        "continuous_st_c12": cont["st_c12"],
        "continuous_st_c23": cont["st_c23"],
        "simultaneous_full": sim["sequence"],
        "simultaneous_in_range": in_range(sim),
        "simultaneous_st_c12": sim["st_c12"],
        "simultaneous_st_c23": sim["st_c23"],
        "series_transitions": [(t.stokes, OUTCOME_NAMES[t.after]) for t in ser["transitions"]],
        "continuous_transitions": [(t.stokes, OUTCOME_NAMES[t.after]) for t in cont["transitions"]],
        "simultaneous_transitions": [(t.stokes, OUTCOME_NAMES[t.after]) for t in sim["transitions"]],
        "series_st_c12_p_gt_range": spread["12"],
        "series_st_c23_p_gt_range": spread["23"],
        "continuous_st_c12_p_gt_range": cont_spread["12"],
        "continuous_st_c23_p_gt_range": cont_spread["23"],
        "series_transitions_p_gt_range": series_traces,
        "continuous_transitions_p_gt_range": cont_traces,
        "continuous_effect": effect,
        "cpu_continuous_s": float(cpu_continuous),
        "flagged": len(flagged),
        "n_collisions_traced": len(timing),
        "cpu_per_collision": float(np.mean(timing)) if timing else math.nan,
        "integrator": f"{simultaneous_options(options).method}, rtol {simultaneous_options(options).rtol:g}",
        "p_gt": float(p_gt),
        "st_range": tuple(float(s) for s in st_range),
        "n_grid": int(n_grid),
        "rtol": float(rtol),
    }


def collapse_pairs(
    case: ThreeBodyCase,
    dry_restitution: float = 0.05,
    viscosity_factor: float = 0.01,
    model: Model | str = "simultaneous",
) -> tuple[Pair, Pair]:
    """A synthetic stress case for inelastic collapse: the case's films with a low e_d and a thin oil.

    Nearly dry, strongly inelastic impacts in a three-ball chain are the classical setting of
    inelastic collapse (McNamara & Young 1994: three equal balls collapse for e < 7 - 4 sqrt 3);
    the Table 2 cases themselves never reach the Zeno regime (their rebound counts stay below 4).
    """
    model = get_model(model) if isinstance(model, str) else model
    p12, p23 = build_pairs(case, model)
    return tuple(
        replace(p, dry_restitution=dry_restitution, viscosity=p.viscosity * viscosity_factor) for p in (p12, p23)
    )


def threshold_scan(
    pair12: Pair,
    pair23: Pair,
    model: Model | str,
    stokes,
    masses,
    parameter: str,
    values,
    options: SimultaneousOptions | None = None,
) -> dict:
    """Outcome and e_w as ``parameter`` ('agglomeration_threshold' or 'zeno_threshold') -> 0.

    Returns arrays (len(values), len(stokes)): outcome, e_w12, e_w23, n_rebounds (both films),
    n_contacts, capped.
    """
    if parameter not in ("agglomeration_threshold", "zeno_threshold"):
        raise CradleInputError("parameter", f"must be agglomeration_threshold or zeno_threshold, got {parameter!r}")
    model = get_model(model) if isinstance(model, str) else model
    base = simultaneous_options(options)
    v = np.asarray(stokes, dtype=float) * pair12.stokes_velocity
    out = {k: [] for k in ("outcome", "e_w12", "e_w23", "n_rebounds", "n_contacts", "capped")}
    for val in values:
        r = simultaneous(pair12, pair23, model, v, options=replace(base, **{parameter: float(val)}), masses=masses)
        out["outcome"].append(r.outcome)
        out["e_w12"].append(r.e_w12)
        out["e_w23"].append(r.e_w23)
        out["n_rebounds"].append(r.n_rebounds_12 + r.n_rebounds_23)
        out["n_contacts"].append(r.n_contacts_12 + r.n_contacts_23)
        out["capped"].append(r.capped)
    res = {k: np.array(x) for k, x in out.items()}
    res.update(values=np.asarray(values, dtype=float), stokes=np.asarray(stokes, dtype=float), parameter=parameter)
    return res


log = logging.getLogger("cradle.analysis.simultaneous")

#: Reference of the work-precision chart: Radau IIA at a far tighter tolerance than any row. The
#: compiled lane takes scipy's Radau steps (tested step for step) and its e_w agrees with scipy's at
#: these tolerances to ~1e-14, far below the chart's smallest error (~2e-12), in a few
#: hundredths of a second against scipy's ~9 s.
REFERENCE_OPTIONS = SimultaneousOptions(method="compiled_radau", rtol=1e-12, atol=1e-15)
#: When the repeated runs of a work-precision row stop (:mod:`cradle.analysis.timing`): its CPU time
#: is the mean over runs until their relative standard error is at most 5 %, and no run is added once
#: the row's runs have taken 0.5 s of CPU, so a row whose first run took that long is timed once, its
#: precision undecided (NaN): the scipy methods at tight tolerances, seconds per run, the job's
#: largest cost after the reference.
WORK_PRECISION_TIMING = TimingRule(precision=0.05, min_runs=1, max_runs=5, budget_s=0.5)


def work_precision(
    case: ThreeBodyCase,
    stokes,
    methods=("compiled_radau", "LSODA", "Radau", "BDF", "RK45"),
    rtols=(1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10),
    reference: SimultaneousOptions = REFERENCE_OPTIONS,
    p_gt: float = P_GT_DEFAULT,
    timing: TimingRule = WORK_PRECISION_TIMING,
) -> list[dict]:
    """The integrator's own work-precision: error in e_w against a tight-tolerance reference.

    One row per (method, rtol): largest |e_w - e_w,ref| over both pairs and all ``stokes``,
    the number of lanes whose outcome differs from the reference, CPU time per collision (s;
    the mean over the runs of ``timing``, with the relative standard error of that mean and
    the number of runs), and mean right-hand-side evaluations per collision. Errors and counts
    come from the first run; the reference is run once and not timed.
    """
    model = get_model("simultaneous")
    p12, p23 = build_pairs(case, model)
    v = np.asarray(stokes, dtype=float) * p12.stokes_velocity
    ref = simultaneous(p12, p23, model, v, p_gt=p_gt, options=reference, masses=case.particle_masses)
    rows = []
    with Progress(f"simultaneous work-precision {case.name}", len(methods) * len(rtols), "runs") as progress:
        for method in methods:
            # first call of a compiled method in a process loads (or compiles) it: not part of its cost
            simultaneous(
                p12,
                p23,
                model,
                v[:1],
                p_gt=p_gt,
                options=SimultaneousOptions(method=method, rtol=rtols[0]),
                masses=case.particle_masses,
            )
            for rtol in rtols:
                options = SimultaneousOptions(method=method, rtol=rtol)

                def run_once(opt=options):
                    res = simultaneous(p12, p23, model, v, p_gt=p_gt, options=opt, masses=case.particle_masses)
                    return res, float(np.sum(res.cpu_time))  # the row's CPU: the budget is per row

                r, t = repeat_until_precise(run_once, timing)
                if t.runs == 1 and timing.max_runs > 1:
                    log.info(
                        "simultaneous work-precision %s rtol %g: one run (%.3g s CPU, over the %g s budget); "
                        "its precision undecided",
                        method,
                        rtol,
                        t.mean_s,
                        timing.budget_s,
                    )
                err = max(np.max(np.abs(r.e_w12 - ref.e_w12)), np.max(np.abs(r.e_w23 - ref.e_w23)))
                rows.append(
                    dict(
                        method=method,
                        rtol=float(rtol),
                        error=float(err),
                        outcome_mismatches=int(np.sum(r.outcome != ref.outcome)),
                        cpu_per_collision=t.mean_s / v.size,
                        cpu_per_collision_relative_error=t.relative_error,
                        timed_runs=t.runs,
                        nfev_per_collision=float(np.mean(r.nfev)),
                        flagged=int(np.sum((r.solver_status != 0) | r.capped)),
                    )
                )
                progress.advance()
    return rows
