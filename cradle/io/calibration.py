"""The calibration study's result as a CF Dataset (attributes from :mod:`cradle.io.variables`)."""

from __future__ import annotations

import xarray as xr

from cradle.analysis.calibration import CalibrationResult
from cradle.io.variables import calibration_attrs


def calibration_dataset(result: CalibrationResult) -> xr.Dataset:
    """Every case's matching region on the (p_gt, x_0,2-3) plane
    (:func:`cradle.analysis.calibration.calibration_study`) as a CF Dataset."""
    labels = result.sequence_labels
    data = {n: (dims, values, calibration_attrs(n, labels)) for n, (dims, values) in result.variables.items()}
    coords = {n: (dim, values, calibration_attrs(n)) for n, (dim, values) in result.coords.items()}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = dict(result.attrs)
    return ds
