"""Three-body series driver: conservation, the cascade shortcut, ODE agreement, outcomes."""

import numpy as np
import pytest

import cradle
from cradle.physics.models import MODELS, build_pairs
from cradle.solvers.ode.solver import ODEOptions
from cradle.solvers.series import outcome_code, series

LIB = cradle.load_library()


def _energy(m, v):
    return 0.5 * (v**2) @ m


@pytest.mark.parametrize("case_name", ["hmu_cs_tk", "lmu_cs_tn", "hmu_ss_tn"])
@pytest.mark.parametrize("model", ["current", "drg2002", "no-bridge", "ennis1991"])
def test_momentum_conserved_and_energy_not_increasing(case_name, model):
    case = LIB.case(case_name)
    v0 = np.geomspace(0.02, 8, 300)
    res = cradle.collide(case, model, v0)
    m = np.array(case.particle_masses)
    p_final = res.final_velocities @ m
    np.testing.assert_allclose(p_final, m[0] * v0, rtol=1e-13)
    assert np.all(_energy(m, res.final_velocities) <= 0.5 * m[0] * v0**2 * (1 + 1e-13))


def test_every_pair_collision_conserves_momentum():
    from cradle.solvers.series import _post_collision

    rng = np.random.default_rng(1)
    vi, vj = rng.normal(size=100), rng.normal(size=100)
    mi, mj = 0.3, 0.7
    u = np.abs(rng.normal(size=100))
    ai, aj = _post_collision(vi, vj, mi, mj, u)
    np.testing.assert_allclose(mi * ai + mj * aj, mi * vi + mj * vj, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(aj - ai, u, rtol=1e-13)


@pytest.mark.parametrize("case_name", ["hmu_cs_tk", "lmu_cs_tn"])
def test_cascade_shortcut_equals_full_cascade(case_name):
    """The shortcut is exact: without it the cascade runs until round-off stops it."""
    case = LIB.case(case_name)
    v0 = np.geomspace(0.05, 5, 200)
    a = cradle.collide(case, "current", v0)
    b = cradle.collide(case, "current", v0, cascade_shortcut=False, max_collisions=5000)
    assert a.shortcut.any() and not b.shortcut.any() and not b.capped.any()
    np.testing.assert_array_equal(a.outcome, b.outcome)
    np.testing.assert_allclose(a.final_velocities, b.final_velocities, rtol=1e-12, atol=1e-12 * v0.max())
    assert b.n_collisions.max() > 20  # the full FA cascade is long


def test_collision_cap_is_flagged():
    case = LIB.case("hmu_cs_tk")
    res = cradle.collide(case, "current", [0.3], cascade_shortcut=False, max_collisions=6)
    assert res.capped[0] and res.n_collisions[0] == 6


@pytest.mark.parametrize("case_name", ["hmu_cs_tk", "lmu_cs_tn"])
def test_series_ode_matches_closed_form(case_name):
    case = LIB.case(case_name)
    v0 = np.array([0.4, 1.2, 2.5])
    opt = ODEOptions(method="Radau", rtol=1e-10, atol=1e-16)
    a = cradle.collide(case, "current", v0)
    b = cradle.collide(case, "current", v0, solver="ode", options=opt)
    assert np.all(b.solver_status == 0)
    np.testing.assert_array_equal(a.outcome, b.outcome)
    np.testing.assert_allclose(a.e_w12, b.e_w12, atol=1e-6)
    np.testing.assert_allclose(a.e_w23, b.e_w23, atol=1e-6)


def test_outcome_codes():
    assert list(outcome_code([1, 1, 0, 0], [1, 0, 1, 0])) == [0, 1, 2, 3]


def test_outcome_consistent_with_e_w():
    case = LIB.case("lmu_cs_tk")
    res = cradle.collide(case, "current", np.geomspace(0.02, 10, 2000))
    a12 = res.outcome <= 1
    a23 = (res.outcome == 0) | (res.outcome == 2)
    assert np.all(res.e_w12[a12] == 0) and np.all(res.e_w12[~a12] > 0)
    assert np.all(res.e_w23[a23] == 0) and np.all(res.e_w23[~a23] > 0)
    # all four outcomes do not all have to occur, but FA at low and FS at high speed do
    assert res.outcome[0] == 0 and res.outcome[-1] == 3


def test_no_bridge_gives_nc_not_rnc():
    """Figure 5: without the bridge the 2-3 pair separates easily (x_f,2-3 = x_0,2-3)."""
    res = cradle.collide(LIB.case("hmu_cs_tk"), "no-bridge", np.geomspace(0.05, 5, 500))
    assert 2 not in set(res.outcome)  # no RNC
    assert 1 in set(res.outcome)  # NC


def test_per_lane_p_gt_equals_scalar_calls():
    case = LIB.case("lmu_cs_tn")
    model = MODELS["current"]
    p12, p23 = build_pairs(case, model)
    v = np.geomspace(0.1, 3, 40)
    pg = np.geomspace(2e8, 1e9, 40)
    vec = series(p12, p23, model, v, p_gt=pg, masses=case.particle_masses)
    for i in range(v.size):
        one = series(p12, p23, model, v[i : i + 1], p_gt=float(pg[i]), masses=case.particle_masses)
        assert one.outcome[0] == vec.outcome[i]
        assert one.e_w12[0] == vec.e_w12[i] and one.e_w23[0] == vec.e_w23[i]
