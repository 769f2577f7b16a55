"""A chain study of `studies:` run for real by Snakemake in a temporary directory: one sweep job per
case and the aggregate, then the table; the dataset equals `cradle.collide`;
a bad chain study stops the workflow at parse time, naming the key."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from workflow_support import make_workdir, planned_jobs, run_snakemake

import cradle

CONFIG = """
cases:
  chains:
    three_on_wall:
      label: two chrome-steel spheres pressed into a wetted wall
      bodies:
        - {material: chrome_steel_52100}
        - {material: chrome_steel_52100}
        - {material: chrome_steel_52100, wall: true}
      contacts:
        - {between: ["1", "2"], oil: silicone_12000cP, x0_um: 412}
        - {between: ["2", "3"], oil: silicone_12000cP, x0_um: 100}
studies:
  chainy:
    cases: [three_on_wall, cradle5_hmu_cs_tk]
    models: [current]
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.2, max: 8.0, count: 6}
    jobs: split
    table: true
    default: false
"""


@pytest.mark.slow  # a real snakemake run
def test_chain_study_fans_out_and_its_dataset_equals_cradle_collide(tmp_path):
    root = make_workdir(tmp_path / "w", CONFIG)
    proc = run_snakemake(root, "results/chainy.md")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    sweeps = sorted((w["case"], w["vblock"]) for rule, w, _ in planned_jobs(out) if rule == "sweep")
    assert sweeps == [("cradle5_hmu_cs_tk", "0"), ("three_on_wall", "0")]  # one job per case
    assert {rule for rule, _, _ in planned_jobs(out)} >= {"sweep", "aggregate", "chain_table"}
    with xr.open_dataset(root / "results/chainy.nc") as ds:
        ds = ds.load()
    assert dict(ds.sizes)["contact"] == 4 and list(ds["n_bodies"].values) == [3, 5]
    import yaml

    from cradle.config.study import load_studies

    library = load_studies(yaml.safe_load((root / "config/config.yaml").read_text()), base_dir=root).library
    v = ds["velocity"].values
    for case in (library.case("three_on_wall"), library.case("cradle5_hmu_cs_tk")):
        res = cradle.collide(case, "current", v, p_gt=5.5e8)
        lane = ds.sel(case=case.name, model="current", p_gt=5.5e8)
        n_c = len(case.contacts)
        np.testing.assert_array_equal(lane["e_w"].values[:, :n_c], res.e_w)
        assert list(lane["partition"].values) == res.partitions
    assert list(ds["body_wall"].sel(case="three_on_wall").values) == [0, 0, 1, -1, -1]
    md = (root / "results/chainy.md").read_text()
    assert "## three_on_wall" in md and "## cradle5_hmu_cs_tk" in md and "e_w 2-W" in md
    assert (root / "results/chainy.csv").read_text().count("\n") == 1 + ds["flagged"].size


@pytest.mark.slow  # a snakemake parse
def test_a_model_that_cannot_run_the_chain_stops_the_workflow_before_any_job(tmp_path):
    root = make_workdir(tmp_path / "w", CONFIG.replace("models: [current]", "models: [current, kd2006]"))
    proc = run_snakemake(root, "-n", "results/chainy.nc")
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "invalid config: studies.chainy.models[1]" in out and "at most 1 contact(s), not 2" in out, out
    assert not (root / "results").exists()
