"""Regime-map boundaries and critical-Stokes tables for the figures (Figures 5-12).

A regime map (Figure 6: x_f,2-3 against St; Figure 9: p_gt against St) is a
set of rows, one per value of the swept parameter. Along each row the outcome
changes at a few Stokes numbers; each is traced by bracketing on a log St grid
and refinement to ``rtol`` relative (:func:`cradle.analysis.transitions.trace_rows`,
vectorised over rows: one model call per step evaluates every open bracket of
every row), so the boundary curves are exact to that tolerance instead of the
jagged edge of a coarse grid (the paper's Figure 6 remarks on its jagged lines).

The maps and tables come back as :class:`cradle.cf.DatasetParts` (arrays and global attributes);
:func:`cradle.io.analysis_datasets.dataset_from_parts` makes them CF Datasets, each variable's
attributes from :mod:`cradle.io.variables`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import xarray as xr

from cradle.analysis.transitions import (
    PAIRS,
    first_separation,
    pair_critical_stokes,
    series_row_evaluator,
    trace_rows,
    traced_sequence,
)
from cradle.cf import DatasetParts, cf_attrs
from cradle.physics.constants import P_GT_DEFAULT, P_GT_RANGE
from cradle.physics.models import Model, build_pairs, build_two_body_pair, criteria_for, get_model
from cradle.physics.parameters import OUTCOME_NAMES, ThreeBodyCase, TwoBodyCase
from cradle.progress import Progress
from cradle.solvers.registry import get_solver


def _case_attrs(case: ThreeBodyCase) -> dict:
    v_lo, v_hi = case.velocity_range
    K = build_pairs(case, get_model("current"))[0].stokes_velocity
    return {
        "case": case.name,
        "case_label": case.label,
        "viscosity_Pa_s": case.oil.viscosity,
        "material": case.material.name,
        "x0_12_m": case.x0_12,
        "x0_23_m": case.x0_23,
        "x_excess_23_m": case.x_excess_23,
        "experimental_velocity_min_m_s": v_lo,
        "experimental_velocity_max_m_s": v_hi,
        "experimental_stokes_min": v_lo / K,
        "experimental_stokes_max": v_hi / K,
        "experimental_outcomes": ",".join(case.experimental_outcomes),
        "paper_predicted_outcomes": ",".join(case.paper_predicted_outcomes),
        "stokes_velocity_m_s": K,
    }


def regime_boundaries(
    case: ThreeBodyCase,
    model: Model | str,
    sweep: str,
    values: Sequence[float],
    *,
    p_gt: float = P_GT_DEFAULT,
    x_f23: float | None = None,
    st_range: tuple[float, float] = (0.1, 100.0),
    n_grid: int = 200,
    rtol: float = 1e-10,
    study: str = "",
) -> DatasetParts:
    """Traced outcome boundaries of ``case`` along St, one row per value of ``sweep``.

    ``sweep`` is ``'x_f23'`` (m, the 2-3 final gap, Figure 6) or ``'p_gt'``
    (Pa, Figure 9). The other parameter is held at ``p_gt`` / ``x_f23``.
    """
    model = get_model(model) if isinstance(model, str) else model
    values = np.asarray(values, dtype=float)
    if values.ndim != 1 or values.size == 0:
        raise ValueError(f"{sweep} values must be a non-empty 1-D list, got {values!r}")
    if sweep == "x_f23":
        evaluate, _, _ = series_row_evaluator(case, model, p_gt, values)
    elif sweep == "p_gt":
        evaluate, _, _ = series_row_evaluator(case, model, values, x_f23)
    else:
        raise ValueError(f"sweep must be 'x_f23' or 'p_gt', got {sweep!r}")
    first, found = trace_rows(evaluate, values.size, st_range[0], st_range[1], n_grid=n_grid, rtol=rtol)
    n_tr = max([len(t) for t in found] + [1])
    st_lo = np.full((values.size, n_tr), np.nan)
    st_hi = np.full((values.size, n_tr), np.nan)
    before = np.full((values.size, n_tr), -1, np.int8)
    after = np.full((values.size, n_tr), -1, np.int8)
    for r, tr in enumerate(found):
        for k, (a, b, c0, c1) in enumerate(tr):
            st_lo[r, k], st_hi[r, k], before[r, k], after[r, k] = a, b, c0, c1
    return DatasetParts(
        "boundaries",
        {
            "stokes_lower": ((sweep, "transition"), st_lo),
            "stokes_upper": ((sweep, "transition"), st_hi),
            "outcome_before": ((sweep, "transition"), before),
            "outcome_after": ((sweep, "transition"), after),
            "outcome_first": ((sweep,), first.astype(np.int8)),
            "n_transitions": ((sweep,), np.array([len(t) for t in found], np.int32)),
        },
        {
            sweep: (sweep, values),
            "transition": ("transition", np.arange(n_tr)),
        },
        {
            **cf_attrs(
                f"traced regime boundaries of {case.name} along St, swept over {sweep}",
                "cradle.analysis.boundaries.regime_boundaries",
                study,
            ),
            "model": model.name,
            "solver": "closed_form",
            "sweep": sweep,
            "p_gt_Pa": float(p_gt) if sweep == "x_f23" else math.nan,
            "x_f23_m": (float(x_f23) if x_f23 is not None else (case.x_excess_23 if model.bridge else case.x0_23))
            if sweep == "p_gt"
            else math.nan,
            "st_min": float(st_range[0]),
            "st_max": float(st_range[1]),
            "n_grid": int(n_grid),
            "rtol": float(rtol),
            **_case_attrs(case),
        },
    )


def sequences_from_boundaries(ds: xr.Dataset) -> list[tuple[str, ...]]:
    """The outcome sequence of every row of a :func:`regime_boundaries` dataset."""
    n = ds.n_transitions.values
    return [
        traced_sequence(ds.outcome_first.values[r], ds.outcome_after.values[r, : int(n[r])])
        for r in range(ds.sizes[ds.attrs["sweep"]])
    ]


def case_sequence(
    case: ThreeBodyCase,
    model: Model | str = "current",
    p_gt: float = P_GT_DEFAULT,
    x_f23: float | None = None,
    st_range: tuple[float, float] = (0.1, 100.0),
    n_grid: int = 200,
    rtol: float = 1e-8,
) -> tuple[tuple[str, ...], list[tuple[float, float, int, int]]]:
    """Outcome sequence of one case along St, with its traced transitions."""
    model = get_model(model) if isinstance(model, str) else model
    x = case.x_excess_23 if (x_f23 is None and model.bridge) else (case.x0_23 if x_f23 is None else x_f23)
    evaluate, _, _ = series_row_evaluator(case, model, p_gt, [x])
    first, found = trace_rows(evaluate, 1, *st_range, n_grid=n_grid, rtol=rtol)
    return traced_sequence(first[0], [t.after for t in found[0]]), found[0]


def two_body_critical_stokes(
    case: TwoBodyCase,
    model: Model | str,
    p_gt: float = P_GT_DEFAULT,
    st_range: tuple[float, float] = (1e-2, 1e3),
    n_grid: int = 400,
    rtol: float = 1e-10,
) -> float:
    """St_c of a two-body case (closed-form solver): the first St at which the pair rebounds.

    :func:`cradle.analysis.transitions.pair_critical_stokes`, refined by 16-section.
    """
    model = get_model(model) if isinstance(model, str) else model
    pair = build_two_body_pair(case, model)
    return pair_critical_stokes(pair, criteria_for(pair, model, p_gt), st_range, n_grid, rtol, n_inner=15)


def critical_table(
    cases: Sequence[ThreeBodyCase],
    models: Sequence[str],
    p_gt: float = P_GT_DEFAULT,
    st_range: tuple[float, float] = (1e-2, 1e3),
    n_grid: int = 400,
    rtol: float = 1e-10,
    study: str = "",
) -> DatasetParts:
    """St_c,1-2 and St_c,2-3 (first departure from agglomeration of each pair) per case and model,
    with the traced outcome changes along St (for the outcome strips of the figures)."""
    names = [c.name for c in cases]
    st = np.full((len(cases), len(models), 2), np.nan)
    K = np.empty(len(cases))
    trans: dict[tuple[int, int], list] = {}
    first = np.zeros((len(cases), len(models)), np.int8)
    with Progress("critical St table", len(cases) * len(models), "case-model pairs") as progress:
        for i, case in enumerate(cases):
            K[i] = build_pairs(case, get_model("current"))[0].stokes_velocity
            for j, m in enumerate(models):
                seq, tr = case_sequence(case, m, p_gt, st_range=st_range, n_grid=n_grid, rtol=rtol)
                first[i, j] = OUTCOME_NAMES.index(seq[0])
                st[i, j] = [first_separation(first[i, j], tr, p, st_range[0]) for p in PAIRS]
                trans[i, j] = tr
                progress.advance()
    n_tr = max([len(t) for t in trans.values()] + [1])
    t_st = np.full((len(cases), len(models), n_tr), np.nan)
    t_after = np.full((len(cases), len(models), n_tr), -1, np.int8)
    n_t = np.zeros((len(cases), len(models)), np.int32)
    for (i, j), tr in trans.items():
        n_t[i, j] = len(tr)
        for k, (a, b, _, c1) in enumerate(tr):
            t_st[i, j, k], t_after[i, j, k] = math.sqrt(a * b), c1
    attrs = [_case_attrs(c) for c in cases]
    coords = {
        "case": ("case", names),
        "model": ("model", list(models)),
        "viscosity": ("case", [a["viscosity_Pa_s"] for a in attrs]),
        "material": ("case", [a["material"] for a in attrs]),
        "dry_restitution": ("case", [c.material.dry_restitution for c in cases]),
        "x0_12": ("case", [c.x0_12 for c in cases]),
        "x0_23": ("case", [c.x0_23 for c in cases]),
        "x_excess_23": ("case", [c.x_excess_23 for c in cases]),
        "transition": ("transition", np.arange(n_tr)),
    }
    return DatasetParts(
        "critical",
        {
            "st_c12": (("case", "model"), st[..., 0]),
            "st_c23": (("case", "model"), st[..., 1]),
            "v_c12": (("case", "model"), st[..., 0] * K[:, None]),
            "v_c23": (("case", "model"), st[..., 1] * K[:, None]),
            "outcome_first": (("case", "model"), first),
            "n_transitions": (("case", "model"), n_t),
            "transition_stokes": (("case", "model", "transition"), t_st),
            "transition_after": (("case", "model", "transition"), t_after),
        },
        coords,
        {
            **cf_attrs(
                "critical Stokes numbers per case and model", "cradle.analysis.boundaries.critical_table", study
            ),
            "solver": "closed_form",
            "p_gt_Pa": float(p_gt),
            "st_min": float(st_range[0]),
            "st_max": float(st_range[1]),
            "n_grid": int(n_grid),
            "rtol": float(rtol),
        },
    )


def two_body_critical_table(
    cases: Sequence[TwoBodyCase],
    models: Sequence[str],
    p_gt: float = P_GT_DEFAULT,
    st_range: tuple[float, float] = (1e-2, 1e3),
    n_grid: int = 400,
    rtol: float = 1e-10,
    study: str = "",
) -> DatasetParts:
    """St_c of two-body cases per model (closed-form models only; others NaN and named in attrs)."""
    st = np.full((len(cases), len(models)), np.nan)
    skipped = []
    for j, m in enumerate(models):
        if not get_solver(get_model(m).solver).exact:
            skipped.append(m)
            continue
        for i, case in enumerate(cases):
            st[i, j] = two_body_critical_stokes(case, m, p_gt, st_range, n_grid, rtol)
    return DatasetParts(
        "two_body_critical",
        {"st_c": (("case", "model"), st)},
        {
            "case": ("case", [c.name for c in cases]),
            "model": ("model", list(models)),
        },
        {
            **cf_attrs(
                "two-body critical Stokes numbers per case and model",
                "cradle.analysis.boundaries.two_body_critical_table",
                study,
            ),
            "solver": "closed_form",
            "p_gt_Pa": float(p_gt),
            "not_computed": ",".join(skipped),
            "not_computed_reason": "St_c is traced with the closed-form solver only; these models take another solver",
        },
    )


# --------------------------------------------------------------------------- figure data from config


def _grid_rows(axis, extra: Sequence[float], scale: float = 1.0) -> np.ndarray:
    """Log-spaced rows of ``axis`` (``min``, ``max``, ``count``: a validated
    :class:`cradle.config.checks.Axis`) with the ``extra`` values added exactly (SI after ``scale``)."""
    lo, hi = float(axis.min) * scale, float(axis.max) * scale
    rows = np.concatenate([np.geomspace(lo, hi, int(axis.count)), [x for x in extra if lo <= x <= hi]])
    return np.unique(rows)


def fig06_data(library, cfg, study: str = "figures") -> DatasetParts:
    """Figure 6 boundaries: x_f,2-3 rows (log) including x_0,2-3 and x_excess,2-3 exactly
    (``cfg``: :class:`cradle.config.figures.Fig06Settings`)."""
    case = library.case(cfg.case)
    rows = _grid_rows(cfg.x_f23_um, [case.x0_23, case.x_excess_23], 1e-6)
    s = cfg.stokes
    return regime_boundaries(
        case,
        cfg.model,
        "x_f23",
        rows,
        p_gt=float(cfg.p_gt_Pa),
        st_range=(float(s.st_range[0]), float(s.st_range[1])),
        n_grid=int(s.n_grid),
        rtol=float(s.rtol),
        study=study,
    )


def fig09_data(library, cfg, study: str = "figures") -> DatasetParts:
    """Figure 9 boundaries: p_gt rows (log) including 3e8 Pa, the reported range and the default
    (``cfg``: :class:`cradle.config.figures.Fig09Settings`)."""

    case = library.case(cfg.case)
    rows = _grid_rows(cfg.p_gt_Pa, [3e8, P_GT_RANGE[0], P_GT_DEFAULT, P_GT_RANGE[1]])
    s = cfg.stokes
    return regime_boundaries(
        case,
        cfg.model,
        "p_gt",
        rows,
        st_range=(float(s.st_range[0]), float(s.st_range[1])),
        n_grid=int(s.n_grid),
        rtol=float(s.rtol),
        study=study,
    )
