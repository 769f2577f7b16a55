"""Lanes of a compiled kernel on a persistent pool of Python threads.

A batch of independent lanes is cut into fixed blocks; task k of T runs blocks k, k + T,
k + 2T, ... (interleaved, so lanes of very different cost, sorted along a speed axis, are shared
evenly), each task one call of a serial ``nogil`` kernel. The calling thread runs task 0 and the
pool's threads the others, all at once: the kernel releases the GIL.

Why not numba's ``parallel=True`` loops: a parallel driver is compiled again, with its whole
call tree, for every argument specialisation, and its parfor lowering is the costliest compile
of the closed-form group; the serial kernel is compiled once and serves one thread and many
alike. It also saves the parallel loop's start (tens of microseconds a call).

A lane's result depends only on the lane (the same machine code computes it, whichever thread,
block or task it falls in), so results are identical for every thread count. The threads are
those of :func:`cradle.solvers.compiled.threads.threads` (numba's thread count of the calling
thread); the pool is made on first use and again in a forked child (threads do not survive a
fork).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

from cradle.solvers.compiled.threads import configure

_lock = threading.Lock()
_pool: ThreadPoolExecutor | None = None
_pool_pid = -1
_pool_workers = 0


def _executor(workers: int) -> ThreadPoolExecutor:
    """The process's pool with at least ``workers`` threads (one made in a forked child anew)."""
    global _pool, _pool_pid, _pool_workers
    with _lock:
        if _pool is None or _pool_pid != os.getpid() or _pool_workers < workers:
            # a larger pool replaces a smaller one without shutting it down: another thread may be
            # submitting to it at this moment (its idle threads end when it is collected)
            _pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="cradle-lanes")
            _pool_pid, _pool_workers = os.getpid(), workers
        return _pool


def thread_count() -> int:
    """Threads a batch may use now (numba's thread count of the calling thread, see ``threads``)."""
    configure()
    import numba

    return numba.get_num_threads()


def run_tasks(kernel: Callable[..., object], tasks: int, *args) -> None:
    """``kernel(k, tasks, *args)`` for k = 0 .. tasks - 1, concurrently: task 0 on the calling
    thread, the others on the pool. Returns when all have finished; re-raises the first error."""
    if tasks <= 1:
        kernel(0, 1, *args)
        return
    pool = _executor(tasks - 1)
    futures = [pool.submit(kernel, k, tasks, *args) for k in range(1, tasks)]
    try:
        kernel(0, tasks, *args)
    finally:
        errors = [f.exception() for f in futures]  # waits for every task, even after an error here
    for e in errors:
        if e is not None:
            raise e


__all__ = ["run_tasks", "thread_count"]
