"""The one bracketing/refinement implementation: step functions with known edges, and agreement of its users."""

import math

import numpy as np
import pytest

import cradle
from cradle.analysis.boundaries import two_body_critical_stokes
from cradle.analysis.regime import trace_critical_stokes
from cradle.analysis.transitions import (
    critical_stokes,
    first_departure,
    pair_critical_stokes,
    refine,
    trace_outcomes,
    trace_rows,
    transitions,
)
from cradle.cf import cf_attrs, flag_attrs
from cradle.physics.lubrication import elastohydrodynamic_gap
from cradle.physics.models import build_two_body_pair, criteria_for, get_model
from cradle.physics.parameters import TwoBodyCase
from cradle.solvers.base import CRITERION_CODE
from cradle.solvers.registry import solve_pair

LIB = cradle.load_library()


def _steps(edges):
    """Outcome code = number of edges at or below St, per row (row r shifts the edges by factor 1 + r)."""
    edges = np.asarray(edges, float)

    def evaluate(st, rows):
        st, rows = np.asarray(st, float), np.asarray(rows)
        return np.searchsorted(edges, st / (1.0 + rows), side="right").astype(np.int8)

    return evaluate


@pytest.mark.parametrize("n_inner", [1, 4, 15])
def test_refine_converges_onto_the_first_change_above_lo(n_inner):
    ev = _steps([3.0, 3.0001])  # two changes in one bracket: the first is found
    lo, hi, code_hi = refine(ev, np.array([0]), [1.0], [10.0], np.array([2]), lambda c, b: c != 0, 1e-12, n_inner)
    assert lo[0] < 3.0 <= hi[0] and hi[0] / lo[0] - 1 <= 1e-12
    assert code_hi[0] == 1


def test_refine_reports_a_bracket_left_open():
    with pytest.raises(RuntimeError, match="did not reach"):
        refine(_steps([3.0]), np.array([0]), [1.0], [10.0], np.array([1]), lambda c, b: c != 0, 1e-12, maxiter=5)


def test_trace_rows_finds_every_change_on_every_row_and_transitions_is_its_one_row_form():
    edges = [2.0, 2.0005, 7.0]
    first, found = trace_rows(_steps(edges), 3, 0.5, 50.0, n_grid=8, rtol=1e-12)
    for r in range(3):
        assert first[r] == 0
        assert [(t.before, t.after) for t in found[r]] == [(0, 1), (1, 2), (2, 3)]
        for t, e in zip(found[r], edges):
            assert t.lower < e * (1 + r) <= t.upper * (1 + 1e-15)
    one = transitions(lambda st: _steps(edges)(st, np.zeros(np.size(st), int)), 0.5, 50.0, n_grid=8, rtol=1e-12)
    assert [(t.before, t.after) for t in one] == [(0, 1), (1, 2), (2, 3)]


def test_first_departure_nan_bottom_and_refined_values():
    ev = _steps([4.0])
    st = first_departure(ev, 2, [lambda c: c == 1, lambda c: c == 5], (1.0, 100.0), n_grid=20, rtol=1e-12)
    assert st[0, 0] == pytest.approx(4.0, rel=1e-12) and st[0, 1] == pytest.approx(8.0, rel=1e-12)
    assert np.all(np.isnan(st[1]))  # never holds
    bottom = first_departure(ev, 1, [lambda c: c == 0], (1.0, 100.0), n_grid=20, rtol=1e-12)
    assert bottom[0, 0] == 1.0  # holds at the bottom of the range already


@pytest.mark.parametrize("bad, key", [((10.0, 1.0), "st_range"), ((0.0, 1.0), "st_range")])
def test_bad_stokes_range_names_the_argument(bad, key):
    with pytest.raises(cradle.CradleInputError, match=key):
        trace_rows(_steps([2.0]), 1, *bad)


def test_the_critical_st_paths_agree():
    """critical_stokes, the traced sequence, the row tracer and the two-body routes: one definition."""
    case = LIB.case("hmu_cs_tk")
    ref = critical_stokes(case, "current", 5.5e8, st_range=(0.1, 100.0), n_grid=200, rtol=1e-10)
    tr = trace_critical_stokes(case, "current", [5.5e8], st_range=(0.1, 100.0), n_grid=200, rtol=1e-10)
    assert tr["st_c12"][0] == ref["st_c12"] and tr["st_c23"][0] == ref["st_c23"]  # same grid, same bisection
    from cradle.analysis.transitions import series_evaluator

    seq = trace_outcomes(series_evaluator(case, "current", 5.5e8), (0.1, 100.0), 200, 1e-10)
    for p in ("12", "23"):
        assert seq[f"st_c{p}"] == pytest.approx(ref[f"st_c{p}"], rel=1e-9)
    tb = TwoBodyCase("t", LIB.materials["chrome_steel_52100"], LIB.oils["silicone_5120cP"], 180e-6)
    model = get_model("ennis1991")
    pair = build_two_body_pair(tb, model)
    exact = (1 + 1 / tb.material.dry_restitution) * math.log(tb.x0 / tb.material.roughness)
    assert pair_critical_stokes(pair, criteria_for(pair, model), rtol=1e-12) == pytest.approx(exact, rel=1e-10)
    assert two_body_critical_stokes(tb, "ennis1991") == pytest.approx(exact, rel=1e-9)


def test_solvers_rebound_at_the_physics_layers_eq12_gap():
    """A pair that rebounds on x_r does so at lubrication.elastohydrodynamic_gap of its initial speed."""
    model = get_model("current")
    pair = build_two_body_pair(LIB.case("tb_hmu_ss"), model)
    crit = criteria_for(pair, model)
    v0 = np.linspace(0.665, 0.715, 12)  # where tb_hmu_ss rebounds on x_r (current model)
    for solver in ("closed_form", "ode"):
        res = solve_pair(pair, crit, v0, solver=solver)
        on_r = (res.criterion == CRITERION_CODE["r"]) & ~res.immediate
        assert on_r.sum() >= 6, solver
        x_r = elastohydrodynamic_gap(v0[on_r], pair.theta, pair.viscosity, pair.reduced_radius)
        rtol = 1e-9 if solver == "closed_form" else 1e-6
        np.testing.assert_allclose(res.rebound_gap[on_r], x_r, rtol=rtol)


def test_cf_attrs_and_flags():
    a = cf_attrs("t", "made by a test", "s1")
    assert a["Conventions"].startswith("CF-") and a["title"] == "t"
    assert a["source"] == f"cradle {cradle.__version__}, study s1" and a["history"].endswith("made by a test")
    assert "study" not in cf_attrs("t", "h")["source"]
    f = flag_attrs(("padding", "a", "b"), first=-1)
    assert f["flag_values"].dtype == np.int8 and f["flag_values"].tolist() == [-1, 0, 1]
    assert f["flag_meanings"] == "padding a b"
