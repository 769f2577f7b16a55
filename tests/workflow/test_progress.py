"""Progress of long loops (cradle.progress): rate and time left computed right, lines at a bounded
rate, chunked runs equal to one-call runs, and a workflow job's progress in its rule log only."""

from __future__ import annotations

import io
import itertools
import logging
import math
import re
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import cradle.progress
from cradle.config.study import load_studies
from cradle.progress import Progress, chunks, counting, format_duration, track
from cradle.runner.study import run_part


class FakeClock:
    """A clock that moves only when told to (``advance``), counting how often it is read."""

    def __init__(self, t: float = 100.0):
        self.t = t
        self.reads = 0

    def __call__(self) -> float:
        self.reads += 1
        return self.t

    def advance(self, dt: float) -> None:
        self.t += dt


class Lines(logging.Handler):
    def __init__(self):
        super().__init__()
        self.lines: list[str] = []

    def emit(self, record):
        self.lines.append(record.getMessage())


@pytest.fixture
def logger():
    log = logging.getLogger("cradle.test_progress")
    handler = Lines()
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    log.propagate = False
    yield log, handler.lines
    log.removeHandler(handler)


def test_rate_and_time_left_from_a_fake_clock(logger):
    log, lines = logger
    clock = FakeClock()
    p = Progress("job", total=100, unit="lanes", interval=5.0, logger=log, clock=clock)
    with p:
        for _ in range(4):  # 4 s at 10 lanes/s: under the interval, no line yet
            clock.advance(1.0)
            p.advance(10)
        assert lines == ["job: 100 lanes to do"]
        clock.advance(1.0)
        p.advance(10)  # t = 5 s, 50 done: 10 lanes/s, 50 left -> 5 s
        assert p.rate() == pytest.approx(10.0) and p.eta() == pytest.approx(5.0)
        assert lines[-1] == "job: 50/100 lanes (50%), 10 lanes/s, 5.0 s left"
        clock.advance(15.0)
        p.advance(25)  # t = 20 s, 75 done: 3.75 lanes/s, 25 left -> 6.67 s
        assert p.eta() == pytest.approx(25 / 3.75)
        assert lines[-1] == "job: 75/100 lanes (75%), 3.75 lanes/s, 6.7 s left"
        clock.advance(80.0)
        p.advance(25)
    assert lines[-1] == "job: 100 lanes in 1 min 40 s, 1 lanes/s"
    assert len(lines) == 4


def test_lines_are_throttled_to_one_per_interval(logger):
    log, lines = logger
    clock = FakeClock()
    with Progress("fast", total=100_000, unit="lanes", interval=5.0, logger=log, clock=clock) as p:
        for _ in range(100_000):  # 100 s in steps of 1 ms
            clock.advance(0.001)
            p.advance()
    between = lines[1:-1]
    # one line per 5 s of the 100 s, the last one falling on the end (logged as the end line instead)
    assert len(between) == 19
    assert [int(re.match(r"fast: (\d+)/", s).group(1)) for s in between] == [5000 * k for k in range(1, 20)]
    assert lines[0] == "fast: 100000 lanes to do" and lines[-1].startswith("fast: 100000 lanes in 1 min 40 s")


def test_slow_rate_and_unknown_total(logger):
    log, lines = logger
    clock = FakeClock()
    with Progress("trace", total=None, unit="speeds", interval=5.0, logger=log, clock=clock) as p:
        clock.advance(30.0)
        p.advance(3)  # 10 s per speed
        assert math.isnan(p.eta())
    assert lines[0] == "trace: speeds (number not known in advance)"
    assert lines[1] == "trace: 3 speeds so far, 10 s per speed"
    assert lines[2] == "trace: 3 speeds in 30 s, 10 s per speed"


def test_a_loop_stopped_early_says_so(logger):
    log, lines = logger
    clock = FakeClock()
    with pytest.raises(RuntimeError), Progress("job", total=10, unit="cases", logger=log, clock=clock) as p:
        p.advance(3)
        raise RuntimeError("boom")
    assert lines[-1].endswith("(stopped at 3 of 10)")


def test_silent_logger_costs_no_clock_read_per_item():
    log = logging.getLogger("cradle.test_progress.silent")
    log.setLevel(logging.WARNING)
    clock = FakeClock()
    with Progress("quiet", total=1000, logger=log, clock=clock) as p:
        for _ in range(1000):
            p.advance()
    assert p.done == 1000 and clock.reads <= 1 and p.lines == 0  # the start time only, none per item


def test_format_duration():
    assert format_duration(4.25) == "4.2 s"
    assert format_duration(42.4) == "42 s"
    assert format_duration(185) == "3 min 05 s"
    assert format_duration(7440) == "2 h 04 min"
    assert format_duration(float("nan")) == "?"


def test_track_and_counting(logger):
    log, lines = logger
    clock = FakeClock()
    seen = list(track(["a", "b", "c"], "cases", "cases", logger=log, clock=clock))
    assert seen == ["a", "b", "c"] and lines[0] == "cases: 3 cases to do" and lines[-1].startswith("cases: 3 cases in")
    p = Progress("eval", None, "speeds", logger=log, clock=clock).start()
    f = counting(lambda st: np.asarray(st) * 2, p)
    f(np.arange(5))
    f(1.0)
    assert p.done == 6


def test_chunks_cover_the_range_and_grow_to_the_target(logger):
    """Work that takes 0.1 s per item: the first chunk is small, later ones take ~target_s each."""
    log, _ = logger
    clock = FakeClock()
    p = Progress("chunked", 500, "lanes", logger=log, clock=clock)
    slices = []
    for sl in chunks(500, p, target_s=2.0, first=1):
        slices.append((sl.start, sl.stop))
        clock.advance(0.1 * (sl.stop - sl.start))
    assert slices[0] == (0, 1)
    assert all(a[1] == b[0] for a, b in itertools.pairwise(slices)) and slices[-1][1] == 500
    assert p.done == 500
    sizes = [b - a for a, b in slices]
    assert all(s == 20 for s in sizes[1:-1])  # 2 s / 0.1 s per item
    # work too fast to time: the rest in one go
    fast = Progress("fast", 10_000, "lanes", logger=log, clock=FakeClock())
    assert [(s.start, s.stop) for s in chunks(10_000, fast, first=1)] == [(0, 1), (1, 10_000)]


STUDY = {
    "cases": ["lmu_cs_tn"],
    "models": ["current"],
    "solver": "ode",
    "p_gt_Pa": [5.5e8],
    "velocity_m_s": {"min": 0.05, "max": 2.0, "count": 7, "spacing": "log"},
}


def _spec():
    study = load_studies({"studies": {"s": STUDY}})["s"]
    return study.job_spec(*study.jobs()[0])


def test_a_chunked_sweep_job_equals_a_one_call_job(monkeypatch):
    """Lanes are independent: the ODE job run one lane per call gives the dataset of one call."""
    import cradle.runner.study as study_mod

    spec = _spec()
    monkeypatch.setattr(study_mod, "chunks", lambda n, progress: iter([slice(0, n)]))
    whole, _ = run_part(spec)
    calls = []

    def one_by_one(n, progress):
        for i in range(n):
            calls.append(i)
            yield slice(i, i + 1)
            progress.advance(1)

    monkeypatch.setattr(study_mod, "chunks", one_by_one)
    chunked, _ = run_part(spec)
    assert calls == list(range(7))
    for name in whole.data_vars:
        np.testing.assert_array_equal(chunked[name].values, whole[name].values, err_msg=name)


def test_a_sweep_job_logs_progress_to_its_rule_log_and_not_to_the_terminal(tmp_path, capfd, monkeypatch):
    """The workflow's sweep script, run as Snakemake runs it (run of workflow/scripts/_helpers.py): progress
    lines with done/total, rate and time left in the rule log, nothing on stdout/stderr."""
    import json

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "workflow" / "scripts"))
    try:
        import sweep
    finally:
        sys.path.pop(0)
    from _helpers import run

    class Params(SimpleNamespace):
        def items(self):
            return vars(self).items()

    log_path = tmp_path / "logs" / "part.log"
    job = SimpleNamespace(
        params=Params(spec=json.dumps(_spec())), log=[str(log_path)], output=[str(tmp_path / "part.nc")], rule="sweep"
    )
    monkeypatch.setattr(cradle.progress, "DEFAULT_INTERVAL", 0.0)  # a line at every chunk: the middle lines show
    run(sweep.main, job)
    text = log_path.read_text()
    assert re.search(r"cradle\.progress: sweep s lmu_cs_tn p0_v0: 7 lanes to do", text)
    assert re.search(
        r"sweep s lmu_cs_tn p0_v0: \d/7 lanes \(\d+%\), [\d.e+]+ (lanes/s|s per lane), [\d.]+ s left", text
    )
    assert re.search(r"sweep s lmu_cs_tn p0_v0: 7 lanes in [\d.]+ s", text)
    out, err = capfd.readouterr()
    assert "lanes" not in out + err and "cradle.progress" not in out + err


class _Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.mark.parametrize("tty", [True, False])
def test_the_command_line_shows_progress_on_a_terminal_only(monkeypatch, capsys, tty):
    from cradle.cli import main

    err = _Terminal() if tty else io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    assert main(["collide", "--case", "lmu_cs_tn", "--velocity", "0.5", "1.0", "2.0"]) == 0
    out = capsys.readouterr().out
    assert out.count("v0=") == 3  # the results, on stdout either way
    lines = err.getvalue().splitlines()
    if tty:
        assert lines[0] == "cradle: collide lmu_cs_tn current (closed_form): 3 speeds to do"
        assert re.fullmatch(r"cradle: collide lmu_cs_tn current \(closed_form\): 3 speeds in [\d.]+ s, .*", lines[-1])
    else:
        assert lines == []
    assert logging.getLogger("cradle").handlers == []  # the command leaves no handler behind
