"""The solver registry: every numerical method by name, the one place that dispatches on it.

A model (:mod:`cradle.physics.models`) names the physics and the solvers that can
integrate it; a solver names the numerics. Each entry says which problems it solves
and where its functions live, as ``"module:function"`` strings resolved on first
use (so importing cradle does not import scipy.integrate or the EHD solver):

``two_body(pair, criteria, v0, options) -> TwoBodyResult``
    one pair collision at relative approach speeds ``v0`` (m/s);
``three_body(case, model, velocities, p_gt, options, **kwargs) -> ThreeBodyResult``
    a three-body case at striker speeds ``velocities`` (m/s);
``series(pair12, pair23, criteria12, criteria23, v0, masses, max_collisions, cascade_shortcut) -> dict``
    optional: the whole series model of each lane in one call (a compiled driver), the
    per-lane arrays of a ``ThreeBodyResult`` by field name; without it the series driver of
    :mod:`cradle.solvers.series` calls ``two_body`` once per pair collision.

Add a solver by writing its module in ``cradle/solvers/`` and one entry here.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.models import Criteria, Model
from cradle.physics.parameters import Pair
from cradle.solvers.base import TwoBodyResult


@dataclass(frozen=True)
class SolverEntry:
    """One numerical method: what it solves and where its functions live."""

    name: str
    description: str
    two_body: str | None = None
    three_body: str | None = None
    series: str | None = None

    def function(self, problem: str, model: Model | None = None) -> Callable:
        target = getattr(self, problem)
        if target is None:
            what = f"model {model.name!r} (solver {self.name!r})" if model is not None else f"solver {self.name!r}"
            raise CradleInputError("model" if model is not None else "solver",
                                   f"{what} does not solve {problem.replace('_', '-')} problems")
        return resolve(target)


def resolve(target: str) -> Callable:
    """The function named by ``"module:function"``, imported on first use."""
    module, name = target.split(":")
    return getattr(importlib.import_module(module), name)


SOLVERS: dict[str, SolverEntry] = {
    "closed_form": SolverEntry(
        "closed_form", "exact in the gap: every event a root of a monotone function (series model for three bodies)",
        two_body="cradle.solvers.closed_form.solver:solve_closed_form",
        three_body="cradle.solvers.series:three_body",
        series="cradle.solvers.closed_form.kernel:series_arrays",
    ),
    "ode": SolverEntry(
        "ode", "time integration of eqs 2-3 with scipy.integrate.solve_ivp and terminal events (series model for "
        "three bodies)",
        two_body="cradle.solvers.ode.solver:solve_ode",
        three_body="cradle.solvers.series:three_body",
    ),
    "ehd": SolverEntry(
        "ehd", "formal elastohydrodynamics: Reynolds equation coupled to half-space deformation (two bodies)",
        two_body="cradle.solvers.ehd.adapter:solve_ehd_pair",
    ),
    "simultaneous": SolverEntry(
        "simultaneous", "both films of a three-body collision integrated at once, per-film events",
        two_body="cradle.solvers.simultaneous.model:simultaneous_pair",
        three_body="cradle.solvers.simultaneous.model:simultaneous_three_body",
    ),
    "ehd-pv": SolverEntry(
        "ehd-pv", "formal elastohydrodynamics with a pressure-dependent viscosity, compiled BDF; three bodies "
        "simultaneous with both films resolved",
        two_body="cradle.solvers.ehd.piezoviscous:solve_ehd_pv_pair",
        three_body="cradle.solvers.ehd.piezoviscous:three_body",
    ),
}


def get_solver(name: str) -> SolverEntry:
    if name not in SOLVERS:
        raise CradleInputError("solver", f"unknown solver {name!r}; available: {', '.join(SOLVERS)}")
    return SOLVERS[name]


def check_solver(model: Model, solver: str | None) -> str:
    """The solver to run ``model`` with: ``solver`` if the model allows it, else its default."""
    solver = solver or model.solver
    if solver not in model.solvers:
        raise CradleInputError(
            "solver", f"model {model.name!r} runs with solver {' or '.join(model.solvers)}, not {solver!r}"
        )
    get_solver(solver)
    return solver


def check_velocities(v0, what: str = "relative approach speeds") -> np.ndarray:
    """Speeds as a 1-D float array, every one positive and finite."""
    v0 = np.atleast_1d(np.asarray(v0, dtype=float))
    if v0.size and not (np.all(np.isfinite(v0)) and np.all(v0 > 0)):
        bad = v0[~(np.isfinite(v0) & (v0 > 0))][0]
        raise CradleInputError("velocity", f"{what} must be positive and finite, got {bad!r} m/s")
    return v0


def solve_pair(
    pair: Pair, criteria: Criteria, v0, solver: str = "closed_form", options=None, final_gap: bool = True
) -> TwoBodyResult:
    """Collide ``pair`` at relative approach speeds ``v0`` (m/s) with the named solver.

    Parameters
    ----------
    pair, criteria
        The two-body problem (:func:`cradle.physics.models.build_two_body_pair`,
        :func:`cradle.physics.models.criteria_for`).
    v0
        Relative approach speeds, m/s, positive and finite.
    solver
        A key of :data:`SOLVERS` that solves two-body problems.
    options
        The solver's options object (for ``ode``: :class:`cradle.solvers.ode.solver.ODEOptions`).
    final_gap
        Also locate the gap at which an agglomerating pair comes to rest (a diagnostic; the
        series driver skips it; solvers that get it for free ignore the flag).

    Returns
    -------
    TwoBodyResult

    Raises
    ------
    CradleInputError
        Unknown solver, or a speed that is not positive and finite.
    """
    v0 = check_velocities(v0)
    return get_solver(solver).function("two_body")(pair, criteria, v0, options, final_gap=final_gap)


