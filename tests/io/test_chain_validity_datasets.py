"""Chain study datasets carry each contact's validity checks (``outside_validity`` with CF flag
masks, Re, Ca, gap ratio, the approach speeds) from the config's ``validity:`` thresholds; a lane
outside validity is flagged in the dataset, the job log and the table."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
import xarray as xr

import cradle
from cradle.config.study import load_studies
from cradle.io.datasets import flag_summary, write_dataset
from cradle.physics.validity import VALIDITY_BIT, VALIDITY_FLAGS, ValidityThresholds
from cradle.report.chain_study import chain_table_csv, chain_table_markdown
from cradle.runner.study import run_part, run_study

LIB = cradle.load_library()
CASES = ["cradle5_hmu_cs_tk", "wall_tb_hmu_ss"]
VELOCITY = [0.1, 1.0, 5.0, 12.0]
#: lower than the defaults, so that the faster lanes fail the Reynolds check
THRESHOLDS = {"re_max": 0.05}
STUDY = {"cases": CASES, "models": ["current"], "p_gt_Pa": [5.5e8], "velocity_m_s": {"values": VELOCITY}}


@pytest.fixture(scope="module")
def study():
    return load_studies({"studies": {"cv": STUDY}, "validity": THRESHOLDS})["cv"]


@pytest.fixture(scope="module")
def merged(study, tmp_path_factory):
    ds, _ = run_study(study.spec(), tmp_path_factory.mktemp("scratch"))
    path = write_dataset(ds, tmp_path_factory.mktemp("out") / "cv.nc")
    with xr.open_dataset(path) as plain:
        return plain.load()


def test_a_job_carries_each_contacts_checks_at_the_configs_thresholds(study):
    spec = study.job_spec("cradle5_hmu_cs_tk", 0, 0)
    ds, lines = run_part(spec)
    res = cradle.collide(LIB.case("cradle5_hmu_cs_tk"), "current", VELOCITY, validity=ValidityThresholds(**THRESHOLDS))
    lane = ds.sel(case="cradle5_hmu_cs_tk", model="current", p_gt=5.5e8)
    for name in (
        "outside_validity",
        "reynolds",
        "capillary",
        "gap_ratio",
        "approach_speed_first",
        "approach_speed_max",
    ):
        assert lane[name].dims == ("velocity", "contact")
        np.testing.assert_array_equal(lane[name].values, res.diagnostics[name])
    bits = lane["outside_validity"].values
    assert bits[:, 0].tolist() == [0, 0, VALIDITY_BIT["reynolds"], VALIDITY_BIT["reynolds"]]  # Re 0.033 at 1 m/s
    np.testing.assert_array_equal(lane["flagged"].values, (bits != 0).any(axis=1) | (lane["valid"].values == 0))
    assert lane["valid"].values.all()  # flagged, yet valid: the two are separate
    summary = " ".join(flag_summary(ds))
    assert "2 of 4 lanes" in summary and "2 outside validity reynolds" in summary
    attrs = ds["outside_validity"].attrs
    assert attrs["flag_meanings"].split() == list(VALIDITY_FLAGS)
    assert attrs["flag_masks"].tolist() == [VALIDITY_BIT[n] for n in VALIDITY_FLAGS]


def test_merged_dataset_keeps_the_flags_and_pads_absent_contacts_with_no_bit(merged):
    ds = merged
    ov = ds["outside_validity"]
    assert ov.dtype == np.int8 and ov.attrs["flag_meanings"].split() == list(VALIDITY_FLAGS)
    wall = ds.sel(case="wall_tb_hmu_ss", model="current").isel(p_gt=0)
    assert np.all(wall["outside_validity"].values[:, 1:] == 0)  # contacts 2-4 absent: no bit set
    assert np.isnan(wall["reynolds"].values[:, 1:]).all()
    # the sphere on the wall at v0: Re = rho v0 x0 / mu
    con = LIB.case("wall_tb_hmu_ss").contacts[0]
    np.testing.assert_allclose(
        wall["reynolds"].values[:, 0], con.oil.density * np.array(VELOCITY) * con.x0 / con.oil.viscosity, rtol=1e-14
    )
    flagged_by_validity = (ds["outside_validity"] != 0).any("contact")
    assert bool(flagged_by_validity.any()) and bool((ds["flagged"] >= flagged_by_validity).all())


def test_table_names_the_contact_and_check_of_a_flagged_lane(merged):
    rows = list(csv.DictReader(io.StringIO(chain_table_csv(merged))))
    by_speed = {float(r["velocity_m_s"]): r for r in rows if r["case"] == "cradle5_hmu_cs_tk"}
    assert by_speed[12.0]["outside_validity"] == "1-2: reynolds" and by_speed[12.0]["flagged"] == "1"
    assert by_speed[0.1]["outside_validity"] == "" and by_speed[0.1]["flagged"] == "0"
    md = chain_table_markdown(merged)
    assert "outside validity |" in md and "| 1-2: reynolds |" in md


def test_chains_section_datasets_carry_each_contacts_flags_at_the_given_thresholds():
    from cradle.config.chains import check_config
    from cradle.io.chains import chain_study_dataset

    cfg = check_config({"n_grid": 12, "st_range": [1.0, 3000.0], "cradle": {"n_bodies": [2, 4]}}, LIB)
    strict = ValidityThresholds(**THRESHOLDS)
    ds = chain_study_dataset("cradle", cfg, LIB, strict)
    ov = ds["outside_validity"]
    assert ov.dims == ("n_bodies", "stokes", "contact") and ov.attrs["flag_meanings"].split() == list(VALIDITY_FLAGS)
    assert np.all(ov.sel(n_bodies=2).values[:, 1:] == 0)  # beyond the two-sphere chain: no bit
    from cradle.physics.chain import cradle_chain

    chain = cradle_chain(LIB.case(cfg.cradle.case), 4)
    res = cradle.collide(
        chain, cfg.model, ds["stokes"].values * chain.stokes_velocity(0), p_gt=cfg.p_gt_Pa, validity=strict
    )
    np.testing.assert_array_equal(ov.sel(n_bodies=4).values, res.diagnostics["outside_validity"])
    assert np.any(ov.values & VALIDITY_BIT["reynolds"]) and not np.all(ov.values & VALIDITY_BIT["reynolds"])
    wall = chain_study_dataset("wall", cfg, LIB, strict)
    assert wall["outside_validity"].dims == ("case", "stokes") and np.any(wall["outside_validity"].values)
    # each dataset stores the thresholds its flags were judged against, so that a reader (the
    # report's footnotes) can name them
    for d in (ds, wall):
        assert ValidityThresholds.from_attrs(d.attrs) == strict
    # default thresholds flag fewer lanes
    assert int((chain_study_dataset("wall", cfg, LIB)["outside_validity"] != 0).sum()) < int(
        (wall["outside_validity"] != 0).sum()
    )


def test_chains_section_flags_each_critical_stokes_number_outside_validity():
    """At the default films the striker's 412 um film sets the largest Re: a St_c is flagged where
    rho v_c x0 / mu of contact 1-2 exceeds re_max (by hand), not elsewhere."""
    from cradle.config.chains import check_config
    from cradle.io.chains import chain_study_dataset

    cfg = check_config({"n_grid": 24, "st_range": [1.0, 300.0], "cradle": {"n_bodies": [2, 4]}}, LIB)
    strict = ValidityThresholds(**THRESHOLDS)
    ds = chain_study_dataset("cradle", cfg, LIB, strict)
    flag = ds["st_c_outside_validity"]
    assert flag.dims == ("n_bodies", "contact") and flag.attrs["flag_meanings"].split() == list(VALIDITY_FLAGS)
    con = LIB.case(cfg.cradle.case)
    re_12 = con.oil.density * ds["velocity_c"].values * con.x0_12 / con.oil.viscosity
    decided = np.isfinite(re_12)
    expect = np.where(re_12 > strict.re_max, VALIDITY_BIT["reynolds"], 0)
    np.testing.assert_array_equal(flag.values[decided], expect[decided])
    assert np.all(flag.values[~decided] == 0)
    assert 0 < int((flag.values != 0).sum()) < int(decided.sum())  # some St_c inside, some outside
    striker = chain_study_dataset("striker", cfg, LIB, strict)
    assert striker["st_c_outside_validity"].dims == ("radius_ratio", "contact")
