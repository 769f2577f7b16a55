"""Discretisation error of a study's models that are solved on a grid (the formal EHD solver).

A two-body study with a model of solver ``ehd`` gets one grid-error job per case (workflow rule
``grid_error``): :func:`cradle.runner.grid_error.run_grid_error` computes the Richardson estimates of
:func:`cradle.analysis.convergence.ehd_grid_error` (the default radial grid, half and twice its
cells) and the study's dataset records them in its attributes
(:func:`cradle.io.datasets.add_grid_error`).
"""

from __future__ import annotations

import math

import numpy as np

from cradle.config.study import Study, library_subset
from cradle.errors import CradleInputError
from cradle.solvers.registry import get_solver


def grid_error_models(study: Study) -> list[str]:
    """The study's models whose solver discretises the film on a grid (two-body studies)."""
    if study.kind != "two_body":
        return []
    return [m for m, s in zip(study.models, study.solvers) if get_solver(s).grid_discretised]


def grid_error_path(study: Study, case: str, results_dir: str = "results") -> str:
    return f"{results_dir}/{study.name}/grid_error/{case}.json"


def grid_error_paths(study: Study, results_dir: str = "results") -> list[str]:
    """One per case when the study has a grid-error model (:func:`grid_error_models`), else none."""
    return [grid_error_path(study, c, results_dir) for c in study.cases] if grid_error_models(study) else []


def grid_error_spec(study: Study, case: str) -> dict:
    """What the grid-error job of ``case`` needs: its models and data, and three of the study's
    speeds, the first, the last and the one nearest their geometric mean (the e_w estimate is
    made there; St_c is searched separately)."""
    if case not in study.cases:
        raise CradleInputError(f"studies.{study.name}.cases", f"has no case {case!r}")
    v = np.asarray(study.velocity, dtype=float)
    mid = int(np.argmin(np.abs(np.log(v / math.sqrt(v[0] * v[-1])))))
    return {
        "study": study.name,
        "case": case,
        "library": library_subset(study.library, [case]),
        "models": grid_error_models(study),
        "velocity": [float(v[i]) for i in sorted({0, mid, v.size - 1})],
    }
