"""Running the grid-error job of one case: the discretisation error of a study's models solved
on a grid, planned by :func:`cradle.config.grid_error.grid_error_spec`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from cradle.analysis.convergence import ehd_grid_error
from cradle.config.study import library_from_spec
from cradle.physics.models import build_two_body_pair, get_model


def run_grid_error(spec: Mapping[str, Any]) -> dict:
    """The grid-error job of one case (:func:`cradle.config.grid_error.grid_error_spec`): for each of its models the
    Richardson estimates of :func:`cradle.analysis.convergence.ehd_grid_error` at the spec's
    speeds and for the critical St. Plain data."""
    case = library_from_spec(spec).case(spec["case"])
    out = {"study": spec["study"], "case": case.name, "models": {}}
    for name in spec["models"]:
        model = get_model(name)
        pair = build_two_body_pair(case, model)
        st = np.asarray(spec["velocity"], dtype=float) / pair.stokes_velocity
        out["models"][name] = ehd_grid_error(pair, model, st)
    return out
