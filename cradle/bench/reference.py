"""How fast this machine is: ``machine_reference_s``, a fixed single-core workload.

Timings taken on different machines of the same kind differ by 2x or more. ``cradle bench`` and
``tools/time_default_run.py`` print this figure at their start and end, and the performance page
shows every timing also as a multiple of it. The performance targets are set on a reference
machine on which the workload takes ``REFERENCE_MACHINE_S``; a target of X seconds there is
X * machine_reference_s / REFERENCE_MACHINE_S on a machine where it takes machine_reference_s.

The workload: a pure-Python loop, numpy exp/log over 2e6 points, twenty 300x300 LU solves; the
best of nine runs after a warm-up, with BLAS on one thread. It is the same workload, line for
line, as the machine-reference tool the targets were set with, so both print the same figure on
one machine. It runs in a fresh interpreter (:func:`measure`) so that BLAS is on one thread
whatever the calling process set up.

    python -m cradle.bench.reference         # prints: machine_reference_s 0.1480 s
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import subprocess
import sys
import time

import numpy as np

#: machine_reference_s on the machine on which the performance targets were set.
REFERENCE_MACHINE_S = 0.15


def workload() -> float:
    s = 0.0
    for i in range(1_500_000):
        s += (i % 7) * 0.5
    x = np.linspace(0.1, 10.0, 2_000_000)
    s += float(np.exp(-x).sum() + np.log(x).sum())
    a = np.random.default_rng(0).standard_normal((300, 300)) + 300 * np.eye(300)
    for _ in range(20):
        s += float(np.linalg.solve(a, np.ones(300))[0])
    return s


def seconds(repeats: int = 9) -> float:
    workload()  # warm-up: caches, page faults
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        workload()
        best = min(best, time.perf_counter() - t)
    return best


def measure() -> float:
    """machine_reference_s measured in a fresh interpreter with BLAS on one thread."""
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    r = subprocess.run(
        [sys.executable, "-m", "cradle.bench.reference"],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    if r.returncode:
        raise RuntimeError(f"machine reference workload failed: {r.stderr.strip()[-2000:]}")
    return float(r.stdout.split()[1])


def on_reference_machine(value: float, machine_reference_s: float) -> float:
    """A time measured here, scaled to the reference machine (REFERENCE_MACHINE_S)."""
    return value * REFERENCE_MACHINE_S / machine_reference_s


if __name__ == "__main__":
    print(f"machine_reference_s {seconds():.4f} s")
