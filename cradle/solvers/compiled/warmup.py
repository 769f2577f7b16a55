"""Compile the numba kernels once, before a workflow fans out.

numba compiles a kernel on its first call and keeps the machine code in its disk cache
(:mod:`cradle.solvers.compiled.cache`); every later process loads it in well under a second.
On a cold cache two jobs that start together each compile the same kernels (the simultaneous
and EHD models' take tens of seconds of CPU), so the workflow runs one warm-up job per kernel
group first and the jobs that need the group wait for it. The groups and the solvers that run
them are listed in :mod:`cradle.solvers.compiled.groups`.

Each group is warmed by solving a small representative problem through the public solver
entry points, with the argument types the studies use (so the cached specialisations are the
ones they load), serial and parallel drivers alike. The results are discarded.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numba
import numpy as np

from cradle.physics.chain import chain_of
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.parameters import Material, Oil, ThreeBodyCase, TwoBodyCase
from cradle.solvers.closed_form.kernel import PARALLEL_MIN_LANES
from cradle.solvers.collide import collide
from cradle.solvers.compiled.groups import GROUP_FILES
from cradle.solvers.compiled.threads import threads
from cradle.solvers.ode.solver import ODEOptions

# A representative case (a steel sphere in a viscous oil, near the paper's hµ_cs_tk); only the
# argument types matter for what is compiled.
_STEEL = Material(
    name="warmup_steel",
    dry_restitution=0.97,
    youngs_modulus=200e9,
    poisson_ratio=0.3,
    density=7800.0,
    radius=12.7e-3,
    roughness=1e-6,
)
_OIL = Oil(name="warmup_oil", viscosity=12.0, density=970.0, surface_tension=0.0215)
_THREE = ThreeBodyCase(name="warmup_three", material=_STEEL, oil=_OIL, x0_12=400e-6, x0_23=10e-6, x_excess_23=1500e-6)
_TWO = TwoBodyCase(name="warmup_two", material=_STEEL, oil=_OIL, x0=400e-6)


def _closed_form() -> None:
    # one serial kernel per model serves every batch size and thread count (the drivers pass
    # the caller's arrays read-only whatever their flags, and p_gt always as an array): one
    # series and one pair batch compile all of it; a per-lane p_gt (the calibration's axis) and
    # a batch on the thread pool load the same machine code
    with threads(numba.config.NUMBA_NUM_THREADS):
        for n in (3, PARALLEL_MIN_LANES):
            v = np.linspace(0.2, 3.0, n)
            collide(_THREE, "current", v)
            collide(_TWO, "current", v)
            collide(_THREE, "current", v, p_gt=np.geomspace(0.5 * P_GT_DEFAULT, 2.0 * P_GT_DEFAULT, n))


def _chains() -> None:
    chain = chain_of(_THREE)
    for n in (3, PARALLEL_MIN_LANES):  # the serial and the parallel driver
        collide(chain, "current", np.linspace(0.2, 3.0, n))


def _simultaneous() -> None:
    collide(_THREE, "simultaneous", [0.5, 2.0])


def _ehd() -> None:
    # a rebound and a stalled approach: the stall's rebound bound evaluates the films' energy
    # from Python (else the first study job to meet one compiles it, each such job on a cold cache)
    collide(_TWO, "kd2006", [0.3, 1.0])


def _compiled_ode() -> None:
    collide(_TWO, "current", [0.5, 2.0], solver="ode", options=ODEOptions(method="compiled_dopri5"))


#: kernel group -> the function that compiles it
GROUPS: dict[str, Callable[[], None]] = {
    "closed_form": _closed_form,
    "simultaneous": _simultaneous,
    "ehd": _ehd,
    "compiled_ode": _compiled_ode,
    "chains": _chains,
}
assert set(GROUPS) == set(GROUP_FILES), "every kernel group needs a warm-up and its sources"


def warm_up(group: str) -> float:
    """Compile (or load from the cache) every kernel of ``group``; returns the CPU seconds taken."""
    if group not in GROUPS:
        raise KeyError(f"unknown kernel group {group!r}; known: {', '.join(GROUPS)}")
    t0 = time.process_time()
    GROUPS[group]()
    return time.process_time() - t0
