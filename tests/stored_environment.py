"""The numerical libraries a stored result was computed with.

A result stored to the bit holds to the bit only with the same libraries: another numba (its
LLVM), NumPy or SciPy may round an operation differently, and an adaptive integrator then takes
other steps. The regression tests compare to the bit where the libraries are the ones that wrote
the stored values, and otherwise hold the physics to a tolerance that such rounding cannot
exceed (the lowest versions pyproject.toml allows run the same tests in CI).
"""

from __future__ import annotations

from importlib.metadata import version

LIBRARIES = ("numpy", "scipy", "numba", "llvmlite")


def environment() -> dict[str, str]:
    """The versions of :data:`LIBRARIES` installed here."""
    return {name: version(name) for name in LIBRARIES}


def same_environment(stored: dict[str, str]) -> bool:
    """Whether the libraries here are those that wrote ``stored``."""
    return environment() == dict(stored)
