"""The workflow at its edges, through real snakemake runs (few and small): results computed
from other data are rebuilt whatever --rerun-triggers says, a truncated part is named (and kept),
derived tables never outlive their dataset,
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
    velocity_m_s: {min: 0.5, max: 3.0, count: 8}
    table: true
    jobs: split   # parts and an aggregate (a study this small would otherwise be one job)
"""
EDITED = (
    CONFIG
    + """
oils:
  silicone_12000cP: {viscosity_cP: 3000}
"""
)
TARGETS = ("results/t.nc", "results/t.csv")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = make_workdir(tmp_path_factory.mktemp("edges") / "w", CONFIG)
    proc = run_snakemake(root, *TARGETS)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return root


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_a_data_edit_reruns_by_content_under_mtime_triggers_and_so_does_going_back(built):
    """A viscosity edit with `--rerun-triggers mtime` rebuilds the parts, the dataset and its
    table (found by the spec each records, not by file times), and so does the edit back."""
    root = built
    for config, viscosity in ((EDITED, 3.0), (CONFIG, 12.0)):
        write_config(root, config)
        proc = run_snakemake(root, "--rerun-triggers=mtime", *TARGETS)
        out = proc.stdout + proc.stderr
        assert proc.returncode == 0, out
        assert "rebuilding" in out and "another spec" in out, out[-3000:]
        ds = open_dataset(root / "results" / "t.nc")
        assert float(ds["viscosity"].values[0]) == pytest.approx(viscosity, rel=1e-12)  # Pa s
        assert ('"viscosity_cP": 3000' in ds.attrs["cradle_study"]) == (viscosity == 3.0)
        rows = (root / "results" / "t.csv").read_text()
        assert ("3000" in rows or "3e+03" in rows or "3.0" in rows) if viscosity == 3.0 else True
        assert (root / "results" / "t.csv").stat().st_mtime >= (root / "results" / "t.nc").stat().st_mtime
        assert not list((root / "results" / "t" / "parts").rglob(".*"))  # no scratch left
        # nothing left to do: the rebuilt files record the current spec
        proc = run_snakemake(root, "--rerun-triggers=mtime", "-n", *TARGETS)
        assert "rebuild" not in proc.stdout + proc.stderr
        assert "Nothing to be done" in proc.stdout + proc.stderr


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_a_truncated_part_is_named_and_kept_until_removed_then_rebuilt(built):
    root = built
    (part,) = part_files(root, "t")
    data = part.read_bytes()
    part.write_bytes(data[: len(data) // 3])
    proc = run_snakemake(root, "results/t.nc")
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert str(part.relative_to(root)) in out and "cannot be read" in out
    assert part.stat().st_size == len(data) // 3  # refused, not removed
    part.unlink()  # the user's step, as the message says
    proc = run_snakemake(root, "results/t.nc")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    with netCDF4.Dataset(part) as nc:  # rebuilt, readable
        assert "cradle_job_digest" in nc.ncattrs()
    # the dataset's table must not outlive it: the aggregate removes it before merging
    assert not (root / "results" / "t.csv").exists()
    assert (root / "results" / "t.nc").exists()


@pytest.mark.parametrize(
    "config, key",
    [
        (
            "studies:\n  table2_extended: {cases: [hmu_cs_tk], models: [current], velocity_m_s: [1.0]}\n",
            "studies.table2_extended",
        ),
        ("studies:\n  s: {cases: [hmu_cs_tk], models: [current], velocity_m_s: [1:30]}\n", "studies.s.velocity_m_s[0]"),
    ],
)
def test_refused_at_parse_time_by_snakemake(tmp_path, config, key):
    root = make_workdir(tmp_path / "w", config)
    proc = run_snakemake(root, "-n")
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert key in out, out
    assert not (root / "results").exists()
