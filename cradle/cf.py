"""Global and flag attributes of the package's CF-annotated datasets, written in one place.

Every dataset cradle writes (study datasets, regime maps, boundaries, critical-St
tables, work-precision, uncertainty) takes its ``Conventions``, ``title``,
``source`` and ``history`` from :func:`cf_attrs`, and the attributes of its flag
variables from :func:`flag_attrs`. The module sits outside the layers, like
``cradle.errors``, so that any layer that builds a dataset can use it. A layer below
:mod:`cradle.io` hands its arrays over as :class:`DatasetParts`; the io layer makes them a
Dataset with each variable's ``units`` and ``long_name`` from its one table
(:mod:`cradle.io.variables`).
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cradle._version import __version__
from cradle.physics.constants import CF_CONVENTIONS


def utc_now() -> str:
    """The current UTC time as ISO 8601 (seconds), for ``history``."""
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def cf_attrs(title: str, history: str, study: str = "") -> dict:
    """CF global attributes: ``Conventions``, ``title``, ``source`` (cradle version[, study])
    and ``history`` (UTC time, cradle version and ``history``: what made the dataset)."""
    return {
        "Conventions": CF_CONVENTIONS,
        "title": title,
        "source": f"cradle {__version__}" + (f", study {study}" if study else ""),
        "history": f"{utc_now()} cradle {__version__}: {history}",
    }


def flag_attrs(names: Sequence[str], first: int = 0) -> dict:
    """CF ``flag_values`` (int8, ``first``, ``first`` + 1, ...) and ``flag_meanings`` of ``names``."""
    return {"flag_values": np.arange(first, first + len(names), dtype=np.int8), "flag_meanings": " ".join(names)}


def mask_attrs(names: Sequence[str]) -> dict:
    """CF ``flag_masks`` (one bit per name) of a bit-field variable."""
    return {
        "flag_masks": np.array([1 << i for i in range(len(names))], np.int8),
        "flag_meanings": " ".join(names),
        "valid_range": np.array([0, (1 << len(names)) - 1], np.int8),
    }


#: CF flags of a boolean stored as int8 (0 false, 1 true)
BOOL_FLAGS = flag_attrs(("false", "true"))


@dataclass(frozen=True)
class DatasetParts:
    """A dataset before its variables' attributes: ``kind`` names its table in
    :data:`cradle.io.variables.DATASET_VARIABLES`; ``data_vars`` and ``coords`` map a name to
    (dims, values); ``attrs`` are the global attributes.
    :func:`cradle.io.analysis_datasets.dataset_from_parts` makes it a CF Dataset."""

    kind: str
    data_vars: dict[str, tuple[Any, Any]]
    coords: dict[str, tuple[Any, Any]]
    attrs: dict[str, Any]
