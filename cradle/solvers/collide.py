"""One entry point for any case: ``collide(case, model, velocities, ...)``.

The model names the physics and its default solver; the solver comes from the
registry (:mod:`cradle.solvers.registry`), which is the only place that dispatches
on a solver's name.
"""

from __future__ import annotations

from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.inputs import boolean, integer, p_gt_values, real_number, representable_stokes, speeds
from cradle.physics.models import Model, build_pairs, build_two_body_pair, criteria_for, get_model
from cradle.physics.parameters import Case, ThreeBodyCase, TwoBodyCase
from cradle.solvers.base import TwoBodyResult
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
    if isinstance(model, str):
        model = get_model(model)
    solver = check_solver(model, solver)
    pair = build_two_body_pair(case, model)
    return solve_pair(pair, criteria_for(pair, model, p_gt), velocities, solver=solver, options=options)


def _three_body_options(kwargs: dict) -> dict:
    """The three-body options of known meaning, strictly typed (a solver refuses unknown ones)."""
    out = dict(kwargs)
    if "max_collisions" in out:
        out["max_collisions"] = integer("max_collisions", out["max_collisions"], minimum=2)
    for flag in ("cascade_shortcut", "continuous_gaps"):
        if flag in out:
            out[flag] = boolean(flag, out[flag])
    if out.get("x_f23") is not None:
        out["x_f23"] = real_number("x_f23", out["x_f23"], "m")
    return out


def collide(
    case: Case,
    model: Model | str,
    velocities,
    p_gt: float = P_GT_DEFAULT,
    solver: str | None = None,
    options=None,
    **kwargs,
) -> ThreeBodyResult | TwoBodyResult:
    """Collide ``case`` under ``model`` at striker speeds ``velocities``.

    Parameters
    ----------
    case
        A :class:`~cradle.physics.parameters.ThreeBodyCase` or
        :class:`~cradle.physics.parameters.TwoBodyCase` (``cradle.load_library().case(name)``).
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
    ThreeBodyResult or TwoBodyResult

    Raises
    ------
    CradleInputError
        An unknown model or solver, a solver the model does not allow, options of the wrong type,
        or speeds and pressures outside the bounds of :mod:`cradle.physics.inputs` (real numbers only:
        booleans, complex, masked arrays and durations are refused).
    """
    if isinstance(model, str):
        model = get_model(model)
    elif not isinstance(model, Model):
        raise CradleInputError("model", f"must be a model name or a Model, got {model!r}")
    if not isinstance(case, (ThreeBodyCase, TwoBodyCase)):
        raise CradleInputError("case", f"not a case object: {case!r}")
    if solver is not None and not isinstance(solver, str):
        raise CradleInputError("solver", f"must be a solver name or None, got {solver!r}")
    # bounds first (speeds, then pressures), then what the case makes of them, as the workflow checks
    velocities = speeds("velocities", velocities)
    p_gt = p_gt_values("p_gt", p_gt, velocities.size)
    stokes_pair = build_pairs(case, get_model("current"))[0] if isinstance(case, ThreeBodyCase) else \
        build_two_body_pair(case, model)
    representable_stokes("velocities", velocities, stokes_pair.stokes_velocity, f"case {case.name!r}")
    kwargs = _three_body_options(kwargs)
    solver = check_solver(model, solver)
    get_solver(solver).check_options(options)
    if isinstance(case, ThreeBodyCase):
        return get_solver(solver).function("three_body", model)(
            case, model, velocities, p_gt=p_gt, solver=solver, options=options, **kwargs
        )
    if isinstance(case, TwoBodyCase):
        if kwargs:
            raise CradleInputError(sorted(kwargs)[0], "is a three-body option; a two-body case takes none")
        return two_body(case, model, velocities, p_gt=p_gt, solver=solver, options=options)
    raise CradleInputError("case", f"not a case object: {case!r}")
