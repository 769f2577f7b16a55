"""Regime maps at scale and a vectorised critical-Stokes tracer.

``regime_map`` evaluates the three-body series model (closed form) on a full
St x p_gt grid, e.g. 1000 x 1000 points for lµ_cs_tn. Every point is a real
series evaluation; nothing is interpolated. The grid's points, St-major, are
cut into chunks of lanes (one call of the closed form's series kernel each:
chunks of ~1e5 lanes keep the working set small) and the lanes of each chunk run
in parallel on the threads of the compiled closed form
(cradle/solvers/closed_form/kernel.py), one per core. The kernel takes each
point's St from the St axis and its p_gt from the p_gt axis, the glass-transition
thresholds once per p_gt column rather than per point, and writes the results
straight into the map's arrays.

``trace_critical_stokes`` finds St_c,1-2 and St_c,2-3 (the first St at which
each pair is no longer agglomerated, as :func:`cradle.analysis.transitions.critical_stokes`
defines them) for many rows at once with the same bracketing and bisection
(:func:`cradle.analysis.transitions.first_departure`): one vectorised grid
evaluation over all rows, then every bracket of every row and both pairs is
bisected together. Rows may differ in p_gt and in x_f,2-3
(:func:`cradle.analysis.transitions.series_row_evaluator`).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field

import numpy as np

from cradle.analysis.transitions import (
    PAIRS,
    check_stokes_range,
    first_departure,
    pair_separated,
    series_row_evaluator,
)
from cradle.cf import DatasetParts, cf_attrs
from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.inputs import integer
from cradle.physics.models import Model, build_pairs, criteria_for, get_model
from cradle.physics.parameters import ThreeBodyCase
from cradle.progress import Progress
from cradle.solvers.compiled.threads import threads
from cradle.solvers.registry import get_solver

#: Lanes per vectorised series call in a regime map.
DEFAULT_CHUNK = 100_000


def available_cores() -> int:
    """Cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@dataclass
class RegimeMap:
    """Outcome of the series model on an St x p_gt grid (arrays shaped (n_st, n_p_gt))."""

    case: str
    model: str
    stokes: np.ndarray  # St of the 1-2 pair (eq 1)
    p_gt: np.ndarray  # glass-transition pressure, Pa (absolute)
    x_f23: float  # final 2-3 gap, m
    outcome: np.ndarray  # int8 into OUTCOME_NAMES
    e_w12: np.ndarray
    e_w23: np.ndarray
    n_collisions: np.ndarray
    capped: np.ndarray  # bool: lane hit max_collisions
    solver_status: np.ndarray  # int8 into cradle.solvers.base.STATUS_NAMES
    elapsed_s: float = math.nan
    workers: int = 1  # threads of the compiled kernel
    messages: list[str] = field(default_factory=list)

    def parts(self, study: str = "") -> DatasetParts:
        """The map's arrays and global attributes (:func:`cradle.io.analysis_datasets.regime_map_dataset`
        makes them a CF Dataset)."""
        dims = ("stokes", "p_gt")
        return DatasetParts(
            "regime_map",
            {
                "outcome": (dims, self.outcome),
                "e_w12": (dims, self.e_w12),
                "e_w23": (dims, self.e_w23),
                "n_collisions": (dims, self.n_collisions),
                "capped": (dims, self.capped.astype(np.int8)),
                "solver_status": (dims, self.solver_status),
            },
            {
                "stokes": ("stokes", self.stokes),
                "p_gt": ("p_gt", self.p_gt),
            },
            {
                **cf_attrs(f"regime map of {self.case} over St and p_gt", "cradle.analysis.regime.regime_map", study),
                "case": self.case,
                "model": self.model,
                "solver": "closed_form",
                "x_f23_m": float(self.x_f23),
                "elapsed_s": float(self.elapsed_s),
                "workers": int(self.workers),
            },
        )


#: The map's arrays: name -> dtype (the series kernel's fields of the same names).
_MAP_FIELDS = {
    "outcome": np.int8,
    "e_w12": np.float64,
    "e_w23": np.float64,
    "n_collisions": np.int32,
    "capped": np.bool_,
    "solver_status": np.int8,
}


def _check_grid(name: str, values, positive: bool = True) -> np.ndarray:
    a = np.atleast_1d(np.asarray(values, dtype=float))
    if a.ndim != 1 or a.size == 0:
        raise CradleInputError(name, f"must be a non-empty 1-D list of numbers, got shape {a.shape}")
    if not np.all(np.isfinite(a)) or (positive and not np.all(a > 0)):
        raise CradleInputError(name, f"values must be finite and positive, got {a[~(np.isfinite(a) & (a > 0))][0]!r}")
    return a


def regime_map(
    case: ThreeBodyCase,
    model: Model | str = "current",
    stokes=None,
    p_gt=None,
    x_f23: float | None = None,
    chunk: int | None = None,
    workers: int | None = None,
    max_collisions: int = 500,
) -> RegimeMap:
    """Outcome of the series model (closed form) at every (St, p_gt) of a grid.

    ``stokes`` (default 1000 log-spaced values in [0.1, 100]) and ``p_gt``
    (Pa, default 1000 log-spaced values in [1e8, 1e9]) are 1-D axes.
    ``workers``: threads of the compiled kernel (default: one per available core).
    ``chunk``: lanes per call of the series kernel (default: at most ``DEFAULT_CHUNK``).
    Lanes that hit ``max_collisions`` or whose root finding did not converge are
    counted in ``messages`` (and flagged per point in ``capped``/``solver_status``).
    """
    model = get_model(model) if isinstance(model, str) else model
    if not get_solver(model.solver).solves_three_body:
        raise CradleInputError("model", f"model {model.name!r} has no three-body closed form")
    st = _check_grid("stokes", np.geomspace(0.1, 100.0, 1000) if stokes is None else stokes)
    pg = _check_grid("p_gt", np.geomspace(1e8, 1e9, 1000) if p_gt is None else p_gt)
    workers = available_cores() if workers is None else int(workers)
    if workers < 1:
        raise CradleInputError("workers", f"must be >= 1, got {workers!r}")
    if chunk is None:
        chunk = min(DEFAULT_CHUNK, st.size * pg.size)
    if int(chunk) < 1:
        raise CradleInputError("chunk", f"must be a positive number of lanes, got {chunk!r}")
    max_collisions = integer("max_collisions", max_collisions, minimum=2)
    p12, p23 = build_pairs(case, model, x_f23=x_f23)
    crits = (criteria_for(p12, model, pg), criteria_for(p23, model, pg))  # validates the whole p_gt axis
    v_rows = st * p12.stokes_velocity
    if not np.all(np.isfinite(v_rows)):
        raise CradleInputError("stokes", f"St {st[~np.isfinite(v_rows)][0]!r} gives an impact speed beyond float range")
    series_grid = get_solver("closed_form").function("series_grid")
    n = st.size * pg.size
    chunk = int(chunk)
    arrays = {name: np.empty((st.size, pg.size), dtype) for name, dtype in _MAP_FIELDS.items()}
    flat = {name: a.reshape(-1) for name, a in arrays.items()}  # views: a chunk of points is a slice
    t0 = time.perf_counter()
    with threads(workers) as workers, Progress(f"regime map {case.name} {model.name}", n, "points") as progress:
        for a in range(0, n, chunk):
            b = min(a + chunk, n)
            out = {name: f[a:b] for name, f in flat.items()}
            series_grid(p12, p23, *crits, v_rows, pg.size, a, b - a, case.particle_masses, max_collisions, out)
            progress.advance(b - a)
    elapsed = time.perf_counter() - t0
    outcome, e12, e23, ncoll, capped, status = arrays.values()
    messages = []
    if capped.any():
        messages.append(
            f"{int(capped.sum())} point(s) reached max_collisions={max_collisions}: outcome is the state at the cap"
        )
    if (status != 0).any():
        messages.append(f"{int((status != 0).sum())} point(s) with solver status != ok")
    return RegimeMap(
        case=case.name,
        model=model.name,
        stokes=st,
        p_gt=pg,
        x_f23=p23.film.x_f,
        outcome=outcome,
        e_w12=e12,
        e_w23=e23,
        n_collisions=ncoll,
        capped=capped,
        solver_status=status,
        elapsed_s=elapsed,
        workers=workers,
        messages=messages,
    )


# ---------------------------------------------------------------------------- critical-St tracer


def trace_critical_stokes(
    case: ThreeBodyCase,
    model: Model | str = "current",
    p_gt=P_GT_DEFAULT,
    x_f23=None,
    st_range: tuple[float, float] = (1e-2, 1e3),
    n_grid: int = 400,
    rtol: float = 1e-10,
    maxiter: int = 200,
) -> dict[str, np.ndarray]:
    """St_c,1-2 and St_c,2-3 for every row of (p_gt, x_f23), broadcast together.

    :func:`cradle.analysis.transitions.first_departure` over all rows and both
    pairs at once, with the grid and bisection of
    :func:`cradle.analysis.transitions.critical_stokes` (NaN where the pair stays
    agglomerated over ``st_range`` or is already separated at its lower end: with the
    search held to ``st_range``, never an end of the range). Returns ``{'st_c12', 'st_c23', 'p_gt', 'x_f23'}`` as 1-D arrays over
    rows, ``x_f23`` NaN meaning the model's default film.
    """
    model = get_model(model) if isinstance(model, str) else model
    check_stokes_range(st_range, n_grid, rtol)
    evaluate, p_rows, xf_rows = series_row_evaluator(case, model, p_gt, x_f23)
    st = first_departure(
        evaluate, p_rows.size, [pair_separated(p) for p in PAIRS], st_range, n_grid, rtol, maxiter=maxiter
    )
    st = np.where(st == st_range[0], np.nan, st)  # separated at the lower end: St_c below the range, undecided
    result = {f"st_c{p}": st[j] for j, p in enumerate(PAIRS)}
    result["p_gt"] = p_rows
    result["x_f23"] = xf_rows
    return result


# ---------------------------------------------------------------------------- config and dataset


def regime_study(entry, library, study: str = ""):
    """Run one regime-map study: the map and the traced critical St over p_gt rows.

    ``entry``: the validated settings of one map (attributes ``case``, ``model``, ``stokes``,
    ``p_gt`` in Pa, ``trace_rows``; :class:`cradle.config.regime.RegimeMapSettings`).
    Returns (RegimeMap, trace dict, :class:`cradle.cf.DatasetParts` of both:
    :func:`cradle.io.analysis_datasets.dataset_from_parts` makes them a CF Dataset)."""
    case = library.case(entry.case)
    rm = regime_map(case, entry.model, entry.stokes, entry.p_gt)
    p_rows = np.geomspace(entry.p_gt[0], entry.p_gt[-1], entry.trace_rows)
    t0 = time.perf_counter()
    tr = trace_critical_stokes(case, entry.model, p_rows, rtol=1e-8)
    t_trace = time.perf_counter() - t0
    parts = rm.parts(study)
    parts.data_vars["st_c12"] = (("p_gt_trace",), tr["st_c12"])
    parts.data_vars["st_c23"] = (("p_gt_trace",), tr["st_c23"])
    parts.coords["p_gt_trace"] = ("p_gt_trace", p_rows)
    parts.attrs["trace_elapsed_s"] = float(t_trace)
    parts.attrs["messages"] = "\n".join(rm.messages)
    return rm, tr, parts


# ---------------------------------------------------------------------------- figure
