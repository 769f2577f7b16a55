"""The closed-form two-body solver: exact in the gap variable (physics-notes section 1).

Eqs 2-4 give dv/dx = K (1 - x/x_max)^2 / x, so v(x) = v0 - K I(x, x0). Every event
(agglomeration, each rebound criterion, separation) is the root of a function that is
monotone on a known bracket; the roots are found in u = ln x by safeguarded Newton
iteration to ~1e-13 in u. The rebound criteria based on the instantaneous speed
(x_gt of eq 11 and the modified-DRG x_r) are unimodal along the approach: the axis
pressure rises, peaks, then falls as v -> 0. The first crossing from above is found by
locating the peak first, then the crossing between the peak and x0.

The computation is the compiled kernel of :mod:`cradle.solvers.closed_form.kernel`
(one loop per lane, lanes in parallel); this module is its registry entry.
"""

from __future__ import annotations

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.models import Criteria
from cradle.physics.parameters import Pair
from cradle.solvers.base import TwoBodyResult
from cradle.solvers.closed_form.kernel import closed_form_arrays


def _closed_form(pair: Pair, crit: Criteria, v0: np.ndarray, final_gap: bool = True) -> TwoBodyResult:
    out = closed_form_arrays(pair, crit, v0, final_gap=final_gap)
    worst = out.pop("newton_max_iterations")
    return TwoBodyResult(
        v0=v0,
        stokes=v0 / pair.stokes_velocity,
        **out,
        solver="closed_form",
        diagnostics={"newton_max_iterations": worst},
    )


def solve_closed_form(pair: Pair, criteria: Criteria, v0, options=None, final_gap: bool = True) -> TwoBodyResult:
    """The closed-form two-body solver (registry entry ``closed_form``); it takes no options.

    ``diagnostics["newton_max_iterations"]``: per lane, the most Newton iterations any one
    root took (``nfev`` is their sum)."""
    if options is not None:
        raise CradleInputError("options", "the closed-form solver takes no options (it is exact in the gap)")
    return _closed_form(pair, criteria, np.atleast_1d(np.asarray(v0, dtype=float)), final_gap=final_gap)
