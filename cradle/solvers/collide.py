"""One entry point for any case: ``collide(case, model, velocities, ...)``.

The model names the physics and its default solver; the solver comes from the
registry (:mod:`cradle.solvers.registry`), which is the only place that dispatches
on a solver's name.
"""

from __future__ import annotations

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.chain import ChainCase
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import Model, build_two_body_pair, criteria_for, get_model
from cradle.physics.parameters import Case, ThreeBodyCase, TwoBodyCase
from cradle.solvers.base import TwoBodyResult
from cradle.solvers.chain_series import ChainResult, chain_series
from cradle.solvers.registry import check_solver, get_solver, solve_pair
from cradle.solvers.series import ThreeBodyResult


def two_body(
    case: TwoBodyCase,
    model: Model,
    velocities,
    p_gt: float = P_GT_DEFAULT,
    solver: str | None = None,
    options=None,
) -> TwoBodyResult:
    """A two-body case (dry striker at v0 on a wetted target at rest)."""
    solver = check_solver(model, solver)
    pair = build_two_body_pair(case, model)
    return solve_pair(pair, criteria_for(pair, model, p_gt), velocities, solver=solver, options=options)


def collide(
    case: Case,
    model: Model | str,
    velocities,
    p_gt: float = P_GT_DEFAULT,
    solver: str | None = None,
    options=None,
    **kwargs,
) -> ThreeBodyResult | TwoBodyResult | ChainResult:
    """Collide ``case`` under ``model`` at striker speeds ``velocities``.

    Parameters
    ----------
    case
        A :class:`~cradle.physics.parameters.ThreeBodyCase` or
        :class:`~cradle.physics.parameters.TwoBodyCase` or :class:`~cradle.physics.chain.ChainCase`
        (``cradle.load_library().case(name)``).
    model
        A model name (a key of :data:`cradle.physics.models.MODELS`) or a :class:`Model`.
    velocities
        Striker impact speeds, m/s (scalar or 1-D).
    p_gt
        Glass-transition pressure (absolute), Pa; a scalar or one value per speed.
    solver
        A solver the model allows (:data:`cradle.solvers.registry.SOLVERS`); default: the model's.
    options
        The solver's options (``ODEOptions``, ``SimultaneousOptions``, ``EHDSettings``).
    **kwargs
        Three-body options of the solver (``x_f23``, ``max_collisions``, ...).

    Returns
    -------
    ThreeBodyResult, TwoBodyResult or ChainResult (per contact e_w, St and the partition)

    Raises
    ------
    CradleInputError
        An unknown model or solver, a solver the model does not allow, or bad speeds.
    """
    if isinstance(model, str):
        model = get_model(model)
    elif not isinstance(model, Model):
        raise CradleInputError("model", f"must be a model name or a Model, got {model!r}")
    if not isinstance(case, (ThreeBodyCase, TwoBodyCase, ChainCase)):
        raise CradleInputError("case", f"not a case object: {case!r}")
    try:
        velocities = np.atleast_1d(np.asarray(velocities, dtype=float))
    except (TypeError, ValueError):
        raise CradleInputError("velocities", f"must be numbers (m/s), got {velocities!r}") from None
    if velocities.ndim != 1:
        raise CradleInputError("velocities", f"must be a scalar or 1-D, got shape {velocities.shape}")
    if velocities.size == 0 or not np.all(np.isfinite(velocities) & (velocities > 0)):
        raise CradleInputError("velocities", "must be positive, finite striker speeds (m/s), at least one")
    solver = check_solver(model, solver)
    if isinstance(case, ChainCase):
        return chain_series(case, model, velocities, p_gt=p_gt, solver=solver, options=options, **kwargs)
    if isinstance(case, ThreeBodyCase):
        return get_solver(solver).function("three_body", model)(
            case, model, velocities, p_gt=p_gt, solver=solver, options=options, **kwargs
        )
    if isinstance(case, TwoBodyCase):
        if kwargs:
            raise CradleInputError(sorted(kwargs)[0], "is a three-body option; a two-body case takes none")
        return two_body(case, model, velocities, p_gt=p_gt, solver=solver, options=options)
    raise CradleInputError("case", f"not a case object: {case!r}")
