"""The simultaneous model on a chain of N bodies: every one of the N - 1 films acts at once.

The model of :mod:`cradle.solvers.simultaneous.model` is written for a chain of balls joined by
films (the tridiagonal inverse-mass matrix, per-film events, sequential impulses, sustained
contact); the three-body case is its chain of two films. This module runs it on a
:class:`cradle.physics.chain.ChainCase` (docs/chains.md), with each contact's own film, rebound
criteria and e_d, and returns the per-lane arrays of the chain series
(:func:`cradle.solvers.chain_series.chain_series` builds the result).

A wall is the last body: immobile, of infinite mass. It enters the inverse-mass matrix through
1/m = 0; the compiled impulse splits a pair's momentum in the ratio m_k / (m_k + m_{k+1}), which
for the wall is taken in its limit by a finite mass ``WALL_MASS_RATIO`` times the striker's --
so large that 1/m vanishes against every sphere's in double precision and the ratios are exactly
0 and 1 -- so the wall's momentum is not conserved, the spheres' energy is.

Dry contacts (no film) are refused: the simultaneous model's films are its physics; a dry chain
is the series model's (instantaneous collisions).
"""

from __future__ import annotations

import numpy as np

from cradle.errors import CradleInputError
from cradle.solvers.simultaneous.model import chain_runs

#: The wall's mass in units of the striker's: 1/m rounds to zero against any sphere of the
#: chain (mass ratios down to 1e-250 keep it so) and m_k / (m_k + m_wall) to exactly 0.
WALL_MASS_RATIO = 1e300


def chain_simultaneous(
    pairs, criteria, v0, masses, wall_last, p_gt, max_collisions, cascade_shortcut, solver, options
) -> dict[str, np.ndarray]:
    """The simultaneous model on a chain (the registry's ``chain`` protocol).

    ``max_collisions`` and ``cascade_shortcut`` are knobs of the series model; the cap of a
    simultaneous run is ``options.max_events`` (its integrator restarts), so they are not used.
    """
    dry = [c for c, pair in enumerate(pairs) if pair is None]
    if dry:
        raise CradleInputError(
            "case",
            f"contact {dry[0]} is dry: the simultaneous model integrates the films of a chain and "
            "needs a film at every contact (dry contacts run with the series model, solver closed_form)",
        )
    m = np.asarray(masses, dtype=float)
    m_run = m.copy()
    if wall_last:
        m_run[-1] = WALL_MASS_RATIO * m[0]
    if not np.all(np.isfinite(m_run)):
        raise CradleInputError("case", "only the last body of a chain may be a wall (infinite mass)")
    lanes = chain_runs(pairs, criteria, m_run, v0, p_gt, options)
    n, nc = v0.size, m.size - 1
    W = lanes.W * v0[:, None]  # v_k - v_{k+1}, m/s
    # v_k = v_{k+1} + W_k; the last body's speed from the wall (0) or from the momentum m_1 v0.
    tail = np.zeros((n, nc + 1))
    tail[:, :-1] = np.cumsum(W[:, ::-1], axis=1)[:, ::-1]  # v_k - v_N
    if wall_last:
        v_last = np.zeros(n)
    else:
        v_last = (m[0] * v0 - tail @ m) / m.sum()
    vel = v_last[:, None] + tail
    if wall_last:
        vel[:, -1] = 0.0
    n_reb, n_con = lanes.n_reb, lanes.n_contact
    messages = [f"v0={v:.6g} m/s: {text}" for v, text in zip(v0, lanes.messages) if text]
    return dict(
        final_velocities=vel,
        agglomerated=lanes.agglomerated,
        first_criterion=lanes.first_crit,
        n_rebounds=n_reb.astype(np.int32),
        n_collisions=(n_reb.sum(axis=1) + n_con.sum(axis=1)).astype(np.int64),
        capped=lanes.capped,
        cap_reason=np.zeros(n, np.int8),  # a capped run's own message names the event cap
        shortcut=np.zeros(n, np.bool_),
        solver_status=lanes.status.astype(np.int8),
        nfev=lanes.nfev,
        messages=messages,
    )


__all__ = ["WALL_MASS_RATIO", "chain_simultaneous"]
