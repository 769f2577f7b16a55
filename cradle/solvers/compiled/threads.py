"""Threads of the compiled kernels (numba parallel loops): the threading layer and the count.

Importing this module does not import numba; :func:`configure` does, on first use.

* Threading layer: numba's fork-safe choice unless ``NUMBA_THREADING_LAYER`` is set. GNU
  OpenMP, numba's first choice where it is installed, aborts a process that forks after a
  parallel call (process pools, some subprocess launches). The fork-safe layer available
  here (numba's ``workqueue``) does not let two Python threads run parallel kernels at once.
* Thread count: every core numba sees, capped by ``OMP_NUM_THREADS`` where that is set
  (Snakemake sets it to a job's ``threads``, batch systems to the allocation) unless
  ``NUMBA_NUM_THREADS`` says otherwise; :func:`threads` sets it for one block of code.
"""

from __future__ import annotations

import os
from contextlib import contextmanager

_configured = False


def _threads_from_environment() -> int | None:
    if "NUMBA_NUM_THREADS" in os.environ:
        return None
    try:
        n = int(os.environ.get("OMP_NUM_THREADS", ""))
    except ValueError:
        return None
    return n if n >= 1 else None


def configure() -> None:
    """Choose the threading layer and the default thread count, once, before any parallel call."""
    global _configured
    if _configured:
        return
    import numba  # here, not at import time: processes without compiled kernels skip it

    if "NUMBA_THREADING_LAYER" not in os.environ:
        numba.config.THREADING_LAYER = "forksafe"
    n = _threads_from_environment()
    if n is not None:
        numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    _configured = True


@contextmanager
def threads(n: int | None):
    """Run the compiled kernels on at most ``n`` threads inside the block (None: the default).
    Yields the number of threads in use."""
    configure()
    import numba

    old = numba.get_num_threads()
    new = old if n is None else max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(new)
    try:
        yield new
    finally:
        numba.set_num_threads(old)


__all__ = ["configure", "threads"]
