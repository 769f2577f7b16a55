"""The compiled Dormand-Prince 5(4) integrator (ODE method compiled_dopri5) against scipy's RK45 (the same
method in Python) and against the closed form (the exact solution)."""

import numpy as np
import pytest
from scipy.integrate._ivp.rk import RK45

import cradle
from cradle.physics.lubrication import glass_transition_gap, layer_integral
from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.solvers.base import STATUS_CODE
from cradle.solvers.ode import compiled as co
from cradle.solvers.ode.solver import ODEOptions
from cradle.solvers.registry import solve_pair
from cradle.solvers.series import series

LIB = cradle.load_library()


def _dopri(rtol, **kw):
    return ODEOptions(method="compiled_dopri5", rtol=rtol, **kw)


def test_tableau_is_dormand_prince_as_in_scipy():
    A = np.array(
        [
            [0, 0, 0, 0, 0],
            [co.A21, 0, 0, 0, 0],
            [co.A31, co.A32, 0, 0, 0],
            [co.A41, co.A42, co.A43, 0, 0],
            [co.A51, co.A52, co.A53, co.A54, 0],
            [co.A61, co.A62, co.A63, co.A64, co.A65],
        ]
    )
    np.testing.assert_array_equal(A, RK45.A)
    np.testing.assert_array_equal([0, co.C2, co.C3, co.C4, co.C5, 1.0], RK45.C)
    np.testing.assert_array_equal([co.B1, 0, co.B3, co.B4, co.B5, co.B6], RK45.B)
    np.testing.assert_array_equal([co.E1, 0, co.E3, co.E4, co.E5, co.E6, co.E7], RK45.E)
    np.testing.assert_array_equal(co.DENSE, RK45.P)
    # order conditions that a typo would break: consistency and the dense output's end point
    assert sum(RK45.B) == pytest.approx(1.0, abs=1e-15) and abs(sum(RK45.E)) < 1e-15
    np.testing.assert_allclose(co.DENSE.sum(axis=1), np.append(RK45.B, 0.0), atol=1e-14)


@pytest.mark.parametrize("model", ["current", "drg2002", "ennis1991"])
def test_same_steps_as_scipy_rk45(model):
    """The same method, controller and events as solve_ivp's RK45: the same number of function
    evaluations and the same answer to rounding."""
    m = MODELS[model]
    for pair in build_pairs(LIB.case("lmu_cs_tn"), m):
        crit = criteria_for(pair, m)
        v = np.geomspace(0.05, 40.0, 9) * pair.stokes_velocity
        for rtol in (1e-5, 1e-8):
            ours = solve_pair(pair, crit, v, solver="ode", options=_dopri(rtol))
            ref = solve_pair(pair, crit, v, solver="ode", options=ODEOptions(method="RK45", rtol=rtol))
            np.testing.assert_array_equal(ours.agglomerated, ref.agglomerated)
            np.testing.assert_array_equal(ours.criterion, ref.criterion)
            np.testing.assert_array_equal(ours.phase, ref.phase)
            assert np.mean(ours.nfev == ref.nfev) >= 0.8  # rare last-bit step differences
            np.testing.assert_allclose(ours.e_w, ref.e_w, atol=1e-9)
            np.testing.assert_allclose(ours.rebound_gap, ref.rebound_gap, rtol=1e-8)


@pytest.mark.parametrize("model", ["current", "drg2002", "no-bridge", "ennis1991"])
def test_converges_to_the_closed_form(model):
    m = MODELS[model]
    for pair in build_pairs(LIB.case("hmu_cs_tk"), m):
        crit = criteria_for(pair, m)
        v = np.geomspace(0.05, 60.0, 25) * pair.stokes_velocity
        cf = solve_pair(pair, crit, v)
        errs = []
        for rtol in (1e-6, 1e-8, 1e-10):
            r = solve_pair(pair, crit, v, solver="ode", options=_dopri(rtol))
            assert not r.status.any()
            np.testing.assert_array_equal(r.agglomerated, cf.agglomerated)
            np.testing.assert_array_equal(r.criterion, cf.criterion)
            errs.append(np.max(np.abs(r.e_w - cf.e_w)))
            assert errs[-1] <= 30 * rtol
        assert errs[2] < errs[1] < errs[0]  # error falls with the tolerance


def test_immediate_rebound_and_agglomeration_gaps():
    """At x0 the axis pressure already exceeds p_gt: rebound at x0 with no integration of the
    approach. Below every criterion the approach stops at I(x*, x0) = St (within v_threshold)."""
    m = MODELS["current"]
    _, p23 = build_pairs(LIB.case("hmu_cs_tk"), m)
    crit = criteria_for(p23, m)
    v = np.array([2.0, 4.0])
    assert np.all(glass_transition_gap(v, p23.viscosity, p23.reduced_radius, p23.film.x_max, crit.p_gt) >= p23.film.x0)
    r = solve_pair(p23, crit, v, solver="ode", options=_dopri(1e-9))
    cf = solve_pair(p23, crit, v)
    assert np.all(r.immediate) and np.all(r.rebound_gap == p23.film.x0)
    np.testing.assert_allclose(r.e_w, cf.e_w, atol=1e-8)
    p12, _ = build_pairs(LIB.case("hmu_cs_tk"), m)
    c12 = criteria_for(p12, m)
    v = np.array([0.02, 0.05]) * p12.stokes_velocity
    r = solve_pair(p12, c12, v, solver="ode", options=_dopri(1e-10))
    assert np.all(r.agglomerated) and np.all(r.phase == 1)
    st = v / p12.stokes_velocity
    np.testing.assert_allclose(layer_integral(r.final_gap, p12.film.x0, p12.film.x_max), st, rtol=1e-6)


def test_time_limit_is_reported():
    m = MODELS["current"]
    p12, _ = build_pairs(LIB.case("hmu_cs_tk"), m)
    r = solve_pair(p12, criteria_for(p12, m), [0.1], solver="ode", options=_dopri(1e-8, t_max=1e-3))
    assert r.status[0] == STATUS_CODE["time_limit"] and "time_limit" in r.messages[0]


def test_series_on_the_compiled_integrator_matches_the_closed_form():
    case = LIB.case("lmu_cs_tn")
    m = MODELS["current"]
    p12, p23 = build_pairs(case, m)
    v = np.geomspace(0.2, 50.0, 12) * p12.stokes_velocity
    cf = series(p12, p23, m, v, masses=case.particle_masses)
    ode = series(p12, p23, m, v, solver="ode", options=_dopri(1e-9), masses=case.particle_masses)
    np.testing.assert_array_equal(ode.outcome, cf.outcome)
    np.testing.assert_allclose(ode.e_w12, cf.e_w12, atol=1e-7)
    np.testing.assert_allclose(ode.e_w23, cf.e_w23, atol=1e-7)
    assert ode.marginal is not None and not ode.marginal.any()
