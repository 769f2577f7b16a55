"""Richardson estimates of the discretisation error (cradle.analysis.convergence) and where the
workflow records them (the attributes of the datasets that hold formal-EHD results)."""

import json
import math

import numpy as np
import pytest
import xarray as xr

from cradle.analysis.convergence import richardson
from cradle.errors import CradleInputError
from cradle.io.datasets import add_grid_error, grid_error_of


@pytest.mark.parametrize("order", [1.0, 2.0, 2.7])
@pytest.mark.parametrize("ratio", [2.0, 3.0])
def test_synthetic_sequence_of_known_order_and_error(order, ratio):
    """f(h) = f* + C h^p on grids h r, h, h / r: the order and the default grid's error come back exactly."""
    f_star, C, h = 0.4, -0.7, 0.05
    f = [f_star + C * (h * s) ** order for s in (ratio, 1.0, 1.0 / ratio)]
    r = richardson(*f, ratio=ratio)
    assert bool(r["asymptotic"])
    assert float(r["order"]) == pytest.approx(order, rel=1e-9)
    assert float(r["error"]) == pytest.approx(abs(C) * h**order, rel=1e-9)
    assert float(r["extrapolated"]) == pytest.approx(f_star, abs=1e-12)


def test_vectorised_and_outside_the_asymptotic_range():
    # second order, first order, oscillating, diverging, exact
    coarse = np.array([1.04, 1.2, 1.01, 1.001, 3.0])
    default = np.array([1.01, 1.1, 0.99, 1.01, 3.0])
    fine = np.array([1.0025, 1.05, 1.005, 1.1, 3.0])
    r = richardson(coarse, default, fine)
    assert r["asymptotic"].tolist() == [True, True, False, False, False]
    assert r["order"][:2] == pytest.approx([2.0, 1.0])
    assert r["error"][:2] == pytest.approx([0.01, 0.1])
    # no observed order: the larger difference is the error estimate, exact data has none
    assert math.isnan(r["order"][2]) and r["error"][2] == pytest.approx(0.02)
    assert r["verdict"].tolist() == ["asymptotic"] * 2 + ["not asymptotic"] * 3
    assert r["error"][3] == pytest.approx(0.09) and r["error"][4] == 0.0
    with pytest.raises(CradleInputError, match="ratio"):
        richardson(1.0, 1.0, 1.0, ratio=1.0)


def test_an_order_far_from_the_formal_one_is_not_asymptotic():
    """Differences 1.4e-4 then 7.7e-7 shrink monotonically but at an observed order 7.5: a chance
    cancellation, not convergence of a second-order scheme. Reported "not asymptotic", with the
    largest difference (1.4e-4) as the error estimate instead of Richardson's 8e-7 and no
    extrapolated value; the same with order 4.4. Inside the window (order 2.9 and 1.1) accepted."""
    d1 = 1.4e-4
    for order, accepted in ((7.5, False), (4.4, False), (2.9, True), (1.1, True), (0.6, False)):
        e = d1 / (2.0**order - 1.0)  # the default grid's error of f = 0.05 + C h^order; coarse - default = d1
        d2 = e * (1.0 - 2.0**-order)
        r = richardson(0.05 + e * 2.0**order, 0.05 + e, 0.05 + e / 2.0**order)
        assert float(r["order"]) == pytest.approx(order, rel=1e-9)  # the observed order is still reported
        assert bool(r["asymptotic"]) is accepted
        if accepted:
            assert str(r["verdict"]) == "asymptotic"
            assert float(r["error"]) == pytest.approx(e, rel=1e-9)
            assert float(r["extrapolated"]) == pytest.approx(0.05, abs=1e-12)
        else:
            assert str(r["verdict"]) == "not asymptotic"
            assert float(r["error"]) == pytest.approx(d1, rel=1e-12)
            assert math.isnan(float(r["extrapolated"]))
    # a first-order scheme's window is around 1: order 2.9 falls outside it
    d2 = d1 / 2.0**2.9
    assert not bool(richardson(0.05 + d1 + d2, 0.05 + d2, 0.05, formal_order=1.0)["asymptotic"])
    with pytest.raises(CradleInputError, match="order_window"):
        richardson(1.0, 1.0, 1.0, order_window=0.0)


def test_estimates_travel_in_the_dataset_attributes():
    est = {
        "case": "tb_x",
        "models": {
            "kd2006": {
                "grids": [24, 48, 96],
                "stokes": [2.5, 30.0],
                "e_w": [[0.0104, 0.8320], [0.0100, 0.8314], [0.0099, 0.8314]],
                "e_w_order": [2.0, math.nan],
                "e_w_error": [1.3e-4, 5.8e-4],
                "e_w_asymptotic": [True, False],
                "st_c": [2.255, 2.261, 2.262],
                "st_c_order": 2.0,
                "st_c_error": 2e-3,
                "st_c_asymptotic": True,
                "st_c_rtol": 1e-5,
                "failed": 0,
                "cpu_s": 1.0,
            }
        },
    }
    ds = add_grid_error(xr.Dataset(attrs={"title": "t"}), [est])
    assert ds.attrs["e_w_grid_error_tb_x_kd2006"] == 5.8e-4
    assert ds.attrs["st_c_tb_x_kd2006"] == 2.261 and ds.attrs["st_c_grid_error_tb_x_kd2006"] == 2e-3
    assert "24, 48 (the grid of the results) and 96 radial cells" in ds.attrs["grid_error_method"]
    (row,) = grid_error_of(ds)
    assert row["case"] == "tb_x" and row["model"] == "kd2006" and row["st_c"] == [2.255, 2.261, 2.262]
    assert json.loads(ds.attrs["grid_error"])[0]["e_w_error"] == [1.3e-4, 5.8e-4]
    assert grid_error_of(xr.Dataset()) == []
    assert ds.attrs["grid_error_failed_tb_x_kd2006"] == 0
    assert ds.attrs["st_c_grid_asymptotic_tb_x_kd2006"] == 1 and ds.attrs["e_w_grid_asymptotic_tb_x_kd2006"] == 0
    assert (
        "not a bound" in ds.attrs["grid_error_method"]
        and "within 1 of the scheme's formal order 2" in ds.attrs["grid_error_method"]
    )


def test_failed_collisions_are_counted_and_leave_the_error_undecided():
    est = {
        "case": "tb_x",
        "models": {
            "kd2006": {
                "grids": [24, 48, 96],
                "stokes": [2.5],
                "e_w": [[math.nan], [0.01], [0.0099]],
                "e_w_order": [math.nan],
                "e_w_error": [math.nan],
                "e_w_asymptotic": [False],
                "st_c": [2.255, 2.261, 2.262],
                "st_c_order": 2.0,
                "st_c_error": 2e-3,
                "st_c_asymptotic": True,
                "st_c_rtol": 1e-5,
                "failed": 1,
                "st_c_failed": 2,
                "cpu_s": 1.0,
            }
        },
    }
    ds = add_grid_error(xr.Dataset(), [est])
    assert math.isnan(ds.attrs["e_w_grid_error_tb_x_kd2006"])  # undecided, not 0 and not a neighbour's value
    assert ds.attrs["grid_error_failed_tb_x_kd2006"] == 3


def test_which_studies_get_a_grid_error_job():
    from cradle.config.grid_error import grid_error_models, grid_error_paths, grid_error_spec
    from cradle.config.study import load_studies

    studies = load_studies(
        {
            "studies": {
                "kd": {
                    "cases": ["tb_hmu_ss", "tb_lmu_cs"],
                    "models": ["kd2006", "current"],
                    "velocity_m_s": {"values": [0.662, 1.0, 2.9, 5.0, 7.94]},
                },
                "cf": {"cases": ["tb_hmu_ss"], "models": ["current"], "velocity_m_s": {"values": [0.3, 3.0]}},
            }
        }
    )
    kd, cf = studies["kd"], studies["cf"]
    assert grid_error_models(kd) == ["kd2006"] and grid_error_models(cf) == []
    assert grid_error_paths(kd, "r") == ["r/kd/grid_error/tb_hmu_ss.json", "r/kd/grid_error/tb_lmu_cs.json"]
    assert grid_error_paths(cf, "r") == []
    # first, last and the speed nearest their geometric mean (sqrt(0.662 * 7.94) = 2.29)
    spec = grid_error_spec(kd, "tb_lmu_cs")
    assert spec["velocity"] == [0.662, 2.9, 7.94] and spec["models"] == ["kd2006"]
    with pytest.raises(CradleInputError, match="cases"):
        grid_error_spec(kd, "tb_nope")


def test_grid_study_needs_a_grid_model():
    import cradle
    from cradle.analysis.convergence import ehd_grid_error
    from cradle.physics.models import build_two_body_pair
    from cradle.solvers.ehd.collision import EHDSettings

    case = cradle.load_library().case("tb_hmu_ss")
    with pytest.raises(CradleInputError, match="model"):
        ehd_grid_error(build_two_body_pair(case, cradle.get_model("current")), cradle.get_model("current"), [3.0])
    kd = cradle.get_model("kd2006")
    with pytest.raises(CradleInputError, match="n_radial"):
        ehd_grid_error(build_two_body_pair(case, kd), kd, [3.0], settings=EHDSettings(n_radial=49))


@pytest.mark.slow
def test_ehd_converges_at_second_order():
    """The formal EHD model on 24 / 48 / 96 cells: St_c converges monotonically at about the
    scheme's second order, and the 48-cell value's Richardson error is a few 1e-3 at most."""
    import cradle
    from cradle.analysis.convergence import ehd_grid_error
    from cradle.physics.models import build_two_body_pair

    kd = cradle.get_model("kd2006")
    pair = build_two_body_pair(cradle.load_library().case("tb_hmu_ss"), kd)
    r = ehd_grid_error(pair, kd, [6.0])
    assert r["grids"] == [24, 48, 96] and r["failed"] == 0
    assert r["st_c"][0] < r["st_c"][1] < r["st_c"][2]
    assert r["st_c_asymptotic"] and 1.5 < r["st_c_order"] < 2.5 and 0 < r["st_c_error"] < 5e-3
    assert r["e_w_asymptotic"] == [True] and 1.5 < r["e_w_order"][0] < 2.5 and 0 < r["e_w_error"][0] < 1e-3
