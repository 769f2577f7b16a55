"""The three-body series model (section 3 of the paper, physics-notes section 4).

Particles 1 (striker), 2 and 3 start with velocities (v0, 0, 0). Pair 1-2
collides, then 2-3, then whichever pair still approaches, until none does.
After a pair collision the pair is not approaching, so the series strictly
alternates 1-2, 2-3, 1-2, ... With the closed form the whole series of each lane
runs in one compiled loop, lanes in parallel (cradle/solvers/closed_form/kernel.py);
with a time integrator every lane of a batch collides the same pair in the same
iteration: the batch loop below runs on arrays with a mask of lanes still going.

Every repeat of a pair starts at its x0 and ends at its x_f or on
agglomeration. A pair is agglomerated when its last collision ended in
agglomeration.

A fully agglomerating cascade never ends (relative speeds shrink
geometrically), so two exits are used, both exact:

* ``cascade`` shortcut: every two-body model here has a separation speed that
  is non-decreasing in the impact speed (a faster approach reaches each
  criterion at a larger gap with a larger speed and leaves less outbound
  resistance), so a pair that agglomerated at speed s agglomerates at every
  lower speed. If both pairs' last collisions agglomerated, the pair now
  approaching does so at r <= its last agglomeration speed, and the speed that
  its agglomeration would hand to the other pair (m_i r / (m_i + m_j)) is
  <= the other pair's last agglomeration speed, then every later collision is
  an agglomeration at a strictly smaller speed: the lane ends with all three
  particles at the common velocity (momentum / total mass).
* the collision cap ``max_collisions``: a lane that reaches it is flagged
  ``capped`` and its outcome is the state at the cap.

Continuous gaps (``continuous_gaps=True``, closed form only) is the series model with the
gap bookkeeping of the simultaneous model (:mod:`cradle.solvers.simultaneous.model`), which
tracks every gap through the whole run: each repeat of a pair starts at the gap where its
last collision left it -- where it came to rest if it agglomerated, at its film's edge
x_f if it separated (outside the film no force acts, so a re-approach enters the film
there; for the 2-3 pair x_f = x_excess, not x_0,2-3). The first collision of each pair
starts at its x0 as before, so a lane in which no pair collides twice is unchanged. An
agglomeration cascade then reaches deeper at every collision and the speed argument of
the shortcut fails; it is replaced by an exact bound: if the other pair is agglomerated
and, with every later collision an agglomeration, the approach speeds fall geometrically
(ratio q = m1 m3 / ((m1 + m2)(m2 + m3)) per cycle), the deepest gap each pair can reach
(the layer integral of all its later approach speeds) is computed, and the lane ends
when no rebound criterion can hold there at the largest of those speeds (the
glass-transition pressure grows with the speed and falls with the gap; x_r grows with
the speed; x_b is fixed). The x_r bookkeeping needs no option: in a series every approach
starts impulsively, so the simultaneous model's running maximum of the approach speed is
eq 12's initial speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.inputs import boolean, integer, real_array
from cradle.physics.models import MODELS, Model, build_pairs, criteria_for
from cradle.physics.parameters import OUTCOME_NAMES, Pair, ThreeBodyCase
from cradle.solvers.base import STATUS_CODE
from cradle.solvers.registry import exact_solver_for, get_solver, solve_pair


def outcome_code(agglomerated_12, agglomerated_23):
    """FA=0 (both), NC=1 (1-2 only), RNC=2 (2-3 only), FS=3 (neither)."""
    a12 = np.asarray(agglomerated_12, bool)
    a23 = np.asarray(agglomerated_23, bool)
    return np.where(a12, np.where(a23, 0, 1), np.where(a23, 2, 3)).astype(np.int8)


@dataclass
class ThreeBodyResult:
    """Per impact speed: Stokes number, e_w of both pairs, outcome and diagnostics."""

    velocity: np.ndarray  # striker impact speed v0, m/s
    stokes: np.ndarray  # St of the 1-2 pair at v0 (eq 1)
    e_w12: np.ndarray  # eq 9
    e_w23: np.ndarray  # eq 10
    outcome: np.ndarray  # int8 code into OUTCOME_NAMES
    n_collisions: np.ndarray  # pair collisions in the series (cascade shortcut excluded)
    capped: np.ndarray  # bool: the lane hit max_collisions
    shortcut: np.ndarray  # bool: the lane ended through the agglomeration-cascade shortcut
    first_criterion_12: np.ndarray  # int8 code into cradle.solvers.base.CRITERION_NAMES
    first_criterion_23: np.ndarray
    final_velocities: np.ndarray  # (n, 3), m/s
    solver_status: np.ndarray  # int8: worst status over the lane's pair collisions
    nfev: np.ndarray  # total function evaluations / iterations over the lane
    n_rebounds_12: np.ndarray
    n_rebounds_23: np.ndarray
    solver: str = "closed_form"
    model: str = "current"
    messages: list[str] = field(default_factory=list)
    #: time integrators only: a pair decision of the lane lay within the integrator's error of the
    #: agglomerate/separate boundary (a possible misclassification; see README)
    marginal: np.ndarray | None = None
    #: per-lane checks added where the result is made (``invariant``, ``roundoff_clipped``; the
    #: validity checks of :mod:`cradle.physics.validity`)
    diagnostics: dict = field(default_factory=dict)

    @property
    def outcome_names(self) -> list[str]:
        return [OUTCOME_NAMES[c] for c in self.outcome]


def _post_collision(vi, vj, mi, mj, u):
    """Velocities after a pair collision with separating speed u (momentum conserved)."""
    vcm = (mi * vi + mj * vj) / (mi + mj)
    return vcm - u * mj / (mi + mj), vcm + u * mi / (mi + mj)


def series(
    pair12: Pair,
    pair23: Pair,
    model: Model,
    velocities,
    p_gt=P_GT_DEFAULT,
    solver: str = "closed_form",
    options=None,
    masses: tuple[float, float, float] | None = None,
    max_collisions: int = 500,
    cascade_shortcut: bool = True,
    continuous_gaps: bool = False,
) -> ThreeBodyResult:
    """Run the series model on given pairs for an array of striker speeds (m/s).

    ``p_gt`` (Pa) is a scalar or an array broadcastable to ``velocities`` (one per lane).
    ``continuous_gaps``: each repeat of a pair starts where its last collision left it (the
    simultaneous model's bookkeeping, module docstring); the closed form only.
    """
    v0 = real_array("velocities", velocities, "m/s", allow_empty=True)
    if v0.size and not (np.all(np.isfinite(v0)) and np.all(v0 > 0)):
        bad = v0[~(np.isfinite(v0) & (v0 > 0))][0]
        raise CradleInputError("velocity", f"impact velocities must be positive and finite, got {bad!r} m/s")
    max_collisions = integer("max_collisions", max_collisions, minimum=2)
    cascade_shortcut = boolean("cascade_shortcut", cascade_shortcut)
    continuous_gaps = boolean("continuous_gaps", continuous_gaps)
    if masses is None:
        masses = (pair12.mass1, pair12.mass2, pair23.mass2)
    m = np.asarray(masses, dtype=float)
    pairs = (pair12, pair23)
    n = v0.size
    per_lane = np.ndim(p_gt) > 0
    if per_lane:
        p_gt = np.broadcast_to(np.asarray(p_gt, dtype=float), v0.shape)
    crits = (criteria_for(pair12, model, p_gt), criteria_for(pair23, model, p_gt))
    entry = get_solver(solver)
    if continuous_gaps and entry.series is None:
        raise CradleInputError(
            "continuous_gaps",
            f"the series model with continuous gaps runs on the closed form "
            f"only (a collision starting at any gap inside the film), not on solver {solver!r}",
        )
    entry.check_options(options)
    if entry.series is not None:
        # the whole series of each lane in one call (closed form: cradle/solvers/closed_form/kernel.py)
        out = entry.function("series")(
            pair12,
            pair23,
            crits[0],
            crits[1],
            v0,
            m,
            int(max_collisions),
            cascade_shortcut,
            continuous_gaps=bool(continuous_gaps),
        )
        return ThreeBodyResult(velocity=v0, stokes=v0 / pair12.stokes_velocity, **out, solver=solver, model=model.name)
    vel = np.zeros((n, 3))
    vel[:, 0] = v0
    agg = np.zeros((n, 2), bool)
    last_agg_speed = np.full((n, 2), -np.inf)  # speed of each pair's last collision if it agglomerated
    first_crit = np.full((n, 2), -1, np.int8)
    n_coll = np.zeros(n, np.int32)
    n_reb = np.zeros((n, 2), np.int32)
    status = np.zeros(n, np.int8)
    nfev = np.zeros(n, np.int64)
    capped = np.zeros(n, bool)
    shortcut = np.zeros(n, bool)
    marginal = np.zeros(n, bool)
    messages: list[str] = []
    active = np.arange(n)
    k = 0  # which pair collides: 0 -> 1-2, 1 -> 2-3
    while active.size:
        i, j = k, k + 1
        rel = vel[active, i] - vel[active, j]
        approaching = rel > 0
        active = active[approaching]
        rel = rel[approaching]
        if active.size == 0:
            break
        if cascade_shortcut:
            other = 1 - k
            frac = m[i] / (m[i] + m[j]) if k == 0 else m[j] / (m[i] + m[j])
            cut = (
                agg[active, other] & (rel <= last_agg_speed[active, k]) & (frac * rel <= last_agg_speed[active, other])
            )
            if np.any(cut):
                lanes = active[cut]
                vcommon = (vel[lanes] @ m) / m.sum()
                vel[lanes] = vcommon[:, None]
                agg[lanes] = True
                shortcut[lanes] = True
                active = active[~cut]
                rel = rel[~cut]
                if active.size == 0:
                    break
        hit_cap = n_coll[active] >= max_collisions
        if np.any(hit_cap):
            capped[active[hit_cap]] = True
            active = active[~hit_cap]
            rel = rel[~hit_cap]
            if active.size == 0:
                break
        crit = crits[k]
        if per_lane and crit.p_gt is not None:
            crit = replace(crit, p_gt=crit.p_gt[active])
        res = solve_pair(pairs[k], crit, rel, solver=solver, options=options, final_gap=False)
        vi, vj = _post_collision(vel[active, i], vel[active, j], m[i], m[j], res.separating_speed)
        vel[active, i] = vi
        vel[active, j] = vj
        agg[active, k] = res.agglomerated
        last_agg_speed[active, k] = np.where(res.agglomerated, rel, -np.inf)
        fc = first_crit[active, k]
        first_crit[active, k] = np.where(fc < 0, res.criterion, fc)
        n_reb[active, k] += np.isfinite(res.rebound_gap)
        n_coll[active] += 1
        status[active] = np.maximum(status[active], res.status)
        nfev[active] += res.nfev
        if "marginal" in res.diagnostics:
            marginal[active] |= res.diagnostics["marginal"]
        if res.messages and not entry.exact:
            bad = (res.status != STATUS_CODE["ok"]) | res.diagnostics.get("marginal", False)
            for lane, msg in zip(active[bad], np.asarray(res.messages, dtype=object)[bad]):
                messages.append(f"v0={v0[lane]:.6g} m/s, pair {'12' if k == 0 else '23'}: {msg}")
        k = 1 - k
    e12 = (vel[:, 1] - vel[:, 0]) / v0
    e23 = (vel[:, 2] - vel[:, 1]) / v0
    # An agglomerated pair moves as one: its e_w is 0 by definition (section 3.3).
    e12 = np.where(agg[:, 0], 0.0, e12)
    e23 = np.where(agg[:, 1], 0.0, e23)
    outcome = outcome_code(agg[:, 0], agg[:, 1])
    reference = None if entry.exact else exact_solver_for(model)
    if reference is not None:
        # Pair errors within the integrator's tolerance can still flip a later collision of the
        # series: the whole lane is re-checked against the exact series of the same model.
        exact = series(
            pair12,
            pair23,
            model,
            v0,
            p_gt=p_gt,
            solver=reference,
            masses=masses,
            max_collisions=max_collisions,
            cascade_shortcut=cascade_shortcut,
        )
        band = 100.0 * max(getattr(options, "rtol", 0.0), getattr(options, "v_threshold", 0.0))
        wrong = (
            ~capped
            & ~exact.capped
            & (status == STATUS_CODE["ok"])
            & ((outcome != exact.outcome) | ~(np.abs(e12 - exact.e_w12) <= band) | ~(np.abs(e23 - exact.e_w23) <= band))
        )
        for lane in np.flatnonzero(wrong & ~marginal):
            messages.append(
                f"v0={v0[lane]:.6g} m/s: {solver} gives {OUTCOME_NAMES[outcome[lane]]} (e_w12="
                f"{e12[lane]:.6g}, e_w23={e23[lane]:.6g}), the exact {reference} {OUTCOME_NAMES[exact.outcome[lane]]} "
                f"(e_w12={exact.e_w12[lane]:.6g}, e_w23={exact.e_w23[lane]:.6g}): flagged"
            )
        marginal |= wrong
    return ThreeBodyResult(
        velocity=v0,
        stokes=v0 / pair12.stokes_velocity,
        e_w12=e12,
        e_w23=e23,
        outcome=outcome,
        n_collisions=n_coll,
        capped=capped,
        shortcut=shortcut,
        first_criterion_12=np.maximum(first_crit[:, 0], 0).astype(np.int8),
        first_criterion_23=np.maximum(first_crit[:, 1], 0).astype(np.int8),
        final_velocities=vel,
        solver_status=status,
        nfev=nfev,
        n_rebounds_12=n_reb[:, 0],
        n_rebounds_23=n_reb[:, 1],
        solver=solver,
        model=model.name,
        messages=messages,
        marginal=None if entry.exact else marginal,
    )


def three_body(
    case: ThreeBodyCase,
    model: Model,
    velocities,
    p_gt: float = P_GT_DEFAULT,
    solver: str = "closed_form",
    x_f23: float | None = None,
    options=None,
    max_collisions: int = 500,
    cascade_shortcut: bool = True,
    continuous_gaps: bool = False,
    **unknown,
) -> ThreeBodyResult:
    """The series model for a Table 2 case at striker speeds ``velocities`` (m/s)."""
    if unknown:
        raise CradleInputError(
            sorted(unknown)[0],
            "not an option of the series model "
            "(it takes x_f23, options, max_collisions, cascade_shortcut and continuous_gaps)",
        )
    p12, p23 = build_pairs(case, model, x_f23=x_f23)
    return series(
        p12,
        p23,
        model,
        velocities,
        p_gt=p_gt,
        solver=solver,
        options=options,
        masses=case.particle_masses,
        max_collisions=max_collisions,
        cascade_shortcut=cascade_shortcut,
        continuous_gaps=continuous_gaps,
    )


def stokes_number(case: ThreeBodyCase, velocities) -> np.ndarray:
    """St of the 1-2 pair (eq 1) at striker speeds ``velocities``."""

    p12, _ = build_pairs(case, MODELS["current"])
    return np.asarray(velocities, dtype=float) / p12.stokes_velocity


def velocity_for_stokes(case: ThreeBodyCase, stokes) -> np.ndarray:
    """Striker speed (m/s) giving 1-2 Stokes number ``stokes``."""

    p12, _ = build_pairs(case, MODELS["current"])
    return np.asarray(stokes, dtype=float) * p12.stokes_velocity


__all__ = ["ThreeBodyResult", "series", "three_body", "outcome_code", "stokes_number", "velocity_for_stokes"]
