"""The solver registry: every numerical method by name and what it can do, the one place that
dispatches on a solver's name.

A model (:mod:`cradle.physics.models`) names the physics and the solvers that can integrate it;
a solver names the numerics. Each :class:`SolverEntry` declares what callers ask of a solver,
so that no caller tests a solver by name: the problems it solves (functions as
``"module:function"`` strings resolved on first use, so importing cradle does not import
scipy.integrate or the EHD solver), its options type, whether it is exact, the compiled kernel
groups it runs, its cost per lane and the methods it accepts. The function signatures are the
protocols below (:class:`TwoBodySolver`, :class:`ThreeBodySolver`, :class:`SeriesDriver`,
:class:`SeriesGridDriver`, :class:`ThreeBodyEvaluatorFactory`).

``chain(pairs, criteria, v0, masses, wall_last, p_gt, max_collisions, cascade_shortcut, solver, options) -> dict``
    optional: the model on a chain of N bodies (:mod:`cradle.solvers.chain_series`; the simultaneous
    model: :mod:`cradle.solvers.simultaneous.chain`).

Add a solver by writing its module (a folder under ``cradle/solvers/`` for a family) and
registering one entry: :data:`SOLVERS` here for a built-in one, :func:`register_solver` for a
plug-in; a model then names it in ``solvers``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.inputs import real_array
from cradle.physics.models import Criteria, Model
from cradle.physics.parameters import Pair
from cradle.solvers.base import TwoBodyResult
from cradle.solvers.invariants import check_two_body

if TYPE_CHECKING:
    from cradle.physics.parameters import ThreeBodyCase
    from cradle.solvers.series import ThreeBodyResult


class TwoBodySolver(Protocol):
    """One pair collision at relative approach speeds ``v0`` (m/s)."""

    def __call__(
        self, pair: Pair, criteria: Criteria | None, v0: np.ndarray, options: Any, *, final_gap: bool = True
    ) -> TwoBodyResult: ...


class ThreeBodySolver(Protocol):
    """A three-body case at striker speeds ``velocities`` (m/s)."""

    def __call__(
        self,
        case: ThreeBodyCase,
        model: Model,
        velocities: np.ndarray,
        p_gt: float,
        solver: str,
        options: Any = None,
        **kwargs: Any,
    ) -> ThreeBodyResult: ...


class SeriesDriver(Protocol):
    """The whole series model of each lane in one call (a compiled driver): the per-lane arrays
    of a ``ThreeBodyResult`` by field name. Without one the series driver of
    :mod:`cradle.solvers.series` calls the two-body solver once per pair collision."""

    def __call__(
        self,
        pair12: Pair,
        pair23: Pair,
        criteria12: Criteria,
        criteria23: Criteria,
        v0: np.ndarray,
        masses: np.ndarray,
        max_collisions: int,
        cascade_shortcut: bool,
        *,
        continuous_gaps: bool = False,
    ) -> dict[str, np.ndarray]: ...


class SeriesGridDriver(Protocol):
    """The whole series model of each point of a grid of striker speeds (rows) by p_gt (columns,
    the criteria's), St-major: ``count`` points from point ``first``, into the per-lane arrays
    ``out`` (a regime map's own arrays); returns the per-lane arrays by field name."""

    def __call__(
        self,
        pair12: Pair,
        pair23: Pair,
        criteria12: Criteria,
        criteria23: Criteria,
        v_rows: np.ndarray,
        columns: int,
        first: int,
        count: int,
        masses: Any,
        max_collisions: int,
        out: dict[str, np.ndarray] | None = None,
    ) -> dict[str, np.ndarray]: ...


class ThreeBodyEvaluatorFactory(Protocol):
    """St of the 1-2 pair -> outcome codes of a three-body case, for the critical-St searches of
    :mod:`cradle.analysis.transitions`. A three-body solver without one is evaluated through
    the series model with its two-body solver."""

    def __call__(
        self, case: ThreeBodyCase, model: Model, p_gt: float, x_f23: float | None
    ) -> Callable[[np.ndarray], np.ndarray]: ...


@dataclass(frozen=True)
class SolverEntry:
    """One numerical method: what it solves, where its functions live and what it can do.

    name, description
        The name models and configs use, and one line on the method.
    two_body, three_body, series, series_grid, three_body_evaluator
        ``"module:function"`` of the functions it provides (protocols of the module
        docstring); None where it does not provide one.
    options
        ``"module:Class"`` of its options type, a frozen dataclass validated on construction
        (None: the solver takes no options).
    options_key
        The study key (``studies.<name>.<key>``) whose mapping builds its options in a study
        (None: studies run it with default options).
    exact
        Exact in the gap (every event a root of a monotone function): no integrator error, so no
        decision margin (``marginal``) and no integrator messages; the boundary figures and the
        closed-form critical-St searches run only on exact solvers.
    kernel_groups
        The numba kernel groups (:mod:`cradle.solvers.compiled.groups`) it always runs.
    method_kernel_groups
        (method, groups) pairs: the further kernel groups of a compiled method of its options.
    lane_seconds
        Estimated CPU seconds per lane (one collision at one speed): the planner's budget check
        and its split of a study into jobs.
    methods
        ``"module:NAME"`` of the tuple of method names its options accept (None: no choice).
    grid_discretised
        Solved on a spatial grid (the EHD film): studies estimate its discretisation error.
    critical_search
        (keyword, value) pairs of the critical-St search that suit its cost (an integration per
        point gets a coarser grid than a closed form).
    chain, chain_max_contacts, chain_needs_films
        ``"module:function"`` of its model on chains of N bodies, the most contacts that
        takes (None: any), and whether it needs a film at every contact (no dry contact).
    cli_defaults
        (``"method"``, name) and (``"rtol"``, value) of a ``cradle collide`` run whose options
        ``--method`` and ``--rtol`` build (empty: the command line takes no integrator options).
    """

    name: str
    description: str
    two_body: str | None = None
    three_body: str | None = None
    series: str | None = None
    #: the series model over a grid of speeds by p_gt into given arrays (a regime map)
    series_grid: str | None = None
    #: the model on a chain of N bodies (cradle.solvers.chain_series), per-lane arrays by name
    chain: str | None = None
    #: the most contacts its ``chain`` function takes (None: any number)
    chain_max_contacts: int | None = None
    #: its ``chain`` function integrates films and refuses a dry contact
    chain_needs_films: bool = False
    three_body_evaluator: str | None = None
    options: str | None = None
    options_key: str | None = None
    exact: bool = False
    kernel_groups: tuple[str, ...] = ()
    method_kernel_groups: tuple[tuple[str, tuple[str, ...]], ...] = ()
    lane_seconds: float = 1.0
    methods: str | None = None
    grid_discretised: bool = False
    critical_search: tuple[tuple[str, Any], ...] = ()
    cli_defaults: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if not self.name or not isinstance(self.name, str):
            raise CradleInputError("solver", f"a solver entry needs a name, got {self.name!r}")
        if self.two_body is None and self.three_body is None:
            raise CradleInputError("solver", f"solver {self.name!r} solves neither two- nor three-body problems")
        for what in (
            "two_body",
            "three_body",
            "series",
            "series_grid",
            "three_body_evaluator",
            "options",
            "methods",
            "chain",
        ):
            target = getattr(self, what)
            if target is not None and (not isinstance(target, str) or target.count(":") != 1):
                raise CradleInputError(f"solver.{what}", f"solver {self.name!r}: must be 'module:name', got {target!r}")
        if not (isinstance(self.lane_seconds, (int, float)) and self.lane_seconds > 0):
            raise CradleInputError(
                "solver.lane_seconds", f"solver {self.name!r}: must be > 0 s, got {self.lane_seconds!r}"
            )

    def function(self, problem: str, model: Model | None = None) -> Callable:
        target = getattr(self, problem)
        if target is None:
            what = f"model {model.name!r} (solver {self.name!r})" if model is not None else f"solver {self.name!r}"
            raise CradleInputError(
                "model" if model is not None else "solver",
                f"{what} does not solve {problem.replace('_', '-')} problems",
            )
        return resolve(target)

    @property
    def solves_three_body(self) -> bool:
        return self.three_body is not None

    @property
    def options_type(self) -> type | None:
        return None if self.options is None else resolve(self.options)

    @property
    def accepted_methods(self) -> tuple[str, ...]:
        return () if self.methods is None else tuple(resolve(self.methods))

    def check_options(self, options: Any, key: str = "options") -> Any:
        """``options`` if it is this solver's options type (None stays None: the defaults)."""
        if options is None:
            return None
        kind = self.options_type
        if kind is None:
            raise CradleInputError(key, f"solver {self.name!r} takes no options, got {type(options).__name__}")
        if not isinstance(options, kind):
            raise CradleInputError(key, f"solver {self.name!r} takes {kind.__name__}, got {type(options).__name__}")
        return options

    def study_options(self, study: Mapping[str, Any]) -> Any:
        """The options a study spec gives this solver (its ``options_key`` mapping), or None."""
        kind = self.options_type
        if self.options_key is None or kind is None:
            return None
        return kind(**study.get(self.options_key, {}))

    def groups(self, method: str | None = None) -> tuple[str, ...]:
        """The kernel groups it runs with options of ``method`` (None: the default method)."""
        extra = dict(self.method_kernel_groups).get(method, ()) if method is not None else ()
        return tuple(sorted({*self.kernel_groups, *extra}))


def resolve(target: str) -> Any:
    """The object named by ``"module:name"``, imported on first use."""
    module, name = target.split(":")
    return getattr(importlib.import_module(module), name)


SOLVERS: dict[str, SolverEntry] = {
    "closed_form": SolverEntry(
        "closed_form",
        "exact in the gap: every event a root of a monotone function (series model for three bodies)",
        two_body="cradle.solvers.closed_form.solver:solve_closed_form",
        three_body="cradle.solvers.series:three_body",
        series="cradle.solvers.closed_form.series_kernel:series_arrays",
        series_grid="cradle.solvers.closed_form.series_kernel:series_grid",
        exact=True,
        kernel_groups=("closed_form",),
        lane_seconds=2e-5,
        chain="cradle.solvers.chain_series:chain_compiled",
    ),
    "ode": SolverEntry(
        "ode",
        "time integration of eqs 2-3 with scipy.integrate.solve_ivp and terminal events (series model for "
        "three bodies)",
        two_body="cradle.solvers.ode.solver:solve_ode",
        three_body="cradle.solvers.series:three_body",
        options="cradle.solvers.ode.solver:ODEOptions",
        options_key="ode",
        method_kernel_groups=(("compiled_dopri5", ("compiled_ode",)),),
        lane_seconds=1e-2,
        methods="cradle.solvers.ode.solver:ODE_METHODS",
        cli_defaults=(("method", "Radau"), ("rtol", 1e-8)),
        chain="cradle.solvers.chain_series:chain_by_pairs",
    ),
    "ehd": SolverEntry(
        "ehd",
        "formal elastohydrodynamics: Reynolds equation coupled to half-space deformation (two bodies)",
        two_body="cradle.solvers.ehd.adapter:solve_ehd_pair",
        options="cradle.solvers.ehd.collision:EHDSettings",
        kernel_groups=("ehd",),
        lane_seconds=0.2,
        methods="cradle.solvers.ehd.collision:EHD_METHODS",
        grid_discretised=True,
        chain="cradle.solvers.chain_series:chain_single_contact",
        chain_max_contacts=1,
    ),
    "simultaneous": SolverEntry(
        "simultaneous",
        "both films of a three-body collision integrated at once, per-film events",
        two_body="cradle.solvers.simultaneous.model:simultaneous_pair",
        three_body="cradle.solvers.simultaneous.model:simultaneous_three_body",
        three_body_evaluator="cradle.solvers.simultaneous.model:simultaneous_evaluator",
        options="cradle.solvers.simultaneous.model:SimultaneousOptions",
        kernel_groups=("simultaneous",),
        lane_seconds=5e-3,
        methods="cradle.solvers.simultaneous.model:SIM_METHODS",
        critical_search=(("n_grid", 120), ("rtol", 1e-6)),
        chain="cradle.solvers.simultaneous.chain:chain_simultaneous",
        chain_needs_films=True,
    ),
    "ehd-pv": SolverEntry(
        "ehd-pv",
        "formal elastohydrodynamics with a pressure-dependent viscosity, compiled BDF; three bodies "
        "simultaneous with both films resolved",
        two_body="cradle.solvers.ehd.piezoviscous:solve_ehd_pv_pair",
        three_body="cradle.solvers.ehd.piezoviscous:three_body",
        three_body_evaluator="cradle.solvers.ehd.piezoviscous:three_body_evaluator",
        options="cradle.solvers.ehd.piezoviscous:PiezoviscousSettings",
        kernel_groups=("ehd",),
        lane_seconds=1.0,
        methods="cradle.solvers.ehd.collision:EHD_METHODS",
        grid_discretised=True,
        chain="cradle.solvers.chain_series:chain_single_contact",
        chain_max_contacts=1,
    ),
}


def register_solver(entry: SolverEntry) -> SolverEntry:
    """Add a solver (a plug-in) to :data:`SOLVERS`; a model lists its name in ``solvers``."""
    if not isinstance(entry, SolverEntry):
        raise CradleInputError("solver", f"register a SolverEntry, got {type(entry).__name__}")
    if entry.name in SOLVERS:
        raise CradleInputError("solver", f"a solver named {entry.name!r} is registered already")
    SOLVERS[entry.name] = entry
    return entry


def kernel_groups_of(solvers: Iterable[str], study: Mapping[str, Any] | None = None) -> list[str]:
    """The kernel groups that running ``solvers`` needs (sorted), with the methods a study spec
    gives their options (``study[entry.options_key]["method"]``)."""
    out: set[str] = set()
    for name in solvers:
        entry = get_solver(name)
        options = (study or {}).get(entry.options_key, {}) if entry.options_key else {}
        out.update(entry.groups((options or {}).get("method")))
    return sorted(out)


def get_solver(name: str) -> SolverEntry:
    if name not in SOLVERS:
        raise CradleInputError("solver", f"unknown solver {name!r}; available: {', '.join(SOLVERS)}")
    return SOLVERS[name]


def chain_refusal(solver: str, n_contacts: int, dry_contact: str | None = None) -> str | None:
    """Why ``solver`` cannot run a chain of ``n_contacts`` contacts (``dry_contact``: the label of
    its first dry contact, if any), or None when it can: the one rule the config and
    :func:`cradle.collide` both apply."""
    entry = get_solver(solver)
    if entry.chain is None:
        return "has no model on chains"
    if entry.chain_max_contacts is not None and n_contacts > entry.chain_max_contacts:
        return f"runs on chains of at most {entry.chain_max_contacts} contact(s), not {n_contacts}"
    if entry.chain_needs_films and dry_contact is not None:
        return f"needs a film at every contact, and contact {dry_contact} is dry"
    return None


def check_solver(model: Model, solver: str | None) -> str:
    """The solver to run ``model`` with: ``solver`` if the model allows it, else its default."""
    solver = solver or model.solver
    if solver not in model.solvers:
        raise CradleInputError(
            "solver", f"model {model.name!r} runs with solver {' or '.join(model.solvers)}, not {solver!r}"
        )
    get_solver(solver)
    return solver


def exact_solver_for(model: Model) -> str | None:
    """The first exact solver (``SolverEntry.exact``) that ``model`` allows, or None: the reference a
    time integrator's result is re-checked against."""
    return next((name for name in model.solvers if name in SOLVERS and SOLVERS[name].exact), None)


def check_velocities(v0, what: str = "relative approach speeds") -> np.ndarray:
    """Speeds as a 1-D float array, every one positive and finite."""
    v0 = real_array("velocity", v0, "m/s", allow_empty=True)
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
        The solver's options object (its entry's ``options_type``; None: the defaults).
    final_gap
        Also locate the gap at which an agglomerating pair comes to rest (a diagnostic; the
        series driver skips it; solvers that get it for free ignore the flag).

    Returns
    -------
    TwoBodyResult
        Checked by :func:`cradle.solvers.invariants.check_two_body` (roundoff clipped and counted,
        broken invariants in ``diagnostics["invariant"]``).

    Raises
    ------
    CradleInputError
        Unknown solver, or a speed that is not positive and finite.
    """
    v0 = check_velocities(v0)
    entry = get_solver(solver)
    res = entry.function("two_body")(pair, criteria, v0, entry.check_options(options), final_gap=final_gap)
    return check_two_body(res, pair.dry_restitution)
