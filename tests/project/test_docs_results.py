"""docs/gen_results.py: the EHD page is generated from the datasets' attributes, nothing typed."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).resolve().parents[2]


def _gen_results():
    spec = importlib.util.spec_from_file_location("gen_results", ROOT / "docs" / "gen_results.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_ehd_page_reads_the_grid_error_attributes(tmp_path):
    est = {
        "case": "tb_x",
        "model": "kd2006",
        "grids": [24, 48, 96],
        "stokes": [2.5, 30.0],
        "e_w": [[0.0104, 0.8320], [0.0100, 0.8314], [0.0099, 0.8314]],
        "e_w_order": [2.02, float("nan")],
        "e_w_error": [1.33e-4, 5.84e-4],
        "e_w_asymptotic": [True, False],
        "st_c": [2.25502, 2.26083, 2.26230],
        "st_c_order": 1.98,
        "st_c_error": 1.98e-3,
        "st_c_asymptotic": True,
        "st_c_rtol": 1e-5,
        "failed": 0,
        "cpu_s": 8.4,
    }
    ds = xr.Dataset(
        {
            "stokes": (("case", "velocity"), [[2.5, 30.0]]),
            "e_w": (("case", "model", "p_gt", "velocity"), np.array([[[[0.0100, 0.8314]]]])),
            "flagged": (("case", "model", "p_gt", "velocity"), np.zeros((1, 1, 1, 2), np.int8)),
        },
        coords={"case": ["tb_x"], "model": ["kd2006"], "p_gt": [5.5e8], "velocity": [0.66, 7.94]},
        attrs={"grid_error": json.dumps([est]), "grid_error_method": "Richardson from three grids"},
    )
    ds.to_netcdf(tmp_path / "fig07_kd_x.nc")
    xr.Dataset({"e_w": (("case",), [0.5])}, coords={"case": ["tb_y"]}).to_netcdf(tmp_path / "other.nc")
    pages = {}
    missing = _gen_results().generate(lambda path, data: pages.__setitem__(path, data), tmp_path)
    page = pages["results/ehd.md"]
    assert "### tb_x, model kd2006 (`results/fig07_kd_x.nc`)" in page and "other.nc" not in page
    assert "| St_c | 2.25502 | 2.26083 | 2.26230 | 1.98 | asymptotic | 0.002 |" in page
    assert "| e_w(St 30) | 0.832000 | 0.831400 | 0.831400 | n/a | not asymptotic | 0.00058 |" in page
    assert "an estimate and not a bound" in page
    assert "| e_w | 0.01 | 0.8314 |" in page and "Method: Richardson from three grids." in page
    assert "kd2006 datasets with grid_error attributes" not in missing
    # without such a dataset the page says how to build it
    empty = tmp_path / "empty"
    empty.mkdir()
    pages.clear()
    missing = _gen_results().generate(lambda path, data: pages.__setitem__(path, data), empty)
    assert "No dataset with kd2006 results in this build" in pages["results/ehd.md"]
    assert "kd2006 datasets with grid_error attributes" in missing
