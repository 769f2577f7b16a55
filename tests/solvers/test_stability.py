"""Where time integrators fail, and that each failure is reported, never returned quietly.

The closed form is the reference; every test states a property that breaks if a
failure went undetected or the physics were wrong.
"""

import logging
import math
from dataclasses import replace

import numpy as np
import pytest

import cradle
from cradle.analysis.transitions import pair_critical_stokes, transitions
from cradle.analysis.workprecision import (
    RUN_STATUS_CODE,
    checked_ode,
    diagnose_ode,
    misclassification_band,
)
from cradle.physics.lubrication import layer_integral
from cradle.physics.models import build_pairs, criteria_for, get_model
from cradle.physics.parameters import Film, pair_of
from cradle.solvers.base import CRITERION_CODE, STATUS_CODE
from cradle.solvers.ode.solver import MARGIN_FACTOR, ODE_METHODS, ODEOptions
from cradle.solvers.registry import solve_pair
from cradle.solvers.series import series

LIB = cradle.load_library()
MODEL = get_model("current")
CASE = LIB.case("lmu_cs_tn")
P12, P23 = build_pairs(CASE, MODEL)
C12, C23 = criteria_for(P12, MODEL), criteria_for(P23, MODEL)


def _v(pair, st):
    return np.atleast_1d(np.asarray(st, float)) * pair.stokes_velocity


# ----------------------------------------------------------------- explicit methods on the stiff tail


def test_explicit_method_grinds_to_the_time_limit_on_the_stiff_tail(caplog):
    """After the approach stops, v decays like exp(-t/(St x*)): a stiff fixed point. With the
    agglomeration threshold below the error-control floor (atol = 1e-6 rtol), RK45 can only creep
    at its stability limit and hits t_max; Radau steps across the tail and stops on the threshold."""
    opt = dict(rtol=1e-6, v_threshold=1e-15, t_max=1e3)
    v0 = _v(P12, 0.01)
    with caplog.at_level(logging.WARNING, logger="cradle.analysis.workprecision"):
        rk, d_rk = checked_ode(P12, C12, v0, ODEOptions(method="RK45", **opt))
    radau, d_radau = checked_ode(P12, C12, v0, ODEOptions(method="Radau", **opt))
    assert rk.status[0] == STATUS_CODE["time_limit"]
    assert d_rk.status[0] == RUN_STATUS_CODE["time_limit"]
    assert "time_limit" in caplog.text
    assert radau.status[0] == STATUS_CODE["ok"] and d_radau.status[0] == RUN_STATUS_CODE["ok"]
    assert rk.nfev[0] > 10 * radau.nfev[0]
    cf = solve_pair(P12, C12, v0)
    assert radau.final_gap[0] == pytest.approx(cf.final_gap[0], rel=1e-5)


def test_explicit_methods_are_not_stability_limited_at_the_default_threshold():
    """At the default threshold (above atol) the stiff tail is cut short: every method agrees
    with the closed form and the explicit ones are not dearer in nfev than Radau by more than 2x."""
    v0 = _v(P12, [0.5, 10.0])
    cf = solve_pair(P12, C12, v0)
    nfev = {}
    for m in ODE_METHODS:
        res, d = checked_ode(P12, C12, v0, ODEOptions(method=m, rtol=1e-6))
        assert np.all(d.status == 0)
        np.testing.assert_allclose(res.e_w, cf.e_w, atol=1e-4)
        nfev[m] = res.nfev.sum()
    assert max(nfev["RK45"], nfev["DOP853"]) < 2 * nfev["Radau"]


# ----------------------------------------------------------------- agglomeration in the time domain


def test_agglomeration_gap_is_biased_by_the_velocity_threshold():
    """v = 0 is never crossed in time; stopping at |v| = v_th v0 leaves the gap short of x* by
    ln(X/x*) = v_th St / (1 - x*/x_max)^2 (dv/dx = K(1-x/x_max)^2/x), whatever the tolerance."""
    st = 1.0
    cf = solve_pair(P12, C12, _v(P12, st))
    xs = cf.final_gap[0]
    predicted = lambda vt: vt * st / (1.0 - xs / P12.film.x_max) ** 2  # noqa: E731
    errs = []
    for vt in (1e-3, 1e-5, 1e-7):
        res = solve_pair(
            P12, C12, _v(P12, st), solver="ode", options=ODEOptions(method="Radau", rtol=1e-11, v_threshold=vt)
        )
        assert res.status[0] == 0 and res.agglomerated[0]
        bias = math.log(res.final_gap[0] / xs)
        assert bias == pytest.approx(predicted(vt), rel=1e-3)
        errs.append(bias)
    assert errs[0] > errs[1] > errs[2] > 0


def test_separation_near_critical_needs_a_long_time_limit():
    """Just above St_c the pair leaves x_f with a tiny speed: the outbound leg takes ~ (x_f - x)/u.
    With the default t_max the run stops on the time limit (reported, with agglomerated=True as the
    state reached); with a longer one it separates and matches the closed form."""
    st_c = pair_critical_stokes(P23, C23)
    v0 = _v(P23, st_c * (1 + 1e-6))
    cf = solve_pair(P23, C23, v0)
    assert not cf.agglomerated[0] and 0 < cf.e_w[0] < 1e-5
    short, d_short = checked_ode(P23, C23, v0, ODEOptions(method="Radau", rtol=1e-10))
    assert short.status[0] == STATUS_CODE["time_limit"] and d_short.failed[0]
    long_, d_long = checked_ode(P23, C23, v0, ODEOptions(method="Radau", rtol=1e-10, t_max=1e10))
    assert d_long.status[0] == RUN_STATUS_CODE["ok"]
    assert long_.e_w[0] == pytest.approx(cf.e_w[0], rel=1e-4)


# ----------------------------------------------------------------- events stepped over


def _criterion_onset(pair, crit):
    """St above which the glass-transition criterion triggers the rebound (closed form)."""
    K = pair.stokes_velocity
    ev = lambda st: solve_pair(pair, crit, np.asarray(st) * K).criterion.astype(int)  # noqa: E731
    onset = [t for t in transitions(ev, 1e-2, 1e3, 400) if t.after == CRITERION_CODE["gt"]]
    assert onset, "the gt criterion never starts in range"
    return onset[0].upper


def test_narrow_glass_transition_window_is_stepped_over_and_reported(caplog):
    """Along the approach the axis pressure rises then falls, so x <= x_gt(v) holds only on a
    short interval just above the St where it first appears. solve_ivp looks for sign changes at
    step ends: at a loose tolerance RK45 steps across the interval and rebounds later (on x_r),
    the diagnosis says event_missed; a tight tolerance finds it."""
    st = _criterion_onset(P23, C23) * (1 + 1e-4)
    v0 = _v(P23, st)
    cf = solve_pair(P23, C23, v0)
    assert cf.criterion[0] == CRITERION_CODE["gt"]
    with caplog.at_level(logging.WARNING, logger="cradle.analysis.workprecision"):
        loose, d = checked_ode(P23, C23, v0, ODEOptions(method="RK45", rtol=1e-3))
    assert loose.criterion[0] != CRITERION_CODE["gt"]
    assert d.status[0] == RUN_STATUS_CODE["event_missed"]
    assert "event_missed" in caplog.text
    tight, d_tight = checked_ode(P23, C23, v0, ODEOptions(method="RK45", rtol=1e-8))
    assert tight.criterion[0] == CRITERION_CODE["gt"] and d_tight.status[0] == 0


# ----------------------------------------------------------------- the misclassification band around St_c


@pytest.mark.parametrize("pair,crit", [(P12, C12), (P23, C23)], ids=["1-2", "2-3"])
def test_every_misclassification_near_st_c_is_flagged_without_the_reference(pair, crit):
    """Around St_c the outcome of a time integrator flips with the tolerance. Every lane whose
    agglomeration decision differs from the closed form must carry a reference-free flag: the
    solver's own status (time limit) or the decision margin below MARGIN_FACTOR max(rtol, v_th)."""
    st_c = pair_critical_stokes(pair, crit)
    n_wrong = {}
    for method in ("RK45", "DOP853", "Radau", "BDF", "LSODA"):
        for rtol in (1e-3, 1e-6):
            b = misclassification_band(pair, crit, st_c, ODEOptions(method=method, rtol=rtol))
            flagged = (b["solver_status"] != 0) | b["marginal"]
            assert np.all(flagged[b["misclassified"]]), (method, rtol, b["eps"][b["misclassified"] & ~flagged])
            # outside +-1e-2 relative the integrator decides right at rtol 1e-6
            far = np.abs(b["eps"]) >= 1e-2
            if rtol == 1e-6:
                assert not np.any(b["misclassified"][far])
            n_wrong[method, rtol] = int(b["misclassified"].sum())
    # the band exists, and is narrower at the tighter tolerance
    assert sum(v for (m, r), v in n_wrong.items() if r == 1e-3) > sum(v for (m, r), v in n_wrong.items() if r == 1e-6)
    assert sum(n_wrong.values()) > 0


def test_decision_margin_matches_the_closed_form_e_w_when_separated():
    v0 = _v(P12, [5.0, 20.0])
    res = solve_pair(P12, C12, v0, solver="ode", options=ODEOptions(method="Radau", rtol=1e-10))
    cf = solve_pair(P12, C12, v0)
    d = diagnose_ode(P12, C12, res, ODEOptions(method="Radau", rtol=1e-10), reference=cf)
    np.testing.assert_allclose(d.margin, cf.e_w, rtol=1e-7)
    assert not d.marginal.any() and not d.failed.any()
    assert MARGIN_FACTOR * 1e-10 < cf.e_w.min()


# ----------------------------------------------------------------- extreme parameters


def test_very_large_p_gt_hands_the_rebound_to_the_other_criteria():
    """p_gt -> infinity (here the largest p_gt the inputs allow, 1e11 Pa): x_gt -> 0, so the
    rebound happens at x_r or x_b and e_w tends to the model without the glass transition."""
    no_gt = replace(C12, p_gt=None)
    v0 = _v(P12, [5.0, 30.0, 200.0])
    ref = solve_pair(P12, no_gt, v0)
    huge = criteria_for(P12, MODEL, 1e11)
    cf = solve_pair(P12, huge, v0)
    assert np.all(cf.criterion != CRITERION_CODE["gt"])
    np.testing.assert_allclose(cf.e_w, ref.e_w, rtol=1e-9, atol=1e-12)
    res, d = checked_ode(P12, huge, v0, ODEOptions(method="Radau", rtol=1e-9))
    assert not d.failed.any()
    np.testing.assert_allclose(res.e_w, cf.e_w, atol=1e-6)


def test_initial_gap_close_to_roughness_gives_the_dry_restitution():
    """x0 -> x_b (x0 = x_f = x_max): no film left to dissipate; e_w -> e_d, bounded below by
    e_d (1 - L/St) - L/St with L = ln(x0/x_b)."""
    mat, oil = CASE.material, CASE.oil
    e_d = mat.dry_restitution
    for rel in (1e-3, 1e-6):
        x0 = mat.roughness * (1 + rel)
        pair = pair_of(mat, oil, Film(x0=x0, x_f=x0, x_max=x0, where="test"))
        crit = criteria_for(pair, MODEL)
        st = np.array([0.1, 1.0, 10.0])
        cf = solve_pair(pair, crit, _v(pair, st))
        L = math.log(x0 / mat.roughness)
        assert np.all(cf.e_w <= e_d * (1 + 1e-12))
        assert np.all(cf.e_w >= e_d * (1 - L / st) - L / st - 1e-12)
        res, d = checked_ode(pair, crit, _v(pair, st), ODEOptions(method="Radau", rtol=1e-9))
        assert not d.failed.any()
        np.testing.assert_allclose(res.e_w, cf.e_w, atol=1e-6)
    with pytest.raises(cradle.CradleInputError, match="x0"):
        pair_of(mat, oil, Film(x0=mat.roughness, x_f=mat.roughness, x_max=mat.roughness, where="test.x0"))


def test_excess_gap_close_to_initial_gap_tends_to_the_no_bridge_model():
    """x_f,2-3 -> x_0,2-3 from above is the no-bridge model: outcomes agree on a St grid and
    e_w is continuous; x_f,2-3 below x_0,2-3 is an input error."""
    v = np.geomspace(0.05, 5.0, 300)
    nb = cradle.collide(CASE, "no-bridge", v)
    p12, p23 = build_pairs(CASE, MODEL, x_f23=CASE.x0_23 * (1 + 1e-12))
    near = series(p12, p23, get_model("no-bridge"), v, masses=CASE.particle_masses)
    np.testing.assert_array_equal(near.outcome, nb.outcome)
    np.testing.assert_allclose(near.e_w23, nb.e_w23, atol=1e-9)
    with pytest.raises(cradle.CradleInputError, match="x_f23"):
        build_pairs(CASE, MODEL, x_f23=CASE.x0_23 * 0.999)


@pytest.mark.parametrize("pair,crit", [(P12, C12), (P23, C23)], ids=["1-2", "2-3"])
def test_very_small_and_very_large_stokes_numbers(pair, crit):
    """St -> 0: agglomeration almost at x0 (x* = x0 e^{-St} for x0 << x_max); St -> infinity:
    e_w -> e_d (1-2 film: x_f = x0, no outbound layer to cross beyond the rebound gap). The time
    integrator agrees, or says why not."""
    small = _v(pair, [1e-6, 1e-4])
    cf = solve_pair(pair, crit, small)
    assert cf.agglomerated.all()
    x0, xm = pair.film.x0, pair.film.x_max
    # I(x*, x0) = St exactly
    np.testing.assert_allclose(layer_integral(cf.final_gap, x0, xm), small / pair.stokes_velocity, rtol=1e-8)
    res, d = checked_ode(pair, crit, small, ODEOptions(method="LSODA", rtol=1e-8))
    assert not d.failed.any() and res.agglomerated.all()
    large = _v(pair, [1e4, 1e6])
    cf = solve_pair(pair, crit, large)
    e_d = pair.dry_restitution
    assert not cf.agglomerated.any()
    if pair is P12:
        np.testing.assert_allclose(cf.e_w, e_d, rtol=2e-3)
    assert np.all(np.diff(cf.e_w) > 0) and np.all(cf.e_w <= e_d)
    res, d = checked_ode(pair, crit, large, ODEOptions(method="DOP853", rtol=1e-8))
    assert not d.failed.any()
    np.testing.assert_allclose(res.e_w, cf.e_w, atol=1e-6)
