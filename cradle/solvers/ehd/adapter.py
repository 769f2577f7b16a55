"""The formal EHD solver (:mod:`cradle.solvers.ehd.collision`) behind the common two-body interface.

``solve_ehd_pair(pair, velocities, settings)`` returns a :class:`cradle.solvers.closed_form.solver.TwoBodyResult`
so that model ``kd2006`` runs through ``cradle.collide`` and the workflow like any other model.
EHD-specific results (minimum gap, peak pressure, maximum deformation, steps) travel in
``result.diagnostics``.
"""

from __future__ import annotations

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.parameters import Pair
from cradle.solvers.base import STATUS_CODE, TwoBodyResult
from cradle.solvers.ehd.collision import EHDSettings, ehd_collision

# EHD status strings onto the common status codes; anything unknown is a solver failure.
_STATUS = {"ok": STATUS_CODE["ok"], "time_limit": STATUS_CODE["time_limit"]}


def solve_ehd_pair(
    pair: Pair, criteria, velocities, settings: EHDSettings | None = None, final_gap: bool = True, collision=None
) -> TwoBodyResult:
    """The formal EHD two-body solver (registry entry ``ehd``); it has no rebound criteria (``criteria`` unused).
    ``collision(v0, pair, settings) -> EHDResult`` replaces the kd2006 collision (model ehd-pv)."""
    v0 = np.atleast_1d(np.asarray(velocities, dtype=float))
    if v0.size and not np.all(np.isfinite(v0) & (v0 > 0)):
        raise CradleInputError("velocity", f"relative approach speeds must be positive and finite, got {v0}")
    if settings is not None and not isinstance(settings, EHDSettings):
        raise CradleInputError(
            "options", f"the ehd solver takes cradle.solvers.ehd.collision.EHDSettings, not {type(settings).__name__}"
        )
    if collision is None:

        def collision(v, p, s):
            return ehd_collision(v, p.reduced_mass, p.reduced_radius, p.viscosity, p.theta, p.film.x0, s)

    rows = [collision(float(v), pair, settings) for v in v0]
    agg = np.array([r.agglomerated for r in rows], bool)
    e_w = np.array([r.e_w for r in rows])
    status = np.array([_STATUS.get(r.status, STATUS_CODE["solver_failed"]) for r in rows], np.int8)
    return TwoBodyResult(
        v0=v0,
        stokes=np.array([r.stokes for r in rows]),
        separating_speed=e_w * v0,
        e_w=np.where(agg, 0.0, e_w),
        agglomerated=agg,
        rebound_gap=np.array([r.x_turn_m for r in rows]),
        criterion=np.zeros(v0.size, np.int8),  # no rebound criterion: the rebound is elastic
        immediate=np.zeros(v0.size, bool),
        final_gap=np.full(v0.size, np.nan),
        phase=np.where(agg, 1, 0).astype(np.int8),
        status=status,
        nfev=np.array([r.nfev for r in rows], np.int64),
        solver="ehd",
        messages=[f"{r.status}: {r.message}" for r in rows],
        diagnostics={
            "epsilon": np.array([r.epsilon for r in rows]),
            "min_gap_m": np.array([r.min_gap_m for r in rows]),
            # the largest nodal pressure: a grid diagnostic (see EHDResult.peak_pressure_Pa)
            "grid_peak_pressure_Pa": np.array([r.peak_pressure_Pa for r in rows]),
            "peak_force_N": np.array([r.peak_force_N for r in rows]),
            "mean_contact_pressure_Pa": np.array([r.mean_contact_pressure_Pa for r in rows]),
            "central_gap_m": np.array([r.central_gap_m for r in rows]),
            "frozen_radius_m": np.array([r.frozen_radius_m for r in rows]),
            "max_deformation_m": np.array([r.max_deformation_m for r in rows]),
            "n_steps": np.array([r.n_steps for r in rows]),
            "wall_time_s": np.array([r.wall_time_s for r in rows]),
        },
    )
