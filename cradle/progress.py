"""Progress of a long loop, logged at a bounded rate: done/total, rate and time left.

One reporter for every long job (sweep lanes, uncertainty box points, calibration cases,
work-precision problems, ...)::

    with Progress("uncertainty table2", total=len(cases), unit="cases") as progress:
        for case in cases:
            ...
            progress.advance()

It logs through the ``cradle.progress`` logger at INFO: one line at the start, one at the
end, and in between at most one line every ``interval`` seconds, each with done/total, the
rate and the time left at that rate. Where the loop runs inside a compiled kernel,
:func:`chunks` cuts the work into pieces the Python side reports one by one, each sized
from the measured rate to take about ``target_s`` seconds.

Where the lines go is the caller's choice, by the ordinary logging machinery: a workflow
job routes the ``cradle`` loggers into its rule log (``workflow/scripts/_helpers.py``), the
``cradle`` command line shows them on a terminal, and a library user who configures no
logging sees nothing. When the logger would drop INFO records, :meth:`Progress.advance`
only counts (no clock read, no formatting).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Iterator
from typing import Self

import numpy as np

#: The logger every progress line goes to (a child of ``cradle``, so routed with it).
LOGGER = logging.getLogger("cradle.progress")

#: Seconds between two progress lines of one loop (start and end lines aside).
DEFAULT_INTERVAL = 5.0


def format_duration(seconds: float) -> str:
    """``42 s``, ``3 min 05 s``, ``2 h 04 min``; ``?`` when unknown."""
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = round(seconds)
    if s < 60:
        return f"{seconds:.1f} s" if seconds < 10 else f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


def _rate_text(rate: float, unit: str) -> str:
    if not math.isfinite(rate):
        return f"? {unit}/s"
    if rate >= 1 or rate == 0:
        return f"{rate:.3g} {unit}/s"
    return f"{1 / rate:.3g} s per {unit.rstrip('s') or unit}"


class Progress:
    """Counts work done on ``total`` items and logs it at a bounded rate.

    Parameters
    ----------
    label
        What the loop is, at the head of each line (``"sweep table2 hmu_cs_tk p0_v0"``).
    total
        Items to do (lanes, points, cases, problems); ``None`` where it is not known in advance
        (a bisection's evaluations): the lines then give the count and the rate only.
    unit
        The items' name, plural (``"lanes"``).
    interval
        At most one line per ``interval`` seconds between the start and end lines
        (default :data:`DEFAULT_INTERVAL`).
    logger
        Where the lines go (default :data:`LOGGER`).
    clock
        Seconds, monotonic (``time.monotonic``; a fake one in tests).
    """

    def __init__(
        self,
        label: str,
        total: int | None,
        unit: str = "items",
        interval: float | None = None,
        logger: logging.Logger | None = None,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.label = label
        self.total = None if total is None else max(int(total), 0)
        self.unit = unit
        self.interval = float(DEFAULT_INTERVAL if interval is None else interval)
        self.logger = logger if logger is not None else LOGGER
        self.clock = clock
        self.done = 0
        self.lines = 0
        self._start = None
        self._last_line = None
        self._closed = False
        self._enabled = self.logger.isEnabledFor(logging.INFO)

    # ------------------------------------------------------------------ numbers

    @property
    def elapsed(self) -> float:
        return 0.0 if self._start is None else self.clock() - self._start

    def rate(self, now: float | None = None) -> float:
        """Items per second so far (NaN before any time has passed)."""
        if self._start is None:
            return math.nan
        dt = (self.clock() if now is None else now) - self._start
        return self.done / dt if dt > 0 else math.nan

    def eta(self, now: float | None = None) -> float:
        """Seconds left at the rate so far (NaN while the rate is unknown or zero)."""
        if self.total is None:
            return math.nan
        r = self.rate(now)
        if not (math.isfinite(r) and r > 0):
            return 0.0 if self.done >= self.total else math.nan
        return max(self.total - self.done, 0) / r

    def status(self, now: float | None = None) -> str:
        """The progress line (without the logger's prefix)."""
        now = self.clock() if now is None else now
        rate = _rate_text(self.rate(now), self.unit)
        if self.total is None:
            return f"{self.label}: {self.done} {self.unit} so far, {rate}"
        pct = f" ({100 * self.done / self.total:.0f}%)" if self.total else ""
        return f"{self.label}: {self.done}/{self.total} {self.unit}{pct}, {rate}, {format_duration(self.eta(now))} left"

    # ------------------------------------------------------------------ reporting

    def start(self) -> Self:
        if self._start is None:
            self._start = self._last_line = self.clock()
            if self._enabled:
                todo = "to do" if self.total is not None else "(number not known in advance)"
                self._emit(f"{self.label}: {'' if self.total is None else str(self.total) + ' '}{self.unit} {todo}")
        return self

    def advance(self, n: int = 1) -> None:
        """``n`` more items done; logs a line when ``interval`` has passed since the last one."""
        self.done += n
        if not self._enabled:
            return
        if self._start is None:
            self.start()
        now = self.clock()
        if now - self._last_line >= self.interval and (self.total is None or self.done < self.total):
            self._last_line = now
            self._emit(self.status(now))

    def close(self) -> None:
        """The end line: items done, time taken, mean rate."""
        if self._closed:
            return
        self._closed = True
        if not self._enabled:
            return
        if self._start is None:
            self.start()
        now = self.clock()
        short = "" if self.total is None or self.done >= self.total else f" (stopped at {self.done} of {self.total})"
        self._emit(
            f"{self.label}: {self.done} {self.unit} in {format_duration(now - self._start)}, "
            f"{_rate_text(self.rate(now), self.unit)}{short}"
        )

    def _emit(self, message: str) -> None:
        self.lines += 1
        self.logger.info(message)

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()


def track(items, label: str, unit: str = "items", total: int | None = None, **kwargs) -> Iterator:
    """``items`` one by one, each counted done when the loop asks for the next (a :class:`Progress`)."""
    if total is None:
        items = list(items)
        total = len(items)
    with Progress(label, total, unit, **kwargs) as progress:
        for item in items:
            yield item
            progress.advance()


def counting(evaluate: Callable, progress: Progress) -> Callable:
    """``evaluate`` (items -> results, as a bisection calls it) counting its items done in ``progress``."""

    def counted(items, *args, **kwargs):
        out = evaluate(items, *args, **kwargs)
        progress.advance(int(np.size(items)))
        return out

    return counted


def chunks(total: int, progress: Progress, target_s: float = 2.0, first: int = 1) -> Iterator[slice]:
    """Slices of ``range(total)`` for a loop whose items run in one compiled call per slice.

    The first slice has ``first`` items; each later one is sized from the rate of the one
    before to take about ``target_s`` seconds (at least one item, at least as large as the
    last slice while that one took under ``target_s / 4``), so a fast kernel runs in two or
    three calls and a slow one reports every few seconds. Each slice is counted done in
    ``progress`` when the loop asks for the next.
    """
    start, size = 0, max(int(first), 1)
    clock = progress.clock
    while start < total:
        stop = min(start + size, total)
        t0 = clock()
        yield slice(start, stop)
        dt = clock() - t0
        n = stop - start
        progress.advance(n)
        start = stop
        if dt <= 0:
            size = total  # too fast to time: the rest in one go
        else:
            size = max(int(n * target_s / dt), n if dt < target_s / 4 else 1, 1)


__all__ = ["DEFAULT_INTERVAL", "LOGGER", "Progress", "chunks", "counting", "format_duration", "track"]
