"""The chain studies: config validation, CF datasets with a contact dimension, tables and verdicts."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import cradle
from cradle.config import validate
from cradle.config.chains import check_config
from cradle.errors import CradleInputError
from cradle.io.chains import chain_study_dataset
from cradle.io.datasets import open_dataset, write_dataset
from cradle.physics.chain import cradle_chain
from cradle.report.chains import beyond_the_paper, cradle_table_markdown, last_ball_verdict, striker_table_markdown

ROOT = Path(__file__).resolve().parents[2]
LIB = cradle.load_library()
SMALL = {
    "n_grid": 40,
    "rtol": 1e-6,
    "st_range": [0.5, 100.0],
    "cradle": {"n_bodies": [2, 3, 4]},
    "striker": {"radius_ratios": [0.5, 1.0, 2.0]},
}


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    cfg = check_config(SMALL, LIB)
    out = tmp_path_factory.mktemp("chains")
    return {w: write_dataset(chain_study_dataset(w, cfg, LIB), out / f"{w}.nc") for w in ("cradle", "wall", "striker")}


def test_config_defaults_and_errors():
    cfg = check_config({}, LIB)
    assert cfg.cradle.n_bodies == (2, 3, 4, 5, 6, 7, 8) and cfg.wall.case == "wall_tb_hmu_ss"
    for section, match in [
        ({"model": "kd2006"}, "at most 1 contact"),
        ({"cradle": {"n_bodies": [1, 3]}}, r"n_bodies\[0\]"),
        ({"cradle": {"case": "tb_hmu_ss"}}, "three_body case is needed"),
        ({"wall": {"case": "hmu_cs_tk"}}, "chain case is needed"),
        ({"striker": {"radius_ratios": [0.5, -1]}}, "must be positive"),
        ({"st_range": [10, 1]}, "upper must exceed lower"),
        ({"cradle": {"n_body": [3]}}, "unknown key"),
        ({"simultaneous": {"model": "kd2006"}}, "does not run on chains of 8 bodies"),
        ({"simultaneous": {"n_bodies": [2, 10]}}, r"simultaneous.n_bodies\[1\]"),
        ({"colour": 1}, "unknown key"),
    ]:
        with pytest.raises(CradleInputError, match=match) as info:
            check_config(section, LIB)
        assert info.value.key.startswith("chains")


def test_workflow_config_validates_with_the_chains_section():
    import yaml

    cfg = validate(yaml.safe_load((ROOT / "config/config.yaml").read_text()), base_dir=ROOT)
    assert cfg.chains is not None and cfg.chains.cradle.case == "hmu_cs_tk"


def test_datasets_pass_the_cf_checker(datasets):
    pytest.importorskip("compliance_checker")
    sys.path.insert(0, str(ROOT / "tools"))
    from cf_check import check

    for path in datasets.values():
        verdict = check(path)
        assert verdict["exceptions"] == {} and verdict["failed"]["high"] == [], (path, verdict["failed"])


def test_cradle_dataset_has_a_contact_dimension_and_the_chain_results(datasets):
    ds = open_dataset(datasets["cradle"])
    assert ds.sizes["contact"] == 3 and list(ds["n_bodies"].values) == [2, 3, 4]
    # absent contacts are marked, not zero
    assert np.isnan(ds["st_c"].sel(n_bodies=2).values[1:]).all()
    assert (ds["agglomerated"].sel(n_bodies=3).values[:, 2] == -1).all()
    assert ds["x0"].values[0] == pytest.approx(412e-6) and ds["x_excess"].values[1] == pytest.approx(1534e-6)
    # N = 3 is the three-body case: its St_c are the case's
    crit = cradle.analysis.transitions.critical_stokes(
        LIB.case("hmu_cs_tk"), rtol=1e-6, n_grid=40, st_range=(0.5, 100.0)
    )
    np.testing.assert_allclose(ds["st_c"].sel(n_bodies=3).values[:2], [crit["st_c12"], crit["st_c23"]], rtol=1e-5)
    assert str(ds["sequence"].sel(n_bodies=3).item()) == "123, 1|23, 1|2|3"
    # the stored partition bits are those of a direct run
    chain = cradle_chain(LIB.case("hmu_cs_tk"), 4)
    r = cradle.collide(chain, "current", ds["stokes"].values * chain.stokes_velocity(0))
    np.testing.assert_array_equal(ds["partition"].sel(n_bodies=4).values, r.outcome)
    assert ds["valid"].values.all()


def test_last_ball_verdict_follows_the_data(datasets):
    ds = open_dataset(datasets["cradle"])
    assert [last_ball_verdict(ds, i)[0] for i in range(3)] == [True, True, True]
    # a chain whose last ball stays below its St_c is a "no"
    broken = ds.copy(deep=True)
    broken["last_ball_leaves"].values[2, -1] = 0
    assert last_ball_verdict(broken, 2)[0] is False
    assert "does not always leave" in beyond_the_paper(broken, None, None)
    assert "| 4 " in cradle_table_markdown(ds)


def test_wall_and_striker_verdicts(datasets):
    wall = open_dataset(datasets["wall"])
    st = dict(zip(wall["wall"].values.tolist(), wall["st_c"].values))
    text = beyond_the_paper(None, wall, None)
    assert ("lower on the wall" in text) == (st[1] < st[0])
    striker = open_dataset(datasets["striker"])
    three = open_dataset(datasets["cradle"])["st_c"].sel(n_bodies=3).values[:2]
    np.testing.assert_allclose(striker["st_c"].sel(radius_ratio=1.0).values, three, rtol=1e-12)
    assert "0.5" in striker_table_markdown(striker)
    assert beyond_the_paper(None, None, None).startswith("Not decided")


def test_simultaneous_study_beside_the_series_one(datasets):
    """The cradle chains under the simultaneous model: one contact is the two-body problem of
    both models (the same St_c to the search tolerance); N = 3 is the three-body simultaneous model."""
    cfg = check_config({**SMALL, "simultaneous": {"n_bodies": [2, 3]}}, LIB)
    ds = chain_study_dataset("simultaneous", cfg, LIB)
    series = open_dataset(datasets["cradle"])
    assert ds.attrs["solver"] == "simultaneous" and ds.sizes["contact"] == 2
    np.testing.assert_allclose(
        ds["st_c"].sel(n_bodies=2).values[0], series["st_c"].sel(n_bodies=2).values[0], rtol=1e-4
    )
    r3 = cradle.collide(
        LIB.case("hmu_cs_tk"),
        "simultaneous",
        ds["stokes"].values * cradle_chain(LIB.case("hmu_cs_tk"), 3).stokes_velocity(0),
    )
    bits = (r3.outcome == 0) * 3 + (r3.outcome == 1) * 1 + (r3.outcome == 2) * 2  # FA, NC (1-2), RNC (2-3)
    np.testing.assert_array_equal(ds["partition"].sel(n_bodies=3).values, bits)
    assert ds["valid"].values.all()


def test_second_model_paragraph_follows_its_data(datasets):
    ds = open_dataset(datasets["cradle"]).copy(deep=True)
    ds.attrs["model"] = "simultaneous"
    text = beyond_the_paper(None, None, None, ds)
    assert text.startswith("**The same chains under the simultaneous model**")
    assert "lower striker speed than the striker" not in text  # the series striker leaves first
    ds["st_c_chain"].values[2, 2] = 0.5 * ds["st_c_chain"].values[2, 0]  # N = 4: last before striker
    assert "for N = 4" in beyond_the_paper(None, None, None, ds)


def test_models_figure_draws_both_models(datasets):
    from cradle.plot.chains import fig_models_st_c

    series = open_dataset(datasets["cradle"])
    other = series.copy(deep=True)
    other.attrs["model"] = "simultaneous"
    ax = fig_models_st_c(series, other).axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_label().startswith(("contact", "last"))]
    assert len(lines) == 4 and "simultaneous" in ax.get_title()
    np.testing.assert_allclose(lines[0].get_ydata(), series["st_c_chain"].values[:, 0])


def test_tables_mark_exactly_the_real_flagged_st_c(datasets):
    """On the real (small) studies, a St_c cell carries a footnote mark exactly where the dataset
    flags the lane at that St_c outside the models' validity."""
    for name, table, cols in (("striker", striker_table_markdown, (0, 1)), ("cradle", cradle_table_markdown, (0,))):
        ds = open_dataset(datasets[name])
        md = table(ds)
        rows = [[c.strip() for c in ln.strip("|").split("|")] for ln in md.splitlines()[2:] if ln.startswith("|")]
        bits = ds["st_c_outside_validity"].values
        for i, row in enumerate(rows):
            for c in cols:
                marked = row[1 + c].endswith(("†", "‡", "§", "¶", "‖"))
                assert marked == (bits[i, c] != 0 and np.isfinite(ds["st_c"].values[i, c])), (name, i, c, row)
        assert ("Outside the models' validity" in md) == bool(np.any(bits))
