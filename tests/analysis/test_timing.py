"""The timing rule of the work-precision charts: runs repeated until the mean's relative standard
error meets the stated precision, within a minimum and maximum count and a time budget."""

import math

import pytest

import cradle.analysis.timing as timing
from cradle.analysis.timing import TimingRule, relative_standard_error, repeat_until_precise
from cradle.analysis.workprecision import WorkPrecisionSpec
from cradle.errors import CradleInputError


def scripted(durations):
    """run_once returning (call number, next duration): the rule sees these seconds."""
    it = iter(durations)
    calls = []

    def run_once():
        calls.append(1)
        return len(calls), next(it)

    return run_once, calls


def test_relative_standard_error_closed_form():
    # mean 2, sample sd sqrt(2), se sqrt(2)/sqrt(2) = 1 -> 0.5
    assert relative_standard_error([1.0, 3.0]) == pytest.approx(0.5, rel=1e-15)
    # 1, 2, 3: mean 2, sample variance 1, se 1/sqrt(3)
    assert relative_standard_error([1.0, 2.0, 3.0]) == pytest.approx(1 / math.sqrt(3) / 2, rel=1e-15)
    assert math.isnan(relative_standard_error([1.0]))
    assert relative_standard_error([0.25, 0.25]) == 0.0


def test_stops_once_precise_and_returns_the_first_result():
    run_once, calls = scripted([2**-6, 2**-6, 1.0])
    result, t = repeat_until_precise(run_once, TimingRule(precision=0.05, min_runs=2, max_runs=5, budget_s=10.0))
    assert (result, t.runs, t.mean_s, t.relative_error, len(calls)) == (1, 2, 2**-6, 0.0, 2)


def test_noisy_runs_stop_at_the_maximum_count_with_the_precision_reached():
    durations = [0.01, 0.02, 0.01, 0.02, 0.01, 0.02, 0.01]
    run_once, calls = scripted(durations)
    _, t = repeat_until_precise(run_once, TimingRule(precision=0.01, min_runs=2, max_runs=5, budget_s=10.0))
    five = durations[:5]
    assert t.runs == 5 == len(calls)
    assert t.mean_s == pytest.approx(sum(five) / 5, rel=1e-15)
    mean = sum(five) / 5
    sd = math.sqrt(sum((x - mean) ** 2 for x in five) / 4)
    assert t.relative_error == pytest.approx(sd / math.sqrt(5) / mean, rel=1e-12)
    assert t.relative_error > 0.01  # not met, and said so


def test_budget_stops_after_the_minimum_count():
    # two runs that disagree, but they already used the budget: no third run
    run_once, calls = scripted([0.5, 0.25, 0.5])
    _, t = repeat_until_precise(run_once, TimingRule(precision=0.01, min_runs=2, max_runs=5, budget_s=0.2))
    assert (t.runs, len(calls)) == (2, 2)
    assert t.relative_error == pytest.approx(relative_standard_error([0.5, 0.25]), rel=1e-15)
    # one run is allowed only where the rule says so; its precision is undecided
    run_once, calls = scripted([0.5, 0.5])
    _, t = repeat_until_precise(run_once, TimingRule(precision=0.01, min_runs=1, max_runs=5, budget_s=0.2))
    assert t.runs == 1 and math.isnan(t.relative_error)
    # under the budget, runs go on while the precision is undecided (one run) or not met: the rse of
    # (0.01, 0.02) is 1/3, of (0.01, 0.02, 0.015) 1/(2 sqrt 3) / 1.5 = 0.192 <= 0.2
    run_once, calls = scripted([0.01, 0.02, 0.015, 0.015, 0.015])
    _, t = repeat_until_precise(run_once, TimingRule(precision=0.2, min_runs=1, max_runs=5, budget_s=1.0))
    assert t.runs == 3
    assert t.relative_error == pytest.approx(0.005 / math.sqrt(3) / 0.015, rel=1e-12)


def test_time_call_times_every_run_and_not_the_warm_up(monkeypatch):
    clock = [0.0]  # binary fractions: exact sums
    monkeypatch.setattr(timing.time, "perf_counter", lambda: clock[0])
    durations = iter([2**-1, 2**-7, 2**-7])  # a slow first call (a one-off cost), then two equal runs
    calls = []

    def fn():
        calls.append(1)
        clock[0] += next(durations)
        return len(calls)

    result, t = timing.time_call(fn, TimingRule(precision=0.05, min_runs=2, max_runs=5, budget_s=1.0), warmup=True)
    assert (result, t.runs, t.mean_s, t.relative_error) == (1, 2, 2**-7, 0.0)


def test_best_of_is_the_fastest_timed_run_after_an_untimed_first_call(monkeypatch):
    clock = [0.0]  # binary fractions: exact sums
    monkeypatch.setattr(timing.time, "perf_counter", lambda: clock[0])
    durations = iter([2**-1, 2**-5, 2**-7, 2**-6, 2**-3])  # the first call (a compile) is not timed
    calls = []

    def fn():
        calls.append(1)
        clock[0] += next(durations)
        return len(calls)

    assert timing.best_of(fn, repeats=3) == (1, 2**-7, 3)
    # a budget stops the runs once their total reaches it (at least one run)
    clock[0], calls[:] = 0.0, []
    durations = iter([2**-1, 2**-2, 2**-3, 2**-4])
    assert timing.best_of(fn, repeats=3, budget_s=0.3) == (1, 2**-3, 2)


def test_bad_rules_name_their_setting():
    for kw, key in (
        (dict(precision=0.0), "timing.precision"),
        (dict(precision=True), "timing.precision"),
        (dict(min_runs=0), "timing.min_runs"),
        (dict(min_runs=3, max_runs=2), "timing.max_runs"),
        (dict(budget_s=-1.0), "timing.budget_s"),
        (dict(budget_s=math.inf), "timing.budget_s"),
    ):
        with pytest.raises(CradleInputError) as exc:
            TimingRule(**kw).check()
        assert exc.value.key == key
    for kw, key in (
        (dict(timing_precision=1.5), "timing_precision"),
        (dict(timing_min_runs=0), "timing_min_runs"),
        (dict(repeats=0), "repeats"),
        (dict(budget_s=-0.1), "budget_s"),
    ):
        with pytest.raises(CradleInputError) as exc:
            WorkPrecisionSpec(**kw)
        assert exc.value.key == key
    # fewer runs allowed than the minimum: that many, with one run's precision undecided
    rule = WorkPrecisionSpec(repeats=1, timing_min_runs=2).timing_rule
    assert (rule.min_runs, rule.max_runs) == (1, 1)


def test_the_study_warms_each_computation_once_per_process(monkeypatch):
    """An untimed warm-up is a one-off cost of the process (a kernel loaded, numba's threads
    started): the study pays it once per computation, not again for every problem."""
    import numpy as np

    import cradle.analysis.workprecision as wp
    from cradle.io.library import load_library

    warm_ups: list[int] = []
    real = wp.time_call

    def spy(fn, rule, warmup=False):
        result, t = real(fn, rule, warmup=warmup)
        if warmup:
            warm_ups.append(np.size(getattr(result, "v0", [])))
        return result, t

    monkeypatch.setattr(wp, "time_call", spy)
    spec = WorkPrecisionSpec(
        cases=("lmu_cs_tn",),
        stokes_factors=(1.001, 3.0),
        three_body_cases=(),
        methods=("compiled_dopri5",),
        rtols=(1e-3,),
        repeats=2,
    )
    parts = wp.run_work_precision(spec, library=load_library())
    n_problems = parts.coords["problem"][1].size
    assert n_problems == 4  # two pairs at two Stokes numbers
    # one warm-up each: the single closed-form call, the closed form over 10,000 lanes, the method
    assert sorted(warm_ups) == [1, 1, 10_000]
    lanes = parts.data_vars["closed_form_time_per_lane"][1]
    assert np.all(np.isfinite(lanes) & (lanes > 0))


def test_a_point_whose_first_run_used_the_budget_is_timed_once_with_its_precision_undecided():
    """With ``timing_min_runs`` 1 (the shipped default study) the budget stops a point after its first
    run; with a budget no run reaches, every point is timed at least twice and its precision decided.
    Errors and counts come from the first run either way, so they are the same."""
    import numpy as np

    from cradle.analysis.workprecision import run_work_precision
    from cradle.io.library import load_library

    def study(budget_s):
        spec = WorkPrecisionSpec(
            cases=("lmu_cs_tn",),
            stokes_factors=(3.0,),
            three_body_cases=(),
            methods=("compiled_dopri5",),
            rtols=(1e-5,),
            repeats=3,
            timing_min_runs=1,
            budget_s=budget_s,
        )
        return run_work_precision(spec, library=load_library()).data_vars

    once, repeated = study(1e-12), study(1e3)
    assert np.all(once["n_timed_runs"][1] == 1)
    assert np.all(np.isnan(once["wall_time_relative_error"][1]))
    assert np.all(repeated["n_timed_runs"][1] >= 2)
    assert np.all(np.isfinite(repeated["wall_time_relative_error"][1]))
    for name in ("error_e_w", "nfev", "status", "reference_e_w"):
        assert np.array_equal(once[name][1], repeated[name][1], equal_nan=True)
