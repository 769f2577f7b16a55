"""Two-body solvers: closed form against time integration, closed-form limits, eq 8."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

import cradle
from cradle.physics.lubrication import (
    axis_pressure,
    cap_area,
    excess_thickness,
    glass_transition_gap,
    indented_cylinder_volume,
    layer_integral,
)
from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.physics.parameters import Film, pair_of
from cradle.solvers.base import CRITERION_CODE, STATUS_CODE
from cradle.solvers.ode.solver import ODEOptions
from cradle.solvers.registry import solve_pair

LIB = cradle.load_library()
TABLE2 = LIB.three_body_cases
RADAU_TIGHT = ODEOptions(method="Radau", rtol=1e-10, atol=1e-16)


@pytest.mark.parametrize("case_name", TABLE2)
def test_closed_form_matches_radau_on_both_films(case_name):
    case = LIB.case(case_name)
    model = MODELS["current"]
    for pair in build_pairs(case, model):
        crit = criteria_for(pair, model)
        # relative speeds spanning agglomeration, the critical region and rebound
        v = np.array([0.15, 0.7, 1.6, 3.5])
        cf = solve_pair(pair, crit, v)
        ode = solve_pair(pair, crit, v, solver="ode", options=RADAU_TIGHT)
        assert np.all(ode.status == 0)
        np.testing.assert_allclose(cf.e_w, ode.e_w, rtol=0, atol=1e-6)
        np.testing.assert_array_equal(cf.agglomerated, ode.agglomerated)
        np.testing.assert_array_equal(cf.criterion, ode.criterion)
        reb = np.isfinite(cf.rebound_gap)
        np.testing.assert_allclose(cf.rebound_gap[reb], ode.rebound_gap[reb], rtol=1e-6)


def _chrome_pair(x0, x_max=None):
    c = LIB.case("hmu_cs_tk")
    x_max = x0 if x_max is None else x_max
    return pair_of(c.material, c.oil, Film(x0, min(x0, x_max) if x_max < x0 else x0, x_max))


def test_roughness_only_closed_form_limit():
    """x_f = x0 = x_max, x_b criterion alone: e_w = e_d - (1 + e_d) I(x_b, x0)/St."""
    model = dataclasses.replace(MODELS["current"], glass_transition=False, xr_mode="none")
    pair = _chrome_pair(400e-6)
    crit = criteria_for(pair, model)
    st = np.array([3.0, 4.5, 6.0, 10.0, 40.0])
    res = solve_pair(pair, crit, st * pair.stokes_velocity)
    e_d = pair.dry_restitution
    expected = np.maximum(e_d - (1 + e_d) * layer_integral(pair.roughness, pair.film.x0, pair.film.x0) / st, 0)
    np.testing.assert_allclose(res.e_w, expected, rtol=1e-12, atol=1e-14)
    assert np.all(res.criterion[~res.agglomerated] == CRITERION_CODE["b"])


def test_ennis_critical_stokes_eq16_corrected():
    """Ennis et al. (1991), erratum 6: St_c = (1 + 1/e_d) ln(x0/x_b) and e_w = e_d (1 - St_c/St)."""
    model = MODELS["ennis1991"]
    case = LIB.case("tb_lmu_cs")
    pair = cradle.physics.models.build_two_body_pair(case, model)
    e_d = pair.dry_restitution
    st_c = (1 + 1 / e_d) * math.log(pair.film.x0 / pair.roughness)
    st = np.array([0.5, 0.999999, 1.000001, 1.5, 4.0]) * st_c
    res = cradle.collide(case, model, st * pair.stokes_velocity)
    expected = np.where(st > st_c, e_d * (1 - st_c / st), 0.0)
    np.testing.assert_allclose(res.e_w, expected, rtol=1e-10, atol=1e-14)
    assert list(res.agglomerated) == [True, True, False, False, False]


def test_immediate_rebound_when_x_gt_exceeds_x0():
    """Thin 2-3 film at high speed: the axis pressure at x0 already exceeds p_gt."""
    case = LIB.case("hmu_cs_tk")
    model = MODELS["current"]
    _, p23 = build_pairs(case, model)
    crit = criteria_for(p23, model)
    v = np.array([2.0, 4.0])
    x_gt = glass_transition_gap(v, p23.viscosity, p23.reduced_radius, p23.film.x_max, crit.p_gt)
    assert np.all(x_gt >= p23.film.x0)
    res = solve_pair(p23, crit, v)
    assert np.all(res.immediate) and np.all(res.rebound_gap == p23.film.x0)
    K = p23.stokes_velocity
    expected = (p23.dry_restitution * v - K * layer_integral(p23.film.x0, p23.film.x_f, p23.film.x_max)) / v
    np.testing.assert_allclose(res.e_w, expected, rtol=1e-13)
    ode = solve_pair(p23, crit, v, solver="ode", options=RADAU_TIGHT)
    assert np.all(ode.immediate)
    np.testing.assert_allclose(ode.e_w, res.e_w, atol=1e-8)


def test_agglomeration_on_approach_gap():
    """Below every criterion the approach stops where I(x*, x0) = St (and the ODE agrees)."""
    case = LIB.case("hmu_cs_tk")
    model = MODELS["current"]
    p12, _ = build_pairs(case, model)
    crit = criteria_for(p12, model)
    v = np.array([0.05, 0.1, 0.2])
    res = solve_pair(p12, crit, v)
    assert np.all(res.agglomerated) and np.all(res.phase == 1) and np.all(np.isnan(res.rebound_gap))
    st = v / p12.stokes_velocity
    np.testing.assert_allclose(layer_integral(res.final_gap, p12.film.x0, p12.film.x_max), st, rtol=1e-10)
    ode = solve_pair(p12, crit, v, solver="ode", options=RADAU_TIGHT)
    np.testing.assert_allclose(ode.final_gap, res.final_gap, rtol=1e-5)


def test_agglomeration_on_rebound_gap():
    """A rebound that dies inside the film stops where I(x_reb, x) = e_d v(x_reb)/K."""
    case = LIB.case("hmu_cs_tk")
    model = MODELS["current"]
    p12, _ = build_pairs(case, model)
    crit = criteria_for(p12, model)
    v = np.geomspace(0.5, 1.4, 40)
    res = solve_pair(p12, crit, v)
    sel = res.agglomerated & (res.phase == 2)
    assert sel.any()
    K = p12.stokes_velocity
    vreb = v[sel] - K * layer_integral(res.rebound_gap[sel], p12.film.x0, p12.film.x_max)
    lhs = K * layer_integral(res.rebound_gap[sel], res.final_gap[sel], p12.film.x_max)
    np.testing.assert_allclose(lhs, p12.dry_restitution * vreb, rtol=1e-10)


def test_rebound_gap_is_first_crossing_of_pressure_criterion():
    """At the gt rebound gap the axis pressure equals p_gt, and above it the pressure stays below."""
    case = LIB.case("lmu_cs_tn")
    model = MODELS["current"]
    p12, _ = build_pairs(case, model)
    crit = criteria_for(p12, model)
    v = np.array([0.8, 1.5, 3.0])
    res = solve_pair(p12, crit, v)
    K = p12.stokes_velocity
    for i in np.flatnonzero(res.criterion == CRITERION_CODE["gt"]):
        xs = np.geomspace(res.rebound_gap[i], p12.film.x0, 2000)
        vs = v[i] - K * layer_integral(xs, p12.film.x0, p12.film.x_max)
        p = axis_pressure(xs, vs, p12.viscosity, p12.reduced_radius, p12.film.x_max)
        assert p[0] == pytest.approx(crit.p_gt, rel=1e-9)
        assert np.all(p[1:] < crit.p_gt)


@pytest.mark.parametrize("h_mm", [2.0, 6.0, 12.0, 20.0])
def test_eq8_equals_direct_volume_over_cap_area(h_mm):
    a, x0, h = 12.7e-3, 10e-6, h_mm * 1e-3
    # liquid between the spheres within radius h/2: local gap x0 + 2 (a - sqrt(a^2 - r^2))
    vol, _ = quad(
        lambda r: 2 * math.pi * r * (x0 + 2 * (a - math.sqrt(a * a - r * r))), 0, h / 2, epsabs=0, epsrel=1e-13
    )
    area, _ = quad(lambda r: 2 * math.pi * r * a / math.sqrt(a * a - r * r), 0, h / 2, epsabs=0, epsrel=1e-13)
    assert indented_cylinder_volume(h, a, x0) == pytest.approx(vol, rel=1e-9)
    assert cap_area(h, a) == pytest.approx(area, rel=1e-9)
    assert excess_thickness(h, a, x0) == pytest.approx(vol / area, rel=1e-9)


def test_bridge_height_case_uses_eq8():
    extra = {
        "three_body": {
            "h_case": {
                "material": "chrome_steel_52100",
                "oil": "silicone_12000cP",
                "x0_12_um": 400,
                "x0_23_um": 10,
                "bridge_height_um": 8000,
            }
        }
    }
    lib = cradle.load_library(extra_cases=extra)
    c = lib.case("h_case")
    assert c.x_excess_23 == pytest.approx(float(excess_thickness(8e-3, 12.7e-3, 10e-6)))
    assert c.x_excess_23 > 10 * c.x0_23


def test_ode_reports_time_limit_not_a_quiet_number():
    case = LIB.case("hmu_cs_tk")
    model = MODELS["current"]
    p12, _ = build_pairs(case, model)
    res = solve_pair(
        p12, criteria_for(p12, model), [0.1], solver="ode", options=ODEOptions(method="Radau", rtol=1e-8, t_max=1e-3)
    )
    assert res.status[0] == STATUS_CODE["time_limit"]


def test_drg_instantaneous_xr_matches_ode():
    case = LIB.case("lmu_cs_tn")
    model = MODELS["drg2002"]
    for pair in build_pairs(case, model):
        crit = criteria_for(pair, model)
        v = np.array([0.5, 1.2, 3.0])
        cf = solve_pair(pair, crit, v)
        ode = solve_pair(pair, crit, v, solver="ode", options=RADAU_TIGHT)
        np.testing.assert_allclose(cf.e_w, ode.e_w, atol=1e-6)
