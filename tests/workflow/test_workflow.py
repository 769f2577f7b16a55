"""The Snakemake workflow, run for real on tiny studies in a temporary directory.

One module-scoped run builds three studies (a three-body study split along p_gt and
velocity, with its Table 2; a two-body study; a study of a new case with a new oil and a
new material defined only in the temporary config, swept along x_f,2-3). The tests then
compare the NetCDF files with direct cradle calls, check the CF labelling, the table,
the logs, and what a dry run re-runs after one study is edited.
"""

from __future__ import annotations

import csv
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from workflow_support import make_workdir, planned_jobs, run_snakemake, write_config

import cradle
from cradle.analysis.transitions import critical_stokes
from cradle.report.table2 import COLUMNS
from cradle.solvers.series import velocity_for_stokes

NEW_MATERIAL = {
    "label": "soda-lime glass (test)",
    "dry_restitution": 0.97,
    "youngs_modulus_GPa": 63.0,
    "poisson_ratio": 0.22,
    "density_kg_m3": 2500.0,
    "radius_mm": 6.35,
    "roughness_um": 1.0,
}
NEW_OIL = {"label": "test oil 1000 cP", "viscosity_cP": 1000.0, "density_kg_m3": 970.0, "surface_tension_N_m": 0.02}
NEW_CASE = {
    "material": "test_glass",
    "oil": "test_oil",
    "x0_12_um": 150,
    "x0_23_um": 10,
    "x_excess_23_um": 600,
    "velocity_range_m_s": [0.05, 0.3],
    "experimental_outcomes": ["FA", "FS"],
}

CONFIG = """
materials:
  test_glass: {label: soda-lime glass (test), dry_restitution: 0.97, youngs_modulus_GPa: 63.0,
               poisson_ratio: 0.22, density_kg_m3: 2500.0, radius_mm: 6.35, roughness_um: 1.0}
oils:
  test_oil: {label: test oil 1000 cP, viscosity_cP: 1000.0, density_kg_m3: 970.0, surface_tension_N_m: 0.02}
cases:
  three_body:
    test_glass_case: {material: test_glass, oil: test_oil, x0_12_um: 150, x0_23_um: 10,
                      x_excess_23_um: 600, velocity_range_m_s: [0.05, 0.3], experimental_outcomes: [FA, FS]}
studies:
  tiny:
    cases: [hmu_cs_tk, lmu_ss_tn]
    models: [current, drg2002]
    p_gt_Pa: {min: 4.0e+8, max: 7.0e+8, count: 3, spacing: linear}
    p_gt_blocks: 2
    velocity_m_s: {min: 0.5, max: 3.0, count: 12, spacing: log}
    table: true
  tb:
    cases: [tb_hmu_ss, tb_lmu_cs]
    models: [current, drg2002]
    velocity_m_s: {values: [0.2, 0.6, 1.0, 2.0, 4.0]}
  newcase:
    description: a case, oil and material that exist only in this config
    cases: [test_glass_case]
    models: [current]
    velocity_m_s: {min: 0.02, max: 2.0, count: 40}
    velocity_blocks: 2
    x_f23_um: [10, 300, 600]
    default: false
"""
TARGETS = ("results/tiny.nc", "results/tiny.csv", "results/tiny.md", "results/tb.nc", "results/newcase.nc")
LIB = cradle.load_library()


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = make_workdir(tmp_path_factory.mktemp("wf") / "w", CONFIG)
    proc = run_snakemake(root, *TARGETS)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return root, proc.stdout + proc.stderr


def _open(path):
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_three_body_dataset_equals_direct_cradle_calls(built):
    root, _ = built
    ds = _open(root / "results/tiny.nc")
    v = np.geomspace(0.5, 3.0, 12)
    p_gt = np.linspace(4e8, 7e8, 3)
    cases, models = ["hmu_cs_tk", "lmu_ss_tn"], ["current", "drg2002"]
    np.testing.assert_allclose(ds["velocity"].values, v, rtol=1e-15)
    np.testing.assert_array_equal(ds["p_gt"].values, p_gt)
    names = ("e_w12", "e_w23", "outcome", "n_collisions", "first_criterion_12", "first_criterion_23", "solver_status")
    expected = {n: np.zeros((2, 2, 3, 12)) for n in names + ("capped",)}
    for i, c in enumerate(cases):
        for j, m in enumerate(models):
            for k, p in enumerate(p_gt):
                res = cradle.collide(LIB.case(c), m, v, p_gt=p)
                for n in names:
                    expected[n][i, j, k] = getattr(res, n)
                expected["capped"][i, j, k] = res.capped
    coords = {"case": cases, "model": models, "p_gt": p_gt, "velocity": v}
    for n, arr in expected.items():
        want = xr.DataArray(arr, dims=("case", "model", "p_gt", "velocity"), coords=coords, name=n)
        got = ds[n].reset_coords(drop=True).astype(float)
        xr.testing.assert_allclose(got, want, rtol=1e-12, atol=0)
    stokes = np.array([cradle.solvers.series.stokes_number(LIB.case(c), v) for c in cases])
    np.testing.assert_allclose(ds["stokes"].values, stokes, rtol=1e-14)
    # case parameters travel with the data
    # in SI, as every dataset stores them (config: 12000 and 5120 cP, 412 and 219 um)
    np.testing.assert_allclose(ds["viscosity"].values, [12.0, 5.12], rtol=1e-15)
    np.testing.assert_allclose(ds["x0_12"].values, [412e-6, 219e-6], rtol=1e-15)
    assert ds["viscosity"].attrs["units"] == "Pa s" and ds["x0_12"].attrs["units"] == "m"
    assert list(ds["experimental_outcomes"].values) == ["FA,RNC,FS", "FA,RNC,FS"]
    assert list(ds["paper_predicted_outcomes"].values) == ["FA,RNC,FS", "FA,NC,RNC,FS"]
    # the grid crosses transitions: the comparison is not of constant arrays
    assert len(np.unique(ds["outcome"].values)) >= 2


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_two_body_dataset_equals_direct_cradle_calls(built):
    root, _ = built
    ds = _open(root / "results/tb.nc")
    v = np.array([0.2, 0.6, 1.0, 2.0, 4.0])
    assert ds.attrs["collision_kind"] == "two_body"
    for c in ("tb_hmu_ss", "tb_lmu_cs"):
        for m in ("current", "drg2002"):
            res = cradle.collide(LIB.case(c), m, v)
            lane = ds.sel(case=c, model=m, p_gt=5.5e8)
            np.testing.assert_allclose(lane["e_w"].values, res.e_w, rtol=1e-12, atol=0)
            np.testing.assert_array_equal(lane["outcome"].values, np.where(res.agglomerated, 0, 1))
            np.testing.assert_array_equal(lane["criterion"].values, res.criterion)
            np.testing.assert_array_equal(lane["solver_status"].values, res.status)
    assert ds["outcome"].attrs["flag_meanings"] == "agglomerate rebound"
    assert set(np.unique(ds["outcome"].values)) == {0, 1}


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_new_case_oil_and_material_from_config_alone(built):
    root, _ = built
    ds = _open(root / "results/newcase.nc")
    assert list(ds["case"].values) == ["test_glass_case"]
    assert ds["viscosity"].item() == pytest.approx(1.0, rel=1e-15)  # 1000 cP in Pa s
    assert ds["material"].item() == "test_glass"
    assert ds["oil"].item() == "test_oil"
    np.testing.assert_allclose(ds["x_f23"].values, [10e-6, 300e-6, 600e-6], rtol=1e-15)
    lib = cradle.load_library(
        extra_materials={"test_glass": NEW_MATERIAL},
        extra_oils={"test_oil": NEW_OIL},
        extra_cases={"three_body": {"test_glass_case": NEW_CASE}},
    )
    case = lib.case("test_glass_case")
    v = ds["velocity"].values
    for xf in ds["x_f23"].values:
        res = cradle.collide(case, "current", v, x_f23=float(xf))
        lane = ds.sel(model="current", p_gt=5.5e8, x_f23=xf).squeeze("case")
        np.testing.assert_allclose(lane["e_w23"].values, res.e_w23, rtol=1e-12, atol=0)
        np.testing.assert_array_equal(lane["outcome"].values, res.outcome)
    # the x_f,2-3 sweep changes the physics (otherwise the dimension would be decoration)
    assert not np.array_equal(ds["e_w23"].isel(x_f23=0).values, ds["e_w23"].isel(x_f23=2).values)


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_datasets_are_cf_labelled(built):
    root, _ = built
    for study in ("tiny", "tb", "newcase"):
        ds = _open(root / f"results/{study}.nc")
        for name in list(ds.data_vars) + list(ds.coords):
            assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, (study, name)
        assert ds.attrs["Conventions"] == "CF-1.10"
        assert cradle.__version__ in ds.attrs["source"] and study in ds.attrs["source"]
        assert "merged" in ds.attrs["history"]
        flags = ("outcome", "solver_status", "flagged") + (
            ("capped", "first_criterion_12", "first_criterion_23") if study != "tb" else ("criterion",)
        )
        for name in flags:
            assert ds[name].dtype == np.int8
            vals = ds[name].attrs["flag_values"]
            assert list(vals) == list(range(len(ds[name].attrs["flag_meanings"].split())))
    ds = _open(root / "results/tiny.nc")
    assert ds["outcome"].attrs["flag_meanings"] == "FA NC RNC FS"
    assert ds["solver_status"].attrs["flag_meanings"] == "ok time_limit solver_failed not_converged"
    assert ds["first_criterion_12"].attrs["flag_meanings"] == "none gt r b"
    assert ds["e_w12"].dims == ("case", "model", "p_gt", "velocity")


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_results_open_with_plain_xarray_without_cradle(built):
    root, _ = built
    code = (
        "import sys, xarray as xr\n"
        "ds = xr.open_dataset(sys.argv[1])\n"
        "assert 'cradle' not in sys.modules\n"
        "print(ds['outcome'].dtype, ds['case'].values[0], float(ds['e_w12'].max()))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(root / "results/tiny.nc")], capture_output=True, text=True, cwd=root.parent
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("int8 hmu_cs_tk")


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_table2_columns_and_critical_stokes(built):
    root, _ = built
    with open(root / "results/tiny.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    required = [
        "case",
        "viscosity_cP",
        "material",
        "x0_12_um",
        "x0_23_um",
        "x_excess_23_um",
        "v_min",
        "v_max",
        "experimental",
        "paper_predicted",
        "predicted_in_range",
        "predicted_full",
        "st_c12",
        "st_c23",
        "v_c12",
        "v_c23",
        "matches_paper",
        "matches_experiment_in_range",
        "matches_experiment_order",
    ]
    assert list(rows[0].keys())[: len(required)] == required
    assert list(rows[0].keys()) == list(COLUMNS)
    assert len(rows) == 2 * 2 * 3  # case x model x p_gt
    ds = _open(root / "results/tiny.nc")
    for r in rows:
        case = LIB.case(r["case"])
        lane = ds.sel(case=r["case"], model=r["model"], p_gt=float(r["p_gt"]))
        codes = lane["outcome"].values
        seq = [
            n for i, n in enumerate(["FA", "NC", "RNC", "FS"][c] for c in codes) if i == 0 or codes[i] != codes[i - 1]
        ]
        assert r["predicted_full"] == ",".join(seq)
        assert r["matches_paper"] == ("true" if r["predicted_full"] == r["paper_predicted"] else "false")
        for pair in ("12", "23"):
            if not r[f"st_c{pair}"]:  # NaN: the pair never separates on the grid
                assert all(c in ((0, 1) if pair == "12" else (0, 2)) for c in codes)
                continue
            st = float(r[f"st_c{pair}"])
            if st == float(lane["stokes"][0]):  # already separated at the bottom of the grid
                assert codes[0] in ((2, 3) if pair == "12" else (1, 3))
                continue
            # independent check: the 1-2 (2-3) pair agglomerates just below St_c and not just above
            v = velocity_for_stokes(case, [st * (1 - 1e-7), st * (1 + 1e-7)])
            out = cradle.collide(case, r["model"], v, p_gt=float(r["p_gt"])).outcome
            agg = (out <= 1) if pair == "12" else np.isin(out, (0, 2))
            assert agg[0] and not agg[1], (r["case"], r["model"], pair, st, out)
            assert float(r[f"v_c{pair}"]) == pytest.approx(float(v.mean()), rel=1e-6)
    # the tiny grid starts at 0.5 m/s; the 12000 cP case at 0.5 m/s is FA, so St_c is not the
    # bottom of the grid
    st_direct = critical_stokes(
        LIB.case("hmu_cs_tk"),
        "current",
        5.5e8,
        st_range=(float(ds["stokes"].sel(case="hmu_cs_tk")[0]), float(ds["stokes"].sel(case="hmu_cs_tk")[-1])),
    )
    row = next(r for r in rows if r["case"] == "hmu_cs_tk" and r["model"] == "current" and float(r["p_gt"]) == 5.5e8)
    assert float(row["st_c12"]) == st_direct["st_c12"]
    md = (root / "results/tiny.md").read_text()
    assert md.count("\n| ") == 1 + len(rows)
    # flagged lanes are the fast ones outside the models' validity (Re at 3 m/s), no numerical failure
    tiny = xr.load_dataset(root / "results/tiny.nc")
    assert ((tiny["flagged"] > 0) == (tiny["outside_validity"] > 0)).all()
    rows_flagged = int((tiny["flagged"] > 0).any("velocity").sum())
    assert f"Rows with flagged lanes: {rows_flagged} of 12." in md


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_logs_and_benchmarks_exist(built):
    root, out = built
    logs = sorted((root / "results/logs/tiny").rglob("*.log"))
    assert len(logs) == 2 * 2 + 2  # 4 sweep jobs, aggregate, table2
    text = (root / "results/logs/tiny/hmu_cs_tk/p1_v0.log").read_text()
    assert re.search(r"\b\d+ flagged lanes", text) and "p1_v0" in text
    assert len(list((root / "results/benchmarks/tiny").rglob("*.tsv"))) == 4 + 2  # sweeps, aggregate, table2
    assert (root / "results/newcase/parts/test_glass_case/p0_v1.nc").exists()
    # a one-job study logs every part it computed, and leaves no part files behind
    text = (root / "results/logs/tb/study.log").read_text()
    assert "case tb_hmu_ss, block p0_v0" in text and "case tb_lmu_cs, block p0_v0" in text
    assert not (root / "results/tb").exists()
    assert not list((root / "results").glob(".tb-parts-*"))
    # the aggregate's flagged-lane summary reaches the terminal
    tiny = xr.load_dataset(root / "results/tiny.nc")
    assert f"study tiny: {int(tiny['flagged'].sum())} flagged lanes of 144" in out


def _jobs_by_study(output):
    jobs = planned_jobs(output)
    # jobs of one study carry its name as a wildcard (report pages and `all` have none)
    return jobs, {w["study"] for r, w, _ in jobs if "study" in w}


@pytest.mark.slow  # a real snakemake run (the module fixture)
def test_dry_run_after_editing_one_study_lists_only_its_jobs(built, tmp_path):
    root, _ = built
    copy = tmp_path / "w"
    shutil.copytree(root, copy, symlinks=True)
    proc = run_snakemake(copy, "-n", *TARGETS)
    assert proc.returncode == 0, proc.stderr
    jobs, _ = _jobs_by_study(proc.stdout + proc.stderr)
    assert jobs == [], jobs  # nothing to do after the run

    # 1. one number of study tb (small: one job) changes: that job, nothing else
    write_config(copy, CONFIG.replace("values: [0.2, 0.6, 1.0, 2.0, 4.0]", "values: [0.2, 0.6, 1.0, 2.0, 4.5]"))
    proc = run_snakemake(copy, "-n", *TARGETS)
    assert proc.returncode == 0, proc.stderr
    jobs, studies = _jobs_by_study(proc.stdout + proc.stderr)
    assert studies == {"tb"}
    assert [(r, w.get("study")) for r, w, _ in jobs] == [("study", "tb")]
    # seen in its params, and in its dataset's recorded spec (the data files are then its inputs)
    assert any(why in jobs[0][2] for why in ("Params have changed", "Updated input files: config/config.yaml"))

    # 2. the data of one case used by study tiny changes (inline override of x0_12_um):
    #    only that case's 2 parts, the aggregate and the table re-run
    edited = CONFIG.replace(
        "cases:\n  three_body:\n",
        "cases:\n  three_body:\n    lmu_ss_tn: {x0_12_um: 220}\n",
    )
    write_config(copy, edited)
    proc = run_snakemake(copy, "-n", *TARGETS)
    assert proc.returncode == 0, proc.stderr
    jobs, studies = _jobs_by_study(proc.stdout + proc.stderr)
    assert studies == {"tiny"}
    sweeps = sorted((w["case"], w["pblock"], w["vblock"]) for r, w, _ in jobs if r == "sweep")
    assert sweeps == [("lmu_ss_tn", "0", "0"), ("lmu_ss_tn", "1", "0")]
    assert sorted(r for r, _, _ in jobs if r != "sweep") == ["aggregate", "table2"]


def test_bare_dry_run_targets_default_studies(tmp_path):
    root = make_workdir(tmp_path / "w", CONFIG)
    proc = run_snakemake(root, "-n")
    assert proc.returncode == 0, proc.stderr
    jobs, studies = _jobs_by_study(proc.stdout + proc.stderr)
    assert studies == {"tiny", "tb"}  # newcase has default: false
    assert any(r == "all" for r, _, _ in jobs)
    # tiny sets p_gt blocks: 2 cases x 2 blocks and an aggregate; tb is small: one job
    assert sum(r == "sweep" for r, _, _ in jobs) == 4
    assert [w["study"] for r, w, _ in jobs if r in ("study", "aggregate")] in (["tiny", "tb"], ["tb", "tiny"])
    assert [r for r, w, _ in jobs if w.get("study") == "tb"] == ["study"]
    # the compiled kernels are warmed once, before the jobs that run them
    assert sorted(w["group"] for r, w, _ in jobs if r == "compile_kernels") == ["closed_form"]
    assert not (root / "results").exists()
