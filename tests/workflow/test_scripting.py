"""Workflow jobs get the data library's digest as their `library` param (short in the report) and
read the library themselves (job_library of workflow/scripts/_helpers.py): the same library, the same provenance."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from types import SimpleNamespace

import netCDF4
import pytest
import xarray as xr
from _helpers import job_library, mock_snakemake, run  # workflow/scripts/_helpers.py (conftest puts it on sys.path)

from cradle.config.study import load_raw_library
from cradle.errors import CradleInputError
from cradle.io.datasets import write_dataset
from cradle.io.library import DEFAULT_DATA_DIR
from cradle.io.provenance import digest, is_digest

REPO = Path(__file__).resolve().parents[2]


class Params(SimpleNamespace):
    def items(self):
        return vars(self).items()


@pytest.fixture
def data_dir(tmp_path):
    d = tmp_path / "data"
    d.mkdir()
    for name in ("materials.yaml", "oils.yaml", "cases.yaml"):
        shutil.copy(DEFAULT_DATA_DIR / name, d / name)
    return d


def _job(tmp_path, config, library, **params):
    return SimpleNamespace(
        config=config,
        params=Params(library=library, **params),
        log=[str(tmp_path / "job.log")],
        output=[str(tmp_path / "out.nc")],
        rule="test_job",
    )


def test_job_library_reads_the_library_the_job_was_planned_with(tmp_path, data_dir):
    config = {"data_dir": str(data_dir)}
    raw = load_raw_library(config)
    got = job_library(_job(tmp_path, config, digest(raw)))
    assert got == raw and set(got) == {"materials", "oils", "cases"}


def test_a_data_file_edited_after_planning_fails_the_job(tmp_path, data_dir):
    config = {"data_dir": str(data_dir)}
    planned = digest(load_raw_library(config))
    oils = data_dir / "oils.yaml"
    oils.write_text(oils.read_text().replace("viscosity_cP: 12000", "viscosity_cP: 12001", 1))
    assert digest(load_raw_library(config)) != planned  # the edit is a real change of the library
    with pytest.raises(CradleInputError, match=r"library: .*changed while the workflow ran"):
        job_library(_job(tmp_path, config, planned))


def test_a_digest_param_records_the_same_data_digest_as_the_library_itself(tmp_path, data_dir):
    """Files written in a job record the library's digest whether the job carries it or its JSON."""
    config = {"data_dir": str(data_dir)}
    raw = load_raw_library(config)
    ds = xr.Dataset(
        {"e": ("x", [1.0], {"units": "1", "long_name": "e"})},
        coords={"x": ("x", [0.0], {"units": "m", "long_name": "x"})},
    )
    digests = []
    for i, library in enumerate((digest(raw), json.dumps(raw))):
        job = _job(tmp_path, config, library, entry='{"a": 1}')
        job.output = [str(tmp_path / f"out{i}.nc")]
        run(lambda snakemake, log: write_dataset(ds, snakemake.output[0]), job)
        with netCDF4.Dataset(job.output[0]) as nc:
            digests.append((nc.data_digest, nc.spec_digest))
    assert digests[0] == digests[1] and digests[0][0] == digest(raw)
    assert digests[0][1] == digest({"a": 1})  # the library param is not the job's spec


def test_workflow_jobs_carry_the_digest_not_the_library():
    """The rules that need the library pass its digest: short params, and the job reads the library back."""
    job = mock_snakemake("calibration_study", root=REPO)
    params = dict(job.params.items())
    assert is_digest(params["library"])
    assert all(len(str(v)) < 400 for v in params.values()), {k: len(str(v)) for k, v in params.items()}
    import os

    here = os.getcwd()
    os.chdir(REPO)
    try:
        raw = job_library(job)
    finally:
        os.chdir(here)
    assert digest(raw) == params["library"]
