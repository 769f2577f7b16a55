"""Timing a computation until its own precision is met: the rule of the work-precision charts.

A timing is the mean of repeated runs of the same computation. Runs are added until the relative
standard error of that mean (sample standard deviation / sqrt(n) / mean) is at most the rule's
``precision``, within a minimum and a maximum count and a time budget: a cheap computation is
repeated until its mean is known to the stated fraction, an expensive one stops at the minimum
count once its runs have used the budget. The precision reached is returned with the timing, so
that a dataset can store it beside each timing; with one run it is undecided (NaN).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from cradle.errors import CradleInputError
from cradle.physics.inputs import integer


@dataclass(frozen=True)
class TimingRule:
    """When the repeated runs of one timing stop.

    After ``min_runs`` runs, as soon as the relative standard error of their mean is at most
    ``precision``, or their total time has reached ``budget_s``; after ``max_runs`` runs in any case.
    ``key`` names the setting in errors (its config path).
    """

    precision: float = 0.05
    min_runs: int = 2
    max_runs: int = 5
    budget_s: float = 0.2

    def check(self, key: str = "timing") -> TimingRule:
        """The rule itself; a setting out of range is a :class:`CradleInputError` naming it under ``key``."""
        p = self.precision
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0 < p < 1:
            raise CradleInputError(f"{key}.precision", f"must be a number in (0, 1), got {p!r}")
        for name in ("max_runs", "min_runs"):
            integer(f"{key}.{name}", getattr(self, name), minimum=1)
        if self.max_runs < self.min_runs:
            raise CradleInputError(f"{key}.max_runs", f"must be >= min_runs ({self.min_runs}), got {self.max_runs!r}")
        b = self.budget_s
        if isinstance(b, bool) or not isinstance(b, (int, float)) or not (b >= 0 and math.isfinite(b)):
            raise CradleInputError(f"{key}.budget_s", f"must be a finite number >= 0 (seconds), got {b!r}")
        return self


@dataclass(frozen=True)
class Timing:
    """One timing: the mean of ``runs`` runs (s) and the relative standard error of that mean."""

    mean_s: float
    relative_error: float
    runs: int


def relative_standard_error(times) -> float:
    """Sample standard deviation of ``times`` / sqrt(n) / their mean; NaN for fewer than two."""
    n = len(times)
    if n < 2:
        return math.nan
    mean = sum(times) / n
    if mean <= 0:
        return math.nan
    var = sum((t - mean) ** 2 for t in times) / (n - 1)
    return math.sqrt(var / n) / mean


def repeat_until_precise(run_once: Callable[[], tuple[Any, float]], rule: TimingRule) -> tuple[Any, Timing]:
    """Call ``run_once`` (returning (result, seconds)) until ``rule`` stops it: (first result, timing)."""
    result, seconds = run_once()
    times = [float(seconds)]
    while len(times) < rule.max_runs:
        if len(times) >= rule.min_runs and (
            sum(times) >= rule.budget_s or relative_standard_error(times) <= rule.precision
        ):
            break
        times.append(float(run_once()[1]))
    return result, Timing(sum(times) / len(times), relative_standard_error(times), len(times))


def time_call(fn: Callable[[], Any], rule: TimingRule, warmup: bool = False) -> tuple[Any, Timing]:
    """Wall time of ``fn()`` under ``rule`` (:func:`repeat_until_precise`): (its result, timing).

    Every run is timed, the first included, so the run that gives the result is also a sample;
    ``warmup``: one untimed call first (for a first call that pays a one-off cost, such as
    starting threads), whose result is returned.
    """
    first: list[Any] = []
    if warmup:
        first.append(fn())

    def run_once():
        t0 = time.perf_counter()
        out = fn()
        return out, time.perf_counter() - t0

    result, timing = repeat_until_precise(run_once, rule)
    return (first[0] if first else result), timing


def best_of(fn: Callable[[], Any], repeats: int = 3, budget_s: float = math.inf) -> tuple[Any, float, int]:
    """(result, fastest wall time, timed runs) of ``fn()``: the rule of the bench's speed figures.

    One untimed call first (imports, a compile, the thread pool), then up to ``repeats`` timed runs
    while their total stays under ``budget_s`` (at least one). The fastest run is the figure least
    disturbed by other work on the machine; its noise is not estimated."""
    result = fn()
    times: list[float] = []
    while len(times) < max(1, repeats) and (not times or sum(times) < budget_s):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return result, min(times), len(times)
