"""Validation of the ``validity:`` section: the thresholds of the models' validity checks.

The section is optional; each key overrides one default of
:class:`cradle.physics.validity.ValidityThresholds`::

    validity:
      re_max: 0.1            # Reynolds number rho v x0 / mu at most
      ca_min: 10             # capillary number 3 mu a~ v / (sigma x0) at least
      gap_ratio_max: 0.1     # x0 / a~ at most
      stokes_resolution: 1000  # St above this many times the closed form's resolution of I near x0
"""

from __future__ import annotations

from dataclasses import asdict, fields
from typing import Any

from cradle.config.checks import mapping, positive_number
from cradle.physics.validity import ValidityThresholds

#: The keys a ``validity:`` section may hold.
VALIDITY_KEYS = tuple(f.name for f in fields(ValidityThresholds))


def thresholds_from_config(section: Any) -> ValidityThresholds:
    """The thresholds of a ``validity:`` mapping (``None`` or absent: the defaults)."""
    if section is None:
        return ValidityThresholds()
    mapping("validity", section, VALIDITY_KEYS)
    return ValidityThresholds(**{k: positive_number(f"validity.{k}", v) for k, v in section.items()})


def thresholds_spec(thresholds: ValidityThresholds) -> dict[str, float]:
    """The thresholds as a plain mapping (a job's spec, a dataset's attributes)."""
    return asdict(thresholds)
