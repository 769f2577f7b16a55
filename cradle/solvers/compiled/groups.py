"""The numba kernel groups, the solvers that run them and a stamp of each group's sources.

Light on purpose (no numba, no solver imports): the workflow reads it at every parse to name
the warm-up markers (:mod:`cradle.solvers.compiled.warmup` compiles the groups).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from cradle.errors import CradleInputError
from cradle.solvers.compiled.cache import group_stamp

_SOLVERS = Path(__file__).resolve().parent.parent
_PHYSICS = _SOLVERS.parent / "physics"
#: the shared compiled LU and Brent root finder, called by the simultaneous and EHD integrators
_SHARED = (_SOLVERS / "compiled" / "linalg.py", _SOLVERS / "compiled" / "roots.py")

#: kernel group -> the source files its compiled code is built from (the module globals numba
#: freezes into machine code included: result codes, atmospheric pressure)
GROUP_FILES: dict[str, tuple[Path, ...]] = {
    "closed_form": (_SOLVERS / "closed_form" / "kernel.py", _SOLVERS / "base.py", _PHYSICS / "constants.py"),
    "simultaneous": (_SOLVERS / "simultaneous" / "equations.py", _SOLVERS / "simultaneous" / "integrator.py",
                     _SOLVERS / "simultaneous" / "events.py") + _SHARED,
    "ehd": tuple(sorted((_SOLVERS / "ehd" / "films").glob("*.py"))) + _SHARED,
    "compiled_ode": (_SOLVERS / "ode" / "compiled.py", _SOLVERS / "base.py", _PHYSICS / "constants.py"),
}

#: solver (cradle.solvers.registry.SOLVERS) -> the kernel groups it runs; ``ode`` runs
#: ``compiled_ode`` only with a compiled method (:func:`groups_of`)
SOLVER_GROUPS: dict[str, tuple[str, ...]] = {
    "closed_form": ("closed_form",),
    "simultaneous": ("simultaneous",),
    "ehd": ("ehd",),
    "ehd-pv": ("ehd",),
    "ode": (),
}


def groups_of(solvers: Iterable[str], ode_method: str | None = None,
              compiled_ode_methods: Iterable[str] = ("DOPRI5",)) -> list[str]:
    """The kernel groups that ``solvers`` need (sorted); ``ode`` needs ``compiled_ode`` only
    when ``ode_method`` is one of ``compiled_ode_methods``."""
    out = set()
    for s in solvers:
        if s not in SOLVER_GROUPS:
            raise CradleInputError("solver", f"no kernel groups known for solver {s!r}; known: {', '.join(SOLVER_GROUPS)}")
        out.update(SOLVER_GROUPS[s])
        if s == "ode" and ode_method in set(compiled_ode_methods):
            out.add("compiled_ode")
    return sorted(out)


def group_sources_stamp(group: str) -> str:
    """SHA-256 over the sources of ``group``: what its compiled code is built from."""
    if group not in GROUP_FILES:
        raise KeyError(f"unknown kernel group {group!r}; known: {', '.join(GROUP_FILES)}")
    return group_stamp(GROUP_FILES[group])
