"""`cradle bench --quick` line format, and the work-precision study's bookkeeping on a small spec."""

import re
import subprocess
import sys

import numpy as np
import pytest

import cradle
from cradle.analysis.workprecision import RUN_STATUS_CODE, WorkPrecisionSpec, best_ode, run_work_precision, summarise
from cradle.config.work_precision import studies_from_config
from cradle.io.analysis_datasets import dataset_from_parts
from cradle.plot.work_precision import plot_work_precision

LIB = cradle.load_library()
REQUIRED = (
    "three_body_closed_form_per_point_us",
    "regime_map_1000x1000_s",
    "ode_best_per_point_ms",
    "speedup_closed_form_vs_best_ode",
    "critical_st_trace_s",
    "ehd_per_collision_s",
    "ehd_pv_per_collision_s",
    "ehd_pv_three_body_per_collision_s",
    "simultaneous_per_collision_ms",
    "simultaneous_speedup_vs_solve_ivp",
    "compiled_ode_per_collision_us",
    "speedup_closed_form_vs_compiled_ode",
    "lsoda_compiled_per_collision_us",
    "cvode_per_collision_us",
    "speedup_closed_form_vs_best_peer",
    "machine_reference_s",
    "machine_reference_at_end_s",
    "closed_form_single_lane_us",
    *(f"closed_form_per_lane_us_at_{n}" for n in (1_000, 10_000, 100_000, 1_000_000, 4_000_000)),
    "closed_form_first_call_s",
    "closed_form_compile_s",
    "chain_n5_lanes_per_s",
    "simultaneous_chain_n5_ms_per_collision",
)


@pytest.mark.slow  # every benchmark, small: a minute or more, compiles included
def test_cradle_bench_quick_prints_one_line_per_figure():
    out = subprocess.run(
        [sys.executable, "-m", "cradle", "bench", "--quick"], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    lines = [ln for ln in out.stdout.splitlines() if ln and not ln.startswith("#")]
    names = []
    for ln in lines:
        m = re.fullmatch(r"([a-z0-9_]+) (\S+) (\S+)", ln)
        assert m, f"not 'NAME VALUE UNIT': {ln!r}"
        float(m.group(2))  # VALUE is a number (nan allowed, but it must parse)
        names.append(m.group(1))
    for name in REQUIRED:
        assert names.count(name) == 1, name


@pytest.fixture(scope="module")
def small_study():
    spec = WorkPrecisionSpec(
        cases=("lmu_cs_tn",),
        stokes_factors=(1.001, 3.0),
        three_body_cases=("lmu_cs_tn",),
        three_body_stokes=("above",),
        methods=("DOP853", "BDF"),
        rtols=(1e-3, 1e-8),
        repeats=3,
    )
    return dataset_from_parts(run_work_precision(spec, library=LIB))


def test_each_timing_stores_the_precision_it_reached(small_study):
    ds = small_study
    runs, rse, mean = ds.n_timed_runs.values, ds.wall_time_relative_error.values, ds.wall_time.values
    precision, budget, most = ds.attrs["timing_precision"], ds.attrs["timing_budget_s"], ds.attrs["repeats"]
    assert (precision, budget, most, ds.attrs["timing_min_runs"]) == (0.05, 0.2, 3, 2)
    assert np.all((runs >= 2) & (runs <= most))
    assert np.all(np.isfinite(rse) & (rse >= 0))
    # every timing stopped for a reason of the rule: precision met, the most runs, or the budget used
    met, full, spent = rse <= precision, runs == most, mean * runs >= budget * (1 - 1e-12)
    assert np.all(met | full | spent)
    assert "wall_time_relative_error" in ds.wall_time.attrs["ancillary_variables"].split()
    assert np.all(np.isfinite(ds.closed_form_time_single_relative_error.values))
    assert ds.wall_time_relative_error.attrs["units"] == "1"


def test_study_dataset_shapes_and_failures(small_study):
    ds = small_study
    assert ds.sizes == {"problem": 5, "method": 2, "rtol": 2}
    assert list(ds.kind.values).count("three_body") == 1
    assert np.all(ds.wall_time.values > 0) and np.all(ds.nfev.values > 0)
    assert ds.status.attrs["flag_meanings"].split()[RUN_STATUS_CODE["misclassified"]] == "misclassified"
    # BDF at rtol 1e-3 misclassifies just above St_c (e_w ~ 1.6e-3 there; its error is ~1e-2)
    bdf_loose = ds.status.sel({"method": "BDF", "rtol": 1e-3}).values
    near = np.isclose(ds.stokes_factor.values, 1.001)
    assert np.any(bdf_loose[near] == RUN_STATUS_CODE["misclassified"])
    # tight tolerance: no failure, small error, and the error falls with rtol
    tight = ds.sel(rtol=1e-8)
    assert np.all(tight.status.values == 0)
    assert np.nanmax(tight.error_e_w.values) < 1e-5
    s = summarise(ds)
    assert np.all(s["error"][:, 1] < s["error"][:, 0])
    assert s["n_failed"][list(ds.method.values).index("BDF"), 0] >= 1


def test_best_ode_and_figure(small_study):
    best = best_ode(small_study, 1e-6)
    assert best is not None
    method, rtol, t, err = best
    assert rtol == 1e-8 and err <= 1e-6 and t > 0
    assert best_ode(small_study, 1e-30) is None
    fig = plot_work_precision(small_study)
    ax0, ax1 = fig.axes[:2]
    assert "time" in ax0.get_xlabel() and "evaluations" in ax1.get_xlabel()
    # the failed point is drawn (an X marker), not dropped
    assert any(len(c.get_offsets()) for c in ax0.collections)


def test_config_errors_name_the_key():
    with pytest.raises(cradle.CradleInputError, match=r"work_precision\.a\.rtols"):
        studies_from_config({"a": {"rtols": [2.0]}}, LIB)
    with pytest.raises(cradle.CradleInputError, match=r"work_precision\.a\.methods"):
        studies_from_config({"a": {"methods": ["Euler"]}}, LIB)
    with pytest.raises(cradle.CradleInputError, match=r"work_precision\.a\.colour"):
        studies_from_config({"a": {"colour": 1}}, LIB)
    with pytest.raises(cradle.CradleInputError, match=r"work_precision\.a\.cases"):
        studies_from_config({"a": {"cases": ["nope"]}}, LIB)
    with pytest.raises(cradle.CradleInputError, match=r"work_precision\.a\.default"):
        studies_from_config({"a": {"default": "yes"}}, LIB)
    ok = studies_from_config({"a": {"default": True, "rtols": [1e-4]}}, LIB)
    assert ok["a"][1] is True and ok["a"][0].rtols == (1e-4,)
