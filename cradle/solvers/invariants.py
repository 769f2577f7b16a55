"""Invariants every solver result must obey, checked where the result is made.

Whatever the solver (closed form, time integrator, simultaneous, EHD) and whatever the door
(workflow, CLI, API), a result passes :func:`check_two_body` or :func:`check_three_body`
before it is returned (:func:`cradle.solvers.registry.solve_pair`,
:func:`cradle.solvers.collide.collide`):

* finite values (e_w, separating speed, final velocities);
* two bodies: 0 <= e_w <= e_d (the pair can only lose energy: the dry impact keeps e_d of the
  speed and the liquid takes more), and ``agglomerated`` exactly where e_w = 0;
* three bodies: no pair still approaching at the end (e_w12, e_w23 >= 0), the outcome
  consistent with the e_w (an agglomerated pair has e_w = 0; a separated one may end at rest
  relative to its neighbour, as pair 1-2 of the dry Newton's cradle), and the
  kinetic energy after the collision at most the striker's before it.

A value outside its bound by at most ``ROUNDOFF`` (relative to the bound's scale) is roundoff:
it is clipped onto the bound and the lane counted (``diagnostics["roundoff_clipped"]``). The
tolerance: e_w exceeded e_d by up to 2e-7 relative in random sweeps (roots converged to 1e-13
in ln x, then rescaled through St = v0/K and e_d St; the time integrators carry their own
rtol), so 1e-6 is five times the largest roundoff seen and far below any physical effect.
Beyond it the lane is flagged with a bit per broken invariant (``diagnostics["invariant"]``,
:data:`INVARIANT_FLAGS`): a broken lane is never stored as valid.
"""

from __future__ import annotations

import logging

import numpy as np

_log = logging.getLogger("cradle.invariants")

#: Relative tolerance within which a broken bound is roundoff (clipped and counted).
ROUNDOFF = 1e-6

#: Bits of the ``invariant`` flag (CF ``flag_masks``), in this order.
INVARIANT_FLAGS = ("non_finite", "e_w_negative", "e_w_above_e_d", "outcome_inconsistent", "energy_rise")
INVARIANT_BIT = {name: 1 << i for i, name in enumerate(INVARIANT_FLAGS)}


def describe(bits: int) -> str:
    """The names of the invariants a lane's bits say it breaks ("" if none)."""
    return ", ".join(name for name in INVARIANT_FLAGS if int(bits) & INVARIANT_BIT[name])


def _record(res, bits: np.ndarray, clipped: np.ndarray, what: str, none_broken: bool = False) -> None:
    """Store the lanes' bits and clip marks in ``res.diagnostics``; log the broken lanes
    (``none_broken``: the caller has shown that ``bits`` is all zero, so there is none to look for)."""
    old = res.diagnostics.get("invariant")
    res.diagnostics["invariant"] = (bits if old is None else (np.asarray(old) | bits)).astype(np.int8)
    res.diagnostics["roundoff_clipped"] = clipped | res.diagnostics.get("roundoff_clipped", False)
    if none_broken:
        return
    bad = np.flatnonzero(bits)
    for i in bad[:20]:
        _log.warning("%s lane %d: breaks %s", what, i, describe(bits[i]))
    if bad.size > 20:
        _log.warning("%s: %d more lanes break an invariant", what, bad.size - 20)


def _two_body_all_hold(e_w: np.ndarray, sep: np.ndarray, agg: np.ndarray, ed: float) -> bool:
    """Whether every lane holds every two-body invariant exactly (nothing to flag or clip): finite,
    0 <= e_w <= e_d, and e_w = 0 with no separating speed exactly where agglomerated. A few
    whole-array passes; the lane-by-lane bits are worked out only where this fails."""
    with np.errstate(invalid="ignore"):
        if not (np.isfinite(sep).all() and (e_w <= ed).all()):  # e_w <= ed is False for NaN
            return False
        held = np.where(agg, (e_w == 0.0) & (sep == 0.0), e_w > 0.0)  # also False for -inf
    return bool(held.all())


def check_two_body(res, dry_restitution: float):
    """Check (and clip within roundoff) a :class:`~cradle.solvers.base.TwoBodyResult` in place."""
    e_w = np.asarray(res.e_w, dtype=float)
    sep = np.asarray(res.separating_speed, dtype=float)
    agg = np.asarray(res.agglomerated, bool)
    bits = np.zeros(e_w.shape, np.int8)
    if _two_body_all_hold(e_w, sep, agg, float(dry_restitution)):
        _record(res, bits, np.zeros(e_w.shape, bool), f"two-body ({res.solver})", none_broken=True)
        return res
    finite = np.isfinite(e_w) & np.isfinite(sep)
    bits |= np.where(finite, 0, INVARIANT_BIT["non_finite"]).astype(np.int8)
    ed = float(dry_restitution)
    tol = ROUNDOFF * max(ed, 1e-300)
    above = finite & (e_w > ed)
    below = finite & (e_w < 0.0)
    clip_hi = above & (e_w <= ed + tol)
    clip_lo = below & (e_w >= -tol)
    bits |= np.where(above & ~clip_hi, INVARIANT_BIT["e_w_above_e_d"], 0).astype(np.int8)
    bits |= np.where(below & ~clip_lo, INVARIANT_BIT["e_w_negative"], 0).astype(np.int8)
    inconsistent = finite & ((agg & ((e_w != 0.0) | (sep != 0.0))) | (~agg & ~(e_w > 0.0)))
    bits |= np.where(inconsistent, INVARIANT_BIT["outcome_inconsistent"], 0).astype(np.int8)
    clipped = clip_hi | clip_lo
    if np.any(clipped):
        scale = np.where(e_w > 0, sep / np.where(e_w > 0, e_w, 1.0), 0.0)  # v0 per lane
        new = np.where(clip_hi, ed, np.where(clip_lo, 0.0, e_w))
        res.e_w = new
        res.separating_speed = np.where(clipped, new * scale, sep)
    _record(res, bits, clipped, f"two-body ({res.solver})")
    return res


def check_three_body(res, masses) -> object:
    """Check (and clip within roundoff) a ``ThreeBodyResult`` in place.

    ``masses``: (m1, m2, m3), kg. Lanes stopped at the collision cap are left to their own flag
    (their state is the one at the cap): the outcome and energy checks skip them."""
    m = np.asarray(masses, dtype=float)
    v0 = np.asarray(res.velocity, dtype=float)
    e12 = np.asarray(res.e_w12, dtype=float)
    e23 = np.asarray(res.e_w23, dtype=float)
    outcome = np.asarray(res.outcome)
    vel = np.asarray(res.final_velocities, dtype=float)
    capped = np.asarray(res.capped, bool)
    bits = np.zeros(v0.shape, np.int8)
    finite = np.isfinite(e12) & np.isfinite(e23) & np.all(np.isfinite(vel), axis=1)
    bits |= np.where(finite, 0, INVARIANT_BIT["non_finite"]).astype(np.int8)
    agg12 = (outcome == 0) | (outcome == 1)
    agg23 = (outcome == 0) | (outcome == 2)
    clipped = np.zeros(v0.shape, bool)
    new = []
    for e, agg in ((e12, agg12), (e23, agg23)):
        below = finite & (e < 0.0)
        clip = below & (e >= -ROUNDOFF)
        bits |= np.where(below & ~clip & ~capped, INVARIANT_BIT["e_w_negative"], 0).astype(np.int8)
        # a separated pair may end at rest relative to its neighbour (e_d = 1: the dry cradle's 1-2)
        inconsistent = finite & ~capped & agg & (np.abs(e) > ROUNDOFF)
        bits |= np.where(inconsistent, INVARIANT_BIT["outcome_inconsistent"], 0).astype(np.int8)
        clipped |= clip
        new.append(np.where(clip, 0.0, e))
    before = 0.5 * m[0] * v0**2
    after = 0.5 * (vel**2 @ m)
    rise = finite & ~capped & (after > before * (1.0 + ROUNDOFF))
    bits |= np.where(rise, INVARIANT_BIT["energy_rise"], 0).astype(np.int8)
    if np.any(clipped):
        res.e_w12, res.e_w23 = new
    _record(res, bits, clipped, f"three-body ({res.model}, {res.solver})")
    return res


def flagged_by_invariants(res) -> np.ndarray:
    """Lanes of a checked result that break an invariant (bool)."""
    bits = res.diagnostics.get("invariant")
    n = len(res.e_w) if hasattr(res, "e_w") else len(res.e_w12)
    return np.zeros(n, bool) if bits is None else np.asarray(bits) != 0


#: Per-lane dataset fields of the checks, from a result's ``diagnostics`` (invariants and validity).
CHECK_FIELDS = ("invariant", "roundoff_clipped", "outside_validity", "reynolds", "capillary", "gap_ratio")


def check_fields(res) -> dict[str, np.ndarray]:
    """The :data:`CHECK_FIELDS` of a checked result (zeros / NaN where a check did not run)."""
    n = len(res.e_w) if hasattr(res, "e_w") else len(res.e_w12)
    d = res.diagnostics
    out = {
        name: np.asarray(d.get(name, np.zeros(n, np.int8)), dtype=np.int8)
        for name in ("invariant", "roundoff_clipped", "outside_validity")
    }
    out.update(
        {
            name: np.asarray(d.get(name, np.full(n, np.nan)), dtype=float)
            for name in ("reynolds", "capillary", "gap_ratio")
        }
    )
    return out
