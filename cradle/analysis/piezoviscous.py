"""Model ehd-pv on the Table 2 cases: traced outcome sequences and St_c (three-body), the alpha band,
two-body e_w and St_c beside kd2006 and the current model, three-body e_w curves.

Sequences and St_c come from :func:`cradle.analysis.transitions.trace_outcomes` (log St grid,
bisection); two-body St_c from :func:`cradle.analysis.transitions.transitions` on the rebound flag.
Each three-body value is one simultaneous collision with both films resolved (0.1-0.7 s of CPU),
so the grids are coarse and explicit: a window narrower than one grid cell can be missed.
"""

from __future__ import annotations

import math
import time

import numpy as np

from cradle.analysis.boundaries import two_body_critical_stokes
from cradle.analysis.piezoviscous_alpha import GPA, alpha_sweep, film_history
from cradle.analysis.piezoviscous_grid import three_body_grid_error, two_body_grid_error
from cradle.analysis.piezoviscous_order import order_study
from cradle.analysis.transitions import sequence_over, series_evaluator, trace_outcomes, transitions
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import build_pairs, build_two_body_pair, criteria_for, get_model
from cradle.physics.parameters import OUTCOME_NAMES, ThreeBodyCase, TwoBodyCase
from cradle.progress import Progress, chunks, counting
from cradle.solvers.collide import collide
from cradle.solvers.ehd.piezoviscous import PiezoviscousSettings, three_body_evaluator
from cradle.solvers.registry import get_solver, solve_pair
from cradle.solvers.series import stokes_number

#: lower end of the St range searched for the St_c of each film alone
ISOLATED_ST_MIN = 1e-3

#: the alpha values of a band: the ends of the oil's reported range and its nominal value
ALPHA_POINTS = ("low", "nominal", "high")


def alpha_values(oil) -> dict[str, float]:
    """alpha (1/Pa) at the low end, nominal value and high end of the oil's range (NaN when absent)."""
    lo, hi = oil.pressure_viscosity_range or (math.nan, math.nan)
    return {"low": float(lo), "nominal": float(oil.pressure_viscosity), "high": float(hi)}


def _traced(evaluate, st_range, n_grid, rtol, st_lo, st_hi) -> dict:
    tr = trace_outcomes(evaluate, tuple(st_range), n_grid, rtol)
    return {
        "first": OUTCOME_NAMES[int(tr["first"])],
        "full": tr["sequence"],
        "in_range": sequence_over(tr["first"], [(t.stokes, t.after) for t in tr["transitions"]], st_lo, st_hi),
        "st_c12": float(tr["st_c12"]),
        "st_c23": float(tr["st_c23"]),
        "transitions": [(t.stokes, OUTCOME_NAMES[t.after]) for t in tr["transitions"]],
    }


def case_row(case: ThreeBodyCase, cfg) -> dict:
    """One Table 2 case under ehd-pv (nominal alpha, and the alpha band when configured) beside the
    series model (current, closed form, p_gt = 5.5e8 Pa) traced over the same St range."""
    st_lo, st_hi = (float(s) for s in stokes_number(case, np.asarray(case.velocity_range)))
    alphas = alpha_values(case.oil)
    row = {
        "case": case.name,
        "label": case.label,
        "viscosity_cP": case.viscosity_cP,
        "st_exp_min": st_lo,
        "st_exp_max": st_hi,
        "experimental": tuple(case.experimental_outcomes),
        "law": cfg.law,
        "alpha_per_Pa": alphas,
        "alpha_status": case.oil.pressure_viscosity_status,
        "alpha_source": case.oil.pressure_viscosity_source,
        "st_range": list(cfg.st_range),
        "n_grid": cfg.n_grid,
        "rtol": cfg.rtol,
        "alpha_band_n_grid": cfg.alpha_band_n_grid,
    }
    ser = _traced(series_evaluator(case, "current", P_GT_DEFAULT), cfg.st_range, 400, 1e-6, st_lo, st_hi)
    row["series"] = ser
    row["ehd_pv"] = {}
    n = cpu = 0
    flagged = []
    for point in ALPHA_POINTS:
        if point != "nominal" and not cfg.alpha_band:
            continue
        lanes: list = []
        timing: list = []
        ev = three_body_evaluator(
            case, options=PiezoviscousSettings(law=cfg.law, alpha_per_Pa=alphas[point]), flagged=lanes, timing=timing
        )
        grid = cfg.n_grid if point == "nominal" else cfg.alpha_band_n_grid
        # the bisection decides how many speeds it needs: the lines give the count and rate so far
        with Progress(f"ehd-pv {case.name}, {point} alpha: St trace", None, "speeds") as progress:
            row["ehd_pv"][point] = _traced(counting(ev, progress), cfg.st_range, grid, cfg.rtol, st_lo, st_hi)
        row["ehd_pv"][point].update(
            flagged=len(lanes),
            law=cfg.law,
            alpha_per_GPa=float(f"{alphas[point] * GPA:.12g}"),
            n_grid=int(grid),
            n_collisions=len(timing),
            cpu_s=float(sum(timing)),
        )
        n, cpu = n + len(timing), cpu + sum(timing)
        flagged += [(point, s, why) for s, why, _ in lanes]
    row.update(
        n_collisions=n,
        cpu_s=cpu,
        cpu_per_collision_s=cpu / n if n else math.nan,
        flagged=len(flagged),
        flagged_lanes=flagged,
    )
    if cfg.alpha_sweep:
        # the band's traces are swept points too (same law and alpha): not run twice
        row["alpha_sweep"] = alpha_sweep(case, cfg, st_lo, st_hi, traced=row["ehd_pv"])
        row["order_study"] = order_study(case, cfg, st_lo, st_hi)
        row["order_study"]["isolated_films"] = isolated_films(case, cfg)
    if cfg.grid_error and case.name in cfg.grid_error_cases:
        nom = row["ehd_pv"]["nominal"]
        row["grid_error"] = three_body_grid_error(case, cfg, nom["st_c12"], nom["st_c23"], st_lo, st_hi)
    return row


def _two_body_evaluator(case: TwoBodyCase, model: str, alpha: float | None, law: str, progress: Progress | None = None):
    """St -> (agglomerated flag, e_w, status) of a two-body case under ``model`` (speeds counted in ``progress``)."""
    return _pair_evaluator(build_two_body_pair(case, get_model(model)), model, alpha, law, progress)


def _pair_evaluator(pair, model: str, alpha: float | None, law: str, progress: Progress | None = None):
    """St -> (agglomerated flag, e_w, status) of one pair under ``model``."""
    m = get_model(model)
    K = pair.stokes_velocity
    if model == "ehd-pv":
        crit, opts = None, PiezoviscousSettings(law=law, alpha_per_Pa=alpha)
    elif get_solver(m.solver).exact:
        crit, opts = criteria_for(pair, m, P_GT_DEFAULT), None
    else:
        crit, opts = None, None

    def run(st):
        st = np.atleast_1d(np.asarray(st, dtype=float))
        r = solve_pair(pair, crit, st * K, solver=m.solver, options=opts, final_gap=False)
        return r.agglomerated.astype(np.int8), r.e_w, r.status

    return run if progress is None else counting(run, progress)


def two_body_st_c(
    case: TwoBodyCase,
    model: str,
    cfg,
    alpha: float | None = None,
    st_range=(0.3, 100.0),
    n_grid: int = 16,
    progress: Progress | None = None,
    failed: list | None = None,
) -> float:
    """First St at which the pair rebounds (NaN: never in ``st_range``); closed-form models through
    :func:`cradle.analysis.boundaries.two_body_critical_stokes`, EHD models by bisection of the
    rebound flag with :func:`cradle.analysis.transitions.transitions` to ``cfg.rtol``.

    A collision whose solver status is not ok counts as agglomerated in the search (its e_w is
    no value); ``failed``, if given, gets the St of every such collision, so that the caller
    flags the St_c it found."""
    if get_solver(get_model(model).solver).exact:
        return float(two_body_critical_stokes(case, model, P_GT_DEFAULT, st_range, 400, 1e-10))
    pair = build_two_body_pair(case, get_model(model))
    return pair_st_c(pair, model, cfg, alpha, st_range, n_grid, progress, failed)


def pair_st_c(
    pair,
    model: str,
    cfg,
    alpha: float | None = None,
    st_range=(0.3, 100.0),
    n_grid: int = 16,
    progress: Progress | None = None,
    failed: list | None = None,
) -> float:
    """:func:`two_body_st_c` of one pair under an EHD model (its own St): the first St of rebound
    by bisection of the rebound flag; failed collisions counted as agglomerated and listed in ``failed``."""
    evaluate = _pair_evaluator(pair, model, alpha, cfg.law, progress)

    def run(st):
        out = evaluate(st)
        if failed is not None:
            bad = np.asarray(out[2]) != 0
            failed.extend(float(s) for s in np.atleast_1d(np.asarray(st, dtype=float))[bad])
        return out

    first = int(run(st_range[0])[0][0])
    if first == 0:
        return float(st_range[0])
    for t in transitions(lambda s: run(s)[0], *st_range, n_grid=n_grid, rtol=cfg.rtol):
        if t.before == 1 and t.after == 0:
            return float(t.upper)
    return math.nan


def isolated_films(case: ThreeBodyCase, cfg) -> dict:
    """Each film of a three-body case alone: the two-body St_c (its own pair St, first collision)
    of the 1-2 film and of the 2-3 film (without the bridge liquid: the two-body film starts at
    its layer edge), isoviscous (model kd2006) and under ehd-pv at the oil's nominal alpha; with
    the failed collisions of each search (counted as agglomerated, flagged)."""
    p12, p23 = build_pairs(case, get_model("ehd-pv"), x_f23=case.x0_23)
    # the thin 2-3 film rebounds at far lower St than the traced range starts: searched from 1e-3
    st_range = (ISOLATED_ST_MIN, float(cfg.st_range[1]))
    out: dict = {"st_c": {}, "failed": {}, "st_range": list(st_range)}
    t0 = time.process_time()
    for model, alpha in (("kd2006", None), ("ehd-pv", float(case.oil.pressure_viscosity))):
        for name, pair in (("12", p12), ("23", p23)):
            failed: list = []
            st = pair_st_c(pair, model, cfg, alpha, st_range, failed=failed)
            # rebounding at the range's lower end: St_c lies below it, not a value
            out["st_c"][f"{model}_{name}"] = st if st > st_range[0] else math.nan
            out["failed"][f"{model}_{name}"] = len(failed)
    out["cpu_s"] = time.process_time() - t0
    return out


def two_body_curves(case: TwoBodyCase, cfg) -> dict:
    """Figure 7 analogue: e_w against St per model, St_c per model, and ehd-pv's St_c over the alpha band."""
    g = cfg.two_body_stokes
    st = np.linspace(g.min, g.max, g.count)
    alphas = alpha_values(case.oil)
    out = {
        "case": case.name,
        "label": case.label,
        "viscosity_cP": case.viscosity_cP,
        "stokes": st.tolist(),
        "models": list(cfg.two_body_models),
        "e_w": {},
        "status": {},
        "st_c": {},
        "alpha_per_Pa": alphas,
        "ehd_pv_st_c_band": {},
        "st_c_failed": {},
        "ehd_pv_st_c_band_failed": {},
    }
    t0 = time.process_time()
    # curves and bisections of every model: how many speeds in all is known only at the end
    with Progress(f"two-body {case.name}: curves and St_c", None, "speeds") as progress:
        for model in cfg.two_body_models:
            alpha = alphas["nominal"] if model == "ehd-pv" else None
            _, e_w, status = _two_body_evaluator(case, model, alpha, cfg.law, progress)(st)
            out["e_w"][model] = [float(x) for x in e_w]
            out["status"][model] = [int(x) for x in status]
            failed: list = []
            out["st_c"][model] = two_body_st_c(case, model, cfg, alpha, progress=progress, failed=failed)
            out["st_c_failed"][model] = len(failed)
        for point in ALPHA_POINTS:
            if point == "nominal":
                out["ehd_pv_st_c_band"][point] = out["st_c"].get("ehd-pv", math.nan)
                out["ehd_pv_st_c_band_failed"][point] = out["st_c_failed"].get("ehd-pv", 0)
            elif cfg.alpha_band:
                failed = []
                out["ehd_pv_st_c_band"][point] = two_body_st_c(
                    case, "ehd-pv", cfg, alphas[point], progress=progress, failed=failed
                )
                out["ehd_pv_st_c_band_failed"][point] = len(failed)
    st_c = out["st_c"].get("ehd-pv", math.nan)
    if math.isfinite(st_c):  # the film history just above St_c (the figure of the St_c shift)
        out["film_history"] = film_history(case, cfg.law, alphas["nominal"], 1.05 * st_c)
    if cfg.grid_error:
        out["grid_error"] = two_body_grid_error(case, cfg)
    out["cpu_s"] = time.process_time() - t0
    return out


def three_body_curves(case: ThreeBodyCase, cfg) -> dict:
    """Figure 8 analogue: e_w,12, e_w,23 and outcome against St, ehd-pv (nominal alpha) and the
    series model (current, closed form)."""
    g = cfg.three_body_stokes
    st = np.linspace(g.min, g.max, g.count)
    K = build_pairs(case, get_model("ehd-pv"))[0].stokes_velocity
    out = {"case": case.name, "label": case.label, "stokes": st.tolist()}
    t0 = time.process_time()
    settings = PiezoviscousSettings(law=cfg.law)
    with Progress(f"three-body {case.name}: ehd-pv e_w curve", st.size, "speeds") as progress:
        # the speeds are independent: in chunks, each reported as it ends
        pv = [collide(case, "ehd-pv", st[sl] * K, options=settings) for sl in chunks(st.size, progress)]
    out["cpu_s"] = time.process_time() - t0
    ser = [collide(case, "current", st * build_pairs(case, get_model("current"))[0].stokes_velocity)]
    for name, parts in (("ehd-pv", pv), ("current", ser)):

        def joined(key, parts=parts):
            return np.concatenate([np.asarray(getattr(r, key)) for r in parts])

        out[name] = {
            "e_w12": [float(x) for x in joined("e_w12")],
            "e_w23": [float(x) for x in joined("e_w23")],
            "outcome": [OUTCOME_NAMES[int(c)] for c in joined("outcome")],
            "flagged": int(np.sum((joined("solver_status") != 0) | joined("capped"))),
        }
    return out
