"""docs/gen_results.py: the ehd-pv grid study of results/piezoviscous.nc on the EHD results page."""

import math

import xarray as xr
from test_docs_results import _gen_results


def test_ehd_page_shows_the_ehd_pv_grid_study_and_names_the_peak_a_grid_diagnostic(tmp_path):
    """docs/gen_results.py: the ehd-pv estimate of results/piezoviscous.nc goes under the ehd-pv
    heading (not kd2006's), with its film measures, the axis peak named a grid diagnostic."""
    est = {
        "case": "tb_hmu_ss",
        "models": {
            "ehd-pv": {
                "grids": [24, 48, 96],
                "stokes": [3.0],
                "e_w": [[0.1079], [0.1073], [0.1072]],
                "e_w_order": [2.7],
                "e_w_error": [1.1e-4],
                "e_w_asymptotic": [True],
                "st_c": [2.3867, 2.3903, 2.3916],
                "st_c_order": 1.41,
                "st_c_error": 2.2e-3,
                "st_c_asymptotic": True,
                "st_c_rtol": 5e-4,
                "failed": 0,
                "st_c_failed": 0,
                "cpu_s": 10.0,
                "film_measures": {
                    "central_gap_m": {
                        "values": [[1.937e-5], [1.9446e-5], [1.9464e-5]],
                        "order": [2.0],
                        "error": [1.9e-8],
                        "asymptotic": [True],
                        "verdict": ["asymptotic"],
                    },
                    "grid_peak_pressure_Pa": {
                        "values": [[8.6e10], [1.7e11], [3.5e11]],
                        "order": [math.nan],
                        "error": [1.8e11],
                        "asymptotic": [False],
                        "verdict": ["not asymptotic"],
                    },
                },
            }
        },
    }
    from cradle.io.datasets import add_grid_error

    add_grid_error(xr.Dataset(attrs={"title": "t"}), [est]).to_netcdf(tmp_path / "piezoviscous.nc")
    pages = {}
    _gen_results().generate(lambda path, data: pages.__setitem__(path, data), tmp_path)
    page = pages["results/ehd.md"]
    kd, pv = page.split("## Model ehd-pv")
    assert "tb_hmu_ss" not in kd and "#### tb_hmu_ss, model ehd-pv" in pv
    assert "| largest nodal pressure (grid diagnostic, not a result) [Pa] | 3 |" in pv
    assert "| smallest central film thickness [m] | 3 | 1.937e-05 | 1.9446e-05 | 1.9464e-05 | 2 | asymptotic |" in pv
