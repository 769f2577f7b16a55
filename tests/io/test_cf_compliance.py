"""Every kind of dataset the workflow writes passes the IOOS compliance checker at the CF
version it declares, carries its provenance, and keeps label selection (``sel(case=...)``).

The datasets are those of a small study, built in-process with the same cradle functions
the workflow scripts call and written with :func:`cradle.io.datasets.write_dataset`.
"""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr
import yaml

import cradle
from cradle.analysis.boundaries import critical_table, regime_boundaries, two_body_critical_table
from cradle.analysis.calibration import calibration_study
from cradle.analysis.regime import regime_study
from cradle.analysis.workprecision import WorkPrecisionSpec, run_work_precision
from cradle.config import uncertainty as config_uncertainty
from cradle.config.calibration import settings_from_config
from cradle.config.regime import regime_studies_from_config
from cradle.config.study import load_studies
from cradle.io import uncertainty as io_uncertainty
from cradle.io.analysis_datasets import dataset_from_parts
from cradle.io.calibration import calibration_dataset
from cradle.io.datasets import merge_parts, open_dataset, write_dataset
from cradle.io.provenance import PROVENANCE_ATTRS, job_provenance
from cradle.runner.study import run_part

pytest.importorskip("compliance_checker")
cf_units = pytest.importorskip("cf_units")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
from cf_check import check  # noqa: E402

LIB = cradle.load_library()
STUDY = {
    "cases": ["hmu_ss_tk", "lmu_cs_tn"],
    "models": ["current"],
    "p_gt_Pa": [4.0e8, 5.5e8],
    "velocity_m_s": {"min": 0.3, "max": 3.0, "count": 4, "spacing": "log"},
    "x_f23_um": {"values": [10, 800]},
    "p_gt_blocks": 2,
}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """name -> path of one dataset of each kind the workflow writes."""
    out = tmp_path_factory.mktemp("cf")
    paths = {}

    def write(name, ds, **kw):
        paths[name] = write_dataset(ds, out / f"{name}.nc", **kw)

    three = load_studies({"studies": {"s": STUDY}})["s"]
    parts = [run_part(three.job_spec(*job))[0] for job in three.jobs()]
    write("part", parts[0], spec=three.job_spec(*three.jobs()[0]))
    write("three_body", merge_parts(parts, three.spec()))
    two = load_studies(
        {
            "studies": {
                "t": {"cases": ["tb_lmu_cs"], "models": ["current", "drg2002"], "velocity_m_s": {"values": [0.3, 3.0]}}
            }
        }
    )["t"]
    write("two_body", merge_parts([run_part(two.job_spec(*job))[0] for job in two.jobs()], two.spec()))
    case = LIB.case("lmu_cs_tn")
    kw = {"st_range": (0.5, 50.0), "n_grid": 40, "rtol": 1e-6}
    write("critical", dataset_from_parts(critical_table([case], ["current", "drg2002"], **kw)))
    write("critical_two_body", dataset_from_parts(two_body_critical_table([LIB.case("tb_lmu_cs")], ["current"], **kw)))
    write("boundaries", dataset_from_parts(regime_boundaries(case, "current", "p_gt", [3e8, 5.5e8], **kw)))
    entry = regime_studies_from_config(
        {
            "m": {
                "case": "lmu_cs_tn",
                "model": "current",
                "trace_rows": 2,
                "stokes": {"st_range": [1, 30], "count": 8},
                "p_gt_Pa": {"min": 2e8, "max": 8e8, "count": 3},
            }
        },
        LIB,
    )["m"]
    write("regime_map", dataset_from_parts(regime_study(entry, LIB, study="m")[2]))
    ustudy = config_uncertainty.study_from_config(
        "u",
        {
            "cases": ["lmu_cs_tn"],
            "n_stokes": 20,
            "refine_levels": 0,
            "n_check": 2,
            "st_range": [1, 50],
            "inputs": {"x0_23_um": {"lower": "roughness", "plus": 10, "samples": 2}},
        },
        LIB,
    )
    write("uncertainty", io_uncertainty.uncertainty_dataset(ustudy))
    wp = WorkPrecisionSpec(
        cases=("lmu_cs_tn",),
        stokes_factors=(3.0,),
        three_body_cases=(),
        three_body_stokes=(),
        methods=("BDF", "LSODA"),
        rtols=(1e-3,),
        repeats=1,
    )
    write("work_precision", dataset_from_parts(run_work_precision(wp, library=LIB)))
    cal = settings_from_config({"cases": ["lmu_cs_tn"], "p_gt_Pa": {"count": 5}, "x0_23_um": {"step": 4.0}}, LIB)
    write("calibration", calibration_dataset(calibration_study(cal)))
    return paths


KINDS = [
    "part",
    "three_body",
    "two_body",
    "critical",
    "critical_two_body",
    "boundaries",
    "regime_map",
    "uncertainty",
    "work_precision",
    "calibration",
]


@pytest.mark.parametrize("name", KINDS)
def test_checker_passes_at_the_declared_cf_version(written, name):
    verdict = check(written[name])
    assert verdict["version"] == "1.10"
    assert verdict["exceptions"] == {}, verdict["exceptions"]  # the checker itself ran every check
    assert verdict["failed"]["high"] == [], verdict["failed"]["high"]
    assert verdict["score"][1] > 0


def test_checker_catches_what_write_dataset_prevents(tmp_path):
    """The negative control: the same dataset written by plain to_netcdf (a _FillValue on every
    float coordinate, a variable-length string dimension coordinate) fails the checker."""
    three = load_studies({"studies": {"s": dict(STUDY, p_gt_blocks=1, models=["current", "drg2002"])}})["s"]
    ds = run_part(three.job_spec(*three.jobs()[0]))[0]
    ds.to_netcdf(tmp_path / "plain.nc", engine="netcdf4")
    verdict = check(tmp_path / "plain.nc")
    high = " ".join(verdict["failed"]["high"])
    assert "velocity" in high and "_FillValue" in high
    assert verdict["exceptions"]  # string dimension coordinates crash a check


@pytest.mark.parametrize("name", KINDS)
def test_every_variable_has_long_name_and_udunits_units(written, name):
    with netCDF4.Dataset(written[name]) as nc:
        for var in nc.variables.values():
            assert getattr(var, "long_name", ""), var.name
            if getattr(var.dtype, "kind", "O") in "iuf":  # vlen strings have dtype str
                units = var.units
                cf_units.Unit(units)  # raises if UDUNITS cannot parse it
                if var.name in var.dimensions:
                    assert "_FillValue" not in var.ncattrs(), var.name


def test_one_unit_per_quantity_across_products(written):
    """Viscosity in Pa s and lengths in m wherever they appear (SI, as inside cradle)."""
    main, crit = open_dataset(written["three_body"]), open_dataset(written["critical"])
    for ds in (main, crit):
        assert ds["viscosity"].attrs["units"] == "Pa s"
        for name in ("x0_12", "x0_23", "x_excess_23"):
            assert ds[name].attrs["units"] == "m"
    data = yaml.safe_load((ROOT / "cradle/data/cases.yaml").read_text())["three_body"]["lmu_cs_tn"]
    oils = yaml.safe_load((ROOT / "cradle/data/oils.yaml").read_text())
    assert float(main["viscosity"].sel(case="lmu_cs_tn")) == float(crit["viscosity"].sel(case="lmu_cs_tn"))
    assert float(main["viscosity"].sel(case="lmu_cs_tn")) == pytest.approx(oils[data["oil"]]["viscosity_cP"] * 1e-3)
    assert float(main["x0_12"].sel(case="lmu_cs_tn")) == pytest.approx(data["x0_12_um"] * 1e-6, rel=1e-15)
    assert main["x_f23"].attrs["units"] == "m" and main["p_gt"].attrs["units"] == "Pa"


def test_label_selection_survives_plain_xarray(written):
    """String dimension coordinates are CF character arrays on disk and string indexes when read."""
    with netCDF4.Dataset(written["three_body"]) as nc:
        assert nc["case"].dimensions == ("case", "case_strlen") and nc["case"].dtype == np.dtype("S1")
    with xr.open_dataset(written["three_body"]) as ds:
        assert list(ds.indexes["case"]) == ["hmu_ss_tk", "lmu_cs_tn"]
        lane = ds["e_w12"].sel(case="lmu_cs_tn", model="current", p_gt=5.5e8)
        direct = cradle.collide(
            LIB.case("lmu_cs_tn"), "current", ds["velocity"].values, p_gt=5.5e8, x_f23=float(ds["x_f23"][1])
        )
        np.testing.assert_array_equal(lane.isel(x_f23=1).values, direct.e_w12)
    with xr.open_dataset(written["uncertainty"]) as ds:
        assert ds.sel(bound="upper").sizes.get("bound") is None


def _sha256(obj) -> str:
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def _git(*args) -> str:
    return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, check=True).stdout


@pytest.mark.parametrize("name", KINDS)
def test_every_file_records_its_provenance(written, name):
    with netCDF4.Dataset(written[name]) as nc:
        attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
    assert set(PROVENANCE_ATTRS) - {"version_netcdf_c", "version_hdf5"} <= set(attrs)
    assert attrs["Conventions"] == "CF-1.10" and attrs["source"]
    assert attrs["cradle_version"] == cradle.__version__
    for pkg in ("numpy", "scipy", "xarray", "netCDF4", "snakemake"):
        assert attrs[f"version_{pkg}"] == metadata.version(pkg)
    for line in attrs["history"].splitlines():
        assert re.match(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ ", line), line
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", attrs["date_created"])
    try:
        head = _git("rev-parse", "HEAD").strip()
        dirty = "true" if _git("status", "--porcelain").strip() else "false"
    except (OSError, subprocess.CalledProcessError):
        head = dirty = "unknown"
    assert attrs["git_commit"] == head and attrs["git_dirty"] == dirty


def test_digests_are_of_the_spec_and_library_used(written):
    three = load_studies({"studies": {"s": STUDY}})["s"]
    with netCDF4.Dataset(written["three_body"]) as nc:
        # no spec given, no job: merge_parts recorded the study's (as the workflow's aggregate job gives)
        assert nc.spec_digest == _sha256(three.spec())
        assert nc.data_digest == _sha256(three.spec()["library"])
    with netCDF4.Dataset(written["part"]) as nc:
        assert nc.spec_digest == _sha256(three.job_spec(*three.jobs()[0]))
    with netCDF4.Dataset(written["critical"]) as nc:
        assert nc.spec_digest == "none" and nc.data_digest == "none"  # built outside a job, nothing given


def test_job_context_gives_the_digests_and_an_edit_changes_them(tmp_path):
    """Inside a workflow job (run of workflow/scripts/_helpers.py) every file gets the digests of the job's params."""
    ds = dataset_from_parts(
        critical_table([LIB.case("lmu_cs_tn")], ["current"], st_range=(0.5, 50.0), n_grid=20, rtol=1e-4)
    )
    spec = {"cfg": json.dumps({"critical": {"n_grid": 20}}), "models": '["current"]'}
    library = {"oils": {"o": {"viscosity_cP": 5120.0}}}
    with job_provenance(spec=spec, library=library):
        write_dataset(ds, tmp_path / "a.nc")
    library["oils"]["o"]["viscosity_cP"] = 5121.0
    with job_provenance(spec=spec, library=library):
        write_dataset(ds, tmp_path / "b.nc")
    with netCDF4.Dataset(tmp_path / "a.nc") as a, netCDF4.Dataset(tmp_path / "b.nc") as b:
        # JSON text params are digested by content: the same as the parsed mapping
        assert a.spec_digest == _sha256({"cfg": {"critical": {"n_grid": 20}}, "models": ["current"]})
        assert a.spec_digest == b.spec_digest and a.data_digest != b.data_digest
        assert b.data_digest == _sha256({"oils": {"o": {"viscosity_cP": 5121.0}}})


def test_workflow_scripts_write_the_digests_of_their_job(tmp_path):
    """run of workflow/scripts/_helpers.py, as every workflow script uses it, passes the job's params on."""
    from types import SimpleNamespace

    from _helpers import run

    ds = dataset_from_parts(
        two_body_critical_table([LIB.case("tb_lmu_cs")], ["current"], st_range=(0.5, 50.0), n_grid=20, rtol=1e-4)
    )
    library = {"cases": {"two_body": {}}}
    job = SimpleNamespace(
        params={"cfg": '{"a": 1}', "library": json.dumps(library)},
        log=[],
        output=[str(tmp_path / "c.nc")],
        rule="figure_critical",
    )
    run(lambda snakemake, log: write_dataset(ds, snakemake.output[0]), job)
    with netCDF4.Dataset(tmp_path / "c.nc") as nc:
        assert nc.spec_digest == _sha256({"a": 1}) and nc.data_digest == _sha256(library)


def test_write_refuses_a_variable_without_long_name(tmp_path):
    ds = xr.Dataset({"e": ("x", [1.0, 2.0], {"units": "1"})}, coords={"x": ("x", [0.0, 1.0], {"units": "m"})})
    with pytest.raises(ValueError, match=r"e: long_name.*x: long_name"):
        write_dataset(ds, tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()
