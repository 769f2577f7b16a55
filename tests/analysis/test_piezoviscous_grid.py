"""Grid error of model ehd-pv in the piezoviscous study: the bracketed St_c search, the config
keys, and how an outcome that changes on refinement reaches the table, claim 13, the dataset and
the figure."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from test_piezoviscous import _row, _two_body_row

import cradle
from cradle.analysis.piezoviscous_grid import _bracketed_st_c
from cradle.config.piezoviscous import check_config
from cradle.errors import CradleInputError
from cradle.report.piezoviscous import GRID_MARK, claim_13, table_markdown, to_dataset


def test_bracketed_search_finds_the_change_near_the_guess():
    """A synthetic pair agglomerated below St = 2.7: found to the tolerance from guesses inside and
    outside the first +-5 % bracket; a second window far away is not picked up; no change: NaN."""

    def outcomes(threshold, window=None):
        def ev(st):
            st = np.atleast_1d(st)
            sep = st >= threshold
            if window:
                sep |= (st > window[0]) & (st < window[1])
            return np.where(sep, 3, 0)  # FS or FA

        return ev

    for guess in (2.7, 2.6, 2.0, 4.5):
        st = _bracketed_st_c(outcomes(2.7), "12", guess, 1e-4, (0.1, 100.0))
        assert st == pytest.approx(2.7, rel=2e-4)
    assert _bracketed_st_c(outcomes(2.7, (0.3, 0.4)), "23", 2.65, 1e-4, (0.1, 100.0)) == pytest.approx(2.7, rel=2e-4)
    assert math.isnan(_bracketed_st_c(outcomes(1e9), "12", 2.0, 1e-3, (0.1, 100.0)))


def test_grid_error_keys_are_validated():
    cfg = check_config({})
    assert cfg.grid_error is True and cfg.grid_error_cases == ("hmu_cs_tk", "lmu_cs_tn")
    for section, key in (
        ({"grid_error": "yes"}, "grid_error"),
        ({"grid_error_rtol": 0.5}, "grid_error_rtol"),
        ({"grid_error_points": 1}, "grid_error_points"),
        ({"grid_error_cases": ["tb_hmu_ss"]}, "grid_error_cases"),
        ({"grid_error_two_body_stokes": []}, "grid_error_two_body_stokes"),
    ):
        with pytest.raises(CradleInputError, match=f"piezoviscous.{key}"):
            check_config(section, cradle.load_library())


def _with_grid(row, changes):
    ge = {
        "case": row["case"],
        "grids": [24, 48, 96],
        "st_c12": [2.893, 2.943, 2.956],
        "st_c23": [1.9, 1.95, 1.96],
        "st_c12_order": 1.94,
        "st_c12_error": 0.0043,
        "st_c12_asymptotic": True,
        "st_c12_verdict": "asymptotic",
        "st_c23_order": 2.3,
        "st_c23_error": 0.004,
        "st_c23_asymptotic": True,
        "st_c23_verdict": "asymptotic",
        "stokes": [0.8, 2.4],
        "outcomes": [["FA", "FS"], ["FA", "FS"], ["FA", "NC"] if changes else ["FA", "FS"]],
        "outcome_changes": [2.4] if changes else [],
        "rtol": 5e-4,
        "flagged": 0,
        "n_collisions": 30,
        "cpu_s": 1.0,
    }
    return {**row, "grid_error": ge}


def test_outcomes_changing_on_refinement_are_marked_everywhere():
    rows = [
        _with_grid(_row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "NC", "FS"], 2.943, 1.95), True),
        _with_grid(_row("lmu_cs_tk", 5120, ["FA", "RNC", "FS"], ["FA", "NC", "FS"], 3.1, 2.5), False),
    ]
    md = table_markdown(rows)
    line = next(x for x in md.splitlines() if x.startswith("| hmu_cs_tk"))
    assert f"FA, NC, FS {GRID_MARK}" in line and "± 0.0043" in line
    other = next(x for x in md.splitlines() if x.startswith("| lmu_cs_tk"))
    assert GRID_MARK not in other
    assert "an estimate, not a bound" in md and "(changes at St 2.4)" in md
    c = claim_13(rows)
    assert any(n.startswith("hmu_cs_tk") and GRID_MARK in n for n in c.numbers)
    assert "outcomes in range change on refinement in hmu_cs_tk" in c.explanation
    two = _two_body_row("tb_hmu_ss")
    two["grid_error"] = {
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
            }
        },
    }
    ds = to_dataset(rows, [two], [], check_config({}))
    assert ds["grid_outcome_changes"].values.tolist() == [1, 0]
    assert ds["st_c12_grid_error"].sel(case="hmu_cs_tk").item() == pytest.approx(0.0043)
    assert json.loads(ds.attrs["grid_error_three_body"])[0]["outcome_changes"] == [2.4]
    assert ds.attrs["st_c_grid_error_tb_hmu_ss_ehd-pv"] == pytest.approx(2.2e-3)


def test_figure_marks_the_cases_whose_outcome_changes():
    import matplotlib.pyplot as plt

    from cradle.plot.piezoviscous import fig_st_c_viscosity

    rows = [
        _with_grid(_row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "NC", "FS"], 2.943, 1.95), True),
        _with_grid(_row("lmu_cs_tk", 5120, ["FA", "RNC", "FS"], ["FA", "NC", "FS"], 3.1, 2.5), False),
    ]
    fig = fig_st_c_viscosity(rows)
    labels = [t.get_text() for ax in fig.axes for t in (ax.get_legend().get_texts() if ax.get_legend() else [])]
    assert labels.count("ehd-pv: outcome changes on grid refinement") == 2  # one per three-body panel
    plt.close(fig)
