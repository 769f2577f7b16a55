"""Benchmarks of chains: lanes per second of the series closed form for N = 5 (and N = 3, 8), and
milliseconds per collision of the simultaneous model at N = 3, 5, 8.

``python -m cradle.bench.chains [--quick]`` prints one line per figure; ``cradle bench`` prints
them too. The speed target is stated per two cores of the reference machine: the lines give the
wall-clock rate with the threads available and the rate per CPU-second (all threads), whose
double is the rate two idle cores reach.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from cradle.analysis.regime import available_cores
from cradle.io.library import load_library
from cradle.physics.chain import chain_of, uniform_chain
from cradle.solvers.chain_series import chain_series

#: The chain of the figure: chrome-steel spheres with hmu_cs_tk's films.
BASE_CASE = "hmu_cs_tk"


def chain_figures(quick: bool = False, emit=None, out=print) -> dict[str, float]:
    """Lanes per second of the compiled chain series (St of the striker contact log-spaced over
    0.1 ... 1000: every outcome of the chain, agglomeration cascades included)."""
    figures: dict[str, float] = {}
    emit = emit or (lambda name, value, unit: out(f"{name} {value:.6g} {unit}"))
    three = chain_of(load_library().case(BASE_CASE))
    n_lanes = 20_000 if quick else 200_000
    for n in (3, 5, 8):
        chain = uniform_chain(f"bench{n}", n, three.bodies[0], three.contacts[0], three.contacts[1])
        v = np.geomspace(0.1, 1000.0, n_lanes) * chain.stokes_velocity(0)
        chain_series(chain, "current", v[:1000])  # compile or load, thread pool
        wall, cpu = math.inf, math.inf
        for _ in range(2 if quick else 3):
            t0, c0 = time.perf_counter(), time.process_time()
            res = chain_series(chain, "current", v)
            wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
        figures[f"chain_n{n}_lanes_per_s"] = n_lanes / wall
        figures[f"chain_n{n}_lanes_per_cpu_s"] = n_lanes / cpu
        emit(f"chain_n{n}_lanes_per_s", n_lanes / wall, "1/s")
        emit(f"chain_n{n}_lanes_per_cpu_s", n_lanes / cpu, "1/s")
        out(
            f"# chain N={n}: {n_lanes} lanes, {available_cores()} core(s), mean {res.n_collisions.mean():.3g} "
            f"collisions per lane, {int(res.capped.sum())} capped, {int(res.shortcut.sum())} ended by the shortcut"
        )
    return figures


def simultaneous_chain_figures(quick: bool = False, emit=None, out=print) -> dict[str, float]:
    """Milliseconds of CPU per collision (one lane: one striker speed, the whole run) of the
    simultaneous model on chains of N = 3, 5, 8 (St of the striker contact log-spaced over
    0.1 ... 1000, one thread: lanes run one after another)."""
    figures: dict[str, float] = {}
    emit = emit or (lambda name, value, unit: out(f"{name} {value:.6g} {unit}"))
    three = chain_of(load_library().case(BASE_CASE))
    n_lanes = 24 if quick else 120
    for n in (3, 5, 8):
        chain = uniform_chain(f"bench{n}", n, three.bodies[0], three.contacts[0], three.contacts[1])
        v = np.geomspace(0.1, 1000.0, n_lanes) * chain.stokes_velocity(0)
        chain_series(chain, "simultaneous", v[:2])  # compile or load
        c0 = time.process_time()
        res = chain_series(chain, "simultaneous", v)
        ms = 1e3 * (time.process_time() - c0) / n_lanes
        figures[f"simultaneous_chain_n{n}_ms_per_collision"] = ms
        emit(f"simultaneous_chain_n{n}_ms_per_collision", ms, "ms")
        out(
            f"# simultaneous chain N={n}: {n_lanes} lanes, mean {res.n_collisions.mean():.3g} rebounds and "
            f"contacts per lane, {int((~res.valid).sum())} not valid"
        )
    return figures


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cradle.bench.chains", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    quick = ap.parse_args(argv).quick
    chain_figures(quick)
    simultaneous_chain_figures(quick)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
