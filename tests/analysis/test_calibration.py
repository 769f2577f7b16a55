"""Calibration study: the matching region against direct and independent evaluation."""

from __future__ import annotations

import itertools
import math

import independent_model as im
import numpy as np
import pytest
from markdown_support import markdown_tables

import cradle
from cradle.analysis.calibration import OUTSIDE_BOX, calibration_study, direct_sequence, p_gt_intervals
from cradle.analysis.uncertainty import perturbed_case
from cradle.config.calibration import settings_from_config
from cradle.io.calibration import calibration_dataset
from cradle.io.datasets import open_dataset, write_dataset
from cradle.plot.calibration import plot_calibration
from cradle.report.calibration import calibration_markdown

LIB = cradle.load_library()
RAW = im.load()
#: a coarse plane keeps the module fast; the method is the default run's
SMALL = {"p_gt_Pa": {"count": 21}, "x0_23_um": {"step": 2.0}}


@pytest.fixture(scope="module")
def ds():
    return calibration_dataset(calibration_study(settings_from_config(SMALL, LIB)))


def _labels(ds):
    var = ds["sequence_in_range"]
    meaning = dict(zip((int(v) for v in var.attrs["flag_values"]), var.attrs["flag_meanings"].split()))
    return {k: tuple(v.split("-")) for k, v in meaning.items()}


def _interior(mask: np.ndarray) -> np.ndarray:
    """Points whose four grid neighbours (where they exist) share their value."""
    m = mask.astype(int)
    ok = np.ones_like(mask, bool)
    ok[1:, :] &= m[1:, :] == m[:-1, :]
    ok[:-1, :] &= m[:-1, :] == m[1:, :]
    ok[:, 1:] &= m[:, 1:] == m[:, :-1]
    ok[:, :-1] &= m[:, :-1] == m[:, 1:]
    return ok


def _pick(idx: np.ndarray, n: int) -> np.ndarray:
    if len(idx) <= n:
        return idx
    return idx[np.linspace(0, len(idx) - 1, n).round().astype(int)]


def test_interior_matching_points_reproduce_the_observed_sequence_directly(ds):
    checked = 0
    for case in ds.case.values:
        d = ds.sel(case=case)
        m = d["matches"].values.astype(bool)
        for xi, pi in _pick(np.argwhere(m & _interior(m)), 3):
            seq = direct_sequence(LIB.case(str(case)), "current", float(d.p_gt[pi]), float(d.x0_23[xi]))
            assert seq == tuple(LIB.case(str(case)).experimental_outcomes), (str(case), xi, pi)
            checked += 1
    assert checked >= 6  # at least two cases have interior matching points


def test_interior_non_matching_points_give_their_recorded_sequence_directly(ds):
    labels = _labels(ds)
    for case in ds.case.values:
        d = ds.sel(case=case)
        m = d["matches"].values.astype(bool)
        code = d["sequence_in_range"].values
        inside = code != OUTSIDE_BOX
        for xi, pi in _pick(np.argwhere(~m & inside & _interior(code)), 2):
            seq = direct_sequence(LIB.case(str(case)), "current", float(d.p_gt[pi]), float(d.x0_23[xi]))
            assert seq == labels[int(code[xi, pi])]
            assert seq != tuple(LIB.case(str(case)).experimental_outcomes)


def test_cases_without_a_match_have_none_between_the_grid_points(ds):
    """Off-grid points of the cases whose region is empty do not match either."""
    rng = np.random.default_rng(7)
    empty = [str(c) for c in ds.case.values if int(ds.sel(case=c).matched_points) == 0]
    assert empty
    for case in empty:
        d = ds.sel(case=case)
        for _ in range(4):
            p = float(np.exp(rng.uniform(math.log(1e8), math.log(1e9))))
            x = float(rng.uniform(float(d.x0_23_lower), float(d.x0_23_upper)))
            assert direct_sequence(LIB.case(case), "current", p, x, n_speeds=1500) != ("FA", "RNC", "FS")


def test_the_independent_model_confirms_a_matching_point(ds):
    """At a matching point, tests/independent_model.py gives each window's outcome in its middle."""
    d = ds.sel(case="lmu_cs_tn")
    m = d["matches"].values.astype(bool)
    xi, pi = np.argwhere(m & _interior(m))[0]
    p_gt, x0 = float(d.p_gt[pi]), float(d.x0_23[xi])
    case = LIB.case("lmu_cs_tn")
    pc = perturbed_case(case, {"x0_23_um": x0})
    v = np.geomspace(*case.velocity_range, 3000)
    names = np.array(cradle.collide(pc, "current", v, p_gt=p_gt).outcome_names)
    change = np.flatnonzero(names[1:] != names[:-1])
    bounds = np.concatenate([[0], change + 1, [v.size]])
    assert [names[a] for a in bounds[:-1]] == ["FA", "RNC", "FS"]
    for a, b in itertools.pairwise(bounds):
        mid = math.sqrt(v[a] * v[b - 1])
        assert im.series(RAW, "lmu_cs_tn", mid, p_gt, x0_23=x0).outcome == names[a]


def test_match_uses_the_sequence_inside_the_experimental_range(ds):
    """hµ_cs_tk at the paper's inputs: FA, RNC, FS over all speeds (the paper's prediction), only FA
    inside 0.22-0.65 m/s, so it does not match."""
    case = LIB.case("hmu_cs_tk")
    full = cradle.collide(case, "current", np.geomspace(0.05, 5, 3000), p_gt=5.5e8).outcome_names
    assert [n for i, n in enumerate(full) if i == 0 or full[i - 1] != n] == ["FA", "RNC", "FS"]
    d = ds.sel(case="hmu_cs_tk")
    pi = int(np.argmin(np.abs(d.p_gt.values - 5.5e8)))
    xi = int(np.argmin(np.abs(d.x0_23.values - case.x0_23)))
    assert _labels(ds)[int(d.sequence_in_range.values[xi, pi])] == ("FA",)
    assert int(d.matches.values[xi, pi]) == 0 and int(d.matches_at_nominal_inputs) == 0


def test_answers_follow_from_the_match_array(ds):
    m = ds["matches"].values.astype(bool)  # (case, x0_23, p_gt)
    p = ds["p_gt"].values
    some = m.any(axis=1)  # (case, p_gt)
    assert np.array_equal(ds["all_cases_match"].values.astype(bool), some.all(axis=0))
    assert ds.attrs["one_p_gt_for_all_cases"] == ("yes" if some.all(axis=0).any() else "no")
    for ci, case in enumerate(ds.case.values):
        d = ds.sel(case=case)
        assert int(d.matched_points) == int(m[ci].sum())
        if some[ci].any():
            assert float(d.p_gt_match_lower) == p[some[ci]].min()
            assert float(d.p_gt_match_upper) == p[some[ci]].max()
        else:
            assert math.isnan(float(d.p_gt_match_lower)) and str(d.p_gt_match_intervals.values) == "none"
        lo, hi = ds.attrs["reported_p_gt_lower_Pa"], ds.attrs["reported_p_gt_upper_Pa"]
        assert int(d.matches_in_reported_range) == int(some[ci][(p >= lo) & (p <= hi)].any())


def test_axes_hold_the_bounds_the_nominal_values_and_the_reported_range(ds):
    x = ds["x0_23"].values
    p = ds["p_gt"].values
    for case in ds.case.values:
        d = ds.sel(case=case)
        for v in (float(d.x0_23_lower), float(d.x0_23_nominal), float(d.x0_23_upper)):
            assert np.isclose(x, v, rtol=1e-9, atol=0).any()
        c = LIB.case(str(case))
        assert float(d.x0_23_lower) == pytest.approx(c.material.roughness * (1 + 1e-6), rel=1e-9)
        assert float(d.x0_23_upper) == pytest.approx(c.x0_23 + 10e-6, rel=1e-9)
        inside = (x >= float(d.x0_23_lower) * (1 - 1e-9)) & (x <= float(d.x0_23_upper) * (1 + 1e-9))
        assert np.array_equal(d["in_box"].values.astype(bool), inside)
        assert np.all(d["sequence_in_range"].values[~inside] == OUTSIDE_BOX)
        assert np.all(d["matches"].values[~inside] == 0)
        assert np.all(d["sequence_in_range"].values[inside] >= 0)
    for v in (1e8, 4e8, 5.5e8, 7e8, 1e9):
        assert np.isclose(p, v, rtol=1e-12).any()


def test_dataset_is_cf_labelled_and_round_trips(ds, tmp_path):
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert var.attrs.get("long_name"), name
        if var.dtype.kind in "fiu":
            assert "units" in var.attrs, name
    assert ds.attrs["Conventions"].startswith("CF-")
    path = write_dataset(ds, tmp_path / "calibration.nc")
    back = open_dataset(path)
    assert np.array_equal(back["matches"].values, ds["matches"].values)
    assert back["p_gt"].attrs["units"] == "Pa" and back["x0_23"].attrs["units"] == "m"
    assert back.attrs["one_p_gt_for_all_cases"] == ds.attrs["one_p_gt_for_all_cases"]


def test_markdown_names_every_case_and_the_answer(ds):
    text = calibration_markdown(ds)
    (table,) = markdown_tables(text)
    assert [r["case"] for r in table] == [str(label) for label in ds.case_label.values]
    assert f"**{ds.attrs['one_p_gt_for_all_cases'].capitalize()}.**" in text
    assert ds.attrs["p_gt_common_to_matching_cases"] in text
    assert "## What the study shows, and what it does not" in text and "It does not show which p_gt" in text


def test_scope_text_places_the_common_rows_on_the_plane(ds):
    """The rows common to the matching cases, counted here from the matches array directly, and
    whether they include the plane's first row (its lower edge)."""
    from cradle.report.calibration import common_rows_at_edge, scope_text

    m = ds["matches"].values.astype(bool)  # case, x0_23, p_gt
    matching = [i for i in range(m.shape[0]) if m[i].any()]
    common = [k for k in range(m.shape[2]) if matching and all(m[i, :, k].any() for i in matching)]
    rows, where = common_rows_at_edge(ds)
    assert rows == [float(ds["p_gt"].values[k]) for k in common]
    if not common:
        assert where == "none"
    else:
        assert (where == "lower edge") == (common[0] == 0)
    text = scope_text(ds)
    assert f"in {len(matching)} of {ds.case.size} cases a match exists" in text
    # a synthetic plane whose only common row is the first: said to lie at the lower edge
    fake = ds.copy(deep=True)
    mm = np.zeros_like(fake["matches"].values)
    mm[:, 0, 0] = 1
    mm[0, 0, 1] = 1
    fake["matches"].values[...] = mm
    fake.attrs["cases_with_a_match"] = " ".join(str(c) for c in fake.case.values)
    assert common_rows_at_edge(fake) == ([float(fake["p_gt"].values[0])], "lower edge")
    assert "at the plane's lower edge" in scope_text(fake) and "no lower bound" in scope_text(fake)


def test_figure_has_one_labelled_panel_per_case(ds):
    fig = plot_calibration(ds)
    axes = [a for a in fig.axes if a.get_visible()]
    assert len(axes) == ds.case.size
    assert all("[Pa]" in a.get_xlabel() for a in axes[-4:])
    assert all("[µm]" in a.get_ylabel() for a in axes[::4])
    for a, label in zip(axes, ds.case_label.values):
        assert str(label) in a.get_title()
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_p_gt_intervals_are_the_runs_of_true_rows():
    p = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    assert p_gt_intervals(p, [False, True, True, False, True, False]) == [(2.0, 3.0), (5.0, 5.0)]
    assert p_gt_intervals(p, [False] * 6) == []
    assert p_gt_intervals(p, [True] * 6) == [(1.0, 6.0)]


@pytest.mark.parametrize(
    "entry, key",
    [
        ({"bogus": 1}, "calibration.bogus"),
        ({"p_gt_Pa": {"lower": 5e8, "upper": 2e8}}, "calibration.p_gt_Pa"),
        ({"p_gt_Pa": {"lower": 5e4}}, "calibration.p_gt_Pa.lower"),
        ({"p_gt_Pa": {"count": 1}}, "calibration.p_gt_Pa.count"),
        ({"x0_23_um": {"step": 0}}, "calibration.x0_23_um.step"),
        ({"x0_23_um": {"minus": 3}}, "calibration.x0_23_um.minus"),
        ({"cases": ["tb_hmu_ss"]}, "calibration.cases"),
        ({"cases": ["no_such_case"]}, "case"),
        ({"model": "kd2006"}, "calibration.model"),
        ({"model": "simultaneous"}, "calibration.model"),
        ({"rtol": 0.5}, "calibration.rtol"),
    ],
)
def test_bad_settings_name_the_key(entry, key):
    with pytest.raises(cradle.CradleInputError) as err:
        settings_from_config(entry, LIB)
    assert err.value.key == key
