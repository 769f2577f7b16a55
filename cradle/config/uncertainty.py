"""Validation of the ``uncertainty:`` section into uncertainty studies (input ranges, sampling)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cradle.analysis.uncertainty import (
    FILM_INPUTS,
    INPUTS,
    PAPER_INPUTS,
    InputRange,
    UncertaintyStudy,
    perturbed_case,
)
from cradle.config.checks import finite_number, integer, size_guard
from cradle.config.checks import st_range as check_st_range
from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT, ROUGHNESS_APPROACH
from cradle.physics.inputs import DEFAULT_MAX_LANES
from cradle.physics.models import get_model
from cradle.physics.parameters import ThreeBodyCase, check_p_gt
from cradle.solvers.registry import get_solver

#: Default sampling density per input (p_gt is vectorised, so it is cheap).
DEFAULT_SAMPLES = {"p_gt_Pa": 9}


DEFAULT_SAMPLES_OTHER = 9


SPEC_KEYS = ("lower", "upper", "relative", "minus", "plus", "samples", "spacing")


STUDY_KEYS = (
    "description",
    "model",
    "cases",
    "p_gt_Pa",
    "st_range",
    "n_stokes",
    "rtol",
    "k_section",
    "inputs",
    "case_inputs",
    "refine_levels",
    "n_check",
    "n_output",
)


def _nominal_si(case: ThreeBodyCase, key: str, p_gt_nominal: float, where: str) -> float:
    if key == "p_gt_Pa":
        return p_gt_nominal
    if key == "dry_restitution":
        return case.material.dry_restitution
    if key == "viscosity_cP":
        return case.oil.viscosity
    if key == "bridge_height_um":
        if case.bridge_height is None:
            raise CradleInputError(
                where,
                f"case {case.name!r} gives x_excess_23_um, not a bridge height; give a range "
                "for x_excess_23_um instead (or define the case by bridge_height_um)",
            )
        return case.bridge_height
    return float(getattr(case, INPUTS[key][0]))


def parse_input_range(
    case: ThreeBodyCase, key: str, spec: Mapping[str, Any], p_gt_nominal: float, where: str
) -> InputRange:
    """One input range from its config spec (units of the key), validated."""
    if key not in INPUTS:
        raise CradleInputError(where, f"unknown uncertain input; allowed: {', '.join(INPUTS)}")
    if not isinstance(spec, Mapping):
        raise CradleInputError(where, f"must be a mapping with lower/upper, relative or minus/plus, got {spec!r}")
    unknown = sorted(set(spec) - set(SPEC_KEYS))
    if unknown:
        raise CradleInputError(f"{where}.{unknown[0]}", f"unknown key; allowed: {', '.join(SPEC_KEYS)}")
    if key == "x_excess_23_um" and case.bridge_height is not None:
        raise CradleInputError(
            where, f"case {case.name!r} is defined by its bridge height; give bridge_height_um a range"
        )
    factor = INPUTS[key][1]
    nominal = _nominal_si(case, key, p_gt_nominal, where)
    rel = spec.get("relative")
    if rel is not None:
        if isinstance(rel, (list, tuple)) and len(rel) == 2:
            r_lo, r_hi = (finite_number(f"{where}.relative", r) for r in rel)
        else:
            r_lo = r_hi = finite_number(f"{where}.relative", rel)
        if not (0 <= r_lo < 1 and r_hi >= 0):
            raise CradleInputError(f"{where}.relative", f"must lie in [0, 1), got {rel!r}")
    lower_forms = [f for f in ("lower", "minus") if f in spec] + (["relative"] if rel is not None else [])
    upper_forms = [f for f in ("upper", "plus") if f in spec] + (["relative"] if rel is not None else [])
    for side, forms in (("lower", lower_forms), ("upper", upper_forms)):
        if len(forms) != 1:
            raise CradleInputError(
                where,
                f"give exactly one {side} bound ({'lower' if side == 'lower' else 'upper'}, "
                f"{'minus' if side == 'lower' else 'plus'} or relative), got {forms or 'none'}",
            )
    if "lower" in spec:
        lo = spec["lower"]
        if isinstance(lo, str):
            if lo != "roughness" or key not in FILM_INPUTS:
                raise CradleInputError(
                    f"{where}.lower",
                    f"the keyword lower bound is 'roughness' (only for {', '.join(FILM_INPUTS)}), got {lo!r}",
                )
            lower = case.material.roughness * (1.0 + ROUGHNESS_APPROACH)
        else:
            lower = finite_number(f"{where}.lower", lo) * factor
    elif "minus" in spec:
        lower = nominal - finite_number(f"{where}.minus", spec["minus"]) * factor
    else:
        lower = nominal * (1.0 - r_lo)
    if "upper" in spec:
        upper = finite_number(f"{where}.upper", spec["upper"]) * factor
    elif "plus" in spec:
        upper = nominal + finite_number(f"{where}.plus", spec["plus"]) * factor
    else:
        upper = nominal * (1.0 + r_hi)
    if not lower < upper:
        raise CradleInputError(
            where, f"lower bound {lower / factor:.6g} must be below upper bound {upper / factor:.6g}"
        )
    if not lower <= nominal <= upper:
        raise CradleInputError(
            where,
            f"the range [{lower / factor:.6g}, {upper / factor:.6g}] must contain the case's "
            f"nominal value {nominal / factor:.6g}",
        )
    if key in FILM_INPUTS and not lower > case.material.roughness:
        raise CradleInputError(
            f"{where}.lower",
            f"{lower / factor:.6g} um must exceed the roughness x_b = "
            f"{case.material.roughness * 1e6:.6g} um; write lower: roughness to approach it",
        )
    samples = integer(f"{where}.samples", spec.get("samples", DEFAULT_SAMPLES.get(key, DEFAULT_SAMPLES_OTHER)), 2)
    spacing = spec.get("spacing", "linear")
    if spacing not in ("linear", "log"):
        raise CradleInputError(f"{where}.spacing", f"must be 'linear' or 'log', got {spacing!r}")
    if spacing == "log" and not lower > 0:
        raise CradleInputError(f"{where}.spacing", "log spacing needs a positive lower bound")
    if key == "p_gt_Pa":
        check_p_gt(lower, f"{where}.lower")
    return InputRange(key=key, lower=lower, upper=upper, nominal=nominal, samples=samples, spacing=spacing)


def study_from_config(
    name: str, entry: Mapping[str, Any] | None, library, max_lanes: int = DEFAULT_MAX_LANES
) -> UncertaintyStudy:
    """Build and validate an uncertainty study from its config mapping.

    Every case's box corners are built as cases, so an impossible box (e_d > 1,
    x0 <= x_b, ...) fails here, before any work starts; so does a tensor grid of
    more than ``max_lanes`` points (samples of every input x n_stokes, summed over cases).
    """
    p = f"uncertainty.{name}"
    if entry is not None and not isinstance(entry, Mapping):
        raise CradleInputError(p, f"must be a mapping of study settings, got {entry!r}")
    entry = dict(entry or {})
    unknown = sorted(set(entry) - set(STUDY_KEYS))
    if unknown:
        raise CradleInputError(f"{p}.{unknown[0]}", f"unknown key; allowed: {', '.join(STUDY_KEYS)}")
    model_name = entry.get("model", "current")
    try:
        model = get_model(model_name)
    except CradleInputError as exc:
        raise CradleInputError(f"{p}.model", str(exc).split(": ", 1)[-1]) from None
    if not get_solver(model.solver).solves_three_body:
        raise CradleInputError(f"{p}.model", f"{model_name!r} is a two-body model; use a three-body model")
    sel = entry.get("cases", "all")
    if sel == "all":
        names = list(library.three_body_cases)
    elif isinstance(sel, (list, tuple)) and sel:
        names = [str(s) for s in sel]
    else:
        raise CradleInputError(f"{p}.cases", f"must be 'all' or a non-empty list of case names, got {sel!r}")
    cases = []
    for n in names:
        c = library.cases.get(n)
        if c is None:
            raise CradleInputError(
                f"{p}.cases", f"unknown case {n!r}; available: {', '.join(library.three_body_cases)}"
            )
        if c.kind != "three_body":
            raise CradleInputError(f"{p}.cases", f"case {n!r} is a two-body case; the regime map is three-body")
        cases.append(c)
    p_gt = check_p_gt(entry.get("p_gt_Pa", P_GT_DEFAULT), f"{p}.p_gt_Pa")
    st_range = check_st_range(f"{p}.st_range", entry.get("st_range", [0.2, 100.0]))
    rtol = finite_number(f"{p}.rtol", entry.get("rtol", 1e-6))
    if not 1e-12 <= rtol <= 1e-2:
        raise CradleInputError(f"{p}.rtol", f"must lie in [1e-12, 1e-2], got {rtol!r}")
    inputs = entry.get("inputs", PAPER_INPUTS)
    if not isinstance(inputs, Mapping):
        raise CradleInputError(f"{p}.inputs", f"must be a mapping of input key to range, got {inputs!r}")
    case_inputs = entry.get("case_inputs", {}) or {}
    if not isinstance(case_inputs, Mapping):
        raise CradleInputError(f"{p}.case_inputs", "must map case names to input mappings")
    for cn in case_inputs:
        if cn not in names:
            raise CradleInputError(f"{p}.case_inputs.{cn}", f"is not one of the study's cases {names}")
    n_stokes = integer(f"{p}.n_stokes", entry.get("n_stokes", 160), 8)
    ranges = {}
    points = 0
    for c in cases:
        spec = dict(inputs)
        own = case_inputs.get(c.name, {}) or {}
        if not isinstance(own, Mapping):
            raise CradleInputError(f"{p}.case_inputs.{c.name}", f"must be a mapping of input ranges, got {own!r}")
        spec.update(own)
        if "x_excess_23_um" in spec and "bridge_height_um" in spec:
            raise CradleInputError(f"{p}.inputs", "give a range for x_excess_23_um or bridge_height_um, not both")
        rs = []
        for key, s in spec.items():
            where = f"{p}.case_inputs.{c.name}.{key}" if key in (case_inputs.get(c.name) or {}) else f"{p}.inputs.{key}"
            if s is None:  # a case may switch an input's range off
                continue
            rs.append(parse_input_range(c, key, s, p_gt, where))
        points += math.prod(r.samples for r in rs) * n_stokes
        size_guard(
            f"{p}.inputs",
            points,
            max_lanes,
            f"the product of every input's samples x n_stokes, summed over the cases up to {c.name}",
        )
        _check_corners(c, rs, f"{p}.inputs")
        ranges[c.name] = tuple(rs)
    return UncertaintyStudy(
        name=name,
        model=model,
        cases=tuple(cases),
        ranges=ranges,
        p_gt_nominal=p_gt,
        st_range=st_range,
        n_stokes=n_stokes,
        rtol=rtol,
        k_section=integer(f"{p}.k_section", entry.get("k_section", 32), 1),
        refine_levels=integer(f"{p}.refine_levels", entry.get("refine_levels", 3), 0),
        n_check=integer(f"{p}.n_check", entry.get("n_check", 16), 0),
        n_output=integer(f"{p}.n_output", entry.get("n_output", 1200), 10),
        description=_description(f"{p}.description", entry.get("description", "")),
    )


def _description(where: str, value: Any) -> str:
    if not isinstance(value, str):
        raise CradleInputError(where, f"must be text, got {value!r}")
    return value


def _check_corners(case: ThreeBodyCase, ranges: Sequence[InputRange], where: str) -> None:
    """Build every corner of the box as a case: the constraints (x0 > x_b, x_excess >= x0,
    0 < e_d <= 1, h <= 2a) are linear in the inputs, so corners cover the box."""
    other = [r for r in ranges if r.key != "p_gt_Pa"]
    for corner in np.ndindex(*([2] * len(other))):
        values = {r.key: (r.lower, r.upper)[b] for r, b in zip(other, corner)}
        try:
            perturbed_case(case, values)
        except CradleInputError as exc:
            desc = ", ".join(f"{k}={v / INPUTS[k][1]:.6g}" for k, v in values.items())
            raise CradleInputError(
                where, f"case {case.name}: the box corner ({desc}) is not a valid case: {exc}"
            ) from None


def studies_from_config(
    section: Mapping[str, Any] | None, library, max_lanes: int = DEFAULT_MAX_LANES
) -> dict[str, UncertaintyStudy]:
    """All studies of the config's top-level ``uncertainty:`` mapping, validated (parse time)."""
    if section is None:
        return {}
    if not isinstance(section, Mapping):
        raise CradleInputError("uncertainty", f"must map study names to study settings, got {section!r}")
    return {str(n): study_from_config(str(n), e, library, max_lanes) for n, e in section.items()}
