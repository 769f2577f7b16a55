"""The analysis layer's results as CF Datasets: regime maps, traced boundaries, critical-St
tables and work-precision studies, each variable's attributes from :mod:`cradle.io.variables`."""

from __future__ import annotations

import xarray as xr

from cradle.analysis.regime import RegimeMap
from cradle.cf import DatasetParts
from cradle.io.variables import DATASET_VARIABLES, variable_attrs


def dataset_from_parts(parts: DatasetParts) -> xr.Dataset:
    """``parts`` as a Dataset whose every variable and coordinate carries the attributes of its
    entry in the table of ``parts.kind`` (a name the table lacks is an error, never unannotated)."""
    table = DATASET_VARIABLES[parts.kind]
    missing = sorted(n for n in (*parts.data_vars, *parts.coords) if n not in table)
    if missing:
        raise KeyError(f"{parts.kind} dataset: no attributes in cradle.io.variables for {', '.join(missing)}")
    data = {n: (dims, values, variable_attrs(parts.kind, n)) for n, (dims, values) in parts.data_vars.items()}
    coords = {n: (dims, values, variable_attrs(parts.kind, n)) for n, (dims, values) in parts.coords.items()}
    return xr.Dataset(data, coords=coords, attrs=dict(parts.attrs))


def regime_map_dataset(regime_map: RegimeMap, study: str = "") -> xr.Dataset:
    """A regime map (:func:`cradle.analysis.regime.regime_map`) as a CF Dataset (outcome as CF flags)."""
    return dataset_from_parts(regime_map.parts(study))


def annotate(ds: xr.Dataset, kind: str, **attrs_of: dict) -> xr.Dataset:
    """Give every variable and coordinate of ``ds`` the attributes of its entry in the table of
    ``kind``, or ``attrs_of[name]`` for one whose attributes depend on the data (flag meanings
    built from labels); a name in neither is an error. Returns ``ds``, annotated in place."""
    table = DATASET_VARIABLES[kind]
    missing = sorted(str(n) for n in ds.variables if n not in table and n not in attrs_of)
    if missing:
        raise KeyError(f"{kind} dataset: no attributes in cradle.io.variables for {', '.join(missing)}")
    for name, variable in ds.variables.items():
        variable.attrs = dict(attrs_of[name]) if name in attrs_of else variable_attrs(kind, str(name))
    return ds
