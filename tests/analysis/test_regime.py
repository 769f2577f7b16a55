"""Regime maps at scale and the vectorised critical-St tracer against the scalar routines."""

import math

import numpy as np
import pytest

import cradle
from cradle.analysis.regime import regime_map, trace_critical_stokes
from cradle.analysis.transitions import critical_stokes
from cradle.io.analysis_datasets import dataset_from_parts, regime_map_dataset
from cradle.physics.constants import P_ATM
from cradle.solvers.series import velocity_for_stokes

LIB = cradle.load_library()
CASE = LIB.case("lmu_cs_tn")


def _agree(traced, reference):
    """Same value to 1e-8 relative, or both NaN (the pair never separates in range)."""
    if math.isnan(reference):
        assert math.isnan(traced)
    else:
        assert traced == pytest.approx(reference, rel=1e-8)


def test_tracer_agrees_with_critical_stokes_over_p_gt_rows():
    p_rows = np.array([1.5e8, 3e8, 5.5e8, 7e8, 2e9])
    tr = trace_critical_stokes(CASE, "current", p_gt=p_rows, rtol=1e-8)
    for i, p in enumerate(p_rows):
        ref = critical_stokes(CASE, "current", p_gt=float(p), st_limits=(1e-2, 1e3))  # rtol 1e-10
        for key in ("st_c12", "st_c23"):
            assert math.isfinite(ref[key])
            assert tr[key][i] == pytest.approx(ref[key], rel=1e-8), (key, p)
    # p_gt changes the answer: the rows are really evaluated at their own p_gt
    assert np.ptp(tr["st_c12"]) > 0.1


def test_tracer_rows_over_x_f23_and_other_models():
    x_rows = np.array([CASE.x0_23 * 1.5, CASE.x_excess_23, 3 * CASE.x_excess_23])
    tr = trace_critical_stokes(CASE, "current", p_gt=5.5e8, x_f23=x_rows, rtol=1e-8)
    for i, x in enumerate(x_rows):
        ref = critical_stokes(CASE, "current", 5.5e8, x_f23=float(x), st_limits=(1e-2, 1e3))
        _agree(tr["st_c12"][i], ref["st_c12"])
        _agree(tr["st_c23"][i], ref["st_c23"])
    hk = LIB.case("hmu_cs_tk")
    tr = trace_critical_stokes(hk, "drg2002", p_gt=5.5e8, rtol=1e-8)
    ref = critical_stokes(hk, "drg2002", 5.5e8, st_limits=(1e-2, 1e3))
    for key in ("st_c12", "st_c23"):
        _agree(tr[key][0], ref[key])


def test_tracer_edges_of_the_range_match_critical_stokes():
    # Range entirely below St_c, or starting above it: NaN (undecided), never an end of the range.
    for rng in ((1e-2, 1e-1), (50.0, 100.0)):
        tr = trace_critical_stokes(CASE, "current", p_gt=[5.5e8, 4e8], st_range=rng, n_grid=50, rtol=1e-8)
        for i, p in enumerate((5.5e8, 4e8)):
            ref = critical_stokes(CASE, "current", p, st_range=rng, n_grid=50, st_limits=rng)
            for key in ("st_c12", "st_c23"):
                _agree(tr[key][i], ref[key])
    assert np.isnan(trace_critical_stokes(CASE, p_gt=5.5e8, st_range=(1e-2, 1e-1), n_grid=20)["st_c12"][0])


def test_map_agrees_with_scalar_collide_calls():
    st = np.geomspace(0.5, 60.0, 17)
    pg = np.geomspace(1.2e8, 1.5e9, 11)
    rm = regime_map(CASE, "current", st, pg, workers=1, chunk=37)  # odd chunk: chunk borders inside rows
    assert rm.outcome.shape == (17, 11)
    v = velocity_for_stokes(CASE, st)
    for j, p in enumerate(pg):
        for i in range(st.size):
            r = cradle.collide(CASE, "current", [v[i]], p_gt=float(p))
            assert rm.outcome[i, j] == r.outcome[0]
            assert rm.e_w12[i, j] == pytest.approx(r.e_w12[0], rel=1e-12, abs=1e-15)
            assert rm.e_w23[i, j] == pytest.approx(r.e_w23[0], rel=1e-12, abs=1e-15)
    # the map is not trivially one outcome: FA at low St, FS at high St
    assert rm.outcome[0, 0] == 0 and rm.outcome[-1, -1] == 3
    assert not rm.capped.any() and not rm.solver_status.any()


def test_map_on_two_threads_equals_map_on_one():
    import numba

    st = np.geomspace(0.3, 80.0, 40)
    pg = np.geomspace(1e8, 1e9, 30)
    a = regime_map(CASE, "current", st, pg, workers=1)
    b = regime_map(CASE, "current", st, pg, workers=2, chunk=600)  # chunks large enough to run in parallel
    assert a.workers == 1 and b.workers == min(2, numba.config.NUMBA_NUM_THREADS)
    np.testing.assert_array_equal(a.outcome, b.outcome)
    np.testing.assert_array_equal(a.e_w12, b.e_w12)
    np.testing.assert_array_equal(a.e_w23, b.e_w23)


@pytest.mark.parametrize("model", ["current", "drg2002"])
def test_every_chunking_gives_the_same_map_as_one_series_call(model):
    """Chunks of any size (inside a row, across rows, whole rows, the whole grid), on one thread or
    two, give the arrays of one series call over every point in (St, p_gt) order, bit for bit
    (drg2002: no glass transition, one set of thresholds for every column)."""
    from cradle.physics.models import build_pairs, get_model
    from cradle.solvers.series import series

    st = np.geomspace(0.5, 60.0, 17)
    pg = np.geomspace(1.2e8, 1.5e9, 11)
    p12, p23 = build_pairs(CASE, get_model(model))
    r = series(
        p12,
        p23,
        get_model(model),
        np.repeat(st * p12.stokes_velocity, pg.size),
        p_gt=np.tile(pg, st.size),
        masses=CASE.particle_masses,
    )
    assert np.unique(r.outcome).size > 1  # the grid crosses outcomes
    fields = ("outcome", "e_w12", "e_w23", "n_collisions", "capped", "solver_status")
    for chunk in (1, 5, 16, 17, 40, 187):
        for workers in (1, 2):
            rm = regime_map(CASE, model, st, pg, chunk=chunk, workers=workers)
            for f in fields:
                got = getattr(rm, f)
                assert got.shape == (17, 11) and got.flags.c_contiguous, (f, chunk)
                np.testing.assert_array_equal(got, getattr(r, f).reshape(17, 11), err_msg=f"{f} chunk={chunk}")
                assert got.dtype == (np.int32 if f == "n_collisions" else getattr(r, f).dtype), f


def test_map_dataset_round_trip(tmp_path):
    import xarray as xr

    rm = regime_map(CASE, "current", np.geomspace(1, 20, 5), np.geomspace(2e8, 8e8, 4), workers=1)
    ds = regime_map_dataset(rm, study="test")
    assert ds.outcome.dtype == np.int8
    assert ds.outcome.attrs["flag_meanings"] == "FA NC RNC FS"
    assert ds.p_gt.attrs["units"] == "Pa" and ds.stokes.attrs["units"] == "1"
    path = tmp_path / "map.nc"
    ds.to_netcdf(path, engine="netcdf4")
    back = xr.open_dataset(path)
    np.testing.assert_array_equal(back.outcome.values, rm.outcome)
    back.close()


def test_bad_grids_are_rejected_before_work():
    with pytest.raises(cradle.CradleInputError, match="stokes"):
        regime_map(CASE, stokes=[1.0, -2.0], p_gt=[5e8])
    with pytest.raises(cradle.CradleInputError, match="p_gt"):
        regime_map(CASE, stokes=[1.0], p_gt=[P_ATM / 2])
    with pytest.raises(cradle.CradleInputError, match="p_gt"):
        trace_critical_stokes(CASE, p_gt=[5e8, 10.0])
    with pytest.raises(cradle.CradleInputError, match="st_range"):
        trace_critical_stokes(CASE, st_range=(10.0, 1.0))
    with pytest.raises(cradle.CradleInputError, match="model"):
        regime_map(CASE, "kd2006", [1.0], [5e8])


def test_regime_study_from_config_and_figure():
    from cradle.analysis.regime import regime_study
    from cradle.config.regime import regime_studies_from_config
    from cradle.plot.regime import plot_regime_map

    cfg = {
        "m": {
            "case": "lmu_cs_tn",
            "model": "current",
            "stokes": {"st_range": [1, 30], "count": 30},
            "p_gt_Pa": {"min": 1e8, "max": 1e9, "count": 20},
            "trace_rows": 5,
        }
    }
    entry = regime_studies_from_config(cfg, LIB)["m"]
    rm, tr, parts = regime_study(entry, LIB, study="m")
    ds = dataset_from_parts(parts)
    assert ds.outcome.shape == (30, 20) and ds.st_c12.shape == (5,)
    # the traced boundary separates the map's own outcomes: below St_c,2-3 pair 2-3 is agglomerated
    for p in tr["p_gt"]:
        j = int(np.argmin(abs(rm.p_gt - p)))
        ref = trace_critical_stokes(CASE, p_gt=rm.p_gt[j], rtol=1e-8)["st_c23"][0]
        below = rm.stokes < ref
        assert np.all(np.isin(rm.outcome[below, j], (0, 2)))
    fig = plot_regime_map(rm, tr)
    assert "p_gt" in fig.axes[0].get_ylabel() and "St" in fig.axes[0].get_xlabel()
    for bad, key in (
        ({"case": "nope"}, "case"),
        ({"trace_rows": 1}, "trace_rows"),
        ({"stokes": {"st_range": [5, 1], "count": 3}}, "stokes"),
        ({"p_gt_Pa": {"min": 10, "max": 1e9, "count": 3}}, "p_gt"),
        ({"colour": 1}, "colour"),
    ):
        with pytest.raises(cradle.CradleInputError, match=key):
            regime_studies_from_config({"m": {**cfg["m"], **bad}}, LIB)
