"""The simultaneous three-body model (cradle.solvers.simultaneous.model): exact limits, conservation, thresholds,
inelastic collapse, reporting of caps, CLI and the report helpers."""

import itertools
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import cradle
import cradle.analysis.simultaneous as analysis_simultaneous
import cradle.config.simultaneous as config_simultaneous
import cradle.report.simultaneous as report_simultaneous
import cradle.solvers.simultaneous.model as S
from cradle.errors import CradleInputError
from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.solvers.base import CRITERION_CODE
from cradle.solvers.registry import solve_pair

LIB = cradle.load_library()
SIM = MODELS["simultaneous"]


def _lanes_by_criterion(pair, crit, n=4):
    """Speeds whose closed-form collision rebounds by each criterion (and some that agglomerate)."""
    v = np.geomspace(0.005, 6.0, 300) * pair.stokes_velocity / 0.27
    cf = solve_pair(pair, crit, v)
    picks = []
    for code in sorted(set(cf.criterion.tolist())):
        for agg in (True, False):
            idx = np.flatnonzero((cf.criterion == code) & (cf.agglomerated == agg))
            # stay away from the critical St, where e_w -> 0 and the agglomeration threshold decides
            idx = idx[(cf.e_w[idx] > 1e-3) | cf.agglomerated[idx]]
            if idx.size:
                picks += list(idx[np.linspace(0, idx.size - 1, min(n, idx.size)).astype(int)])
    return v[np.unique(picks)], cf


@pytest.mark.parametrize("model", ["current", "drg2002", "ennis1991"])
def test_two_body_reduction_reproduces_closed_form(model):
    """With the third particle absent (a chain of two balls) the integrator gives the closed form to 1e-8."""
    m = MODELS[model]
    p12, _ = build_pairs(LIB.case("hmu_cs_tk"), m)
    crit = criteria_for(p12, m)
    v, _ = _lanes_by_criterion(p12, crit)
    cf = solve_pair(p12, crit, v)
    res = S.simultaneous_pair(p12, crit, v, S.SimultaneousOptions(rtol=1e-10, agglomeration_threshold=1e-9))
    assert np.all(res.status == 0)
    np.testing.assert_array_equal(res.agglomerated, cf.agglomerated)
    np.testing.assert_array_equal(res.criterion, cf.criterion)
    assert np.max(np.abs(res.e_w - cf.e_w)) < 1e-8
    if model == "current":  # every criterion of the current model is exercised, x_r of eq 12 included
        assert {CRITERION_CODE["gt"], CRITERION_CODE["r"]} <= set(cf.criterion.tolist())


@pytest.mark.parametrize("case_name", ["hmu_cs_tk", "lmu_cs_tn"])
def test_momentum_conserved_energy_never_increases(case_name):
    case = LIB.case(case_name)
    p12, p23 = build_pairs(case, SIM)
    st = np.array([0.5, 2.0, 4.0, 4.5, 6.0, 20.0, 200.0])
    v0 = st * p12.stokes_velocity
    res = S.simultaneous(p12, p23, SIM, v0, masses=case.particle_masses)
    m = np.array(case.particle_masses)
    np.testing.assert_allclose(res.final_velocities @ m, m[0] * v0, rtol=1e-12)
    ke_final = 0.5 * (res.final_velocities**2) @ m
    assert np.all(ke_final <= 0.5 * m[0] * v0**2 * (1 + 1e-12))
    # along the trajectory (every step and every impulse): no rise above round-off
    assert np.all(res.energy_rise < 1e-9)
    assert np.all(res.solver_status == 0) and not np.any(res.capped)
    # e_w follows from the final velocities (eqs 9-10) where the pair is not agglomerated
    sep12 = res.outcome >= 2
    np.testing.assert_allclose(
        res.e_w12[sep12], ((res.final_velocities[:, 1] - res.final_velocities[:, 0]) / v0)[sep12]
    )


def test_result_is_a_three_body_result_with_all_fields():
    case = LIB.case("hmu_cs_tk")
    res = cradle.collide(case, "simultaneous", [0.3, 1.5])
    assert isinstance(res, cradle.ThreeBodyResult)
    for f in ("e_w12", "e_w23", "outcome", "stokes", "n_rebounds_12", "n_rebounds_23", "solver_status", "capped"):
        assert getattr(res, f).shape == (2,)
    assert res.model == "simultaneous" and res.solver.startswith("simultaneous")
    # series-driver knobs that generic callers pass are accepted; unknown ones are an error
    cradle.collide(case, "simultaneous", [0.3], max_collisions=10, cascade_shortcut=False)
    with pytest.raises(CradleInputError, match="not_an_option"):
        cradle.collide(case, "simultaneous", [0.3], not_an_option=1)


def test_contact_effective_masses():
    """A held 2-3 film makes balls 2 and 3 one body: ball 1 sees the reduced mass of m1 and m2 + m3."""
    case = LIB.case("hmu_cs_tk")
    p12, p23 = build_pairs(case, SIM)
    masses = (1.0, 2.0, 5.0)
    chain = S._Chain([p12, p23], [criteria_for(p12, SIM), criteria_for(p23, SIM)], masses)
    E, (G, F), C = S._matrices(chain, np.array([False, True]))
    assert list(C) == [1] and list(F) == [0]
    assert E[0, 0] == pytest.approx(1.0 / 1.0 + 1.0 / (2.0 + 5.0))  # units of 1/m1
    assert np.all(E[1] == 0) and np.all(E[:, 1] == 0)
    # contact force on the held film: n_23 = f_12 m3 / (m2 + m3) (compressive while 1 pushes 2)
    assert -G[0, 0] == pytest.approx(5.0 / 7.0)
    E, (G, F), C = S._matrices(chain, np.array([True, False]))
    assert E[1, 1] == pytest.approx(1.0 / 5.0 + 1.0 / 3.0)
    assert -G[0, 0] == pytest.approx(1.0 / 3.0)  # n_12 = f_23 m1 / (m1 + m2)


@pytest.mark.parametrize("parameter", ["agglomeration_threshold", "zeno_threshold"])
def test_outcome_converges_as_thresholds_go_to_zero(parameter):
    case = LIB.case("hmu_ss_tk")
    p12, p23 = build_pairs(case, SIM)
    # both sides of every transition of this case, the FA window inside RNC included
    st = np.array([3.9, 4.1, 4.6, 4.8, 5.0, 30.0])
    values = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
    scan = analysis_simultaneous.threshold_scan(p12, p23, SIM, st, case.particle_masses, parameter, values)
    np.testing.assert_array_equal(scan["outcome"][-1], scan["outcome"][-2])
    np.testing.assert_array_equal(scan["outcome"][-1], scan["outcome"][-3])
    d = [np.max(np.abs(scan["e_w23"][k] - scan["e_w23"][-1])) for k in range(len(values) - 1)]
    assert d[-1] < 1e-6 and d[-1] <= d[0] + 1e-12


def test_inelastic_collapse_detected_and_converges():
    """Nearly dry, strongly inelastic films: a Zeno sequence. Rebounds grow like log(1/threshold)
    before the film switches to sustained contact; the outcome and final state converge."""
    case = LIB.case("hmu_cs_tk")
    q12, q23 = analysis_simultaneous.collapse_pairs(case, dry_restitution=0.05, viscosity_factor=0.01)
    st = np.array([10.0, 100.0])
    values = [1e-2, 1e-4, 1e-6, 1e-8]
    scan = analysis_simultaneous.threshold_scan(
        q12, q23, SIM, st, case.particle_masses, "zeno_threshold", values, S.SimultaneousOptions(rtol=1e-9)
    )
    assert not np.any(scan["capped"])
    assert np.all(scan["n_contacts"] >= 1)  # the collapse ends in sustained contact
    n = scan["n_rebounds"]
    assert np.all(np.diff(n, axis=0) > 0)  # resolving further in means more rebounds (Zeno)
    np.testing.assert_array_equal(scan["outcome"], np.zeros_like(scan["outcome"]))  # FA throughout
    # the final velocities are the common one, m1 v0 / M, to the agglomeration threshold
    res = S.simultaneous(
        q12,
        q23,
        SIM,
        st * q12.stokes_velocity,
        masses=case.particle_masses,
        options=S.SimultaneousOptions(zeno_threshold=1e-8),
    )
    v0 = st * q12.stokes_velocity
    np.testing.assert_allclose(res.final_velocities / v0[:, None], 1.0 / 3.0, atol=1e-5)


def test_event_cap_is_reported_never_silent():
    case = LIB.case("hmu_cs_tk")
    p12, p23 = build_pairs(case, SIM)
    res = S.simultaneous(p12, p23, SIM, [1.5], masses=case.particle_masses, options=S.SimultaneousOptions(max_events=2))
    assert res.capped[0] and res.solver_status[0] != 0
    assert any("event cap" in m for m in res.messages)
    res = S.simultaneous(p12, p23, SIM, [1.5], masses=case.particle_masses, options=S.SimultaneousOptions(t_max=0.5))
    assert res.solver_status[0] == 1 and any("time limit" in m for m in res.messages)


def test_tighter_tolerance_converges_to_reference():
    case = LIB.case("hmu_cs_tk")
    rows = analysis_simultaneous.work_precision(
        case,
        [3.0, 6.0],
        methods=("LSODA",),
        rtols=(1e-5, 1e-9),
        reference=S.SimultaneousOptions(method="Radau", rtol=1e-11, atol=1e-14),
    )
    assert rows[1]["error"] < 1e-7 < rows[0]["error"] * 1e3
    assert rows[1]["error"] < rows[0]["error"]
    assert all(r["outcome_mismatches"] == 0 for r in rows)
    # each row's CPU per collision is a mean of runs with the precision it reached beside it
    # (the rule's budget is the row's CPU: the 2 collisions of each run)
    rule = analysis_simultaneous.WORK_PRECISION_TIMING
    for r in rows:
        assert rule.min_runs <= r["timed_runs"] <= rule.max_runs and r["cpu_per_collision"] > 0
        spent = r["cpu_per_collision"] * 2 * r["timed_runs"] >= rule.budget_s * (1 - 1e-12)
        if r["timed_runs"] == 1:  # one run: its precision undecided, and only where it used the budget
            assert np.isnan(r["cpu_per_collision_relative_error"]) and spent
        else:
            assert 0 <= r["cpu_per_collision_relative_error"] < 1
            assert r["cpu_per_collision_relative_error"] <= rule.precision or r["timed_runs"] == rule.max_runs or spent


def test_bad_options_and_config_name_the_key():
    with pytest.raises(CradleInputError, match="rtol"):
        S.SimultaneousOptions(rtol=2.0)
    with pytest.raises(CradleInputError, match="method"):
        S.SimultaneousOptions(method="Euler")
    with pytest.raises(CradleInputError, match="zeno_threshold"):
        S.SimultaneousOptions(zeno_threshold=-1)
    with pytest.raises(CradleInputError, match="simultaneous.n_grid"):
        config_simultaneous.check_config({"n_grid": 1})
    with pytest.raises(CradleInputError, match="simultaneous.bogus"):
        config_simultaneous.check_config({"bogus": 1})
    with pytest.raises(CradleInputError, match="velocity"):
        S.simultaneous_three_body(LIB.case("hmu_cs_tk"), "simultaneous", [-1.0])
    with pytest.raises(CradleInputError, match="solver"):
        cradle.collide(LIB.case("hmu_cs_tk"), "simultaneous", [0.3], solver="ode")


def test_cli_collide_with_simultaneous_model():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "cradle",
            "collide",
            "--case",
            "hmu_cs_tk",
            "--velocity",
            "0.3",
            "1.5",
            "--model",
            "simultaneous",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    rows = json.loads(out.stdout)
    assert [r["outcome"] for r in rows] == ["FA", "FS"]
    assert all(r["model"] == "simultaneous" and r["status"] == "ok" for r in rows)


def _transitions(seq, st):
    """(St, outcome after) of each change of ``seq``, at the St_c of the pair that separates there."""
    out = []
    for before, after in itertools.pairwise(seq):
        pair = "12" if before in ("FA", "NC") and after in ("RNC", "FS") else "23"
        out.append((st[0] if pair == "12" else st[1], after))
    return sorted(out)


def _row(
    series_full,
    sim_full,
    st_s=(5.0, 5.2),
    st_m=(5.05, 5.25),
    spread=((4.8, 5.3), (5.0, 5.4)),
    exp=("FA", "RNC", "FS"),
    rng=(1.0, 3.0),
    cont_full=None,
    st_c=None,
):
    """A compare_with_series row; the continuous-gap series equals the series unless given."""
    cont_full = series_full if cont_full is None else cont_full
    st_c = st_s if st_c is None else st_c
    return dict(
        case="x",
        label="x",
        series_full=tuple(series_full),
        simultaneous_full=tuple(sim_full),
        continuous_full=tuple(cont_full),
        series_in_range=tuple(series_full[:1]),
        simultaneous_in_range=tuple(sim_full[:1]),
        continuous_in_range=tuple(cont_full[:1]),
        series_st_c12=st_s[0],
        series_st_c23=st_s[1],
        simultaneous_st_c12=st_m[0],
        simultaneous_st_c23=st_m[1],
        continuous_st_c12=st_c[0],
        continuous_st_c23=st_c[1],
        series_st_c12_p_gt_range=spread[0],
        series_st_c23_p_gt_range=spread[1],
        continuous_st_c12_p_gt_range=spread[0],
        continuous_st_c23_p_gt_range=spread[1],
        experimental=exp,
        series_transitions=_transitions(series_full, st_s),
        simultaneous_transitions=_transitions(sim_full, st_m),
        continuous_transitions=_transitions(cont_full, st_c),
        st_exp_min=rng[0],
        st_exp_max=rng[1],
        st_range=(0.1, 1000.0),
    )


def test_claim_verdict_follows_the_numbers():
    same = _row(("FA", "RNC", "FS"), ("FA", "RNC", "FS"))
    assert report_simultaneous.simultaneous_claim_verdict([same]).verdict == "holds"
    # same sequence, but St_c and the window edges move beyond the p_gt allowance
    moved = _row(("FA", "RNC", "FS"), ("FA", "RNC", "FS"), st_m=(3.0, 4.0))
    assert report_simultaneous.simultaneous_claim_verdict([moved]).verdict == "does not hold"
    assert report_simultaneous.simultaneous_claim_verdict([same, moved]).verdict == "partly"
    # St_c within the allowance, but another sequence (an NC window instead of RNC): one part holds
    reordered = _row(("FA", "RNC", "FS"), ("FA", "NC", "FS"), st_m=(5.1, 5.05))
    assert report_simultaneous.simultaneous_claim_verdict([reordered]).verdict == "partly"
    changed = _row(("FA", "RNC", "FS"), ("FA", "NC", "FS"), st_m=(9.0, 4.0))
    assert report_simultaneous.simultaneous_claim_verdict([changed]).verdict == "does not hold"
    # a window edge is judged by how far that edge moves over the p_gt range: an FS -> NC edge at
    # St 500 that moves 20 beside a p_gt spread of 30 is kept, beside the St_c spread (0.3) it is not
    late = _row(("FA", "RNC", "FS", "NC"), ("FA", "RNC", "FS", "NC"))
    late["continuous_transitions"] = [(5.0, "RNC"), (5.2, "FS"), (500.0, "NC")]
    late["simultaneous_transitions"] = [(5.0, "RNC"), (5.2, "FS"), (520.0, "NC")]
    edges = [[(4.9, "RNC"), (5.1, "FS"), (470.0, "NC")], [(5.1, "RNC"), (5.3, "FS"), (530.0, "NC")]]
    assert report_simultaneous._windows_kept(late, "continuous", "simultaneous") == (False, 20.0)
    late["continuous_transitions_p_gt_range"] = edges
    assert report_simultaneous._edge_allowances(late, "continuous") == pytest.approx([0.1, 0.1, 30.0])
    assert report_simultaneous._windows_kept(late, "continuous", "simultaneous") == (True, 20.0)
    # the whole shift comes from the gap bookkeeping: treating both films at once changes nothing
    bookkeeping = _row(("FA", "RNC", "FS"), ("FA", "RNC", "FS"), st_m=(3.0, 4.0), st_c=(3.0, 4.0))
    claim = report_simultaneous.simultaneous_claim_verdict([bookkeeping])
    assert claim.verdict == "holds"
    assert "100 % to the gap bookkeeping and 0 % to simultaneity" in claim.explanation
    assert report_simultaneous.simultaneous_claim_verdict([]).verdict == "not yet decidable"


def test_attribution_arithmetic():
    """The two parts add up to the total shift; each is the difference of its own two models."""
    a = analysis_simultaneous.attribute_shift(5.0, 5.5, 4.0)
    assert a == {"total": -1.0, "bookkeeping": 0.5, "simultaneity": -1.5}
    b = analysis_simultaneous.attribute_shift(5.0, math.nan, 4.0)
    assert b["total"] == -1.0 and math.isnan(b["bookkeeping"]) and math.isnan(b["simultaneity"])
    # St_c,1-2: 5 -> 6 -> 8 (bookkeeping 1, simultaneity 2); St_c,2-3: 5.2 -> 5.2 -> 4.2 (simultaneity -1)
    r = _row(("FA", "RNC", "FS"), ("FA", "RNC", "FS"), st_m=(8.0, 4.2), st_c=(6.0, 5.2))
    sh = report_simultaneous.shifts(r)
    assert sh["12"] == {"total": 3.0, "bookkeeping": 1.0, "simultaneity": 2.0}
    assert sh["23"]["bookkeeping"] == 0.0 and sh["23"]["simultaneity"] == pytest.approx(-1.0)
    r.update(viscosity_cP=5120.0, paper_predicted=("FA",), flagged=0)
    import csv
    import io

    (csv_row,) = csv.DictReader(io.StringIO(report_simultaneous.table_csv([r])))
    assert float(csv_row["bookkeeping_shift_12"]) == 1.0 and float(csv_row["simultaneity_shift_12"]) == 2.0
    assert float(csv_row["simultaneity_shift_23"]) == pytest.approx(-1.0)
    # |1| + |0| to the bookkeeping, |2| + |-1| to simultaneity: 25 % and 75 % of 4
    claim = report_simultaneous.simultaneous_claim_verdict([r])
    assert "(4 in St), 25 % to the gap bookkeeping and 75 % to simultaneity" in claim.explanation
    assert "largest bookkeeping shift is 1 (x St_c,1-2)" in claim.explanation


def test_windows_from_a_trace():
    from cradle.analysis.windows import windows_from_changes

    wins = windows_from_changes("FA", [(4.1, "NC"), (17.1, "FS")], 0.1, 1000.0)
    assert wins == [("FA", 0.1, 4.1), ("NC", 4.1, 17.1), ("FS", 17.1, 1000.0)]
    assert windows_from_changes("FS", [], 0.1, 1000.0) == [("FS", 0.1, 1000.0)]


def test_towards_experiment():
    # St_c moving into the experimental St range [1, 3] is a move towards the experiment
    assert (
        report_simultaneous.towards_experiment(_row(("FA", "RNC", "FS"), ("FA", "RNC", "FS"), st_m=(2.0, 2.5))) == "yes"
    )
    assert (
        report_simultaneous.towards_experiment(_row(("FA", "RNC", "FS"), ("FA", "RNC", "FS"), st_m=(9.0, 9.5))) == "no"
    )
    r = _row(("FA", "RNC", "FS"), ("FA", "RNC", "FS"), st_m=(5.0, 5.2))
    assert report_simultaneous.towards_experiment(r) == "same"
    # a sequence that matches the experiment in range wins outright
    r = _row(("FA", "NC"), ("FA", "RNC", "FS"))
    r["simultaneous_in_range"] = ("FA", "RNC", "FS")
    assert report_simultaneous.towards_experiment(r) == "yes"


def test_row_json_round_trip():
    r = _row(("FA", "RNC", "FS"), ("FA", "RNC", "FS"), st_m=(math.nan, 2.0))
    r.update(paper_predicted=("FA",), series_transitions=[(5.0, "RNC")], simultaneous_transitions=[])
    back = report_simultaneous.row_from_json(json.loads(json.dumps(report_simultaneous.row_to_json(r))))
    assert math.isnan(back["simultaneous_st_c12"]) and back["series_full"] == ("FA", "RNC", "FS")
    assert back["series_transitions"] == [(5.0, "RNC")]
    assert back["continuous_full"] == ("FA", "RNC", "FS") and back["continuous_st_c23"] == 5.2


def test_the_charts_compiled_reference_is_scipys_radau_to_roundoff():
    """The work-precision chart's reference (the compiled Radau lane) against scipy's Radau at the
    same tolerances: e_w far below the chart's smallest error (~2e-12), the same outcomes."""
    case = LIB.case("hmu_cs_tk")
    p12, p23 = build_pairs(case, SIM)
    ref = analysis_simultaneous.REFERENCE_OPTIONS
    assert ref.method == "compiled_radau"
    v = np.array([1.0, 4.2, 15.0]) * p12.stokes_velocity
    kw = dict(masses=case.particle_masses)
    compiled = S.simultaneous(p12, p23, SIM, v, options=ref, **kw)
    scipy_radau = S.simultaneous(
        p12, p23, SIM, v, options=S.SimultaneousOptions(method="Radau", rtol=ref.rtol, atol=ref.atol), **kw
    )
    assert np.array_equal(compiled.outcome, scipy_radau.outcome)
    for a, b in ((compiled.e_w12, scipy_radau.e_w12), (compiled.e_w23, scipy_radau.e_w23)):
        assert np.max(np.abs(a - b)) < 1e-13
