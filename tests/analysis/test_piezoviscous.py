"""The piezoviscous study (model ehd-pv on the Table 2 cases): config, tracing, tables, claim 13."""

import csv
import io
import math

import numpy as np
import pytest

import cradle
from cradle.analysis.piezoviscous import alpha_values, two_body_st_c
from cradle.analysis.transitions import trace_outcomes, transitions
from cradle.config import validate
from cradle.config.piezoviscous import CONFIG_DEFAULTS, check_config
from cradle.errors import CradleInputError
from cradle.physics.models import build_two_body_pair, get_model
from cradle.report.claims import HOLDS, NOT, PARTLY, UNDECIDED
from cradle.report.piezoviscous import claim_13, claim_absent, table_csv, to_dataset
from cradle.report.table2 import EHD_PV_COLUMNS, EXTENDED_COLUMNS, extend_rows
from cradle.report.table2 import UNDECIDED as TABLE_UNDECIDED
from cradle.solvers.ehd.piezoviscous import PiezoviscousSettings
from cradle.solvers.registry import solve_pair


@pytest.fixture(scope="module")
def lib():
    return cradle.load_library()


# ---------------------------------------------------------------------- tracing


def _steps(edges, codes):
    """St -> code of a step function: codes[k] on [edges[k-1], edges[k])."""
    edges = np.asarray(edges)

    def evaluate(st):
        return np.asarray(codes)[np.searchsorted(edges, np.atleast_1d(st), side="right")]

    return evaluate


def test_two_changes_inside_one_grid_cell_are_both_found():
    # FA below 2.0, NC on [2.0, 2.5), FS above: on a 5-point grid over 0.1-100 the cell 1.78-5.62 holds both
    ev = _steps([2.0, 2.5], [0, 1, 3])
    found = transitions(ev, 0.1, 100.0, n_grid=5, rtol=1e-9)
    assert [(t.before, t.after) for t in found] == [(0, 1), (1, 3)]
    assert found[0].stokes == pytest.approx(2.0, rel=1e-8)
    assert found[1].stokes == pytest.approx(2.5, rel=1e-8)
    tr = trace_outcomes(ev, (0.1, 100.0), 5, 1e-9)
    assert tr["sequence"] == ("FA", "NC", "FS")
    assert tr["st_c12"] == pytest.approx(2.5, rel=1e-8)  # pair 1-2 leaves agglomeration at FS
    assert tr["st_c23"] == pytest.approx(2.0, rel=1e-8)  # pair 2-3 at NC


def test_three_changes_in_one_cell_and_one_change_per_cell_unchanged():
    ev = _steps([2.0, 2.2, 2.4], [0, 1, 2, 3])
    assert [t.after for t in transitions(ev, 0.1, 100.0, n_grid=4, rtol=1e-9)] == [1, 2, 3]
    ev = _steps([0.5, 20.0], [0, 2, 3])
    found = transitions(ev, 0.1, 100.0, n_grid=40, rtol=1e-9)
    assert [(t.before, t.after) for t in found] == [(0, 2), (2, 3)]


# ---------------------------------------------------------------------- config


def test_defaults_validate_against_the_library(lib):
    cfg = check_config({}, lib)
    assert cfg.cases == CONFIG_DEFAULTS["cases"]
    assert cfg.st_range[0] < cfg.st_range[1]


@pytest.mark.parametrize(
    "section, key",
    [
        ({"n_grd": 4}, "piezoviscous.n_grd"),
        ({"law": "linear"}, "piezoviscous.law"),
        ({"cases": ["hmu_cs_tk", "nope"]}, "piezoviscous.cases[1]"),
        ({"three_body_cases": ["lmu_ss_tn"], "cases": ["hmu_cs_tk"]}, "piezoviscous.three_body_cases[0]"),
        ({"two_body_cases": ["hmu_cs_tk"]}, "piezoviscous.two_body_cases[0]"),
        ({"two_body_models": ["kd2006"]}, "piezoviscous.two_body_models"),
        ({"n_grid": 2}, "piezoviscous.n_grid"),
        ({"rtol": 0.5}, "piezoviscous.rtol"),
        ({"st_range": [10, 1]}, "piezoviscous.st_range"),
        ({"alpha_band": "yes"}, "piezoviscous.alpha_band"),
        ({"two_body_stokes": {"st_range": [1, 2]}}, "piezoviscous.two_body_stokes"),
    ],
)
def test_bad_section_names_the_key(lib, section, key):
    with pytest.raises(CradleInputError) as exc:
        check_config(section, lib)
    assert key in str(exc.value)


def test_section_is_part_of_the_one_config_validation():
    base = {
        "studies": {
            "tiny": {
                "cases": ["hmu_cs_tk"],
                "models": ["current"],
                "p_gt_Pa": [5.5e8],
                "velocity_m_s": {"min": 0.1, "max": 1.0, "count": 3},
            }
        }
    }
    assert validate(base).piezoviscous is None
    assert validate({**base, "piezoviscous": {"n_grid": 5}}).piezoviscous.n_grid == 5
    with pytest.raises(CradleInputError, match="piezoviscous.rtol"):
        validate({**base, "piezoviscous": {"rtol": -1}})


def test_alpha_band_ends_are_the_oils_range(lib):
    oil = lib.case("hmu_cs_tk").oil
    a = alpha_values(oil)
    assert (a["low"], a["high"]) == oil.pressure_viscosity_range
    assert a["low"] <= a["nominal"] <= a["high"]


# ---------------------------------------------------------------------- two-body St_c


def test_two_body_st_c_brackets_the_first_rebound(lib):
    case = lib.case("tb_lmu_cs")
    cfg = check_config({"rtol": 0.02}, lib)
    st_c = two_body_st_c(case, "ehd-pv", cfg, alpha=alpha_values(case.oil)["nominal"], st_range=(0.5, 20.0), n_grid=6)
    assert 0.5 < st_c < 20.0
    pair = build_two_body_pair(case, get_model("ehd-pv"))
    r = solve_pair(
        pair,
        None,
        np.array([st_c * 0.97, st_c * 1.001]) * pair.stokes_velocity,
        solver="ehd-pv",
        options=PiezoviscousSettings(),
        final_gap=False,
    )
    assert list(r.agglomerated) == [True, False]


def test_two_body_st_c_of_a_closed_form_model_is_the_traced_one(lib):
    from cradle.analysis.boundaries import two_body_critical_stokes

    case = lib.case("tb_hmu_ss")
    cfg = check_config({}, lib)
    assert two_body_st_c(case, "current", cfg) == two_body_critical_stokes(case, "current", st_range=(0.3, 100.0))


# ---------------------------------------------------------------------- claim 13 and tables


def _row(case, visc, exp, in_range, c12, c23, band=True):
    seq = {"full": tuple(in_range), "in_range": tuple(in_range), "st_c12": c12, "st_c23": c23, "transitions": []}
    pv = {"nominal": seq}
    if band:
        pv["low"] = {**seq, "st_c12": c12 * 0.9, "st_c23": c23 * 0.9}
        pv["high"] = {**seq, "st_c12": c12 * 1.1, "st_c23": c23 * 1.1}
    return {
        "case": case,
        "label": case,
        "viscosity_cP": visc,
        "experimental": tuple(exp),
        "ehd_pv": pv,
        "series": {"full": ("FA", "NC"), "in_range": ("FA", "NC"), "st_c12": 7.0, "st_c23": 5.0},
        "st_exp_min": 1.0,
        "st_exp_max": 4.0,
        "flagged": 0,
        "law": "barus",
        "st_range": [0.1, 100.0],
        "n_grid": 16,
        "rtol": 0.01,
        "alpha_band_n_grid": 8,
        "alpha_per_Pa": {"low": 1e-8, "nominal": 1.5e-8, "high": 2e-8},
        "n_collisions": 10,
        "cpu_per_collision_s": 0.2,
    }


def test_outputs_say_whether_alpha_is_measured():
    """The table caption and claim 13 carry alpha's status from oils.yaml: an unverified alpha is
    never presented as measured."""
    from cradle.report.piezoviscous import alpha_provenance, table_markdown

    rows = [_row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "RNC", "FS"], 2.0, 1.5)]
    assert "NOT a measured value" in alpha_provenance(rows)  # no status given: unverified
    assert "NOT a measured value" in table_markdown(rows) and "NOT a measured value" in claim_13(rows).explanation
    measured = [{**rows[0], "alpha_status": "measured"}]
    assert "measured on these oils" in alpha_provenance(measured)
    mixed = measured + [{**rows[0], "case": "lmu_cs_tk", "alpha_status": "unverified"}]
    assert "NOT a measured value" in alpha_provenance(mixed)


def test_claim_13_holds_only_with_sequences_and_viscosity_trend():
    good = [
        _row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "RNC", "FS"], 2.0, 1.5),
        _row("lmu_cs_tk", 5120, ["FA", "RNC", "FS"], ["FA", "RNC", "FS"], 3.0, 2.5),
    ]
    assert claim_13(good).verdict == HOLDS
    reversed_trend = [
        _row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "RNC", "FS"], 3.0, 2.5),
        _row("lmu_cs_tk", 5120, ["FA", "RNC", "FS"], ["FA", "RNC", "FS"], 2.0, 1.5),
    ]
    assert claim_13(reversed_trend).verdict == PARTLY
    wrong_seq = [
        _row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "NC", "FS"], 2.0, 1.5),
        _row("lmu_cs_tk", 5120, ["FA", "RNC", "FS"], ["FA", "NC", "FS"], 3.0, 2.5),
    ]
    assert claim_13(wrong_seq).verdict == PARTLY
    neither = [
        _row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "NC"], math.nan, 2.5),
        _row("lmu_cs_tk", 5120, ["FA", "RNC", "FS"], ["FA", "NC", "FS"], 2.0, 1.5),
    ]
    assert claim_13(neither).verdict == NOT
    assert claim_13([]).verdict == UNDECIDED
    assert claim_absent().verdict == UNDECIDED


def _table2_row(case):
    return {"case": case, "flagged": 0}


def test_extended_table_group_filled_from_the_ehd_pv_table_and_undecided_without():
    rows = [_row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "RNC", "FS"], 2.0, 1.5)]
    pv = list(csv.DictReader(io.StringIO(table_csv(rows))))
    ext = extend_rows([_table2_row("hmu_cs_tk"), _table2_row("lmu_cs_tn")], ehd_pv=pv)
    assert set(EHD_PV_COLUMNS) <= set(EXTENDED_COLUMNS)
    assert ext[0]["ehd_pv_in_range"] == "FA, RNC, FS"
    assert ext[0]["ehd_pv_st_c12"] == 2.0 and ext[0]["ehd_pv_st_c23"] == 1.5
    assert ext[0]["ehd_pv_st_c12_alpha_band"] == "1.8 – 2.2"
    assert ext[1]["ehd_pv_in_range"] == TABLE_UNDECIDED and math.isnan(ext[1]["ehd_pv_st_c12"])
    none = extend_rows([_table2_row("hmu_cs_tk")])
    assert none[0]["ehd_pv_full"] == TABLE_UNDECIDED and none[0]["ehd_pv_st_c23_alpha_band"] == ""


def test_dataset_holds_the_rows():
    rows = [
        _row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "RNC", "FS"], 2.0, 1.5),
        _row("lmu_cs_tk", 5120, ["FA", "RNC", "FS"], ["FA", "NC"], math.nan, 2.5, band=False),
    ]
    ds = to_dataset(rows, [], [], check_config({}))
    assert ds["st_c12"].sel(case="hmu_cs_tk", alpha_point="high").item() == pytest.approx(2.2)
    assert math.isnan(ds["st_c12"].sel(case="lmu_cs_tk", alpha_point="low").item())
    assert ds["sequence_in_range"].sel(case="lmu_cs_tk", alpha_point="nominal").item() == "FA, NC"
    assert ds.attrs["Conventions"].startswith("CF-")


def _two_body_row(case):
    st = [0.5, 15.0, 30.0]
    models = ["ehd-pv", "kd2006", "current"]
    return {
        "case": case,
        "label": case,
        "viscosity_cP": 12000.0,
        "stokes": st,
        "models": models,
        "e_w": {m: [0.0, 0.5, 0.7] for m in models},
        "status": {m: [0, 0, 0] for m in models},
        "st_c": {m: 2.0 for m in models},
        "alpha_per_Pa": {"low": 1e-8, "nominal": 1.5e-8, "high": 2e-8},
        "ehd_pv_st_c_band": {"low": 1.9, "nominal": 2.0, "high": 2.1},
        "cpu_s": 1.0,
    }


def _three_body_row(case):
    curve = {"e_w12": [0.0, 0.1], "e_w23": [0.0, 0.4], "outcome": ["FA", "FS"], "flagged": 0}
    return {"case": case, "label": case, "stokes": [0.5, 20.0], "ehd-pv": curve, "current": curve, "cpu_s": 1.0}


def test_dataset_is_written_cf_complete(tmp_path):
    """Every variable and coordinate of the full dataset (cases, two-body and three-body parts)
    carries the CF attributes the writer requires, viscosity in SI; the file round-trips."""
    import xarray as xr

    from cradle.io.datasets import write_dataset
    from cradle.io.provenance import missing_cf_attributes

    rows = [
        _row("hmu_cs_tk", 12000, ["FA", "RNC", "FS"], ["FA", "RNC", "FS"], 2.0, 1.5),
        _row("lmu_cs_tk", 5120, ["FA", "RNC", "FS"], ["FA", "NC"], math.nan, 2.5),
    ]
    ds = to_dataset(rows, [_two_body_row("tb_hmu_ss")], [_three_body_row("hmu_cs_tk")], check_config({}))
    assert missing_cf_attributes(ds) == []
    assert ds["viscosity"].attrs["units"] == "Pa s"
    assert ds["viscosity"].sel(case="lmu_cs_tk").item() == pytest.approx(5.12)
    # the attributes built per model name the model of each three-body curve
    assert ds["three_body_e_w23_ehd_pv"].attrs == {"units": "1", "long_name": "three-body e_w23, model ehd-pv"}
    assert ds["three_body_outcome_current"].attrs == {"long_name": "three-body outcome, model current"}
    path = write_dataset(ds, tmp_path / "piezoviscous.nc")
    with xr.open_dataset(path) as back:
        assert back["two_body_e_w"].sel(two_body_case="tb_hmu_ss", two_body_model="kd2006").values.tolist() == [
            0.0,
            0.5,
            0.7,
        ]
        assert back["st_c23"].sel(case="lmu_cs_tk", alpha_point="nominal").item() == pytest.approx(2.5)
