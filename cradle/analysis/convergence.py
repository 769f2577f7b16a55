"""Grid convergence and Richardson estimates of the discretisation error.

A quantity f computed on grids of spacing h r, h and h / r (coarse, default, fine) with a
scheme of order p has f_h = f* + C h^p + o(h^p), so

    p = ln(|f_coarse - f_default| / |f_default - f_fine|) / ln r,
    f_default - f* = (f_default - f_fine) r^p / (r^p - 1)

(the observed order and the Richardson estimate of the default grid's error). Both hold only
in the asymptotic range, which the three values test: the estimate is accepted only where the
two differences shrink monotonically (same sign, the finer one the smaller) *and* the observed
order lies within ``ORDER_WINDOW`` of the scheme's formal order (``FORMAL_ORDER``). An order far
from the formal one (e.g. 7.5 when the scheme is second order) is a chance cancellation between
the two differences, not convergence, and its Richardson error would be absurdly small.
Elsewhere the sequence is reported "not asymptotic" and the largest difference between
neighbouring grids is given as the error *estimate*: it is no bound (the error of a sequence
that has not reached its asymptotic range can be larger).

:func:`ehd_grid_error` applies this to the film models (solvers ``ehd`` and ``ehd-pv``): e_w at
given St and the critical St on the default radial grid and on half and twice as many cells.
"""

from __future__ import annotations

import math
import time

import numpy as np

from cradle.analysis.transitions import pair_critical_stokes
from cradle.errors import CradleInputError
from cradle.physics.models import Model, criteria_for
from cradle.physics.parameters import Pair
from cradle.solvers.registry import get_solver, solve_pair

#: Formal order of the radial finite-volume discretisation of the EHD films (central fluxes on
#: the stretched grid, midpoint quadrature of the deflection integral): second order in the cell
#: size. The ehd and ehd-pv solvers share it.
FORMAL_ORDER = 2.0

#: Half-width of the window around the formal order inside which an observed order is accepted.
ORDER_WINDOW = 1.0

#: Words for the two kinds of error a grid study reports (datasets, tables, logs).
ASYMPTOTIC = "asymptotic"
NOT_ASYMPTOTIC = "not asymptotic"


def richardson(
    coarse, default, fine, ratio: float = 2.0, formal_order: float = FORMAL_ORDER, order_window: float = ORDER_WINDOW
) -> dict:
    """Observed order and Richardson error of the ``default`` values (arrays broadcast together).

    ``ratio``: the grid refinement factor between consecutive grids (> 1). ``formal_order`` and
    ``order_window``: the estimate is accepted only where the differences shrink monotonically
    and the observed order lies in [formal_order - order_window, formal_order + order_window].
    Returns ``order`` (the observed order where the differences shrink monotonically, else NaN),
    ``asymptotic`` (bool: the estimate accepted), ``error`` (the Richardson estimate of
    |f_default - f*| where asymptotic; elsewhere the largest difference between neighbouring
    grids, an estimate and not a bound), ``extrapolated`` (f*, NaN where not asymptotic) and
    ``verdict`` (``"asymptotic"`` or ``"not asymptotic"``), each an array of the broadcast shape.
    """
    if not ratio > 1:
        raise CradleInputError("ratio", f"grid refinement factor must be > 1, got {ratio!r}")
    if not (formal_order > 0 and math.isfinite(formal_order)):
        raise CradleInputError("formal_order", f"must be a positive number, got {formal_order!r}")
    if not (order_window > 0 and math.isfinite(order_window)):
        raise CradleInputError("order_window", f"must be a positive number, got {order_window!r}")
    c, d, f = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (coarse, default, fine)))
    d1, d2 = c - d, d - f
    with np.errstate(divide="ignore", invalid="ignore"):
        monotone = (d1 * d2 > 0) & (np.abs(d1) > np.abs(d2))
        order = np.where(monotone, np.log(np.abs(d1) / np.abs(d2)) / math.log(ratio), np.nan)
        # the window is closed (its ends accepted up to rounding of the logarithms)
        asym = monotone & (np.abs(order - formal_order) <= order_window * (1.0 + 1e-9))
        rp = ratio**order
        error = np.where(asym, np.abs(d2) * rp / (rp - 1.0), np.maximum(np.abs(d1), np.abs(d2)))
        extrapolated = np.where(asym, d - d2 * rp / (rp - 1.0), np.nan)
    verdict = np.where(asym, ASYMPTOTIC, NOT_ASYMPTOTIC)
    return {"order": order, "error": error, "extrapolated": extrapolated, "asymptotic": asym, "verdict": verdict}


def richardson_method(
    ratio: float = 2.0, formal_order: float = FORMAL_ORDER, order_window: float = ORDER_WINDOW
) -> str:
    """The sentence that says how :func:`richardson` decides (for dataset attributes and pages)."""
    return (
        f"observed order p = ln(|f_coarse - f_default| / |f_default - f_fine|) / ln {ratio:g}; the Richardson "
        f"error of the default value |f_default - f_fine| r^p / (r^p - 1) is accepted only where the "
        f"differences shrink monotonically and p lies within {order_window:g} of the scheme's formal order "
        f"{formal_order:g}; elsewhere the sequence is '{NOT_ASYMPTOTIC}' and the largest difference between "
        "neighbouring grids is given as the error estimate (an estimate, not a bound)"
    )


#: Per-collision film quantities of the EHD solvers whose grid convergence the study reports:
#: the converged measures, and the largest nodal pressure as the grid diagnostic it is.
FILM_MEASURES = (
    "peak_force_N",
    "mean_contact_pressure_Pa",
    "central_gap_m",
    "frozen_radius_m",
    "grid_peak_pressure_Pa",
)


def ehd_grid_error(
    pair: Pair, model: Model, stokes, settings=None, ratio: int = 2, st_c_range=(1.0, 30.0), st_c_rtol: float = 2e-5
) -> dict:
    """Richardson error of a film model's e_w at ``stokes`` and of its critical St (solvers
    whose registry entry is ``grid_discretised``: ``ehd`` and ``ehd-pv``).

    Each collision is computed with the settings' ``radial_cells`` (default 48) and with that
    number divided and multiplied by ``ratio``. St_c is bisected to ``st_c_rtol`` relative,
    first on the coarse grid over ``st_c_range``, then on each finer grid in a bracket around
    the last value (for the finest, as wide as the last difference, widened if it does not
    bracket).
    Returns plain data (lists, floats): ``grids``, ``stokes``, ``e_w`` (one list per grid),
    ``e_w_order``, ``e_w_error``, ``e_w_asymptotic``, ``e_w_verdict``, ``st_c`` (per grid),
    ``st_c_order``, ``st_c_error``, ``st_c_asymptotic``, ``st_c_verdict`` (:func:`richardson`),
    ``formal_order``, ``order_window``, ``failed`` (e_w collisions whose solver status was not
    ok: their e_w is NaN), ``st_c_failed`` (the same in the St_c searches), ``outcome_changes``
    (St at which the outcome, rebound or agglomeration, differs between the grids),
    ``film_measures`` (per :data:`FILM_MEASURES` key the solver reports: ``values`` per grid and
    St, and its ``order``, ``error``, ``asymptotic``, ``verdict``) and ``cpu_s``.
    """
    entry = get_solver(model.solver)
    if not entry.grid_discretised:
        raise CradleInputError(
            "model",
            f"the grid study needs a model whose solver discretises the film on a grid, "
            f"got {model.name!r} (solver {model.solver!r})",
        )
    # the solver's settings carry radial_cells and with_radial_cells
    base = settings if settings is not None else entry.options_type()
    n = int(base.radial_cells)
    if n % ratio:
        raise CradleInputError("n_radial", f"{n} cells cannot be divided by the refinement factor {ratio}")
    grids = [n // ratio, n, n * ratio]
    opts = [base.with_radial_cells(g) for g in grids]
    solver = model.solver
    crit = criteria_for(pair, model)
    st = np.atleast_1d(np.asarray(stokes, dtype=float))
    t0 = time.process_time()
    e_w, agglomerated, failed = [], [], 0
    measures: dict[str, list] = {}
    for o in opts:
        res = solve_pair(pair, crit, st * pair.stokes_velocity, solver=solver, options=o, final_gap=False)
        bad = np.asarray(res.status) != 0
        e_w.append(np.where(bad, np.nan, res.e_w))  # a failed collision's e_w is no value to extrapolate
        agglomerated.append(np.where(bad, -1, res.agglomerated.astype(int)))
        failed += int(np.sum(bad))
        for key in FILM_MEASURES:
            if key in res.diagnostics:
                measures.setdefault(key, []).append(np.where(bad, np.nan, np.asarray(res.diagnostics[key], float)))
    ew = richardson(*e_w, ratio=ratio)
    film = {}
    for key, vals in measures.items():
        r = richardson(*vals, ratio=ratio)
        film[key] = {
            "values": [v.tolist() for v in vals],
            "order": r["order"].tolist(),
            "error": r["error"].tolist(),
            "asymptotic": r["asymptotic"].tolist(),
            "verdict": r["verdict"].tolist(),
        }
    # St_c from the cheapest grid up, each search bracketed by what the coarser grids gave
    # (the expensive fine grid within the last difference of its neighbour): fewer collisions
    st_c_failed: list[int] = []
    st_c = [
        pair_critical_stokes(
            pair, crit, st_c_range, n_grid=6, rtol=st_c_rtol, solver=solver, options=opts[0], failed=st_c_failed
        )
    ]
    st_c.append(
        _bracketed_critical(pair, crit, opts[1], st_c[0], -0.01, 0.01, st_c_range, st_c_rtol, st_c_failed, solver)
    )
    step = (st_c[1] - st_c[0]) / st_c[1] if all(map(math.isfinite, st_c)) else 0.01
    # converging, the next value moves the same way by less: bracket that side, a little of the other
    margin = 2 * st_c_rtol
    lo, hi = (-margin, max(step, margin)) if step >= 0 else (min(step, -margin), margin)
    st_c.append(_bracketed_critical(pair, crit, opts[2], st_c[1], lo, hi, st_c_range, st_c_rtol, st_c_failed, solver))
    changes = [float(s_) for k, s_ in enumerate(st) if len({int(a[k]) for a in agglomerated if a[k] >= 0}) > 1]
    sc = richardson(*st_c, ratio=ratio)
    return {
        "grids": grids,
        "stokes": st.tolist(),
        "e_w": [x.tolist() for x in e_w],
        "e_w_order": ew["order"].tolist(),
        "e_w_error": ew["error"].tolist(),
        "e_w_asymptotic": ew["asymptotic"].tolist(),
        "e_w_verdict": ew["verdict"].tolist(),
        "st_c": st_c,
        "st_c_order": float(sc["order"]),
        "st_c_error": float(sc["error"]),
        "st_c_asymptotic": bool(sc["asymptotic"]),
        "st_c_verdict": str(sc["verdict"]),
        "formal_order": FORMAL_ORDER,
        "order_window": ORDER_WINDOW,
        "st_c_rtol": float(st_c_rtol),
        "failed": failed,
        "st_c_failed": int(sum(st_c_failed)),
        "outcome_changes": changes,
        "film_measures": film,
        "cpu_s": time.process_time() - t0,
    }


def _bracketed_critical(
    pair,
    crit,
    options,
    guess: float,
    below: float,
    above: float,
    st_range,
    rtol: float,
    failed: list,
    solver: str = "ehd",
) -> float:
    """St_c on another grid, searched first in [guess (1 + below), guess (1 + above)] around
    ``guess`` (a neighbouring grid's), the bracket doubled on the side that fails until it holds
    the change, over ``st_range`` when nothing else brackets it."""
    if not math.isfinite(guess):
        return pair_critical_stokes(
            pair, crit, st_range, n_grid=6, rtol=rtol, solver=solver, options=options, failed=failed
        )
    for _ in range(12):
        lo, hi = guess * (1.0 + below), guess * (1.0 + above)
        s = pair_critical_stokes(
            pair, crit, (lo, hi), n_grid=2, rtol=rtol, solver=solver, options=options, failed=failed
        )
        if math.isfinite(s) and s > lo:
            return s
        if math.isfinite(s):  # separated at lo already: the change lies lower
            below = max(2.0 * below, -0.9)
        else:  # agglomerated at hi still: it lies higher
            above = 2.0 * above
    return pair_critical_stokes(
        pair, crit, st_range, n_grid=6, rtol=rtol, solver=solver, options=options, failed=failed
    )
