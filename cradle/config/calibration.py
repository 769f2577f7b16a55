"""Validation of the ``calibration:`` section (every key optional) into calibration settings."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from cradle.analysis.calibration import CalibrationSettings
from cradle.config.checks import integer, known_keys, number, size_guard, sub_mapping
from cradle.config.uncertainty import parse_input_range
from cradle.errors import CradleInputError
from cradle.io.library import Library
from cradle.physics.constants import P_GT_DEFAULT, X0_23_MEASUREMENT_ERROR
from cradle.physics.inputs import DEFAULT_MAX_LANES
from cradle.physics.models import get_model
from cradle.physics.parameters import ThreeBodyCase, check_p_gt
from cradle.solvers.registry import get_solver

#: Config keys of the ``calibration:`` section (all optional).
CONFIG_KEYS = ("description", "model", "cases", "p_gt_Pa", "x0_23_um", "n_stokes", "rtol", "k_section")
P_GT_KEYS = ("lower", "upper", "count")
X0_23_KEYS = ("plus", "step")


def settings_from_config(
    entry: Mapping[str, Any] | None, library: Library, where: str = "calibration", max_lanes: int = DEFAULT_MAX_LANES
) -> CalibrationSettings:
    """Validate a ``calibration:`` config mapping against ``library``.

    Each case's x_0,2-3 range is the uncertainty study's ``{lower: roughness, plus: ...}``
    (:func:`cradle.config.uncertainty.parse_input_range`), so both studies read the paper's
    bounds the same way.
    """
    if entry is not None and not isinstance(entry, Mapping):
        raise CradleInputError(where, f"must be a mapping, got {entry!r}")
    entry = dict(entry or {})
    known_keys(entry, CONFIG_KEYS, where)
    model_name = entry.get("model", "current")
    if not isinstance(model_name, str):
        raise CradleInputError(f"{where}.model", f"must be a model name, got {model_name!r}")
    try:
        model = get_model(model_name)
    except CradleInputError as exc:
        raise CradleInputError(f"{where}.model", str(exc).split(": ", 1)[-1]) from None
    if not any(get_solver(s).exact for s in model.solvers):
        raise CradleInputError(
            f"{where}.model",
            f"the calibration runs on the closed-form series model; "
            f"{model.name!r} runs with {', '.join(model.solvers)}",
        )
    names = entry.get("cases", "all")
    if names == "all":
        names = library.three_body_cases
    if isinstance(names, str) or not isinstance(names, Sequence) or not names:
        raise CradleInputError(f"{where}.cases", f"must be 'all' or a list of three-body case names, got {names!r}")
    cases = []
    for n in names:
        case = library.case(str(n))
        if not isinstance(case, ThreeBodyCase):
            raise CradleInputError(
                f"{where}.cases", f"{n!r} is not a three-body case; available: {', '.join(library.three_body_cases)}"
            )
        if math.isnan(case.velocity_range[0]) or not case.experimental_outcomes:
            raise CradleInputError(
                f"{where}.cases",
                f"case {n!r} has no experimental velocity range and "
                "outcomes (velocity_range_m_s, experimental_outcomes) to calibrate against",
            )
        cases.append(case)
    p = sub_mapping(entry, "p_gt_Pa", P_GT_KEYS, where)
    p_lo = check_p_gt(number(f"{where}.p_gt_Pa.lower", p.get("lower", 1e8)), f"{where}.p_gt_Pa.lower")
    p_hi = check_p_gt(number(f"{where}.p_gt_Pa.upper", p.get("upper", 1e9)), f"{where}.p_gt_Pa.upper")
    if not p_lo < p_hi:
        raise CradleInputError(f"{where}.p_gt_Pa", f"lower {p_lo:g} Pa must be below upper {p_hi:g} Pa")
    # the plane's bounds as an input range (its nominal, any value inside, is not used)
    p_range = parse_input_range(
        cases[0],
        "p_gt_Pa",
        {"lower": p_lo, "upper": p_hi, "spacing": "log"},
        math.sqrt(p_lo * p_hi),
        f"{where}.p_gt_Pa",
    )
    x = sub_mapping(entry, "x0_23_um", X0_23_KEYS, where)
    plus = number(f"{where}.x0_23_um.plus", x.get("plus", X0_23_MEASUREMENT_ERROR * 1e6))
    step = number(f"{where}.x0_23_um.step", x.get("step", 1.0))
    if not plus > 0:
        raise CradleInputError(f"{where}.x0_23_um.plus", f"must be positive (um), got {plus!r}")
    if not step > 0:
        raise CradleInputError(f"{where}.x0_23_um.step", f"must be positive (um), got {step!r}")
    x_ranges = {
        c.name: parse_input_range(
            c, "x0_23_um", {"lower": "roughness", "plus": plus}, P_GT_DEFAULT, f"{where}.x0_23_um ({c.name})"
        )
        for c in cases
    }
    p_count = integer(f"{where}.p_gt_Pa.count", p.get("count", 81), 2)
    n_stokes = integer(f"{where}.n_stokes", entry.get("n_stokes", 16), 2)
    # the plane's grid, counted before it is built: x0_23 steps x (p_gt rows + the 3 reported ones) x n_stokes
    x_lo = min(r.lower for r in x_ranges.values())
    x_hi = max(r.upper for r in x_ranges.values())
    n_x = math.floor((x_hi - x_lo) / (step * 1e-6)) + 1 + 3 * len(cases)
    size_guard(
        f"{where}.x0_23_um.step",
        n_x * (p_count + 4) * n_stokes,
        max_lanes,
        f"{n_x:,} x0_23 steps x {p_count + 4} p_gt rows x {n_stokes} St points",
    )
    rtol = number(f"{where}.rtol", entry.get("rtol", 1e-3))
    if not 0 < rtol < 0.1:
        raise CradleInputError(f"{where}.rtol", f"must lie in (0, 0.1), got {rtol!r}")
    return CalibrationSettings(
        model=model,
        cases=tuple(cases),
        x0_23_ranges=x_ranges,
        p_gt_range=p_range,
        p_gt_count=p_count,
        x0_23_plus=plus * 1e-6,
        x0_23_step=step * 1e-6,
        n_stokes=n_stokes,
        rtol=rtol,
        k_section=integer(f"{where}.k_section", entry.get("k_section", 16), 1),
        description=str(entry.get("description", "")),
    )


__all__ = ["CONFIG_KEYS", "settings_from_config"]
