"""Discretisation error of model ehd-pv on the Table 2 cases: grid refinement of the three-body
critical St and of the outcomes inside the experimental range, and the two-body estimate of
:func:`cradle.analysis.convergence.ehd_grid_error`.

Three-body: the radial grid of both films (default 48 cells) halved and doubled. On each grid
St_c,1-2 and St_c,2-3 are bisected to ``grid_error_rtol`` in a bracket around the value the
nominal trace found (widened until it holds the change), so each is the same transition on every
grid; the Richardson estimate of the default grid's value comes with the asymptotic check of
:func:`cradle.analysis.convergence.richardson`. The outcome is also evaluated at
``grid_error_points`` St spread (log) over the case's experimental range on every grid: a St at
which the grids disagree is an outcome that changes on refinement, flagged in the tables.
"""

from __future__ import annotations

import math
import time

import numpy as np

from cradle.analysis.convergence import ehd_grid_error, richardson
from cradle.analysis.transitions import pair_agglomerated
from cradle.physics.models import build_two_body_pair, get_model
from cradle.physics.parameters import OUTCOME_NAMES, ThreeBodyCase, TwoBodyCase
from cradle.solvers.ehd.collision import EHDSettings
from cradle.solvers.ehd.piezoviscous import PiezoviscousSettings, three_body_evaluator
from cradle.solvers.ehd.three_body import ThreeBodyEHDSettings

#: refinement factor between the grids of the study
RATIO = 2


def _grids(base: ThreeBodyEHDSettings) -> list[int]:
    n = int(base.ehd.n_radial)
    return [n // RATIO, n, n * RATIO]


def _bracketed_st_c(evaluate, pair: str, guess: float, rtol: float, st_range) -> float:
    """The St at which ``pair`` stops being agglomerated near ``guess``: a bracket of +-5 %
    around it, widened (x2 on the failing side, within ``st_range``) until the pair is
    agglomerated at its lower end and not at its upper one, then bisected (geometric) to ``rtol``.
    NaN where no bracket is found."""
    lo_f, hi_f = 0.95, 1.05
    for _ in range(8):
        lo, hi = max(guess * lo_f, st_range[0]), min(guess * hi_f, st_range[1])
        agg_lo = bool(pair_agglomerated(evaluate(lo), pair)[0])
        agg_hi = bool(pair_agglomerated(evaluate(hi), pair)[0])
        if agg_lo and not agg_hi:
            break
        if not agg_lo:
            lo_f = lo_f**2
        if agg_hi:
            hi_f = hi_f**2
    else:
        return math.nan
    while hi / lo - 1.0 > rtol:
        mid = math.sqrt(lo * hi)
        if bool(pair_agglomerated(evaluate(mid), pair)[0]):
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def three_body_grid_error(case: ThreeBodyCase, cfg, st_c12: float, st_c23: float, st_lo: float, st_hi: float) -> dict:
    """Grid refinement of one three-body case under ehd-pv at the nominal alpha (plain data).

    ``st_c12``/``st_c23``: the nominal trace's values (the starting guesses); ``st_lo``/``st_hi``:
    the experimental St range. Returns ``grids``, ``st_c12`` and ``st_c23`` (per grid, NaN where
    the change was not found), their ``*_order``, ``*_error``, ``*_asymptotic``, ``*_verdict``,
    ``stokes`` and ``outcomes`` (per grid, names) at the in-range points, ``outcome_changes``
    (the St whose outcome differs between grids), ``flagged`` (lanes whose solver status was not
    ok, over the whole study), ``n_collisions`` and ``cpu_s``.
    """
    t0 = time.process_time()
    base = ThreeBodyEHDSettings()
    grids = _grids(base)
    st_pts = np.geomspace(st_lo, st_hi, int(cfg.grid_error_points))
    out: dict = {
        "case": case.name,
        "grids": grids,
        "stokes": st_pts.tolist(),
        "outcomes": [],
        "st_c12": [],
        "st_c23": [],
        "rtol": float(cfg.grid_error_rtol),
    }
    flagged: list = []
    timing: list = []
    for g in grids:
        opts = PiezoviscousSettings(
            law=cfg.law,
            three_body=ThreeBodyEHDSettings(ehd=EHDSettings(n_radial=g, grid_stretch=base.ehd.grid_stretch)),
        )
        ev = three_body_evaluator(case, options=opts, flagged=flagged, timing=timing)
        out["outcomes"].append([OUTCOME_NAMES[int(c)] for c in ev(st_pts)])
        for pair, guess in (("12", st_c12), ("23", st_c23)):
            st = (
                _bracketed_st_c(ev, pair, guess, cfg.grid_error_rtol, cfg.st_range)
                if math.isfinite(guess)
                else math.nan
            )
            out[f"st_c{pair}"].append(st)
    for pair in ("12", "23"):
        r = richardson(*out[f"st_c{pair}"], ratio=RATIO)
        out[f"st_c{pair}_order"] = float(r["order"])
        out[f"st_c{pair}_error"] = float(r["error"])
        out[f"st_c{pair}_asymptotic"] = bool(r["asymptotic"])
        out[f"st_c{pair}_verdict"] = str(r["verdict"])
    out["outcome_changes"] = [float(s) for k, s in enumerate(st_pts) if len({o[k] for o in out["outcomes"]}) > 1]
    out.update(flagged=len(flagged), n_collisions=len(timing), cpu_s=time.process_time() - t0)
    return out


def two_body_grid_error(case: TwoBodyCase, cfg) -> dict:
    """:func:`cradle.analysis.convergence.ehd_grid_error` of ehd-pv (nominal alpha, the config's
    law) for a two-body case at ``cfg.grid_error_two_body_stokes``, in the form
    :func:`cradle.io.datasets.add_grid_error` records."""
    model = get_model("ehd-pv")
    pair = build_two_body_pair(case, model)
    est = ehd_grid_error(
        pair,
        model,
        cfg.grid_error_two_body_stokes,
        settings=PiezoviscousSettings(law=cfg.law),
        st_c_rtol=float(cfg.grid_error_rtol),
    )
    return {"case": case.name, "models": {"ehd-pv": est}}


__all__ = ["three_body_grid_error", "two_body_grid_error"]
