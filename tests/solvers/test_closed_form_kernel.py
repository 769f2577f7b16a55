"""The compiled closed form (two-body and series) against the numpy reference implementation
(tests/closed_form_reference.py), and the Newton iteration counts."""

import closed_form_reference as ref
import numba
import numpy as np
import pytest

import cradle
from cradle.analysis.regime import regime_map
from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.solvers.base import CRITERION_CODE, PHASE_NAMES, STATUS_CODE
from cradle.solvers.closed_form import kernel
from cradle.solvers.compiled.threads import threads

LIB = cradle.load_library()
THREE_BODY = [n for n, c in LIB.cases.items() if c.kind == "three_body"]
#: every model whose default solver is the closed form
CLOSED_FORM_MODELS = [n for n, m in MODELS.items() if m.solver == "closed_form"]
E_W_TOL = 1e-12

ST = np.geomspace(1e-2, 1e3, 1500)
# the series oracle runs one lane at a time: every 5th speed of ST (300, over the same range)
SERIES = slice(None, None, 5)
P_LANE = np.exp(np.random.default_rng(7).uniform(np.log(1.2e8), np.log(2e9), ST.size))

PAIR_EXACT = ("agglomerated", "criterion", "immediate", "phase", "status")
SERIES_EXACT = (
    "outcome",
    "n_collisions",
    "capped",
    "shortcut",
    "first_criterion_12",
    "first_criterion_23",
    "solver_status",
    "n_rebounds_12",
    "n_rebounds_23",
)


def _close(a, b, rel):
    """Equal NaN pattern, and relative agreement elsewhere."""
    a, b = np.asarray(a), np.asarray(b)
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(a)
    np.testing.assert_allclose(a[ok], b[ok], rtol=rel, atol=0)


def assert_pairs_agree(got, want):
    for f in PAIR_EXACT:
        np.testing.assert_array_equal(getattr(got, f), getattr(want, f), err_msg=f)
    assert np.max(np.abs(got.e_w - want.e_w)) <= E_W_TOL
    _close(got.separating_speed, want.separating_speed, 1e-11)
    _close(got.rebound_gap, want.rebound_gap, 1e-11)
    _close(got.final_gap, want.final_gap, 1e-11)


def assert_series_agree(got, want):
    for f in SERIES_EXACT:
        np.testing.assert_array_equal(getattr(got, f), getattr(want, f), err_msg=f)
    assert np.max(np.abs(got.e_w12 - want.e_w12)) <= E_W_TOL
    assert np.max(np.abs(got.e_w23 - want.e_w23)) <= E_W_TOL
    np.testing.assert_allclose(got.final_velocities, want.final_velocities, rtol=1e-11, atol=1e-13 * got.velocity.max())


def test_codes_match_the_result_types():
    assert kernel._GT == CRITERION_CODE["gt"] and kernel._R == CRITERION_CODE["r"] and kernel._B == CRITERION_CODE["b"]
    assert (kernel._SEPARATED, kernel._APPROACH, kernel._REBOUND) == tuple(
        PHASE_NAMES.index(n) for n in ("separated", "approach", "rebound")
    )
    assert kernel._NOT_CONVERGED == STATUS_CODE["not_converged"] and kernel._OK == STATUS_CODE["ok"]


@pytest.mark.parametrize("model", CLOSED_FORM_MODELS)
@pytest.mark.parametrize("case", THREE_BODY)
def test_two_body_kernel_equals_numpy_reference(case, model):
    m = MODELS[model]
    for pair in build_pairs(LIB.case(case), m):
        v = ST * pair.stokes_velocity
        for p_gt in (5.5e8, P_LANE):
            crit = criteria_for(pair, m, p_gt)
            for final_gap in (True, False):
                got = cradle.solve_pair(pair, crit, v, final_gap=final_gap)
                assert_pairs_agree(got, ref.closed_form(pair, crit, v, final_gap=final_gap))
    # the sweep is not degenerate: both outcomes and several criteria occur
    assert got.agglomerated.any() and (~got.agglomerated).any()


@pytest.mark.parametrize("model", CLOSED_FORM_MODELS)
@pytest.mark.parametrize("case", THREE_BODY)
def test_series_kernel_equals_numpy_reference(case, model):
    m = MODELS[model]
    c = LIB.case(case)
    p12, p23 = build_pairs(c, m)
    v = ST[SERIES] * p12.stokes_velocity
    for p_gt in (5.5e8, P_LANE[SERIES]):
        got = cradle.series(p12, p23, m, v, p_gt=p_gt, masses=c.particle_masses)
        assert_series_agree(got, ref.series(p12, p23, m, v, p_gt=p_gt, masses=c.particle_masses))
    assert len(set(got.outcome.tolist())) >= 2


def test_series_kernel_cap_and_no_shortcut_equal_reference():
    c = LIB.case("lmu_cs_tn")
    m = MODELS["current"]
    p12, p23 = build_pairs(c, m)
    v = ST[SERIES] * p12.stokes_velocity
    for kw in (dict(max_collisions=3), dict(cascade_shortcut=False, max_collisions=40)):
        got = cradle.series(p12, p23, m, v, masses=c.particle_masses, **kw)
        want = ref.series(p12, p23, m, v, masses=c.particle_masses, **kw)
        assert_series_agree(got, want)
        assert got.capped.any()  # the cap is reached, so this exercises it
    # Momentum is conserved by every lane (a property independent of both implementations).
    mass = np.asarray(c.particle_masses)
    np.testing.assert_allclose(got.final_velocities @ mass, v * mass[0], rtol=1e-12)


def test_serial_and_parallel_paths_agree_bitwise():
    """Small batches run on the calling thread, large ones on the pool: lane for lane the same."""
    c = LIB.case("hmu_cs_tk")
    m = MODELS["current"]
    p12, p23 = build_pairs(c, m)
    v = np.geomspace(0.05, 200, 3 * kernel.PARALLEL_MIN_LANES + 17) * p12.stokes_velocity
    big = cradle.series(p12, p23, m, v, masses=c.particle_masses)
    pick = np.arange(0, v.size, 97)
    for i in pick:
        one = cradle.series(p12, p23, m, v[i : i + 1], masses=c.particle_masses)
        assert one.outcome[0] == big.outcome[i] and one.e_w12[0] == big.e_w12[i] and one.e_w23[0] == big.e_w23[i]
    crit = criteria_for(p23, m)
    pair_big = cradle.solve_pair(p23, crit, v)
    pair_small = cradle.solve_pair(p23, crit, v[pick])
    np.testing.assert_array_equal(pair_small.e_w, pair_big.e_w[pick])
    np.testing.assert_array_equal(pair_small.final_gap, pair_big.final_gap[pick])
    with threads(1) as n1:
        one_thread = cradle.series(p12, p23, m, v, masses=c.particle_masses)
    assert n1 == 1 and numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
    np.testing.assert_array_equal(one_thread.e_w12, big.e_w12)
    np.testing.assert_array_equal(one_thread.outcome, big.outcome)


def test_regime_map_equals_numpy_reference():
    c = LIB.case("lmu_cs_tn")
    st = np.geomspace(0.1, 100.0, 120)
    pg = np.geomspace(1e8, 1e9, 90)
    rm = regime_map(c, "current", st, pg, chunk=5000)
    p12, p23 = build_pairs(c, MODELS["current"])
    # the oracle runs one lane at a time: 1,500 of the 10,800 lanes, drawn over the plane
    pick = np.sort(np.random.default_rng(5).choice(st.size * pg.size, 1500, replace=False))
    want = ref.series(
        p12,
        p23,
        MODELS["current"],
        np.repeat(st * p12.stokes_velocity, pg.size)[pick],
        p_gt=np.tile(pg, st.size)[pick],
        masses=c.particle_masses,
    )
    np.testing.assert_array_equal(rm.outcome.ravel()[pick], want.outcome)
    np.testing.assert_array_equal(rm.n_collisions.ravel()[pick], want.n_collisions)
    assert np.max(np.abs(rm.e_w12.ravel()[pick] - want.e_w12)) <= E_W_TOL
    assert np.max(np.abs(rm.e_w23.ravel()[pick] - want.e_w23)) <= E_W_TOL
    assert len(np.unique(rm.outcome)) == 4 and len(np.unique(want.outcome)) == 4  # all four outcomes


@pytest.mark.slow
def test_full_regime_map_equals_numpy_reference():
    c = LIB.case("lmu_cs_tn")
    st = np.geomspace(0.1, 100.0, 1000)
    pg = np.geomspace(1e8, 1e9, 1000)
    rm = regime_map(c, "current", st, pg)
    p12, p23 = build_pairs(c, MODELS["current"])
    v = np.repeat(st * p12.stokes_velocity, pg.size)
    p = np.tile(pg, st.size)
    # the reference runs one lane at a time: 20,000 lanes drawn over the whole map
    pick = np.sort(np.random.default_rng(11).choice(v.size, 20_000, replace=False))
    want = ref.series(p12, p23, MODELS["current"], v[pick], p_gt=p[pick], masses=c.particle_masses)
    np.testing.assert_array_equal(rm.outcome.ravel()[pick], want.outcome)
    np.testing.assert_array_equal(rm.n_collisions.ravel()[pick], want.n_collisions)
    assert np.max(np.abs(rm.e_w12.ravel()[pick] - want.e_w12)) <= E_W_TOL
    assert np.max(np.abs(rm.e_w23.ravel()[pick] - want.e_w23)) <= E_W_TOL


# ---------------------------------------------------------------------------- Newton iterations


@pytest.mark.parametrize("model", CLOSED_FORM_MODELS)
def test_newton_iterations_per_root(model):
    """Newton from the bracket midpoint converges quadratically: a handful of iterations per
    root. Bisection alone needs log2(bracket / (1e-13 (1 + |u|))) ~ 40. A stop test that sends a
    converged step to bisection when it rounds onto the bracket end made the 90th percentile
    35-43 iterations per root (99th: 43-50) on this sweep; with the step accepted first it is 2-9
    (99th: 2-23, the slowest being x_gt crossings near x0 of a film with x_max = x0, where the
    criterion has a logarithmic singularity). The compiled kernel takes exactly as many
    iterations as the numpy reference, lane for lane."""
    m = MODELS[model]
    per_root, differ, lanes = [], 0, 0
    for case in ("lmu_cs_tn", "hmu_ss_tk"):
        for pair in build_pairs(LIB.case(case), m):
            for p_gt in (5.5e8, P_LANE):
                crit = criteria_for(pair, m, p_gt)
                got = cradle.solve_pair(pair, crit, ST * pair.stokes_velocity)
                want = ref.closed_form(pair, crit, ST * pair.stokes_velocity)
                assert not got.status.any()
                per_root += [i[i > 0] for i in ref.ROOT_ITERATIONS]
                differ += int((got.nfev != want.nfev).sum())
                lanes += got.nfev.size
                # the per-lane maximum over roots never exceeds the lane's total
                assert np.all(got.diagnostics["newton_max_iterations"] <= got.nfev)
    its = np.concatenate(per_root)
    assert np.percentile(its, 90) <= 10
    assert np.percentile(its, 99) <= 25
    assert differ <= lanes // 1000  # same algorithm: identical counts but for rare last-ulp differences


def test_newton_edge_brackets():
    """No root inside the bracket: the safeguard closes the bracket on the end nearest the root
    (a bracket end, never a point outside). Empty bracket: no iteration. NaN bracket: not
    converged, NaN root (reported, not hidden)."""
    pair, crit = _pair_and_criteria()
    P = kernel.pair_parameters(pair, crit)
    u0 = P[kernel.P_U0]
    # I(x, x0) - 1 < 0 on [u0 - 0.5, u0]: its root lies below the bracket
    root, it, conv = kernel.newton_in_log_gap(kernel.F_AGGLOMERATION, u0 - 0.5, u0, True, P, 1.0, 0.0, 0.0)
    assert conv and it <= 60 and root == pytest.approx(u0 - 0.5, abs=1e-12 * (1 + abs(u0)))
    _, it0, conv0 = kernel.newton_in_log_gap(kernel.F_AGGLOMERATION, u0, u0, True, P, 1.0, 0.0, 0.0)
    assert it0 == 0 and conv0
    r, _, conv_nan = kernel.newton_in_log_gap(kernel.F_AGGLOMERATION, float("nan"), u0, True, P, 1.0, 0.0, 0.0)
    assert not conv_nan and np.isnan(r)


def _pair_and_criteria():
    m = MODELS["current"]
    p12, _ = build_pairs(LIB.case("lmu_cs_tn"), m)
    return p12, criteria_for(p12, m)


def test_agglomeration_root_is_exact():
    """The approach stop u* solves I(x*, x0) = St (the layer integral in closed form)."""
    from cradle.physics.lubrication import layer_integral

    pair, crit = _pair_and_criteria()
    P = kernel.pair_parameters(pair, crit)
    for st in (1e-3, 0.3, 2.0, 9.0):
        lo = P[kernel.P_U0] - st - P[kernel.P_TWO_X0_XM]
        u, it, conv = kernel.newton_in_log_gap(kernel.F_AGGLOMERATION, lo, P[kernel.P_U0] - st, True, P, st, 0.0, 0.0)
        assert conv and 1 <= it <= 10
        x = np.exp(u)
        assert float(layer_integral(x, pair.film.x0, pair.film.x_max)) == pytest.approx(st, rel=1e-12, abs=1e-14)
