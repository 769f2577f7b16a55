"""The numba kernel groups and a stamp of each group's sources.

Light on purpose (no solver imports): the workflow reads it at every parse to name the warm-up
markers (:mod:`cradle.solvers.compiled.warmup` compiles the groups). Which groups a solver runs
is its registry entry's (:meth:`cradle.solvers.registry.SolverEntry.groups`).
"""

from __future__ import annotations

from pathlib import Path

from cradle.solvers.compiled.cache import group_stamp

_SOLVERS = Path(__file__).resolve().parent.parent
_PHYSICS = _SOLVERS.parent / "physics"
#: the shared compiled LU and Brent root finder, called by the simultaneous and EHD integrators
_SHARED = (_SOLVERS / "compiled" / "linalg.py", _SOLVERS / "compiled" / "roots.py")

#: kernel group -> the source files its compiled code is built from (the module globals numba
#: freezes into machine code included: result codes, atmospheric pressure)
GROUP_FILES: dict[str, tuple[Path, ...]] = {
    "closed_form": (
        _SOLVERS / "closed_form" / "kernel.py",
        _SOLVERS / "closed_form" / "series_kernel.py",
        _SOLVERS / "base.py",
        _PHYSICS / "constants.py",
    ),
    "simultaneous": (
        _SOLVERS / "simultaneous" / "equations.py",
        _SOLVERS / "simultaneous" / "integrator.py",
        _SOLVERS / "simultaneous" / "events.py",
        _SOLVERS / "simultaneous" / "lane.py",
    )
    + _SHARED,
    "ehd": tuple(sorted((_SOLVERS / "ehd" / "films").glob("*.py"))) + _SHARED,
    "compiled_ode": (_SOLVERS / "ode" / "compiled.py", _SOLVERS / "base.py", _PHYSICS / "constants.py"),
    # the series model on chains: its driver and the closed-form pair collision it calls
    "chains": (
        _SOLVERS / "closed_form" / "chain_kernel.py",
        _SOLVERS / "closed_form" / "kernel.py",
        _SOLVERS / "base.py",
        _PHYSICS / "constants.py",
    ),
}


#: kernel group -> the groups whose compiled kernels its own call (the ODE solvers' closed-form
#: reference, the chains' pair collision): warmed first, so that a cold cache compiles those once
GROUP_CALLS: dict[str, tuple[str, ...]] = {"compiled_ode": ("closed_form",), "chains": ("closed_form",)}


def group_sources_stamp(group: str) -> str:
    """SHA-256 over the sources of ``group``: what its compiled code is built from."""
    if group not in GROUP_FILES:
        raise KeyError(f"unknown kernel group {group!r}; known: {', '.join(GROUP_FILES)}")
    return group_stamp(GROUP_FILES[group])
