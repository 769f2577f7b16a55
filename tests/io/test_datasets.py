"""Datasets: build, merge, atomic write, load, flagged lanes, and Table 2 from a dataset (no Snakemake)."""

from __future__ import annotations

import json
import os

import netCDF4
import numpy as np
import pytest
import xarray as xr

import cradle
from cradle.analysis.transitions import grid_sequence
from cradle.config.study import load_studies
from cradle.io.datasets import flag_summary, load_study, merge_parts, open_dataset, study_spec_of, write_dataset
from cradle.io.provenance import PROVENANCE_ATTRS
from cradle.report.table2 import table_rows, to_markdown
from cradle.runner.study import run_part

LIB = cradle.load_library()


def _without_provenance(ds):
    return ds.drop_attrs(deep=False).assign_attrs({k: v for k, v in ds.attrs.items() if k not in PROVENANCE_ATTRS})


def _study(**overrides):
    d = {
        "cases": ["hmu_ss_tk", "lmu_cs_tn"],
        "models": ["current"],
        "p_gt_Pa": [4.0e8, 5.5e8],
        "velocity_m_s": {"min": 0.3, "max": 3.0, "count": 9, "spacing": "log"},
        "velocity_blocks": 3,
        "p_gt_blocks": 2,
    }
    d.update(overrides)
    return load_studies({"studies": {"s": d}})["s"]


def _merged(study):
    return merge_parts([run_part(study.job_spec(*job))[0] for job in study.jobs()], study.spec())


def test_merged_parts_equal_one_unsplit_computation():
    split = _study()
    whole = _study(velocity_blocks=1, p_gt_blocks=1)
    a, b = _merged(split), _merged(whole)
    xr.testing.assert_identical(a.drop_attrs(), b.drop_attrs())
    assert a.attrs["study"] == "s" and a["e_w12"].dims == ("case", "model", "p_gt", "velocity")
    # and both equal a direct call
    res = cradle.collide(LIB.case("lmu_cs_tn"), "current", a["velocity"].values, p_gt=4e8)
    np.testing.assert_array_equal(a["e_w12"].sel(case="lmu_cs_tn", p_gt=4e8).squeeze("model"), res.e_w12)


def test_write_then_open_round_trip_and_plain_netcdf4_types(tmp_path):
    ds = _merged(_study(x_f23_um={"values": [10, 800]}))
    path = write_dataset(ds, tmp_path / "s.nc")
    back = open_dataset(path)
    assert set(back.attrs) - set(ds.attrs) <= set(PROVENANCE_ATTRS)  # written at write time
    xr.testing.assert_identical(_without_provenance(back), _without_provenance(ds))
    assert back.attrs["history"] == ds.attrs["history"]  # already time-stamped: kept as built
    with netCDF4.Dataset(path) as nc:
        assert nc.getncattr("Conventions") == "CF-1.10"
        assert nc["outcome"].dtype == np.int8
        assert list(nc["outcome"].flag_values) == [0, 1, 2, 3]
        assert nc["outcome"].flag_meanings == "FA NC RNC FS"
        assert nc["capped"].dtype == np.int8
        # a string dimension coordinate is a CF character array; other strings are variable-length
        assert nc["case"].dtype == np.dtype("S1") and nc["case"].dimensions == ("case", "case_strlen")
        assert nc["material"].dtype is str
        assert "_FillValue" not in nc["x_f23"].ncattrs() and "_FillValue" not in nc["velocity"].ncattrs()
        assert nc["x_f23"].units == "m"
        assert nc["e_w12"].dimensions == ("case", "model", "p_gt", "x_f23", "velocity")
    spec = study_spec_of(back)
    assert spec["cases"] == ["hmu_ss_tk", "lmu_cs_tn"] and "velocity" not in spec


def test_write_is_atomic_when_the_writer_dies(tmp_path, monkeypatch):
    ds = _merged(_study(velocity_blocks=1, p_gt_blocks=1))
    target = tmp_path / "out.nc"
    write_dataset(ds, target)
    before = target.read_bytes()

    def dying_to_netcdf(self, path, *args, **kwargs):
        with open(path, "wb") as fh:  # half a file under the temporary name, then death
            fh.write(before[: len(before) // 2])
        raise KeyboardInterrupt

    monkeypatch.setattr(xr.Dataset, "to_netcdf", dying_to_netcdf)
    with pytest.raises(KeyboardInterrupt):
        write_dataset(ds.assign(e_w12=ds["e_w12"].copy(data=ds["e_w12"].values * 0)), target)  # attrs kept
    assert target.read_bytes() == before  # the old complete file, untouched
    assert list(tmp_path.glob("*.tmp.nc")) == []
    # a fresh target that dies never appears under its final name
    with pytest.raises(KeyboardInterrupt):
        write_dataset(ds, tmp_path / "new.nc")
    assert not (tmp_path / "new.nc").exists()


def test_stale_temporaries_of_a_killed_writer_are_removed(tmp_path):
    ds = _merged(_study(velocity_blocks=1, p_gt_blocks=1))
    stale = tmp_path / ".out.nc.12345.tmp.nc"
    stale.write_bytes(b"half")
    other = tmp_path / ".other.nc.1.tmp.nc"
    other.write_bytes(b"not mine")
    write_dataset(ds, tmp_path / "out.nc")
    assert not stale.exists() and other.exists()


def test_merge_rejects_missing_or_foreign_parts():
    st = _study()
    parts = [run_part(st.job_spec(*job))[0] for job in st.jobs()]
    with pytest.raises(ValueError, match="expected 12 parts"):
        merge_parts(parts[:-1], st.spec())
    foreign = st.spec() | {"velocity": list(np.asarray(st.velocity) * 1.01)}
    with pytest.raises(ValueError, match="velocity grid"):
        merge_parts(parts, foreign)


def test_capped_lanes_are_flagged_counted_and_kept():
    st = _study(max_collisions=2, velocity_blocks=1, p_gt_blocks=1)
    ds, log = run_part(st.job_spec("hmu_ss_tk", 0, 0))
    res = cradle.collide(LIB.case("hmu_ss_tk"), "current", np.asarray(st.velocity), p_gt=4e8, max_collisions=2)
    assert res.capped.sum() > 0  # the test is not vacuous
    np.testing.assert_array_equal(ds["capped"].sel(p_gt=4e8).squeeze(("case", "model")), res.capped.astype(np.int8))
    np.testing.assert_array_equal(
        ds["flagged"].values,
        ds["capped"].values | (ds["solver_status"].values != 0) | (ds["outside_validity"].values != 0),
    )
    n = int(ds["capped"].sum())
    assert any(f"{n} capped" in line for line in log)
    assert flag_summary(ds)[0].startswith(f"study s: {int(ds['flagged'].sum())} flagged lanes")
    # Table 2 marks the rows of flagged lanes
    merged = merge_parts([ds, run_part(st.job_spec("lmu_cs_tn", 0, 0))[0]], st.spec())
    rows = table_rows(merged, n_grid=60, rtol=1e-6)
    assert sum(r["flagged"] for r in rows) == int(merged["flagged"].sum()) > 0
    md = to_markdown(rows)
    assert "⚠" in md and "flagged lanes" in md


def test_solver_time_limit_is_flagged_not_hidden():
    st = _study(
        cases=["hmu_ss_tk"],
        models=["current"],
        p_gt_Pa=[5.5e8],
        solver="ode",
        ode={"method": "LSODA", "t_max": 1e-3},
        velocity_m_s={"values": [0.5, 2.0]},
        velocity_blocks=1,
        p_gt_blocks=1,
    )
    ds, log = run_part(st.job_spec("hmu_ss_tk", 0, 0))
    status = ds["solver_status"].values.ravel()
    assert np.all(status == 1)  # time_limit
    assert np.all(ds["flagged"].values == 1)
    assert any("2 time_limit" in line for line in log)
    assert any(line.startswith("solver message") for line in log)
    assert str(ds["solver"].values[0]) == "ode"


def test_two_body_part_has_its_own_variables():
    st = load_studies(
        {
            "studies": {
                "t": {"cases": ["tb_lmu_cs"], "models": ["current", "drg2002"], "velocity_m_s": {"values": [0.3, 3.0]}}
            }
        }
    )["t"]
    ds, _ = run_part(st.job_spec("tb_lmu_cs", 0, 0))
    assert {"e_w", "outcome", "criterion", "solver_status", "flagged"} <= set(ds.data_vars)
    assert "e_w12" not in ds and ds.attrs["collision_kind"] == "two_body"
    res = cradle.collide(LIB.case("tb_lmu_cs"), "drg2002", [0.3, 3.0])
    np.testing.assert_array_equal(ds["e_w"].sel(model="drg2002").values.ravel(), res.e_w)


def test_load_study(tmp_path):
    with pytest.raises(FileNotFoundError, match="snakemake -c2"):
        load_study("nope", results_dir=tmp_path)
    ds = _merged(_study(velocity_blocks=1, p_gt_blocks=1))
    write_dataset(ds, tmp_path / "s.nc")
    xr.testing.assert_identical(_without_provenance(load_study("s", results_dir=tmp_path)), _without_provenance(ds))
    os.remove(tmp_path / "s.nc")  # loaded into memory: the file is not held open


def test_outcome_sequence():
    names = ("FA", "NC", "RNC", "FS")
    assert grid_sequence(names[c] for c in [0, 0, 2, 2, 3]) == ("FA", "RNC", "FS")
    assert grid_sequence(names[c] for c in [0, 1, 0, 3]) == ("FA", "NC", "FA", "FS")
    assert grid_sequence([]) == ()


def test_study_spec_round_trips_through_json():
    st = _study()
    spec = st.job_spec("hmu_ss_tk", 1, 2)
    assert json.loads(json.dumps(spec)) == spec
    assert spec["velocity"] == list(st.velocity[6:9]) and spec["p_gt"] == [5.5e8]
    assert set(spec["library"]["materials"]) == {"stainless_steel_316"}


def test_job_rows_read_back_in_order_and_by_case(tmp_path):
    from cradle.io.rows import read_json_rows, read_rows_by_case

    paths = []
    for i, case in enumerate(("b", "a")):
        paths.append(tmp_path / f"{case}.json")
        paths[-1].write_text(json.dumps({"case": case, "st_c12": 1.5 + i}))
    assert [r["case"] for r in read_json_rows(paths)] == ["b", "a"]
    table = tmp_path / "t.csv"
    table.write_text("case,st_c12\na,2.5\nb,1.5\n")
    assert read_rows_by_case([table]) == {"a": {"case": "a", "st_c12": "2.5"}, "b": {"case": "b", "st_c12": "1.5"}}
    assert read_rows_by_case([]) == {}
