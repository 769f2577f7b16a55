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
whatever the calling process set up. ``machine_reference_cpu_s`` is the process CPU time of the
same runs, the scale of CPU-time figures on a loaded machine.

    python -m cradle.machine_reference         # prints: machine_reference_s 0.1480 s
                                             # and machine_reference_cpu_s (the same runs' CPU time)
"""

import os
import sys

#: BLAS on one thread: the workload is single-core
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
# numpy (and its BLAS threads) already loaded without these settings, e.g. by the package before
# ``python -m``: the figure is then taken in a fresh interpreter
_BLAS_LOADED_UNSET = "numpy" in sys.modules and any(os.environ.get(k) != v for k, v in ONE_THREAD.items())
if __name__ == "__main__":  # only as a program: importing this module leaves the environment alone
    for _name, _value in ONE_THREAD.items():
        os.environ.setdefault(_name, _value)

import subprocess  # noqa: E402 (after the thread settings)
import time  # noqa: E402

import numpy as np  # noqa: E402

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


def wall_and_cpu_seconds(repeats: int = 9) -> tuple[float, float]:
    """The best wall time of :func:`seconds` (the same runs, timed the same way) and the best
    process CPU time of the same runs: on a loaded machine the wall time grows with the load,
    the CPU time much less, so CPU-time figures compare with the second."""
    workload()  # warm-up: caches, page faults
    best, best_cpu = float("inf"), float("inf")
    for _ in range(repeats):
        c = time.process_time()
        t = time.perf_counter()
        workload()
        best = min(best, time.perf_counter() - t)
        best_cpu = min(best_cpu, time.process_time() - c)
    return best, best_cpu


def measure_wall_and_cpu() -> tuple[float, float]:
    """(machine_reference_s, machine_reference_cpu_s), measured in a fresh interpreter with BLAS
    on one thread."""
    r = subprocess.run(
        [sys.executable, "-m", "cradle.machine_reference"],
        capture_output=True,
        text=True,
        env=dict(os.environ, **ONE_THREAD),
        timeout=300,
        check=False,
    )
    if r.returncode:
        raise RuntimeError(f"machine reference workload failed: {r.stderr.strip()[-2000:]}")
    words = r.stdout.split()
    return float(words[1]), float(words[4])


def measure() -> float:
    """machine_reference_s, measured in a fresh interpreter with BLAS on one thread."""
    return measure_wall_and_cpu()[0]


def on_reference_machine(value: float, machine_reference_s: float) -> float:
    """A time measured here, scaled to the reference machine (REFERENCE_MACHINE_S)."""
    return value * REFERENCE_MACHINE_S / machine_reference_s


if __name__ == "__main__":
    if _BLAS_LOADED_UNSET:
        os.execve(sys.executable, [sys.executable, "-m", "cradle.machine_reference"], dict(os.environ, **ONE_THREAD))
    wall, cpu = wall_and_cpu_seconds()
    print(f"machine_reference_s {wall:.4f} s\nmachine_reference_cpu_s {cpu:.4f} s")
