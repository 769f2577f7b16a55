"""Validation of the ``regime_maps:`` section into regime-map study entries."""

from __future__ import annotations

import math

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.models import build_pairs, criteria_for, get_model
from cradle.solvers.registry import get_solver


def _axis_from_config(where: str, d) -> np.ndarray:
    if not isinstance(d, dict) or set(d) - {"min", "max", "count"} or not {"min", "max", "count"} <= set(d):
        raise CradleInputError(where, f"must be {{min, max, count}} (log-spaced), got {d!r}")
    lo, hi, n = d["min"], d["max"], d["count"]
    try:
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise CradleInputError(where, f"min and max must be numbers, got {d!r}") from None
    if not (0 < lo < hi and math.isfinite(hi)):
        raise CradleInputError(where, f"need 0 < min < max, got min={lo!r}, max={hi!r}")
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 4000:
        raise CradleInputError(f"{where}.count", f"must be an integer in [2, 4000], got {n!r}")
    return np.geomspace(lo, hi, n)


def regime_studies_from_config(cfg, library) -> dict[str, dict]:
    """Validate the ``regime_maps:`` mapping of config/config.yaml (errors name the key).

    Each entry: case, model, stokes {min, max, count}, p_gt_Pa {min, max, count},
    trace_rows (p_gt rows of the critical-St trace drawn on the map), default (bool).
    """
    if not isinstance(cfg, dict) or not cfg:
        raise CradleInputError("regime_maps", "must be a mapping of study name -> settings")
    allowed = {"case", "model", "stokes", "p_gt_Pa", "trace_rows", "default", "description"}
    out = {}
    for name, e in cfg.items():
        where = f"regime_maps.{name}"
        if not isinstance(e, dict):
            raise CradleInputError(where, f"must be a mapping, got {e!r}")
        for k in e:
            if k not in allowed:
                raise CradleInputError(f"{where}.{k}", f"unknown key; allowed: {', '.join(sorted(allowed))}")
        case = e.get("case")
        if not isinstance(case, str) or case not in library.cases or library.cases[case].kind != "three_body":
            raise CradleInputError(f"{where}.case", f"unknown three-body case {case!r}")
        try:
            model = get_model(e.get("model", "current"))
        except CradleInputError as exc:
            raise CradleInputError(f"{where}.model", str(exc).split(": ", 1)[-1]) from None
        if not get_solver(model.solver).solves_three_body:
            raise CradleInputError(f"{where}.model", f"model {model.name!r} has no three-body closed form")
        rows = e.get("trace_rows", 200)
        if isinstance(rows, bool) or not isinstance(rows, int) or not 2 <= rows <= 4000:
            raise CradleInputError(f"{where}.trace_rows", f"must be an integer in [2, 4000], got {rows!r}")
        default = e.get("default", False)
        if not isinstance(default, bool):
            raise CradleInputError(f"{where}.default", f"must be true or false, got {default!r}")
        p_axis = _axis_from_config(f"{where}.p_gt_Pa", e.get("p_gt_Pa"))
        criteria_for(build_pairs(library.cases[case], model)[0], model, p_axis)  # p_gt above p_atm
        out[name] = {
            "case": case,
            "model": model.name,
            "default": default,
            "stokes": _axis_from_config(f"{where}.stokes", e.get("stokes")),
            "p_gt": p_axis,
            "trace_rows": rows,
        }
    return out
