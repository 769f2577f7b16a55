"""Every number right, flagged or undecided: critical St outside the searched range, ODE
marginal decisions in study datasets, capped lanes in Table 2 match columns."""

import math

import numpy as np
import pytest

import cradle
from cradle.analysis.transitions import critical_stokes, pair_agglomerated, series_evaluator
from cradle.config.study import load_studies
from cradle.io.datasets import merge_parts
from cradle.report.table2 import rows_from_csv, table_rows, to_csv, to_markdown
from cradle.runner.study import run_part
from cradle.solvers.series import stokes_number

LIB = cradle.load_library()
HK = LIB.case("hmu_cs_tk")


def _study_dataset(study_cfg, name="s"):
    studies = load_studies({"studies": {name: study_cfg}})
    st = studies[name]
    parts = [run_part(st.job_spec(*job))[0] for job in st.jobs()]
    return merge_parts(parts, st.spec())


def test_critical_stokes_below_the_range_is_found_by_extending_the_search():
    # St_c,1-2 of hmu_cs_tk at p_gt just above atmospheric lies far below the default range.
    crit = critical_stokes(HK, "current", 101326.0)
    st = crit["st_c12"]
    assert crit["searched12"] == "bracketed"
    assert st < 1e-2  # the old answer was the range's lower end, 0.01
    ev = series_evaluator(HK, "current", 101326.0)
    # an independent check of the definition: pair 1-2 agglomerated just below, separated at St_c
    assert pair_agglomerated(ev(np.array([st * (1 - 1e-6)])), "12")[0]
    assert not pair_agglomerated(ev(np.array([st])), "12")[0]
    # and the same value from a range that contains it
    ref = critical_stokes(HK, "current", 101326.0, st_range=(st / 10, st * 10))["st_c12"]
    assert ref == pytest.approx(st, rel=1e-8)


def test_critical_stokes_never_reports_an_end_of_the_range():
    full = critical_stokes(HK, "current", 5.5e8)
    for rng in ((7.366, 18.415), (1e-2, 1.0), (50.0, 100.0)):
        crit = critical_stokes(HK, "current", 5.5e8, st_range=rng, n_grid=40)
        for pair in ("12", "23"):
            assert crit[f"st_c{pair}"] == pytest.approx(full[f"st_c{pair}"], rel=1e-8)
            assert crit[f"st_c{pair}"] not in rng


def test_critical_stokes_outside_the_limits_is_undecided_with_the_bound():
    crit = critical_stokes(HK, "current", 101326.0, st_range=(1.0, 10.0), st_limits=(1e-3, 1e4))
    assert math.isnan(crit["st_c12"]) and crit["searched12"] == "below"
    crit = critical_stokes(HK, "current", 5.5e8, st_range=(1e-3, 1e-2), st_limits=(1e-3, 1.0))
    assert math.isnan(crit["st_c12"]) and crit["searched12"] == "above"
    assert math.isnan(crit["st_c23"]) and crit["searched23"] == "above"


def test_table2_below_the_study_grid_gives_the_true_critical_stokes():
    # Velocity grid 2-5 m/s: both pairs of both cases are already separated at its first point.
    ds = _study_dataset(
        {
            "cases": ["hmu_cs_tk", "lmu_cs_tn"],
            "models": ["current"],
            "velocity_m_s": {"min": 2.0, "max": 5.0, "count": 12},
            "table": True,
        }
    )
    rows = {r["case"]: r for r in table_rows(ds)}
    for name, r in rows.items():
        case = LIB.case(name)
        ref = critical_stokes(case, "current", 5.5e8)  # default range brackets both
        st0 = float(stokes_number(case, np.array([2.0]))[0])
        for pair in ("12", "23"):
            assert r[f"st_c{pair}"] == pytest.approx(ref[f"st_c{pair}"], rel=1e-8)
            assert r[f"st_c{pair}"] < st0
        assert "below the study's St grid" in r["notes"]
        assert r["v_c12"] < 2.0


def test_table2_outside_the_limits_is_undecided():
    ds = _study_dataset(
        {
            "cases": ["hmu_cs_tk"],
            "models": ["current"],
            "velocity_m_s": {"min": 2.0, "max": 5.0, "count": 6},
            "table": True,
        }
    )
    (row,) = table_rows(ds, st_limits=(5.5, 6.0))  # St_c,1-2 = 4.99 lies below 5.5
    assert math.isnan(row["st_c12"]) and math.isnan(row["v_c12"])
    assert "below the searched range" in row["notes"] and "undecided" in row["notes"]
    back = rows_from_csv(to_csv([row]))[0]  # NaN is an empty cell, read back as NaN
    assert math.isnan(back["st_c12"]) and back["notes"] == row["notes"]
    assert "below the searched range" in to_markdown([row])


@pytest.fixture(scope="module")
def ode_dataset():
    return _study_dataset(
        {
            "cases": ["hmu_cs_tk", "lmu_cs_tn"],
            "models": ["current"],
            "solver": "ode",
            "ode": {"method": "LSODA", "rtol": 1.0e-3},
            "velocity_m_s": {"min": 0.2, "max": 3.0, "count": 150, "spacing": "linear"},
            "table": True,
        }
    )


def test_ode_marginal_decisions_reach_the_dataset(ode_dataset):
    ds = ode_dataset
    # the API's own marginal flags, lane by lane, computed independently of the study code
    for ci, name in enumerate(ds["case"].values):
        res = cradle.collide(
            LIB.case(str(name)),
            "current",
            ds["velocity"].values,
            solver="ode",
            options=cradle.ODEOptions(method="LSODA", rtol=1e-3),
        )
        assert np.array_equal(ds["marginal"].values[ci, 0, 0] != 0, np.asarray(res.marginal))
    assert int(ds["marginal"].sum()) > 0
    assert np.all(ds["flagged"].values[ds["marginal"].values != 0] == 1)
    assert ds["marginal"].attrs["flag_meanings"] == "false true"
    ref = _study_dataset(
        {
            "cases": ["hmu_cs_tk"],
            "models": ["current"],
            "velocity_m_s": {"min": 0.2, "max": 3.0, "count": 150, "spacing": "linear"},
        }
    )
    assert int(ref["marginal"].sum()) == 0  # the closed form has no marginal decisions
    # hmu_cs_tk near 1.37 m/s: LSODA gets the outcome wrong and the lane is flagged
    wrong = ds["outcome"].values[0] != ref["outcome"].values[0]
    assert wrong.sum() >= 1 and np.all(ds["flagged"].values[0][wrong] == 1)


def test_marginal_lanes_reach_the_job_log_and_the_table(ode_dataset):
    studies = load_studies(
        {
            "studies": {
                "s": {
                    "cases": ["hmu_cs_tk"],
                    "models": ["current"],
                    "solver": "ode",
                    "ode": {"method": "LSODA", "rtol": 1.0e-3},
                    "velocity_m_s": {"min": 0.2, "max": 3.0, "count": 150, "spacing": "linear"},
                }
            }
        }
    )
    _, log = run_part(studies["s"].job_spec("hmu_cs_tk", 0, 0))
    text = "\n".join(log)
    assert "marginal" in text and "MARGINAL" in text
    rows = table_rows(ode_dataset)
    for r in rows:
        assert r["flagged"] > 0 and "marginal" in r["notes"]
        assert (
            r["matches_experiment_order"] is None
            and r["matches_experiment_in_range"] is None
            and r["matches_paper"] is None
        )


def test_capped_lanes_make_the_match_columns_undecided():
    cfg = {
        "cases": ["lmu_cs_tn"],
        "models": ["current"],
        "velocity_m_s": {"min": 0.3, "max": 3.0, "count": 40},
        "table": True,
    }
    capped = _study_dataset({**cfg, "max_collisions": 2})
    free = _study_dataset(cfg)
    assert int(capped["capped"].sum()) > 0 and int(free["capped"].sum()) == 0
    (rc,) = table_rows(capped)
    (rf,) = table_rows(free)
    assert (
        rc["matches_experiment_order"] is None
        and rc["matches_experiment_in_range"] is None
        and rc["matches_paper"] is None
    )
    assert isinstance(rf["matches_paper"], bool)
    assert "capped" in rc["notes"]
    # undecided survives CSV and shows in Markdown
    back = rows_from_csv(to_csv([rc]))[0]
    assert back["matches_experiment_order"] is None
    assert "undecided" in to_markdown([rc])
    # St_c with the study's cap: the capped series is what was evaluated
    ref = critical_stokes(
        LIB.case("lmu_cs_tn"),
        "current",
        5.5e8,
        st_range=(float(capped["stokes"][0, 0]), float(capped["stokes"][0, -1])),
        max_collisions=2,
    )
    assert rc["st_c12"] == ref["st_c12"] and rc["st_c23"] == ref["st_c23"]
