"""One entry point for any case: ``collide(case, model, velocities, ...)``.

The model names the physics and its default solver; the solver comes from the
registry (:mod:`cradle.solvers.registry`), which is the only place that dispatches
on a solver's name.
"""

from __future__ import annotations

import logging
from functools import partial

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.chain import ChainCase
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.inputs import boolean, integer, p_gt_values, real_number, representable_stokes, speeds
from cradle.physics.models import Model, build_pairs, build_two_body_pair, criteria_for, get_model
from cradle.physics.parameters import Case, ThreeBodyCase, TwoBodyCase
from cradle.physics.validity import (
    DEFAULT_THRESHOLDS,
    ValidityThresholds,
    chain_validity,
    combine,
    pair_validity_between,
    relative_speed_bound,
)
from cradle.physics.validity import describe as describe_validity
from cradle.physics.validity import pair_validity as pair_checks
from cradle.solvers.base import TwoBodyResult
from cradle.solvers.chain_series import ChainResult, chain_series
from cradle.solvers.invariants import check_three_body
from cradle.solvers.registry import check_solver, get_solver, resolve, solve_pair
from cradle.solvers.series import ThreeBodyResult

_log = logging.getLogger("cradle.validity")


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
    validity: ValidityThresholds | None = None,
    **kwargs,
) -> ThreeBodyResult | TwoBodyResult | ChainResult:
    """Collide ``case`` under ``model`` at striker speeds ``velocities``.

    Parameters
    ----------
    case
        A :class:`~cradle.physics.parameters.ThreeBodyCase`,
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
    validity
        Thresholds of the validity checks (:class:`cradle.physics.validity.ValidityThresholds`;
        default: its defaults). Their values and flags go into ``result.diagnostics``
        (``reynolds``, ``capillary``, ``gap_ratio``, ``outside_validity``), with the invariant
        checks (``invariant``, ``roundoff_clipped``: :mod:`cradle.solvers.invariants`).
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
    if not isinstance(case, (ThreeBodyCase, TwoBodyCase, ChainCase)):
        raise CradleInputError("case", f"not a case object: {case!r}")
    if solver is not None and not isinstance(solver, str):
        raise CradleInputError("solver", f"must be a solver name or None, got {solver!r}")
    # bounds first (speeds, then pressures), then what the case makes of them, as the workflow checks
    velocities = speeds("velocities", velocities)
    p_gt = p_gt_values("p_gt", p_gt, velocities.size)
    if isinstance(case, ChainCase):  # St of every wetted contact representable
        for K in (case.stokes_velocity(c) for c in range(len(case.contacts))):
            if K < float("inf"):
                representable_stokes("velocities", velocities, K, f"case {case.name!r}")
    else:
        stokes_pair = (
            build_pairs(case, get_model("current"))[0]
            if isinstance(case, ThreeBodyCase)
            else build_two_body_pair(case, model)
        )
        representable_stokes("velocities", velocities, stokes_pair.stokes_velocity, f"case {case.name!r}")
    kwargs = _three_body_options(kwargs)
    if validity is None:
        validity = DEFAULT_THRESHOLDS
    elif not isinstance(validity, ValidityThresholds):
        raise CradleInputError("validity", f"must be a ValidityThresholds, got {validity!r}")
    solver = check_solver(model, solver)
    get_solver(solver).check_options(options)
    if isinstance(case, ChainCase):
        chain = chain_series(case, model, velocities, p_gt=p_gt, solver=solver, options=options, **kwargs)
        chain.diagnostics.update(chain_case_validity(case, model, chain, validity))
        _log_validity(chain.diagnostics["lane_outside_validity"], case, velocities)
        return chain
    if isinstance(case, ThreeBodyCase):
        res = get_solver(solver).function("three_body", model)(
            case, model, velocities, p_gt=p_gt, solver=solver, options=options, **kwargs
        )
        check_three_body(res, case.particle_masses)
    else:
        if kwargs:
            raise CradleInputError(sorted(kwargs)[0], "is a three-body option; a two-body case takes none")
        res = two_body(case, model, velocities, p_gt=p_gt, solver=solver, options=options)
    res.diagnostics.update(case_validity(case, model, velocities, validity, x_f23=kwargs.get("x_f23")))
    _log_validity(res.diagnostics["outside_validity"], case, velocities)
    return res


def case_validity(
    case: Case,
    model: Model,
    velocities,
    thresholds: ValidityThresholds = DEFAULT_THRESHOLDS,
    x_f23: float | None = None,
) -> dict:
    """The validity checks (:mod:`cradle.physics.validity`) of a case at striker speeds ``velocities``.

    Three bodies: the 1-2 pair at v0, the 2-3 pair at the bounds of its first approach speed,
    which lies between the 1-2 pair's common speed m1 v0 / (m1 + m2) (agglomeration) and the dry
    rebound's m1 (1 + e_d) v0 / (m1 + m2): Re at the upper bound, Ca and St at the lower."""
    v = np.atleast_1d(np.asarray(velocities, dtype=float))
    rho, sigma = case.oil.density, case.oil.surface_tension
    check = partial(pair_checks, log_tolerance=_closed_form_log_tolerance())
    if isinstance(case, TwoBodyCase):
        return check(build_two_body_pair(case, model), rho, sigma, v, thresholds)
    p12, p23 = build_pairs(case, model, x_f23=x_f23)
    m1, m2, _ = case.particle_masses
    low = m1 / (m1 + m2) * v
    high = (1.0 + p12.dry_restitution) * low
    c23 = pair_validity_between(p23, rho, sigma, low, high, thresholds, log_tolerance=_closed_form_log_tolerance())
    return combine(check(p12, rho, sigma, v, thresholds), c23)


def _closed_form_log_tolerance() -> float:
    """The closed form's resolution of ln x (its root tolerance)."""
    return resolve("cradle.solvers.closed_form.kernel:NEWTON_TOL")


def chain_case_validity(
    case: ChainCase, model: Model, res: ChainResult, thresholds: ValidityThresholds = DEFAULT_THRESHOLDS
) -> dict:
    """The validity checks of every contact of chain ``case`` per lane (docs/chains.md, validity).

    Each contact's own pair and liquid at its relative approach speeds: Re at the largest, Ca and
    St at the first. The series model records them (``res.approach_first``, ``res.approach_max``;
    after the cascade shortcut the largest is a bound, :mod:`cradle.solvers.closed_form.chain_kernel`); a
    result without them (the simultaneous model, whose films act at once) takes bounds: Re at
    :func:`relative_speed_bound`, Ca and St at v0 for the striker's contact and, for contact c, at
    the speed m_1 v0 / (m_1 + ... + m_c) of bodies 1 .. c moving as one (for three bodies the
    three-body reading). Returns per lane and contact ``reynolds``, ``capillary``, ``gap_ratio``,
    ``outside_validity``; per lane ``lane_outside_validity`` (every contact's bits); the speeds
    used, ``approach_speed_first`` and ``approach_speed_max`` (m/s), and ``approach_speeds``
    (``"recorded"`` or ``"bounds"``)."""
    v0 = np.asarray(res.velocity, dtype=float)
    m = np.asarray(case.masses, dtype=float)
    bound = np.stack([relative_speed_bound(m, c, v0) for c in range(len(case.contacts))], axis=1)
    if res.approach_first is not None and res.approach_max is not None:
        first = np.array(res.approach_first, dtype=float)
        largest = np.array(res.approach_max, dtype=float)
        # after the shortcut the largest is a bound; the energy bound holds too (docs/chains.md)
        largest = np.where(res.shortcut[:, None] & res.agglomerated, np.fmin(largest, bound), largest)
        how = "recorded"
    else:
        upstream = np.cumsum(m[:-1])
        first = m[0] * v0[:, None] / upstream[None, :]
        largest = np.maximum(bound, first)
        how = "bounds"
    liquids = [(None if con.oil is None else (con.oil.density, con.oil.surface_tension)) for con in case.contacts]
    out = chain_validity(case.pairs(model), liquids, first, largest, thresholds, _closed_form_log_tolerance())
    out["lane_outside_validity"] = np.bitwise_or.reduce(out["outside_validity"], axis=1).astype(np.int8)
    out.update(approach_speed_first=first, approach_speed_max=largest, approach_speeds=how)
    return out


def _log_validity(bits: np.ndarray, case: Case, velocities) -> None:
    bad = np.flatnonzero(bits)
    if bad.size:
        v = np.atleast_1d(velocities)
        names = sorted({n for b in bits[bad] for n in describe_validity(b).split(", ")})
        # info, not a warning: the lanes are flagged where stored (dataset, tables, job log summary)
        _log.info(
            "case %s: %d of %d lanes outside the models' validity (%s), v0 %.4g..%.4g m/s",
            case.name,
            bad.size,
            bits.size,
            ", ".join(names),
            v[bad].min(),
            v[bad].max(),
        )
