"""Grid convergence and Richardson estimates of the discretisation error.

A quantity f computed on grids of spacing h r, h and h / r (coarse, default, fine) with a
scheme of order p has f_h = f* + C h^p + o(h^p), so

    p = ln(|f_coarse - f_default| / |f_default - f_fine|) / ln r,
    f_default - f* = (f_default - f_fine) r^p / (r^p - 1)

(the observed order and the Richardson estimate of the default grid's error). Both hold only
in the asymptotic range: when the two differences do not shrink monotonically (opposite
signs, or the finer one the larger) no order is observed, and the larger difference is
returned as the error, a bound rather than an estimate (``asymptotic`` False).

:func:`ehd_grid_error` applies this to the formal EHD model (solver ``ehd``): e_w at given St
and the critical St on the default radial grid and on half and twice as many cells.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from cradle.analysis.transitions import pair_critical_stokes
from cradle.errors import CradleInputError
from cradle.physics.models import Model, criteria_for
from cradle.physics.parameters import Pair
from cradle.solvers.registry import get_solver, solve_pair

if TYPE_CHECKING:
    from cradle.solvers.ehd.collision import EHDSettings


def richardson(coarse, default, fine, ratio: float = 2.0) -> dict:
    """Observed order and Richardson error of the ``default`` values (arrays broadcast together).

    ``ratio``: the grid refinement factor between consecutive grids (> 1). Returns ``order``
    (NaN where none is observed), ``error`` (the estimated |f_default - f*|; where not
    asymptotic, the larger of the two differences), ``extrapolated`` (f*, NaN where not
    asymptotic) and ``asymptotic`` (bool), each an array of the broadcast shape.
    """
    if not ratio > 1:
        raise CradleInputError("ratio", f"grid refinement factor must be > 1, got {ratio!r}")
    c, d, f = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (coarse, default, fine)))
    d1, d2 = c - d, d - f
    with np.errstate(divide="ignore", invalid="ignore"):
        asym = (d1 * d2 > 0) & (np.abs(d1) > np.abs(d2))
        order = np.where(asym, np.log(np.abs(d1) / np.abs(d2)) / math.log(ratio), np.nan)
        rp = ratio**order
        error = np.where(asym, np.abs(d2) * rp / (rp - 1.0), np.maximum(np.abs(d1), np.abs(d2)))
        extrapolated = np.where(asym, d - d2 * rp / (rp - 1.0), np.nan)
    return {"order": order, "error": error, "extrapolated": extrapolated, "asymptotic": asym}


def ehd_grid_error(pair: Pair, model: Model, stokes, settings: EHDSettings | None = None, ratio: int = 2,
                   st_c_range=(1.0, 30.0), st_c_rtol: float = 2e-5) -> dict:
    """Richardson error of the formal EHD model's e_w at ``stokes`` and of its critical St.

    Each collision is computed with ``settings.n_radial`` cells (default 48) and with that
    number divided and multiplied by ``ratio``. St_c is bisected to ``st_c_rtol`` relative,
    first on the coarse grid over ``st_c_range``, then on each finer grid in a bracket around
    the last value (for the finest, as wide as the last difference, widened if it does not
    bracket).
    Returns plain data (lists, floats): ``grids``, ``stokes``, ``e_w`` (one list per grid),
    ``e_w_order``, ``e_w_error``, ``e_w_asymptotic``, ``st_c`` (per grid), ``st_c_order``,
    ``st_c_error``, ``st_c_asymptotic``, ``failed`` (e_w collisions whose solver status was not
    ok: their e_w is NaN), ``st_c_failed`` (the same in the St_c searches) and ``cpu_s``.
    """
    from cradle.solvers.ehd.collision import EHDSettings  # the optional EHD solver loads only when used

    if not get_solver(model.solver).grid_discretised:
        raise CradleInputError("model", f"the grid study needs a model whose solver discretises the film on a grid, "
                               f"got {model.name!r} (solver {model.solver!r})")
    base = settings or EHDSettings()
    n = int(base.n_radial)
    if n % ratio:
        raise CradleInputError("n_radial", f"{n} cells cannot be divided by the refinement factor {ratio}")
    grids = [n // ratio, n, n * ratio]
    opts = [replace(base, n_radial=g) for g in grids]
    crit = criteria_for(pair, model)
    st = np.atleast_1d(np.asarray(stokes, dtype=float))
    t0 = time.process_time()
    e_w, failed = [], 0
    for o in opts:
        res = solve_pair(pair, crit, st * pair.stokes_velocity, solver=model.solver, options=o, final_gap=False)
        bad = np.asarray(res.status) != 0
        e_w.append(np.where(bad, np.nan, res.e_w))  # a failed collision's e_w is no value to extrapolate
        failed += int(np.sum(bad))
    ew = richardson(*e_w, ratio=ratio)
    # St_c from the cheapest grid up, each search bracketed by what the coarser grids gave
    # (the expensive fine grid within the last difference of its neighbour): fewer collisions
    st_c_failed: list[int] = []
    st_c = [pair_critical_stokes(pair, crit, st_c_range, n_grid=6, rtol=st_c_rtol, solver="ehd", options=opts[0],
                                 failed=st_c_failed)]
    st_c.append(_bracketed_critical(pair, crit, opts[1], st_c[0], -0.01, 0.01, st_c_range, st_c_rtol, st_c_failed))
    step = (st_c[1] - st_c[0]) / st_c[1] if all(map(math.isfinite, st_c)) else 0.01
    # converging, the next value moves the same way by less: bracket that side, a little of the other
    margin = 2 * st_c_rtol
    lo, hi = (-margin, max(step, margin)) if step >= 0 else (min(step, -margin), margin)
    st_c.append(_bracketed_critical(pair, crit, opts[2], st_c[1], lo, hi, st_c_range, st_c_rtol, st_c_failed))
    sc = richardson(*st_c, ratio=ratio)
    return {
        "grids": grids,
        "stokes": st.tolist(),
        "e_w": [x.tolist() for x in e_w],
        "e_w_order": ew["order"].tolist(),
        "e_w_error": ew["error"].tolist(),
        "e_w_asymptotic": ew["asymptotic"].tolist(),
        "st_c": st_c,
        "st_c_order": float(sc["order"]),
        "st_c_error": float(sc["error"]),
        "st_c_asymptotic": bool(sc["asymptotic"]),
        "st_c_rtol": float(st_c_rtol),
        "failed": failed,
        "st_c_failed": int(sum(st_c_failed)),
        "cpu_s": time.process_time() - t0,
    }


def _bracketed_critical(pair, crit, options, guess: float, below: float, above: float, st_range,
                        rtol: float, failed: list) -> float:
    """St_c on another grid, searched first in [guess (1 + below), guess (1 + above)] around
    ``guess`` (a neighbouring grid's), the bracket doubled on the side that fails until it holds
    the change, over ``st_range`` when nothing else brackets it."""
    if not math.isfinite(guess):
        return pair_critical_stokes(pair, crit, st_range, n_grid=6, rtol=rtol, solver="ehd", options=options,
                                    failed=failed)
    for _ in range(12):
        lo, hi = guess * (1.0 + below), guess * (1.0 + above)
        s = pair_critical_stokes(pair, crit, (lo, hi), n_grid=2, rtol=rtol, solver="ehd", options=options,
                                 failed=failed)
        if math.isfinite(s) and s > lo:
            return s
        if math.isfinite(s):  # separated at lo already: the change lies lower
            below = max(2.0 * below, -0.9)
        else:  # agglomerated at hi still: it lies higher
            above = 2.0 * above
    return pair_critical_stokes(pair, crit, st_range, n_grid=6, rtol=rtol, solver="ehd", options=options,
                                    failed=failed)
