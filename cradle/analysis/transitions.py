"""Outcome changes along St and critical Stokes numbers: one bracketing-and-refinement implementation.

Every critical-St, boundary, regime and work-precision computation of the
package goes through this module. An outcome change is bracketed on a
log-spaced St grid of ``n_grid`` points, then every bracket is refined at once
(one vectorised model call per step, over all brackets of all rows) until its
width is below ``rtol`` relative: :func:`refine`.

Refinement puts ``n_inner`` log-spaced interior points in each open bracket
per step and keeps the first cell where the outcome has changed: ``n_inner=1``
is bisection at the geometric midpoint, a larger ``n_inner`` (k-section)
needs fewer model calls, which pays where the per-call overhead of the model
dominates small batches. Both converge onto the first change above the
bracket's lower end.

Two questions are asked of a model evaluated along St:

- :func:`trace_rows` (and its one-row form :func:`transitions`): every outcome
  change. When the refined change a -> b differs from the grid cell's a -> c,
  the rest of the cell is refined again until the outcome reaches c, so two
  changes inside one grid cell are both found. A window that opens and
  closes inside one grid cell (a -> b -> a) can be missed; ``n_grid`` bounds
  its width and is therefore an explicit argument.
- :func:`first_departure` (with :func:`critical_stokes` and
  :func:`pair_critical_stokes` on top): the first St at which a condition
  holds, e.g. a pair is no longer agglomerated. NaN where it never holds over
  the St range; the bottom of the range where it holds there already.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import Model, build_pairs, criteria_for, get_model
from cradle.physics.parameters import OUTCOME_NAMES, Pair, ThreeBodyCase
from cradle.solvers.registry import get_solver, solve_pair
from cradle.solvers.series import series

#: evaluate(st) -> integer outcome code per St.
Evaluator = Callable[[np.ndarray], np.ndarray]
#: evaluate(st, rows) -> integer outcome code per lane; ``rows`` indexes the swept parameter.
RowEvaluator = Callable[[np.ndarray, np.ndarray], np.ndarray]

#: The two pairs of a three-body chain, in the order of St_c,1-2 and St_c,2-3.
PAIRS = ("12", "23")


class Transition(NamedTuple):
    """An outcome change between St ``lower`` (outcome ``before``) and ``upper`` (outcome ``after``)."""

    lower: float
    upper: float
    before: int
    after: int

    @property
    def stokes(self) -> float:
        return 0.5 * (self.lower + self.upper)


def pair_agglomerated(outcome, pair: str):
    """Whether pair '12' or '23' is agglomerated in outcome codes (FA=0, NC=1, RNC=2, FS=3)."""
    o = np.asarray(outcome)
    return (o <= 1) if pair == "12" else ((o == 0) | (o == 2))


def pair_separated(pair: str) -> Callable[[np.ndarray], np.ndarray]:
    """Outcome codes -> whether ``pair`` ('12' or '23') is no longer agglomerated."""
    return lambda codes: ~pair_agglomerated(codes, pair)


def check_stokes_range(st_range, n_grid: int, rtol: float) -> tuple[float, float]:
    """(st_min, st_max) of a valid St range; ``CradleInputError`` naming the bad argument otherwise."""
    try:
        st_min, st_max = (float(s) for s in st_range)
    except (TypeError, ValueError):
        raise CradleInputError("st_range", f"must be (st_min, st_max), got {st_range!r}") from None
    if not (0 < st_min < st_max and math.isfinite(st_max)):
        raise CradleInputError("st_range", f"need 0 < st_min < st_max, got {st_range!r}")
    if int(n_grid) < 2:
        raise CradleInputError("n_grid", f"must be >= 2, got {n_grid!r}")
    if not 0 < rtol < 1:
        raise CradleInputError("rtol", f"must lie in (0, 1), got {rtol!r}")
    return st_min, st_max


def refine(
    evaluate: RowEvaluator,
    rows,
    lo,
    hi,
    code_hi,
    changed: Callable[[np.ndarray, np.ndarray], np.ndarray],
    rtol: float,
    n_inner: int = 1,
    maxiter: int = 200,
):
    """Shrink brackets [lo, hi] (St, each on its row) onto the first change above ``lo``.

    ``changed(codes, b)`` says, for outcome codes ``codes`` of shape
    (len(b), n_inner) inside brackets ``b``, whether each point lies past the
    change (``lo`` never does, ``hi`` always does). Each step evaluates
    ``n_inner`` log-spaced interior points of every open bracket in one call
    (``n_inner=1``: the geometric midpoint) and keeps the first cell in which
    the change happens, until hi - lo <= rtol hi. ``code_hi``: the codes at
    ``hi``. Returns refined (lo, hi, code at hi); ``RuntimeError`` if a
    bracket is still open after ``maxiter`` steps.
    """
    rows = np.asarray(rows)
    lo = np.array(lo, dtype=float)
    hi = np.array(hi, dtype=float)
    code_hi = np.array(code_hi)
    n_inner = int(n_inner)
    if n_inner < 1:
        raise CradleInputError("n_inner", f"must be >= 1, got {n_inner!r}")
    frac = np.arange(1, n_inner + 1) / (n_inner + 1)
    for _ in range(int(maxiter)):
        idx = np.flatnonzero(hi - lo > rtol * hi)
        if idx.size == 0:
            break
        if n_inner == 1:
            pts = np.sqrt(lo[idx] * hi[idx])[:, None]  # geometric midpoint: St spans decades
        else:
            llo, lhi = np.log(lo[idx]), np.log(hi[idx])
            pts = np.exp(llo[:, None] + (lhi - llo)[:, None] * frac[None, :])  # (open, n_inner)
        codes = np.asarray(evaluate(pts.ravel(), np.repeat(rows[idx], n_inner))).reshape(pts.shape)
        past = np.asarray(changed(codes, idx))
        any_ = past.any(axis=1)
        k = np.argmax(past, axis=1)  # first interior point past the change (if any)
        ar = np.arange(idx.size)
        # no interior point past it: the change lies in the last cell [pts[-1], hi]
        new_lo = np.where(any_, np.where(k > 0, pts[ar, k - 1], lo[idx]), pts[:, -1])
        new_hi = np.where(any_, pts[ar, k], hi[idx])
        code_hi[idx] = np.where(any_, codes[ar, k], code_hi[idx])
        lo[idx], hi[idx] = new_lo, new_hi
    else:
        if np.any(hi - lo > rtol * hi):
            raise RuntimeError(f"bracket refinement did not reach rtol={rtol} in {maxiter} steps")
    return lo, hi, code_hi


def _grid_codes(evaluate: RowEvaluator, n_rows: int, st_min: float, st_max: float, n_grid: int):
    grid = np.geomspace(st_min, st_max, int(n_grid))
    rows = np.repeat(np.arange(n_rows), grid.size)
    return grid, np.asarray(evaluate(np.tile(grid, n_rows), rows)).reshape(n_rows, grid.size)


def trace_rows(
    evaluate: RowEvaluator,
    n_rows: int,
    st_min: float,
    st_max: float,
    n_grid: int = 200,
    rtol: float = 1e-10,
    n_inner: int = 15,
    max_rounds: int = 20,
) -> tuple[np.ndarray, list[list[Transition]]]:
    """Every outcome change along each of ``n_rows`` rows, St in [st_min, st_max].

    Returns ``(first, transitions)``: ``first[r]`` the outcome code at st_min
    on row r, and ``transitions[r]`` its :class:`Transition` list in
    increasing St, consecutive in outcome (each ``after`` is the next
    ``before``); upper / lower - 1 <= rtol.
    """
    st_min, st_max = check_stokes_range((st_min, st_max), n_grid, rtol)
    grid, codes = _grid_codes(evaluate, n_rows, st_min, st_max, n_grid)
    first = codes[:, 0].astype(int)
    r_idx, k_idx = np.nonzero(codes[:, 1:] != codes[:, :-1])
    # open brackets: row, lo, hi, code at lo, code wanted at the top of the grid cell
    b_row = r_idx
    b_lo = grid[k_idx]
    b_top = grid[k_idx + 1]
    b_code_lo = codes[r_idx, k_idx]
    b_code_top = codes[r_idx, k_idx + 1]
    found: list[list[Transition]] = [[] for _ in range(n_rows)]
    b_hi = b_top.copy()
    for _ in range(max_rounds):
        if b_row.size == 0:
            break
        code_lo = b_code_lo

        def left_code_lo(c, b, code_lo=code_lo):
            return c != code_lo[b, None]

        lo, hi, code_hi = refine(evaluate, b_row, b_lo, b_hi, b_code_top, left_code_lo, rtol, n_inner)
        for r, a, b, c0, c1 in zip(b_row, lo, hi, b_code_lo, code_hi):
            found[int(r)].append(Transition(float(a), float(b), int(c0), int(c1)))
        more = code_hi != b_code_top  # another change between hi and the top of the cell
        b_row, b_lo, b_hi = b_row[more], hi[more], b_top[more]
        b_code_lo, b_code_top, b_top = code_hi[more], b_code_top[more], b_top[more]
    else:
        if b_row.size:
            raise RuntimeError(
                f"outcome tracer: {b_row.size} bracket(s) still hold unresolved outcome changes "
                f"after {max_rounds} rounds"
            )
    for tr in found:
        tr.sort()
    return first, found


def transitions(
    evaluate: Evaluator, st_min: float, st_max: float, n_grid: int = 400, rtol: float = 1e-10, n_inner: int = 1
) -> list[Transition]:
    """All outcome changes of a St -> outcome ``evaluate`` on [st_min, st_max] (:func:`trace_rows`, one row)."""
    return trace_rows(_one_row(evaluate), 1, st_min, st_max, n_grid=n_grid, rtol=rtol, n_inner=n_inner)[1][0]


def first_departure(
    evaluate: RowEvaluator,
    n_rows: int,
    departed: Sequence[Callable[[np.ndarray], np.ndarray]],
    st_range: tuple[float, float],
    n_grid: int = 400,
    rtol: float = 1e-10,
    n_inner: int = 1,
    maxiter: int = 200,
) -> np.ndarray:
    """The first St at which each condition of ``departed`` holds, on each of ``n_rows`` rows.

    ``departed[j](codes)`` -> bool per outcome code (e.g. :func:`pair_separated`).
    The first grid point where it holds is bracketed with the one below, and the
    brackets of every row and condition are refined together (:func:`refine`);
    the upper end of the refined bracket is returned. Shape (len(departed), n_rows):
    NaN where the condition never holds on the grid, ``st_range[0]`` where it
    holds there already.
    """
    st_min, st_max = check_stokes_range(st_range, n_grid, rtol)
    grid, codes = _grid_codes(evaluate, n_rows, st_min, st_max, n_grid)
    out = np.full((len(departed), n_rows), np.nan)
    b_rows, b_cond, b_lo, b_hi, b_code = [], [], [], [], []
    for j, cond in enumerate(departed):
        past = np.asarray(cond(codes), dtype=bool)
        has = past.any(axis=1)
        k = np.argmax(past, axis=1)
        out[j, has & (k == 0)] = grid[0]
        inner = np.flatnonzero(has & (k > 0))
        b_rows.append(inner)
        b_cond.append(np.full(inner.size, j))
        b_lo.append(grid[k[inner] - 1])
        b_hi.append(grid[k[inner]])
        b_code.append(codes[inner, k[inner]])
    rows_b, cond_b = np.concatenate(b_rows), np.concatenate(b_cond)

    def past_change(c, b):
        res = np.zeros(c.shape, dtype=bool)
        for j, cond in enumerate(departed):
            sel = cond_b[b] == j
            if sel.any():
                res[sel] = cond(c[sel])
        return res

    _, hi, _ = refine(
        evaluate,
        rows_b,
        np.concatenate(b_lo),
        np.concatenate(b_hi),
        np.concatenate(b_code),
        past_change,
        rtol,
        n_inner,
        maxiter,
    )
    out[cond_b, rows_b] = hi
    return out


def first_separation(first: int, transitions: Sequence, pair: str, st_min: float) -> float:
    """First St at which ``pair`` is no longer agglomerated, from a traced outcome sequence.

    The upper end of the first bracket whose outcome separates the pair (as
    :func:`critical_stokes`); ``st_min`` when it is separated from the start, NaN never.
    """
    if not pair_agglomerated(first, pair):
        return float(st_min)
    for t in transitions:
        if not pair_agglomerated(t[3], pair):
            return float(t[1])
    return math.nan


def traced_sequence(first: int, after_codes) -> tuple[str, ...]:
    """Outcome names along St: the first outcome, then the outcome after each change."""
    return tuple([OUTCOME_NAMES[int(first)]] + [OUTCOME_NAMES[int(c)] for c in after_codes])


def grid_sequence(labels) -> tuple[str, ...]:
    """Outcome sequence read off a grid: the distinct consecutive labels, e.g. FA FA RNC FS FS -> FA, RNC, FS."""
    seq: list[str] = []
    for name in labels:
        if not seq or seq[-1] != name:
            seq.append(str(name))
    return tuple(seq)


def sequence_over(first: int, changes: Sequence[tuple[float, int]], st_lo: float, st_hi: float) -> tuple[str, ...]:
    """Outcome sequence over [st_lo, st_hi] from traced (St of the change, outcome after) pairs."""
    code = int(first)
    for st, after in changes:
        if st <= st_lo:
            code = int(after)
    seq = [OUTCOME_NAMES[code]]
    for st, after in changes:
        if st_lo < st < st_hi:
            seq.append(OUTCOME_NAMES[int(after)])
    return tuple(seq)


def trace_outcomes(evaluate: Evaluator, st_range=(0.1, 1000.0), n_grid: int = 400, rtol: float = 1e-6) -> dict:
    """Outcome sequence along St and St_c of both pairs, from any St -> outcome evaluator.

    :func:`transitions` (bisection) to ``rtol`` relative on a log grid of ``n_grid`` points;
    St_c by :func:`first_separation`.
    """
    st_min, st_max = st_range
    first, found = trace_rows(_one_row(evaluate), 1, st_min, st_max, n_grid=n_grid, rtol=rtol, n_inner=1)
    trs = found[0]
    first = int(first[0])
    return {
        "first": first,
        "transitions": trs,
        "sequence": traced_sequence(first, [t.after for t in trs]),
        **{f"st_c{p}": first_separation(first, trs, p, st_min) for p in PAIRS},
    }


# ---------------------------------------------------------------------------- model evaluators


def _one_row(evaluate: Evaluator) -> RowEvaluator:
    return lambda st, rows: evaluate(st)


def series_evaluator(
    case: ThreeBodyCase,
    model: Model | str = "current",
    p_gt: float = P_GT_DEFAULT,
    x_f23: float | None = None,
    max_collisions: int = 500,
    continuous_gaps: bool = False,
) -> Evaluator:
    """St -> outcome code of a three-body model (the series closed form, the simultaneous or the ehd-pv model).

    ``continuous_gaps``: the series model with the simultaneous model's gap bookkeeping
    (:func:`cradle.solvers.series.series`).
    """
    model = get_model(model) if isinstance(model, str) else model
    entry = get_solver(model.solver)
    if continuous_gaps and not entry.exact:
        raise CradleInputError(
            "continuous_gaps", f"a variant of the series closed form; model {model.name!r} runs on {model.solver!r}"
        )
    if not entry.solves_three_body:
        raise CradleInputError("model", f"model {model.name!r} is a two-body model; critical St here is three-body")
    if entry.three_body_evaluator is not None:  # a three-body method of its own (both films at once)
        return entry.function("three_body_evaluator", model)(case, model, p_gt, x_f23)
    # the series model, one pair collision at a time with the entry's two-body solver
    p12, p23 = build_pairs(case, model, x_f23=x_f23)
    K = p12.stokes_velocity
    masses = case.particle_masses

    def evaluate(st):
        st = np.atleast_1d(np.asarray(st, dtype=float))
        return series(
            p12,
            p23,
            model,
            st * K,
            p_gt=p_gt,
            solver=model.solver,
            masses=masses,
            max_collisions=max_collisions,
            continuous_gaps=continuous_gaps,
        ).outcome

    return evaluate


def series_row_evaluator(
    case: ThreeBodyCase, model: Model, p_gt, x_f23=None, max_collisions: int = 500
) -> tuple[RowEvaluator, np.ndarray, np.ndarray]:
    """Outcome of the series model on rows of (p_gt, x_f,2-3), broadcast together.

    ``x_f23`` NaN (or None) is the model's default film. Rows are grouped by
    x_f,2-3 (which changes the 2-3 film, hence needs its own pair): one
    vectorised ``series`` call per distinct value, with per-lane p_gt.
    Returns (evaluate, p_gt per row, x_f23 per row).
    """
    xf = np.nan if x_f23 is None else x_f23
    p_rows, xf_rows = np.broadcast_arrays(np.atleast_1d(np.asarray(p_gt, float)), np.atleast_1d(np.asarray(xf, float)))
    p_rows, xf_rows = p_rows.ravel().copy(), xf_rows.ravel().copy()
    keys, group = np.unique(xf_rows, return_inverse=True)
    group = group.reshape(-1)
    pairs = [build_pairs(case, model, x_f23=None if math.isnan(x) else float(x)) for x in keys]
    criteria_for(pairs[0][0], model, p_rows)  # validates every p_gt before any work starts
    K = pairs[0][0].stokes_velocity  # the 1-2 pair (and St) does not depend on x_f,2-3
    masses = case.particle_masses

    def evaluate(st, rows):
        st = np.asarray(st, dtype=float)
        rows = np.asarray(rows)
        out = np.empty(st.size, np.int8)
        g = group[rows]
        for k, (p12, p23) in enumerate(pairs):
            sel = np.flatnonzero(g == k)
            if sel.size:
                out[sel] = series(
                    p12, p23, model, st[sel] * K, p_gt=p_rows[rows[sel]], masses=masses, max_collisions=max_collisions
                ).outcome
        return out

    return evaluate, p_rows, xf_rows


# ---------------------------------------------------------------------------- critical Stokes numbers

#: How far :func:`critical_stokes` extends its search beyond ``st_range`` before it reports
#: a critical St as below or above the searched range.
ST_SEARCH_LIMITS = (1e-8, 1e8)
#: Grid points per decade of St in the extension.
_EXTENSION_PER_DECADE = 4


def critical_stokes(
    case: ThreeBodyCase,
    model: Model | str = "current",
    p_gt: float = P_GT_DEFAULT,
    x_f23: float | None = None,
    st_range: tuple[float, float] = (1e-2, 1e3),
    n_grid: int = 400,
    rtol: float = 1e-10,
    st_limits: tuple[float, float] = ST_SEARCH_LIMITS,
    max_collisions: int = 500,
    continuous_gaps: bool = False,
) -> dict:
    """St_c,1-2 and St_c,2-3: the first St at which each pair is no longer agglomerated.

    The pair is bracketed on a log grid of ``n_grid`` points over ``st_range`` and refined by
    bisection (:func:`first_departure`). When it is already separated at ``st_range[0]`` the
    search extends down, when it never separates the search extends up, both as far as
    ``st_limits`` (``_EXTENSION_PER_DECADE`` grid points per decade). A critical St that is still
    not bracketed is NaN and ``searched{pair}`` says so: ``"below"`` (separated at
    ``st_limits[0]``) or ``"above"`` (agglomerated up to ``st_limits[1]``); it is never an end of
    the range. Returns ``st_c12``, ``st_c23``, ``searched12``, ``searched23`` (``"bracketed"``,
    ``"below"`` or ``"above"``) and ``st_limits``.
    """
    ev = _one_row(
        series_evaluator(case, model, p_gt, x_f23, max_collisions=max_collisions, continuous_gaps=continuous_gaps)
    )
    found, limits = extended_departures(ev, [pair_separated(p) for p in PAIRS], st_range, n_grid, rtol, st_limits)
    out: dict = {"st_limits": limits}
    for p, (s, where) in zip(PAIRS, found):
        out[f"st_c{p}"], out[f"searched{p}"] = s, where
    return out


def extended_departures(
    ev: RowEvaluator,
    departed: Sequence[Callable[[np.ndarray], np.ndarray]],
    st_range: tuple[float, float],
    n_grid: int,
    rtol: float,
    st_limits: tuple[float, float] = ST_SEARCH_LIMITS,
) -> tuple[list[tuple[float, str]], tuple[float, float]]:
    """The first St of each condition of ``departed`` (one row), searched beyond ``st_range`` as far
    as ``st_limits`` where needed (:func:`critical_stokes`): ``[(St or NaN, "bracketed" | "below" |
    "above"), ...]`` and the limits searched."""
    lo_lim, hi_lim = min(st_limits[0], st_range[0]), max(st_limits[1], st_range[1])
    st = first_departure(ev, 1, list(departed), st_range, n_grid, rtol)[:, 0]

    def extended(cond, a: float, b: float) -> float:
        n = max(2, int(math.ceil(abs(math.log10(b / a)) * _EXTENSION_PER_DECADE)) + 1)
        return float(first_departure(ev, 1, [cond], (a, b), n, rtol)[0, 0])

    found = []
    for j, cond in enumerate(departed):
        s, where = float(st[j]), "bracketed"
        if s == st_range[0]:  # departed at the bottom of the range: look further down
            s = extended(cond, lo_lim, st_range[0]) if lo_lim < st_range[0] else lo_lim
            if s == lo_lim:
                s, where = math.nan, "below"
        elif math.isnan(s):  # not departed over the whole range: look further up
            s = extended(cond, st_range[1], hi_lim) if hi_lim > st_range[1] else math.nan
            if math.isnan(s):
                where = "above"
        found.append((s, where))
    return found, (float(lo_lim), float(hi_lim))


def searched_note(crit: dict, pair: str) -> str:
    """Why St_c of ``pair`` is undecided (empty when it was bracketed), from :func:`critical_stokes`."""
    lo, hi = crit["st_limits"]
    where = crit[f"searched{pair}"]
    if where == "below":
        return f"St_c,{pair[0]}-{pair[1]} below the searched range (the pair is separated at St = {lo:g})"
    if where == "above":
        return f"St_c,{pair[0]}-{pair[1]} above the searched range (the pair is agglomerated up to St = {hi:g})"
    return ""


def pair_critical_stokes(
    pair: Pair,
    criteria,
    st_range=(1e-2, 1e3),
    n_grid: int = 400,
    rtol: float = 1e-12,
    n_inner: int = 1,
    solver: str = "closed_form",
    options=None,
    failed: list | None = None,
) -> float:
    """Two-body critical St of ``pair``: the first St at which it no longer agglomerates; NaN if none.

    ``solver``/``options``: any two-body solver of the registry (default the closed form).
    ``failed``: if given, the number of collisions of each evaluation whose solver status was
    not ok is appended to it (a time integrator's failure would move the St found).
    """
    K = pair.stokes_velocity

    def agglomerated(st, rows):
        res = solve_pair(pair, criteria, np.asarray(st) * K, solver=solver, options=options, final_gap=False)
        if failed is not None:
            failed.append(int(np.sum(np.asarray(res.status) != 0)))
        return res.agglomerated.astype(np.int8)

    st = first_departure(agglomerated, 1, [lambda codes: codes == 0], st_range, n_grid, rtol, n_inner)
    return float(st[0, 0])
