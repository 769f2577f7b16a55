"""Chain studies of `studies:`: a job's dataset is what `cradle.collide` gives, the merged dataset
of chains of different lengths is padded and CF-clean and opens with plain xarray, flagged lanes
are flagged, and the table lists every contact's e_w and the partition."""

from __future__ import annotations

import csv
import io
import sys

import numpy as np
import pytest
import xarray as xr
from workflow_support import REPO

import cradle
from cradle.config.study import load_studies
from cradle.io.datasets import flag_summary, write_dataset
from cradle.report.chain_study import chain_table_csv, chain_table_markdown
from cradle.runner.study import run_part, run_study

LIB = cradle.load_library()
CASES = ["cradle5_hmu_cs_tk", "wall_tb_hmu_ss"]
MODELS = ["current", "no-bridge"]
P_GT = [4.0e8, 5.5e8]
VELOCITY = list(np.geomspace(0.1, 6.0, 9))
STUDY = {
    "cases": CASES,
    "models": MODELS,
    "p_gt_Pa": P_GT,
    "velocity_m_s": {"values": VELOCITY},
    "velocity_blocks": 2,
    "description": "test chain study",
}


def _study(**over):
    return load_studies({"studies": {"cs": {**STUDY, **over}}})["cs"]


@pytest.fixture(scope="module")
def merged(tmp_path_factory):
    study = _study()
    ds, _ = run_study(study.spec(), tmp_path_factory.mktemp("scratch"))
    path = write_dataset(ds, tmp_path_factory.mktemp("out") / "cs.nc")
    with xr.open_dataset(path) as plain:  # plain xarray: no cradle, no engine named
        return study, path, plain.load()


def _expect(case, model, velocity, p_gt):
    return cradle.collide(LIB.case(case), model, velocity, p_gt=p_gt)


def test_a_job_dataset_equals_cradle_collide():
    study = _study()
    spec = study.job_spec("cradle5_hmu_cs_tk", 0, 1)
    ds, lines = run_part(spec)
    v = np.asarray(spec["velocity"])
    assert list(ds["velocity"].values) == list(v) and ds.sizes["contact"] == 4 and ds.sizes["body"] == 5
    for m in MODELS:
        for p in P_GT:
            res = _expect("cradle5_hmu_cs_tk", m, v, p)
            lane = ds.sel(case="cradle5_hmu_cs_tk", model=m, p_gt=p)
            np.testing.assert_array_equal(lane["e_w"].values, res.e_w)
            np.testing.assert_array_equal(lane["agglomerated"].values, res.agglomerated.astype(np.int8))
            np.testing.assert_array_equal(lane["final_velocity"].values, res.final_velocities)
            np.testing.assert_array_equal(lane["first_criterion"].values, res.first_criterion)
            np.testing.assert_array_equal(lane["n_rebounds"].values, res.n_rebounds)
            assert list(lane["partition"].values) == res.partitions
            np.testing.assert_array_equal(lane["valid"].values, res.valid.astype(np.int8))
            np.testing.assert_array_equal(lane["n_collisions"].values, res.n_collisions)
            np.testing.assert_array_equal(lane["energy_ratio"].values, res.energy_ratio)
    np.testing.assert_array_equal(ds["stokes"].values[0], res.stokes)  # St per contact (model-free)
    assert lines[0].startswith("study cs, chain case cradle5_hmu_cs_tk (5 bodies)")


def test_merged_dataset_pads_the_shorter_chain_and_keeps_each_cases_values(merged):
    _, _, ds = merged
    assert dict(ds.sizes) == {"case": 2, "model": 2, "p_gt": 2, "velocity": 9, "contact": 4, "body": 5}
    assert list(ds["case"].values) == CASES and list(ds["n_bodies"].values) == [5, 2]
    wall = ds.sel(case="wall_tb_hmu_ss")
    assert list(wall["body_wall"].values) == [0, 1, -1, -1, -1]
    assert list(wall["body_label"].values) == ["1", "W", "", "", ""]
    assert np.isinf(wall["body_radius"].values[1]) and np.isnan(wall["body_radius"].values[2:]).all()
    assert list(wall["contact_label"].values) == ["1-W", "", "", ""]
    assert (wall["agglomerated"].values[..., 1:] == -1).all() and np.isnan(wall["e_w"].values[..., 1:]).all()
    assert (wall["first_criterion"].values[..., 1:] == -1).all()
    assert ds["agglomerated"].dtype == np.int8 and ds["body_wall"].dtype == np.int8
    for case in CASES:
        n_c = len(LIB.case(case).contacts)
        for m in MODELS:
            for p in P_GT:
                res = _expect(case, m, VELOCITY, p)
                lane = ds.sel(case=case, model=m, p_gt=p)
                np.testing.assert_array_equal(lane["e_w"].values[:, :n_c], res.e_w)
                assert list(lane["partition"].values) == res.partitions
                np.testing.assert_array_equal(lane["stokes"].values[:, :n_c], res.stokes)
    chrome = LIB.case("cradle5_hmu_cs_tk").bodies[0].material
    np.testing.assert_array_equal(ds["body_density"].sel(case="cradle5_hmu_cs_tk").values, [chrome.density] * 5)
    assert ds["x_excess"].sel(case="cradle5_hmu_cs_tk").values[1] == pytest.approx(1534e-6)
    assert np.isnan(ds["x_excess"].sel(case="cradle5_hmu_cs_tk").values[0])  # no bridge on the striker's film
    assert ds.attrs["collision_kind"] == "chain" and "spec_digest" in ds.attrs


def test_single_and_split_runs_give_the_same_dataset(merged, tmp_path):
    study, _, ds = merged
    one = _study(velocity_blocks=1, jobs="single")
    single, _ = run_study(one.spec(), tmp_path)
    for name in ("e_w", "agglomerated", "partition", "final_velocity", "stokes", "flagged", "body_radius"):
        np.testing.assert_array_equal(single[name].values, ds[name].values)


def test_aggregate_is_cf_clean(merged):
    pytest.importorskip("compliance_checker")
    sys.path.insert(0, str(REPO / "tools"))
    from cf_check import check

    verdict = check(merged[1])
    assert verdict["exceptions"] == {} and verdict["failed"]["high"] == [], verdict["failed"]
    ds = merged[2]
    for name in ds.variables:
        assert "long_name" in ds[name].attrs, name
        if ds[name].dtype.kind in "fiu":
            assert "units" in ds[name].attrs, name
    assert ds["agglomerated"].attrs["flag_meanings"] == "absent separated agglomerated"
    assert list(ds["agglomerated"].attrs["flag_values"]) == [-1, 0, 1]


def test_capped_lanes_are_flagged_and_counted(tmp_path):
    study = _study(max_collisions=2, velocity_blocks=1, cases=["cradle5_hmu_cs_tk"], models=["current"])
    ds, _ = run_study(study.spec(), tmp_path)
    res = cradle.collide(LIB.case("cradle5_hmu_cs_tk"), "current", VELOCITY, p_gt=P_GT[0], max_collisions=2)
    assert res.capped.any() and not res.valid[res.capped].any()
    flagged = ds["flagged"].sel(p_gt=P_GT[0]).values[0, 0]
    np.testing.assert_array_equal(flagged, ~res.valid)
    summary = " ".join(flag_summary(ds))
    assert f"{int(ds['capped'].sum())} capped" in summary and "not valid" in summary


def test_table_lists_every_contacts_e_w_and_the_partition(merged):
    _, _, ds = merged
    rows = list(csv.DictReader(io.StringIO(chain_table_csv(ds))))
    assert len(rows) == ds["flagged"].size
    five = [r for r in rows if r["case"] == "cradle5_hmu_cs_tk" and r["model"] == "no-bridge"]
    res = _expect("cradle5_hmu_cs_tk", "no-bridge", VELOCITY, P_GT[0])
    first = [r for r in five if float(r["p_gt_Pa"]) == P_GT[0]]
    assert [r["partition"] for r in first] == res.partitions
    for k in range(4):
        assert [float(r[f"e_w_{k + 1}"]) for r in first] == list(res.e_w[:, k])
        assert {r[f"contact_{k + 1}"] for r in first} == {res.contact_labels[k]}
    wall = [r for r in rows if r["case"] == "wall_tb_hmu_ss"]
    assert all(r["e_w_2"] == "" and r["contact_1"] == "1-W" for r in wall)
    md = chain_table_markdown(ds)
    for section in md.split("\n## ")[1:]:  # each case's table: every row has its header's cells
        table = [line for line in section.splitlines() if line.startswith("|")]
        cells = {len(line.replace("\\|", "").split("|")) for line in table}
        assert len(cells) == 1, section
    assert "1\\|2345" in md or "1\\|234\\|5" in md


@pytest.mark.parametrize(
    ("over", "kwargs"),
    [
        ({"models": ["current"], "solver": "ode", "ode": {"rtol": 1e-8}}, {"solver": "ode"}),
        ({"models": ["simultaneous"]}, {}),
    ],
)
def test_a_job_with_another_solver_equals_cradle_collide(over, kwargs):
    from cradle.solvers.registry import get_solver

    v = [0.5, 3.0]
    study = _study(cases=["chain_hmu_cs_tk"], p_gt_Pa=[5.5e8], velocity_m_s={"values": v}, velocity_blocks=1, **over)
    spec = study.job_spec("chain_hmu_cs_tk", 0, 0)
    ds, _ = run_part(spec)
    options = get_solver(study.solvers[0]).study_options(spec)
    res = cradle.collide(LIB.case("chain_hmu_cs_tk"), study.models[0], v, p_gt=5.5e8, options=options, **kwargs)
    lane = ds.isel(case=0, model=0, p_gt=0)
    assert str(ds["solver"].values[0]) == res.solver == study.solvers[0]
    np.testing.assert_array_equal(lane["e_w"].values, res.e_w)
    assert list(lane["partition"].values) == res.partitions
    np.testing.assert_array_equal(lane["nfev"].values, res.nfev)
