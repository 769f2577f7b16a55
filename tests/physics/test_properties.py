"""Property tests over random but physical parameters (hypothesis; fixed seed, 200 examples in CI)."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.physics.parameters import Film, Material, Oil, ThreeBodyCase, pair_of
from cradle.solvers.registry import solve_pair
from cradle.solvers.series import three_body

CLOSED_FORM_MODELS = ["current", "drg2002", "no-bridge", "ennis1991"]


def logu(lo, hi):
    return st.floats(np.log(lo), np.log(hi)).map(np.exp)


@st.composite
def physical_case(draw):
    roughness = draw(logu(1e-7, 5e-6))
    mat = Material(
        name="random",
        dry_restitution=draw(st.floats(0.3, 1.0)),
        youngs_modulus=draw(logu(1e9, 5e11)),
        poisson_ratio=draw(st.floats(0.0, 0.49)),
        density=draw(st.floats(1000, 12000)),
        radius=draw(logu(1e-3, 2e-2)),
        roughness=roughness,
    )
    oil = Oil(name="random", viscosity=draw(logu(0.05, 50)), density=970.0, surface_tension=0.02)
    x0_23 = roughness * draw(logu(1.2, 100))
    return ThreeBodyCase(
        name="random",
        material=mat,
        oil=oil,
        x0_12=roughness * draw(logu(1.5, 1000)),
        x0_23=x0_23,
        x_excess_23=x0_23 * draw(logu(1.0, 300)),
    )


speeds = st.lists(logu(1e-3, 20.0), min_size=1, max_size=6).map(np.array)
p_gts = logu(2e8, 3e9)
models = st.sampled_from(CLOSED_FORM_MODELS)


@given(case=physical_case(), v=speeds, p_gt=p_gts, model=models, film=st.sampled_from([0, 1]))
def test_two_body_properties(case, v, p_gt, model, film):
    m = MODELS[model]
    pair = build_pairs(case, m)[film]
    crit = criteria_for(pair, m, p_gt)
    res = solve_pair(pair, crit, v)
    assert np.all(np.isfinite(res.e_w))
    assert np.all(res.e_w >= 0) and np.all(res.e_w <= pair.dry_restitution * (1 + 1e-12))
    assert np.array_equal(res.e_w == 0, res.agglomerated)
    assert np.all(res.status == 0)
    # rebound gap never above x0, never below the roughness bump when the b criterion is on
    reb = np.isfinite(res.rebound_gap)
    assert np.all(res.rebound_gap[reb] <= pair.film.x0 * (1 + 1e-12))
    assert np.all(res.rebound_gap[reb] >= pair.roughness * (1 - 1e-12))
    # vectorised result identical to a loop of scalar calls
    for i in range(v.size):
        one = solve_pair(pair, crit, v[i : i + 1])
        assert one.e_w[0] == res.e_w[i] and one.criterion[0] == res.criterion[i]


@given(case=physical_case(), v=speeds, p_gt=p_gts, model=models)
def test_separation_speed_monotone_in_impact_speed(case, v, p_gt, model):
    """Underpins the exact agglomeration-cascade shortcut of the series driver."""
    m = MODELS[model]
    for pair in build_pairs(case, m):
        vs = np.sort(v)
        res = solve_pair(pair, criteria_for(pair, m, p_gt), vs)
        assert np.all(np.diff(res.separating_speed) >= -1e-12 * vs[1:])


@given(case=physical_case(), v=speeds, p_gt=p_gts, model=models)
def test_three_body_properties(case, v, p_gt, model):
    m = MODELS[model]
    res = three_body(case, m, v, p_gt=p_gt)
    masses = np.array(case.particle_masses)
    assert np.all(np.isfinite(res.e_w12)) and np.all(np.isfinite(res.e_w23))
    assert np.all(res.e_w12 >= 0) and np.all(res.e_w23 >= 0)
    assert not res.capped.any()
    np.testing.assert_allclose(res.final_velocities @ masses, masses[0] * v, rtol=1e-12)
    ke = 0.5 * (res.final_velocities**2) @ masses
    assert np.all(ke <= 0.5 * masses[0] * v**2 * (1 + 1e-12))
    a12 = res.outcome <= 1
    a23 = (res.outcome == 0) | (res.outcome == 2)
    # An agglomerated pair has e_w = 0. A separated pair has e_w >= 0: it can be exactly 0 when the
    # pair leaves the film and then loses its relative motion (e_d = 1, equal masses: ball 1 stops
    # after handing its momentum to ball 2, which then hands it to ball 3 -> final speeds 0, 0, v0).
    assert np.all(res.e_w12[a12] == 0) and np.all(res.e_w12[~a12] >= 0)
    assert np.all(res.e_w23[a23] == 0) and np.all(res.e_w23[~a23] > 0)
    for i in range(v.size):
        one = three_body(case, m, v[i : i + 1], p_gt=p_gt)
        assert one.outcome[0] == res.outcome[i]
        assert one.e_w12[0] == res.e_w12[i] and one.e_w23[0] == res.e_w23[i]


@given(x0=logu(2e-6, 1e-3), v=speeds, model=models)
def test_two_body_film_pair_physical(x0, v, model):
    from cradle.physics.parameters import Material, Oil

    mat = Material(
        name="m",
        dry_restitution=0.9,
        youngs_modulus=2e11,
        poisson_ratio=0.3,
        density=7800,
        radius=0.0127,
        roughness=1e-6,
    )
    oil = Oil(name="o", viscosity=5.0, density=970, surface_tension=0.02)
    m = MODELS[model]
    pair = pair_of(mat, oil, Film(x0, x0, x0 if m.finite_layer else np.inf))
    res = solve_pair(pair, criteria_for(pair, m), v)
    assert np.all((res.e_w >= 0) & (res.e_w <= 0.9 * (1 + 1e-12)))
