"""The workflow at its edges, through real snakemake runs (few and small): parts computed
from other physics or truncated are rebuilt, derived tables never outlive their dataset,
names colliding with derived products and YAML 1.1 spellings fail at parse time."""

from __future__ import annotations

import netCDF4
import pytest
from workflow_support import make_workdir, part_files, run_snakemake, write_config

from cradle.io.datasets import open_dataset

CONFIG = """
studies:
  t:
    cases: [hmu_cs_tk]
    models: [current]
    velocity: {min: 0.5, max: 3.0, count: 8}
    table: true
    jobs: split   # parts and an aggregate (a study this small would otherwise be one job)
"""
EDITED = CONFIG + """
oils:
  silicone_12000cP: {viscosity_cP: 3000}
"""
TARGETS = ("results/t.nc", "results/t.csv")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = make_workdir(tmp_path_factory.mktemp("edges") / "w", CONFIG)
    proc = run_snakemake(root, *TARGETS)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return root


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_parts_computed_with_other_physics_are_rebuilt(built):
    root = built
    write_config(root, EDITED)
    (root / "results" / "t.nc").unlink()
    proc = run_snakemake(root, "--rerun-triggers=mtime", *TARGETS)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "rebuilding" in out and "another spec" in out
    ds = open_dataset(root / "results" / "t.nc")
    assert float(ds["viscosity"].values[0]) == pytest.approx(3.0, rel=1e-12)  # Pa s: the study's physics
    assert '"viscosity_cP": 3000' in ds.attrs["cradle_study"]
    write_config(root, CONFIG)  # back, for the next test
    proc = run_snakemake(root, *TARGETS)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_truncated_part_is_named_and_rebuilt_and_the_table_goes_with_its_dataset(built):
    root = built
    (part,) = part_files(root, "t")
    data = part.read_bytes()
    part.write_bytes(data[: len(data) // 3])
    (root / "results" / "t.nc").unlink()
    # the dataset's table must not outlive it: the aggregate removes it before merging
    proc = run_snakemake(root, "--rerun-triggers=mtime", "results/t.nc")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert str(part.relative_to(root)) in out and "cannot be read" in out
    with netCDF4.Dataset(part) as nc:  # rebuilt, readable
        assert "cradle_job_digest" in nc.ncattrs()
    assert not (root / "results" / "t.csv").exists()
    assert (root / "results" / "t.nc").exists()


@pytest.mark.parametrize("config, key", [
    ("studies:\n  table2_extended: {cases: [hmu_cs_tk], models: [current], velocity: [1.0]}\n",
     "studies.table2_extended"),
    ("studies:\n  s: {cases: [hmu_cs_tk], models: [current], velocity: [1:30]}\n", "studies.s.velocity[0]"),
])
def test_refused_at_parse_time_by_snakemake(tmp_path, config, key):
    root = make_workdir(tmp_path / "w", config)
    proc = run_snakemake(root, "-n")
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert key in out, out
    assert not (root / "results").exists()
