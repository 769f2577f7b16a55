"""Model ``ehd-pv``, two-body: the formal EHD collision of ``kd2006`` with a pressure-dependent
viscosity mu(p) in the Reynolds equation (docs/ehd_pv.md).

Everything of kd2006 is kept (finite wetted layer with moving meniscus, half-space deflection,
mass-conserving cavitation at ``cavitation_gauge_pressure_Pa``, rigid closed-form entry). The
only change is the film conductance: the flux is h^3 dq/dr / (12 mu0) with the reduced pressure
q(p) = int_0^p mu0/mu(s) ds of :mod:`cradle.physics.piezoviscosity` (Barus or Roelands), so
that the discrete flux between two nodes is exact for the segment's integrated fluidity
however steeply mu rises. The film starts with the rigid quasi-steady reduced pressure
q = 3 mu0 a v (1/h^2 - 1/x0^2) (eq. 5 for q) and its pressure p = q^-1.

Entry points: :func:`ehd_pv_collision` (SI arguments, like :func:`cradle.solvers.ehd.collision.ehd_collision`)
and :func:`solve_ehd_pv_pair` (a :class:`cradle.physics.parameters.Pair`, the common two-body result).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.models import build_pairs, get_model
from cradle.physics.piezoviscosity import LAWS, ViscosityLaw, dimensionless_law, log_viscosity_ratio
from cradle.solvers.base import STATUS_NAMES
from cradle.solvers.ehd.adapter import solve_ehd_pair
from cradle.solvers.ehd.collision import EHDResult, EHDSettings, collide_with_law
from cradle.solvers.ehd.three_body import ThreeBodyEHDSettings, collide_three_body

DEFAULT_LAW = "barus"


@dataclass(frozen=True)
class PiezoviscousSettings:
    """Settings of model ehd-pv: the viscosity law, the pressure-viscosity coefficient (None:
    the oil's nominal value from oils.yaml), and the EHD numerics (grid, tolerances, events)."""

    law: str = DEFAULT_LAW
    alpha_per_Pa: float | None = None
    ehd: EHDSettings = field(default_factory=EHDSettings)
    #: numerics of the three-body run (None: ThreeBodyEHDSettings())
    three_body: ThreeBodyEHDSettings | None = None

    @property
    def radial_cells(self) -> int:
        """Cells of the two-body radial grid (the grid-refinement studies vary it)."""
        return self.ehd.radial_cells

    def with_radial_cells(self, n: int) -> PiezoviscousSettings:
        """These settings on a two-body radial grid of ``n`` cells."""
        return replace(self, ehd=self.ehd.with_radial_cells(n))

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise CradleInputError("law", f"unknown viscosity law {self.law!r}; allowed: {', '.join(LAWS)}")
        if self.alpha_per_Pa is not None and not (math.isfinite(self.alpha_per_Pa) and self.alpha_per_Pa >= 0):
            raise CradleInputError("alpha_per_Pa", f"must be a finite number >= 0 (1/Pa), got {self.alpha_per_Pa!r}")
        if not isinstance(self.ehd, EHDSettings):
            raise CradleInputError(
                "ehd", f"must be cradle.solvers.ehd.collision.EHDSettings, got {type(self.ehd).__name__}"
            )


def ehd_pv_collision(
    v0: float,
    reduced_mass_kg: float,
    reduced_radius_m: float,
    viscosity_Pa_s: float,
    theta_per_Pa: float,
    x0_m: float,
    law: ViscosityLaw,
    settings: EHDSettings | None = None,
) -> EHDResult:
    """Two-body piezoviscous EHD collision; ``viscosity_Pa_s`` is mu0 (atmospheric pressure).

    Returns the :class:`cradle.solvers.ehd.collision.EHDResult` of the collision; numerical trouble is
    reported in its status (e_w = 0 then). The converged film measures (peak force, mean contact
    pressure, central gap, frozen radius) are fields of the result; ``peak_pressure_Pa`` is a grid
    diagnostic.
    """
    if not isinstance(law, ViscosityLaw):
        raise CradleInputError("law", f"must be a cradle.physics.piezoviscosity.ViscosityLaw, got {law!r}")
    return collide_with_law(
        v0,
        reduced_mass_kg,
        reduced_radius_m,
        viscosity_Pa_s,
        theta_per_Pa,
        x0_m,
        settings,
        viscosity_law=lambda pscale: dimensionless_law(law, viscosity_Pa_s, pscale),
    )


def law_for(source, settings: PiezoviscousSettings) -> ViscosityLaw:
    """The viscosity law under ``settings``: alpha from settings, else ``source.pressure_viscosity``
    (an :class:`~cradle.physics.parameters.Oil` or a :class:`~cradle.physics.parameters.Pair`)."""
    alpha = settings.alpha_per_Pa
    if alpha is None:
        alpha = getattr(source, "pressure_viscosity", None)
        if alpha is None:
            raise CradleInputError(
                "oils.<oil>.pressure_viscosity_coefficient_per_GPa",
                "model ehd-pv needs the oil's pressure-viscosity coefficient (or alpha_per_Pa in the options)",
            )
    return ViscosityLaw(settings.law, float(alpha))


def log10_viscosity_rise(law: ViscosityLaw, mu0_Pa_s: float, p_Pa: float) -> float:
    """log10(mu(p)/mu0): how many orders of magnitude the viscosity rose at gauge pressure p,
    computed in log space (Barus: alpha p / ln 10; Roelands: (ln mu0 + 9.67)((1 + p/p_r)^Z - 1)
    / ln 10), finite for every finite p (mu itself would overflow beyond ~700 e-folds)."""
    if not math.isfinite(p_Pa):
        return math.nan
    return float(log_viscosity_ratio(law, p_Pa, mu0_Pa_s)) / math.log(10.0)


def solve_ehd_pv_pair(pair, criteria, velocities, options: PiezoviscousSettings | None = None, final_gap: bool = True):
    """Registry entry ``ehd-pv`` (two bodies; no rebound criteria, ``criteria`` unused): model
    ehd-pv on one pair (alpha from the pair's oil unless the options give it) at each speed: the common two-body result
    (:class:`cradle.solvers.base.TwoBodyResult`), with ``log10_viscosity_rise`` (at the mean contact
    pressure), ``grid_peak_log10_viscosity_rise`` (at the largest nodal pressure: a grid
    diagnostic) and the law's alpha in ``diagnostics``."""
    opts = options or PiezoviscousSettings()
    if not isinstance(opts, PiezoviscousSettings):
        raise CradleInputError("options", f"model ehd-pv takes PiezoviscousSettings, not {type(opts).__name__}")
    law = law_for(pair, opts)

    def collision(v, p, s):
        return ehd_pv_collision(v, p.reduced_mass, p.reduced_radius, p.viscosity, p.theta, p.film.x0, law, s)

    res = solve_ehd_pair(pair, None, velocities, opts.ehd, collision=collision)
    # the rise at the mean contact pressure converges; at the axis cell's peak it is a grid diagnostic
    res.diagnostics["log10_viscosity_rise"] = np.array(
        [log10_viscosity_rise(law, pair.viscosity, p) for p in res.diagnostics["mean_contact_pressure_Pa"]]
    )
    res.diagnostics["grid_peak_log10_viscosity_rise"] = np.array(
        [log10_viscosity_rise(law, pair.viscosity, p) for p in res.diagnostics["grid_peak_pressure_Pa"]]
    )
    res.diagnostics["alpha_per_Pa"] = np.full(res.v0.size, law.alpha_per_Pa)
    res.solver = "ehd-pv"
    return res


def three_body(
    case,
    model,
    velocities,
    p_gt=None,
    solver=None,
    options: PiezoviscousSettings | None = None,
    x_f23: float | None = None,
    **kwargs,
):
    """Registry entry ``ehd-pv`` (three bodies): the simultaneous collision with both films resolved,
    as a :class:`cradle.solvers.series.ThreeBodyResult` (``p_gt`` unused: no glass transition)."""
    opts = options or PiezoviscousSettings()
    if not isinstance(opts, PiezoviscousSettings):
        raise CradleInputError("options", f"model ehd-pv takes PiezoviscousSettings, not {type(opts).__name__}")
    if kwargs:
        raise CradleInputError(next(iter(kwargs)), "not an option of model ehd-pv (allowed: x_f23)")
    return collide_three_body(
        case,
        velocities,
        law_for(case.oil, opts),
        opts.three_body,
        x_f23=x_f23,
        model_name=getattr(model, "name", "ehd-pv"),
    )


def three_body_evaluator(
    case,
    model=None,
    p_gt: float | None = None,
    x_f23: float | None = None,
    options: PiezoviscousSettings | None = None,
    flagged: list | None = None,
    timing: list | None = None,
):
    """St (of the 1-2 pair) -> outcome codes of model ehd-pv on a three-body case (one collision per
    value: about 0.2-0.5 s of CPU each, so keep the St grids of critical-St searches coarse).
    ``model`` defaults to ehd-pv; ``p_gt`` is unused (no glass transition in this model).

    Lanes that end flagged (solver status not ok: failure, time limit, evaluation cap; counted as
    FA) are appended to ``flagged`` as (St, status name, message), as the simultaneous model's
    evaluator does, so that a caller reports them; ``timing`` gets each collision's CPU seconds.
    """
    opts = options or PiezoviscousSettings()
    model = get_model("ehd-pv") if model is None else model
    K = build_pairs(case, model, x_f23=x_f23)[0].stokes_velocity
    law = law_for(case.oil, opts)

    def evaluate(st):
        st = np.atleast_1d(np.asarray(st, dtype=float))
        t = time.process_time()
        r = collide_three_body(case, st * K, law, opts.three_body, x_f23=x_f23)
        if timing is not None:
            timing.extend([(time.process_time() - t) / st.size] * st.size)
        if flagged is not None:
            for s, status, capped, msg in zip(st, r.solver_status, r.capped, r.messages):
                if status != 0 or capped:
                    flagged.append((float(s), STATUS_NAMES[int(status)] + (", capped" if capped else ""), msg))
        return r.outcome

    return evaluate
