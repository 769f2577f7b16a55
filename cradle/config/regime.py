"""Validation of the ``regime_maps:`` section into regime-map settings."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cradle.config.checks import axis, boolean, integer, mapping, st_axis, text
from cradle.errors import CradleInputError
from cradle.physics.models import build_pairs, criteria_for, get_model
from cradle.solvers.registry import get_solver

REGIME_MAP_KEYS = ("case", "model", "stokes", "p_gt_Pa", "trace_rows", "default", "description")


@dataclass(frozen=True, eq=False)
class RegimeMapSettings:
    """One validated regime map: a log St x p_gt grid of one case and model, and the rows of
    the critical-St trace drawn on it (``p_gt`` in Pa)."""

    case: str
    model: str
    default: bool
    stokes: np.ndarray
    p_gt: np.ndarray
    trace_rows: int
    description: str = ""


def regime_studies_from_config(cfg, library) -> dict[str, RegimeMapSettings]:
    """Validate the ``regime_maps:`` mapping of config/config.yaml (errors name the key).

    Each entry: case, model, stokes {st_range: [lower, upper], count}, p_gt_Pa {min, max, count}
    (both log-spaced), trace_rows (p_gt rows of the critical-St trace drawn on the map),
    default (bool).
    """
    if not isinstance(cfg, dict) or not cfg:
        raise CradleInputError("regime_maps", "must be a mapping of study name -> settings")
    out = {}
    for name, e in cfg.items():
        where = f"regime_maps.{name}"
        if not isinstance(e, dict):
            raise CradleInputError(where, f"must be a mapping, got {e!r}")
        mapping(where, e, REGIME_MAP_KEYS)
        case = e.get("case")
        if not isinstance(case, str) or case not in library.cases or library.cases[case].kind != "three_body":
            raise CradleInputError(f"{where}.case", f"unknown three-body case {case!r}")
        try:
            model = get_model(e.get("model", "current"))
        except CradleInputError as exc:
            raise CradleInputError(f"{where}.model", str(exc).split(": ", 1)[-1]) from None
        if not get_solver(model.solver).solves_three_body:
            raise CradleInputError(f"{where}.model", f"model {model.name!r} has no three-body closed form")
        rows = integer(f"{where}.trace_rows", e.get("trace_rows", 200), 2, 4000)
        default = boolean(f"{where}.default", e.get("default", False))
        p_axis = axis(f"{where}.p_gt_Pa", e.get("p_gt_Pa")).log_values()
        criteria_for(build_pairs(library.cases[case], model)[0], model, p_axis)  # p_gt above p_atm
        out[name] = RegimeMapSettings(
            case=case,
            model=model.name,
            default=default,
            stokes=st_axis(f"{where}.stokes", e.get("stokes")).log_values(),
            p_gt=p_axis,
            trace_rows=rows,
            description=text(f"{where}.description", e.get("description", "")),
        )
    return out
