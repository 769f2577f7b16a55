"""The domain of validity of the collision models: the paper's own checks, per lane.

The models assume Stokes flow in the gap (Reynolds number Re << 1), viscous forces far above
capillary forces (capillary number Ca >> 1) and gaps far below the particle radius (the
lubrication approximation), section 3.1 of the paper. Each is evaluated here for a pair at
its approach speed, and one more check marks the limit of the floating-point arithmetic:

* ``Re = rho_liquid |v| x / mu`` with v the pair's relative approach speed at the start of its
  collision and x = x0, the pair's initial gap. Along the approach |v| <= v0 and x <= x0, so
  this is the largest Re the collision can reach; it is also the reading that reproduces the
  paper's bound (Re < 0.06 over Table 2's speeds: 0.061 here with x = x0, 0.0035 with x the
  rebound gap).
* ``Ca = 3 mu a~ v / (sigma x)`` on the initial relative speed (as the paper says), with
  x = x0: the smallest Ca along the approach at that speed.
* ``gap_ratio = x0 / a~``: the lubrication force (eq 4) is the leading term in x / a~.
* ``St`` at the edge of the arithmetic's reach: at a small St the approach stops just inside
  x0, where I(x*, x0) = St (I the layer integral). The closed form finds its roots in u = ln x
  to delta = tol (1 + |ln x0|) (tol its root tolerance), so near x0 the layer integral is
  known to I(delta) ~ delta (1 - x0/x_max)^2 + delta^2 (1 - (x0/x_max)^2)/2 + delta^3/3, and
  the speed v/K = St - I is trusted to 1e-3 only where St exceeds I(delta)
  ``STOKES_RESOLUTION`` times. With x0 = x_max (the two-body film, the 1-2 film) that floor
  is ~1e-34; with x0 < x_max (the 2-3 film) ~1e-9. Below it the decision is noise.

The thresholds live in :class:`ValidityThresholds` (defaults below, configurable through
the workflow config's ``validity:`` section, :mod:`cradle.config.validity`). A lane that
fails one is flagged ``outside_validity`` with a bit per check (:data:`VALIDITY_FLAGS`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from cradle.errors import CradleInputError
from cradle.physics.parameters import Pair

#: Bits of the ``outside_validity`` flag (CF ``flag_masks``), in this order.
VALIDITY_FLAGS = ("reynolds", "capillary", "gap_ratio", "stokes_unresolved")
VALIDITY_BIT = {name: 1 << i for i, name in enumerate(VALIDITY_FLAGS)}

#: St must exceed the arithmetic's error of the layer integral this many times.
STOKES_RESOLUTION = 1e3

_EPS = float(np.finfo(float).eps)


#: the fields of :class:`ValidityThresholds`, in order
_THRESHOLD_NAMES = ("re_max", "ca_min", "gap_ratio_max", "stokes_resolution")


@dataclass(frozen=True)
class ValidityThresholds:
    """Where a lane leaves the models' assumptions (section 3.1).

    ``re_max``: Re << 1, taken as one decade below unity (Table 2's cases reach 0.061);
    ``ca_min``: Ca >> 1, one decade above unity (Table 2's smallest, with x = x0: about 1.7e3);
    ``gap_ratio_max``: x0 << a~, one decade below unity (Table 2's largest: 0.066);
    ``stokes_resolution``: see the module docstring.
    """

    re_max: float = 0.1
    ca_min: float = 10.0
    gap_ratio_max: float = 0.1
    stokes_resolution: float = STOKES_RESOLUTION

    def __post_init__(self) -> None:
        for name in _THRESHOLD_NAMES:
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or not value > 0
            ):
                raise CradleInputError(f"validity.{name}", f"must be a positive finite number, got {value!r}")

    def attrs(self) -> dict[str, float]:
        """The thresholds as dataset attributes (``validity_<name>``), so that a stored flag can be
        read with the threshold it was judged against."""
        return {f"validity_{name}": float(getattr(self, name)) for name in _THRESHOLD_NAMES}

    @classmethod
    def from_attrs(cls, attrs: Mapping[str, Any]) -> ValidityThresholds | None:
        """The thresholds stored by :meth:`attrs` (None where a dataset does not carry them all)."""
        keys = [f"validity_{name}" for name in _THRESHOLD_NAMES]
        if not all(k in attrs for k in keys):
            return None
        return cls(*(float(attrs[k]) for k in keys))


DEFAULT_THRESHOLDS = ValidityThresholds()

#: what failing each check means, in terms of its threshold
_FAILED_WHEN = {
    "reynolds": lambda t: f"Re > {t.re_max:g}",
    "capillary": lambda t: f"Ca < {t.ca_min:g}",
    "gap_ratio": lambda t: f"x0/a~ > {t.gap_ratio_max:g}",
    "stokes_unresolved": lambda t: f"St < {t.stokes_resolution:g} I(delta)",
}


def reynolds(liquid_density: float, speed: npt.ArrayLike, gap: float, viscosity: float) -> np.ndarray:
    """Re = rho |v| x / mu of the liquid in the gap (section 3.1)."""
    return liquid_density * np.abs(np.asarray(speed, dtype=float)) * gap / viscosity


def capillary(
    viscosity: float, reduced_radius: float, speed: npt.ArrayLike, surface_tension: float, gap: float
) -> np.ndarray:
    """Ca = 3 mu a~ v / (sigma x) (section 3.1)."""
    return 3.0 * viscosity * reduced_radius * np.abs(np.asarray(speed, dtype=float)) / (surface_tension * gap)


#: Default resolution of ln x of the closed form's roots (its root tolerance; collide passes the solver's own).
GAP_LOG_TOLERANCE = 1e-13


def stokes_floor(
    x0: float, x_max: float, resolution: float = STOKES_RESOLUTION, log_tolerance: float = GAP_LOG_TOLERANCE
) -> float:
    """The smallest St whose closed-form decision the arithmetic resolves (module docstring)."""
    delta = max(log_tolerance * (1.0 + abs(math.log(x0))), _EPS)
    w0 = 0.0 if math.isinf(x_max) else x0 / x_max
    return resolution * (delta * (1.0 - w0) ** 2 + 0.5 * delta**2 * (1.0 - w0) * (1.0 + w0) + delta**3 / 3.0)


def pair_validity(
    pair: Pair,
    liquid_density: float,
    surface_tension: float,
    speed: npt.ArrayLike,
    thresholds: ValidityThresholds = DEFAULT_THRESHOLDS,
    log_tolerance: float = GAP_LOG_TOLERANCE,
) -> dict[str, np.ndarray]:
    """The checks of one pair at relative approach speeds ``speed`` (m/s); ``log_tolerance``: the
    closed form's root tolerance in ln x.

    Returns per lane ``reynolds``, ``capillary``, ``gap_ratio`` and the bits ``outside_validity``
    (int8, :data:`VALIDITY_FLAGS`)."""
    v = np.atleast_1d(np.asarray(speed, dtype=float))
    x0, a = pair.film.x0, pair.reduced_radius
    re = reynolds(liquid_density, v, x0, pair.viscosity)
    ca = capillary(pair.viscosity, a, v, surface_tension, x0)
    gap = np.full(v.shape, x0 / a)
    st = v / pair.stokes_velocity
    bits = (
        np.where(re > thresholds.re_max, VALIDITY_BIT["reynolds"], 0)
        | np.where(ca < thresholds.ca_min, VALIDITY_BIT["capillary"], 0)
        | np.where(gap > thresholds.gap_ratio_max, VALIDITY_BIT["gap_ratio"], 0)
        | np.where(
            st < stokes_floor(x0, pair.film.x_max, thresholds.stokes_resolution, log_tolerance),
            VALIDITY_BIT["stokes_unresolved"],
            0,
        )
    )
    return {"reynolds": re, "capillary": ca, "gap_ratio": gap, "outside_validity": bits.astype(np.int8)}


def combine(*checks: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The checks of several pairs of a lane as one: the largest Re and gap ratio, the smallest
    Ca, every bit that any pair sets."""
    return {
        "reynolds": np.maximum.reduce([c["reynolds"] for c in checks]),
        "capillary": np.minimum.reduce([c["capillary"] for c in checks]),
        "gap_ratio": np.maximum.reduce([c["gap_ratio"] for c in checks]),
        "outside_validity": np.bitwise_or.reduce([c["outside_validity"] for c in checks]).astype(np.int8),
    }


def describe(bits: int, thresholds: ValidityThresholds | None = None) -> str:
    """The names of the checks a lane's ``outside_validity`` bits say it fails ("" if none); with
    ``thresholds``, each with the condition it failed (e.g. "reynolds (Re > 0.1)")."""
    names = [name for name in VALIDITY_FLAGS if int(bits) & VALIDITY_BIT[name]]
    if thresholds is None:
        return ", ".join(names)
    return ", ".join(f"{name} ({_FAILED_WHEN[name](thresholds)})" for name in names)


def relative_speed_bound(masses: npt.ArrayLike, c: int, striker_speed: npt.ArrayLike) -> np.ndarray:
    """The largest relative speed v_c - v_{c+1} that bodies c, c + 1 of a chain can ever reach when
    the striker (body 0, mass m_0) starts at ``striker_speed`` and the others at rest, for any
    sequence of collisions that conserves momentum (but against a wall, the last body, of infinite
    mass) and never raises the kinetic energy (docs/chains.md, proof there):

    ``sqrt((2 E0 - P^2 / M) (1/m_c + 1/m_{c+1}))`` with E0 = m_0 v0^2 / 2, P = m_0 v0, M the total
    mass (P^2 / M = 0 with a wall)."""
    m = np.asarray(masses, dtype=float)
    v0 = np.abs(np.asarray(striker_speed, dtype=float))
    total = m.sum()
    internal = m[0] * v0**2 * (1.0 - (0.0 if math.isinf(total) else m[0] / total))
    return np.sqrt(internal * (1.0 / m[c] + 1.0 / m[c + 1]))


def pair_validity_between(
    pair: Pair,
    liquid_density: float,
    surface_tension: float,
    low: npt.ArrayLike,
    high: npt.ArrayLike,
    thresholds: ValidityThresholds = DEFAULT_THRESHOLDS,
    log_tolerance: float = GAP_LOG_TOLERANCE,
) -> dict[str, np.ndarray]:
    """The checks of a pair whose approach speed lies between ``low`` and ``high`` (m/s, per lane):
    Re at ``high`` (the largest Re), Ca and St at ``low`` (the smallest Ca, the least resolved St),
    the gap ratio (speed-free)."""
    c_low = pair_validity(pair, liquid_density, surface_tension, low, thresholds, log_tolerance)
    c_high = pair_validity(pair, liquid_density, surface_tension, high, thresholds, log_tolerance)
    re_bit = VALIDITY_BIT["reynolds"]
    bits = (c_low["outside_validity"] & ~re_bit) | (c_high["outside_validity"] & re_bit)
    return dict(c_low, reynolds=c_high["reynolds"], outside_validity=bits.astype(np.int8))


def chain_validity(
    pairs: Sequence[Pair | None],
    liquids: Sequence[tuple[float, float] | None],
    first_speed: np.ndarray,
    largest_speed: np.ndarray,
    thresholds: ValidityThresholds = DEFAULT_THRESHOLDS,
    log_tolerance: float = GAP_LOG_TOLERANCE,
) -> dict[str, np.ndarray]:
    """The checks of every contact of a chain, per lane: the contact's pair (``pairs[c]``, None for
    a dry contact) with its liquid (``liquids[c]``: density, surface tension) at its relative
    approach speeds, (n, C) m/s: Re at ``largest_speed`` (the largest Re of its collisions),
    Ca and St at ``first_speed`` (its first collision: the paper's initial relative speed), the
    gap ratio of every contact approached. A contact never approached (NaN speeds) and a dry one
    are not flagged (their values NaN).

    Returns (n, C) ``reynolds``, ``capillary``, ``gap_ratio`` and the bits ``outside_validity``
    (int8, :data:`VALIDITY_FLAGS`)."""
    first = np.atleast_2d(np.asarray(first_speed, dtype=float))
    largest = np.atleast_2d(np.asarray(largest_speed, dtype=float))
    out = {name: np.full(first.shape, np.nan) for name in ("reynolds", "capillary", "gap_ratio")}
    bits = np.zeros(first.shape, np.int8)
    for c, (pair, liquid) in enumerate(zip(pairs, liquids)):
        if pair is None:
            continue
        approached = np.isfinite(first[:, c]) & np.isfinite(largest[:, c])
        if liquid is None:
            raise ValueError(f"contact {c} has a film but no liquid")
        density, surface_tension = liquid
        checks = pair_validity_between(
            pair,
            density,
            surface_tension,
            np.where(approached, first[:, c], 0.0),
            np.where(approached, largest[:, c], 0.0),
            thresholds,
            log_tolerance,
        )
        for name in out:
            out[name][:, c] = np.where(approached, checks[name], np.nan)
        bits[:, c] = np.where(approached, checks["outside_validity"], 0)
    out["outside_validity"] = bits
    return out
