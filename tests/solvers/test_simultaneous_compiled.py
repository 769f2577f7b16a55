"""The compiled integrator of the simultaneous model (cradle.solvers.simultaneous.integrator and its
equations and events modules):
identity with scipy's Radau, accuracy against the tight Radau reference, the x_gt window at
onset, and the compiled pieces against the physics functions they restate."""

import math

import numpy as np
import pytest

import cradle
import cradle.analysis.simultaneous as analysis_simultaneous
import cradle.solvers.simultaneous.model as S
from cradle.analysis.transitions import trace_outcomes
from cradle.physics.constants import P_ATM, P_GT_DEFAULT
from cradle.physics.lubrication import elastohydrodynamic_gap, glass_transition_gap
from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.solvers.base import CRITERION_CODE, STATUS_CODE
from cradle.solvers.registry import solve_pair
from cradle.solvers.simultaneous import equations as SQ
from cradle.solvers.simultaneous import events as SE

LIB = cradle.load_library()
SIM = MODELS["simultaneous"]
CASES = ("hmu_cs_tk", "hmu_cs_tn", "hmu_ss_tk", "hmu_ss_tn", "lmu_cs_tk", "lmu_cs_tn", "lmu_ss_tk", "lmu_ss_tn")


def test_default_method_is_compiled_and_codes_agree():
    assert S.SimultaneousOptions().method == "compiled_radau"
    assert (SE.STATUS_OK, SE.STATUS_TIME_LIMIT, SE.STATUS_SOLVER_FAILED, SE.STATUS_NOT_CONVERGED) == tuple(
        STATUS_CODE[k] for k in ("ok", "time_limit", "solver_failed", "not_converged")
    )
    assert (SQ.CODE_GT, SQ.CODE_R, SQ.CODE_B) == tuple(CRITERION_CODE[k] for k in ("gt", "r", "b"))


@pytest.mark.parametrize("case_name, collapse", [("hmu_ss_tk", False), ("hmu_cs_tk", True)])
def test_compiled_radau_is_scipy_radau_step_for_step(case_name, collapse):
    """Same algorithm, same equations and events: the same number of right-hand-side evaluations
    per collision and the same result to round-off (the collapse case holds and releases films)."""
    case = LIB.case(case_name)
    if collapse:
        p12, p23 = analysis_simultaneous.collapse_pairs(case, dry_restitution=0.05, viscosity_factor=0.01)
        st = np.array([10.0, 100.0])
    else:
        p12, p23 = build_pairs(case, SIM)
        st = np.array([0.3, 3.0, 4.1, 4.6, 4.8, 6.0, 30.0])
    v0 = st * p12.stokes_velocity
    runs = [
        S.simultaneous(
            p12, p23, SIM, v0, masses=case.particle_masses, options=S.SimultaneousOptions(method=m, rtol=1e-6)
        )
        for m in ("compiled_radau", "Radau")
    ]
    a, b = runs
    np.testing.assert_array_equal(a.nfev, b.nfev)
    np.testing.assert_array_equal(a.n_events, b.n_events)
    np.testing.assert_array_equal(a.outcome, b.outcome)
    np.testing.assert_array_equal(a.n_contacts_12 + a.n_contacts_23, b.n_contacts_12 + b.n_contacts_23)
    assert np.max(np.abs(a.e_w12 - b.e_w12)) < 1e-12 and np.max(np.abs(a.e_w23 - b.e_w23)) < 1e-12
    np.testing.assert_allclose(a.end_time, b.end_time, rtol=1e-10)
    if collapse:
        assert np.all(a.n_contacts_12 + a.n_contacts_23 >= 1)


@pytest.fixture(scope="module")
def traced():
    """St_c of both pairs of a case, traced with the compiled integrator (default options), once per
    case and only for the cases a run selects."""
    out = {}

    def of(name):
        if name not in out:
            evaluate = S.simultaneous_evaluator(LIB.case(name), "simultaneous", P_GT_DEFAULT)
            out[name] = trace_outcomes(evaluate, (0.1, 1000.0), 120, 1e-6)
        return out[name]

    return of


#: Two cases (a bridged and a thin film, both oils) in the fast suite; the other six in the slow one,
#: whose tight scipy Radau reference costs several seconds a case.
FAST_REFERENCE_CASES = ("hmu_cs_tk", "lmu_cs_tn")


@pytest.mark.parametrize(
    "case_name", [c if c in FAST_REFERENCE_CASES else pytest.param(c, marks=pytest.mark.slow) for c in CASES]
)
def test_compiled_matches_radau_reference(case_name, traced):
    """Outcome, first criteria and e_w of the default compiled integrator against the tight Radau
    reference (rtol 1e-12) just above each critical St (where e_w is small and the decision
    delicate) and at high St."""
    case = LIB.case(case_name)
    p12, p23 = build_pairs(case, SIM)
    tr = traced(case_name)
    pairs = [k for k in ("12", "23") if math.isfinite(tr[f"st_c{k}"]) and tr[f"st_c{k}"] < 30.0]
    st = [30.0] + [1.001 * tr[f"st_c{k}"] for k in pairs]
    v0 = np.array(st) * p12.stokes_velocity
    res = S.simultaneous(p12, p23, SIM, v0, masses=case.particle_masses)
    ref = S.simultaneous(
        p12, p23, SIM, v0, masses=case.particle_masses, options=analysis_simultaneous.REFERENCE_OPTIONS
    )
    assert np.all(res.solver_status == 0) and np.all(ref.solver_status == 0)
    np.testing.assert_array_equal(res.outcome, ref.outcome)
    np.testing.assert_array_equal(res.first_criterion_12, ref.first_criterion_12)
    np.testing.assert_array_equal(res.first_criterion_23, ref.first_criterion_23)
    err = max(np.max(np.abs(res.e_w12 - ref.e_w12)), np.max(np.abs(res.e_w23 - ref.e_w23)))
    assert err < 1e-8
    # just above its St_c a pair has separated, with a small e_w: where decisions are delicate
    for i, k in enumerate(pairs, start=1):
        separated = {"12": (2, 3), "23": (1, 3)}[k]
        assert ref.outcome[i] in separated and 0 < getattr(ref, f"e_w{k}")[i] < 0.05


def _gt_onset(pair, crit):
    """Lowest St at which the closed-form collision rebounds by x_gt (bisection on the closed form)."""
    K = pair.stokes_velocity
    st = np.geomspace(0.1, 100.0, 400)
    code = solve_pair(pair, crit, st * K).criterion
    i = int(np.flatnonzero(code == CRITERION_CODE["gt"])[0])
    lo, hi = st[i - 1], st[i]
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        if solve_pair(pair, crit, [mid * K]).criterion[0] == CRITERION_CODE["gt"]:
            hi = mid
        else:
            lo = mid
    return hi


@pytest.mark.parametrize("method, rtol", [("compiled_radau", 1e-8), ("LSODA", 1e-8)])
def test_gt_window_at_onset_is_found(method, rtol):
    """Just above the onset of x_gt the axis pressure exceeds p_gt only briefly, inside one step.
    The pressure peak is located within each step, so the first criterion is x_gt, as in the
    closed form, and the rebound gap is the closed form's (the 2-3 film of lmu_cs_tn, alone)."""
    _, p23 = build_pairs(LIB.case("lmu_cs_tn"), SIM)
    crit = criteria_for(p23, SIM)
    onset = _gt_onset(p23, crit)
    v = onset * (1.0 + np.array([1e-6, 1e-5, 1e-4])) * p23.stokes_velocity
    cf = solve_pair(p23, crit, v)
    assert np.all(cf.criterion == CRITERION_CODE["gt"])
    res = S.simultaneous_pair(p23, crit, v, S.SimultaneousOptions(method=method, rtol=rtol))
    np.testing.assert_array_equal(res.criterion, cf.criterion)
    np.testing.assert_allclose(res.rebound_gap, cf.rebound_gap, rtol=1e-5)
    # just below the onset the criterion is x_r, in both
    below = solve_pair(p23, crit, [onset * (1 - 1e-6) * p23.stokes_velocity])
    res_b = S.simultaneous_pair(
        p23, crit, [onset * (1 - 1e-6) * p23.stokes_velocity], S.SimultaneousOptions(method=method, rtol=rtol)
    )
    assert below.criterion[0] == res_b.criterion[0] == CRITERION_CODE["r"]


def _table(pair, crit, v0, L):
    gt_a = 3.0 * pair.viscosity * pair.reduced_radius * v0 / ((crit.p_gt - P_ATM) * L * L)
    return SQ.film_table(
        [1.0],
        [pair.film.x_f / L],
        [pair.film.x_max / L],
        [True],
        [gt_a],
        [crit.xr_mode],
        [crit.xr_coefficient * v0 / L**2.5],
        [crit.x_b / L],
    )


def test_compiled_criteria_restate_eqs_11_and_12():
    """The scaled x_gt and x_r of the film table are eq 11 and eq 12 of cradle.lubrication."""
    p12, p23 = build_pairs(LIB.case("hmu_cs_tk"), SIM)
    for pair in (p12, p23):
        crit = criteria_for(pair, SIM)
        L, v0 = p12.film.x0, 0.7
        t = _table(pair, crit, v0, L)
        for W in (1e-4, 0.01, 0.3, 1.0, 2.5):
            x_gt = float(glass_transition_gap(W * v0, pair.viscosity, pair.reduced_radius, pair.film.x_max, crit.p_gt))
            x_r = float(elastohydrodynamic_gap(W * v0, pair.theta, pair.viscosity, pair.reduced_radius))
            assert SQ.gt_gap(t, 0, W) * L == pytest.approx(x_gt, rel=1e-13)
            assert (t[0, SQ.COL_XR_B] * W) ** 0.4 * L == pytest.approx(x_r, rel=1e-13)
            # the largest criterion gap and its code; x_r at the running maximum when that is larger
            gaps = {CRITERION_CODE["gt"]: x_gt, CRITERION_CODE["r"]: x_r, CRITERION_CODE["b"]: crit.x_b}
            g, code = SQ.crit_gap(t, 0, W, 0.0)
            assert g * L == pytest.approx(max(gaps.values()), rel=1e-13) and gaps[code] == max(gaps.values())
            g2, _ = SQ.crit_gap(t, 0, W, 4.0 * W)
            x_r4 = float(elastohydrodynamic_gap(4.0 * W * v0, pair.theta, pair.viscosity, pair.reduced_radius))
            assert g2 * L == pytest.approx(max(x_gt, x_r4, crit.x_b), rel=1e-13)


def test_pressure_peak_is_the_rate_of_the_axis_pressure():
    """pressure_peak(x_gt) = W d/dtau ln(w (1 - s^2) / x^2) along the film equations (finite
    differences of the state), so its sign change is the pressure maximum."""
    p12, _ = build_pairs(LIB.case("lmu_cs_tn"), SIM)
    crit = criteria_for(p12, SIM)
    L, v0 = p12.film.x0, 2.0 * p12.stokes_velocity
    t = _table(p12, crit, v0, L)
    t[0, SQ.COL_C] = 6 * math.pi * p12.viscosity * p12.reduced_radius**2 / p12.reduced_mass / v0
    E = np.array([[1.0]])
    free = np.ones(1, bool)

    def ln_p(y):
        X, W = math.exp(y[0]), y[1]
        return math.log(W * (1 - (X / t[0, SQ.COL_XM]) ** 2) / X**2)

    for X, W in ((0.5, 0.9), (0.05, 0.4), (0.005, 0.05), (0.9, 1.0)):
        y = np.array([math.log(X), W])
        dy = np.empty(2)
        SQ.rhs(y, t, E, free, dy, np.empty(1))
        h = 1e-7 * min(1.0, X / W)
        rate = (ln_p(y + h * dy) - ln_p(y - h * dy)) / (2 * h)
        assert SQ.pressure_peak(t, 0, X, W, dy[1], 0) == pytest.approx(W * rate, rel=1e-6)


def test_step_limit_is_reported():
    case = LIB.case("hmu_cs_tk")
    res = S.simultaneous_three_body(case, "simultaneous", [1.5], options=S.SimultaneousOptions(max_steps=5))
    assert res.solver_status[0] == STATUS_CODE["solver_failed"]
    assert any("step limit" in m for m in res.messages)
    with pytest.raises(cradle.CradleInputError, match="max_steps"):
        S.SimultaneousOptions(max_steps=0)
